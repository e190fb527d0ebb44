"""Animation formats through the CLI: GIF, APNG, WebP, MP4 (even sizes, frame rate), frames."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

SCRIPT = """screen 41 41 frames 4 basename f
push move 20 20 0 rotate y 90 k box -10 10 10 20 20 20 pop
vary k 0 3 0 1
"""


def render(tmp_path: Path, *flags: str) -> subprocess.CompletedProcess[str]:
    script = tmp_path / "f.mdl"
    script.write_text(SCRIPT)
    return subprocess.run([sys.executable, "-m", "moviola", "render", str(script), "-o",
                           str(tmp_path), "--workers", "1", *flags], capture_output=True,
                          text=True, env=dict(os.environ, NO_COLOR="1"), timeout=120)


@pytest.mark.parametrize(("fmt", "name"), [("apng", "f.png"), ("webp", "f.webp"),
                                           ("gif", "f.gif")])
def test_pillow_animations(tmp_path: Path, fmt: str, name: str) -> None:
    out = render(tmp_path, "--format", fmt, "--fps", "10")
    assert out.returncode == 0, out.stderr
    with Image.open(tmp_path / name) as im:
        assert im.n_frames == 4
        im.seek(1)  # WebP reports a frame's duration once the frame is read
        im.load()
        assert im.info.get("duration") == 100


def test_frames_only_writes_no_animation(tmp_path: Path) -> None:
    out = render(tmp_path, "--format", "frames")
    assert out.returncode == 0, out.stderr
    assert len(list((tmp_path / "anim").glob("f*.png"))) == 4
    assert sorted(p.name for p in tmp_path.glob("f.*")) == ["f.mdl"]


def test_mp4_even_size_and_frame_rate(tmp_path: Path) -> None:
    import imageio_ffmpeg

    out = render(tmp_path, "--format", "mp4", "--fps", "25")
    assert out.returncode == 0, out.stderr
    movie = str(tmp_path / "f.mp4")
    # ffmpeg's own description of the stream (imageio_ffmpeg.read_frames leaves the pipes of
    # an ffmpeg that has ended open: a ResourceWarning).
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", movie],
                           capture_output=True, text=True, timeout=60).stderr
    (stream,) = [line for line in probe.splitlines() if "Video:" in line]
    assert re.search(r"\b42x42\b", stream), stream  # padded to even sizes for yuv420p
    assert re.search(r"\b25 fps\b", stream), stream
    assert imageio_ffmpeg.count_frames_and_secs(movie)[0] == 4
