"""The nightly fuzz run (outside CI): the hostile-input catalogue as processes, then mutated
MDL scripts through the whole pipeline.

    python benchmarks/fuzz.py                          # nightly: the catalogue + 100,000 cases
    python benchmarks/fuzz.py --cases 5000 --seconds 600
    python benchmarks/fuzz.py --catalogue-only

Input: how many mutated cases to try at most and for how long.
Knows: nothing itself. The catalogue and what handling a case means are
``tests/reliability/hostile.py`` (each case a ``moviola`` process with a 2 GiB address-space
limit and a 2-minute timeout, the slow cases included); the mutations and their check are
``tests/reliability/mutations.py``. CI runs a bounded slice of both (``test_hostile.py``,
``test_fuzz.py``).
Output: a line per catalogue failure and a summary line; for the mutated scripts, how many ran
(and how many rendered) and that none failed; exit 0. Or the failing input (shrunk by
hypothesis) and its error, saved to ``fuzz-failure.mdl``, and exit 1.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402

from reliability.hostile import check, every_case  # noqa: E402
from reliability.mutations import check_pipeline, fuzz_folder, scripts  # noqa: E402

BATCH = 200  # cases per hypothesis run; the clock is checked between runs and between cases


def _batch(size: int, deadline: float, folder: Path, counts: dict[str, int],
           failing: list[bytes]) -> None:
    """One hypothesis run of up to ``size`` cases; raises the failure, shrunk."""

    @settings(max_examples=size, deadline=None, database=None, print_blob=False,
              phases=[Phase.generate, Phase.shrink], suppress_health_check=list(HealthCheck))
    @given(data=scripts(max_line=1_000_000, max_depth=20_000))
    def case(data: bytes) -> None:
        if time.monotonic() > deadline and not failing:
            return  # out of time: let the run finish without more work
        try:
            counts["rendered"] += check_pipeline(data, folder)
        except Exception:
            failing.append(data)  # the last one hypothesis replays is the shrunk example
            raise
        counts["ran"] += 1

    case()


def fuzz(cases: int, seconds: float, folder: Path) -> tuple[int, int, bytes | None]:
    """(cases run, cases that rendered, the failing input or None)."""
    deadline = time.monotonic() + seconds
    counts = {"ran": 0, "rendered": 0}
    failing: list[bytes] = []
    start = time.monotonic()
    while counts["ran"] < cases and time.monotonic() < deadline:
        try:
            _batch(min(BATCH, cases - counts["ran"]), deadline, folder, counts, failing)
        except Exception:
            traceback.print_exc()
            return counts["ran"], counts["rendered"], failing[-1] if failing else b""
        if counts["ran"] % (BATCH * 25) == 0:  # a line every 5,000 cases: a night is long
            print(f"{counts['ran']} cases ({counts['rendered']} rendered), "
                  f"{time.monotonic() - start:.0f} s", flush=True)
    return counts["ran"], counts["rendered"], None


def catalogue() -> int:
    """Every hostile case as a ``moviola`` process; the number that failed."""
    failed = 0
    with tempfile.TemporaryDirectory(prefix="moviola-hostile-") as tmp:
        cases = every_case(Path(tmp))
        for name, case in cases.items():
            start = time.monotonic()
            try:
                code, _ = check(case, Path(tmp), in_process=False)
            except Exception as exc:  # an assertion, or the timeout
                failed += 1
                print(f"FAILED {name}: {' '.join(str(exc).split())[:300]}")
                continue
            print(f"ok {name} (exit {code}, {time.monotonic() - start:.1f} s)")
    print(f"catalogue: {len(cases) - failed} of {len(cases)} hostile inputs handled")
    return failed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=100_000, help="at most this many cases")
    parser.add_argument("--seconds", type=float, default=6 * 3600, help="at most this long")
    parser.add_argument("--catalogue-only", action="store_true",
                        help="only the hostile-input catalogue")
    parser.add_argument("--no-catalogue", action="store_true", help="only mutated scripts")
    args = parser.parse_args(argv)
    if not args.no_catalogue and catalogue():
        return 1
    if args.catalogue_only:
        return 0
    with tempfile.TemporaryDirectory(prefix="moviola-fuzz-") as tmp:
        ran, rendered, failing = fuzz(args.cases, args.seconds, fuzz_folder(Path(tmp)))
    if failing is not None:
        Path("fuzz-failure.mdl").write_bytes(failing)
        print(f"FAILED after {ran} cases; the failing input (also in fuzz-failure.mdl):")
        print(repr(failing[:2000]) + (" …" if len(failing) > 2000 else ""))
        return 1
    print(f"{ran} cases ran ({rendered} rendered, {ran - rendered} were diagnosed), none failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
