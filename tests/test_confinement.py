"""A script writes only inside its output folder and reads meshes only from its own folders
(MDL.md, output paths), unless --allow-anywhere: every escape is refused with a diagnostic at
the command, and nothing is created outside."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

import moviola
from moviola import render_file, render_source
from moviola.diagnostics import CompileError
from moviola.output import files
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


def test_a_mesh_outside_gets_the_same_answer_whether_it_exists_or_not(tmp_path: Path) -> None:
    """No oracle: what a script is told about a place outside its folders does not depend on
    what is there (nor shows its real case or where a link leads)."""
    scripts, elsewhere = tmp_path / "scripts", tmp_path / "elsewhere"
    scripts.mkdir()
    elsewhere.mkdir()
    (elsewhere / "Tri.obj").write_text(TRIANGLE)
    (scripts / "link.obj").symlink_to(elsewhere / "Tri.obj")
    (scripts / "dangling.obj").symlink_to(elsewhere / "none.obj")
    said = set()
    for written in (f"{elsewhere}/tri.obj", f"{elsewhere}/none.obj", "../elsewhere/tri.obj",
                    "../elsewhere/none.obj", "link.obj", "dangling.obj"):
        with pytest.raises(CompileError) as err:
            moviola.compile_source(f"mesh :{written}\n", script_dir=scripts, cwd=scripts)
        (diag,) = err.value.diagnostics
        assert "Tri" not in f"{diag.message} {diag.hint}"
        said.add((re.sub(r"'[^']*'", "NAME", diag.message), diag.hint))
    assert len(said) == 1 and "outside the folders a script may read" in said.pop()[0]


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


def _skip_preflight(monkeypatch: pytest.MonkeyPatch) -> None:
    """The check before drawing passes whatever is on disk: what a folder swapped for a link
    after it (or a link made after it) leaves the writes to catch."""
    monkeypatch.setattr(files, "confined", lambda root, path: path)


def test_a_link_made_after_the_check_at_the_final_name_is_not_written_through(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out, victim = tmp_path / "out", tmp_path / "victim.png"
    out.mkdir()
    victim.write_bytes(b"precious")
    (out / "x.png").symlink_to(victim)
    _skip_preflight(monkeypatch)
    with pytest.raises(files.EscapeError, match="is a symbolic link"):
        render_source("sphere 250 250 0 50\nsave x.png\n", out)
    assert victim.read_bytes() == b"precious" and (out / "x.png").is_symlink()
    assert sorted(p.name for p in out.iterdir()) == ["x.png"]  # no temporary file left


@pytest.mark.parametrize("text", ["sphere 250 250 0 50\nsave sub/x.png\n",
                                  "frames 2 basename spin\nsphere 250 250 0 50\n"])
def test_a_folder_swapped_for_a_link_after_the_check_is_refused_as_it_is_entered(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, text: str) -> None:
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    folder = "sub" if "sub/" in text else "anim"
    (out / folder).symlink_to(outside)
    _skip_preflight(monkeypatch)
    with pytest.raises(files.EscapeError, match=f"{folder} is a symbolic link"):
        render_source(text, out, format="frames")
    assert list(outside.iterdir()) == []


def test_a_folder_swapped_while_the_file_is_written_keeps_the_file_inside(
        tmp_path: Path) -> None:
    root, outside = tmp_path / "out", tmp_path / "outside"
    outside.mkdir()
    with files.atomic_open(root / "sub" / "x.png", root=root) as fh:
        (root / "sub").rename(root / "moved")  # the folder goes, a link takes its name
        (root / "sub").symlink_to(outside)
        fh.write(b"image")
    assert (root / "moved" / "x.png").read_bytes() == b"image"
    assert list(outside.iterdir()) == []


def test_an_outside_writer_writes_through_the_held_folder(tmp_path: Path) -> None:
    root, outside = tmp_path / "out", tmp_path / "outside"
    outside.mkdir()
    with files.atomic_path(root / "sub" / "movie.mp4", suffix=".mp4", root=root) as tmp:
        assert tmp.name.endswith(".mp4")
        (root / "sub").rename(root / "moved")
        (root / "sub").symlink_to(outside)
        tmp.write_bytes(b"movie")  # by name, as ffmpeg writes it
    assert (root / "moved" / "movie.mp4").read_bytes() == b"movie"
    assert list(outside.iterdir()) == []


@pytest.mark.parametrize("written", ["../x.png", "/elsewhere/x.png"])
def test_a_write_below_a_root_stays_below_it_as_written(tmp_path: Path, written: str) -> None:
    with pytest.raises(files.EscapeError, match="would leave"):
        files.write_atomic(tmp_path / "out" / written, b"x", root=tmp_path / "out")
    assert not (tmp_path / "x.png").exists()


def test_allow_anywhere_writes_through_linked_folders_and_replaces_a_final_link(
        tmp_path: Path) -> None:
    out, outside, victim = tmp_path / "out", tmp_path / "outside", tmp_path / "victim.png"
    out.mkdir()
    outside.mkdir()
    victim.write_bytes(b"kept")
    (out / "sub").symlink_to(outside)
    (out / "x.png").symlink_to(victim)
    render_source("sphere 250 250 0 50\nsave sub/y.png\nsave x.png\n", out,
                  allow_anywhere=True)
    assert (outside / "y.png").is_file()
    assert not (out / "x.png").is_symlink() and victim.read_bytes() == b"kept"
