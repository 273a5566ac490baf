"""The chapter "The detailed model": the Kooi row and what reconciles it, convergence in the
number of bars and in the time step, the effect of each physics option, two checks of its physics
(string mass, damping) against the independent mass–spring solver
(:mod:`bowlib.check.mass_spring`), and the simple model side by side with it.  Each function
returns plain numbers (SI unless the name says otherwise), which the chapter prints and
``tests/test_detailed.py`` asserts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import units as u
from ..bow import Bow, preset
from ..check.mass_spring import DAMPING_KINDS, limb_frequencies, mass_spring_many
from ..models import detailed as d
from ..statics import draw_curve, letdown_curve

# This chapter is Kooi's detailed model: its string is straight from tip to centre.  Since issue 9
# the detailed model's default string is the flexible one (the chapter "The flexible string",
# :mod:`bowlib.paper.flexible_string`); every shot here names the straight string.
STRING_MODEL = "straight"


def _shoot(*args, **kw):
    return d.shoot(*args, string_model=STRING_MODEL, **kw)


def _simulate(*args, **kw):
    return d.simulate(*args, string_model=STRING_MODEL, **kw)


def _shoot_many(*args, **kw):
    return d.shoot_many(*args, string_model=STRING_MODEL, **kw)

__all__ = ["KOOI", "kooi_rows", "reconcile_kooi", "convergence_n", "convergence_dt",
           "option_effects", "arrow_sweep", "richardson", "string_mass_check",
           "string_mass_flexible", "damping_check", "plot_damping_force", "side_by_side_bows",
           "side_by_side", "kooi_table", "reconcile_table", "convergence_table", "option_table",
           "arrow_sweep_table", "string_mass_tables", "flexible_table", "damping_tables",
           "side_by_side_tables"]

# Kooi's KL row as the paper quotes it: draw weight [lbf], stored energy [ft-lb], arrow speed
# [ft/s], efficiency
KOOI = {"draw_weight_lbf": 35.08, "stored_energy_ftlb": 33.31, "arrow_speed_fps": 172.65,
        "efficiency": 0.765}


def richardson(coarse: float, fine: float, ratio: float = 2.0, order: float = 2.0) -> float:
    """Extrapolate two results with error ∝ h^order (h_coarse / h_fine = ratio) to h → 0."""
    return fine + (fine - coarse) / (ratio ** order - 1.0)


def _row(shot) -> dict:
    return {"draw_weight_lbf": shot.draw_weight / u.LBF,
            "stored_energy_ftlb": shot.stored_energy / u.FTLB,
            "arrow_speed_fps": shot.arrow_speed / u.FPS, "efficiency": shot.efficiency}


def kooi_rows(bow: Bow | None = None) -> dict[str, dict]:
    """The KL row: Kooi's numbers, the detailed model with the default n, and the model
    converged (Richardson extrapolation of n = 16 and 32, error O(n⁻²) before)."""
    bow = preset("kl") if bow is None else bow
    s16 = _shoot(bow, n=16)
    s32 = _shoot(bow, n=32)
    r16, r32 = _row(s16), _row(s32)
    conv = {k: richardson(r16[k], r32[k]) for k in r16}
    return {"Kooi (1983)": dict(KOOI), f"detailed, n = {d.DEFAULT_N}": _row(_shoot(bow)),
            "detailed, n → ∞": conv}


@dataclass(frozen=True)
class Reconciliation:
    """What the detailed model needs to shoot the KL bow with Kooi's efficiency.

    Attributes
    ----------
    cases : dict
        Name -> (efficiency, arrow speed [ft/s], stored energy [ft-lb]) of single changes to
        the preset (385 gr arrow, 105 gr inextensible string, 6 in brace, 8 in handle).
    string_mass_gr : float
        The inextensible string's mass that gives η = .765 [gr].
    string_EA_lbf : float
        The axial stiffness of the 105 gr string that gives η = .765 [lbf].
    brace_stretch : float
        That string's stretch under the brace tension [-].
    arrow_gr : float
        The arrow mass that gives η = .765 with the preset's string [gr] (its speed is in
        ``cases``).
    """

    cases: dict
    string_mass_gr: float
    string_EA_lbf: float
    brace_stretch: float
    arrow_gr: float


def reconcile_kooi(bow: Bow | None = None, n: int = d.DEFAULT_N) -> Reconciliation:
    """Single changes of the KL preset and their efficiency, and the string mass or string
    elasticity that gives Kooi's .765."""
    bow = preset("kl") if bow is None else bow
    variants = {
        "preset: 105 gr string, inextensible": bow,
        "massless string": bow.replace(string=dict(mass=0.0)),
        "string lumped: half its mass at the centre": bow.replace(
            string=dict(mass=0.0, centre_mass=0.5 * bow.string.mass),
            limb=dict(tip_mass=bow.limb.tip_mass + 0.25 * bow.string.mass)),
        "brace 7 in": bow.replace(brace=7.0 * u.IN),
        "no rigid handle (same length)": bow.replace(handle=0.0),
    }
    cases = {}
    for name, b in variants.items():
        s = _shoot(b, n=n)
        cases[name] = (s.efficiency, s.arrow_speed / u.FPS, s.stored_energy / u.FTLB)
    target = KOOI["efficiency"]
    m_s = d.match_efficiency(bow, target, "string_mass", 105 * u.GR, 400 * u.GR, n=n,
                             string_model=STRING_MODEL)
    EA = d.match_efficiency(bow, target, "string_EA", 4000 * u.LBF, 40000 * u.LBF, n=n,
                            string_model=STRING_MODEL)
    s_m = _shoot(bow.replace(string=dict(mass=m_s)), n=n)
    cases[f"string {m_s / u.GR:.0f} gr, inextensible"] = (
        s_m.efficiency, s_m.arrow_speed / u.FPS, s_m.stored_energy / u.FTLB)
    b_el = bow.replace(string=dict(EA=EA))
    s_el = _shoot(b_el, n=n)
    cases[f"105 gr string, EA = {EA / u.LBF:.0f} lbf"] = (
        s_el.efficiency, s_el.arrow_speed / u.FPS, s_el.stored_energy / u.FTLB)
    m_a = d.match_efficiency(bow, target, "arrow_mass", 250 * u.GR, 385 * u.GR, n=n,
                             string_model=STRING_MODEL)
    s_a = _shoot(bow, m_a, n=n)
    cases[f"arrow {m_a / u.GR:.0f} gr"] = (s_a.efficiency, s_a.arrow_speed / u.FPS,
                                           s_a.stored_energy / u.FTLB)
    curve = draw_curve(b_el, n=n, points=3)
    return Reconciliation(cases=cases, string_mass_gr=m_s / u.GR, string_EA_lbf=EA / u.LBF,
                          brace_stretch=curve.brace_tension / EA, arrow_gr=m_a / u.GR)


