"""Syntax-error recovery: explain what is wrong with a broken command and where to resume.

Input: the tokens Lark saw before an error, the error, the script text.
Knows: the command table (``commands``) for counts and usage lines, how scripts of the course
go wrong (a short command, a misspelt one, an extra word, a block comment), and how to skip to
the next command keyword with a crude scanner.
Output: diagnostics appended to the run, complete commands' trees kept, the resume position.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from moviola.compiler.builder import short, token_span
from moviola.compiler.commands import (
    COMMAND_TYPES,
    COMMANDS,
    SHADING_MODES,
    SIGNATURES,
    STOP_WORDS,
    Signature,
)
from moviola.compiler.grammar import tree_of
from moviola.compiler.parser import TokenInfo
from moviola.diagnostics import Diagnostic, Severity, Span, closest

# A crude scanner used only while skipping a broken command: it needs to find the next command
# keyword and to count the numbers on the way, never to parse. Keep its patterns in step with
# the terminals of mdl.lark.
_SCAN = re.compile(
    r"(?P<ws>\s+)|(?P<comment>(?://|\#)[^\n]*|/\*[\s\S]*?\*/)|(?P<open_comment>/\*)"
    r"|(?P<NUMBER>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?![A-Za-z0-9_.]))"
    r"|(?P<NAME>[A-Za-z_.][A-Za-z0-9_.]*)|(?P<OTHER>\S+?(?=[\s]|$))|(?P<CHAR>\S)"
)


def _scan(text: str, pos: int, line: int,
          line_start: int) -> Iterator[tuple[str, str, int, int, int]]:
    """Yield (type, text, char_pos, line, col) from ``pos`` on; keywords typed as in the grammar."""
    for m in _SCAN.finditer(text, pos):
        kind = m.lastgroup or "CHAR"
        value = m.group()
        if kind in ("ws", "comment"):
            newlines = value.count("\n")
            if newlines:
                line += newlines
                line_start = m.start() + value.rindex("\n") + 1
            continue
        if kind == "NAME" and value.lower() in COMMANDS:
            kind = value.upper()
        elif kind == "NAME" and value.lower() in STOP_WORDS:
            kind = "STOP"
        yield kind, value, m.start(), line, m.start() - line_start + 1


# Where a command may start: what skipping a broken command stops at.
BOUNDARY = COMMAND_TYPES | {"STOP"}


@dataclass
class Run:
    """The working state of one parse (one per call; nothing here outlives it)."""

    text: str
    filename: str
    diagnostics: list[Diagnostic]
    trees: list[Tree[Token]]
    tokens: list[TokenInfo]
    want_tokens: bool = False  # only ``tokenize`` needs them; parse skips the bookkeeping
    skip_unknown: bool = False  # an unknown command is a warning and is skipped
    errors: int = 0
    # The command each syntax error broke (a keyword, or the one an unknown word is closest
    # to, or None), where: the analyzer's findings that its absence could cause are dropped.
    broken: list[tuple[str | None, Span]] = field(default_factory=list)

    def error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.errors += 1
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def unknown(self, word: str, span: Span, near: str | None, message: str,
                hint: str | None) -> None:
        """A word in command position that is no command: an error, or with
        ``skip_unknown`` a warning (and the caller skips its arguments)."""
        if self.skip_unknown:
            self.diagnostics.append(Diagnostic(
                Severity.WARNING, f"unknown command '{short(word)}' skipped with its arguments",
                span, hint))
            return
        self.broken.append((near, span))
        self.error(message, span, hint)

    def unknown_word(self, tok: Token) -> None:
        """``tok``, a word in command position, is no command: say so (see ``unknown``)."""
        near = closest(str(tok), COMMANDS)
        self.unknown(str(tok), token_span(self.filename, tok), near,
                     f"unknown command '{short(str(tok))}'",
                     f"did you mean '{near}'?" if near else None)

    def span_at(self, line: int, col: int, length: int = 1) -> Span:
        return Span(self.filename, line, col, line, col + max(length, 1))

    def keep(self, tok: Token) -> None:
        if self.want_tokens:
            self.tokens.append(TokenInfo(tok.type, str(tok), token_span(self.filename, tok)))


def _describe(kind: str, value: str) -> str:
    if kind == "NUMBER":
        return f"number '{short(value)}'"
    if kind == "NAME":
        return f"name '{short(value)}'"
    if kind == "$END":
        return "end of file"
    return f"'{short(value)}'"


def _skip(run: Run, start: int,
          unknown: bool = False) -> tuple[list[tuple[str, str, Span]], int]:
    """From ``start`` to the next command keyword: (the tokens skipped, where to resume).

    After an ``unknown`` command, a name that starts a later line starts a new command too:
    its arguments end with its line, but numbers continuing on the next line are its own."""
    text = run.text
    line = text.count("\n", 0, start) + 1
    line_start = text.rfind("\n", 0, start) + 1
    skipped: list[tuple[str, str, Span]] = []
    last_line = line
    for kind, value, at, ln, col in _scan(text, start, line, line_start):
        new_line = ln > last_line
        if kind in BOUNDARY or (new_line and unknown and kind == "NAME") or (
                new_line and _starts_misspelt(run, kind, value, at)):
            return skipped, at
        last_line = ln
        span = run.span_at(ln, col, len(value))
        if kind == "open_comment":
            _unterminated(run, span)
            return skipped, len(text)
        skipped.append((kind, value, span))
        if run.want_tokens:
            run.tokens.append(TokenInfo("UNKNOWN" if kind in ("OTHER", "CHAR") else kind,
                                        value, span))
    return skipped, len(text)


def recover(run: Run, tokens: list[Token], err: UnexpectedInput) -> int:
    """Report the error ``err`` met after ``tokens``; keep complete commands; where to resume."""
    bad: Token | None = err.token if isinstance(err, UnexpectedToken) else None
    if bad is not None and tokens and tokens[-1] is bad:
        tokens.pop()
    if bad is not None and _dangling(tokens, bad):
        return _recover_dangling(run, tokens, bad)
    # Ask the parse table, not the exception: a command may end here iff the end of file may.
    state = err.state
    at_end_ok = state is not None and "$END" in state.parse_conf.parse_table.states[state.position]
    cmd_idx = next((i for i in range(len(tokens) - 1, -1, -1)
                    if tokens[i].type in COMMAND_TYPES), None)
    at_boundary = at_end_ok or cmd_idx is None
    if at_boundary and not (bad is not None and bad.type == "NUMBER" and cmd_idx is not None):
        complete, broken = tokens, []
    else:
        assert cmd_idx is not None
        complete, broken = tokens[:cmd_idx], tokens[cmd_idx:]
    for tok in tokens:
        run.keep(tok)
    tree = tree_of(complete)
    if tree is not None:
        run.trees.append(tree)
    opening = err.pos_in_stream if bad is None else bad.start_pos
    if opening is not None and run.text.startswith("/*", opening):
        # The command it interrupts is not reported: its missing part is inside the comment.
        line, col = (err.line, err.column) if bad is None else (bad.line, bad.column)
        _unterminated(run, run.span_at(line or 1, col or 1, 2))
        return len(run.text)
    if broken and bad is not None and _next_command_misspelt(run, broken, bad):
        return _recover_short_command(run, broken, bad)

    if bad is None:  # a character no terminal starts with
        assert isinstance(err, UnexpectedCharacters)
        at = err.pos_in_stream or 0
        char = run.text[at:at + 1]
        span = run.span_at(err.line, err.column)
        if run.want_tokens:
            run.tokens.append(TokenInfo("ERROR", char, span))
        where = f" in {broken[0].lower()}" if broken else ""
        run.error(f"unexpected character '{short(char)}'{where}", span)
        return _skip(run, at + 1)[1]
    if bad.type in BOUNDARY:
        rest: list[tuple[str, str, Span]] = []
        resume = bad.start_pos or 0
    elif bad.type == "$END":
        rest, resume = [], len(run.text)
    else:
        run.keep(bad)
        bad_span = token_span(run.filename, bad)
        rest, resume = _skip(run, bad.end_pos or 0, unknown=not broken)
        rest.insert(0, (bad.type, str(bad), bad_span))
    if broken:
        _explain_command(run, broken, bad, rest)
    else:
        _explain_stray(run, tokens, bad)
    return resume


def _dangling(tokens: list[Token], bad: Token) -> bool:
    """Is the last token a name that starts a line, taken as the optional trailing name (knob,
    coordinate system) of the command before it, when it was really an unknown command?

    ``rotate z -90`` then ``coil 1 2 3`` on the next line parses as ``rotate z -90 coil`` and
    fails at ``1``; the error belongs to ``coil``, and ``rotate z -90`` is complete."""
    if bad.type == "$END" or bad.type in BOUNDARY or len(tokens) < 2:
        return False
    name, before = tokens[-1], tokens[-2]
    starts_line = (name.line or 0) > (before.end_line or before.line or 0)
    if name.type not in ("NAME", "EASING") or not starts_line:
        return False
    try:
        return tree_of(tokens[:-1]) is not None
    except UnexpectedInput:
        return False


def _recover_dangling(run: Run, tokens: list[Token], bad: Token) -> int:
    """Keep the commands before the dangling name, report the name, skip past ``bad``."""
    name = tokens.pop()
    for tok in tokens:
        run.keep(tok)
    tree = tree_of(tokens)
    if tree is not None:
        run.trees.append(tree)
    run.keep(name)
    run.keep(bad)
    _explain_stray(run, tokens, name)
    return _skip(run, bad.end_pos or 0, unknown=True)[1]


def _next_command_misspelt(run: Run, broken: list[Token], bad: Token) -> bool:
    """Does an incomplete command end at a line that starts with a misspelt command?

    ``torus 0 0 0 20`` then ``boxx 0 0 0 10 10 10``: torus is one number short, and boxx is
    the next command, not more of torus's arguments."""
    last = broken[-1]
    return (bad.type == "NAME" and (bad.line or 0) > (last.end_line or last.line or 0)
            and _misspelt_command(run, bad))


