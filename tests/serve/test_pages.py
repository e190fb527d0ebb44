"""The pages' bookkeeping, the fair turns at the render processes, the host check and the
websocket message parser, without a server."""

from __future__ import annotations

import asyncio
import json
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from starlette.datastructures import Headers

from moviola.serve import pages as pages_module
from moviola.serve import session
from moviola.serve.hosts import AllowedHosts
from moviola.serve.limits import ServeLimits
from moviola.serve.pages import CLOSED_FOR_ROOM, CLOSED_IDLE, Bucket, Page, Pages, client_of
from moviola.serve.session import parse
from moviola.serve.turns import Turns
from moviola.serve.uploads import name_problem


def opened(pages: Pages, client: str, token: str | None = None) -> Page:
    page = pages.open(client, token)
    assert isinstance(page, Page), page
    return page


def test_pages_are_capped_per_client() -> None:
    pages = Pages(ServeLimits(max_pages=3, max_pages_per_client=2))
    try:
        a1, a2 = opened(pages, "10.0.0.1"), opened(pages, "10.0.0.1")
        assert a1.id != a2.id
        assert "from your address (2)" in str(pages.open("10.0.0.1"))
        assert a1.folder.is_dir() and a1.folder.parent == pages.root
        assert a1.folder.stat().st_mode & 0o777 == 0o700
        pages.close(a1)
        assert not a1.folder.exists() and pages.get(a1.id) is None
        opened(pages, "10.0.0.1")
    finally:
        pages.close_all()
    assert not pages.root.exists()


def test_a_full_server_makes_room_from_the_client_holding_the_most() -> None:
    pages = Pages(ServeLimits(max_pages=4, max_pages_per_client=3))
    hung_up: dict[str, tuple[int, str]] = {}
    try:
        held = [opened(pages, "10.0.0.1") for _ in range(3)]
        for page in held:
            page.hangup = lambda code, reason, page=page: hung_up.update({page.id: (code, reason)})
        held[1].last_active -= 10  # the middle one is idle longest
        b = opened(pages, "10.0.0.2")  # the fourth: full now
        newcomer = opened(pages, "10.0.0.3")  # takes the idle page of 10.0.0.1
        assert list(hung_up) == [held[1].id] and hung_up[held[1].id][0] == CLOSED_FOR_ROOM
        assert pages.get(held[1].id) is None and not held[1].folder.exists()
        assert pages.get(newcomer.id) is newcomer and pages.get(b.id) is b
        opened(pages, "10.0.0.4")  # 10.0.0.1 holds 2, more than 1: it gives one more
        assert len(hung_up) == 2
        # One each: the client with the most holds no more than a newcomer would: no room.
        refused = pages.open("10.0.0.5")
        assert isinstance(refused, str) and "too many pages open on this server (4)" in refused
    finally:
        pages.close_all()


def test_several_tokens_are_each_capped_like_a_client() -> None:
    pages = Pages(ServeLimits(max_pages_per_client=2), per_token=True)
    try:
        opened(pages, "10.0.0.1", "token-a"), opened(pages, "10.0.0.2", "token-a")
        assert "with this token (2)" in str(pages.open("10.0.0.3", "token-a"))
        opened(pages, "10.0.0.3", "token-b")
    finally:
        pages.close_all()


def test_idle_pages_are_closed(monkeypatch: pytest.MonkeyPatch) -> None:
    now = [1000.0]
    monkeypatch.setattr(pages_module.time, "monotonic", lambda: now[0])
    pages = Pages(ServeLimits(idle_seconds=60))
    codes: list[int] = []
    try:
        quiet, busy = opened(pages, "10.0.0.1"), opened(pages, "10.0.0.1")
        quiet.hangup = lambda code, reason: codes.append(code)
        now[0] += 50
        busy.touch()
        now[0] += 20
        pages.idle()
        assert codes == [CLOSED_IDLE] and pages.get(quiet.id) is None
        assert pages.get(busy.id) is busy
    finally:
        pages.close_all()


def test_uploads_reserve_their_bytes_before_they_come(tmp_path: Path) -> None:
    page = Page("p", tmp_path, ServeLimits(max_body_bytes=4, max_uploads_bytes=10), "c", None)
    assert page.upload_room() == 4 and page.reserve(4) and page.reserve(4)
    assert page.upload_room() == 2 and not page.reserve(3) and page.reserve(2)
    assert page.upload_room() == 0
    page.reserved -= 4  # one ended without storing anything
    page.uploads["a.obj"] = 3
    assert page.upload_room() == 1


