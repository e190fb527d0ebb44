"""Equality, hash and repr for the frozen dataclasses of the syntax tree and the program.

Input: a frozen dataclass declared ``eq=False, repr=False`` that inherits ``Record``.
Knows: its fields (``dataclasses.fields``): which take part in comparison and in the repr.
Output: ``==``, ``hash`` and ``repr`` exactly as ``dataclass`` would generate them (same class
only; the fields with ``compare=True``, as a tuple; ``Name(field=value, ...)``).

Why: ``dataclass`` writes and compiles those three methods for every class, ~40% of making
one; a still loads the 61 classes, so that was 63M of its 940M instructions (7%). Here they
are written once, and each class's compared fields are looked up on its first comparison.
"""

from __future__ import annotations

import dataclasses
from typing import Any, cast


class Record:
    """The base of a frozen dataclass declared with ``eq=False, repr=False``."""

    __slots__ = ()

    def _compared(self) -> tuple[Any, ...]:
        cls = type(self)
        names: tuple[str, ...] | None = cls.__dict__.get("_compare_names")
        if names is None:
            names = tuple(f.name for f in dataclasses.fields(self)  # type: ignore[arg-type]
                          if f.compare)
            setattr(cls, "_compare_names", names)  # noqa: B010 (a class attribute, once)
        return tuple(getattr(self, name) for name in names)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return self._compared() == cast(Record, other)._compared()
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._compared())

    def __repr__(self) -> str:
        shown = ", ".join(f"{f.name}={getattr(self, f.name)!r}"
                          for f in dataclasses.fields(self) if f.repr)  # type: ignore[arg-type]
        return f"{type(self).__qualname__}({shown})"
