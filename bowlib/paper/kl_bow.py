"""The chapter "The KL bow": Klopsteg's KL bow's statics beside Kooi's numbers, their convergence
in the number of bars, and the draw offset that reconciles the two."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from .. import limb
from .. import units as u
from ..bow import Bow
from ..statics import DrawCurve, draw_curve
from .tables import mixed

__all__ = ["KOOI", "statics_vs_kooi", "statics_convergence", "extrapolated_statics",
           "kooi_draw_offset", "statics_table", "kooi_table", "sections_table", "strain_table",
           "convergence_table"]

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


# --- the chapter's tables (pandas DataFrames, units in the headers) -------------------------------

_KOOI_NAMES = {"draw_weight_lbf": "draw weight at 28 in [lbf]",
               "stored_energy_ftlb": "stored energy [ft-lb]"}


def statics_table(curve: DrawCurve) -> pd.DataFrame:
    """The exact statics' headline numbers, rounded as the chapter prints them."""
    return pd.DataFrame({"bowlib": mixed([
        round(curve.draw_weight / u.LBF, 2), round(curve.stored_energy / u.FTLB, 2),
        round(curve.string_rest_length / u.IN, 2), round(curve.brace_tension / u.LBF, 1),
        round(100 * curve.full_draw_strain, 2), round(curve.static_quality, 3)])},
        index=pd.Index([f"draw weight at {curve.bow.draw / u.IN:g} in [lbf]",
                        "stored energy, brace to full draw [ft-lb]",
                        "string length, tip to tip [in]", "brace tension [lbf]",
                        "largest strain at full draw [%]", "static quality q (Kooi) [–]"],
                       name="quantity"))


def kooi_table(bow: Bow) -> pd.DataFrame:
    """:func:`statics_vs_kooi` as a table: Kooi's number, bowlib's, the difference in %."""
    rows = statics_vs_kooi(bow)
    return pd.DataFrame({"Kooi 1983": [r["kooi"] for r in rows],
                         "bowlib": [round(r["bowlib"], 2) for r in rows],
                         "difference [%]": [round(r["difference_pct"], 2) for r in rows]},
                        index=pd.Index([_KOOI_NAMES[r["quantity"]] for r in rows],
                                       name="quantity"))


def sections_table(bow: Bow, fractions=(0.0, 0.5, 2 / 3, 1.0)) -> pd.DataFrame:
    """EI and ρA at the given fractions of the working limb."""
    s = np.asarray(fractions, float) * bow.limb_length
    return pd.DataFrame({"s [in]": np.round(s / u.IN, 2),
                         "EI [N m²]": np.round(limb.EI(bow, s), 2),
                         "ρA [kg/m]": np.round(limb.rhoA(bow, s), 4)})


def strain_table(curve: DrawCurve, fractions=(0.0, 0.25, 0.5, 0.65, 0.9)) -> pd.DataFrame:
    """The largest strain of the section at full draw at joints near the given fractions of the
    working limb."""
    strain = curve.chain.strain(curve.theta[-1])
    j = [int(round(f * (curve.chain.n - 1))) for f in fractions]
    return pd.DataFrame({"s [in]": np.round(curve.chain.s_joint[j] / u.IN, 2),
                         "strain at full draw [%]": np.round(100 * strain[j], 3)})


def convergence_table(rows: list[dict]) -> pd.DataFrame:
    """:func:`statics_convergence` as a table: values, relative errors against n → ∞ and the
    observed order of the draw weight's error."""
    return pd.DataFrame({
        "bars per limb n": [r["n"] for r in rows],
        "draw weight [lbf]": [round(r["draw_weight_lbf"], 4) for r in rows],
        "stored energy [ft-lb]": [round(r["stored_energy_ftlb"], 4) for r in rows],
        "error, weight [–]": [f"{r['rel_error_weight']:.1e}" for r in rows],
        "error, energy [–]": [f"{r['rel_error_energy']:.1e}" for r in rows],
        "order": mixed("—" if np.isnan(r["order_weight"]) else round(r["order_weight"], 2)
                       for r in rows),
    }).set_index("bars per limb n")
