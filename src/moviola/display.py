"""``display`` and ``--open``: show an image or animation where the user can see it.

Input: images from ``display`` ops, the output folder; files written by a render (``--open``).
Knows: whether we run inside a notebook (show inline); how this system opens a file in its
viewer (``xdg-open`` where there is an X or Wayland screen, ``open`` on macOS, the file's
association on Windows) and how to tell that it failed.
Output: ``display.png``, ``display-2.png``, … in the output folder (outside a notebook a
displayed image is always written, so it can be found whatever the viewer does), and one true
line of what happened.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from moviola.output import images

# A viewer that fails (a broken $DISPLAY) does so at once; one that works keeps running.
_VIEWER_GRACE_S = 0.5


def in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    get_ipython = getattr(shell, "get_ipython", None)
    ip = get_ipython() if get_ipython else None
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


def _viewer_command() -> tuple[list[str] | None, str]:
    """The command that opens a file here, or None and why there is none."""
    if sys.platform == "darwin":
        return ["open"], ""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return None, "no screen here (DISPLAY is not set)"
    opener = shutil.which("xdg-open")
    return ([opener], "") if opener else (None, "no viewer here (xdg-open is not installed)")


def open_file(path: Path) -> str:
    """Open ``path`` in the system's viewer; the sentence that says what happened."""
    if sys.platform == "win32":  # pragma: no cover - not a platform CI runs
        os.startfile(path)  # type: ignore[attr-defined]
        return f"opened {path} in the viewer"
    import subprocess  # only a render asked to open what it wrote starts a viewer

    command, why = _viewer_command()
    if command is None:
        return f"did not open {path}: {why}"
    try:
        viewer = subprocess.Popen([*command, str(path)], stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        code = viewer.wait(timeout=_VIEWER_GRACE_S)
    except subprocess.TimeoutExpired:
        return f"opened {path} in the viewer"
    except OSError as exc:
        return f"did not open {path}: {command[0]} failed ({exc.strerror or exc})"
    if code != 0:
        return f"did not open {path}: {Path(command[0]).name} exited with status {code}"
    return f"opened {path} in the viewer"


class Displayer:
    """Callable passed to the engine; counts displays so later ones get their own file."""

    def __init__(self, output_dir: Path, note: Callable[[str], None] | None = None,
                 allow_viewer: bool = True) -> None:
        self.output_dir = output_dir
        self.note = note
        self.allow_viewer = allow_viewer
        self.count = 0
        self.written: list[Path] = []  # every file a display wrote, in order
        self.noted: set[Path] = set()  # those a note has said were written
        self._told_why: str | None = None  # the reason no viewer opens, once said

    def __call__(self, image: np.ndarray) -> Path | None:
        self.count += 1
        if in_notebook():
            from IPython.display import Image as IPyImage
            from IPython.display import display

            display(IPyImage(data=images.encode_still(image, ".png")))
            return None
        name = "display.png" if self.count == 1 else f"display-{self.count}.png"
        path = images.write_image(image, self.output_dir / name, root=self.output_dir)
        self.written.append(path)
        if self.note is None:
            return path
        command, why = _viewer_command() if self.allow_viewer else (None, "no viewer from the API")
        if command is not None:
            self.note(f"display: wrote {path}; {open_file(path)}")
        elif why != self._told_why:  # no screen: said once a render, not once a frame
            self._told_why = why
            self.note(f"display: wrote {path}; did not open it: {why}")
        else:
            return path
        self.noted.add(path)
        return path
