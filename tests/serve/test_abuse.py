"""Load and abuse against a real server on 127.0.0.1: each attack gets a clear error, the
server stays up, other pages keep rendering, and nothing is written outside the pages'
temporary folders. Bounded: every wait has a timeout, every loop a fixed count."""

from __future__ import annotations

import base64
import io
import json
import socket
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import pytest
from PIL import Image
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from serve.client import TIMEOUT, edit, errors, open_page
from serve.server import REPO, Server, descendants
from textured import textured_model

STILL = "screen 60 40\nbox 10 30 0 20 20 10\n"
# A white box on black: its pixels are known without a renderer.
BOX_PIXELS = (slice(11, 29), slice(11, 29))


def picture(result: dict) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(result["frames"][0]))))


def files_under(folder: Path) -> set[Path]:
    return {p.relative_to(folder) for p in folder.rglob("*")}


def test_a_still_edit_renders_its_picture(server: Server) -> None:
    with open_page(server.ws) as (ws, hello):
        result = edit(ws, 1, STILL)
    assert result["ok"], result
    image = picture(result)
    assert image.shape == (40, 60, 3)
    assert image[BOX_PIXELS].min() > 0 and image[0, 0].max() == 0
    assert hello["limits"]["seconds"] == 8


def test_twenty_pages_editing_at_once_all_get_their_renders(server: Server) -> None:
    results: dict[int, dict] = {}

    def student(n: int) -> None:
        with open_page(server.ws) as (ws, _):
            for seq in range(1, 4):
                results[n] = edit(ws, seq, f"screen 60 40\nbox {n} 30 0 20 20 10\n")

    threads = [threading.Thread(target=student, args=(n,)) for n in range(20)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=TIMEOUT * 3)
    assert sorted(results) == list(range(20))
    for n, result in results.items():
        assert result["ok"] and result["seq"] == 3
        assert picture(result)[20, n + 1].max() > 0  # the box each page drew, at its place


def test_an_endless_animation_is_stopped_and_others_still_render(server: Server) -> None:
    with open_page(server.ws) as (ws, _), open_page(server.ws) as (other, _):
        too_many = edit(ws, 1, "frames 1000000000\nvary k 0 999999999 0 1\nsphere 0 0 0 9 k\n")
        assert "frames" in errors(too_many)[0]["message"]
        assert errors(too_many)[0]["line"] == 1
        ws.send(json.dumps({"type": "edit", "seq": 2, "source": HEAVY}))
        # While it runs, another page's still renders.
        assert edit(other, 1, STILL)["ok"]
        while (message := json.loads(ws.recv(timeout=TIMEOUT)))["type"] != "result":
            pass
        assert not message["ok"]
        assert "longer than 8 s" in errors(message)[0]["message"]
        assert edit(ws, 3, STILL)["ok"]  # the page goes on


HEAVY = "frames 300\nvary k 0 299 0 1\n" + "torus 250 250 0 100 200 k\n" * 300


def test_a_newer_edit_cancels_the_running_render(server: Server) -> None:
    with open_page(server.ws) as (ws, _):
        assert edit(ws, 1, STILL)["ok"]
        before = descendants(server.process.pid)  # the fork server and the render processes
        ws.send(json.dumps({"type": "edit", "seq": 2, "source": HEAVY}))
        time.sleep(0.5)  # it is rendering now
        result = edit(ws, 3, STILL)  # fails if a result for seq 2 comes first
        assert result["ok"]
        # Its process was killed when the edit came (and a fresh one forked in its place).
        deadline = time.monotonic() + TIMEOUT
        while not before - descendants(server.process.pid) and time.monotonic() < deadline:
            time.sleep(0.05)  # killed at once, reaped by the fork server soon after
        assert len(before - descendants(server.process.pid)) == 1
        with pytest.raises(TimeoutError):  # and the cancelled render never answers
            ws.recv(timeout=1)


def test_a_flood_of_edits_is_coalesced_and_the_last_one_rendered(server: Server) -> None:
    with open_page(server.ws) as (ws, _):
        for seq in range(1, 201):
            ws.send(json.dumps({"type": "edit", "seq": seq,
                                "source": f"screen 60 40\nbox {seq % 40} 30 0 20 20 10\n"}))
        seen = []
        while not seen or seen[-1]["seq"] != 200:
            seen.append(json.loads(ws.recv(timeout=TIMEOUT)))
    assert seen[-1]["ok"] and picture(seen[-1])[20, 1].max() > 0  # box 0: the last edit's
    # At 8 renders a second (bursts of 8), most edits were replaced while they waited.
    assert len(seen) < 100


