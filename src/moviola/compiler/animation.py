"""Animation passes 1 and 2: the knob commands → a table of every knob's value at every frame.

Input: the frame count (None when the script has no ``frames``), the knob commands in
script order (``vary``, ``set``, ``setknobs``, ``save_knobs``, ``tween``), the knobs transforms use.
Knows: MDL's animation rules, stated in MDL terms —
  * ``vary k F0 F1 V0 V1 [easing]``: k is V0 at F0 and V1 at F1; between, V0 + (V1 − V0)·e(t)
    with t = (f − F0)/(F1 − F0) and e = linear t, ease_in t², ease_out 1 − (1 − t)², ease_in_out
    3t² − 2t³ (smoothstep). F0 = F1 sets V1 at that frame.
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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from moviola.compiler import nodes
from moviola.diagnostics import Diagnostic, Severity, Span, closest
from moviola.program.ops import KnobTable

KnobCommand = nodes.Vary | nodes.SetKnob | nodes.SetKnobs | nodes.SaveKnobs | nodes.Tween


@dataclass(frozen=True)
class Segment:
    """One range of one knob: frames ``start..end`` inclusive, values ``v0 → v1``."""

    start: int
    end: int
    v0: float
    v1: float
    easing: str = "linear"


def ease(easing: str, t: np.ndarray) -> np.ndarray:
    """The easing curve e(t) on t in [0, 1]: ``t: (n,) float64`` → ``(n,) float64``."""
    if easing == "ease_in":
        return t * t
    if easing == "ease_out":
        return 1.0 - (1.0 - t) ** 2
    if easing == "ease_in_out":
        return t * t * (3.0 - 2.0 * t)
    return t


def segment_values(segments: Sequence[Segment], frames: int) -> np.ndarray:
    """One knob's value at every frame from its ranges in script order: ``(frames,) float64``."""
    first = min(segments, key=lambda s: s.start)  # min keeps the earlier line on ties
    values = np.full(frames, first.v0, dtype=np.float64)
    # Hold: after each range its V1, so a frame gets the V1 of the latest range ended before it.
    for seg in sorted(segments, key=lambda s: s.end):
        values[seg.end + 1:] = seg.v1
    for seg in segments:  # paint ranges in script order: the later line wins
        if seg.end == seg.start:
            values[seg.start] = seg.v1
            continue
        f = np.arange(seg.start, seg.end + 1, dtype=np.float64)
        t = (f - seg.start) / (seg.end - seg.start)
        values[seg.start:seg.end + 1] = seg.v0 + (seg.v1 - seg.v0) * ease(seg.easing, t)
    return values


class _Pass:
    """Working state of one call of ``knob_table`` (never shared)."""

    def __init__(self, frames: int | None) -> None:
        self.frames = frames
        self.diagnostics: list[Diagnostic] = []
        self.segments: dict[str, list[Segment]] = {}
        self.current: dict[str, float] = {}
        self.lists: dict[str, tuple[dict[str, float], Span]] = {}
        self.order: dict[str, None] = {}  # every knob, first appearance first

    def error(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.ERROR, message, span, hint))

    def warn(self, message: str, span: Span, hint: str | None = None) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, span, hint))

    def frame_range(self, cmd: str, f0: float, f1: float, span: Span) -> tuple[int, int] | None:
        """Pass 1's checks of ``F0 F1``; the integers, or None after reporting the error."""
        if self.frames is None:
            self.error(f"{cmd} without frames: the script has no 'frames N' command", span,
                       "add 'frames N' (the number of frames) to the script")
            return None
        last = self.frames - 1
        valid = f"frame numbers run from 0 to {last} (frames {self.frames})"
        if not (f0.is_integer() and f1.is_integer()):
            self.error(f"{cmd} frame numbers must be integers, got {f0:g} and {f1:g}", span, valid)
            return None
        if f0 < 0 or f1 > last:
            self.error(f"{cmd} range {f0:g}..{f1:g} is outside the frames 0..{last}", span, valid)
            return None
        if f1 < f0:
            self.error(f"{cmd} range ends before it starts ({f0:g} > {f1:g})", span,
                       "write the start frame first")
            return None
        return int(f0), int(f1)


def _drive(p: _Pass, cmd: nodes.Vary) -> None:
    p.order.setdefault(cmd.knob.text)
    rng = p.frame_range("vary", cmd.start_frame, cmd.end_frame, cmd.span)
    if rng is not None:
        seg = Segment(rng[0], rng[1], cmd.start_value, cmd.end_value, cmd.easing)
        p.segments.setdefault(cmd.knob.text, []).append(seg)


def _tween(p: _Pass, cmd: nodes.Tween, saved_later: Mapping[str, Span]) -> None:
    rng = p.frame_range("tween", cmd.start_frame, cmd.end_frame, cmd.span)
    lists = []
    for ref in (cmd.start_list, cmd.end_list):
        if ref.text in p.lists:
            lists.append(p.lists[ref.text][0])
        elif ref.text in saved_later:
            p.error(f"knob list '{ref.text}' is used before save_knobs saves it", ref.span,
                    f"save_knobs {ref.text} is on line {saved_later[ref.text].line}")
        else:
            near = closest(ref.text, list(p.lists) + list(saved_later))
            p.error(f"undefined knob list '{ref.text}'", ref.span,
                    f"did you mean '{near}'?" if near else "save one first with save_knobs")
    if rng is None or len(lists) != 2:
        return
    start, end = lists
    for knob in dict.fromkeys([*start, *end]):
        v0, v1 = start.get(knob, end.get(knob, 0.0)), end.get(knob, start.get(knob, 0.0))
        p.segments.setdefault(knob, []).append(Segment(rng[0], rng[1], v0, v1))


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
               used: Mapping[str, Span]) -> tuple[KnobTable, list[Diagnostic]]:
    """Passes 1–2. ``frames`` None: no ``frames`` command (one frame; vary/tween are errors)."""
    p = _Pass(frames)
    # Every knob the script names, so setknobs reaches knobs first named further down too.
    for cmd in cmds:
        if isinstance(cmd, nodes.Vary | nodes.SetKnob):
            p.order.setdefault(cmd.knob.text)
    for knob in used:
        p.order.setdefault(knob)
    for cmd in cmds:
        if isinstance(cmd, nodes.Vary):
            _drive(p, cmd)
    driven = {c.knob.text for c in cmds if isinstance(c, nodes.Vary)}
    _assign(p, cmds, driven)
    n = frames or 1
    names = tuple(dict.fromkeys([*p.order, *p.segments]))
    values = np.zeros((n, len(names)), dtype=np.float64)
    for col, knob in enumerate(names):
        if knob in p.segments:
            values[:, col] = segment_values(p.segments[knob], n)
        elif knob in p.current:
            values[:, col] = p.current[knob]
        elif knob in used and knob not in driven:
            p.warn(f"knob '{knob}' is never set or varied; its value is 0", used[knob],
                   "give it a value with 'set', 'setknobs' or 'vary'")
    return KnobTable(names, values), p.diagnostics
