"""The server the browser, load and abuse tests share (see ``server.py``)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from serve.server import Server, start, stop


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    running = start(tmp_path_factory.mktemp("serve"), "--render-seconds", "8",
                    "--held-seconds", "3")
    yield running
    stop(running)
