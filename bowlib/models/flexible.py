"""The flexible string of the detailed model (``string_model="flexible"``).

The limb is the detailed model's Hencky bar chain in bar angles (:mod:`bowlib.models.detailed`);
here each half string is a chain of ``m`` segments between ``m + 1`` point masses: the limb tip
(node 0, which carries half a segment's mass), ``m − 1`` free nodes in the plane, and the string
centre (node m), which moves on the line of aim and carries half a segment's mass and half of
``[string] centre_mass_gr``.  The string's mass is spread evenly over the nodes (a segment's mass
split between its ends), so its shape is free: it sags, whips and carries transverse waves.

* **Segments carry tension only.**  A segment whose length is below its rest length is slack and
  carries nothing.  Inextensible segments (no ``[string] EA_lbf``) are constraints while taut,
  with the tension as their Lagrange multiplier; elastic ones carry ``EA·(l/l0 − 1)``.
* **Stiff strings do not shrink the time step.**  An elastic segment's tension is taken a little
  ahead in time, ``T = EA/l0 · (l − l0 + dt²·l̈/2)``, with ``l̈`` the segment's stretching
  acceleration of the same step (solved together with the tensions: one tridiagonal system per
  evaluation).  It is velocity Verlet on a spring softened to ``k/(1 + (omega·dt)²/2)`` in the
  string's axial modes: stable at any EA (the axial modes cannot exceed omega·dt = √2), not
  dissipative, and second order (the arrow-on-string mode, omega·dt ≲ 0.1, is softened by
  0.5 % of its (small) stretch at the default step; the error vanishes as dt²).
* **The arrow is its own body** on the line of aim, in unilateral contact with the string
  centre.  In contact it moves with the centre (its mass is the centre's) and the contact force
  is ``−m_arrow·ẍ`` ≥ 0; it separates when the force would turn to a pull (found by linear
  interpolation between steps, the state there by cubic Hermite interpolation) and then flies
  on at constant speed.  If the string centre catches it up, the two collide plastically
  (momentum is conserved; the kinetic energy lost is counted as dissipated) and move together
  again.  The exit is the last separation; the integration goes on until the arrow is
  ``FREE_GAP`` (a quarter of the brace height) ahead of the string centre, where the string can
  no longer reach it.  ``recontact=False`` takes the first separation as the exit instead (as
  other flexible-string simulators do).

Time stepping, hysteresis and Kelvin–Voigt damping are the detailed model's: velocity Verlet at
``dt = cfl/omega_max`` (now the largest of the limb's highest frequency and the string's highest
transverse frequency, estimated with ``TENSION_FACTOR`` times the largest static string
tension); the damping is implicit on the limb's bar angles (the string's constraints are put back
after it).  Positions and velocities of the taut inextensible segments are put back on their
constraints after each step (one Newton step in the mass metric).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import detailed as d

__all__ = ["DEFAULT_SEGMENTS", "FREE_GAP", "integrate"]

DEFAULT_SEGMENTS = 8     # segments per half string
FREE_GAP = 0.25          # the arrow is free once it is this fraction of the brace height ahead
TENSION_FACTOR = 3.0     # highest string tension in the shot / the largest static one (dt)
SLACK_TOL = 1e-6         # relative shortening below which an inextensible segment counts as slack


def string_omega(p: "d._Problem", m: int) -> float:
    """The string's highest transverse frequency estimate [rad/s]: a chain of masses
    ``mu = m_half/m`` and segments ``l = l0/m`` under ``TENSION_FACTOR`` times the largest
    static tension, ``2·sqrt(T/(mu·l))``."""
    if p.mh <= 0:
        return 0.0
    T = TENSION_FACTOR * float(np.max(p.curve.tension))
    mu = p.mh / m
    return 2.0 * math.sqrt(T / (mu * (p.l0 / m)))


def limb_omega(p: "d._Problem", m: int) -> float:
    """Highest natural frequency [rad/s] of the limb chain at full draw, with half a string
    segment's mass at the tip."""
    from scipy.linalg import eigh
    n = p.n
    mt = p.node_m.copy()
    mt[-1] += 0.5 * p.mh / m
    S = np.cumsum(mt[::-1])[::-1]
    idx = np.arange(n)
    th = p.q0[:n]
    M = p.h ** 2 * S[np.maximum.outer(idx, idx)] * np.cos(th[:, None] - th[None, :])
    w2 = eigh(d._hessian(p.kb), M, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0]
    return math.sqrt(max(w2, 0.0))


