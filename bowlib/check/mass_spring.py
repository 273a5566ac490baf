"""An independent check of the detailed model: a plain Cartesian mass–spring model of the bow.

The limb is a chain of point masses in x, y joined by stiff axial springs and bending springs, the
string a chain of point masses (a flexible string), integrated explicitly; it shares no code with
:mod:`bowlib.models.detailed` beyond the bow file and the limb's sections, so agreement between
the two is evidence for both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..bow import Bow, preset
from ..models import detailed as d
from ..statics import draw_curve

__all__ = ["MassSpringShot", "DAMPING_KINDS", "limb_frequencies", "mass_spring_many",
           "mass_spring_shot"]

# --- an independent check: a plain Cartesian mass-spring model ------------------------------

@dataclass(frozen=True)
class MassSpringShot:
    """Result of :func:`mass_spring_shot`.

    Attributes
    ----------
    arrow_speed : float
        [m/s]
    exit_time : float
        [s]
    steps : int
        Time steps to the exit.
    energy_error : float
        Relative error of the energy balance at exit (dissipation included) [-].
    energy : dict
        Where the energy is at exit, whole bow [J]: ``arrow``, ``string_kinetic`` (the string's
        node masses, its tip share and the centre mass), ``limb_kinetic``, ``potential`` (above
        the braced state of the statics) and ``dissipated`` (the keys of
        :data:`bowlib.shot.ENERGY_KEYS`).
    """

    arrow_speed: float
    exit_time: float
    steps: int
    energy_error: float
    energy: dict = field(default_factory=dict)


DAMPING_KINDS = ("kelvin-voigt", "mass", "rayleigh")


def limb_frequencies(bow: Bow, n: int = d.DEFAULT_N) -> np.ndarray:
    """Natural frequencies [rad/s] of the unbraced limb clamped at the handle (the chain of
    ``n`` bars in its bar angles, tip mass included, no string; ascending).  The first is
    :func:`bowlib.models.detailed.first_mode`, computed here on its own."""
    from scipy.linalg import eigh

    from ..statics import discretise
    ch = discretise(bow, n)
    idx = np.arange(n)
    outboard = np.cumsum(ch.node_mass[1:][::-1])[::-1]
    th0 = ch.theta0()
    M = ch.h ** 2 * np.cos(th0[:, None] - th0[None, :]) * outboard[np.maximum.outer(idx, idx)]
    return np.sqrt(eigh(ch.hessian_U(), M, eigvals_only=True))


def _ms_setup(bow: Bow, arrow_mass: float, n: int, ks: int, stiffness_factor: float,
              cfl: float, damping: str) -> dict:
    """Parameters and initial state of one mass-spring shot (half bow, SI)."""
    if bow.material.hysteresis > 0:
        raise ValueError("[material] hysteresis: the mass-spring check has no hysteresis")
    curve = draw_curve(bow, n=n, points=d.CURVE_POINTS)
    ch = curve.chain
    limb = ch.nodes(curve.theta[-1])                     # (n+1, 2), node 0 fixed
    b = bow.draw
    tip = limb[-1]
    sp = tip[None, :] + np.linspace(0.0, 1.0, ks + 1)[:, None] * (np.array([b, 0.0]) - tip)
    # positions: limb nodes 1..n, string interior nodes 1..ks-1, centre (x only, y = 0)
    X = np.vstack([limb[1:], sp[1:-1], sp[-1:]])
    mh = 0.5 * bow.string.mass
    m_limb = ch.node_mass[1:]
    m_str = np.concatenate([np.zeros(n), np.full(ks - 1, mh / ks), [0.0]])
    m_str[n - 1] += 0.5 * mh / ks                        # the string's share at the tip
    m_str[-1] = 0.5 * bow.string.centre_mass + 0.5 * mh / ks
    m_arrow = np.zeros(n + ks)
    m_arrow[-1] = 0.5 * arrow_mass
    m = np.concatenate([m_limb, np.zeros(ks)]) + m_str + m_arrow
    # limb axial springs with the wood's EA (the statics' bars are rigid: a small difference)
    s_mid = (np.arange(n) + 0.5) * ch.h
    EA_wood = bow.material.E * bow.limb.width_at(s_mid / bow.limb_length) * \
        bow.limb.thickness_at(s_mid / bow.limb_length)
    ka = stiffness_factor * EA_wood / ch.h
    T0 = curve.tension[-1]
    if bow.string.inextensible:
        # a stiff stand-in (stretch 5e-5 under the brace tension) with the static tension at
        # full draw
        EA_s = 2e4 * curve.brace_tension
        l0_seg = (np.linalg.norm(np.array([b, 0.0]) - tip) / ks) / (1.0 + T0 / EA_s)
    else:
        EA_s = bow.string.EA
        l0_seg = 0.5 * curve.string_rest_length / ks
    w_max = max(np.sqrt(np.max(ka / m_limb)) * 2.0,
                np.sqrt(EA_s / l0_seg / (mh / ks if mh > 0 else m[-1])) * 2.0)
    dt = cfl / w_max
    zeta = bow.material.damping
    beta = alpha = 0.0
    if zeta > 0:
        if damping not in DAMPING_KINDS:
            raise ValueError(f"damping: one of {', '.join(DAMPING_KINDS)}, got {damping!r}")
        w2 = limb_frequencies(bow, n) ** 2
        w1 = math.sqrt(w2[0])
        if damping == "kelvin-voigt":
            # joint moments k (d + beta d'): the first mode's damping ratio zeta, higher modes
            # more (zeta_i = zeta w_i / w1)
            beta = 2.0 * zeta / w1
        elif damping == "rayleigh":
            # alpha m + beta k with the damping ratio zeta in the first two modes (between
            # them a little less, above them more)
            w_2 = math.sqrt(w2[1])
            alpha = 2.0 * zeta * w1 * w_2 / (w1 + w_2)
            beta = 2.0 * zeta / (w1 + w_2)
        elif damping == "mass":
            # forces -alpha m v on the limb's nodes: the first mode's damping ratio zeta,
            # higher modes less (zeta_i = zeta w1 / w_i)
            alpha = 2.0 * zeta * w1
        if beta > 0:
            # explicit stability of the fastest (heavily over-damped) bending mode
            dt = min(dt, 1.0 / (beta * w2[-1]))
    d_b = np.diff(curve.theta[0], prepend=0.0) - ch.phi0
    return dict(X=X, m=m, m_limb=np.concatenate([m_limb, np.zeros(ks)]), m_str=m_str,
                m_arrow=m_arrow, ka=ka, EA_s=EA_s, l0_seg=l0_seg, kb=ch.k, phi0=ch.phi0,
                y0=ch.y0, h=ch.h, beta=beta, alpha=alpha, dt=dt,
                U_brace=0.5 * float(np.sum(ch.k * d_b * d_b)), A=curve.stored_energy)


def mass_spring_many(bows, arrow_masses=None, n: int = 16, string_segments: int = 12,
                     stiffness_factor: float = 1.0, cfl: float = 0.5,
                     damping: str | Sequence[str] = "kelvin-voigt") -> list[MassSpringShot]:
    """The shots of :func:`mass_spring_shot` for several bows and arrows at once (one
    vectorised loop; the same ``n`` and ``string_segments`` for all).

    Parameters
    ----------
    bows : Bow or sequence of Bow
        One design for all arrows, or one per arrow.
    arrow_masses : sequence of float or None, optional
        Arrow masses [kg] (None: the bow's arrow).
    n, string_segments, stiffness_factor, cfl :
        As in :func:`mass_spring_shot`.
    damping : {"kelvin-voigt", "mass", "rayleigh"} or a sequence of them (one per bow)
        How ``[material] damping`` (the damping ratio ζ of the unbraced limb's first mode) acts:
        ``"kelvin-voigt"``, joint moments ``k (d + beta d')`` as in the detailed model (higher
        modes damped more, ζ ∝ ω); ``"mass"``, forces ``-alpha m v`` on the limb's nodes
        (higher modes damped less, ζ ∝ 1/ω); ``"rayleigh"``, both, with the ratio ζ in the
        first two modes (nearly constant ζ up to the second mode, as for a loss factor that
        does not depend on frequency).  The last two are diagnostics.
    """
    if isinstance(bows, Bow):
        bows = [bows] * (1 if arrow_masses is None else len(arrow_masses))
    if arrow_masses is None:
        arrow_masses = [None] * len(bows)
    if len(bows) != len(arrow_masses):
        raise ValueError(f"mass_spring_many: {len(bows)} bows but {len(arrow_masses)} arrows")
    ks = int(string_segments)
    if ks < 1:
        raise ValueError(f"string_segments: need at least 1, got {string_segments!r}")
    kinds = [damping] * len(bows) if isinstance(damping, str) else list(damping)
    if len(kinds) != len(bows):
        raise ValueError(f"damping: {len(kinds)} kinds for {len(bows)} bows")
    rows = [_ms_setup(b, b.arrow.mass if m is None else float(m), n, ks, stiffness_factor,
                      cfl, kind) for b, m, kind in zip(bows, arrow_masses, kinds)]
    st = lambda key: np.stack([np.asarray(r[key], dtype=float) for r in rows])
    X, m, ka, kb, phi0 = st("X"), st("m"), st("ka"), st("kb"), st("phi0")
    m_limb, m_str, m_arrow = st("m_limb"), st("m_str"), st("m_arrow")
    EA_s, l0, y0, h = st("EA_s"), st("l0_seg"), st("y0"), st("h")
    beta, alpha, dt = st("beta"), st("alpha"), st("dt")
    U_brace, A_stored = st("U_brace"), st("A")
    B, nl = len(rows), n
    root = np.zeros((B, 1, 2))
    root[:, 0, 1] = y0
    mm = m[:, :, None]
    m_damp = alpha[:, None] * m_limb                     # mass-proportional damping [kg/s]
    kv, mp = bool(np.any(beta > 0)), bool(np.any(alpha > 0))
    cc = dt[:, None, None]

    def geometry(X):
        P = np.concatenate([root, X[:, :nl]], axis=1)    # limb points 0..n
        seg = np.diff(P, axis=1)                         # bars 0..n-1
        L = np.hypot(seg[..., 0], seg[..., 1])
        # bar angles from the y axis toward x, joint angles relative to the previous bar (the
        # handle for joint 0); d ang_j / d P_(j+1) = (dy, -dx)/L², d ang_j / d P_j = minus that
        ang = np.arctan2(seg[..., 0], seg[..., 1])
        rel = np.diff(ang, prepend=0.0, axis=1) - phi0
        perp = np.stack([seg[..., 1], -seg[..., 0]], axis=-1) / (L * L)[..., None]
        S = np.concatenate([X[:, nl - 1:nl], X[:, nl:]], axis=1)
        sseg = np.diff(S, axis=1)
        sl = np.hypot(sseg[..., 0], sseg[..., 1])
        return seg, L, rel, perp, sseg, sl

    def joint_rates(perp, V):
        dv = np.diff(np.concatenate([np.zeros((B, 1, 2)), V[:, :nl]], axis=1), axis=1)
        return np.diff((perp * dv).sum(axis=-1), prepend=0.0, axis=1)

    def forces(X, V):
        """Forces on the nodes (B, N, 2) and the damping's power, whole bow [W]."""
        F = np.zeros_like(X)
        seg, L, rel, perp, sseg, sl = geometry(X)
        fa = (ka * (L - h[:, None]) / L)[..., None] * seg   # axial springs, rest length h
        F[:, :nl] -= fa
        F[:, :nl - 1] += fa[:, 1:]
        M = kb * rel
        P = np.zeros(B)
        if kv:
            rd = joint_rates(perp, V)
            M = M + beta[:, None] * kb * rd
            P = P + 2.0 * np.sum(beta[:, None] * kb * rd * rd, axis=1)
        g = M.copy()                                     # dU/dang_j = M_j - M_(j+1)
        g[:, :-1] -= M[:, 1:]
        fb = g[..., None] * perp
        F[:, :nl] -= fb
        F[:, :nl - 1] += fb[:, 1:]
        T = EA_s[:, None] * np.maximum(sl / l0[:, None] - 1.0, 0.0)
        fs = (T / sl)[..., None] * sseg                  # string: tip, interior nodes, centre
        F[:, nl - 1] += fs[:, 0]
        F[:, nl:] -= fs
        F[:, nl:-1] += fs[:, 1:]
        if mp:
            F -= m_damp[..., None] * V
            P = P + 2.0 * np.sum(m_damp * (V * V).sum(axis=-1), axis=1)
        F[:, -1, 1] = 0.0                                # the centre stays on the line of aim
        return F, P

    def parts(X, V, D):
        seg, L, rel, perp, sseg, sl = geometry(X)
        v2 = (V * V).sum(axis=-1)
        strain = np.maximum(sl / l0[:, None] - 1.0, 0.0)
        pot = (0.5 * np.sum(kb * rel * rel, axis=1)
               + 0.5 * np.sum(ka * (L - h[:, None]) ** 2, axis=1)
               + 0.5 * EA_s * l0 * np.sum(strain ** 2, axis=1) - U_brace)
        return {"arrow": np.sum(m_arrow * v2, axis=1),
                "string_kinetic": np.sum(m_str * v2, axis=1),
                "limb_kinetic": np.sum(m_limb * v2, axis=1), "potential": 2.0 * pot,
                "dissipated": D}

    V = np.zeros_like(X)
    F, P = forces(X, V)
    A = F / mm
    D = np.zeros(B)                                      # dissipated, whole bow [J]
    E0 = sum(parts(X, V, D).values())
    t = np.zeros(B)
    out: list = [None] * B
    live = np.ones(B, dtype=bool)
    for step in range(2_000_000):
        Xn = X + cc * V + 0.5 * cc * cc * A
        Fn, _ = forces(Xn, V + cc * A)                   # velocity forces: predicted velocity
        An = Fn / mm
        Vn = V + 0.5 * cc * (A + An)
        if kv or mp:
            Pn = forces(Xn, Vn)[1]
            D = D + 0.5 * dt * (P + Pn)                  # trapezoidal rule on the power
            P = Pn
        t = t + dt
        hits = np.nonzero(live & (An[:, -1, 0] >= 0.0))[0]
        pe = parts(Xn, Vn, D) if len(hits) else None
        for j in hits:
            # the arrow leaves when the string centre's acceleration turns forward
            f0, f1 = -A[j, -1, 0], -An[j, -1, 0]
            r = f0 / (f0 - f1) if f0 > f1 else 1.0
            v_exit = Vn[j, -1, 0] - (1.0 - r) * dt[j] * 0.5 * (A[j, -1, 0] + An[j, -1, 0])
            e = {k: float(v[j]) for k, v in pe.items()}
            out[j] = MassSpringShot(arrow_speed=float(-v_exit),
                                    exit_time=float(t[j] - (1.0 - r) * dt[j]), steps=step + 1,
                                    energy_error=float((sum(e.values()) - E0[j]) / A_stored[j]),
                                    energy=e)
            live[j] = False
        if not live.any():
            return out
        X, V, A = Xn, Vn, An
    raise RuntimeError("mass_spring_many: the arrow did not leave the string")


def mass_spring_shot(bow: Bow | None = None, n: int = 16, string_segments: int = 12,
                     stiffness_factor: float = 1.0, cfl: float = 0.5,
                     arrow_mass: float | None = None,
                     damping: str = "kelvin-voigt") -> MassSpringShot:
    """The same shot by an independent, deliberately plain method: every limb node and string
    node a point mass in Cartesian coordinates, the bars axial springs with the wood's own EA
    (so the limb may stretch a little), the joints torsion springs acting through the bar angles,
    the string ``string_segments`` tension-only springs with the string's mass lumped at their
    ends (its shape is free, so it may sag and whip), an inextensible string replaced by a stiff
    one (EA = 2e4 × brace tension, stretch 5e-5).  Explicit velocity Verlet (velocity-dependent
    forces from the predicted velocity); the arrow leaves when the string centre's acceleration
    turns forward.  No generalised coordinates, no constraint solver, no consistent string mass,
    an explicit damping force: it shares only the chain's k_j and m_j (from
    :func:`bowlib.statics.discretise`), the static full-draw state and the definition of the
    damping ratio (:func:`bowlib.models.detailed.first_mode`) with the detailed model.

    Parameters
    ----------
    bow : Bow, optional
        Default the KL preset.
    n : int
        Bars per limb.
    string_segments : int
        Springs of the half string.
    stiffness_factor : float
        Scales the limb's axial stiffness (1: the wood's).
    cfl : float
        omega·dt of the fastest axial mode.
    arrow_mass : float, optional
        Arrow mass [kg]; default ``bow.arrow.mass``.
    damping : {"kelvin-voigt", "mass"}
        See :func:`mass_spring_many`.
    """
    bow = preset("kl") if bow is None else bow
    return mass_spring_many([bow], [arrow_mass], n=n, string_segments=string_segments,
                            stiffness_factor=stiffness_factor, cfl=cfl, damping=damping)[0]
