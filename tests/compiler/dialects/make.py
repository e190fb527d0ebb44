"""Writes the dialect corpus: students' scripts with the habits a class's bulk run meets.

Input: the course corpus (``../course_corpus/*.mdl``, meshes left out) and a fixed seed.
Knows: the habits students bring from their own engines, each as a rewrite of one line (or a
line added where the script has none to rewrite): numbers beyond a command's longest form
(``vary k 0 99 0 1 5``, ``sphere 0 0 0 50 0.04``, ``torus … 0.05``, ``set k 1 150 201``,
``light`` with nine numbers, ``push 0 60``), an easing before vary's numbers, ``camera`` with
three numbers, a command of their own (``tetra``); and habits no lenient run survives, kept in
the corpus as a class has them (``rotate 30`` with no axis, a word where a number stands,
one ``pop`` too many).
Output: ``NN_<course script>.mdl`` beside this file, two or three habits each (run
``python tests/compiler/dialects/make.py`` to write them again; the corpus is committed).
"""

from __future__ import annotations

import random
import re
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).parent
COURSE = HERE.parent / "course_corpus"

Habit = Callable[[list[str], random.Random], bool]


def _rewrite(pattern: str, add: str) -> Habit:
    """A habit that appends ``add`` to the first line matching ``pattern`` (False: none)."""
    regex = re.compile(pattern, re.I)

    def habit(lines: list[str], rng: random.Random) -> bool:
        for k, line in enumerate(lines):
            code = line.split("//")[0].rstrip()
            if regex.match(code):
                lines[k] = code + " " + add
                return True
        return False
    return habit


def _added(text: str, where: str = "top") -> Habit:
    def habit(lines: list[str], rng: random.Random) -> bool:
        stops = [k for k, line in enumerate(lines) if line.strip().lower() in ("quit", "end")]
        at = 0 if where == "top" else (stops[0] if stops else len(lines))
        lines[at:at] = text.split("\n")
        return True
    return habit


def _easing_first(lines: list[str], rng: random.Random) -> bool:
    for k, line in enumerate(lines):
        m = re.match(r"\s*vary\s+(\S+)\s+(\S+\s+\S+\s+\S+\s+\S+)\s*$", line.split("//")[0], re.I)
        if m:
            easing = rng.choice(["linear", "ease_in", "ease_out", "sine_in_out"])
            lines[k] = f"vary {m.group(1)} {easing} {m.group(2)}"
            return True
    return False


def _extra_vary(lines: list[str], rng: random.Random) -> bool:
    if _rewrite(r"\s*vary\s+\S+(\s+\S+){4}$", "5")(lines, rng):
        return True
    lines[0:0] = ["frames 20", "basename dialect", "vary spin 0 19 0 1 5", "rotate y 20 spin"]
    return True


def _push_numbers(lines: list[str], rng: random.Random) -> bool:
    for k, line in enumerate(lines):
        if line.split("//")[0].strip().lower() == "push":
            lines[k] = "push 0 60"
            return True
    return False


def _extra_set(lines: list[str], rng: random.Random) -> bool:
    lines[0:0] = ["set glow 1 150 201", "move 0 0 0 glow"]
    return True


SURVIVABLE: dict[str, Habit] = {
    "vary with five numbers": _extra_vary,
    "sphere with a fifth number": _rewrite(r"\s*sphere(\s+[-+.\d]+){4}$", "0.04"),
    "torus with a sixth number": _rewrite(r"\s*torus(\s+[-+.\d]+){5}$", "0.05"),
    "box with a seventh number": _rewrite(r"\s*box(\s+[-+.\d]+){6}$", "1"),
    "set with three numbers": _extra_set,
    "light with nine numbers": _rewrite(r"\s*light(\s+[-+.\d]+){6}$", "0 0 0"),
    "push with numbers": _push_numbers,
    "an easing first": _easing_first,
    "camera with three numbers": _added("camera 0 0 0"),
    "a command of their own": _added("tetra 250 250 0 40", where="end"),
    "move with four numbers": _rewrite(r"\s*move(\s+[-+.\d]+){3}$", "0"),
}
FATAL: dict[str, Habit] = {
    "rotate with no axis": _added("rotate 30", where="end"),
    "a word where a number stands": _added("sphere 250 250 zero 40", where="end"),
    "one pop too many": _added("pop", where="end"),
}


def make(seed: int = 29) -> list[tuple[str, list[str]]]:
    """The corpus as (file name, its text's lines); each script gets two or three habits."""
    rng = random.Random(seed)
    sources = [p for p in sorted(COURSE.glob("*.mdl")) if "mesh" not in p.read_text()]
    out: list[tuple[str, list[str]]] = []
    for n in range(100):
        source = sources[n % len(sources)]
        lines = source.read_text().splitlines()
        pool = dict(SURVIVABLE)
        if n % 16 == 15:  # a few a class cannot survive, as a class has them
            pool = {**FATAL}
        names = rng.sample(sorted(pool), k=min(len(pool), rng.choice([2, 3])))
        used = [name for name in names if pool[name](lines, rng)]
        if set(used) <= {"an easing first"}:  # accepted without the flag: add one that is not
            used.append("a command of their own")
            SURVIVABLE[used[-1]](lines, rng)
        header = "// habits: " + ", ".join(used)
        out.append((f"{n:02d}_{source.stem}.mdl", [header, *lines]))
    return out


if __name__ == "__main__":
    for old in HERE.glob("*.mdl"):
        old.unlink()
    for name, lines in make():
        (HERE / name).write_text("\n".join(lines) + "\n")
