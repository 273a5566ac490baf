"""The chapter "Design studies": (a) bow length, (b) limb width (hickory), (c) tip width and
tiller, (d) modern materials, each with the detailed and the simple model beside the paper's
values (the ``PAPER_*`` tables, labelled as the paper's).

The heavy checks (convergence in the number of bars, the independent mass–spring solver, the
simple model's fit window) are cached in ``book/data/design_checks.json`` by
``python -m bowlib.paper.design_studies --out book/data/design_checks.json``
(:func:`design_checks`); a test runs a small version.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.optimize import brentq

from .. import units as u
from ..bow import Bow, preset, with_thickness_scale
from ..limb import limb_mass
from ..models import detailed as d
from ..models import simple
from ..shot import Shot
from ..statics import draw_curve, scale_to_draw_weight
from .designs import WOODS, Wood, riser_thickness, trapezoid
from .experiment import PAPER_EXPERIMENT, _pct, fit_friction, limb_strain

__all__ = [
    "PAPER_LENGTHS", "PAPER_WIDTHS", "PAPER_TIPS", "PAPER_MODERN", "COMPOSITES",
    "simple_thickness", "study_lengths", "lengths_energy_check", "study_widths",
    "hickory_reproduction", "study_tips", "tip_floor_sensitivity", "MODERN_DESIGN",
    "MODERN_VARIANTS", "modern_design", "study_modern", "CHECK_DESIGNS", "design_checks",
    "DESIGN_CHECKS_FILE", "DESIGN_CHECKS_COMMAND", "load_design_checks", "plot_study_speeds",
    "lengths_tables", "widths_tables", "tips_tables", "modern_tables", "checks_tables",
]

N = d.DEFAULT_N       # bars per limb of every detailed shot here

# --- the paper's numbers -------------------------------------------------------------------------

# Study (a): yew, 40 lb at 28 in, trapezoidal width, 0.5 in tips, circular-arc tiller, 8 in
# riser, 400 gr arrows.
PAPER_LENGTHS = (
    {"length_in": 72.0, "riser_width_in": 1.5, "thickness_in": 0.635, "riser_in": 8.0,
     "strain": 0.0085, "stored_energy_ftlb": 35.9, "speed_fps": 178.5},
    {"length_in": 60.0, "riser_width_in": 2.5, "thickness_in": 0.418, "riser_in": 8.0,
     "strain": 0.0088, "stored_energy_ftlb": 36.1, "speed_fps": 178.3},
    {"length_in": 54.0, "riser_width_in": 3.0, "thickness_in": 0.335, "riser_in": 8.0,
     "strain": 0.0093, "stored_energy_ftlb": 34.1, "speed_fps": 175.6},
)

# Study (b): hickory, 0.5 in tips, circular-arc tiller, 40 lb at 28 in, 200 gr string, 400 gr
# arrows (length, riser, brace not given).
PAPER_WIDTHS = (
    {"riser_width_in": 1.5, "thickness_in": 0.503, "speed_fps": 181.0, "relative_strain": 1.0},
    {"riser_width_in": 2.0, "thickness_in": 0.457, "speed_fps": 178.3, "relative_strain": 0.909},
    {"riser_width_in": 2.5, "thickness_in": 0.416, "speed_fps": 176.4, "relative_strain": 0.827},
)

# Study (c): KL-like bows, 1.5 in at the riser, 40 lb at 28 in, 400 gr arrow, 105 gr string.
PAPER_TIPS = (
    {"tip_width_in": 0.25, "speed_circular_fps": 181.6, "speed_constant_fps": 184.3},
    {"tip_width_in": 0.50, "speed_circular_fps": 178.6, "speed_constant_fps": 173.6},
    {"tip_width_in": 0.75, "speed_circular_fps": 179.6, "speed_constant_fps": 164.3},
)

# Study (d): bows of modern materials (mechanical release; the glass bow 185 ft/s with fingers).
PAPER_MODERN = (
    {"material": "glass/epoxy", "draw_weight_lbf": 50.5, "arrow_gr": 457.0, "speed_fps": 190.0,
     "finger_speed_fps": 185.0, "reflex_in": (1.0, 2.0)},
    {"material": "carbon/epoxy", "draw_weight_lbf": 53.0, "arrow_gr": 540.0, "speed_fps": 192.2},
)

# Limb materials of study (d), unidirectional fibres along the limb.
COMPOSITES = {
    "glass/epoxy": Wood(
        "glass/epoxy", 38.6e9, 0.45 * 2540.0 + 0.55 * 1300.0,
        "Scotchply 1002 unidirectional E-glass/epoxy, fibre volume 0.45: E = 38.6 GPa "
        "(Tsai & Hahn, Introduction to Composite Materials, 1980); density by the rule of "
        "mixtures, 0.45 × 2540 kg/m³ (E-glass fibre; Hyer 1998, Gibson 1994) + 0.55 × "
        "1300 kg/m³ (cured epoxy; Budinski & Budinski 1999) = 1858 kg/m³"),
    "carbon/epoxy": Wood(
        "carbon/epoxy", 181e9, 1600.0,
        "unidirectional carbon/epoxy, 70 % fibres (T300/5208 class): E = 181 GPa along the "
        "fibres, density 1600 kg/m³ (SubsTech, 'Epoxy matrix composite reinforced by 70 % "
        "carbon fibers'; the same E as Tsai & Hahn's T300/5208)"),
}


# --- design studies: shared -----------------------------------------------------------------------

def simple_thickness(bow: Bow, simple_weight: float, weight: float) -> float:
    """The riser thickness [m] with which the simple model draws ``weight`` [N], given that it
    draws ``simple_weight`` [N] with ``bow``'s thickness.  Exact: the simple model's stiffness
    (K1, K2) is proportional to EI, so to t³ for a uniform thickness scaling, and its geometry
    does not change."""
    return riser_thickness(bow) * (weight / simple_weight) ** (1.0 / 3.0)


def _shoot_both(bows: Sequence[Bow], n: int = N):
    """Detailed shots (one batch) and simple-model shots of ``bows`` with their own arrows."""
    det = d.shoot_many(list(bows), None, n=n, record=False)
    sim = [simple.shoot(b, samples=3) for b in bows]
    return det, sim


def _parts(shot: Shot) -> dict:
    A = shot.stored_energy
    return {k: v / A for k, v in shot.energy_balance.items()}


# --- (a) lengths ----------------------------------------------------------------------------------

def _length_bow(row: dict, **kw) -> Bow:
    return trapezoid(row["length_in"], row["riser_width_in"], 0.5, "yew", 40.0,
                     handle_in=row["riser_in"], **kw)


def study_lengths(n: int = N) -> list[dict]:
    """Study (a): 72 / 60 / 54 in yew bows, both models, beside the paper's table."""
    bows = [_length_bow(p) for p in PAPER_LENGTHS]
    det, sim = _shoot_both(bows, n)
    rows = []
    for p, b, sd, ss in zip(PAPER_LENGTHS, bows, det, sim):
        c = draw_curve(b)
        t_s = simple_thickness(b, ss.draw_weight, 40.0 * u.LBF)
        e_s40 = ss.stored_energy * 40.0 * u.LBF / ss.draw_weight
        # the paper's procedure: the thickness for which the simple model draws 40 lb
        b40 = with_thickness_scale(b, t_s / riser_thickness(b))
        s40 = simple.shoot(b40, samples=3)
        row = {"length_in": p["length_in"], "riser_width_in": p["riser_width_in"],
               "riser_in": b.handle / u.IN, "brace_in": b.brace / u.IN,
               "string_gr": b.string.mass / u.GR, "arrow_gr": b.arrow.mass / u.GR,
               "thickness_in": riser_thickness(b) / u.IN,
               "thickness_simple_in": t_s / u.IN,
               "strain": c.full_draw_strain, "stored_energy_ftlb": c.stored_energy / u.FTLB,
               "stored_energy_simple_ftlb": ss.stored_energy / u.FTLB,
               "stored_energy_simple40_ftlb": e_s40 / u.FTLB,
               "simple_draw_weight_lbf": ss.draw_weight / u.LBF,
               "energy_per_lbf": c.stored_energy / u.FTLB / (c.draw_weight / u.LBF),
               "speed_detailed_fps": sd.arrow_speed / u.FPS,
               "speed_simple_fps": ss.arrow_speed / u.FPS,
               "speed_simple40_fps": s40.arrow_speed / u.FPS,
               "simple40_draw_weight_lbf": s40.draw_weight / u.LBF,
               "efficiency_detailed": sd.efficiency, "efficiency_simple": ss.efficiency,
               "limb_mass_gr": limb_mass(b) / u.GR}
        for key in ("thickness_in", "strain", "stored_energy_ftlb"):
            row["paper_" + key] = p[key]
        row["paper_speed_fps"] = p["speed_fps"]
        row["paper_energy_per_lbf"] = p["stored_energy_ftlb"] / 40.0
        row["diff_thickness_pct"] = _pct(row["thickness_in"], p["thickness_in"])
        row["diff_thickness_simple_pct"] = _pct(row["thickness_simple_in"], p["thickness_in"])
        row["diff_strain_pct"] = _pct(row["strain"], p["strain"])
        row["diff_energy_pct"] = _pct(row["stored_energy_ftlb"], p["stored_energy_ftlb"])
        row["diff_energy_simple40_pct"] = _pct(row["stored_energy_simple40_ftlb"],
                                               p["stored_energy_ftlb"])
        row["diff_speed_detailed_pct"] = _pct(row["speed_detailed_fps"], p["speed_fps"])
        row["diff_speed_simple_pct"] = _pct(row["speed_simple_fps"], p["speed_fps"])
        row["diff_speed_simple40_pct"] = _pct(row["speed_simple40_fps"], p["speed_fps"])
        rows.append(row)
    return rows


