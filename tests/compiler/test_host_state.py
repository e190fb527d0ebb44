"""Library code leaves the host's garbage collector alone: compiling neither turns it off nor on,
nor changes its thresholds, whatever state the host left it in."""

from __future__ import annotations

import gc

import pytest

from moviola.compiler import CompileError, compile_source

SCRIPT = "frames 3 basename a\nvary k 0 2 0 1\n" + "push\nmove 1 2 3 k\nsphere 0 0 0 5\npop\n" * 50


@pytest.mark.parametrize("enabled", [True, False])
def test_compiling_leaves_the_collector_as_the_host_set_it(enabled: bool) -> None:
    was = gc.isenabled()
    thresholds = gc.get_threshold()
    try:
        (gc.enable if enabled else gc.disable)()
        compile_source(SCRIPT, "s.mdl")
        assert gc.isenabled() == enabled and gc.get_threshold() == thresholds
        with pytest.raises(CompileError):
            compile_source(SCRIPT + "pop\n", "s.mdl")
        assert gc.isenabled() == enabled and gc.get_threshold() == thresholds
    finally:
        (gc.enable if was else gc.disable)()
