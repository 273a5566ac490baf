"""The chapter "Comparison with experiment": the lossless KL bow at 10 gr/lb, and the internal
friction (rate-independent hysteresis or viscous damping) that makes the detailed model shoot the
paper's measured 164 and 150 ft/s.

Friction.  The detailed model has two forms of internal friction (see
:mod:`bowlib.models.detailed`): ``[material] hysteresis = H``, rate independent, the fraction of
the draw energy a slow draw-and-let-down loop loses (the file's E describes the draw curve, so
the force-draw curve, the stored energy and the 10 gr/lb arrow do not change with H); and
``[material] damping = zeta``, viscous (Kelvin–Voigt), the damping ratio of the limb's first
mode.  :func:`fit_friction` finds the value that makes the model shoot a measured speed; it never
returns a negative friction: if the lossless model is already slower than the measurement, the
fit says so (``reachable = False``).

Every function returns plain numbers (SI inside, archers' units in keys that say so), which the
chapter prints and ``tests/test_studies.py`` asserts; the paper's values are in
:data:`PAPER_EXPERIMENT` and always shown beside ours, labelled as the paper's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import brentq

from .. import units as u
from ..bow import Bow, preset
from ..models import detailed as d
from ..models import simple
from ..shot import Shot
from ..statics import draw_curve

__all__ = ["PAPER_EXPERIMENT", "FRICTION_KINDS", "FrictionFit", "FrictionCurve", "with_friction",
           "friction_curve", "fit_friction", "energy_deficit", "Experiment", "experiment",
           "LimbStrain", "limb_strain", "plot_friction_fit", "lossless_table", "friction_table",
           "energy_table"]

N = d.DEFAULT_N       # bars per limb of every detailed shot here

# The paper's numbers.
# "Comparison with experimental data": the lossless KL model at 10 gr/lb, the best wood bow of an
# expert bowyer, less skilled bowyers (TBB 4), and the KL bow's strain.
PAPER_EXPERIMENT = {"lossless_10gpp_fps": 183.6, "expert_fps": 164.0, "less_skilled_fps": 150.0,
                    "kl_strain": 0.0083}


def _pct(ours: float, paper: float) -> float:
    return 100.0 * (ours / paper - 1.0)



# --- friction ------------------------------------------------------------------------------------

FRICTION_KINDS = {
    "hysteresis": ("[material] hysteresis", 0.9),
    "damping": ("[material] damping", 0.99),
}


def with_friction(bow: Bow, kind: str, value: float) -> Bow:
    """``bow`` with ``[material] hysteresis`` or ``[material] damping`` set to ``value``."""
    if kind not in FRICTION_KINDS:
        raise ValueError(f"kind: 'hysteresis' or 'damping', got {kind!r}")
    return bow.replace(material={kind: float(value)})


@dataclass(frozen=True)
class FrictionCurve:
    """Arrow speed against one friction parameter (one vectorised batch of detailed shots).

    Attributes
    ----------
    kind : str
        ``"hysteresis"`` (H [-]) or ``"damping"`` (zeta [-]).
    values : ndarray
        The parameter values.
    speed : ndarray
        Arrow speed [m/s].
    efficiency : ndarray
        Arrow energy over stored energy [-].
    dissipated : ndarray
        Energy lost to friction by arrow exit (drawing included), fraction of the stored
        energy [-].
    arrow_mass : float
        [kg]
    """

    kind: str
    values: np.ndarray
    speed: np.ndarray
    efficiency: np.ndarray
    dissipated: np.ndarray
    arrow_mass: float


def friction_curve(bow: Bow, kind: str, values: Sequence[float],
                   arrow_mass: float | None = None, n: int = N) -> FrictionCurve:
    """Shoot ``bow`` with each friction value (detailed model, one batch)."""
    m = bow.arrow.mass if arrow_mass is None else float(arrow_mass)
    vals = np.asarray(values, dtype=float)
    shots = d.shoot_many([with_friction(bow, kind, v) for v in vals], [m] * len(vals), n=n,
                         record=False)
    return FrictionCurve(kind=kind, values=vals,
                         speed=np.array([s.arrow_speed for s in shots]),
                         efficiency=np.array([s.efficiency for s in shots]),
                         dissipated=np.array([s.energy_balance["dissipated"] / s.stored_energy
                                              for s in shots]),
                         arrow_mass=m)


@dataclass(frozen=True)
class FrictionFit:
    """The internal friction that makes the detailed model shoot a measured arrow speed.

    Attributes
    ----------
    kind : str
        ``"hysteresis"`` or ``"damping"``.
    target : float
        The measured speed [m/s].
    lossless : Shot
        The shot without friction.
    value : float
        The fitted H or zeta [-]; NaN when the lossless model is already slower than the target
        (``reachable`` False: no friction can match, it would have to be negative).
    shot : Shot or None
        The shot with the fitted friction (None when not reachable).
    """

    kind: str
    target: float
    lossless: Shot
    value: float
    shot: Shot | None = field(repr=False)

    @property
    def reachable(self) -> bool:
        return self.shot is not None

    @property
    def shortfall(self) -> float:
        """Lossless speed minus the target [m/s] (negative: the model is too slow)."""
        return self.lossless.arrow_speed - self.target

    @property
    def efficiency(self) -> float:
        """Efficiency with the fitted friction [-] (NaN if not reachable)."""
        return self.shot.efficiency if self.shot is not None else math.nan

    @property
    def dissipated(self) -> float:
        """Energy lost to friction by arrow exit, fraction of the stored energy [-]."""
        if self.shot is None:
            return math.nan
        return self.shot.energy_balance["dissipated"] / self.shot.stored_energy


def fit_friction(bow: Bow, target_speed: float, kind: str = "hysteresis",
                 arrow_mass: float | None = None, n: int = N, xtol: float = 1e-6) -> FrictionFit:
    """The H (or zeta) with which the detailed model shoots ``target_speed`` [m/s].

    Parameters
    ----------
    bow : Bow
        The design, its own friction ignored (set to 0 first).
    target_speed : float
        Measured arrow speed [m/s].
    kind : {"hysteresis", "damping"}
    arrow_mass : float, optional
        [kg]; default ``bow.arrow.mass``.

    Returns
    -------
    FrictionFit
        ``value`` NaN and ``reachable`` False if the lossless model is not faster than the
        target.

    Raises
    ------
    ValueError
        Unknown kind, a non-positive target, or a target slower than the model with the
        largest friction the file accepts.
    """
    if kind not in FRICTION_KINDS:
        raise ValueError(f"kind: 'hysteresis' or 'damping', got {kind!r}")
    if not (math.isfinite(target_speed) and target_speed > 0):
        raise ValueError(f"target_speed: must be positive, got {target_speed!r} m/s")
    key, hi = FRICTION_KINDS[kind]
    m = bow.arrow.mass if arrow_mass is None else float(arrow_mass)
    base = bow.replace(material=dict(hysteresis=0.0, damping=0.0))
    lossless = d.shoot(base, m, n=n)
    if lossless.arrow_speed <= target_speed:
        return FrictionFit(kind=kind, target=float(target_speed), lossless=lossless,
                           value=math.nan, shot=None)

    def gap(x):
        return d.shoot(with_friction(base, kind, x), m, n=n).arrow_speed - target_speed

    if gap(hi) > 0:
        raise ValueError(f"target_speed: {target_speed / u.FPS:.1f} ft/s is slower than the "
                         f"model with {key} = {hi:g}")
    value = float(brentq(gap, 0.0, hi, xtol=xtol, rtol=1e-10))
    return FrictionFit(kind=kind, target=float(target_speed), lossless=lossless, value=value,
                       shot=d.shoot(with_friction(base, kind, value), m, n=n))


def energy_deficit(lossless_speed: float, measured_speed: float) -> float:
    """The fraction of the lossless arrow energy a measured speed lacks, 1 − (v/v0)² [-]: the
    friction loss if friction took energy from the arrow alone (a model-free estimate)."""
    return 1.0 - (measured_speed / lossless_speed) ** 2


# --- "Comparison with experiment" -----------------------------------------------------------------

@dataclass(frozen=True)
class LimbStrain:
    """Surface strain along the limb at full draw (exact statics).

    Attributes
    ----------
    s : ndarray
        Joint positions, fraction of the working limb [-].
    strain : ndarray
        Surface strain [-].
    maximum, at_riser : float
        Largest strain and the strain at the riser end [-].
    s_max : float
        Where the largest strain is [-].
    """

    s: np.ndarray
    strain: np.ndarray
    maximum: float
    at_riser: float
    s_max: float

    def where(self, value: float) -> float:
        """First position (fraction of the limb) where the strain reaches ``value`` [-] (NaN if
        it never does)."""
        above = np.nonzero(self.strain >= value)[0]
        if len(above) == 0:
            return math.nan
        i = int(above[0])
        if i == 0:
            return float(self.s[0])
        return float(np.interp(value, self.strain[i - 1:i + 1], self.s[i - 1:i + 1]))


def limb_strain(bow: Bow, n: int = 96) -> LimbStrain:
    """Surface strain at each joint of an ``n``-bar chain at full draw."""
    c = draw_curve(bow, n=n, points=9)
    st = c.chain.strain(c.theta[-1])
    s = c.chain.s_joint / bow.limb_length
    i = int(np.argmax(st))
    return LimbStrain(s=s, strain=st, maximum=float(st[i]), at_riser=float(st[0]),
                      s_max=float(s[i]))


@dataclass(frozen=True)
class Experiment:
    """The chapter "Comparison with experiment" in numbers.

    Attributes
    ----------
    bow : Bow
        The KL bow.
    detailed : Shot
        Lossless detailed model, arrow of 10 gr per lbf of its draw weight.
    detailed_converged_fps : float
        The same, Richardson-extrapolated from n = 16 and 32 bars [ft/s].
    simple : Shot
        The simple model, arrow of 10 gr per lbf of *its* draw weight (as the paper).
    fits : dict
        ``{"expert": {"hysteresis": FrictionFit, "damping": FrictionFit}, "less_skilled": ...}``.
    curves : dict
        ``{"hysteresis": FrictionCurve, "damping": FrictionCurve}`` for the figure.
    strain : LimbStrain
    """

    bow: Bow
    detailed: Shot
    detailed_converged_fps: float
    simple: Shot
    fits: dict
    curves: dict
    strain: LimbStrain


TARGETS = {"expert": PAPER_EXPERIMENT["expert_fps"],
           "less_skilled": PAPER_EXPERIMENT["less_skilled_fps"]}


def experiment(bow: Bow | None = None, n: int = N,
               hysteresis_values=(0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45),
               damping_values=(0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)) -> Experiment:
    """Lossless KL speeds at 10 gr/lb (detailed and simple model), the friction that gives the
    expert's 164 ft/s and the less skilled bowyers' 150 ft/s, and the strain of the KL bow."""
    from .detailed_model import richardson
    bow = preset("kl") if bow is None else bow
    weight = draw_curve(bow, n=n, points=d.CURVE_POINTS).draw_weight
    m10 = 10.0 * weight / u.LBF * u.GR
    lossless = d.shoot(bow, m10, n=n)
    fine = d.shoot(bow, m10, n=2 * n)
    conv = richardson(lossless.arrow_speed, fine.arrow_speed) / u.FPS
    params = simple.parameters(bow)
    w_simple = simple.static_curve(bow, params, points=3).draw_weight
    s_simple = simple.shoot(bow, 10.0 * w_simple / u.LBF * u.GR, params=params)
    fits = {name: {kind: fit_friction(bow, v * u.FPS, kind, m10, n=n)
                   for kind in FRICTION_KINDS}
            for name, v in TARGETS.items()}
    curves = {"hysteresis": friction_curve(bow, "hysteresis", hysteresis_values, m10, n),
              "damping": friction_curve(bow, "damping", damping_values, m10, n)}
    return Experiment(bow=bow, detailed=lossless, detailed_converged_fps=float(conv),
                      simple=s_simple, fits=fits, curves=curves, strain=limb_strain(bow))


def plot_friction_fit(curve: FrictionCurve, fits: Sequence[FrictionFit] = (),
                      targets: dict | None = None, ax=None):
    """Arrow speed against the friction parameter, the measured speeds as horizontal lines and
    the fitted values marked.  Returns the axes."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    label = {"hysteresis": "hysteresis H (loop loss of a slow draw)",
             "damping": "damping ratio ζ of the first limb mode"}[curve.kind]
    ax.plot(curve.values, curve.speed / u.FPS, "o-", color="C0", ms=4,
            label="detailed model, KL bow")
    targets = targets or {}
    for k, (name, v) in enumerate(targets.items()):
        ax.axhline(v, color=f"C{k + 1}", ls="--", lw=1, label=f"{name}: {v:g} ft/s (paper)")
    for k, fit in enumerate(fits):
        if fit.reachable:
            ax.plot([fit.value], [fit.shot.arrow_speed / u.FPS], "D", color=f"C{k + 1}", ms=8)
            ax.annotate(f"{fit.value:.3f}", (fit.value, fit.shot.arrow_speed / u.FPS),
                        xytext=(6, 6), textcoords="offset points", fontsize=9)
    ax.set_xlabel(label)
    ax.set_ylabel("arrow speed [ft/s]")
    ax.legend(fontsize=8)
    return ax


