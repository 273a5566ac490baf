"""The book's bibliography style: the plain style, entries labelled "Author year".

The chapters cite author-year, ``{cite:p}`hickman1937``` gives "(Hickman, 1937)" and
``{cite:t}`hickman1937``` "Hickman (1937)"; this style labels the bibliography's entries the
same way, [Hickman 1937], instead of [1], [2], ..., and sorts them alphabetically by that label.
Loaded by _config.yml (sphinx: local_extensions); selected by ``bibtex_default_style``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import sphinxcontrib.bibtex.plugin
from sphinxcontrib.bibtex.style.referencing import BracketStyle
from sphinxcontrib.bibtex.style.referencing.author_year import AuthorYearReferenceStyle

from pybtex.plugin import register_plugin
from pybtex.style.formatting.plain import Style as PlainStyle
from pybtex.style.labels import BaseLabelStyle
from pybtex.style.sorting import BaseSortingStyle


def _authors(entry) -> str:
    persons = entry.persons.get("author") or entry.persons.get("editor") or []
    if not persons:
        org = entry.fields.get("organization") or entry.fields.get("institution") or entry.key
        return str(org)
    last = [" ".join(p.last_names) or " ".join(p.first_names) for p in persons]
    last = [name.replace("{", "").replace("}", "") for name in last]
    if len(last) == 1:
        return last[0]
    if len(last) == 2 and not any(p.is_others() if hasattr(p, "is_others") else
                                  str(p) == "others" for p in persons):
        return f"{last[0]} & {last[1]}"
    return f"{last[0]} et al."


class AuthorYearLabels(BaseLabelStyle):
    def format_labels(self, sorted_entries):
        entries = list(sorted_entries)
        base = [f"{_authors(e)} {e.fields.get('year', 'n.d.')}" for e in entries]
        counts, seen = Counter(base), Counter()
        for label in base:
            if counts[label] > 1:          # Kooi 1983a, Kooi 1983b
                seen[label] += 1
                yield label + "abcdefghijklmnopqrstuvwxyz"[seen[label] - 1]
            else:
                yield label


class AuthorYearSorting(BaseSortingStyle):
    """Alphabetical by the label's author part, then year and title."""

    def sorting_key(self, entry):
        return (_authors(entry).lower(), entry.fields.get("year", ""),
                entry.fields.get("title", "").lower())


class AuthorYearStyle(PlainStyle):
    default_label_style = "bowlib-authoryear"
    default_sorting_style = "bowlib-authoryear"


def _round() -> BracketStyle:
    return BracketStyle(left="(", right=")")


@dataclass
class RoundAuthorYear(AuthorYearReferenceStyle):
    """author_year with round brackets: (Hickman, 1937), Hickman (1937)."""

    bracket_parenthetical: BracketStyle = field(default_factory=_round)
    bracket_textual: BracketStyle = field(default_factory=_round)
    bracket_author: BracketStyle = field(default_factory=_round)
    bracket_label: BracketStyle = field(default_factory=_round)
    bracket_year: BracketStyle = field(default_factory=_round)


def setup(app):
    sphinxcontrib.bibtex.plugin.register_plugin(
        "sphinxcontrib.bibtex.style.referencing", "bowlib-authoryear", RoundAuthorYear)
    register_plugin("pybtex.style.labels", "bowlib-authoryear", AuthorYearLabels)
    register_plugin("pybtex.style.sorting", "bowlib-authoryear", AuthorYearSorting)
    register_plugin("pybtex.style.formatting", "bowlib-authoryear", AuthorYearStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
