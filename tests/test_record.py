"""A record's ``__init__``, ``==``, ``hash``, ``repr``, frozenness, pickling and copying are
the ones a frozen ``dataclass`` would have: checked for every record (the syntax tree, the
program, and those a render loads besides) against a twin made by ``dataclasses.make_dataclass``
with the same fields (and the generated methods); for an identity record, a twin made with
``eq=False``."""

from __future__ import annotations

import copy
import dataclasses
import functools
import inspect
import pickle
from typing import Any, ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola import assets, engine, interpreter, mesh_cache, record, stats
from moviola import settings as defaults
from moviola.compiler import commands, knobs, nodes, places, symbols
from moviola.geometry import meshes, obj, textures
from moviola.output import writer
from moviola.program import ops
from moviola.record import IdentityRecord, Record
from moviola.render import camera, lighting, rasterizer

MODULES = (nodes, ops, defaults, stats, commands, places, knobs, symbols, assets, engine,
           interpreter, writer, mesh_cache, obj, camera, textures, meshes, lighting, rasterizer)


def _made_on(base: type) -> list[type]:
    """The records of ``MODULES`` that inherit ``base``."""
    return sorted({c for module in MODULES for _, c in inspect.getmembers(module)
                   if isinstance(c, type) and issubclass(c, base) and c is not base},
                  key=lambda c: (c.__module__, c.__qualname__))


CLASSES = _made_on(Record)
IDENTITY = _made_on(IdentityRecord)  # compared by identity
EVERY = CLASSES + IDENTITY
VALUES = st.one_of(st.none(), st.integers(-2, 2), st.sampled_from(["a", "b"]),
                   st.tuples(st.integers(0, 1), st.integers(0, 1)))


@functools.cache
def _twin(cls: type) -> type:
    """The same fields as a plain frozen dataclass, whose methods ``dataclass`` generates
    (with ``eq=False`` for an identity record)."""
    fields = [(f.name, Any, dataclasses.field(default=f.default, compare=f.compare, repr=f.repr))
              for f in dataclasses.fields(cls)]
    return dataclasses.make_dataclass(cls.__qualname__, fields, frozen=True,
                                      eq=not issubclass(cls, IdentityRecord))


def _pair(cls: type, values: list[Any]) -> tuple[Any, Any]:
    names = [f.name for f in dataclasses.fields(cls)]
    kwargs = dict(zip(names, values, strict=False))
    # A record checks nothing in __init__, so any values stand in for its fields.
    return cls(**kwargs), _twin(cls)(**kwargs)


def test_every_record_is_a_slotted_dataclass_without_generated_methods() -> None:
    assert len(CLASSES) > 50 and len(IDENTITY) >= 8
    for cls in EVERY:
        assert dataclasses.is_dataclass(cls) and "__slots__" in cls.__dict__, cls
        assert not {"__setattr__", "__delattr__", "__eq__", "__hash__", "__repr__"
                    } & set(cls.__dict__)
        code = cls.__dict__["__init__"].__code__
        assert "__dataclass_builtins_object__" not in code.co_names + code.co_freevars


