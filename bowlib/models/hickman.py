"""Hickman's model (1937, the paper's Fig. 1).

Each limb is a rigid massless lever, three quarters of the working limb ``B1`` long, hinged
``B1/4`` from the handle with a torsion spring (tip force ∝ angle), a point mass at its end, and an
inextensible string; one third of the string mass moves with the arrow.  It is the simple model
with joint 2 at the tip (``L32 = 0``); the core is :mod:`bowlib.models.lumped`.  (For a limb that
bends in a circular arc the appendix's matching gives exactly ``L21 = ¾ L20``: Hickman's lever is
the simple model's static matching with ``L20 = B1``.)

Parameters from a bow (:func:`parameters`):

- geometry: hinge at ``B1/4`` from the limb root, lever ``¾ B1`` (Hickman's choice);
- spring ``K``: chosen so that the model's draw force at full draw equals the exact
  (large-deflection) draw weight of the bow with an inextensible string
  (:func:`bowlib.statics.draw_curve`); the model's force is linear in ``K``, so this is one
  division;
- mass ``M``: the limb's kinetic energy when it moves in the shape of its small tip-force
  deflection ``x(s)``, ``M = ∫ ρA (x(s)/x(B1))² ds`` (+ the tip mass): the point mass at the lever's
  end carries the limb's kinetic energy at the tip speed.

Why the model is "too good".  With the lever, the arrow position ``x`` is a function of the lever
angle ``A`` whose derivative (Hickman's velocity ratio ``R``) becomes infinite as the string
straightens at brace; the lever stops exactly there and all the energy stored between brace and
full draw is in the arrow and the string share — efficiency of arrow + string share = 1.  In the
angle coordinate that is a singularity; in the arrow position it is not (``A(x)`` is analytic with
``A'(brace) = 0``), so the integration uses ``x`` (see :func:`bowlib.models.lumped._eval_lever`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import units as u
from ..bow import Bow, validate
from ..limb import rhoA, small_deflection, limb_mass
from ..shot import Shot
from ..statics import DEFAULT_N, draw_curve
from . import lumped
from .lumped import LumpedLimb, ModelError

__all__ = ["HickmanParams", "parameters", "build", "static_curve", "shoot", "exit_tension",
           "exit_time_quadrature", "plot_schematic", "LEVER"]

LEVER = 0.75        # Hickman's lever, as a fraction of the working limb


@dataclass(frozen=True)
class HickmanParams:
    """Hickman's model of one bow.

    Attributes
    ----------
    limb : LumpedLimb
        The lever (``L32 = 0``): ``L10`` hinge offset, ``L21`` lever, ``K1`` spring, ``M2`` mass.
    lever : float
        Lever length as a fraction of the working limb [-].
    target_draw_weight : float
        The exact draw weight the spring was matched to [N].
    limb_mass : float
        Mass of one working limb [kg].
    """

    limb: LumpedLimb
    lever: float
    target_draw_weight: float
    limb_mass: float

    def table(self) -> dict[str, float]:
        """Parameters in archers' units."""
        p = self.limb
        return {"hinge_in": p.L10 / u.IN, "lever_in": p.L21 / u.IN,
                "K_inlbf_rad": p.K1 / (u.LBF * u.IN), "M_gr": p.M2 / u.GR,
                "M_over_limb_mass": p.M2 / self.limb_mass}


def kinetic_mass(bow: Bow, n: int = 8001) -> float:
    """Tip mass with the kinetic energy of the limb moving in its static tip-force deflection
    shape, ∫ρA (x/x_tip)² ds + tip mass [kg]."""
    sd = small_deflection(bow, 1.0, n=n)
    phi = sd.x / sd.x[-1]
    return float(np.trapezoid(rhoA(bow, sd.s) * phi**2, sd.s)) + bow.limb.tip_mass


