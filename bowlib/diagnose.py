"""When simulation and recordings differ: locate the mismatch, name the missing physics, fit it.

The diagnosis compares a bow file with a :class:`~bowlib.recording.Recording` (force-draw curve,
optional let-down curve, chronograph speeds) through the detailed model:

1. **Calibrate** what a design file cannot know exactly: the limb's modulus.  A factor ``f`` on E
   scales every static force by ``f`` and every arrow speed by ``√f`` *exactly* (all forces of the
   model are proportional to E; the masses do not change), so ``f`` is fitted jointly with each
   candidate at no extra cost.
2. **Locate** the mismatch of the baseline (E calibrated on the force-draw curve): per channel (force-draw near brace, middle,
   near full draw; let-down; chronograph, light to heavy arrows), in units and in standard
   deviations of the recording's noise.
3. **Try each candidate effect** — ``hysteresis`` (internal friction, ``[material] hysteresis``),
   ``string_elasticity`` (``[string] EA_lbf``), ``string_mass`` (more mass moving with the string
   than the file says), ``limb_set`` (``[limb] set_in``), and on request ``damping`` (viscous
   internal friction, ``[material] damping``) — fitting its one parameter with ``f``.  Each
   candidate's predictions are computed exactly on a grid of its parameter and interpolated
   between (a cubic spline: the responses are smooth), the χ² is profiled over the parameter, and
   the best fit is re-computed exactly.
4. **Rank** by the Bayesian information criterion BIC = χ² + k·ln N (k fitted parameters, N data
   points): an extra parameter must buy a χ² drop of ln N to break even.  The verdict is the best
   candidate if it beats the baseline by more than :data:`DECISIVE` (Kass & Raftery's "very
   strong" evidence is ΔBIC > 10), else ``none``.  Two candidates within :data:`TIE` of each other
   are reported as explaining the data about equally, with the measurement that would tell them
   apart.

Noise: the recording's 1σ per force reading and per speed, plus a model error
(:data:`MODEL_FORCE_ERROR` per force, :data:`MODEL_SPEED_ERROR` on each arrow's mean speed,
relative), so that the differences between one simulator and another — a straight or a flexible
string, the discretisation — are not taken for physics.  The chronograph enters χ² as each
arrow's mean speed, with the model error common to its shots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from . import units as u
from .bow import Bow, BowFileError
from .recording import Recording, RecordingError
from .statics import StaticsError, draw_curve

__all__ = ["Diagnosis", "Candidate", "EFFECTS", "DEFAULT_EFFECTS", "diagnose", "DECISIVE",
           "TIE", "plot_residuals"]

DECISIVE = 10.0            # ΔBIC a candidate must win by to be the verdict
TIE = 4.0                  # candidates closer than this explain the data about equally
MODEL_FORCE_ERROR = 0.002  # relative model error of a static force (0.2 %)
# relative model error of an arrow's speed (1 %): one simulator's straight or flexible string,
# its discretisation, its exit rule differ by about this much from another's (a flexible
# 12-segment string shoots KL arrows of 5-16 gr/lb -2.4 % to +0.7 % off bowlib's straight one)
MODEL_SPEED_ERROR = 0.01
CURVE_N = 48               # bars per limb for the static curves
# Arrow speeds: Richardson extrapolation from 16 and 32 bars per limb (the detailed model's speed
# error is O(n^-2); the extrapolation is within ~0.01 % of n -> inf for the KL bow, where 16 bars
# alone are 0.1-0.5 % slow, more for light arrows - enough to look like physics).
RICHARDSON_N = (16, 32)


@dataclass(frozen=True)
class Effect:
    """A candidate physical effect with one parameter."""

    name: str
    parameter: str                       # name in the report, with its unit
    nodes: Callable[[Bow, dict], np.ndarray]
    apply: Callable[[Bow, float], Bow]
    describe: str                        # what was left out, in words
    static: bool                         # does it change the draw / let-down curves?


def _brace_tension(bow: Bow) -> float:
    return draw_curve(bow, points=2).brace_tension


def _with_brace_strain(bow: Bow, strain: float) -> Bow:
    """The bow with a string that stretches by ``strain`` under the brace tension."""
    if strain <= 0:
        return bow
    return bow.replace(string=dict(EA=_brace_tension_cached(bow) / float(strain)))


EFFECTS: dict[str, Effect] = {
    "hysteresis": Effect(
        "hysteresis", "hysteresis",
        lambda bow, info: np.array([0.0, 0.03, 0.06, 0.1, 0.15, 0.2, 0.28, 0.36]),
        lambda bow, x: bow.replace(material=dict(hysteresis=float(x))),
        "internal friction in the limbs (hysteresis): part of the energy the archer puts in is "
        "lost in the wood, so the let-down curve lies below the draw curve and every arrow is "
        "slower than the lossless model says", True),
    "string_elasticity": Effect(
        "string_elasticity", "brace_strain",
        lambda bow, info: np.array([0.0, 0.003, 0.006, 0.01, 0.015, 0.02, 0.03, 0.045]),
        _with_brace_strain,
        "the string stretches: the file treats it as inextensible (or stiffer than it is), so "
        "the limbs bend less at full draw and part of the energy stays in the vibrating string",
        True),
    "string_mass": Effect(
        "string_mass", "extra_string_mass_gr",
        lambda bow, info: np.array([0.0, 20.0, 45.0, 75.0, 110.0, 150.0, 200.0, 260.0]),
        lambda bow, x: bow.replace(string=dict(mass=bow.string.mass + float(x) * u.GR)),
        "more mass moves with the string than the file says (a heavier string, serving, nock, "
        "silencers): it takes kinetic energy the arrow would have had, most for light arrows",
        False),
    "limb_set": Effect(
        "limb_set", "set_in",
        lambda bow, info: np.array([-3.0, -2.0, -1.25, -0.6, 0.0, 0.6, 1.25, 2.0, 3.0]) *
        min(1.0, 0.75 * bow.brace / (3.0 * u.IN)),
        lambda bow, x: bow.replace(limb=dict(set=float(x) * u.IN)),
        "the unstrung limbs are not straight: string follow (set, positive) or reflex "
        "(negative) changes the shape of the force-draw curve, most near brace", True),
    "damping": Effect(
        "damping", "damping_ratio",
        lambda bow, info: np.array([0.0, 0.01, 0.02, 0.04, 0.07, 0.1, 0.15, 0.2]),
        lambda bow, x: bow.replace(material=dict(damping=float(x))),
        "viscous internal friction (Kelvin-Voigt damping): the limbs lose energy in proportion "
        "to their bending rate, so the shot loses speed but a slow let-down shows no loop",
        False),
}

# Tried unless asked otherwise.  Viscous damping is left out by default: with speeds alone it
# mimics extra string mass, and a diagnosis that names it must have a let-down curve and a wide
# range of arrows; ask for it with effects=[..., "damping"] (CLI: --effects).
DEFAULT_EFFECTS = ("hysteresis", "string_elasticity", "string_mass", "limb_set")

_TENSION_CACHE: dict[int, float] = {}


def _brace_tension_cached(bow: Bow) -> float:
    key = hash(bow)
    if key not in _TENSION_CACHE:
        if len(_TENSION_CACHE) > 256:
            _TENSION_CACHE.clear()
        _TENSION_CACHE[key] = _brace_tension(bow)
    return _TENSION_CACHE[key]


# --- forward model --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Prediction:
    """Model predictions at the recording's points, for E = E_file·f0 (scale with f/f0)."""

    force: np.ndarray
    letdown: np.ndarray | None
    speed: np.ndarray           # per shot of the chronograph; NaN where the shot failed
    failures: tuple[str, ...] = ()
    coarse: np.ndarray | None = None   # the speeds at the first (coarsest) level alone


