"""Serial and parallel renders give byte-identical files, through the CLI.

A lit, shaded animation (Phong, Gouraud and flat, two coloured lights, eased knobs, numbered
``save`` stills) is rendered with ``--workers 1`` and ``--workers 2`` as GIF and as APNG; every
file must be the same bytes. (``tests/test_engine.py`` checks the engine in-process.)
"""

from __future__ import annotations

from pathlib import Path

import pytest

from reliability.subprocesses import run_cli

SCRIPT = Path(__file__).parent / "scripts" / "lit_spin.mdl"


def render(tmp_path: Path, name: str, *flags: str) -> dict[str, bytes]:
    script = tmp_path / "lit.mdl"
    if not script.exists():  # a numbered still per frame as well as the frames
        script.write_text(SCRIPT.read_text() + "\nsave stills/lit.png\n")
    out_dir = tmp_path / name
    out = run_cli("render", script, "-o", out_dir, "--steps", "30", "--quiet", *flags)
    assert out.returncode == 0, out.stderr
    return {str(p.relative_to(out_dir)): p.read_bytes()
            for p in sorted(out_dir.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("fmt, suffix", [("gif", ".gif"), ("apng", ".png")])
def test_serial_and_parallel_give_the_same_bytes(tmp_path: Path, fmt: str, suffix: str) -> None:
    serial = render(tmp_path, "serial", "--workers", "1", "--format", fmt)
    parallel = render(tmp_path, "parallel", "--workers", "2", "--format", fmt)
    assert f"spin{suffix}" in serial and "anim/spin039.png" in serial
    assert "stills/lit039.png" in serial
    assert sorted(serial) == sorted(parallel)
    assert [name for name in serial if serial[name] != parallel[name]] == []
    # It moves: only frames 0 and 39 (a full turn, the same size) are alike (the stills
    # have the same pixels; the frame files differ in their keys, as the knobs differ).
    assert len({serial[f"stills/lit{i:03d}.png"] for i in range(40)}) == 39
