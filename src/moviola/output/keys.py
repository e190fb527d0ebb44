"""Frame keys: a content address for every frame, so a rerun never repeats nor reuses wrongly.

Input: a ``Program``, ``RenderSettings`` and the render's ``Assets``; frame files on disk.
Knows: everything that determines a frame's pixels and files — every op with its fields (not
its source position), the values of the knobs the ops read at that frame, the digests of the
files it draws from (``Assets``: a mesh's covers its materials' files, an image's its bytes),
the canvas size, the lights, ambient light and camera, the legacy flag, every render setting
but those that cannot change a frame's pixels (``UNSEEN_SETTINGS``: a new setting is in the key
unless it is named there), the engine's version (``moviola.__version__`` and ``RENDER_EPOCH``,
raised whenever the same inputs would give other pixels). The key is stored in the frame's own
PNG, as a ``tEXt`` chunk before the pixels (``moviola-key``), written by the same atomic
rename: no manifest can disagree with the files, a rerun checks each frame on its own (no index
to rewrite per frame, nothing to lock when cluster workers write to a shared folder), and the
chunks' CRCs tell an intact file from a damaged one without decoding it.
Output: ``frame_keys`` (one hex key per frame), ``with_key`` (PNG bytes carrying a key),
``stored_key`` (the key of an intact frame file of a given size, else None),
``current_frames`` (the frames whose files on disk are current); for the animation file,
which must keep today's bytes (no chunk of ours in it), a key in ``.NAME.gif.key`` beside it
with the digest of the file it describes (``animation_key``, ``animation_current``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import struct
import zlib
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from moviola.assets import Assets
from moviola.output.paths import frame_path, save_rels, scene_rels, scenes_wanted
from moviola.program import ops
from moviola.settings import RenderSettings

# Raised when a change to the engine gives other pixels, or other bytes in a file it writes (a
# POV-Ray scene), for the same script and settings.
RENDER_EPOCH = 2
# RenderSettings fields that cannot change a frame's pixels or its files' bytes: where files
# go and which of them are made, how many workers, what is printed, the limits (a limit
# refuses a render, it never changes one), the animation file's own settings (in its key).
UNSEEN_SETTINGS = frozenset({
    "output_dir", "output_name", "write_files", "force", "frame_range", "workers", "quiet",
    "color", "limits", "allow_anywhere", "fps", "format"})
KEY_CHUNK = b"moviola-key"
SCENE_KEY = "// moviola-key: "  # a POV-Ray scene's second line: the key of its frame
_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _canonical(value: Any) -> Iterator[str]:
    """A stable text form of op fields: floats exactly (hex), dataclasses field by field, no
    source spans (moving a line does not change a frame)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        yield type(value).__name__ + "("
        for f in dataclasses.fields(value):
            if f.name != "span":
                yield f.name + "="
                yield from _canonical(getattr(value, f.name))
                yield ","
        yield ")"
    elif isinstance(value, tuple | list):
        yield "["
        for item in value:
            yield from _canonical(item)
            yield ","
        yield "]"
    elif isinstance(value, float):
        yield value.hex()
    elif isinstance(value, bool | int | str) or value is None:
        yield repr(value)
    else:
        raise TypeError(f"no frame-key form for {type(value).__name__}")


