"""Atomic, confined file writes: a file is replaced whole or not at all, and only where allowed.

Input: the path to write, and bytes (or a block that writes them, or an outside program that
writes to a path it is given); optionally the folder the path must stay in (``root``).
Knows: that a write goes to a temporary file beside the target and is renamed over it only
when it succeeded, so an interrupted or failed write never leaves a truncated file behind; and
that the new file gets the mode ``open()`` would give it. The temporary file is created with
``os.open(..., O_CREAT | O_EXCL, mode)``, so the kernel applies the umask itself: the umask is
never read (reading it means setting it, a race between threads). Creation is race-free: the
target's folder is opened once and held as a descriptor, the temporary file is made and renamed
inside it (``dir_fd=``), so a folder swapped for a symbolic link meanwhile changes nothing.
Given a ``root``, every folder below it is opened with ``O_NOFOLLOW | O_DIRECTORY`` (a link is
refused, not followed) and a link at the final name is refused; without one, links in the
folder chain are followed (``--allow-anywhere``, the compiler's cache) and a link at the final
name is replaced, never written through.
Output: the file at ``path``. Standard library only: the compiler uses it for its cache.
Also the confinement checks made before rendering (``leaves``, ``confined``).
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import stat
from collections.abc import Iterator
from pathlib import Path

from moviola.errors import MoviolaError

# Outputs are not secret: the mode open() gives a new file, 0666 less the umask.
FILE_MODE = 0o666
_DIR_FLAGS = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_CLOEXEC", 0)
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
# Where the platform cannot open inside a folder descriptor (Windows), paths are used instead.
_HELD = {os.open, os.rename, os.mkdir, os.unlink, os.stat} <= os.supports_dir_fd


class EscapeError(MoviolaError, PermissionError):
    """A path that would leave the folder it must stay in (MDL.md: output paths)."""


@contextlib.contextmanager
def atomic_path(path: str | Path, mode: int = FILE_MODE, suffix: str = ".part",
                root: Path | None = None) -> Iterator[Path]:
    """An empty temporary file beside ``path`` for an outside program to write (by name;
    ``suffix`` ends the name, for programs that choose the format by it); renamed over
    ``path`` only if the block succeeds, else removed. Under a ``root`` the name goes through
    the held folder (``/proc/PID/fd/N/...`` on Linux), so the program cannot be redirected."""
    with _replacing(Path(path), mode, suffix, root) as (fd, tmp):
        os.close(fd)
        yield tmp


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: int = FILE_MODE, root: Path | None = None
                ) -> Iterator[io.BufferedWriter]:
    """A binary file to write ``path``'s new contents to; they replace ``path`` only if the
    block succeeds."""
    with _replacing(Path(path), mode, ".part", root) as (fd, _tmp), \
            os.fdopen(fd, "wb") as fh:
        yield fh
        fh.flush()


def write_atomic(path: str | Path, data: bytes, mode: int = FILE_MODE,
                 root: Path | None = None) -> Path:
    """Replace ``path`` with ``data`` atomically (inside ``root`` if given); returns the path."""
    with atomic_open(path, mode, root) as fh:
        fh.write(data)
    return Path(path)


@contextlib.contextmanager
def _replacing(path: Path, mode: int, suffix: str, root: Path | None
               ) -> Iterator[tuple[int, Path]]:
    """A new temporary file (descriptor, path) that replaces ``path`` if the block succeeds
    and is removed if it fails; errors name ``path``, not the temporary file."""
    try:
        with _held_folder(path, root) as folder:
            fd, tmp = _create_temp(folder, path, mode, suffix)
            try:
                yield fd, _visible(folder, path, tmp, root)
                if root is not None:
                    _refuse_link(folder, path)
                _rename(folder, tmp, path.name)
            except BaseException:
                with contextlib.suppress(OSError):
                    _unlink(folder, tmp)
                raise
    except EscapeError:
        raise
    except OSError as exc:
        # Name the file the user asked for, not the temporary one (which is gone).
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc


@contextlib.contextmanager
def _held_folder(path: Path, root: Path | None) -> Iterator[int | Path]:
    """``path``'s folder, made if missing: an open descriptor (closed after the block), or
    the folder's path where descriptors cannot be used. Under ``root`` each folder below it is
    entered without following links."""
    if root is None or not _HELD:
        if root is not None:
            confined(root, path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if not _HELD:
            yield path.parent
            return
        fd = os.open(path.parent, _DIR_FLAGS)
    else:
        fd = _walk(root, _relative(root, path).parent.parts)
    try:
        yield fd
    finally:
        os.close(fd)


def _relative(root: Path, path: Path) -> Path:
    """``path`` below ``root`` as written (no ``..``, not elsewhere), else ``EscapeError``."""
    try:
        rel = path.relative_to(root)
    except ValueError:
        raise EscapeError(f"{path} would leave {root}") from None
    if ".." in rel.parts or not rel.parts:
        raise EscapeError(f"{path} would leave {root} (through '..')")
    return rel


def _walk(root: Path, parts: tuple[str, ...]) -> int:
    """A descriptor of ``root/parts...``, each part made if missing and opened with
    ``O_NOFOLLOW``: a symbolic link on the way is an ``EscapeError``, whenever it appeared."""
    root.mkdir(parents=True, exist_ok=True)
    fd = os.open(root, _DIR_FLAGS)  # the output folder itself is the user's choice: followed
    try:
        for i, part in enumerate(parts):
            with contextlib.suppress(FileExistsError):
                os.mkdir(part, 0o777, dir_fd=fd)
            try:
                inner = os.open(part, _DIR_FLAGS | _NOFOLLOW, dir_fd=fd)
            except OSError as exc:
                if exc.errno in (errno.ENOTDIR, errno.ELOOP) and _is_link(fd, part):
                    raise EscapeError(f"{root.joinpath(*parts[:i + 1])} is a symbolic link; "
                                      "Moviola does not write through links") from None
                raise
            os.close(fd)
            fd = inner
    except BaseException:
        os.close(fd)
        raise
    return fd


def _is_link(folder: int | Path, name: str) -> bool:
    try:
        if isinstance(folder, Path):
            return (folder / name).is_symlink()
        return stat.S_ISLNK(os.stat(name, dir_fd=folder, follow_symlinks=False).st_mode)
    except OSError:
        return False


def _refuse_link(folder: int | Path, path: Path) -> None:
    """A symbolic link at the final name is never replaced under a root (it may be the
    user's own link to something precious)."""
    if _is_link(folder, path.name):
        raise EscapeError(f"{path} is a symbolic link; Moviola does not write through links")


def _create_temp(folder: int | Path, path: Path, mode: int, suffix: str) -> tuple[int, str]:
    """A new empty file ``.NAME.XXXXXXXX.part`` (``suffix`` last) in ``folder``, open for
    writing, created exclusively (never through a link) with ``mode`` less the umask."""
    flags = os.O_CREAT | os.O_EXCL | os.O_WRONLY | _NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = f".{path.name}.{os.urandom(4).hex()}{suffix}"
        try:
            if isinstance(folder, Path):
                return os.open(folder / tmp, flags, mode), tmp
            return os.open(tmp, flags, mode, dir_fd=folder), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(path))


