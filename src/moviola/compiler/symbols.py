"""The symbol table: every name a script defines, and where.

Input: definitions and uses reported by the analyzer as it walks the script.
Knows: materials (``constants``), lights, coordinate systems (``save_coord_system``), knobs and
knob lists; the command index of each definition, so order rules can be checked; near misses
for "did you mean".
Output: resolved values, and a warning when a name is undefined (course scripts run with such
names: the default stands in, and the warning says what was probably meant).
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
from dataclasses import dataclass, field

from moviola.compiler.nodes import Name
from moviola.diagnostics import Diagnostic, Severity, Span, closest
from moviola.program.ops import DEFAULT_MATERIAL, Light, Material


@dataclass(frozen=True)
class Definition:
    """Where a name was defined: the command's index in the script and its span."""

    index: int
    span: Span


def _undefined(kind: str, name: Name, known: list[str], default: str) -> Diagnostic:
    near = closest(name.text, known)
    hint = f"did you mean '{near}'?" if near else None
    return Diagnostic(Severity.WARNING, f"undefined {kind} '{name.text}'; {default}",
                      name.span, hint)


@dataclass
class SymbolTable:
    """One per analysis. Materials may be defined anywhere (course scripts rely on it); a
    coordinate system is a snapshot of the stack, so it exists only after its definition."""

    materials: dict[str, list[tuple[Definition, Material]]] = field(default_factory=dict)
    lights: dict[str, tuple[Definition, Light]] = field(default_factory=dict)
    coord_systems: dict[str, list[Definition]] = field(default_factory=dict)
    knobs: dict[str, Span] = field(default_factory=dict)  # first use by a transform
    warned: set[tuple[str, str]] = field(default_factory=set)  # (kind, name): warn once each

    def _once(self, kind: str, name: Name, diagnostic: Callable[[], Diagnostic]
              ) -> Diagnostic | None:
        """A name's first undefined use warns; its other uses stay quiet (one line a name).
        The warning is made only then: its "did you mean" looks through every name."""
        if (kind, name.text) in self.warned:
            return None
        self.warned.add((kind, name.text))
        return diagnostic()

    def define_material(self, material: Material, where: Definition) -> None:
        self.materials.setdefault(material.name, []).append((where, material))

    def material(self, name: Name, index: int) -> tuple[Material, Diagnostic | None]:
        """The definition in effect at command ``index``: the latest one above it, or, when
        the name is only defined further down, the first of those; never defined, the default
        material and a warning."""
        defs = self.materials.get(name.text)
        if not defs:
            return DEFAULT_MATERIAL, self._once("constants", name, lambda: _undefined(
                "constants", name, list(self.materials), "the default material is used"))
        if len(defs) == 1:  # the usual case
            return defs[0][1], None
        # Definitions are made in script order: the one in effect is found by bisection (a
        # scan would make a script that redefines one name on every line quadratic).
        above = bisect.bisect_left(defs, index, key=lambda entry: entry[0].index)
        return defs[above - 1 if above else 0][1], None

    def define_coord_system(self, name: Name, index: int) -> None:
        self.coord_systems.setdefault(name.text, []).append(Definition(index, name.span))

    def coord_system(self, name: Name, index: int) -> tuple[str | None, Diagnostic | None]:
        """The name when it is saved above command ``index``; else None (the stack top is
        used) and a warning."""
        defs = self.coord_systems.get(name.text)
        if not defs:
            return None, self._once("coordinate system", name, lambda: _undefined(
                "coordinate system", name, list(self.coord_systems), "the stack top is used"))
        if defs[0].index > index:  # in script order: the first is the earliest
            return None, self._once("coordinate system", name, lambda: Diagnostic(
                Severity.WARNING, f"coordinate system '{name.text}' is used before "
                "save_coord_system defines it; the stack top is used", name.span,
                f"save_coord_system {name.text} is on line {defs[0].span.line}"))
        return name.text, None

    def define_light(self, light: Light, where: Definition) -> Diagnostic | None:
        """Add a light; a warning when a named light replaces an earlier one."""
        previous = self.lights.get(light.name)
        self.lights[light.name] = (where, light)
        if previous is None:
            return None
        return Diagnostic(Severity.WARNING, f"light '{light.name}' is defined again; the new "
                          f"one replaces the one on line {previous[0].span.line}", where.span)

    def use_knob(self, name: Name) -> str:
        self.knobs.setdefault(name.text, name.span)
        return name.text
