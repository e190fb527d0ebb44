"""Equality, hash and repr for the frozen dataclasses of the syntax tree and the program.

Input: a frozen dataclass declared ``eq=False, repr=False`` that inherits ``Record``.
Knows: its fields (``dataclasses.fields``): which take part in comparison and in the repr.
Output: ``==``, ``hash`` and ``repr`` exactly as ``dataclass`` would generate them (same class
only; the fields with ``compare=True``, as a tuple; ``Name(field=value, ...)``); and an
``__init__`` that sets each slot through its own descriptor.

Why: ``dataclass`` writes and compiles those three methods for every class (a still loads
about sixty), and a frozen dataclass's ``__init__`` sets every field by ``object.__setattr__``,
field after field; the one here calls each slot's descriptor directly, with the same signature
(the fields in order, their defaults). What that buys (a still's whole process, a million
lines' compile) is measured in benchmarks/README.md ("The compiler").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, cast

Setter = Callable[[Any, Any], None]  # a slot's descriptor's __set__


class Record:
    """The base of a frozen dataclass declared with ``eq=False, repr=False``."""

    __slots__ = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        # ``dataclass(slots=True)`` makes the class again, with its fields and ``__init__``:
        # that is the class whose ``__init__`` is replaced (the first one is thrown away).
        if "__dataclass_fields__" in cls.__dict__ and "__slots__" in cls.__dict__:
            setattr(cls, "__init__", _upgrading(cls))  # noqa: B010 (mypy: keep its signature)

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


def _upgrading(cls: type) -> Any:
    """An ``__init__`` for ``cls`` that puts the faster one (``_slot_init``) in its place on
    its first call: a class a run never makes costs nothing."""
    generated = cls.__dict__["__init__"]

    def __init__(self: Any, /, *args: Any, **kwargs: Any) -> None:
        init = cls.__dict__["__init__"]
        if getattr(init, "_upgrading", False):  # not yet put in place (or a kept reference)
            init = _slot_init(cls) or generated
            setattr(cls, "__init__", init)  # noqa: B010
        init(self, *args, **kwargs)

    # Marked, not compared with itself: a function naming itself is a cycle (garbage once
    # replaced, for the cyclic collector).
    __init__._upgrading = True  # type: ignore[attr-defined]
    __init__.__wrapped__ = generated  # type: ignore[attr-defined]  # its signature, for help()
    __init__.__qualname__ = generated.__qualname__
    return __init__


def _slot_init(cls: type) -> Any:
    """``cls``'s ``__init__`` setting its slots by their descriptors (its fields in order, with
    their defaults), or None where ``dataclass``'s must stay (a field with a factory, one not
    in ``__init__`` or keyword-only, an ``InitVar``, ``__post_init__``, a field not a slot
    or named ``self``, more fields than there are templates)."""
    fields = dataclasses.fields(cls)
    plain = all(f.init and not f.kw_only and f.default_factory is dataclasses.MISSING
                and f.name in cls.__dict__["__slots__"] for f in fields)
    if (not plain or len(fields) != len(cls.__dict__["__dataclass_fields__"])
            or not 0 < len(fields) <= len(_TEMPLATES) or hasattr(cls, "__post_init__")
            or "self" in (f.name for f in fields)):
        return None
    init = _TEMPLATES[len(fields) - 1](*[cls.__dict__[f.name].__set__ for f in fields])
    # The template's parameters renamed to the fields (they are called by keyword too).
    init.__code__ = init.__code__.replace(co_varnames=("self", *(f.name for f in fields)),
                                          co_name="__init__")
    init.__defaults__ = tuple(f.default for f in fields
                              if f.default is not dataclasses.MISSING) or None
    init.__name__, init.__qualname__ = "__init__", f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    init.__wrapped__ = cls.__dict__["__init__"].__wrapped__  # the generated one, for help()
    return init


# Per number of fields n, a function of n setters giving an ``__init__(self, f0, ...)`` that
# calls each on its argument. Written out, not generated: compiling a function at run time
# costs more than a still's whole use of the classes (~0.15 ms each).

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


_TEMPLATES = (_init1, _init2, _init3, _init4, _init5, _init6, _init7, _init8)