class _FBatch(d._Batch):
    """The detailed model's batch with the string's parameters added (leading axis: the shot)."""

    def __init__(self, probs: Sequence["d._Problem"], m: int):
        super().__init__(probs)
        self.m = m
        n = self.n
        col = lambda name: np.array([getattr(p, name) for p in probs], dtype=float)
        mh = col("mh")
        self.mu = mh / m                                  # interior node mass [kg]
        # the limb with half a segment's mass at the tip (the tip node of the string)
        idx = np.arange(n)
        h2S = []
        for p, mu in zip(probs, self.mu):
            mt = p.node_m.copy()
            mt[-1] += 0.5 * mu
            S = np.cumsum(mt[::-1])[::-1]
            h2S.append(p.h ** 2 * S[np.maximum.outer(idx, idx)])
        self.h2S = np.stack(h2S)
        self.Mc0 = 0.5 * self.mu + col("m_centre")        # centre node without the arrow
        self.ma = 0.5 * self.m_arrow                      # half the arrow
        self.ls0 = col("l0") / m                          # segment rest length
        self.k_seg = np.where(self.inext, 1.0, self.EA_fin / self.ls0)   # segment stiffness
        self.contact = np.ones(len(probs), dtype=bool)
        self.active = np.ones((len(probs), m), dtype=bool)
        self.brace = np.array([p.bow.brace for p in probs])

    def _derived(self) -> None:
        super()._derived()


def _limb_kin(b: _FBatch, th: np.ndarray):
    """Sines, cosines, tip position and the Jacobian rows of the tip (2, n per shot)."""
    s, c = np.sin(th), np.cos(th)
    hs, hc = b.hcol * s, b.hcol * c
    tip = np.stack([hs.sum(axis=1), b.y0 + hc.sum(axis=1)], axis=1)
    return s, c, hs, hc, tip


def _nodes(b: _FBatch, tip: np.ndarray, P: np.ndarray, xc: np.ndarray) -> np.ndarray:
    """All string nodes (B, m + 1, 2): tip, interior, centre."""
    B = tip.shape[0]
    X = np.empty((B, b.m + 1, 2))
    X[:, 0] = tip
    X[:, 1:-1] = P
    X[:, -1, 0] = xc
    X[:, -1, 1] = 0.0
    return X


