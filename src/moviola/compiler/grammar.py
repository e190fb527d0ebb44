"""The grammar, loaded: the Lark parser built from ``mdl.lark`` and two ways to drive it.

Input: script text, or tokens already lexed.
Knows: ``mdl.lark`` (the lexical structure) and the command table's rules (``commands``),
LALR with the contextual lexer, and where the built parser is cached between processes.
Output: parse trees, or the first ``UnexpectedInput`` and the tokens met before it.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import sys
from pathlib import Path

import lark
from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.utils import TextSlice

from moviola.compiler.commands import grammar_rules
from moviola.output.files import atomic_open

_OPTIONS = {"parser": "lalr", "lexer": "contextual", "maybe_placeholders": True}


@functools.lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The parser, once per process: loaded from the cache (~15 ms) or built (~50-100 ms,
    a tenth of a cold ``moviola render``) and then cached."""
    return cached_parser(grammar_text(), cache_dirs())


def grammar_text() -> str:
    """The whole grammar: ``mdl.lark`` and the rules made from the command table."""
    # Beside this module (as the cache folder is); importlib.resources would cost an import.
    lexical = Path(__file__).with_name("mdl.lark").read_text("utf-8")
    return lexical + "\n// --- made from the command table (commands.py) ---\n" + grammar_rules()


def cache_dirs() -> list[Path]:
    """Where the built parser may be kept, in order: beside the package's bytecode (as
    Python keeps ``.pyc`` files), else the user's cache folder."""
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "moviola"
    return [Path(__file__).resolve().parent / "__pycache__", user]


def cached_parser(grammar: str, dirs: list[Path]) -> Lark:
    """The parser of ``grammar``: the first cache in ``dirs`` made from the same grammar,
    options and Lark, else a new one, saved to the first folder that takes it.

    The cache is a pickle, so it is only read from folders as trusted as the code itself
    (the package's own, or one made private to the user); a cache that fails to load is
    ignored and rewritten. Writes are atomic: a concurrent run sees a whole file or none.
    """
    made_by = f"{_OPTIONS}{lark.__version__}{sys.version_info[:2]}"
    key = hashlib.sha256((grammar + made_by).encode()).hexdigest()
    name = f"mdl-{key[:20]}.lark-cache"
    for folder in dirs:
        # Missing, unreadable or corrupt: any failure means "build it".
        with contextlib.suppress(Exception), open(folder / name, "rb") as fh:
            return Lark.load(fh)
    parser = Lark(grammar, **_OPTIONS)
    for folder in dirs:
        if _save(parser, folder, name):
            break
    return parser


def _save(parser: Lark, folder: Path, name: str) -> bool:
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        with atomic_open(folder / name, mode=0o600) as fh:  # a pickle: the user's alone
            parser.save(fh)
        return True
    except OSError:
        return False


def parse_from(text: str, pos: int) -> tuple[list[Token], Tree[Token] | None,
                                               UnexpectedInput | None]:
    """Parse from ``pos`` to the end or to the first error; the tokens seen on the way."""
    interactive = lark_parser().parse_interactive(TextSlice(text, pos, len(text)))
    tokens: list[Token] = []
    try:
        for tok in interactive.iter_parse():
            tokens.append(tok)
        return tokens, interactive.feed_eof(tokens[-1] if tokens else None), None
    except (UnexpectedToken, UnexpectedCharacters) as err:
        return tokens, None, err


def tree_of(tokens: list[Token]) -> Tree[Token] | None:
    """The tree of complete commands, from tokens already lexed (no text is read again)."""
    if not tokens:
        return None
    interactive = lark_parser().parse_interactive("")
    for tok in tokens:
        interactive.feed_token(tok)
    result: Tree[Token] = interactive.feed_eof(tokens[-1])
    return result
