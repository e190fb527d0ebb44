"""Limits through the CLI as a user meets them: frames, canvas size, steps, mesh triangles.

Each is checked before anything is allocated or drawn, refused with a clear message (exit 65,
no traceback), and raised by its flag. Steps are a command-line value: argparse refuses them
(exit 2, the usage error) before a script is even read.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from moviola import cli
from moviola.geometry import meshes
from moviola.settings import Limits
from reliability.subprocesses import assert_clean_failure, cli_env, run_cli


def script(folder: Path, text: str) -> Path:
    path = folder / "s.mdl"
    path.write_text(text)
    return path


def test_frames_limit_and_its_flag(tmp_path: Path) -> None:
    path = script(tmp_path, "screen 8 8 frames 5 basename a sphere 4 4 0 2")
    out = run_cli("render", path, "-o", tmp_path, "--max-frames", "4", "--format", "frames")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"{path}:1:19: error: frames 5 is more than the limit of 4" in out.stderr
    assert "--max-frames" in out.stderr and not (tmp_path / "anim").exists()
    raised = run_cli("render", path, "-o", tmp_path, "--max-frames", "5", "--format", "frames")
    assert raised.returncode == 0, raised.stderr
    assert len(list((tmp_path / "anim").glob("*.png"))) == 5


def test_default_frames_limit_is_checked_before_the_knob_table(tmp_path: Path) -> None:
    frames = Limits.max_frames * 1000  # a knob table this size would not fit in memory
    path = script(tmp_path, f"frames {frames} basename a vary k 0 {frames - 1} 0 1 move 1 1 1 k")
    out = run_cli("render", path, "-o", tmp_path)
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"frames {frames} is more than the limit of {Limits.max_frames}" in out.stderr


def test_canvas_limit_from_the_script_and_its_flag(tmp_path: Path) -> None:
    path = script(tmp_path, "screen 100 50 box 0 50 0 100 50 1 save out.png")
    out = run_cli("render", path, "-o", tmp_path, "--max-pixels", "4999")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert "screen 100 x 50 is more than the limit of 4999 pixels" in out.stderr
    assert "--max-pixels" in out.stderr and not (tmp_path / "out.png").exists()
    raised = run_cli("render", path, "-o", tmp_path, "--max-pixels", "5000")
    assert raised.returncode == 0, raised.stderr
    assert (tmp_path / "out.png").exists()


def test_default_canvas_limit(tmp_path: Path) -> None:
    path = script(tmp_path, "screen 100000 100000 sphere 1 1 1 1")  # 80 GB of z-buffer
    out = run_cli("render", path, "-o", tmp_path)
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"limit of {Limits.max_pixels} pixels" in out.stderr


def test_size_flag_is_checked_against_the_limit(tmp_path: Path) -> None:
    path = script(tmp_path, "sphere 1 1 1 1 save out.png")
    out = run_cli("render", path, "-o", tmp_path, "--size", "100000x100000")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert "canvas 100000x100000 is larger than the limit" in out.stderr
    out = run_cli("render", path, "-o", tmp_path, "--size", "10x10", "--max-pixels", "99")
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert run_cli("render", path, "-o", tmp_path, "--size", "10x10",
                   "--max-pixels", "100").returncode == 0


def test_steps_are_bounded_by_the_command_line(tmp_path: Path) -> None:
    path = script(tmp_path, "sphere 1 1 1 1")
    for steps in ("2", str(Limits.max_steps + 1), "1e9", "-5"):
        out = run_cli("render", path, "-o", tmp_path, "--steps", steps)
        assert out.returncode == cli.EXIT_USAGE, out.stderr
        assert "argument --steps:" in out.stderr and "Traceback" not in out.stderr
    assert run_cli("render", path, "-o", tmp_path, "--steps", "3").returncode == 0


# Limits.max_mesh_triangles has no flag: run the real CLI with a lower default, in a subprocess.
SMALL_MESH_LIMIT = """
import sys
from dataclasses import dataclass
from moviola import arguments, cli, settings

@dataclass(frozen=True)
class Small(settings.Limits):
    max_mesh_triangles: int = 1

arguments.Limits = Small  # the flags and their settings are made there
sys.exit(cli.main(sys.argv[1:]))
"""


def test_mesh_triangle_limit(tmp_path: Path) -> None:
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 9 0 0\nv 9 9 0\nv 0 9 0\nf 1 2 3 4\n")
    path = script(tmp_path, "sphere 5 5 0 2\nmesh :quad\nsave out.png\n")
    out = subprocess.run([sys.executable, "-c", SMALL_MESH_LIMIT, "render", str(path),
                          "-o", str(tmp_path)], capture_output=True, text=True, env=cli_env(),
                         timeout=60)
    assert_clean_failure(out, cli.EXIT_DATAERR)
    assert f"{path}:2:1: error:" in out.stderr
    assert "2 triangles is more than the limit of 1" in out.stderr
    assert not (tmp_path / "out.png").exists()
    assert run_cli("render", path, "-o", tmp_path).returncode == 0  # the default allows it


def _mesh_files(folder: Path, faces: int) -> list[Path]:
    """The same ``faces``-triangle strip as OBJ, ASCII and binary STL, PLY and OFF."""
    verts = [(float(i), float(i % 2), 0.0) for i in range(faces + 2)]
    tris = [(i, i + 1, i + 2) if i % 2 == 0 else (i + 1, i, i + 2) for i in range(faces)]
    obj = folder / "m.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in verts)
                   + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris))
    facets = "".join("facet normal 0 0 1\nouter loop\n"
                     + "".join(f"vertex {' '.join(map(str, verts[v]))}\n" for v in t)
                     + "endloop\nendfacet\n" for t in tris)
    ascii_stl = folder / "ascii.stl"
    ascii_stl.write_text(f"solid m\n{facets}endsolid m\n")
    binary_stl = folder / "binary.stl"
    header = b"solid, but binary".ljust(80) + faces.to_bytes(4, "little")
    binary_stl.write_bytes(header + b"".join(
        np.array([0, 0, 1, *(c for v in t for c in verts[v])], "<f4").tobytes() + b"\0\0"
        for t in tris))
    ply = folder / "m.ply"
    ply.write_text(f"ply\nformat ascii 1.0\nelement vertex {len(verts)}\nproperty float x\n"
                   "property float y\nproperty float z\n"
                   f"element face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
                   + "".join(f"{x} {y} {z}\n" for x, y, z in verts)
                   + "".join(f"3 {a} {b} {c}\n" for a, b, c in tris))
    off = folder / "m.off"
    off.write_text(f"OFF\n# a strip\n{len(verts)} {faces} 0\n"
                   + "".join(f"{x} {y} {z}\n" for x, y, z in verts)
                   + "".join(f"3 {a} {b} {c}\n" for a, b, c in tris))
    return [obj, ascii_stl, binary_stl, ply, off]


def test_mesh_limit_is_checked_before_the_file_is_parsed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    files = _mesh_files(tmp_path, 12)
    for path in files:
        assert len(meshes.load_mesh(path, max_triangles=12).faces) == 12, path
    monkeypatch.setattr(meshes, "_parse", lambda *a: pytest.fail("parsed a file over the limit"))
    for path in files:
        with pytest.raises(meshes.MeshError, match="12 faces is more than the limit of 11"):
            meshes.load_mesh(path, max_triangles=11)
