"""Marlow's model (1981, the paper's Fig. 2): Hickman's lever with an elastic string.

The limb is Hickman's (:mod:`bowlib.models.hickman`, same parameters); the string has axial
stiffness ``EA`` (force per unit strain), its rest length set so that the braced bow has the
brace height.  With the string elastic the lever is no longer stopped exactly at brace: at arrow
exit the limbs still move and the string is still stretched, so the efficiency is below one.

The string's inertia is either Hickman's lumped third moving with the arrow (``"lumped"``, the
default, as in the other models), or a string whose velocity varies linearly from the tips to the
centre (``"linear"``, kinetic energy ``m_s/6 (v_c² + v_c·v_t + v_t²)``), which counts the kinetic
energy the moving tips give the string at exit (see the chapter for the comparison with Marlow's
numbers).

With an inextensible string (``EA = inf``, e.g. a bow file without ``[string] EA_lbf``) the
model is Hickman's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import units as u
from ..bow import Bow, validate
from ..shot import Shot
from . import hickman, lumped
from .lumped import ModelError

__all__ = ["parameters", "build", "static_curve", "shoot", "stiffness_sweep", "StiffnessSweep",
           "stiffness_for_efficiency", "plot_schematic", "plot_stiffness_sweep"]

parameters = hickman.parameters


def build(bow: Bow, params: hickman.HickmanParams | None = None, EA: float | None = None,
          points: int = 17) -> lumped.LumpedBow:
    """Marlow's model strung and braced (string ``EA`` [N], default ``bow.string.EA``)."""
    params = hickman.parameters(bow) if params is None else params
    EA = bow.string.EA if EA is None else EA
    if not (isinstance(EA, (int, float)) and EA > 0):
        raise ModelError(f"EA: the string stiffness must be positive, got {EA!r} N")
    return lumped.build(params.limb, bow.brace, bow.draw, float(EA), points=points)


def static_curve(bow: Bow, params: hickman.HickmanParams | None = None, EA: float | None = None,
                 points: int = 33) -> lumped.StaticCurve:
    """Force-draw curve and tip trajectory of Marlow's model (string ``EA`` [N])."""
    return lumped.force_draw(build(bow, params, EA), points=points)


def shoot(bow: Bow, arrow_mass: float | None = None, EA: float | None = None,
          params: hickman.HickmanParams | None = None, string_inertia: str = "lumped",
          rtol: float = lumped.DEFAULT_RTOL, samples: int = 161) -> Shot:
    """Shoot an arrow with Marlow's model.

    Parameters
    ----------
    bow : Bow
    arrow_mass : float, optional
        Arrow mass [kg]; default ``bow.arrow.mass``.
    EA : float, optional
        Axial stiffness of the string [N]; default ``bow.string.EA`` (inextensible if the bow
        file has no ``[string] EA_lbf``: then the result is Hickman's).
    params : HickmanParams, optional
        The limb; default :func:`bowlib.models.hickman.parameters` of ``bow``.
    string_inertia : {"lumped", "linear"}
        How the string's mass moves (module docstring).
    rtol : float
        Integrator tolerance.
    samples : int
        History samples.
    """
    validate(bow)
    lumped.refuse_friction(bow, "Marlow's model")
    m = lumped.arrow_mass_of(bow, arrow_mass)
    params = hickman.parameters(bow) if params is None else params
    lb = build(bow, params, EA)
    return lumped.simulate(lb, float(m), bow.string.mass, bow.string.centre_mass,
                           model="marlow", rtol=rtol, samples=samples,
                           string_inertia=string_inertia, params=params)


