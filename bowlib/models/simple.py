"""The simple model of "Bow and Arrow Efficiency" (Fig. 5) and its matching (the appendix).

Each limb is a rigid handle section, an inner limb from joint 1 (at ``L10`` from the limb root,
spring ``K1``) to joint 2 (at ``L20``, spring ``K2``) carrying the point mass ``M2``, and a
massless outer limb to the tip.  The dynamics are those of :mod:`bowlib.models.lumped`.

Matching, exactly as the appendix describes it:

1. EI(s) and ρA(s) of the limb (:mod:`bowlib.limb`).
2. The small-deflection response of the clamped limb to a tip force ``F`` perpendicular to it:
   ``x2 = F (L1 − s)/EI``, ``x1 = ∫x2`` (slope), ``x = ∫x1`` (deflection) and
   ``y = ∫√(1 − x1²)``.  *Typo corrected:* the appendix writes ``√(1 − x(u)²)``; the integrand is
   the slope ``x1``, since dy/ds = cos(angle) = √(1 − slope²).
3. For a chosen ``L20``, with ``X2 = x(L20)``, ``Y2 = y(L20)``: joint 2 of the model must sit
   where the limb's point ``L20`` goes, ``Y2 = L10 + √(L21² − X2²)``, ``X2 = L21 sin a1``, which
   gives exactly ``L21 = [(Y2 − L20)² + X2²] / [2 (L20 − Y2)]``.  For a small force this is the
   appendix's ``L21 = ½ x(L20)² / (L20 − y(L20))`` (*typo corrected:* the appendix prints
   ``xt(L20)`` without the square); in the limit F → 0 it is ``x(L20)² / ∫₀^L20 x1² ds``, which
   for a limb bending in a circular arc is ``¾ L20`` — Hickman's three-quarter lever.
   Then ``L10 = L20 − L21``, ``L32 = L1 − L20``, ``L31 = L21 + L32``,
   ``K1 = F L31 L21 / x(L20)`` (inner limb turned by the moment F·L31) and
   ``K2 = F L32² / [x(L30) − F L31²/K1]``, where ``x(L30)`` is the limb's tip deflection
   (``L30 = L1``, the tip).  By construction the model has the limb's exact small-deflection tip
   compliance ``L31²/K1 + L32²/K2 = x(L1)/F``.
4. ``L20`` and ``M2`` are chosen by least squares so that the model's tip response to a small
   step force at the tip matches that of the six-joint chain (:mod:`bowlib.models.chain`).  The
   model's response is closed-form: the massless outer limb deflects at once by ``F L32²/K2``,
   the inner limb oscillates, ``x(t) = F L32²/K2 + F L31²/K1 (1 − cos ωt)``, ω² = K1/(M2 L21²).
   *Typo corrected:* the appendix's kinetic energy ``½ M2 L1² v_a1²`` must read ``L21``: M2 sits at
   the end of the inner limb.

The fit window ``t_fit`` is not given in the paper; the default is half the period of the
six-joint chain's first mode (the limb's power stroke lasts about that long, see the chapter,
which also shows how the results depend on this choice).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .. import units as u
from ..bow import Bow, validate
from ..limb import EI, limb_mass
from ..shot import Shot
from . import chain as _chain
from . import lumped
from .lumped import LumpedLimb, ModelError

__all__ = ["StaticMatch", "SimpleParams", "static_match", "step_response", "match", "parameters",
           "build", "static_curve", "shoot", "plot_schematic", "plot_parameters", "plot_step_fit",
           "PAPER", "KooiComparison", "kooi_comparison", "WindowSensitivity",
           "window_sensitivity", "DEFAULT_T_FIT"]

DEFAULT_T_FIT = 0.5            # fit window, in periods of the six-joint chain's first mode
DEFAULT_SAMPLES = 400          # time samples of the least-squares fit
_GRID = 8001                   # points of the small-deflection integrals


@dataclass(frozen=True)
class StaticMatch:
    """The appendix's static matching for one choice of ``L20`` (all lengths [m]).

    Attributes
    ----------
    L1, L20, L10, L21, L32, L31 : float
        Working limb, joint 2, joint 1, inner limb, outer limb, joint 1 to tip [m].
    K1, K2 : float
        Torsion springs [N m/rad] (``K2 = inf`` when ``L32 = 0``).
    force : float
        The small tip force used [N].
    X2, Y2 : float
        Deflection and height of the limb's point ``L20`` under ``force`` [m].
    shortening : float
        ``L20 − Y2`` [m] (computed as ∫x1²/(1 + √(1 − x1²)), free of cancellation).
    tip_deflection : float
        ``x(L30)``, the limb's tip deflection under ``force`` [m].
    L21_limit : float
        ``x(L20)² / ∫₀^L20 x1² ds``, the F → 0 limit of ``L21`` (independent check) [m].
    """

    L1: float
    L20: float
    L10: float
    L21: float
    L32: float
    L31: float
    K1: float
    K2: float
    force: float
    X2: float
    Y2: float
    shortening: float
    tip_deflection: float
    L21_limit: float

    @property
    def compliance(self) -> float:
        """Model tip compliance L31²/K1 + L32²/K2 [m/N]."""
        c = self.L31**2 / self.K1
        return c if self.L32 == 0 else c + self.L32**2 / self.K2

    def limb(self, y0: float, M2: float) -> LumpedLimb:
        return LumpedLimb(y0=y0, L10=self.L10, L21=self.L21, L32=self.L32, K1=self.K1,
                          K2=0.0 if self.L32 == 0 else self.K2, M2=M2)


def _cumtrapz(f: np.ndarray, s: np.ndarray) -> np.ndarray:
    out = np.zeros_like(f)
    out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s))
    return out


def _grid(L1: float, L20: float, n: int) -> tuple[np.ndarray, int]:
    """A grid on [0, L1] with a node at L20; returns (s, index of L20)."""
    n1 = max(int(round(n * L20 / L1)), 2)
    s1 = np.linspace(0.0, L20, n1)
    if L20 >= L1:
        return s1, n1 - 1
    s2 = np.linspace(L20, L1, max(n - n1, 2))
    return np.concatenate((s1, s2[1:])), n1 - 1


def static_match(bow: Bow, L20: float, force: float | None = None, n: int = _GRID) -> StaticMatch:
    """Steps 2–3 of the appendix: ``L10, L21, K1, K2`` for joint 2 at ``L20`` [m].

    Parameters
    ----------
    bow : Bow
    L20 : float
        Arc length of joint 2 from the limb root [m], ``0 < L20 <= L1``.
    force : float, optional
        The small tip force [N]; default the force that deflects the tip by 0.1 % of the limb
        length (the results are independent of it to ~1e-6).
    n : int
        Grid points of the integrals (trapezoidal rule, error O(n⁻²)).

    Raises
    ------
    ModelError
        If ``L20`` lies outside the working limb or the matching gives no valid model.
    """
    L1 = bow.limb_length
    if not (math.isfinite(L20) and 0.0 < L20 <= L1 * (1 + 1e-12)):
        raise ModelError(f"L20: joint 2 must lie on the working limb, 0 < L20 <= "
                         f"{L1 / u.IN:g} in, got {L20 / u.IN:g} in")
    L20 = float(min(L20, L1))
    s, i2 = _grid(L1, L20, n)
    curv = (L1 - s) / EI(bow, s)                     # x2 per unit force
    if force is None:
        slope = _cumtrapz(curv, s)
        force = 1e-3 * L1 / _cumtrapz(slope, s)[-1]
    if not (math.isfinite(force) and force > 0):
        raise ModelError(f"force: must be positive, got {force:g} N")
    x2 = force * curv
    x1 = _cumtrapz(x2, s)                            # slope
    x = _cumtrapz(x1, s)                             # deflection
    # y = ∫√(1 − x1²) (the appendix prints x for x1); L20 − y(L20) without cancellation:
    short = _cumtrapz(x1**2 / (1.0 + np.sqrt(1.0 - x1**2)), s)
    X2 = float(x[i2])
    Y2 = L20 - float(short[i2])
    x_tip = float(x[-1])
    L21 = ((Y2 - L20) ** 2 + X2**2) / (2.0 * (L20 - Y2))
    L21_limit = float((x[i2] / force) ** 2 / _cumtrapz((x1 / force) ** 2, s)[i2])
    L10 = L20 - L21
    L32 = L1 - L20
    L31 = L21 + L32
    if not L10 >= 0.0:
        raise ModelError(f"L20: with joint 2 at {L20 / u.IN:g} in joint 1 would fall inside "
                         f"the handle (L10 = {L10 / u.IN:g} in)")
    K1 = force * L31 * L21 / X2
    if L32 > 0:
        rest = x_tip - force * L31**2 / K1
        if not rest > 0:
            raise ModelError(f"L20: with joint 2 at {L20 / u.IN:g} in the outer limb would "
                             f"need a negative spring K2")
        K2 = force * L32**2 / rest
    else:
        K2 = math.inf
    return StaticMatch(L1=L1, L20=L20, L10=L10, L21=L21, L32=L32, L31=L31, K1=K1, K2=K2,
                       force=float(force), X2=X2, Y2=Y2, shortening=float(short[i2]),
                       tip_deflection=x_tip, L21_limit=L21_limit)


def step_response(sm: StaticMatch, M2: float, t: np.ndarray, force: float = 1.0) -> np.ndarray:
    """Tip deflection [m] of the simple model's limb at times ``t`` [s] after a small step force
    ``force`` [N] at the tip (closed form, see the module docstring)."""
    omega = math.sqrt(sm.K1 / (M2 * sm.L21**2))
    jump = 0.0 if sm.L32 == 0 else force * sm.L32**2 / sm.K2
    return jump + force * sm.L31**2 / sm.K1 * (1.0 - np.cos(omega * np.asarray(t, float)))


@dataclass(frozen=True)
class SimpleParams:
    """The fitted simple model of one bow (the paper's Fig. 7 modelling parameters).

    Attributes
    ----------
    static : StaticMatch
        The static matching at the fitted ``L20``.
    M2 : float
        Point mass at joint 2 [kg].
    limb : LumpedLimb
        The lumped limb (with the handle).
    n_chain : int
        Joints of the chain the step response was fitted to.
    t_fit : float
        Length of the fit window [s].
    rms : float
        Root-mean-square misfit of the step responses, relative to the chain's static tip
        deflection [-].
    chain_period : float
        Period of the chain's first mode [s].
    limb_mass : float
        Mass of one working limb [kg].
    """

    static: StaticMatch
    M2: float
    limb: LumpedLimb
    n_chain: int
    t_fit: float
    rms: float
    chain_period: float
    limb_mass: float

    @property
    def omega(self) -> float:
        """Angular frequency of the model's inner limb, √(K1/(M2 L21²)) [rad/s]."""
        return math.sqrt(self.limb.K1 / (self.M2 * self.limb.L21**2))

    def table(self) -> dict[str, float]:
        """The parameters in archers' units (in, in-lbf/rad, gr)."""
        s = self.static
        return {"L10_in": s.L10 / u.IN, "L20_in": s.L20 / u.IN, "L21_in": s.L21 / u.IN,
                "L32_in": s.L32 / u.IN, "K1_inlbf_rad": s.K1 / (u.LBF * u.IN),
                "K2_inlbf_rad": s.K2 / (u.LBF * u.IN), "M2_gr": self.M2 / u.GR,
                "M2_over_limb_mass": self.M2 / self.limb_mass}


def match(bow: Bow, n_chain: int = 6, t_fit: float | None = None,
          samples: int = DEFAULT_SAMPLES, n: int = _GRID) -> SimpleParams:
    """Step 4 of the appendix: ``L20`` and ``M2`` by least squares on the tip step response.

    Parameters
    ----------
    bow : Bow
    n_chain : int
        Joints of the reference chain (the paper: 6).
    t_fit : float, optional
        Fit window [s]; default :data:`DEFAULT_T_FIT` periods of the chain's first mode.
    samples : int
        Evenly spaced times in the window.
    n : int
        Grid of the small-deflection integrals.
    """
    validate(bow)
    if bow.limb.set != 0.0:
        raise ModelError("[limb] set_in: the simple model assumes straight unstrung limbs "
                         "(set and reflex are not modelled)")
    try:
        return _match(bow, int(n_chain), None if t_fit is None else float(t_fit), int(samples),
                      n)
    except ModelError as exc:
        if not str(exc).startswith("L20"):
            raise
        # the fit's own parameter is no key of the bow file: say what it means for the design
        raise ModelError(
            "[limb] s: the simple model cannot be fitted to this limb: no two-joint lever "
            "(inner limb with a mass, massless outer limb) matches its statics and its "
            "vibration (the limb's stiffness or mass is spread too unevenly for the model); "
            "use the detailed model (--model detailed)") from None


@functools.lru_cache(maxsize=64)
def _match(bow: Bow, n_chain: int, t_fit: float | None, samples: int, n: int) -> SimpleParams:
    # deterministic and keyed by the (frozen) design: the cache never changes a result
    ch = _chain.chain(bow, n_chain)
    period = ch.fundamental_period()
    if t_fit is None:
        t_fit = DEFAULT_T_FIT * period
    if not (math.isfinite(t_fit) and t_fit > 0):
        raise ModelError(f"t_fit: must be positive, got {t_fit:g} s")
    t = np.linspace(0.0, t_fit, samples)
    target = _chain.step_response(ch, t)
    ref = ch.compliance()
    L1 = bow.limb_length
    m_limb = limb_mass(bow)
    # the static matching is linear in the force: do it once per L20 with a unit force scale
    cache: dict[float, StaticMatch] = {}

    def sm_at(f: float) -> StaticMatch:
        key = round(f, 14)
        if key not in cache:
            cache[key] = static_match(bow, f * L1, n=n)
        return cache[key]

    def resid(p):
        sm = sm_at(float(p[0]))
        M2 = m_limb * math.exp(p[1])
        unit = step_response(sm, M2, t) / 1.0
        # step_response is per newton; the chain's too
        return (unit - target) / ref

    best = None
    for f0 in (0.6, 0.8, 0.95):
        sm0 = sm_at(f0)
        # first guess of M2: match the chain's first frequency
        w1 = 2.0 * math.pi / period
        M20 = sm0.K1 / (w1**2 * sm0.L21**2)
        try:
            sol = least_squares(resid, [f0, math.log(M20 / m_limb)],
                                bounds=([0.2, -8.0], [1.0, 3.0]), x_scale=[0.1, 0.5],
                                xtol=1e-12, ftol=1e-12, gtol=1e-12)
        except ModelError:
            continue
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None:
        raise ModelError("L20: no valid simple model could be fitted to the step response")
    f, q = best.x
    sm = static_match(bow, float(f) * L1, n=n)
    M2 = m_limb * math.exp(q)
    limb = sm.limb(0.5 * bow.handle, M2)
    rms = float(np.sqrt(np.mean(best.fun**2)))
    return SimpleParams(static=sm, M2=M2, limb=limb, n_chain=n_chain, t_fit=t_fit, rms=rms,
                        chain_period=period, limb_mass=m_limb)


def parameters(bow: Bow, L20: float | None = None, M2: float | None = None,
               **fit_options) -> SimpleParams:
    """The simple model of ``bow``: fitted (:func:`match`), or with ``L20`` [m] and ``M2`` [kg]
    given (the statics are still matched to the limb)."""
    if L20 is None and M2 is None:
        return match(bow, **fit_options)
    validate(bow)
    if L20 is None or M2 is None:
        raise ModelError("L20, M2: give both or neither")
    if not (math.isfinite(M2) and M2 > 0):
        raise ModelError(f"M2: must be positive, got {M2:g} kg")
    sm = static_match(bow, L20)
    ch = _chain.chain(bow, fit_options.get("n_chain", 6))
    return SimpleParams(static=sm, M2=M2, limb=sm.limb(0.5 * bow.handle, M2),
                        n_chain=ch.n, t_fit=math.nan, rms=math.nan,
                        chain_period=ch.fundamental_period(), limb_mass=limb_mass(bow))


def build(bow: Bow, params: SimpleParams | None = None, EA: float | None = None) -> lumped.LumpedBow:
    """The braced simple model of ``bow`` (string ``EA`` [N] default ``bow.string.EA``)."""
    params = parameters(bow) if params is None else params
    EA = bow.string.EA if EA is None else EA
    return lumped.build(params.limb, bow.brace, bow.draw, EA)


def static_curve(bow: Bow, params: SimpleParams | None = None, EA: float | None = None,
                 points: int = 33) -> lumped.StaticCurve:
    """The simple model's force-draw curve and tip trajectory from brace to full draw."""
    return lumped.force_draw(build(bow, params, EA), points=points)


def shoot(bow: Bow, arrow_mass: float | None = None, params: SimpleParams | None = None,
          EA: float | None = None, rtol: float = lumped.DEFAULT_RTOL, samples: int = 161,
          early_exit: str = "raise", **fit_options) -> Shot:
    """Shoot an arrow with the simple model.

    Parameters
    ----------
    bow : Bow
    arrow_mass : float, optional
        Arrow mass [kg]; default ``bow.arrow.mass``.
    params : SimpleParams, optional
        Fitted parameters (default :func:`parameters` of ``bow``; pass them to skip the fit).
    EA : float, optional
        String stiffness [N]; default ``bow.string.EA`` (inextensible unless the bow file gives
        ``[string] EA_lbf``).
    rtol : float
        Integrator tolerance.
    samples : int
        History samples.
    early_exit : {"raise", "keep"}
        See :func:`bowlib.models.lumped.simulate`: an arrow thrown off long before brace is
        refused by default.
    **fit_options
        Passed to :func:`match` (``n_chain``, ``t_fit``, ``samples``).

    Returns
    -------
    Shot
        ``arrow_force`` is the string's pull on the arrow and the third of the string moving
        with it (−M_as ẍ; compare it with ``static_force``); ``string_tension`` the tension.
    """
    validate(bow)
    lumped.refuse_friction(bow, "the simple model")
    m = lumped.arrow_mass_of(bow, arrow_mass)
    params = parameters(bow, **fit_options) if params is None else params
    lb = build(bow, params, EA)
    return lumped.simulate(lb, float(m), bow.string.mass, bow.string.centre_mass, model="simple",
                           rtol=rtol, samples=samples, params=params, early_exit=early_exit)


# --- figure ---------------------------------------------------------------------------------------

def plot_schematic(params: SimpleParams, ax=None, bow: Bow | None = None,
                   states=("unstrung", "braced", "full draw")):
    """Fig. 5: the simple model of the upper limb, drawn from its parameters.

    With ``bow`` the braced and fully drawn states (and the string) are drawn too.
    """
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 6))
    p = params.limb
    lb = lumped.build(p, bow.brace, bow.draw, bow.string.EA) if bow is not None else None
    cfg = {"unstrung": (0.0, 0.0, None, dict(color="0.55", ls="--", lw=1.5))}
    if lb is not None:
        cfg["braced"] = (lb.brace_a1, lb.brace_a2, lb.brace, dict(color="tab:brown", lw=2.5))
        cfg["full draw"] = (lb.full_a1, lb.full_a2, lb.draw, dict(color="tab:green", lw=2))
    ax.plot([0, 0], [0, p.y0], color="0.25", lw=8, solid_capstyle="butt", label="handle")
    for name in states:
        if name not in cfg:
            continue
        a1, a2, x, style = cfg[name]
        pts = p.points(a1, a2)
        ax.plot(pts[:, 0], pts[:, 1], label=name, **style)
        if x is not None:
            ax.plot([pts[-1, 0], x], [pts[-1, 1], 0.0], color=style["color"], lw=0.8)
            ax.plot([x], [0.0], "o", color=style["color"], ms=4)
        size = 40 + 400 * params.M2 / params.limb_mass
        ax.scatter([pts[2, 0]], [pts[2, 1]], s=size, color="tab:blue", zorder=4)
        ax.scatter(pts[1:3, 0], pts[1:3, 1], s=25, facecolor="white", edgecolor="k", zorder=5)
    pts = p.points(0.0)
    labels = [("$L_{10}$", 0.5 * (pts[0] + pts[1])), ("$L_{21}$", 0.5 * (pts[1] + pts[2])),
              ("$L_{32}$", 0.5 * (pts[2] + pts[3]))]
    for text, xy in labels:
        ax.annotate(text, xy, xytext=(-8, 0), textcoords="offset points", va="center",
                    ha="right")
    ax.annotate("$K_1$", pts[1], xytext=(8, -10), textcoords="offset points")
    p2 = p.points(lb.brace_a1, lb.brace_a2)[2] if lb is not None else pts[2]
    ax.annotate("$K_2$, $M_2$", p2, xytext=(9, -3), textcoords="offset points")
    if bow is not None:
        ax.annotate("string centre\n(arrow nock)", (bow.draw, 0.0), xytext=(0, 10),
                    textcoords="offset points", fontsize=8, ha="center")
        ax.set_xlim(-0.2, bow.draw + 0.08)
    else:
        ax.set_xlim(-0.2, 0.3)
    ax.set_ylim(-0.05, None)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Simple model (upper limb)")
    ax.legend(loc="center right", fontsize=8)
    return ax


