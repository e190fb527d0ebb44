"""Animation passes 1 and 2: the knob commands → a table of every knob's value at every frame.

Input: the frame count (None when the script has no ``frames``), the knob commands in
script order (``vary``, ``set``, ``setknobs``, ``save_knobs``, ``tween``), the knobs transforms use.
Knows: MDL's animation rules, stated in MDL terms —
  * ``vary k F0 F1 V0 V1 [easing]``: k is V0 at F0 and V1 at F1; between, V0 + (V1 − V0)·e(t)
    with t = (f − F0)/(F1 − F0) and e one of ``EASINGS`` (linear; quad, cubic, quart, quint,
    sine, expo, circ, back, elastic, bounce × in, out, in_out), named as ``resolve_easing``
    reads a script's word (``ease_in`` is cubic_in). F0 = F1 sets V1 at that frame.
  * Leniency (what course engines ran): a range past the last frame or before frame 0 is
    computed as written and cut to the frames, with a warning; a backwards range, an unknown
    knob list in ``tween``, or one saved only below it, has no effect, with a warning; an
    unknown easing runs linear, with a warning. ``vary``/``tween`` without ``frames`` and
    fractional frame numbers are errors.
  * A varied knob holds its value outside its ranges: before its first range it is that range's
    V0; after a range it keeps that range's V1 until the next range starts. Where ranges of one
    knob overlap, the later line wins.
  * ``set k V`` / ``setknobs V``: the value of knobs no ``vary`` drives (the last one wins).
  * ``save_knobs L``: a snapshot of every knob's value so far (set/setknobs above the line).
  * ``tween F0 F1 L0 L1``: every knob in L0 or L1 goes linearly from its L0 value to its L1 value
    over F0..F1, as if by ``vary`` (so it holds outside the range too).
  * A knob used by a transform but never set, varied or tweened is 0, with a warning.
Output: ``(KnobTable, diagnostics)``; the table has ``frames`` rows and one column per knob.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from moviola.compiler import nodes
from moviola.diagnostics import Diagnostic, Severity, closest
from moviola.program.ops import KnobTable
from moviola.record import Record, record
from moviola.source_map import Pos, SourceMap

Curve = Callable[[np.ndarray], np.ndarray]
KnobCommand = nodes.Vary | nodes.SetKnob | nodes.SetKnobs | nodes.SaveKnobs | nodes.Tween


@record
class Segment(Record):
    """One range of one knob: frames ``start..end`` inclusive, values ``v0 → v1``."""

    start: int
    end: int
    v0: float
    v1: float
    easing: str = "linear"


# The standard easing family (Robert Penner's equations as easings.net writes them). Each
# maps t: (n,) float64 in [0, 1] to (n,) float64 with e(0) = 0 and e(1) = 1; ``_out`` is the
# mirror of ``_in`` (e_out(t) = 1 − e_in(1 − t)) and ``_in_out`` runs ``_in`` then ``_out``.
_BACK = 1.70158
_BACK_IN_OUT = _BACK * 1.525


def _power(n: int) -> tuple[Curve, Curve, Curve]:
    half = float(2 ** (n - 1))
    return (lambda t: t ** n, lambda t: 1.0 - (1.0 - t) ** n,
            lambda t: np.where(t < 0.5, half * t ** n, 1.0 - (2.0 - 2.0 * t) ** n / 2.0))


def _expo_in_out(t: np.ndarray) -> np.ndarray:
    low = np.exp2(20.0 * t - 10.0) / 2.0
    high = (2.0 - np.exp2(10.0 - 20.0 * t)) / 2.0
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, np.where(t < 0.5, low, high)))


def _circ_in_out(t: np.ndarray) -> np.ndarray:
    low = (1.0 - np.sqrt(np.clip(1.0 - (2.0 * t) ** 2, 0.0, None))) / 2.0
    high = (np.sqrt(np.clip(1.0 - (2.0 - 2.0 * t) ** 2, 0.0, None)) + 1.0) / 2.0
    return np.where(t < 0.5, low, high)


def _back_in_out(t: np.ndarray) -> np.ndarray:
    c = _BACK_IN_OUT
    low = (2.0 * t) ** 2 * ((c + 1.0) * 2.0 * t - c) / 2.0
    high = ((2.0 * t - 2.0) ** 2 * ((c + 1.0) * (2.0 * t - 2.0) + c) + 2.0) / 2.0
    return np.where(t < 0.5, low, high)


def _elastic_in(t: np.ndarray) -> np.ndarray:
    wave = -np.exp2(10.0 * t - 10.0) * np.sin((10.0 * t - 10.75) * (2.0 * np.pi / 3.0))
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, wave))


def _elastic_in_out(t: np.ndarray) -> np.ndarray:
    sine = np.sin((20.0 * t - 11.125) * (2.0 * np.pi / 4.5))
    low = -np.exp2(20.0 * t - 10.0) * sine / 2.0
    high = np.exp2(10.0 - 20.0 * t) * sine / 2.0 + 1.0
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, np.where(t < 0.5, low, high)))


def _bounce_out(t: np.ndarray) -> np.ndarray:
    n, d = 7.5625, 2.75
    return np.select(
        [t < 1.0 / d, t < 2.0 / d, t < 2.5 / d],
        [n * t * t, n * (t - 1.5 / d) ** 2 + 0.75, n * (t - 2.25 / d) ** 2 + 0.9375],
        n * (t - 2.625 / d) ** 2 + 0.984375)


def _mirror(curve: Curve) -> Curve:
    return lambda t: 1.0 - curve(1.0 - t)


def _halves(curve_in: Curve) -> Curve:
    """in_out from in: in(2t)/2 on the first half, its mirror on the second."""
    return lambda t: np.where(t < 0.5, curve_in(2.0 * t) / 2.0,
                              1.0 - curve_in(2.0 - 2.0 * t) / 2.0)


def _sine_in(t: np.ndarray) -> np.ndarray:
    return 1.0 - np.cos(t * np.pi / 2.0)


def _expo_in(t: np.ndarray) -> np.ndarray:
    return np.where(t <= 0.0, 0.0, np.exp2(10.0 * t - 10.0))


def _circ_in(t: np.ndarray) -> np.ndarray:
    return 1.0 - np.sqrt(np.clip(1.0 - t * t, 0.0, None))


def _back_in(t: np.ndarray) -> np.ndarray:
    return (_BACK + 1.0) * t ** 3 - _BACK * t * t


def _bounce_in(t: np.ndarray) -> np.ndarray:
    return 1.0 - _bounce_out(1.0 - t)


def _family() -> dict[str, Curve]:
    curves: dict[str, Curve] = {"linear": lambda t: t}
    for name, n in (("quad", 2), ("cubic", 3), ("quart", 4), ("quint", 5)):
        curves[f"{name}_in"], curves[f"{name}_out"], curves[f"{name}_in_out"] = _power(n)
    for name, curve_in, in_out in (
            ("sine", _sine_in, lambda t: (1.0 - np.cos(np.pi * t)) / 2.0),
            ("expo", _expo_in, _expo_in_out), ("circ", _circ_in, _circ_in_out),
            ("back", _back_in, _back_in_out), ("elastic", _elastic_in, _elastic_in_out),
            ("bounce", _bounce_in, _halves(_bounce_in))):
        curves[f"{name}_in"], curves[f"{name}_out"] = curve_in, _mirror(curve_in)
        curves[f"{name}_in_out"] = in_out
    return curves


EASINGS: Mapping[str, Curve] = _family()
# The spellings scripts (and other animation tools) use for the family names.
_FAMILY_SPELLINGS = {
    "quad": "quad", "quadratic": "quad", "cubic": "cubic", "quart": "quart", "quartic": "quart",
    "quint": "quint", "quintic": "quint", "sine": "sine", "sin": "sine", "sinusoidal": "sine",
    "expo": "expo", "exponential": "expo", "exp": "expo", "circ": "circ", "circular": "circ",
    "back": "back", "elastic": "elastic", "bounce": "bounce"}
_DIRECTIONS = {"inout": "in_out", "in": "in", "out": "out"}  # "inout" is tried first
# What "did you mean" offers for an unknown easing: the canonical names and the short ones.
SUGGESTIONS = ("linear", "ease_in", "ease_out", "ease_in_out", *EASINGS, *_FAMILY_SPELLINGS)


def resolve_easing(text: str) -> str | None:
    """The canonical easing (a key of ``EASINGS``) a script's word means, or None if unknown.

    Case, ``_``, ``-`` and a leading ``ease`` are ignored, and the direction may come first or
    last, as one word or two: ``Quad_In``, ``quadIn``, ``in-quad``, ``easeInQuad``, ``quad in``
    are all ``quad_in``. ``ease_in``,
    ``ease_out``, ``ease_in_out`` (and a bare ``ease``) are the cubic ones; a bare family name
    (``sine``, ``quadratic``) is its ``_in_out``.
    """
    word = "".join(text.lower().split()).replace("_", "").replace("-", "")
    if word in ("linear", "ease"):
        return "linear" if word == "linear" else "cubic_in_out"
    word = word.removeprefix("ease")
    if word in _DIRECTIONS:
        return f"cubic_{_DIRECTIONS[word]}"
    if word in _FAMILY_SPELLINGS:
        return f"{_FAMILY_SPELLINGS[word]}_in_out"
    for written, direction in _DIRECTIONS.items():
        for family in (word.removesuffix(written), word.removeprefix(written)):
            if family != word and family in _FAMILY_SPELLINGS:
                return f"{_FAMILY_SPELLINGS[family]}_{direction}"
    return None


def ease(easing: str, t: np.ndarray) -> np.ndarray:
    """The easing curve e(t) of a canonical easing on t in [0, 1]: ``t: (n,) float64`` →
    ``(n,) float64``."""
    return np.asarray(EASINGS[easing](np.asarray(t, dtype=np.float64)), dtype=np.float64)


def segment_values(segments: Sequence[Segment], frames: int) -> np.ndarray:
    """One knob's value at every frame from its ranges in script order: ``(frames,) float64``.

    A range may reach outside 0..frames−1 (a warning in pass 1): it is computed over the frames
    written and only frames 0..frames−1 are kept, so ``vary k 0 50 0 1`` in 50 frames gives
    frame 49 the value 0.98."""
    first = min(segments, key=lambda s: s.start)  # min keeps the earlier line on ties
    values = np.full(frames, first.v0, dtype=np.float64)
    # Hold: after each range its V1, so a frame gets the V1 of the latest range ended before it.
    for seg in sorted(segments, key=lambda s: s.end):
        values[max(seg.end + 1, 0):] = seg.v1
    for seg in segments:  # paint ranges in script order: the later line wins
        lo, hi = max(seg.start, 0), min(seg.end, frames - 1)
        if lo > hi:
            continue
        if seg.end == seg.start:
            values[seg.start] = seg.v1
            continue
        f = np.arange(lo, hi + 1, dtype=np.float64)
        t = (f - seg.start) / (seg.end - seg.start)
        values[lo:hi + 1] = seg.v0 + (seg.v1 - seg.v0) * ease(seg.easing, t)
    return values


class _Pass:
    """Working state of one call of ``knob_table`` (never shared)."""

    def __init__(self, frames: int | None, source: SourceMap, frames_written: bool = False
                 ) -> None:
        self.frames, self.source = frames, source
        self.frames_written = frames_written  # a `frames` line exists (maybe invalid)
        self.diagnostics: list[Diagnostic] = []
        self.segments: dict[str, list[Segment]] = {}
        self.current: dict[str, float] = {}
        self.lists: dict[str, tuple[dict[str, float], Pos]] = {}
        self.order: dict[str, None] = {}  # every knob, first appearance first

    def error(self, message: str, at: Pos, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, self.source.span(at), hint))

    def warn(self, message: str, at: Pos, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, self.source.span(at),
                                           hint))

    def frame_range(self, name: str, cmd: nodes.Vary | nodes.Tween) -> tuple[int, int] | None:
        """Pass 1's checks of ``F0 F1``: the integers, or None when the command has no effect
        (after an error, or a warning for a backwards range). A message about the frame
        numbers is put under them."""
        f0, f1 = cmd.start_frame, cmd.end_frame
        if self.frames is None:
            if not self.frames_written:  # else its own error was reported: no echo here
                self.error(f"{name} without frames: the script has no 'frames N' command",
                           cmd.span, "add 'frames N' (the number of frames) to the script")
            return None
        span = self.source.covering(cmd.start_frame_span, cmd.end_frame_span) or cmd.span
        last = self.frames - 1
        valid = f"frame numbers run from 0 to {last} (frames {self.frames})"
        if not (f0.is_integer() and f1.is_integer()):
            self.error(f"{name} frame numbers must be integers, got {f0:g} and {f1:g}", span,
                       valid)
            return None
        if f1 < f0:
            self.warn(f"{name} range ends before it starts ({f0:g} > {f1:g}); it has no effect",
                      span, "write the start frame first")
            return None
        if f0 < 0 or f1 > last:
            self.warn(f"{name} range {f0:g}..{f1:g} reaches outside the frames 0..{last}; "
                      "the frames outside are dropped", span, valid)
        return int(f0), int(f1)


def _drive(p: _Pass, cmd: nodes.Vary) -> None:
    p.order.setdefault(cmd.knob.text)
    rng = p.frame_range("vary", cmd)
    easing = _easing(p, cmd)
    if rng is not None:
        seg = Segment(rng[0], rng[1], cmd.start_value, cmd.end_value, easing)
        p.segments.setdefault(cmd.knob.text, []).append(seg)


def _easing(p: _Pass, cmd: nodes.Vary | nodes.Tween) -> str:
    """The canonical easing ``cmd`` names; an unknown one warns and runs linear."""
    easing = resolve_easing(cmd.easing)
    if easing is None:
        near = closest(cmd.easing, SUGGESTIONS)
        p.warn(f"unknown easing '{cmd.easing}'; the range runs linear",
               cmd.easing_span or cmd.span,
               f"did you mean '{near}'?" if near else "easings: linear, ease_in, ease_out, "
               "ease_in_out, and quad|cubic|quart|quint|sine|expo|circ|back|elastic|bounce "
               "with _in, _out or _in_out")
    return easing or "linear"


def _tween(p: _Pass, cmd: nodes.Tween, saved_later: Mapping[str, Pos]) -> None:
    rng = p.frame_range("tween", cmd)
    lists = []
    for ref in (cmd.start_list, cmd.end_list):
        if ref.text in p.lists:
            lists.append(p.lists[ref.text][0])
        elif ref.text in saved_later:
            p.warn(f"knob list '{ref.text}' is used before save_knobs saves it; the tween has "
                   "no effect", ref.span,
                   f"save_knobs {ref.text} is on line {p.source.line(saved_later[ref.text])}")
        else:
            near = closest(ref.text, list(p.lists) + list(saved_later))
            p.warn(f"undefined knob list '{ref.text}'; the tween has no effect", ref.span,
                   f"did you mean '{near}'?" if near else "save one first with save_knobs")
    if rng is None or len(lists) != 2:
        return
    start, end = lists
    easing = _easing(p, cmd)
    for knob in dict.fromkeys([*start, *end]):
        v0, v1 = start.get(knob, end.get(knob, 0.0)), end.get(knob, start.get(knob, 0.0))
        p.segments.setdefault(knob, []).append(Segment(rng[0], rng[1], v0, v1, easing))


def _assign(p: _Pass, cmds: Sequence[KnobCommand], driven: set[str]) -> None:
    """set / setknobs / save_knobs / tween in script order (vary is collected first)."""
    saved_later = {c.name.text: c.name.span for c in cmds if isinstance(c, nodes.SaveKnobs)}
    for cmd in cmds:
        if isinstance(cmd, nodes.SetKnob):
            p.order.setdefault(cmd.knob.text)
            if cmd.knob.text in driven:
                p.warn(f"set has no effect on knob '{cmd.knob.text}': a vary drives it",
                       cmd.span)
            else:
                p.current[cmd.knob.text] = cmd.value
        elif isinstance(cmd, nodes.SetKnobs):
            for knob in p.order:
                if knob not in driven:
                    p.current[knob] = cmd.value
        elif isinstance(cmd, nodes.SaveKnobs):
            p.lists[cmd.name.text] = (dict(p.current), cmd.span)
            saved_later.pop(cmd.name.text, None)
        elif isinstance(cmd, nodes.Tween):
            _tween(p, cmd, saved_later)


def knob_table(frames: int | None, cmds: Sequence[KnobCommand],
               used: Mapping[str, Pos], frames_written: bool, source: SourceMap
               ) -> tuple[KnobTable, list[Diagnostic]]:
    """Passes 1–2. ``frames`` None: no valid ``frames`` command (one frame; vary/tween are
    errors, unless ``frames_written``: an invalid one, already reported). ``source``: where
    the commands' positions are."""
    p = _Pass(frames, source, frames_written)
    # Every knob the script names, so setknobs reaches knobs first named further down too.
    for cmd in cmds:
        if isinstance(cmd, nodes.Vary | nodes.SetKnob):
            p.order.setdefault(cmd.knob.text)
    for knob in used:
        p.order.setdefault(knob)
    for cmd in cmds:
        if isinstance(cmd, nodes.Vary):
            _drive(p, cmd)
    driven = set(p.segments)  # a vary with no effect (a backwards range) drives nothing
    varied = {c.knob.text for c in cmds if isinstance(c, nodes.Vary)}
    _assign(p, cmds, driven)
    n = frames or 1
    names = tuple(dict.fromkeys([*p.order, *p.segments]))
    values = np.zeros((n, len(names)), dtype=np.float64)
    named = _named(cmds)
    for col, knob in enumerate(names):
        if knob in p.segments:
            values[:, col] = segment_values(p.segments[knob], n)
        elif knob in p.current:
            values[:, col] = p.current[knob]
        elif knob in used and knob not in varied:  # a vary's own diagnostic said why
            near = closest(knob, [k for k in named if k not in used])
            p.warn(f"knob '{knob}' is never set or varied; its value is 0", used[knob],
                   f"did you mean '{near}'?" if near else
                   "give it a value with 'set', 'setknobs' or 'vary'")
    _unused(p, named, used)
    return KnobTable(names, values), p.diagnostics


def _named(cmds: Sequence[KnobCommand]) -> dict[str, nodes.Vary | nodes.SetKnob]:
    """Each knob a ``vary`` or ``set`` names, and the first command that names it."""
    named: dict[str, nodes.Vary | nodes.SetKnob] = {}
    for cmd in cmds:
        if isinstance(cmd, nodes.Vary | nodes.SetKnob):
            named.setdefault(cmd.knob.text, cmd)
    return named


def _unused(p: _Pass, named: Mapping[str, nodes.Vary | nodes.SetKnob],
            used: Mapping[str, Pos]) -> None:
    """A knob varied or set that no move, scale or rotate names: it changes nothing (often
    the other half of a misspelling: ``vary spin`` and ``rotate y 360 spinn``)."""
    for knob, cmd in named.items():
        if knob in used:
            continue
        near = closest(knob, [k for k in used if k not in named])
        verb = "varied" if isinstance(cmd, nodes.Vary) else "set"
        hint = (f"line {p.source.line(used[near])} uses '{near}'; did you mean '{knob}' there?"
                if near else f"a knob scales the transform that names it: rotate y 360 {knob}")
        p.warn(f"knob '{knob}' is {verb} but no move, scale or rotate uses it", cmd.knob.span,
               hint)
