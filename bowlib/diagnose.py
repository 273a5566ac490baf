"""When simulation and recordings differ: locate the mismatch, name the missing physics, fit it.

The diagnosis compares a bow file with a :class:`~bowlib.recording.Recording` (force-draw curve,
optional let-down curve, chronograph speeds) through the detailed model:

1. **Does the recording belong to the file at all?**  Checks that need no model: a bow's draw
   force rises with the draw; a heavier arrow is never faster than a lighter one; no arrow leaves
   with more kinetic energy than the recorded force-draw curve stores; and the modulus factor that
   matches the recorded forces is within :data:`E_RANGE`.  A recording that fails one gets the
   verdict ``mismatch`` and a plain sentence, never an effect.
2. **Calibrate** what a design file cannot know exactly: the limb's modulus (a factor ``f`` on
   E scales every static force by ``f`` and every arrow speed by ``√f`` exactly, so it is fitted
   jointly with every model at no cost), and the *nuisances* of :data:`NUISANCES` — the brace
   height (a bowyer knows it to about ±1/16 in) and the limb's density (±3 %) — marginalised
   with Gaussian priors (1σ half of those ranges) through their linear effect on every prediction.
   They are reported in ``calibrated`` and never taken for physics.
3. **Locate** the mismatch of the baseline (E calibrated on the force-draw curve): per channel
   (force-draw near brace, middle, near full draw; let-down; chronograph, light to heavy arrows),
   in units and in standard deviations of the recording's noise.
4. **Try each candidate effect** of :data:`DEFAULT_EFFECTS` — ``hysteresis`` (rate-independent
   internal friction), ``damping`` (viscous internal friction), ``string_elasticity``,
   ``string_mass``, ``limb_set`` — fitting its parameter with ``f`` and the nuisances.  Each
   effect's predictions are computed exactly on a grid of its parameter and interpolated between
   (a cubic spline); effects combine additively (forces) and multiplicatively (speeds), and every
   fit is corrected by an exact simulation at its best parameters and re-fitted.
5. **Rank** by the Bayesian information criterion BIC = χ² + k·ln N (k fitted parameters, E and
   the effects'; N data points): the verdict is the best single effect if it beats the baseline
   by more than :data:`DECISIVE` (Kass & Raftery's "very strong" evidence is ΔBIC > 10), else
   ``none``.  **Forward selection:** then each other effect is added to it (and to any single
   within :data:`TIE` of it); a pair is kept only if it beats the single by more than
   :data:`DECISIVE` too, else the single is kept and the report says so.  Candidates within
   :data:`TIE` of each other are reported as explaining the data about equally, with the
   measurement that would tell them apart; the two kinds of friction always are when there is no
   let-down curve (only a slow let-down separates them: hysteresis puts it below the draw curve,
   viscous damping does not; their speed signatures depend on the damping law).
6. **Goodness of fit:** after the final model, each channel's χ² is tested against its number of
   points (p < :data:`SIGNIFICANT`: ``explained: false``, and the explanation says what remains,
   where and how large); residuals beyond :data:`MISMATCH_Z` σ rms in a channel mean the
   recording does not belong to the file (``mismatch``).

Noise: the recording's 1σ per force reading and per speed, plus a model error
(:data:`MODEL_FORCE_ERROR` per force, :data:`MODEL_SPEED_ERROR` on each arrow's mean speed,
relative), so that the differences between one simulator and another are not taken for physics.
The chronograph enters χ² as each arrow's mean speed, with the model error common to its shots.
The speed model error is what two independent simulators of the same bow differ by:
``python -m bowlib.check.model_error`` re-derives it (the rms relative difference between the
detailed model's speeds, as this diagnosis computes them, and the independent mass-spring
solver's with a flexible string, over the trial's designs and arrows); re-run it whenever the
detailed model's defaults change (e.g. its string model) and put the value it prints here.
Predictions use the detailed model's own defaults (its string model, time step, method) and its
default number of bars per limb with twice that for a Richardson extrapolation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import least_squares
from scipy.stats import chi2 as chi2_dist

from . import units as u
from .bow import Bow, BowFileError
from .recording import Recording, RecordingError
from .statics import StaticsError, draw_curve

__all__ = ["Diagnosis", "Candidate", "EFFECTS", "DEFAULT_EFFECTS", "NUISANCES", "diagnose",
           "DECISIVE", "TIE", "SIGNIFICANT", "MISMATCH_Z", "E_RANGE", "MODEL_SPEED_ERROR",
           "MODEL_FORCE_ERROR", "plot_residuals"]

DECISIVE = 10.0            # ΔBIC a model must win by (over the baseline, or a pair over its single)
TIE = 4.0                  # candidates closer than this explain the data about equally
SIGNIFICANT = 1e-3         # a channel's χ² p-value below this: residuals remain (not explained)
MISMATCH_Z = 5.0           # rms residual of a channel (in σ) after the final model beyond which
                           # the recording does not belong to the file
E_RANGE = (1 / 1.6, 1.6)   # the modulus factor a calibration may find; beyond it the recorded
                           # forces belong to another bow (or the file's dimensions are far off)
MODEL_FORCE_ERROR = 0.002  # relative model error of a static force (0.2 %)
# Relative model error of an arrow's mean speed: what two independent flexible-string simulators
# of the same bow differ by.  `python -m bowlib.check.model_error` (the detailed model with its
# default flexible string, Richardson-extrapolated as here, against the mass-spring solver, 24
# bars, 12 string segments; the blind trial's family of designs, arrows of 7-16 gr/lb) measures
# 0.13 % rms (mean -0.12 %, 0.32 % at most) on 12 designs x 4 arrows; VirtualBow 0.9.1, an
# outside finite-element simulator, differs from the default detailed model by 0.29 % (median)
# and 0.82 % (worst) over 30 shots of 10 random designs (tests/test_flexible_string.py).  The
# error is set to cover the outside simulator, not only our own two: 0.6 %.  (With the straight
# string the two simulators differed by 0.59 % rms, 2.3 % at most.)  Re-run the measurement
# when the detailed model's defaults change.
MODEL_SPEED_ERROR = 0.006
CURVE_N = 48               # bars per limb for the static curves


def _levels() -> tuple[int, int]:
    """Bars per limb of the speeds: the detailed model's default and twice that, Richardson-
    extrapolated (the chain's speed error is O(n^-2); at 16 and 32 bars within ~0.01 % of
    n -> inf for the KL bow, where 16 bars alone are 0.1-0.5 % slow)."""
    from .models import detailed
    return (detailed.DEFAULT_N, 2 * detailed.DEFAULT_N)


@dataclass(frozen=True)
class Effect:
    """A candidate physical effect with one parameter."""

    name: str
    parameter: str                       # name in the report, with its unit
    nodes: Callable[[Bow], np.ndarray]
    apply: Callable[[Bow, float, Bow], Bow]   # (bow, value, reference bow) -> bow
    describe: str                        # what was left out, in words
    static: bool                         # does it change the draw / let-down curves?


_TENSION_CACHE: dict[int, float] = {}
MIN_STRAIN = 1e-3          # brace strain below which the string is simulated as inextensible


def _brace_tension(bow: Bow) -> float:
    key = hash(bow)
    if key not in _TENSION_CACHE:
        if len(_TENSION_CACHE) > 256:
            _TENSION_CACHE.clear()
        _TENSION_CACHE[key] = draw_curve(bow, points=2).brace_tension
    return _TENSION_CACHE[key]


def _with_brace_strain(bow: Bow, strain: float, ref: Bow) -> Bow:
    """The bow with a string that stretches by ``strain`` under the reference bow's brace
    tension.  Below :data:`MIN_STRAIN` the string is taken as inextensible (a stiffer elastic
    string changes nothing measurable and would need a time step too small to simulate)."""
    if strain < MIN_STRAIN:
        return bow
    return bow.replace(string=dict(EA=_brace_tension(ref) / float(strain)))


EFFECTS: dict[str, Effect] = {
    "hysteresis": Effect(
        "hysteresis", "hysteresis",
        lambda bow: np.array([0.0, 0.03, 0.06, 0.1, 0.15, 0.2, 0.28, 0.36, 0.45]),
        lambda bow, x, ref: bow.replace(material=dict(hysteresis=float(x))),
        "rate-independent internal friction in the limbs (hysteresis): part of the energy the "
        "archer puts in is lost in the wood, so a slow let-down curve lies below the draw curve "
        "and every arrow is slower than the lossless model says", True),
    "damping": Effect(
        "damping", "damping_ratio",
        lambda bow: np.array([0.0, 0.01, 0.025, 0.05, 0.08, 0.12, 0.18, 0.25, 0.35]),
        lambda bow, x, ref: bow.replace(material=dict(damping=float(x))),
        "viscous internal friction (Kelvin-Voigt damping): the limbs lose energy in proportion "
        "to their bending rate, so the shot loses speed but a slow let-down shows no loop",
        False),
    "string_elasticity": Effect(
        "string_elasticity", "brace_strain",
        lambda bow: np.array([0.0, 0.003, 0.006, 0.01, 0.015, 0.02, 0.03, 0.045]),
        _with_brace_strain,
        "the string stretches: the file treats it as inextensible (or stiffer than it is), so "
        "the limbs bend less at full draw and part of the energy stays in the vibrating string",
        True),
    "string_mass": Effect(
        "string_mass", "extra_string_mass_gr",
        lambda bow: np.array([0.0, 20.0, 45.0, 75.0, 110.0, 150.0, 200.0, 260.0]),
        lambda bow, x, ref: bow.replace(string=dict(mass=bow.string.mass + float(x) * u.GR)),
        "more mass moves with the string than the file says (a heavier string, serving, nock, "
        "silencers): it takes kinetic energy the arrow would have had, most for light arrows",
        False),
    "limb_set": Effect(
        "limb_set", "set_in",
        lambda bow: np.array([-3.0, -2.0, -1.25, -0.6, 0.0, 0.6, 1.25, 2.0, 3.0]) *
        min(1.0, 0.75 * bow.brace / (3.0 * u.IN)),
        lambda bow, x, ref: bow.replace(limb=dict(set=float(x) * u.IN)),
        "the unstrung limbs are not straight: string follow (set, positive) or reflex "
        "(negative) changes the shape of the force-draw curve, most near brace", True),
}

# Tried unless asked otherwise: both kinds of friction, the string's stretch and mass, set.
DEFAULT_EFFECTS = ("hysteresis", "damping", "string_elasticity", "string_mass", "limb_set")
FRICTION = ("hysteresis", "damping")


@dataclass(frozen=True)
class Nuisance:
    """What a bowyer knows only roughly: calibrated with a Gaussian prior of width ``sigma``."""

    name: str
    sigma: float                          # prior 1σ, in the report's unit
    unit: str
    apply: Callable[[Bow, float], Bow]    # (bow, offset in the report's unit) -> bow
    describe: str


NUISANCES: dict[str, Nuisance] = {
    # a bowyer's "±1/16 in" and "±3 %" are read as the range the value is known within, about
    # two standard deviations: the priors' 1σ are half of them
    "brace_in": Nuisance(
        "brace_in", 1.0 / 32.0, "in",
        lambda bow, x: bow.replace(brace=bow.brace + float(x) * u.IN),
        "brace height (measured to about ±1/16 in)"),
    "limb_density": Nuisance(
        "limb_density", 0.015, "",
        lambda bow, x: bow.replace(material=dict(density=bow.material.density * (1 + float(x)))),
        "limb density, relative (limb mass known to about ±3 %)"),
}


# --- data and forward model -----------------------------------------------------------------------

@dataclass(frozen=True)
class _Data:
    """The recording as one vector: forces, let-down forces, each distinct arrow's mean speed."""

    z: np.ndarray            # data [N, N, m/s]
    s: np.ndarray            # 1σ, model error included
    speed: np.ndarray        # mask: which entries are speeds
    nf: int
    nl: int
    masses: np.ndarray       # distinct arrow masses [kg]
    group: np.ndarray        # index of each shot's arrow among them
    count: np.ndarray        # shots per distinct arrow
    n_points: int            # forces + let-down forces + shots (the N of BIC)