# --- the paper's comparison and the sensitivity of the fit -----------------------------------------

#: The paper's table "Comparison with Kooi's model" and its 10-grains-per-pound speed (the paper's
#: own numbers, typed from the text): draw weight [lbf] at 28 in, stored energy [ft-lb], arrow
#: speed [ft/s], efficiency.
PAPER = {
    "kooi": {"draw_weight_lbf": 35.08, "stored_energy_ftlb": 33.31, "arrow_speed_fps": 172.65,
             "efficiency": 0.765},
    "simple": {"draw_weight_lbf": 34.9, "stored_energy_ftlb": 33.86, "arrow_speed_fps": 176.1,
               "efficiency": 0.78},
    "simple_10gpp_fps": 183.6,
}


@dataclass(frozen=True)
class KooiComparison:
    """The simple model of a bow next to the paper's "Kooi vs Simple" row.

    Attributes
    ----------
    shot : Shot
        The shot with the bow's own arrow.
    shot_10gpp : Shot
        The shot with an arrow of 10 grains per pound of the model's draw weight.
    shot_10gpp_exact : Shot
        The same with 10 grains per pound of the exact (large-deflection) draw weight.
    ours : dict
        Draw weight [lbf], stored energy [ft-lb], arrow speed [ft/s], efficiency.
    paper : dict
        The paper's simple-model row.
    difference : dict
        ours / paper − 1 for each entry [-].
    """

    shot: Shot
    shot_10gpp: Shot
    shot_10gpp_exact: Shot
    ours: dict
    paper: dict
    difference: dict