def test_gif_and_mp4_downloads_of_the_page_animation(server: Server) -> None:
    with open_page(server.ws) as (ws, hello):
        assert hello["mp4"]  # the test extra installs imageio-ffmpeg
        result = edit(ws, 1, "screen 40 30\nframes 5\nbasename a\nvary k 0 4 0 4\n"
                             "move 5 0 0 k\nbox 0 20 0 8 8 1\n")
        assert result["ok"] and len(result["frames"]) == 5
        assert result["knobs"] == {"names": ["k"], "values": [[0.0], [1.0], [2.0], [3.0],
                                                                [4.0]]}
        base = f"{server.url}/api/pages/{hello['page']}/download"
        gif = httpx.get(base + ".gif", timeout=TIMEOUT)
        assert gif.status_code == 200 and gif.headers["content-type"] == "image/gif"
        with Image.open(io.BytesIO(gif.content)) as image:
            assert image.n_frames == 5 and image.size == (40, 30)
        mp4 = httpx.get(base + ".mp4", timeout=TIMEOUT)
        assert mp4.status_code == 200 and mp4.content[4:8] == b"ftyp"
        assert httpx.get(base + ".exe").status_code == 404
        # A second download while one is being made (of a longer animation) is refused.
        assert edit(ws, 2, "frames 40\nvary k 0 39 0 1\n" + "torus 250 250 0 50 150 k\n" * 8
                    )["ok"]
        with ThreadPoolExecutor(2) as pool:
            answers = list(pool.map(lambda _: httpx.get(base + ".gif", timeout=TIMEOUT),
                                    range(2)))
        assert sorted(r.status_code for r in answers) == [200, 429]
    assert not any(p.suffix == ".mp4" for p in server.tmp.rglob("*"))


@pytest.mark.parametrize("line", [
    "save ../escaped.png", "save /tmp/escaped.png", "save ../../../escaped.png",
    "mesh :../../models/octahedron.obj", "mesh :/etc/hostname.obj", "mesh :/etc/passwd",
    "basename ../escaped\nframes 2",
])
def test_paths_that_leave_the_folder_are_refused_with_a_diagnostic(server: Server,
                                                                   line: str) -> None:
    before = files_under(server.cwd), files_under(server.models)
    with open_page(server.ws) as (ws, _):
        result = edit(ws, 1, f"box 0 0 0 1 1 1\n{line}\n")
    assert not result["ok"]
    bad = errors(result)
    assert bad and bad[0]["line"] in (2, 3) and bad[0]["col"] >= 1, bad
    assert (files_under(server.cwd), files_under(server.models)) == before
    assert not any(p.name.startswith("escaped") for p in server.tmp.parent.rglob("*"))


def test_meshes_come_from_the_models_folder_and_the_page_uploads(server: Server) -> None:
    with open_page(server.ws) as (ws, hello):
        page = hello["page"]
        assert edit(ws, 1, "mesh :octahedron.obj\n")["ok"]  # from the models folder
        missing = edit(ws, 2, "mesh :tetrahedron.obj\n")
        assert "not found" in errors(missing)[0]["message"]
        body = (REPO / "tests" / "data" / "tetrahedron.obj").read_bytes()
        r = httpx.post(f"{server.url}/api/pages/{page}/uploads/tetrahedron.obj", content=body)
        assert r.status_code == 200, r.text
        assert edit(ws, 3, "mesh :tetrahedron.obj\n")["ok"]
        for name in ("..%2Fevil.obj", ".hidden.obj", "evil.sh", "..%5Cevil.obj"):
            r = httpx.post(f"{server.url}/api/pages/{page}/uploads/{name}", content=b"v 0 0 0\n")
            assert r.status_code in (400, 404), (name, r.status_code)
    r = httpx.post(f"{server.url}/api/pages/{page}/uploads/late.obj", content=body)
    assert r.status_code == 403  # the page is closed: its folder is gone
    assert not (server.tmp / "evil.obj").exists()