def _data(rec: Recording) -> _Data:
    for name, value in (("uncertainty.force_lbf", rec.sigma_force),
                        ("uncertainty.speed_fps", rec.sigma_speed)):
        if not (math.isfinite(value) and value > 0):
            raise RecordingError(f"{name}: must be a positive finite number, got {value!r}")
    # hypot, not the root of squares: no overflow whatever the noise given
    sf = np.hypot(rec.sigma_force, MODEL_FORCE_ERROR * rec.force)
    parts_z, parts_s = [rec.force], [sf]
    nl = 0
    if rec.has_letdown:
        parts_z.append(rec.letdown_force)
        parts_s.append(np.hypot(rec.sigma_force, MODEL_FORCE_ERROR * rec.letdown_force))
        nl = rec.letdown_force.size
    masses, group, count = np.unique(rec.arrow_mass, return_inverse=True, return_counts=True)
    mean = np.bincount(group, rec.speed) / count
    # the model error is the same for every shot of one arrow: it is added to the error of the
    # arrow's mean speed, not to each shot's
    sg = np.hypot(rec.sigma_speed / np.sqrt(count), MODEL_SPEED_ERROR * mean)
    parts_z.append(mean)
    parts_s.append(sg)
    z, s = np.concatenate(parts_z), np.concatenate(parts_s)
    speed = np.zeros(z.size, dtype=bool)
    speed[-masses.size:] = True
    return _Data(z, s, speed, rec.force.size, nl, masses, group, count,
                 rec.force.size + nl + rec.speed.size)


