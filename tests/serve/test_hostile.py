"""A hostile client against the shared real server: rebinding, quota races, slow and half-open
connections, bad bytes, and probes for files. Each gets a clear answer, the server's log gets
no traceback, and nothing is stored or held past its bound."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import re
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest
from PIL import Image

from serve.client import TIMEOUT, edit, errors, open_page
from serve.server import Server
from serve.test_load import noise_mesh

STILL = "screen 60 40\nbox 10 30 0 20 20 10\n"


@pytest.fixture
def quiet_log(server: Server) -> Iterator[None]:
    """The test leaves no traceback in the server's log."""
    yield
    assert "Traceback" not in server.log_text(), server.log_text()


def raw_request(server: Server, head: str, wait: float = TIMEOUT) -> bytes:
    """What the server answers to ``head`` sent as it is, until it closes the connection."""
    with socket.create_connection(("127.0.0.1", server.port), timeout=wait) as raw:
        raw.sendall(head.replace("\n", "\r\n").encode())
        answer = b""
        while chunk := raw.recv(65536):
            answer += chunk
    return answer


REBINDING = """GET /ws HTTP/1.1
Host: evil.example:{port}
Origin: http://evil.example:{port}
Connection: Upgrade
Upgrade: websocket
Sec-WebSocket-Version: 13
Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==

"""


def test_a_rebinding_request_is_refused_before_the_websocket_opens(
        server: Server, quiet_log: None) -> None:
    answer = raw_request(server, REBINDING.format(port=server.port))
    assert answer.startswith(b"HTTP/1.1 403 "), answer[:200]
    assert b"does not answer to the host name 'evil.example:" in answer
    assert b"101" not in answer.split(b"\r\n", 1)[0]
    for path in ("/", "/api/health", "/api/examples", "/static/editor.js"):
        r = httpx.get(server.url + path, headers={"Host": f"evil.example:{server.port}"})
        assert r.status_code == 403 and "does not answer" in r.text, path


@pytest.mark.parametrize("host", ["localhost", "127.0.0.1", "127.0.0.9", "[::1]",
                                  "class.localhost", "LOCALHOST."])
def test_loopback_names_and_addresses_are_served(server: Server, host: str) -> None:
    r = httpx.get(server.url + "/", headers={"Host": f"{host}:{server.port}"})
    assert r.status_code == 200


@pytest.mark.parametrize(("host", "origin"), [
    ("127.0.0.1:{port}", "http://evil.example"),
    ("127.0.0.1:{port}", "http://127.0.0.1:1"),  # another program's page on this machine
    ("127.0.0.1:{port}", "null"),
    ("127.0.0.1.evil.example:{port}", "http://127.0.0.1.evil.example:{port}"),
    ("", ""),
])
def test_other_sites_and_odd_hosts_are_refused_on_every_route(
        server: Server, host: str, origin: str, quiet_log: None) -> None:
    headers = {"Host": host.format(port=server.port)}
    if origin:
        headers["Origin"] = origin.format(port=server.port)
    for method, path in (("GET", "/"), ("POST", "/api/pages/x/uploads/a.obj")):
        r = httpx.request(method, server.url + path, headers=headers, content=b"v 0 0 0\n")
        assert r.status_code == 403, (method, path, r.text)


@pytest.mark.parametrize("hosts", [
    ["127.0.0.1:{port}", "evil.example:{port}"],  # the guard must not read only the first
    ["evil.example@127.0.0.1:{port}"], ["127.0.0.1/evil.example:{port}"]])