def _predict(bow: Bow, rec: Recording, levels: tuple[int, ...],
             correction: np.ndarray | None = None) -> Prediction:
    """Forces and speeds at the recording's points.  Speeds: Richardson extrapolation over the
    bar counts ``levels`` (two of them), or the one level plus ``correction`` (the discretisation
    correction measured on a nearby design)."""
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

    force = at(rec.draw, curve.force)
    letdown = at(rec.letdown_draw, letdown_curve(curve)) if rec.has_letdown else None
    masses = np.unique(rec.arrow_mass)
    runs = [detailed.shoot_many([bow] * len(masses), list(masses), n=n, record=False,
                                errors="return") for n in levels]
    speed_of = {}
    failures = []
    for i, m in enumerate(masses):
        shots = [run[i] for run in runs]
        bad = [s for s in shots if isinstance(s, Exception)]
        if bad:
            speed_of[m] = np.nan
            failures.append(f"{m / u.GR:g} gr: {bad[0]}")
        elif len(shots) == 2:
            # Richardson: the chain's speed error is O(n^-2)
            v1, v2 = shots[0].arrow_speed, shots[1].arrow_speed
            speed_of[m] = v2 + (v2 - v1) / ((levels[1] / levels[0]) ** 2 - 1.0)
        else:
            speed_of[m] = shots[0].arrow_speed
    coarse = {m: (np.nan if isinstance(r, Exception) else r.arrow_speed)
              for m, r in zip(masses, runs[0])}
    speed = np.array([speed_of[m] for m in rec.arrow_mass])
    coarse_speed = np.array([coarse[m] for m in rec.arrow_mass])
    if correction is not None:
        speed = speed + correction
    return Prediction(force=force, letdown=letdown, speed=speed, failures=tuple(failures),
                      coarse=coarse_speed)