def lengths_energy_check(row: dict | None = None) -> dict:
    """What would give the paper's stored energy of its 72 in row: the brace height with which
    the simple model, scaled to 40 lb as the paper's, stores the paper's 35.9 ft-lb, and the
    arrow speeds (both models) of the bow with that brace; and the string mass with which the
    simple model shoots the paper's 178.5 ft/s at the assumed 6 in brace."""
    p = PAPER_LENGTHS[0] if row is None else row

    def simple40(brace_in):
        b = _length_bow(p, brace_in=brace_in)
        prm = simple.parameters(b)
        w = simple.static_curve(b, prm, points=3)
        return b, prm, w.stored_energy * 40.0 * u.LBF / w.draw_weight

    target = p["stored_energy_ftlb"] * u.FTLB
    brace = brentq(lambda x: simple40(x)[2] - target, 6.0, 10.0, xtol=1e-4)
    b, prm, _ = simple40(brace)
    sd = d.shoot(b, n=N)
    ss = simple.shoot(b, params=prm, samples=3)
    base = _length_bow(p)
    prm0 = simple.parameters(base)

    def speed_with_string(m_gr):
        bb = base.replace(string=dict(mass=m_gr * u.GR))
        return simple.shoot(bb, params=prm0, samples=3).arrow_speed / u.FPS - p["speed_fps"]

    m_string = brentq(speed_with_string, 0.0, 600.0, xtol=1e-3)
    det_string = d.shoot(base.replace(string=dict(mass=m_string * u.GR)), n=N)
    return {"brace_in": brace, "speed_detailed_fps": sd.arrow_speed / u.FPS,
            "speed_simple_fps": ss.arrow_speed / u.FPS,
            "string_gr": m_string, "speed_detailed_string_fps": det_string.arrow_speed / u.FPS,
            "paper_speed_fps": p["speed_fps"], "paper_stored_energy_ftlb": target / u.FTLB}


