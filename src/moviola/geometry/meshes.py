"""Mesh files (OBJ, STL, PLY, OFF) → ``TriMesh``: OBJ by ``geometry.obj``, the others through
trimesh.

Input: the path of an existing mesh file (finding it is the compiler's job) and an optional limit
on the triangle count.
Knows: which formats are accepted, how trimesh reads them without reordering anything, and every
way a file can be wrong. An OBJ also says how its faces are coloured (``vt``, ``usemtl``,
``mtllib``: ``ObjLook``); finding and reading its material libraries is ``assets``'.
Output: :class:`~moviola.geometry.solids.TriMesh` in object space — ``vertices: (V, 3) float64``,
``faces: (F, 3) int32`` with the file's own vertex order and winding (counter-clockwise seen from
outside, if the file follows the usual convention); faces with more than 3 vertices are fanned
into triangles. STL stores loose triangles, so its coincident corners are welded (first
occurrence order) to give smooth vertex normals like the indexed formats. The arrays are
read-only: a loaded mesh may be cached and shared between frames.

Every failure is a :class:`MeshError` with a one-line message; no trimesh exception escapes,
and no NumPy warning from inside trimesh is shown (trimesh's own log lines are the host's to
show or not: the command line does not).
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np

from moviola.errors import MoviolaError
from moviola.geometry import obj
from moviola.geometry.solids import TriMesh
from moviola.record import IdentityRecord, record

SUPPORTED_SUFFIXES = (".obj", ".stl", ".ply", ".off")


class MeshError(MoviolaError):
    """A mesh file that cannot be used; the message is one line and names the file."""


@record
class ObjLook(IdentityRecord):
    """What an OBJ file says of its faces' colours: ``uv (F, 3, 2)`` (None: no ``vt``),
    ``face_material (F,) int32`` into ``materials`` (-1: none named), its ``libraries``
    (``obj.ObjContents``)."""

    uv: np.ndarray | None
    face_material: np.ndarray
    materials: tuple[str, ...]
    libraries: tuple[str, ...]


def _parse(path: Path, data: bytes, file_type: str
           ) -> tuple[np.ndarray, np.ndarray, ObjLook | None]:
    """Raw ``(vertices, faces)`` as ``data`` (the file's bytes) hold them, no merging, no
    reordering (OBJ: with its look)."""
    if file_type == "obj":
        try:
            contents = obj.parse_obj(_as_utf8(path, data, file_type).decode("utf-8"))
        except (ValueError, OverflowError) as exc:  # a word that is no number, or too large
            detail = " ".join(str(exc).split())[:120]
            raise MeshError(f"{path}: corrupt or unreadable OBJ file ({detail})") from None
        return contents.vertices, contents.faces, ObjLook(
            contents.uv, contents.face_material, contents.materials, contents.libraries)
    import trimesh  # imported here: it takes most of a second and most scripts have no meshes

    try:
        if file_type == "off" or (file_type == "stl" and not _binary_stl(data)):
            data = _as_utf8(path, data, file_type)
        # NumPy's warnings inside trimesh (a garbage binary STL's floats: "invalid value
        # encountered in cast", with trimesh's paths) are not shown: the checks below give
        # the one line that says what is wrong (the state is NumPy's context-local one).
        with np.errstate(all="ignore"):
            # Not force="mesh" at first: that copies and hashes the arrays through a scene
            # (benchmarks/README.md: "trimesh read without force='mesh'").
            loaded = trimesh.load(io.BytesIO(data), file_type=file_type, process=False)
            if not isinstance(loaded, trimesh.Trimesh):  # several meshes: as one
                loaded = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh",
                                      process=False)
        if not isinstance(loaded, trimesh.Trimesh):
            raise MeshError(f"{path}: not a triangle mesh (trimesh read a {type(loaded).__name__})")
        return np.asarray(loaded.vertices, dtype=np.float64), np.asarray(loaded.faces), None
    except MeshError:
        raise
    except OSError as exc:
        raise MeshError(f"{path}: cannot read the file: {exc.strerror or exc}") from None
    except Exception as exc:  # trimesh raises anything from IndexError to KeyError on bad input
        detail = " ".join(str(exc).split())[:120] or type(exc).__name__
        raise MeshError(f"{path}: corrupt or unreadable {file_type.upper()} file ({detail})"
                        ) from None


def within_limit(path: Path, triangles: int, max_triangles: int | None) -> None:
    """Raise ``MeshError`` if the mesh of ``path`` has more than ``max_triangles``."""
    if max_triangles is not None and triangles > max_triangles:
        raise MeshError(f"{path}: {triangles:,} triangles is more than the limit of "
                        f"{max_triangles:,} (raise it with --max-mesh-triangles)")


def _binary_stl(data: bytes) -> bool:
    """A binary STL: its size is the header's 84 bytes and 50 for each triangle it counts."""
    return len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little")


def _as_utf8(path: Path, data: bytes, file_type: str) -> bytes:
    """A text mesh file as UTF-8 (older files are often Latin-1, in their comments), or a
    ``MeshError`` naming the format if it is no text at all. (trimesh would guess the
    encoding with charset_normalizer, no dependency of Moviola's.)"""
    try:
        data.decode("utf-8")
        return data
    except UnicodeDecodeError:
        pass
    binary = re.search(rb"[\x00-\x08\x0e-\x1f]", data)
    if binary is not None:
        kind = "an ASCII or binary STL" if file_type == "stl" else f"an {file_type.upper()}"
        raise MeshError(f"{path}: not {kind} file (binary data at byte {binary.start()})")
    return data.decode("latin-1").encode("utf-8")


def _declared_faces(data: bytes, suffix: str) -> int:
    """How many faces the file says it has, counted without parsing it (0 if it does not
    say). A lower bound on its triangles (fanning only adds), so a file over the limit is
    refused before trimesh reads, and allocates for, all of it."""
    if suffix == ".obj":
        return sum(1 for _ in _OBJ_FACE.finditer(data))
    if suffix == ".stl":
        if _binary_stl(data):
            return int.from_bytes(data[80:84], "little")  # binary STL: the count is in the header
        return sum(1 for _ in _STL_FACET.finditer(data))
    words = [line.split(b"#")[0].split() for line in data[:4096].splitlines()]
    words = [w for w in words if w]
    if suffix == ".ply":
        counts = [w[2] for w in words if len(w) == 3 and w[:2] == [b"element", b"face"]]
    else:  # OFF: "OFF" then "vertices faces edges" (the counts may share the first line)
        flat = [x for w in words for x in w]
        counts = flat[2:3] if flat[:1] and flat[0].endswith(b"OFF") else flat[1:2]
    return int(counts[0]) if counts and counts[0].isdigit() else 0


_OBJ_FACE = re.compile(rb"^[ \t]*f[ \t]", re.M)
_STL_FACET = re.compile(rb"^\s*facet", re.M)


def _weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices with identical coordinates, keeping first-occurrence order and winding."""
    unique, first, inverse = np.unique(vertices, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # unique rows in the order the file first uses them
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return unique[order], rank[inverse.reshape(-1)][faces]


def read_mesh(path: str | Path, max_triangles: int | None = None) -> tuple[bytes, TriMesh]:
    """The bytes of an OBJ, STL, PLY or OFF file, read once, and the ``TriMesh`` they hold
    (read-only arrays): what is drawn is exactly what the bytes say.

    Raises :class:`MeshError` for an unsupported extension, a missing file, a corrupt or
    unparseable file, a file with no triangles, non-finite coordinates, face indices out of
    range, or more than ``max_triangles`` triangles.
    """
    data, mesh, _ = read_model(path, max_triangles)
    return data, mesh


def read_model(path: str | Path, max_triangles: int | None = None
               ) -> tuple[bytes, TriMesh, ObjLook | None]:
    """``read_mesh``, and for an OBJ what it says of its faces' colours."""
    data = read_bytes(path)
    mesh, look = model_of(Path(path), data, max_triangles)
    return data, mesh, look


def read_bytes(path: str | Path) -> bytes:
    """The bytes of a mesh file of a supported format (raises ``MeshError``)."""
    path = Path(path)
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        shown = f"'{path.suffix}'" if path.suffix else "no extension"
        raise MeshError(f"{path}: unsupported mesh format ({shown}); use .obj, .stl, .ply or .off")
    if not path.is_file():
        what = "is a folder, not a file" if path.is_dir() else "file not found"
        raise MeshError(f"{path}: {what}")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise MeshError(f"{path}: cannot read the file: {exc.strerror or exc}") from None


def load_mesh(path: str | Path, max_triangles: int | None = None) -> TriMesh:
    """The ``TriMesh`` of a mesh file (``read_mesh`` without the bytes)."""
    return read_mesh(path, max_triangles)[1]


def mesh_of(path: Path, data: bytes, max_triangles: int | None) -> TriMesh:
    """The ``TriMesh`` that ``data``, the bytes of the mesh file ``path``, hold."""
    return model_of(path, data, max_triangles)[0]


def model_of(path: Path, data: bytes, max_triangles: int | None
             ) -> tuple[TriMesh, ObjLook | None]:
    """``mesh_of``, and for an OBJ its look."""
    suffix = path.suffix.lower()
    if max_triangles is not None:
        declared = _declared_faces(data, suffix)
        if declared > max_triangles:
            raise MeshError(f"{path}: {declared:,} faces is more than the limit of "
                            f"{max_triangles:,} triangles (raise it with --max-mesh-triangles)")
    vertices, faces, look = _parse(path, data, suffix[1:])
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise MeshError(f"{path}: the mesh is empty (no triangles could be read)")
    within_limit(path, len(faces), max_triangles)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
        raise MeshError(f"{path}: vertex coordinates must be finite 3-D numbers")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshError(f"{path}: a face refers to a vertex that does not exist")
    if look is not None and look.uv is not None and not np.all(np.isfinite(look.uv)):
        raise MeshError(f"{path}: texture coordinates must be finite numbers")
    if suffix == ".stl":
        vertices, faces = _weld(vertices, faces)
    mesh = TriMesh(vertices.copy(), faces.astype(np.int32))
    mesh.vertices.flags.writeable = False
    mesh.faces.flags.writeable = False
    return mesh, look
