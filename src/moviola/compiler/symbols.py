"""The symbol table: every name a script defines, and where.

Input: definitions and uses reported by the analyzer as it walks the script, in script order.
Knows: materials (``constants``), lights, coordinate systems (``save_coord_system``), knobs and
knob lists; the command index of each definition, so order rules can be checked; near misses
for "did you mean". A use before any definition is settled once the whole script is read
(``settle``): a material may be defined below its use (course scripts do it), a coordinate
system may not.
Output: resolved values, and a warning when a name is undefined (course scripts run with such
names: the default stands in, and the warning says what was probably meant).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from moviola.compiler.nodes import Name
from moviola.diagnostics import Diagnostic, Severity, closest
from moviola.program.ops import Light, Material
from moviola.record import Record, record
from moviola.source_map import Pos, SourceMap


@record
class Definition(Record):
    """Where a name was defined: the command's index in the script and its position."""

    index: int
    span: Pos


def _undefined(kind: str, name: Name, known: list[str], default: str, source: SourceMap
               ) -> Diagnostic:
    near = closest(name.text, known)
    hint = f"did you mean '{near}'?" if near else None
    return Diagnostic(Severity.WARNING, f"undefined {kind} '{name.text}'; {default}",
                      source.span(name.span), hint)


@dataclass
class SymbolTable:
    """One per analysis. Materials may be defined anywhere (course scripts rely on it); a
    coordinate system is a snapshot of the stack, so it exists only after its definition.
    ``source``: where the names' positions are."""

    source: SourceMap
    materials: dict[str, list[tuple[Definition, Material]]] = field(default_factory=dict)
    lights: dict[str, tuple[Definition, Light]] = field(default_factory=dict)
    coord_systems: dict[str, list[Definition]] = field(default_factory=dict)
    knobs: dict[str, Pos] = field(default_factory=dict)  # first use by a transform
    # Names used before any definition, and where first: settled at the end.
    early_materials: dict[str, Name] = field(default_factory=dict)
    early_coord_systems: dict[str, Name] = field(default_factory=dict)

    def define_material(self, material: Material, where: Definition) -> None:
        self.materials.setdefault(material.name, []).append((where, material))

    def material(self, name: Name) -> Material | None:
        """The definition in effect: the latest one so far (above the use); None when there
        is none yet (``settle`` decides: the first one below, or the default and a warning)."""
        defs = self.materials.get(name.text)
        if defs:
            return defs[-1][1]
        self.early_materials.setdefault(name.text, name)
        return None

    def define_coord_system(self, name: Name, index: int) -> None:
        self.coord_systems.setdefault(name.text, []).append(Definition(index, name.span))

    def coord_system(self, name: Name) -> str | None:
        """The name when it is saved above the use; else None (the stack top is used, and
        ``settle`` warns)."""
        if name.text in self.coord_systems:
            return name.text
        self.early_coord_systems.setdefault(name.text, name)
        return None

    def settle(self) -> tuple[dict[str, Material], list[Diagnostic]]:
        """Once the whole script is read: the material each name used before its definition
        means (the first definition below it), and a warning for each name used before it
        was defined (a coordinate system) or never defined (at its first use)."""
        found: dict[str, Material] = {}
        warnings = []
        for text, name in self.early_materials.items():
            defs = self.materials.get(text)
            if defs:
                found[text] = defs[0][1]
            else:
                warnings.append(_undefined("constants", name, list(self.materials),
                                           "the default material is used", self.source))
        for text, name in self.early_coord_systems.items():
            saved = self.coord_systems.get(text)
            if saved is None:
                warnings.append(_undefined("coordinate system", name, list(self.coord_systems),
                                           "the stack top is used", self.source))
            else:
                warnings.append(Diagnostic(
                    Severity.WARNING, f"coordinate system '{text}' is used before "
                    "save_coord_system defines it; the stack top is used",
                    self.source.span(name.span),
                    f"save_coord_system {text} is on line {self.source.line(saved[0].span)}"))
        return found, warnings

    def define_light(self, light: Light, where: Definition) -> Diagnostic | None:
        """Add a light; a warning when a named light replaces an earlier one."""
        previous = self.lights.get(light.name)
        self.lights[light.name] = (where, light)
        if previous is None:
            return None
        line = self.source.line(previous[0].span)
        return Diagnostic(Severity.WARNING, f"light '{light.name}' is defined again; the new "
                          f"one replaces the one on line {line}", self.source.span(where.span))

    def use_knob(self, name: Name) -> str:
        self.knobs.setdefault(name.text, name.span)
        return name.text
