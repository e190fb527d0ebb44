"""A script writes only inside its output folder and reads meshes only from its own folders
(MDL.md, output paths), unless --allow-anywhere: every escape is refused with a diagnostic at
the command, and nothing is created outside."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from moviola import render_file, render_source
from moviola.diagnostics import CompileError
from test_cli import run

TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def refused(text: str, out: Path, match: str) -> CompileError:
    with pytest.raises(CompileError, match=match) as err:
        render_source(text, out)
    return err.value


@pytest.mark.parametrize("command", ["save {}/x.png", "save ../x.png", "save a/../../x.png",
                                     "basename {}/frame", "basename ../frame"])
def test_paths_that_leave_the_folder_are_refused_at_the_command(
        tmp_path: Path, command: str) -> None:
    out, outside = tmp_path / "out", tmp_path / "outside"
    line = command.format(outside)
    text = f"sphere 250 250 0 50\n{line}\n" + ("frames 2\n" if "basename" in line else "")
    error = refused(text, out, "would write outside the output folder")
    (diag,) = [d for d in error.diagnostics if d.is_error]
    assert diag.span is not None and (diag.span.line, diag.span.col) == (2, 1)
    assert not outside.exists() and not (tmp_path / "x.png").exists()


def test_a_symlinked_folder_is_refused_before_anything_is_drawn(tmp_path: Path) -> None:
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (out / "link").symlink_to(outside)
    error = refused("sphere 250 250 0 50\nsave link/x.png\n", out, "would leave")
    assert error.diagnostics[0].span is not None
    assert list(outside.iterdir()) == []


def test_a_symlink_as_the_file_is_refused_and_left_alone(tmp_path: Path) -> None:
    out, victim = tmp_path / "out", tmp_path / "victim.png"
    out.mkdir()
    victim.write_bytes(b"precious")
    (out / "x.png").symlink_to(victim)
    refused("sphere 250 250 0 50\nsave x.png\n", out, "is a symbolic link")
    assert victim.read_bytes() == b"precious" and (out / "x.png").is_symlink()


def test_animation_files_through_a_symlinked_folder_are_refused(tmp_path: Path) -> None:
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (out / "anim").symlink_to(outside)
    refused("frames 2 basename spin\nsphere 250 250 0 50\n", out, "would leave")
    assert list(outside.iterdir()) == []


def test_meshes_outside_the_scripts_folders_are_refused(tmp_path: Path) -> None:
    scripts, elsewhere = tmp_path / "scripts", tmp_path / "elsewhere"
    scripts.mkdir()
    elsewhere.mkdir()
    (elsewhere / "tri.obj").write_text(TRIANGLE)
    (scripts / "link.obj").symlink_to(elsewhere / "tri.obj")
    for written in (elsewhere / "tri.obj", "../elsewhere/tri.obj", "link.obj"):
        script = scripts / "s.mdl"
        script.write_text(f"mesh :{written}\n")
        cwd = Path.cwd()
        os.chdir(scripts)
        try:
            with pytest.raises(CompileError, match="outside the folders a script may read"):
                render_file(script)
            render_file(script, allow_anywhere=True)  # lifted
            render_file(script, mesh_path=[elsewhere])  # or that folder allowed
        finally:
            os.chdir(cwd)


def test_allow_anywhere_lifts_it(tmp_path: Path) -> None:
    out, outside = tmp_path / "out", tmp_path / "outside"
    render_source(f"sphere 250 250 0 50\nsave {outside}/x.png\nsave ../y.png\n", out,
                  allow_anywhere=True)
    assert (outside / "x.png").is_file() and (tmp_path / "y.png").is_file()


def test_the_cli_refuses_with_a_caret_and_allow_anywhere_lifts_it(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("sphere 250 250 0 50\nsave ../escape.png\n")
    out = run("render", script, "-o", tmp_path / "out")
    assert out.returncode == 65 and "Traceback" not in out.stderr
    assert "s.mdl:2:1: error: save '../escape.png' would write outside" in out.stderr
    assert "^~~~" in out.stderr and not (tmp_path / "escape.png").exists()
    lifted = run("render", script, "-o", tmp_path / "out", "--allow-anywhere")
    assert lifted.returncode == 0, lifted.stderr
    assert (tmp_path / "escape.png").is_file()
