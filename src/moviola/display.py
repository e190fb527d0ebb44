"""``display``: show an image where the user can see it.

Input: images from ``display`` ops, the output folder.
Knows: whether we run inside a notebook (show inline), whether there is a screen (open a
viewer), otherwise write ``display.png``, ``display-2.png``, … and say so.
Output: the path written, if any.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from moviola import images


def in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    get_ipython = getattr(shell, "get_ipython", None)
    ip = get_ipython() if get_ipython else None
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


class Displayer:
    """Callable passed to the engine; counts displays so later ones get their own file."""

    def __init__(self, output_dir: Path, note: Callable[[str], None] | None = None,
                 allow_viewer: bool = True) -> None:
        self.output_dir = output_dir
        self.note = note
        self.allow_viewer = allow_viewer
        self.count = 0

    def __call__(self, image: np.ndarray) -> Path | None:
        self.count += 1
        if in_notebook():
            from IPython.display import Image as IPyImage
            from IPython.display import display

            display(IPyImage(data=images.encode_still(image, ".png")))
            return None
        if self.allow_viewer and os.environ.get("DISPLAY") and not os.environ.get("CI"):
            from PIL import Image

            Image.fromarray(image).show()
            return None
        name = "display.png" if self.count == 1 else f"display-{self.count}.png"
        path = images.write_image(image, self.output_dir / name)
        if self.note is not None:
            self.note(f"display: no screen here; wrote {path}")
        return path
