"""A catalogue of hostile inputs to the ``moviola`` command, and what handling them means.

Input: a scratch folder per case (each case builds its files there: scripts, meshes, links,
FIFOs, bombs).
Knows: the ways a script passed around a class can attack the machine it runs on — paths that
leave the output folder (absolute, ``..``, links to folders, a link as the file, ``basename``),
meshes from elsewhere, devices (``/dev/zero``, ``/dev/stdin``) and FIFOs as script or mesh,
huge declared counts in mesh headers, compressed bombs named as meshes, deep nesting, huge
numbers, enormous names and lines — and what "handled" means: a documented exit code (never
70, never killed by a signal), no traceback, an ``error:`` line when it failed, no ``.part``
file left, nothing created outside the output folder, within the time (and, run as a process,
memory) it is given.
Output: ``CASES`` (name → builder) and ``check`` (runs one, in this process or as a process
with limits). Used by ``test_hostile.py`` (in process, in CI) and ``benchmarks/fuzz.py``
(as processes with a memory limit and a timeout, nightly).
"""

from __future__ import annotations

import contextlib
import gzip
import io
import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
# The cases about compiling's cost: seconds each, run by the nightly command, not in CI.
SLOW = {"scripts/ten-mb-line", "scripts/million-lines"}
HANDLED = {0, 65, 66, 73}  # ok, errors in the script, script not readable, output not writable
# A case: (command-line arguments, the exit codes that are right for it).
Case = tuple[list[str], set[int]]


def _script(folder: Path, text: str | bytes, name: str = "") -> str:
    """A new script in ``folder`` (each case its own: ``s0.mdl``, ``s1.mdl``, …)."""
    path = folder / (name or f"s{len(list(folder.glob('s*.mdl')))}.mdl")
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return str(path)


def _render(folder: Path, text: str | bytes, *flags: str, codes: set[int] | None = None
            ) -> Case:
    args = ["render", _script(folder, text), "-o", str(folder / "out"), "--steps", "8", *flags]
    return args, codes or {65}


def _check(folder: Path, text: str, codes: set[int]) -> Case:
    """``moviola check``: compile only (for the cases about compiling's cost)."""
    return ["check", _script(folder, text)], codes


def _escapes(folder: Path) -> dict[str, Case]:
    (folder / "out").mkdir()
    (folder / "outside").mkdir()
    (folder / "out" / "link").symlink_to(folder / "outside")
    (folder / "out" / "x.png").symlink_to(folder / "outside" / "victim.png")
    return {
        "absolute": _render(folder, f"sphere 5 5 0 3 save {folder}/outside/x.png"),
        "dotdot": _render(folder, "sphere 5 5 0 3 save ../outside/x.png"),
        "deep-dotdot": _render(folder, "sphere 5 5 0 3 save a/b/../../../outside/x.png"),
        "linked-folder": _render(folder, "sphere 5 5 0 3 save link/x.png"),
        "link-as-file": _render(folder, "sphere 5 5 0 3 save x.png"),
        "basename-absolute": _render(folder,
                                     f"frames 2 basename {folder}/outside/f sphere 5 5 0 3"),
        "basename-dotdot": _render(folder, "frames 2 basename ../outside/f sphere 5 5 0 3"),
        "save-dot": _render(folder, "sphere 5 5 0 3 save ."),
        "basename-dot": _render(folder, "frames 2 basename . sphere 5 5 0 3"),
        "huge-name": _render(folder, "sphere 5 5 0 3 save " + "n" * 5_000_000),
        "nul-in-name": _render(folder, "sphere 5 5 0 3 save a\x00b.png"),
        "mesh-absolute": _render(folder, f"mesh :{folder}/outside/m.obj"),
        "mesh-etc-passwd": _render(folder, "mesh :/etc/passwd.obj"),
        "mesh-dotdot": _render(folder, "mesh :../../../../etc/x.obj"),
    }


def _devices(folder: Path) -> dict[str, Case]:
    os.mkfifo(folder / "fifo.mdl")
    os.mkfifo(folder / "fifo.obj")
    (folder / "zero.obj").symlink_to("/dev/zero")
    (folder / "out").mkdir()
    os.mkfifo(folder / "out" / "pipe.png")
    return {
        "script-dev-zero": (["render", "/dev/zero", "-o", str(folder / "out")], {66}),
        "script-dev-stdin": (["render", "/dev/stdin", "-o", str(folder / "out")], {66}),
        "script-fifo": (["render", str(folder / "fifo.mdl"), "-o", str(folder / "out")], {66}),
        "check-dev-zero": (["check", "/dev/zero"], {66}),
        "tokens-dev-zero": (["tokens", "/dev/zero"], {66}),
        "script-folder": (["render", str(folder), "-o", str(folder / "out")], {66}),
        "mesh-dev-zero": _render(folder, "mesh :/dev/zero.obj"),
        "mesh-link-to-dev-zero": _render(folder, "mesh :zero.obj"),
        "mesh-link-to-dev-zero-anywhere": _render(folder, "mesh :zero.obj", "--allow-anywhere"),
        "mesh-fifo": _render(folder, "mesh :fifo.obj"),
        "output-over-fifo": _render(folder, "sphere 5 5 0 3 save pipe.png", codes={0}),
        "output-under-a-file": (["render", _script(folder, "box 0 1 0 1 1 1 save a/b.png"),
                                 "-o", _script(folder, "", "plain-file")], {73}),
    }


