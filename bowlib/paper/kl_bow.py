"""The chapter "The KL bow": Klopsteg's KL bow's statics beside Kooi's numbers, their convergence
in the number of bars, and the draw offset that reconciles the two."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from .. import units as u
from ..bow import Bow
from ..statics import draw_curve

__all__ = ["KOOI", "statics_vs_kooi", "statics_convergence", "extrapolated_statics",
           "kooi_draw_offset"]

# Kooi's numbers for the KL bow, as the paper quotes them.
KOOI = {"draw_weight_lbf": 35.08, "stored_energy_ftlb": 33.31, "arrow_speed_fps": 172.65,
        "efficiency": 0.765}


def statics_vs_kooi(bow: Bow) -> list[dict]:
    """Draw weight and stored energy of the exact statics beside Kooi's."""
    curve = draw_curve(bow)
    ours = {"draw_weight_lbf": curve.draw_weight / u.LBF,
            "stored_energy_ftlb": curve.stored_energy / u.FTLB}
    return [{"quantity": key, "kooi": KOOI[key], "bowlib": val,
             "difference_pct": 100.0 * (val / KOOI[key] - 1.0)} for key, val in ours.items()]


def extrapolated_statics(bow: Bow, n: int = 384, points: int = 9) -> tuple[float, float]:
    """Draw weight [N] and stored energy [J] extrapolated to n → ∞ (Richardson, from n/2 and n
    bars, using the O(n⁻²) error of the chain)."""
    a, b = draw_curve(bow, n=n // 2, points=points), draw_curve(bow, n=n, points=points)
    return ((4 * b.draw_weight - a.draw_weight) / 3, (4 * b.stored_energy - a.stored_energy) / 3)


def statics_convergence(bow: Bow, ns=(6, 12, 24, 48, 96, 192), ref_n: int = 384,
                        points: int = 9) -> list[dict]:
    """Draw weight and stored energy against the number of bars per limb, their error against
    the n → ∞ extrapolation, and the observed order log2(e(n/2)/e(n))."""
    ref_weight, ref_energy = extrapolated_statics(bow, ref_n, points)
    rows, prev = [], None
    for n in ns:
        c = draw_curve(bow, n=n, points=points)
        err_f = abs(c.draw_weight / ref_weight - 1.0)
        err_e = abs(c.stored_energy / ref_energy - 1.0)
        row = {"n": n, "draw_weight_lbf": c.draw_weight / u.LBF,
               "stored_energy_ftlb": c.stored_energy / u.FTLB,
               "rel_error_weight": err_f, "rel_error_energy": err_e,
               "order_weight": np.nan, "order_energy": np.nan}
        if prev is not None and prev["n"] * 2 == n:
            row["order_weight"] = float(np.log2(prev["rel_error_weight"] / err_f))
            row["order_energy"] = float(np.log2(prev["rel_error_energy"] / err_e))
        rows.append(row)
        prev = row
    return rows


def kooi_draw_offset(bow: Bow) -> dict:
    """The shift of the point the draw is measured from that makes our draw weight Kooi's, and
    the stored energy it then gives (a test of one explanation of the residual)."""
    def weight(d_in):
        return draw_curve(bow.replace(draw=bow.draw - d_in * u.IN), points=9).draw_weight / u.LBF

    d = brentq(lambda d: weight(d) - KOOI["draw_weight_lbf"], -1.0, 1.0, xtol=1e-6)
    c = draw_curve(bow.replace(draw=bow.draw - d * u.IN))
    # the alternative: a lower modulus (draw weight and energy both scale with E)
    base = draw_curve(bow)
    factor = KOOI["draw_weight_lbf"] * u.LBF / base.draw_weight
    kooi_e = KOOI["stored_energy_ftlb"]
    return {"offset_in": d, "draw_weight_lbf": c.draw_weight / u.LBF,
            "stored_energy_ftlb": c.stored_energy / u.FTLB,
            "energy_difference_pct": 100.0 * (c.stored_energy / u.FTLB / kooi_e - 1),
            "modulus_factor": factor,
            "modulus_energy_difference_pct":
                100.0 * (factor * base.stored_energy / u.FTLB / kooi_e - 1)}
