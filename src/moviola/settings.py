"""Every default and tunable of Moviola, stated once; RenderSettings carries them to a render.

Input: values from the CLI or the Python API.
Knows: the defaults (canvas size, frame rate, tessellation steps, animation format), the file
formats and their suffixes, and the safety limits. The CLI, the API, ``Scene``, the program
(``Program``'s canvas size) and the compiler read them from here.
Output: one immutable settings object passed explicitly to the engine.

Standard library only: ``moviola.program`` imports it, and the program loads no more than
NumPy (tests/test_boundaries.py).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from moviola.record import Record, record

DEFAULT_WIDTH = 500  # the course's canvas when a script has no ``screen``
DEFAULT_HEIGHT = 500
DEFAULT_FPS = 50.0  # 2/100 s per frame, the course's GIF delay
DEFAULT_STEPS = 100  # tessellation steps of spheres, tori and curves
DEFAULT_MAX_DEPTH = 5  # reflected and refracted rays recurse this deep (--max-depth)
MAX_DEPTH = 100
MAX_AA = 16  # --aa N: at most 16 x 16 samples per pixel
MIN_STEPS = 3

# Stills: what ``save`` may write, by suffix (``.png`` when a path has none).
STILL_FORMATS = (".png", ".ppm", ".gif", ".jpg", ".jpeg", ".bmp", ".tga", ".webp")
DEFAULT_STILL_SUFFIX = ".png"
MESH_FORMATS = (".obj", ".stl", ".ply", ".off")
# Texture images (``texture FILE``, an OBJ material's ``map_Kd``), by suffix; what decodes
# them is ``geometry.textures.DECODERS``. An OBJ's material libraries (``mtllib``).
TEXTURE_FORMATS = (".png", ".jpg", ".jpeg", ".ppm", ".pgm", ".pbm", ".pnm", ".gif", ".bmp",
                   ".tga", ".webp")
MATERIAL_FORMATS = (".mtl",)
# What a playground page may upload for its scripts to draw from.
UPLOAD_FORMATS = (*MESH_FORMATS, *MATERIAL_FORMATS, *TEXTURE_FORMATS)
# Animations: the format names of ``--format`` and the suffix of the file each writes
# (``frames``: only the frame files, no animation file).
ANIMATION_SUFFIX = {"gif": ".gif", "apng": ".png", "webp": ".webp", "mp4": ".mp4"}
# ``pov``: the frame files, each frame also as a POV-Ray scene (``anim/NAME000.pov``).
ANIMATION_FORMATS = (*ANIMATION_SUFFIX, "frames", "pov")
DEFAULT_ANIMATION_FORMAT = "gif"
# Pipeline views (``--view``, ``view=``): a stage of the pipeline drawn instead of the picture;
# what each shows is ``moviola.render.views``'.
VIEWS = ("depth", "normals", "culling", "edges", "lines")
STEPS_FPS = 2.0  # ``moviola steps``: a build-up shows two commands a second
# ``moviola gallery``: what one card may take (each has a flag)
GALLERY_SECONDS = 60.0
GALLERY_MEMORY_MIB = 2048
GALLERY_MAX_FRAMES = 1000
DIFF_TOLERANCE = 0.5  # percent: the share of pixels either of diff's measures may miss
PLAYGROUND_PORT = 8000  # where ``moviola serve`` listens by default (or the next free port)
PLAYGROUND = f"http://localhost:{PLAYGROUND_PORT}/"


class Screen(Protocol):
    """What the settings read of a program (``Program``): its canvas and its frames."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    @property
    def frames(self) -> int: ...


@record
class Quality(Record):
    """A preset of ``-q/--quality`` (as manim's): the canvas as a multiple of the script's
    ``screen``, the tessellation steps and the samples per pixel (N x N)."""

    scale: float
    steps: int
    samples: int


QUALITY = {
    "low": Quality(0.5, 20, 1),        # a quick look: a quarter of the pixels, coarse curves
    "medium": Quality(1.0, DEFAULT_STEPS, 1),  # the defaults: the script as written
    "high": Quality(2.0, 200, 2),      # twice the size, finer curves, 2 x 2 samples
}


