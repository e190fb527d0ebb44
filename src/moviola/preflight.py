"""The checks before a render draws anything: what only the engine's side can check.

Input: a compiled ``Program`` and the ``RenderSettings`` it will be rendered with.
Knows: the canvas and memory limits (a pixel's --aa samples counted in both), how many frames
a render holds at once (``engine``'s workers and the writer's formats), where the outputs go
(``output``) and what confines them (``files``), that mesh and image files must load (an
image within the pixel limit), that MP4 and a cluster need their extras.
Output: the loaded ``Assets``, or ``CompileError`` with every problem pointing at the
script; the warnings about parts of them left out (``asset_notes``: an OBJ's missing
material library); for the CLI, the missing-extra diagnostic alone (a set-up problem,
exit 2).
"""

from __future__ import annotations

import contextlib
import importlib.util
from pathlib import Path

from moviola import assets
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span
from moviola.errors import MissingExtra
from moviola.mesh_cache import MeshCache
from moviola.output import files, paths
from moviola.program import ops
from moviola.settings import RenderSettings


def _wants_mp4(program: ops.Program, settings: RenderSettings) -> bool:
    return program.animated and settings.write_files and settings.format == "mp4"


def _escapes(program: ops.Program, settings: RenderSettings) -> list[Diagnostic]:
    """The output paths that would leave the output folder through a symbolic link, or
    replace a link (the compiler refused ``..`` and absolute paths already)."""
    wanted: list[tuple[Path, Span | None]] = []
    for op in program.ops:
        if isinstance(op, ops.Save):
            rel = paths.numbered(op.path, 0, program.frames) if program.animated else op.path
            wanted.append((settings.output_dir / rel, program.where(op)))
    if paths.still_name(program, settings.output_name):
        wanted.append((settings.output_dir / settings.output_name, None))  # type: ignore[operator]
    if program.animated:
        wanted.append((paths.frame_path(program, settings, 0), None))
        animation = paths.animation_path(program, settings)
        if animation is not None:
            wanted.append((animation, None))
    out = []
    for path, span in wanted:
        try:
            files.confined(settings.output_dir, path)
        except files.EscapeError as exc:
            out.append(Diagnostic(Severity.ERROR, str(exc), span,
                                  "--allow-anywhere lifts this"))
        except OSError as exc:  # a name the system refuses (too long, a loop of links)
            out.append(Diagnostic(Severity.ERROR, f"cannot write '{path}': "
                                  f"{exc.strerror or exc}", span))
    return out


def _frame_collisions(program: ops.Program, settings: RenderSettings) -> list[Diagnostic]:
    """The ``save`` commands of an animation whose numbered files are frame files (``save
    anim/a.png`` with ``basename a`` writes ``anim/a000.png``, the frame file, which the
    frame would then overwrite)."""
    if not program.animated:
        return []
    frame_files = {paths.frame_rel(program, i, settings.output_name)
                   for i in range(program.frames)}
    out = []
    for op in program.ops:
        if not isinstance(op, ops.Save):
            continue
        hit = next((i for i in range(program.frames)
                    if paths.numbered(op.path, i, program.frames) in frame_files), None)
        if hit is not None:
            name = paths.numbered(op.path, hit, program.frames)
            out.append(Diagnostic(
                Severity.ERROR, f"save {op.path} writes {name}, which is a frame file of the "
                "animation: the frame would overwrite it", program.where(op),
                "save to another name or folder (the frames are anim/NAME000.png …, NAME "
                "from basename, or the files of -o's pattern)"))
    return out


def frames_held(program: ops.Program, settings: RenderSettings) -> int:
    """How many frames a render holds in memory at once, at most: every frame when there
    are no files to read them back from or Pillow writes the animation (APNG, WebP); else
    the runs under way on the workers and the writer's jobs (the GIF encoder keeps what
    it holds within the limit by itself)."""
    count = len(settings.frames_of(program))
    if not settings.write_files or settings.format in ("apng", "webp"):
        return program.frames if settings.write_files else count
    workers = settings.workers_for(count)
    return min(count, 10 * workers + 4)


# Bytes a render's canvas holds per sample: colour (3) and z-buffer (8); the rasterizer's
# --aa draws every sample, then averages them into a canvas of the picture's size.
CANVAS_BYTES = 3 + 8


def render_bytes(program: ops.Program, settings: RenderSettings) -> int:
    """The memory one frame's render holds at once: its canvas, and with the rasterizer's
    --aa the canvas of every sample (the ray tracer takes its samples one ray at a time)."""
    from moviola.renderers import ray_traced

    width, height = settings.canvas(program)
    fine = settings.aa ** 2 if settings.aa > 1 and not ray_traced(program) else 0
    return width * height * (1 + fine) * CANVAS_BYTES


