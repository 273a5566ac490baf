"""The chapter "The simple model": the appendix's matching of the paper's two-joint model to the
KL limb, its statics and shot beside the paper's (Baugh 2011) numbers, and how loosely the
step-response fit pins the dynamics down."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import root

from .. import limb
from .. import units as u
from ..bow import Bow
from ..models import simple
from ..statics import draw_curve
from .tables import mixed

__all__ = ["matching_table", "nonlinear_equilibrium", "nonlinear_check", "parameters_table", "statics_table",
           "shot_table", "energy_table", "window_table", "target_table", "elastic_table"]

_INLBF = u.LBF * u.IN
PAPER = simple.PAPER["simple"]          # the paper's simple-model row (Baugh 2011)


def matching_table(bow: Bow, fractions=(0.5, 0.7, 0.8, 0.9, 0.95, 1.0)) -> pd.DataFrame:
    """Step 3 of the appendix for several choices of L20: joint 1, the inner limb, the springs,
    and whether L21 agrees with its independent small-force limit (to 1e-5)."""
    rows = [simple.static_match(bow, f * bow.limb_length) for f in fractions]
    return pd.DataFrame({
        "L20/L1": list(fractions),
        "L20 [in]": [round(sm.L20 / u.IN, 2) for sm in rows],
        "L10 [in]": [round(sm.L10 / u.IN, 3) for sm in rows],
        "L21 [in]": [round(sm.L21 / u.IN, 3) for sm in rows],
        "L21/L20": [round(sm.L21 / sm.L20, 4) for sm in rows],
        "K1 [in-lbf/rad]": [round(sm.K1 / _INLBF) for sm in rows],
        "K2 [in-lbf/rad]": mixed("∞" if sm.L32 == 0 else round(sm.K2 / _INLBF) for sm in rows),
        "limit check": [bool(abs(sm.L21 / sm.L21_limit - 1) < 1e-5) for sm in rows],
    }).set_index("L20/L1")


def nonlinear_equilibrium(bow: Bow, params: simple.SimpleParams, force: float = 0.01 * u.LBF
                          ) -> dict:
    """The two-joint limb's nonlinear equilibrium under a small horizontal tip force ``force``
    [N] (moment balance in large rotations, no string, solved numerically) and the continuous
    limb's small deflection under it: the deflections of the tip and of joint 2 (the limb's
    point L20), per unit force [m/N]."""
    p, F = params.limb, force

    def balance(a):
        return [p.K1 * a[0] - p.K2 * (a[1] - a[0]) - F * p.L21 * math.cos(a[0]),
                p.K2 * (a[1] - a[0]) - F * p.L32 * math.cos(a[1])]

    a = root(balance, [0.0, 0.0], tol=1e-15).x
    pts = p.points(a[0], a[1])
    sd = limb.small_deflection(bow, F, n=8001)
    return {"model_tip": pts[3, 0] / F, "model_joint2": pts[2, 0] / F,
            "limb_tip": sd.compliance, "limb_L20": np.interp(params.static.L20, sd.s, sd.x) / F}


def nonlinear_check(bow: Bow, params: simple.SimpleParams, force: float = 0.01 * u.LBF
                    ) -> pd.DataFrame:
    """:func:`nonlinear_equilibrium` as a table [in/lbf]: the model beside the limb."""
    eq = nonlinear_equilibrium(bow, params, force)
    per = u.LBF / u.IN
    return pd.DataFrame({"simple model [in/lbf]": [round(eq["model_tip"] * per, 5),
                                                   round(eq["model_joint2"] * per, 5)],
                         "limb [in/lbf]": [round(eq["limb_tip"] * per, 5),
                                           round(eq["limb_L20"] * per, 5)]},
                        index=pd.Index(["tip deflection per force",
                                        "joint 2 (limb point L20) per force"], name="quantity"))


def parameters_table(params: simple.SimpleParams) -> pd.DataFrame:
    """The fitted parameters (the paper's Fig. 7) in archers' units."""
    tab = params.table()
    return pd.DataFrame({"value": mixed([
        round(tab["L10_in"], 2), round(tab["L20_in"], 2), round(tab["L21_in"], 2),
        round(tab["L32_in"], 2), round(tab["K1_inlbf_rad"]), round(tab["K2_inlbf_rad"]),
        round(tab["M2_gr"]), round(tab["M2_over_limb_mass"], 3)])},
        index=pd.Index(["L10, joint 1 from the end of the handle [in]", "L20, joint 2 [in]",
                        "L21, inner limb [in]", "L32, outer limb [in]", "K1 [in-lbf/rad]",
                        "K2 [in-lbf/rad]", "M2 [gr]", "M2 / mass of one limb [–]"],
                       name="simple model"))


def statics_table(bow: Bow, params: simple.SimpleParams) -> pd.DataFrame:
    """Draw weight and stored energy of the simple model beside the paper's simple model and
    the exact statics."""
    sc = simple.static_curve(bow, params)
    ex = draw_curve(bow)
    ours = [sc.draw_weight / u.LBF, sc.stored_energy / u.FTLB]
    exact = [ex.draw_weight / u.LBF, ex.stored_energy / u.FTLB]
    paper = [PAPER["draw_weight_lbf"], PAPER["stored_energy_ftlb"]]
    return pd.DataFrame({
        "simple model": [round(v, 2) for v in ours],
        "paper (Baugh 2011)": paper,
        "vs paper [%]": [round(100 * (a / b - 1), 1) + 0.0 for a, b in zip(ours, paper)],
        "exact statics": [round(v, 2) for v in exact],
        "vs exact [%]": [round(100 * (a / b - 1), 1) + 0.0 for a, b in zip(ours, exact)],
    }, index=pd.Index([f"draw weight at {bow.draw / u.IN:g} in [lbf]", "stored energy [ft-lb]"],
                      name="quantity"))


def shot_table(shot) -> pd.DataFrame:
    """Arrow speed and efficiency beside the paper's simple model."""
    ours = [shot.arrow_speed / u.FPS, shot.efficiency]
    paper = [PAPER["arrow_speed_fps"], PAPER["efficiency"]]
    return pd.DataFrame({
        "simple model": mixed([round(ours[0], 1), round(ours[1], 3)]),
        "paper (Baugh 2011)": mixed(paper),
        "difference [%]": [round(100 * (a / b - 1), 1) + 0.0 for a, b in zip(ours, paper)],
    }, index=pd.Index([f"arrow speed, {shot.arrow_mass / u.GR:.0f} gr [ft/s]",
                       "efficiency [–]"], name="quantity"))


def energy_table(shot) -> pd.DataFrame:
    """Where the stored energy is at arrow exit, as fractions."""
    return pd.DataFrame({"fraction of the stored energy": [
        round(v / shot.stored_energy, 3) + 0.0 for v in shot.energy_balance.values()]},
        index=pd.Index([k.replace("_", " ") for k in shot.energy_balance], name="at arrow exit"))


def window_table(sens: simple.WindowSensitivity) -> pd.DataFrame:
    """The fit window's effect on the fitted L20 and M2 and on the shot."""
    return pd.DataFrame({
        "window [periods]": list(sens.periods),
        "L20/L1": np.round(sens.L20_fraction, 3),
        "M2 [gr]": np.round(sens.M2 / u.GR).astype(int),
        "rms misfit": np.round(sens.rms, 3),
        "speed [ft/s]": np.round(sens.speed / u.FPS, 1),
        "efficiency [–]": np.round(sens.efficiency, 3),
    }).set_index("window [periods]")


def target_table(bow: Bow, params: simple.SimpleParams, shot, n_chain: int = 48) -> pd.DataFrame:
    """The simple model fitted to the paper's six-joint chain beside one fitted to a finer
    chain."""
    fine = simple.match(bow, n_chain=n_chain)
    fshot = simple.shoot(bow, params=fine)
    L1 = bow.limb_length
    pairs = [(params, shot), (fine, fshot)]
    return pd.DataFrame({
        "fitted to": [f"{p.n_chain}-joint chain" for p, _ in pairs],
        "L20/L1": [round(p.static.L20 / L1, 3) for p, _ in pairs],
        "M2 [gr]": [round(p.M2 / u.GR) for p, _ in pairs],
        "speed [ft/s]": [round(s.arrow_speed / u.FPS, 1) for _, s in pairs],
        "efficiency [–]": [round(s.efficiency, 3) for _, s in pairs],
    }).set_index("fitted to")


def elastic_table(bow: Bow, params: simple.SimpleParams, EA_lbf=(1e5, 3e4, 1e4)) -> pd.DataFrame:
    """The simple model with an elastic string of several stiffnesses."""
    shots = [simple.shoot(bow, params=params, EA=ea * u.LBF) for ea in EA_lbf]
    return pd.DataFrame({
        "string EA [lbf]": [round(ea) for ea in EA_lbf],
        "draw weight [lbf]": [round(s.draw_weight / u.LBF, 2) for s in shots],
        "speed [ft/s]": [round(s.arrow_speed / u.FPS, 1) for s in shots],
        "efficiency [–]": [round(s.efficiency, 3) for s in shots],
    }).set_index("string EA [lbf]")