# --- (b) widths -----------------------------------------------------------------------------------

WIDTHS_LENGTH_IN = 72.0     # not given by the paper: the KL's length (the assumption)


def _width_bow(w: float, length_in: float = WIDTHS_LENGTH_IN, wood: Wood | str = "hickory"
               ) -> Bow:
    return trapezoid(length_in, w, 0.5, wood, 40.0, string_gr=200.0)


def study_widths(length_in: float = WIDTHS_LENGTH_IN, wood: Wood | str = "hickory",
                 n: int = N) -> list[dict]:
    """Study (b): hickory bows 1.5 / 2.0 / 2.5 in wide at the riser, both models."""
    bows = [_width_bow(p["riser_width_in"], length_in, wood) for p in PAPER_WIDTHS]
    det, sim = _shoot_both(bows, n)
    strains = [limb_strain(b) for b in bows]
    rows = []
    for p, b, sd, ss, st in zip(PAPER_WIDTHS, bows, det, sim, strains):
        row = {"riser_width_in": p["riser_width_in"], "length_in": b.length / u.IN,
               "E_psi": b.material.E / u.PSI, "thickness_in": riser_thickness(b) / u.IN,
               "thickness_simple_in": simple_thickness(b, ss.draw_weight, 40 * u.LBF) / u.IN,
               "strain": st.maximum, "riser_strain": st.at_riser, "s_max": st.s_max,
               "speed_detailed_fps": sd.arrow_speed / u.FPS,
               "speed_simple_fps": ss.arrow_speed / u.FPS,
               "stored_energy_ftlb": sd.stored_energy / u.FTLB,
               "paper_thickness_in": p["thickness_in"], "paper_speed_fps": p["speed_fps"],
               "paper_relative_strain": p["relative_strain"]}
        rows.append(row)
    for row in rows:
        row["relative_strain"] = row["strain"] / rows[0]["strain"]
        row["relative_riser_strain"] = row["riser_strain"] / rows[0]["riser_strain"]
        row["relative_thickness"] = row["thickness_in"] / rows[0]["thickness_in"]
        row["diff_thickness_pct"] = _pct(row["thickness_in"], row["paper_thickness_in"])
        row["diff_speed_detailed_pct"] = _pct(row["speed_detailed_fps"], row["paper_speed_fps"])
        row["diff_speed_simple_pct"] = _pct(row["speed_simple_fps"], row["paper_speed_fps"])
        row["diff_relative_strain_pct"] = _pct(row["relative_strain"],
                                               row["paper_relative_strain"])
    return rows