@pytest.mark.parametrize(("address", "client"), [
    ("10.1.2.3", "10.1.2.3"), ("::ffff:10.1.2.3", "10.1.2.3"),
    ("2001:db8:1:2:aaaa::1", "2001:db8:1:2::/64"), ("2001:db8:1:2:bbbb::9", "2001:db8:1:2::/64"),
    ("testclient", "testclient")])
def test_a_client_is_an_address_or_a_network(address: str, client: str) -> None:
    assert client_of(address) == client


def fake_clock(monkeypatch: pytest.MonkeyPatch) -> list[float]:
    """The pages' clock, moved on by each sleep instead of waiting; the sleeps asked for."""
    now = [100.0]
    slept: list[float] = []

    async def sleep(seconds: float) -> None:
        slept.append(seconds)
        now[0] += seconds

    monkeypatch.setattr(pages_module.time, "monotonic", lambda: now[0])
    monkeypatch.setattr(pages_module.asyncio, "sleep", sleep)
    return slept


def test_the_bucket_lets_a_burst_through_then_waits(monkeypatch: pytest.MonkeyPatch) -> None:
    slept = fake_clock(monkeypatch)
    bucket = Bucket(rate=4.0, burst=2)

    async def takes(n: int) -> None:
        for _ in range(n):
            await bucket.take()

    asyncio.run(takes(2))
    assert slept == []
    asyncio.run(takes(1))
    assert slept == [0.25]  # a quarter second: one token at 4 a second


class FakeSocket:
    """A page's websocket that brings ``messages`` and then goes away."""

    def __init__(self, messages: list[str]) -> None:
        self.messages = messages
        self.sent: list[dict] = []

    async def send_json(self, data: dict) -> None:
        self.sent.append(data)

    async def receive(self) -> dict:
        if not self.messages:
            return {"type": "websocket.disconnect"}
        return {"type": "websocket.receive", "text": self.messages.pop(0)}


def test_a_flood_of_messages_is_read_no_faster_than_the_page_may_bring(
        monkeypatch: pytest.MonkeyPatch) -> None:
    slept = fake_clock(monkeypatch)
    limits = ServeLimits(received_bytes_per_second=2**20)
    pages = Pages(limits)
    page = opened(pages, "127.0.0.1")
    flood = ["x" * 2**18] * 12  # 3 MiB of messages that are no edits
    ws = FakeSocket(list(flood))
    try:
        asyncio.run(session.run(ws, page, None, None, limits, False))  # type: ignore[arg-type]
    finally:
        pages.close_all()
    assert [m["type"] for m in ws.sent] == ["hello"] + ["error"] * 12
    assert sum(slept) == pytest.approx(2.0)  # the first MiB at once, then a MiB a second


def test_clients_take_turns_and_the_last_process_waits_for_a_newcomer() -> None:
    async def scenario() -> list[tuple[str, str]]:
        turns: Turns[str] = Turns()
        given: list[tuple[str, str]] = []
        waiting = [(c, turns.wait(c)) for c in ("a", "a", "a", "a", "b", "b")]
        for process in ("p1", "p2", "p3"):
            turns.give(process)
        await asyncio.sleep(0)
        given += [(c, f.result()) for c, f in waiting if f.done()]
        # a took p1, b p2; a may not take p3, the last free one, while it renders.
        assert given == [("a", "p1"), ("b", "p2")] and turns.free == 1
        late = turns.wait("c")  # a newcomer: it gets p3 at once
        assert late.done() and late.result() == "p3"
        turns.done("a")
        turns.give("p1")  # a's render ended: a and b take turns
        turns.done("b")
        turns.give("p2")
        await asyncio.sleep(0)
        return [(c, f.result()) for c, f in waiting if f.done()]

    assert asyncio.run(scenario()) == [("a", "p1"), ("a", "p1"), ("b", "p2"), ("b", "p2")]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.one_of(st.tuples(st.just("wait"), st.sampled_from("abc")),
                          st.tuples(st.just("end"), st.integers(0, 5)),
                          st.tuples(st.just("cancel"), st.integers(0, 20))), max_size=60),
       st.integers(1, 4))
