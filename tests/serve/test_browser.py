"""The playground in a real browser: Debian's Chromium driven by Playwright (nothing
downloaded), against a real server on 127.0.0.1. Typing re-renders the canvas (its pixels
read back), a typo is underlined with its message, an animation plays, pauses and scrubs."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Browser, Page, expect

from moviola.compiler import vocabulary
from serve.server import REPO, Server

WAIT_MS = 30_000


@pytest.fixture
def page(browser: Browser, server: Server) -> Iterator[Page]:
    # A fresh context each test: no storage (the page keeps its script in localStorage) and
    # a temporary profile of Playwright's making.
    context = browser.new_context(viewport={"width": 1100, "height": 700}, accept_downloads=True)
    tab = context.new_page()
    errors: list[str] = []
    tab.on("pageerror", lambda exc: errors.append(str(exc)))
    tab.goto(server.url)
    expect(tab.locator("#status")).to_contain_text("rendered", timeout=WAIT_MS)
    yield tab
    context.close()
    assert errors == []


def type_script(page: Page, text: str) -> None:
    """Replace the editor's text by typing it, as a student would."""
    page.locator(".cm-content").click()
    page.keyboard.press("Control+a")
    page.keyboard.press("Delete")
    for line in text.strip().split("\n"):
        page.keyboard.type(line.strip())
        page.keyboard.press("Enter")


def pixel(page: Page, x: int, y: int) -> list[int]:
    return page.evaluate("([x, y]) => Array.from(document.getElementById('view')"
                         ".getContext('2d').getImageData(x, y, 1, 1).data)", [x, y])


def wait_rendered(page: Page, seq_after: int) -> None:
    """Until the result of the editor's current text is shown (not an earlier one's)."""
    page.wait_for_function("n => { const m = window.moviola; return m.shown > n && "
                           "m.shown === m.seq && m.sent === m.view.state.doc.toString() && "
                           "m.drawn === m.shown; }", arg=seq_after, timeout=WAIT_MS)


def test_typing_a_script_changes_the_canvas(page: Page) -> None:
    seq = page.evaluate("window.moviola.seq")
    type_script(page, "screen 100 100\nbox 20 80 0 60 60 10")
    wait_rendered(page, seq)
    assert page.evaluate("document.getElementById('view').width") == 100
    assert max(pixel(page, 50, 50)[:3]) > 0 and pixel(page, 5, 5)[:3] == [0, 0, 0]
    seq = page.evaluate("window.moviola.seq")
    assert pixel(page, 5, 85)[:3] == [0, 0, 0]
    page.keyboard.type("box 0 20 0 10 10 1")
    wait_rendered(page, seq)
    assert max(pixel(page, 5, 85)[:3]) > 0  # the new box, in the bottom left corner
    expect(page.locator("#status")).to_have_text(re.compile(r"^rendered in \d+ ms$"))


def test_a_typo_is_underlined_with_its_message(page: Page) -> None:
    seq = page.evaluate("window.moviola.seq")
    type_script(page, "screen 100 100\nbxo 20 80 0 60 60 10")
    wait_rendered(page, seq)
    underline = page.locator(".cm-lintRange-error")
    expect(underline).to_have_count(1)
    assert underline.inner_text() == "bxo"
    expect(page.locator("#messages li.error")).to_contain_text("2:1: error:")
    expect(page.locator("#messages li.error")).to_contain_text("bxo")
    underline.hover()
    expect(page.locator(".cm-tooltip-lint")).to_contain_text("did you mean 'box'")
    expect(page.locator("#status")).to_contain_text("1 error")


def test_the_highlighting_has_the_words_of_the_command_table(page: Page) -> None:
    page.wait_for_function("window.moviola.words !== undefined", timeout=WAIT_MS)
    assert page.evaluate("window.moviola.words") == vocabulary.words()
    type_script(page, "qbezier k 1 2")
    keyword = page.locator(".cm-line span", has_text=re.compile("^qbezier$"))
    name = page.locator(".cm-line span", has_text=re.compile("^k$"))
    assert keyword.get_attribute("class") != name.get_attribute("class")


