"""A class gallery: every MDL script under the given folders, as a card of a static web site.

Input: folders (a class's repositories, or folders of them), the site's folder, how many
workers (or a Dask cluster), each card's ``Budget``, the playground's address.
Knows: which files are scripts (``*.mdl`` in any case, outside hidden folders and the site);
each script's repository — the nearest folder above it that holds ``.git``, else the first
folder under the one given, else the one given — whose folder is the current folder of the
script's mesh lookup, as if the student had run it there; where each card lives in the site
(``cards/SLUG``: the script's path made safe, and a digest of it so that two never share);
that a rerun keeps every card whose content key is unchanged (``cards``: the card's JSON
from disk goes with its job); that the files of a card are written atomically, its
``card.json`` after them and ``index.html`` last; that cards of scripts no longer found are
removed.
Output: the site (``index.html``, ``cards/SLUG/…``) and a ``Summary``.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from moviola.errors import MoviolaError
from moviola.output.files import write_atomic
from moviola.teach import runner, site
from moviola.teach.cards import Budget, Card, CardJob, Result

CARDS = "cards"
CARD_JSON = "card.json"
INDEX = "index.html"


class SiteError(MoviolaError):
    """The site's folder holds a page that is not a gallery's: it is not replaced."""


@dataclass
class Summary:
    """What a gallery run did."""

    cards: list[Card] = field(default_factory=list)
    kept: int = 0
    made: int = 0

    def line(self) -> str:
        counts = Counter(card.status for card in self.cards)
        parts = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        return (f"{len(self.cards)} cards ({parts}): {self.made} made, {self.kept} kept "
                "(their scripts and files are unchanged)")


def scripts(folders: Iterable[Path], skip: Path | None = None) -> list[tuple[Path, Path]]:
    """Every script under ``folders`` with the folder it was found under, sorted; hidden
    folders and ``skip`` (the site) left out."""
    out = []
    for top in folders:
        for path in sorted(top.rglob("*")):
            rel = path.relative_to(top).parts
            if (path.suffix.lower() == ".mdl" and path.is_file()
                    and not any(part.startswith(".") for part in rel)
                    and not (skip is not None and path.resolve().is_relative_to(skip))):
                out.append((top, path))
    return out


def repository(top: Path, script: Path) -> Path:
    """The folder of the repository ``script`` (under ``top``) belongs to."""
    for folder in script.parents:
        if (folder / ".git").exists():
            return folder
        if folder == top:
            break
    rel = script.relative_to(top).parts
    return top / rel[0] if len(rel) > 1 else top


def slug(shown: str) -> str:
    """A folder name for the card of the script shown as ``shown`` (its folder and name)."""
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", shown).strip("._")[-60:] or "script"
    return f"{safe}-{hashlib.sha256(shown.encode()).hexdigest()[:10]}"


def _stored(folder: Path) -> dict[str, Any] | None:
    """The card on disk in ``folder`` if its files are all there, else None."""
    try:
        data = json.loads((folder / CARD_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    wanted = [data.get("picture"), data.get("thumb")]
    if not isinstance(data, dict) or not all((folder / f).is_file() for f in wanted if f):
        return None
    return data


def jobs(folders: Sequence[Path], out: Path, budget: Budget, playground: str | None
         ) -> list[CardJob]:
    """A job per script, with the card stored in ``out`` for it (if any)."""
    made = []
    for top, script in scripts(folders, out.resolve()):
        rel = script.relative_to(top)
        shown_folder = "/".join((top.resolve().name, *rel.parent.parts))
        name = slug(f"{shown_folder}/{rel.name}")
        made.append(CardJob(str(script.resolve()), str(repository(top, script).resolve()),
                            shown_folder, rel.name, name, budget,
                            _stored(out / CARDS / name), playground))
    return made


def _write(out: Path, result: Result) -> None:
    folder = out / CARDS / result.card.slug
    for name, data in result.files.items():
        write_atomic(folder / name, data, root=out)
    write_atomic(folder / CARD_JSON, json.dumps(result.card.as_json(), indent=1).encode(),
                 root=out)


def _results(todo: list[CardJob], workers: int, cluster: object | None, memory_mib: int
             ) -> Iterator[Result]:
    if cluster is not None:
        return runner.run_on_cluster(todo, cluster, memory_mib)
    return runner.run_here(todo, workers, memory_mib)


def make(folders: Sequence[Path], out: Path, budget: Budget | None = None, workers: int = 1,
         cluster: object | None = None, playground: str | None = None,
         progress: Callable[[int, int], None] | None = None) -> Summary:
    """Make (or bring up to date) the gallery of ``folders`` in ``out``."""
    budget = budget or Budget()
    _ours(out)
    out.mkdir(parents=True, exist_ok=True)
    todo = jobs(folders, out, budget, playground)
    summary = Summary()
    cards: dict[str, Card] = {}
    for k, result in enumerate(_results(todo, workers, cluster, budget.memory_mib), 1):
        if result.kept:
            summary.kept += 1
        else:
            summary.made += 1
            _write(out, result)
        cards[result.card.slug] = result.card
        if progress is not None:
            progress(k, len(todo))
    summary.cards = [cards[job.slug] for job in todo]
    _remove_stale(out, {job.slug for job in todo})
    write_atomic(out / INDEX, site.page(summary.cards).encode("utf-8"), root=out)
    return summary


def _ours(out: Path) -> None:
    """``SiteError`` unless ``out`` is new, or holds no index.html but a gallery's."""
    try:
        head = (out / INDEX).read_bytes()[:200].decode("utf-8", errors="replace")
    except FileNotFoundError:
        return
    except OSError as exc:
        raise SiteError(f"cannot read {out / INDEX}: {exc.strerror or exc}") from None
    if site.MARK not in head:
        raise SiteError(f"{out / INDEX} is there and is not a Moviola gallery: it is not "
                        "replaced; choose another folder with -o")


def _remove_stale(out: Path, wanted: set[str]) -> None:
    """Remove the card folders (those holding a card.json) of scripts not found this time."""
    cards = out / CARDS
    if not cards.is_dir():
        return
    for folder in cards.iterdir():
        if folder.name not in wanted and (folder / CARD_JSON).is_file() and not folder.is_symlink():
            shutil.rmtree(folder)