# --- statistics -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Noise:
    force: np.ndarray       # 1σ per force reading [N]
    letdown: np.ndarray | None
    speed: np.ndarray       # 1σ per speed reading [m/s] (the recording's noise)
    group: np.ndarray       # index of each shot's arrow among the distinct arrows
    count: np.ndarray       # shots per distinct arrow
    group_sigma: np.ndarray  # 1σ of the mean speed of each arrow, model error included [m/s]


def _noise(rec: Recording) -> Noise:
    for name, value in (("uncertainty.force_lbf", rec.sigma_force),
                        ("uncertainty.speed_fps", rec.sigma_speed)):
        if not (math.isfinite(value) and value > 0):
            raise RecordingError(f"{name}: must be a positive finite number, got {value!r}")
    # hypot, not the root of squares: no overflow whatever the noise given
    sf = np.hypot(rec.sigma_force, MODEL_FORCE_ERROR * rec.force)
    sl = (np.hypot(rec.sigma_force, MODEL_FORCE_ERROR * rec.letdown_force)
          if rec.has_letdown else None)
    masses, group, count = np.unique(rec.arrow_mass, return_inverse=True, return_counts=True)
    mean_speed = np.bincount(group, rec.speed) / count
    # the model error is the same for every shot of one arrow: it is added to the error of the
    # arrow's mean speed, not to each shot's
    sg = np.hypot(rec.sigma_speed / np.sqrt(count), MODEL_SPEED_ERROR * mean_speed)
    return Noise(sf, sl, np.full(rec.speed.shape, rec.sigma_speed), group, count, sg)


def _speed_chi2(r: np.ndarray, noise: Noise) -> float:
    """χ² of the chronograph: each arrow's mean residual against its error."""
    mean = np.bincount(noise.group, r) / noise.count
    return float(np.sum((mean / noise.group_sigma) ** 2))


def _residuals(pred: Prediction, f: float, rec: Recording) -> dict[str, np.ndarray]:
    out = {"force_draw": rec.force - f * pred.force,
           "chronograph": rec.speed - math.sqrt(f) * pred.speed}
    if rec.has_letdown:
        out["let_down"] = rec.letdown_force - f * pred.letdown
    return out


def _chi2(pred: Prediction, f: float, rec: Recording, noise: Noise) -> float:
    r = _residuals(pred, f, rec)
    c = np.sum((r["force_draw"] / noise.force) ** 2) + _speed_chi2(r["chronograph"], noise)
    if rec.has_letdown:
        c += np.sum((r["let_down"] / noise.letdown) ** 2)
    return float(c) if np.isfinite(c) else math.inf


def _best_f(pred: Prediction, rec: Recording, noise: Noise) -> tuple[float, float]:
    """The E factor minimising χ² for fixed predictions, and that χ²."""
    if not np.all(np.isfinite(pred.speed)):
        return 1.0, math.inf
    res = minimize_scalar(lambda lf: _chi2(pred, math.exp(lf), rec, noise),
                          bounds=(math.log(0.5), math.log(2.0)), method="bounded",
                          options={"xatol": 1e-9})
    return math.exp(res.x), float(res.fun)


def _n_points(rec: Recording) -> int:
    return len(rec.force) + len(rec.speed) + (len(rec.letdown_force) if rec.has_letdown else 0)


