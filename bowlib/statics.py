"""Exact (large-deflection) statics of the bow: bracing, the force-draw curve, stored energy.

The working limb is discretised as a Hencky bar chain: ``n`` rigid bars of equal length
``h = L1/n`` joined by torsion springs at the nodes ``s_j = j h`` (j = 0 … n−1, joint 0 at the
handle).  Each spring stands for the beam over its tributary length (half a bar either side; half
a bar at the clamp) with stiffness ``k_j = 1 / ∫ ds/EI`` over that length.  The chain is exact in
large rotations; as ``n → ∞`` it converges to the elastica with error O(n⁻²) (shown in the book and
the tests).  The same chain, with the limb's mass lumped at the nodes, is the skeleton of the
detailed dynamic model.

Geometry (one half of the bow, by symmetry): the limb line is the y axis, the handle's centre is
the origin, the unstrung limb starts at ``(0, handle/2)`` and the string centre is at ``(b, 0)``
where ``b`` is the draw (brace height when braced).  Angles ``theta_j`` of the bars are measured
from the y axis toward the archer (+x).  The half string runs straight from the tip to the string
centre; its tension is ``T``.  It is tied at the tip node, or ``[limb] string_offset_in`` off it
perpendicular to the last bar toward the belly (VirtualBow ties it on the belly surface).  The
unstrung limb is straight, a circular arc (``set_in``), and/or offset by ``[limb] offset_in``
(e.g. the neutral axis of a layered limb with a straight back): bar j then lies along the chord
of the unstrung centre line over it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from . import limb as _limb
from . import units as u
from .bow import Bow, BowFileError, with_thickness_scale

__all__ = ["Chain", "StaticState", "DrawCurve", "StaticsError", "discretise", "brace",
           "draw_curve", "letdown_curve", "scale_to_draw_weight", "set_curvature", "tip_load",
           "DEFAULT_N"]

DEFAULT_N = 48          # bars per limb: draw weight and energy within ~0.05 % of n → ∞ for KL
DEFAULT_POINTS = 33     # draw positions from brace to full draw

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)


class StaticsError(BowFileError):
    """A design that cannot be braced or drawn; the message names the key at fault."""


@dataclass(frozen=True)
class Chain:
    """Hencky bar chain of one working limb.

    Attributes
    ----------
    n : int
        Number of bars.
    h : float
        Bar length [m].
    y0 : float
        y of the limb's root (half the handle) [m].
    k : ndarray, shape (n,)
        Stiffness of the torsion spring at joint j [N m/rad].
    phi0 : ndarray, shape (n,)
        Unstrung relative angle at joint j (set or reflex) [rad].
    s_joint : ndarray, shape (n,)
        Arc length of joint j [m].
    EI_joint : ndarray, shape (n,)
        EI at joint j [N m²] (for strains).
    t_joint : ndarray, shape (n,)
        Thickness at joint j [m] (for strains).
    node_mass : ndarray, shape (n + 1,)
        Limb mass lumped at nodes 0 … n (node 0 sits on the handle); the tip mass is in the last
        [kg].
    string_offset : float
        The string's attachment off the tip node, perpendicular to the last bar toward the belly
        (+x when the bar is along +y) [m] (``[limb] string_offset_in``).
    """

    n: int
    h: float
    y0: float
    k: np.ndarray
    phi0: np.ndarray
    s_joint: np.ndarray
    EI_joint: np.ndarray
    t_joint: np.ndarray
    node_mass: np.ndarray
    string_offset: float = 0.0

    def theta0(self) -> np.ndarray:
        """Bar angles of the unstrung limb [rad]."""
        return np.cumsum(self.phi0)

    def nodes(self, theta: np.ndarray) -> np.ndarray:
        """Node positions, shape (n + 1, 2) [m]."""
        pts = np.zeros((self.n + 1, 2))
        pts[0, 1] = self.y0
        pts[1:, 0] = self.h * np.cumsum(np.sin(theta))
        pts[1:, 1] = self.y0 + self.h * np.cumsum(np.cos(theta))
        return pts

    def tip(self, theta: np.ndarray) -> tuple[float, float]:
        """Tip position (x, y) [m]."""
        return (self.h * float(np.sum(np.sin(theta))),
                self.y0 + self.h * float(np.sum(np.cos(theta))))

    def string_point(self, theta: np.ndarray) -> tuple[float, float]:
        """Where the string is tied (x, y) [m]: the tip, moved by ``string_offset``
        perpendicular to the last bar toward the belly."""
        x, y = self.tip(theta)
        e = self.string_offset
        if e:
            x += e * math.cos(theta[-1])
            y -= e * math.sin(theta[-1])
        return x, y

    def moments(self, theta: np.ndarray) -> np.ndarray:
        """Bending moment in each joint spring [N m]."""
        return self.k * (np.diff(theta, prepend=0.0) - self.phi0)

    def strain_energy(self, theta: np.ndarray) -> float:
        """Elastic energy of the limb [J]."""
        d = np.diff(theta, prepend=0.0) - self.phi0
        return 0.5 * float(np.sum(self.k * d * d))

    def max_strain(self, theta: np.ndarray) -> float:
        """Largest surface strain |M| t / (2 EI) along the limb [-]."""
        return float(np.max(np.abs(self.moments(theta)) * self.t_joint / (2.0 * self.EI_joint)))

    def strain(self, theta: np.ndarray) -> np.ndarray:
        """Surface strain at each joint [-]."""
        return np.abs(self.moments(theta)) * self.t_joint / (2.0 * self.EI_joint)

    # --- derivatives used by the Newton solvers ---
    def hessian_U(self) -> np.ndarray:
        """Hessian of the strain energy with respect to the bar angles (constant) [N m]."""
        k = self.k
        diag = k.copy()
        diag[:-1] += k[1:]
        hess = np.diag(diag)
        idx = np.arange(self.n - 1)
        hess[idx, idx + 1] = -k[1:]
        hess[idx + 1, idx] = -k[1:]
        return hess

    def grad_U(self, theta: np.ndarray) -> np.ndarray:
        """Gradient of the strain energy with respect to the bar angles [N m]."""
        d = np.empty_like(theta)
        d[0] = theta[0]
        d[1:] = theta[1:] - theta[:-1]
        m = self.k * (d - self.phi0)
        grad = m.copy()
        grad[:-1] -= m[1:]
        return grad


def set_curvature(set_offset: float, length: float) -> float:
    """Curvature [1/m] of the circular arc of ``length`` whose end is ``set_offset`` [m] off the
    tangent at its start (positive toward the string)."""
    if set_offset == 0.0:
        return 0.0
    sign = math.copysign(1.0, set_offset)
    target = abs(set_offset)

    def offset(kappa: float) -> float:
        return (1.0 - math.cos(kappa * length)) / kappa - target

    # offset grows monotonically up to kappa*L = pi (a half circle)
    return sign * brentq(offset, 1e-12 / length, math.pi / length, xtol=1e-15, rtol=1e-14)


MAX_N = 1000            # bars per limb: n = 48 is within 0.05 % of n -> inf already


def discretise(bow: Bow, n: int = DEFAULT_N) -> Chain:
    """The Hencky chain of ``bow``'s working limb with ``n`` bars (2 to :data:`MAX_N`)."""
    if isinstance(n, bool) or int(n) != n or n < 2:
        raise ValueError(f"n: need an integer number of bars >= 2, got {n!r}")
    if n > MAX_N:
        raise ValueError(f"n: at most {MAX_N} bars per limb, got {n} (the default {DEFAULT_N} "
                         f"is within 0.05 % of the converged draw weight)")
    n = int(n)
    L = bow.limb_length
    h = L / n
    s_joint = np.arange(n) * h
    lo = np.maximum(s_joint - 0.5 * h, 0.0)
    hi = s_joint + 0.5 * h
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    pts = mid[:, None] + half[:, None] * _GAUSS_X[None, :]
    flex = np.sum(_GAUSS_W[None, :] / _limb.EI(bow, pts), axis=1) * half
    k = 1.0 / flex
    kappa0 = set_curvature(bow.limb.set, L)
    phi0 = kappa0 * (hi - lo)
    if bow.limb.offset is not None:
        # the unstrung centre line: the set arc plus the offset perpendicular to it; bar j lies
        # along the chord of the offset over it, turned by the arc's angle at its midpoint
        off = bow.limb.offset_at(np.arange(n + 1) / n)
        theta0 = kappa0 * (s_joint + 0.5 * h) + np.arctan(np.diff(off) / h)
        phi0 = np.diff(theta0, prepend=0.0)
    # lumped masses: node j carries the limb over [s_j - h/2, s_j + h/2] ∩ [0, L]
    s_node = np.arange(n + 1) * h
    lo_m = np.maximum(s_node - 0.5 * h, 0.0)
    hi_m = np.minimum(s_node + 0.5 * h, L)
    mid_m, half_m = 0.5 * (lo_m + hi_m), 0.5 * (hi_m - lo_m)
    pts_m = mid_m[:, None] + half_m[:, None] * _GAUSS_X[None, :]
    node_mass = np.sum(_GAUSS_W[None, :] * _limb.rhoA(bow, pts_m), axis=1) * half_m
    node_mass[-1] += bow.limb.tip_mass
    return Chain(n=n, h=h, y0=0.5 * bow.handle, k=k, phi0=phi0, s_joint=s_joint,
                 EI_joint=_limb.EI(bow, s_joint),
                 t_joint=2.0 * _limb.outer_fibre(bow, s_joint),
                 node_mass=node_mass, string_offset=bow.limb.string_offset)