def hickory_reproduction(thickness_in: float = PAPER_WIDTHS[0]["thickness_in"]) -> dict:
    """What reproduces the paper's 0.503 in at 1.5 in wide: the modulus E [psi] at 72 in, or the
    bow length [in] with the USDA E (exact statics at 40 lb; everything else as assumed)."""
    h = WOODS["hickory"]

    def t_E(E_psi):
        wood = Wood("hickory", E_psi * u.PSI, h.density, "fitted")
        return riser_thickness(_width_bow(1.5, WIDTHS_LENGTH_IN, wood)) / u.IN - thickness_in

    def t_L(L_in):
        return riser_thickness(_width_bow(1.5, L_in, h)) / u.IN - thickness_in

    E = brentq(t_E, 1.5e6, 5e6, xtol=10.0)
    L = brentq(t_L, 50.0, 72.0, xtol=1e-4)
    return {"E_psi": E, "E_ratio": E * u.PSI / h.E, "length_in": L,
            "wood_E": Wood("hickory (E fitted)", E * u.PSI, h.density,
                           "E that reproduces the paper's 0.503 in at 72 in")}


# --- (c) tips -------------------------------------------------------------------------------------

TILLERS = ("circular-arc", "constant")


def _tip_bow(tip: float, tiller: str, **kw) -> Bow:
    return trapezoid(72.0, 1.5, tip, "yew", 40.0, tiller=tiller, string_gr=105.0,
                     arrow_gr=400.0, **kw)


def study_tips(n: int = N) -> list[dict]:
    """Study (c): tips 0.25 / 0.50 / 0.75 in, circular-arc tiller and constant thickness."""
    cases = [(p, t) for p in PAPER_TIPS for t in TILLERS]
    bows = [_tip_bow(p["tip_width_in"], t) for p, t in cases]
    det, sim = _shoot_both(bows, n)
    rows = []
    for (p, t), b, sd, ss in zip(cases, bows, det, sim):
        paper = p["speed_circular_fps" if t == "circular-arc" else "speed_constant_fps"]
        c = draw_curve(b)
        pd_, ps_ = _parts(sd), _parts(ss)
        prm = simple.parameters(b)
        rows.append({
            "tip_width_in": p["tip_width_in"], "tiller": t,
            "thickness_in": riser_thickness(b) / u.IN,
            "tip_thickness_in": float(b.limb.thickness_at(1.0)) / u.IN,
            "strain": c.full_draw_strain, "stored_energy_ftlb": c.stored_energy / u.FTLB,
            "limb_mass_gr": limb_mass(b) / u.GR,
            "outer_mass_gr": _outer_mass(b) / u.GR,
            "M2_gr": prm.M2 / u.GR, "L20_fraction": prm.static.L20 / prm.static.L1,
            "speed_detailed_fps": sd.arrow_speed / u.FPS,
            "speed_simple_fps": ss.arrow_speed / u.FPS,
            "efficiency_detailed": sd.efficiency, "efficiency_simple": ss.efficiency,
            "limb_kinetic_detailed": pd_["limb_kinetic"], "limb_kinetic_simple":
                ps_["limb_kinetic"],
            "potential_detailed": pd_["potential"], "potential_simple": ps_["potential"],
            "paper_speed_fps": paper,
            "diff_speed_detailed_pct": _pct(sd.arrow_speed / u.FPS, paper),
            "diff_speed_simple_pct": _pct(ss.arrow_speed / u.FPS, paper)})
    return rows


def _outer_mass(bow: Bow, frac: float = 1.0 / 3.0, n: int = 2001) -> float:
    """Mass of the outer ``frac`` of one working limb [kg]."""
    from ..limb import rhoA
    L = bow.limb_length
    s = np.linspace((1.0 - frac) * L, L, n)
    return float(np.trapezoid(rhoA(bow, s), s))


def tip_floor_sensitivity(fractions=(0.1, 0.25, 0.4), tips=(0.25, 0.75), n: int = N
                          ) -> list[dict]:
    """Circular-arc bows of study (c) with the thickness floor at the tip
    (:data:`bowlib.paper.designs.TIP_THICKNESS_FRACTION` of the riser thickness) changed."""
    cases = [(t, f) for t in tips for f in fractions]
    bows = [_tip_bow(t, "circular-arc", tip_thickness_fraction=f) for t, f in cases]
    det = d.shoot_many(bows, None, n=n, record=False)
    return [{"tip_width_in": t, "fraction": f, "tip_thickness_in": f * riser_thickness(b) / u.IN,
             "speed_detailed_fps": s.arrow_speed / u.FPS}
            for (t, f), b, s in zip(cases, bows, det)]


# --- (d) modern materials -------------------------------------------------------------------------