@dataclass(frozen=True)
class _Pred:
    """Predictions at the recording's points for E = E_file·f0, in the fit's space: forces and
    let-down forces [N], log of each distinct arrow's speed [log m/s]."""

    t: np.ndarray
    failures: tuple[str, ...] = ()
    coarse: np.ndarray | None = None      # the same at the first level alone


def _predict(bow: Bow, rec: Recording, data: _Data, levels: tuple[int, ...],
             correction: np.ndarray | None = None) -> _Pred:
    """Forces and log speeds.  Speeds: Richardson extrapolation over the bar counts ``levels``
    (two of them), or the one level plus ``correction`` (the discretisation correction of the log
    speeds measured on a nearby design).  The detailed model runs with its own defaults."""
    from .models import detailed
    from .statics import letdown_curve

    draws = rec.draw
    if rec.has_letdown:
        draws = np.union1d(draws, rec.letdown_draw)
    grid = np.union1d([bow.brace], draws[draws > bow.brace + 1e-9])
    curve = draw_curve(bow, n=CURVE_N, draws=grid)

    def at(x, y):
        out = np.interp(x, grid, y)
        out[x <= bow.brace] = 0.0
        return out

    parts = [at(rec.draw, curve.force)]
    if rec.has_letdown:
        parts.append(at(rec.letdown_draw, letdown_curve(curve)))
    masses = data.masses
    runs = [detailed.shoot_many([bow] * len(masses), list(masses), n=n, record=False,
                                errors="return") for n in levels]
    logv = np.empty(masses.size)
    coarse = np.empty(masses.size)
    failures = []
    for i, m in enumerate(masses):
        shots = [run[i] for run in runs]
        bad = [s for s in shots if isinstance(s, Exception)]
        if bad:
            logv[i] = coarse[i] = np.nan
            failures.append(f"{m / u.GR:g} gr: {bad[0]}")
            continue
        coarse[i] = math.log(shots[0].arrow_speed)
        if len(shots) == 2:
            v1, v2 = shots[0].arrow_speed, shots[1].arrow_speed
            v = v2 + (v2 - v1) / ((levels[1] / levels[0]) ** 2 - 1.0)
            logv[i] = math.log(v)
        else:
            logv[i] = coarse[i]
    forces = np.concatenate(parts)
    t = np.concatenate([forces, logv])
    if correction is not None:
        t = t + correction
    return _Pred(t, tuple(failures), np.concatenate([forces, coarse]))


def _observe(t: np.ndarray, f: float, data: _Data) -> np.ndarray:
    """Model values from fit-space predictions for the E factor f."""
    return np.where(data.speed, math.sqrt(f) * np.exp(np.where(data.speed, t, 0.0)), f * t)


# --- the fit of one model -------------------------------------------------------------------------

@dataclass
class _Surrogate:
    """Predictions as a function of the effects' parameters and the nuisances (fit space)."""

    t0: np.ndarray
    splines: dict                        # effect -> (nodes, CubicSpline of t - t0)
    jn: np.ndarray                       # (n_nuisances, len) change per prior σ

    def t(self, effects, xs, nu, offset=None):
        t = self.t0 + nu @ self.jn
        for e, x in zip(effects, xs):
            t = t + self.splines[e][1](x)
        return t if offset is None else t + offset


@dataclass
class _Fit:
    effects: tuple[str, ...]
    x: np.ndarray                        # effect parameters
    x_sigma: np.ndarray
    f: float
    f_sigma: float
    nu: np.ndarray                       # nuisances, in prior σ
    nu_sigma: np.ndarray
    chi2: float                          # data χ² (without the nuisances' prior terms)
    t: np.ndarray                        # fit-space predictions at the optimum (nuisances in)
    exact: bool = True


def _solve(sur: _Surrogate, effects: tuple[str, ...], data: _Data, starts: list,
           offset: np.ndarray | None = None) -> _Fit:
    """Least squares over log f, the effects' parameters (scaled to [0, 1] over their grids)
    and the nuisances (in prior σ, with their prior terms), from several starts."""
    k, m = len(effects), sur.jn.shape[0]
    lo = np.array([sur.splines[e][0][0] for e in effects])
    hi = np.array([sur.splines[e][0][-1] for e in effects])
    span = hi - lo

    def split(p):
        return math.exp(p[0]), lo + p[1:1 + k] * span, p[1 + k:]

    def resid(p):
        f, xs, nu = split(p)
        y = _observe(sur.t(effects, xs, nu, offset), f, data)
        return np.concatenate([(data.z - y) / data.s, nu])

    lb = np.concatenate([[math.log(0.2)], np.zeros(k), np.full(m, -10.0)])
    ub = np.concatenate([[math.log(5.0)], np.ones(k), np.full(m, 10.0)])
    best = None
    for xs0 in starts:
        u0 = (np.asarray(xs0, dtype=float) - lo) / np.where(span > 0, span, 1.0)
        p0 = np.concatenate([[0.0], np.clip(u0, 0.0, 1.0), np.zeros(m)])
        try:
            r = least_squares(resid, p0, bounds=(lb, ub), method="trf", x_scale=1.0,
                              diff_step=1e-6, xtol=1e-10, ftol=1e-12, max_nfev=400)
        except ValueError:
            continue
        if best is None or r.cost < best.cost:
            best = r
    # the covariance from a central-difference Jacobian at the optimum (least_squares' own may
    # be stale when it stops at its start)
    p_opt = best.x
    J = np.empty((best.fun.size, p_opt.size))
    for i in range(p_opt.size):
        h = np.zeros_like(p_opt)
        h[i] = 1e-5
        J[:, i] = (resid(p_opt + h) - resid(p_opt - h)) / 2e-5
    cov = np.linalg.pinv(J.T @ J)
    sig = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    f, xs, nu = split(best.x)
    t = sur.t(effects, xs, nu, offset)
    r = (data.z - _observe(t, f, data)) / data.s
    return _Fit(effects, xs, sig[1:1 + k] * span, f, f * sig[0], nu, sig[1 + k:],
                float(np.sum(r * r)), t)


def _apply(bow0: Bow, effects: Sequence[str], xs: Sequence[float]) -> Bow:
    bow = bow0
    for e, x in sorted(zip(effects, xs), key=lambda ex: ex[0] == "string_elasticity"):
        if x != 0.0:
            bow = EFFECTS[e].apply(bow, x, bow0)
    return bow


def _fit_model(sur: _Surrogate, effects: tuple[str, ...], data: _Data, starts: list,
               exact: Callable, rounds: int) -> _Fit | None:
    """Fit on the surrogate, then correct it by exact simulations at the best parameters
    (``rounds`` times) and re-fit."""
    fit = _solve(sur, effects, data, starts)
    offset = None
    for _ in range(rounds):
        t_exact = exact(effects, fit.x)
        if t_exact is None:
            return None
        offset = t_exact - sur.t(effects, fit.x, np.zeros(sur.jn.shape[0]))
        fit = _solve(sur, effects, data, [fit.x], offset)
    return fit