@dataclass(frozen=True)
class Convergence:
    """Arrow speed against a discretisation parameter.

    Attributes
    ----------
    values : ndarray
        The parameter (bars n, or cfl = omega_max·dt).
    speed_fps : ndarray
        Arrow speed [ft/s].
    reference_fps : float
        The converged speed [ft/s].
    error : ndarray
        Relative error of the speed [-].
    order : ndarray
        Observed order between neighbours, log(e_i/e_(i+1)) / log(h_i/h_(i+1)).
    energy_error : ndarray
        Relative error of the energy balance at exit [-].
    """

    values: np.ndarray
    speed_fps: np.ndarray
    reference_fps: float
    error: np.ndarray
    order: np.ndarray
    energy_error: np.ndarray


def _orders(h: np.ndarray, e: np.ndarray) -> np.ndarray:
    e = np.abs(e)
    return np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])


def convergence_n(bow: Bow | None = None, ns=(4, 8, 16, 32), fine: int = 64) -> Convergence:
    """Arrow speed against the number of bars per limb (RK4 with cfl = 1, and 2 for the
    finest, so the time error is below 1e-6), against the Richardson extrapolation of
    ``ns[-1]`` and ``fine`` bars."""
    bow = preset("kl") if bow is None else bow
    shots = [_simulate(bow, n=n, method="rk4", cfl=1.0, record=False) for n in ns]
    v = np.array([m.shot.arrow_speed for m in shots])
    v_fine = _simulate(bow, n=fine, method="rk4", cfl=2.0, record=False).shot.arrow_speed
    ref = richardson(v[-1], v_fine, ratio=fine / ns[-1])
    err = (v - ref) / ref
    return Convergence(values=np.array(ns, dtype=float), speed_fps=v / u.FPS,
                       reference_fps=ref / u.FPS, error=err,
                       order=_orders(1.0 / np.array(ns, dtype=float), err),
                       energy_error=np.array([m.energy_error for m in shots]))


def convergence_dt(bow: Bow | None = None, n: int = d.DEFAULT_N,
                   cfls=(1.6, 0.8, 0.4, 0.2), method: str = "verlet") -> Convergence:
    """Arrow speed against the time step (dt = cfl/omega_max) at ``n`` bars, against an RK4
    run with cfl = 0.25 (its time error is below 1e-8)."""
    bow = preset("kl") if bow is None else bow
    shots = [_simulate(bow, n=n, cfl=c, method=method, record=False) for c in cfls]
    v = np.array([m.shot.arrow_speed for m in shots])
    ref = _shoot(bow, n=n, method="rk4", cfl=0.25).arrow_speed
    err = (v - ref) / ref
    return Convergence(values=np.array(cfls, dtype=float), speed_fps=v / u.FPS,
                       reference_fps=ref / u.FPS, error=err,
                       order=_orders(np.array(cfls, dtype=float), err),
                       energy_error=np.array([m.energy_error for m in shots]))


