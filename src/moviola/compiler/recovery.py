"""Syntax-error recovery: what is wrong with a broken command, and where reading resumes.

Input: the tokens of a broken command as the parser read them (keyword first), the token that
did not fit (``bad``, typed as it stands on its own: a NUMBER, a NAME, a keyword, …), the
scanner (to skip on from there), whether unknown commands are skipped.
Knows: the command table (``commands``: counts of numbers, usage lines) and how scripts of the
course go wrong — a short command, a misspelt one, a word too many, a student's own command
with its arguments, an unclosed ``/*``; and the leniency of bulk runs (MDL.md, Leniency): with
``skip_unknown`` an unknown command is skipped with a warning, and so is a command with fewer
numbers than its shortest form.
Output: diagnostics appended to the ``Report``, the commands the errors broke (``broken``), and
the position where reading resumes.
"""

from __future__ import annotations

from moviola.compiler.commands import (
    COMMANDS,
    SHADING_MODES,
    SIGNATURES,
    STOP_WORDS,
    Signature,
)
from moviola.compiler.scanner import COLON, END, FILENAME, NUMBERS, OTHER, WORD, Scanner, numbers_of
from moviola.diagnostics import Diagnostic, Severity, Span, closest, short

# A token as the parser read it: (type, text, start, end). Types: NUMBER, NAME, EASING,
# FILENAME, MESH_WORD, COLON, SHADING_MODE, STOP, REST, a keyword in capitals (SPHERE), $END;
# while skipping, UNKNOWN (a run of characters that is no token).
Token = tuple[str, str, int, int]
KEYWORD_TYPES = frozenset(c.upper() for c in COMMANDS)
BOUNDARY = KEYWORD_TYPES | {"STOP"}  # where a command may start: what skipping stops at
_JUNK = ("FILENAME", "UNKNOWN", "COLON")
MAX_ERRORS = 50


class Report:
    """The syntax diagnostics of one parse and the commands the errors broke."""

    def __init__(self, skip_unknown: bool, max_errors: int | None = MAX_ERRORS) -> None:
        self.skip_unknown = skip_unknown
        self.max_errors = max_errors  # None: read on to the end whatever (``tokens``)
        self.diagnostics: list[Diagnostic] = []
        # The command each syntax error broke (a keyword, or the one an unknown word is
        # closest to, or None), where: the analyzer's findings its absence could cause are
        # dropped.
        self.broken: list[tuple[str | None, Span]] = []
        self.errors = 0

    def error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.errors += 1
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def warn(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, span, hint))

    def unknown(self, word: str, span: Span, near: str | None, message: str,
                hint: str | None) -> None:
        """A word in command position that is no command: an error, or with
        ``skip_unknown`` a warning (and the caller skips its arguments)."""
        if self.skip_unknown:
            self.warn(f"unknown command '{short(word)}' skipped with its arguments", span, hint)
            return
        self.broken.append((near, span))
        self.error(message, span, hint)

    def unknown_word(self, word: str, span: Span) -> None:
        near = closest(word, COMMANDS)
        self.unknown(word, span, near, f"unknown command '{short(word)}'",
                     f"did you mean '{near}'?" if near else None)

    def too_many(self) -> bool:
        """After an error: whether reading stops here (with a note saying so)."""
        if self.max_errors is None or self.errors < self.max_errors:
            return False
        self.diagnostics.append(Diagnostic(
            Severity.NOTE, f"stopped after {self.errors} errors; fix these and run again"))
        return True


def root_token(sc: Scanner) -> Token:
    """The scanner's current token typed as it stands on its own (where it does not fit)."""
    kind, text, start, end = sc.kind, sc.text, sc.start, sc.end
    if kind == NUMBERS:
        first = text.split(None, 1)[0]
        return "NUMBER", first, start, start + len(first)
    if kind == WORD:
        return word_type(text), text, start, end
    if kind == END:
        return "$END", "", start, start
    return ("COLON" if kind == COLON else "FILENAME"), text, start, end