# --- Newton solvers -------------------------------------------------------------------------------

def _newton(fun, q: np.ndarray, scale: np.ndarray, tol: float = 1e-11, maxiter: int = 60,
            max_step: float = 0.3) -> tuple[np.ndarray, bool]:
    """Damped Newton: ``fun(q) -> (residual, jacobian)``; ``scale`` makes the unknowns
    comparable.  Returns (q, converged).  Bounded: at most ``maxiter`` steps of at most 40
    halvings each; overflow on the way is a failure to converge, not a warning."""
    with np.errstate(all="ignore"):
        return _newton_steps(fun, q, scale, tol, maxiter, max_step)


def _newton_steps(fun, q, scale, tol, maxiter, max_step):
    r, J = fun(q)
    norm = np.linalg.norm(r)
    for _ in range(maxiter):
        try:
            dq = -np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            return q, False
        big = np.max(np.abs(dq / scale))
        if not np.isfinite(big):
            return q, False
        step = 1.0 if big <= max_step else max_step / big
        for _ in range(40):                # step halving, bounded: never a hang
            q_new = q + step * dq
            r_new, J_new = fun(q_new)
            norm_new = np.linalg.norm(r_new)
            if np.isfinite(norm_new) and (norm_new < norm or step < 1e-3 or big * step < tol):
                break
            step *= 0.5
        else:
            return q, False
        q, r, J, norm = q_new, r_new, J_new, norm_new
        if big * step < tol:
            return q, bool(np.all(np.isfinite(q)))
    return q, False