def option_effects(bow: Bow | None = None, n: int = d.DEFAULT_N) -> dict[str, dict]:
    """The KL bow with one physics option switched on at a time: draw weight [lbf], stored
    energy [ft-lb], arrow speed [ft/s], efficiency, and the let-down loop's loss fraction."""
    bow = preset("kl") if bow is None else bow
    variants = {
        "KL (no options)": bow,
        "hysteresis H = 0.05": bow.replace(material=dict(hysteresis=0.05)),
        "hysteresis H = 0.10": bow.replace(material=dict(hysteresis=0.10)),
        "damping ζ = 0.05": bow.replace(material=dict(damping=0.05)),
        "string EA = 10000 lbf": bow.replace(string=dict(EA=10000 * u.LBF)),
        "string 200 gr": bow.replace(string=dict(mass=200 * u.GR)),
        "string follow 2 in": bow.replace(limb=dict(set=2.0 * u.IN)),
        "reflex 2 in": bow.replace(limb=dict(set=-2.0 * u.IN)),
        "tip masses 50 gr": bow.replace(limb=dict(tip_mass=50 * u.GR)),
        "centre mass 30 gr": bow.replace(string=dict(centre_mass=30 * u.GR)),
    }
    out = {}
    for name, b in variants.items():
        s = _shoot(b, n=n)
        curve = draw_curve(b, n=n, points=d.CURVE_POINTS)
        down = letdown_curve(curve)
        loop = 1.0 - np.trapezoid(down, curve.draw) / np.trapezoid(curve.force, curve.draw)
        row = _row(s)
        row["loop_loss"] = loop
        row["dissipated"] = s.energy_balance["dissipated"] / s.stored_energy
        out[name] = row
    return out


def arrow_sweep(bow: Bow | None = None, grains=(150, 200, 300, 400, 500, 700, 1000, 2000),
                n: int = d.DEFAULT_N) -> dict:
    """Speed and efficiency against arrow mass (one vectorised batch), and the virtual mass
    per arrow, K = 2A/v² − m [gr]."""
    bow = preset("kl") if bow is None else bow
    masses = [g * u.GR for g in grains]
    shots = _shoot_many(bow, masses, n=n, record=False)
    return {"arrow_gr": np.array(grains, dtype=float),
            "speed_fps": np.array([s.arrow_speed for s in shots]) / u.FPS,
            "efficiency": np.array([s.efficiency for s in shots]),
            "virtual_mass_gr": np.array([s.virtual_mass for s in shots]) / u.GR}


# --- is the effect of string mass physical? ---------------------------------------------------

GPP_LBF = 35.5           # the KL's draw weight [lbf] for arrows given in grains per pound


def _gpp_masses(gpp, weight_lbf: float = GPP_LBF) -> list[float]:
    return [g * weight_lbf * u.GR for g in gpp]


@dataclass(frozen=True)
class StringMassCheck:
    """A heavier string against Hickman's rule (one third of the string moves with the arrow).

    Attributes
    ----------
    arrow_gr : ndarray
        Arrows [gr].
    extra_gr : float
        Mass added to the string [gr].
    speed_fps, efficiency : ndarray
        The bow as it is [ft/s], [-].
    string_change : ndarray
        Relative change of the speed with the heavier string [-].
    third_on_arrow : ndarray
        Hickman's rule in the same model: the relative change with ``extra_gr/3`` on the arrow
        instead [-].
    efficiency_third : ndarray
        The efficiency with that heavier arrow [-].
    virtual_mass_gr : float
        The virtual mass K = 2A/v² − m of the bow's own arrow [gr].
    constant_K : ndarray
        Hickman's rule with that K held constant: √((m + K)/(m + K + extra/3)) − 1 [-].
    string_share : ndarray
        String kinetic energy / arrow kinetic energy at exit [-].
    tips_at_rest_share : ndarray
        What that ratio would be with the tips at rest, (m_s/3 + m_centre)/m [-].
    limb_share : ndarray
        Energy left in the limbs at exit (kinetic + potential) / stored energy [-].
    """

    arrow_gr: np.ndarray
    extra_gr: float
    speed_fps: np.ndarray
    efficiency: np.ndarray
    string_change: np.ndarray
    third_on_arrow: np.ndarray
    efficiency_third: np.ndarray
    virtual_mass_gr: float
    constant_K: np.ndarray
    string_share: np.ndarray
    tips_at_rest_share: np.ndarray
    limb_share: np.ndarray


def string_mass_check(bow: Bow | None = None, extra_gr: float = 100.0,
                      gpp=(5, 6, 8, 10, 12, 15), n: int = d.DEFAULT_N) -> StringMassCheck:
    """The detailed model with ``extra_gr`` more string, against the same extra third on the
    arrow and against a constant virtual mass, for arrows of ``gpp`` grains per pound of
    :data:`GPP_LBF` (one vectorised batch)."""
    bow = preset("kl") if bow is None else bow
    ms = _gpp_masses(gpp)
    dm = extra_gr * u.GR
    heavy = bow.replace(string=dict(mass=bow.string.mass + dm))
    k = len(ms)
    shots = _shoot_many([bow] * k + [heavy] * k + [bow] * (k + 1),
                         ms + ms + [m + dm / 3.0 for m in ms] + [None], n=n, record=False)
    base, strung, third, own = shots[:k], shots[k:2 * k], shots[2 * k:3 * k], shots[-1]
    v = np.array([s.arrow_speed for s in base])
    K = own.virtual_mass
    m = np.array(ms)
    eb = lambda s, key: s.energy_balance[key]
    return StringMassCheck(
        arrow_gr=m / u.GR, extra_gr=float(extra_gr), speed_fps=v / u.FPS,
        efficiency=np.array([s.efficiency for s in base]),
        string_change=np.array([s.arrow_speed for s in strung]) / v - 1.0,
        third_on_arrow=np.array([s.arrow_speed for s in third]) / v - 1.0,
        efficiency_third=np.array([s.efficiency for s in third]),
        virtual_mass_gr=K / u.GR, constant_K=np.sqrt((m + K) / (m + K + dm / 3.0)) - 1.0,
        string_share=np.array([eb(s, "string_kinetic") / eb(s, "arrow") for s in base]),
        tips_at_rest_share=(bow.string.mass / 3.0 + bow.string.centre_mass) / m,
        limb_share=np.array([(eb(s, "limb_kinetic") + eb(s, "potential")) / s.stored_energy
                             for s in base]))