def test_images_and_material_libraries_upload_for_textures(server: Server, tmp_path: Path
                                                           ) -> None:
    textured_model(tmp_path)
    with open_page(server.ws) as (ws, hello):
        page = hello["page"]
        for name in ("model.obj", "model.mtl", "quads.png"):
            r = httpx.post(f"{server.url}/api/pages/{page}/uploads/{name}",
                           content=(tmp_path / name).read_bytes())
            assert r.status_code == 200, (name, r.text)
        reply = edit(ws, 1, "texture quads.png 0 0 0 99 0 0 99 99 0 0 99 0\nmesh :model.obj\n")
        assert reply["ok"], reply
        r = httpx.post(f"{server.url}/api/pages/{page}/uploads/run.sh", content=b"#!/bin/sh")
        assert r.status_code == 400 and ".png" in r.text


def test_a_100_mb_body_is_refused_and_the_server_stays_up(server: Server) -> None:
    with open_page(server.ws) as (ws, hello):
        url = f"{server.url}/api/pages/{hello['page']}/uploads/big.obj"
        chunk = b"v 0 0 0\n" * 131072  # 1 MiB
        try:
            r = httpx.post(url, content=iter([chunk] * 100), timeout=TIMEOUT,
                           headers={"Content-Length": str(100 * len(chunk))})
            assert r.status_code == 413 and "too large" in r.text
        except httpx.TransportError:  # the server closed the connection mid-body: refused
            pass
        assert edit(ws, 1, STILL)["ok"]
    assert all(p.stat().st_size < 2**20 for p in server.tmp.rglob("*") if p.is_file())


def test_malformed_messages_get_an_error_and_the_session_goes_on(server: Server) -> None:
    with open_page(server.ws) as (ws, _):
        for bad in ("not json", json.dumps([1, 2]), json.dumps({"type": "edit", "seq": "x"}),
                    b"\x00\x01binary"):
            ws.send(bad)
            reply = json.loads(ws.recv(timeout=TIMEOUT))
            assert reply["type"] == "error" and reply["message"], reply
        assert edit(ws, 1, STILL)["ok"]
    with open_page(server.ws) as (huge, _):
        huge.send("x" * (2 * 2**20))  # over the message cap: the connection is closed
        with pytest.raises(Exception, match="1009|too big|closed"):
            huge.recv(timeout=TIMEOUT)


def test_a_websocket_from_another_sites_page_is_refused(server: Server) -> None:
    with pytest.raises(InvalidStatus), connect(server.ws, origin="http://evil.example"):
        pass


def test_broken_websocket_frames_close_only_that_connection(server: Server) -> None:
    port = int(server.url.rsplit(":", 1)[1])
    with socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT) as raw:
        raw.sendall(b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                    b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                    b"Sec-WebSocket-Version: 13\r\n\r\n")
        assert b" 101 " in raw.recv(4096)
        raw.sendall(b"\x8f\x80garbage-with-a-reserved-opcode\xff\xff\xff")
        raw.settimeout(TIMEOUT)
        with pytest.raises(OSError):  # closed (a close frame, then EOF) or reset
            while raw.recv(4096):
                pass
            raise ConnectionResetError
    with open_page(server.ws) as (ws, _):
        assert edit(ws, 1, STILL)["ok"]
    assert "Traceback" not in server.log_text()


def test_nothing_is_written_outside_the_temporary_folders(server: Server) -> None:
    with open_page(server.ws) as (ws, _):
        assert edit(ws, 1, STILL + "save picture.png\ndisplay\n")["ok"]
    assert files_under(server.cwd) == set()
    # Only the pages' root and the fork server's socket folder.
    assert all(p.name.startswith(("moviola-serve-", "pymp-")) for p in server.tmp.iterdir())


def test_a_models_missing_library_is_a_warning_naming_the_uploads(server: Server,
                                                                 tmp_path: Path) -> None:
    textured_model(tmp_path)
    with open_page(server.ws) as (ws, hello):
        r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/model.obj",
                       content=(tmp_path / "model.obj").read_bytes())
        assert r.status_code == 200, r.text
        reply = edit(ws, 1, "mesh :model.obj\n")
        assert reply["ok"], reply
        notes = [d["message"] for d in reply["diagnostics"] if d["severity"] == "warning"]
        assert any("material library 'model.mtl' not found in uploads" in n for n in notes)
        assert not any(str(server.tmp) in n for n in notes), notes
