"""Wavefront OBJ and MTL files, read for what Moviola draws of them.

Input: the bytes of an OBJ file (text; UTF-8 or Latin-1) or of a material library (MTL).
Knows: the OBJ statements a mesh is made of — ``v`` (a position; extra numbers such as vertex
colours ignored), ``vt`` (texture coordinates u v; v defaults to 0), ``f`` (corners ``i``,
``i/t``, ``i//n`` or ``i/t/n``, 1-based, negative ones counting back from the last defined;
polygons split into triangles as ``_triangles`` says), ``usemtl`` (the material of the faces
that follow), ``mtllib`` (the libraries that define them); a line ending in ``\\`` goes on on
the next; everything else (normals, groups, smoothing, lines, comments) is ignored.
In a library: ``newmtl``, ``Kd`` (the diffuse colour) and ``map_Kd`` (its image; options
before the file name, such as ``-s 1 1 1``, are skipped).
Output: ``ObjContents``, ``MtlEntry``; ``ValueError`` with a one-line reason for a broken
file (``meshes`` names the file).
"""

from __future__ import annotations

import re

import numpy as np

from moviola.record import IdentityRecord, Record, record


@record
class ObjContents(IdentityRecord):
    """``vertices (V, 3) float64``, ``faces (F, 3) int64`` (0-based, in the file's order and
    winding); ``uv (F, 3, 2) float64`` each corner's ``vt`` (0, 0 where a corner has none),
    None when no face corner names one; ``face_material (F,) int32`` into ``materials`` (the
    ``usemtl`` names in first-use order; -1 before any), ``libraries`` the ``mtllib`` names
    as written."""

    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray | None
    face_material: np.ndarray
    materials: tuple[str, ...]
    libraries: tuple[str, ...]


@record
class MtlEntry(Record):
    """One ``newmtl``: its ``Kd`` (None if it has none) and its ``map_Kd`` as written."""

    kd: tuple[float, float, float] | None = None
    map_kd: str | None = None


_CONTINUED = re.compile(r"\\[ \t]*\r?\n")
_REST = r"[ \t]+([^\r\n#]*)"  # the rest of a statement: its words, up to a comment
_POSITION = re.compile(r"^[ \t]*v" + _REST, re.M)
_COORD = re.compile(r"^[ \t]*vt" + _REST, re.M)
_FACE_OR_MATERIAL = re.compile(r"^[ \t]*(f|usemtl)" + _REST, re.M)
_LIBRARY = re.compile(r"^[ \t]*mtllib" + _REST, re.M)


def _lines(text: str) -> list[list[str]]:
    """The statements of ``text``, split into words (comments and blank lines dropped)."""
    return [words for line in _CONTINUED.sub(" ", text).splitlines()
            if (words := line.split("#", 1)[0].split())]


def _numbers(rows: list[str], need: int, what: str) -> np.ndarray:
    """``(n, need) float64``: the first ``need`` numbers of each row (a missing second one
    of ``vt`` is 0)."""
    flat = " ".join(rows).split()
    if len(flat) != need * len(rows):  # some rows have more (vertex colours) or fewer
        words = [row.split() for row in rows]
        if any(len(w) < (1 if what == "vt" else need) for w in words):
            raise ValueError(f"'{what}' needs {need} numbers")
        flat = [x for w in words for x in (w + ["0"])[:need]]
    return np.array(flat, dtype=np.float64).reshape(-1, need)


def _corners(tokens: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """The 1-based (position, texture coordinate) of each corner token ``i[/t[/n]]``, as
    written (0: none)."""
    if not tokens:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    slashes = np.char.count(np.array(tokens), "/")
    fields = int(slashes[0]) + 1
    joined = " ".join(tokens)
    if np.all(slashes == fields - 1) and "//" not in joined:  # one form throughout
        table = np.array(joined.replace("/", " ").split(), dtype=np.int64)
        if len(table) == fields * len(tokens):
            table = table.reshape(-1, fields)
            coords = table[:, 1] if fields > 1 else np.zeros(len(table), dtype=np.int64)
            return table[:, 0], coords
    split = [t.split("/") for t in tokens]
    positions = np.array([p[0] for p in split], dtype=np.int64)
    coords = np.array([p[1] if len(p) > 1 and p[1] else "0" for p in split], dtype=np.int64)
    return positions, coords


def _resolve(index: np.ndarray, count: np.ndarray, what: str) -> np.ndarray:
    """1-based (negative: counted back from the ``count`` defined so far) -> 0-based."""
    out = np.where(index > 0, index - 1, count + index)
    bad = (index == 0) | (out < 0) | (out >= count)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"a face refers to {what} {int(index[k])}, of {int(count[k])}")
    return out


def _defined_before(pattern: re.Pattern[str], text: str, faces: list[int]) -> np.ndarray:
    """How many statements of ``pattern`` come before each face line (at offsets
    ``faces``): what a negative index counts back from."""
    starts = [m.start() for m in pattern.finditer(text)]
    return np.searchsorted(np.array(starts, dtype=np.int64), np.array(faces, dtype=np.int64))