def _channel_fit(pred: Prediction, f: float, rec: Recording, noise: Noise) -> dict:
    r = _residuals(pred, f, rec)
    sig = {"force_draw": noise.force, "chronograph": noise.speed, "let_down": noise.letdown}
    unit = {"force_draw": u.LBF, "chronograph": u.FPS, "let_down": u.LBF}
    out = {}
    for ch, res in r.items():
        chi2 = (_speed_chi2(res, noise) if ch == "chronograph"
                else float(np.sum((res / sig[ch]) ** 2)))
        out[ch] = {"rms": float(np.sqrt(np.mean(res**2)) / unit[ch]),
                   "unit": "lbf" if ch != "chronograph" else "ft/s",
                   "chi2": chi2, "n": int(res.size),
                   "residuals": [float(x) for x in res / unit[ch]]}
    return out


# --- results --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Candidate:
    """One effect tried: its fitted parameter, χ², BIC and per-channel fit."""

    effect: str
    parameters: dict
    chi2: float
    k: int
    score: float                 # BIC, lower is better
    rms_before: dict
    rms_after: dict
    fit: dict = field(repr=False)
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

    def to_json(self) -> dict:
        def strip(fit):
            return {ch: dict(d) for ch, d in fit.items()}
        return {
            "verdict": self.verdict,
            "explanation": self.explanation,
            "calibrated": self.calibrated,
            "candidates": [{"effect": c.effect, "parameters": c.parameters, "score": c.score,
                            "delta_score": _delta(self, c),
                            "chi2": c.chi2, "k": c.k, "rms_before": c.rms_before,
                            "rms_after": c.rms_after} for c in self.candidates],
            "fit_before": strip(self.fit_before),
            "fit_after": strip(self.fit_after),
            "mismatch": self.mismatch,
            "ambiguous": list(self.ambiguous),
            "distinguish": self.distinguish,
            "n_points": self.n_points,
            "noise": self.noise,
        }


def _delta(d: Diagnosis, c: Candidate) -> float:
    base = next(x for x in d.candidates if x.effect == "none")
    return base.score - c.score


def _rms(fit: dict) -> dict:
    return {ch: v["rms"] for ch, v in fit.items()}


# --- locating the mismatch ----------------------------------------------------------------------

def _locate(fit: dict, rec: Recording, noise: Noise, bow: Bow) -> dict:
    """Where the calibrated baseline misses the data, and by how much against the noise."""
    out: dict = {}
    r = np.array(fit["force_draw"]["residuals"]) * u.LBF
    span = rec.draw[-1] - bow.brace
    regions = {"near brace": rec.draw < bow.brace + span / 3,
               "mid draw": (rec.draw >= bow.brace + span / 3) & (rec.draw < bow.brace + 2 * span / 3),
               "near full draw": rec.draw >= bow.brace + 2 * span / 3}
    fd = {}
    for name, sel in regions.items():
        if sel.sum():
            mean = float(np.mean(r[sel]))
            z = mean / float(np.sqrt(np.mean(noise.force[sel] ** 2)) / math.sqrt(sel.sum()))
            fd[name] = {"mean_lbf": mean / u.LBF, "z": z, "points": int(sel.sum())}
    out["force_draw"] = fd
    if rec.has_letdown:
        rl = np.array(fit["let_down"]["residuals"]) * u.LBF
        z = float(np.mean(rl) / (np.sqrt(np.mean(noise.letdown**2)) / math.sqrt(rl.size)))
        out["let_down"] = {"mean_lbf": float(np.mean(rl)) / u.LBF, "z": z,
                           "points": int(rl.size)}
    rv = np.array(fit["chronograph"]["residuals"]) * u.FPS
    chrono = {}
    for g, m in enumerate(np.unique(rec.arrow_mass)):
        sel = noise.group == g
        mean = float(np.mean(rv[sel]))
        z = mean / float(noise.group_sigma[g])
        chrono[f"{m / u.GR:.0f} gr"] = {"mean_fps": mean / u.FPS, "z": z, "shots": int(sel.sum())}
    out["chronograph"] = chrono
    # the single worst place
    worst, worst_z = None, 0.0
    for ch, parts in out.items():
        items = parts.items() if ch != "let_down" else [("", parts)]
        for where, v in items:
            if abs(v["z"]) > abs(worst_z):
                worst_z = v["z"]
                worst = f"{ch.replace('_', '-')}{', ' + where if where else ''}"
    out["worst"] = {"where": worst, "z": worst_z}
    total = sum(v["chi2"] for v in fit.values())
    out["chi2_per_point"] = total / _n_points(rec)
    return out