def parameters(bow: Bow, lever: float = LEVER, draw_weight: float | None = None,
               mass: float | None = None, n: int = DEFAULT_N) -> HickmanParams:
    """Hickman's parameters for ``bow`` (see the module docstring).

    Parameters
    ----------
    bow : Bow
    lever : float
        Lever length as a fraction of the working limb (Hickman: 3/4), in (0, 1].
    draw_weight : float, optional
        Draw weight the spring is matched to [N]; default the exact statics with ``n`` bars.
    mass : float, optional
        Point mass [kg]; default :func:`kinetic_mass`.
    """
    validate(bow)
    if bow.limb.set != 0.0:
        raise ModelError("[limb] set_in: Hickman's model assumes straight unstrung limbs")
    if not (math.isfinite(lever) and 0.0 < lever <= 1.0):
        raise ModelError(f"lever: must be a fraction of the working limb in (0, 1], got {lever!r}")
    L1 = bow.limb_length
    if draw_weight is None:
        # the limb's own draw weight: exact statics with an inextensible string (Hickman's)
        rigid = bow if bow.string.inextensible else bow.replace(string=dict(EA=math.inf))
        draw_weight = draw_curve(rigid, n=n, points=9).draw_weight
    if not (math.isfinite(draw_weight) and draw_weight > 0):
        raise ModelError(f"draw_weight: must be positive, got {draw_weight!r} N")
    M = kinetic_mass(bow) if mass is None else float(mass)
    if not (math.isfinite(M) and M > 0):
        raise ModelError(f"mass: must be positive, got {M!r} kg")
    unit = LumpedLimb(y0=0.5 * bow.handle, L10=(1.0 - lever) * L1, L21=lever * L1, L32=0.0,
                      K1=1.0, K2=0.0, M2=M)
    # the inextensible lever's draw force is proportional to K
    F1 = lumped.build(unit, bow.brace, bow.draw, points=2).draw_weight
    limb = LumpedLimb(y0=unit.y0, L10=unit.L10, L21=unit.L21, L32=0.0,
                      K1=float(draw_weight / F1), K2=0.0, M2=M)
    return HickmanParams(limb=limb, lever=float(lever), target_draw_weight=float(draw_weight),
                         limb_mass=limb_mass(bow))


def build(bow: Bow, params: HickmanParams | None = None, EA: float = math.inf,
          points: int = 17) -> lumped.LumpedBow:
    """Hickman's lever strung (inextensible string unless ``EA`` [N] is given) and braced."""
    params = parameters(bow) if params is None else params
    return lumped.build(params.limb, bow.brace, bow.draw, EA, points=points)


def static_curve(bow: Bow, params: HickmanParams | None = None,
                 points: int = 33) -> lumped.StaticCurve:
    """Force-draw curve and tip trajectory of Hickman's model."""
    return lumped.force_draw(build(bow, params), points=points)


def shoot(bow: Bow, arrow_mass: float | None = None, params: HickmanParams | None = None,
          rtol: float = lumped.DEFAULT_RTOL, samples: int = 161) -> Shot:
    """Shoot an arrow with Hickman's model (always an inextensible string; ``bow.string.EA`` is
    ignored — that is Marlow's model).

    Parameters
    ----------
    bow : Bow
    arrow_mass : float, optional
        Arrow mass [kg]; default ``bow.arrow.mass``.
    params : HickmanParams, optional
        Default :func:`parameters` of ``bow``.
    rtol : float
        Integrator tolerance.
    samples : int
        History samples.
    """
    validate(bow)
    lumped.refuse_friction(bow, "Hickman's model")
    m = lumped.arrow_mass_of(bow, arrow_mass)
    params = parameters(bow) if params is None else params
    lb = build(bow, params)
    return lumped.simulate(lb, float(m), bow.string.mass, bow.string.centre_mass,
                           model="hickman", rtol=rtol, samples=samples, params=params)


def exit_tension(lb: lumped.LumpedBow, speed: float) -> float:
    """String tension at arrow exit in closed form [N].

    At brace the lever angle is ``A0`` (``L sin A0 = b``) and, near it, ``A − A0 = ξ²/(2 l b)``
    for an arrow at ``b + ξ`` (``l`` the half string), so ``A'' = 1/(l b)`` and the lever's moment
    balance ``M L² Ä = −K A + T b`` with ``Ä = A'' v²`` gives

        T_exit = (M L² v² / (l b) + K A0) / b,

    finite, but growing without bound as the arrow gets lighter (v² ∝ 1/M_as) or the brace
    height smaller.  ``speed`` is the arrow speed at exit [m/s].
    """
    p = lb.limb
    b = lb.brace
    A0 = math.asin(b / p.L21)
    return (p.M2 * p.L21**2 * speed**2 / (lb.l * b) + p.K1 * A0) / b