@dataclass(frozen=True)
class FlexibleString:
    """Arrow speeds with a straight string (the detailed model) and a freely flexing one (the
    mass-spring check) against string mass.

    Attributes
    ----------
    arrow_gr, string_gr : ndarray
        Arrows (rows) and string masses (columns) [gr].
    straight_fps, flexible_fps : ndarray, shape (arrows, strings)
        Arrow speeds [ft/s].
    straight_slope, flexible_slope : ndarray
        Least-squares slope of ln(speed) against string mass, per 100 gr [-].
    transit_ms : float
        Time a transverse wave takes to cross the bow's own half string at the brace tension,
        l/√(T/μ) [ms].
    """

    arrow_gr: np.ndarray
    string_gr: np.ndarray
    straight_fps: np.ndarray
    flexible_fps: np.ndarray
    straight_slope: np.ndarray
    flexible_slope: np.ndarray
    transit_ms: float

    @property
    def difference(self) -> np.ndarray:
        """flexible / straight − 1 [-]."""
        return self.flexible_fps / self.straight_fps - 1.0


def string_mass_flexible(bow: Bow | None = None, strings_gr=(55, 105, 155, 205),
                         gpp=(5, 10, 15), segments: int = 8,
                         n: int = d.DEFAULT_N) -> FlexibleString:
    """Speed against string mass for the straight string of the detailed model and a string of
    ``segments`` point masses free to flex (:func:`mass_spring_many`, one batch)."""
    bow = preset("kl") if bow is None else bow
    ms = _gpp_masses(gpp)
    bows, arrows = [], []
    for m in ms:
        for s in strings_gr:
            bows.append(bow.replace(string=dict(mass=s * u.GR)))
            arrows.append(m)
    shape = (len(ms), len(strings_gr))
    flex = np.array([r.arrow_speed for r in mass_spring_many(bows, arrows, n=n,
                                                              string_segments=segments)])
    straight = np.array([s.arrow_speed for s in _shoot_many(bows, arrows, n=n, record=False)])
    x = np.asarray(strings_gr, dtype=float) / 100.0
    slope = lambda v: np.array([np.polyfit(x, np.log(row), 1)[0] for row in v])
    flex, straight = flex.reshape(shape) / u.FPS, straight.reshape(shape) / u.FPS
    curve = draw_curve(bow, n=n, points=3)
    half = 0.5 * curve.string_rest_length
    transit = half / math.sqrt(curve.brace_tension / (bow.string.mass / (2.0 * half)))
    return FlexibleString(arrow_gr=np.array(ms) / u.GR, string_gr=np.asarray(strings_gr, float),
                          straight_fps=straight, flexible_fps=flex,
                          straight_slope=slope(straight), flexible_slope=slope(flex),
                          transit_ms=1e3 * transit)


# --- does damping speed up a light arrow? ------------------------------------------------------

@dataclass(frozen=True)
class DampingCheck:
    """Kelvin–Voigt damping against no damping, checked.

    Attributes
    ----------
    arrow_gr : ndarray
        Arrows [gr].
    zeta : float
        The damping ratio of the unbraced limb's first mode.
    mode_zeta : ndarray
        The damping ratios of its first four modes under Kelvin–Voigt (ζ ω_i/ω_1).
    change : ndarray
        Relative change of the arrow speed by the damping (default n and step) [-].
    resolution : dict
        ``"n = .., cfl = .."`` -> that change at the default resolution, a shorter time step,
        twice the bars, and extrapolated to n → ∞ [-].
    energy_error : ndarray
        Energy balance error at exit of the damped shots [-].
    dissipated : ndarray
        Dissipated / stored energy at exit [-].
    arrow, limbs : ndarray, shape (2, arrows)
        Arrow energy and energy left in the limbs (kinetic + potential) at exit, / stored
        energy, without (row 0) and with (row 1) the damping [-].
    independent_arrow_gr : ndarray
        Arrows of the independent check [gr].
    independent : dict
        Massless string: ``"detailed, Kelvin–Voigt"`` and the mass-spring check with each of
        :data:`DAMPING_KINDS` -> relative speed change [-].
    independent_energy_error : float
        Largest energy balance error of the mass-spring shots [-].
    """

    arrow_gr: np.ndarray
    zeta: float
    mode_zeta: np.ndarray
    change: np.ndarray
    resolution: dict
    energy_error: np.ndarray
    dissipated: np.ndarray
    arrow: np.ndarray
    limbs: np.ndarray
    independent_arrow_gr: np.ndarray
    independent: dict
    independent_energy_error: float


