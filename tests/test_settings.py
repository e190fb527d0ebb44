"""Every default is stated once, in ``moviola.settings``, and every entry point agrees with it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from moviola import cli, settings
from moviola.api import Rendering
from moviola.compiler import compile_source
from moviola.output.images import encode_still
from moviola.program.ops import Program
from moviola.scene import Scene


def test_the_command_line_without_flags_is_the_default_settings() -> None:
    args = cli.build_parser().parse_args(["render", "a.mdl"])
    assert cli.settings_from(args) == settings.RenderSettings(output_dir=Path("."))


def test_the_program_the_compiler_the_scene_and_the_api_share_the_defaults() -> None:
    program = compile_source("sphere 0 0 0 1")
    scene = Scene()
    assert (program.width, program.height) == (settings.DEFAULT_WIDTH, settings.DEFAULT_HEIGHT)
    assert (Program(()).width, Program(()).height) == (program.width, program.height)
    assert (scene.width, scene.height, scene.steps) == (
        settings.DEFAULT_WIDTH, settings.DEFAULT_HEIGHT, settings.DEFAULT_STEPS)
    assert Rendering([]).fps == settings.RenderSettings().fps == settings.DEFAULT_FPS


@pytest.mark.parametrize("suffix", settings.STILL_FORMATS)
def test_save_accepts_every_still_format_and_each_encodes(suffix: str) -> None:
    program = compile_source(f"save out{suffix}")
    assert program.ops[-1].path == f"out{suffix}"  # type: ignore[attr-defined]
    assert encode_still(np.zeros((2, 3, 3), np.uint8), suffix)


def test_save_without_a_suffix_gets_the_default_one() -> None:
    program = compile_source("save out")
    assert program.ops[-1].path == "out" + settings.DEFAULT_STILL_SUFFIX  # type: ignore[attr-defined]


def test_every_animation_format_is_a_cli_choice_and_nothing_else() -> None:
    parser = cli.build_parser()
    for fmt in settings.ANIMATION_FORMATS:
        assert cli.settings_from(parser.parse_args(["render", "a.mdl", "--format", fmt])
                                 ).format == fmt
    with pytest.raises(ValueError, match="unknown animation format"):
        settings.RenderSettings(format="avi")