@pytest.mark.parametrize("cls", EVERY, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
@settings(max_examples=30, deadline=None)
@given(left=st.lists(VALUES, min_size=12, max_size=12),
       right=st.lists(VALUES, min_size=12, max_size=12))
def test_like_dataclass(cls: type, left: list[Any], right: list[Any]) -> None:
    a, twin_a = _pair(cls, left)
    b, twin_b = _pair(cls, right)
    assert repr(a) == repr(twin_a)
    assert (a == b) == (twin_a == twin_b)
    if issubclass(cls, IdentityRecord):  # object's == and hash, as the twin's
        assert cls.__eq__ is _twin(cls).__eq__ is object.__eq__  # type: ignore[comparison-overlap]
        assert cls.__hash__ is _twin(cls).__hash__ is object.__hash__
        assert hash(a) == object.__hash__(a) and a != b
    else:
        assert hash(a) == hash(twin_a)
    assert a == a and (a != b) == (twin_a != twin_b)
    name = dataclasses.fields(cls)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(a, name, None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        delattr(a, name)
    # A copy equals its original as the twin's copy does (the twin, made in no module, cannot
    # be pickled): a value record's always, an identity record's never.
    copy_is_equal = copy.copy(twin_a) == twin_a
    for again in (pickle.loads(pickle.dumps(a)), copy.copy(a), copy.deepcopy(a),
                  dataclasses.replace(a)):
        assert type(again) is cls and repr(again) == repr(a)
        assert dataclasses.astuple(again) == dataclasses.astuple(a)
        assert (again == a) == copy_is_equal


@pytest.mark.parametrize("cls", IDENTITY, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
def test_an_identity_record_of_arrays_compares_and_hashes(cls: type) -> None:
    """Fields that hold arrays (which have no ``==`` that is a bool) are never compared."""
    a, b = (cls(*[np.zeros(2) for _ in dataclasses.fields(cls)]) for _ in range(2))
    assert a == a and a != b and (a == b) is False and len({a, b, a}) == 2


def test_another_class_is_never_equal() -> None:
    span = None
    assert nodes.Push(span) != nodes.Pop(span)  # type: ignore[arg-type]
    assert nodes.Push(span) != (span,)  # type: ignore[arg-type]


def _plain_signature(function: Any) -> list[tuple[str, Any, Any]]:
    return [(p.name, p.kind, p.default) for p in
            inspect.signature(function, follow_wrapped=False).parameters.values()]


@pytest.mark.parametrize("cls", EVERY, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
def test_init_takes_what_the_dataclass_one_takes(cls: type) -> None:
    """A record's ``__init__`` sets its slots directly: the same parameters, in order, with
    the same defaults, as the one ``dataclass`` would generate; the same fields however it is
    called."""
    fields = dataclasses.fields(cls)
    values = [object() for _ in fields]
    by_position = cls(*values)
    by_keyword = cls(**{f.name: v for f, v in zip(fields, values, strict=True)})
    assert [getattr(by_position, f.name) for f in fields] == values
    assert [getattr(by_keyword, f.name) for f in fields] == values
    assert _plain_signature(cls.__init__) == _plain_signature(_twin(cls).__init__)
    required = [f for f in fields if f.default is dataclasses.MISSING]
    if required:
        with pytest.raises(TypeError, match="missing"):
            cls()
    with pytest.raises(TypeError):
        cls(*values, None)
    defaulted = cls(*values[:len(required)])
    assert all(getattr(defaulted, f.name) == f.default for f in fields[len(required):])


def test_a_class_record_cannot_make_is_refused() -> None:
    """Fields the written-out ``__init__`` cannot take are a TypeError at the class, not a
    wrong object later."""

    class Factory(Record):
        items: list[int] = dataclasses.field(default_factory=list)

    class Later(Record):
        value: int

        def __post_init__(self) -> None:
            pass

    class Odd(Record):
        self: int

    wide = type("Wide", (Record,), {"__annotations__": {
        f"f{i}": "int" for i in range(len(record._TEMPLATES) + 1)}})
    class Constant(Record):
        unit: ClassVar[int] = 1
        value: int

    class Base(Record):
        value: int

    made = record.record(Base)

    class Sub(made):  # type: ignore[valid-type,misc]
        more: int

    class Twice(Record, IdentityRecord):
        value: int

    class Late(IdentityRecord):
        value: int

        def __post_init__(self) -> None:
            pass

    for cls, why in ((Factory, "factory"), (Later, "__post_init__"), (Odd, "named self"),
                     (wide, "fields"), (int, "inherit Record"), (Constant, "ClassVar"),
                     (Sub, "only it"), (Twice, "only it"), (Late, "__post_init__")):
        with pytest.raises(TypeError, match=why):
            record.record(cls)
