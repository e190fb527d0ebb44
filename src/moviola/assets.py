"""The files a script draws from (mesh files, their materials, texture images), loaded once
per render, by their contents.

Input: a compiled ``Program`` (its ``mesh`` and ``texture`` ops name files the compiler
found; ``read_from`` the folders any other file may come from) and the limits on a mesh's
triangles and an image's pixels.
Knows: that a file's bytes, not its name, decide what it draws: each file is read once, and
its digest (SHA-256) and its arrays both come from those same bytes. So a render never mixes
two versions of a file, an edited file is drawn as it now is, and the frame keys
(``output.keys``) name exactly what was drawn. Nothing is kept between renders but what a
large mesh file reads as, in the mesh cache (``mesh_cache``), found by those bytes' digest.
An OBJ's materials (MDL.md, Textures): each ``mtllib`` is looked for beside the OBJ, each
``map_Kd`` image beside its library (as written, then by its bare name: files exported on
another machine name its folders), and read only inside ``read_from``; the mesh's digest
covers them. A library or image that is missing, refused or broken leaves its faces in the
colour they would have without it, with a note (a warning): course engines drew such files.
Output: ``Assets``: by path as the program names it, an ``Asset`` — the digest, and the mesh
(read-only arrays) with its ``Skin``, or the texture's mip pyramid; ``MeshError`` or
``TextureError`` for a file the script names that cannot be used.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from moviola.geometry import textures
from moviola.geometry.meshes import ObjLook, model_of, read_bytes, within_limit
from moviola.geometry.obj import MtlEntry, parse_mtl
from moviola.geometry.solids import TriMesh
from moviola.mesh_cache import MIN_BYTES, MeshCache
from moviola.program import ops
from moviola.record import Record, record


@record
class Asset(Record):
    """One file as a render draws it: the digest of its bytes (a mesh's: and of its
    materials' files) and what they hold — a mesh and how its faces are coloured, or a
    texture; ``notes``: what of it could not be used (said as warnings)."""

    digest: str
    mesh: TriMesh | None = None
    skin: textures.Skin | None = None
    texture: textures.Texture | None = None
    notes: tuple[str, ...] = ()


Assets = Mapping[str, Asset]


@dataclass
class Loader:
    """The limits, the folders files may be read from, the mesh cache, and the images read
    so far (an image two materials share is read once)."""

    max_triangles: int | None
    max_pixels: int
    read_from: tuple[str, ...] | None = None
    cache: MeshCache | None = None  # where large mesh files' arrays are kept between runs
    images: dict[Path, textures.Texture] = field(default_factory=dict)

    def mesh(self, path: str) -> Asset:
        """One mesh file and its materials (raises ``MeshError``)."""
        data = read_bytes(path)
        digest = hashlib.sha256(data)
        mesh, look = self._model(Path(path), data, digest.hexdigest())
        if look is None or not look.libraries:
            return Asset(digest.hexdigest(), mesh)
        skin, parts, notes = self._skin(Path(path), mesh, look)
        for part in parts:
            digest.update(b"\0" + part.encode())
        return Asset(digest.hexdigest(), mesh, skin, notes=tuple(notes))

    def _model(self, path: Path, data: bytes, digest: str) -> tuple[TriMesh, ObjLook | None]:
        """What the mesh file's bytes read as: from the mesh cache (a large file read
        before), else read and kept there."""
        if self.cache is None or len(data) < MIN_BYTES:
            return model_of(path, data, self.max_triangles)
        found = self.cache.get(digest, path.suffix)
        if found is not None:
            within_limit(path, len(found[0].faces), self.max_triangles)
            return found
        mesh, look = model_of(path, data, self.max_triangles)
        self.cache.put(digest, path.suffix, mesh, look)
        return mesh, look

    def texture(self, path: str) -> Asset:
        """One image file named by a ``texture`` (raises ``TextureError``)."""
        texture = self._image(Path(path))
        return Asset(texture.digest, texture=texture)

    def _image(self, path: Path) -> textures.Texture:
        found = self.images.get(path)
        if found is None:
            try:
                data = path.read_bytes()
            except OSError as exc:
                raise textures.TextureError(f"{path}: cannot read the image: "
                                            f"{exc.strerror or exc}") from None
            digest = hashlib.sha256(data).hexdigest()
            found = self.images[path] = textures.load(path, data, digest, self.max_pixels)
        return found

    def _skin(self, path: Path, mesh: TriMesh, look: ObjLook
              ) -> tuple[textures.Skin | None, list[str], list[str]]:
        """The skin an OBJ's libraries give it, the digests of the files read for it, and
        notes on what could not be used."""
        entries: dict[str, tuple[MtlEntry, Path]] = {}
        parts: list[str] = []
        notes: list[str] = []
        for written in look.libraries:
            library = self._beside(path.parent, written, "material library", notes)
            if library is None:
                continue
            try:
                data = library.read_bytes()
            except OSError as exc:
                notes.append(f"cannot read {library}: {exc.strerror or exc}: drawn without it")
                continue
            parts.append(f"{written}:{hashlib.sha256(data).hexdigest()}")
            text = data.decode("utf-8", errors="replace")
            for name, entry in parse_mtl(text).items():
                entries.setdefault(name, (entry, library.parent))
        groups: list[textures.Paint] = []
        face_group = np.full(len(mesh.faces), -1, dtype=np.int32)
        for index, name in enumerate(look.materials):
            if name not in entries:
                if entries:
                    notes.append(f"material '{name}' is in none of its libraries: its faces "
                                 "take the mesh's material")
                continue
            paint = self._paint(name, *entries[name], parts, notes)
            if paint is not None:
                face_group[look.face_material == index] = len(groups)
                groups.append(paint)
        if not groups:
            return None, parts, notes
        uv = look.uv if look.uv is not None else np.zeros((len(mesh.faces), 3, 2))
        uv.flags.writeable = False
        face_group.flags.writeable = False
        return textures.Skin(face_group, tuple(groups), uv), parts, notes

    def _paint(self, name: str, entry: MtlEntry, folder: Path, parts: list[str],
               notes: list[str]) -> textures.Paint | None:
        """One material as drawn: its image, or else its ``Kd`` (None: neither)."""
        texture = None
        if entry.map_kd is not None:
            image = self._beside(folder, entry.map_kd, "image", notes)
            if image is not None:
                try:
                    texture = self._image(image)
                    parts.append(texture.digest)
                except textures.TextureError as exc:
                    notes.append(f"{exc}: material '{name}' is drawn without it")
        if texture is None and entry.kd is None:
            return None
        return textures.Paint(name, entry.kd or (1.0, 1.0, 1.0), texture)

    def _beside(self, folder: Path, written: str, what: str, notes: list[str]
                ) -> Path | None:
        """The file ``written`` names, relative to ``folder`` (failing that, its bare name
        there), if it may be read; else None and a note."""
        name = written.replace("\\", "/")
        candidates = [folder / name, folder / Path(name).name]
        # Which places may be read is decided before any is looked at: what the note says
        # never depends on what exists outside those folders.
        readable = [c for c in candidates if _readable(c, self.read_from)]
        found = next((c for c in readable if _is_file(c)), None)
        if found is not None:
            return found.resolve()
        if len(readable) < len(candidates):
            notes.append(f"{what} '{written}' is outside the folders a script may read: "
                         "drawn without it (--allow-anywhere lifts this)")
        else:
            notes.append(f"{what} '{written}' not found in {folder}: drawn without it")
        return None


def _readable(place: Path, folders: tuple[str, ...] | None) -> bool:
    """Whether ``place``, its links resolved as far as they exist, may be read (a name no
    file system takes is let through: it is found nowhere)."""
    try:
        return ops.readable(place, folders)
    except (OSError, ValueError):
        return True


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except (OSError, ValueError):  # a name too long, a NUL byte: no file we can read
        return False


def load(program: ops.Program, max_triangles: int | None,
         max_pixels: int | None = None) -> dict[str, Asset]:
    """Every file ``program`` draws from, each read once (raises ``MeshError`` or
    ``TextureError``)."""
    from moviola.settings import Limits

    loader = Loader(max_triangles, Limits.max_pixels if max_pixels is None else max_pixels,
                    program.read_from)
    found: dict[str, Asset] = {}
    for op in program.ops:
        if isinstance(op, ops.Mesh) and op.path not in found:
            found[op.path] = loader.mesh(op.path)
        elif isinstance(op, ops.Texture) and op.path not in found:
            found[op.path] = loader.texture(op.path)
    return found