def _channel_fit(fit: _Fit, rec: Recording, data: _Data) -> dict:
    """Per channel: residuals (data − model, archers' units; per shot for the chronograph), rms,
    χ² (each arrow's mean speed for the chronograph), its points and its p-value."""
    y = _observe(fit.t, fit.f, data)
    r = (data.z - y) / data.s
    nf, nl = data.nf, data.nl
    chans = {"force_draw": (rec.force - y[:nf], r[:nf], u.LBF, "lbf")}
    if rec.has_letdown:
        chans["let_down"] = (rec.letdown_force - y[nf:nf + nl], r[nf:nf + nl], u.LBF, "lbf")
    v = y[data.speed]
    chans["chronograph"] = (rec.speed - v[data.group], r[data.speed], u.FPS, "ft/s")
    out = {}
    for ch, (res, z, unit, name) in chans.items():
        c2 = float(np.sum(z * z))
        out[ch] = {"rms": float(np.sqrt(np.mean(res**2)) / unit), "unit": name, "chi2": c2,
                   "n": int(z.size), "p": float(chi2_dist.sf(c2, z.size)),
                   "rms_sigma": float(math.sqrt(c2 / z.size)),
                   "residuals": [float(x) for x in res / unit]}
    return out


@dataclass(frozen=True)
class Candidate:
    """One model tried (a single effect or a pair): its fitted parameters, χ², BIC and fit."""

    effect: str                  # "none", an effect, or "a+b" for a pair
    parameters: dict
    chi2: float
    k: int
    score: float                 # BIC, lower is better
    rms_before: dict
    rms_after: dict
    fit: dict = field(repr=False)
    effects: tuple[str, ...] = ()
    profile: tuple = field(repr=False, default=())


@dataclass(frozen=True)
class Diagnosis:
    """What the diagnosis found.  :meth:`to_json` gives the CLI's ``--json`` keys."""

    verdict: str
    explanation: str
    calibrated: dict
    candidates: tuple[Candidate, ...]
    fit_before: dict
    fit_after: dict
    mismatch: dict
    ambiguous: tuple[str, ...]
    distinguish: str
    n_points: int
    noise: dict
    effects: tuple[str, ...] = ()
    explained: bool = True
    goodness_of_fit: dict = field(default_factory=dict)
    mismatch_reason: str = ""

    def to_json(self) -> dict:
        def strip(fit):
            return {ch: dict(d) for ch, d in fit.items()}
        base = next((x for x in self.candidates if x.effect == "none"), None)
        return {
            "verdict": self.verdict,
            "effects": list(self.effects),
            "explained": self.explained,
            "explanation": self.explanation,
            "calibrated": self.calibrated,
            "candidates": [{"effect": c.effect, "effects": list(c.effects),
                            "parameters": c.parameters, "score": c.score,
                            "delta_score": (base.score - c.score) if base else None,
                            "chi2": c.chi2, "k": c.k, "rms_before": c.rms_before,
                            "rms_after": c.rms_after} for c in self.candidates],
            "fit_before": strip(self.fit_before),
            "fit_after": strip(self.fit_after),
            "goodness_of_fit": self.goodness_of_fit,
            "mismatch": self.mismatch,
            "mismatch_reason": self.mismatch_reason,
            "ambiguous": list(self.ambiguous),
            "distinguish": self.distinguish,
            "n_points": self.n_points,
            "noise": self.noise,
        }


def _rms(fit: dict) -> dict:
    return {ch: v["rms"] for ch, v in fit.items()}


def _gof(fit: dict) -> dict:
    return {ch: {"chi2": v["chi2"], "dof": v["n"], "p": v["p"], "rms_sigma": v["rms_sigma"],
                 "significant": bool(v["p"] < SIGNIFICANT)} for ch, v in fit.items()}


# --- locating the mismatch ----------------------------------------------------------------------

def _locate(fit: dict, rec: Recording, data: _Data, bow: Bow) -> dict:
    """Where a fit misses the data, and by how much against the noise."""
    out: dict = {}
    r = np.array(fit["force_draw"]["residuals"]) * u.LBF
    sf = data.s[:data.nf]
    span = rec.draw[-1] - bow.brace
    regions = {"near brace": rec.draw < bow.brace + span / 3,
               "mid draw": (rec.draw >= bow.brace + span / 3) & (rec.draw < bow.brace + 2 * span / 3),
               "near full draw": rec.draw >= bow.brace + 2 * span / 3}
    fd = {}
    for name, sel in regions.items():
        if sel.sum():
            mean = float(np.mean(r[sel]))
            z = mean / float(np.sqrt(np.mean(sf[sel] ** 2)) / math.sqrt(sel.sum()))
            fd[name] = {"mean_lbf": mean / u.LBF, "z": z, "points": int(sel.sum())}
    out["force_draw"] = fd
    if rec.has_letdown:
        rl = np.array(fit["let_down"]["residuals"]) * u.LBF
        sl = data.s[data.nf:data.nf + data.nl]
        z = float(np.mean(rl) / (np.sqrt(np.mean(sl**2)) / math.sqrt(rl.size)))
        out["let_down"] = {"mean_lbf": float(np.mean(rl)) / u.LBF, "z": z,
                           "points": int(rl.size)}
    rv = np.array(fit["chronograph"]["residuals"]) * u.FPS
    sg = data.s[data.speed]
    chrono = {}
    for g, m in enumerate(data.masses):
        sel = data.group == g
        mean = float(np.mean(rv[sel]))
        chrono[f"{m / u.GR:.0f} gr"] = {"mean_fps": mean / u.FPS, "z": mean / float(sg[g]),
                                        "shots": int(sel.sum())}
    out["chronograph"] = chrono
    worst, worst_z = None, 0.0
    for ch, parts in out.items():
        items = parts.items() if ch != "let_down" else [("", parts)]
        for where, v in items:
            if abs(v["z"]) > abs(worst_z):
                worst_z = v["z"]
                worst = f"{ch.replace('_', '-')}{', ' + where if where else ''}"
    out["worst"] = {"where": worst, "z": worst_z}
    total = sum(v["chi2"] for v in fit.values())
    out["chi2_per_point"] = total / data.n_points
    return out


def _words_mismatch(loc: dict, zmin: float = 3.0) -> str:
    """Where the residuals are beyond ``zmin`` sigma, in words."""
    parts = []
    fd = loc["force_draw"]
    for where, v in fd.items():
        if abs(v["z"]) >= zmin:
            parts.append(f"the force-draw curve {where} is {abs(v['mean_lbf']):.2f} lbf "
                         f"{'above' if v['mean_lbf'] > 0 else 'below'} the model "
                         f"({abs(v['z']):.1f} sigma)")
    if "let_down" in loc and abs(loc["let_down"]["z"]) >= zmin:
        v = loc["let_down"]
        parts.append(f"the let-down curve is {abs(v['mean_lbf']):.2f} lbf "
                     f"{'above' if v['mean_lbf'] > 0 else 'below'} the model "
                     f"({abs(v['z']):.1f} sigma)")
    ch = loc["chronograph"]
    bad = {k: v for k, v in ch.items() if abs(v["z"]) >= zmin}
    if bad:
        txt = ", ".join(f"{k} {v['mean_fps']:+.1f} ft/s ({v['z']:+.1f} sigma)" for k, v in ch.items())
        parts.append(f"chronograph speeds differ from the model: {txt}")
    if not parts:
        return "the model fits every channel within the noise"
    return "; ".join(parts)