def _size_and_memory(program: ops.Program, settings: RenderSettings) -> list[Diagnostic]:
    """The canvas within ``max_pixels`` (each pixel's --aa samples counted), and what the
    render holds at once within ``max_animation_gib``: the frames held, and the canvas of
    each render under way."""
    width, height = settings.canvas(program)
    aa, limits = settings.aa, settings.limits
    samples = width * height * aa * aa
    if samples > limits.max_pixels:
        what = f"canvas {width}x{height}" + (
            f" at {aa}x{aa} samples a pixel ({samples} samples)" if aa > 1 else "")
        return [Diagnostic(Severity.ERROR, f"{what} is larger than the limit of "
                           f"{limits.max_pixels} pixels", hint="lower --size or --aa, or raise "
                           "the limit with --max-pixels" if aa > 1 else
                           "raise it with --max-pixels")]
    held = frames_held(program, settings)
    renders = settings.workers_for(len(settings.frames_of(program)))
    gib = (held * width * height * 3 + renders * render_bytes(program, settings)) / 2**30
    if gib <= limits.max_animation_gib:
        return []
    if program.animated:
        what = f"{held} frames of {width}x{height} held at once"
        hint = ("render fewer frames or a smaller canvas (or with fewer workers, or to "
                "files: GIF, MP4 or frames), or raise it with --max-animation-gib")
    else:
        what = f"a {width}x{height} still" + (f" at {aa}x{aa} samples" if aa > 1 else "")
        hint = "lower --size or --aa, or raise it with --max-animation-gib"
    return [Diagnostic(Severity.ERROR, f"{what} need{'s' * (not program.animated)} "
                       f"{gib:.1f} GiB of memory, more than the limit of "
                       f"{limits.max_animation_gib:g} GiB", hint=hint)]


def missing_extra(program: ops.Program, settings: RenderSettings,
                  cluster: object | None = None) -> Diagnostic | None:
    """The error for a render whose optional packages are not installed (MP4 output, an
    animation on a cluster): a problem of the set-up, not of the script (the CLI exits 2
    for it, not 65)."""
    needs = []
    if _wants_mp4(program, settings):
        needs.append(("MP4 output", "mp4", "imageio_ffmpeg", "; or choose --format gif"))
    if cluster is not None and program.animated and settings.write_files:
        needs.append(("--cluster", "cluster", "distributed", ""))
    for what, extra, module, other in needs:
        if importlib.util.find_spec(module) is None:
            problem = MissingExtra(what, extra, module.replace("_", "-"))
            return Diagnostic(Severity.ERROR, problem.problem, hint=problem.hint + other)
    return None


def check(program: ops.Program, settings: RenderSettings,
          mesh_cache: MeshCache | None = None) -> assets.Assets:
    """Check what only the engine can check before anything is drawn: mesh and image files
    load (large mesh files through ``mesh_cache``, if given), the canvas size override and
    the animation's memory are within limits. Returns the files the program draws from,
    loaded; raises ``CompileError`` pointing at the script."""
    diags: list[Diagnostic] = [*_size_and_memory(program, settings)]
    if program.animated and settings.frame_range is not None and not settings.frames_of(program):
        start = settings.frame_range[0]
        diags.append(Diagnostic(Severity.ERROR, f"the frames asked for start at {start}, after "
                                f"the animation's last frame ({program.frames - 1})"))
    loaded = _load(program, settings, diags, mesh_cache)
    if settings.write_files:
        diags.extend(_frame_collisions(program, settings))
    if settings.write_files and not settings.allow_anywhere:
        diags.extend(_escapes(program, settings))
    extra = missing_extra(program, settings)
    if extra is not None:
        diags.append(extra)
    if diags:
        sources = {}
        if program.source_path is not None:
            with contextlib.suppress(OSError):
                sources[program.source_path] = Path(program.source_path).read_text(
                    encoding="utf-8", errors="replace")
        raise CompileError(diags, sources)
    return loaded


def _load(program: ops.Program, settings: RenderSettings, diags: list[Diagnostic],
          mesh_cache: MeshCache | None) -> assets.Assets:
    """The files the program draws from; a diagnostic at each ``mesh`` or ``texture`` whose
    file fails."""
    from moviola.geometry.meshes import MeshError
    from moviola.geometry.textures import TextureError

    limits = settings.limits
    loader = assets.Loader(limits.max_mesh_triangles, limits.max_pixels,
                           None if settings.allow_anywhere else program.read_from, mesh_cache)
    loaded: dict[str, assets.Asset] = {}
    for op in program.ops:
        if isinstance(op, ops.Mesh | ops.Texture) and op.path not in loaded:
            try:
                loaded[op.path] = (loader.mesh(op.path) if isinstance(op, ops.Mesh)
                                   else loader.texture(op.path))
            except (MeshError, TextureError) as exc:
                diags.append(Diagnostic(Severity.ERROR, str(exc), program.where(op)))
    return loaded


def asset_notes(program: ops.Program, loaded: assets.Assets) -> list[Diagnostic]:
    """A warning at the first ``mesh`` of each file for each part of it that is not drawn
    (a material library or image missing, refused or broken)."""
    out: list[Diagnostic] = []
    seen: set[str] = set()
    for op in program.ops:
        if isinstance(op, ops.Mesh) and op.path in loaded and op.path not in seen:
            seen.add(op.path)
            out.extend(Diagnostic(Severity.WARNING, note, program.where(op))
                       for note in loaded[op.path].notes)
    return out
