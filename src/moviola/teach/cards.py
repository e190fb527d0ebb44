"""A gallery's card: one script compiled, rendered and made into the files its card shows.

Input: a ``CardJob``: the script, its repository's folder (the current folder of its mesh
lookup, as if the student ran it there), what the card shows of its place, the card found on
disk from an earlier run (if any), the limits and the playground's address.
Knows: that every script is compiled with ``skip_unknown`` (a student's own commands are
warnings); the card's content key: a digest of everything the card shows — the frame keys
(``output.keys``: every op, the files it reads by their digests, the settings, the engine's
version) for a script that compiles, or the script's bytes and the names of the files in the
folders its meshes are looked up in for one that does not; a card whose key is the stored
one's is kept (a timed-out or out-of-memory card only under the same limits). A still
becomes ``picture.png`` and a thumbnail ``thumb.png``; an animation ``picture.gif`` (its
frames held deflated on a ``Reel`` until its shared palette is known) and ``thumb.gif`` (at
most ``THUMB_FRAMES`` frames).
Output: a ``Result``: the ``Card`` (what the site shows, as JSON) and its files' bytes.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from moviola import settings as defaults
from moviola.settings import Limits, RenderSettings
from moviola.teach.reels import Reel

if TYPE_CHECKING:
    from moviola.assets import Assets
    from moviola.diagnostics import Diagnostic
    from moviola.program.ops import Program

THUMB = 200  # pixels: the longer side of a thumbnail
THUMB_FRAMES = 50  # an animation's thumbnail shows at most this many of its frames
KEPT = "kept"  # the worker's answer when the stored card is current
LIMITED = ("timeout", "memory")  # statuses that depend on the limits, not only the inputs
MESH_SUBFOLDERS = ("obj", "objs", "models", "meshes", "mesh")  # MDL.md's mesh lookup


@dataclass(frozen=True)
class Budget:
    """What a card may take: seconds, memory, frames; and the tessellation steps."""

    seconds: float = defaults.GALLERY_SECONDS
    memory_mib: int = defaults.GALLERY_MEMORY_MIB
    max_frames: int = defaults.GALLERY_MAX_FRAMES
    steps: int = defaults.DEFAULT_STEPS


@dataclass(frozen=True)
class CardJob:
    script: str  # absolute
    root: str  # the repository's folder
    folder: str  # shown on the card
    name: str
    slug: str  # the card's folder in the site
    budget: Budget = field(default_factory=Budget)
    stored: dict[str, Any] | None = None  # the card on disk, as JSON
    playground: str | None = None  # its address, for "open in the playground"


@dataclass
class Card:
    """What the site shows of one script."""

    slug: str
    folder: str
    name: str
    status: str  # ok, warnings, errors, failed, timeout, memory, crashed
    messages: str = ""  # diagnostics as the terminal shows them
    headline: str = ""  # the first error in one line, for a card with no picture
    seconds: float = 0.0  # compile and render
    frames: int = 0
    size: tuple[int, int] = (0, 0)  # of the picture
    thumb_size: tuple[int, int] = (0, 0)
    picture: str | None = None  # file names in the card's folder
    thumb: str | None = None
    key: str | None = None
    budget: tuple[float, int] = (0.0, 0)  # seconds and MiB it had
    link: str | None = None  # open in the playground
    link_problem: str | None = None

    def as_json(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def of_json(data: dict[str, Any]) -> Card:
        """The card of ``as_json``'s data (fields it does not know are left out)."""
        data = {k: v for k, v in data.items() if k in Card.__dataclass_fields__}
        data["size"], data["thumb_size"] = tuple(data["size"]), tuple(data["thumb_size"])
        data["budget"] = tuple(data["budget"])
        return Card(**data)


@dataclass
class Result:
    card: Card
    files: dict[str, bytes] = field(default_factory=dict)
    kept: bool = False  # the stored card is current: nothing new to write


def _digest(*parts: bytes | str) -> str:
    digest = hashlib.sha256()
    for part in parts:
        digest.update(part.encode() if isinstance(part, str) else part)
        digest.update(b"\0")
    return digest.hexdigest()


def _listing(job: CardJob) -> str:
    """The names of the files in the folders a mesh is looked up in (what a failed lookup
    depends on)."""
    names: list[str] = []
    for base in dict.fromkeys([Path(job.script).parent, Path(job.root)]):
        for folder in (base, *(base / sub for sub in MESH_SUBFOLDERS)):
            if folder.is_dir():
                names.extend(str(p) for p in sorted(folder.iterdir()))
    return "\n".join(names)


def failure_key(job: CardJob, data: bytes) -> str:
    from moviola import __version__

    return _digest("failed", __version__, data, _listing(job))


def success_key(frame_keys: list[str], budget: Budget) -> str:
    return _digest("card", str(budget.max_frames), *frame_keys)


def _current(job: CardJob, key: str) -> bool:
    stored = job.stored
    if stored is None or stored.get("key") != key:
        return False
    limits = (job.budget.seconds, job.budget.memory_mib)
    return stored.get("status") not in LIMITED or tuple(stored.get("budget", ())) == limits


def _link(job: CardJob, text: str) -> tuple[str | None, str | None]:
    if job.playground is None:
        return None, None
    from moviola.teach.links import LinkTooLong, link

    try:
        return link(job.playground, text), None
    except LinkTooLong as exc:
        return None, str(exc)