DISTINGUISH = {
    frozenset({"hysteresis", "string_mass"}):
        "shoot a much lighter and a much heavier arrow (extra string mass costs light arrows far "
        "more speed than heavy ones; internal friction costs all arrows a similar fraction), or "
        "record a slow let-down curve (hysteresis puts it below the draw curve)",
    frozenset({"hysteresis", "damping"}):
        "record a slow let-down curve: rate-independent hysteresis puts it below the draw curve, "
        "viscous damping leaves no static loop",
    frozenset({"hysteresis", "string_elasticity"}):
        "record a slow let-down curve (only hysteresis puts it below the draw curve), or measure "
        "the string's stretch under a known load",
    frozenset({"string_mass", "string_elasticity"}):
        "weigh the string with its serving and nock, or measure its stretch under a known load",
    frozenset({"string_mass", "damping"}):
        "shoot a much lighter and a much heavier arrow: extra string mass costs light arrows far "
        "more than heavy ones",
    frozenset({"string_elasticity", "damping"}):
        "measure the string's stretch under a known load",
    frozenset({"limb_set", "hysteresis"}):
        "measure the unstrung limb profile (tip offset from the limb line)",
    frozenset({"limb_set", "string_elasticity"}):
        "measure the unstrung limb profile, or the string's stretch under a known load",
    frozenset({"limb_set", "string_mass"}):
        "measure the unstrung limb profile (tip offset from the limb line)",
    frozenset({"limb_set", "damping"}):
        "measure the unstrung limb profile (tip offset from the limb line)",
}




# --- does the recording belong to the file? -------------------------------------------------------

def _belongs(bow: Bow, rec: Recording, data: _Data) -> str:
    """A reason the recording cannot be of this bow (checks that need no model), or ''."""
    sf = rec.sigma_force
    for name, x, y in (("force-draw", rec.draw, rec.force),
                       ("let-down", rec.letdown_draw, rec.letdown_force)):
        if x is None:
            continue
        sel = x > bow.brace + 1e-9
        drop = -np.diff(y[sel])
        if drop.size and drop.max() > 5.0 * math.sqrt(2.0) * sf + MODEL_FORCE_ERROR * y.max():
            i = int(np.argmax(drop))
            xs = x[sel]
            return (f"the {name} force falls from {y[sel][i] / u.LBF:.1f} lbf at "
                    f"{xs[i] / u.IN:g} in to {y[sel][i + 1] / u.LBF:.1f} lbf at "
                    f"{xs[i + 1] / u.IN:g} in, {drop.max() / sf:.0f} times the noise: a bow's "
                    f"draw force rises with the draw")
    mean = data.z[data.speed]
    sig = rec.sigma_speed / np.sqrt(data.count)
    for i in range(mean.size):
        for j in range(i + 1, mean.size):
            gap = mean[j] - mean[i]
            if gap > 5.0 * math.hypot(sig[i], sig[j]):
                return (f"the {data.masses[j] / u.GR:.0f} gr arrow is faster "
                        f"({mean[j] / u.FPS:.1f} ft/s) than the lighter "
                        f"{data.masses[i] / u.GR:.0f} gr arrow ({mean[i] / u.FPS:.1f} ft/s): no "
                        f"bow shoots a heavier arrow faster")
    # the energy the recorded curve stores, up to the file's full draw (beyond the last reading
    # the force is taken to keep rising as fast as over the last inch: an upper bound)
    x = np.concatenate([[bow.brace], rec.draw[rec.draw > bow.brace]])
    y = np.concatenate([[0.0], rec.force[rec.draw > bow.brace]])
    stored = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
    if bow.draw > x[-1]:
        slope = max((y[-1] - y[-2]) / (x[-1] - x[-2]), 0.0) if x.size > 2 else 0.0
        gap = bow.draw - x[-1]
        stored += y[-1] * gap + 0.5 * slope * gap * gap
    ke = 0.5 * data.masses * mean**2
    ke_sig = data.masses * mean * sig
    excess = ke - (1.02 * stored + 3.0 * ke_sig)
    if stored > 0 and excess.max() > 0:
        i = int(np.argmax(ke / stored))
        return (f"the {data.masses[i] / u.GR:.0f} gr arrow leaves with "
                f"{ke[i] / u.FTLB:.1f} ft-lb, {100 * ke[i] / stored:.0f} % of the "
                f"{stored / u.FTLB:.1f} ft-lb the recorded force-draw curve stores: more energy "
                f"than the bow holds")
    return ""


# --- the diagnosis --------------------------------------------------------------------------------

def _check(bow: Bow, rec: Recording) -> None:
    if rec.draw[0] < bow.brace - 0.25 * u.IN:
        raise RecordingError(f"force_draw.draw_in[0]: {rec.draw[0] / u.IN:g} in is below the "
                             f"bow's brace height ({bow.brace / u.IN:g} in)")
    if rec.has_letdown and rec.letdown_draw[0] < bow.brace - 0.25 * u.IN:
        raise RecordingError(f"let_down.draw_in: {rec.letdown_draw[0] / u.IN:g} in is below the "
                             f"bow's brace height ({bow.brace / u.IN:g} in)")
    if np.sum(rec.draw > bow.brace + 0.125 * u.IN) < 3:
        raise RecordingError("force_draw: too few points beyond the brace height (need 3)")
    for name, draws in (("force_draw", rec.draw),
                        ("let_down", rec.letdown_draw if rec.has_letdown else None)):
        if draws is not None and draws[-1] > 1.5 * bow.draw:
            raise RecordingError(f"{name}.draw_in: {draws[-1] / u.IN:g} in is far beyond the "
                                 f"bow's full draw ({bow.draw / u.IN:g} in)")


def _candidate(name: str, effects: tuple[str, ...], fit: _Fit, rec, data, bow0, f0, N,
               rms_before) -> Candidate:
    params: dict = {}
    for e, x, s in zip(effects, fit.x, fit.x_sigma):
        params.update(_parameters(e, float(x), float(s), bow0, fit.f))
    params["E_factor"] = f0 * fit.f
    params["E_factor_sigma"] = f0 * fit.f_sigma
    for (key, nz), v, s in zip(NUISANCES.items(), fit.nu, fit.nu_sigma):
        params[key + "_offset"] = float(v * nz.sigma)
        params[key + "_offset_sigma"] = float(s * nz.sigma)
    chan = _channel_fit(fit, rec, data)
    k = 1 + len(effects)
    return Candidate(name, params, fit.chi2, k, fit.chi2 + k * math.log(N), rms_before,
                     _rms(chan), chan, effects)


