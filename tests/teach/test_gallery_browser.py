"""A class gallery of 300 course scripts, opened from the file system in Debian's Chromium
(driven by Playwright, nothing downloaded): a card for every script, every thumbnail loads,
the full picture opens on click, the filter works, nothing is fetched from a network, and a
rerun makes no card again.

The class is made here from the repository's own scripts (the course corpus and the
examples): 30 students of 10 scripts each, every student's repository with its own meshes
and images;
animations cut to a few frames so that the gallery takes seconds, not minutes."""

from __future__ import annotations

import re
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Browser

from moviola.teach import gallery
from moviola.teach.cards import Budget

ROOT = Path(__file__).resolve().parents[2]
STUDENTS, EACH = 30, 10
BUDGET = Budget(seconds=60, steps=20)


def _sources() -> list[Path]:
    corpus = ROOT / "tests" / "compiler" / "course_corpus"
    return sorted(corpus.glob("*.mdl")) + sorted((ROOT / "examples").glob("*.mdl"))


def _make_class(root: Path) -> Path:
    sources = _sources()
    for s in range(STUDENTS):
        repo = root / "class" / f"student{s:02d}"
        (repo / ".git").mkdir(parents=True)
        shutil.copytree(ROOT / "tests" / "compiler" / "course_corpus" / "obj", repo / "obj")
        for assets in (ROOT / "examples").iterdir():  # models, images: what the scripts read
            if assets.is_dir():
                shutil.copytree(assets, repo / assets.name)
        for k in range(EACH):
            source = sources[(s * EACH + k) % len(sources)]
            text = re.sub(r"(?im)^(\s*frames\s+)\d+", r"\g<1>4", source.read_text())
            folder = repo / ("work" if k % 3 else "")
            folder.mkdir(exist_ok=True)
            (folder / source.name).write_text(f"// student {s}\n{text}")
    return root / "class"


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, Path, gallery.Summary]]:
    root = tmp_path_factory.mktemp("gallery")
    folder = _make_class(root)
    summary = gallery.make([folder], root / "site", BUDGET, workers=2,
                           playground="http://localhost:8000/")
    yield folder, root / "site", summary


def test_every_script_has_a_card(site: tuple[Path, Path, gallery.Summary]) -> None:
    folder, _, summary = site
    assert len(summary.cards) == STUDENTS * EACH == len(list(folder.rglob("*.mdl")))
    statuses = {card.status for card in summary.cards}
    assert statuses <= {"ok", "warnings"}, [(c.folder, c.name, c.messages)
                                             for c in summary.cards if c.status not in
                                             ("ok", "warnings")][:3]
    assert all(card.link for card in summary.cards)


def test_the_site_opens_from_the_file_system(site: tuple[Path, Path, gallery.Summary],
                                             browser: Browser, tmp_path: Path) -> None:
    _, out, summary = site
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    errors: list[str] = []
    fetched: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("request", lambda request: fetched.append(request.url))
    page.goto((out / "index.html").as_uri())
    cards = page.locator(".card")
    assert cards.count() == len(summary.cards)
    for k in range(0, cards.count(), 10):  # scroll every card into view: thumbnails load lazily
        cards.nth(k).scroll_into_view_if_needed()
    cards.nth(cards.count() - 1).scroll_into_view_if_needed()
    page.wait_for_function("() => [...document.images].every((i) => i.complete)",
                           timeout=60_000)
    broken = page.evaluate("() => [...document.querySelectorAll('.shot img')]"
                           ".filter((i) => !(i.naturalWidth > 0)).map((i) => i.src)")
    assert broken == [] and page.locator(".shot img").count() == len(summary.cards)
    assert all(url.startswith(("file://", "data:")) for url in fetched), fetched[:3]

    page.evaluate("window.scrollTo(0, 0)")
    page.screenshot(path=str(tmp_path / "gallery.png"))
    with Image.open(tmp_path / "gallery.png") as shot:
        pixels = np.asarray(shot.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 200  # pictures, not a blank page

    page.locator(".shot").first.click()
    page.wait_for_function("() => { const i = document.querySelector('#full img'); "
                           "return document.getElementById('full').open && i.complete && "
                           "i.naturalWidth >= 250; }", timeout=10_000)
    page.locator("#full").click()
    page.fill("#filter", "student07")
    assert page.locator(".card:not(.hidden)").count() == EACH
    assert page.locator("#shown").inner_text() == f"{EACH} shown"
    assert errors == []
    page.close()


def test_a_rerun_makes_no_card_again(site: tuple[Path, Path, gallery.Summary]) -> None:
    folder, out, first = site
    again = gallery.make([folder], out, BUDGET, workers=2, playground="http://localhost:8000/")
    assert (again.made, again.kept) == (0, len(first.cards))
    assert [c.as_json() for c in again.cards] == [c.as_json() for c in first.cards]
