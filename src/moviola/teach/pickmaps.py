"""Pick maps: everything a page needs to say what drew any pixel of a frame, as it points.

Input: a compiled ``Program``, the ``RenderSettings`` and ``Assets`` of its render, a frame
number, the script's text.
Knows: that a page picks as the pointer moves, so it is given the whole frame's answers at
once rather than asking per pixel: three pictures of the frame, lossless PNG, and a table.
``ids``: each pixel's command id in RGB (``views.encode_ids``; 0 nothing), from the frame
drawn for picking (``picking.draw_for_picking``); ``depth``: its z-buffer value quantised to
16 bits over the frame's drawn range (``depth_range``: the values of 0 and 65535), red the
high byte, green the low; ``normals``: the normals view of the frame (the normal each pixel
was shaded with, to 1/127.5). The table gives, per id, the command, its line and column, its
text, the coordinate system in force and its matrix, the shading mode.
Output: a JSON-ready ``dict`` (the pictures as base64 PNG).
"""

from __future__ import annotations

import base64
from dataclasses import replace
from typing import Any

import numpy as np

from moviola import engine
from moviola.assets import Assets
from moviola.output.images import encode_png
from moviola.program import ops
from moviola.render import views
from moviola.settings import RenderSettings
from moviola.teach.picking import draw_for_picking

DEPTH_LEVELS = 65535


def _png(image: np.ndarray) -> str:
    return base64.b64encode(encode_png(image)).decode("ascii")


def _depth(zbuf: np.ndarray, drawn: np.ndarray) -> tuple[np.ndarray, list[float]]:
    """The drawn depths as ``(H, W, 3) uint8`` (16 bits in red and green) and their range."""
    out = np.zeros((*zbuf.shape, 3), dtype=np.uint8)
    if not drawn.any():
        return out, [0.0, 0.0]
    lo, hi = float(zbuf[drawn].min()), float(zbuf[drawn].max())
    share = (zbuf[drawn] - lo) / (hi - lo) if hi > lo else np.zeros(int(drawn.sum()))
    q = np.rint(share * DEPTH_LEVELS).astype(np.int64)
    out[drawn, 0], out[drawn, 1] = q >> 8, q & 255
    return out, [lo, hi]


def pick_maps(program: ops.Program, index: int, settings: RenderSettings, assets: Assets,
              source: str) -> dict[str, Any]:
    """The maps and table of frame ``index`` (see the module docstring)."""
    frame = draw_for_picking(program, index, replace(settings, view="lines"), assets, source)
    normals = engine.render_frame(program, index, replace(settings, view="normals"), assets)
    drawn = frame.ids > 0
    depth, depth_range = _depth(frame.zbuf, drawn)
    table = []
    for k, op in enumerate(frame.drawing, 1):
        drawn_as, span = frame.drawn[k], program.where(op)
        table.append({"command": views.command_of(op),
                      "line": span.line if span else None,
                      "column": span.col if span else None,
                      "text": frame.texts.get(k), "coords": drawn_as.coords,
                      "matrix": drawn_as.matrix.tolist(), "shading": drawn_as.shading,
                      "normal": drawn_as.mesh is not None})
    height, width = frame.ids.shape
    return {"frame": index, "width": width, "height": height,
            "ids": _png(views.encode_ids(frame.ids)), "depth": _png(depth),
            "normals": _png(normals.image), "depth_range": depth_range, "commands": table}
