"""The pages' bookkeeping and the websocket message parser, without a server."""

from __future__ import annotations

import asyncio
import json

import pytest

from moviola.serve import pages as pages_module
from moviola.serve.limits import ServeLimits
from moviola.serve.pages import Bucket, Pages
from moviola.serve.session import parse


def test_pages_are_capped_in_all_and_per_client() -> None:
    pages = Pages(ServeLimits(max_pages=3, max_pages_per_client=2))
    try:
        a1, a2 = pages.open("10.0.0.1"), pages.open("10.0.0.1")
        assert a1 is not None and a2 is not None and a1.id != a2.id
        assert pages.open("10.0.0.1") is None  # that client's two
        b1 = pages.open("10.0.0.2")
        assert b1 is not None
        assert pages.open("10.0.0.3") is None  # the server's three
        assert a1.folder.is_dir() and a1.folder.parent == pages.root
        assert a1.folder.stat().st_mode & 0o777 == 0o700
        pages.close(a1)
        assert not a1.folder.exists() and pages.get(a1.id) is None
        assert pages.open("10.0.0.1") is not None
    finally:
        pages.close_all()
    assert not pages.root.exists()


def test_the_bucket_lets_a_burst_through_then_waits(monkeypatch: pytest.MonkeyPatch) -> None:
    now = [100.0]
    slept: list[float] = []

    async def sleep(seconds: float) -> None:
        slept.append(seconds)
        now[0] += seconds

    monkeypatch.setattr(pages_module.time, "monotonic", lambda: now[0])
    monkeypatch.setattr(pages_module.asyncio, "sleep", sleep)
    bucket = Bucket(rate=4.0, burst=2)

    async def takes(n: int) -> None:
        for _ in range(n):
            await bucket.take()

    asyncio.run(takes(2))
    assert slept == []
    asyncio.run(takes(1))
    assert slept == [0.25]  # a quarter second: one token at 4 a second


@pytest.mark.parametrize(("message", "expected"), [
    ({"text": json.dumps({"type": "edit", "seq": 3, "source": "box"})}, (3, "box")),
    ({"bytes": b"\x00"}, "binary"),
    ({"text": "{"}, "must be JSON"),
    ({"text": "[]"}, "unknown message"),
    ({"text": json.dumps({"type": "run"})}, "unknown message"),
    ({"text": json.dumps({"type": "edit", "seq": True, "source": ""})}, "integer seq"),
    ({"text": json.dumps({"type": "edit", "seq": 1, "source": 5})}, "string source"),
    ({"text": "x" * 101}, "too large"),
])
def test_parse(message: dict, expected: tuple[int, str] | str) -> None:
    result = parse(message, 100)
    if isinstance(expected, tuple):
        assert result == expected
    else:
        assert isinstance(result, str) and expected in result