def parse_obj(text: str) -> ObjContents:
    """The mesh an OBJ file's ``text`` holds (``ValueError`` for a broken statement). Each
    kind of statement is gathered by one regular expression, so a large file costs a few
    passes in C rather than a Python step per line."""
    text = _CONTINUED.sub(" ", text)
    positions = _numbers(_POSITION.findall(text), 3, "v")
    coords = _numbers(_COORD.findall(text), 2, "vt")
    face_rows: list[str] = []
    face_material: list[int] = []
    materials: dict[str, int] = {}
    current = -1
    for key, rest in _FACE_OR_MATERIAL.findall(text):
        if key == "f":
            face_rows.append(rest)
            face_material.append(current)
        elif rest.strip():
            current = materials.setdefault(" ".join(rest.split()), len(materials))
    polygons = [row.split() for row in face_rows]
    sizes = np.array([len(p) for p in polygons], dtype=np.int64)
    index, uv_index = _corners([t for p in polygons for t in p])
    counts = [np.full(len(index), len(positions)), np.full(len(index), len(coords))]
    if (index < 0).any() or (uv_index < 0).any():  # relative indices: count as the file goes
        offsets = [m.start() for m in _FACE_OR_MATERIAL.finditer(text) if m.group(1) == "f"]
        counts = [np.repeat(_defined_before(p, text, offsets), sizes) for p in
                  (_POSITION, _COORD)]
    index = _resolve(index, counts[0], "vertex")
    has_uv = uv_index != 0
    uv_index[has_uv] = _resolve(uv_index[has_uv], counts[1][has_uv], "texture coordinate")
    pick, face_line = _triangles(sizes)
    uv = None
    if has_uv.any():
        corner_uv = np.where(has_uv[:, None], coords[np.where(has_uv, uv_index, 0)], 0.0)
        uv = corner_uv[pick].reshape(-1, 3, 2)
    return ObjContents(positions, np.ascontiguousarray(index[pick].reshape(-1, 3)), uv,
                       np.array(face_material, dtype=np.int32)[face_line], tuple(materials),
                       tuple(w for rest in _LIBRARY.findall(text) for w in rest.split()))


def _triangles(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For polygons of ``sizes`` corners laid end to end: the corner of each triangle's
    three (``(3T,)``) and the polygon each triangle comes from (``(T,)``). A quad is
    (0, 1, 2), (2, 3, 0), a larger polygon fanned as (0, k, k + 1); a file of quads alone has
    every quad's first triangle, then every one's second: trimesh's order, so a file draws
    as it always did."""
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    if len(sizes) and np.all(sizes == 4):
        first = starts[:, None] + np.array([0, 1, 2])
        second = starts[:, None] + np.array([2, 3, 0])
        lines = np.arange(len(sizes))
        return np.concatenate([first, second]).ravel(), np.concatenate([lines, lines])
    counts = np.maximum(sizes - 2, 0)
    line = np.repeat(np.arange(len(sizes)), counts)
    k = np.arange(len(line)) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    tri = np.stack([np.zeros_like(k), k, k + 1], axis=1)
    tri[(sizes[line] == 4) & (k == 2)] = (2, 3, 0)  # a quad's second triangle
    return (starts[line][:, None] + tri).ravel(), line


def parse_mtl(text: str) -> dict[str, MtlEntry]:
    """The materials a library's ``text`` defines, by name (the first of a name wins; a
    ``Kd`` outside 0-1 is clamped); statements that cannot be read are skipped, as viewers
    skip them."""
    found: dict[str, MtlEntry] = {}
    name: str | None = None
    for words in _lines(text):
        key = words[0]
        if key == "newmtl" and len(words) > 1:
            name = " ".join(words[1:])
            if name in found:
                name = None  # a second definition: ignored
            else:
                found[name] = MtlEntry()
        elif name is None:
            continue
        elif key == "Kd" and len(words) >= 4:
            try:
                kd = tuple(min(max(float(w), 0.0), 1.0) for w in words[1:4])
            except ValueError:
                continue
            if all(np.isfinite(kd)):
                found[name] = MtlEntry((kd[0], kd[1], kd[2]), found[name].map_kd)
        elif key == "map_Kd" and len(words) > 1:
            found[name] = MtlEntry(found[name].kd, _map_file(words[1:]))
    return found


# map_Kd options and how many values each takes (the file name comes after them).
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-boost": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3,
                "-texres": 1, "-clamp": 1, "-bm": 1, "-imfchan": 1, "-type": 1}


def _map_file(words: list[str]) -> str | None:
    """The file name of a ``map_Kd`` statement, past its options (it may hold spaces)."""
    k = 0
    while k < len(words) and words[k] in _MAP_OPTIONS:
        k += 1 + _MAP_OPTIONS[words[k]]
    return " ".join(words[k:]) or None
