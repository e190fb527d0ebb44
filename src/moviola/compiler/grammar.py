"""The grammar, loaded: the Lark parser built from ``mdl.lark`` and two ways to drive it.

Input: script text, or tokens already lexed.
Knows: ``mdl.lark`` (the single source of the syntax), LALR with the contextual lexer.
Output: parse trees, or the first ``UnexpectedInput`` and the tokens met before it.
"""

from __future__ import annotations

import functools
from importlib import resources

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.utils import TextSlice


@functools.lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The parser, built once per process (construction is tens of milliseconds)."""
    grammar = resources.files("moviola.compiler").joinpath("mdl.lark").read_text("utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", maybe_placeholders=True)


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
