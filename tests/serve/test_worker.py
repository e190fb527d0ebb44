"""What a render process sends back, without one: a large preview waits in a file and its
message stays small, and the server's folders are named as the page knows them."""

from __future__ import annotations

import base64
import json
from pathlib import Path

from moviola.serve.limits import ServeLimits
from moviola.serve.worker import Job, as_the_page_knows, folder_names, reply

LIMITS = ServeLimits(inline_bytes=1000, max_result_bytes=5000)


def preview(tmp_path: Path, pngs: list[bytes]) -> dict:
    job = Job("preview", "", tmp_path, None, LIMITS, file=".results/x.frames")
    return reply(job, {"ok": True, "diagnostics": [], "frames": pngs, "width": 1})


def test_a_small_preview_rides_in_its_message(tmp_path: Path) -> None:
    out = preview(tmp_path, [b"a" * 400, b"b" * 600])
    assert "file" not in out and not (tmp_path / ".results").exists()
    frames = json.loads(out["json"])["frames"]
    assert [base64.b64decode(f) for f in frames] == [b"a" * 400, b"b" * 600]


def test_a_large_preview_waits_in_a_file_and_its_message_stays_small(tmp_path: Path) -> None:
    pngs = [bytes([n]) * 700 for n in range(4)]
    out = preview(tmp_path, pngs)
    assert out["file"] == ".results/x.frames"
    assert (tmp_path / ".results" / "x.frames").read_bytes() == b"".join(pngs)
    message = json.loads(out["json"])
    assert message["frame_bytes"] == [700] * 4 and "frames" not in message
    assert len(out["json"]) < 200


def test_a_preview_past_what_a_page_may_hold_is_an_error(tmp_path: Path) -> None:
    out = preview(tmp_path, [b"x" * 3000, b"y" * 3000])
    message = json.loads(out["json"])
    assert not message["ok"] and "a page may hold" in message["diagnostics"][0]["message"]
    assert not (tmp_path / ".results").exists()


def test_server_folders_are_named_as_the_page_knows_them(tmp_path: Path) -> None:
    page, models = tmp_path / "moviola-serve-1" / "PAGE", tmp_path / "models"
    page.mkdir(parents=True)
    models.mkdir()
    (tmp_path / "models-link").symlink_to(models)
    job = Job("preview", "", page, tmp_path / "models-link", LIMITS)
    names = folder_names(job)
    said = (f"tried: {page}/a.obj, {page}/obj/a.obj, {tmp_path}/models-link/a.obj; "
            f"{models}/a.obj: corrupt; in {page}")
    assert as_the_page_knows(said, names) == ("tried: uploads/a.obj, uploads/obj/a.obj, "
                                              "models/a.obj; models/a.obj: corrupt; in uploads")
