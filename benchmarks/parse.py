"""How fast the compiler is: lex + parse + analyze a 10,000-line course-style script.

    python benchmarks/parse.py [--lines N]

Input: a generated script that repeats realistic commands (transforms, solids, lights, knobs).
Knows: nothing but the public compile API.
Output: a small table: lines, tokens, best-of-5 seconds for compile_source.
"""

from __future__ import annotations

import argparse
import time

from moviola.compiler import compile_source, tokenize

BLOCK = """push
move 250 250 0 k
rotate y 30 k
scale 1 1 1
sphere shiny 0 0 0 50
box shiny -20 20 20 40 40 40
torus 0 0 0 10 40 // a comment
pop
"""
HEADER = """frames 10 basename bench
constants shiny 0.2 0.5 0.8 0.2 0.5 0.8 0.2 0.5 0.8
light key 0.5 0.75 1 255 255 255
vary k 0 9 0 1
"""


def script(lines: int) -> str:
    per_block = BLOCK.count("\n")
    return HEADER + BLOCK * max(1, lines // per_block) + "save bench.png\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lines", type=int, default=10_000)
    args = parser.parse_args()
    text = script(args.lines)
    compile_source(text)  # build the parser once, as a real run does
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        compile_source(text)
        best = min(best, time.perf_counter() - start)
    tokens = len(tokenize(text))
    print(f"{'lines':>8}{'tokens':>9}{'compile s':>11}")
    print(f"{text.count(chr(10)):>8}{tokens:>9}{best:>11.3f}")


if __name__ == "__main__":
    main()