def word_type(text: str) -> str:
    lower = text.lower()
    if lower in COMMANDS:
        return lower.upper()
    if lower in STOP_WORDS:
        return "STOP"
    return "SHADING_MODE" if lower in SHADING_MODES else "NAME"


# --- skipping ---------------------------------------------------------------------------------


def skip(report: Report, sc: Scanner, start: int, unknown: bool = False
         ) -> tuple[list[Token], int]:
    """From ``start`` to the next command keyword: (the tokens skipped, where to resume).

    After an ``unknown`` command, a name that starts a later line starts a new command too:
    its arguments end with its line, but numbers continuing on the next line are its own. A
    name that starts a line and reads as a misspelt command (``frmes 10``) always does."""
    text = sc.source
    skipped: list[Token] = []
    before = pos = start
    while pos < len(text):
        for kind, value, at, end in sc.tokens_from(pos):
            new_line = sc.newline_between(before, at)
            before = pos = end
            if kind == WORD:
                typed = word_type(value)
                if typed in BOUNDARY or (new_line and typed in ("NAME", "SHADING_MODE") and (
                        unknown or misspelt(sc, value, end))):
                    return skipped, at
                skipped.append(("NAME" if typed == "SHADING_MODE" else typed, value, at, end))
            elif kind == NUMBERS:
                skipped.extend(("NUMBER", t, s, e) for t, s, e in numbers_of(value, at))
            elif kind == OTHER and value.startswith("/*"):
                unterminated(report, sc.span(at, at + 2))
                return skipped, len(text)
            else:  # junk; a ':' with the characters after it, as one run
                run = FILENAME.match(text, at)
                assert run is not None
                skipped.append(("UNKNOWN", run.group(), at, run.end()))
                if run.end() > end:
                    before = pos = run.end()
                    break  # the tokens start again after the run
        else:
            break
    return skipped, len(text)


def misspelt(sc: Scanner, word: str, end: int) -> bool:
    """A name close to a command word and followed by a number reads as a misspelt command
    (``push sphre 1 2 3 4``) rather than as an extra argument of the command before it."""
    if closest(word, COMMANDS) is None:
        return False
    following = next(sc.tokens_from(end), None)
    return following is not None and following[0] == NUMBERS


def unterminated(report: Report, span: Span) -> None:
    """A ``/*`` with no ``*/`` after it: the rest of the file would be a comment."""
    report.error("unterminated comment: '/*' has no '*/'", span,
                 "everything after it is ignored; close it with */")


# --- explaining -------------------------------------------------------------------------------


def describe(kind: str, value: str) -> str:
    if kind == "NUMBER":
        return f"number '{short(value)}'"
    if kind == "NAME":
        return f"name '{short(value)}'"
    if kind == "$END":
        return "end of file"
    return f"'{short(value)}'"


def whole_word(text: str, tok: Token) -> str:
    """The token's text; where a character that is not ASCII follows it without a blank (a
    name is ASCII only: ``conſtants`` is ``con`` then ``ſ``), the whole word, as written."""
    end = tok[3]
    if end >= len(text) or text[end].isascii() or text[end].isspace():
        return tok[1]
    return text[tok[2]:].split(None, 1)[0]


def explain_stray(report: Report, sc: Scanner, last_keyword: Token | None, bad: Token) -> None:
    """An error where a command should start; ``last_keyword``: the keyword of the command
    before it, if it was read since the last error."""
    span = sc.span(bad[2], bad[3])
    kind, value = bad[0], whole_word(sc.source, bad)
    if (kind == "NAME" and last_keyword is not None
            and not sc.newline_between(last_keyword[2], bad[2])
            and not misspelt(sc, bad[1], bad[3])):
        # Most likely an extra argument of the command on the same line (another engine's
        # extension such as an easing on tween), not a new command.
        cmd = last_keyword[1].lower()
        near = closest(value, COMMANDS)
        also = f"; if '{short(value)}' starts a new command, did you mean '{near}'?" if near else ""
        report.unknown(value, span, near,
                       f"unexpected {describe(kind, value)} after a complete {cmd} command",
                       f"{cmd} takes {_arguments(cmd)}" + also)
    elif kind in ("NAME", "EASING", "SHADING_MODE"):
        near = closest(value, COMMANDS)
        hint = f"did you mean '{near}'?" if near else None
        if kind == "SHADING_MODE":
            near, hint = "shading", f"did you mean 'shading {value.lower()}'?"
        report.unknown(value, span, near, f"unknown command '{short(value)}'", hint)
    elif kind == "NUMBER":
        report.error(f"expected a command, got number '{short(value)}'", span)
    else:
        report.error(f"unexpected {describe(kind, value)}", span)