@dataclass(frozen=True)
class Limits:
    """Sane maximums, checked before anything is allocated; each has a CLI flag to raise it."""

    max_frames: int = 10_000
    max_pixels: int = 8192 * 8192
    max_steps: int = 2_000
    max_mesh_triangles: int = 5_000_000
    # What a render holds in memory at once: a few frames per worker for GIF, MP4 and
    # frames; every frame without an output folder, and for APNG and WebP (Pillow's encoders).
    max_animation_gib: float = 8.0


@dataclass(frozen=True)
class RenderSettings:
    """How to render: where, how large, how many workers, which frames and formats."""

    output_dir: Path = Path(".")
    steps: int = DEFAULT_STEPS
    workers: int | None = None  # None: all cores for animations, 1 for stills
    fps: float = DEFAULT_FPS
    format: str = DEFAULT_ANIMATION_FORMAT  # one of ANIMATION_FORMATS
    size: tuple[int, int] | None = None  # overrides the script's canvas size
    scale: float = 1.0  # without size: the script's canvas times this (--quality)
    write_files: bool = True
    # Frames whose frame file holds their key (output.keys) are kept; force renders them all.
    force: bool = False
    # Only frames start..stop-1 (the knob table is still the whole script's); None: all.
    frame_range: tuple[int, int] | None = None
    quiet: bool = False
    color: bool = False
    limits: Limits = Limits()
    # Files only inside output_dir, meshes only from the script's folders (MDL.md; like
    # POV-Ray's I/O restrictions); True lifts it (--allow-anywhere).
    allow_anywhere: bool = False
    aa: int = 1  # N x N samples per pixel (--aa), rasterizer and ray tracer alike
    max_depth: int = DEFAULT_MAX_DEPTH  # the ray tracer's recursion (--max-depth)
    # A file name or frame pattern in output_dir (-o pic.png, movie.gif, frame_####.png;
    # moviola.output.naming); None: the script's save names and anim/NAME000.png.
    output_name: str | None = None
    background: tuple[int, int, int] = (0, 0, 0)  # the canvas is cleared to it (--background)
    transparent: bool = False  # the background has alpha 0 where the format has alpha
    view: str | None = None  # one of VIEWS: that stage of the pipeline instead of the picture

    def canvas(self, program: Screen) -> tuple[int, int]:
        """The canvas ``(width, height)``: ``size`` if given, else the script's ``screen``
        times ``scale``."""
        if self.size is not None:
            return self.size
        return (max(1, round(program.width * self.scale)),
                max(1, round(program.height * self.scale)))

    def frames_of(self, program: Screen) -> list[int]:
        """The frames this render is for: ``frame_range`` within the animation."""
        if self.frame_range is None:
            return list(range(program.frames))
        start, stop = self.frame_range
        return list(range(max(0, start), min(stop, program.frames)))

    def workers_for(self, frames: int) -> int:
        """How many frames render at once: ``workers``, or every core, never more than
        ``frames``."""
        wanted = (os.cpu_count() or 1) if self.workers is None else self.workers
        return max(1, min(wanted, frames))

    @property
    def write_root(self) -> Path | None:
        """The folder every write is confined to as it creates files (None: anywhere)."""
        return None if self.allow_anywhere else self.output_dir

    def __post_init__(self) -> None:
        if not 1 <= self.aa <= MAX_AA:
            raise ValueError(f"aa must be 1 to {MAX_AA}, got {self.aa}")
        if not 0 <= self.max_depth <= MAX_DEPTH:
            raise ValueError(f"max_depth must be 0 to {MAX_DEPTH}, got {self.max_depth}")
        if len(self.background) != 3 or not all(
                isinstance(c, int) and 0 <= c <= 255 for c in self.background):
            raise ValueError(f"background must be three whole numbers 0 to 255, got "
                             f"{self.background!r}")
        if self.view is not None and self.view not in VIEWS:
            raise ValueError(f"unknown view {self.view!r}; use one of " + ", ".join(VIEWS))
        if self.format not in ANIMATION_FORMATS:
            raise ValueError(f"unknown animation format {self.format!r}; use one of "
                             + ", ".join(ANIMATION_FORMATS))