def damping_check(bow: Bow | None = None, zeta: float = 0.05, gpp=(5, 10, 15),
                  independent_gpp=(5, 15), fine_cfl: float = 0.2) -> DampingCheck:
    """The detailed model with ``[material] damping = zeta`` against none: the speed change for
    arrows of ``gpp`` grains per pound, its convergence in bars and time step, the energy
    balance, and an independent check (the mass-spring model with an explicit damping force,
    massless string) with three damping laws."""
    bow = preset("kl") if bow is None else bow
    damped = bow.replace(material=dict(damping=zeta))
    ms = _gpp_masses(gpp)
    k = len(ms)

    def change(n, cfl, masses, b0=bow, b1=damped):
        j = len(masses)
        sh = _shoot_many([b0] * j + [b1] * j, masses + masses, n=n, cfl=cfl, record=False)
        return sh, np.array([sh[j + i].arrow_speed / sh[i].arrow_speed - 1 for i in range(j)])

    n0, cfl0 = d.DEFAULT_N, d.DEFAULT_CFL["verlet"]
    shots, ch = change(n0, None, ms)
    fine_dt = change(n0, fine_cfl, ms)[1]
    double = change(2 * n0, None, ms)[1]
    res = {f"n = {n0}, cfl = {cfl0:g} (default)": ch, f"n = {n0}, cfl = {fine_cfl:g}": fine_dt,
           f"n = {2 * n0}, cfl = {cfl0:g}": double,
           f"n → ∞ (Richardson, {n0} and {2 * n0})": richardson(ch, double)}
    A = np.array([s.stored_energy for s in shots[:k]])
    eb = lambda s, *keys: sum(s.energy_balance[key] for key in keys)
    arrow = np.array([[eb(s, "arrow") for s in shots[:k]], [eb(s, "arrow") for s in shots[k:]]])
    limbs = np.array([[eb(s, "limb_kinetic", "potential") for s in shots[:k]],
                      [eb(s, "limb_kinetic", "potential") for s in shots[k:]]])
    # independent: massless string (no string waves), the mass-spring model
    free = bow.replace(string=dict(mass=0.0))
    free_d = free.replace(material=dict(damping=zeta))
    mi = _gpp_masses(independent_gpp)
    j = len(mi)
    kinds = list(DAMPING_KINDS)
    runs = mass_spring_many([free] * j + [free_d] * (j * len(kinds)), mi * (1 + len(kinds)),
                            string_segments=1,
                            damping=["kelvin-voigt"] * j + [kd for kd in kinds for _ in mi])
    v0 = np.array([r.arrow_speed for r in runs[:j]])
    indep = {"detailed, Kelvin–Voigt": change(d.DEFAULT_N, None, mi, free, free_d)[1]}
    for i, kd in enumerate(kinds):
        rows = runs[j * (i + 1):j * (i + 2)]
        indep[f"mass-spring, {kd}"] = np.array([r.arrow_speed for r in rows]) / v0 - 1
    w = limb_frequencies(bow)
    return DampingCheck(
        arrow_gr=np.array(ms) / u.GR, zeta=float(zeta), mode_zeta=zeta * w[:4] / w[0],
        change=ch, resolution=res,
        energy_error=np.array([sum(s.energy_balance.values()) / s.stored_energy - 1.0
                               for s in shots[k:]]),
        dissipated=np.array([s.energy_balance["dissipated"] for s in shots[k:]]) / A,
        arrow=arrow / A, limbs=limbs / A, independent_arrow_gr=np.array(mi) / u.GR,
        independent=indep,
        independent_energy_error=float(max(abs(r.energy_error) for r in runs)))


def plot_damping_force(bow: Bow | None = None, arrow_mass: float = 5 * GPP_LBF * u.GR,
                       zeta: float = 0.05, ax=None):
    """The force on the arrow against time without and with ``[material] damping = zeta``
    (Kelvin–Voigt) [lbf vs ms].  Returns the axes."""
    import matplotlib.pyplot as plt
    bow = preset("kl") if bow is None else bow
    if ax is None:
        _, ax = plt.subplots()
    for z, label in ((0.0, "no damping"), (zeta, f"Kelvin–Voigt, ζ = {zeta:g}")):
        m = _simulate(bow.replace(material=dict(damping=z)), arrow_mass)
        ax.plot(1e3 * m.time, m.shot.arrow_force / u.LBF, label=label)
    ax.set_xlabel("time after release [ms]")
    ax.set_ylabel("force on the arrow [lbf]")
    ax.set_title(f"{bow.name}: a {arrow_mass / u.GR:.0f} gr arrow")
    ax.legend()
    return ax


# --- the simple model side by side with the detailed one --------------------------------------