def kooi_comparison(bow: Bow, params: SimpleParams | None = None) -> KooiComparison:
    """The "Kooi vs Simple" table for ``bow`` (the paper's is the KL bow with, by the preset,
    a 385 gr arrow, a 105 gr string and a 6 in brace)."""
    from ..statics import draw_curve
    params = parameters(bow) if params is None else params
    shot = shoot(bow, params=params)
    m10 = 10.0 * shot.draw_weight / u.LBF * u.GR
    m10x = 10.0 * draw_curve(bow).draw_weight / u.LBF * u.GR
    s10 = shoot(bow, arrow_mass=m10, params=params)
    s10x = shoot(bow, arrow_mass=m10x, params=params)
    ours = {"draw_weight_lbf": shot.draw_weight / u.LBF,
            "stored_energy_ftlb": shot.stored_energy / u.FTLB,
            "arrow_speed_fps": shot.arrow_speed / u.FPS, "efficiency": shot.efficiency,
            "speed_10gpp_fps": s10.arrow_speed / u.FPS}
    paper = dict(PAPER["simple"], speed_10gpp_fps=PAPER["simple_10gpp_fps"])
    diff = {k: ours[k] / paper[k] - 1.0 for k in paper}
    return KooiComparison(shot=shot, shot_10gpp=s10, shot_10gpp_exact=s10x, ours=ours,
                          paper=paper, difference=diff)