def test_turns_keep_their_rules(steps: list[tuple[str, object]], processes: int) -> None:
    """Whatever arrives, ends or is cancelled: a process is given to one render at a time;
    each client's renders are served in the order they came; no render waits that could be
    given a free process; and no client holds the last process while it has one (so it
    never holds them all)."""

    async def run() -> None:
        turns: Turns[int] = Turns()
        for p in range(processes):
            turns.give(p)
        waiting: list[tuple[str, asyncio.Future[int]]] = []
        running: list[tuple[str, int]] = []
        came: dict[str, list[asyncio.Future[int]]] = {}  # each client's renders, in order
        for kind, arg in steps:
            if kind == "wait":
                waiting.append((str(arg), turns.wait(str(arg))))
                came.setdefault(str(arg), []).append(waiting[-1][1])
            elif kind == "end" and running:
                client, process = running.pop(int(arg) % len(running))
                turns.done(client)
                turns.give(process)
            elif kind == "cancel" and waiting:
                waiting[int(arg) % len(waiting)][1].cancel()
            for client, future in [w for w in waiting if w[1].done()]:
                if not future.cancelled():
                    running.append((client, future.result()))
            waiting = [w for w in waiting if not w[1].done()]
            for renders in came.values():  # those served are the first that came
                kept = [f.done() for f in renders if not f.cancelled()]
                assert kept == sorted(kept, reverse=True)
            held = Counter(c for c, _ in running)
            processes_held = [p for _, p in running]
            assert len(set(processes_held)) == len(processes_held)
            assert turns.free + len(running) == processes
            assert all(n <= max(1, processes - 1) for n in held.values()), held
            assert not any(turns.free > 1 or (turns.free and not held[c]) for c, _ in waiting)

    asyncio.run(run())


@pytest.mark.parametrize(("host", "origin", "refused"), [
    ("127.0.0.1:8000", None, None), ("localhost:8000", "http://localhost:8000", None),
    ("[::1]:8000", None, None), ("a.localhost", None, None), ("Class.Example:80", None, None),
    ("evil.example:8000", "http://evil.example:8000", "does not answer"),
    ("127.0.0.1:8000", "http://evil.example", "another site"),
    ("127.0.0.1:8000", "http://127.0.0.1:9999", "another site"),
    ("127.0.0.1:8000", "null", "another site"), ("", None, "does not answer"),
    ("127.0.0.1:port", None, "does not answer"), ("127.0.0.1.nip.io", None, "does not answer"),
    # What urlsplit would read as 127.0.0.1, and no browser sends: a user part, a path.
    ("evil.example@127.0.0.1:8000", None, "does not answer"),
    ("127.0.0.1/evil.example:8000", None, "does not answer"),
    ("127.0.0.1:8000#@evil.example", None, "does not answer"),
    ("127.0.0.1:99999", None, "does not answer")])
def test_the_hosts_served(host: str, origin: str | None, refused: str | None) -> None:
    hosts = AllowedHosts.of(["class.example"])
    headers = Headers({"host": host, **({"origin": origin} if origin else {})})
    said = hosts.refusal(headers)
    assert (said is None) if refused is None else (said is not None and refused in said)


@pytest.mark.parametrize(("name", "problem"), [
    ("tet.obj", None), ("T e t.STL", None), ("a\x00b.obj", "plain file name"),
    ("a/b.obj", "plain file name"), (".hidden.obj", "plain file name"),
    ("x" * 252 + ".obj", "plain file name"), ("ok.sh", "uploads are mesh files"), ("", "plain")])
def test_upload_names(name: str, problem: str | None) -> None:
    said = name_problem(name)
    assert (said is None) if problem is None else (said is not None and problem in said)


@pytest.mark.parametrize(("message", "expected"), [
    ({"text": json.dumps({"type": "edit", "seq": 3, "source": "box"})}, (3, "box", None, None)),
    ({"text": json.dumps({"type": "edit", "seq": 3, "source": "box", "view": "depth",
                          "until_line": 2})}, (3, "box", "depth", 2)),
    ({"text": json.dumps({"type": "edit", "seq": 3, "source": "", "view": "x"})}, "view is"),
    ({"text": json.dumps({"type": "edit", "seq": 3, "source": "", "until_line": "2"})},
     "until_line is a line number"),
    ({"text": json.dumps({"type": "pickmap", "seq": 4, "frame": 2})}, (4, 2)),
    ({"text": json.dumps({"type": "pickmap", "seq": 4, "frame": -1})}, "frame number"),
    ({"bytes": b"\x00"}, "binary"),
    ({"text": "{"}, "must be JSON"),
    ({"text": "[" * 5000 + "]" * 5000}, "must be JSON"),
    ({"text": "\udcff{}"}, "must be UTF-8"),
    ({"text": "[]"}, "unknown message"),
    ({"text": json.dumps({"type": "run"})}, "unknown message"),
    ({"text": json.dumps({"type": "edit", "seq": True, "source": ""})}, "integer seq"),
    ({"text": json.dumps({"type": "edit", "seq": 1, "source": 5})}, "string source"),
    ({"text": "x" * 101}, "too large"),
])
def test_parse(message: dict, expected: tuple[int, str] | str) -> None:
    result = parse(message, 100 if message.get("text") == "x" * 101 else 10**6)
    if isinstance(expected, tuple):
        assert result == expected
    else:
        assert isinstance(result, str) and expected in result

