"""The landing page's summary table (every number of the paper beside bowlib's)."""

import pytest

from bowlib import paper


@pytest.fixture(scope="module")
def rows():
    return paper.summary()


def test_summary_table(rows):
    assert len(rows) == 63
    for r in rows:
        assert set(r) == {"section", "quantity", "paper", "bowlib", "unit", "difference_pct",
                          "how", "chapter"}
        assert r["bowlib"] == r["bowlib"]           # no NaN
        if isinstance(r["paper"], float) and r["paper"]:
            assert r["difference_pct"] == pytest.approx(100 * (r["bowlib"] / r["paper"] - 1))
    within = [r for r in rows if r["difference_pct"] is not None]
    assert len(within) == 59
    assert sum(abs(r["difference_pct"]) <= 2 for r in within) == 32


def test_key_rows(rows):
    by = {(r["quantity"], r["how"]): r for r in rows}
    assert by[("Simple: arrow speed (385 gr)", "simple model")]["bowlib"] == pytest.approx(175.34, abs=0.01)
    assert by[("Kooi: efficiency", "detailed model")]["bowlib"] == pytest.approx(0.801, abs=0.001)
    assert by[("lossless KL at 10 gr/lb", "detailed model")]["bowlib"] == pytest.approx(183.47, abs=0.01)
    assert by[("hysteresis H for 164 ft/s (expert)", "detailed model, fitted")]["bowlib"] == \
        pytest.approx(0.203, abs=0.001)
    assert by[("mass of both limbs", "sections")]["bowlib"] == pytest.approx(0.3612, abs=1e-4)
