"""Renders of ``moviola serve``, as they run inside a render process (``serve`` is its body).

Input: ``Job``s over a pipe (the page's script, its folder, the models folder, the limits,
what to make, the file name a large output gets).
Knows: how a render is fenced in: the process's address space is capped (``RLIMIT_AS``; the
server kills it past the time limit); for each job the current folder is the page's own, and
the compiler looks meshes up only there and in the models folder (``Places`` refuses anything
that resolves elsewhere); every message names those folders as the page knows them,
"uploads/" and "models/", never by their paths on the server, and gives advice a page can
take (no command-line flag); nothing is written to disk but
a large result and a download, in the page's folder under the name the server chose.
Diagnostics become plain dictionaries with 1-based line/column spans for the editor's
underlines.
Output: a ``dict`` sent back over a pipe, its frames at most ``inline_bytes``: for
a preview, the page's result message as JSON text (``diagnostics``, the knob values of each
frame, and every frame as base64 PNG, or, past ``inline_bytes``, each frame's size and the
``file`` holding them one after the other); for a download, ``diagnostics`` and its ``file``;
for a picture (the page's first, drawn by the server into its HTML), the first frame's PNG;
for a pick map, its JSON text (``moviola.teach.pickmaps``). A preview or a pick map may be of
a pipeline view (``view``) and of the script as it stands after a line (``until_line``); a
preview says which lines draw (``drawing_lines``, the build-up slider's ticks).
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import re
import resource
import signal
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np

from moviola.diagnostics import CompileError, Diagnostic, Severity
from moviola.output import files
from moviola.program.ops import DRAWING, Program
from moviola.serve.limits import ServeLimits

SCRIPT_NAME = "page.mdl"  # the name diagnostics carry (the script never touches the disk)
SMALLER = "use fewer frames, a smaller canvas or fewer shapes"
Names = tuple[tuple[str, str], ...]  # (a folder on the server, the page's name for it)


@dataclass(frozen=True)
class Job:
    kind: str  # "preview", "picture", "pickmap", "gif" or "mp4"
    source: str
    page_dir: Path
    models_dir: Path | None
    limits: ServeLimits
    file: str = ""  # the name in page_dir a large preview or a download is written to
    view: str | None = None  # a pipeline view (settings.VIEWS) instead of the picture
    until_line: int | None = None  # the script as it stands after this line
    frame: int = 0  # a pick map's frame


def _drawing_lines(program: Program) -> list[int]:
    """The lines of the script that hold a drawing command, for the editor's gutter."""
    spans = (program.where(op) for op in program.ops if isinstance(op, DRAWING))
    return sorted({span.line for span in spans if span is not None})


def diagnostic_json(diag: Diagnostic, names: Names = ()) -> dict[str, Any]:
    """A diagnostic as the page shows it: 1-based line and column, end column exclusive;
    folders named as the page knows them (``names``)."""
    hint = None if diag.hint is None else as_the_page_knows(diag.hint, names) or None
    out: dict[str, Any] = {"severity": diag.severity.value,
                           "message": as_the_page_knows(diag.message, names), "hint": hint}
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
        conn.send(run_safely(job))


def reply(job: Job, result: dict[str, Any]) -> dict[str, Any]:
    """What goes back to the server: a preview as the JSON text of the page's message (made
    here, in the render process, so that the server's event loop only prefixes it), its
    frames in base64 or, past ``inline_bytes``, in a file of the page's folder for the page
    to fetch; a download or a picture as it is."""
    if job.kind == "pickmap":
        text = json.dumps(result)
        if len(text) > job.limits.max_result_bytes:
            return error(f"this picture's pick maps are {len(text) / 2**20:.0f} MiB, more than "
                         f"a page may hold; point at a smaller one", SMALLER)
        return {"ok": result["ok"], "json": text}
    if job.kind != "preview":
        return result
    pngs: list[bytes] = result.pop("frames", [])
    size = sum(len(png) for png in pngs)
    if size > job.limits.max_result_bytes:
        result = error(f"the pictures of this animation are {size / 2**20:.0f} MiB of PNG, "
                       f"more than the {job.limits.max_result_bytes / 2**20:.0f} MiB a page "
                       "may hold", SMALLER)
    elif size > job.limits.inline_bytes:
        with files.atomic_open(job.page_dir / job.file, mode=0o600, root=job.page_dir) as out:
            for png in pngs:
                out.write(png)
        result["frame_bytes"] = [len(png) for png in pngs]
        return {"ok": True, "file": job.file, "json": json.dumps(result)}
    frames = [base64.b64encode(png).decode("ascii") for png in pngs]
    return {"ok": result["ok"], "json": json.dumps({**result, "frames": frames})}


def run_safely(job: Job) -> dict[str, Any]:
    """``run`` and its ``reply``, with every failure turned into an error result for the
    page."""
    try:
        os.chdir(job.page_dir)
        return reply(job, run(job))
    except MemoryError:
        return reply(job, error(f"the render needs more memory than the "
                                f"{job.limits.memory_mib} MiB a page may use", SMALLER))
    except Exception as exc:  # a bug in Moviola (or a full disk): said, never a traceback
        return reply(job, error(as_the_page_knows(f"internal error: {type(exc).__name__}: "
                                                  f"{exc}", folder_names(job))))
    finally:
        with contextlib.suppress(OSError):
            os.chdir("/")


