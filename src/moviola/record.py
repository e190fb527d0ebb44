"""Frozen slotted records for the syntax tree, the program and the small values a render
passes around (settings' presets, statistics, frames, assets, the view): ``@record`` on a class
that inherits ``Record`` (or ``IdentityRecord``: below).

Input: a class with annotated fields (``dataclasses.field`` for defaults and ``compare``).
Knows: its fields (``dataclasses.fields``; it is a dataclass with slots, so ``replace`` and
``fields`` work on it).
Output: the class with ``==``, ``hash`` and ``repr`` exactly as a frozen ``dataclass`` would
have them (same class only; the fields with ``compare=True``, as a tuple; ``Name(field=value,
...)``), frozen (assigning or deleting a field raises ``FrozenInstanceError``; pickling and
copying work), and an ``__init__`` of the fields in order, with their defaults, that sets each
slot through its own descriptor. A class that inherits ``IdentityRecord`` instead is all that,
but compared by identity, exactly as a frozen ``dataclass(eq=False)`` is: ``==`` is ``is`` and
``hash`` is ``object.__hash__`` (for records whose fields hold NumPy arrays, which have no
``==`` that gives a bool: a mesh, a texture, the packed lights).

Why: ``dataclass`` writes and compiles ``__init__``, ``__setattr__`` and ``__delattr__`` (and
``==``, ``hash``, ``repr``) for every class, and a still loads about eighty; here they are
written once, below, for all. What that buys (a still's whole process, a million lines'
compile) is measured in benchmarks/README.md ("The compiler").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, TypeVar, cast, dataclass_transform

Setter = Callable[[Any, Any], None]  # a slot's descriptor's __set__
R = TypeVar("R", bound=type)


@dataclass_transform(frozen_default=True, field_specifiers=(dataclasses.field,))
def record(cls: R) -> R:
    """``cls`` (which inherits ``Record`` or ``IdentityRecord``, and only it: a record is never
    a base) as a frozen slotted record. Its fields are plain: positional, no default factory,
    no ``ClassVar`` or ``InitVar``, no ``__post_init__``, at most as many as there are
    templates below (a TypeError says which rule a class breaks)."""
    if cls.__bases__ not in ((Record,), (IdentityRecord,)):
        raise TypeError(f"@record: {cls.__qualname__} must inherit Record or IdentityRecord, "
                        "and only it")
    made: type = dataclasses.dataclass(cls, slots=True, init=False, eq=False, repr=False)
    setattr(made, "__init__", _slot_init(made))  # noqa: B010
    return cast(R, made)


class _Frozen:
    """What every record has: its ``repr``, frozenness and pickled state."""

    __slots__ = ()

    def __repr__(self) -> str:
        shown = ", ".join(f"{f.name}={getattr(self, f.name)!r}"
                          for f in dataclasses.fields(self) if f.repr)  # type: ignore[arg-type]
        return f"{type(self).__qualname__}({shown})"

    def __setattr__(self, name: str, value: object) -> None:
        raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise dataclasses.FrozenInstanceError(f"cannot delete field {name!r}")

    def __getstate__(self) -> tuple[Any, ...]:
        names: tuple[str, ...] = type(self).__slots__  # the fields, in order
        return tuple(getattr(self, name) for name in names)

    def __setstate__(self, state: tuple[Any, ...]) -> None:
        names: tuple[str, ...] = type(self).__slots__
        for name, value in zip(names, state, strict=True):
            object.__setattr__(self, name, value)


class IdentityRecord(_Frozen):
    """The base of a class made by ``@record`` that is compared by identity (``object``'s
    ``==`` and ``hash``)."""

    __slots__ = ()


class Record(_Frozen):
    """The base of a class made by ``@record``: compared by its fields' values."""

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


def _slot_init(cls: type) -> Any:
    """``cls``'s ``__init__``: its fields in order, with their defaults, each set by its slot's
    descriptor."""
    fields = dataclasses.fields(cls)
    why = next((why for bad, why in (
        (len(fields) != len(cls.__dict__["__dataclass_fields__"]), "a ClassVar or InitVar"),
        (not 0 < len(fields) <= len(_TEMPLATES), f"not 1 to {len(_TEMPLATES)} fields"),
        (hasattr(cls, "__post_init__"), "__post_init__"),
        (any(not f.init or f.kw_only or f.default_factory is not dataclasses.MISSING
             for f in fields), "a field not plain (init, keyword-only, factory)"),
        (any(f.name == "self" for f in fields), "a field named self")) if bad), None)
    if why is not None:
        raise TypeError(f"@record: {cls.__qualname__} has {why}")
    init = _TEMPLATES[len(fields) - 1](*[cls.__dict__[f.name].__set__ for f in fields])
    # The template's parameters renamed to the fields (they are called by keyword too).
    init.__code__ = init.__code__.replace(co_varnames=("self", *(f.name for f in fields)),
                                          co_name="__init__",
                                          co_qualname=f"{cls.__qualname__}.__init__")
    init.__annotations__ = {**{f.name: f.type for f in fields}, "return": "None"}
    init.__defaults__ = tuple(f.default for f in fields
                              if f.default is not dataclasses.MISSING) or None
    init.__name__, init.__qualname__ = "__init__", f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    return init


# Per number of fields n, a function of n setters giving an ``__init__(self, f0, ...)`` that
# calls each on its argument. Written out, not generated: compiling a function at run time is
# what ``dataclass`` spends its time on.

def _init1(s0: Setter) -> Any:
    def init(self: Any, f0: Any) -> None:
        s0(self, f0)
    return init


def _init2(s0: Setter, s1: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any) -> None:
        s0(self, f0)
        s1(self, f1)
    return init


def _init3(s0: Setter, s1: Setter, s2: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
    return init


def _init4(s0: Setter, s1: Setter, s2: Setter, s3: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
    return init


def _init5(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
    return init


def _init6(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter, s5: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any, f5: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
        s5(self, f5)
    return init


def _init7(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter, s5: Setter,
           s6: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any, f5: Any, f6: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
        s5(self, f5)
        s6(self, f6)
    return init


def _init8(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter, s5: Setter,
           s6: Setter, s7: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any, f5: Any, f6: Any,
             f7: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
        s5(self, f5)
        s6(self, f6)
        s7(self, f7)
    return init


def _init9(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter, s5: Setter,
           s6: Setter, s7: Setter, s8: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any, f5: Any, f6: Any,
             f7: Any, f8: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
        s5(self, f5)
        s6(self, f6)
        s7(self, f7)
        s8(self, f8)
    return init


def _init10(s0: Setter, s1: Setter, s2: Setter, s3: Setter, s4: Setter, s5: Setter,
            s6: Setter, s7: Setter, s8: Setter, s9: Setter) -> Any:
    def init(self: Any, f0: Any, f1: Any, f2: Any, f3: Any, f4: Any, f5: Any, f6: Any,
             f7: Any, f8: Any, f9: Any) -> None:
        s0(self, f0)
        s1(self, f1)
        s2(self, f2)
        s3(self, f3)
        s4(self, f4)
        s5(self, f5)
        s6(self, f6)
        s7(self, f7)
        s8(self, f8)
        s9(self, f9)
    return init


_TEMPLATES = (_init1, _init2, _init3, _init4, _init5, _init6, _init7, _init8, _init9,
              _init10)
