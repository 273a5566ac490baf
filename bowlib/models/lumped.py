"""The lever-model core shared by Hickman's, Marlow's and the simple model.

One limb (the upper; the lower is its mirror image) is a rigid part from the limb root to
joint 1, an *inner limb* of length ``L21`` from joint 1 to joint 2 turning about joint 1 against
a torsion spring ``K1``, with a point mass ``M2`` at joint 2, and a massless *outer limb* of
length ``L32`` from joint 2 to the tip turning about joint 2 against a spring ``K2``
(the paper's Fig. 5).  With ``L32 = 0`` there is no outer limb and the model is Hickman's lever
(Fig. 1): a massless lever with a point mass at its end.  The string is inextensible
(``EA = inf``) or elastic (Marlow, Fig. 2); one third of its mass (plus any centre mass) moves
with the arrow.

Geometry (as in :mod:`bowlib.statics`): the limb line is the y axis, the handle's centre the
origin, the string centre (and the arrow's nock) at ``(x, 0)``; the limb root is at
``(0, handle/2)``, joint 1 at ``(0, y1)`` with ``y1 = handle/2 + L10``.  Angles ``a1`` (inner
limb) and ``a2`` (outer limb) are measured from the y axis toward the archer (+x); the unstrung
limbs are straight (``a1 = a2 = 0``).  Everything is for the whole bow: the potential energy is
``V = K1 a1² + K2 (a2 − a1)²`` (two limbs) plus the string's strain energy, the kinetic energy
``T = M2 L21² ȧ1² + ½ M_as ẋ²``.

Because the outer limb and the string are massless, ``a2`` is not a degree of freedom: it
follows from the string (inextensible: the string length fixes ``a2(a1, x)``; elastic: the outer
limb is in equilibrium at every instant, ∂V/∂a2 = 0).  The mass matrix in the coordinates
``(a1, x)`` is then constant and diagonal, and the equations of motion are simply

    2 M2 L21² ä1 = −∂W/∂a1,      M_as ẍ = −∂W/∂x,

with ``W(a1, x)`` the potential with ``a2`` eliminated.  Hickman's model with an inextensible
string has one degree of freedom; it is integrated in the arrow position ``x`` (see
:func:`_eval_lever`), which removes the singularity of the lever angle coordinate at brace
(``dx/dA → ∞``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from .. import units as u
from ..bow import BowFileError
from ..shot import Shot
from . import _dop853

__all__ = ["LumpedLimb", "LumpedBow", "StaticCurve", "ModelError", "build", "force_draw",
           "simulate", "MAX_BRACE_STRETCH", "DEFAULT_RTOL", "STRING_INERTIA",
           "plot_arrow_force", "plot_string_tension", "plot_energy"]

MAX_BRACE_STRETCH = 0.05   # as statics.MAX_BRACE_STRETCH: refuse strings that stretch > 5 % at brace
DEFAULT_RTOL = 1e-8        # integrator tolerance: energy conserved to ~1e-8, speeds to ~1e-9
# An arrow that leaves the string more than this fraction of the power stroke before brace has
# been thrown off by a limb too heavy for it: the shot is refused (the detailed model's
# separation check says the same for the continuous limb).
EARLY_EXIT = 0.1


class ModelError(BowFileError):
    """A lumped model cannot be built or run for this input; the message names the parameter."""


def arrow_mass_of(bow, arrow_mass: float | None) -> float:
    """The arrow mass of a shot [kg]: ``arrow_mass``, or the bow's arrow; refused unless
    positive, finite and at most :data:`bowlib.bow.MAX_ARROW_MASS`."""
    from ..bow import check_arrow_mass
    m = bow.arrow.mass if arrow_mass is None else arrow_mass
    try:
        return check_arrow_mass(m, "[arrow] mass_gr" if arrow_mass is None else "arrow_mass")
    except BowFileError as exc:
        raise ModelError(str(exc)) from None


def refuse_friction(bow, model: str) -> None:
    """The lever models have no internal friction: a bow file with ``[material] hysteresis``
    or ``damping`` is refused (as ``set_in`` is), never silently shot lossless."""
    for key in ("hysteresis", "damping"):
        if getattr(bow.material, key) != 0.0:
            raise ModelError(f"[material] {key}: {model} has no internal friction of the limb "
                             f"(it would shoot this bow as if {key} were 0); use the detailed "
                             f"model (--model detailed), or remove the key")


@dataclass(frozen=True)
class LumpedLimb:
    """Parameters of one lumped limb (the paper's Fig. 5; Hickman's Fig. 1 when ``L32 == 0``).

    Attributes
    ----------
    y0 : float
        Height of the limb root above the handle's centre, half the handle [m].
    L10 : float
        Rigid part of the working limb, root to joint 1 [m].
    L21 : float
        Inner limb, joint 1 to joint 2 [m].
    L32 : float
        Outer limb, joint 2 to the tip [m]; 0 for Hickman's lever.
    K1 : float
        Torsion spring at joint 1 [N m/rad].
    K2 : float
        Torsion spring at joint 2 [N m/rad] (unused when ``L32 == 0``).
    M2 : float
        Point mass at joint 2 [kg] (one limb).
    """

    y0: float
    L10: float
    L21: float
    L32: float
    K1: float
    K2: float
    M2: float

    def __post_init__(self):
        for name in ("y0", "L10", "L21", "L32", "K1", "K2", "M2"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def y1(self) -> float:
        """Height of joint 1 above the handle's centre [m]."""
        return self.y0 + self.L10

    @property
    def L20(self) -> float:
        """Arc length of joint 2 from the limb root [m]."""
        return self.L10 + self.L21

    @property
    def L31(self) -> float:
        """Joint 1 to the tip along the straight limb [m]."""
        return self.L21 + self.L32

    @property
    def length(self) -> float:
        """Working limb length ``L10 + L21 + L32`` [m]."""
        return self.L10 + self.L21 + self.L32

    @property
    def lever(self) -> bool:
        """True for Hickman's lever (no outer limb)."""
        return self.L32 == 0.0

    def compliance(self) -> float:
        """Small-deflection tip compliance ``L31²/K1 + L32²/K2`` [m/N]."""
        c = self.L31**2 / self.K1
        return c if self.lever else c + self.L32**2 / self.K2

    def points(self, a1: float, a2: float | None = None) -> np.ndarray:
        """Root, joint 1, joint 2 and tip positions, shape (4, 2) [m]."""
        a2 = a1 if a2 is None else a2
        p1 = np.array([0.0, self.y1])
        p2 = p1 + self.L21 * np.array([math.sin(a1), math.cos(a1)])
        p3 = p2 + self.L32 * np.array([math.sin(a2), math.cos(a2)])
        return np.array([[0.0, self.y0], p1, p2, p3])

    def validate(self) -> None:
        for name in ("y0", "L10"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ModelError(f"{name}: must not be negative, got {v:g} m")
        for name in ("L21", "K1", "M2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ModelError(f"{name}: must be positive, got {v:g}")
        if not (math.isfinite(self.L32) and self.L32 >= 0):
            raise ModelError(f"L32: must not be negative, got {self.L32:g} m")
        if self.L32 > 0 and not (math.isfinite(self.K2) and self.K2 > 0):
            raise ModelError(f"K2: must be positive, got {self.K2:g} N m/rad")


@dataclass(frozen=True)
class LumpedBow:
    """A lumped limb strung and braced: everything a shot needs except the arrow.

    Attributes
    ----------
    limb : LumpedLimb
    brace, draw : float
        Brace height and full draw [m].
    EA : float
        Axial stiffness of the string [N]; ``inf`` = inextensible.
    l : float
        Half string length when braced (stretched by the brace tension if elastic) [m].
    l0 : float
        Unstretched half string length [m] (= ``l`` if inextensible).
    brace_a1, brace_a2 : float
        Limb angles at brace [rad].
    brace_tension : float
        String tension at brace [N].
    full_a1, full_a2 : float
        Limb angles at full draw [rad].
    draw_weight : float
        Static draw force at full draw [N].
    brace_energy, full_energy : float
        Potential energy at brace and at full draw [J].
    full_tension : float
        String tension at full draw [N].
    curve : StaticCurve
        The static force-draw curve from brace to full draw (``points`` of :func:`build`).
    """

    limb: LumpedLimb
    brace: float
    draw: float
    EA: float
    l: float
    l0: float
    brace_a1: float
    brace_a2: float
    brace_tension: float
    full_a1: float
    full_a2: float
    draw_weight: float
    brace_energy: float
    full_energy: float
    full_tension: float
    curve: "StaticCurve | None" = field(default=None, repr=False)

    @property
    def stored_energy(self) -> float:
        """Energy stored from brace to full draw [J]."""
        return self.full_energy - self.brace_energy

    @property
    def inextensible(self) -> bool:
        return math.isinf(self.EA)


# --- the reduced potential -------------------------------------------------------------------------

def _eval_inext(p: LumpedLimb, l: float, a1: float, x: float):
    """Inextensible string, outer limb present.  Returns (W, W_a1, W_x, T, a2, xt, yt)."""
    L21, L32 = p.L21, p.L32
    s1, c1 = math.sin(a1), math.cos(a1)
    qx = L21 * s1 - x
    qy = p.y1 + L21 * c1
    rho2 = qx * qx + qy * qy
    rho = math.sqrt(rho2)
    cc = (l * l - rho2 - L32 * L32) / (2.0 * L32 * rho)
    if not -1.0 <= cc <= 1.0:
        raise ValueError("string cannot reach")
    # the branch with the tip on the archer's side of the line string centre -> joint 2
    a2 = math.atan2(qx, qy) + math.acos(cc)
    s2, c2 = math.sin(a2), math.cos(a2)
    dx = qx + L32 * s2                        # x_tip − x
    yt = qy + L32 * c2
    g2 = L32 * (dx * c2 - yt * s2)            # ½ ∂G/∂a2, G = |tip − centre|² − l²  (< 0)
    g1 = L21 * (dx * c1 - yt * s1)            # ½ ∂G/∂a1
    m2 = p.K2 * (a2 - a1)                     # moment in spring 2 [N m]
    W = p.K1 * a1 * a1 + m2 * (a2 - a1)
    Wa1 = 2.0 * p.K1 * a1 - 2.0 * m2 * (g1 / g2 + 1.0)
    Wx = 2.0 * m2 * dx / g2
    T = -m2 * l / g2                          # the outer limb in moment balance
    return W, Wa1, Wx, T, a2, dx + x, yt


def _a2_elastic(p: LumpedLimb, l0: float, k: float, a1: float, x: float, guess: float) -> float:
    """Outer-limb angle in equilibrium with an elastic string, ∂V/∂a2 = 0.

    f(a2) = K2 (a2 − a1) + T ∂l/∂a2 is negative at a2 = a1 (the string pulls the outer limb
    toward the archer) and positive where the string reaches its rest length (a2*), and smooth
    in between (the string taut): a safeguarded Newton iteration in that bracket.
    """
    s1, c1 = math.sin(a1), math.cos(a1)
    qx = p.L21 * s1 - x
    qy = p.y1 + p.L21 * c1
    rho2 = qx * qx + qy * qy
    rho = math.sqrt(rho2)
    if math.hypot(qx + p.L32 * s1, qy + p.L32 * c1) <= l0:
        return a1                                   # slack even with the outer limb straight
    cc = (l0 * l0 - rho2 - p.L32 * p.L32) / (2.0 * p.L32 * rho)
    if not -1.0 <= cc <= 1.0:
        raise ValueError("string cannot reach")
    hi = math.atan2(qx, qy) + math.acos(cc)         # a2*: the string exactly at rest length
    lo = a1
    if not hi > lo:
        raise ValueError("outer limb bent backward")
    a2 = guess if lo < guess < hi else 0.5 * (lo + hi)
    for _ in range(100):
        s2, c2 = math.sin(a2), math.cos(a2)
        dx = qx + p.L32 * s2
        yt = qy + p.L32 * c2
        ls = math.hypot(dx, yt)
        T = k * (ls - l0)
        l_a2 = p.L32 * (dx * c2 - yt * s2) / ls
        l_a2a2 = (p.L32 * p.L32 - p.L32 * (dx * s2 + yt * c2) - l_a2 * l_a2) / ls
        f = p.K2 * (a2 - a1) + T * l_a2
        if f > 0:
            hi = a2
        else:
            lo = a2
        df = p.K2 + k * l_a2 * l_a2 + T * l_a2a2
        new = a2 - f / df if df > 0 else 0.5 * (lo + hi)
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - a2) < 1e-14 or hi - lo < 1e-14:
            return new
        a2 = new
    raise ValueError("outer limb equilibrium did not converge")


def _eval_elastic(p: LumpedLimb, l0: float, EA: float, a1: float, x: float, a2: float):
    """Elastic string.  With an outer limb, ``a2`` (a first guess) is found from ∂V/∂a2 = 0.
    Returns (W, W_a1, W_x, T, a2, xt, yt)."""
    k = EA / l0
    s1, c1 = math.sin(a1), math.cos(a1)
    if p.L32 > 0.0:
        a2 = _a2_elastic(p, l0, k, a1, x, a2)
    else:
        a2 = a1
    s2, c2 = math.sin(a2), math.cos(a2)
    xt = p.L21 * s1 + p.L32 * s2
    yt = p.y1 + p.L21 * c1 + p.L32 * c2
    dx = xt - x
    ls = math.hypot(dx, yt)
    stretch = ls - l0
    T = k * stretch if stretch > 0.0 else 0.0
    l_a1 = p.L21 * (dx * c1 - yt * s1) / ls
    W = p.K1 * a1 * a1 + p.K2 * (a2 - a1) ** 2 + (k * stretch * stretch if stretch > 0.0 else 0.0)
    # envelope theorem: ∂V/∂a2 = 0, so only the explicit a1 and x dependence remains
    Wa1 = 2.0 * p.K1 * a1 - 2.0 * p.K2 * (a2 - a1) + 2.0 * T * l_a1
    Wx = -2.0 * T * dx / ls
    return W, Wa1, Wx, T, a2, xt, yt


def _eval_lever(p: LumpedLimb, l: float, x: float):
    """Hickman's lever with an inextensible string, as a function of the arrow position ``x``.

    The lever angle A(x) satisfies |tip − (x, 0)| = l.  In the angle coordinate the arrow's
    position has an infinite derivative at brace (Hickman's velocity ratio R → ∞); as a function
    of ``x`` the angle is analytic there with A'(brace) = 0, which is what makes the integration
    robust.  Returns (A, A', A'', dx, yt) with dx = x_tip − x.
    """
    L = p.L21
    rho2 = x * x + p.y1 * p.y1
    rho = math.sqrt(rho2)
    cc = (l * l - rho2 - L * L) / (2.0 * L * rho)
    if not -1.0 <= cc <= 1.0:
        raise ValueError("string cannot reach")
    A = math.atan2(-x, p.y1) + math.acos(cc)
    s, c = math.sin(A), math.cos(A)
    dx = L * s - x
    yt = p.y1 + L * c
    D = L * (dx * c - yt * s)                 # ½ ∂G/∂A  (< 0)
    A1 = dx / D
    dN = L * c * A1 - 1.0
    dyt = -L * s * A1
    dD = L * (dN * c - dx * s * A1 - dyt * s - yt * c * A1)
    A2 = (dN * D - dx * dD) / (D * D)
    return A, A1, A2, dx, yt


# --- statics ---------------------------------------------------------------------------------------

def _W(parts, a1: float, x: float, a2_guess: float):
    """The reduced potential and its derivatives for ``parts = (limb, l, l0, EA)`` (two-joint
    limb, or the elastic lever): (W, W_a1, W_x, T, a2, x_tip, y_tip)."""
    p, l, l0, EA = parts
    if math.isinf(EA):
        return _eval_inext(p, l, a1, x)
    return _eval_elastic(p, l0, EA, a1, x, a2_guess)


def _equilibrium(parts, x: float, a1: float, a2: float) -> tuple[float, tuple]:
    """Static equilibrium ∂W/∂a1 = 0 at draw ``x`` by the secant method from ``a1``; a trial
    outside the model's geometry (the string cannot reach) halves the step."""
    r0 = _W(parts, a1, x, a2)
    f0 = r0[1]
    h = 1e-7
    b1, r1 = a1 + h, None
    for _ in range(30):
        try:
            r1 = _W(parts, b1, x, r0[4])
            break
        except ValueError:
            h = -0.5 * h
            b1 = a1 + h
    if r1 is None:
        raise ValueError("no neighbourhood inside the geometry")
    f1 = r1[1]
    step = 1.0
    for _ in range(80):
        if f1 == f0:
            break
        step = f1 * (b1 - a1) / (f1 - f0)
        step = max(-0.2, min(0.2, step))
        for _ in range(40):
            try:
                r_new = _W(parts, b1 - step, x, r1[4])
                break
            except ValueError:
                step *= 0.5
        else:
            raise ValueError("left the geometry")
        a1, f0 = b1, f1
        b1 = b1 - step
        r1, f1 = r_new, r_new[1]
        if abs(step) < 1e-13:
            break
    else:
        if not abs(step) < 1e-9:       # a very stiff string: the residual is noisy at ~1e-10
            raise ValueError("equilibrium did not converge")
    # a stable equilibrium: W convex in a1
    h = 1e-7
    try:
        curvature = _W(parts, b1 + h, x, r1[4])[1] - _W(parts, b1 - h, x, r1[4])[1]
    except ValueError:
        curvature = 1.0                # at the edge of the geometry; accepted
    if not curvature > 0:
        raise ValueError("unstable equilibrium")
    return b1, r1


def _continuation(parts, x0: float, a1: float, a2: float, x1: float, depth: int = 0):
    """Equilibrium at ``x1`` from the one at ``x0`` (angles ``a1``, ``a2``), halving the draw
    step where a direct solve fails."""
    try:
        return _equilibrium(parts, x1, a1, a2)
    except ValueError:
        if depth >= 12:
            raise
    xm = 0.5 * (x0 + x1)
    a1m, rm = _continuation(parts, x0, a1, a2, xm, depth + 1)
    guess = a1m + (a1m - a1) * (x1 - xm) / (xm - x0)
    try:
        return _equilibrium(parts, x1, guess, rm[4])
    except ValueError:
        return _continuation(parts, xm, a1m, rm[4], x1, depth + 1)


def _brace_angles(p: LumpedLimb, brace: float) -> tuple[float, float, float]:
    """Limb angles and string tension at brace (string straight, tip at x = brace)."""
    if p.lever:
        if brace >= p.L21:
            raise ModelError(f"[bow] brace_in: {brace / u.IN:g} in cannot be reached by a lever "
                             f"of {p.L21 / u.IN:g} in")
        a1 = math.asin(brace / p.L21)
        return a1, a1, p.K1 * a1 / brace
    # linear first guess: tip force F0 that deflects the tip by the brace height
    F0 = brace / p.compliance()
    a1 = F0 * p.L31 / p.K1
    a2 = a1 + F0 * p.L32 / p.K2
    for _ in range(100):
        s1, c1, s2, c2 = math.sin(a1), math.cos(a1), math.sin(a2), math.cos(a2)
        f1 = p.L21 * s1 + p.L32 * s2 - brace
        f2 = p.K2 * (a2 - a1) * brace - p.K1 * a1 * p.L32 * s2
        j11, j12 = p.L21 * c1, p.L32 * c2
        j21 = -p.K2 * brace - p.K1 * p.L32 * s2
        j22 = p.K2 * brace - p.K1 * a1 * p.L32 * c2
        det = j11 * j22 - j12 * j21
        if det == 0 or not math.isfinite(det):
            break
        d1 = (f1 * j22 - f2 * j12) / det
        d2 = (j11 * f2 - j21 * f1) / det
        scale = max(1.0, max(abs(d1), abs(d2)) / 0.2)
        a1 -= d1 / scale
        a2 -= d2 / scale
        if max(abs(d1), abs(d2)) < 1e-15:
            break
    ok = (abs(p.L21 * math.sin(a1) + p.L32 * math.sin(a2) - brace) < 1e-12
          and 0 < a1 < math.pi / 2 and a1 < a2 < math.pi)
    if not ok:
        raise ModelError(f"[bow] brace_in: the lumped limb cannot be braced at "
                         f"{brace / u.IN:g} in")
    return a1, a2, p.K1 * a1 / brace


def build(limb: LumpedLimb, brace: float, draw: float, EA: float = math.inf,
          points: int = 17) -> LumpedBow:
    """Brace the lumped limb and find full draw.

    Parameters
    ----------
    limb : LumpedLimb
    brace, draw : float
        Brace height and full draw [m]; ``brace < draw``.
    EA : float
        Axial stiffness of the string [N]; ``inf`` = inextensible.
    points : int
        Draw positions of the static curve kept in the result (evenly spaced).

    Raises
    ------
    ModelError
        If the limb cannot be braced, the string is too elastic to brace (stretch above
        :data:`MAX_BRACE_STRETCH`), or the bow cannot be drawn to ``draw``.
    """
    limb.validate()
    if not (math.isfinite(brace) and brace > 0):
        raise ModelError(f"[bow] brace_in: must be positive, got {brace / u.IN:g} in")
    if not (math.isfinite(draw) and draw > brace):
        raise ModelError(f"[bow] draw_in: must be more than the brace height "
                         f"({draw / u.IN:g} in <= {brace / u.IN:g} in)")
    if not EA > 0:
        raise ModelError(f"[string] EA_lbf: must be positive, got {EA / u.LBF:g} lbf")
    a1b, a2b, Tb = _brace_angles(limb, brace)
    l = limb.y1 + limb.L21 * math.cos(a1b) + limb.L32 * math.cos(a2b)
    if math.isinf(EA):
        l0 = l
    else:
        if Tb / EA > MAX_BRACE_STRETCH:
            raise ModelError(f"[string] EA_lbf: the string is too elastic to brace: it would "
                             f"stretch {100 * Tb / EA:.1f} % under the brace tension "
                             f"{Tb / u.LBF:.1f} lbf (limit {100 * MAX_BRACE_STRETCH:g} %)")
        l0 = l / (1.0 + Tb / EA)
    Wb = limb.K1 * a1b**2 + limb.K2 * (a2b - a1b) ** 2
    if not math.isinf(EA):
        Wb += EA / l0 * (l - l0) ** 2
    lb = LumpedBow(limb=limb, brace=brace, draw=draw, EA=EA, l=l, l0=l0, brace_a1=a1b,
                   brace_a2=a2b, brace_tension=Tb, full_a1=a1b, full_a2=a2b, draw_weight=0.0,
                   brace_energy=Wb, full_energy=Wb, full_tension=Tb)
    curve = force_draw(lb, np.linspace(brace, draw, max(int(points), 2)))
    return replace(lb, full_a1=float(curve.a1[-1]), full_a2=float(curve.a2[-1]),
                   draw_weight=float(curve.force[-1]),
                   full_energy=float(curve.energy[-1] + Wb),
                   full_tension=float(curve.tension[-1]), curve=curve)


@dataclass(frozen=True)
class StaticCurve:
    """Static force-draw curve of a lumped model.

    Attributes
    ----------
    draw, force, tension, energy : ndarray
        Draw [m], draw force [N], string tension [N], energy stored relative to brace [J].
    a1, a2 : ndarray
        Limb angles [rad].
    tip : ndarray, shape (k, 2)
        Tip positions (the tip trajectory) [m].
    """

    draw: np.ndarray
    force: np.ndarray
    tension: np.ndarray
    energy: np.ndarray
    a1: np.ndarray
    a2: np.ndarray
    tip: np.ndarray

    @property
    def draw_weight(self) -> float:
        return float(self.force[-1])

    @property
    def stored_energy(self) -> float:
        return float(self.energy[-1])


def force_draw(lb: LumpedBow, draws: np.ndarray | None = None, points: int = 33) -> StaticCurve:
    """Static force-draw curve of ``lb`` at draw positions ``draws`` [m] (increasing from the
    brace height; default ``points`` evenly spaced from brace to full draw)."""
    if draws is None:
        draws = np.linspace(lb.brace, lb.draw, points)
    draws = np.asarray(draws, dtype=float)
    p = lb.limb
    k = len(draws)
    out = {key: np.empty(k) for key in ("force", "tension", "energy", "a1", "a2")}
    tip = np.empty((k, 2))
    if p.lever and lb.inextensible:
        for i, x in enumerate(draws):
            try:
                A, A1, A2, dx, yt = _eval_lever(p, lb.l, float(x))
            except ValueError:
                raise ModelError(f"[bow] draw_in: the lever model cannot be drawn to "
                                 f"{x / u.IN:.2f} in") from None
            out["a1"][i] = out["a2"][i] = A
            out["force"][i] = 2.0 * p.K1 * A * A1
            out["energy"][i] = p.K1 * A * A - lb.brace_energy
            out["tension"][i] = lb.l * p.K1 * A / (-p.L21 * (dx * math.cos(A) - yt * math.sin(A)))
            tip[i] = (dx + x, yt)
        return StaticCurve(draw=draws, tip=tip, **out)
    parts = (p, lb.l, lb.l0, lb.EA)
    a1, a2 = lb.brace_a1, lb.brace_a2
    x_last = lb.brace
    prev = None
    for i, x in enumerate(draws):
        x = float(x)
        guess = a1
        if prev is not None and i >= 2 and draws[i - 1] != draws[i - 2]:
            guess = a1 + (a1 - prev) * (x - draws[i - 1]) / (draws[i - 1] - draws[i - 2])
        try:
            a1_new, r = _equilibrium(parts, x, guess, a2)
        except ValueError:
            try:
                a1_new, r = _continuation(parts, x_last, a1, a2, x)
            except ValueError:
                raise ModelError(f"[bow] draw_in: the lumped model has no static equilibrium "
                                 f"at {x / u.IN:.2f} in") from None
        prev, a1, x_last = a1, a1_new, x
        W, Wa1, Wx, T, a2, xt, yt = r
        out["a1"][i], out["a2"][i] = a1, a2
        out["force"][i] = Wx
        out["tension"][i] = T
        out["energy"][i] = W - lb.brace_energy
        tip[i] = (xt, yt)
    return StaticCurve(draw=draws, tip=tip, **out)


# --- dynamics --------------------------------------------------------------------------------------

STRING_INERTIA = ("lumped", "linear")


class _Motion:
    """Equations of motion of one lumped bow with one arrow (pure functions of the state)."""

    def __init__(self, lb: LumpedBow, arrow_mass: float, string_mass: float, centre_mass: float,
                 string_inertia: str):
        p = self.p = lb.limb
        self.lb = lb
        self.m_a = arrow_mass
        self.m_c = centre_mass
        self.m_s = string_mass
        self.linear = string_inertia == "linear"
        self.lever = p.lever and lb.inextensible
        if self.linear and not (p.lever and not lb.inextensible):
            # the linear string profile is implemented for the elastic lever (Marlow) only; with
            # an inextensible string the tips are at rest at exit, so the exit state (and the
            # arrow speed) is the same as with the lumped third
            self.linear = False
        # the mass that moves rigidly with the arrow (the force on it is the "arrow force")
        self.M_rigid = arrow_mass + centre_mass + (0.0 if self.linear else string_mass / 3.0)
        self.J = 2.0 * p.M2 * p.L21**2      # both limbs about joint 1
        self.a2_last = lb.full_a2

    # --- (a1, x) models ---
    def _reduced(self, a1, x):
        lb = self.lb
        if lb.inextensible:
            return _eval_inext(self.p, lb.l, a1, x)
        r = _eval_elastic(self.p, lb.l0, lb.EA, a1, x, self.a2_last)
        self.a2_last = r[4]
        return r

    def _accel(self, a1, x, w1, v):
        """(ä1, ẍ, reduced potential tuple)."""
        r = self._reduced(a1, x)
        if not self.linear:
            return -r[1] / self.J, -r[2] / self.M_rigid, r
        c = self.m_s / 6.0 * self.p.L21
        M11 = self.J + self.m_s / 3.0 * self.p.L21**2
        M12 = c * math.cos(a1)
        M22 = self.M_rigid + self.m_s / 3.0
        f1 = -r[1]
        f2 = -r[2] + c * math.sin(a1) * w1 * w1
        det = M11 * M22 - M12 * M12
        return (f1 * M22 - f2 * M12) / det, (M11 * f2 - M12 * f1) / det, r

    # --- Hickman's lever, coordinate x ---
    def _lever(self, x, v):
        p = self.p
        A, A1, A2, dx, yt = _eval_lever(p, self.lb.l, x)
        m = self.M_rigid + self.J * A1 * A1
        dm = 2.0 * self.J * A1 * A2
        acc = -(2.0 * p.K1 * A * A1 + 0.5 * dm * v * v) / m
        return acc, (A, A1, A2, dx, yt)

    def rhs(self, t, y):
        if self.lever:
            return [y[1], self._lever(y[0], y[1])[0]]
        if self.lb.inextensible:       # the common case, flattened for speed
            r = _eval_inext(self.p, self.lb.l, y[0], y[1])
            return [y[2], y[3], -r[1] / self.J, -r[2] / self.M_rigid]
        aa, ax, _ = self._accel(y[0], y[1], y[2], y[3])
        return [y[2], y[3], aa, ax]

    def arrow_force(self, t, y):
        """Force of the string on the mass moving with the arrow, toward the bow [N]."""
        if self.lever:
            return -self.M_rigid * self._lever(y[0], y[1])[0]
        if not self.linear:
            return self._reduced(y[0], y[1])[2]      # = −M_as ẍ
        return -self.M_rigid * self._accel(y[0], y[1], y[2], y[3])[1]

    def y0(self):
        lb = self.lb
        return [lb.draw, 0.0] if self.lever else [lb.full_a1, lb.draw, 0.0, 0.0]

    def state(self, y) -> dict:
        """Everything at one instant: positions, velocities, force, tension, energies."""
        p, lb = self.p, self.lb
        if self.lever:
            x, v = float(y[0]), float(y[1])
            acc, (A, A1, A2, dx, yt) = self._lever(x, v)
            a1 = a2 = A
            w1 = A1 * v
            Add = A2 * v * v + A1 * acc
            # the lever in moment balance, M L² Ä = −K A + (torque of the string): finite at
            # brace, where the string's own expression F l / (2 (x − x_tip)) is 0/0
            T = lb.l * (0.5 * self.J * Add + p.K1 * A) / (
                -p.L21 * (dx * math.cos(A) - yt * math.sin(A)))
            W = p.K1 * A * A
            tip = (dx + x, yt)
            force = -self.M_rigid * acc
            ke_string = 0.5 * (self.m_s / 3.0 + self.m_c) * v * v
        else:
            a1, x, w1, v = (float(q) for q in y)
            aa, acc, r = self._accel(a1, x, w1, v)
            W, _, Wx, T, a2, xt, yt = r
            tip = (xt, yt)
            force = -self.M_rigid * acc
            if self.linear:
                vtx = p.L21 * math.cos(a1) * w1
                vty = -p.L21 * math.sin(a1) * w1
                ke_string = (self.m_s / 6.0 * (v * v + v * vtx + vtx * vtx + vty * vty)
                             + 0.5 * self.m_c * v * v)
            else:
                ke_string = 0.5 * (self.m_s / 3.0 + self.m_c) * v * v
        return {"x": x, "v": v, "a1": a1, "a2": a2, "w1": w1, "force": force, "tension": T,
                "tip": tip, "W": W, "arrow": 0.5 * self.m_a * v * v,
                "string_kinetic": ke_string, "limb_kinetic": 0.5 * self.J * w1 * w1}


def simulate(lb: LumpedBow, arrow_mass: float, string_mass: float, centre_mass: float = 0.0,
             model: str = "lumped", rtol: float = DEFAULT_RTOL, atol: float | None = None,
             samples: int = 161, static_curve: StaticCurve | None = None,
             string_inertia: str = "lumped", params: Any = None,
             solver: str = "dop853", early_exit: str = "raise") -> Shot:
    """Release from static equilibrium at full draw and integrate to arrow exit.

    The arrow leaves when the force of the string on it falls to zero; this is an event of the
    integrator (DOP853), located to machine precision, not a fixed time.  Lossless: the
    energy of the history stays equal to the stored energy (to ~1e-8 with the default
    tolerance).

    Parameters
    ----------
    lb : LumpedBow
    arrow_mass : float
        Arrow mass [kg].
    string_mass : float
        Mass of the whole string [kg].
    centre_mass : float
        Extra mass at the string centre [kg], moving with the arrow.
    model : str
        Name stored in the result.
    rtol, atol : float
        Integrator tolerances (``atol`` default ``rtol * 1e-3`` in scaled units).
    samples : int
        Number of history samples from release to exit.
    static_curve : StaticCurve, optional
        Static curve for the ``static_force`` history (default ``lb.curve``).
    string_inertia : {"lumped", "linear"}
        ``"lumped"`` (Hickman, the paper): one third of the string mass moves with the arrow.
        ``"linear"``: the string's velocity varies linearly from tip to centre (its kinetic
        energy ``m_s/6 (v_c² + v_c·v_t + v_t²)``); implemented for the elastic lever (Marlow),
        where the tips still move at exit.  With an inextensible string the two agree at exit.
    params : any
        Stored in the result (the model's parameters).
    solver : {"dop853", "scipy"}
        The integrator: bowlib's lean DOP853 for few unknowns (:mod:`bowlib.models._dop853`,
        the default, about twice as fast) or :func:`scipy.integrate.solve_ivp` with
        ``method="DOP853"`` (the same method; kept as the reference).
    early_exit : {"raise", "keep"}
        An arrow that leaves the string more than ``EARLY_EXIT`` of the stroke before brace:
        refuse the shot with a :class:`ModelError` (default), or keep it (to show the failure).

    Returns
    -------
    Shot
        ``arrow_force`` is the force of the string on the mass moving with the arrow (with the
        lumped string: arrow + centre mass + a third of the string, ``−M_as ẍ = 2 T sin φ``, the
        dynamic counterpart of the static draw force); ``tip_position``, ``energy_history`` and
        ``exit_state`` are filled in.
    """
    if not (isinstance(arrow_mass, (int, float, np.floating)) and math.isfinite(arrow_mass)
            and arrow_mass > 0):
        raise ModelError(f"arrow_mass: must be positive, got {arrow_mass!r} kg")
    if not (math.isfinite(string_mass) and string_mass >= 0):
        raise ModelError(f"[string] mass_gr: must not be negative, got {string_mass / u.GR:g} gr")
    if string_inertia not in STRING_INERTIA:
        raise ModelError(f"string_inertia: must be one of {', '.join(STRING_INERTIA)}, got "
                         f"{string_inertia!r}")
    if solver not in ("dop853", "scipy"):
        raise ModelError(f"solver: must be 'dop853' or 'scipy', got {solver!r}")
    if not (math.isfinite(rtol) and 1e-14 <= rtol <= 1e-3):
        raise ModelError(f"rtol: must lie in [1e-14, 1e-3], got {rtol!r}")
    mo = _Motion(lb, float(arrow_mass), float(string_mass), float(centre_mass), string_inertia)
    E0 = lb.stored_energy
    M_tot = arrow_mass + string_mass / 3.0 + centre_mass
    # time scale: the mass M_as pushed over the power stroke by the stored energy
    t_scale = math.sqrt(M_tot * (lb.draw - lb.brace) ** 2 / max(E0, 1e-30))
    if atol is None:
        atol = rtol * 1e-3
    if mo.lever:
        scale = np.array([lb.draw, lb.draw / t_scale])
    else:
        a_scale = max(abs(lb.full_a1), 1e-3)
        scale = np.array([a_scale, lb.draw, a_scale / t_scale, lb.draw / t_scale])
    t_max = 50.0 * t_scale
    if solver == "scipy":
        def event(t, y):
            return mo.arrow_force(t, y)

        event.terminal = True
        event.direction = -1.0
    try:
        if solver == "scipy":
            sol = solve_ivp(mo.rhs, (0.0, t_max), mo.y0(), method="DOP853", rtol=rtol,
                            atol=atol * scale, events=event, dense_output=True,
                            first_step=0.05 * t_scale)
            found = sol.status == 1 and len(sol.t_events[0]) > 0
            message, steps, nfev = sol.message, len(sol.t) - 1, sol.nfev
        else:
            try:
                sol = _dop853.integrate(mo.rhs, 0.0, mo.y0(), t_max, rtol, atol * scale,
                                        0.05 * t_scale, event=mo.arrow_force, direction=-1.0)
            except (ValueError, RuntimeError):
                if not mo.lever:
                    raise
                # Hickman's lever: a light arrow is still pushed when the string straightens
                # at brace, where the lever comes to rest (dA/dx = 0) and the geometry ends;
                # the arrow leaves there.  Exit where the push ends or at the brace height.
                x_stop = lb.brace + 1e-9 * (lb.draw - lb.brace)
                f_scale = lb.draw_weight / (lb.draw - lb.brace)

                def exit_event(t, y):
                    return min(mo.arrow_force(t, y), (y[0] - x_stop) * f_scale)

                sol = _dop853.integrate(mo.rhs, 0.0, mo.y0(), t_max, rtol, atol * scale,
                                        0.05 * t_scale, event=exit_event, direction=-1.0,
                                        reject_outside=True)
            found = sol.t_event is not None
            message, steps, nfev = "no exit event", len(sol.t) - 1, sol.nfev
    except (ValueError, RuntimeError) as exc:
        raise ModelError(f"{model}: the motion left the model's geometry before arrow exit "
                         f"({exc})") from None
    if not found:
        raise ModelError(f"{model}: the arrow did not leave the string within "
                         f"{t_max * 1e3:.0f} ms ({message})")

    # histories from the dense output; the last sample is the event state itself
    if solver == "scipy":
        t_exit = float(sol.t_events[0][0])
        times = np.linspace(0.0, t_exit, samples)
        Y = sol.sol(times)
        Y[:, -1] = sol.y_events[0][0]
        Y = Y.T
    else:
        t_exit = float(sol.t_event)
        times = np.linspace(0.0, t_exit, samples)
        Y = [sol.at(float(tt)) for tt in times[:-1]] + [sol.y_event]
        nfev = sol.nfev
    mo.a2_last = lb.full_a2
    x_exit = float(mo.state(Y[-1])["x"])
    if early_exit == "raise" and x_exit > lb.brace + EARLY_EXIT * (lb.draw - lb.brace):
        raise ModelError(
            f"[arrow] mass_gr: in the {model} model the arrow ({arrow_mass / u.GR:.4g} gr) leaves "
            f"the string at {x_exit / u.IN:.2f} in, long before the string straightens at brace "
            f"({lb.brace / u.IN:.2f} in): the lumped limb is too heavy for this arrow and the "
            f"result would be meaningless (use the detailed model, or a heavier arrow)")
    states = [mo.state(Y[i]) for i in range(samples)]
    col = {k: np.array([st[k] for st in states]) for k in states[0]}
    pot = col["W"] - lb.brace_energy
    end = states[-1]
    v_exit = -end["v"]
    balance = {"arrow": end["arrow"], "string_kinetic": end["string_kinetic"],
               "limb_kinetic": end["limb_kinetic"], "potential": float(pot[-1]),
               "dissipated": 0.0}
    curve = static_curve if static_curve is not None else lb.curve
    if curve is None:
        curve = force_draw(lb, np.linspace(lb.brace, lb.draw, 17))
    from scipy.interpolate import CubicSpline
    spline = CubicSpline(curve.draw, curve.force)
    x = col["x"]
    static = np.where(x >= lb.brace, spline(np.clip(x, lb.brace, lb.draw)), 0.0)
    total = col["arrow"] + col["string_kinetic"] + col["limb_kinetic"] + pot
    energy_history = {"time": times, "arrow": col["arrow"],
                      "string_kinetic": col["string_kinetic"],
                      "limb_kinetic": col["limb_kinetic"], "potential": pot, "total": total}
    exit_state = {"a1": end["a1"], "a2": end["a2"], "x": end["x"], "tension": end["tension"],
                  "tip": np.array(end["tip"]), "limb_angular_velocity": end["w1"],
                  "steps": int(steps), "nfev": int(nfev), "solver": solver,
                  "M_as": arrow_mass + string_mass / 3.0 + centre_mass,
                  "string_inertia": "linear" if mo.linear else "lumped"}
    return Shot(model=model, arrow_mass=float(arrow_mass), draw_weight=lb.draw_weight,
                stored_energy=E0, arrow_speed=v_exit, exit_time=t_exit,
                energy_balance=balance, time=times, arrow_position=x,
                arrow_velocity=col["v"], arrow_force=col["force"],
                string_tension=col["tension"], static_force=static,
                tip_position=col["tip"], energy_history=energy_history,
                exit_state=exit_state, params=params)


# --- figures shared by the lumped models -------------------------------------------------------------

def plot_arrow_force(shot: Shot, ax=None, label: str | None = None):
    """Fig. 9: static and dynamic force on the arrow against arrow position [lbf vs in]."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.8))
    x = shot.arrow_position / u.IN
    ax.plot(x, shot.static_force / u.LBF, color="0.4", ls="--",
            label="static (draw force)" if label is None else f"static, {label}")
    ax.plot(x, shot.arrow_force / u.LBF, color="tab:red",
            label="dynamic (on the arrow)" if label is None else f"dynamic, {label}")
    ax.set_xlabel("arrow position (draw) [in]")
    ax.set_ylabel("force [lbf]")
    ax.set_xlim(max(x) + 0.5, min(x) - 0.5)     # the arrow moves toward the bow: right to left
    ax.axhline(0.0, color="0.8", lw=0.8)
    ax.legend()
    return ax


def plot_string_tension(shot: Shot, ax=None, label: str | None = None, static=None):
    """Fig. 10: string tension against arrow position [lbf vs in]; ``static`` (a
    :class:`StaticCurve`) adds the static tension."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.8))
    x = shot.arrow_position / u.IN
    ax.plot(x, shot.string_tension / u.LBF, color="tab:blue",
            label="dynamic" if label is None else label)
    if static is not None:
        ax.plot(static.draw / u.IN, static.tension / u.LBF, color="0.4", ls="--", label="static")
    ax.set_xlabel("arrow position (draw) [in]")
    ax.set_ylabel("string tension [lbf]")
    ax.set_xlim(max(x) + 0.5, min(x) - 0.5)
    ax.legend()
    return ax


def plot_energy(shot: Shot, ax=None):
    """Where the stored energy is during the shot, as fractions of it, against time [ms]."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.8))
    eh = shot.energy_history
    t = eh["time"] * 1e3
    E = shot.stored_energy
    parts = [("potential", "potential (limbs, string)"), ("limb_kinetic", "limb kinetic"),
             ("string_kinetic", "string kinetic"), ("arrow", "arrow kinetic")]
    ax.stackplot(t, *[eh[k] / E for k, _ in parts], labels=[lab for _, lab in parts], alpha=0.8)
    ax.plot(t, eh["total"] / E, color="k", lw=1, label="total")
    ax.set_xlabel("time after release [ms]")
    ax.set_ylabel("fraction of stored energy")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(0, 1.05)
    ax.legend(loc="center left", fontsize=8)
    return ax