def _recover_short_command(run: Run, broken: list[Token], bad: Token) -> int:
    """Report the short command by its own tokens, then the misspelt one; skip its arguments."""
    _explain_command(run, broken, Token("$END", ""), [])
    run.keep(bad)
    _explain_stray(run, [], bad)
    return _skip(run, bad.end_pos or 0, unknown=True)[1]


def _starts_misspelt(run: Run, kind: str, value: str, at: int) -> bool:
    """Is a name that starts a line a misspelt command (``frmes 10``)? Skipping stops there,
    so it is reported on its own rather than taken as arguments of the broken command."""
    return kind == "NAME" and _misspelt_command(
        run, Token("NAME", value, start_pos=at, end_pos=at + len(value)))


def _misspelt_command(run: Run, bad: Token) -> bool:
    """A name close to a command word and followed by a number reads as a misspelt command
    (``push sphre 1 2 3 4``) rather than as an extra argument of the command before it."""
    if closest(str(bad), COMMANDS) is None:
        return False
    line = bad.end_line or bad.line or 1
    line_start = run.text.rfind("\n", 0, bad.end_pos or 0) + 1
    following = next(_scan(run.text, bad.end_pos or 0, line, line_start), None)
    return following is not None and following[0] == "NUMBER"


def _unterminated(run: Run, span: Span) -> None:
    """A ``/*`` with no ``*/`` after it: the rest of the file would be a comment."""
    run.error("unterminated comment: '/*' has no '*/'", Span(span.file, span.line, span.col,
                                                            span.line, span.col + 2),
              "everything after it is ignored; close it with */")


