"""The files a script draws from (mesh files), loaded once per render, by their contents.

Input: a compiled ``Program`` (its ``mesh`` ops name files the compiler found) and the limit
on a mesh's triangles.
Knows: that a file's bytes, not its name, decide what it draws: each file is read once, and
its digest (SHA-256) and its arrays both come from those same bytes. So a render never mixes
two versions of a file, an edited file is drawn as it now is, and the frame keys
(``output.keys``) name exactly what was drawn. Nothing is kept between renders.
Output: ``Assets``: by path as the program names it, the file's digest and its mesh
(read-only arrays); ``MeshError`` for a file that cannot be used.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass

from moviola.geometry.meshes import read_mesh
from moviola.geometry.solids import TriMesh
from moviola.program import ops


@dataclass(frozen=True)
class Asset:
    """One file as a render draws it: the digest of its bytes and what they hold."""

    digest: str
    mesh: TriMesh


Assets = Mapping[str, Asset]


def load(program: ops.Program, max_triangles: int | None) -> dict[str, Asset]:
    """Every file ``program`` draws from, each read once (raises ``MeshError``)."""
    found: dict[str, Asset] = {}
    for op in program.ops:
        if isinstance(op, ops.Mesh) and op.path not in found:
            found[op.path] = load_file(op.path, max_triangles)
    return found


def load_file(path: str, max_triangles: int | None) -> Asset:
    """One mesh file, read once (raises ``MeshError``)."""
    data, mesh = read_mesh(path, max_triangles)
    return Asset(hashlib.sha256(data).hexdigest(), mesh)