# The design assumed for both composite bows (the paper gives only weight, arrow, speed and, for
# the glass bow, 1-2 in of reflex): a straight-limbed 64 in bow with a 16 in rigid riser (a modern
# riser), limbs 1.25 in wide at the riser tapering to 0.5 in tips, circular-arc tiller, and the
# conventions of the paper's other studies: 6 in brace, 28 in draw, 105 gr string.
MODERN_DESIGN = {"length_in": 64.0, "handle_in": 16.0, "riser_width_in": 1.25,
                 "tip_width_in": 0.5, "brace_in": 6.0, "string_gr": 105.0, "reflex_in": 1.5}

MODERN_VARIANTS = (
    ("assumed design", {}),
    ("reflex 1 in", {"reflex_in": 1.0}),
    ("reflex 2 in", {"reflex_in": 2.0}),
    ("no reflex", {"reflex_in": 0.0}),
    ("brace 7.5 in", {"brace_in": 7.5}),
    ("8 in riser, 68 in long", {"handle_in": 8.0, "length_in": 68.0}),
    ("string 70 gr", {"string_gr": 70.0}),
)


def modern_design(material: str, draw_weight_lbf: float, arrow_gr: float, **changes) -> Bow:
    """A composite bow of study (d): :data:`MODERN_DESIGN` with ``changes``, reflexed by
    ``reflex_in`` (the unstrung limb a circular arc toward the back), scaled to the draw weight."""
    if material not in COMPOSITES:
        raise ValueError(f"material: one of {', '.join(COMPOSITES)}, got {material!r}")
    unknown = set(changes) - set(MODERN_DESIGN)
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]}: unknown design parameter; parameters: "
                         f"{', '.join(MODERN_DESIGN)}")
    p = dict(MODERN_DESIGN, **changes)
    bow = trapezoid(p["length_in"], p["riser_width_in"], p["tip_width_in"], COMPOSITES[material],
                    draw_weight_lbf, handle_in=p["handle_in"], brace_in=p["brace_in"],
                    string_gr=p["string_gr"], arrow_gr=arrow_gr,
                    name=f"{material} {p['length_in']:g} in")
    if p["reflex_in"]:
        bow = scale_to_draw_weight(bow.replace(limb=dict(set=-p["reflex_in"] * u.IN)),
                                   draw_weight_lbf * u.LBF)
    return bow


def study_modern(wood_hysteresis: float | None = None, variants=MODERN_VARIANTS,
                 n: int = N) -> list[dict]:
    """Study (d): for each composite bow and design variant, the lossless speed of both models
    (the simple model only without reflex: it assumes straight unstrung limbs), the friction H
    that would match the measured speed (or that none can), and the speed with the wood bow's H
    (``wood_hysteresis``; default the expert bow's fitted H, :func:`experiment`) and with 1 %
    (a loss far below any wood bow's)."""
    if wood_hysteresis is None:
        kl = preset("kl")
        m10 = 10.0 * draw_curve(kl, n=n, points=d.CURVE_POINTS).draw_weight / u.LBF * u.GR
        wood_hysteresis = fit_friction(kl, PAPER_EXPERIMENT["expert_fps"] * u.FPS,
                                       arrow_mass=m10, n=n).value
    rows = []
    for p in PAPER_MODERN:
        for label, ch in variants:
            b = modern_design(p["material"], p["draw_weight_lbf"], p["arrow_gr"], **ch)
            c = draw_curve(b)
            fit = fit_friction(b, p["speed_fps"] * u.FPS, "hysteresis", n=n)
            lossy = d.shoot_many([b.replace(material=dict(hysteresis=h))
                                  for h in (wood_hysteresis, 0.01)], None, n=n, record=False)
            ss = None
            if b.limb.set == 0.0:
                ss = simple.shoot(b, samples=3)
            rows.append({
                "material": p["material"], "variant": label,
                "length_in": b.length / u.IN, "riser_in": b.handle / u.IN,
                "brace_in": b.brace / u.IN, "reflex_in": -b.limb.set / u.IN,
                "string_gr": b.string.mass / u.GR, "arrow_gr": b.arrow.mass / u.GR,
                "draw_weight_lbf": p["draw_weight_lbf"],
                "thickness_in": riser_thickness(b) / u.IN, "strain": c.full_draw_strain,
                "stored_energy_ftlb": c.stored_energy / u.FTLB,
                "limb_mass_gr": limb_mass(b) / u.GR,
                "speed_lossless_fps": fit.lossless.arrow_speed / u.FPS,
                "efficiency_lossless": fit.lossless.efficiency,
                "speed_simple_fps": math.nan if ss is None else ss.arrow_speed / u.FPS,
                "paper_speed_fps": p["speed_fps"],
                "diff_lossless_pct": _pct(fit.lossless.arrow_speed / u.FPS, p["speed_fps"]),
                # the stored energy the measured speed needs at the model's lossless efficiency
                "energy_needed_ftlb": 0.5 * b.arrow.mass * (p["speed_fps"] * u.FPS) ** 2
                / fit.lossless.efficiency / u.FTLB,
                "hysteresis_needed": fit.value, "reachable": fit.reachable,
                "wood_hysteresis": wood_hysteresis,
                "speed_wood_friction_fps": lossy[0].arrow_speed / u.FPS,
                "speed_h1pct_fps": lossy[1].arrow_speed / u.FPS})
    return rows