def _file_digest(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(1 << 20):
            digest.update(block)
    return digest.hexdigest()


def program_digest(program: ops.Program, settings: RenderSettings, assets: Assets
                   ) -> hashlib._Hash:
    """The hash of what every frame shares (each frame's key adds its knob values)."""
    from moviola import __version__

    digest = hashlib.sha256()

    def feed(*parts: Any) -> None:
        for part in parts:
            digest.update("".join(_canonical(part)).encode())
            digest.update(b"\0")

    feed(f"moviola {__version__} epoch {RENDER_EPOCH}", settings.canvas(program),
         (program.width, program.height),
         program.lights, program.ambient, program.camera, program.legacy)
    feed(*[(f.name, getattr(settings, f.name)) for f in dataclasses.fields(settings)
           if f.name not in UNSEEN_SETTINGS])
    for op in program.ops:
        feed(op)
        if isinstance(op, ops.Mesh | ops.Texture):
            feed(assets[op.path].digest)
    return digest


def knobs_read(program: ops.Program) -> list[str]:
    """The knobs the ops read, each once, in the order they first do."""
    names: dict[str, None] = {}
    for op in program.ops:
        knob = getattr(op, "knob", None)
        if knob is not None:
            names[knob] = None
    return list(names)


def frame_keys(program: ops.Program, settings: RenderSettings, assets: Assets) -> list[str]:
    """Every frame's key (hex SHA-256): equal keys, equal pixels and files."""
    base = program_digest(program, settings, assets)
    names = knobs_read(program)
    keys = []
    for index in range(program.frames):
        values = program.knobs.at(index)
        digest = base.copy()
        digest.update(";".join(f"{n}={values.get(n, 0.0).hex()}" for n in names).encode())
        keys.append(digest.hexdigest())
    return keys


def _chunk(tag: bytes, data: bytes) -> bytes:
    return (len(data).to_bytes(4, "big") + tag + data
            + zlib.crc32(data, zlib.crc32(tag)).to_bytes(4, "big"))


def with_key(png: bytes, key: str) -> bytes:
    """``png`` (as ``images.encode_png`` makes it) with the key chunk right after IHDR."""
    ihdr_end = len(_SIGNATURE) + 8 + 13 + 4
    return png[:ihdr_end] + _chunk(b"tEXt", KEY_CHUNK + b"\0" + key.encode()) + png[ihdr_end:]


def stored_key(path: Path, size: tuple[int, int]) -> str | None:
    """The key in the frame file ``path`` if it is an intact PNG (every chunk's CRC right,
    IHDR first, IEND last) of ``size`` (width, height) made by Moviola; else None."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if not data.startswith(_SIGNATURE):
        return None
    pos, key, tags = len(_SIGNATURE), None, []
    while pos + 12 <= len(data):
        length, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc = data[pos + 8 + length:pos + 12 + length]
        if len(body) != length or len(crc) != 4 or zlib.crc32(
                body, zlib.crc32(tag)).to_bytes(4, "big") != crc:
            return None
        tags.append(tag)
        if tag == b"IHDR" and struct.unpack(">II", body[:8]) != size:
            return None
        if tag == b"tEXt" and body.startswith(KEY_CHUNK + b"\0"):
            key = body[len(KEY_CHUNK) + 1:].decode("latin-1")
        pos += 12 + length
    intact = pos == len(data) and tags[:1] == [b"IHDR"] and tags[-1:] == [b"IEND"]
    return key if intact else None


def current_frames(program: ops.Program, settings: RenderSettings, frame_keys: Sequence[str],
                   indices: Iterable[int]) -> set[int]:
    """The frames of ``indices`` whose files are on disk and current: the frame file is an
    intact PNG of this size holding the frame's key, every ``save`` file is there, and so is
    each POV-Ray scene the render exports, holding the key too."""
    size = settings.canvas(program)
    dir_, name = settings.output_dir, settings.output_name
    scenes = scenes_wanted(program, settings)
    current = set()
    for index in indices:
        path = frame_path(program, settings, index)
        key = frame_keys[index]
        if (not path.is_symlink() and stored_key(path, size) == key
                and all((dir_ / rel).is_file() for rel in save_rels(program, index, name))
                and (not scenes or all(scene_key(dir_ / rel) == key
                                       for rel in scene_rels(program, index, name)))):
            current.add(index)
    return current


def scene_key(path: Path) -> str | None:
    """The key on the second line of the POV-Ray scene ``path`` (None if none)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(256).decode("ascii", errors="replace").split("\n")
    except OSError:
        return None
    found = len(head) > 2 and head[1].startswith(SCENE_KEY)
    return head[1][len(SCENE_KEY):].strip() if found else None


def animation_key(frame_keys: Sequence[str], fmt: str, fps: float) -> str:
    """The key of an animation file: its format, frame rate and every frame's key."""
    digest = hashlib.sha256(f"animation {fmt} {float(fps).hex()}".encode())
    for key in frame_keys:
        digest.update(key.encode())
    return digest.hexdigest()


def animation_key_path(path: Path) -> Path:
    return path.parent / f".{path.name}.key"


def animation_current(path: Path, key: str) -> bool:
    """Whether the animation file ``path`` is the one ``key`` describes, unchanged since."""
    try:
        stored, digest = animation_key_path(path).read_text(encoding="ascii").split()
    except (OSError, ValueError, UnicodeDecodeError):
        return False
    return stored == key and path.is_file() and _file_digest(str(path)) == digest


def animation_key_text(path: Path, key: str) -> bytes:
    """What ``animation_key_path(path)`` holds once ``path`` is written."""
    return f"{key}\n{_file_digest(str(path))}\n".encode("ascii")
