import numpy as np

def trace_kernel(color: np.ndarray, zbuf: np.ndarray, tris: np.ndarray, normals: np.ndarray,
                 mat: np.ndarray, mats: np.ndarray, bounds: np.ndarray, links: np.ndarray,
                 uvs: np.ndarray, tex: np.ndarray, texels: np.ndarray, levels: np.ndarray,
                 lights: np.ndarray, ambient: np.ndarray, background: np.ndarray, eps: float,
                 max_depth: int, aa: int,
                 perspective: int, focal: float, z_start: float, threads: int) -> None: ...

def nearest_kernel(tris: np.ndarray, bounds: np.ndarray, links: np.ndarray,
                   origins: np.ndarray, directions: np.ndarray, tmin: float,
                   t_out: np.ndarray, tri_out: np.ndarray, packet: int = 1) -> None: ...

def blocked_kernel(tris: np.ndarray, bounds: np.ndarray, links: np.ndarray,
                   origins: np.ndarray, directions: np.ndarray, starts: np.ndarray,
                   out: np.ndarray, packet: int = 1) -> None: ...