def plot_study_speeds(rows: Sequence[dict], x: str, ax=None, label_of=None, xlabel=None):
    """Arrow speed of both models and the paper's against ``x`` (a row key).  Rows may differ
    in a ``tiller`` key (one line each).  Returns the axes."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    groups = {}
    for r in rows:
        groups.setdefault(r.get("tiller", ""), []).append(r)
    for k, (g, rs) in enumerate(groups.items()):
        xs = [r[x] for r in rs]
        tag = f" ({g})" if g else ""
        ax.plot(xs, [r["speed_detailed_fps"] for r in rs], "o-", color=f"C{k}",
                label="detailed" + tag)
        ax.plot(xs, [r["speed_simple_fps"] for r in rs], "s--", color=f"C{k}", mfc="white",
                label="simple" + tag)
        ax.plot(xs, [r["paper_speed_fps"] for r in rs], "x:", color=f"C{k}", ms=9,
                label="paper" + tag)
    ax.set_xlabel(xlabel or x)
    ax.set_ylabel("arrow speed [ft/s]")
    ax.legend(fontsize=8)
    return ax


# --- heavy checks, cached -----------------------------------------------------------------------

DESIGN_CHECKS_FILE = Path(__file__).resolve().parents[2] / "book" / "data" / "design_checks.json"
DESIGN_CHECKS_COMMAND = "python -m bowlib.paper.design_studies --out book/data/design_checks.json"

CHECK_DESIGNS = (
    # name, design, the paper's speed of it [ft/s]
    ("(a) 72 in = (c) 0.50 in tips, circ. arc", lambda: _tip_bow(0.5, "circular-arc"),
     PAPER_LENGTHS[0]["speed_fps"]),
    ("(c) 0.75 in tips, circular arc", lambda: _tip_bow(0.75, "circular-arc"),
     PAPER_TIPS[2]["speed_circular_fps"]),
    ("(c) 0.75 in tips, constant thickness", lambda: _tip_bow(0.75, "constant"),
     PAPER_TIPS[2]["speed_constant_fps"]),
    ("(c) 0.25 in tips, constant thickness", lambda: _tip_bow(0.25, "constant"),
     PAPER_TIPS[0]["speed_constant_fps"]),
    ("(b) hickory 1.5 in, 72 in", lambda: _width_bow(1.5), PAPER_WIDTHS[0]["speed_fps"]),
    ("(a) 54 in", lambda: _length_bow(PAPER_LENGTHS[2]), PAPER_LENGTHS[2]["speed_fps"]),
)

WINDOWS = (0.25, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0)


def design_checks(designs=CHECK_DESIGNS, ns=(16, 32, 64), windows=WINDOWS,
                  mass_spring: bool = True) -> dict:
    """Heavy checks of the design studies, per design: the detailed model's speed at ``ns``
    bars and its Richardson extrapolation, the independent mass–spring solver
    (:func:`bowlib.check.mass_spring.mass_spring_shot`, 16 bars, 12 string segments), and
    the simple model's speed refitted with each fit window (periods of the six-joint chain's
    first mode; the paper does not give its window)."""
    from ..check.mass_spring import mass_spring_shot
    from .detailed_model import richardson
    out = {"command": DESIGN_CHECKS_COMMAND, "ns": list(ns), "windows": list(windows),
           "designs": []}
    for name, make, paper in designs:
        b = make()
        v = [d.shoot(b, n=k).arrow_speed / u.FPS for k in ns]
        ws = simple.window_sensitivity(b, periods=windows)
        row = {"name": name, "paper_speed_fps": paper, "speed_n_fps": v,
               "speed_converged_fps": richardson(v[-2], v[-1], ratio=ns[-1] / ns[-2]),
               "simple_window_fps": list(ws.speed / u.FPS),
               "simple_window_rms": list(ws.rms)}
        if mass_spring:
            row["mass_spring_fps"] = mass_spring_shot(b, n=16).arrow_speed / u.FPS
        out["designs"].append(row)
    return out


def load_design_checks(path: Path | str | None = None) -> dict:
    """The cached :func:`design_checks` (``book/data/design_checks.json``)."""
    path = DESIGN_CHECKS_FILE if path is None else Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise FileNotFoundError(f"{path}: {exc.strerror}; regenerate it with "
                                f"`{DESIGN_CHECKS_COMMAND}`") from None


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m bowlib.paper.design_studies [--out PATH]``: compute the design checks; with
    ``--out``, write them there (the book reads ``book/data/design_checks.json``)."""
    import argparse
    p = argparse.ArgumentParser(prog="python -m bowlib.paper.design_studies",
                                description="the heavy checks of the design-study chapter")
    p.add_argument("--out", default=None, help="results file, e.g. book/data/design_checks.json "
                   "(without it, nothing is written)")
    args = p.parse_args(argv)
    data = design_checks()
    if args.out is None:
        print(json.dumps(data, indent=1))
        return 0
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


