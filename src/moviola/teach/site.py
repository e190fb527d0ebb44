"""The gallery's web page: one static file that opens from the file system.

Input: the cards, in the order they are shown.
Knows: the page's markup, style and script, all inline (no server, no network: it works from
``file://``, offline); each card's thumbnail (loaded as it scrolls into view) opening the
full picture or animation on click (in a box over the page; without JavaScript, the file
itself), its folder and file, status, render time, frames and size, its warnings and errors
as the terminal shows them, and "open in the playground"; a filter by status and by text.
Everything taken from a script or a file name is escaped.
Output: the HTML text of ``index.html``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from html import escape

from moviola.teach.cards import Card

STATUS_TEXT = {"ok": "ok", "warnings": "warnings", "errors": "errors", "failed": "failed",
               "timeout": "timed out", "memory": "out of memory", "crashed": "crashed"}

STYLE = """
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.4 system-ui, sans-serif; color: #222; background: #f4f4f1; }
header { position: sticky; top: 0; z-index: 1; display: flex; flex-wrap: wrap; gap: .5em 1em;
  align-items: center; padding: .5em 1em; background: #1f2a36; color: #eee; }
h1 { font-size: 1.1em; margin: 0; } h1 span { font-weight: normal; color: #9bc; }
header button, header input { font: inherit; border-radius: 4px; border: 1px solid #889;
  padding: .15em .6em; }
header button { background: #fff; cursor: pointer; } header button.on { background: #9bc; }
main { display: grid; grid-template-columns: repeat(auto-fill, minmax(220px, 1fr));
  gap: 12px; padding: 12px; }
.card { background: #fff; border-radius: 6px; box-shadow: 0 1px 3px #0003; padding: 8px;
  border-top: 4px solid #6a6; min-width: 0; }
.card.warnings { border-top-color: #d90; } .card.errors, .card.failed, .card.crashed,
.card.timeout, .card.memory { border-top-color: #d33; }
.shot { display: flex; align-items: center; justify-content: center; height: 200px;
  background: #000; border-radius: 3px; overflow: hidden; }
.shot img { max-width: 100%; max-height: 200px; image-rendering: auto; }
.none { color: #f99; padding: 1em; text-align: center; font-size: .9em; overflow-wrap: anywhere; }
.card h2 { font-size: 1em; margin: .4em 0 0; overflow-wrap: anywhere; }
.where, .meta { margin: 0; color: #667; font-size: .9em; overflow-wrap: anywhere; }
details { margin-top: .3em; } summary { cursor: pointer; font-size: .9em; }
pre { font-size: 11px; overflow: auto; max-height: 16em; background: #f7f7f7; padding: .4em;
  margin: .3em 0 0; }
.play { font-size: .9em; }
dialog { border: none; padding: 0; background: transparent; max-width: 96vw; }
dialog::backdrop { background: #000c; } dialog img { max-width: 96vw; max-height: 92vh;
  display: block; image-rendering: pixelated; }
.hidden { display: none; }
"""

SCRIPT = """
const cards = [...document.querySelectorAll('.card')];
const box = document.getElementById('full');
document.querySelectorAll('.shot[href]').forEach((a) => a.addEventListener('click', (e) => {
  e.preventDefault(); box.querySelector('img').src = a.getAttribute('href'); box.showModal();
}));
box.addEventListener('click', () => box.close());
let status = 'all';
const words = document.getElementById('filter');
function apply() {
  const text = words.value.toLowerCase();
  let shown = 0;
  for (const c of cards) {
    const on = (status === 'all' || c.dataset.group === status) &&
      (!text || c.dataset.text.includes(text));
    c.classList.toggle('hidden', !on); shown += on;
  }
  document.getElementById('shown').textContent = `${shown} shown`;
}
document.querySelectorAll('header button').forEach((b) => b.addEventListener('click', () => {
  status = b.dataset.group;
  document.querySelectorAll('header button').forEach((o) => o.classList.toggle('on', o === b));
  apply();
}));
words.addEventListener('input', apply);
apply();
"""

GROUPS = {"ok": "ok", "warnings": "warnings"}  # every other status is a problem
MARK = "<!-- made by moviola gallery -->"  # an index.html without it is not ours to replace


def _group(card: Card) -> str:
    return GROUPS.get(card.status, "problems")


def _card(card: Card) -> str:
    base = f"cards/{escape(card.slug)}/"
    if card.thumb is not None and card.picture is not None:
        w, h = card.thumb_size
        shot = (f'<a class="shot" href="{base}{escape(card.picture)}" title="full size">'
                f'<img src="{base}{escape(card.thumb)}" width="{w}" height="{h}" '
                f'loading="lazy" alt="{escape(card.name)}"></a>')
    else:
        said = card.headline or STATUS_TEXT[card.status]
        shot = f'<div class="shot"><p class="none">{escape(said)}</p></div>'
    frames = f"{card.frames} frame{'s' * (card.frames != 1)}"
    size = f" · {card.size[0]}×{card.size[1]}" if card.frames else ""
    meta = f"{STATUS_TEXT[card.status]} · {card.seconds:.2f} s" + (
        f" · {frames}{size}" if card.frames else "")
    messages = ""
    if card.messages:
        label = "errors" if card.status != "warnings" else "warnings"
        messages = (f"<details{' open' if label == 'errors' else ''}><summary>{label}"
                    f"</summary><pre>{escape(card.messages)}</pre></details>")
    play = ""
    if card.link is not None:
        play = (f'<p class="play"><a href="{escape(card.link)}" target="_blank" '
                'rel="noopener">open in the playground</a></p>')
    elif card.link_problem is not None:
        play = f'<p class="play">{escape(card.link_problem)}</p>'
    text = escape(f"{card.folder}/{card.name}".lower())
    return (f'<article class="card {escape(card.status)}" data-group="{_group(card)}" '
            f'data-text="{text}">{shot}<h2>{escape(card.name)}</h2>'
            f'<p class="where">{escape(card.folder)}</p><p class="meta">{meta}</p>'
            f"{messages}{play}</article>")


def page(cards: Sequence[Card]) -> str:
    """The whole ``index.html``."""
    groups = Counter(_group(card) for card in cards)
    buttons = "".join(
        f'<button type="button" data-group="{g}"{" class=on" if g == "all" else ""}>'
        f"{label} ({n})</button>"
        for g, label, n in (("all", "all", len(cards)), ("ok", "ok", groups["ok"]),
                            ("warnings", "warnings", groups["warnings"]),
                            ("problems", "problems", groups["problems"])))
    body = "\n".join(_card(card) for card in cards)
    return f"""<!doctype html>
{MARK}
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>Moviola gallery</title>
<link rel="icon" href="data:,">
<style>{STYLE}</style>
</head>
<body>
<header><h1>Moviola <span>gallery</span></h1>{buttons}
<input id="filter" type="search" placeholder="filter by folder or file" aria-label="filter">
<span id="shown"></span></header>
<main>
{body}
</main>
<dialog id="full" aria-label="full size"><img alt="full size"></dialog>
<script>{SCRIPT}</script>
</body>
</html>
"""
