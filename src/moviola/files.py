"""Atomic file writes: a file is replaced whole or not at all.

Input: the path to write, and bytes (or a block that writes them, or an outside program that
writes to a path it is given).
Knows: that a write must go to a temporary file beside the target and be renamed over it only
when it succeeded, so an interrupted or failed write never leaves a truncated file behind; and
that the new file gets the mode ``open()`` would give it. The temporary file is created with
``os.open(..., O_CREAT | O_EXCL, mode)``, so the kernel applies the umask itself: the umask is
never read (reading it means setting it, a race between threads).
Output: the file at ``path``. Standard library only: the compiler uses it for its cache.
Also the confinement checks of output paths (``leaves``, ``confined``): a script writes only
inside its output folder unless ``--allow-anywhere``.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Iterator
from pathlib import Path

# Outputs are not secret: the mode open() gives a new file, 0666 less the umask.
FILE_MODE = 0o666


@contextlib.contextmanager
def atomic_path(path: str | Path, mode: int = FILE_MODE, suffix: str = ".part"
                ) -> Iterator[Path]:
    """An empty temporary file beside ``path`` for an outside program to write (by name;
    ``suffix`` ends the name, for programs that choose the format by it); renamed over
    ``path`` only if the block succeeds, else removed."""
    with _replacing(Path(path), mode, suffix) as (fd, tmp):
        os.close(fd)
        yield tmp


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: int = FILE_MODE) -> Iterator[io.BufferedWriter]:
    """A binary file to write ``path``'s new contents to; they replace ``path`` only if the
    block succeeds."""
    with _replacing(Path(path), mode, ".part") as (fd, _tmp), os.fdopen(fd, "wb") as fh:
        yield fh
        fh.flush()


@contextlib.contextmanager
def _replacing(path: Path, mode: int, suffix: str) -> Iterator[tuple[int, Path]]:
    """A new temporary file (descriptor, path) that replaces ``path`` if the block succeeds
    and is removed if it fails; errors name ``path``, not the temporary file."""
    fd, tmp = _create_temp(path, mode, suffix)
    try:
        yield fd, tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            # Name the file the user asked for, not the temporary one (which is gone).
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
        raise


def write_atomic(path: str | Path, data: bytes, mode: int = FILE_MODE) -> Path:
    """Replace ``path`` with ``data`` atomically; returns the path."""
    with atomic_open(path, mode) as fh:
        fh.write(data)
    return Path(path)


def _create_temp(path: Path, mode: int, suffix: str) -> tuple[int, Path]:
    """A new empty file ``.NAME.XXXXXXXX.part`` (``suffix`` last) beside ``path``, open for
    writing, its folder made if missing, created exclusively with ``mode`` less the umask."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(100):
            tmp = path.parent / f".{path.name}.{os.urandom(4).hex()}{suffix}"
            try:
                fd = os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, mode)
            except FileExistsError:
                continue
            return fd, tmp
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    raise FileExistsError(f"no free temporary name beside {path}")


class EscapeError(PermissionError):
    """A path that would leave the folder it must stay in (MDL.md: output paths)."""


def leaves(written: str) -> bool:
    """Whether a path as a script writes it leaves the folder it is relative to on its face:
    absolute, or with a ``..`` part (symbolic links are checked where the file is made)."""
    path = Path(written)
    return path.is_absolute() or path.drive != "" or ".." in path.parts


def confined(root: Path, path: Path) -> Path:
    """``path``, checked to be inside ``root`` once symbolic links are resolved, and not itself
    a symbolic link (a write would replace the link, a read would follow it); else
    ``EscapeError``. The checks run just before the file is made; a folder swapped for a link
    in between is not caught (nothing here holds a directory descriptor)."""
    root_real = root.resolve()
    if not path.parent.resolve().is_relative_to(root_real):
        raise EscapeError(f"{path} would leave {root} (through '..' or a symbolic link)")
    if path.is_symlink():
        raise EscapeError(f"{path} is a symbolic link; Moviola does not write through links")
    return path