def test_a_host_that_no_browser_sends_is_refused(server: Server, hosts: list[str],
                                                 quiet_log: None) -> None:
    lines = "".join(f"Host: {h.format(port=server.port)}\n" for h in hosts)
    answer = raw_request(server, f"GET /ws HTTP/1.1\n{lines}Connection: Upgrade\n"
                         "Upgrade: websocket\nSec-WebSocket-Version: 13\n"
                         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\n\n")
    assert answer.startswith(b"HTTP/1.1 4"), answer[:200]
    assert b"101" not in answer.split(b"\r\n", 1)[0]


def test_health_says_nothing_about_the_pages(server: Server) -> None:
    with open_page(server.ws), open_page(server.ws):
        assert httpx.get(server.url + "/api/health").json() == {"ok": True}


def test_half_open_connections_are_closed(server: Server, quiet_log: None) -> None:
    # A connection that never says anything, and a head that never ends: both closed (after
    # the 10 s a head may take), neither answered.
    with socket.create_connection(("127.0.0.1", server.port), timeout=TIMEOUT) as silent:
        assert raw_request(server, "GET / HTTP/1.1\nHost: 127.0.0.1") == b""
        assert silent.recv(1) == b""


def test_a_flood_of_connections_from_one_client_is_cut_at_its_cap(
        server: Server, quiet_log: None) -> None:
    with contextlib.ExitStack() as held:
        for _ in range(256):
            held.enter_context(socket.create_connection(("127.0.0.1", server.port),
                                                        source_address=("127.0.0.6", 0)))
        with socket.create_connection(("127.0.0.1", server.port), timeout=5,
                                      source_address=("127.0.0.6", 0)) as extra:
            assert extra.recv(1) == b""  # closed as it opened, not after the head's 10 s
        with open_page(server.ws, "127.0.0.7") as (ws, _):  # another client: served
            assert edit(ws, 1, STILL)["ok"]


def test_a_peer_that_pings_and_never_reads_is_cut_off(server: Server, quiet_log: None) -> None:
    raw = socket.socket()
    raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    raw.connect(("127.0.0.1", server.port))
    with raw:
        raw.sendall(b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                    b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                    b"Sec-WebSocket-Version: 13\r\n\r\n")
        ping = b"\x89\xfd" + b"\x00" * 4 + b"p" * 125  # a masked ping, 125 bytes, mask 0
        raw.settimeout(TIMEOUT)
        with pytest.raises(OSError):  # reset, once the server stops holding its pongs
            for _ in range(100_000):
                raw.sendall(ping * 64)
    with open_page(server.ws) as (ws, _):
        assert edit(ws, 1, STILL)["ok"]


def page_folder(server: Server, page: str) -> Path:
    (folder,) = server.tmp.glob(f"moviola-serve-*/{page}")
    return folder


def slow_body(chunks: int, size: int = 512 * 1024, pause: float = 0.05) -> Iterator[bytes]:
    for _ in range(chunks):
        time.sleep(pause)
        yield b"v 0 0 0\n" * (size // 8)


@pytest.mark.parametrize("declared", [True, False], ids=["content-length", "chunked"])
def test_uploads_at_once_cannot_pass_the_quota(server: Server, declared: bool,
                                               quiet_log: None) -> None:
    with open_page(server.ws) as (_, hello):
        answers: list[int] = []

        def upload(n: int) -> None:
            headers = {"Content-Length": str(4 * 2**20)} if declared else {}
            url = f"{server.url}/api/pages/{hello['page']}/uploads/m{n}.obj"
            try:
                answers.append(httpx.post(url, content=slow_body(8), headers=headers,
                                          timeout=TIMEOUT).status_code)
            except httpx.TransportError:  # refused, and cut off while its body still came
                answers.append(413)

        threads = [threading.Thread(target=upload, args=(n,)) for n in range(12)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=TIMEOUT)
        assert sorted(answers) == [200] * 4 + [413] * 8, answers
        stored = [p for p in page_folder(server, hello["page"]).iterdir() if p.is_file()]
        assert len(stored) == 4 and sum(p.stat().st_size for p in stored) == 16 * 2**20


def test_an_upload_streams_to_disk_and_a_cut_one_leaves_nothing(server: Server,
                                                                quiet_log: None) -> None:
    with open_page(server.ws) as (ws, hello):
        folder = page_folder(server, hello["page"])
        seen: list[int] = []

        def body() -> Iterator[bytes]:
            yield from slow_body(4)
            deadline = time.monotonic() + TIMEOUT
            while not seen and time.monotonic() < deadline:  # on disk while it comes
                seen.extend(size for p in folder.glob(".big.obj.*.part")
                            if (size := p.stat().st_size) >= 2**20)
                time.sleep(0.05)
            yield from slow_body(2)

        url = f"{server.url}/api/pages/{hello['page']}/uploads/big.obj"
        assert httpx.post(url, content=body(), timeout=TIMEOUT).status_code == 200
        assert seen
        assert (folder / "big.obj").stat().st_size == 3 * 2**20
        # A body cut off mid-way: no file, no temporary file, and the quota is whole again.
        with socket.create_connection(("127.0.0.1", server.port), timeout=TIMEOUT) as raw:
            raw.sendall(f"POST /api/pages/{hello['page']}/uploads/cut.obj HTTP/1.1\r\n"
                        f"Host: 127.0.0.1\r\nContent-Length: {2**20}\r\n\r\n".encode()
                        + b"v 0 0 0\n" * 1000)
        assert edit(ws, 1, STILL)["ok"]
        deadline = time.monotonic() + TIMEOUT
        while any(folder.glob(".cut.obj*")) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert sorted(p.name for p in folder.iterdir()) == ["big.obj"]
        r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/next.obj",
                       content=b"v 0 0 0\n" * (2**20 // 8))
        assert r.status_code == 200  # 3 MiB stored: 13 left


@pytest.mark.parametrize(("name", "said"), [
    ("a%00b.obj", "'a\\x00b.obj' is not a plain file name"),
    ("a%0Ab.obj", "not a plain file name"),
    ("a%7Fb.obj", "not a plain file name"),
    ("x" * 300 + ".obj", "not a plain file name"),
    # Its temporary file (".NAME.XXXXXXXX.part") would pass the system's 255 bytes.
    ("x" * 237 + ".obj", "not a plain file name: more than 240 bytes"),
    ("\u00e9" * 119 + ".obj", "not a plain file name: more than 240 bytes"),
    ("evil.sh", "uploads are mesh files, material libraries and images"),
])
def test_bad_upload_names_get_400_and_their_reason(server: Server, name: str, said: str,
                                                   quiet_log: None) -> None:
    with open_page(server.ws) as (_, hello):
        r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/{name}",
                       content=b"v 0 0 0\n")
    assert r.status_code == 400 and said in r.text, r.text


def test_the_longest_name_is_stored(server: Server, quiet_log: None) -> None:
    with open_page(server.ws) as (_, hello):
        name = "x" * 236 + ".obj"  # 240 bytes
        r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/{name}",
                       content=b"v 0 0 0\n")
    assert r.status_code == 200 and r.json() == {"name": name, "bytes": 8}, r.text


def test_a_page_uploads_so_many_files(server: Server, quiet_log: None) -> None:
    with open_page(server.ws) as (_, hello):
        base = f"{server.url}/api/pages/{hello['page']}/uploads"
        with httpx.Client() as client:
            codes = [client.post(f"{base}/m{n}.obj", content=b"v 0 0 0\n").status_code
                     for n in range(65)]
            again = client.post(f"{base}/m0.obj", content=b"v 1 1 1\n")  # replaces one
        assert codes == [200] * 64 + [413] and again.status_code == 200


def pictures(result: dict, fetched: bytes) -> list[np.ndarray]:
    out, at = [], 0
    for size in result["frame_bytes"]:
        out.append(np.asarray(Image.open(io.BytesIO(fetched[at:at + size]))))
        at += size
    assert at == len(fetched)
    return out


# Twenty-four frames of nine turning tori: about 600 kB of PNG, more than a message carries.
SPINNING = ("screen 400 400\nframes 24\nbasename spin\nvary k 0 23 0 1\nshading phong\n"
            "move 200 200 0\nrotate y 360 k\n"
            + "".join(f"torus {x} {y} 0 20 40\n" for x in (-120, 0, 120) for y in (-120, 0, 120)))


def test_a_large_result_is_fetched_over_http_and_dropped_when_superseded(
        server: Server, quiet_log: None) -> None:
    with open_page(server.ws) as (ws, hello):
        result = edit(ws, 1, SPINNING)
        assert result["ok"] and "frames" not in result, result.get("diagnostics")
        assert sum(result["frame_bytes"]) > 512 * 1024 and len(result["frame_bytes"]) == 24
        url = server.url + result["frames_url"]
        frames = pictures(result, httpx.get(url, timeout=TIMEOUT).content)
        assert all(f.shape == (400, 400, 3) for f in frames) and frames[0].max() > 0
        assert not np.array_equal(frames[0], frames[10])  # it turns
        small = edit(ws, 2, STILL)
        assert len(small["frames"]) == 1 and "frames_url" not in small
        assert httpx.get(url).status_code == 404
        assert list((page_folder(server, hello["page"]) / ".results").iterdir()) == []
        other = f"{server.url}/api/pages/{hello['page']}/frames/../../../etc/passwd"
        assert httpx.get(other).status_code == 404


def files_open(pid: int, folder: str) -> int:
    """How many files under ``folder`` (a part of their path) process ``pid`` holds open."""
    held = 0
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with contextlib.suppress(OSError):
            held += folder in str(fd.readlink())
    return held


def test_readers_that_stop_hold_neither_their_connection_nor_the_file(
        server: Server, quiet_log: None) -> None:
    noise_mesh(server.models / "noise-held.obj", 1200)
    # Twenty-four 1024x1024 frames of hardly compressible lines: about 8 MB of PNG, more
    # than the kernel's buffers of a connection take.
    script = ("frames 24\nbasename n\nvary k 0 23 0 1\nmove 8 0 0 k\nscreen 1024 1024\n"
              "shading wireframe\nmesh :noise-held.obj\n")
    try:
        with open_page(server.ws) as (ws, _), contextlib.ExitStack() as held:
            result = edit(ws, 1, script)
            assert sum(result["frame_bytes"]) > 6 * 2**20, result.get("diagnostics")
            readers = []
            for _ in range(3):
                reader = held.enter_context(socket.socket())
                reader.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
                reader.connect(("127.0.0.1", server.port))
                reader.sendall(f"GET {result['frames_url']} HTTP/1.1\r\nHost: 127.0.0.1"
                               "\r\n\r\n".encode())
                readers.append(reader)
            # Reading nothing, they are cut off once they have held the server back 3 s (the
            # shared server's bound), and the file is let go: all they ever get is what the
            # kernel buffered.
            deadline = time.monotonic() + TIMEOUT
            while (files_open(server.process.pid, ".results") < len(readers)
                   and time.monotonic() < deadline):  # each answer under way, its file open
                time.sleep(0.01)
            assert files_open(server.process.pid, ".results") == len(readers)
            while files_open(server.process.pid, ".results") and time.monotonic() < deadline:
                time.sleep(0.05)
            assert files_open(server.process.pid, ".results") == 0
            for reader in readers:
                reader.settimeout(TIMEOUT)
                got = b""
                with contextlib.suppress(ConnectionResetError):
                    while chunk := reader.recv(1 << 20):
                        got += chunk
                assert len(got) < sum(result["frame_bytes"])
            assert edit(ws, 2, STILL)["ok"]
    finally:
        (server.models / "noise-held.obj").unlink()


def test_bad_messages_get_an_error_reply_and_the_session_goes_on(server: Server,
                                                                  quiet_log: None) -> None:
    with open_page(server.ws) as (ws, _):
        for bad, said in (("[" * 1000 + "]" * 1000, "must be JSON"),
                          ('{"a":' * 1000 + "1" + "}" * 1000, "must be JSON"),
                          ('{"type": "edit", "seq": NaN, "source": ""}', "integer seq"),
                          (b"\xff\xfe{not utf-8", "must be UTF-8"),
                          ('{"type": "edit", "seq": 1, "source": "\\ud800"}', "")):
            ws.send(bad, text=True)
            reply = json.loads(ws.recv(timeout=TIMEOUT))
            if said:
                assert reply["type"] == "error" and said in reply["message"], reply
            else:  # an escaped lone surrogate is JSON's own: a script, with an error in it
                assert reply["type"] == "result" and not reply["ok"]
        assert edit(ws, 2, STILL)["ok"]


def test_a_file_outside_gets_the_same_answer_whether_it_exists_or_not(
        server: Server, quiet_log: None) -> None:
    root = server.cwd.parent
    secret = root / "Secret.off"  # found, if at all, only by its other case
    secret.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    (server.models / "link-in.off").symlink_to(secret)
    (server.models / "dangling.off").symlink_to(root / "missing.off")
    probes = [f"{root}/secret.off", f"{root}/missing.off", "../../../secret.off",
              "../../../missing.off", "link-in.off", "dangling.off"]
    try:
        with open_page(server.ws) as (ws, _):
            said = []
            for n, name in enumerate(probes):
                (error,) = errors(edit(ws, n + 1, f"mesh :{name}\n"))
                said.append((re.sub(r"'[^']*'", "NAME", error["message"]), error["hint"]))
                shown = json.dumps({**error, "message": said[-1][0]})
                assert str(root) not in shown and "Secret" not in shown, shown
        assert len(set(said)) == 1, said
        assert "outside the folders a script may read" in said[0][0]
    finally:
        for path in (secret, server.models / "link-in.off", server.models / "dangling.off"):
            path.unlink()


def test_messages_name_files_as_the_page_knows_them(server: Server, quiet_log: None) -> None:
    with open_page(server.ws) as (ws, hello):
        (missing,) = errors(edit(ws, 1, "mesh :nowhere.obj\n"))
        assert "uploads/nowhere.obj" in missing["hint"] and "models/nowhere.obj" in missing["hint"]
        r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/broken.obj",
                       content=b"v 0 0 0\nf 1 2 3\n")
        assert r.status_code == 200
        (broken,) = errors(edit(ws, 2, "mesh :broken.obj\n"))
        assert broken["message"].startswith("uploads/broken.obj: "), broken
        for said in (missing, broken):
            text = json.dumps(said)
            assert str(server.tmp) not in text and str(server.models) not in text
            assert "moviola-serve-" not in text


