"""The flexible string of the detailed model (``string_model="flexible"``).

The limb is the detailed model's Hencky bar chain in bar angles (:mod:`bowlib.models.detailed`);
here each half string is a chain of ``m`` segments between ``m + 1`` point masses: node 0, where
the string is tied (the limb tip, or ``[limb] string_offset_in`` off it perpendicular to the last
bar, as in the straight model and :mod:`bowlib.statics`; its half segment's mass is carried by the
tip, as the straight model carries the string's), ``m − 1`` free nodes in the plane, and the string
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
  no longer reach it, or has been apart from it for ``FREE_TIME`` (half) the time it took to
  leave (a slack string coasting along behind it), or the bow, left to itself, goes wild.  ``recontact=False`` takes the first separation as the exit instead (as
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

from scipy.linalg.lapack import dgtsv as _dgtsv

from . import detailed as d

__all__ = ["DEFAULT_SEGMENTS", "FREE_GAP", "integrate"]

DEFAULT_SEGMENTS = 8     # segments per half string
FREE_GAP = 0.25          # the arrow is free once it is this fraction of the brace height ahead
FREE_TIME = 0.5          # ... or once it has been apart for this fraction of the time to its
                         # separation (a slack string coasting along with it)
TENSION_FACTOR = 3.0     # highest string tension in the shot / the largest static one (dt)
INEXT_EA_FACTOR = 1e7    # an inextensible string: EA = this times the brace tension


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
        # an inextensible string is a stiff elastic one here (INEXT_EA_FACTOR times the brace
        # tension), with the rest length that gives the static full-draw length exactly
        T_brace = np.array([p.curve.brace_tension for p in probs])
        T_full = np.array([p.curve.tension[-1] for p in probs])
        EA_in = INEXT_EA_FACTOR * T_brace
        self.stiffened = self.inext.copy()
        self.EA_fin = np.where(self.inext, EA_in, self.EA_fin)
        self.ls0 = col("l0") / m / np.where(self.inext, 1.0 + T_full / EA_in, 1.0)
        self.potential_brace = self.potential_brace + np.where(
            self.inext, 0.5 * T_brace ** 2 * col("l0") / EA_in, 0.0)
        self.inext = np.zeros(len(probs), dtype=bool)
        self.no_inext, self.all_inext = True, False
        self.k_seg = self.EA_fin / self.ls0               # segment stiffness [N/m]
        self.contact = np.ones(len(probs), dtype=bool)
        self.active = np.ones((len(probs), m), dtype=bool)
        self.brace = np.array([p.bow.brace for p in probs])


def _derived_flex(b: "_FBatch") -> None:
    b.inv_mu = 1.0 / b.mu
    b.comp = np.where(b.inext, 0.0, 1.0 / b.k_seg)      # compliance of a segment [m/N]
    b.any_inext = bool(np.any(b.inext))
    b.any_offset = bool(np.any(b.e != 0.0))


_FBatch._derived_flex = _derived_flex


def _limb_kin(b: _FBatch, th: np.ndarray):
    """Sines, cosines (times h) and the string's end (node 0): the tip, moved ``e``
    (``[limb] string_offset_in``) perpendicular to the last bar toward the belly, as in the
    straight model and :mod:`bowlib.statics`."""
    s, c = np.sin(th), np.cos(th)
    hs, hc = b.hcol * s, b.hcol * c
    e = b.e
    return (s, c, hs, hc, hs.sum(axis=-1) + e * c[..., -1],
            b.y0 + hc.sum(axis=-1) - e * s[..., -1])


def _nodes(b: _FBatch, tipx, tipy, Z: np.ndarray) -> np.ndarray:
    """All string nodes (..., m + 1, 2): the tip, then ``Z`` (interior nodes and the centre)."""
    X = np.empty(Z.shape[:-2] + (b.m + 1, 2))
    X[..., 0, 0] = tipx
    X[..., 0, 1] = tipy
    X[..., 1:, :] = Z
    return X


def _solve_limb(A: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Solve M x = R for stacked (B, n, n) and (B, n, k)."""
    if A.shape[0] == 1:
        _, _, x, info = d._dgesv(A[0], R[0])
        if info != 0:
            return np.full_like(R, np.nan)
        return x[None]
    return np.linalg.solve(A, R)