def _meshes(folder: Path) -> dict[str, Case]:
    header = "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\n" \
             "property float z\nelement face {}\nproperty list uchar int vertex_indices\n" \
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    (folder / "faces.ply").write_text(header.format(3, 10**12))
    (folder / "vertices.ply").write_text(header.format(10**12, 1))
    (folder / "counts.off").write_text("OFF\n99999999999 99999999999 0\n0 0 0\n3 0 1 2\n")
    (folder / "stl.stl").write_bytes(b"\0" * 80 + (2**32 - 1).to_bytes(4, "little") + b"\0" * 50)
    (folder / "gzip.obj").write_bytes(gzip.compress(TRI.encode() * 200_000))
    (folder / "zip.stl").write_bytes(_zip_bomb())
    (folder / "junk.off").write_bytes(os.urandom(4096))
    (folder / "long-line.obj").write_text("v " + "1 " * 2_000_000 + "\n" + TRI)
    (folder / "index.obj").write_text("v 0 0 0\nf 1 2 99999999999999999999\n")
    cases = {name: _render(folder, f"mesh :{name}\n") for name in (
        "faces.ply", "vertices.ply", "counts.off", "stl.stl", "gzip.obj", "zip.stl",
        "junk.off", "index.obj")}
    cases["long-line.obj"] = _render(folder, "mesh :long-line.obj\n", codes={0})  # it loads
    return cases


def _zip_bomb() -> bytes:
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("m.stl", b"\0" * 50_000_000)
    return buffer.getvalue()


def _scripts(folder: Path) -> dict[str, Case]:
    return {
        "deep-push": _render(folder, "push\n" * 300_000 + "sphere 5 5 0 3\nsave a.png\n",
                             codes={0}),
        "deep-pop": _render(folder, "pop\n" * 100_000),
        "huge-frames": _render(folder, "frames 1e300 basename f sphere 5 5 0 3"),
        "huge-screen": _render(folder, "screen 1e300 1e300 sphere 5 5 0 3"),
        "huge-numbers": _render(folder, "scale 1e308 1e308 1e308 sphere 1e308 0 0 1e308 "
                                "box 1e308 -1e308 0 1e308 1e308 1e308 save a.png", codes={0}),
        "huge-exponent": _render(folder, "sphere 0 0 0 1e99999999"),
        "long-number": _render(folder, "sphere 0 0 0 " + "9" * 5_000_000),
        "ten-mb-line": _check(folder, "push move 1 2 3 box 0 0 0 1 1 1 pop " * 300_000, {0}),
        "million-lines": _check(folder, "box 0 0 0 1 1 1\n" * 1_000_000, {0}),
        "million-errors": _render(folder, "sphre 1 2 3\n" * 1_000_000),
        # A command that fails at its end after wide separators: found by review, the fast
        # path's regex tried each separator two ways (2^k tries), ~15 s here; now ~0.1 s.
        "wide-gaps": _render(folder, "push\n" + ("constants c" + (" " * 200 + "1") * 9
                                                  + "x\n") * 2000),
        "control-bytes": _render(folder, b"sphere 0 0 0 5 \x00\x1b[2J\x07\x9b"),
        "not-utf8": _render(folder, b"sphere 0 0 0 5\n\xff\xfe\xfd"),
        "huge-steps": _render(folder, "sphere 5 5 0 3", "--steps", "2000000", codes={2}),
        "huge-size": _render(folder, "sphere 5 5 0 3", "--size", "99999999x99999999"),
    }


CASES: dict[str, Callable[[Path], dict[str, Case]]] = {
    "escapes": _escapes, "devices": _devices, "meshes": _meshes, "scripts": _scripts}


def every_case(folder: Path) -> dict[str, Case]:
    """Every case, built in its group's own subfolder of ``folder``."""
    out: dict[str, Case] = {}
    for group, build in CASES.items():
        (folder / group).mkdir()
        out.update({f"{group}/{name}": case for name, case in build(folder / group).items()})
    return out


def _snapshot(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*")}


def check(case: Case, folder: Path, in_process: bool = True, seconds: float = 120,
          memory_gib: float = 2) -> tuple[int, str]:
    """Run one case; assert it was handled (see the module's docstring). The files in
    ``folder`` outside ``folder/*/out`` must stay as they were."""
    args, codes = case
    before = {p for p in _snapshot(folder) if "out" not in p.relative_to(folder).parts}
    start = time.monotonic()
    code, stderr = (_in_process if in_process else _as_process)(args, seconds, memory_gib)
    assert time.monotonic() - start < seconds, "took too long"
    assert code in codes and code in HANDLED | {2}, (code, stderr[-2000:])
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr[-2000:]
    assert code == 0 or "error" in stderr, stderr[-2000:]
    assert len(stderr) < 100_000, "the messages are not bounded"
    after = {p for p in _snapshot(folder) if "out" not in p.relative_to(folder).parts}
    assert after == before, f"created or removed outside the output folder: {after ^ before}"
    assert not [p for p in _snapshot(folder) if p.name.endswith(".part")], "half-written file"
    return code, stderr


def _in_process(args: list[str], _seconds: float, _memory_gib: float) -> tuple[int, str]:
    from moviola import cli

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(["--no-color", *args])
        except SystemExit as exit_:  # argparse refuses a flag
            code = int(exit_.code or 0)
    return code, err.getvalue()


def _as_process(args: list[str], seconds: float, memory_gib: float) -> tuple[int, str]:
    def limit() -> None:
        cap = int(memory_gib * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    out = subprocess.run([sys.executable, "-m", "moviola", "--no-color", *args],
                         capture_output=True, text=True, timeout=seconds, preexec_fn=limit,
                         stdin=subprocess.DEVNULL, env=dict(os.environ, NO_COLOR="1"))
    return out.returncode, out.stderr