# --- the chapter's tables (pandas DataFrames, units in the headers) ------------------------------

PAPER_LABEL = "paper (Baugh 2011)"
FIT_LABELS = {"expert": "expert bowyer", "less_skilled": "less skilled bowyers"}


def lossless_table(exp: Experiment):
    """The lossless KL bow at 10 gr per lbf of each model's own draw weight: arrow, draw
    weight and speed of bowlib's models, the paper's 183.6 ft/s in its own column and the
    difference from it [%] (the converged row has the speed only)."""
    import pandas as pd
    det, sim = exp.detailed, exp.simple
    paper = PAPER_EXPERIMENT["lossless_10gpp_fps"]
    rows = {f"detailed, n = {N}": (det.arrow_mass / u.GR, det.draw_weight / u.LBF,
                                   det.arrow_speed / u.FPS),
            "detailed, n → ∞": (math.nan, math.nan, exp.detailed_converged_fps),
            "simple": (sim.arrow_mass / u.GR, sim.draw_weight / u.LBF, sim.arrow_speed / u.FPS)}
    df = pd.DataFrame.from_dict(rows, orient="index",
                                columns=["arrow [gr]", "draw weight [lbf]", "speed [ft/s]"])
    df[f"{PAPER_LABEL} [ft/s]"] = paper
    df["vs paper [%]"] = 100.0 * (df["speed [ft/s]"] / paper - 1.0)
    df.index.name = "bowlib model, no friction"
    df = df.round({"arrow [gr]": 1, "draw weight [lbf]": 2, "speed [ft/s]": 1,
                   "vs paper [%]": 2})
    return df.astype({"arrow [gr]": object, "draw weight [lbf]": object}).fillna("")


