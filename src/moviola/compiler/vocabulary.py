"""The words of MDL, for an editor's highlighting (the playground's).

Input: nothing.
Knows: the command table (the keywords, the shading modes as scripts write them, ``quit`` and
``end``), the axes of ``rotate``, and the easings scripts write (``knobs``).
Output: ``words()``, the lists by kind, as JSON-ready data.
"""

from __future__ import annotations

from moviola.compiler.commands import COMMANDS, SHADING_MODES, STOP_WORDS
from moviola.compiler.knobs import SUGGESTIONS


def words() -> dict[str, list[str]]:
    """Each kind of word, lower-cased (MDL's keywords are in any case)."""
    return {"commands": list(COMMANDS), "stop": list(STOP_WORDS),
            "shading_modes": list(SHADING_MODES), "axes": ["x", "y", "z"],
            "easings": list(dict.fromkeys(SUGGESTIONS))}
