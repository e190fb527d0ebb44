"""The ``moviola`` command as a user runs it: a subprocess, its output and its exit code."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from moviola import cli
from moviola.console import echoed

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, NO_COLOR="1")
    return subprocess.run([sys.executable, "-m", "moviola", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


def test_version_and_help() -> None:
    out = run("--version")
    assert out.returncode == 0 and out.stdout.startswith("moviola ")
    helped = run("render", "--help")
    assert helped.returncode == 0
    for flag in ("-o PATH", "--workers", "--fps", "--size", "--format", "exit codes"):
        assert flag in helped.stdout


def test_render_an_example(tmp_path: Path) -> None:
    out = run("render", ROOT / "examples" / "03_solids.mdl", "-o", tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "03_solids.png").read_bytes().startswith(b"\x89PNG")
    assert "wrote" in out.stderr


def test_compile_errors_point_at_the_source(tmp_path: Path) -> None:
    script = tmp_path / "bad.mdl"
    script.write_text("push\nsphre 1 2 3 4\nbox 1 2\nsave out.png\n")
    out = run("render", script, "-o", tmp_path)
    assert out.returncode == 65
    assert "Traceback" not in out.stderr
    assert f"{echoed(script)}:2:1: error:" in out.stderr
    assert "sphere" in out.stderr  # did you mean
    assert f"{echoed(script)}:3:" in out.stderr  # every error of the file, in one run
    assert "^" in out.stderr
    assert not (tmp_path / "out.png").exists()


def test_check_reports_ok_and_errors(tmp_path: Path) -> None:
    good = tmp_path / "good.mdl"
    good.write_text("sphere 1 2 3 4\n")
    bad = tmp_path / "bad.mdl"
    bad.write_text("pop\n")
    assert run("check", good).returncode == 0
    out = run("check", good, bad)
    assert out.returncode == 65
    assert f"{bad}:1:1" in out.stderr


def test_missing_script_and_unwritable_output(tmp_path: Path) -> None:
    assert run("render", tmp_path / "nope.mdl").returncode == 66
    script = tmp_path / "s.mdl"
    script.write_text("box 0 10 0 5 5 5 save x.png")
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    out = run("render", script, "-o", blocker / "sub")
    assert out.returncode == 73, out.stderr
    assert "Traceback" not in out.stderr


def test_tokens_lists_the_stream(tmp_path: Path) -> None:
    script = tmp_path / "t.mdl"
    script.write_text("PUSH move 1 2 3 // c\n")
    out = run("tokens", script)
    assert out.returncode == 0
    assert "move" in out.stdout.lower() and "1:1" in out.stdout


def test_tokens_of_a_script_that_is_not_utf8_is_an_error(tmp_path: Path) -> None:
    script = tmp_path / "latin1.mdl"
    script.write_bytes(b"push\n// caf\xe9\npop\n")
    out = run("tokens", script)
    assert out.returncode == cli.EXIT_DATAERR and out.stdout == ""
    assert f"{echoed(script)}:2:7: error: the file is not UTF-8 text" in out.stderr
    assert "    2 | // caf\\xe9\n      |       ^~~~\n" in out.stderr  # under the first bad byte


def test_the_process_exits_only_after_all_its_output(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The command ends with ``os._exit`` (no interpreter teardown): everything it printed must
    be flushed before, here ~300 kB of tokens through a pipe (several pipe buffers), byte for
    byte what ``main`` prints in-process; and the exit code is main's."""
    script = tmp_path / "long.mdl"
    script.write_text("push\n" + "move 1 2 3\nrotate x 45\n" * 2000 + "pop\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # buffered, as usual
    out = subprocess.run([sys.executable, "-m", "moviola", "tokens", str(script)],
                         capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert cli.main(["tokens", str(script)]) == 0
    printed = capsys.readouterr().out
    assert len(printed) > 200_000 and out.stdout == printed
    missing = run("render", ROOT / "no-such-script.mdl")
    assert missing.returncode == cli.EXIT_NOINPUT and "error: cannot read" in missing.stderr


def test_animation_writes_frames_and_gif(tmp_path: Path) -> None:
    script = tmp_path / "a.mdl"
    script.write_text("frames 3 basename a push move 10 10 0 k sphere 0 0 0 5 pop "
                      "vary k 0 2 0 2 screen 40 40")
    out = run("render", script, "-o", tmp_path, "--workers", "2", "--steps", "10")
    # screen after a drawing command is an error; fix the script and try again
    assert out.returncode == 65
    script.write_text("screen 40 40 frames 3 basename a push move 10 10 0 k sphere 0 0 0 5 pop "
                      "vary k 0 2 0 2")
    out = run("render", script, "-o", tmp_path, "--workers", "2", "--steps", "10")
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in (tmp_path / "anim").iterdir()) == [
        "a000.png", "a001.png", "a002.png"]
    assert (tmp_path / "a.gif").exists()


def test_100_frame_torus_animation_end_to_end(tmp_path: Path) -> None:
    """The benchmark scene: 100 frames of a 20,000-triangle torus → 100 PNGs and a GIF."""
    out = run("render", ROOT / "benchmarks" / "scenes" / "perf_torus.mdl", "-o", tmp_path)
    assert out.returncode == 0, out.stderr
    frames = sorted((tmp_path / "anim").glob("perf_torus*.png"))
    assert [p.name for p in frames[:2]] == ["perf_torus000.png", "perf_torus001.png"]
    assert len(frames) == 100
    from PIL import Image

    with Image.open(tmp_path / "perf_torus.gif") as gif:
        assert gif.n_frames == 100
        assert gif.info["duration"] == 20
    with Image.open(frames[50]) as im:
        assert im.size == (500, 500) and im.getbbox() is not None  # something was drawn


def test_a_render_does_not_import_scipy_linalg(tmp_path: Path) -> None:
    """SciPy is no dependency, but many environments have it, and importing ``scipy.linalg``
    costs 0.2 s of a cold still (Numba, the kernels' former compiler, used to probe it). Here
    a stand-in SciPy whose ``scipy.linalg`` refuses to be imported is first on the path."""
    fake = tmp_path / "site" / "scipy"
    (fake / "linalg").mkdir(parents=True)
    (fake / "__init__.py").write_text('__version__ = "1.14.0"\n')
    (fake / "linalg" / "__init__.py").write_text('raise RuntimeError("scipy.linalg imported")\n')
    env = dict(os.environ, NO_COLOR="1",
               PYTHONPATH=os.pathsep.join([str(tmp_path / "site"), str(ROOT / "src")]))
    out = subprocess.run([sys.executable, "-m", "moviola", "render",
                          ROOT / "examples" / "03_solids.mdl", "-o", tmp_path / "out"],
                         capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "out" / "03_solids.png").is_file()


def test_a_misspelt_subcommand_gets_a_suggestion(tmp_path: Path) -> None:
    out = run("rendr", tmp_path / "x.mdl")
    assert out.returncode == 2
    assert "did you mean 'render'?" in out.stderr


def test_skip_unknown_turns_a_student_command_into_a_warning(tmp_path: Path) -> None:
    script = tmp_path / "own.mdl"
    script.write_text("push\ntetra 1 2 3\nsphere 250 250 0 100\npop\nsave out.png\n")
    strict = run("check", script)
    assert strict.returncode == 65
    assert f"{echoed(script)}:2:1: error: unknown command" in strict.stderr
    lenient = run("check", "--skip-unknown", script)
    assert lenient.returncode == 0, lenient.stderr
    assert f"{echoed(script)}:2:1: warning: unknown command 'tetra' skipped" in lenient.stderr
    rendered = run("render", "--skip-unknown", script, "-o", tmp_path)
    assert rendered.returncode == 0, rendered.stderr
    assert (tmp_path / "out.png").read_bytes().startswith(b"\x89PNG")


def test_frames_and_frame_choose_a_range_both_ends_included() -> None:
    from moviola.cli import build_parser

    parse = build_parser().parse_args
    assert parse(["render", "a.mdl", "--frames", "10:20"]).frame_range == (10, 21)
    assert parse(["render", "a.mdl", "--frame", "15"]).frame_range == (15, 16)
    assert parse(["render", "a.mdl", "--frames", ":3"]).frame_range == (0, 4)
    assert parse(["render", "a.mdl", "--frames", "7:"]).frame_range[0] == 7
    for bad in ("20:10", "x:3", "3", "-1:4"):
        with pytest.raises(SystemExit):
            parse(["render", "a.mdl", "--frames", bad])


def test_mp4_without_its_extra_is_a_set_up_problem_not_the_scripts(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "imageio_ffmpeg" else real(name, *a))
    script = tmp_path / "spin.mdl"
    script.write_text("screen 20 20\nframes 2\nbasename spin\nsphere 10 10 0 5\n")
    out = tmp_path / "out"
    code = cli.main(["render", str(script), "-o", str(out), "--format", "mp4", "--no-color"])
    stderr = capsys.readouterr().err
    assert code == cli.EXIT_USAGE, stderr
    assert stderr.startswith("error: MP4 output needs the mp4 extra"), stderr
    assert "1 error" not in stderr and "nothing was rendered" not in stderr
    assert not out.exists() or list(out.rglob("*")) == []


def test_display_without_a_screen_is_said_once_per_render(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    still = tmp_path / "still.mdl"
    still.write_text("screen 20 20\nsphere 10 10 0 5\ndisplay\n")
    assert cli.main(["render", str(still), "-o", str(tmp_path / "o1"), "--no-color"]) == 0
    lines = capsys.readouterr().err.splitlines()
    shown = echoed(tmp_path / "o1" / "display.png")
    assert [line for line in lines if shown in line] == [
        f"display: wrote {shown}; did not open it: no screen here (DISPLAY is not set)"]
    anim = tmp_path / "anim.mdl"
    anim.write_text("screen 20 20\nframes 6\nbasename a\nvary k 0 5 0 1\n"
                    "sphere 10 10 0 5\ndisplay\n")
    out = tmp_path / "o2"
    assert cli.main(["render", str(anim), "-o", str(out), "--no-color"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert [line for line in lines if "display" in line.split("/")[-1]] == [
        f"display: wrote {echoed(out / 'display.png')}; did not open it: no screen here "
        "(DISPLAY is not set)",
        f"wrote 5 more displays: {echoed(out / 'display-2.png')} … display-6.png"]
    assert sorted(p.name for p in out.glob("display*.png")) == [
        "display-2.png", "display-3.png", "display-4.png", "display-5.png", "display-6.png",
        "display.png"]


def test_a_frame_range_on_a_still_is_a_command_line_error(tmp_path: Path) -> None:
    out = tmp_path / "out"
    for flags in (["--frame", "1"], ["--frames", "0:3"]):
        done = run("render", ROOT / "examples" / "06_robot.mdl", "-o", out, *flags)
        assert done.returncode == 2, done.stderr
        assert done.stderr.startswith("error: --frame and --frames choose frames of an "
                                      "animation;"), done.stderr
        assert "is a still" in done.stderr and "rendered" not in done.stderr
        assert not out.exists()


def test_a_frame_range_past_the_last_frame_says_which_frames_are_rendered(tmp_path: Path
                                                                        ) -> None:
    script = tmp_path / "short.mdl"
    script.write_text("screen 100 100\nframes 4\nbasename s\nvary k 0 3 0 1\n"
                      "move 1 0 0 k\nsphere 50 50 0 20\n")
    done = run("render", script, "-o", tmp_path / "out", "--frames", "2:9", "--format", "frames")
    assert done.returncode == 0, done.stderr
    assert ("warning: the animation has 4 frames (0 to 3): frames 2 to 9 asked for, so 2 to 3 "
            "are rendered") in done.stderr
    assert sorted(p.name for p in (tmp_path / "out" / "anim").iterdir()) == ["s002.png", "s003.png"]
    within = run("render", script, "-o", tmp_path / "in", "--frames", "0:3", "--format", "frames")
    assert "warning" not in within.stderr, within.stderr


@pytest.mark.parametrize(("extra", "missing", "argv"), [
    ("mp4", "imageio_ffmpeg", ["render", "{anim}", "-o", "{out}", "--format", "mp4"]),
    ("cluster", "distributed", ["render", "{anim}", "-o", "{out}", "--cluster", "local:1"]),
    ("serve", "uvicorn", ["serve", "--port", "1"]),
])
def test_every_missing_extra_is_exit_2_with_both_ways_to_install_it(
        extra: str, missing: str, argv: list[str], tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, missing, None)  # as if not installed
    anim = tmp_path / "spin.mdl"
    anim.write_text("screen 20 20\nframes 2\nbasename spin\nsphere 10 10 0 5\n")
    out = tmp_path / "out"
    args = [a.format(anim=anim, out=out) for a in argv]
    code = cli.main([*args, "--no-color"] if argv[0] == "render" else args)
    stderr = capsys.readouterr().err
    assert code == cli.EXIT_USAGE, stderr
    assert f"needs the {extra} extra" in stderr
    assert f"pip install -e '.[{extra}]' in a checkout, or pip install 'moviola[{extra}]'" \
        in stderr, stderr
    assert not out.exists()


def test_the_frames_and_pov_scenes_written_are_counted_in_words(tmp_path: Path) -> None:
    script = tmp_path / "spin.mdl"
    script.write_text("frames 3\nbasename spin\nvary k 0 2 0 1\nscreen 30 30\n"
                      "push move 15 15 0 rotate y 90 k box -5 5 5 10 10 10 pop\n")
    one = run("render", script, "-o", "one", "--frame", "1", cwd=tmp_path)
    assert "wrote 1 frame: one/anim/spin001.png\n" in one.stderr, one.stderr
    pov = run("render", script, "-o", "pov", "--format", "pov", cwd=tmp_path)
    assert "wrote 3 frames: pov/anim/spin000.png … spin002.png\n" in pov.stderr, pov.stderr
    assert "wrote 3 POV-Ray scenes: pov/anim/spin000.pov … spin002.pov\n" in pov.stderr


def test_a_long_script_path_is_echoed_cut_to_its_last_80_characters(tmp_path: Path) -> None:
    deep = tmp_path / ("folder_" * 30) / "and_a_long_name.mdl"
    deep.parent.mkdir(parents=True)
    deep.write_text("screen 20 20\nsphre 10 10 0 5\n")
    for argv in (["render", deep, "-o", tmp_path], ["check", deep],
                 ["render", deep.with_name("missing.mdl")]):
        done = run(*argv)
        assert done.returncode in (65, 66), done.stderr
        assert str(deep.parent) not in done.stderr, done.stderr
        cut = [w for w in done.stderr.split() if w.startswith("…")]
        paths = [re.sub(r"(:\d+)*:$", "", w) for w in cut]  # no line, column, colon
        assert paths and all(len(p) <= 80 for p in paths), done.stderr
    assert f"…{str(deep)[-79:]}:2:1: error: unknown command 'sphre'" in run(
        "check", deep).stderr


def test_output_on_a_device_or_under_a_file_names_what_is_in_the_way(tmp_path: Path) -> None:
    still = ROOT / "examples" / "03_solids.mdl"
    device = run("render", still, "-o", "/dev/full")
    assert device.returncode == 73, device.stderr
    assert device.stderr == ("error: cannot write /dev/full/03_solids.png: /dev/full is a "
                             "device or a pipe, not a folder\n")
    (tmp_path / "a").write_text("a file")
    under = run("render", still, "-o", Path("a") / "b" / "pic.png", cwd=tmp_path)
    assert under.returncode == 73, under.stderr
    assert under.stderr == "error: cannot write a/b/pic.png: a is a file, not a folder\n"
    assert "File exists" not in device.stderr + under.stderr


def test_tokens_on_a_full_standard_output_says_so(tmp_path: Path) -> None:
    script = tmp_path / "long.mdl"
    script.write_text("box 0 0 0 1 1 1\n" * 2000)  # more than a buffer of stdout
    for text in ("box 0 0 0 1 1 1\n", script.read_text()):
        script.write_text(text)
        with open("/dev/full", "w") as full:
            done = subprocess.run([sys.executable, "-m", "moviola", "tokens", script],
                                  stdout=full, stderr=subprocess.PIPE, text=True,
                                  env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
        assert done.returncode == 73, done.stderr
        assert done.stderr == ("error: cannot write to the standard output: No space left "
                               "on device\n")


def test_aa_samples_count_against_the_pixel_and_memory_limits(tmp_path: Path) -> None:
    still = ROOT / "examples" / "06_robot.mdl"
    big = ("render", still, "-o", tmp_path, "--size", "8192x8192", "--aa", "16")
    pixels = run(*big)
    assert pixels.returncode == 65, pixels.stderr
    assert "at 16x16 samples a pixel (17179869184 samples) is larger than the limit" in \
        pixels.stderr
    memory = run(*big, "--max-pixels", "100000000000")
    assert memory.returncode == 65, memory.stderr
    assert "a 8192x8192 still at 16x16 samples needs 176.9 GiB of memory" in memory.stderr
    for done in (pixels, memory):
        assert "internal error" not in done.stderr and "MemoryError" not in done.stderr
    assert not list(tmp_path.iterdir())


def test_memory_the_system_refuses_is_exit_71_not_an_internal_error(tmp_path: Path) -> None:
    import resource

    def two_gib() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    env = dict(os.environ, NO_COLOR="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    done = subprocess.run(
        [sys.executable, "-m", "moviola", "render", str(ROOT / "examples" / "06_robot.mdl"),
         "-o", str(tmp_path), "--size", "4096x4096", "--aa", "8", "--max-pixels", str(2**40),
         "--max-animation-gib", "1000"], capture_output=True, text=True, env=env,
        preexec_fn=two_gib, timeout=300)
    assert done.returncode == 71, done.stderr
    assert done.stderr.startswith("error: out of memory:"), done.stderr
    assert "Traceback" not in done.stderr and not list(tmp_path.iterdir())


def test_the_memory_estimate_of_aa_holds_what_a_render_takes(tmp_path: Path) -> None:
    from moviola import preflight
    from moviola.compiler import compile_file
    from moviola.settings import RenderSettings

    still = ROOT / "examples" / "06_robot.mdl"
    estimate = preflight.render_bytes(compile_file(still), RenderSettings(aa=16))
    proc = subprocess.Popen([sys.executable, "-m", "moviola", "render", str(still), "-o",
                             str(tmp_path), "--aa", "16", "--quiet"])
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)  # waited for: Popen need not
    assert proc.returncode == 0
    peak = usage.ru_maxrss * 1024  # kilobytes on Linux
    # Python, NumPy and the rest of a still take ~50 MB; the samples take the estimate.
    assert 0.8 * estimate < peak < estimate + (200 << 20), (peak, estimate)


def test_a_garbage_binary_stl_is_one_line_of_ours_not_the_mesh_librarys(
        tmp_path: Path) -> None:
    import random
    import struct

    triangles = 20
    garbage = random.Random(2).randbytes(50 * triangles)  # NaNs among them: NumPy warns
    (tmp_path / "junk.stl").write_bytes(b"\0" * 80 + struct.pack("<I", triangles) + garbage)
    script = tmp_path / "m.mdl"
    script.write_text("mesh :junk.stl\n")
    done = run("render", script, "-o", tmp_path / "out", cwd=tmp_path)
    assert done.returncode == 65, done.stderr
    assert done.stderr.splitlines() == [
        f"{echoed(script)}:1:1: error: {tmp_path / 'junk.stl'}: vertex coordinates must "
        "be finite 3-D numbers",
        "    1 | mesh :junk.stl",
        "      | ^~~~",
        f"{echoed(script)}: 1 error; nothing was rendered"], done.stderr


@pytest.mark.parametrize(("save", "output"), [("anim/a.png", "out"),
                                               ("f_.png", "out/f_###.png")])
def test_a_save_that_would_be_overwritten_by_a_frame_file_is_an_error_at_the_command(
        save: str, output: str, tmp_path: Path) -> None:
    script = tmp_path / "a.mdl"
    script.write_text(f"frames 3\nbasename a\nscreen 20 20\nsphere 10 10 0 5\nsave {save}\n")
    done = run("render", script, "-o", output, cwd=tmp_path)
    assert done.returncode == 65, done.stderr
    frame = "anim/a000.png" if save.startswith("anim") else "f_000.png"
    assert done.stderr.startswith(f"{echoed(script)}:5:1: error: save {save} writes "
                                  f"{frame}, which is a frame file of the animation"), done.stderr
    assert not (tmp_path / "out").exists()
    fine = run("render", script, "-o", "elsewhere/g_###.png", cwd=tmp_path)
    assert fine.returncode == 0, fine.stderr


def test_the_help_of_transparent_says_gif_is_written_opaque() -> None:
    helped = run("render", "--help").stdout
    flag = " ".join(helped[helped.index("\n  --transparent"):].split("--size")[0].split())
    assert "GIF" in flag and "opaque" in flag and "transparent colour" not in flag, flag


def test_tokens_of_a_file_that_is_not_utf8_is_the_compilers_error_and_65(
        tmp_path: Path) -> None:
    script = tmp_path / "latin.mdl"
    script.write_bytes(b"sphere 1 2 3 4\nbox \xff\xfe 1\n")
    tokens, check = run("tokens", script), run("check", script)
    assert tokens.returncode == check.returncode == 65, tokens.stderr
    assert f"{echoed(script)}:2:5: error: the file is not UTF-8 text" in tokens.stderr
    assert tokens.stdout == ""
