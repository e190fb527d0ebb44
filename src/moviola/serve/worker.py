"""Renders of ``moviola serve``, as they run inside a render process (``serve`` is its body).

Input: ``Job``s over a pipe (the page's script, its folder, the models folder, the limits,
what to make).
Knows: how a render is fenced in: the process's address space is capped (``RLIMIT_AS``; the
server kills it past the time limit); for each job the current folder is the page's own, and
the compiler looks meshes up only there and in the models folder (``Places`` refuses anything
that resolves elsewhere); nothing is written to disk but an MP4 download, inside the page's
folder (ffmpeg writes a file). Diagnostics
become plain dictionaries with 1-based line/column spans for the editor's underlines.
Output: a ``dict`` sent back over a pipe: for a preview, the page's result message as JSON
text (``diagnostics``, every frame as base64 PNG, the knob values of each frame); for a
download, ``diagnostics`` and the file's bytes.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import resource
import signal
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np

from moviola.diagnostics import CompileError, Diagnostic, Severity
from moviola.program.ops import Program
from moviola.serve.limits import ServeLimits

SCRIPT_NAME = "page.mdl"  # the name diagnostics carry (the script never touches the disk)


@dataclass(frozen=True)
class Job:
    kind: str  # "preview", "gif" or "mp4"
    source: str
    page_dir: Path
    models_dir: Path | None
    limits: ServeLimits


def diagnostic_json(diag: Diagnostic) -> dict[str, Any]:
    """A diagnostic as the page shows it: 1-based line and column, end column exclusive."""
    out: dict[str, Any] = {"severity": diag.severity.value, "message": diag.message,
                           "hint": diag.hint}
    if diag.span is not None:
        out.update(line=diag.span.line, col=diag.span.col,
                   end_line=diag.span.end_line or diag.span.line,
                   end_col=diag.span.end_col or diag.span.col + 1)
    return out


def error(message: str, hint: str | None = None) -> dict[str, Any]:
    """A result that is one error without a place in the script."""
    return {"ok": False, "diagnostics": [diagnostic_json(Diagnostic(Severity.ERROR, message,
                                                                    hint=hint))]}


def fence(limits: ServeLimits) -> None:
    """Cap this process's address space (the kernel enforces it: an allocation past it fails
    with ``MemoryError``). Time is the server's to enforce: it kills a render that runs past
    ``render_seconds`` (``RLIMIT_CPU`` would count every job the process ever ran)."""
    memory = limits.memory_mib * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))


def serve(conn: Connection, limits: ServeLimits) -> None:
    """A render process's body: fence it, then run each job it is sent until the pipe
    closes (the server killed or dropped it). Ctrl-C reaches the whole process group: only
    the server acts on it (it kills these processes as it stops)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    fence(limits)
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        conn.send(reply(job, run_safely(job)))


def reply(job: Job, result: dict[str, Any]) -> dict[str, Any]:
    """What goes back to the server: a preview as the JSON text of the page's message, its
    frames in base64 (encoded here, in the render process, so that the server's event loop
    only prefixes it: a long animation is tens of megabytes); a download as it is."""
    if job.kind != "preview":
        return result
    frames = [base64.b64encode(f).decode("ascii") for f in result.get("frames", [])]
    return {"ok": result["ok"], "json": json.dumps({**result, "frames": frames})}


def run_safely(job: Job) -> dict[str, Any]:
    """``run``, with every failure turned into an error result for the page."""

    try:
        os.chdir(job.page_dir)
        return run(job)
    except MemoryError:
        return error(f"the render needs more memory than the {job.limits.memory_mib} MiB a "
                     "page may use", "use fewer frames, a smaller canvas or fewer shapes")
    except Exception as exc:  # a bug in Moviola: reported to the page, never a traceback
        return error(f"internal error: {type(exc).__name__}: {exc}")
    finally:
        with contextlib.suppress(OSError):
            os.chdir("/")


def run(job: Job) -> dict[str, Any]:
    """Compile and render ``job.source``; a result dictionary (see the module docstring)."""
    from moviola import engine, preflight
    from moviola.compiler import compile_source
    from moviola.geometry.meshes import MeshError
    from moviola.settings import RenderSettings

    limits = job.limits.render_limits()
    settings = RenderSettings(output_dir=job.page_dir, steps=job.limits.steps, workers=1,
                              write_files=False, quiet=True, limits=limits)
    try:
        program = compile_source(
            job.source, SCRIPT_NAME, script_dir=job.page_dir, cwd=job.page_dir,
            mesh_path=(job.models_dir,) if job.models_dir is not None else (),
            max_frames=limits.max_frames, max_pixels=limits.max_pixels)
        assets = preflight.check(program, settings)
        images = [frame.image.copy() for frame in engine.frames(program, settings, assets)]
    except CompileError as err:
        return {"ok": False, "diagnostics": [diagnostic_json(d) for d in err.diagnostics]}
    except (MeshError, ValueError, OSError) as exc:  # a mesh file that does not load
        return error(str(exc))
    warnings = [diagnostic_json(d) for d in program.warnings]
    if job.kind == "preview":
        return _preview(program, images, warnings, settings.fps)
    return {"ok": True, "diagnostics": warnings, "data": _animation(job, images, settings.fps)}


def _preview(program: Program, images: list[np.ndarray], warnings: list[dict[str, Any]],
             fps: float) -> dict[str, Any]:
    from moviola.output.images import encode_png

    height, width, _ = images[0].shape
    return {"ok": True, "diagnostics": warnings, "width": width, "height": height,
            "fps": fps, "animated": program.animated,
            "knobs": {"names": list(program.knobs.names),
                      "values": program.knobs.values.tolist()},
            "frames": [encode_png(image) for image in images]}


def _animation(job: Job, images: list[np.ndarray], fps: float) -> bytes:
    from moviola.output.images import encode_animation, write_mp4

    if job.kind == "gif":
        return encode_animation(images, "gif", fps)
    path = write_mp4(images, job.page_dir / "download.mp4", fps, root=job.page_dir)
    try:
        return path.read_bytes()
    finally:
        path.unlink()