def _brace_system(chain: Chain, height: float):
    h = chain.h
    e = chain.string_offset
    HU = chain.hessian_U()
    diag = np.arange(chain.n)

    def fun(q):
        theta, T = q[:-1], q[-1]
        gU = chain.grad_U(theta)
        s, c = np.sin(theta), np.cos(theta)
        # vertical string force T downward at the string point P: potential T * y_P
        r = np.empty(chain.n + 1)
        r[:-1] = gU - T * h * s
        r[-1] = h * np.sum(s) - height
        J = np.empty((chain.n + 1, chain.n + 1))
        J[:-1, :-1] = HU
        J[diag, diag] -= T * h * c
        J[:-1, -1] = -h * s
        J[-1, :-1] = h * c
        J[-1, -1] = 0.0
        if e:           # P is off the tip node by e, perpendicular to the last bar
            last = chain.n - 1
            r[last] -= T * e * c[-1]
            r[-1] += e * c[-1]
            J[last, last] += T * e * s[-1]
            J[last, -1] -= e * c[-1]
            J[-1, last] -= e * s[-1]
        return r, J
    return fun


def _draw_system(chain: Chain, b: float, l0: float, EA: float):
    h = chain.h
    e = chain.string_offset
    last = chain.n - 1
    HU = chain.hessian_U()
    diag = np.arange(chain.n)
    G = np.empty((chain.n, 2))
    inv_EA = 0.0 if math.isinf(EA) else 1.0 / EA

    def fun(q):
        theta, T = q[:-1], q[-1]
        gU = chain.grad_U(theta)
        s, c = np.sin(theta), np.cos(theta)
        dx = h * np.sum(s) + e * c[-1] - b              # string point minus centre
        dy = chain.y0 + h * np.sum(c) - e * s[-1]
        ls = math.hypot(dx, dy)
        G[:, 0] = h * c                                 # d r_string_point / d theta_i
        G[:, 1] = -h * s
        G[last, 0] -= e * s[-1]
        G[last, 1] -= e * c[-1]
        g = (G[:, 0] * dx + G[:, 1] * dy) / ls          # d ls / d theta_i
        r = np.empty(chain.n + 1)
        r[:-1] = gU + T * g
        r[-1] = ls - l0 * (1.0 + T * inv_EA)
        H = (G @ G.T - np.outer(g, g)) / ls
        H[diag, diag] += (-h * s * dx - h * c * dy) / ls
        H[last, last] += e * (-c[-1] * dx + s[-1] * dy) / ls
        J = np.empty((chain.n + 1, chain.n + 1))
        J[:-1, :-1] = HU + T * H
        J[:-1, -1] = g
        J[-1, :-1] = g
        J[-1, -1] = -l0 * inv_EA
        return r, J
    return fun


