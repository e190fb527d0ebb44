"""``moviola gallery --cluster``: every card made on the cluster's workers, each in a process of
its own under its time limit; the site the same as one made here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from moviola.teach import gallery
from moviola.teach.cards import Budget

SLOW = "frames 400 basename slow\nvary k 0 399 0 1\nrotate y 360 k\n" + \
       "sphere 250 250 0 200\n" * 12


def test_a_gallery_on_a_cluster(tmp_path: Path, client: Any) -> None:
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "ball.mdl").write_text("sphere 250 250 0 100\n")
    (folder / "typo.mdl").write_text("pop\nsphere 250 250 0 100\n")
    (folder / "slow.mdl").write_text(SLOW)
    budget = Budget(seconds=2.0, steps=100)
    there = gallery.make([folder], tmp_path / "there", budget, cluster=client)
    assert [(c.name, c.status) for c in there.cards] == [
        ("ball.mdl", "ok"), ("slow.mdl", "timeout"), ("typo.mdl", "errors")]
    here = gallery.make([folder], tmp_path / "here", budget, workers=2)
    for a, b in zip(there.cards, here.cards, strict=True):
        assert (a.slug, a.status, a.key, a.frames) == (b.slug, b.status, b.key, b.frames)
        if a.picture is not None:
            assert (tmp_path / "there" / "cards" / a.slug / a.picture).read_bytes() == (
                tmp_path / "here" / "cards" / b.slug / b.picture).read_bytes()
    again = gallery.make([folder], tmp_path / "there", budget, cluster=client)
    assert again.kept == 3
