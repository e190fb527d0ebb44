"""``moviola steps``, ``diff``, ``gallery`` and ``--view`` from the command line: files, messages,
exit codes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from moviola import cli
from moviola.console import echoed
from moviola.render import views

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "fidelity" / "reference"
ARM = REFERENCE / "arm.mdl"


def _image(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _frames(path: Path) -> int:
    with Image.open(path) as im:
        return int(getattr(im, "n_frames", 1))


def test_render_with_a_view_writes_the_view(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("screen 101 101\nsphere 50 50 0 40\n")
    assert cli.main(["render", str(script), "--view", "depth", "-o", str(tmp_path / "d.png"),
                     "--quiet"]) == 0
    depth = _image(tmp_path / "d.png")
    assert depth[50, 50].tolist() == [255, 255, 255] and depth[0, 0].tolist() == [0, 0, 0]


def test_watch_takes_a_view_as_render_does() -> None:
    from moviola.arguments import settings_from

    args = cli.build_parser().parse_args(["watch", str(ARM), "--view", "edges"])
    assert settings_from(args).view == "edges"


def test_an_unknown_view_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        cli.main(["render", str(ARM), "--view", "normal"])
    assert stop.value.code == 2
    assert "invalid choice: 'normal'" in capsys.readouterr().err


def test_steps_writes_one_frame_per_drawing_command(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["steps", str(ROOT / "examples" / "06_robot.mdl"), "-o", str(tmp_path)]) == 0
    out = tmp_path / "06_robot_steps.gif"
    assert _frames(out) == 9
    assert f"wrote {echoed(out)}: 9 steps, one per drawing command" in \
        capsys.readouterr().err


def test_steps_of_an_animation_builds_the_frame_asked_for(tmp_path: Path) -> None:
    script = tmp_path / "a.mdl"
    script.write_text("frames 4 basename a\nvary k 0 3 0 1\nmove 300 0 0 k\n"
                      "sphere 100 250 0 50\nbox 0 500 0 50 50 50\n")
    out = tmp_path / "a.png"
    assert cli.main(["steps", str(script), "-o", str(out), "--frame", "3", "--view", "lines",
                     "--quiet"]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 2  # type: ignore[attr-defined]
        im.seek(1)
        last = np.asarray(im.convert("RGB"))
    assert tuple(last[250, 400]) == views.line_color(0)  # the sphere moved right by 300
    assert cli.main(["steps", str(script), "-o", str(out), "--frame", "4"]) == 2


def test_steps_of_a_broken_script_say_why(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    script = tmp_path / "b.mdl"
    script.write_text("sphere 1 2 3\n")
    assert cli.main(["steps", str(script), "-o", str(tmp_path)]) == 65
    err = capsys.readouterr().err
    assert "b.mdl:1:1: error: sphere expects 4 numbers" in err and "nothing was drawn" in err
    assert not list(tmp_path.glob("*.gif"))
    assert cli.main(["steps", str(tmp_path / "none.mdl")]) == 66
    assert cli.main(["steps", str(ARM), "-o", str(tmp_path / "x.jpg")]) == 2


def test_diff_passes_a_match_and_writes_its_differences(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    out = tmp_path / "d.png"
    code = cli.main(["diff", str(ARM), str(REFERENCE / "arm.course.png"), "-o", str(out)])
    line = capsys.readouterr().out
    assert code == 0 and f"{ARM}: matches: interior 100.00%" in line
    picture = _image(out)
    assert (picture == (255, 0, 0)).all(axis=-1).sum() == int(line.split(", ")[2].split()[0])


def test_diff_of_different_pictures_exits_one(capsys: pytest.CaptureFixture[str]) -> None:
    code = cli.main(["diff", str(ARM), str(REFERENCE / "tori.course.png")])
    assert code == 1 and ": DIFFERS: interior" in capsys.readouterr().out
    assert cli.main(["diff", str(REFERENCE / "tori.course.png"), str(REFERENCE / "tori.mdl"),
                     "--tolerance", "0.5"]) == 0


def test_diff_of_unreadable_or_mismatched_pictures_exits_two(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    Image.fromarray(np.zeros((10, 10, 3), np.uint8)).save(tmp_path / "small.png")
    assert cli.main(["diff", str(tmp_path / "small.png"), str(REFERENCE / "arm.course.png")]) == 2
    assert "the pictures differ in size: 10x10 and 500x500" in capsys.readouterr().err
    (tmp_path / "notes.txt").write_text("hello")
    assert cli.main(["diff", str(tmp_path / "notes.txt"), str(REFERENCE / "arm.course.png")]) == 2
    assert "notes.txt: not an image" in capsys.readouterr().err
    (tmp_path / "bad.mdl").write_text("sphre 1 2 3 4\n")
    assert cli.main(["diff", str(tmp_path / "bad.mdl"), str(REFERENCE / "arm.course.png")]) == 2
    err = capsys.readouterr().err
    assert "unknown command 'sphre'" in err and "cannot render" in err


def test_diff_over_a_class_gives_a_line_per_student(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    arm = ARM.read_text()
    moved = arm.replace("move 120 120 0", "move 150 120 0")
    students = {"alice/arm.mdl": arm, "bob/arm.mdl": moved, "carol/arm.mdl": "sphre 1\n",
                "dave/arm.png": None}
    for rel, text in students.items():
        path = tmp_path / "class" / rel
        path.parent.mkdir(parents=True)
        if text is None:
            Image.fromarray(_image(REFERENCE / "arm.course.png")).save(path)
        else:
            path.write_text(text)
    assert "move 120 120 0" in arm
    code = cli.main(["diff", str(tmp_path / "class"), str(REFERENCE / "arm.course.png"), "-o",
                     str(tmp_path / "diffs")])
    captured = capsys.readouterr()
    lines = captured.out.strip().split("\n")
    assert code == 2 and len(lines) == 3  # carol's is an error on stderr
    assert lines[0].startswith(f"{tmp_path / 'class/alice/arm.mdl'}: matches")
    assert lines[1].startswith(f"{tmp_path / 'class/bob/arm.mdl'}: DIFFERS")
    assert lines[2].startswith(f"{tmp_path / 'class/dave/arm.png'}: matches")
    assert "cannot render" in captured.err and "carol/arm.mdl" in captured.err
    assert (tmp_path / "diffs" / "bob" / "arm.mdl.diff.png").is_file()


def test_gallery_makes_the_site_and_says_so(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "class" / "eve").mkdir(parents=True)
    (tmp_path / "class" / "eve" / "ball.mdl").write_text("sphere 250 250 0 100\n")
    site = tmp_path / "site"
    assert cli.main(["gallery", str(tmp_path / "class"), "-o", str(site), "--workers", "1",
                     "--time-limit", "30"]) == 0
    err = capsys.readouterr().err
    assert "1 cards (1 ok): 1 made, 0 kept" in err
    assert f"open {echoed(site / 'index.html')}" in err
    assert cli.main(["gallery", str(tmp_path / "none"), "-o", str(site)]) == 66
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "index.html").write_text("<html>my own page</html>")
    assert cli.main(["gallery", str(tmp_path / "class"), "-o", str(tmp_path / "mine")]) == 2
    assert "is not a Moviola gallery: it is not replaced" in capsys.readouterr().err
    assert (tmp_path / "mine" / "index.html").read_text() == "<html>my own page</html>"


def test_the_help_lists_the_teaching_commands(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    out = capsys.readouterr().out
    for word in ("steps", "diff", "gallery", "1 one differs"):
        assert word in out


def test_diff_finds_a_students_meshes_in_their_repository(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    repo = tmp_path / "class" / "erin"
    (repo / "scenes").mkdir(parents=True)
    (repo / "models").mkdir()
    (repo / "models" / "tri.obj").write_text("v 0 0 0\nv 400 0 0\nv 0 400 0\nf 1 2 3\n")
    (repo / "scenes" / "tri.mdl").write_text("move 50 50 0\nmesh :tri\n")
    reference = tmp_path / "tri.mdl"
    reference.write_text("move 50 50 0\nmesh :" + str(repo / "models" / "tri.obj") + "\n")
    code = cli.main(["diff", str(tmp_path / "class"), str(reference), "--allow-anywhere"])
    assert code == 0, capsys.readouterr().err
    assert "scenes/tri.mdl: matches: interior 100.00%, outline 100.00%" in capsys.readouterr().out
