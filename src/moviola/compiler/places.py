"""Where a script's files are found and written: the mesh and image lookup, the output names a
script may write, and the limits the analyzer enforces.

Input: the script's folder, the current folder, the ``--mesh-path`` folders, a ``mesh :FILE``
or ``texture FILE`` name as written.
Knows: MDL's lookup (MDL.md, Leniency): a mesh name with no extension gets ``.obj``; a relative
path is tried in the script's folder, the current folder, their subfolders ``obj``, ``objs``,
``models``, ``meshes``, ``mesh`` (where students keep their models), then the ``--mesh-path``
folders, and the first existing file wins; failing that, a file whose name differs only in
case (with a warning). A texture's image is found the same way (MDL.md, Textures). Unless
``--allow-anywhere``, a place that resolves outside the folders a script may read
(``read_from``; through ``..``, an absolute path or a symbolic link) is not tried at all, so
what a script is told never depends on what exists outside them.
An output name (``save``, ``basename``) may not leave the output folder on its face (MDL.md;
links are checked when the files are made), hold a NUL or a part longer than file systems
take, or name a folder.
Output: the file's absolute path and a Diagnostic (unsupported type; outside the readable
folders, named as written; not found, listing every place tried; found by its name's other
case); for an output name, the error or None.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from moviola import settings
from moviola.diagnostics import Diagnostic, Severity, Span, short
from moviola.program import ops
from moviola.record import Record, record

MESH_EXTENSIONS = settings.MESH_FORMATS
IMAGE_EXTENSIONS = settings.TEXTURE_FORMATS
MESH_SUBFOLDERS = ("obj", "objs", "models", "meshes", "mesh")
_NAME_MAX = 255  # bytes of one file name on Linux, macOS and Windows file systems
_ADDED = 32  # room for what Moviola adds: a frame number, '.png', the temporary file's parts


@record
class Places(Record):
    """Where relative mesh paths are looked up, and the limits to enforce."""

    script_dir: Path | None
    cwd: Path
    max_frames: int = settings.Limits.max_frames
    max_pixels: int = settings.Limits.max_pixels
    mesh_path: tuple[Path, ...] = ()  # --mesh-path folders, searched last
    allow_anywhere: bool = False  # --allow-anywhere: files from any folder, outputs anywhere

    def mesh_folders(self) -> list[Path]:
        """In order: the script's folder, the current folder, their model subfolders, the
        ``--mesh-path`` folders (each once)."""
        bases = [b for b in (self.script_dir, self.cwd) if b is not None]
        subs = [base / sub for base in bases for sub in MESH_SUBFOLDERS]
        return list(dict.fromkeys([*bases, *subs, *self.mesh_path]))

    def find_mesh(self, written: str, span: Span) -> tuple[str | None, Diagnostic | None]:
        """The existing file a ``mesh :FILE`` means, as an absolute path, and what to say:
        the error (no path), or a warning when the file was found only by ignoring the case
        of its name (it worked on the student's Windows or macOS disk)."""
        path = Path(written)
        if not path.suffix:
            path = path.with_name(path.name + ".obj") if path.name else path
        return self._find(path, written, span, "mesh", MESH_EXTENSIONS)

    def find_image(self, written: str, span: Span) -> tuple[str | None, Diagnostic | None]:
        """The existing image a ``texture FILE`` means, as ``find_mesh`` finds meshes."""
        return self._find(Path(written), written, span, "image", IMAGE_EXTENSIONS)

    def _find(self, path: Path, written: str, span: Span, what: str,
              extensions: tuple[str, ...]) -> tuple[str | None, Diagnostic | None]:
        if path.suffix.lower() not in extensions:
            shown = f"'{path.suffix}'" if path.suffix else "(no extension)"
            return None, Diagnostic(Severity.ERROR, f"unsupported {what} file type {shown}",
                                    span, f"{what} files are " + ", ".join(extensions))
        if path.is_absolute():
            candidates = [path]
        else:
            candidates = [folder / path for folder in self.mesh_folders()]
        # Decided before anything is looked up, so that the answer is the same whether or not
        # a file exists there.
        readable = [p for p in candidates if self.allow_anywhere or self._resolves_inside(p)]
        found, note = self._first(readable, written, span, what)
        if found is not None and ops.readable(found, self.read_from()):
            return str(found), note
        if found is not None or len(readable) < len(candidates):
            return None, Diagnostic(
                Severity.ERROR, f"{what} file '{written}' is outside the folders a script may "
                "read", span, "scripts read files from their own folder, the current folder "
                "and --mesh-path folders; --allow-anywhere lifts this")
        tried = ", ".join(str(p) for p in readable)
        return None, Diagnostic(Severity.ERROR, f"{what} file '{written}' not found", span,
                                f"tried: {tried}")

    def read_from(self) -> tuple[str, ...] | None:
        """The folders a script's files may be read from (None: anywhere)."""
        if self.allow_anywhere:
            return None
        return tuple(str(b) for b in (self.script_dir, self.cwd, *self.mesh_path)
                     if b is not None)

    @staticmethod
    def _first(candidates: list[Path], written: str, span: Span, what: str
               ) -> tuple[Path | None, Diagnostic | None]:
        """The first candidate that is a file (resolved); failing that, the first whose name
        matches but for case, with a warning."""
        for candidate in candidates:
            if _is_file(candidate):
                return candidate.resolve(), None
        for candidate in candidates:
            other = _other_case(candidate)
            if other is not None:
                return other.resolve(), Diagnostic(
                    Severity.WARNING, f"{what} file '{written}' found as '{other.name}' (the "
                    "case of the name differs)", span,
                    f"write :{other.name}" if what == "mesh" else f"write {other.name}")
        return None, None

    def _resolves_inside(self, place: Path) -> bool:
        """Whether ``place``, its links resolved as far as they exist, is in a folder a script
        may read (a name no file system takes is let through: it is found nowhere)."""
        try:
            return ops.readable(os.path.realpath(place), self.read_from())
        except (OSError, ValueError):
            return True

    def leaving(self, written: str, command: str, span: Span) -> Diagnostic | None:
        """The error when an output path leaves the output folder on its face, unless
        ``--allow-anywhere``."""
        if self.allow_anywhere or not leaves(written):
            return None
        return Diagnostic(
            Severity.ERROR, f"{command} '{short(written)}' would write outside the output "
            "folder", span, "output paths are relative to the output folder (-o) and stay "
            "inside it; --allow-anywhere lifts this")


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except (OSError, ValueError):  # names too long, NUL bytes: not a file we can read
        return False


def _other_case(path: Path) -> Path | None:
    """The one file in ``path``'s folder whose name is ``path``'s but for case, if any."""
    try:
        matches = [p for p in path.parent.iterdir()
                   if p.name.lower() == path.name.lower() and _is_file(p)]
    except (OSError, ValueError):
        return None
    return matches[0] if len(matches) == 1 else None


def unwritable(written: str, command: str, span: Span) -> Diagnostic | None:
    """The error when a part of an output path is longer than file systems allow (255 bytes;
    the frame number and suffix added later count too) or it holds a NUL: said here, not at
    the write."""
    if "\x00" in written:  # no file system takes it (Python refuses it outright)
        return Diagnostic(Severity.ERROR, f"{command} '{short(written)}' has a NUL byte in its "
                          "name", span)
    longest = max(len(part.encode("utf-8", "surrogatepass"))
                  for part in re.split(r"[/\\]", written))
    if longest + _ADDED <= _NAME_MAX:
        return None
    return Diagnostic(Severity.ERROR, f"{command} '{short(written)}' has a name longer than a "
                      f"file's name may be ({longest} bytes)", span,
                      f"each folder and file name has at most {_NAME_MAX - _ADDED} bytes here")


def names_folder(written: str) -> bool:
    """An output path whose last part, as written, is no file name: empty (``out/``), ``.``
    or ``..`` (``Path`` would drop a trailing ``/.`` and name the folder itself)."""
    return re.split(r"[/\\]", written)[-1] in ("", ".", "..")


def leaves(written: str) -> bool:
    """Whether a path as a script writes it leaves the folder it is relative to on its face:
    absolute, or with a ``..`` part (symbolic links are checked where the file is made)."""
    path = Path(written)
    return path.is_absolute() or path.drive != "" or ".." in path.parts
