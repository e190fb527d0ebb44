import numpy as np

def flat_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, view: np.ndarray,
                faces: np.ndarray, ambient: np.ndarray, lights: np.ndarray,
                material: np.ndarray, counts: np.ndarray | None = None) -> int: ...
def gouraud_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray,
                   faces: np.ndarray, vertex_colors: np.ndarray,
                   counts: np.ndarray | None = None) -> int: ...
def phong_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, faces: np.ndarray,
                 vertex_normals: np.ndarray, ambient: np.ndarray, lights: np.ndarray,
                 material: np.ndarray, counts: np.ndarray | None = None) -> int: ...
def textured_kernel(color: np.ndarray, zbuf: np.ndarray, screen: np.ndarray, faces: np.ndarray,
                    uvq: np.ndarray, shading: np.ndarray, ambient: np.ndarray,
                    lights: np.ndarray, specular: np.ndarray, texels: np.ndarray,
                    levels: np.ndarray, counts: np.ndarray | None = None) -> int: ...