def _tri_solve(dg: np.ndarray, off: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Solve the symmetric tridiagonal systems (diagonal ``dg`` (B, m), off-diagonal ``off``
    (B, m − 1)) for ``r`` (B, m)."""
    B, m = dg.shape
    if B == 1:
        if m == 1:
            return r / dg
        _, _, _, x, info = _dgtsv(off[0], dg[0], off[0], r[0])
        return x[None] if info == 0 else np.full_like(r, np.nan)
    # Thomas algorithm, vectorised over the batch
    cp = np.empty((B, m))
    dp = np.empty((B, m))
    cp[:, 0] = (off[:, 0] / dg[:, 0]) if m > 1 else 0.0
    dp[:, 0] = r[:, 0] / dg[:, 0]
    for i in range(1, m):
        den = dg[:, i] - off[:, i - 1] * cp[:, i - 1]
        if i < m - 1:
            cp[:, i] = off[:, i] / den
        dp[:, i] = (r[:, i] - off[:, i - 1] * dp[:, i - 1]) / den
    x = np.empty((B, m))
    x[:, -1] = dp[:, -1]
    for i in range(m - 2, -1, -1):
        x[:, i] = dp[:, i] - cp[:, i] * x[:, i + 1]
    return x


@dataclass
class _Eval:
    """One evaluation: accelerations, tensions, friction power, and the segments' state."""

    a_th: np.ndarray       # bar angles (B, n)
    a_Z: np.ndarray        # string nodes 1..m (B, m, 2) (centre: y = 0)
    T: np.ndarray          # segment tensions (B, m) [N]
    power: np.ndarray      # friction power of the half bow [W]
    ML: np.ndarray         # limb mass matrix (B, n, n)
    K: np.ndarray = None   # cos θ, sin θ (B, 2, n)
    e: np.ndarray = None   # unit vectors of the segments (B, m, 2)
    Mc: np.ndarray = None  # mass of the centre node (with the arrow while in contact)


def _mobility(b: _FBatch, e, W00, W01, W11, Mc):
    """Diagonal and off-diagonal of the segments' mobility matrix A: the stretching
    accelerations of the segments caused by unit tensions (l̈ = A·T + ...)."""
    B, m = e.shape[:2]
    e1x, e1y = e[:, 0, 0], e[:, 0, 1]
    dg = np.empty((B, m))
    dg[:, :] = -2.0 * b.inv_mu[:, None]
    dg[:, 0] = -b.inv_mu - (e1x * e1x * W00 + 2.0 * e1x * e1y * W01 + e1y * e1y * W11)
    ecx = e[:, -1, 0]
    if m > 1:
        dg[:, -1] = -b.inv_mu - ecx * ecx / Mc
    else:
        dg[:, 0] += b.inv_mu - ecx * ecx / Mc
    off = (e[:, :-1] * e[:, 1:]).sum(axis=2) * b.inv_mu[:, None]
    return dg, off


def _tension_forces(b: _FBatch, T, e, Mc, MJx, MJy):
    """Accelerations (or velocity changes) of the bar angles and the nodes from segment
    tensions (or impulses) T."""
    Ts = T[:, :, None] * e
    F = -Ts
    F[:, :-1] += Ts[:, 1:]
    a_Z = F * b.inv_mu[:, None, None]
    a_Z[:, -1, 0] = F[:, -1, 0] / Mc
    a_Z[:, -1, 1] = 0.0
    a_th = MJx * (T[:, 0] * e[:, 0, 0])[:, None] + MJy * (T[:, 0] * e[:, 0, 1])[:, None]
    return a_th, a_Z


def _damp(b: _FBatch, ev: "_Eval", w, VZ, dt, rho):
    """The Kelvin–Voigt damping over one step, backward Euler, with the string: solve
    ``(M_L + dt·Dm)·δw = −dt·Dm·w + J^T(tip impulse)`` together with the segments' impulses
    (as stiff as their tensions are in a step).  Returns the new velocities and the kinetic
    energy removed (whole bow)."""
    n = b.n
    B = w.shape[0]
    Dm = b.Dm[:, :n, :n]
    h1 = b.h
    R = np.empty((B, n, 3))
    R[:, :, 0] = -dt[:, None] * (Dm @ w[:, :, None])[:, :, 0]
    R[:, :, 1] = h1[:, None] * ev.K[:, 0]
    R[:, :, 2] = -h1[:, None] * ev.K[:, 1]
    eo = b.e
    cn, sn = ev.K[:, 0, -1], ev.K[:, 1, -1]
    if b.any_offset:
        R[:, -1, 1] -= eo * sn
        R[:, -1, 2] -= eo * cn
    X = _solve_limb(ev.ML + dt[:, None, None] * Dm, R)
    KX = ev.K @ X
    W00, W01, W11 = h1 * KX[:, 0, 1], h1 * KX[:, 0, 2], -h1 * KX[:, 1, 2]
    tx, ty = h1 * KX[:, 0, 0], -h1 * KX[:, 1, 0]          # node 0's velocity change
    if b.any_offset:
        Xl = X[:, -1]
        W00 = W00 - eo * sn * Xl[:, 1]
        W01 = W01 - eo * sn * Xl[:, 2]
        W11 = W11 - eo * cn * Xl[:, 2]
        tx = tx - eo * sn * Xl[:, 0]
        ty = ty - eo * cn * Xl[:, 0]
    e = ev.e
    dg, off = _mobility(b, e, W00, W01, W11, ev.Mc)
    r = np.zeros((B, b.m))
    r[:, 0] = e[:, 0, 0] * tx + e[:, 0, 1] * ty
    on = b.active.astype(float)
    dgc = np.where(b.active, dg - rho[:, None] * b.comp[:, None], 1.0)
    L = _tri_solve(dgc, off * on[:, :-1] * on[:, 1:], r * on) * on
    d_th, d_Z = _tension_forces(b, L, e, ev.Mc, X[:, :, 1], X[:, :, 2])
    d_th += X[:, :, 0]
    keep = (b.beta <= 0)
    if keep.any():
        d_th[keep] = 0.0
        d_Z[keep] = 0.0
    wn, VZn = w + d_th, VZ + d_Z
    ke = lambda w_, V_: 0.5 * ((w_ * (ev.ML @ w_[:, :, None])[:, :, 0]).sum(axis=1)
                              + b.mu * (V_[:, :-1] ** 2).sum(axis=(1, 2))
                              + ev.Mc * V_[:, -1, 0] ** 2)
    return wn, VZn, 2.0 * (ke(w, VZ) - ke(wn, VZn))


def _rhs(b: _FBatch, th, Z, w, VZ, rho) -> _Eval:
    """Accelerations and tensions at a state (velocity-dependent terms from ``w``, ``VZ``).

    Each taut segment i obeys ``l̈_i = (T_i·c_i − g_i)·rho`` (c_i its compliance, g_i its
    stretch, rho = 2/dt²; inextensible: c_i = 0, with ``− l̇_i/dt`` against drift), with
    ``l̈ = A·T + bvec`` from the equations of motion: a tridiagonal system in T."""
    n, m = b.n, b.m
    B = th.shape[0]
    Pm = np.empty((B, 2 * n, 2))
    c = np.cos(th)
    s = np.sin(th)
    Pm[:, :n, 0] = c
    Pm[:, :n, 1] = s
    Pm[:, n:, 0] = s
    Pm[:, n:, 1] = -c
    K = Pm[:, :n].transpose(0, 2, 1)                # rows cos θ, sin θ
    Zc = Pm @ K                                     # cos(θj − θk), then sin(θj − θk)
    ML = b.h2S * Zc[:, :n]
    Y = np.empty((B, n, 3))
    Y[:, :, 0] = w
    Y[:, :, 1] = w * w
    Y[:, :, 2] = 1.0
    KY = K @ Y                                      # Σ cos θ·(w, w², 1), Σ sin θ·(...)
    mom, power = d._moments(b, th, w)
    mom[:, :-1] -= mom[:, 1:]
    hh = b.hcol
    R = np.empty((B, n, 3))
    R[:, :, 0] = -mom - ((b.h2S * Zc[:, n:]) @ Y[:, :, 1:2])[:, :, 0]
    R[:, :, 1] = hh * c             # J^T: d(tip x)/dθ = h cos θ, d(tip y)/dθ = −h sin θ
    R[:, :, 2] = -hh * s
    eo = b.e                                        # the string's offset at the tip [m]
    cn, sn, wn = c[:, -1], s[:, -1], w[:, -1]
    if b.any_offset:                                # J^T of node 0: the offset turns with θn
        R[:, -1, 1] -= eo * sn
        R[:, -1, 2] -= eo * cn
    X = _solve_limb(ML, R)
    a0, MJx, MJy = X[:, :, 0], X[:, :, 1], X[:, :, 2]
    KX = K @ X                                      # (B, 2, 3)
    h1 = b.h
    W00 = h1 * KX[:, 0, 1]
    W01 = h1 * KX[:, 0, 2]
    W11 = -h1 * KX[:, 1, 2]
    afx = h1 * (KX[:, 0, 0] - KY[:, 1, 1])
    afy = -h1 * (KX[:, 1, 0] + KY[:, 0, 1])
    px, py = h1 * KY[:, 1, 2], b.y0 + h1 * KY[:, 0, 2]
    pvx, pvy = h1 * KY[:, 0, 0], -h1 * KY[:, 1, 0]
    if b.any_offset:
        # node 0 = tip + e·(cos θn, −sin θn): Jx += −e sin θn, Jy += −e cos θn on bar n, and
        # its centripetal acceleration e·wn²·(−cos θn, sin θn)
        Xl = X[:, -1]
        W00 = W00 - eo * sn * Xl[:, 1]
        W01 = W01 - eo * sn * Xl[:, 2]
        W11 = W11 - eo * cn * Xl[:, 2]
        afx = afx - eo * (sn * Xl[:, 0] + cn * wn * wn)
        afy = afy - eo * (cn * Xl[:, 0] - sn * wn * wn)
        px, py = px + eo * cn, py - eo * sn
        pvx, pvy = pvx - eo * wn * sn, pvy - eo * wn * cn
    Xn = _nodes(b, px, py, Z)
    Vn = _nodes(b, pvx, pvy, VZ)
    sv = Xn[:, 1:] - Xn[:, :-1]
    sd = Vn[:, 1:] - Vn[:, :-1]
    l = np.sqrt((sv * sv).sum(axis=2))
    e = sv / l[:, :, None]
    ldot = (e * sd).sum(axis=2)
    kappa = ((sd * sd).sum(axis=2) - ldot * ldot) / l
    e1x, e1y = e[:, 0, 0], e[:, 0, 1]
    Mc = b.Mc0 + np.where(b.contact, b.ma, 0.0)
    dg, off = _mobility(b, e, W00, W01, W11, Mc)
    bvec = kappa
    bvec[:, 0] -= e1x * afx + e1y * afy
    g = l - b.ls0[:, None]
    r = -bvec - rho[:, None] * g
    dgc = dg - rho[:, None] * b.comp[:, None]
    active = b.active
    for _ in range(6):
        if active.all():
            T = _tri_solve(dgc, off, r)
            if T.min() >= 0.0:
                break                       # every segment taut (the usual case)
        else:
            on = active.astype(float)
            T = _tri_solve(np.where(active, dgc, 1.0), off * on[:, :-1] * on[:, 1:], r * on)
        # a taut segment whose tension would be negative goes slack; a slack one is taut again
        # when its stretch, a step ahead, would be positive
        lddot = dg * T + bvec
        lddot[:, 1:] += off * T[:, :-1]
        lddot[:, :-1] += off * T[:, 1:]
        new = np.where(active, T >= 0, g + lddot / rho[:, None] > 0)
        if (new == active).all():
            break
        active = new
    b.active = active
    if not active.all():
        T = np.where(active, T, 0.0)
    a_th, a_Z = _tension_forces(b, T, e, Mc, MJx, MJy)
    a_th += a0
    return _Eval(a_th, a_Z, T, power, ML, K, e, Mc)


def _energies(b: _FBatch, th, Z, w, VZ, va) -> dict:
    """Energies of the whole bow [J] (arrays over the batch or over samples)."""
    s, c, hs, hc, tipx, tipy = _limb_kin(b, th)
    vx = np.cumsum(hc * w, axis=-1)
    vy = -np.cumsum(hs * w, axis=-1)
    limb = 0.5 * np.sum(b.node_m * (vx * vx + vy * vy), axis=-1)
    vt2 = vx[..., -1] ** 2 + vy[..., -1] ** 2
    v2 = (VZ * VZ).sum(axis=-1)
    string = 0.5 * b.mu * (0.5 * vt2 + v2[..., :-1].sum(axis=-1)) + 0.5 * b.Mc0 * v2[..., -1]
    arrow = 0.5 * b.ma * va * va
    dd = d._bend(th, b.phi0)
    U = 0.5 * np.sum(b.kb * dd * dd, axis=-1)
    X = _nodes(b, tipx, tipy, Z)
    sv = X[..., 1:, :] - X[..., :-1, :]
    l = np.sqrt((sv * sv).sum(axis=-1))
    strain = np.where(b.inext[:, None], 0.0, np.maximum(l / b.ls0[:, None] - 1.0, 0.0))
    S = 0.5 * (b.EA_fin[:, None] * strain * strain * b.ls0[:, None]).sum(axis=-1)
    return {"arrow": 2 * arrow, "string_kinetic": 2 * string, "limb_kinetic": 2 * limb,
            "potential": 2 * (U + S - b.potential_brace)}


@dataclass
class FlexRaw:
    """Result of integrating one shot (internal)."""

    t: np.ndarray | None = None
    state: list | None = None      # histories: th, Z, w, VZ, xa, va, T, D, contact force
    exit: dict | None = None
    error: tuple | None = None
    separations: int = 0
    recontacts: int = 0
    impact_loss: float = 0.0


def _initial(b: _FBatch, probs):
    """Release: the full-draw shape, the string straight (nodes 1..m, the last the centre)."""
    n, m = b.n, b.m
    th = np.stack([p.q0[:n] for p in probs])
    xc = np.array([p.q0[n] for p in probs])
    _, _, _, _, tipx, tipy = _limb_kin(b, th)
    frac = np.arange(1, m + 1) / m
    Z = np.empty((len(probs), m, 2))
    Z[:, :, 0] = tipx[:, None] + frac[None] * (xc - tipx)[:, None]
    Z[:, :, 1] = tipy[:, None] * (1.0 - frac[None])
    Z[:, -1, 1] = 0.0
    return th, Z


def integrate(probs: Sequence["d._Problem"], dts: np.ndarray, m: int, record: bool,
              recontact: bool = True) -> list[FlexRaw]:
    """Integrate a batch of shots (same n and m) from release until the arrow is free."""
    b = _FBatch(probs, m)
    b._derived_flex()
    n = b.n
    B0 = len(probs)
    alive = np.arange(B0)
    raws = [FlexRaw() for _ in range(B0)]
    th, Z = _initial(b, probs)
    w = np.zeros_like(th)
    VZ = np.zeros_like(Z)
    xa = Z[:, -1, 0].copy()
    va = np.zeros(B0)
    D = np.zeros(B0)
    dt = np.asarray(dts, dtype=float).copy()
    rho = 2.0 / (dt * dt)
    t = np.zeros(B0)
    t_max = np.array([d.LATE * p.t_scale for p in probs])
    max_steps = max(d.MAX_STEPS, int(np.max(t_max / dt)) + 2)
    ev = _rhs(b, th, Z, w, VZ, rho)
    a_th, a_Z, p_fr = ev.a_th, ev.a_Z, ev.power
    sep = np.zeros(B0, dtype=bool)
    t_sep = np.full(B0, np.inf)             # time of the last separation
    exit_info: list = [None] * B0
    impact = np.zeros(B0)
    n_sep = np.zeros(B0, dtype=int)
    n_rec = np.zeros(B0, dtype=int)
    hist = []
    if record:
        hist.append((alive, t, th, Z, w, VZ, xa, va, ev.T, D,
                     2.0 * b.ma * np.maximum(-a_Z[:, -1, 0], 0.0)))
    def factors(dt):
        c, c3 = dt[:, None], dt[:, None, None]
        return c, c3, 0.5 * c, 0.5 * c3, 0.5 * c * c, 0.5 * c3 * c3

    c, c3, hc, hc3, hcc, hcc3 = factors(dt)
    no_wild = np.zeros(B0, dtype=bool)
    for step in range(max_steps):
        thn = th + c * w + hcc * a_th
        Zn = Z + c3 * VZ + hcc3 * a_Z
        evn = _rhs(b, thn, Zn, w + c * a_th, VZ + c3 * a_Z, rho)
        wn = w + hc * (ev.a_th + evn.a_th)       # undamped accelerations (the damping: its
        VZn = VZ + hc3 * (ev.a_Z + evn.a_Z)      # own implicit substep, below)
        Dn = D + dt * (p_fr + evn.power)
        a_thn, a_Zn = evn.a_th, evn.a_Z
        if b.damped:
            wd, VZd, lost = _damp(b, evn, wn, VZn, dt, rho)
            Dn = Dn + lost
            a_thn = a_thn + (wd - wn) / c
            a_Zn = a_Zn + (VZd - VZn) / c3
            wn, VZn = wd, VZd
        b.turn_friction(thn)
        tn = t + dt
        xcn, vcn, a_cn = Zn[:, -1, 0], VZn[:, -1, 0], a_Zn[:, -1, 0]
        all_in = b.contact.all()
        if all_in:
            xan, van = xcn.copy(), vcn.copy()
        else:
            xan = np.where(b.contact, xcn, xa + dt * va)
            van = np.where(b.contact, vcn, va)
        # separation: the contact force −m·ẍ would turn to a pull
        part = b.contact & (a_cn >= 0.0)
        changed = part.any()
        for j in np.nonzero(part)[0]:
            a_c = a_Z[j, -1, 0]
            f0, f1 = -a_c, -a_cn[j]
            rr = min(max(f0 / (f0 - f1), 0.0), 1.0) if f0 > f1 else 1.0
            te = t[j] + rr * dt[j]
            H = lambda y0, y1, f0_, f1_: d._hermite(y0, y1, f0_, f1_, dt[j], rr)
            ve = float(H(VZ[j, -1, 0], VZn[j, -1, 0], a_c, a_cn[j]))
            exit_info[alive[j]] = dict(
                t=float(te), th=H(th[j], thn[j], w[j], wn[j]), Z=H(Z[j], Zn[j], VZ[j], VZn[j]),
                w=H(w[j], wn[j], a_th[j], a_thn[j]), VZ=H(VZ[j], VZn[j], a_Z[j], a_Zn[j]),
                va=ve, T=ev.T[j] + rr * (evn.T[j] - ev.T[j]),
                D=float(D[j] + rr * (Dn[j] - D[j])))
            exit_info[alive[j]]["VZ"][-1, 0] = ve
            xan[j] = exit_info[alive[j]]["Z"][-1, 0] + (tn[j] - te) * ve
            van[j] = ve
            # the centre keeps the momentum it had with the arrow
            VZn[j, -1, 0] += b.ma[j] * (VZn[j, -1, 0] - ve) / b.Mc0[j]
            n_sep[alive[j]] += 1
            t_sep[j] = te
        if changed:
            b.contact = b.contact & ~part
            sep = sep | part
        # re-contact: the centre catches the arrow up (plastic impact)
        hit = None
        if recontact and not b.contact.all():
            hit = ~b.contact & (Zn[:, -1, 0] <= xan) & (VZn[:, -1, 0] < van)
        if hit is not None and hit.any():
            changed = True
            e0 = _energies(b, thn, Zn, wn, VZn, van)
            Mc0, ma = b.Mc0, b.ma
            vm = (Mc0 * VZn[:, -1, 0] + ma * van) / (Mc0 + ma)
            VZn[:, -1, 0] = np.where(hit, vm, VZn[:, -1, 0])
            xan = np.where(hit, Zn[:, -1, 0], xan)
            van = np.where(hit, vm, van)
            e1 = _energies(b, thn, Zn, wn, VZn, van)
            loss = sum(e0[k] - e1[k] for k in e0)
            impact = impact + np.where(hit, loss, 0.0)
            Dn = Dn + np.where(hit, loss, 0.0)
            b.contact = b.contact | hit
            for j in np.nonzero(hit)[0]:
                n_rec[alive[j]] += 1
        if changed:
            evn = _rhs(b, thn, Zn, wn, VZn, rho)
            a_thn, a_Zn = evn.a_th, evn.a_Z
        bad = ~np.isfinite(evn.T.sum(axis=1))        # a NaN anywhere reaches the tensions
        wild = no_wild[:len(bad)]
        if step % 4 == 3:
            dth = np.abs(thn - b.theta_full)
            wild = dth.max(axis=1) > 0.25 * math.pi
            if wild.any():   # a snap-through: a bar has turned, or a joint folded, a quarter turn
                wild = ((dth.max(axis=1) > 0.5 * math.pi)
                        | (np.abs(d._bend(thn, b.phi0) - b.d_full).max(axis=1) > 0.5 * math.pi))
        late = tn > t_max
        if b.contact.all():
            free = b.contact & False
        elif recontact:
            # free: far enough ahead, or apart for long (a slack string coasting along), or the
            # bow goes wild after the arrow has left
            free = ~b.contact & ((Zn[:, -1, 0] - xan > FREE_GAP * b.brace)
                                 | (tn - t_sep > FREE_TIME * t_sep) | bad | wild | late)
        else:
            free = sep.copy()
        done = free | bad | wild | late
        any_done = done.any()
        if record and not done.all():
            row = (alive, tn, thn, Zn, wn, VZn, xan, van, evn.T, Dn,
                   2.0 * b.ma * np.where(b.contact, np.maximum(-a_Zn[:, -1, 0], 0.0), 0.0))
            if any_done:
                keep = ~done
                row = tuple(x[keep] for x in row)
            hist.append(row)
        for j in np.nonzero(done)[0]:
            r = raws[alive[j]]
            r.separations = int(n_sep[alive[j]])
            r.recontacts = int(n_rec[alive[j]])
            r.impact_loss = float(impact[j])
            if free[j]:
                r.exit = exit_info[alive[j]]
                r.exit["free_t"] = float(tn[j])
            elif bad[j] or wild[j]:
                r.error = ("nan" if bad[j] else "snap", float(tn[j]))
            else:
                r.error = ("late", float(tn[j]))
        state = (thn, Zn, wn, VZn, xan, van, a_thn, a_Zn, evn.T, evn.power, Dn, dt, rho, tn,
                 t_max, impact, sep, t_sep, evn.a_th, evn.a_Z)
        if any_done:
            keep = ~done
            b.take(keep)
            b._derived_flex()
            alive = alive[keep]
            (th, Z, w, VZ, xa, va, a_th, a_Z, T_, p_fr, D, dt, rho, t, t_max, impact,
             sep, t_sep, ua_th, ua_Z) = (x[keep] for x in state)
            ev = _Eval(ua_th, ua_Z, T_, p_fr, None)
            c, c3, hc, hc3, hcc, hcc3 = factors(dt)
            if len(alive) == 0:
                break
        else:
            (th, Z, w, VZ, xa, va, a_th, a_Z, T_, p_fr, D, dt, rho, t, t_max, impact,
             sep, t_sep, _, _) = state
            ev = evn
    else:
        for i in alive:
            raws[i].error = ("steps", float(t[0]))
    if record:
        rows = np.concatenate([hh[0] for hh in hist])
        order = np.argsort(rows, kind="stable")
        rows = rows[order]
        cols = [np.concatenate([hh[k] for hh in hist])[order] for k in range(1, 11)]
        bounds = np.searchsorted(rows, np.arange(B0 + 1))
        for i, r in enumerate(raws):
            sl = slice(bounds[i], bounds[i + 1])
            r.t = cols[0][sl]
            r.state = [col[sl] for col in cols[1:]]
    return raws
