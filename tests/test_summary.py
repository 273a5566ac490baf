"""The landing page's summary table (every published number beside bowlib's)."""

import json
from pathlib import Path

import nbformat
import pytest

from bowlib.paper.summary import SOURCES, summary, summary_counts, summary_table

BOOK = Path(__file__).resolve().parents[1] / "book"


@pytest.fixture(scope="module")
def rows():
    return summary()


def test_summary_table(rows):
    assert len(rows) == 65
    for r in rows:
        assert set(r) == {"section", "quantity", "published", "source", "bowlib", "unit",
                          "difference_pct", "how", "chapter"}
        assert r["source"] in SOURCES
        assert r["bowlib"] == r["bowlib"]           # no NaN
        if isinstance(r["published"], float) and r["published"]:
            assert r["difference_pct"] == pytest.approx(100 * (r["bowlib"] / r["published"] - 1))
    counts = summary_counts(rows)
    assert counts["comparable"] == 61
    assert counts["within"] == 32
    assert counts["further"] == 29
    assert counts["by_source"]["Marlow 1981"] == {"rows": 4, "comparable": 4, "within": 1}
    assert counts["by_source"]["Kooi 1983"] == {"rows": 6, "comparable": 6, "within": 1}
    assert sum(c["rows"] for c in counts["by_source"].values()) == 65


def test_sources_are_labelled(rows):
    """Marlow's example is Marlow's and Kooi's KL numbers are Kooi's, not the paper's."""
    by_source = {r["quantity"]: r["source"] for r in rows}
    for q in ("Marlow: efficiency, inextensible string",
              "Marlow: limb kinetic energy at exit (78 % case)",
              "Marlow: string kinetic energy at exit (78 % case)",
              "Marlow: potential energy at exit (78 % case)"):
        assert by_source[q] == "Marlow 1981"
    for q in ("Kooi: draw weight at 28 in", "Kooi: efficiency"):
        assert by_source[q] == "Kooi 1983"
    assert by_source["Simple: arrow speed (385 gr)"] == "Baugh 2011"


def test_key_rows(rows):
    by = {(r["quantity"], r["how"]): r for r in rows}
    assert by[("Simple: arrow speed (385 gr)", "simple model")]["bowlib"] == pytest.approx(175.34, abs=0.01)
    # Kooi's rows: the flexible string (the default) and Kooi's own straight string
    assert by[("Kooi: efficiency", "detailed model, flexible string")]["bowlib"] == \
        pytest.approx(0.812, abs=0.001)
    assert by[("Kooi: efficiency", "detailed model, straight string")]["bowlib"] == \
        pytest.approx(0.801, abs=0.001)
    assert by[("Kooi: arrow speed (385 gr)", "detailed model, flexible string")]["bowlib"] == \
        pytest.approx(179.72, abs=0.01)
    assert by[("Kooi: arrow speed (385 gr)", "detailed model, straight string")]["bowlib"] == \
        pytest.approx(178.53, abs=0.01)
    assert by[("lossless KL at 10 gr/lb", "detailed model")]["bowlib"] == pytest.approx(184.90, abs=0.01)
    assert by[("hysteresis H for 164 ft/s (expert)", "detailed model, fitted")]["bowlib"] == \
        pytest.approx(0.216, abs=0.001)
    assert by[("mass of both limbs", "sections")]["bowlib"] == pytest.approx(0.3612, abs=1e-4)


def test_table_as_data(rows):
    sections = list(dict.fromkeys(r["section"] for r in rows))
    assert len(sections) == 8
    tables = [summary_table(rows, s) for s in sections]
    assert sum(len(t) for t in tables) == 65
    kooi = summary_table(rows, "Comparison with Kooi")
    assert kooi.index.name == "quantity"
    assert list(kooi.columns) == ["unit", "published", "published by", "bowlib",
                                  "difference [%]", "bowlib's model"]
    first = kooi.iloc[0]
    assert (first["published"], first["published by"], first["bowlib"], first["difference [%]"]) \
        == (35.08, "Kooi 1983", 35.5, 1.2)
    assert kooi.iloc[2]["published"] == 172.65          # published numbers are not rounded
    marlow = summary_table(rows, "Previous work")
    assert list(marlow["published by"]) == ["Baugh 2011"] + 4 * ["Marlow 1981"]
    assert list(marlow["published"][1:]) == [0.92, 0.11, 0.09, 0.02]
    intro = summary_table(rows, "Introduction")
    assert list(intro["published"]) == [0.36, 16.0, "> 0.60", "> 160"]
    assert list(intro["difference [%]"][2:]) == ["—", "—"]
    assert "-0.0" not in kooi.to_string()
    with pytest.raises(ValueError, match="section"):
        summary_table(rows, "no such section")


def test_landing_page_names_the_cached_files_and_their_commands():
    """The landing page says which results are read from book/data/ and gives, for each, the
    command that rebuilt it (the one stored in the file) with --out to that file."""
    nb = nbformat.read(BOOK / "index.ipynb", as_version=4)
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    text = " ".join(text.replace("\\\n", " ").split())      # shell line continuations
    design = json.loads((BOOK / "data" / "design_checks.json").read_text())
    assert design["command"] in text
    trial = json.loads((BOOK / "data" / "blind_trial.json").read_text())["config"]["command"]
    assert f"{trial} --out book/data/blind_trial.json" in text
    atlas = json.loads((BOOK / "data" / "atlas.json").read_text())["command"]
    assert atlas.removeprefix("nice ") in text
    # every file in book/data/ is named on the landing page
    for path in (BOOK / "data").glob("*.json"):
        assert f"book/data/{path.name}" in text, path.name
    assert "shared/" not in text
