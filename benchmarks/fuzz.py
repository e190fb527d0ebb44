"""The long fuzz run (outside CI): mutated MDL scripts through the whole pipeline.

    python benchmarks/fuzz.py --cases 5000 --seconds 600

Input: how many cases to try at most and for how long.
Knows: nothing itself; the mutations and the check are ``tests/reliability/mutations.py``, the
same ones the test suite runs a few hundred of.
Output: a line saying how many cases ran (and how many rendered) and that none failed, exit 0;
or the failing input (shrunk by hypothesis) and its error, saved to ``fuzz-failure.mdl``, exit 1.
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
    while counts["ran"] < cases and time.monotonic() < deadline:
        try:
            _batch(min(BATCH, cases - counts["ran"]), deadline, folder, counts, failing)
        except Exception:
            traceback.print_exc()
            return counts["ran"], counts["rendered"], failing[-1] if failing else b""
    return counts["ran"], counts["rendered"], None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=10_000, help="at most this many cases")
    parser.add_argument("--seconds", type=float, default=300, help="at most this long")
    args = parser.parse_args(argv)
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