def _words_mismatch(loc: dict) -> str:
    parts = []
    fd = loc["force_draw"]
    for where, v in fd.items():
        if abs(v["z"]) >= 3:
            parts.append(f"the force-draw curve {where} is {abs(v['mean_lbf']):.2f} lbf "
                         f"{'above' if v['mean_lbf'] > 0 else 'below'} the model "
                         f"({abs(v['z']):.1f} sigma)")
    if "let_down" in loc and abs(loc["let_down"]["z"]) >= 3:
        v = loc["let_down"]
        parts.append(f"the let-down curve is {abs(v['mean_lbf']):.2f} lbf "
                     f"{'above' if v['mean_lbf'] > 0 else 'below'} the draw-curve model "
                     f"({abs(v['z']):.1f} sigma)")
    ch = loc["chronograph"]
    bad = {k: v for k, v in ch.items() if abs(v["z"]) >= 3}
    if bad:
        txt = ", ".join(f"{k} {v['mean_fps']:+.1f} ft/s ({v['z']:+.1f} sigma)" for k, v in ch.items())
        parts.append(f"chronograph speeds differ from the model: {txt}")
    if not parts:
        return "the calibrated model fits every channel within the noise"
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


# --- the diagnosis --------------------------------------------------------------------------------

def _check(bow: Bow, rec: Recording) -> None:
    if rec.draw[0] < bow.brace - 0.25 * u.IN:
        raise RecordingError(f"force_draw.draw_in[0]: {rec.draw[0] / u.IN:g} in is below the "
                             f"bow's brace height ({bow.brace / u.IN:g} in)")
    if rec.has_letdown and rec.letdown_draw[0] < bow.brace - 0.25 * u.IN:
        raise RecordingError(f"let_down.draw_in: {rec.letdown_draw[0] / u.IN:g} in is below the "
                             f"bow's brace height ({bow.brace / u.IN:g} in)")
    if np.sum(rec.draw > bow.brace) < 3:
        raise RecordingError("force_draw: too few points beyond the brace height (need 3)")
    for name, draws in (("force_draw", rec.draw),
                        ("let_down", rec.letdown_draw if rec.has_letdown else None)):
        if draws is not None and draws[-1] > 1.5 * bow.draw:
            raise RecordingError(f"{name}.draw_in: {draws[-1] / u.IN:g} in is far beyond the "
                                 f"bow's full draw ({bow.draw / u.IN:g} in)")


