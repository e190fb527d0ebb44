"""On a LocalCluster of two worker processes: the bytes of a local render, reruns that render
only what changed, a frame that fails named with its error."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import moviola
from cluster.scenes import SPIN, files_of, stamps
from moviola import job
from moviola.assets import Asset
from moviola.compiler import compile_source
from moviola.errors import RenderError
from moviola.settings import RenderSettings


@pytest.mark.parametrize("fmt", ["gif", "apng", "frames"])
def test_a_cluster_render_has_the_bytes_of_a_local_one(client: Any, tmp_path: Path,
                                                       fmt: str) -> None:
    local = moviola.render_source(SPIN, tmp_path / "local", workers=2, format=fmt)
    remote = moviola.render_source(SPIN, tmp_path / "cluster", cluster=client, format=fmt)
    want, got = files_of(tmp_path / "local"), files_of(tmp_path / "cluster")
    # 12 frames and 12 stills; the animation and its key file
    assert len(want) == 24 + 2 * (fmt != "frames") and sorted(got) == sorted(want)
    assert [name for name in want if got[name] != want[name]] == []
    assert [p.relative_to(tmp_path / "local") for p in local.written] == [
        p.relative_to(tmp_path / "cluster") for p in remote.written]


def test_workers_write_to_a_shared_folder(client: Any, tmp_path: Path) -> None:
    moviola.render_source(SPIN, tmp_path / "local", workers=1)
    # Here the workers see the output folder at the same path; on machines of their own it
    # would be the same share mounted elsewhere.
    moviola.render_source(SPIN, tmp_path / "shared", cluster=client,
                          shared_dir=tmp_path / "shared")
    assert files_of(tmp_path / "shared") == files_of(tmp_path / "local")


def test_an_edited_knob_range_re_renders_only_its_frames(client: Any, tmp_path: Path) -> None:
    moviola.render_source(SPIN, tmp_path, cluster=client)
    before = stamps(tmp_path)
    # k ran 0..1 over frames 0-11; now it stays 0 until frame 5: frames 1-5 change (frame 0
    # has k = 0 in both).
    edited = SPIN.replace("vary k 0 11 0 1", "vary k 0 5 0 0\nvary k 6 11 0.5 1")
    result = moviola.render_source(edited, tmp_path, cluster=client)
    after = stamps(tmp_path)
    changed = [name for name in before if before[name] != after[name]]
    program = compile_source(edited)
    old = compile_source(SPIN)
    differs = [i for i in range(12) if program.knobs.at(i) != old.knobs.at(i)]
    assert changed == [f"spin{i:03d}.png" for i in differs] and differs
    assert result.reused == [i for i in range(12) if i not in differs]
    fresh = moviola.render_source(edited, tmp_path / "fresh", workers=1)
    assert fresh.reused == []
    assert files_of(tmp_path / "fresh") == {k: v for k, v in files_of(tmp_path).items()
                                            if not k.startswith("fresh/")}


def test_a_frame_that_keeps_failing_is_named_with_its_error(client: Any, tmp_path: Path) -> None:
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 30 0 0\nv 0 30 0\nv 30 30 0\nf 1 2 3\nf 2 4 3\n")
    program = compile_source("frames 3 basename m vary k 0 2 0 1 move 0 0 0 k\n"
                             f"mesh :{mesh}\n", allow_anywhere=True)
    # Past the preflight (which loads the mesh): every worker is sent a mesh that is none.
    settings = RenderSettings(output_dir=tmp_path, allow_anywhere=True)
    broken = {str(mesh): Asset("0" * 64, None)}  # type: ignore[arg-type]
    with pytest.raises(RenderError, match=r"frame \d failed after 3 attempts: "
                                          r"AttributeError: .*vertices"):
        job.render(program, settings, broken, cluster=client)
    assert not (tmp_path / "m.gif").exists() and not list(tmp_path.rglob("*.part"))
