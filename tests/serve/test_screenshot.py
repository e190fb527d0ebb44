"""A teacher's scripted screenshot: Debian's Chromium with its own ``--screenshot`` (no
Playwright, nothing waiting for the page) shows the picture of the script in the address,
drawn by the server into the page, and the status says it is rendered."""

from __future__ import annotations

import base64
import io
import subprocess
from pathlib import Path
from urllib.parse import urlencode

import httpx
import numpy as np
from PIL import Image

import chromium
from serve.server import Server

# The command docs/serve.md gives, with a throwaway profile and no calls to the network.
COMMAND = [chromium.PATH, "--headless", "--no-sandbox", "--disable-gpu", "--window-size=1100,700",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync"]
SCRIPT = ("screen 120 90\nconstants red 0.3 0.9 0.5 0.05 0.1 0.3 0.05 0.1 0.3\nshading flat\n"
          "box red 10 80 0 50 50 20\nsphere 85 45 0 25\n")


def find(picture: np.ndarray, screen: np.ndarray) -> tuple[int, int] | None:
    """Where ``picture`` appears, pixel for pixel, in ``screen``."""
    h, w, _ = picture.shape
    ys, xs = np.nonzero(np.all(screen == picture[0, 0], axis=2))
    for y, x in zip(ys, xs, strict=True):
        if y + h <= screen.shape[0] and x + w <= screen.shape[1] \
                and np.array_equal(screen[y:y + h, x:x + w], picture):
            return int(y), int(x)
    return None


def test_chromium_s_own_screenshot_shows_the_picture(server: Server, tmp_path: Path) -> None:
    url = f"{server.url}/?{urlencode({'script': SCRIPT})}"
    html = httpx.get(url, timeout=60).text
    src = html.split('<img id="initial" src="data:image/png;base64,', 1)[1].split('"', 1)[0]
    picture = np.asarray(Image.open(io.BytesIO(base64.b64decode(src))).convert("RGB"))
    assert picture.shape == (90, 120, 3) and len(np.unique(picture.reshape(-1, 3), axis=0)) > 3

    shot = tmp_path / "shot.png"
    subprocess.run([*COMMAND, f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
                    url], check=True, timeout=120, capture_output=True)
    with Image.open(shot) as image:
        screen = np.asarray(image.convert("RGB"))
    assert find(picture, screen) is not None, "the picture is not in the screenshot"

    dom = subprocess.run([*COMMAND, f"--user-data-dir={tmp_path / 'profile2'}", "--dump-dom",
                          url], check=True, timeout=120, capture_output=True, text=True).stdout
    status = dom.split('id="status"', 1)[1].split("</span>", 1)[0]
    assert status.endswith(">rendered"), status
    assert "rendering" not in status