def test_an_animation_plays_pauses_and_scrubs_to_a_frame(page: Page) -> None:
    seq = page.evaluate("window.moviola.seq")
    type_script(page, """screen 80 80
        frames 10
        basename slide
        vary k 0 9 0 9
        move 6 0 0 k
        box 8 70 0 8 8 1""")
    wait_rendered(page, seq)
    expect(page.locator("#player")).to_be_visible()
    expect(page.locator("#frame")).to_contain_text("/ 10")
    play = page.locator("#play")
    play.click()  # it starts playing: this pauses
    expect(play).to_have_attribute("data-playing", "false")
    paused = page.locator("#frame").inner_text()
    page.wait_for_timeout(300)
    assert page.locator("#frame").inner_text() == paused
    play.click()
    page.wait_for_function("p => document.getElementById('frame').textContent !== p",
                           arg=paused, timeout=WAIT_MS)
    scrub = page.locator("#scrub")
    scrub.fill("3")  # dragged to frame 3 while it plays: that pauses it
    expect(play).to_have_attribute("data-playing", "false")
    expect(page.locator("#frame")).to_have_text("frame 4 / 10")
    scrub.focus()
    for _ in range(2):
        page.keyboard.press("ArrowRight")
    expect(page.locator("#frame")).to_have_text("frame 6 / 10")
    expect(page.locator("#knobs")).to_have_text("k = 5.000")
    # Frame 5: the box moved 6 * 5 = 30 pixels right of where frame 0 has it.
    assert max(pixel(page, 42, 13)[:3]) > 0 and pixel(page, 12, 13)[:3] == [0, 0, 0]
    with page.expect_download(timeout=WAIT_MS) as gif:
        page.locator("#get-gif").click()
    with Image.open(gif.value.path()) as image:
        assert image.format == "GIF" and image.n_frames == 10 and image.size == (80, 80)
    with page.expect_download(timeout=WAIT_MS) as png:
        page.locator("#get-png").click()
    with Image.open(png.value.path()) as image:  # the frame shown
        shown = np.asarray(image.convert("RGB"))
    assert shown[13, 42].max() > 0 and shown[13, 12].max() == 0


def test_an_example_opens_and_the_script_downloads(page: Page) -> None:
    seq = page.evaluate("window.moviola.seq")
    page.locator("#examples").select_option("06_robot.mdl")
    wait_rendered(page, seq)
    text = page.evaluate("window.moviola.view.state.doc.toString()")
    assert text == (REPO / "examples" / "06_robot.mdl").read_text()
    assert page.evaluate("document.getElementById('view').width") == 500
    assert max(pixel(page, 250, 250)[:3]) > 0  # the robot's body
    with page.expect_download(timeout=WAIT_MS) as script:
        page.locator("#get-mdl").click()
    assert Path(script.value.path()).read_text() == text


def test_an_uploaded_mesh_is_drawn(page: Page) -> None:
    with page.expect_response(lambda r: "/uploads/tetrahedron.obj" in r.url,
                              timeout=WAIT_MS) as uploaded:
        page.locator("#upload").set_input_files(REPO / "tests" / "data" / "tetrahedron.obj")
    assert uploaded.value.status == 200
    seq = page.evaluate("window.moviola.seq")
    type_script(page, """screen 100 100
        move 50 50 0
        scale 40 40 40
        mesh :tetrahedron.obj""")
    wait_rendered(page, seq)
    expect(page.locator("#messages li.error")).to_have_count(0)
    drawn = page.evaluate("""() => {
        const d = document.getElementById('view').getContext('2d')
            .getImageData(0, 0, 100, 100).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4) n += (d[i] + d[i + 1] + d[i + 2]) > 0;
        return n; }""")
    assert drawn > 100  # the tetrahedron covers part of the canvas


# Twenty-four frames of nine turning tori: about 600 kB of PNG, more than a message carries.
SPINNING = ("screen 400 400\nframes 24\nbasename spin\nvary k 0 23 0 1\nshading phong\n"
            "move 200 200 0\nrotate y 360 k\n"
            + "".join(f"torus {x} {y} 0 20 40\n" for x in (-120, 0, 120) for y in (-120, 0, 120)))


def test_a_large_animation_is_fetched_over_http_and_plays(page: Page) -> None:
    seq = page.evaluate("window.moviola.seq")
    with page.expect_response(lambda r: "/frames/" in r.url, timeout=WAIT_MS) as fetched:
        page.evaluate("text => { const v = window.moviola.view; v.dispatch({ changes: "
                      "{ from: 0, to: v.state.doc.length, insert: text } }); }", SPINNING)
        wait_rendered(page, seq)
    assert fetched.value.status == 200
    expect(page.locator("#frame")).to_contain_text("/ 24")
    page.locator("#play").click()  # pause, then scrub: the frame shown is the one asked for
    page.locator("#scrub").fill("10")
    expect(page.locator("#frame")).to_have_text("frame 11 / 24")
    assert max(pixel(page, 200, 200)[:3]) > 0  # the middle torus
    expect(page.locator("#status")).to_have_text(re.compile(r"^rendered in \d+ ms$"))