def _walk(chain: Chain, l0: float, EA: float, q: np.ndarray, b0: float, b1: float,
          scale: np.ndarray, depth: int = 7) -> tuple[np.ndarray, bool]:
    """Continue the equilibrium ``q`` at draw ``b0`` to ``b1`` in 2, 4, ... 2**depth equal
    steps (each from the last, with a secant predictor), until every step converges."""
    for level in range(1, depth + 1):
        k = 2 ** level
        qi, prev, ok = q, None, True
        bs = np.linspace(b0, b1, k + 1)
        for j in range(1, k + 1):
            guess = qi if prev is None else qi + (qi - prev)
            qn, ok = _newton(_draw_system(chain, float(bs[j]), l0, EA), guess, scale)
            if not ok:
                qn, ok = _newton(_draw_system(chain, float(bs[j]), l0, EA), qi, scale)
            if not ok or qn[-1] <= 0:
                ok = False
                break
            prev, qi = qi, qn
        if ok:
            return qi, True
    return q, False


def tip_load(chain: Chain, force: tuple[float, float], theta0: np.ndarray | None = None
             ) -> np.ndarray:
    """Bar angles of the chain under a dead force ``force = (Fx, Fy)`` [N] at the tip (large
    deflection; the closed-form checks of the tests use it)."""
    Fx, Fy = force
    h = chain.h
    HU = chain.hessian_U()

    def fun(q):
        s, c = np.sin(q), np.cos(q)
        r = chain.grad_U(q) - h * (Fx * c - Fy * s)
        J = HU + np.diag(h * (Fx * s + Fy * c))
        return r, J

    q0 = chain.theta0() if theta0 is None else theta0
    q, ok = _newton(fun, q0.copy(), np.ones(chain.n))
    if not ok:
        raise StaticsError("tip_load: no equilibrium found for this tip force")
    return q


# --- results -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StaticState:
    """One static equilibrium of the bow (both limbs; one is described).

    Attributes
    ----------
    draw : float
        Position of the string centre, from the limb line at the handle's centre [m].
    force : float
        The archer's draw force [N] (0 when braced).
    tension : float
        String tension [N].
    theta : ndarray
        Bar angles of the limb [rad].
    nodes : ndarray, shape (n + 1, 2)
        Limb node positions [m].
    energy : float
        Elastic energy of the whole bow (both limbs and the string) [J].
    max_strain : float
        Largest surface strain in the limb [-].
    """

    draw: float
    force: float
    tension: float
    theta: np.ndarray
    nodes: np.ndarray
    energy: float
    max_strain: float

    @property
    def tip(self) -> np.ndarray:
        return self.nodes[-1]