def make_card(job: CardJob, on_key: Callable[[str], None] = lambda key: None) -> Result:
    """The card of ``job``'s script. ``on_key`` hears the content key as soon as it is known
    (before the render: what a time-out card keeps)."""
    from moviola import preflight
    from moviola.compiler import compile_file
    from moviola.diagnostics import CompileError, render_all
    from moviola.mesh_cache import MeshCache
    from moviola.output import keys

    started = time.perf_counter()
    card = Card(job.slug, job.folder, job.name, "ok",
                budget=(job.budget.seconds, job.budget.memory_mib))
    try:
        data = Path(job.script).read_bytes()
    except OSError as exc:
        return Result(replace(card, status="failed", messages=f"cannot read {job.name}: "
                              f"{exc.strerror or exc}"))
    text = data.decode("utf-8", errors="replace")
    card.link, card.link_problem = _link(job, text)
    settings = RenderSettings(write_files=False, workers=1, quiet=True, steps=job.budget.steps,
                              limits=Limits(max_frames=job.budget.max_frames))
    try:
        program = compile_file(job.script, skip_unknown=True, cwd=Path(job.root),
                               max_frames=job.budget.max_frames)
        assets = preflight.check(program, settings, MeshCache.from_environment())
    except CompileError as err:
        card.key = failure_key(job, data)
        if _current(job, card.key):
            return Result(Card.of_json(job.stored or {}), kept=True)
        messages = render_all(err.diagnostics, {job.script: text, **err.sources})
        return Result(replace(card, status="errors", messages=_local(messages, job),
                              headline=_headline(err.diagnostics),
                              seconds=time.perf_counter() - started))
    card.key = success_key(keys.frame_keys(program, settings, assets), job.budget)
    on_key(card.key)
    if _current(job, card.key):
        return Result(Card.of_json(job.stored or {}), kept=True)
    if program.warnings:
        card.status = "warnings"
        card.messages = _local(render_all(program.warnings, {job.script: text}), job)
    files = _render(program, settings, assets, card)
    card.seconds = time.perf_counter() - started
    return Result(card, files)


def _local(messages: str, job: CardJob) -> str:
    """``messages`` with the script named by its name and the files of its repository by
    their paths in it (the class folder's own place is no news on a card)."""
    messages = messages.replace(job.script, job.name)
    return messages.replace(job.root.rstrip("/") + "/", "")


def _headline(diagnostics: list[Diagnostic]) -> str:
    """``line 3: sphere expects 4 numbers …``: the first error, in one line."""
    first = next((d for d in diagnostics if d.is_error), None)
    if first is None:
        return ""
    return (f"line {first.span.line}: " if first.span is not None else "") + first.message


def _small(image: np.ndarray) -> np.ndarray:
    """``image`` scaled to fit ``THUMB`` x ``THUMB`` (never enlarged), by averaging."""
    from PIL import Image

    height, width = image.shape[:2]
    scale = min(1.0, THUMB / max(width, height))
    size = (max(1, round(width * scale)), max(1, round(height * scale)))
    return np.asarray(Image.fromarray(image).resize(size, Image.Resampling.BOX))


def _frames(program: Program, settings: RenderSettings, assets: Assets
            ) -> Iterator[np.ndarray]:
    from moviola import engine

    for frame in engine.frames(program, settings, assets):
        yield frame.image


def _render(program: Program, settings: RenderSettings, assets: Assets, card: Card
            ) -> dict[str, bytes]:
    """Render every frame into ``card``'s files (and its size and frame count)."""
    from moviola.output import images

    if not program.animated:
        image = next(_frames(program, settings, assets))
        thumb = _small(image)
        card.frames, card.size = 1, (image.shape[1], image.shape[0])
        card.thumb_size = (thumb.shape[1], thumb.shape[0])
        card.picture, card.thumb = "picture.png", "thumb.png"
        return {"picture.png": images.encode_png(image), "thumb.png": images.encode_png(thumb)}
    stride = -(-program.frames // THUMB_FRAMES)
    reel, thumbs = Reel(), []
    for index, image in enumerate(_frames(program, settings, assets)):
        reel.add(image)
        if index % stride == 0:
            thumbs.append(_small(image))
    height, width = reel[0].shape[:2]
    card.frames, card.size = len(reel), (width, height)
    card.thumb_size = (thumbs[0].shape[1], thumbs[0].shape[0])
    card.picture, card.thumb = "picture.gif", "thumb.gif"
    return {"picture.gif": images.encode_animation(reel, "gif", settings.fps),
            "thumb.gif": images.encode_animation(thumbs, "gif", settings.fps / stride)}


def make_card_safely(job: CardJob, on_key: Callable[[str], None] = lambda key: None
                     ) -> Result:
    """``make_card``, every failure a card: out of memory, a render that fails (a mesh file
    that does not load), a bug in Moviola (its message, never a traceback)."""
    from moviola.errors import MoviolaError

    heard: list[str] = []

    def hear(key: str) -> None:
        heard.append(key)
        on_key(key)

    card = Card(job.slug, job.folder, job.name, "failed",
                budget=(job.budget.seconds, job.budget.memory_mib))
    try:
        return make_card(job, hear)
    except MemoryError:
        card.key = heard[-1] if heard else None  # the same inputs, the same limits: kept
        said = f"the render needs more than the {job.budget.memory_mib} MiB a card may use"
        return Result(replace(card, status="memory", messages=said, headline=said))
    except MoviolaError as exc:
        return Result(replace(card, messages=_local(str(exc), job),
                              headline=_local(str(exc), job)))
    except Exception as exc:  # a bug in Moviola: the card says so, the gallery goes on
        said = f"internal error: {type(exc).__name__}: {exc}"
        return Result(replace(card, status="crashed", messages=said, headline=said))