def _visible(folder: int | Path, path: Path, tmp: str, root: Path | None) -> Path:
    """The temporary file's name for an outside program: through the held folder where the
    platform shows descriptors as paths, else beside ``path``."""
    if root is not None and isinstance(folder, int):
        through = Path(f"/proc/{os.getpid()}/fd/{folder}")
        if through.is_dir():
            return through / tmp
    return path.parent / tmp


def _rename(folder: int | Path, tmp: str, name: str) -> None:
    if isinstance(folder, Path):
        os.replace(folder / tmp, folder / name)
    else:
        os.rename(tmp, name, src_dir_fd=folder, dst_dir_fd=folder)


def _unlink(folder: int | Path, tmp: str) -> None:
    if isinstance(folder, Path):
        os.unlink(folder / tmp)
    else:
        os.unlink(tmp, dir_fd=folder)


def confined(root: Path, path: Path) -> Path:
    """``path``, checked to be inside ``root`` once symbolic links are resolved, and not itself
    a symbolic link; else ``EscapeError``. The check before rendering, to refuse early with a
    diagnostic at the command; the writes check again as they create (``root=``)."""
    root_real = root.resolve()
    if not path.parent.resolve().is_relative_to(root_real):
        raise EscapeError(f"{path} would leave {root} (through '..' or a symbolic link)")
    if path.is_symlink():
        raise EscapeError(f"{path} is a symbolic link; Moviola does not write through links")
    return path