@dataclass(frozen=True)
class DrawCurve:
    """The static force-draw curve from brace to full draw.

    Attributes
    ----------
    bow : Bow
    chain : Chain
    string_rest_length : float
        Unstretched length of the whole string (between the points where it is tied: on the
        limb centre line at the tips unless ``[limb] string_offset_in``) [m].
    draw, force, tension, energy, max_strain : ndarray
        Per draw position: draw [m], draw force [N], string tension [N], elastic energy stored
        relative to brace [J], largest limb strain [-].
    tip : ndarray, shape (points, 2)
        Limb tip position [m] (the string is tied ``chain.string_offset`` from it, see
        :meth:`Chain.string_point`).
    theta : ndarray, shape (points, n)
        Bar angles at each draw position [rad].
    brace_energy : float
        Elastic energy in the braced bow [J] (nonzero: bracing bends the limbs).
    brace_tension : float
        String tension when braced [N].
    """

    bow: Bow
    chain: Chain
    string_rest_length: float
    draw: np.ndarray
    force: np.ndarray
    tension: np.ndarray
    energy: np.ndarray
    max_strain: np.ndarray
    tip: np.ndarray
    theta: np.ndarray
    brace_energy: float
    brace_tension: float

    @property
    def draw_weight(self) -> float:
        """Draw force at full draw [N]."""
        return float(self.force[-1])

    @property
    def stored_energy(self) -> float:
        """Energy stored from brace to full draw, ∫F dx [J] (exactly the change of elastic
        energy between the two equilibria)."""
        return float(self.energy[-1])

    @property
    def full_draw_strain(self) -> float:
        """Largest surface strain at full draw [-]."""
        return float(self.max_strain[-1])

    def nodes(self, i: int) -> np.ndarray:
        """Limb node positions at draw position ``i``, shape (n + 1, 2) [m]."""
        return self.chain.nodes(self.theta[i])

    def state(self, i: int) -> StaticState:
        th = self.theta[i]
        return StaticState(draw=float(self.draw[i]), force=float(self.force[i]),
                           tension=float(self.tension[i]), theta=th, nodes=self.chain.nodes(th),
                           energy=float(self.energy[i] + self.brace_energy),
                           max_strain=float(self.max_strain[i]))

    def force_at(self, draw: np.ndarray | float) -> np.ndarray:
        """Draw force [N] at draw positions [m] (cubic interpolation of the curve)."""
        from scipy.interpolate import CubicSpline
        return CubicSpline(self.draw, self.force)(draw)

    @property
    def static_quality(self) -> float:
        """Kooi's q = A / (F(b)·(b − h)) [-]."""
        return self.stored_energy / (self.draw_weight * (self.draw[-1] - self.draw[0]))


def _string_energy(T: float, l0: float, EA: float) -> float:
    return 0.0 if math.isinf(EA) else 0.5 * T * T * l0 / EA


def _initial_brace_guess(chain: Chain, bow: Bow) -> np.ndarray:
    sd = _limb.small_deflection(bow, 1.0, n=4 * chain.n + 1)
    s_mid = (np.arange(chain.n) + 0.5) * chain.h
    slope = np.interp(s_mid, sd.s, sd.x1)
    theta0 = chain.theta0()
    x0 = chain.string_point(theta0)[0]
    scale = (bow.brace - x0) / (chain.h * np.sum(slope))
    theta = theta0 + scale * slope
    # moment balance at the root for the vertical string force: k0 dphi0 = T x_tip
    T = chain.k[0] * (theta[0] - chain.phi0[0]) / bow.brace
    return np.append(theta, max(T, 1e-3))


def _brace(chain: Chain, bow: Bow) -> tuple[np.ndarray, float]:
    q0 = _initial_brace_guess(chain, bow)
    T_scale = max(abs(q0[-1]), 1.0)
    q, ok = _newton(_brace_system(chain, bow.brace), q0,
                    np.append(np.ones(chain.n), T_scale))
    theta, T = q[:-1], q[-1]
    if not ok or T <= 0 or np.max(np.abs(theta)) > math.pi:
        raise StaticsError(f"[bow] brace_in: the bow cannot be braced at "
                           f"{bow.brace / u.IN:g} in (no equilibrium with the string straight "
                           f"and taut)")
    return theta, float(T)