@dataclass(frozen=True)
class WindowSensitivity:
    """How the fitted model and its shot depend on the fit window.

    Attributes
    ----------
    periods : ndarray
        Fit windows in periods of the chain's first mode.
    L20_fraction, M2, rms, speed, efficiency, draw_weight : ndarray
        L20/L1 [-], M2 [kg], fit misfit [-], arrow speed [m/s], efficiency [-] and draw
        weight [N] for each window.
    """

    periods: np.ndarray
    L20_fraction: np.ndarray
    M2: np.ndarray
    rms: np.ndarray
    speed: np.ndarray
    efficiency: np.ndarray
    draw_weight: np.ndarray


def window_sensitivity(bow: Bow, periods=(0.25, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0),
                       n_chain: int = 6, arrow_mass: float | None = None) -> WindowSensitivity:
    """Refit the simple model with fit windows of ``periods`` first-mode periods and shoot."""
    T1 = _chain.chain(bow, n_chain).fundamental_period()
    rows = []
    for k in periods:
        p = match(bow, n_chain=n_chain, t_fit=k * T1)
        s = shoot(bow, arrow_mass, params=p, samples=3)
        rows.append((p.static.L20 / p.static.L1, p.M2, p.rms, s.arrow_speed, s.efficiency,
                     s.draw_weight))
    a = np.array(rows)
    return WindowSensitivity(periods=np.asarray(periods, float), L20_fraction=a[:, 0],
                             M2=a[:, 1], rms=a[:, 2], speed=a[:, 3], efficiency=a[:, 4],
                             draw_weight=a[:, 5])