def _solve_limb(A: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Solve M x = R for stacked (B, n, n) and (B, n, k)."""
    if A.shape[0] == 1:
        _, _, x, info = d._dgesv(A[0], R[0])
        if info != 0:
            return np.full_like(R, np.nan)
        return x[None]
    return np.linalg.solve(A, R)


def _tri_matrix(b: _FBatch, e: np.ndarray, Wt: np.ndarray, Mc: np.ndarray) -> np.ndarray:
    """The segments' mobility matrix A (B, m, m): l̈ = A·T + (terms without tension)."""
    m = b.m
    B = e.shape[0]
    A = np.zeros((B, m, m))
    inv_mu = 1.0 / b.mu
    diag = np.empty((B, m))
    # node i (end of segment i), node i − 1 (start)
    diag[:, :] = -inv_mu[:, None]
    diag[:, -1] = -(e[:, -1, 0] ** 2) / Mc
    e1 = e[:, 0]
    tipmob = np.einsum("bi,bij,bj->b", e1, Wt, e1)
    if m > 1:
        diag[:, 0] -= tipmob
        diag[:, 1:] -= inv_mu[:, None]
        off = (e[:, :-1] * e[:, 1:]).sum(axis=2) * inv_mu[:, None]
        ii = np.arange(m - 1)
        A[:, ii, ii + 1] = off
        A[:, ii + 1, ii] = off
    else:
        diag[:, 0] -= tipmob
    ii = np.arange(m)
    A[:, ii, ii] = diag
    return A


def _tsolve(A: np.ndarray, r: np.ndarray) -> np.ndarray:
    if A.shape[0] == 1:
        _, _, x, info = d._dgesv(A[0], r[0])
        if info != 0:
            return np.full_like(r, np.nan)
        return x[None]
    return np.linalg.solve(A, r[:, :, None])[:, :, 0]


@dataclass
class _Eval:
    """One evaluation of the accelerations (and what the projections reuse)."""

    a_th: np.ndarray
    a_P: np.ndarray
    a_c: np.ndarray
    T: np.ndarray          # segment tensions (B, m)
    power: np.ndarray      # friction power of the half bow
    ML: np.ndarray         # limb mass matrix (B, n, n)
    MJ: np.ndarray         # M_L^-1 J^T (B, n, 2)
    A: np.ndarray          # the segments' mobility matrix
    e: np.ndarray          # unit vectors of the segments (B, m, 2)
    Mc: np.ndarray         # centre mass (with the arrow while in contact)


def _rhs(b: _FBatch, th, P, xc, w, VP, vc, dt, fix_active: bool = False) -> _Eval:
    """Accelerations, tensions and friction power at a state."""
    n, m = b.n, b.m
    B = th.shape[0]
    s, c, hs, hc, tip = _limb_kin(b, th)
    # limb mass matrix and its centripetal terms
    dth = th[:, :, None] - th[:, None, :]
    ML = b.h2S * np.cos(dth)
    SS = b.h2S * np.sin(dth)
    w2 = w * w
    mom, power = d._moments(b, th, w)
    mom[:, :-1] -= mom[:, 1:]
    f_th = -mom - (SS @ w2[:, :, None])[:, :, 0]
    R = np.empty((B, n, 3))
    R[:, :, 0] = f_th
    R[:, :, 1] = hc                 # J^T: d(tip x)/d theta = h cos, d(tip y)/d theta = −h sin
    R[:, :, 2] = -hs
    X = _solve_limb(ML, R)
    a0 = X[:, :, 0]
    MJ = X[:, :, 1:]
    Jt = np.stack([hc, -hs], axis=1)                  # (B, 2, n)
    Wt = Jt @ MJ                                      # tip mobility (B, 2, 2)
    ctip = np.stack([-(hs * w2).sum(axis=1), -(hc * w2).sum(axis=1)], axis=1)
    a_tip_free = (Jt @ a0[:, :, None])[:, :, 0] + ctip
    # segments
    Xn = _nodes(b, tip, P, xc)
    vtip = np.stack([(hc * w).sum(axis=1), -(hs * w).sum(axis=1)], axis=1)
    V = np.empty_like(Xn)
    V[:, 0] = vtip
    V[:, 1:-1] = VP
    V[:, -1, 0] = vc
    V[:, -1, 1] = 0.0
    sv = np.diff(Xn, axis=1)
    sd = np.diff(V, axis=1)
    l = np.sqrt((sv * sv).sum(axis=2))
    e = sv / l[:, :, None]
    ldot = (e * sd).sum(axis=2)
    kappa = ((sd * sd).sum(axis=2) - ldot * ldot) / l
    Mc = b.Mc0 + np.where(b.contact, b.ma, 0.0)
    A = _tri_matrix(b, e, Wt, Mc)
    bvec = kappa.copy()
    bvec[:, 0] -= (e[:, 0] * a_tip_free).sum(axis=1)
    g = l - b.ls0[:, None]
    rho = 2.0 / (dt * dt)
    elastic = ~b.inext
    # rows: inextensible  A T = −b ;  elastic  (A − rho/k) T = −b − rho g
    comp = np.where(elastic, rho / b.k_seg, 0.0)
    rhs_el = np.where(elastic[:, None], -bvec - rho[:, None] * g, -bvec)
    active = b.active
    if not fix_active:
        # candidates: elastic segments predicted taut; inextensible ones at full length
        tr_free = np.where(elastic[:, None], g + bvec / rho[:, None], g + 1.0)
        active = np.where(elastic[:, None], tr_free > 0, g > -SLACK_TOL * b.ls0[:, None])
        active |= b.active & (g > -SLACK_TOL * b.ls0[:, None])
    for _ in range(4):
        M = A.copy()
        ii = np.arange(m)
        M[:, ii, ii] -= comp[:, None]
        off = ~active
        if off.any():
            M = np.where(off[:, :, None] | off[:, None, :], 0.0, M)
            M[:, ii, ii] = np.where(off, 1.0, M[:, ii, ii])
        r = np.where(active, rhs_el, 0.0)
        T = _tsolve(M, r)
        neg = active & (T < 0)
        if not neg.any():
            break
        active = active & ~neg
    b.active = active
    T = np.where(active, T, 0.0)
    # accelerations
    a_th = a0 + MJ[:, :, 0] * (T[:, 0] * e[:, 0, 0])[:, None] + \
        MJ[:, :, 1] * (T[:, 0] * e[:, 0, 1])[:, None]
    Fn = np.zeros_like(Xn)
    Ts = T[:, :, None] * e
    Fn[:, :-1] += Ts
    Fn[:, 1:] -= Ts
    a_P = Fn[:, 1:-1] / b.mu[:, None, None]
    a_c = Fn[:, -1, 0] / Mc
    return _Eval(a_th, a_P, a_c, T, power, ML, MJ, A, e, Mc)


def _impulse_apply(b, ev: _Eval, Q: np.ndarray):
    """Changes of (theta, P, xc) from tension impulses Q (B, m) along the segments."""
    e = ev.e
    d_th = ev.MJ[:, :, 0] * (Q[:, 0] * e[:, 0, 0])[:, None] + \
        ev.MJ[:, :, 1] * (Q[:, 0] * e[:, 0, 1])[:, None]
    Fn = np.zeros((Q.shape[0], b.m + 1, 2))
    Qs = Q[:, :, None] * e
    Fn[:, :-1] += Qs
    Fn[:, 1:] -= Qs
    return d_th, Fn[:, 1:-1] / b.mu[:, None, None], Fn[:, -1, 0] / ev.Mc


def _project(b: _FBatch, ev: _Eval, err: np.ndarray, rows: np.ndarray):
    """Impulses Q that cancel ``err`` (B, m) on ``rows`` (linearised with the mobility A)."""
    m = b.m
    ii = np.arange(m)
    M = np.where(rows[:, :, None] & rows[:, None, :], ev.A, 0.0)
    M[:, ii, ii] = np.where(rows, ev.A[:, ii, ii], 1.0)
    Q = _tsolve(M, np.where(rows, -err, 0.0))
    return np.where(rows, Q, 0.0)


def _seg_state(b, th, P, xc, w=None, VP=None, vc=None):
    s, c, hs, hc, tip = _limb_kin(b, th)
    Xn = _nodes(b, tip, P, xc)
    sv = np.diff(Xn, axis=1)
    l = np.sqrt((sv * sv).sum(axis=2))
    if w is None:
        return l, None
    vtip = np.stack([(hc * w).sum(axis=1), -(hs * w).sum(axis=1)], axis=1)
    V = np.empty_like(Xn)
    V[:, 0] = vtip
    V[:, 1:-1] = VP
    V[:, -1, 0] = vc
    V[:, -1, 1] = 0.0
    ldot = (sv * np.diff(V, axis=1)).sum(axis=2) / l
    return l, ldot


def _project_positions(b, ev, th, P, xc):
    if b.no_inext:
        return th, P, xc
    l, _ = _seg_state(b, th, P, xc)
    g = l - b.ls0[:, None]
    rows = b.inext[:, None] & ((g > 0) | (b.active & (g > -SLACK_TOL * b.ls0[:, None])))
    if not rows.any():
        return th, P, xc
    Q = _project(b, ev, g, rows)
    dth, dP, dxc = _impulse_apply(b, ev, Q)
    return th + dth, P + dP, xc + dxc


def _project_velocities(b, ev, th, P, xc, w, VP, vc):
    if b.no_inext:
        return w, VP, vc
    l, ldot = _seg_state(b, th, P, xc, w, VP, vc)
    g = l - b.ls0[:, None]
    rows = b.inext[:, None] & (g > -SLACK_TOL * b.ls0[:, None]) & (b.active | (ldot > 0))
    if not rows.any():
        return w, VP, vc
    Q = _project(b, ev, ldot, rows)
    dth, dP, dxc = _impulse_apply(b, ev, Q)
    return w + dth, VP + dP, vc + dxc


def _energies(b: _FBatch, th, P, xc, w, VP, vc, xa, va) -> dict:
    """Energies of the whole bow [J] (arrays over the batch)."""
    s, c, hs, hc, tip = _limb_kin(b, th)
    vx = np.cumsum(hc * w, axis=1)
    vy = -np.cumsum(hs * w, axis=1)
    limb = 0.5 * np.sum(b.node_m * (vx * vx + vy * vy), axis=1)
    vt2 = vx[:, -1] ** 2 + vy[:, -1] ** 2
    string = 0.5 * b.mu * (0.5 * vt2 + (VP * VP).sum(axis=(1, 2))) + 0.5 * b.Mc0 * vc * vc
    arrow = 0.5 * b.ma * va * va
    dd = d._bend(th, b.phi0)
    U = 0.5 * np.sum(b.kb * dd * dd, axis=1)
    l, _ = _seg_state(b, th, P, xc)
    strain = np.where(b.inext[:, None], 0.0, np.maximum(l / b.ls0[:, None] - 1.0, 0.0))
    S = 0.5 * (b.EA_fin[:, None] * strain * strain * b.ls0[:, None]).sum(axis=1)
    return {"arrow": 2 * arrow, "string_kinetic": 2 * string, "limb_kinetic": 2 * limb,
            "potential": 2 * (U + S - b.potential_brace)}


@dataclass
class FlexRaw:
    """Result of integrating one shot (internal)."""

    t: list | None = None          # histories (lists of arrays, one per recorded step)
    state: list | None = None
    exit: dict | None = None
    error: tuple | None = None
    separations: int = 0
    recontacts: int = 0
    impact_loss: float = 0.0


def _initial(b: _FBatch, probs):
    n, m = b.n, b.m
    th = np.stack([p.q0[:n] for p in probs])
    xc = np.array([p.q0[n] for p in probs])
    _, _, _, _, tip = _limb_kin(b, th)
    frac = np.arange(1, m) / m
    cen = np.stack([xc, np.zeros_like(xc)], axis=1)
    P = tip[:, None, :] + frac[None, :, None] * (cen - tip)[:, None, :]
    return th, P, xc


def integrate(probs: Sequence["d._Problem"], dts: np.ndarray, m: int, record: bool,
              recontact: bool = True) -> list[FlexRaw]:
    """Integrate a batch of shots (same n and m) from release until the arrow is free."""
    b = _FBatch(probs, m)
    n = b.n
    B0 = len(probs)
    alive = np.arange(B0)
    raws = [FlexRaw() for _ in range(B0)]
    th, P, xc = _initial(b, probs)
    w = np.zeros_like(th)
    VP = np.zeros_like(P)
    vc = np.zeros(B0)
    xa = xc.copy()
    va = np.zeros(B0)
    D = np.zeros(B0)
    dt = np.asarray(dts, dtype=float).copy()
    t = np.zeros(B0)
    t_max = np.array([d.LATE * p.t_scale for p in probs])
    max_steps = max(d.MAX_STEPS, int(np.max(t_max / dt)) + 2)
    ev = _rhs(b, th, P, xc, w, VP, vc, dt)
    a_th, a_P, a_c, p = ev.a_th, ev.a_P, ev.a_c, ev.power
    sep = np.zeros(B0, dtype=bool)          # separated at least once and now free-flying
    exit_info: list = [None] * B0
    impact = np.zeros(B0)
    n_sep = np.zeros(B0, dtype=int)
    n_rec = np.zeros(B0, dtype=int)

    hist = []

    def rec(rows, tt, th_, P_, xc_, w_, VP_, vc_, xa_, va_, T_, D_, F_):
        hist.append((alive[rows], tt, th_, P_, xc_, w_, VP_, vc_, xa_, va_, T_, D_, F_))

    if record:
        rec(np.arange(B0), t, th, P, xc, w, VP, vc, xa, va, ev.T, D,
            np.where(b.contact, -b.ma * a_c, 0.0) * 2)
    for _ in range(max_steps):
        c = dt[:, None]
        c3 = dt[:, None, None]
        thn = th + c * w + (0.5 * c * c) * a_th
        Pn = P + c3 * VP + (0.5 * c3 * c3) * a_P
        xcn = xc + dt * vc + 0.5 * dt * dt * a_c
        thn, Pn, xcn = _project_positions(b, ev, thn, Pn, xcn)
        evn = _rhs(b, thn, Pn, xcn, w + c * a_th, VP + c3 * a_P, vc + dt * a_c, dt)
        wn = w + (0.5 * c) * (a_th + evn.a_th)
        VPn = VP + (0.5 * c3) * (a_P + evn.a_P)
        vcn = vc + 0.5 * dt * (a_c + evn.a_c)
        Dn = D + dt * (p + evn.power)
        a_thn, a_Pn, a_cn = evn.a_th, evn.a_P, evn.a_c
        if b.damped:
            # (M_L + dt·Dm) w_new = M_L w  (limb only; the string's constraints follow)
            Ml = evn.ML
            rhs = (Ml @ wn[:, :, None])[:, :, 0]
            wd = _solve_limb(Ml + dt[:, None, None] * b.Dm[:, :n, :n], rhs[:, :, None])[:, :, 0]
            on = (b.beta > 0)[:, None]
            wd = np.where(on, wd, wn)
            Dn = Dn + 2.0 * dt * (wd * (b.Dm[:, :n, :n] @ wd[:, :, None])[:, :, 0]).sum(axis=1)
            a_thn = a_thn + (wd - wn) / c
            wn = wd
        wn, VPn, vcn = _project_velocities(b, evn, thn, Pn, xcn, wn, VPn, vcn)
        b.turn_friction(thn)
        tn = t + dt
        # the arrow: in contact it is the centre; free, it flies on
        xan = np.where(b.contact, xcn, xa + dt * va)
        van = np.where(b.contact, vcn, va)
        # separation: the contact force -m a_c turns negative
        part = b.contact & (a_cn >= 0.0)
        for j in np.nonzero(part)[0]:
            f0, f1 = -a_c[j], -a_cn[j]
            rr = min(max(f0 / (f0 - f1), 0.0), 1.0) if f0 > f1 else 1.0
            te = t[j] + rr * dt[j]
            xe = d._hermite(xc[j], xcn[j], vc[j], vcn[j], dt[j], rr)
            ve = d._hermite(vc[j], vcn[j], a_c[j], a_cn[j], dt[j], rr)
            qe = d._hermite(th[j], thn[j], w[j], wn[j], dt[j], rr)
            we = d._hermite(w[j], wn[j], a_th[j], a_thn[j], dt[j], rr)
            Pe = d._hermite(P[j], Pn[j], VP[j], VPn[j], dt[j], rr)
            VPe = d._hermite(VP[j], VPn[j], a_P[j], a_Pn[j], dt[j], rr)
            exit_info[alive[j]] = dict(t=float(te), th=qe, P=Pe, xc=float(xe), w=we, VP=VPe,
                                       vc=float(ve), T=ev.T[j] + rr * (evn.T[j] - ev.T[j]),
                                       D=float(D[j] + rr * (Dn[j] - D[j])),
                                       impact=float(impact[j]), step_t=float(tn[j]))
            # the arrow flies on from there; the centre keeps the momentum balance
            xan[j] = xe + (tn[j] - te) * ve
            van[j] = ve
            vcn[j] = vcn[j] + b.ma[j] * (vcn[j] - ve) / b.Mc0[j]
            n_sep[alive[j]] += 1
        if part.any():
            b.contact = b.contact & ~part
            sep = sep | part
        # re-contact: the centre catches the arrow up (plastic impact)
        hit = ~b.contact & (xcn <= xan) & (vcn < van)
        if hit.any() and recontact:
            e0 = _energies(b, thn, Pn, xcn, wn, VPn, vcn, xan, van)
            vm = (b.Mc0 * vcn + b.ma * van) / (b.Mc0 + b.ma)
            vcn = np.where(hit, vm, vcn)
            xcn = np.where(hit, xan, xcn)
            b.contact = b.contact | hit
        if part.any() or (hit.any() and recontact):
            evn = _rhs(b, thn, Pn, xcn, wn, VPn, vcn, dt, fix_active=True)
            wn, VPn, vcn = _project_velocities(b, evn, thn, Pn, xcn, wn, VPn, vcn)
            evn = _rhs(b, thn, Pn, xcn, wn, VPn, vcn, dt, fix_active=True)
            a_thn, a_Pn, a_cn = evn.a_th, evn.a_P, evn.a_c
            xan = np.where(b.contact, xcn, xan)
            van = np.where(b.contact, vcn, van)
        if hit.any() and recontact:
            e1 = _energies(b, thn, Pn, xcn, wn, VPn, vcn, xan, van)
            loss = sum(e0[k] - e1[k] for k in e0)
            impact = impact + np.where(hit, loss, 0.0)
            Dn = Dn + np.where(hit, loss, 0.0)     # whole-bow energies already
            for j in np.nonzero(hit)[0]:
                n_rec[alive[j]] += 1
        bad = ~np.isfinite(thn.sum(axis=1) + Pn.sum(axis=(1, 2)) + vcn + evn.T.sum(axis=1))
        wild = ((np.abs(thn - b.theta_full).max(axis=1) > 0.5 * math.pi)
                | (np.abs(d._bend(thn, b.phi0) - b.d_full).max(axis=1) > 0.5 * math.pi))
        if recontact:
            free = ~b.contact & (xcn - xan > FREE_GAP * b.brace)
        else:
            free = sep.copy()
        late = tn > t_max
        done = free | bad | wild | late
        if record and not done.all():
            keep = np.nonzero(~done)[0]
            rec(keep, tn[keep], thn[keep], Pn[keep], xcn[keep], wn[keep], VPn[keep], vcn[keep],
                xan[keep], van[keep], evn.T[keep], Dn[keep],
                (np.where(b.contact, -b.ma * a_cn, 0.0) * 2)[keep])
        for j in np.nonzero(done)[0]:
            r = raws[alive[j]]
            r.separations = int(n_sep[alive[j]])
            r.recontacts = int(n_rec[alive[j]])
            r.impact_loss = float(impact[j])
            if bad[j] or wild[j]:
                r.error = ("nan" if bad[j] else "snap", float(tn[j]))
            elif not free[j]:
                r.error = ("late", float(tn[j]))
            else:
                r.exit = exit_info[alive[j]]
                r.exit["free_t"] = float(tn[j])
                r.exit["va"] = float(van[j])
        state = (thn, Pn, xcn, wn, VPn, vcn, xan, van, a_thn, a_Pn, a_cn, evn, evn.power, Dn,
                 dt, tn, t_max, impact, sep)
        if done.any():
            keep = ~done
            b.take(keep)
            b.contact = b.contact  # already filtered by take (leading axis)
            alive = alive[keep]
            (th, P, xc, w, VP, vc, xa, va, a_th, a_P, a_c) = (x[keep] for x in state[:11])
            ev = _take_eval(evn, keep)
            p, D, dt, t, t_max, impact, sep = (x[keep] for x in state[12:])
            if len(alive) == 0:
                break
        else:
            (th, P, xc, w, VP, vc, xa, va, a_th, a_P, a_c, ev, p, D, dt, t, t_max, impact,
             sep) = state
    else:
        for i in alive:
            raws[i].error = ("steps", float(t[0]))
    if record:
        rows = np.concatenate([hh[0] for hh in hist])
        order = np.argsort(rows, kind="stable")
        rows = rows[order]
        cols = [np.concatenate([hh[k] for hh in hist])[order] for k in range(1, 13)]
        bounds = np.searchsorted(rows, np.arange(B0 + 1))
        for i, r in enumerate(raws):
            sl = slice(bounds[i], bounds[i + 1])
            r.t = cols[0][sl]
            r.state = [col[sl] for col in cols[1:]]
    return raws


def _take_eval(ev: _Eval, keep: np.ndarray) -> _Eval:
    return _Eval(*(x[keep] for x in (ev.a_th, ev.a_P, ev.a_c, ev.T, ev.power, ev.ML, ev.MJ,
                                     ev.A, ev.e, ev.Mc)))