def brace(bow: Bow, n: int = DEFAULT_N) -> StaticState:
    """The braced bow: string straight between the tips at the brace height."""
    chain = discretise(bow, n)
    theta, T = _brace(chain, bow)
    energy = 2.0 * (chain.strain_energy(theta) + _string_energy(T, _rest_half_length(
        chain, theta, T, bow.string.EA), bow.string.EA))
    return StaticState(draw=bow.brace, force=0.0, tension=T, theta=theta,
                       nodes=chain.nodes(theta), energy=energy,
                       max_strain=chain.max_strain(theta))


MAX_BRACE_STRETCH = 0.05   # a string that stretches more than 5 % when braced is refused


def _rest_half_length(chain: Chain, theta: np.ndarray, T: float, EA: float) -> float:
    ls = chain.string_point(theta)[1]
    return ls if math.isinf(EA) else ls / (1.0 + T / EA)


def draw_curve(bow: Bow, n: int = DEFAULT_N, points: int = DEFAULT_POINTS,
               draws: np.ndarray | None = None) -> DrawCurve:
    """The static force-draw curve of ``bow`` from brace to full draw.

    Parameters
    ----------
    bow : Bow
    n : int
        Bars per limb.
    points : int
        Evenly spaced draw positions from brace to full draw (ignored if ``draws`` is given).
    draws : array, optional
        Draw positions [m], increasing from the brace height.

    Raises
    ------
    StaticsError
        If the bow cannot be braced, the string is too elastic, or the bow cannot be drawn to
        ``bow.draw``.
    """
    chain = discretise(bow, n)
    theta, T = _brace(chain, bow)
    EA = bow.string.EA
    if not math.isinf(EA) and T / EA > MAX_BRACE_STRETCH:
        raise StaticsError(f"[string] EA_lbf: the string is too elastic to brace: it would "
                           f"stretch {100 * T / EA:.1f} % under the brace tension "
                           f"{T / u.LBF:.1f} lbf (limit {100 * MAX_BRACE_STRETCH:g} %)")
    l0 = _rest_half_length(chain, theta, T, EA)
    brace_energy = 2.0 * (chain.strain_energy(theta) + _string_energy(T, l0, EA))
    if draws is None:
        if points < 2:
            raise ValueError(f"points: need at least 2, got {points}")
        draws = np.linspace(bow.brace, bow.draw, points)
    draws = np.asarray(draws, dtype=float)
    k = len(draws)
    thetas = np.empty((k, chain.n))
    tensions = np.empty(k)
    q = np.append(theta, T)
    q_prev = None
    b_prev = None
    scale = np.append(np.ones(chain.n), max(T, 1.0))
    for i, b in enumerate(draws):
        if i == 0 and abs(b - bow.brace) < 1e-12:
            qi = q
        else:
            guess = q
            if q_prev is not None and b_prev is not None and b != b_prev:
                # secant predictor along the curve
                guess = q + (q - q_prev) * (b - draws[i - 1]) / (draws[i - 1] - b_prev)
            qi, ok = _newton(_draw_system(chain, float(b), l0, EA), guess, scale)
            if not ok:
                qi, ok = _newton(_draw_system(chain, float(b), l0, EA), q, scale)
            if (not ok or qi[-1] <= 0) and i:
                # the step was too long for Newton's method: walk there in shorter steps (the
                # curve must not depend on how many draw positions are asked for)
                qi, ok = _walk(chain, l0, EA, q, float(draws[i - 1]), float(b), scale)
            if not ok or qi[-1] <= 0:
                raise StaticsError(f"[bow] draw_in: the bow cannot be drawn beyond "
                                   f"{draws[i - 1] / u.IN:.2f} in (no static equilibrium at "
                                   f"{b / u.IN:.2f} in)" if i else
                                   f"[bow] draw_in: no equilibrium at {b / u.IN:.2f} in")
            if i:
                b_prev = draws[i - 1]
                q_prev = q
        q = qi
        thetas[i] = qi[:-1]
        tensions[i] = qi[-1]
    tips = np.array([chain.tip(th) for th in thetas])
    pts = np.array([chain.string_point(th) for th in thetas])
    ls = np.hypot(pts[:, 0] - draws, pts[:, 1])
    force = 2.0 * tensions * (draws - pts[:, 0]) / ls
    energy = np.array([2.0 * (chain.strain_energy(th) + _string_energy(t, l0, EA))
                       for th, t in zip(thetas, tensions)]) - brace_energy
    strain = np.array([chain.max_strain(th) for th in thetas])
    if not (np.all(np.isfinite(force)) and np.all(np.isfinite(energy))):
        raise StaticsError("[bow] draw_in: the static solution is not finite")
    return DrawCurve(bow=bow, chain=chain, string_rest_length=2.0 * l0, draw=draws,
                     force=force, tension=tensions, energy=energy, max_strain=strain, tip=tips,
                     theta=thetas, brace_energy=brace_energy, brace_tension=T)