def run(job: Job) -> dict[str, Any]:
    """Compile and render ``job.source``; a result dictionary (see the module docstring)."""
    from moviola import engine, preflight
    from moviola.compiler import compile_source
    from moviola.geometry.meshes import MeshError
    from moviola.settings import RenderSettings
    from moviola.teach.pickmaps import pick_maps
    from moviola.teach.steps import until_line

    limits = job.limits.render_limits()
    models = (job.models_dir,) if job.models_dir is not None else ()
    names = folder_names(job)
    settings = RenderSettings(output_dir=job.page_dir, steps=job.limits.steps, workers=1,
                              write_files=False, quiet=True, limits=limits, view=job.view)
    try:
        whole = compile_source(
            job.source, SCRIPT_NAME, script_dir=job.page_dir, cwd=job.page_dir,
            mesh_path=models, max_frames=limits.max_frames, max_pixels=limits.max_pixels)
        program = whole if job.until_line is None else until_line(whole, job.until_line)
        assets = preflight.check(program, settings)
        if job.kind == "pickmap":
            return {"ok": True, **pick_maps(program, min(job.frame, program.frames - 1),
                                            settings, assets, job.source)}
        order = [0] if job.kind == "picture" else None
        images = [frame.image.copy()
                  for frame in engine.frames(program, settings, assets, order=order)]
    except CompileError as err:
        return {"ok": False, "diagnostics": [diagnostic_json(d, names) for d in err.diagnostics]}
    except (MeshError, ValueError, OSError) as exc:  # a mesh file that does not load
        return error(as_the_page_knows(str(exc), names))
    warnings = [diagnostic_json(d, names)
                for d in (*program.warnings, *preflight.asset_notes(program, assets))]
    if job.kind == "preview":
        return {**_preview(program, images, warnings, settings.fps),
                "drawing_lines": _drawing_lines(whole)}
    if job.kind == "picture":
        from moviola.output.images import encode_png

        return {"ok": True, "diagnostics": warnings, "png": encode_png(images[0])}
    _animation(job, images, settings.fps)
    return {"ok": True, "diagnostics": warnings, "file": job.file}


def folder_names(job: Job) -> Names:
    """The server's folders a render reads, as written and resolved, with the names the page
    knows them by: its own folder is its uploads, the models folder is the models."""
    folders = [(job.page_dir, "uploads")]
    if job.models_dir is not None:
        folders.append((job.models_dir, "models"))
    names = {str(path): name for folder, name in folders
             for path in (folder, folder.resolve())}
    return tuple(sorted(names.items(), key=lambda pair: -len(pair[0])))  # the longest first


def as_the_page_knows(text: str, names: Names) -> str:
    """``text`` with every server folder of ``names`` replaced by the page's name for it, and
    its advice in the page's terms (``for_a_page``)."""
    for folder, name in names:
        text = text.replace(f"{folder}/", f"{name}/").replace(folder, name)
    return for_a_page(text)


# The command line's advice, as a page's user can take it: a page has no flags (its limits
# are the server's), reads its uploads and the models folder, and writes only in its folder.
_FOR_A_PAGE = tuple((re.compile(pattern), said) for pattern, said in (
    (r"scripts read files from their own folder, the current folder and --mesh-path folders",
     "a page's scripts read files from its uploads and the models folder"),
    (r"output paths are relative to the output folder \(-o\) and stay inside it",
     "a page's outputs stay inside the page"),
    (r"\s*\(--allow-anywhere lifts this\)|(?:;\s*)?--allow-anywhere lifts this", ""),
    (r"lower --size or --aa", "use a smaller screen"),
    (r"\s*\(or with fewer workers[^()]*\)", ""),
    (r"\(raise it with --[a-z-]+\)", "(the server's limit for a page)"),
    (r"(?:,? or |^)raise (?:it|the limit) with --[a-z-]+", "; the server sets this limit"),
))
_FLAG = re.compile(r"(?:^|(?<=[\s(]))--?[a-z]")


def for_a_page(text: str) -> str:
    """``text`` with the command line's advice (its flags) put in the page's terms; advice
    left with a flag no page can give is dropped."""
    for pattern, said in _FOR_A_PAGE:
        text = pattern.sub(said, text)
    text = text.removeprefix("; ")
    if not _FLAG.search(text):
        return text
    return ";".join(part for part in text.split(";") if not _FLAG.search(part)).strip()


def _preview(program: Program, images: list[np.ndarray], warnings: list[dict[str, Any]],
             fps: float) -> dict[str, Any]:
    from moviola.output.images import encode_png

    height, width, _ = images[0].shape
    return {"ok": True, "diagnostics": warnings, "width": width, "height": height,
            "fps": fps, "animated": program.animated,
            "knobs": {"names": list(program.knobs.names),
                      "values": program.knobs.values.tolist()},
            "frames": [encode_png(image) for image in images]}


def _animation(job: Job, images: list[np.ndarray], fps: float) -> None:
    """The download, written to ``job.file`` in the page's folder."""
    from moviola.output.images import encode_animation, write_mp4

    path = job.page_dir / job.file
    if job.kind == "gif":
        files.write_atomic(path, encode_animation(images, "gif", fps), mode=0o600,
                           root=job.page_dir)
    else:
        write_mp4(images, path, fps, root=job.page_dir)