def side_by_side_bows(bow: Bow | None = None) -> dict[str, Bow]:
    """The KL bow and bows unlike it, all at the KL's draw weight (statics, n = 48): short
    (54 in), wide (a 2.75 in riser tapering straight to 0.5 in tips, constant thickness, the
    paper's yew), heavy-tipped (80 gr on each tip) and with wide tips (the KL's 1.5 in width to
    the tips)."""
    from ..statics import scale_to_draw_weight
    from .designs import trapezoid
    kl = preset("kl") if bow is None else bow
    W = draw_curve(kl).draw_weight
    return {
        "KL": kl,
        "short (54 in)": scale_to_draw_weight(kl.replace(name="KL, 54 in", length=54 * u.IN),
                                              W),
        "wide (2.75 in riser)": trapezoid(
            kl.length / u.IN, 2.75, 0.5, "yew", W / u.LBF, tiller="constant",
            handle_in=kl.handle / u.IN, brace_in=kl.brace / u.IN, draw_in=kl.draw / u.IN,
            string_gr=kl.string.mass / u.GR, arrow_gr=kl.arrow.mass / u.GR,
            name="wide: 2.75 to 0.5 in, constant thickness"),
        "heavy tips (80 gr)": kl.replace(name="KL, 80 gr tips", limb=dict(tip_mass=80 * u.GR)),
        "wide tips (1.5 in)": scale_to_draw_weight(
            kl.replace(name="KL, 1.5 in to the tips", limb=dict(width=(1.5 * u.IN,) * 3)), W),
    }


@dataclass(frozen=True)
class SideBySide:
    """One bow shot by the simple model (index 0) and the detailed model (index 1).

    Attributes
    ----------
    draw_weight_lbf, stored_energy_ftlb : ndarray, shape (2,)
        Statics of the two models [lbf], [ft-lb].
    arrow_gr : ndarray
        Arrows [gr].
    speed_fps, efficiency : ndarray, shape (2, arrows)
        [ft/s], [-].
    limbs : ndarray, shape (2, arrows)
        Energy left in the limbs at exit (kinetic + potential) / stored energy [-].
    exit_in : ndarray, shape (2, arrows)
        Arrow (string centre) position at exit [in] (brace height: the string has
        straightened; far above it: the arrow left mid-stroke).
    limb_mass_gr : float
        Mass of one working limb [gr].
    M2_fraction, L20_fraction : float
        The simple model's fitted M2 / limb mass and L20 / L1.
    """

    draw_weight_lbf: np.ndarray
    stored_energy_ftlb: np.ndarray
    arrow_gr: np.ndarray
    speed_fps: np.ndarray
    efficiency: np.ndarray
    limbs: np.ndarray
    exit_in: np.ndarray
    limb_mass_gr: float
    M2_fraction: float
    L20_fraction: float

    def difference(self, name: str) -> np.ndarray:
        """simple / detailed − 1 of ``name`` (an attribute above) [-]."""
        a = getattr(self, name)
        return a[0] / a[1] - 1.0


def side_by_side(bows: dict[str, Bow] | None = None, gpp=(8, 12),
                 n: int = d.DEFAULT_N) -> dict[str, SideBySide]:
    """The simple model (matched per the appendix, :func:`bowlib.models.simple.parameters`) and
    the detailed model on each bow, with arrows of ``gpp`` grains per pound of the bow's draw
    weight (the detailed model's)."""
    from ..limb import limb_mass
    from ..models import simple
    bows = side_by_side_bows() if bows is None else bows
    out = {}
    for name, bow in bows.items():
        p = simple.parameters(bow)
        W = draw_curve(bow, n=n, points=d.CURVE_POINTS).draw_weight
        ms = [g * W / u.LBF * u.GR for g in gpp]
        # early_exit="keep": show the simple model's failure on wide tips instead of refusing it
        pair = ([simple.shoot(bow, m, params=p, samples=3, early_exit="keep") for m in ms],
                _shoot_many([bow] * len(ms), ms, n=n, record=False))
        col = lambda f: np.array([[f(s) for s in shots] for shots in pair])
        left = lambda s: (s.energy_balance["limb_kinetic"] + s.energy_balance["potential"]) \
            / s.stored_energy
        out[name] = SideBySide(
            draw_weight_lbf=col(lambda s: s.draw_weight / u.LBF)[:, 0],
            stored_energy_ftlb=col(lambda s: s.stored_energy / u.FTLB)[:, 0],
            arrow_gr=np.array(ms) / u.GR, speed_fps=col(lambda s: s.arrow_speed / u.FPS),
            efficiency=col(lambda s: s.efficiency), limbs=col(left),
            exit_in=col(lambda s: s.arrow_position[-1] / u.IN),
            limb_mass_gr=limb_mass(bow) / u.GR, M2_fraction=p.M2 / p.limb_mass,
            L20_fraction=p.static.L20 / p.static.L1)
    return out


# --- the chapter's tables (pandas DataFrames, units in the headers) ------------------------------

KOOI_LABEL = "Kooi 1983"
_ROW_LABELS = {"draw_weight_lbf": "draw weight [lbf]", "stored_energy_ftlb": "stored energy [ft-lb]",
               "arrow_speed_fps": "arrow speed [ft/s]", "efficiency": "efficiency [-]"}


