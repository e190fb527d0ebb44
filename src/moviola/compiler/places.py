"""Where a script's files are found: the mesh lookup, and the limits the analyzer enforces.

Input: the script's folder, the current folder, the ``--mesh-path`` folders, a ``mesh :FILE``
name as written.
Knows: MDL's lookup (MDL.md, Leniency): a name with no extension gets ``.obj``; a relative path
is tried in the script's folder, the current folder, their subfolders ``obj``, ``objs``,
``models``, ``meshes``, ``mesh`` (where students keep their models), then the ``--mesh-path``
folders, and the first existing file wins.
Output: the file's absolute path, or a Diagnostic (unsupported type; not found, listing every
place tried).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from moviola import settings
from moviola.diagnostics import Diagnostic, Severity, Span

MESH_EXTENSIONS = settings.MESH_FORMATS
MESH_SUBFOLDERS = ("obj", "objs", "models", "meshes", "mesh")


@dataclass(frozen=True)
class Places:
    """Where relative mesh paths are looked up, and the limits to enforce."""

    script_dir: Path | None
    cwd: Path
    max_frames: int = settings.Limits.max_frames
    max_pixels: int = settings.Limits.max_pixels
    mesh_path: tuple[Path, ...] = ()  # --mesh-path folders, searched last

    def mesh_folders(self) -> list[Path]:
        """In order: the script's folder, the current folder, their model subfolders, the
        ``--mesh-path`` folders (each once)."""
        bases = [b for b in (self.script_dir, self.cwd) if b is not None]
        subs = [base / sub for base in bases for sub in MESH_SUBFOLDERS]
        return list(dict.fromkeys([*bases, *subs, *self.mesh_path]))

    def find_mesh(self, written: str, span: Span) -> str | Diagnostic:
        """The existing file a ``mesh :FILE`` means, as an absolute path, or the error."""
        path = Path(written)
        if not path.suffix:
            path = path.with_name(path.name + ".obj") if path.name else path
        if path.suffix.lower() not in MESH_EXTENSIONS:
            return Diagnostic(Severity.ERROR, f"unsupported mesh file type '{path.suffix}'",
                              span, "mesh files are " + ", ".join(MESH_EXTENSIONS))
        if path.is_absolute():
            candidates = [path]
        else:
            candidates = [folder / path for folder in self.mesh_folders()]
        for candidate in candidates:
            try:
                if candidate.is_file():
                    return str(candidate.resolve())
            except (OSError, ValueError):  # names too long, NUL bytes: not a file we can read
                continue
        tried = ", ".join(str(p) for p in candidates)
        return Diagnostic(Severity.ERROR, f"mesh file '{written}' not found", span,
                          f"tried: {tried}")
