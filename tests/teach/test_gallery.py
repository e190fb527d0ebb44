"""``moviola gallery``: a card for every script, each repository's meshes found, a time limit,
and reruns that make only the cards whose inputs changed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from moviola.teach import gallery, links
from moviola.teach.cards import Budget, Card, CardJob, make_card

CUBE = """v 0 0 0\nv 60 0 0\nv 60 60 0\nv 0 60 0\nv 0 0 -60\nv 60 0 -60\nv 60 60 -60
v 0 60 -60\nf 1 2 3 4\nf 8 7 6 5\nf 4 3 7 8\nf 5 1 4 8\nf 5 6 2 1\nf 2 6 7 3\n"""
SLOW = "frames 400 basename slow\nvary k 0 399 0 1\nrotate y 360 k\n" + \
       "sphere 250 250 0 200\n" * 12
BUDGET = Budget(seconds=20, memory_mib=2048, steps=30)


def _class(root: Path) -> Path:
    files = {
        "alice/.git/HEAD": "ref: refs/heads/main\n",
        "alice/robot.mdl": "box 100 400 0 300 300 50\nsave robot.png\n",
        "alice/anim.mdl": "frames 5 basename a\nvary k 0 4 0 1\nmove 200 0 0 k\n"
                          "sphere 100 250 0 50\n",
        "alice/models/cube.obj": CUBE,
        "alice/scenes/cube.mdl": "move 200 200 0\nmesh :cube\n",
        "bob/bad.mdl": "sphere 250 250 a 0\nsphere 250 250 0 100\n",
        "bob/own.mdl": "tetra 1 2 3\nsphere 250 250 0 100\n",
        "bob/notes.txt": "not a script",
        ".hidden/x.mdl": "sphere 0 0 0 1\n",
    }
    for rel, text in files.items():
        path = root / "class" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / "class"


def _opened(path: Path) -> tuple[tuple[int, int], int, np.ndarray]:
    """Size, frame count and (first frame's) pixels of an image file."""
    with Image.open(path) as im:
        return im.size, getattr(im, "n_frames", 1), np.asarray(im.convert("RGB"))


def _cards(summary: gallery.Summary) -> dict[str, Card]:
    return {f"{c.folder}/{c.name}": c for c in summary.cards}


def test_every_script_gets_a_card_and_a_rerun_keeps_them(tmp_path: Path) -> None:
    folder = _class(tmp_path)
    site = tmp_path / "site"
    first = gallery.make([folder], site, BUDGET, workers=2, playground="http://x/")
    cards = _cards(first)
    assert sorted(cards) == ["class/alice/anim.mdl", "class/alice/robot.mdl",
                             "class/alice/scenes/cube.mdl", "class/bob/bad.mdl",
                             "class/bob/own.mdl"]
    assert {k: c.status for k, c in cards.items()} == {
        "class/alice/anim.mdl": "ok", "class/alice/robot.mdl": "ok",
        "class/alice/scenes/cube.mdl": "ok", "class/bob/bad.mdl": "errors",
        "class/bob/own.mdl": "warnings"}
    assert ("bad.mdl:1:16: error: expected a number in sphere, got name 'a'"
            in cards["class/bob/bad.mdl"].messages)
    assert cards["class/bob/bad.mdl"].headline.startswith("line 1: expected a number in sphere")
    assert "unknown command 'tetra'" in cards["class/bob/own.mdl"].messages
    assert (first.made, first.kept) == (5, 0)
    robot, anim = cards["class/alice/robot.mdl"], cards["class/alice/anim.mdl"]
    folder_of = site / "cards"
    assert _opened(folder_of / robot.slug / "picture.png")[0] == (500, 500)
    assert _opened(folder_of / robot.slug / "thumb.png")[0] == (200, 200) == robot.thumb_size
    assert _opened(folder_of / anim.slug / "picture.gif")[1] == anim.frames == 5
    cube = _opened(folder_of / cards["class/alice/scenes/cube.mdl"].slug / "picture.png")[2]
    assert cube[300 - 30, 230].any()  # the repository's models/cube.obj was found and drawn
    assert links.script_of(robot.link or "") == (folder / "alice/robot.mdl").read_text()
    page = (site / "index.html").read_text()
    assert page.count('<article class="card') == 5 and "tetra" in page
    again = gallery.make([folder], site, BUDGET, workers=2)
    assert (again.made, again.kept) == (0, 5)


def test_only_the_cards_whose_inputs_changed_are_made_again(tmp_path: Path) -> None:
    folder = _class(tmp_path)
    site = tmp_path / "site"
    gallery.make([folder], site, BUDGET, workers=2)
    (folder / "alice/robot.mdl").write_text("box 100 400 0 300 300 50\nsphere 0 0 0 40\n")
    (folder / "alice/models/cube.obj").write_text(CUBE.replace("v 60 60 0", "v 70 70 0"))
    (folder / "bob/own.mdl").unlink()
    (folder / "bob/bad.mdl").write_text("comment but still broken sphere\n")
    summary = gallery.make([folder], site, BUDGET, workers=2)
    assert (summary.made, summary.kept) == (3, 1)
    assert len(summary.cards) == 4
    assert len(list((site / "cards").iterdir())) == 4  # the card of the deleted script is gone


def test_a_failed_mesh_lookup_is_tried_again_once_the_mesh_is_there(tmp_path: Path) -> None:
    folder = tmp_path / "class" / "dana"
    folder.mkdir(parents=True)
    (folder / "ship.mdl").write_text("mesh :ship\n")
    site = tmp_path / "site"
    first = gallery.make([tmp_path / "class"], site, BUDGET)
    assert first.cards[0].status == "errors" and "mesh file 'ship' not found" in \
        first.cards[0].messages
    assert "tried: ship.obj, obj/ship.obj, objs/ship.obj" in first.cards[0].messages  # in the repo
    assert str(tmp_path) not in first.cards[0].messages
    assert gallery.make([tmp_path / "class"], site, BUDGET).kept == 1
    (folder / "meshes").mkdir()
    (folder / "meshes" / "ship.obj").write_text(CUBE)
    again = gallery.make([tmp_path / "class"], site, BUDGET)
    assert again.made == 1 and again.cards[0].status == "ok"


def test_a_script_past_its_time_limit_gets_a_card_and_the_next_one_renders(tmp_path: Path
                                                                          ) -> None:
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "a_slow.mdl").write_text(SLOW)
    (folder / "b_quick.mdl").write_text("sphere 250 250 0 100\n")
    site = tmp_path / "site"
    budget = Budget(seconds=1.0, steps=100)
    summary = gallery.make([folder], site, budget, workers=1)
    slow, quick = summary.cards
    assert slow.status == "timeout" and "stopped after 1 s" in slow.messages
    assert slow.key is not None and slow.picture is None
    assert quick.status == "ok"
    assert gallery.make([folder], site, budget).kept == 2  # the same limit: the same card
    longer = gallery.make([folder], site, Budget(seconds=1.5, steps=100))
    assert longer.made == 1 and longer.cards[0].status == "timeout"