def exit_time_quadrature(lb: lumped.LumpedBow, M_as: float, nodes: int = 64) -> float:
    """Time from release to exit by the energy integral, an independent check of the ODE [s].

    With ``m(x) = M_as + 2 M L² A'(x)²`` the energy gives ``ẋ² = 2 (V(x_d) − V(x)) / m(x)`` and
    ``t = ∫ dx / |ẋ|`` from brace to full draw.  The substitution ``x = x_d − (x_d − b) w²``
    removes the inverse-square-root singularity at release; Gauss-Legendre in ``w``.
    """
    p = lb.limb
    xd, b = lb.draw, lb.brace
    Vd = p.K1 * lumped._eval_lever(p, lb.l, xd)[0] ** 2
    g, wts = np.polynomial.legendre.leggauss(nodes)
    w = 0.5 * (g + 1.0)
    total = 0.0
    for wi, wt in zip(w, wts):
        x = xd - (xd - b) * wi * wi
        A, A1 = lumped._eval_lever(p, lb.l, x)[:2]
        m = M_as + 2.0 * p.M2 * p.L21**2 * A1 * A1
        dV = Vd - p.K1 * A * A
        # dx = 2 (x_d − b) w dw; |ẋ| = √(2 dV / m); dV ≈ F_d (x_d − b) w² near w = 0
        total += 0.5 * wt * 2.0 * (xd - b) * wi / math.sqrt(2.0 * dV / m)
    return total


def plot_schematic(params: HickmanParams, ax=None, bow: Bow | None = None, elastic: bool = False):
    """Fig. 1 (Fig. 2 with ``elastic=True``): Hickman's lever model of the upper limb, drawn from
    its parameters; with ``bow`` also braced and at full draw with the string."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 6))
    p = params.limb
    ax.plot([0, 0], [0, p.y0], color="0.25", lw=8, solid_capstyle="butt", label="handle")
    ax.plot([0, 0], [p.y0, p.y1], color="0.45", lw=5, solid_capstyle="butt",
            label="rigid (B1/4)")
    ax.plot([0, 0], [p.y1, p.y1 + p.L21], color="0.6", ls="--", lw=1.2, label="unstrung")
    if bow is not None:
        lb = lumped.build(p, bow.brace, bow.draw, points=2)
        for a, x, color, name in ((lb.brace_a1, bow.brace, "tab:brown", "braced"),
                                  (lb.full_a1, bow.draw, "tab:green", "full draw")):
            pts = p.points(a)
            ax.plot(pts[1:3, 0], pts[1:3, 1], color=color, lw=2.5, label=name)
            tip = pts[2]
            if elastic:
                _zigzag(ax, tip, (x, 0.0), color)
            else:
                ax.plot([tip[0], x], [tip[1], 0.0], color=color, lw=0.8)
            ax.plot([x], [0.0], "o", color=color, ms=4)
            ax.scatter([tip[0]], [tip[1]], s=80, color="tab:blue", zorder=4)
    else:
        ax.scatter([0.0], [p.y1 + p.L21], s=80, color="tab:blue", zorder=4)
    ax.scatter([0.0], [p.y1], s=40, facecolor="white", edgecolor="k", zorder=5)
    ax.annotate("hinge + torsion spring K", (0.0, p.y1), xytext=(8, -10),
                textcoords="offset points", fontsize=8)
    ax.annotate("lever ¾ B1, mass M at its end", (0.0, p.y1 + 0.5 * p.L21), xytext=(-8, 0),
                textcoords="offset points", ha="right", fontsize=8, rotation=90, va="center")
    ax.set_xlim(-0.2, (bow.draw if bow is not None else 0.3) + 0.08)
    ax.set_ylim(-0.05, None)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Marlow's model (upper limb)" if elastic else "Hickman's model (upper limb)")
    ax.legend(loc="center right", fontsize=8)
    return ax


def _zigzag(ax, a, b, color, turns: int = 14, width: float = 0.012):
    """Draw an elastic string from ``a`` to ``b`` as a spring."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    L = float(np.hypot(*d))
    t = np.linspace(0.0, 1.0, 4 * turns + 1)
    nrm = np.array([-d[1], d[0]]) / L
    off = width * np.sin(2 * np.pi * turns * t)
    off[:4] = off[-4:] = 0.0
    pts = a[None, :] + t[:, None] * d[None, :] + off[:, None] * nrm[None, :]
    ax.plot(pts[:, 0], pts[:, 1], color=color, lw=0.8)
