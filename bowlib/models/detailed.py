"""The detailed model: large-deflection dynamics of the whole bow and arrow (Kooi's model).

What is modelled (one half of the bow; the other half is its mirror image)
---------------------------------------------------------------------------
* **Limb.**  The Hencky bar chain of :func:`bowlib.statics.discretise`: ``n`` rigid bars of
  length ``h = L1/n`` joined by torsion springs ``k_j`` that match EI(s), with the limb's mass
  (and the tip mass) lumped at the nodes.  The generalised coordinates are the bar angles
  ``theta_j``, so the chain is exact in large rotations and the bars cannot stretch.  Because the
  chain is the one the statics use, the model's static draw curve *is*
  :func:`bowlib.statics.draw_curve` at the same ``n`` (tested to 1e-9); both converge as O(n⁻²).
* **String** (``string_model="straight"``, Kooi's classic model; ``"flexible"`` is a chain of
  point masses that flexes, with the arrow its own body in unilateral contact:
  :mod:`bowlib.models.flexible`; the default is :data:`DEFAULT_STRING_MODEL` unless the bow
  file's ``[string] model`` or the call names one).
  Inextensible (a constraint, with the tension as its Lagrange multiplier) or elastic
  (``[string] EA_lbf``: tension ``EA·(l/l0 − 1)``, never negative).  Its mass is distributed
  uniformly along the half string, which stays straight from the tip to the centre; its kinetic
  energy is that of a uniform straight line whose velocity varies linearly from the tip to the
  centre, ``(m/6)(v_tip² + v_tip·v_c + v_c²)``.  At arrow exit, with the tips at rest, this is
  Hickman's "one third of the string mass moves with the arrow".
  ``[string] centre_mass_gr`` is a point mass at the string centre (nock point, serving).
* **Arrow.**  A point mass riding on the string centre, which moves on the line of aim (the x axis).
  It leaves the string when the string's force on it would turn to a pull (event:
  ``m_arrow · d²x/dt² = 0``).  The handle is rigid and held fixed.

Physics options (keys of the bow file, see :data:`bowlib.bow.FILE_KEYS`)
-----------------------------------------------------------------------
* ``[material] hysteresis = H`` — rate-independent internal friction of the limb.  The joint
  moments are ``(1 + c)·k_b·d`` while the limb is being loaded and ``(1 − c)·k_b·d`` while it
  unloads, with ``c = H/(2 − H)``, ``d`` the joint's bend from the unstrung shape and ``k_b`` the
  elastic backbone.  **The file's E describes the loading (draw) curve**: ``k_b = k/(1 + c)``,
  so the force-draw curve is :func:`bowlib.statics.draw_curve` whatever H is, the slow let-down
  curve is ``(1 − H)`` times it (:func:`bowlib.statics.letdown_curve`) and a slow draw-and-let-
  down loop loses exactly the fraction H of the draw energy (inextensible string).  A diagnosis
  can therefore calibrate E from a measured draw curve without knowing H.  The same friction acts
  during the shot: the friction dissipates ``c·|dU/dt|`` (U the limb's strain energy).
  "Loaded" and "unloads" refer to the limb as a whole (the sign of dU/dt, with a dead band of
  ``HYSTERESIS_PLAY`` = 1 % of the draw's strain energy before it turns round), not to each joint:
  in a slow draw, a let-down and the power stroke every joint moves the same way as the whole
  limb, so the two agree there; a per-joint switch makes the discretised chain chatter (each
  joint would need Coulomb sticking) and excites its highest modes without bound.
* ``[material] damping = zeta`` — viscous Kelvin–Voigt internal friction (σ = Eε + ηε̇): each
  joint also carries ``beta·k_b·ḋ`` with ``beta = 2·zeta/omega_1``, where ``omega_1`` is the first
  natural frequency of the unbraced limb clamped at the handle (:func:`first_mode`), so that mode
  has the damping ratio zeta (VirtualBow's definition).  Higher modes are damped more (ζ ∝ ω).
* ``[string] EA_lbf`` (string elasticity) and ``[string] mass_gr`` (string mass), above.
* ``[limb] set_in`` — string follow (> 0) or reflex (< 0) of the unstrung limb, a circular arc.
* ``[limb] tip_mass_gr`` — a point mass on each tip (part of the limb's kinetic energy);
  ``[string] centre_mass_gr`` — a point mass at the string centre (part of the string's).

Numerics
--------
The default time integrator is velocity Verlet (second order, one force evaluation per step;
stable for ``omega·dt < 2``) with a fixed step ``dt = cfl/omega_max`` from the chain's highest
natural frequency at full draw (``cfl = 1.6``; ``cfl="accurate"``: 1.0, and 0.7 with
``[material] damping``, whose dissipation is first order in dt); ``method="rk4"`` is the classical fourth-order
Runge–Kutta method (four evaluations per step, stable to 2.8), kept as an independent check.  The
accelerations and the string tension come from one saddle-point system per evaluation (mass
matrix, string constraint); positions and velocities are put back on the constraint after each
step.  Kelvin–Voigt damping is implicit (backward Euler inside the Verlet velocity update),
because ζ ∝ ω makes the chain's highest modes strongly over-damped and an explicit step would
have to be ~20 times shorter.  Dissipated energy is integrated along, so the energy balance at
exit closes to the integration error: KL 2.9e-4 at the default step (1.1e-4 with
``cfl="accurate"``); over 195 random designs (``tests/fuzz_designs.py``, a third of them with
each optional effect) at most 6.8e-4 lossless and 6.7e-4 with friction (``"accurate"``: 2.6e-4
and 2.8e-4).  The arrow's exit is found by linear
interpolation of its contact force between steps, the state there by cubic Hermite interpolation.
Several shots with the same ``n`` are integrated together as one vectorised batch
(:func:`shoot_many`), which is what makes sweeps fast (KL: ~35 ms for one shot, ~3 ms per shot in
a batch of 64 on one core; ``cfl="accurate"`` takes ~1.6 times as long).

Defaults: ``n = 16`` bars per limb (KL arrow speed −0.15 % from n → ∞, O(n⁻²)).  The model is
checked in the chapter and the tests against its own statics (identical by construction), energy
conservation, RK4, the Euler–Bernoulli cantilever frequency, the massless-limb limit and an
independent Cartesian mass–spring solver (:func:`bowlib.check.mass_spring.mass_spring_shot`;
0.04 % with a massless string, the same speed change by Kelvin–Voigt damping to 0.02 points; a
freely flexing string of point masses scatters by a few per cent about the straight string
assumed here, as its transverse waves meet the arrow's exit at different phases:
:func:`bowlib.paper.detailed_model.string_mass_flexible`).  The flexible string
(:mod:`bowlib.models.flexible`) follows those waves: it agrees with VirtualBow 0.9.1 and the
mass-spring solver to a few tenths of a per cent where the straight string is off by several
per cent (the chapter "The flexible string").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .. import units as u
from ..bow import Bow, BowFileError, _effective_EA, check_arrow_mass
from ..shot import Shot
from ..statics import DrawCurve, draw_curve

from scipy.linalg.lapack import dgesv as _dgesv

__all__ = ["DEFAULT_N", "DEFAULT_CFL", "DEFAULT_METHOD", "METHODS", "DynamicsError", "Motion",
           "STRING_MODELS", "DEFAULT_STRING_MODEL",
           "simulate", "shoot", "shoot_many", "first_mode", "hysteresis_factor",
           "match_efficiency", "plot_model", "plot_shapes", "plot_energy"]

DEFAULT_N = 16        # bars per limb (KL arrow speed within 0.2 % of n -> inf; see the chapter)
DEFAULT_METHOD = "verlet"
DEFAULT_CFL = {"verlet": 1.6, "rk4": 2.2}   # dt = cfl / omega_max, below the stability limits
# The energy balance at exit closes to ~(cfl/1.6)^2 x 7e-4 at worst (Verlet, second order; 195
# random designs at 1.6: at most 6.8e-4 lossless, 6.7e-4 with friction; at 1.0: 2.6e-4 and
# 2.8e-4 with 0.7 for damped shots).  ACCURATE_CFL gives <= 3e-4 at 1.6 times the cost.
ACCURATE_CFL = {"verlet": 1.0, "rk4": 2.2}
DAMPED_CFL = 0.7      # with ACCURATE_CFL: Verlet with [material] damping (first order in dt)
CURVE_POINTS = 17     # draw positions of the static curve computed for each design
MAX_STEPS = 20000     # at least this many steps are allowed, and 8 shot durations (below)
MAX_TOTAL_STEPS = 2_000_000  # a shot that would need more is refused before it starts
MAX_N = 128           # bars per limb (n = 16 is within 0.2 % of n -> inf)
LATE = 8.0            # a shot that lasts LATE times its rough duration (t_scale, ~4 times the
                      # KL's real one) is refused: never a hang

HYSTERESIS_PLAY = 0.01  # the limb's friction turns round once its strain energy has moved back
                        # by this fraction of the draw's (rate independent; a dead band against
                        # chatter where the limb turns)


class DynamicsError(BowFileError):
    """A shot the detailed model cannot make; the message names the cause and the key."""


def hysteresis_factor(H: float) -> float:
    """The friction factor c = H/(2 − H): the joint moments are (1 + c) times the backbone's
    while the limb is loaded and (1 − c) times while it unloads, so a slow draw-and-let-down
    loop loses the fraction 2c/(1 + c) = H of the draw energy."""
    return H / (2.0 - H)


# --- one shot, set up -------------------------------------------------------------------------

@dataclass(frozen=True)
class _Problem:
    """Everything one shot needs (one half of the bow, SI)."""

    bow: Bow
    curve: DrawCurve
    arrow_mass: float
    n: int
    h: float
    y0: float
    kb: np.ndarray            # backbone joint stiffness [N m/rad]
    phi0: np.ndarray
    h2S: np.ndarray           # h² · (mass outboard of bar max(j, k)), (n, n) [kg m²]
    node_m: np.ndarray        # limb node masses 1..n (tip mass in the last) [kg]
    mh: float                 # half string mass [kg]
    Mcc: float                # mass at the centre: half arrow + half centre mass + mh/3 [kg]
    m_centre: float           # half centre mass [kg]
    l0: float                 # rest length of the half string [m]
    e: float                  # string tied this far off the tip, toward the belly [m]
    EA: float                 # axial stiffness [N] (inf: inextensible)
    c_h: float                # hysteresis factor c
    beta: float               # Kelvin–Voigt time constant [s]
    q0: np.ndarray
    potential_brace: float    # half-bow potential (backbone) at brace [J]
    U_full: float             # limb strain energy (backbone) at full draw, half bow [J]
    U_brace: float            # and at brace [J]
    draw_loss: float          # whole bow: friction work while drawing from brace [J]
    omega_max: float          # highest natural frequency estimate [rad/s]
    t_scale: float            # rough duration of the shot [s]


def _mass_outboard(node_m: np.ndarray) -> np.ndarray:
    return np.cumsum(node_m[::-1])[::-1]


def _limb_mass_matrix(theta: np.ndarray, h: float, S: np.ndarray) -> np.ndarray:
    n = len(theta)
    idx = np.arange(n)
    Smax = S[np.maximum.outer(idx, idx)]
    return h * h * np.cos(theta[:, None] - theta[None, :]) * Smax


def _hessian(k: np.ndarray) -> np.ndarray:
    n = len(k)
    diag = k.copy()
    diag[:-1] += k[1:]
    H = np.diag(diag)
    idx = np.arange(n - 1)
    H[idx, idx + 1] = -k[1:]
    H[idx + 1, idx] = -k[1:]
    return H


def first_mode(bow: Bow, n: int = DEFAULT_N) -> float:
    """First natural frequency [rad/s] of the unbraced limb, clamped at the handle (small
    vibrations about the unstrung shape; the chain of ``n`` bars, tip mass included, no string).
    The Kelvin–Voigt ``[material] damping`` is the damping ratio of this mode."""
    from scipy.linalg import eigh, LinAlgError
    from ..statics import discretise
    chain = discretise(bow, n)
    kb = chain.k / (1.0 + hysteresis_factor(bow.material.hysteresis))
    M = _limb_mass_matrix(chain.theta0(), chain.h, _mass_outboard(chain.node_mass[1:]))
    try:
        w2 = eigh(_hessian(kb), M, eigvals_only=True, subset_by_index=[0, 0])[0]
    except (LinAlgError, ValueError):
        w2 = float("nan")
    if not (math.isfinite(w2) and w2 > 0):
        raise DynamicsError("[material] damping: the limb's first vibration mode cannot be "
                            "computed (check density_lb_ft3, E_psi and the limb's dimensions)")
    return float(math.sqrt(w2))


def _problem(bow: Bow, arrow_mass: float, n: int, curve: DrawCurve | None = None) -> _Problem:
    from scipy.linalg import eigh, LinAlgError
    arrow_mass = check_arrow_mass(arrow_mass)
    if curve is None:
        curve = draw_curve(bow, n=n, points=CURVE_POINTS)
    chain = curve.chain
    c_h = hysteresis_factor(bow.material.hysteresis)
    kb = chain.k / (1.0 + c_h)
    node_m = chain.node_mass[1:].copy()
    mh = 0.5 * bow.string.mass
    m_tip = node_m.copy()
    m_tip[-1] += mh / 3.0                       # the string's tip share (consistent mass)
    S = _mass_outboard(m_tip)
    idx = np.arange(n)
    h2S = chain.h ** 2 * S[np.maximum.outer(idx, idx)]
    m_centre = 0.5 * bow.string.centre_mass
    Mcc = 0.5 * arrow_mass + m_centre + mh / 3.0
    EA = _effective_EA(bow.string.EA)
    l0 = 0.5 * curve.string_rest_length
    theta_full = curve.theta[-1]
    q0 = np.append(theta_full, bow.draw)
    # potential energy of the half bow (backbone stiffness) at brace, and the draw's friction
    d_b = np.diff(curve.theta[0], prepend=0.0) - chain.phi0
    d_f = np.diff(theta_full, prepend=0.0) - chain.phi0
    U_brace_k = 0.5 * float(np.sum(chain.k * d_b * d_b))
    U_full_k = 0.5 * float(np.sum(chain.k * d_f * d_f))
    S_brace = 0.0 if math.isinf(EA) else 0.5 * curve.tension[0] ** 2 * l0 / EA
    potential_brace = U_brace_k / (1.0 + c_h) + S_brace
    draw_loss = 2.0 * c_h / (1.0 + c_h) * (U_full_k - U_brace_k)
    # highest natural frequency: the chain at full draw (string share at the tip) ...
    Mfull = h2S * np.cos(theta_full[:, None] - theta_full[None, :])
    try:
        w2 = eigh(_hessian(kb), Mfull, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0]
    except (LinAlgError, ValueError):
        raise DynamicsError("[material] density_lb_ft3: the limb's vibration modes cannot be "
                            "computed (its mass and stiffness are too far apart; check "
                            "density_lb_ft3, E_psi and the limb's dimensions)") from None
    omega = math.sqrt(max(w2, 0.0))
    if not (math.isfinite(omega) and omega > 0):
        raise DynamicsError("[material] density_lb_ft3: the limb has no finite vibration "
                            "frequency (check density_lb_ft3, E_psi and the limb's dimensions)")
    # ... and the string stretching between the tip and the centre
    if not math.isinf(EA):
        m_t = node_m[-1] + mh / 3.0
        omega = max(omega, math.sqrt(EA / l0 * (1.0 / Mcc + 1.0 / max(m_t, 1e-12))))
    beta = 0.0
    if bow.material.damping > 0:
        beta = 2.0 * bow.material.damping / first_mode(bow, n)
    # time scale: the arrow driven by the mean draw force over the power stroke
    travel = bow.draw - bow.brace
    mean_force = max(curve.stored_energy / travel, 1e-9)
    t_scale = math.sqrt(2.0 * travel * (arrow_mass + bow.string.mass + 2 * float(np.sum(node_m)))
                        / mean_force)
    return _Problem(bow=bow, curve=curve, arrow_mass=arrow_mass, n=n, h=chain.h, y0=chain.y0,
                    kb=kb, phi0=chain.phi0, h2S=h2S, node_m=node_m, mh=mh, Mcc=Mcc,
                    m_centre=m_centre, l0=l0, e=bow.limb.string_offset, EA=EA, c_h=c_h,
                    beta=beta, q0=q0,
                    potential_brace=potential_brace, U_full=U_full_k / (1.0 + c_h),
                    U_brace=U_brace_k / (1.0 + c_h), draw_loss=draw_loss, omega_max=omega,
                    t_scale=t_scale)


# --- a batch of shots with the same n, vectorised ---------------------------------------------

class _Batch:
    """Stacked parameters and friction states of shots with the same ``n`` (leading axis: the
    shot)."""

    def __init__(self, probs: Sequence[_Problem]):
        n = probs[0].n
        self.n = n
        self.N = n + 1
        col = lambda name: np.array([getattr(p, name) for p in probs], dtype=float)
        self.h = col("h")
        self.y0 = col("y0")
        self.kb = np.stack([p.kb for p in probs])
        self.phi0 = np.stack([p.phi0 for p in probs])
        self.h2S = np.stack([p.h2S for p in probs])
        self.node_m = np.stack([p.node_m for p in probs])
        self.mh = col("mh")
        self.Mcc = col("Mcc")
        self.m_arrow = col("arrow_mass")
        self.m_centre = col("m_centre")
        self.l0 = col("l0")
        self.e = col("e")
        self.EA = col("EA")
        self.inext = np.isinf(self.EA)
        self.EA_fin = np.where(self.inext, 1.0, self.EA)
        self.c_h = col("c_h")
        self.beta = col("beta")
        self.potential_brace = col("potential_brace")
        self.theta_full = np.stack([p.q0[:n] for p in probs])
        self.d_full = _bend(self.theta_full, self.phi0)
        # hysteresis: +1 while the limb is being loaded (its strain energy grows), -1 while it is
        # unloaded (from release on), and the extreme strain energy since it last turned round
        self.sigma = -np.ones(len(probs))
        self.U_turn = col("U_full")
        self.play = HYSTERESIS_PLAY * (col("U_full") - col("U_brace"))
        self._derived()

    def _derived(self) -> None:
        self.hcol = self.h[:, None]
        self.cross6 = self.mh * self.h / 6.0
        self.mh6 = self.mh / 6.0
        self.zeros = np.zeros(len(self.h))
        self.all_inext = bool(np.all(self.inext))
        self.no_inext = not bool(np.any(self.inext))
        self.damped = bool(np.any(self.beta > 0))
        self.all_damped = bool(np.all(self.beta > 0))
        self.hyst = bool(np.any(self.c_h > 0))
        if self.damped:
            # Kelvin–Voigt damping matrix in bar-angle coordinates (the centre is undamped):
            # beta times the Hessian of the backbone's strain energy
            k = self.beta[:, None] * self.kb
            n = self.n
            Dm = np.zeros((len(self.h), self.N, self.N))
            idx = np.arange(n)
            diag = k.copy()
            diag[:, :-1] += k[:, 1:]
            Dm[:, idx, idx] = diag
            Dm[:, idx[:-1], idx[:-1] + 1] = -k[:, 1:]
            Dm[:, idx[:-1] + 1, idx[:-1]] = -k[:, 1:]
            self.Dm = Dm

    def take(self, keep: np.ndarray) -> None:
        """Keep only the shots ``keep`` (boolean mask)."""
        for name, val in list(vars(self).items()):
            if isinstance(val, np.ndarray) and val.shape[:1] == keep.shape:
                setattr(self, name, val[keep])
        self._derived()

    def turn_friction(self, q: np.ndarray) -> None:
        """Update the hysteresis state after a step: the friction turns round once the limb's
        (backbone) strain energy has moved back by ``play`` from its last extreme."""
        if not self.hyst:
            return
        d = _bend(q[:, :self.n], self.phi0)
        U = 0.5 * (self.kb * d * d).sum(axis=1)
        up = self.sigma > 0
        self.U_turn = np.where(up, np.maximum(self.U_turn, U), np.minimum(self.U_turn, U))
        flip = np.where(up, U < self.U_turn - self.play, U > self.U_turn + self.play)
        if flip.any():
            self.sigma = np.where(flip, -self.sigma, self.sigma)
            self.U_turn = np.where(flip, U, self.U_turn)


def _bend(th: np.ndarray, phi0: np.ndarray) -> np.ndarray:
    """Joint bends from the unstrung shape, d_j = theta_j − theta_(j−1) − phi0_j [rad]."""
    d = th - phi0
    d[:, 1:] -= th[:, :-1]
    return d


def _geometry(b: _Batch, q: np.ndarray):
    """Sines, cosines, string vector (string point minus centre) and the constraint gradient G.
    The string point is the tip, moved ``e`` (``[limb] string_offset_in``) perpendicular to the
    last bar toward the belly."""
    n = b.n
    th = q[:, :n]
    s, c = np.sin(th), np.cos(th)
    hs, hc = b.hcol * s, b.hcol * c
    dx = hs.sum(axis=1) + b.e * c[:, -1] - q[:, n]
    dy = b.y0 + hc.sum(axis=1) - b.e * s[:, -1]
    G = np.empty_like(q)
    G[:, :n] = dx[:, None] * hc - dy[:, None] * hs
    G[:, n - 1] -= b.e * (dx * s[:, -1] + dy * c[:, -1])
    G[:, n] = -dx
    return th, s, c, hs, hc, dx, dy, G


def _mass_into(A: np.ndarray, b: _Batch, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Write the mass matrix into ``A[:, :N, :N]``; return h² S_max(j,k) sin(θj − θk) (for the
    centripetal terms)."""
    n = b.n
    B = s.shape[0]
    P = np.empty((B, 2 * n, 2))
    P[:, :n, 0] = c
    P[:, :n, 1] = s
    P[:, n:, 0] = s
    P[:, n:, 1] = -c
    Z = P @ P[:, :n].transpose(0, 2, 1)       # rows: cos(θj − θk), then sin(θj − θk)
    A[:, :n, :n] = b.h2S * Z[:, :n]
    cross = b.cross6[:, None] * c
    A[:, :n, n] = cross
    A[:, n, :n] = cross
    A[:, n, n] = b.Mcc
    return b.h2S * Z[:, n:]


