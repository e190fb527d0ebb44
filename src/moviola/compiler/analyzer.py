"""Semantic analysis: the commands of a script → Program (operations, every default filled in).

Input: the commands, one at a time in script order (``feed``: the parser hands each over as it
is read, so the syntax tree never stands whole), the script's folder and the current folder
(for mesh files), limits.
Knows: MDL's meaning — names resolve through the symbol table (an undefined one is a warning
and its default: the default material, the stack top), defaults (material, lights, ambient,
focal length, save extension — a PNG for ``save face.mdl`` —, basename), where mesh files are
looked up, order rules (pop on the last matrix, screen after drawing) and limits (frames,
pixels).
What a command cannot know when it comes (a material defined further down, a ``finish`` or an
``ident`` anywhere) is settled once the last has come (``result``).
Output: ``Program``; or ``CompileError`` carrying every error (and warning) at once.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from moviola import settings
from moviola.compiler import finishes, forms, light_forms, nodes
from moviola.compiler.commands import MODES, TABLE
from moviola.compiler.knobs import KnobCommand, knob_table
from moviola.compiler.places import Places, names_folder, unwritable
from moviola.compiler.symbols import Definition, SymbolTable
from moviola.diagnostics import (
    CompileError,
    Diagnostic,
    Severity,
    closest,
    short,
)
from moviola.geometry.solids import SOLIDS
from moviola.program import ops
from moviola.source_map import Pos, SourceMap


@dataclass
class _Scene:
    """Scene-wide settings gathered while walking; they become Program fields."""

    width: int = settings.DEFAULT_WIDTH
    height: int = settings.DEFAULT_HEIGHT
    frames: int | None = None
    basename: str | None = None
    ambient: ops.Vec3 = ops.DEFAULT_AMBIENT
    eye_aim: tuple[ops.Vec3, ops.Vec3] | None = None
    focal: tuple[float, Pos] | None = None
    lights: list[ops.Light] = field(default_factory=list)
    rayfiles: bool = False


class Analyzer:
    """One analysis of one script (never reused): ``feed`` each command, then ``result``."""

    def __init__(self, places: Places, source: SourceMap) -> None:
        self.places, self.source = places, source
        self.symbols = SymbolTable(source)
        self.diagnostics: list[Diagnostic] = []
        self.ops: list[ops.Op] = []
        self.scene = _Scene()
        self.knob_cmds: list[KnobCommand] = []
        self.depth = 1
        self.first_drawing: Pos | None = None
        self.index = 0
        # Settled by ``result``: the operations whose material is defined below them (their
        # index, the name); ``early``: the name of the one being made, if so.
        self.later: list[tuple[int, str]] = []
        self.early: str | None = None
        self.finishes: list[nodes.Finish] = []
        self.first_use: nodes.Ident | nodes.Apply | None = None  # compiler/forms.py
        self.first_frames: nodes.Frames | None = None
        self.pop_errors: list[Diagnostic] = []  # a one-matrix script has no stack to pop

    # -- reporting -----------------------------------------------------------------------------
    def error(self, message: str, at: Pos | None, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, self.source.maybe_span(at),
                                           hint))

    def warn(self, message: str, at: Pos | None, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message,
                                           self.source.maybe_span(at), hint))

    def refused(self, problem: Diagnostic | None) -> bool:
        """Whether there is a problem (an error, reported)."""
        if problem is not None:
            self.diagnostics.append(problem)
        return problem is not None

    def integer(self, value: float, what: str, span: Pos) -> int | None:
        if not value.is_integer():
            self.error(f"{what} must be an integer, got {value:g}", span)
            return None
        return int(value)

    # -- the walk ------------------------------------------------------------------------------
    def feed(self, cmd: nodes.Command) -> None:
        """One command, after those before it."""
        self.early = None
        _HANDLERS[type(cmd)](self, cmd)
        self.index += 1

    def result(self) -> ops.Program:
        """The program, once every command is fed."""
        if self.finishes:
            changed, diags = finishes.finished(self.symbols.materials, self.finishes,
                                               self.source)
            self.diagnostics += diags
            self._rematerial(lambda m: changed.get(id(m)), range(len(self.ops)))
            for c in self.finishes:
                if c.name.text not in self.symbols.materials:
                    self.warn(f"finish names undefined constants '{c.name.text}'; it has no "
                              "effect", c.name.span, _near(c.name.text, self.symbols.materials))
        found, warnings = self.symbols.settle()
        self.diagnostics += warnings
        for at, name in self.later:
            if name in found:
                op: Any = self.ops[at]
                self.ops[at] = dataclasses.replace(op, material=found[name])
        if self.first_use is not None:  # a pop there is skipped, on the last matrix too
            self.diagnostics = [d for d in self.diagnostics if d not in self.pop_errors]
            self.diagnostics += [forms.no_stack("pop", d.span, self.first_use, self.source)
                                 for d in self.pop_errors]
            self.ops, warnings = forms.one_matrix(self.ops, self.first_use, self.source)
            self.diagnostics += warnings
        return self.finish()

    def _rematerial(self, new: Callable[[ops.Material], ops.Material | None],
                    where: Iterable[int]) -> None:
        """The operations at ``where`` with the material ``new`` gives for theirs (if any)."""
        for at in where:
            op: Any = self.ops[at]
            old = getattr(op, "material", None)
            replaced = None if old is None else new(old)
            if replaced is not None:
                self.ops[at] = dataclasses.replace(op, material=replaced)

    def finish(self) -> ops.Program:
        """The program from the scene, the operations and the knob commands."""
        scene = self.scene
        table, diags = knob_table(scene.frames, self.knob_cmds, self.symbols.knobs,
                                  self.first_frames is not None, self.source)
        self.diagnostics.extend(diags)
        basename = scene.basename
        if scene.frames is not None and basename is None:
            assert self.first_frames is not None
            self.warn("frames without basename: the frames are named 'frame'",
                      self.first_frames.span, "add 'basename NAME' to choose the name")
            basename = "frame"
        camera = None
        if scene.eye_aim is not None:
            eye, aim = scene.eye_aim
            focal = scene.focal[0] if scene.focal else math.dist(eye, aim)
            camera = ops.Camera(eye, aim, focal)
        elif scene.focal is not None:
            self.warn("focal has no effect without camera", scene.focal[1])
        ordered = sorted(self.diagnostics, key=lambda d: d.position)
        if any(d.is_error for d in ordered):
            raise CompileError(ordered)
        return ops.Program(
            ops=tuple(self.ops), width=scene.width, height=scene.height,
            frames=scene.frames or 1, basename=basename, knobs=table,
            lights=tuple(scene.lights) or (ops.DEFAULT_LIGHT,), ambient=scene.ambient,
            camera=camera, rayfiles=scene.rayfiles, source_path=None, warnings=tuple(ordered),
            legacy=self.first_use is not None, read_from=self.places.read_from(),
            source=self.source)

    # -- resolution helpers --------------------------------------------------------------------
    def material(self, name: nodes.Name | None) -> ops.Material:
        """The material a shape names; the default until ``result`` knows better, where
        it is defined below (``early``: ``drawing`` notes the operation)."""
        if name is None:
            return ops.DEFAULT_MATERIAL
        found = self.symbols.material(name)
        if found is None:
            self.early = name.text
            return ops.DEFAULT_MATERIAL
        return found

    def coords(self, name: nodes.Name | None) -> str | None:
        return None if name is None else self.symbols.coord_system(name)

    def knob(self, name: nodes.Name | None) -> str | None:
        return None if name is None else self.symbols.use_knob(name)

    def drawing(self, op: ops.Op, span: Pos) -> None:
        if self.first_drawing is None:
            self.first_drawing = span
        if self.early is not None:
            self.later.append((len(self.ops), self.early))
            self.early = None
        self.ops.append(op)

    def _constants(self, c: nodes.Constants) -> None:
        self.symbols.define_material(_material(c), Definition(self.index, c.name.span))

    def _knob_command(self, c: KnobCommand) -> None:
        self.knob_cmds.append(c)

    def _display(self, c: nodes.Display) -> None:
        self.ops.append(ops.Display(c.span))

    def _ident(self, c: nodes.Ident) -> None:
        self.first_use = self.first_use or c
        self.ops.append(ops.Ident(c.span))

    def _apply(self, c: nodes.Apply) -> None:
        self.first_use = self.first_use or c
        self.ops.append(ops.Apply(c.span))

    def _clear(self, c: nodes.Clear) -> None:
        self.ops.append(ops.Clear(c.span))

    # -- the coordinate stack ------------------------------------------------------------------
    def _push(self, c: nodes.Push) -> None:
        self.depth += 1
        self.ops.append(ops.Push(c.span))

    def _pop(self, c: nodes.Pop) -> None:
        if self.depth == 1:
            self.error("pop on the last matrix: the stack has nothing to pop", c.span,
                       "every pop needs a push above it")
            self.pop_errors.append(self.diagnostics[-1])
            return
        self.depth -= 1
        self.ops.append(ops.Pop(c.span))

    def _move(self, c: nodes.Move) -> None:
        self.ops.append(ops.Move(c.offset, self.knob(c.knob), c.span))

    def _scale(self, c: nodes.Scale) -> None:
        self.ops.append(ops.Scale(c.factors, self.knob(c.knob), c.span))

    def _rotate(self, c: nodes.Rotate) -> None:
        axis: ops.Axis = "x" if c.axis.text == "x" else "y" if c.axis.text == "y" else "z"
        self.ops.append(ops.Rotate(axis, c.degrees, self.knob(c.knob), c.span))

    def _save_coord_system(self, c: nodes.SaveCoordSystem) -> None:
        self.symbols.define_coord_system(c.name, self.index)
        self.ops.append(ops.SaveCoordSystem(c.name.text, c.span))

    # -- shapes --------------------------------------------------------------------------------
    def _shape(self, c: nodes.Shape) -> None:
        for note in SOLIDS[c.command].suspicious(c.numbers):
            self.warn(note, c.span)
        self.drawing(ops.Solid(c.command, self.material(c.material), c.numbers,
                               self.coords(c.coords), c.span), c.span)

    def _line(self, c: nodes.Line) -> None:
        material = None if c.material is None else self.material(c.material)
        self.drawing(ops.Line(c.start, c.end, self.coords(c.start_coords),
                              self.coords(c.end_coords), material, c.span), c.span)

    def _mesh(self, c: nodes.Mesh) -> None:
        material, coords = self.material(c.material), self.coords(c.coords)
        path, note = self.places.find_mesh(c.path, self.source.span(c.path_span))
        if note is not None:
            self.diagnostics.append(note)
        if path is not None:
            self.drawing(ops.Mesh(material, path, coords, c.span,
                                  file_materials=c.material is None), c.span)

    def _texture(self, c: nodes.Texture) -> None:
        path, note = self.places.find_image(c.path, self.source.span(c.path_span))
        if note is not None:
            self.diagnostics.append(note)
        n = c.corners
        corners = ((n[0], n[1], n[2]), (n[3], n[4], n[5]), (n[6], n[7], n[8]),
                   (n[9], n[10], n[11]))
        if path is not None:
            self.drawing(ops.Texture(path, corners, c.span), c.span)

    def _circle(self, c: nodes.Circle) -> None:
        self.drawing(ops.Circle(c.center, c.radius, c.span), c.span)

    def _hermite(self, c: nodes.Hermite) -> None:
        p0, p1, r0, r1 = _points(c.numbers)
        self.drawing(ops.Hermite(p0, p1, r0, r1, c.span), c.span)

    def _bezier(self, c: nodes.Bezier) -> None:
        p0, p1, p2, p3 = _points(c.numbers)
        self.drawing(ops.Bezier(p0, p1, p2, p3, c.span), c.span)

    def _qbezier(self, c: nodes.QBezier) -> None:
        p0, p1, p2 = _points(c.numbers)
        self.drawing(ops.QBezier(p0, p1, p2, c.span), c.span)

    # -- lighting ------------------------------------------------------------------------------
    def _colour_first(self, c: nodes.Light) -> bool:
        colour_first, warning = light_forms.reads_colour_first(
            c.name.text if c.name else None, c.numbers)
        if warning is not None:
            self.warn(warning[0], c.span, warning[1])
        return colour_first

    def _light(self, c: nodes.Light) -> None:
        n = c.numbers
        first, second = n[:3], n[3:]
        colour, direction = (first, second) if self._colour_first(c) else (second, first)
        unit = ops.unit_direction(direction)
        if unit is None:  # course engines ran such scripts: the light is dropped, not refused
            self.warn("light direction is (0, 0, 0), so the light shines nowhere; it is left out",
                      c.span, "give the light a direction, e.g. 0.5 0.75 1")
            return
        name = c.name.text if c.name else f"light{len(self.scene.lights) + 1}"
        light = ops.Light(name, unit, (colour[0], colour[1], colour[2]))
        replaced = self.symbols.define_light(light, Definition(self.index, c.span))
        if replaced is not None:
            self.diagnostics.append(replaced)
            self.scene.lights = [x for x in self.scene.lights if x.name != name]
        self.scene.lights.append(light)

    def _ambient(self, c: nodes.Ambient) -> None:
        self.scene.ambient = c.color

    def _shading(self, c: nodes.Shading) -> None:
        if c.mode == "goroud":
            self.warn("'goroud' is an old spelling of 'gouraud'", c.span, "write shading gouraud")
        self.ops.append(ops.SetShading(MODES[c.mode], c.span))

    # -- animation, output, view ---------------------------------------------------------------
    def _frames(self, c: nodes.Frames) -> None:
        self.first_frames = self.first_frames or c
        limit, at = self.places.max_frames, c.count_span or c.span
        count = self.integer(c.count, "frames", at)
        if count is None:
            return
        if count < 1:
            self.error(f"frames must be at least 1, got {count}", at)
        elif count > limit:
            self.error(f"frames {count} is more than the limit of {limit}", at,
                       "raise the limit with --max-frames")
        else:
            if self.scene.frames is not None:
                self.warn(f"frames is given again; {count} replaces {self.scene.frames}", c.span)
            self.scene.frames = count

    def _basename(self, c: nodes.Basename) -> None:
        where = self.source.span(c.span)
        if self.refused(self.places.leaving(c.name, "basename", where)):
            return
        if names_folder(c.name):  # `basename .` would write `..gif` and `anim/.000.png`
            self.error(f"basename '{short(c.name)}' names a folder, not a file name", c.span,
                       "write a name, e.g. basename spin")
            return
        if self.refused(unwritable(c.name, "basename", where)):
            return
        if self.scene.basename is not None:
            self.warn(f"basename is given again; '{c.name}' replaces '{self.scene.basename}'",
                      c.span)
        self.scene.basename = c.name

    def _save(self, c: nodes.Save) -> None:
        where = self.source.span(c.span)
        if self.refused(self.places.leaving(c.path, "save", where)):
            return
        if self.refused(unwritable(c.path, "save", where)):
            return
        if names_folder(c.path):  # `save .` would write `..png`
            self.error(f"save '{short(c.path)}' names a folder, not a file", c.span,
                       "write a file name, e.g. save pictures/ball.png")
            return
        suffix = Path(c.path).suffix.lower()
        path = c.path
        if suffix not in settings.STILL_FORMATS:
            path = c.path + settings.DEFAULT_STILL_SUFFIX
            if suffix:  # `save face.mdl`: course engines wrote something; we write a PNG
                self.warn(f"'{suffix}' is no image format; writing a PNG, '{path}'", c.span,
                          "image formats: " + " ".join(settings.STILL_FORMATS))
        self.ops.append(ops.Save(path, c.span))

    def _screen(self, c: nodes.Screen) -> None:
        if self.first_drawing is not None:
            self.error("screen must come before the first drawing command", c.span,
                       f"the first drawing is on line {self.source.line(self.first_drawing)}")
            return
        width = self.integer(c.width, "screen width", c.width_span or c.span)
        height = self.integer(c.height, "screen height", c.height_span or c.span)
        if width is None or height is None:
            return
        size = self.source.covering(c.width_span, c.height_span) or c.span
        if width < 1 or height < 1:
            self.error(f"screen size must be positive, got {width} x {height}", size)
        elif width * height > self.places.max_pixels:
            self.error(f"screen {width} x {height} is more than the limit of "
                       f"{self.places.max_pixels} pixels", size,
                       "raise the limit with --max-pixels")
        else:
            self.scene.width, self.scene.height = width, height

    def _camera(self, c: nodes.Camera) -> None:
        if c.eye == c.aim:  # course engines ran such scripts (their camera did nothing)
            self.warn("camera eye and aim are the same point, so the view has no direction; "
                      "the camera is ignored", c.span, "aim the camera at another point")
            return
        if not math.isfinite(math.dist(c.eye, c.aim)):
            self.error("camera eye and aim are too far apart: their distance overflows", c.span)
            return
        self.scene.eye_aim = (c.eye, c.aim)

    def _focal(self, c: nodes.Focal) -> None:
        if c.length <= 0:
            self.error(f"focal length must be positive, got {c.length:g}",
                       c.length_span or c.span)
            return
        self.scene.focal = (c.length, c.span)

    def _finish(self, c: nodes.Finish) -> None:
        """Read when every material is known (``result``: ``finishes``)."""
        self.finishes.append(c)

    def _rayfiles(self, c: nodes.Rayfiles) -> None:
        self.scene.rayfiles = True

    def _no_effect(self, c: nodes.NoEffect) -> None:
        self.warn(f"{c.command} has no effect (not implemented yet)", c.span)


def _near(name: str, known: Mapping[str, object]) -> str | None:
    near = closest(name, list(known))
    return f"did you mean '{near}'?" if near else None


def _points(n: tuple[float, ...]) -> list[tuple[float, float]]:
    """A curve's numbers as (x, y) points."""
    return list(zip(n[::2], n[1::2], strict=True))


def _material(c: nodes.Constants) -> ops.Material:
    """``constants`` numbers are grouped by channel: kar kdr ksr, kag kdg ksg, kab kdb ksb."""
    n = c.numbers
    return ops.Material(c.name.text, (n[0], n[3], n[6]), (n[1], n[4], n[7]), (n[2], n[5], n[8]))



# Each node class's method, as the command table names it (two commands may share one: the
# curves). Unbound: a dict of an analyzer's own bound methods would be a reference cycle.
_HANDLERS: dict[type, Callable[[Analyzer, Any], None]] = {
    c.node: getattr(Analyzer, c.handler) for c in TABLE}
