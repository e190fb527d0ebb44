"""``finish`` lines: the extra surface properties of a material, read and checked.

Input: the ``nodes.Finish`` commands of a script.
Knows: the properties (``reflect`` and ``transmit``, fractions 0–1 that sum to at most 1;
``ior``, positive; ``shine``, the specular exponent, 0–10000), that each is a name followed by
a number, and that a later line (or a later property on one line) wins.
Output: per constants name, the fields to replace in its ``ops.Material`` (``read``), or the
materials themselves with their finish (``finished``); diagnostics.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from typing import Any

from moviola.compiler import nodes
from moviola.diagnostics import Diagnostic, Severity, closest
from moviola.program import ops
from moviola.source_map import Pos, SourceMap

# property → (lowest, highest) allowed value
PROPERTIES: dict[str, tuple[float, float]] = {
    "reflect": (0.0, 1.0), "transmit": (0.0, 1.0), "ior": (1e-3, 1e3), "shine": (0.0, 1e4)}


def _pairs(c: nodes.Finish, diags: list[Diagnostic], source: SourceMap) -> dict[str, float]:
    """The properties one line sets; errors for a word that is none, a missing number."""

    def _error(message: str, at: Pos, hint: str | None = None) -> Diagnostic:
        return Diagnostic(Severity.ERROR, message, source.span(at), hint)

    out: dict[str, float] = {}
    words = list(c.words)
    i = 0
    while i < len(words):
        word, span = words[i]
        if not isinstance(word, str) or word.lower() not in PROPERTIES:
            near = closest(word, PROPERTIES) if isinstance(word, str) else None
            diags.append(_error(f"'{word:g}' is no finish property" if isinstance(word, float)
                                else f"'{word}' is no finish property", span,
                                f"did you mean '{near}'?" if near else
                                "properties: reflect, transmit, ior, shine"))
            # a misspelt property's number goes with it
            i += 2 if i + 1 < len(words) and isinstance(words[i + 1][0], float) else 1
            continue
        value = words[i + 1][0] if i + 1 < len(words) else None
        if not isinstance(value, float):
            diags.append(_error(f"finish {word.lower()} needs a number after it", span))
            i += 1
            continue
        lo, hi = PROPERTIES[word.lower()]
        if not lo <= value <= hi:
            diags.append(_error(f"finish {word.lower()} must be in {lo:g}..{hi:g}, got "
                                f"{value:g}", words[i + 1][1]))
        else:
            out[word.lower()] = value
        i += 2
    return out


def read(commands: Iterable[nodes.Command], source: SourceMap
         ) -> tuple[dict[str, dict[str, float]], list[Diagnostic]]:
    """Every ``finish`` of a script: constants name → properties, and the diagnostics."""
    diags: list[Diagnostic] = []
    found: dict[str, dict[str, float]] = {}
    for c in commands:
        if isinstance(c, nodes.Finish):
            props = found.setdefault(c.name.text, {})
            props.update(_pairs(c, diags, source))
            if props.get("reflect", 0.0) + props.get("transmit", 0.0) > 1.0:
                diags.append(Diagnostic(
                    Severity.ERROR, "finish reflect and transmit sum to more than 1",
                    source.span(c.span),
                    "the two fractions share the light that reaches the surface"))
    return found, diags


def apply(material: ops.Material, props: dict[str, float] | None) -> ops.Material:
    """``material`` with its finish."""
    if not props:
        return material
    return dataclasses.replace(
        material, reflect=props.get("reflect", material.reflect),
        transmit=props.get("transmit", material.transmit), ior=props.get("ior", material.ior),
        shine=props.get("shine", material.shine))


def finished(materials: dict[str, list[tuple[Any, ops.Material]]],
             commands: Iterable[nodes.Finish], source: SourceMap
             ) -> tuple[dict[int, ops.Material], list[Diagnostic]]:
    """Every material of ``materials`` (each name's definitions, as the symbol table keeps
    them) with its finish, in place; each changed one by the ``id`` of the one it replaces,
    for the operations that use it; and the diagnostics of the ``finish`` lines."""
    props, diags = read(commands, source)
    changed: dict[int, ops.Material] = {}
    for name, found in props.items():
        definitions = materials.get(name, [])
        for i, (where, material) in enumerate(definitions):
            changed[id(material)] = new = apply(material, found)
            definitions[i] = (where, new)
    return changed, diags