@dataclass(frozen=True)
class StiffnessSweep:
    """Marlow's model over a range of string stiffnesses.

    Attributes
    ----------
    EA : ndarray
        String stiffness [N].
    efficiency : ndarray
        Arrow energy / stored energy [-].
    fractions : dict of ndarray
        Energy at exit by :data:`bowlib.shot.ENERGY_KEYS`, fractions of the stored energy.
    draw_weight, stored_energy : ndarray
        Static draw weight [N] and stored energy [J] (they change a little with EA).
    inextensible_efficiency : float
        Hickman's limit (EA → ∞) [-].
    """

    EA: np.ndarray
    efficiency: np.ndarray
    fractions: dict
    draw_weight: np.ndarray
    stored_energy: np.ndarray
    inextensible_efficiency: float


def stiffness_sweep(bow: Bow, EA: np.ndarray, arrow_mass: float | None = None,
                    string_inertia: str = "lumped", samples: int = 3) -> StiffnessSweep:
    """Efficiency and energy left at exit for each string stiffness in ``EA`` [N]."""
    params = hickman.parameters(bow)
    EA = np.asarray(EA, dtype=float)
    eff, wt, se = np.empty(len(EA)), np.empty(len(EA)), np.empty(len(EA))
    frac = {k: np.empty(len(EA)) for k in ("arrow", "string_kinetic", "limb_kinetic",
                                            "potential")}
    for i, ea in enumerate(EA):
        s = shoot(bow, arrow_mass, EA=float(ea), params=params, string_inertia=string_inertia,
                  samples=samples)
        eff[i], wt[i], se[i] = s.efficiency, s.draw_weight, s.stored_energy
        for k in frac:
            frac[k][i] = s.energy_balance[k] / s.stored_energy
    hick = hickman.shoot(bow, arrow_mass, params=params, samples=3)
    return StiffnessSweep(EA=EA, efficiency=eff, fractions=frac, draw_weight=wt,
                          stored_energy=se, inextensible_efficiency=hick.efficiency)


def stiffness_for_efficiency(bow: Bow, efficiency: float, sweep: StiffnessSweep,
                             arrow_mass: float | None = None,
                             string_inertia: str = "lumped") -> list[float]:
    """Every string stiffness [N] at which Marlow's model has the given efficiency: the
    crossings of ``sweep`` (which must use the same arrow and string inertia), each refined by
    Brent's method.  The efficiency is not monotonic in EA (the phase of the limb-string
    vibration at exit matters), so there may be several."""
    params = hickman.parameters(bow)

    def f(log_ea):
        return shoot(bow, arrow_mass, EA=math.exp(log_ea), params=params,
                     string_inertia=string_inertia, samples=3).efficiency - efficiency

    d = sweep.efficiency - efficiency
    roots = []
    for i in range(len(d) - 1):
        if d[i] == 0.0:
            roots.append(float(sweep.EA[i]))
        elif d[i] * d[i + 1] < 0:
            roots.append(math.exp(brentq(f, math.log(sweep.EA[i]), math.log(sweep.EA[i + 1]),
                                         xtol=1e-10)))
    return roots


def plot_schematic(params: hickman.HickmanParams, ax=None, bow: Bow | None = None):
    """Fig. 2: Marlow's model — Hickman's lever with an elastic string."""
    return hickman.plot_schematic(params, ax=ax, bow=bow, elastic=True)


def plot_stiffness_sweep(sweep: StiffnessSweep, ax=None):
    """Efficiency and the energy left at exit against string stiffness [lbf]."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 4))
    ea = sweep.EA / u.LBF
    ax.semilogx(ea, sweep.efficiency, color="k", lw=2, label="efficiency (arrow)")
    names = {"string_kinetic": "string kinetic", "limb_kinetic": "limb kinetic",
             "potential": "potential"}
    for k, lab in names.items():
        ax.semilogx(ea, sweep.fractions[k], label=lab)
    ax.axhline(sweep.inextensible_efficiency, color="k", ls=":",
               label="inextensible (Hickman)")
    ax.set_xlabel("string stiffness EA [lbf]")
    ax.set_ylabel("fraction of stored energy at exit")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    return ax