def letdown_curve(curve: DrawCurve) -> np.ndarray:
    """The static let-down force [N] at ``curve.draw``: the string let down slowly from full
    draw, with the bow's internal friction ``[material] hysteresis = H`` (ASTM F1832).

    The friction model is the detailed model's (:mod:`bowlib.models.detailed`): the file's E
    describes the loading (draw) curve, and while the limb unloads every joint moment is
    ``(1 − H)`` times the loading one.  With an inextensible string the let-down force is
    therefore exactly ``(1 − H)`` times the draw force, and the loop loses the fraction H of the
    draw energy, ``(A − ∫F_down dx)/A = H``.  With an elastic string the equilibria are solved
    with the limb's stiffness scaled by ``1 − H`` and the same string (rest length and EA); the
    loop then loses close to, not exactly, H (KL with EA = 9000 lbf and H = 0.1: 0.1016), and
    near brace the softer limb would need a push to hold the string at the brace height: there
    the let-down force is 0 (the string comes to rest).  ``H = 0`` gives the draw curve itself.
    """
    H = curve.bow.material.hysteresis
    if H == 0.0:
        return curve.force.copy()
    EA = curve.bow.string.EA
    if math.isinf(EA):
        return (1.0 - H) * curve.force
    chain = curve.chain
    down = Chain(n=chain.n, h=chain.h, y0=chain.y0, k=chain.k * (1.0 - H), phi0=chain.phi0,
                 s_joint=chain.s_joint, EI_joint=chain.EI_joint, t_joint=chain.t_joint,
                 node_mass=chain.node_mass, string_offset=chain.string_offset)
    l0 = 0.5 * curve.string_rest_length
    scale = np.append(np.ones(chain.n), max(curve.brace_tension, 1.0))
    force = np.empty_like(curve.force)
    for i in range(len(curve.draw) - 1, -1, -1):
        b = float(curve.draw[i])
        guess = np.append(curve.theta[i], (1.0 - H) * curve.tension[i])
        q, ok = _newton(_draw_system(down, b, l0, EA), guess, scale)
        if not ok or q[-1] < 0:
            raise StaticsError(f"[material] hysteresis: no let-down equilibrium at "
                               f"{b / u.IN:.2f} in")
        tx, ty = down.string_point(q[:-1])
        force[i] = max(2.0 * q[-1] * (b - tx) / math.hypot(b - tx, ty), 0.0)
    return force


def scale_to_draw_weight(bow: Bow, weight: float, n: int = DEFAULT_N) -> Bow:
    """The same design with all thicknesses scaled by one factor so that the draw force at full
    draw is ``weight`` [N]."""
    if not (math.isfinite(weight) and weight > 0):
        raise BowFileError(f"weight: the target draw weight must be positive, got "
                           f"{weight / u.LBF:g} lbf")

    def mismatch(log_f: float) -> float:
        curve = draw_curve(with_thickness_scale(bow, math.exp(log_f)), n=n, points=9)
        return math.log(curve.draw_weight / weight)

    # draw weight ~ t^3: a first estimate, then a bracketed root
    m0 = mismatch(0.0)
    guess = -m0 / 3.0
    lo, hi = guess - 0.05, guess + 0.05
    while mismatch(lo) > 0:
        lo -= 0.2
    while mismatch(hi) < 0:
        hi += 0.2
    log_f = brentq(mismatch, lo, hi, xtol=1e-10)
    return with_thickness_scale(bow, math.exp(log_f))