def explain_command(report: Report, sc: Scanner, broken: list[Token], bad: Token,
                    rest: list[Token]) -> None:
    """An error inside the command whose tokens are ``broken`` (keyword first); ``rest``:
    ``bad`` and the tokens skipped after it."""
    keyword = broken[0]
    cmd = keyword[1].lower()
    sig = SIGNATURES[cmd]
    kw_span = sc.span(keyword[2], keyword[3])
    usage = f"{cmd} takes {_arguments(cmd)}"
    args = broken[1:] + rest
    junk = next((t for t in rest if t[0] in _JUNK and not (t[0] == "COLON" and cmd == "mesh")),
                None)
    numbers = [t for t in args if t[0] == "NUMBER"]
    count = len(numbers)
    at_end = bad[0] == "$END" or bad[0] in BOUNDARY
    if (report.skip_unknown and junk is None and sig.counts and count < sig.counts[0]
            and (at_end or sc.newline_between(keyword[2], bad[2]))):
        # fewer numbers than the shortest form: skipped (not broken: it is left out on purpose)
        report.warn(count_message(cmd, sig, count) + f"; the {cmd} is skipped", kw_span, usage)
        return
    report.broken.append((cmd, kw_span))
    if junk is not None and cmd != "texture":
        report.error(f"unexpected '{short(junk[1])}' in {cmd}", sc.span(junk[2], junk[3]),
                     usage)
    elif sig.counts and count not in sig.counts:
        fewer = [n for n in sig.counts if n < count]
        if fewer:  # the caret under the first number too many
            extra = numbers[max(fewer)]
            report.error(count_message(cmd, sig, count), sc.span(extra[2], extra[3]), usage)
        elif not at_end and not sc.newline_between(keyword[2], bad[2]):
            report.error(f"expected a number in {cmd}, got {describe(bad[0], bad[1])}",
                         sc.span(bad[2], bad[3]), usage)
        else:
            report.error(count_message(cmd, sig, count), kw_span, usage)
    elif cmd == "shading" and not at_end:
        hint = closest(bad[1], SHADING_MODES)
        report.error(f"unknown shading mode '{short(bad[1])}'", sc.span(bad[2], bad[3]),
                     f"did you mean '{hint}'?" if hint else usage)
    elif at_end:
        report.error(f"{cmd} expects {sig.needs or sig.usage}", kw_span, usage)
    elif sig.needs and len(broken) == 1:  # the caret under what it got
        report.error(f"{cmd} expects {sig.needs}, got {describe(bad[0], bad[1])}",
                     sc.span(bad[2], bad[3]), usage)
    else:
        report.error(f"unexpected {describe(bad[0], bad[1])} in {cmd}", sc.span(bad[2], bad[3]),
                     usage)


def _arguments(cmd: str) -> str:
    return SIGNATURES[cmd].usage[len(cmd):].strip() or "nothing"


def count_message(cmd: str, sig: Signature, count: int) -> str:
    if sig.counts == (0,):
        return f"{cmd} takes no numbers, got {count}"
    allowed = " or ".join(str(n) for n in sig.counts)
    plural = "s" if sig.counts[-1] != 1 else ""
    return f"{cmd} expects {allowed} number{plural} ({sig.numbers}), got {count}"