def _constraint_into(A: np.ndarray, b: _Batch, G: np.ndarray) -> None:
    """Constraint column and row of the saddle-point matrix (elastic rows: lambda = T/ls)."""
    N = b.N
    A[:, :N, N] = G
    if b.all_inext:
        A[:, N, :N] = G
        A[:, N, N] = 0.0
    elif b.no_inext:
        A[:, N, :N] = 0.0
        A[:, N, N] = 1.0
    else:
        A[:, N, :N] = np.where(b.inext[:, None], G, 0.0)
        A[:, N, N] = np.where(b.inext, 0.0, 1.0)


def _moments(b: _Batch, th: np.ndarray, w: np.ndarray):
    """Joint moments (elastic backbone and rate-independent friction) [N m] and the power of
    the friction in the half bow [W] (c·|dU/dt| when the friction's direction is right)."""
    d = _bend(th, b.phi0)
    mom = b.kb * d
    if not b.hyst:
        return mom, b.zeros
    dd = w.copy()
    dd[:, 1:] -= w[:, :-1]
    # the friction acts only while the limb moves the way it last turned (sigma): inside the
    # dead band, where the strain energy has begun to move back, it rests (the moment lies
    # between the loading and unloading branches, as for a sticking joint), so that it never
    # does work on the limb (a friction that pushed would feed the limb's vibration on an
    # elastic string and throw a heavy arrow off)
    rate = (mom * dd).sum(axis=1)                   # dU/dt of the backbone
    active = np.where(rate * b.sigma > 0.0, b.c_h * b.sigma, 0.0)
    fric = active[:, None] * mom
    return mom + fric, active * rate