FLAG = re.compile(r"(?:^|(?<=[\s(]))--?[a-z]")


def test_advice_is_what_a_page_can_take_never_a_command_line_flag(
        server: Server, quiet_log: None) -> None:
    with open_page(server.ws) as (ws, hello):
        mesh = b"v 0 0 0\nv 100 0 0\nv 0 100 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
        for name, body in (("lib.obj", b"mtllib /etc/outside.mtl\n" + mesh),
                           ("img.mtl", b"newmtl m\nmap_Kd ../../../outside.png\n"),
                           ("img.obj", b"mtllib img.mtl\nusemtl m\n" + mesh)):
            r = httpx.post(f"{server.url}/api/pages/{hello['page']}/uploads/{name}",
                           content=body)
            assert r.status_code == 200
        said = []
        for n, script in enumerate(("mesh :/etc/outside.obj\n", "mesh :lib.obj\n",
                                    "mesh :img.obj\n", "box 0 0 0 1 1 1\nsave /tmp/x.png\n",
                                    "frames 301\n", "screen 2000 2000\n",
                                    "frames 300\nbasename ../../x\n")):
            result = edit(ws, n + 1, script)
            assert result["diagnostics"], script
            said += [(script, d["message"], d["hint"]) for d in result["diagnostics"]]
    for script, message, hint in said:
        assert not FLAG.search(message) and not FLAG.search(hint or ""), (script, message, hint)
    assert any("the server sets this limit" in (hint or "") for _, _, hint in said), said
    assert any("read files from its uploads and the models folder" in (hint or "")
               for _, _, hint in said), said


def test_a_picture_drawn_for_the_page_address(server: Server) -> None:
    html = httpx.get(server.url + "/", params={"script": STILL}, timeout=TIMEOUT).text
    src = html.split('<img id="initial" src="', 1)[1].split('"', 1)[0]
    png = base64.b64decode(src.removeprefix("data:image/png;base64,"))
    image = np.asarray(Image.open(io.BytesIO(png)))
    assert image.shape == (40, 60, 3) and image[20, 20].max() > 0 and image[0, 0].max() == 0
    plain = httpx.get(server.url + "/", params={"script": "bxo 1 2 3"}).text
    assert '<img id="initial" hidden' in plain  # a script with errors: the page says them
