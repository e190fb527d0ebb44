"""The MDL parser: tokens → ``Script`` (the syntax tree) and every syntax error of the file.

Input: the text of a script, its file name (for messages), whether unknown commands are
skipped.
Knows: the command table — a command is its keyword, then its arguments in the order its
``syntax`` lists them, each read as the scanner's token of its kind (recursive descent driven
by the table: ``plans.Plan``); what may stand at each point of a command (a keyword ends a command
only where the command may end: ``sphere box 1 2 3 4`` is a sphere of the constants ``box``,
while ``move 1 2 3 box …`` is a move, then a box); what the tokens cannot say (finite numbers,
rotation axes, names that are reserved words); and the dialects of students' scripts (MDL.md,
Leniency): an easing before vary's numbers, and with ``skip_unknown`` numbers beyond a
command's longest form.
Output: ``Parsed`` — the commands that parsed, every syntax diagnostic, the commands the errors
broke — and, for ``moviola tokens``, every token as the parser read it. What a broken command
means and where reading resumes is ``recovery``'s.
"""

from __future__ import annotations

from collections.abc import Callable
from math import isfinite
from typing import Any, NamedTuple

from moviola.compiler import nodes
from moviola.compiler.commands import (
    BY_NAME,
    MODES,
    RESERVED,
    SIGNATURES,
    STOP_WORDS,
)
from moviola.compiler.knobs import resolve_easing
from moviola.compiler.plans import Plan, plan_of
from moviola.compiler.recovery import (
    BOUNDARY,
    Report,
    Token,
    count_message,
    explain_command,
    explain_stray,
    misspelt,
    root_token,
    skip,
    unterminated,
)
from moviola.compiler.scanner import (
    COLON,
    EASING,
    END,
    FILENAME,
    MESH_WORD,
    NAME,
    NUMBERS,
    REST,
    WORD,
    Scanner,
    numbers_of,
)
from moviola.compiler.source import BOM
from moviola.diagnostics import Diagnostic, Severity, Span, short
from moviola.source_map import Pos, SourceMap, pos

__all__ = ["Parsed", "TokenInfo", "format_tokens", "parse_all", "tokenize"]

class TokenInfo(NamedTuple):
    """One token for ``moviola tokens``: its type, the text, where it is."""

    type: str
    text: str
    span: Span


class Parsed(NamedTuple):
    """What parsing gives even when there are syntax errors: the commands that parsed, every
    diagnostic (in source order), and the commands the errors broke (``Report.broken``)."""

    script: nodes.Script
    diagnostics: list[Diagnostic]
    broken: list[tuple[str | None, Span]]


