"""The docs stay true: every MDL block compiles, every Python example runs, every picture exists."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import moviola

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", re.DOTALL | re.MULTILINE)
IMAGE = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")


def blocks(language: str) -> list[tuple[str, str]]:
    """``(id, code)`` of every fenced block in that language, in every page."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            if m.group(1) == language:
                line = text.count("\n", 0, m.start()) + 1
                found.append((f"{page.name}:{line}", m.group(2)))
    return found


MDL = blocks("mdl")
PYTHON = [b for b in blocks("python") if b[0].startswith("api.md")]


def test_the_pages_exist_and_have_examples() -> None:
    assert {p.name for p in PAGES} >= {"mdl.md", "tutorial.md", "api.md"}
    assert len(MDL) >= 35 and len(PYTHON) >= 8
    assert not blocks(""), "every code block names its language"


@pytest.mark.parametrize(("where", "code"), MDL, ids=[w for w, _ in MDL])
def test_mdl_block_compiles(where: str, code: str) -> None:
    # The docs' scripts run from the repository root (mesh paths are relative to it).
    program = moviola.compile_source(code, where, cwd=ROOT)
    assert program.ops or program.frames > 1 or "generate_rayfiles" in code


@pytest.mark.parametrize(("where", "code"), blocks("mdlerror"),
                         ids=[w for w, _ in blocks("mdlerror")])
def test_mdl_block_shown_with_its_errors_fails_to_compile(where: str, code: str) -> None:
    with pytest.raises(moviola.CompileError):
        moviola.compile_source(code, where, cwd=ROOT)


@pytest.mark.parametrize(("where", "code"), PYTHON, ids=[w for w, _ in PYTHON])
def test_python_block_runs(where: str, code: str, tmp_path: Path,
                           monkeypatch: pytest.MonkeyPatch) -> None:
    # A scratch folder that looks like the repository root, so examples/… resolves and the
    # example's output stays out of the checkout.
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, where, "exec"), {"__name__": "__docs__"})


def test_every_picture_exists_and_the_folder_stays_small() -> None:
    for page in [*PAGES, ROOT / "README.md"]:
        for ref in IMAGE.findall(page.read_text(encoding="utf-8")):
            assert (page.parent / ref).is_file(), f"{page.name}: missing picture {ref}"
    pngs = list((DOCS / "images").glob("*.png"))
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in pngs)
    assert sum(p.stat().st_size for p in pngs) < 1_500_000


def test_every_drawing_command_has_a_picture_in_the_reference() -> None:
    text = (DOCS / "mdl.md").read_text(encoding="utf-8")
    for command in ("line", "circle", "hermite", "bezier", "qbezier", "box", "sphere",
                    "torus", "cylinder", "cone", "pyramid", "mesh", "texture"):
        section = text.split(f"\n### {command}\n", 1)
        assert len(section) == 2, f"no section for {command}"
        body = section[1].split("\n### ", 1)[0]
        assert "```mdl" in body and "](images/" in body, f"{command} has no example picture"


def test_the_tutorial_sets_up_in_a_virtual_environment_as_the_readme_does() -> None:
    setup = "python3 -m venv .venv && . .venv/bin/activate && pip install -e ."
    tutorial = [code for where, code in blocks("sh") if where.startswith("tutorial.md")]
    assert tutorial and tutorial[0].strip() == setup
    assert setup in (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_ray_tracing_page_shows_the_lines_of_the_example_it_names() -> None:
    text = (DOCS / "raytrace.md").read_text(encoding="utf-8")
    named = re.search(r"The picture is `(examples/[\w.]+\.mdl)`", text)
    assert named is not None
    shown = FENCE.search(text, named.end())
    assert shown is not None and shown.group(1) == "mdl"
    lines = [line for line in (ROOT / named.group(1)).read_text().splitlines()]
    at = 0
    for line in shown.group(2).splitlines():  # each line of the file's, in its order
        assert line in lines[at:], line
        at = lines.index(line, at) + 1


def test_the_api_page_lists_every_shading_mode() -> None:
    from moviola.program import ops

    text = (DOCS / "api.md").read_text(encoding="utf-8")
    row = re.search(r"\| `shading MODE` \| `shading\(mode\)` \(([^)]*)\) \|", text)
    assert row is not None
    assert tuple(row.group(1).split(", ")) == ops.SHADING_MODES


def test_the_readme_lists_every_exit_code_of_the_command() -> None:
    from moviola import cli

    codes = {value for name, value in vars(cli).items() if name.startswith("EXIT_")}
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    table = readme[readme.index("Exit codes:"):readme.index("`watch` and `serve` end with")]
    assert {int(code) for code in re.findall(r"^\| (\d+) \|", table, re.M)} == codes
    for code in codes:  # and so does `moviola --help`
        assert re.search(rf"\b{code} ", cli.EPILOG), code