def _solve(A: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Solve the stacked systems ``A x = r`` (``r`` of shape (B, m))."""
    if A.shape[0] == 1:          # LAPACK directly: a third of numpy's overhead for one system
        _, _, x, info = _dgesv(A[0], r[0])
        if info != 0:
            return np.full_like(r, np.nan)
        return x[None, :]
    return np.linalg.solve(A, r[:, :, None])[:, :, 0]


def _rhs(b: _Batch, q: np.ndarray, v: np.ndarray):
    """Accelerations without the viscous damping, string tension [N], friction power of the half
    bow [W], the constraint gradient and the saddle-point matrix."""
    n, N = b.n, b.N
    th, s, c, hs, hc, dx, dy, G = _geometry(b, q)
    w, vc = v[:, :n], v[:, n]
    B = q.shape[0]
    A = np.empty((B, N + 1, N + 1))
    h2SS = _mass_into(A, b, s, c)
    _constraint_into(A, b, G)
    w2 = w * w
    rhs = np.empty((B, N + 1))
    mom, power = _moments(b, th, w)
    mom[:, :-1] -= mom[:, 1:]
    rhs[:, :n] = -mom - (h2SS @ w2[:, :, None])[:, :, 0]
    # centripetal acceleration of the tip, felt by the centre through the string's mass
    atx = -(hs * w2).sum(axis=1)
    aty = -(hc * w2).sum(axis=1)
    rhs[:, n] = -b.mh6 * atx
    ls = np.hypot(dx, dy)
    vtx = (hc * w).sum(axis=1)
    vty = -(hs * w).sum(axis=1)
    # the string point, off the tip by e: its velocity and centripetal acceleration
    wn = w[:, -1]
    vpx = vtx - b.e * wn * s[:, -1]
    vpy = vty - b.e * wn * c[:, -1]
    apx = atx - b.e * wn * wn * c[:, -1]
    apy = aty + b.e * wn * wn * s[:, -1]
    gamma = (vpx - vc) ** 2 + vpy ** 2 + dx * apx + dy * apy
    if b.all_inext:
        rhs[:, N] = -gamma
    else:
        T_el = np.maximum(b.EA_fin * (ls / b.l0 - 1.0), 0.0)
        rhs[:, N] = np.where(b.inext, -gamma, T_el / ls)
    x = _solve(A, rhs)
    return x[:, :N], x[:, N] * ls, power, G, A


def _project_q(b: _Batch, q: np.ndarray) -> np.ndarray:
    """Put positions back on the inextensible string's constraint (one Newton step along the
    gradient: a step's drift is tiny, so one leaves the square of it)."""
    if b.no_inext:
        return q
    _, _, _, _, _, dx, dy, G = _geometry(b, q)
    g = 0.5 * (dx * dx + dy * dy - b.l0 * b.l0)
    dq = G * (g / (G * G).sum(axis=1))[:, None]
    return q - (dq if b.all_inext else np.where(b.inext[:, None], dq, 0.0))


def _project_v(b: _Batch, v: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Remove the velocity component that would stretch the inextensible string."""
    if b.no_inext:
        return v
    dv = G * ((G * v).sum(axis=1) / (G * G).sum(axis=1))[:, None]
    return v - (dv if b.all_inext else np.where(b.inext[:, None], dv, 0.0))


def _energies(b: _Batch, q: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
    """Kinetic energies (limb, string, arrow) and potential energy above brace, whole bow [J]."""
    n = b.n
    th, s, c, hs, hc, dx, dy, G = _geometry(b, q)
    w, vc = v[:, :n], v[:, n]
    # node velocities of the limb
    vx = np.cumsum(hc * w, axis=1)
    vy = -np.cumsum(hs * w, axis=1)
    limb = 0.5 * np.sum(b.node_m * (vx * vx + vy * vy), axis=1)
    vtx, vty = vx[:, -1], vy[:, -1]
    string = (b.mh / 6.0) * (vtx * vtx + vty * vty + vtx * vc + vc * vc) \
        + 0.5 * b.m_centre * vc * vc
    arrow = 0.25 * b.m_arrow * vc * vc
    d = _bend(th, b.phi0)
    U = 0.5 * np.sum(b.kb * d * d, axis=1)
    ls = np.hypot(dx, dy)
    strain = np.where(b.inext, 0.0, np.maximum(ls / b.l0 - 1.0, 0.0))
    S = 0.5 * b.EA_fin * strain * strain * b.l0
    pot = U + S - b.potential_brace
    return {"arrow": 2 * arrow, "string_kinetic": 2 * string, "limb_kinetic": 2 * limb,
            "potential": 2 * pot}


# --- integration -------------------------------------------------------------------------------

@dataclass
class _Raw:
    """Result of integrating one shot (internal): histories, exit state, or an error."""

    t: np.ndarray | None = None
    q: np.ndarray | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    T: np.ndarray | None = None
    D: np.ndarray | None = None
    exit: tuple | None = None     # (t, q, v, a, T, D)
    error: tuple | None = None    # (kind, t)


def _hermite(y0, y1, f0, f1, dt, r):
    h00 = 2 * r**3 - 3 * r**2 + 1
    h10 = r**3 - 2 * r**2 + r
    h01 = -2 * r**3 + 3 * r**2
    h11 = r**3 - r**2
    return h00 * y0 + h10 * dt * f0 + h01 * y1 + h11 * dt * f1


METHODS = ("verlet", "rk4")


def _step_verlet(b: _Batch, q, v, a, ac, p, D, dt):
    """Velocity Verlet: second order, one force evaluation per step, stable to omega·dt < 2.
    The velocity-dependent forces are evaluated with the predicted velocity v + dt·a.  The
    Kelvin–Voigt damping is implicit (backward Euler within the velocity update): the chain's
    highest modes are heavily over-damped (ζ ∝ ω), which would force an explicit step far below
    the stability limit."""
    c = dt[:, None]
    qn = _project_q(b, q + c * v + (0.5 * c * c) * a)
    acn, Tn, pn, G, A = _rhs(b, qn, v + c * a)
    w = v + (0.5 * c) * (ac + acn)
    Dn = D + dt * (p + pn)                  # trapezoidal rule on 2 x (half-bow friction power)
    if b.damped:
        # (M + dt·Dm) v_new = M w, with the string's velocity condition
        N = b.N
        r = np.zeros((A.shape[0], N + 1))
        r[:, :N] = (A[:, :N, :N] @ w[:, :, None])[:, :, 0]
        A[:, :N, :N] += dt[:, None, None] * b.Dm
        vn = _solve(A, r)[:, :N]
        an = acn + (vn - w) / c
        if not b.all_damped:            # rows without damping: exactly the undamped update
            on = (b.beta > 0)[:, None]
            vn = np.where(on, vn, _project_v(b, w, G))
            an = np.where(on, an, acn)
        Dn = Dn + 2.0 * dt * (vn * (b.Dm @ vn[:, :, None])[:, :, 0]).sum(axis=1)
    else:
        vn = _project_v(b, w, G)
        an = acn
    return qn, vn, an, acn, Tn, pn, Dn


def _step_rk4(b: _Batch, q, v, a, ac, p, D, dt):
    """Classical fourth-order Runge–Kutta (four force evaluations, stable to omega·dt < 2.8)."""
    hdt = 0.5 * dt[:, None]
    c = dt[:, None]
    a1, p1 = a, p
    a2, _, p2, _, _ = _rhs(b, q + hdt * v, v + hdt * a1)
    a3, _, p3, _, _ = _rhs(b, q + hdt * (v + hdt * a1), v + hdt * a2)
    a4, _, p4, _, _ = _rhs(b, q + c * (v + hdt * a2), v + c * a3)
    d6 = c / 6.0
    qn = _project_q(b, q + d6 * (v + 2 * (v + hdt * a1) + 2 * (v + hdt * a2) + (v + c * a3)))
    vn = v + d6 * (a1 + 2 * a2 + 2 * a3 + a4)
    Dn = D + 2.0 * dt / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4)
    _, _, _, _, _, _, _, G = _geometry(b, qn)
    vn = _project_v(b, vn, G)
    an, Tn, pn, _, _ = _rhs(b, qn, vn)
    return qn, vn, an, an, Tn, pn, Dn


def _integrate(probs: Sequence[_Problem], dts: np.ndarray, record: bool,
               method: str = "verlet") -> list[_Raw]:
    """Integrate a batch of shots from release to arrow exit."""
    step_fn = {"verlet": _step_verlet, "rk4": _step_rk4}[method]
    b = _Batch(probs)
    if b.damped and method == "rk4":
        raise ValueError("method: 'rk4' is explicit and cannot carry [material] damping (the "
                         "damped chain is stiff); use 'verlet'")
    n = b.n
    B0 = len(probs)
    alive = np.arange(B0)                    # original index of each row of the batch
    raws = [_Raw() for _ in range(B0)]
    q = np.stack([p.q0 for p in probs])
    v = np.zeros_like(q)
    D = np.zeros(B0)
    dt = np.asarray(dts, dtype=float).copy()
    t = np.zeros(B0)
    t_max = np.array([LATE * p.t_scale for p in probs])
    max_steps = max(MAX_STEPS, int(np.max(t_max / dt)) + 2)
    a, T, p, _, _ = _rhs(b, q, v)
    ac = a
    hist = [(alive, t, q, v, a, T, D)] if record else []
    for _ in range(max_steps):
        qn, vn, an, acn, Tn, pn, Dn = step_fn(b, q, v, a, ac, p, D, dt)
        b.turn_friction(qn)
        tn = t + dt
        bad = ~np.isfinite(qn.sum(axis=1) + vn.sum(axis=1) + Tn)
        # a snap-through: a bar has turned, or a joint folded, by more than a quarter turn
        # since release (a power stroke turns the tip bar by a fraction of that)
        th = qn[:, :n]
        wild = ((np.abs(th - b.theta_full).max(axis=1) > 0.5 * math.pi)
                | (np.abs(_bend(th, b.phi0) - b.d_full).max(axis=1) > 0.5 * math.pi))
        out = (an[:, n] >= 0.0) & ~bad & ~wild
        late = tn > t_max
        done = out | bad | wild | late
        if record and not done.all():
            keep = ~done
            hist.append((alive[keep], tn[keep], qn[keep], vn[keep], an[keep], Tn[keep],
                         Dn[keep]))
        for j in np.nonzero(done)[0]:
            r = raws[alive[j]]
            if bad[j] or wild[j]:
                r.error = ("nan" if bad[j] else "snap", float(tn[j]))
            elif not out[j]:
                r.error = ("late", float(tn[j]))
            else:
                # the contact force -m a crosses zero: linear in time; the state by cubic
                # Hermite interpolation (the speed is stationary there, so this is ample)
                f0, f1 = -a[j, n], -an[j, n]
                rr = min(max(f0 / (f0 - f1), 0.0), 1.0) if f0 > f1 else 1.0
                qe = _hermite(q[j], qn[j], v[j], vn[j], dt[j], rr)
                ve = _hermite(v[j], vn[j], a[j], an[j], dt[j], rr)
                ae = a[j] + rr * (an[j] - a[j])
                r.exit = (float(t[j] + rr * dt[j]), qe, ve, ae, float(T[j] + rr * (Tn[j] - T[j])),
                          float(D[j] + rr * (Dn[j] - D[j])))
        if done.any():
            keep = ~done
            b.take(keep)
            alive, q, v, a, ac, T, p, D, dt, t, t_max = (
                x[keep] for x in (alive, qn, vn, an, acn, Tn, pn, Dn, dt, tn, t_max))
            if len(alive) == 0:
                break
        else:
            q, v, a, ac, T, p, D, t = qn, vn, an, acn, Tn, pn, Dn, tn
    else:
        for i in alive:
            raws[i].error = ("steps", float(t[0]))
    if record:
        rows = np.concatenate([h[0] for h in hist])
        order = np.argsort(rows, kind="stable")
        rows = rows[order]
        cols = [np.concatenate([h[k] for h in hist])[order] for k in range(1, 7)]
        bounds = np.searchsorted(rows, np.arange(B0 + 1))
        for i, r in enumerate(raws):
            sl = slice(bounds[i], bounds[i + 1])
            r.t, r.q, r.v, r.a, r.T, r.D = (col[sl] for col in cols)
    return raws


# --- results -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Motion:
    """A shot of the detailed model with its full motion (limb and string shapes), release to
    arrow exit.  One half of the bow is described; the other is its mirror image in the x axis.

    Attributes
    ----------
    shot : Shot
        The summary every model returns (speed, energy balance, histories).
    n : int
        Bars per limb.
    dt : float
        Time step [s].
    time : ndarray, shape (k,)
        Time from release [s]; the last sample is the arrow's exit.
    theta : ndarray, shape (k, n)
        Bar angles of the limb [rad] (from the limb line toward the archer).
    centre : ndarray, shape (k,)
        Position of the string centre on the line of aim (the draw coordinate) [m].
    tension : ndarray, shape (k,)
        String tension [N].
    energy : dict of ndarray
        Energy by :data:`bowlib.shot.ENERGY_KEYS` at each sample, whole bow [J]; ``dissipated``
        includes the friction work of the draw.
    energy_error : float
        Relative error of the energy balance at exit, (Σ parts − stored energy) / stored energy.
    h, y0 : float
        Bar length and the y of the limb root [m] (to draw the limb).
    string_offset : float
        Where the string is tied, off the tip toward the belly [m].
    string_model : str
        ``"straight"`` or ``"flexible"``.
    string_nodes : ndarray, shape (k, m + 1, 2), optional
        Flexible string: the half string's nodes from the tip to the centre [m].
    arrow : ndarray, shape (k,), optional
        Flexible string: the arrow's position on the line of aim [m] (equal to ``centre``
        while in contact).
    contact_force : ndarray, shape (k,), optional
        Flexible string: the string's push on the arrow [N] (zero while they are apart).
    segment_tension : ndarray, shape (k, m), optional
        Flexible string: the tension of each segment from the tip to the centre [N].
    separations, recontacts : int
        How often the arrow left the string, and how often the string caught it again.
    """

    shot: Shot
    n: int
    dt: float
    time: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)
    centre: np.ndarray = field(repr=False)
    tension: np.ndarray = field(repr=False)
    energy: dict = field(repr=False)
    energy_error: float
    h: float
    y0: float
    string_offset: float = 0.0
    string_model: str = "straight"
    string_nodes: np.ndarray | None = field(default=None, repr=False)
    arrow: np.ndarray | None = field(default=None, repr=False)
    contact_force: np.ndarray | None = field(default=None, repr=False)
    segment_tension: np.ndarray | None = field(default=None, repr=False)
    separations: int = 1
    recontacts: int = 0

    def limb(self, i: int) -> np.ndarray:
        """Limb node positions at sample ``i``, shape (n + 1, 2) [m] (upper limb)."""
        th = self.theta[i]
        pts = np.zeros((self.n + 1, 2))
        pts[0, 1] = self.y0
        pts[1:, 0] = self.h * np.cumsum(np.sin(th))
        pts[1:, 1] = self.y0 + self.h * np.cumsum(np.cos(th))
        return pts

    def string(self, i: int) -> np.ndarray:
        """The half string at sample ``i``, from where it is tied to the centre, shape (k, 2) [m]:
        the tie point and the centre (straight string, k = 2) or every node (flexible, k = m + 1)."""
        if self.string_nodes is not None:
            return self.string_nodes[i]
        tip = self.limb(i)[-1]
        e, th = self.string_offset, self.theta[i][-1]
        return np.array([tip + e * np.array([np.cos(th), -np.sin(th)]), [self.centre[i], 0.0]])

    def sample(self, t: float) -> int:
        """Index of the sample nearest to time ``t`` [s]."""
        return int(np.argmin(np.abs(self.time - t)))


def _problems(bows: Sequence[Bow], arrow_masses: Sequence[float | None], n: int,
              curves: dict | None = None) -> list[_Problem]:
    curves = {} if curves is None else curves
    probs = []
    for bow, m in zip(bows, arrow_masses):
        key = id(bow)
        if key not in curves:
            try:
                curves[key] = draw_curve(bow, n=n, points=CURVE_POINTS)
            except BowFileError as exc:
                curves[key] = exc
        if isinstance(curves[key], Exception):
            raise curves[key]
        prob = _problem(bow, bow.arrow.mass if m is None else float(m), n, curves[key])
        _check_static(prob)
        probs.append(prob)
    return probs


def _fail(p: _Problem, error: tuple) -> DynamicsError:
    kind, t = error
    ms = 1e3 * t
    if kind == "nan":
        return DynamicsError(
            f"dt: the integration became unstable {ms:.2f} ms after release (the time step is "
            f"too long for the chain's fastest mode; use the default step or a smaller cfl)")
    if kind == "snap":
        return DynamicsError(
            f"[limb] set_in: the limb snaps through {ms:.2f} ms after release (a part of it "
            f"turns by more than 90° from its full-draw shape); the detailed model does not "
            f"follow a limb through a snap (check the reflex, [bow] brace_in and draw_in)")
    if kind == "late":
        return DynamicsError(
            f"[arrow] mass_gr: the arrow has not left the string {ms:.1f} ms after release "
            f"(many times the expected duration of the shot); check the arrow mass "
            f"({p.arrow_mass / u.GR:g} gr) and [string] EA_lbf")
    return DynamicsError(f"n: the shot needs too many time steps: the chain's "
                         f"fastest mode (omega = {p.omega_max:.4g} rad/s with n = {p.n}) is very "
                         f"fast against the shot; use fewer bars (a very light limb?)")


SLACK_SEPARATION = 0.05   # the arrow must leave within this (fraction of the half string) of
                          # the string's straightening; earlier, the string went slack


def _check_separation(p: _Problem, qe: np.ndarray, Te: float, te: float) -> None:
    """Refuse a shot whose arrow is thrown off before the string straightens."""
    n = p.n
    th = qe[:n]
    xt = p.h * float(np.sum(np.sin(th)))
    yt = p.y0 + p.h * float(np.sum(np.cos(th)))
    bent = (qe[n] - xt) / math.hypot(qe[n] - xt, yt)
    if bent > SLACK_SEPARATION:
        why = ("the string goes slack" if Te < 0.05 * p.curve.brace_tension else
               "the string's push on it turns to a pull")
        raise DynamicsError(
            f"[arrow] mass_gr: the arrow ({p.arrow_mass / u.GR:.4g} gr) is too light to "
            f"separate cleanly: {why} {1e3 * te:.2f} ms after release, with the arrow at "
            f"{qe[n] / u.IN:.2f} in, before the string straightens at brace (string tension "
            f"{Te / u.LBF:.1f} lbf); the string would strike the arrow again, which the model "
            f"does not follow.  Use a heavier arrow")


def _check_static(p: _Problem) -> None:
    """The limb must bend toward the archer while drawn: a tip moving forward means the limb
    flips over (snap-through)."""
    tip_x = p.curve.tip[:, 0]
    back = np.maximum.accumulate(tip_x) - tip_x
    if back.max() > 1e-3 * p.bow.brace:
        i = int(np.argmax(back > 1e-3 * p.bow.brace))
        raise DynamicsError(
            f"[limb] set_in: the limb snaps through while drawn: from "
            f"{p.curve.draw[i - 1] / u.IN:.2f} in of draw on, its tip moves forward, away from "
            f"the archer (the limb folds the wrong way); check the reflex and [bow] brace_in")


def _result(p: _Problem, raw: _Raw, dt: float, record: bool) -> Motion:
    if raw.error is not None:
        raise _fail(p, raw.error)
    te, qe, ve, ae, Te, De = raw.exit
    n = p.n
    if record:
        time = np.append(raw.t, te)
        Q = np.vstack([raw.q, qe])
        V = np.vstack([raw.v, ve])
        Acc = np.vstack([raw.a, ae])
        T = np.append(raw.T, Te)
        Dis = np.append(raw.D, De)
    else:
        time = np.array([0.0, te])
        Q = np.vstack([p.q0, qe])
        V = np.vstack([np.zeros_like(p.q0), ve])
        Acc = np.vstack([np.zeros_like(p.q0), ae])
        T = np.array([p.curve.tension[-1], Te])
        Dis = np.array([0.0, De])
    parts = _energies(_Batch([p]), Q, V)      # all samples at once (parameters broadcast)
    parts["dissipated"] = Dis + p.draw_loss
    A = p.curve.stored_energy
    balance = {k: float(parts[k][-1]) for k in ("arrow", "string_kinetic", "limb_kinetic",
                                                "potential", "dissipated")}
    err = (sum(balance.values()) - A) / A
    x = Q[:, n]
    _check_separation(p, qe, Te, te)
    brace = p.bow.brace
    static = np.where(x > brace, p.curve.force_at(np.clip(x, brace, p.bow.draw)), 0.0)
    speed = float(-ve[n])
    if not (math.isfinite(speed) and speed > 0):
        raise DynamicsError(f"[arrow] mass_gr: the arrow does not leave the string with a "
                            f"forward speed (got {speed:g} m/s)")
    shot = Shot(model="detailed", arrow_mass=p.arrow_mass, draw_weight=p.curve.draw_weight,
                stored_energy=A, arrow_speed=speed, exit_time=float(te),
                energy_balance=balance, time=time, arrow_position=x,
                arrow_velocity=V[:, n], arrow_force=-p.arrow_mass * Acc[:, n],
                string_tension=T, static_force=static)
    return Motion(shot=shot, n=n, dt=float(dt), time=time, theta=Q[:, :n], centre=x,
                  tension=T, energy=parts, energy_error=float(err), h=p.h, y0=p.y0,
                  string_offset=p.e)


_CFL_LIMIT = {"verlet": 2.0, "rk4": 2.8}      # stability limits of omega*dt


def _dt(p: _Problem, cfl: float | None, dt: float | None, method: str) -> float:
    if method not in METHODS:
        raise ValueError(f"method: one of {', '.join(METHODS)}, got {method!r}")
    return _step(p, p.omega_max, cfl, dt, method, "chain")


def _step(p: _Problem, omega: float, cfl: float | str | None, dt: float | None, method: str,
          what: str) -> float:
    """The time step [s]: ``dt`` as given (checked against the stability limit of ``method``
    for the fastest mode ``omega``), or ``cfl / omega`` (``cfl`` None: the default, "accurate":
    the accurate one), at most a hundredth of the shot's rough duration."""
    limit = _CFL_LIMIT[method]
    if dt is not None:
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be positive, got {dt!r}")
        if dt * omega > limit:
            raise ValueError(f"dt: {dt:g} s is beyond the stability limit of {method} for this "
                             f"{what} ({limit / omega:.3g} s: its fastest mode has omega = "
                             f"{omega:.4g} rad/s)")
        _check_steps(p, float(dt))
        return float(dt)
    if cfl == "accurate":
        cfl = DAMPED_CFL if (method == "verlet" and p.beta > 0) else ACCURATE_CFL[method]
    elif cfl is None:
        cfl = DEFAULT_CFL[method]
    if isinstance(cfl, bool) or not isinstance(cfl, (int, float)) or not (
            math.isfinite(cfl) and 0 < cfl <= limit):
        raise ValueError(f"cfl: must be in (0, {limit}] (the stability limit of {method}), "
                         f"got {cfl!r}")
    # stability of the fastest mode, and at least ~100 steps over the shot
    step = min(cfl / omega, p.t_scale / 100.0)
    _check_steps(p, step)
    return step


def _check_steps(p: _Problem, step: float) -> None:
    if LATE * p.t_scale / step > MAX_TOTAL_STEPS:
        raise DynamicsError(
            f"n: the shot would need more than {MAX_TOTAL_STEPS} time steps (the chain's "
            f"fastest mode, omega = {p.omega_max:.4g} rad/s with n = {p.n}, is very fast "
            f"against the shot's {1e3 * p.t_scale:.3g} ms); use fewer bars, or check the "
            f"limb's mass ([material] density_lb_ft3, [limb] tip_mass_gr), [string] EA_lbf "
            f"and the arrow ({p.arrow_mass / u.GR:g} gr)")


STRING_MODELS = ("flexible", "straight")
DEFAULT_STRING_MODEL = "flexible"   # when neither the bow file nor the call names one


def _string_model(bow: Bow, string_model: str | None) -> str:
    model = bow.string.model if string_model is None else string_model
    if model is None:
        model = DEFAULT_STRING_MODEL
    if model not in STRING_MODELS:
        raise ValueError(f"string_model: one of {', '.join(STRING_MODELS)}, got {model!r}")
    return model


def _check_segments(segments) -> int:
    from .flexible import DEFAULT_SEGMENTS
    if segments is None:
        return DEFAULT_SEGMENTS
    if isinstance(segments, bool) or int(segments) != segments or segments < 1:
        raise ValueError(f"segments: need an integer number of string segments >= 1 (per half "
                         f"string), got {segments!r}")
    return int(segments)


def _flex_dt(p: _Problem, m: int, cfl: float | None, dt: float | None, method: str) -> float:
    """Time step of a flexible-string shot: the limb's and the string's highest frequencies."""
    from .flexible import limb_omega, string_omega
    if method != "verlet":
        raise ValueError(f"method: the flexible string is integrated with 'verlet' only, got "
                         f"{method!r}")
    omega = max(limb_omega(p, m), string_omega(p, m))
    return _step(p, omega, cfl, dt, method, "bow and string")


def _flex_result(p: _Problem, raw, dt: float, record: bool, m: int) -> Motion:
    from . import flexible as fx
    if raw.error is not None:
        raise _fail(p, raw.error)
    ex = raw.exit
    n = p.n
    b = fx._FBatch([p], m)
    b._derived_flex()
    ex_state = (ex["th"], ex["Z"], ex["w"], ex["VZ"], ex["Z"][-1, 0], ex["va"], ex["T"], ex["D"],
                0.0)
    if record:
        keep = raw.t < ex["t"]
        time = np.append(raw.t[keep], ex["t"])
        cols = [np.concatenate([s[keep], np.asarray(e, dtype=float)[None]]) for s, e in
                zip(raw.state, ex_state)]
    else:
        th0, Z0 = fx._initial(b, [p])
        time = np.array([0.0, ex["t"]])
        start = (th0[0], Z0[0], np.zeros(n), np.zeros_like(Z0[0]), Z0[0, -1, 0], 0.0,
                 np.full(m, p.curve.tension[-1]), 0.0, p.curve.draw_weight)
        cols = [np.stack([np.asarray(a, dtype=float), np.asarray(e, dtype=float)])
                for a, e in zip(start, ex_state)]
    th, Z, w, VZ, xa, va, T, Dis, F = cols
    parts = fx._energies(b, th, Z, w, VZ, va)
    parts["dissipated"] = Dis + p.draw_loss
    A = p.curve.stored_energy
    balance = {k: float(parts[k][-1]) for k in ("arrow", "string_kinetic", "limb_kinetic",
                                                "potential", "dissipated")}
    err = (sum(balance.values()) - A) / A
    brace = p.bow.brace
    static = np.where(xa > brace, p.curve.force_at(np.clip(xa, brace, p.bow.draw)), 0.0)
    speed = float(-ex["va"])
    if not (math.isfinite(speed) and speed > 0):
        raise DynamicsError(f"[arrow] mass_gr: the arrow does not leave the string with a "
                            f"forward speed (got {speed:g} m/s)")
    _, _, _, _, tipx, tipy = fx._limb_kin(b, th)
    nodes = fx._nodes(b, tipx, tipy, Z)
    shot = Shot(model="detailed", arrow_mass=p.arrow_mass, draw_weight=p.curve.draw_weight,
                stored_energy=A, arrow_speed=speed, exit_time=float(ex["t"]),
                energy_balance=balance, time=time, arrow_position=xa,
                arrow_velocity=va, arrow_force=F, string_tension=T[:, 0], static_force=static,
                tip_position=np.stack([p.h * np.sin(th).sum(axis=-1),
                                       p.y0 + p.h * np.cos(th).sum(axis=-1)], axis=-1),
                exit_state={"string_model": "flexible", "segments": m,
                            "separations": raw.separations, "recontacts": raw.recontacts,
                            "impact_loss": raw.impact_loss, "free_time": ex["free_t"],
                            "energy_error": float(err)},
                params={"n": n, "segments": m, "dt": float(dt)})
    return Motion(shot=shot, n=n, dt=float(dt), time=time, theta=th, centre=Z[:, -1, 0],
                  tension=T[:, 0], energy=parts, energy_error=float(err), h=p.h, y0=p.y0,
                  string_model="flexible", string_nodes=nodes, arrow=xa, contact_force=F,
                  segment_tension=T, separations=raw.separations, recontacts=raw.recontacts)


def _check_n(n: int) -> int:
    if (isinstance(n, bool) or not isinstance(n, (int, float, np.integer, np.floating))
            or not math.isfinite(n) or int(n) != n or n < 2):
        raise ValueError(f"n: need an integer number of bars >= 2, got {n!r}")
    if n > MAX_N:
        raise ValueError(f"n: at most {MAX_N} bars per limb in the detailed model, got {n} "
                         f"(the default {DEFAULT_N} is within 0.2 % of n -> inf)")
    return int(n)


def simulate(bow: Bow, arrow_mass: float | None = None, n: int = DEFAULT_N,
             dt: float | None = None, cfl: float | None = None, method: str = DEFAULT_METHOD,
             record: bool = True, string_model: str | None = None,
             segments: int | None = None, recontact: bool = True) -> Motion:
    """Shoot ``bow`` with the detailed model and keep the whole motion.

    Parameters
    ----------
    bow : Bow
    arrow_mass : float, optional
        Arrow mass [kg]; default ``bow.arrow.mass``.
    n : int
        Bars per limb (the Hencky chain of :func:`bowlib.statics.discretise`).
    dt : float, optional
        Time step [s]; default ``cfl / omega_max`` (the chain's highest natural frequency).
    cfl : float or "accurate", optional
        omega_max * dt; default :data:`DEFAULT_CFL` of the method (Verlet is stable up to 2,
        RK4 up to 2.8); ``"accurate"``: :data:`ACCURATE_CFL` (:data:`DAMPED_CFL` with
        damping), an energy balance within ~3e-4 at 1.6 times the cost.
    method : {"verlet", "rk4"}
        Time integrator: velocity Verlet (second order, one force evaluation per step; the
        default) or classical Runge–Kutta (fourth order, four evaluations per step).
    record : bool
        Keep every time step (shapes and histories); False keeps release and exit only.
    string_model : {"flexible", "straight"}, optional
        The string: a chain of point masses that flexes, with the arrow in unilateral contact
        (:mod:`bowlib.models.flexible`), or Kooi's straight string.  Default the bow file's
        ``[string] model``.
    segments : int, optional
        Flexible string: segments per half string (default
        :data:`bowlib.models.flexible.DEFAULT_SEGMENTS`).
    recontact : bool
        Flexible string: follow the arrow after it leaves the string, and let the string catch
        it again (default); False takes the first separation as the exit.

    Returns
    -------
    Motion

    Raises
    ------
    DynamicsError
        The limb snaps through, or the arrow does not leave the string cleanly (the message
        names the cause).  :class:`bowlib.statics.StaticsError` if the bow cannot be braced or
        drawn.
    """
    n = _check_n(n)
    model = _string_model(bow, string_model)
    p = _problems([bow], [arrow_mass], n)[0]
    if model == "flexible" and p.mh > 0:
        from .flexible import integrate as flex_integrate
        m = _check_segments(segments)
        step = _flex_dt(p, m, cfl, dt, method)
        raw = flex_integrate([p], np.array([step]), m, record, recontact)[0]
        return _flex_result(p, raw, step, record, m)
    step = _dt(p, cfl, dt, method)
    raw = _integrate([p], np.array([step]), record, method)[0]
    return _result(p, raw, step, record)


def shoot(bow: Bow, arrow_mass: float | None = None, n: int = DEFAULT_N,
          dt: float | None = None, cfl: float | None = None,
          method: str = DEFAULT_METHOD, string_model: str | None = None,
          segments: int | None = None, recontact: bool = True) -> Shot:
    """Shoot ``bow`` with the detailed model: the :class:`~bowlib.shot.Shot` of
    :func:`simulate` (same parameters)."""
    return simulate(bow, arrow_mass, n=n, dt=dt, cfl=cfl, method=method,
                    string_model=string_model, segments=segments, recontact=recontact).shot


def shoot_many(bows: Bow | Sequence[Bow], arrow_masses: Sequence[float | None] | None = None,
               n: int = DEFAULT_N, cfl: float | None = None, method: str = DEFAULT_METHOD,
               record: bool = True, errors: str = "raise", string_model: str | None = None,
               segments: int | None = None,
               recontact: bool = True) -> list[Shot | DynamicsError]:
    """Many shots at once, integrated as one vectorised batch (same results as :func:`shoot`,
    several times faster per shot).

    Parameters
    ----------
    bows : Bow or sequence of Bow
        One design for all arrows, or one per arrow.
    arrow_masses : sequence of float or None, optional
        Arrow masses [kg] (None: the bow's arrow); default one shot per bow with its arrow.
    n, cfl, method :
        As in :func:`simulate`.
    record : bool
        Keep the histories in each Shot (False: release and exit only, less memory).
    errors : {"raise", "return"}
        On a shot that cannot be made: raise its DynamicsError, or put it in the list.
    string_model, segments, recontact :
        As in :func:`simulate` (``string_model`` None: each bow file's ``[string] model``).
    """
    n = _check_n(n)
    if isinstance(bows, Bow):
        if arrow_masses is None:
            arrow_masses = [None]
        bows = [bows] * len(arrow_masses)
    elif arrow_masses is None:
        arrow_masses = [None] * len(bows)
    if len(bows) != len(arrow_masses):
        raise ValueError(f"shoot_many: {len(bows)} bows but {len(arrow_masses)} arrow masses")
    if errors not in ("raise", "return"):
        raise ValueError(f"errors: 'raise' or 'return', got {errors!r}")
    failed: dict = {}
    if errors == "raise":
        probs = _problems(bows, arrow_masses, n)
        models = [_string_model(b, string_model) for b in bows]
        slots = list(range(len(probs)))
    else:
        # a design that cannot be set up (statics, arrow) is recorded and the rest go on
        probs, models, slots, curves = [], [], [], {}
        for k, (bow, m) in enumerate(zip(bows, arrow_masses)):
            try:
                p = _problems([bow], [m], n, curves)[0]
                models.append(_string_model(bow, string_model))
            except (BowFileError, ValueError) as exc:
                failed[k] = exc if isinstance(exc, DynamicsError) else DynamicsError(str(exc))
                continue
            probs.append(p)
            slots.append(k)
    out: list = [None] * len(bows)
    for k, exc in failed.items():
        out[k] = exc
    flex = [mod == "flexible" and p.mh > 0 for mod, p in zip(models, probs)]
    straight = [j for j, f in enumerate(flex) if not f]
    if straight:
        sp = [probs[j] for j in straight]
        steps = np.array([_dt(p, cfl, None, method) for p in sp])
        raws = _integrate(sp, steps, record, method)
        for j, p, raw, step in zip(straight, sp, raws, steps):
            try:
                out[slots[j]] = _result(p, raw, step, record).shot
            except DynamicsError as exc:
                if errors == "raise":
                    raise
                out[slots[j]] = exc
    bent = [j for j, f in enumerate(flex) if f]
    if bent:
        from .flexible import integrate as flex_integrate
        m = _check_segments(segments)
        fp = [probs[j] for j in bent]
        steps = np.array([_flex_dt(p, m, cfl, None, method) for p in fp])
        raws = flex_integrate(fp, steps, m, record, recontact)
        for j, p, raw, step in zip(bent, fp, raws, steps):
            try:
                out[slots[j]] = _flex_result(p, raw, step, record, m).shot
            except DynamicsError as exc:
                if errors == "raise":
                    raise
                out[slots[j]] = exc
    return out


# --- what it takes to match an efficiency -------------------------------------------------------

MATCH_KEYS = {
    "string_mass": ("[string] mass_gr", lambda bow, x: bow.replace(string=dict(mass=x))),
    "string_EA": ("[string] EA_lbf", lambda bow, x: bow.replace(string=dict(EA=x))),
    "centre_mass": ("[string] centre_mass_gr",
                    lambda bow, x: bow.replace(string=dict(centre_mass=x))),
    "brace": ("[bow] brace_in", lambda bow, x: bow.replace(brace=x)),
    "arrow_mass": ("[arrow] mass_gr", lambda bow, x: bow.replace(arrow=dict(mass=x))),
}


def match_efficiency(bow: Bow, efficiency: float, key: str, lo: float, hi: float,
                     n: int = DEFAULT_N, xtol: float | None = None,
                     string_model: str | None = None) -> float:
    """The value of one design parameter that makes the detailed model's efficiency equal to
    ``efficiency``, everything else as in ``bow`` (root of η(x) − target between ``lo`` and
    ``hi``, SI units).

    Parameters
    ----------
    key : {"string_mass", "string_EA", "centre_mass", "brace", "arrow_mass"}
        The parameter: string mass [kg], string axial stiffness [N], mass at the string centre
        [kg], brace height [m] or arrow mass [kg].
    lo, hi : float
        A bracket of the root (SI).
    string_model : {"flexible", "straight"}, optional
        As for :func:`shoot` (default: the bow file's, else :data:`DEFAULT_STRING_MODEL`).

    Raises
    ------
    ValueError
        Unknown key, or the target is not bracketed by ``lo`` and ``hi``.
    """
    from scipy.optimize import brentq
    if key not in MATCH_KEYS:
        raise ValueError(f"key: one of {', '.join(MATCH_KEYS)}, got {key!r}")
    name, make = MATCH_KEYS[key]

    def gap(x):
        b = make(bow, x)
        return shoot(b, b.arrow.mass, n=n, string_model=string_model).efficiency - efficiency

    g_lo, g_hi = gap(lo), gap(hi)
    if g_lo * g_hi > 0:
        raise ValueError(f"{name}: efficiency {efficiency:g} is not reached between the bounds "
                         f"(efficiency {g_lo + efficiency:.4f} ... {g_hi + efficiency:.4f})")
    return float(brentq(gap, lo, hi, xtol=xtol or 1e-6 * abs(hi - lo), rtol=1e-10))


# --- figures -----------------------------------------------------------------------------------

def _axes(ax):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    return ax


def plot_model(bow: Bow | None = None, n: int = 8, ax=None):
    """The detailed model drawn from code (in place of the paper's Fig. 4): each limb a chain of
    ``n`` rigid bars joined by torsion springs with the limb's mass lumped at the joints, the
    rigid handle, the straight string with its mass spread along it, and the arrow on the string
    centre, at full draw.  Returns the axes."""
    from ..bow import preset
    bow = preset("kl") if bow is None else bow
    ax = _axes(ax)
    curve = draw_curve(bow, n=n, points=2)
    chain = curve.chain
    pts = curve.nodes(-1)
    mass = chain.node_mass
    b = bow.draw
    for sign in (1.0, -1.0):
        p = pts.copy()
        p[:, 1] *= sign
        ax.plot([0, 0], [0, sign * chain.y0 / u.IN], color="0.3", lw=7, solid_capstyle="butt",
                zorder=1, label="rigid handle" if sign > 0 else None)
        ax.plot(p[:, 0] / u.IN, p[:, 1] / u.IN, color="tab:brown", lw=2, zorder=2,
                label="rigid bars" if sign > 0 else None)
        ax.scatter(p[:-1, 0] / u.IN, p[:-1, 1] / u.IN, s=70, facecolors="white",
                   edgecolors="black", zorder=3, label="torsion springs $k_j$" if sign > 0
                   else None)
        ax.scatter(p[1:, 0] / u.IN, p[1:, 1] / u.IN, s=120 * mass[1:] / mass[1:].max(),
                   color="tab:brown", zorder=4,
                   label="lumped masses $m_j$ (area ∝ mass)" if sign > 0 else None)
        tip = p[-1]
        ts = np.linspace(0.0, 1.0, 12)
        sx, sy = tip[0] + ts * (b - tip[0]), tip[1] * (1.0 - ts)
        ax.plot(sx / u.IN, sy / u.IN, color="tab:blue", lw=1, zorder=2,
                label="string, mass along it" if sign > 0 else None)
        ax.scatter(sx[1:-1] / u.IN, sy[1:-1] / u.IN, s=5, color="tab:blue", zorder=3)
    ax.plot([b / u.IN - 26.0, b / u.IN], [0, 0], color="tab:green", lw=2.5, zorder=5,
            label="arrow (point mass on the string centre)")
    ax.annotate("", xy=(b / u.IN - 28.0, 0), xytext=(b / u.IN - 25.5, 0),
                arrowprops=dict(arrowstyle="-|>", color="tab:green", lw=2.5))
    ax.set_aspect("equal")
    ax.set_xlabel("x [in] (toward the archer)")
    ax.set_ylabel("y [in] (along the limb line)")
    ax.set_xlim(-4, b / u.IN + 4)
    ax.legend(loc="upper left", fontsize=7, bbox_to_anchor=(1.02, 1.0))
    return ax


def plot_shapes(motion: Motion, count: int = 8, ax=None, full: bool = True):
    """Limb and string shapes at ``count`` instants from release to arrow exit (colour: time).
    ``full`` draws both halves of the bow.  Returns the axes."""
    import matplotlib.pyplot as plt
    ax = _axes(ax)
    idx = np.unique(np.linspace(0, len(motion.time) - 1, count).round().astype(int))
    cmap = plt.get_cmap("viridis")
    t_end = motion.time[-1]
    for i in idx:
        col = cmap(motion.time[i] / t_end)
        limb = motion.limb(i) / u.IN
        st = motion.string(i) / u.IN
        for sign in ((1.0, -1.0) if full else (1.0,)):
            ax.plot(limb[:, 0], sign * limb[:, 1], color=col, lw=1.5)
            ax.plot(st[:, 0], sign * st[:, 1], color=col, lw=0.8)
        ax.plot([st[1, 0]], [0], "o", color=col, ms=3)
    ax.plot([0, 0], [-motion.y0 / u.IN, motion.y0 / u.IN], color="0.3", lw=6,
            solid_capstyle="butt")
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1e3 * t_end))
    ax.figure.colorbar(sm, ax=ax, label="time after release [ms]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [in]")
    ax.set_ylabel("y [in]")
    return ax


def plot_energy(motion: Motion, ax=None):
    """Where the stored energy is from release to exit (stacked, fractions).  Returns the
    axes."""
    ax = _axes(ax)
    A = motion.shot.stored_energy
    keys = ("arrow", "string_kinetic", "limb_kinetic", "potential", "dissipated")
    ax.stackplot(1e3 * motion.time, *[motion.energy[k] / A for k in keys],
                 labels=[k.replace("_", " ") for k in keys])
    ax.set_xlabel("time after release [ms]")
    ax.set_ylabel("fraction of the stored energy")
    ax.set_xlim(0, 1e3 * motion.time[-1])
    ax.set_ylim(0, 1.0)
    ax.legend(loc="center left", fontsize=8)
    return ax
