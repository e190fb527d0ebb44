"""A render job as the CLI and the API run one: checked (and its files loaded), then rendered."""

from __future__ import annotations

from typing import Any

from moviola import job, preflight
from moviola.program import ops
from moviola.settings import RenderSettings


def render(program: ops.Program, settings: RenderSettings, **options: Any) -> job.RenderResult:
    return job.render(program, settings, preflight.check(program, settings), **options)