def _whole_word(text: str, tok: Token) -> str:
    """The token's text; where a character that is not ASCII follows it without a blank (a
    name lexes ASCII only: ``conſtants`` is ``con`` then ``ſ``), the whole word, as written."""
    end = tok.end_pos
    if end is None or end >= len(text) or text[end].isascii() or text[end].isspace():
        return str(tok)
    return text[tok.start_pos:].split(None, 1)[0]


def _explain_stray(run: Run, before: list[Token], bad: Token) -> None:
    """An error where a command should start."""
    span = token_span(run.filename, bad)
    value = _whole_word(run.text, bad)
    last_cmd = next((t for t in reversed(before) if t.type in COMMAND_TYPES), None)
    if (bad.type == "NAME" and last_cmd is not None and last_cmd.line == bad.line
          and not _misspelt_command(run, bad)):
        # Most likely an extra argument of the command on the same line (another engine's
        # extension such as an easing on tween), not a new command.
        cmd = last_cmd.lower()
        near = closest(value, COMMANDS)
        also = f"; if '{short(value)}' starts a new command, did you mean '{near}'?" if near else ""
        run.unknown(value, span, near,
                    f"unexpected {_describe(bad.type, value)} after a complete {cmd} command",
                    f"{cmd} takes {SIGNATURES[cmd].usage[len(cmd):].strip() or 'nothing'}"
                    + also)
    elif bad.type in ("NAME", "EASING", "SHADING_MODE"):
        near = closest(value, COMMANDS)
        hint_text = f"did you mean '{near}'?" if near else None
        if bad.type == "SHADING_MODE":
            near, hint_text = "shading", f"did you mean 'shading {value.lower()}'?"
        run.unknown(value, span, near, f"unknown command '{short(value)}'", hint_text)
    elif bad.type == "NUMBER":
        run.error(f"expected a command, got number '{short(value)}'", span)
    else:
        run.error(f"unexpected {_describe(bad.type, value)}", span)