def kooi_table(rows: dict[str, dict]):
    """:func:`kooi_rows` as a table: a row per quantity, a column per model (Kooi's first),
    and the converged detailed model's difference from Kooi's [%]."""
    import pandas as pd
    models = {(KOOI_LABEL if name.startswith("Kooi") else f"bowlib {name}"): r
              for name, r in rows.items()}
    digits = {"draw_weight_lbf": 2, "stored_energy_ftlb": 2, "arrow_speed_fps": 2,
              "efficiency": 3}
    index = pd.Index(list(_ROW_LABELS.values()), name="KL bow")
    # object columns: each value keeps its own rounding (a column mixes lbf, ft/s and ratios)
    df = pd.DataFrame({m: pd.Series([round(float(r[k]), digits[k]) for k in _ROW_LABELS],
                                    dtype=object, index=index)
                       for m, r in models.items()})
    conv = [r for name, r in rows.items() if "∞" in name][0]
    df["bowlib n → ∞ vs Kooi [%]"] = [round(100.0 * (conv[k] / KOOI[k] - 1.0), 2)
                                      for k in _ROW_LABELS]
    return df


def reconcile_table(rec: Reconciliation):
    """:func:`reconcile_kooi` as a table, Kooi's row last (labelled as his)."""
    import pandas as pd
    rows = dict(rec.cases)
    rows[KOOI_LABEL] = (KOOI["efficiency"], KOOI["arrow_speed_fps"], KOOI["stored_energy_ftlb"])
    df = pd.DataFrame.from_dict(rows, orient="index",
                                columns=["efficiency [-]", "arrow speed [ft/s]",
                                         "stored energy [ft-lb]"])
    df.index.name = "the KL preset, changed in one way"
    return df.round({"efficiency [-]": 3, "arrow speed [ft/s]": 2, "stored energy [ft-lb]": 2})


def convergence_table(conv: Convergence, kind: str = "n"):
    """:func:`convergence_n` (``kind="n"``) or :func:`convergence_dt` (``kind="dt"``) as a
    table: the speed, its error against the reference [%], the observed order (against the
    previous row) and, for the time step, the energy balance error at exit."""
    import pandas as pd
    name = "bars per limb n" if kind == "n" else "ω_max Δt"
    values = conv.values.astype(int) if kind == "n" else conv.values
    digits = 3 if kind == "n" else 4
    df = pd.DataFrame({"arrow speed [ft/s]": np.round(conv.speed_fps, digits),
                       "error [%]": np.round(100.0 * conv.error, digits),
                       "observed order": [""] + [f"{o:.2f}" for o in conv.order]},
                      index=pd.Index(values, name=name))
    if kind == "dt":
        df["energy error [-]"] = [f"{e:.1e}" for e in conv.energy_error]
    return df


def option_table(opts: dict[str, dict]):
    """:func:`option_effects` as a table."""
    import pandas as pd
    cols = dict(_ROW_LABELS, loop_loss="loop loss [-]", dissipated="dissipated [-]")
    df = pd.DataFrame.from_dict(opts, orient="index")[list(cols)].rename(columns=cols)
    df.index.name = "KL bow with"
    return df.round({"draw weight [lbf]": 2, "stored energy [ft-lb]": 2,
                     "arrow speed [ft/s]": 2, "efficiency [-]": 3, "loop loss [-]": 3,
                     "dissipated [-]": 3})


def arrow_sweep_table(sw: dict):
    """:func:`arrow_sweep` as a table."""
    import pandas as pd
    df = pd.DataFrame({"arrow speed [ft/s]": sw["speed_fps"], "efficiency [-]": sw["efficiency"],
                       "virtual mass K [gr]": sw["virtual_mass_gr"]},
                      index=pd.Index(sw["arrow_gr"].astype(int), name="arrow [gr]"))
    df = df.round({"arrow speed [ft/s]": 2, "efficiency [-]": 3, "virtual mass K [gr]": 0})
    return df.astype({"virtual mass K [gr]": int})


def string_mass_tables(sm: StringMassCheck):
    """:func:`string_mass_check` as two tables: the speed changes [%], and the energies (the
    efficiency with and without a third of the extra string on the arrow, the string's kinetic
    energy against the arrow's, what it would be with the tips at rest, the energy left in the
    limbs)."""
    import pandas as pd
    idx = pd.Index(np.round(sm.arrow_gr).astype(int), name="arrow [gr]")
    third = sm.extra_gr / 3.0
    speeds = pd.DataFrame({
        "arrow speed [ft/s]": sm.speed_fps,
        f"+{sm.extra_gr:.0f} gr string [%]": 100.0 * sm.string_change,
        f"+{third:.0f} gr arrow [%]": 100.0 * sm.third_on_arrow,
        f"+{third:.0f} gr arrow, constant K [%]": 100.0 * sm.constant_K}, index=idx).round(2)
    energies = pd.DataFrame({
        "efficiency [-]": sm.efficiency,
        f"efficiency, +{third:.0f} gr arrow [-]": sm.efficiency_third,
        "string KE / arrow KE [-]": sm.string_share,
        "(m_s/3)/m, tips at rest [-]": sm.tips_at_rest_share,
        "left in the limbs [-]": sm.limb_share}, index=idx).round(3)
    return speeds, energies


