"""``Record``'s ``==``, ``hash`` and ``repr`` are the ones ``dataclass`` would have generated:
checked for every class of the syntax tree and the program against a twin made by
``dataclasses.make_dataclass`` with the same fields (and the generated methods)."""

from __future__ import annotations

import dataclasses
import functools
import inspect
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from moviola import record
from moviola.compiler import nodes
from moviola.program import ops
from moviola.record import Record

CLASSES = sorted({c for module in (nodes, ops) for _, c in inspect.getmembers(module)
                  if isinstance(c, type) and issubclass(c, Record) and c is not Record},
                 key=lambda c: (c.__module__, c.__qualname__))
VALUES = st.one_of(st.none(), st.integers(-2, 2), st.sampled_from(["a", "b"]),
                   st.tuples(st.integers(0, 1), st.integers(0, 1)))


@functools.cache
def _twin(cls: type) -> type:
    """The same fields as a plain frozen dataclass, whose methods ``dataclass`` generates."""
    fields = [(f.name, Any, dataclasses.field(compare=f.compare, repr=f.repr))
              for f in dataclasses.fields(cls)]
    return dataclasses.make_dataclass(cls.__qualname__, fields, frozen=True)


def _pair(cls: type, values: list[Any]) -> tuple[Any, Any]:
    names = [f.name for f in dataclasses.fields(cls)]
    kwargs = dict(zip(names, values, strict=False))
    # A record checks nothing in __init__, so any values stand in for its fields.
    return cls(**kwargs), _twin(cls)(**kwargs)


def test_every_record_is_a_frozen_dataclass_without_generated_methods() -> None:
    assert len(CLASSES) > 50
    for cls in CLASSES:
        params = cls.__dataclass_params__  # type: ignore[attr-defined]
        assert params.frozen and not params.eq and not params.repr, cls


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
@settings(max_examples=30, deadline=None)
@given(left=st.lists(VALUES, min_size=12, max_size=12),
       right=st.lists(VALUES, min_size=12, max_size=12))
def test_like_dataclass(cls: type, left: list[Any], right: list[Any]) -> None:
    a, twin_a = _pair(cls, left)
    b, twin_b = _pair(cls, right)
    assert repr(a) == repr(twin_a)
    assert (a == b) == (twin_a == twin_b)
    assert hash(a) == hash(twin_a)
    assert a == a and (a != b) == (twin_a != twin_b)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(a, dataclasses.fields(cls)[0].name, None)


def test_another_class_is_never_equal() -> None:
    span = None
    assert nodes.Push(span) != nodes.Pop(span)  # type: ignore[arg-type]
    assert nodes.Push(span) != (span,)  # type: ignore[arg-type]


def _plain_signature(function: Any) -> list[tuple[str, Any, Any]]:
    return [(p.name, p.kind, p.default) for p in
            inspect.signature(function, follow_wrapped=False).parameters.values()]


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
def test_the_faster_init_takes_what_the_dataclass_one_takes(cls: type) -> None:
    """On a class's first instance its ``__init__`` becomes one setting the slots directly
    (``record._slot_init``): the same parameters, in order, with the same defaults; the same
    fields however it is called. Only a class with a default factory, or with more fields than
    there are templates, keeps the generated one (which the faster one keeps as
    ``__wrapped__``)."""
    fields = dataclasses.fields(cls)
    values = [object() for _ in fields]
    by_position = cls(*values)
    by_keyword = cls(**{f.name: v for f, v in zip(fields, values, strict=True)})
    assert [getattr(by_position, f.name) for f in fields] == values
    assert [getattr(by_keyword, f.name) for f in fields] == values
    init = cls.__dict__["__init__"]
    generated = getattr(init, "__wrapped__", init)
    code = generated.__code__
    assert "__dataclass_builtins_object__" in code.co_names + code.co_freevars
    factory = any(f.default_factory is not dataclasses.MISSING for f in fields)
    assert (init is generated) == (factory or len(fields) > len(record._TEMPLATES))
    assert _plain_signature(init) == _plain_signature(generated)
    required = [f for f in fields if f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING]
    if required:
        with pytest.raises(TypeError, match="missing"):
            cls()
    with pytest.raises(TypeError):
        cls(*values, None)
    defaulted = cls(*values[:len(required)])
    assert all(getattr(defaulted, f.name) == f.default for f in fields[len(required):]
               if f.default_factory is dataclasses.MISSING)


def test_a_kept_first_init_and_a_field_named_self() -> None:
    """Found by review: an ``__init__`` kept from before the first instance still works (and
    puts the faster one in place once); a field named ``self`` keeps dataclass's own."""

    @dataclasses.dataclass(frozen=True, slots=True, eq=False, repr=False)
    class Pair(Record):
        """Two values."""

        left: int
        right: int = 2

    @dataclasses.dataclass(frozen=True, slots=True, eq=False, repr=False)
    class Odd(Record):
        """A field named self."""

        self: int

    kept = Pair.__init__
    first = Pair(1)
    faster = Pair.__dict__["__init__"]
    assert faster is not kept and faster.__name__ == "__init__"
    again = object.__new__(Pair)
    kept(again, 3, right=4)
    assert (first.left, first.right, again.left, again.right) == (1, 2, 3, 4)
    assert Pair.__dict__["__init__"] is faster
    assert Odd(self=5).self == 5 and "__dataclass_builtins_object__" in (
        Odd.__dict__["__init__"].__code__.co_freevars + Odd.__dict__["__init__"].__code__.co_names)