def plot_parameters(bow: Bow, params: SimpleParams, ax=None):
    """Fig. 7: the modelling parameters of ``bow`` — EI(s) and ρA(s) along the working limb, each
    on its own axis, with the simple model's joints, springs and mass."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    from ..limb import rhoA
    s = np.linspace(0.0, bow.limb_length, 401)
    ei = EI(bow, s) / (u.LBF * u.IN**2)
    ra = rhoA(bow, s) / (u.GR / u.IN)
    # EI and ρA are often proportional (constant thickness): each on its own axis, the ρA axis
    # scaled so that its curve runs in the lower half, told apart by colour, style and markers
    ax.plot(s / u.IN, ei, color="tab:blue", lw=2, marker="o", markevery=(0, 50), label="EI(s)")
    ax.set_xlabel("distance from the handle along the limb, s [in]")
    ax.set_ylabel("EI [lbf in²]", color="tab:blue")
    ax.set_ylim(0, 1.3 * ei.max())
    ax2 = ax.twinx()
    ax2.plot(s / u.IN, ra, color="tab:brown", ls="--", marker="s", markevery=(25, 50), ms=5,
             label="ρA(s)")
    ax2.set_ylabel("ρA [gr/in]", color="tab:brown")
    ax2.set_ylim(0, 2.3 * ra.max())
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="lower left", fontsize="small")
    sm = params.static
    for pos, text in ((sm.L10, f"joint 1: $L_{{10}}$ = {sm.L10 / u.IN:.2f} in\n"
                               f"$K_1$ = {sm.K1 / (u.LBF * u.IN):.0f} in-lbf/rad"),
                      (sm.L20, f"joint 2: $L_{{20}}$ = {sm.L20 / u.IN:.2f} in\n"
                               f"$K_2$ = {sm.K2 / (u.LBF * u.IN):.0f} in-lbf/rad\n"
                               f"$M_2$ = {params.M2 / u.GR:.0f} gr")):
        ax.axvline(pos / u.IN, color="0.3", ls="--", lw=1)
        ax.annotate(text, (pos / u.IN, ax.get_ylim()[1] * 0.97), xytext=(-4, 0),
                    textcoords="offset points", ha="right", va="top", fontsize=8)
    ax.set_title("Modelling parameters")
    return ax


def plot_step_fit(bow: Bow, params: SimpleParams, ax=None, periods: float = 1.0):
    """The tip's response to a unit step force: the chain the model was fitted to and the
    fitted simple model [in/lbf vs ms]; the fit window is shaded."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.8))
    ch = _chain.chain(bow, params.n_chain)
    t = np.linspace(0.0, periods * params.chain_period, 401)
    ax.plot(t * 1e3, _chain.step_response(ch, t) * u.LBF / u.IN, label=f"{ch.n}-joint chain")
    ax.plot(t * 1e3, step_response(params.static, params.M2, t) * u.LBF / u.IN,
            label="simple model (fitted)")
    if math.isfinite(params.t_fit):
        ax.axvspan(0.0, params.t_fit * 1e3, color="0.9", zorder=0, label="fit window")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("tip deflection per force [in/lbf]")
    ax.legend()
    return ax
