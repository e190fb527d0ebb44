"""Build-up: a frame drawn command by command, one picture per drawing command.

Input: a compiled ``Program``, the ``RenderSettings`` and ``Assets`` of its render, the frame
to build (of an animation; 0 for a still) and the script's text (for the captions).
Knows: that a program's ops are in source order, so the scene as it stands after a command is
the program cut after that command's op (the scene-wide settings stay the whole script's);
that a frame with ``shading raytrace`` anywhere is traced whole (MDL.md), so each cut of such a
frame is traced too; what a caption says: ``step 3 of 12 · line 7: sphere red 250 250 0 100``.
Output: the captioned pictures (``build_up``); the program as it stands after line N
(``until_line``, the playground's slider).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from moviola import engine
from moviola.assets import Assets
from moviola.program import ops
from moviola.render.lettering import captioned
from moviola.render.views import DRAWING, command_of
from moviola.renderers import ray_traced
from moviola.settings import RenderSettings
from moviola.teach.excerpts import excerpts


def drawing_steps(program: ops.Program) -> list[int]:
    """The indices in ``program.ops`` of the ops that draw."""
    return [k for k, op in enumerate(program.ops) if isinstance(op, DRAWING)]


def cut(program: ops.Program, stop: int) -> ops.Program:
    """``program`` with only its first ``stop`` ops, drawn by the renderer the whole program
    is drawn by."""
    kept = program.ops[:stop]
    if ray_traced(program) and not ray_traced(replace(program, ops=kept)):
        kept = (*kept, ops.SetShading("raytrace"))  # after every shape: it only picks the tracer
    return replace(program, ops=kept)


def until_line(program: ops.Program, line: int) -> ops.Program:
    """``program`` as it stands after source line ``line``: the ops of lines up to it."""
    stop = len(program.ops)
    if program.source is not None:
        line_at = program.source.line
        stop = next((k for k, op in enumerate(program.ops)
                     if op.span is not None and line_at(op.span) > line), stop)
    return cut(program, stop)


def caption(program: ops.Program, step: int, total: int, index: int,
            texts: dict[int, str]) -> str:
    """``step 3 of 12 · line 7: sphere red 250 250 0 100`` for the op ``index``."""
    op = program.ops[index]
    span = program.where(op)
    where = f"line {span.line}: " if span is not None else ""
    return f"step {step} of {total} · {where}{texts.get(index) or command_of(op)}"


def build_up(program: ops.Program, settings: RenderSettings, assets: Assets, frame: int = 0,
             source: str | None = None) -> Iterator[np.ndarray]:
    """The frame ``frame`` after each drawing command in turn, each captioned."""
    steps = drawing_steps(program)
    texts = excerpts(source, program) if source is not None else {}
    knobs = program.knobs.at(frame)
    for step, index in enumerate(steps, 1):
        image = engine.draw(cut(program, index + 1), frame, knobs, settings, assets).image
        yield captioned(image, caption(program, step, len(steps), index, texts))
