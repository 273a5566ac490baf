"""The chapter "Kooi vs the simple model": the paper's "Kooi vs Simple" row of the KL bow as a
table — Kooi's detailed model (as the paper quotes it), the paper's simple model and bowlib's,
with bowlib's difference from the paper's.  The numbers are :func:`bowlib.models.simple.
kooi_comparison`'s; ``tests/test_simple.py`` asserts them.
"""

from __future__ import annotations

from ..models.simple import PAPER, KooiComparison

__all__ = ["ROWS", "table"]

# key, row label (units in it), decimals shown
ROWS = (("draw_weight_lbf", "draw weight at 28 in [lbf]", 2),
        ("stored_energy_ftlb", "stored energy [ft-lb]", 2),
        ("arrow_speed_fps", "arrow speed [ft/s]", 1),
        ("efficiency", "efficiency [-]", 3),
        ("speed_10gpp_fps", "speed, 10 gr/lbf arrow [ft/s]", 1))


def table(cmp: KooiComparison):
    """The "Kooi vs Simple" table: a row per quantity; columns Kooi 1983 (as quoted by the
    paper; he gives no 10 gr/lbf speed), the paper's simple model, bowlib's simple model and
    bowlib's difference from the paper's [%], rounded as the paper prints them."""
    import pandas as pd
    # object columns: each value keeps its own rounding (a column mixes lbf, ft/s and ratios)
    col = lambda values: pd.Series(values, dtype=object, index=index)
    index = pd.Index([label for _, label, _ in ROWS], name="KL bow")
    return pd.DataFrame(
        {"Kooi 1983": col([PAPER["kooi"].get(k, "") for k, _, _ in ROWS]),
         "simple, paper (Baugh 2011)": col([cmp.paper[k] for k, _, _ in ROWS]),
         "simple, bowlib": col([round(float(cmp.ours[k]), d) for k, _, d in ROWS]),
         "bowlib vs paper [%]": [round(100.0 * cmp.difference[k], 2) for k, _, _ in ROWS]},
        index=index)
