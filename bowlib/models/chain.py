"""The lumped chain of the appendix: n masses and torsion springs along the limb (Fig. 8).

The working limb, clamped at the handle, is cut into ``n`` rigid bars of length ``h = L1/n``;
node ``i`` (``i = 1 … n``, node ``n`` the tip) carries the limb mass within half a bar of it,
joint ``j`` (``j = 0 … n−1``, joint 0 at the handle) a torsion spring ``K_j`` matched to EI(s)
over its tributary length (:func:`bowlib.statics.discretise`; the same springs as the exact
statics).  For small deflections ``x_i`` of the nodes perpendicular to the limb line the relative
rotation at joint ``j`` is ``(x_{j+1} − 2 x_j + x_{j−1}) / h`` with ``x_0 = x_{−1} = 0``, so the
appendix's potential and kinetic energies are

    V6 = ½ [k0 x1² + k1 (x2 − 2x1)² + k2 (x3 − 2x2 + x1)² + … + k5 (x6 − 2x5 + x4)²],
    T6 = ½ [m1 v1² + … + m6 v6²],

with ``k_j = K_j / h²`` and ``m_i`` the node masses.  (The appendix prints the ``k4`` term without
its square; it must be squared like the others.)  The chain is linear, so its response to a step
force at the tip is a sum of normal modes, evaluated here in closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .. import units as u
from ..bow import Bow
from ..limb import small_deflection
from ..statics import discretise

__all__ = ["LumpedChain", "chain", "V", "T", "step_response", "convergence", "plot_schematic",
           "plot_step_response"]


@dataclass(frozen=True)
class LumpedChain:
    """A limb as ``n`` point masses on a chain of torsion springs, small deflections.

    Attributes
    ----------
    n : int
        Number of joints (= bars = moving masses).
    h : float
        Bar length [m].
    s : ndarray, shape (n,)
        Arc length of the moving nodes 1 … n from the limb root [m].
    K : ndarray, shape (n,)
        Torsion spring at joints 0 … n−1 [N m/rad].
    k : ndarray, shape (n,)
        The appendix's coefficients ``k_j = K_j / h²`` [N/m].
    m : ndarray, shape (n,)
        Masses of nodes 1 … n [kg] (the tip mass, if any, is in the last).
    y0 : float
        Height of the limb root above the handle's centre [m] (for drawing).
    """

    n: int
    h: float
    s: np.ndarray
    K: np.ndarray
    k: np.ndarray
    m: np.ndarray
    y0: float

    @property
    def curvature_operator(self) -> np.ndarray:
        """Matrix D with (D x)_j = x_{j+1} − 2 x_j + x_{j−1} (x_0 = x_{−1} = 0), shape (n, n)."""
        n = self.n
        D = np.zeros((n, n))
        idx = np.arange(n)
        D[idx, idx] = 1.0
        D[idx[1:], idx[1:] - 1] = -2.0
        D[idx[2:], idx[2:] - 2] = 1.0
        return D

    @property
    def stiffness(self) -> np.ndarray:
        """Stiffness matrix of V = ½ xᵀ S x [N/m], shape (n, n)."""
        D = self.curvature_operator
        return D.T @ (self.k[:, None] * D)

    def compliance(self) -> float:
        """Static tip deflection per unit tip force [m/N]."""
        e = np.zeros(self.n)
        e[-1] = 1.0
        return float(np.linalg.solve(self.stiffness, e)[-1])

    def modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Natural angular frequencies [rad/s] (ascending) and mass-normalised mode shapes
        (columns)."""
        w2, phi = eigh(self.stiffness, np.diag(self.m))
        return np.sqrt(w2), phi

    def frequencies(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return self.modes()[0] / (2.0 * math.pi)

    def fundamental_period(self) -> float:
        """Period of the first mode [s]."""
        return 2.0 * math.pi / float(self.modes()[0][0])

    @property
    def mass(self) -> float:
        """Moving mass of the limb [kg]."""
        return float(np.sum(self.m))


def chain(bow: Bow, n: int = 6) -> LumpedChain:
    """The ``n``-joint chain of ``bow``'s working limb (the appendix's six-joint model for
    ``n = 6``)."""
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise ValueError(f"n: the chain needs at least two joints, got {n!r}")
    n = int(n)
    c = discretise(bow, n)
    return LumpedChain(n=n, h=c.h, s=np.arange(1, n + 1) * c.h, K=c.k.copy(), k=c.k / c.h**2,
                       m=c.node_mass[1:].copy(), y0=c.y0)


def V(ch: LumpedChain, x: np.ndarray) -> float:
    """The appendix's potential energy V6 (for any n) of node deflections ``x`` [m] → [J],
    written term by term as in the appendix."""
    x = np.asarray(x, dtype=float)
    xm1 = np.concatenate(([0.0], x[:-1]))         # x_{j}   for the joint j = 0 … n−1 (x_0 = 0)
    xm2 = np.concatenate(([0.0, 0.0], x[:-2]))    # x_{j−1} (x_{−1} = 0)
    return 0.5 * float(np.sum(ch.k * (x - 2.0 * xm1 + xm2) ** 2))


def T(ch: LumpedChain, v: np.ndarray) -> float:
    """The appendix's kinetic energy T6 of node velocities ``v`` [m/s] → [J]."""
    v = np.asarray(v, dtype=float)
    return 0.5 * float(np.sum(ch.m * v * v))


def step_response(ch: LumpedChain, t: np.ndarray, force: float = 1.0,
                  node: int | None = None) -> np.ndarray:
    """Deflection [m] of a node (default the tip) at times ``t`` [s] after a step force
    ``force`` [N] is applied perpendicular to the limb at the tip of the chain at rest.

    Closed form: x(t) = Σ_i φ_i φ_iᵀ f / ω_i² · (1 − cos ω_i t).
    """
    w, phi = ch.modes()
    node = ch.n - 1 if node is None else node
    amp = phi[node, :] * phi[-1, :] * force / w**2
    t = np.asarray(t, dtype=float)
    return (1.0 - np.cos(np.multiply.outer(t, w))) @ amp


@dataclass(frozen=True)
class Convergence:
    """Six joints against many: tip compliance, first frequencies and step responses.

    Attributes
    ----------
    n : ndarray
        Numbers of joints.
    compliance : ndarray
        Tip compliance of each chain [m/N].
    exact_compliance : float
        Compliance of the continuous limb (:func:`bowlib.limb.small_deflection`) [m/N].
    frequencies : ndarray, shape (len(n), 3)
        First three natural frequencies [Hz] (NaN where n < 3).
    t : ndarray
        Times of the step responses [s].
    response : ndarray, shape (len(n), len(t))
        Tip step responses per unit force [m/N].
    """

    n: np.ndarray
    compliance: np.ndarray
    exact_compliance: float
    frequencies: np.ndarray
    t: np.ndarray
    response: np.ndarray

    def order(self, i: int = -2) -> float:
        """Observed order of convergence of the compliance between n[i] and n[i+1]."""
        e = np.abs(self.compliance - self.exact_compliance)
        return float(math.log(e[i] / e[i + 1]) / math.log(self.n[i + 1] / self.n[i]))

    def deviation(self, ref: int = -1) -> np.ndarray:
        """Largest difference of each step response from that of ``n[ref]``, relative to the
        latter's static deflection [-]."""
        r = self.response
        return np.max(np.abs(r - r[ref]), axis=1) / self.compliance[ref]


def convergence(bow: Bow, ns=(6, 12, 24, 48, 96, 192), t_end: float | None = None,
                samples: int = 401) -> Convergence:
    """Compliance, frequencies and tip step response for chains of ``ns`` joints; ``t_end``
    defaults to one fundamental period of the six-joint chain."""
    ns = np.asarray(ns, dtype=int)
    chains = [chain(bow, int(n)) for n in ns]
    if t_end is None:
        t_end = chain(bow, 6).fundamental_period()
    t = np.linspace(0.0, t_end, samples)
    comp = np.array([c.compliance() for c in chains])
    freqs = np.full((len(ns), 3), np.nan)
    for i, c in enumerate(chains):
        f = c.frequencies()[:3]
        freqs[i, :len(f)] = f
    resp = np.array([step_response(c, t) for c in chains])
    return Convergence(n=ns, compliance=comp,
                       exact_compliance=small_deflection(bow, 1.0, n=20001).compliance,
                       frequencies=freqs, t=t, response=resp)


# --- figures ---------------------------------------------------------------------------------------

def plot_schematic(ch: LumpedChain, ax=None, deflection: float = 0.12):
    """Fig. 8: the six-joint (n-joint) model of the upper limb, drawn from ``ch``.

    The limb is drawn bent in its first mode (tip deflection ``deflection`` × limb length) so
    that the joints show; masses are drawn with area proportional to mass.
    """
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 6))
    w, phi = ch.modes()
    shape = phi[:, 0] / phi[-1, 0] * deflection * ch.n * ch.h
    x = np.concatenate(([0.0], shape))
    y = ch.y0 + np.concatenate(([0.0], ch.s))
    ax.plot([0, 0], [0, ch.y0], color="0.3", lw=6, solid_capstyle="butt")
    ax.plot(x, y, color="tab:brown", lw=2)
    ax.plot(np.zeros_like(y), y, color="0.6", lw=0.8, ls="--")
    sizes = 400.0 * ch.m / np.max(ch.m)
    ax.scatter(x[1:], y[1:], s=sizes, color="tab:blue", zorder=3)
    ax.scatter(x[:-1], y[:-1], s=30, facecolor="white", edgecolor="k", zorder=4)
    for j in range(ch.n):
        ax.annotate(f"$k_{j}$", (x[j], y[j]), xytext=(-22, 0), textcoords="offset points",
                    va="center", fontsize=8)
    for i in range(ch.n):
        ax.annotate(f"$m_{i + 1}$", (x[i + 1], y[i + 1]), xytext=(8, 0),
                    textcoords="offset points", va="center", fontsize=8)
    ax.annotate("", xy=(x[-1] + 0.06, y[-1]), xytext=(x[-1] + 0.16, y[-1]),
                arrowprops=dict(arrowstyle="<-", color="tab:red"))
    ax.text(x[-1] + 0.17, y[-1], "step force", color="tab:red", va="center", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{ch.n}-joint model of the upper limb")
    ax.set_xlim(-0.15, max(x) + 0.3)
    return ax


def plot_step_response(bow: Bow, ns=(6, 192), t_end: float | None = None, ax=None):
    """Tip response to a unit step force for chains of ``ns`` joints [in per lbf]; the curves,
    close to each other, are told apart by line style as well as colour."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    conv = convergence(bow, ns=ns, t_end=t_end)
    styles = ("-", "--", "-.", (0, (1, 1)))
    for k, (n, r) in enumerate(zip(conv.n, conv.response)):
        ax.plot(conv.t * 1e3, r * u.LBF / u.IN, ls=styles[k % len(styles)],
                lw=2.2 if k == 0 else 1.6, label=f"{n} joints")
    ax.axhline(conv.exact_compliance * u.LBF / u.IN, color="0.5", ls=":", label="static")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("tip deflection per force [in/lbf]")
    ax.legend()
    return ax