def test_a_card_needs_no_worker(tmp_path: Path) -> None:
    """``make_card`` runs in the calling process too (what the workers run)."""
    script = tmp_path / "s.mdl"
    script.write_text("sphere 250 250 0 100\n")
    job = CardJob(str(script), str(tmp_path), "f", "s.mdl", "s", BUDGET)
    heard: list[str] = []
    result = make_card(job, heard.append)
    assert result.card.status == "ok" and heard == [result.card.key]
    stored = json.loads(json.dumps(result.card.as_json()))
    assert Card.of_json(stored) == result.card
    kept = make_card(CardJob(str(script), str(tmp_path), "f", "s.mdl", "s", BUDGET, stored))
    assert kept.kept and kept.files == {}


def test_a_script_too_long_for_a_link_says_so(tmp_path: Path) -> None:
    script = tmp_path / "long.mdl"
    script.write_text("".join(f"// {n:x} {n * 7919 % 104729}\n" for n in range(3000))
                      + "sphere 250 250 0 50\n")
    result = make_card(CardJob(str(script), str(tmp_path), "f", "long.mdl", "l", BUDGET,
                               playground="http://localhost:8000/"))
    assert result.card.link is None
    assert result.card.link_problem is not None
    assert "too long for a link" in result.card.link_problem


@pytest.mark.parametrize("text", ["", "sphere 1 2 3 4\n", "ünïcode // ✓\n" * 50])
def test_a_link_carries_its_script(text: str) -> None:
    url = links.link("http://localhost:8000/?token=t#old", text)
    assert url.startswith("http://localhost:8000/?token=t#mdl=") and "#old" not in url
    assert links.script_of(url) == text
