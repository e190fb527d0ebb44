import numpy as np

def segments_kernel(color: np.ndarray, zbuf: np.ndarray, edges: np.ndarray,
                    colors: np.ndarray, counts: np.ndarray | None = None) -> None: ...
