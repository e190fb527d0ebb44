"""RenderSettings: every tunable of a render in one frozen dataclass.

Input: values from the CLI or the Python API.
Knows: the defaults and the safety limits.
Output: one immutable settings object passed explicitly to the engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Limits:
    """Sane maximums, checked before anything is allocated; each has a CLI flag to raise it."""

    max_frames: int = 10_000
    max_pixels: int = 8192 * 8192
    max_steps: int = 2_000
    max_mesh_triangles: int = 5_000_000
    # An animation keeps every frame for the GIF/APNG/WebP/MP4 encoder.
    max_animation_gib: float = 8.0


@dataclass(frozen=True)
class RenderSettings:
    output_dir: Path = Path(".")
    steps: int = 100
    workers: int | None = None  # None: all cores for animations, 1 for stills
    fps: float = 50.0  # 2/100 s per frame, the course's GIF delay
    format: str = "gif"  # gif | apng | webp | mp4 | frames
    size: tuple[int, int] | None = None  # overrides the script's canvas size
    write_files: bool = True
    resume: bool = False
    quiet: bool = False
    color: bool = False
    limits: Limits = Limits()