def diagnose(bow: Bow, rec: Recording, effects: Sequence[str] | None = None,
             n_dyn: int | None = None) -> Diagnosis:
    """Diagnose the mismatch between ``bow`` (a design file) and ``rec`` (its recordings).

    Parameters
    ----------
    bow : Bow
    rec : Recording
    effects : sequence of str, optional
        Candidate effects to try (default :data:`DEFAULT_EFFECTS`; all: :data:`EFFECTS`).
    n_dyn : int, optional
        Bars per limb of the detailed model (default: Richardson extrapolation from
        :data:`RICHARDSON_N`).
    """
    effects = list(DEFAULT_EFFECTS) if effects is None else list(effects)
    for e in effects:
        if e not in EFFECTS:
            raise ValueError(f"effects: unknown effect {e!r}; effects: {', '.join(EFFECTS)}")
    _check(bow, rec)
    noise = _noise(rec)
    N = _n_points(rec)

    # 1. statics-only calibration of E: the force-draw curve is proportional to E
    fine_levels = RICHARDSON_N if n_dyn is None else (n_dyn,)
    coarse_level = fine_levels[:1]
    try:
        base_curve_pred = _predict(bow, rec, coarse_level)
    except StaticsError as exc:
        raise BowFileError(f"the bow file cannot be simulated: {exc}") from None
    if base_curve_pred.failures:
        raise RecordingError("chronograph.arrow_gr: the bow cannot shoot "
                             + "; ".join(base_curve_pred.failures))
    sf = noise.force
    p = base_curve_pred.force
    f0 = float(np.sum(rec.force * p / sf**2) / np.sum(p * p / sf**2))
    if not (math.isfinite(f0) and 0.5 < f0 < 2.0):
        if not math.isfinite(f0):
            raise RecordingError("force_draw: the recorded forces cannot be compared with the "
                                 "bow file's (its predicted forces are zero); this recording "
                                 "does not belong to this bow")
        raise RecordingError(f"force_draw: the recorded forces are {f0:.2f} times the bow "
                             f"file's; this recording does not belong to this bow")
    bow0 = bow.replace(material=dict(E=bow.material.E * f0))
    pred0 = _predict(bow0, rec, fine_levels)
    # candidates' grids run at the coarse level with the baseline's discretisation correction
    correction = pred0.speed - pred0.coarse if len(fine_levels) > 1 else None
    if pred0.failures:
        raise RecordingError("chronograph.arrow_gr: the bow cannot shoot "
                             + "; ".join(pred0.failures))
    f_base, chi_base = _best_f(pred0, rec, noise)
    # "before": the bow file with E calibrated on the force-draw curve alone, so the mismatch
    # shows where it is (a joint fit would spread it over every channel)
    p = pred0.force
    f_static = float(np.sum(rec.force * p / sf**2) / np.sum(p * p / sf**2))
    fit_before = _channel_fit(pred0, f_static, rec, noise)
    rms_before = _rms(fit_before)
    baseline = Candidate("none", {"E_factor": f0 * f_base}, chi_base, 1,
                         chi_base + 1 * math.log(N), rms_before, rms_before, fit_before)
    candidates = [baseline]

    for name in effects:
        eff = EFFECTS[name]
        nodes = eff.nodes(bow0, {})
        preds, ok_nodes = [], []
        for x in nodes:
            if x == 0.0 or (name == "limb_set" and abs(x) < 1e-12):
                preds.append(pred0)
                ok_nodes.append(x)
                continue
            try:
                pr = _predict(eff.apply(bow0, x), rec, coarse_level, correction)
            except (StaticsError, BowFileError):
                continue
            if pr.failures:
                continue
            preds.append(pr)
            ok_nodes.append(x)
        if len(ok_nodes) < 3:
            continue
        xs = np.array(ok_nodes)
        order = np.argsort(xs)
        xs = xs[order]
        preds = [preds[i] for i in order]

        def stack(attr):
            arrs = [getattr(p, attr) for p in preds]
            return None if arrs[0] is None else np.vstack(arrs)

        splines = {a: (None if stack(a) is None else CubicSpline(xs, stack(a), axis=0))
                   for a in ("force", "letdown", "speed")}

        def interp(x):
            return Prediction(force=splines["force"](x),
                              letdown=None if splines["letdown"] is None else splines["letdown"](x),
                              speed=splines["speed"](x))

        fine = np.linspace(xs[0], xs[-1], 161)
        prof = np.array([_best_f(interp(x), rec, noise)[1] for x in fine])
        i = int(np.argmin(prof))
        lo, hi = fine[max(i - 1, 0)], fine[min(i + 1, len(fine) - 1)]
        res = minimize_scalar(lambda x: _best_f(interp(x), rec, noise)[1], bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-6 * (xs[-1] - xs[0])})
        x_best = float(res.x)
        # exact re-computation at the best value
        try:
            pred_b = (_predict(eff.apply(bow0, x_best), rec, fine_levels) if x_best != 0
                      else pred0)
        except (StaticsError, BowFileError):
            continue
        if pred_b.failures:
            continue
        f_b, chi_b = _best_f(pred_b, rec, noise)
        # 1σ interval from the profile (Δχ² = 1)
        inside = fine[prof <= prof[i] + 1.0]
        sigma = 0.5 * float(inside.max() - inside.min()) if inside.size > 1 else 0.0
        fit_b = _channel_fit(pred_b, f_b, rec, noise)
        params = _parameters(name, x_best, sigma, bow0, f_b)
        params["E_factor"] = f0 * f_b
        candidates.append(Candidate(name, params, chi_b, 2, chi_b + 2 * math.log(N),
                                    rms_before, _rms(fit_b), fit_b,
                                    tuple(zip(map(float, fine), map(float, prof)))))

    candidates.sort(key=lambda c: c.score)
    best = candidates[0]
    gain = baseline.score - best.score
    verdict = best.effect if (best.effect != "none" and gain > DECISIVE) else "none"
    ambiguous: tuple[str, ...] = ()
    distinguish = ""
    if verdict != "none":
        close = [c.effect for c in candidates[1:]
                 if c.effect != "none" and c.score - best.score < TIE]
        if close:
            ambiguous = (best.effect, *close)
            distinguish = "; ".join(DISTINGUISH.get(frozenset({best.effect, other}),
                                                    "a further channel")
                                    for other in close)
    mismatch = _locate(fit_before, rec, noise, bow)
    chosen = best if verdict != "none" else baseline
    calibrated = {"E_psi": bow.material.E * chosen.parameters["E_factor"] / u.PSI,
                  "E_factor": chosen.parameters["E_factor"]}
    explanation = _explain(verdict, best, baseline, mismatch, ambiguous, distinguish, gain, rec)
    return Diagnosis(verdict=verdict, explanation=explanation, calibrated=calibrated,
                     candidates=tuple(candidates), fit_before=fit_before, fit_after=chosen.fit,
                     mismatch=mismatch, ambiguous=ambiguous, distinguish=distinguish,
                     n_points=N, noise={"force_lbf": rec.sigma_force / u.LBF,
                                        "speed_fps": rec.sigma_speed / u.FPS,
                                        "estimated": dict(rec.sigma_estimated)})


