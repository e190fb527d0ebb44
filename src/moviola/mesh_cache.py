"""The mesh cache: what a large mesh file reads as, kept between runs, keyed by its contents.

Input: the SHA-256 of a mesh file's bytes, its suffix, and the arrays it reads as (a
``TriMesh`` and, for an OBJ, its ``ObjLook``).
Knows: where entries live (``MeshCache.from_environment``: ``$MOVIOLA_MESH_CACHE`` if set —
a folder, or ``off`` for none — else ``$XDG_CACHE_HOME/moviola/meshes``, else
``~/.cache/moviola/meshes``); that only files of ``MIN_BYTES`` or more are kept (a smaller
one reads faster than its entry is written); that an entry's name is the digest of the file's
bytes and of the code that reads them (the readers' sources, trimesh's and NumPy's versions),
so no entry outlives a reader that would read the file otherwise; that the folder is used
only if it is the user's own and private (made ``0700``; not a link; no one else may write or
read it); that an entry is written atomically (a temporary file renamed over it) and never
trusted: its layout, shapes, finite coordinates and face indices are checked when it is
read, and one that fails is ignored (the file is read and the entry written again). Removing
the folder loses nothing but time.
Output: ``MeshCache.get`` → the arrays, or None; ``MeshCache.put``.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import stat
from pathlib import Path

import numpy as np

from moviola.geometry.meshes import ObjLook
from moviola.geometry.solids import TriMesh
from moviola.record import Record, record

MIN_BYTES = 1 << 20
_MAGIC = b"moviola mesh 1\n"


@record
class MeshCache(Record):
    """The cache in ``folder`` (made on first use)."""

    folder: Path

    @classmethod
    def from_environment(cls) -> MeshCache | None:
        """The user's cache, as the environment places it (None: ``MOVIOLA_MESH_CACHE=off``)."""
        chosen = os.environ.get("MOVIOLA_MESH_CACHE")
        if chosen == "off":
            return None
        if chosen:
            return cls(Path(chosen))
        home = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
        return cls(Path(home) / "moviola" / "meshes")

    def get(self, digest: str, suffix: str) -> tuple[TriMesh, ObjLook | None] | None:
        """The arrays of the file whose bytes have ``digest``, if a sound entry holds them."""
        if not self._private(make=False):
            return None
        name = _name(digest, suffix)
        try:
            data = (self.folder / name).read_bytes()
        except OSError:
            return None
        try:
            return _decode(data, name)
        except (ValueError, KeyError, TypeError):  # a broken entry: read the file again
            return None

    def put(self, digest: str, suffix: str, mesh: TriMesh, look: ObjLook | None) -> None:
        """Keep the arrays of the file whose bytes have ``digest`` (quietly not, if the folder
        cannot be made private or written)."""
        if not self._private(make=True):
            return
        import tempfile  # a render without meshes never writes one

        name = _name(digest, suffix)
        with contextlib.suppress(OSError):
            fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=".part-")  # mode 0600
            try:
                with os.fdopen(fd, "wb") as fh:
                    for chunk in _encode(mesh, look, name):
                        fh.write(chunk)
                os.replace(tmp, self.folder / name)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
                raise

    def _private(self, make: bool) -> bool:
        """Whether the folder is a real folder of this user's that no one else may use (made
        so, if ``make`` and it is missing)."""
        if make:
            with contextlib.suppress(OSError):
                self.folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        try:
            st = os.lstat(self.folder)
        except OSError:
            return False
        mine = not hasattr(os, "getuid") or st.st_uid == os.getuid()
        return stat.S_ISDIR(st.st_mode) and mine and st.st_mode & 0o077 == 0


def _reader_version(suffix: str) -> str:
    """What an entry's arrays depend on besides the file: the code that reads mesh files of
    ``suffix`` (trimesh's version asked of its metadata: importing it takes most of a second)."""
    from moviola.geometry import meshes, obj

    h = hashlib.sha256()
    for module in (meshes, obj):
        h.update(Path(module.__file__ or "").read_bytes())
    if suffix != ".obj":
        from importlib.metadata import version

        h.update(version("trimesh").encode())
    h.update(np.__version__.encode())
    return h.hexdigest()


def _name(digest: str, suffix: str) -> str:
    suffix = suffix.lower()
    key = hashlib.sha256(f"{digest} {suffix} {_reader_version(suffix)}".encode())
    return key.hexdigest()[:40] + ".mesh"


_ARRAYS = (("vertices", "<f8", 3), ("faces", "<i4", 3), ("uv", "<f8", 6),
           ("face_material", "<i4", 1))


def _encode(mesh: TriMesh, look: ObjLook | None, name: str) -> list[bytes]:
    """An entry: the magic line, a JSON line (its name, counts, names), the raw arrays."""
    import json  # loaded by the renders that read or write meshes only

    arrays = {"vertices": mesh.vertices, "faces": mesh.faces,
              "uv": None if look is None else look.uv,
              "face_material": None if look is None else look.face_material}
    head = {"name": name, "vertices": len(mesh.vertices), "faces": len(mesh.faces),
            "look": look is not None, "uv": look is not None and look.uv is not None,
            "materials": list(look.materials) if look else [],
            "libraries": list(look.libraries) if look else []}
    body = [np.ascontiguousarray(arrays[key], dtype).tobytes()
            for key, dtype, _ in _ARRAYS if arrays[key] is not None]
    return [_MAGIC, json.dumps(head).encode() + b"\n", *body]


def _decode(data: bytes, name: str) -> tuple[TriMesh, ObjLook | None]:
    """The arrays of an entry, checked as a file's are (``ValueError`` if it is not sound)."""
    import json

    if not data.startswith(_MAGIC):
        raise ValueError("not an entry")
    end = data.index(b"\n", len(_MAGIC)) + 1
    head = json.loads(data[len(_MAGIC):end])
    if head["name"] != name:
        raise ValueError("another entry")
    rows = {"vertices": head["vertices"], "faces": head["faces"],
            "uv": head["faces"] if head["uv"] else 0,
            "face_material": head["faces"] if head["look"] else 0}
    found: dict[str, np.ndarray] = {}
    offset = end
    for key, dtype, width in _ARRAYS:
        count = int(rows[key]) * width
        found[key] = np.frombuffer(data, dtype, count, offset)  # read-only views
        offset += count * np.dtype(dtype).itemsize
    if offset != len(data):
        raise ValueError("wrong size")
    vertices, faces = found["vertices"].reshape(-1, 3), found["faces"].reshape(-1, 3)
    sound = (len(faces) > 0 and bool(np.isfinite(vertices).all())
             and int(faces.min()) >= 0 and int(faces.max()) < len(vertices))
    look = None
    if head["look"]:
        materials = tuple(str(m) for m in head["materials"])
        uv = found["uv"].reshape(-1, 3, 2) if head["uv"] else None
        material = found["face_material"]
        sound = sound and (uv is None or bool(np.isfinite(uv).all())) and bool(
            ((material >= -1) & (material < len(materials))).all())
        look = ObjLook(uv, material, materials, tuple(str(x) for x in head["libraries"]))
    if not sound:
        raise ValueError("unsound arrays")
    return TriMesh(vertices, faces), look