# --- the chapter's tables (pandas DataFrames, units in the headers) ------------------------------

PAPER_LABEL = "paper (Baugh 2011)"
DIFF = "diff. [%]"


def _table(rows: Sequence[dict], index: Sequence[tuple[str, str]],
           columns: Sequence[tuple[tuple[str, str], str, int]]):
    """A DataFrame from study rows: ``index`` is (row key, label) per index level; ``columns``
    is ((group, column), row key, decimals) per column, grouped under a spanning header."""
    import pandas as pd
    idx = pd.MultiIndex.from_tuples([tuple(r[k] for k, _ in index) for r in rows],
                                    names=[label for _, label in index])
    data = {head: [r[key] for r in rows] for head, key, _ in columns}
    df = pd.DataFrame(data, index=idx)
    df.columns = pd.MultiIndex.from_tuples([head for head, _, _ in columns])
    return df.round({head: k for head, _, k in columns})


def lengths_tables(rows: Sequence[dict]):
    """Study (a) as three tables: thickness and strain; stored energy; arrow speed and
    efficiency — bowlib's models beside the paper's values, with the differences [%]."""
    index = [("length_in", "length [in]"), ("riser_width_in", "riser width [in]")]
    t, s, e = "thickness at riser [in]", "strain at full draw [-]", "stored energy [ft-lb]"
    v, eta = "arrow speed [ft/s]", "efficiency [-]"
    statics = _table(rows, index, [
        ((t, "exact statics"), "thickness_in", 3), ((t, "simple model"), "thickness_simple_in", 4),
        ((t, PAPER_LABEL), "paper_thickness_in", 3), ((t, DIFF), "diff_thickness_pct", 1),
        ((s, "bowlib"), "strain", 4), ((s, PAPER_LABEL), "paper_strain", 4),
        ((s, DIFF), "diff_strain_pct", 1)])
    energy = _table(rows, index, [
        ((e, "exact statics"), "stored_energy_ftlb", 1),
        ((e, "simple model at 40 lb"), "stored_energy_simple40_ftlb", 1),
        ((e, PAPER_LABEL), "paper_stored_energy_ftlb", 1), ((e, DIFF), "diff_energy_pct", 1)])
    speed = _table(rows, index, [
        ((v, "detailed"), "speed_detailed_fps", 1), ((v, "simple"), "speed_simple_fps", 1),
        ((v, PAPER_LABEL), "paper_speed_fps", 1),
        ((v, "detailed " + DIFF), "diff_speed_detailed_pct", 1),
        ((v, "simple " + DIFF), "diff_speed_simple_pct", 1),
        ((eta, "detailed"), "efficiency_detailed", 3), ((eta, "simple"), "efficiency_simple", 3)])
    return statics, energy, speed


def widths_tables(variants: dict[str, Sequence[dict]]):
    """Study (b) as two tables, a block of rows per variant (``{label: study_widths(...)}``):
    thickness and relative strain (largest, at the riser, the paper's); arrow speeds."""
    rows = [dict(r, variant=label) for label, rs in variants.items() for r in rs]
    index = [("variant", "hickory bow"), ("riser_width_in", "riser width [in]")]
    t, s, v = "thickness at riser [in]", "strain / strain at 1.5 in [-]", "arrow speed [ft/s]"
    statics = _table(rows, index, [
        ((t, "bowlib"), "thickness_in", 3), ((t, PAPER_LABEL), "paper_thickness_in", 3),
        ((t, DIFF), "diff_thickness_pct", 1),
        ((s, "largest"), "relative_strain", 3), ((s, "at riser"), "relative_riser_strain", 3),
        ((s, PAPER_LABEL), "paper_relative_strain", 3)])
    speed = _table(rows, index, [
        ((v, "detailed"), "speed_detailed_fps", 1), ((v, "simple"), "speed_simple_fps", 1),
        ((v, PAPER_LABEL), "paper_speed_fps", 1),
        ((v, "detailed " + DIFF), "diff_speed_detailed_pct", 1),
        ((v, "simple " + DIFF), "diff_speed_simple_pct", 1)])
    return statics, speed


