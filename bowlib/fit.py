"""Small fits shared by the CLI, the book and the diagnosis."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

__all__ = ["VirtualMassFit", "virtual_mass_fit"]


@dataclass(frozen=True)
class VirtualMassFit:
    """Fit of arrow speeds to Kooi's relation v² = 2·ηA/(m + K).

    Attributes
    ----------
    eta_A : float
        Energy the bow would give an infinitely heavy arrow, η∞·A [J].  With the stored energy
        A given it is at most A (no arrow gets more than the bow stores).
    virtual_mass : float
        Virtual mass K [kg]: the mass the bow seems to add to the arrow, from how the speed
        falls with arrow mass.  It is not a shot's energy virtual mass 2A/v² − m
        (:attr:`bowlib.shot.Shot.virtual_mass`), which counts every joule not in the arrow as
        moving mass, and which falls with arrow mass where the limbs keep vibrating after
        exit (light arrows leave more behind).
    rms : float
        Root-mean-square residual of the speeds [m/s].
    at_bound : bool
        The unconstrained fit would have given η∞·A above the stored energy (K changes with
        the arrow mass over the arrows fitted), so η∞·A was held at A.
    """

    eta_A: float
    virtual_mass: float
    rms: float
    at_bound: bool = False

    def speed(self, arrow_mass):
        """Fitted arrow speed [m/s] for arrow masses [kg]."""
        return np.sqrt(2.0 * self.eta_A / (np.asarray(arrow_mass) + self.virtual_mass))


def virtual_mass_fit(arrow_mass, speed, stored_energy: float | None = None) -> VirtualMassFit:
    """Least-squares fit of v = √(2ηA/(m + K)) to speeds [m/s] of arrows [kg].

    Starts from the straight line 1/v² = (m + K)/(2ηA) and refines in v.  Needs at least two
    different masses.  With ``stored_energy`` A [J], η∞·A is bounded by A.
    """
    m = np.asarray(arrow_mass, dtype=float)
    v = np.asarray(speed, dtype=float)
    if m.shape != v.shape or m.size < 2 or np.ptp(m) <= 0:
        raise ValueError("virtual_mass_fit: needs at least two different arrow masses")
    if not (np.all(np.isfinite(m)) and np.all(np.isfinite(v)) and np.all(v > 0)):
        raise ValueError("virtual_mass_fit: needs finite, positive speeds")
    slope, intercept = np.polyfit(m, 1.0 / v**2, 1)
    if not slope > 0:
        raise ValueError("virtual_mass_fit: the speeds do not fall with arrow mass")
    eta_A0, K0 = 0.5 / slope, intercept / slope
    scale = eta_A0
    upper = np.inf
    if stored_energy is not None and math.isfinite(stored_energy) and stored_energy > 0:
        upper = stored_energy / scale

    def resid(p):
        return np.sqrt(2.0 * p[0] * scale / np.maximum(m + p[1], 1e-30)) - v

    x_scale = [1.0, max(abs(K0), 1e-3)]
    lo_K = -0.999 * float(np.min(m))             # m + K stays positive
    start = [min(1.0, 0.999 * upper), min(max(K0, lo_K * 0.99), 1e3 * float(np.max(m)))]
    sol = least_squares(resid, start, x_scale=x_scale,
                        bounds=([1e-9, lo_K], [upper, np.inf]))
    at_bound = bool(math.isfinite(upper) and sol.x[0] >= upper * (1 - 1e-9))
    return VirtualMassFit(eta_A=float(sol.x[0] * scale), virtual_mass=float(sol.x[1]),
                          rms=float(np.sqrt(np.mean(sol.fun**2))), at_bound=at_bound)
