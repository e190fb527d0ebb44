"""The corpus: realistic course-style scripts that must all compile; golden dumps for a few.

A script states each warning it is expected to give in a comment, ``// warning: TEXT``, in
order; any other warning fails its test.

Set ``MOVIOLA_UPDATE_GOLDEN=1`` to rewrite the golden files after an intended change.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from moviola.compiler import compile_file
from moviola.program.ops import Op, Program

HERE = Path(__file__).parent
CORPUS = sorted((HERE / "corpus").glob("*.mdl"))
GOLDEN = ("robot", "face", "solar_system", "tween_poses", "lights", "coordinate_systems")


def op_line(program: Program, op: Op) -> str:
    """``LINE: Op(fields)``: where an op came from by line only, so moving a token along its
    line (a column shift) leaves the dump alone."""
    span = program.where(op)
    where = span.line if span is not None else "-"
    return f"{where}: " + repr(op).replace(str(HERE), "<tests>")  # a repr shows no position


def dump(program: Program) -> str:
    """A stable text form of a Program: one op a line, then the scene-wide fields."""
    lines = [op_line(program, op) for op in program.ops]
    lines += [f"size {program.width}x{program.height}", f"frames {program.frames}",
              f"basename {program.basename}", f"ambient {program.ambient}",
              f"camera {program.camera}"]
    lines += [f"light {light}" for light in program.lights]
    lines.append("knobs " + " ".join(program.knobs.names))
    lines += [" ".join(f"{v:.6g}" for v in row) for row in program.knobs.values]
    lines += [f"warning {w.span.line if w.span else '-'} {w.message}" for w in program.warnings]
    return "\n".join(lines) + "\n"


def test_corpus_is_big_enough() -> None:
    assert len(CORPUS) >= 15


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_corpus_compiles(path: Path) -> None:
    program = compile_file(path, cwd=path.parent.parent)  # run from tests/compiler
    assert program.ops
    stated = re.findall(r"//\s*warning:\s*(.*?)\s*$", path.read_text(), re.MULTILINE)
    got = [w.message for w in program.warnings]
    assert len(got) == len(stated) and all(s in m for s, m in zip(stated, got, strict=True)), got


@pytest.mark.parametrize("name", GOLDEN)
def test_golden(name: str) -> None:
    text = dump(compile_file(HERE / "corpus" / f"{name}.mdl", cwd=HERE / "corpus"))
    golden = HERE / "golden" / f"{name}.txt"
    if os.environ.get("MOVIOLA_UPDATE_GOLDEN") == "1":
        golden.write_text(text)
    assert golden.exists(), "run with MOVIOLA_UPDATE_GOLDEN=1 to create the golden file"
    assert text == golden.read_text()


def test_a_column_shift_leaves_the_dump_alone(tmp_path: Path) -> None:
    source = (HERE / "corpus" / "robot.mdl").read_text()
    shifted = tmp_path / "robot.mdl"
    shifted.write_text("".join("   " + line for line in source.splitlines(keepends=True)))
    original = dump(compile_file(HERE / "corpus" / "robot.mdl", cwd=HERE / "corpus"))
    assert dump(compile_file(shifted, cwd=HERE / "corpus")) == original