def tips_tables(rows: Sequence[dict]):
    """Study (c) as two tables: arrow speeds beside the paper's; the design (riser thickness,
    strain, mass of the outer third of the limb) and the limb's kinetic energy at exit."""
    index = [("tip_width_in", "tip width [in]"), ("tiller", "tiller")]
    v, dsg, ke = "arrow speed [ft/s]", "design", "limb KE at exit / stored [-]"
    speed = _table(rows, index, [
        ((v, "detailed"), "speed_detailed_fps", 1), ((v, "simple"), "speed_simple_fps", 1),
        ((v, PAPER_LABEL), "paper_speed_fps", 1),
        ((v, "detailed " + DIFF), "diff_speed_detailed_pct", 1),
        ((v, "simple " + DIFF), "diff_speed_simple_pct", 1)])
    design = _table(rows, index, [
        ((dsg, "riser thickness [in]"), "thickness_in", 3), ((dsg, "strain [-]"), "strain", 4),
        ((dsg, "outer third [gr]"), "outer_mass_gr", 0),
        ((ke, "detailed"), "limb_kinetic_detailed", 3), ((ke, "simple"), "limb_kinetic_simple", 3)])
    design[(dsg, "outer third [gr]")] = design[(dsg, "outer third [gr]")].astype(int)
    return speed, design


def modern_tables(rows: Sequence[dict]):
    """Study (d) as three tables, a block of rows per material: each variant's design (strain,
    stored energy, limb mass); its lossless speed beside the measured one (the paper's); the
    friction H it needs, the stored energy it would need without friction, and its speed with
    the wood bow's H and with 1 %."""
    import pandas as pd
    index = [("material", "material"), ("variant", "variant")]
    design = _table(rows, index, [
        (("design", "strain [-]"), "strain", 4),
        (("design", "stored energy [ft-lb]"), "stored_energy_ftlb", 1),
        (("design", "limb [gr]"), "limb_mass_gr", 0)])
    design[("design", "limb [gr]")] = design[("design", "limb [gr]")].astype(int)
    lossless = _table(rows, index, [
        (("arrow speed [ft/s]", "detailed, lossless"), "speed_lossless_fps", 1),
        (("arrow speed [ft/s]", "simple"), "speed_simple_fps", 1),
        (("arrow speed [ft/s]", "measured, " + PAPER_LABEL), "paper_speed_fps", 1),
        (("arrow speed [ft/s]", "lossless " + DIFF), "diff_lossless_pct", 1)])
    simple_v = lossless[("arrow speed [ft/s]", "simple")]
    lossless[("arrow speed [ft/s]", "simple")] = pd.Series(
        [("" if math.isnan(x) else x) for x in simple_v], index=lossless.index, dtype=object)
    wood_h = rows[0]["wood_hysteresis"]
    friction = _table(rows, index, [
        (("to shoot the measured speed", "energy needed, lossless [ft-lb]"),
         "energy_needed_ftlb", 1),
        (("arrow speed [ft/s]", f"with H = {wood_h:.3f}"), "speed_wood_friction_fps", 1),
        (("arrow speed [ft/s]", "with H = 0.01"), "speed_h1pct_fps", 1)])
    needed = [f"{r['hysteresis_needed']:.4f}" if r["reachable"] else "none" for r in rows]
    friction.insert(0, ("to shoot the measured speed", "H needed [-]"), needed)
    return design, lossless, friction


def checks_tables(checks: dict):
    """The cached checks (:func:`load_design_checks`) as two tables: the detailed model's
    speed against the bars and converged, and the mass–spring solver's; the simple model's
    speed with the default fit window and the range over all windows — each beside the
    paper's speed."""
    import pandas as pd
    ns, windows = checks["ns"], checks["windows"]
    w0 = windows.index(0.5)
    names = [r["name"] for r in checks["designs"]]
    v = "arrow speed [ft/s]"
    det = pd.DataFrame(
        [r["speed_n_fps"] + [r["speed_converged_fps"], r["mass_spring_fps"], r["paper_speed_fps"]]
         for r in checks["designs"]],
        index=pd.Index(names, name="design"),
        columns=pd.MultiIndex.from_tuples(
            [(v, f"detailed, n = {n}") for n in ns]
            + [(v, "detailed, n → ∞"), (v, "mass-spring, n = 16"), (v, PAPER_LABEL)]))
    sim = pd.DataFrame(
        [[r["simple_window_fps"][w0], min(r["simple_window_fps"]), max(r["simple_window_fps"]),
          r["paper_speed_fps"]] for r in checks["designs"]],
        index=pd.Index(names, name="design"),
        columns=pd.MultiIndex.from_tuples(
            [(v, "simple, 0.5 T1 (default)"), (v, "simple, slowest window"),
             (v, "simple, fastest window"), (v, PAPER_LABEL)]))
    return det.round(1), sim.round(1)
