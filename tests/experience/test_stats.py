"""Render statistics (project issue "Experience, round 2", item 7): ``--stats`` and
``Rendering.stats`` on literal tiny scenes whose counts follow from their geometry.

The box ``box 5 15 0 10 10 10`` on ``screen 20 20``, orthographic, seen face-on: 12
triangles; the front face's 2 are counter-clockwise seen from +z (drawn), the back face's 2
clockwise (culled), and the 8 of the four sides are edge-on (zero area seen from +z: culled
too). The front face covers x and y in [5, 15]: pixel centres 5..14 by the half-open rule,
10 x 10 = 100 pixels, the shared diagonal once. ``line 0 0 0 9 0 0``: 1 segment, pixels
x = 0..9 of row 0, 10 pixels (the box does not reach row 0).
"""

from __future__ import annotations

from pathlib import Path

import moviola
from moviola.stats import FrameStats, RenderStats
from reliability.subprocesses import run_cli

BOX = "screen 20 20\nbox 5 15 0 10 10 10\n"
STILL = BOX + "line 0 0 0 9 0 0\nsave still.png\n"
# Frame 0 draws the box where it is; frame 1 moves it 20 to the right, off the canvas.
MOVING = "frames 2\nbasename moving\nvary k 0 1 0 1\nmove 20 0 0 k\n" + BOX


def _rows(table: str) -> dict[str, list[str]]:
    """Row label -> its cells (total, mean, min, max) of a ``--stats`` table."""
    rows = {}
    for line in table.splitlines():
        parts = line.split()
        if len(parts) >= 5 and not line.startswith("render statistics"):
            rows[" ".join(parts[:-4])] = parts[-4:]
    return rows


def test_cli_stats_of_a_still(tmp_path: Path) -> None:
    script = tmp_path / "still.mdl"
    script.write_text(STILL)
    out = run_cli("render", script, "-o", tmp_path, "--stats", "--quiet", "--no-color")
    assert out.returncode == 0, out.stderr
    assert "\x1b" not in out.stderr  # plain text: not a terminal, and --no-color
    assert "render statistics: 1 frame rendered" in out.stderr
    rows = _rows(out.stderr)
    assert rows["triangles in"] == ["12", "12.0", "12", "12"]
    assert rows["culled (back faces)"] == ["10", "10.0", "10", "10"]
    assert rows["not finite"] == ["0", "0.0", "0", "0"]
    assert rows["drawn"] == ["2", "2.0", "2", "2"]
    assert rows["pixels written"] == ["110", "110.0", "110", "110"]
    assert rows["segments drawn"] == ["1", "1.0", "1", "1"]
    for stage in ("time: ops (s)", "time: fill/trace (s)", "time: encode+write (s)"):
        assert all(float(cell) >= 0 for cell in rows[stage])
    assert "compile:" in out.stderr and "wall (whole run):" in out.stderr
    # The columns line up: every row of the table is as wide as its header.
    table = out.stderr[out.stderr.index("render statistics"):].splitlines()[1:-1]
    assert len({len(line) for line in table}) == 1, table


def test_cli_stats_per_frame_mean_min_max(tmp_path: Path) -> None:
    script = tmp_path / "moving.mdl"
    script.write_text(MOVING)
    out = run_cli("render", script, "-o", tmp_path, "--stats", "--quiet", "--format", "gif")
    assert out.returncode == 0, out.stderr
    rows = _rows(out.stderr)
    assert "render statistics: 2 frames rendered" in out.stderr
    assert rows["triangles in"] == ["24", "12.0", "12", "12"]
    assert rows["drawn"] == ["4", "2.0", "2", "2"]
    assert rows["pixels written"] == ["100", "50.0", "0", "100"]


def test_no_stats_without_the_flag(tmp_path: Path) -> None:
    script = tmp_path / "still.mdl"
    script.write_text(STILL)
    out = run_cli("render", script, "-o", tmp_path)
    assert out.returncode == 0, out.stderr
    assert "render statistics" not in out.stderr


def test_api_stats_of_a_still_and_an_animation() -> None:
    still = moviola.render_source(BOX + "line 0 0 0 9 0 0\n")
    (frame,) = still.stats.frames
    assert (frame.triangles, frame.culled, frame.drawn, frame.non_finite) == (12, 10, 2, 0)
    assert (frame.pixels, frame.segments) == (110, 1)
    assert still.stats.compile_seconds > 0
    assert still.stats.wall_seconds >= still.stats.compile_seconds
    moving = moviola.render_source(MOVING)
    assert [f.pixels for f in moving.stats.frames] == [100, 0]
    assert moving.stats.total("triangles") == 24


def test_api_stats_of_a_traced_frame() -> None:
    """The ray tracer traces every triangle (none culled) and writes every pixel once."""
    traced = moviola.render_source("screen 20 20\nshading raytrace\nbox 5 15 0 10 10 10\n")
    (frame,) = traced.stats.frames
    assert (frame.triangles, frame.drawn, frame.culled, frame.pixels) == (12, 12, 0, 400)


def test_table_totals_and_per_frame_summary() -> None:
    stats = RenderStats((FrameStats(drawn=3, culled=1, pixels=10, fill_seconds=0.5),
                         FrameStats(drawn=1, culled=1, non_finite=2, pixels=30, segments=4,
                                    fill_seconds=1.5)), compile_seconds=0.25, wall_seconds=3)
    rows = _rows(stats.table())
    assert rows["triangles in"] == ["8", "4.0", "4", "4"]
    assert rows["not finite"] == ["2", "1.0", "0", "2"]
    assert rows["pixels written"] == ["40", "20.0", "10", "30"]
    assert rows["segments drawn"] == ["4", "2.0", "0", "4"]
    assert rows["time: fill/trace (s)"] == ["2.000", "1.000", "0.500", "1.500"]
    assert stats.table().splitlines()[-1] == ("compile: 0.250 s   wall (whole run): 3.000 s")
