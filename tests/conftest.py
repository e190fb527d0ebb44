"""Test-wide setup: hypothesis profiles; no window, and a mesh cache of the run's own."""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import pytest

# No test opens a window: viewer tests set a screen of their own with a stand-in xdg-open.
for _screen in ("DISPLAY", "WAYLAND_DISPLAY"):
    os.environ.pop(_screen, None)
# Nor writes to the user's mesh cache: the tests' own, in a folder of this run (made private).
if "MOVIOLA_MESH_CACHE" not in os.environ:
    import tempfile

    os.environ["MOVIOLA_MESH_CACHE"] = os.path.join(tempfile.mkdtemp(prefix="moviola-test-"),
                                                    "meshes")

from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "ci", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless Chromium for a module's page tests (Playwright imported only by them)."""
    from playwright.sync_api import sync_playwright

    import chromium

    with sync_playwright() as p:
        launched = p.chromium.launch(executable_path=chromium.PATH, args=chromium.ARGS,
                                     headless=True)
        yield launched
        launched.close()
