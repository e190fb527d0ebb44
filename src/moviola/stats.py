"""Render statistics (``--stats``, ``Rendering.stats``), like POV-Ray's at the end of a render.

Input: per frame, the renderer's counts (``primitives.COUNTS``) and the time of each stage; the
compile time and the wall time of the whole run.
Knows: what each number means; how to total them and to sum them up per frame (mean, min,
max); how to lay them out as plain aligned text (no colour, no terminal needed).
Output: ``FrameStats`` (one frame), ``RenderStats`` (the run) and its ``table()``.
"""

from __future__ import annotations

import numpy as np

from moviola.record import Record, record


@record
class FrameStats(Record):
    """What one frame drew and how long its stages took. Triangles are the faces the fills
    were given (after near-plane clipping): ``drawn`` (front faces; for the ray tracer every
    triangle traced), ``culled`` (back faces), ``non_finite`` (not drawn). ``pixels``: writes
    that passed the z-test (overdraw counts each time; samples with ``--aa``; for the ray
    tracer every pixel once). ``segments``: lines and curves' segments drawn."""

    drawn: int = 0
    culled: int = 0
    non_finite: int = 0
    pixels: int = 0
    segments: int = 0
    interpret_seconds: float = 0.0  # the ops run: transforms, geometry, lighting set-up
    fill_seconds: float = 0.0  # the kernels: fills, lines, ray tracing
    write_seconds: float = 0.0  # the frame's files encoded and written

    @property
    def triangles(self) -> int:
        """The triangles given to the fills: drawn + culled + non-finite."""
        return self.drawn + self.culled + self.non_finite

    @classmethod
    def of(cls, counts: np.ndarray, interpret_seconds: float,
           fill_seconds: float) -> FrameStats:
        """From a renderer's ``counts (5,)`` (``primitives.COUNTS``) and times."""
        drawn, culled, non_finite, pixels, segments = (int(c) for c in counts)
        return cls(drawn, culled, non_finite, pixels, segments, interpret_seconds,
                   fill_seconds)


# The table's rows: (label, how to get the number from a frame, is it a time).
ROWS: tuple[tuple[str, str, bool], ...] = (
    ("triangles in", "triangles", False), ("  culled (back faces)", "culled", False),
    ("  not finite", "non_finite", False), ("  drawn", "drawn", False),
    ("pixels written", "pixels", False), ("segments drawn", "segments", False),
    ("time: ops (s)", "interpret_seconds", True), ("time: fill/trace (s)", "fill_seconds", True),
    ("time: encode+write (s)", "write_seconds", True))


@record
class RenderStats(Record):
    """A run's statistics: ``frames`` are the frames rendered in this run, in frame order
    (frames kept from an earlier run, or rendered on a cluster, have none). Stage times are
    each frame's own: frames on worker threads overlap, so their sum may exceed the wall
    time."""

    frames: tuple[FrameStats, ...] = ()
    compile_seconds: float = 0.0
    wall_seconds: float = 0.0

    def total(self, name: str) -> float:
        """The sum over the frames of the ``FrameStats`` field or property ``name``."""
        return sum(getattr(f, name) for f in self.frames)

    def table(self) -> str:
        """The statistics as plain aligned text: totals, then per frame mean, min and max."""
        header = ("", "total", "mean", "min", "max")
        rows: list[tuple[str, ...]] = [header]
        for label, name, timed in ROWS:
            values = [getattr(f, name) for f in self.frames] or [0]
            cells = [sum(values), sum(values) / len(values), min(values), max(values)]
            rows.append((label, *(f"{v:.3f}" if timed else _count(v, k == 1)
                                  for k, v in enumerate(cells))))
        widths = [max(len(row[c]) for row in rows) for c in range(len(header))]
        lines = [f"render statistics: {len(self.frames)} frame"
                 f"{'s' * (len(self.frames) != 1)} rendered"]
        for row in rows:
            lines.append("  ".join([row[0].ljust(widths[0]),
                                    *(cell.rjust(w) for cell, w in zip(row[1:], widths[1:],
                                                                       strict=True))]))
        lines.append(f"compile: {self.compile_seconds:.3f} s   "
                     f"wall (whole run): {self.wall_seconds:.3f} s")
        return "\n".join(lines)


def _count(value: float, mean: bool) -> str:
    return f"{value:,.1f}" if mean else f"{int(value):,}"