def _parameters(name: str, x: float, sigma: float, bow0: Bow, f: float) -> dict:
    if name == "hysteresis":
        return {"hysteresis": x, "hysteresis_sigma": sigma}
    if name == "string_elasticity":
        out = {"brace_strain": x, "brace_strain_sigma": sigma}
        if x > 0:
            out["EA_lbf"] = f * _brace_tension_cached(bow0) / x / u.LBF
        return out
    if name == "string_mass":
        return {"extra_string_mass_gr": x, "extra_string_mass_gr_sigma": sigma,
                "string_mass_gr": bow0.string.mass / u.GR + x}
    if name == "limb_set":
        return {"set_in": x, "set_in_sigma": sigma}
    if name == "damping":
        return {"damping_ratio": x, "damping_ratio_sigma": sigma}
    return {name: x}


def _explain(verdict, best, baseline, loc, ambiguous, distinguish, gain, rec) -> str:
    where = _words_mismatch(loc)
    if verdict == "none":
        if best.effect == "none" or gain <= 0:
            return (f"The calibrated bow file explains the recording within the noise "
                    f"(chi2/point {loc['chi2_per_point']:.2f}); no candidate effect improves the "
                    f"fit by enough to justify its parameter. {where[0].upper() + where[1:]}.")
        return (f"No effect is needed: the best candidate ({best.effect}) improves BIC by only "
                f"{gain:.1f} (needs {DECISIVE:g}). {where[0].upper() + where[1:]}.")
    eff = EFFECTS[verdict]
    p = {k: v for k, v in best.parameters.items() if not k.endswith("_sigma") and k != "E_factor"}
    ptxt = ", ".join(f"{k} = {v:.3g}" for k, v in p.items())
    unit = {"force_draw": "lbf", "let_down": "lbf", "chronograph": "ft/s"}
    before = ", ".join(f"{ch} {v:.2f} {unit[ch]}" for ch, v in best.rms_before.items())
    after = ", ".join(f"{ch} {v:.2f} {unit[ch]}" for ch, v in best.rms_after.items())
    text = (f"Missing physics: {verdict} — {eff.describe}. What points to it: {where}. "
            f"Fitted {ptxt}; BIC improves by {gain:.1f} over the calibrated baseline. "
            f"RMS residuals before: {before}; after: {after}.")
    if ambiguous:
        text += (f" {', '.join(ambiguous[1:])} explain(s) the data about as well "
                 f"(BIC within {TIE:g}); to tell them apart: {distinguish}.")
    return text


def plot_residuals(d: Diagnosis, rec: Recording, fig=None):
    """Residuals per channel before (calibrated baseline) and after (the verdict's fit)."""
    import matplotlib.pyplot as plt
    chans = list(d.fit_before)
    if fig is None:
        fig = plt.figure(figsize=(4.2 * len(chans), 3.4))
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
                label=f"after ({d.verdict}): rms {a['rms']:.2f} {a['unit']}")
        ax.set_xlabel(xl[ch])
        ax.set_ylabel(f"data − model [{b['unit']}]")
        ax.set_title(ch.replace("_", "-"))
        ax.legend(fontsize="small")
    fig.tight_layout()
    return fig
