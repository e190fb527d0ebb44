"""Mutated MDL scripts for pipeline fuzzing, and the one check every outcome must pass.

Input: seed scripts (this folder's ``scripts/``, the compiler corpus, the examples) and
hypothesis draws.
Knows: the ways a script goes wrong in the wild — tokens deleted, duplicated or swapped, random
bytes, huge numbers, NaN and inf, deep push nesting, long lines, bytes that are not UTF-8, empty
files — and what "handled" means: the script compiles and renders, or ``CompileError`` holds
error diagnostics that each point at ``file:line:col`` inside the file.
Output: the strategy :func:`scripts` (bytes) and :func:`check_pipeline`. Used by ``test_fuzz.py``
and by ``benchmarks/fuzz.py`` (the long run outside CI).
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import strategies as st

from moviola.compiler import CompileError, compile_file
from moviola.compiler.commands import COMMANDS
from moviola.diagnostics import Diagnostic

HERE = Path(__file__).resolve().parent
TESTS = HERE.parent
OWN_SEEDS: tuple[bytes, ...] = tuple(p.read_bytes() for p in sorted(HERE.glob("scripts/*.mdl")))
SEEDS: tuple[bytes, ...] = tuple(
    p.read_bytes()
    for pattern in ("reliability/scripts/*.mdl", "compiler/corpus/*.mdl", "../examples/*.mdl")
    for p in sorted(TESTS.glob(pattern))
)
MAX_FRAMES = 6  # seeds with more frames become (handled) diagnostics, keeping each case fast
SIZE = (24, 18)
WORDS: tuple[bytes, ...] = (
    *(c.encode() for c in COMMANDS), b"x", b"y", b"z", b"k", b"shiny", b"arm", b"a", b"flat",
    b"phong", b"ease_in", b":", b":models/tri.obj", b":teapot", b"//", b"#", b"\n",
)
NUMBERS: tuple[bytes, ...] = (
    b"0", b"-0", b"1", b"-2.5", b".5", b"4.", b"+3", b"1e-3", b"1e308", b"-1e308", b"1e309",
    b"1e999", b"-1e400", b"4.9e-324", b"1e-320", b"9" * 400, b"nan", b"NaN", b"inf", b"-inf",
    b"1.2.3", b"3x", b"0x10", b"1_000",
)
HOSTILE: tuple[bytes, ...] = (
    b"scale 1e300 1e300 1e300 scale 1e300 1e300 1e300", b"scale 0 0 0", b"move 1e308 0 0",
    b"rotate x 1e308", b"frames 1000000", b"screen 100000 100000", b"screen 0 0", b"pop",
    b"\xff\xfe", b"\xc3", b"\x80abc", b"\x00", b"\r\n", b"\t", b"\xe9",
)


@st.composite
def _token(draw: st.DrawFn) -> bytes:
    kind = draw(st.sampled_from(["word", "number", "float", "hostile", "bytes"]))
    if kind == "word":
        return draw(st.sampled_from(WORDS))
    if kind == "number":
        return draw(st.sampled_from(NUMBERS))
    if kind == "float":
        return repr(draw(st.floats())).encode()  # includes nan, inf, -0.0, 5e-324
    if kind == "hostile":
        return draw(st.sampled_from(HOSTILE))
    return draw(st.binary(max_size=8))


@st.composite
def scripts(draw: st.DrawFn, max_line: int = 20_000, max_depth: int = 3_000) -> bytes:
    """A seed script with one to six mutations (or, rarely, an empty file)."""
    if draw(st.integers(0, 40)) == 0:
        return b""
    # Half the time one of the small seeds here, which render (the corpus mostly has too many
    # frames for MAX_FRAMES, so its mutants exercise the compiler's diagnostics).
    tokens = draw(st.sampled_from(OWN_SEEDS) | st.sampled_from(SEEDS)).split()
    for _ in range(draw(st.integers(1, 6))):
        if not tokens:
            tokens = [b"push"]
        i = draw(st.integers(0, len(tokens) - 1))
        action = draw(st.sampled_from(
            ["delete", "duplicate", "swap", "replace", "insert", "nest", "long"]))
        if action == "delete":
            del tokens[i]
        elif action == "duplicate":
            tokens.insert(i, tokens[i])
        elif action == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif action == "replace":
            tokens[i] = draw(_token())
        elif action == "insert":
            tokens.insert(i, draw(_token()))
        elif action == "nest":
            depth = draw(st.integers(1, max_depth))
            pops = b" pop" * draw(st.integers(0, depth + 1))
            tokens.insert(i, b"push " * depth + tokens[i] + pops)
        else:
            unit = draw(st.sampled_from([b"1 ", b"x", b"@", b"// ", b"\xff"]))
            tokens.insert(i, unit * (draw(st.integers(1, max_line)) // len(unit)))
    separator = draw(st.sampled_from([b" ", b"\n", b" \n\t", b"\r\n"]))
    return separator.join(tokens)


def _check_diagnostics(err: CompileError, path: Path, data: bytes) -> None:
    errors = [d for d in err.diagnostics if d.is_error]
    assert errors, f"CompileError with no error: {err.diagnostics}"
    lines = data.split(b"\n")
    for d in errors:
        _check_span(d, path, lines)
    str(err)  # rendering the messages never fails either


def _check_span(d: Diagnostic, path: Path, lines: list[bytes]) -> None:
    assert d.span is not None, f"error without file:line:col: {d}"
    assert d.span.file == str(path), d
    assert 1 <= d.span.line <= len(lines), d
    # Columns count characters; a line has at most as many characters as bytes.
    assert 1 <= d.span.col <= len(lines[d.span.line - 1]) + 1, d


def check_pipeline(data: bytes, folder: Path) -> bool:
    """Compile ``data`` as a file in ``folder`` and render it small; True if it rendered.

    Anything but success or a well-formed ``CompileError`` fails (raises).
    """
    import moviola

    path = folder / "fuzz.mdl"
    path.write_bytes(data)
    try:
        program = compile_file(path, max_frames=MAX_FRAMES)
        rendering = moviola.render_program(program, size=SIZE, steps=8)
    except CompileError as err:
        _check_diagnostics(err, path, data)
        return False
    assert len(rendering.frames) == program.frames
    assert all(f.shape == (SIZE[1], SIZE[0], 3) for f in rendering.frames)
    return True


def fuzz_folder(folder: Path) -> Path:
    """``folder`` with the mesh files the seeds name, so mesh commands can succeed."""
    (folder / "models").mkdir(parents=True, exist_ok=True)
    tri = (HERE / "scripts" / "models" / "tri.obj").read_bytes()
    (folder / "models" / "tri.obj").write_bytes(tri)
    (folder / "teapot.obj").write_bytes(tri)
    return folder
