"""Debian's Chromium, as every browser test starts it (nothing downloaded)."""

from __future__ import annotations

PATH = "/usr/bin/chromium"
# Without the background-networking flags Chromium keeps calling out to a closed network.
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
