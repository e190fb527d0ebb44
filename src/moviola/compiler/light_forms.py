"""Which triple of a ``light`` command is its colour.

Input: the light's name (None for the unnamed form) and its six numbers.
Knows: the two written forms (named: direction first; unnamed: colour first) and how course
scripts break them: a triple that looks like a colour (0–255, some value above 1) before one
that is a unit vector or cannot be a colour (a value below 0 or above 255), as in
``light lamp 245 245 240 250 400 -50``.
Output: whether the colour comes first, and a warning (message, hint) when the numbers overrule
the form.
"""

from __future__ import annotations


def reads_colour_first(name: str | None, numbers: tuple[float, ...]
                       ) -> tuple[bool, tuple[str, str] | None]:
    first, second = numbers[:3], numbers[3:]
    if name is not None:
        if _colour_like(first) and (_unit_like(second) or _not_colour(second)):
            return True, (f"light '{name}' reads as colour first (r g b x y z)",
                          "the named form is light NAME x y z r g b")
        return False, None
    if ((_unit_like(first) and any(v > 1 for v in second))
            or (_not_colour(first) and _colour_like(second))):
        return False, ("unnamed light reads as direction first (x y z r g b)",
                       "the unnamed form is light r g b x y z")
    return True, None


def _colour_like(t: tuple[float, ...]) -> bool:
    return all(0 <= v <= 255 for v in t) and any(v > 1 for v in t)


def _unit_like(t: tuple[float, ...]) -> bool:
    return all(-1 <= v <= 1 for v in t)


def _not_colour(t: tuple[float, ...]) -> bool:
    return any(v < 0 or v > 255 for v in t)