def flexible_table(fl: FlexibleString):
    """:func:`string_mass_flexible` as a table: a row per arrow and string model, a column per
    string mass [ft/s], and the fitted change per 100 gr of string [%]."""
    import pandas as pd
    rows, index = [], []
    for i, m in enumerate(fl.arrow_gr):
        for label, v, slope in (("straight", fl.straight_fps, fl.straight_slope),
                                ("flexible", fl.flexible_fps, fl.flexible_slope)):
            rows.append(list(v[i]) + [100.0 * slope[i]])
            index.append((int(round(m)), label))
    cols = [f"{s:.0f} gr string [ft/s]" for s in fl.string_gr] + ["per 100 gr [%]"]
    return pd.DataFrame(rows, columns=cols,
                        index=pd.MultiIndex.from_tuples(index, names=["arrow [gr]", "string"])
                        ).round(2)


def damping_tables(dc: DampingCheck):
    """:func:`damping_check` as three tables: the speed change by the damping at each
    resolution [%]; the energies at exit (fractions of the stored energy); and the independent
    check with a massless string [%]."""
    import pandas as pd
    arrows = [f"{m:.0f} gr" for m in dc.arrow_gr]
    change = pd.DataFrame({k: 100.0 * v for k, v in dc.resolution.items()},
                          index=pd.Index(arrows, name="speed change by damping [%]")).T
    change.index.name = "resolution"
    energy = pd.DataFrame({
        "dissipated": dc.dissipated,
        "arrow, no damping": dc.arrow[0], "arrow, damping": dc.arrow[1],
        "left in the limbs, no damping": dc.limbs[0], "left in the limbs, damping": dc.limbs[1]},
        index=pd.Index(arrows, name="energy at exit / stored energy [-]")).T
    energy.index.name = "energy"
    indep = pd.DataFrame({k: 100.0 * v for k, v in dc.independent.items()},
                         index=pd.Index([f"{m:.0f} gr" for m in dc.independent_arrow_gr],
                                        name="speed change by damping [%]")).T
    indep.index.name = "massless string, solver and damping law"
    return change.round(2), energy.round(3), indep.round(2)


def side_by_side_tables(sbs: dict[str, SideBySide]):
    """:func:`side_by_side` as four tables: the fitted simple model; the statics (draw weight
    and stored energy of both models, with the difference [%]); the arrow speeds and exit
    positions; the efficiencies and the energy left in the limbs."""
    import pandas as pd
    fit, stat, speed, energy = {}, {}, {}, {}
    for name, r in sbs.items():
        fit[name] = {"limb [gr]": r.limb_mass_gr, "M2 / limb [-]": r.M2_fraction,
                     "L20 / L1 [-]": r.L20_fraction}
        w, e = r.draw_weight_lbf, r.stored_energy_ftlb
        stat[name] = {("draw weight [lbf]", "simple"): w[0],
                      ("draw weight [lbf]", "detailed"): w[1],
                      ("draw weight [lbf]", "difference [%]"): 100 * r.difference("draw_weight_lbf"),
                      ("stored energy [ft-lb]", "simple"): e[0],
                      ("stored energy [ft-lb]", "detailed"): e[1],
                      ("stored energy [ft-lb]", "difference [%]"):
                          100 * r.difference("stored_energy_ftlb")}
        dv = r.difference("speed_fps")
        for j, m in enumerate(r.arrow_gr):
            key = (name, int(round(m)))
            speed[key] = {("arrow speed [ft/s]", "simple"): r.speed_fps[0, j],
                          ("arrow speed [ft/s]", "detailed"): r.speed_fps[1, j],
                          ("arrow speed [ft/s]", "difference [%]"): 100 * dv[j],
                          ("exit position [in]", "simple"): r.exit_in[0, j],
                          ("exit position [in]", "detailed"): r.exit_in[1, j]}
            energy[key] = {("efficiency [-]", "simple"): r.efficiency[0, j],
                           ("efficiency [-]", "detailed"): r.efficiency[1, j],
                           ("left in the limbs [-]", "simple"): r.limbs[0, j],
                           ("left in the limbs [-]", "detailed"): r.limbs[1, j]}
    fit = pd.DataFrame.from_dict(fit, orient="index").round(
        {"limb [gr]": 0, "M2 / limb [-]": 3, "L20 / L1 [-]": 3}).astype({"limb [gr]": int})
    stat = pd.DataFrame.from_dict(stat, orient="index").round(2)
    stat[[("draw weight [lbf]", "difference [%]"), ("stored energy [ft-lb]", "difference [%]")]] = \
        stat[[("draw weight [lbf]", "difference [%]"), ("stored energy [ft-lb]", "difference [%]")]].round(1)
    for df in (fit, stat):
        df.index.name = "bow"
    speed = pd.DataFrame.from_dict(speed, orient="index")
    energy = pd.DataFrame.from_dict(energy, orient="index").round(3)
    speed.index.names = energy.index.names = ["bow", "arrow [gr]"]
    speed = speed.round(2)
    speed[("arrow speed [ft/s]", "difference [%]")] = speed[("arrow speed [ft/s]", "difference [%]")].round(1)
    return fit, stat, speed, energy