def _explain_command(run: Run, broken: list[Token], bad: Token,
                     rest: list[tuple[str, str, Span]]) -> None:
    """An error inside the command whose tokens are ``broken`` (keyword first)."""
    keyword = broken[0]
    cmd = keyword.lower()
    sig = SIGNATURES[cmd]
    kw_span = token_span(run.filename, keyword)
    run.broken.append((cmd, kw_span))
    usage = f"{cmd} takes {sig.usage[len(cmd):].strip() or 'nothing'}"
    spans = [(t.type, token_span(run.filename, t)) for t in broken[1:]] + \
        [(kind, span) for kind, _, span in rest]
    args = [kind for kind, _ in spans]
    junk = next(((v, s) for k, v, s in rest if k in ("FILENAME", "OTHER", "CHAR", "COLON")
                 and not (k == "COLON" and cmd == "mesh")), None)
    count = args.count("NUMBER")
    if junk is not None and cmd != "texture":
        run.error(f"unexpected '{short(junk[0])}' in {cmd}", junk[1], usage)
    elif sig.counts and count not in sig.counts:
        numbers = [span for kind, span in spans if kind == "NUMBER"]
        fewer = [n for n in sig.counts if n < count]
        if fewer:  # the caret under the first number too many
            run.error(_count_message(cmd, sig, count), numbers[max(fewer)], usage)
        elif bad.type not in BOUNDARY and bad.type != "$END" and bad.line == keyword.line:
            run.error(f"expected a number in {cmd}, got {_describe(bad.type, str(bad))}",
                      token_span(run.filename, bad), usage)
        else:
            run.error(_count_message(cmd, sig, count), kw_span, usage)
    elif cmd == "shading" and bad.type != "$END" and bad.type not in BOUNDARY:
        hint = closest(str(bad), SHADING_MODES)
        run.error(f"unknown shading mode '{short(str(bad))}'", token_span(run.filename, bad),
                  f"did you mean '{hint}'?" if hint else usage)
    elif bad.type == "$END" or bad.type in BOUNDARY or (sig.needs and len(broken) == 1):
        got = "" if bad.type == "$END" or bad.type in BOUNDARY else \
            f", got {_describe(bad.type, str(bad))}"
        run.error(f"{cmd} expects {sig.needs or sig.usage}{got}", kw_span, usage)
    else:
        run.error(f"unexpected {_describe(bad.type, str(bad))} in {cmd}",
                  token_span(run.filename, bad), usage)


def _count_message(cmd: str, sig: Signature, count: int) -> str:
    if sig.counts == (0,):
        return f"{cmd} takes no numbers, got {count}"
    allowed = " or ".join(str(n) for n in sig.counts)
    plural = "s" if sig.counts[-1] != 1 else ""
    return f"{cmd} expects {allowed} number{plural} ({sig.numbers}), got {count}"
