"""The command table is the one place a command is declared: the parser, the analyzer's
dispatch, the messages, the editor's words and the reference page all follow it."""

from __future__ import annotations

import dataclasses
import re
import typing
from pathlib import Path

import pytest

from compiler.reference import twin
from moviola.compiler import nodes, vocabulary
from moviola.compiler.analyzer import Analyzer
from moviola.compiler.commands import (
    COMMANDS,
    RESERVED,
    SHADING_MODES,
    SIGNATURES,
    TABLE,
    args_of,
)
from moviola.compiler.parser import Parser, parse_all, tokenize
from moviola.compiler.plans import plan_of
from moviola.geometry.solids import SOLIDS
from moviola.source_map import start_of


def parse(text: str) -> nodes.Script:
    """The script of ``text``, which has no syntax error."""
    parsed = parse_all(text)
    assert not any(d.is_error for d in parsed.diagnostics), parsed.diagnostics
    return parsed.script


ROOT = Path(__file__).resolve().parents[2]


def test_each_command_once() -> None:
    assert len(COMMANDS) == len(TABLE) == len(set(COMMANDS))
    assert set(COMMANDS) <= RESERVED


@pytest.mark.parametrize("cmd", TABLE, ids=[c.name for c in TABLE])
def test_the_syntax_names_every_field_of_the_node(cmd: typing.Any) -> None:
    if cmd.read:  # read by its own method of the parser, with its own rule in the twin
        assert callable(getattr(Parser, cmd.read, None)) and cmd.name in twin.RULES
        return
    fields = [f.name for f in dataclasses.fields(cmd.node)]
    steps = plan_of(cmd.name).steps
    named = {fields[s[3]] for s in steps} | {fields[s[4]] for s in steps if s[4] >= 0} | {"span"}
    required = {f.name for f in dataclasses.fields(cmd.node)
                if f.default is dataclasses.MISSING and f.name != "command"}
    assert required <= named, f"{cmd.name}: no argument fills {required - named}"
    assert {a.field for a in args_of(cmd.syntax)} <= set(fields)


@pytest.mark.parametrize("cmd", TABLE, ids=[c.name for c in TABLE])
def test_the_analyzer_has_the_handler(cmd: typing.Any) -> None:
    assert callable(getattr(Analyzer, cmd.handler, None)), cmd.handler


def test_every_node_is_made_by_some_command() -> None:
    assert {c.node for c in TABLE} == set(typing.get_args(nodes.Command))


def test_counts_of_numbers_come_from_the_syntax() -> None:
    assert SIGNATURES["constants"].counts == (9, 12)
    assert SIGNATURES["sphere"].counts == (4,)
    assert SIGNATURES["texture"].counts == (12,)
    assert SIGNATURES["mesh"].counts == (0,)
    for cmd in TABLE:
        numbers = sum(a.count for a in args_of(cmd.syntax) if a.kind == "NUMBER")
        assert max(SIGNATURES[cmd.name].counts, default=numbers) == numbers


def test_the_shape_commands_and_the_geometry_name_the_same_solids() -> None:
    # A table entry without geometry, or geometry without a table entry, fails here.
    shapes = {c.name: SIGNATURES[c.name].counts for c in TABLE if c.node is nodes.Shape}
    assert shapes.keys() == SOLIDS.keys()
    assert shapes == {kind: (solid.count,) for kind, solid in SOLIDS.items()}
    for kind in shapes:  # and the usage line names as many numbers
        assert len(SIGNATURES[kind].numbers.split()) == SOLIDS[kind].count


def test_a_keyword_ends_at_a_word_boundary() -> None:
    # `spheres` is a name even where a keyword is accepted and a name is not (after `push`).
    assert [t.type for t in tokenize("push spheres")] == ["PUSH", "NAME"]
    types = [t.type for t in tokenize("PUSH Sphere 1 2 3 4 sphere.x")]
    assert types == ["PUSH", "SPHERE", *["NUMBER"] * 4, "NAME"]


def test_nodes_are_built_field_by_field() -> None:
    (line,) = parse("line c 1 2 3 a 4 5 6 b").commands
    assert isinstance(line, nodes.Line)
    assert (line.material and line.material.text, line.start, line.start_coords
            and line.start_coords.text, line.end, line.end_coords and line.end_coords.text) == (
        "c", (1.0, 2.0, 3.0), "a", (4.0, 5.0, 6.0), "b")
    (constants,) = parse("constants c 1 2 3 4 5 6 7 8 9 10 11 12").commands
    assert isinstance(constants, nodes.Constants)
    assert constants.numbers == tuple(float(i) for i in range(1, 10))
    assert constants.extra == (10.0, 11.0, 12.0)
    (vary,) = parse("frames 2 vary k 0 1 0 1").commands[1:]
    assert isinstance(vary, nodes.Vary) and vary.easing == "linear"
    (box,) = parse("BOX c 1 2 3 4 5 6 cs").commands
    assert isinstance(box, nodes.Shape) and (box.command, box.numbers) == (
        "box", (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))
    assert (box.material and box.material.text, box.coords and box.coords.text) == ("c", "cs")
    (mesh,) = parse("mesh : a.obj").commands
    assert isinstance(mesh, nodes.Mesh) and (mesh.path, start_of(mesh.path_span)) == ("a.obj", 7)


def _documented(text: str) -> set[str]:
    contents = text.split("**Contents**", 1)[1].split("\n## ", 1)[0]
    return set(re.findall(r"`([a-z_]+)`", contents))


def test_the_reference_documents_exactly_the_commands() -> None:
    text = (ROOT / "docs" / "mdl.md").read_text(encoding="utf-8")
    assert _documented(text) == set(COMMANDS)
    headings = " ".join(re.findall(r"^##+ (.*)$", text, re.MULTILINE))
    no_effect = text.split("\n## Accepted without effect\n", 1)[1].split("\n## ", 1)[0]
    for cmd in COMMANDS:
        assert re.search(rf"\b{cmd}\b", headings) or f"`{cmd}" in no_effect, cmd


def test_the_editor_takes_its_words_from_the_table() -> None:
    """The playground's highlighting gets MDL's words from the server (``/api/words``), made
    from the table: neither its source nor its bundle lists them (a list there would go stale
    as commands are added; ``tests/serve/test_browser.py`` checks what the page gets)."""
    words = vocabulary.words()
    assert words["commands"] == list(COMMANDS)
    assert set(words["shading_modes"]) == set(SHADING_MODES) and words["stop"] == ["quit", "end"]
    assert {"linear", "ease_in_out", "bounce_out", "sine"} <= set(words["easings"])
    for source in (ROOT / "web" / "editor.js", ROOT / "src/moviola/serve/static/editor.js"):
        text = source.read_text(encoding="utf-8")
        assert "/api/words" in text
        for word in ("save_coord_system", "generate_rayfiles", "qbezier", "setknobs", "goroud"):
            assert word not in text, f"{source.name} lists MDL's words itself ({word})"
