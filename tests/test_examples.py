"""Golden images: every bundled example renders and matches its reviewed picture.

Regenerate after an intended change with ``MOVIOLA_UPDATE_GOLDEN=1 pytest tests/test_examples.py``
and look at every changed image before committing it. On a mismatch the render and a diff image
are written to ``tests/_failures/``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.mdl"))
GOLDEN = ROOT / "tests" / "golden"
FAILURES = ROOT / "tests" / "_failures"
# A pixel may differ by this much per channel (floating-point order), and this share of pixels
# may differ at all (edge pixels decided by round-off), before the test fails.
CHANNEL_TOLERANCE = 2
PIXEL_SHARE = 0.001


def _load(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _compare(name: str, image: np.ndarray) -> None:
    golden = GOLDEN / f"{name}.png"
    if os.environ.get("MOVIOLA_UPDATE_GOLDEN"):
        golden.parent.mkdir(exist_ok=True)
        Image.fromarray(image).save(golden)
        return
    assert golden.exists(), f"no golden image {golden}; run with MOVIOLA_UPDATE_GOLDEN=1"
    expected = _load(golden)
    assert expected.shape == image.shape
    diff = np.abs(expected.astype(np.int16) - image.astype(np.int16)).max(axis=2)
    bad = diff > CHANNEL_TOLERANCE
    if bad.mean() > PIXEL_SHARE:
        FAILURES.mkdir(exist_ok=True)
        Image.fromarray(image).save(FAILURES / f"{name}.png")
        Image.fromarray((bad * 255).astype(np.uint8)).save(FAILURES / f"{name}-diff.png")
        pytest.fail(f"{name}: {bad.sum()} pixels differ (see {FAILURES})")


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_matches_golden(script: Path, tmp_path: Path) -> None:
    result = moviola.render_file(script, tmp_path, workers=1)
    assert result.written, "every example writes something"
    assert not result.warnings, [w.message for w in result.warnings]  # examples are clean
    if len(result.frames) == 1:
        _compare(script.stem, result.image)
    else:
        for i in range(0, len(result.frames), max(1, len(result.frames) // 4)):
            _compare(f"{script.stem}-{i:03d}", result.frames[i])


def test_the_animation_example_loops_without_a_jump_or_a_repeated_frame() -> None:
    """From the last frame back to the first is a step like any other: no larger than the
    largest step between frames (no jump), and no smaller than the smallest (no repeated
    frame, as a full turn from 0 to 1 over frames 0 to 59 would give)."""
    frames = moviola.render_file(ROOT / "examples" / "07_animation.mdl", steps=16,
                                 workers=1).frames

    def step(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean())

    steps = [step(a, b) for a, b in zip(frames, frames[1:], strict=False)]
    assert min(steps) <= step(frames[-1], frames[0]) <= max(steps)