def _mismatch_result(reason, bow, rec, data, f_static, fit_before, candidates=()) -> Diagnosis:
    loc = _locate(fit_before, rec, data, bow) if fit_before else {}
    text = (f"Mismatch: this recording does not belong to this bow file — {reason}. No effect "
            f"is named; check that the recording and the file are of the same bow (and the "
            f"file's dimensions and modulus).")
    calibrated = {"E_factor": f_static, "E_psi": bow.material.E * f_static / u.PSI}
    return Diagnosis(verdict="mismatch", explanation=text, calibrated=calibrated,
                     candidates=tuple(candidates), fit_before=fit_before, fit_after=fit_before,
                     mismatch=loc, ambiguous=(), distinguish="", n_points=data.n_points,
                     noise=_noise_report(rec), effects=(), explained=False,
                     goodness_of_fit=_gof(fit_before) if fit_before else {},
                     mismatch_reason=reason)


def _noise_report(rec: Recording) -> dict:
    return {"force_lbf": rec.sigma_force / u.LBF, "speed_fps": rec.sigma_speed / u.FPS,
            "model_force": MODEL_FORCE_ERROR, "model_speed": MODEL_SPEED_ERROR,
            "estimated": dict(rec.sigma_estimated)}


def diagnose(bow: Bow, rec: Recording, effects: Sequence[str] | None = None,
             n_dyn: int | None = None) -> Diagnosis:
    """Diagnose the mismatch between ``bow`` (a design file) and ``rec`` (its recordings).

    Parameters
    ----------
    bow : Bow
    rec : Recording
    effects : sequence of str, optional
        Candidate effects to try (default :data:`DEFAULT_EFFECTS`, which is all of
        :data:`EFFECTS`).
    n_dyn : int, optional
        Bars per limb of the detailed model (default: Richardson extrapolation from the detailed
        model's default and twice that).
    """
    effects = list(DEFAULT_EFFECTS) if effects is None else list(effects)
    for e in effects:
        if e not in EFFECTS:
            raise ValueError(f"effects: unknown effect {e!r}; effects: {', '.join(EFFECTS)}")
    _check(bow, rec)
    data = _data(rec)
    N = data.n_points
    fine_levels = _levels() if n_dyn is None else (int(n_dyn),)
    coarse_level = fine_levels[:1]
    nf = data.nf

    # 1. statics-only calibration of E: the force-draw curve is proportional to E
    try:
        curve = draw_curve(bow, n=CURVE_N, draws=np.union1d(
            [bow.brace], rec.draw[rec.draw > bow.brace + 1e-9]))
    except StaticsError as exc:
        raise BowFileError(f"the bow file cannot be simulated: {exc}") from None
    p = np.interp(rec.draw, curve.draw, curve.force)
    p[rec.draw <= bow.brace] = 0.0
    sf = data.s[:nf]
    if not np.any(p > 0):
        raise RecordingError("force_draw: the recorded forces cannot be compared with the "
                             "bow file's (its predicted forces are zero); this recording "
                             "does not belong to this bow")
    f0 = float(np.sum(rec.force * p / sf**2) / np.sum(p * p / sf**2))
    reason = _belongs(bow, rec, data)
    if not reason and not (E_RANGE[0] <= f0 <= E_RANGE[1]):
        reason = (f"its forces are {f0:.2f} times what the file's bow draws (a modulus within "
                  f"{E_RANGE[0]:.2f}-{E_RANGE[1]:.2f} times the file's is plausible)")
    bow0 = None
    pred0 = None
    if 0.2 < f0 < 5.0:
        try:
            bow0 = bow.replace(material=dict(E=bow.material.E * f0))
            pred0 = _predict(bow0, rec, data, fine_levels)
        except (StaticsError, BowFileError):
            pred0 = None
    if pred0 is not None and pred0.failures and not reason:
        raise RecordingError("chronograph.arrow_gr: the bow cannot shoot "
                             + "; ".join(pred0.failures))
    none_fit = None
    fit_before: dict = {}
    if pred0 is not None and not pred0.failures:
        # "before": E calibrated on the force-draw curve alone, so the mismatch shows where it is
        f_static = float(np.sum(rec.force * pred0.t[:nf] / sf**2) /
                         np.sum(pred0.t[:nf] ** 2 / sf**2))
        before = _Fit((), np.zeros(0), np.zeros(0), f_static, 0.0, np.zeros(2), np.zeros(2),
                      0.0, pred0.t)
        fit_before = _channel_fit(before, rec, data)
    if reason:
        return _mismatch_result(reason, bow, rec, data, f0, fit_before)
    if pred0 is None:
        raise BowFileError("the bow file cannot be simulated with the calibrated modulus "
                           f"({f0:.3g} times the file's)")
    rms_before = _rms(fit_before)
    correction = pred0.t - pred0.coarse if len(fine_levels) > 1 else None

    # 2. the surrogate: nuisances (linear, per prior σ) and each effect's grid
    jn = []
    for nz in NUISANCES.values():
        try:
            pr = _predict(nz.apply(bow0, nz.sigma), rec, data, coarse_level, correction)
        except (StaticsError, BowFileError):
            pr = None
        jn.append(np.zeros_like(pred0.t) if pr is None or pr.failures else pr.t - pred0.t)
    sur = _Surrogate(pred0.t, {}, np.array(jn))
    for name in effects:
        eff = EFFECTS[name]
        ts, ok = [], []
        for x in eff.nodes(bow0):
            if abs(x) < 1e-12:
                ts.append(pred0.t)
                ok.append(0.0)
                continue
            try:
                pr = _predict(eff.apply(bow0, x, bow0), rec, data, coarse_level, correction)
            except (StaticsError, BowFileError):
                continue
            if pr.failures:
                continue
            ts.append(pr.t)
            ok.append(float(x))
        if len(ok) < 3 or 0.0 not in ok:
            continue
        xs = np.array(ok)
        order = np.argsort(xs)
        sur.splines[name] = (xs[order], CubicSpline(xs[order], np.vstack(ts)[order] - pred0.t,
                                                    axis=0))
    tried = [e for e in effects if e in sur.splines]

    def exact(effs, xs):
        if all(abs(x) < 1e-12 for x in xs):
            return pred0.t
        try:
            pr = _predict(_apply(bow0, effs, xs), rec, data, coarse_level, correction)
        except (StaticsError, BowFileError):
            return None
        return None if pr.failures else pr.t

    # 3. the baseline and each single effect
    none_fit = _solve(sur, (), data, [[]])
    baseline = _candidate("none", (), none_fit, rec, data, bow0, f0, N, rms_before)
    fits = {(): none_fit}
    singles = []
    for name in tried:
        nodes = sur.splines[name][0]
        fit = _fit_model(sur, (name,), data, [[x] for x in nodes], exact, rounds=1)
        if fit is None:
            continue
        fits[(name,)] = fit
        singles.append(_candidate(name, (name,), fit, rec, data, bow0, f0, N, rms_before))
    # friction of both kinds fits a recording without let-down about equally: name the
    # rate-independent kind first (wood's internal friction is nearly independent of rate)
    pref = {"hysteresis": -1e-9} if not rec.has_letdown else {}
    singles.sort(key=lambda c: c.score + pref.get(c.effect, 0.0))
    if (not rec.has_letdown and len(singles) > 1 and {singles[0].effect, singles[1].effect}
            == set(FRICTION) and singles[1].score - singles[0].score < TIE
            and singles[1].effect == "hysteresis"):
        singles[0], singles[1] = singles[1], singles[0]
    candidates = [baseline] + singles
    best = singles[0] if singles else baseline
    verdict = best.effect if best is not baseline and baseline.score - best.score > DECISIVE \
        else "none"

    # 4. forward selection: a second effect added to the leading one (and to any single within
    # TIE of it); kept only if it wins by DECISIVE over its single
    final = baseline if verdict == "none" else best
    pairs: list[Candidate] = []
    pair_note = ""
    if verdict != "none":
        leaders = [c for c in singles if c.score - best.score < TIE]
        seen = set()
        for lead in leaders:
            x_lead = fits[(lead.effect,)].x[0]
            for other in tried:
                key = frozenset({lead.effect, other})
                if other == lead.effect or key in seen:
                    continue
                seen.add(key)
                effs = (lead.effect, other)
                nodes = sur.splines[other][0]
                starts = [[x_lead, x] for x in nodes[:: max(1, len(nodes) // 5)]]
                starts.append([x_lead, nodes[np.argmin(np.abs(nodes))]])
                fit = _fit_model(sur, effs, data, starts, exact, rounds=2)
                if fit is None:
                    continue
                fits[effs] = fit
                pairs.append(_candidate(f"{lead.effect}+{other}", effs, fit, rec, data, bow0,
                                        f0, N, rms_before))
        pairs.sort(key=lambda c: c.score)
        candidates += pairs
        from_best = [c for c in pairs if c.effects[0] == best.effect]
        if pairs:
            top = pairs[0]
            single_of_top = next(c for c in singles if c.effect == top.effects[0])
            gain2 = single_of_top.score - top.score
            if gain2 > DECISIVE and best.score - top.score > DECISIVE:
                final = top
                verdict = top.effects[0]
            else:
                pb = from_best[0] if from_best else top
                g2 = best.score - pb.score
                how = (f"improves BIC by only {g2:.1f}" if g2 > 0 else
                       f"does not improve BIC (by {g2:.1f})")
                pair_note = (f"No second effect is needed: the best pair tried "
                             f"({pb.effect.replace('+', ' + ')}) {how} over {best.effect} alone "
                             f"(a pair needs {DECISIVE:g}), so the single effect is kept; it "
                             f"explains the data about as well.")

    # 5. the final model, re-computed at the fine levels, and its goodness of fit
    if final is not baseline:
        effs = final.effects
        fit = fits[effs]
        try:
            pr = _predict(_apply(bow0, effs, fit.x), rec, data, fine_levels)
        except (StaticsError, BowFileError):
            pr = None
        if pr is not None and not pr.failures:
            offset = pr.t - sur.t(effs, fit.x, np.zeros(sur.jn.shape[0]))
            fit = _solve(sur, effs, data, [fit.x], offset)
            fits[effs] = fit
            refined = _candidate(final.effect, effs, fit, rec, data, bow0, f0, N, rms_before)
            candidates = [refined if c is final else c for c in candidates]
            final = refined
    final_effects = final.effects
    gof = _gof(final.fit)
    explained = not any(g["significant"] for g in gof.values())
    worst_ch = max(gof, key=lambda ch: gof[ch]["rms_sigma"])
    if gof[worst_ch]["rms_sigma"] > MISMATCH_Z:
        loc_after = _locate(final.fit, rec, data, bow)
        model = "+".join(final_effects) or "the calibrated file"
        reason = (f"even the best model ({model}) leaves the {worst_ch.replace('_', '-')} "
                  f"{final.fit[worst_ch]['rms']:.2f} {final.fit[worst_ch]['unit']} rms off, "
                  f"{gof[worst_ch]['rms_sigma']:.1f} sigma of its noise "
                  f"({_words_mismatch(loc_after, 5.0)})")
        return _mismatch_result(reason, bow, rec, data, f0, fit_before, candidates)

    # 6. what explains the data about equally, and what would tell it apart: (rival, the
    # effect of the final model it stands in for)
    ambiguous: tuple[str, ...] = ()
    distinguish = ""
    if verdict != "none":
        rivals: list[tuple[str, str]] = [(c.effect, verdict) for c in singles[1:]
                                         if c.score - singles[0].score < TIE]
        if len(final_effects) == 2:
            rivals += [(c.effects[1], final_effects[1]) for c in pairs
                       if c is not final and c.effects[0] == final_effects[0]
                       and c.score - final.score < TIE]
        friction = [e for e in final_effects if e in FRICTION]
        if friction and not rec.has_letdown:
            other = [e for e in FRICTION if e != friction[0]][0]
            if other in tried and other not in final_effects:
                rivals.append((other, friction[0]))
        seen_r: dict[str, str] = {}
        for rival, against in rivals:
            if rival not in final_effects and rival not in seen_r:
                seen_r[rival] = against
        if seen_r:
            ambiguous = (verdict, *seen_r)
            distinguish = "; ".join(dict.fromkeys(
                DISTINGUISH.get(frozenset({against, rival}), "a further channel")
                for rival, against in seen_r.items()))
    mismatch = _locate(fit_before, rec, data, bow)
    calibrated = _calibrated(bow, final)
    # the final model first, then every other model tried by score
    candidates = [final] + sorted((c for c in candidates if c is not final),
                                  key=lambda c: c.score)
    explanation = _explain(verdict, final, baseline, singles[0] if singles else baseline,
                           mismatch, ambiguous, distinguish, rec, pair_note, explained, gof,
                           _locate(final.fit, rec, data, bow))
    return Diagnosis(verdict=verdict, explanation=explanation, calibrated=calibrated,
                     candidates=tuple(candidates), fit_before=fit_before, fit_after=final.fit,
                     mismatch=mismatch, ambiguous=ambiguous, distinguish=distinguish,
                     n_points=N, noise=_noise_report(rec), effects=tuple(final_effects),
                     explained=explained, goodness_of_fit=gof)


def _calibrated(bow: Bow, c: Candidate) -> dict:
    p = c.parameters
    out = {"E_psi": bow.material.E * p["E_factor"] / u.PSI,
           "E_factor": p["E_factor"], "E_factor_sigma": p["E_factor_sigma"]}
    b = p["brace_in_offset"]
    out.update({"brace_in": bow.brace / u.IN + b, "brace_in_offset": b,
                "brace_in_sigma": p["brace_in_offset_sigma"],
                "brace_in_prior_sigma": NUISANCES["brace_in"].sigma})
    d = p["limb_density_offset"]
    out.update({"limb_density_factor": 1.0 + d,
                "limb_density_factor_sigma": p["limb_density_offset_sigma"],
                "limb_density_prior_sigma": NUISANCES["limb_density"].sigma,
                "density_lb_ft3": bow.material.density * (1.0 + d) / u.LB_FT3})
    return out


def _parameters(name: str, x: float, sigma: float, bow0: Bow, f: float) -> dict:
    if name == "hysteresis":
        return {"hysteresis": x, "hysteresis_sigma": sigma}
    if name == "string_elasticity":
        out = {"brace_strain": x, "brace_strain_sigma": sigma}
        if x >= MIN_STRAIN:
            out["EA_lbf"] = f * _brace_tension(bow0) / x / u.LBF
        return out
    if name == "string_mass":
        return {"extra_string_mass_gr": x, "extra_string_mass_gr_sigma": sigma,
                "string_mass_gr": bow0.string.mass / u.GR + x}
    if name == "limb_set":
        return {"set_in": x, "set_in_sigma": sigma}
    if name == "damping":
        return {"damping_ratio": x, "damping_ratio_sigma": sigma}
    return {name: x}


def _explain(verdict, final, baseline, best_single, loc, ambiguous, distinguish, rec,
             pair_note, explained, gof, loc_after) -> str:
    where = _words_mismatch(loc)
    unit = {"force_draw": "lbf", "let_down": "lbf", "chronograph": "ft/s"}
    remains = ""
    if not explained:
        bad = [ch for ch, g in gof.items() if g["significant"]]
        txt = ", ".join(f"the {ch.replace('_', '-')} {final.rms_after[ch]:.2f} {unit[ch]} rms "
                        f"({gof[ch]['rms_sigma']:.1f} sigma, chi2 {gof[ch]['chi2']:.0f} for "
                        f"{gof[ch]['dof']} points, p = {gof[ch]['p']:.1g})" for ch in bad)
        worst = []
        for ch in bad:
            res = np.array(final.fit[ch]["residuals"])
            i = int(np.argmax(np.abs(res)))
            if ch == "chronograph":
                at = f"{rec.arrow_mass[i] / u.GR:.0f} gr"
            else:
                at = f"{(rec.draw if ch == 'force_draw' else rec.letdown_draw)[i] / u.IN:g} in"
            worst.append(f"the largest {ch.replace('_', '-')} residual is {res[i]:+.2f} "
                         f"{unit[ch]} at {at}")
        regions = _words_mismatch(loc_after, 3.0)
        where = "; ".join(worst) + ("" if regions.startswith("the model fits") else
                                    f"; by region: {regions}")
        remains = (f" Not explained: after the fit residuals remain in {txt}; where: "
                   f"{where}. The recording has physics (or an "
                   f"error) that none of the candidates captures; do not read the fitted "
                   f"value as a measurement.")
    if verdict == "none":
        gain = baseline.score - best_single.score
        if best_single.effect == "none" or gain <= 0:
            text = (f"The calibrated bow file explains the recording within the noise "
                    f"(chi2/point {loc['chi2_per_point']:.2f}); no candidate effect improves the "
                    f"fit by enough to justify its parameter. {where[0].upper() + where[1:]}.")
        else:
            text = (f"No effect is needed: the best candidate ({best_single.effect}) improves "
                    f"BIC by only {gain:.1f} (needs {DECISIVE:g}). "
                    f"{where[0].upper() + where[1:]}.")
        if not explained:
            text = ("The calibrated bow file does not explain the recording, and no candidate "
                    "effect does either." + remains)
        return text
    effs = final.effects
    names = " and ".join(effs)
    desc = "; ".join(EFFECTS[e].describe for e in effs)
    p = {k: v for k, v in final.parameters.items()
         if not k.endswith("_sigma") and not k.startswith("E_") and not k.endswith("_offset")}
    sig = final.parameters
    ptxt = ", ".join(f"{k} = {v:.3g}" + (f" ± {sig[k + '_sigma']:.2g}" if k + "_sigma" in sig
                                        else "") for k, v in p.items())
    gain = baseline.score - final.score
    before = ", ".join(f"{ch} {v:.2f} {unit[ch]}" for ch, v in final.rms_before.items())
    after = ", ".join(f"{ch} {v:.2f} {unit[ch]}" for ch, v in final.rms_after.items())
    head = "Missing physics" if explained else "Best candidate (not a confident verdict)"
    text = (f"{head}: {names} — {desc}. What points to it: {where}. "
            f"Fitted {ptxt}; BIC improves by {gain:.1f} over the calibrated baseline. "
            f"RMS residuals before: {before}; after: {after}.")
    if len(effs) == 2:
        text += (f" Two effects at once: {effs[1]} added to {effs[0]} improves BIC by "
                 f"{best_single.score - final.score:.1f} more (needs {DECISIVE:g}).")
    elif pair_note:
        text += " " + pair_note
    if ambiguous:
        text += (f" {', '.join(ambiguous[1:])} explain(s) the data about as well; to tell "
                 f"them apart: {distinguish}.")
    if any(e in FRICTION for e in effs) and not rec.has_letdown:
        text += (" Without a let-down curve the two kinds of internal friction, rate-independent "
                 "hysteresis and viscous damping, cannot be told apart: a slow let-down curve "
                 "would (hysteresis puts it below the draw curve, viscous damping does not).")
    return text + remains


def plot_residuals(d: Diagnosis, rec: Recording, fig=None):
    """Residuals per channel before (calibrated baseline) and after (the verdict's fit)."""
    import matplotlib.pyplot as plt
    chans = list(d.fit_before)
    if not chans:
        raise ValueError("plot_residuals: the recording could not be simulated with this file "
                         "(nothing to plot)")
    if fig is None:
        fig = plt.figure(figsize=(min(7.0, 2.4 * len(chans)), 3.0))
    axes = fig.subplots(1, len(chans), squeeze=False)[0]
    xs = {"force_draw": rec.draw / u.IN, "chronograph": rec.arrow_mass / u.GR,
          "let_down": None if rec.letdown_draw is None else rec.letdown_draw / u.IN}
    xl = {"force_draw": "draw [in]", "chronograph": "arrow [gr]", "let_down": "draw [in]"}
    for ax, ch in zip(axes, chans):
        b = d.fit_before[ch]
        a = d.fit_after[ch]
        ax.axhline(0, color="0.5", lw=0.8)
        ax.plot(xs[ch], b["residuals"], "o", mfc="none", color="C3",
                label=f"before: rms {b['rms']:.2f} {b['unit']}")
        ax.plot(xs[ch], a["residuals"], ".", color="C0",
                label=f"after ({'+'.join(d.effects) or d.verdict}): rms {a['rms']:.2f} {a['unit']}")
        ax.set_xlabel(xl[ch])
        ax.set_ylabel(f"data − model [{b['unit']}]")
        ax.set_title(ch.replace("_", "-"))
        ax.legend(fontsize="small")
    fig.tight_layout()
    return fig
