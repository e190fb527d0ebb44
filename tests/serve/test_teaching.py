"""The playground's teaching tools in a real browser (Debian's Chromium, Playwright): a
pipeline view, pointing at a pixel to see what drew it (its line marked in the editor), the
build-up slider, share links (and the gallery's "open in the playground")."""

from __future__ import annotations

import re
from collections.abc import Iterator

import pytest
from playwright.sync_api import Browser, Page, expect

from moviola.teach import links
from serve.server import Server

WAIT_MS = 30_000
SCENE = """screen 100 100
box 5 95 0 30 30 10
sphere 70 30 20 20
line 0 2 0 99 2 0"""


def _open(browser: Browser, url: str) -> tuple[Page, list[str]]:
    context = browser.new_context(viewport={"width": 1100, "height": 800})
    context.grant_permissions(["clipboard-read", "clipboard-write"])
    tab = context.new_page()
    errors: list[str] = []
    tab.on("pageerror", lambda exc: errors.append(str(exc)))
    tab.goto(url)
    expect(tab.locator("#status")).to_contain_text(re.compile("rendered|opened"),
                                                   timeout=WAIT_MS)
    return tab, errors


@pytest.fixture
def page(browser: Browser, server: Server) -> Iterator[Page]:
    tab, errors = _open(browser, server.url)
    yield tab
    tab.context.close()
    assert errors == []


def _set_script(page: Page, text: str) -> None:
    seq = page.evaluate("window.moviola.seq")
    page.evaluate("t => { const v = window.moviola.view; v.dispatch({ changes: "
                  "{ from: 0, to: v.state.doc.length, insert: t } }); }", text)
    _wait(page, seq)


def _wait(page: Page, seq_after: int) -> None:
    page.wait_for_function("n => { const m = window.moviola; return m.shown > n && "
                           "m.shown === m.seq && m.drawn === m.shown; }", arg=seq_after,
                           timeout=WAIT_MS)


def _pixel(page: Page, x: int, y: int) -> list[int]:
    return page.evaluate("([x, y]) => Array.from(document.getElementById('view')"
                         ".getContext('2d').getImageData(x, y, 1, 1).data)", [x, y])


def _point(page: Page, x: int, y: int) -> None:
    """Move the pointer over pixel (x, y) of the picture, whatever its size on the page."""
    box = page.locator("#view").bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + (x + 0.5) * box["width"] / 100,
                    box["y"] + (y + 0.5) * box["height"] / 100)


def test_a_pipeline_view_is_drawn(page: Page) -> None:
    _set_script(page, SCENE)
    seq = page.evaluate("window.moviola.seq")
    page.locator("#pipeline").select_option("depth")
    _wait(page, seq)
    near = _pixel(page, 70, 69)  # the centre of the sphere: its nearest point
    assert near[0] == near[1] == near[2] >= 250
    box = _pixel(page, 20, 20)
    assert box[0] == box[1] == box[2] and 0 < box[0] < 255


def test_pointing_at_a_pixel_says_what_drew_it(page: Page) -> None:
    _set_script(page, SCENE)
    _point(page, 70, 69)  # the sphere's centre
    picked = page.locator("#picked")
    expect(picked).to_contain_text("line 3: sphere 70 30 20 20", timeout=WAIT_MS)
    expect(picked).to_contain_text(re.compile(r"depth (39\.9|40\.0)"))  # z 20 + its radius
    expect(picked).to_contain_text(re.compile(r"normal \(-?0\.0\d, -?0\.0\d, 1\.00\)"))
    expect(picked).to_contain_text("stack top · flat")
    expect(page.locator(".cm-picked")).to_have_text("sphere 70 30 20 20")
    _point(page, 20, 20)
    expect(picked).to_contain_text("line 2: box 5 95 0 30 30 10")
    expect(page.locator(".cm-picked")).to_have_text("box 5 95 0 30 30 10")
    _point(page, 50, 97)
    expect(picked).to_contain_text("line 4: line 0 2 0 99 2 0 ")
    expect(picked).to_contain_text("normal none (a line)")
    _point(page, 95, 40)
    expect(picked).to_contain_text("background")
    expect(page.locator(".cm-picked")).to_have_count(0)


def test_the_build_up_slider_draws_the_script_up_to_a_line(page: Page) -> None:
    _set_script(page, SCENE)
    assert max(_pixel(page, 70, 70)[:3]) > 0
    seq = page.evaluate("window.moviola.seq")
    page.locator("#upto").fill("2")
    _wait(page, seq)
    expect(page.locator("#upto-label")).to_have_text("after line 2")
    expect(page.locator(".cm-picked")).to_have_text("box 5 95 0 30 30 10")
    assert max(_pixel(page, 20, 20)[:3]) > 0 and _pixel(page, 70, 70)[:3] == [0, 0, 0]
    seq = page.evaluate("window.moviola.seq")
    page.locator("#upto").fill("4")
    _wait(page, seq)
    expect(page.locator("#upto-label")).to_have_text("the whole script")
    assert max(_pixel(page, 70, 70)[:3]) > 0


def test_a_shared_link_opens_the_same_script(page: Page, browser: Browser) -> None:
    _set_script(page, SCENE)
    page.locator("#share").click()
    expect(page.locator("#status")).to_contain_text("link")
    link = page.locator("#share-link").input_value()
    assert "#mdl=" in link and links.script_of(link) == SCENE  # the Python reader agrees
    other, errors = _open(browser, link)
    assert other.evaluate("window.moviola.view.state.doc.toString()") == SCENE
    assert "#mdl" not in other.url
    other.context.close()
    assert errors == []


def test_a_script_too_long_for_a_link_is_refused(page: Page) -> None:
    noise = "".join(f"// {n:x} {n * 7919 % 104729}\n" for n in range(3000))
    _set_script(page, noise + "sphere 50 50 0 10")
    page.locator("#share").click()
    expect(page.locator("#status")).to_contain_text("the script is too long for a link")
    expect(page.locator("#share-link")).to_be_hidden()


def test_a_gallery_cards_link_opens_in_the_playground(browser: Browser, server: Server) -> None:
    script = "// from the gallery\nscreen 100 100\nsphere 50 50 0 30\n"
    tab, errors = _open(browser, links.link(server.url + "/", script))
    assert tab.evaluate("window.moviola.view.state.doc.toString()") == script
    tab.wait_for_function("() => window.moviola.drawn === window.moviola.seq",
                          timeout=WAIT_MS)
    assert max(_pixel(tab, 50, 50)[:3]) > 0
    tab.context.close()
    assert errors == []