def parse_all(text: str, filename: str = "<string>", *, skip_unknown: bool = False,
              sink: Callable[[Any], None] | None = None,
              source: SourceMap | None = None) -> Parsed:
    """Source text → the commands that parsed and every syntax diagnostic; never raises
    CompileError (so the analyzer can check the rest in the same run). With ``sink``, each
    command is handed to it once it is read whole (the script then holds none of them).
    ``source``: the map of the text, if one is made already (its text is the one read: the
    byte-order mark is removed once, where the map is made)."""
    text = text.removeprefix(BOM) if source is None else source.text
    parser = Parser(text, filename, skip_unknown, sink=sink, source=source)
    parser.run()
    diagnostics = sorted(parser.report.diagnostics + parser.built, key=lambda d: d.position)
    return Parsed(nodes.Script(filename, tuple(parser.commands)), diagnostics,
                  parser.report.broken)


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` in order, as the parser reads it (even around errors)."""
    parser = Parser(text.removeprefix(BOM), filename, False, tokens=[])
    parser.run()
    assert parser.tokens is not None
    sc = parser.sc
    return [TokenInfo(kind, value, sc.span(start, end))
            for kind, value, start, end in sorted(parser.tokens, key=lambda t: t[2])]


def format_tokens(tokens: list[TokenInfo]) -> str:
    """One token a line: ``line:col  TYPE  'text'`` (for teaching what a lexer does)."""
    return "\n".join(f"{t.span.line}:{t.span.col}  {t.type}  {short(t.text, 60)!r}"
                     for t in tokens)


# --- the parser ------------------------------------------------------------------------------

_FAILED: Any = object()  # a token did not fit: the scanner is at it
_AXES = frozenset("xyz")  # as written: other cases take ``_checked_name``
Name = nodes.Name
# What a word is, by its spelling: (the command it is, or None; whether it ends a command — a
# keyword, ``quit`` or ``end``; whether it is reserved; the shading mode it is, or None).
Word = tuple[Plan | None, bool, bool, str | None]
# The command read last since the last error: where it starts, its plan.
Last = tuple[int, Plan]


class Parser:
    """One parse of one text (never reused)."""

    def __init__(self, text: str, filename: str, skip_unknown: bool,
                 tokens: list[Token] | None = None,
                 sink: Callable[[Any], None] | None = None,
                 source: SourceMap | None = None) -> None:
        self.sc = Scanner(text, filename, source)
        self.report = Report(skip_unknown, max_errors=None if tokens is not None else 50)
        self.lenient = skip_unknown
        self.commands: list[Any] = []  # with a sink, only the last (it may yet be taken back)
        self.sink = sink
        self.built: list[Diagnostic] = []  # what reading the tokens found (reserved names …)
        self.tokens = tokens  # every token, for ``moviola tokens``
        self.record: list[Token] | None = None  # the tokens of the command being read
        self.pending: list[Diagnostic] | None = None  # what they say, kept if it is whole
        self.last: Last | None = None
        self.last_tokens = 0  # how many tokens there were before it
        # The last command's last token, when it is a name on a later line that the command
        # did not need (``rotate z -90`` then ``coil 1 2`` on the next line: ``coil`` may be a
        # command of its own); ``stray_easing``: it is vary's easing, but names none.
        self.dangling: Token | None = None
        self.stray_easing = False
        self.words: dict[str, Word] = {}

    def word(self, text: str) -> Word:
        info = self.words.get(text)
        if info is None:
            lower = text.lower()
            plan = plan_of(lower) if lower in BY_NAME else None
            info = self.words[text] = (plan, plan is not None or lower in STOP_WORDS,
                                       lower in RESERVED, lower if lower in MODES else None)
        return info

    def run(self) -> None:
        sc, words, commands, tokens, sink = (self.sc, self.words, self.commands, self.tokens,
                                             self.sink)
        while True:
            if sc.kind == WORD:
                plan, ends, _, _ = words.get(sc.text) or self.word(sc.text)
                if plan is not None:  # a command: read it (here, the commonest path)
                    if self.stray_easing:
                        self._settle()
                    if sink is not None and commands:  # the one before is whole
                        sink(commands.pop())
                    start = sc.start
                    if tokens is not None:
                        self.record, self.last_tokens = [], len(tokens)
                    node = self._read(plan)
                    if node is _FAILED:
                        self.last = None
                        self._recover_in(start, plan)
                        continue
                    if self.pending is None and tokens is None:
                        commands.append(node)
                    else:
                        self._commit(node, plan)
                    self.last = (start, plan)
                    continue
                if ends:  # quit or end
                    self._settle()
                    self._flush()
                    self._stop()
                    return
            elif sc.kind == END:
                self._settle()
                self._flush()
                return
            if self._stray():
                return

    # -- one command ---------------------------------------------------------------------------
    def _flush(self) -> None:
        if self.sink is not None and self.commands:
            self.sink(self.commands.pop())

    def _undo(self) -> None:
        """Take back the last command (``last``), read just before: its node, or its mark as
        left out, what its tokens said, its tokens."""
        pending = self.pending
        if pending and any(d.is_error for d in pending):
            self.report.broken.pop()
        else:
            self.commands.pop()
        if pending:
            del self.built[-len(pending):]
        if self.tokens is not None:
            del self.tokens[self.last_tokens:]

    def _commit(self, node: Any, plan: Plan) -> None:
        """A command read whole: kept, unless what its tokens say is wrong (then left out,
        as a broken one is)."""
        if self.tokens is not None and self.record is not None:
            self.tokens.extend(self.record)
            self.record = None
        pending = self.pending
        if pending:
            self.built.extend(pending)
            if any(d.is_error for d in pending):
                self.report.broken.append((plan.entry.name, self.sc.map.span(node.span)))
                return
        self.commands.append(node)

    def _read(self, plan: Plan) -> Any:
        """The node of the command whose keyword is the current token, or ``_FAILED`` when a
        token does not fit (the scanner is then at that token). What its tokens say that is
        wrong (a reserved name, …) is left in ``pending``."""
        sc, rec = self.sc, self.record
        args = list(plan.defaults)
        start = sc.start
        args[plan.span_at] = pos(start, sc.end)
        if rec is not None:
            rec.append((plan.entry.name.upper(), sc.text, start, sc.end))
        self.pending, self.dangling, self.stray_easing = None, None, False
        if plan.read:
            return getattr(self, plan.read)(plan, args)
        sc.advance()
        lenient, words = self.lenient, self.words
        read = 0  # numbers
        # (No name the command may end before is followed by a number step: a number resets
        # no ``dangling``.)
        for kind, count, optional, at, span_at, as_tuple, ends, number_here, easing_first in (
                plan.steps):
            if lenient and ends and not number_here and sc.kind == NUMBERS:
                self._extra_numbers(plan.entry.name, read)
            if kind == "NUMBER":
                if sc.kind != NUMBERS:
                    if easing_first and self._easing_first(plan, args):
                        pass
                    elif optional:
                        continue
                    else:
                        return _FAILED
                first = sc.start
                if rec is None and len(parts := sc.take_numbers(count)) == count:
                    values = tuple(map(float, parts))
                    if not isfinite(sum(values)):
                        values = self._finite(values, first)
                else:
                    more = self._numbers(count, [] if rec is not None else parts, first)
                    if more is None:
                        return _FAILED
                    values = more
                read += count
                args[at] = values if as_tuple else values[0]
                if span_at >= 0:  # one number, whose span a message may name
                    args[span_at] = sc.number_at(first)
            elif kind == "NAME" or kind == "AXIS":
                if sc.kind == WORD:  # the common case, here; the others in ``_name``
                    text = sc.text
                    info = words.get(text) or self.word(text)
                    if ends:
                        if info[1]:
                            continue  # a keyword: the command ends before it
                        if sc.starts_line():
                            self.dangling = ("NAME", text, sc.start, sc.end)
                    start, end = sc.start, sc.end
                    if rec is not None:
                        rec.append(("NAME", text, start, end))
                    sc.advance()
                    if info[2] or (kind == "AXIS" and text not in _AXES):
                        args[at] = self._checked_name(("NAME", text, start, end),
                                                      kind == "AXIS")
                    else:
                        args[at] = Name(text, pos(start, end))
                    continue
                got = self._name(ends, number_here)
                if got is None:
                    if optional:
                        continue
                    return _FAILED
                args[at] = self._checked_name(got, kind == "AXIS")
            elif kind == "EASING":
                if args[at] is not plan.defaults[at]:
                    continue  # written before the numbers
                got = self._easing(ends)
                if got is not None:
                    args[at], args[span_at] = got[1].lower(), pos(got[2], got[3])
                    self.stray_easing = (self.dangling is not None
                                         and resolve_easing(got[1]) is None)
            elif kind == "ANY":
                args[at] = self._words()
            else:  # FILENAME, MODE: always required
                got = self._filename() if kind == "FILENAME" else self._mode()
                if got is None:
                    return _FAILED
                args[at] = got[1]
                if span_at >= 0:
                    args[span_at] = pos(got[2], got[3])
        if lenient and sc.kind == NUMBERS:
            self._extra_numbers(plan.entry.name, read)
        return plan.node(*args)

    def _note(self, severity: Severity, message: str, span: Span, hint: str | None = None
              ) -> None:
        if self.pending is None:
            self.pending = []
        self.pending.append(Diagnostic(severity, message, span, hint))

    # -- tokens of each kind -------------------------------------------------------------------
    def _numbers(self, count: int, parts: list[str], first: int) -> tuple[float, ...] | None:
        """``count`` numbers from ``first`` on, when they span tokens (a line break or a
        comment between them) or are recorded; None if a token that is no number comes first.
        ``parts``: those taken already."""
        sc, rec = self.sc, self.record
        while len(parts) < count:
            if sc.kind != NUMBERS:
                return None
            text, start = sc.text, sc.start
            got = sc.take_numbers(count - len(parts))
            if rec is not None:
                rec.extend(("NUMBER", t, s, e) for t, s, e in numbers_of(text, start)[:len(got)])
            parts += got
        values = tuple(map(float, parts))
        if not isfinite(sum(values)):
            values = self._finite(values, first)
        return values

    def _finite(self, values: tuple[float, ...], first: int) -> tuple[float, ...]:
        """``values`` (numbers from ``first`` on) with those too large for a float as 0, each
        an error at its token."""
        found: list[tuple[str, int, int]] = []
        for kind, text, at, _ in self.sc.tokens_from(first):
            found += numbers_of(text, at) if kind == NUMBERS else []
            if len(found) >= len(values) or kind != NUMBERS:
                break
        for value, (text, start, end) in zip(values, found, strict=False):
            if not isfinite(value):
                self._note(Severity.ERROR, f"number out of range: '{short(text)}'",
                           self.sc.span(start, end),
                           "numbers must be finite (at most about 1.8e308)")
        return tuple(v if isfinite(v) else 0.0 for v in values)

    def _name(self, ends: bool, number_here: bool) -> Token | None:
        """A name at the current token; None if there is none. Where the command may end
        (``ends``), a keyword ends it, and a name on a later line may be a command of its own
        (``dangling``); where no number may stand, ``.5`` is a name."""
        sc = self.sc
        if sc.kind == WORD:
            if ends and (self.words.get(sc.text) or self.word(sc.text))[1]:
                return None
            got = ("NAME", sc.text, sc.start, sc.end)
            self.dangling = got if ends and sc.starts_line() else None
            sc.advance()
        elif sc.kind == NUMBERS and not number_here and sc.text[0] == ".":
            dangling = ends and sc.starts_line()
            taken = sc.take(NAME)
            assert taken is not None
            got = ("NAME", *taken)
            self.dangling = got if dangling else None
        else:
            return None
        if self.record is not None:
            self.record.append(got)
        return got

    def _checked_name(self, got: Token, axis: bool = False) -> nodes.Name:
        """The name's node; a reserved word is an error, and so is an axis other than x, y
        and z."""
        text, at = got[1], pos(got[2], got[3])
        _, _, reserved, mode = self.words.get(text) or self.word(text)
        if reserved:
            what = "a shading mode" if mode else "a command name"
            self._note(Severity.ERROR, f"'{text}' is {what} and cannot be used as a name",
                       self.sc.span(got[2], got[3]))
        if not axis:
            return nodes.Name(text, at)
        if text.lower() not in ("x", "y", "z"):
            self._note(Severity.ERROR, f"rotate axis must be x, y or z, got '{text}'",
                       self.sc.span(got[2], got[3]), "usage: " + SIGNATURES["rotate"].usage)
        return nodes.Name(text.lower(), at)

    def _easing(self, ends: bool) -> Token | None:
        """An easing at the current token (a word that ends no command), or None."""
        sc = self.sc
        if sc.kind != WORD or sc.text[0] == "." or self.word(sc.text)[1]:
            return None
        dangling = ends and sc.starts_line()
        taken = sc.take(EASING)
        assert taken is not None
        got = ("EASING", *taken)
        self.dangling = got if dangling else None
        if self.record is not None:
            self.record.append(got)
        return got

    def _easing_first(self, plan: Plan, args: list[Any]) -> bool:
        """``vary k linear 0 39 0 1``: an easing (one that ``resolve_easing`` knows) before the
        numbers is read as the last argument, with a warning. Whether one was."""
        sc = self.sc
        at = sc.start
        if sc.kind != WORD or resolve_easing(sc.text) is None:
            return False
        got = self._easing(False)
        if got is None:
            return False
        if sc.kind != NUMBERS or resolve_easing(got[1]) is None:
            sc.seek(at)
            if self.record is not None:
                self.record.pop()
            return False
        field, span_field = plan.easing_at
        args[field], args[span_field] = got[1].lower(), pos(got[2], got[3])
        name = plan.entry.name
        self._note(Severity.WARNING, f"the easing '{short(got[1])}' comes before {name}'s "
                   "numbers; it is read as the last argument", sc.span(got[2], got[3]),
                   f"write {SIGNATURES[name].usage}")
        return True

    def _filename(self) -> Token | None:
        sc = self.sc
        if sc.kind == END:
            return None
        taken = sc.take(FILENAME)
        assert taken is not None
        got = ("FILENAME", *taken)
        if self.record is not None:
            self.record.append(got)
        return got

    def _mode(self) -> Token | None:
        sc = self.sc
        mode = self.word(sc.text)[3] if sc.kind == WORD else None
        if mode is None:
            return None
        got = ("SHADING_MODE", mode, sc.start, sc.end)
        if self.record is not None:
            self.record.append(("SHADING_MODE", sc.text, sc.start, sc.end))
        sc.advance()
        return got

    def _words(self) -> tuple[tuple[str | float, Pos], ...]:
        """``texture …``, ``finish NAME …``: every name and number up to the next command,
        each with its position."""
        sc = self.sc
        words: list[tuple[str | float, Pos]] = []
        while True:
            if sc.kind == NUMBERS:
                numbers = numbers_of(sc.text, sc.start)
                values = self._numbers(len(numbers), [], sc.start)
                assert values is not None
                words += zip(values, (pos(s, e) for _, s, e in numbers), strict=True)
                self.dangling = None
                continue
            got = self._name(True, True)
            if got is None:
                return tuple(words)
            words.append((self._checked_name(got).text, pos(got[2], got[3])))

    def _extra_numbers(self, name: str, read: int) -> None:
        """``sphere 0 0 0 50 0.04`` with ``skip_unknown``: numbers beyond the command's longest
        form are dropped, with a warning at the first (not after a name on a line of its own:
        that may be a command of its own, and the numbers its own)."""
        sc = self.sc
        if self.dangling is not None:
            return
        first = root_token(sc)
        extra = 0
        while sc.kind == NUMBERS:
            extra += len(sc.take_numbers(len(sc.text)))
        dropped = "the extra number is" if extra == 1 else f"the {extra} extra numbers are"
        self._note(Severity.WARNING, count_message(name, SIGNATURES[name], read + extra)
                   + f"; {dropped} dropped", sc.span(first[2], first[3]),
                   f"{name} takes {SIGNATURES[name].usage[len(name):].strip() or 'nothing'}")

    def mesh(self, plan: Plan, args: list[Any]) -> Any:
        """``mesh FILE``, ``mesh :FILE``, ``mesh C :FILE``, each with an optional coordinate
        system (``mesh``'s ``read`` in the command table): a word, then maybe ``:FILE``."""
        sc = self.sc
        sc.advance()
        material = None
        if sc.kind == COLON:
            self._colon()
            path = self._filename()
        elif sc.kind == END or (sc.kind == WORD and self.word(sc.text)[1]):
            return _FAILED  # a keyword: no file name
        else:
            taken = sc.take(MESH_WORD)
            assert taken is not None
            path = word = ("MESH_WORD", *taken)
            if self.record is not None:
                self.record.append(word)
            if sc.kind == COLON:
                self._colon()
                path = self._filename()
                if NAME.fullmatch(word[1]) is None:
                    self._note(Severity.ERROR, f"'{short(word[1])}' is not a constants name",
                               sc.span(word[2], word[3]), "a name is a letter, '_' or '.', "
                               "then letters, digits, '_' and '.'")
                material = self._checked_name(word)
        if path is None:
            return _FAILED
        coords = None
        if self.lenient and sc.kind == NUMBERS:
            self._extra_numbers("mesh", 0)
        got = self._name(True, False)
        if got is not None:
            coords = self._checked_name(got)
            if self.lenient and sc.kind == NUMBERS:
                self._extra_numbers("mesh", 0)
        return nodes.Mesh(material, path[1], pos(path[2], path[3]), coords,
                          args[plan.span_at])

    def _colon(self) -> None:
        sc = self.sc
        if self.record is not None:
            self.record.append(("COLON", sc.text, sc.start, sc.end))
        sc.advance()

    # -- the end of a script -------------------------------------------------------------------
    def _stop(self) -> None:
        """``quit`` or ``end``: one warning if anything but comments follows it."""
        sc = self.sc
        keyword = sc.text
        self._keep(("STOP", keyword, sc.start, sc.end))
        sc.advance()
        if sc.kind == END:
            return
        taken = sc.take(REST)
        assert taken is not None
        text, start, end = taken
        self._keep(("REST", text, start, end))
        word = text.split(None, 1)[0]
        self.built.append(Diagnostic(
            Severity.WARNING, f"everything after '{keyword}' is ignored",
            sc.span(start, start + len(word)), f"'{keyword.lower()}' ends the script"))

    def _keep(self, token: Token) -> None:
        if self.tokens is not None:
            self.tokens.append(token)

    # -- errors --------------------------------------------------------------------------------
    def _tokens_of(self, start: int, plan: Plan) -> list[Token]:
        """The tokens of the command at ``start``, read again (recorded, nothing kept)."""
        record = self.record = []
        self.sc.seek(start)
        self._read(plan)
        self.record = None
        return record

    def _keyword(self, last: Last) -> Token:
        start = last[0]
        text = self.sc.source[start:start + len(last[1].entry.name)]
        return last[1].entry.name.upper(), text, start, start + len(text)

    def _settle(self) -> None:
        """The next token starts a command (or is the end): when the last command's last
        token is vary's easing on a line of its own, naming none, it is an unknown command
        (``heart`` on the line after a vary), not the easing."""
        last, word = self.last, self.dangling
        if last is None or not self.stray_easing or word is None:
            return
        here = self.sc.start
        self._again_without(last, word)
        self._keep(word)
        self.report.unknown_word(word[1], self.sc.span(word[2], word[3]))
        self.sc.seek(here)
        self.last, self.dangling, self.stray_easing = None, None, False

    def _again_without(self, last: Last, word: Token) -> None:
        """The last command read again, ending before its last token ``word``."""
        self._undo()
        self.sc.seek(last[0], word[2])
        if self.tokens is not None:
            self.record = []
        node = self._read(last[1])
        assert node is not _FAILED
        self._commit(node, last[1])
        self.sc.seek(word[2])

    def _stray(self) -> bool:
        """The current token cannot start a command: explain it and skip on. Whether reading
        stops (too many errors)."""
        sc, report, last, word = self.sc, self.report, self.last, self.dangling
        bad = root_token(sc)
        self.last = None
        if last is not None and word is not None:
            keyword = self._keyword(last)
            self._again_without(last, word)
            self._keep(word)
            self._keep(bad)
            explain_stray(report, sc, keyword, word)
            return self._skip_on(bad[3], True)
        if bad[0] == "NUMBER" and last is not None:  # a number too many: that command broke
            self._undo()
            return self._broken(self._tokens_of(last[0], last[1]), bad)
        if sc.source.startswith("/*", bad[2]):
            unterminated(report, sc.span(bad[2], bad[2] + 2))
            sc.seek(len(sc.source))
            return report.too_many()
        self._keep(bad)
        explain_stray(report, sc, self._keyword(last) if last else None, bad)
        return self._skip_on(bad[3], True)

    def _recover_in(self, start: int, plan: Plan) -> bool:
        """A token did not fit in the command at ``start``."""
        bad = root_token(self.sc)
        return self._broken(self._tokens_of(start, plan), bad)

    def _broken(self, broken: list[Token], bad: Token) -> bool:
        sc, report = self.sc, self.report
        if self.tokens is not None:
            self.tokens.extend(broken)
        if sc.source.startswith("/*", bad[2]):
            # The command it interrupts is not reported: its missing part is inside it.
            unterminated(report, sc.span(bad[2], bad[2] + 2))
            sc.seek(len(sc.source))
            return report.too_many()
        end_of_file: Token = ("$END", "", len(sc.source), len(sc.source))
        if (bad[0] == "NAME" and sc.newline_between(broken[-1][3], bad[2])
                and misspelt(sc, bad[1], bad[3])):
            # ``torus 0 0 0 20`` then ``boxx 0 0 0 10 10 10``: a short command, then a
            # misspelt one, not more of its arguments.
            explain_command(report, sc, broken, end_of_file, [])
            self._keep(bad)
            explain_stray(report, sc, None, bad)
            return self._skip_on(bad[3], True)
        if bad[0] in BOUNDARY or bad[0] == "$END":
            explain_command(report, sc, broken, bad, [])
            sc.seek(bad[2])
            return report.too_many()
        self._keep(bad)
        skipped, resume = skip(report, sc, bad[3])
        explain_command(report, sc, broken, bad, [bad, *skipped])
        if self.tokens is not None:
            self.tokens.extend(skipped)
        sc.seek(resume)
        return report.too_many()

    def _skip_on(self, start: int, unknown: bool) -> bool:
        skipped, resume = skip(self.report, self.sc, start, unknown)
        if self.tokens is not None:
            self.tokens.extend(skipped)
        self.last = None
        self.sc.seek(resume)
        return self.report.too_many()