def friction_table(exp: Experiment):
    """The friction that gives each measured speed: the paper's speeds (from TBB 4), the fitted
    H and zeta, and the model-free estimate 1 − (v/v0)² [-]."""
    import pandas as pd
    rows = {}
    for key, label in FIT_LABELS.items():
        fh, fz = exp.fits[key]["hysteresis"], exp.fits[key]["damping"]
        rows[label] = {f"measured, {PAPER_LABEL} [ft/s]": fh.target / u.FPS,
                       "hysteresis H [-]": fh.value, "damping ζ [-]": fz.value,
                       "1 − (v/v₀)² [-]": energy_deficit(exp.detailed.arrow_speed, fh.target)}
    df = pd.DataFrame.from_dict(rows, orient="index")
    df.index.name = "bow"
    return df.round({f"measured, {PAPER_LABEL} [ft/s]": 1, "hysteresis H [-]": 3,
                     "damping ζ [-]": 3, "1 − (v/v₀)² [-]": 3})


ENERGY_COLUMNS = {"arrow": "arrow", "string_kinetic": "string", "limb_kinetic": "limb KE",
                  "potential": "potential", "dissipated": "friction"}


def energy_table(exp: Experiment):
    """Where the energy is at arrow exit, fractions of the stored energy [-]: the lossless
    shot and each fit (its arrow column is the efficiency, its friction column the energy
    lost by exit, drawing included)."""
    import pandas as pd
    cases = {("lossless", ""): exp.detailed}
    for key, label in FIT_LABELS.items():
        for kind in FRICTION_KINDS:
            cases[(label, kind)] = exp.fits[key][kind].shot
    rows = {c: {v: s.energy_balance[k] / s.stored_energy for k, v in ENERGY_COLUMNS.items()}
            for c, s in cases.items()}
    df = pd.DataFrame.from_dict(rows, orient="index")
    df.index.names = ["bow", "friction"]
    df.columns.name = "at exit / stored energy [-]"
    return df.round(3)
