"""Cross sections of the working limb and its small-deflection response (the paper's appendix).

All lengths along the limb are arc length ``s`` [m] from the handle end (0) to the tip
(``bow.limb_length``), unless a function says it takes the fraction ``s / L1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bow import Bow, layered_reference

__all__ = ["EI", "rhoA", "limb_mass", "SmallDeflection", "small_deflection", "grid"]


def grid(bow: Bow, n: int = 2001) -> np.ndarray:
    """``n`` evenly spaced arc lengths from the handle end to the tip [m]."""
    return np.linspace(0.0, bow.limb_length, n)


def EI(bow: Bow, s: np.ndarray) -> np.ndarray:
    """Bending stiffness E·w·t³/12 [N m²] at arc lengths ``s`` [m] (rectangular section).

    A layered limb (``[[limb.layers]]``): the exact stiffness of the layered rectangular section
    about its neutral axis (:meth:`bowlib.bow.Limb.layer_section`), times
    ``material.E / layered_reference(limb)[0]`` (1 unless the modulus was scaled)."""
    frac = np.asarray(s, dtype=float) / bow.limb_length
    if bow.limb.thickness_rule == "layers":
        E_ref, _ = layered_reference(bow.limb)
        return bow.limb.layer_section(frac)[0] * (bow.material.E / E_ref)
    w = bow.limb.width_at(frac)
    t = bow.limb.thickness_at(frac)
    return bow.material.E * w * t**3 / 12.0


def rhoA(bow: Bow, s: np.ndarray) -> np.ndarray:
    """Mass per unit length ρ·w·t [kg/m] at arc lengths ``s`` [m] (layers: the sum of the
    layers', times ``material.density / layered_reference(limb)[1]``)."""
    frac = np.asarray(s, dtype=float) / bow.limb_length
    if bow.limb.thickness_rule == "layers":
        _, rho_ref = layered_reference(bow.limb)
        return bow.limb.layer_section(frac)[1] * (bow.material.density / rho_ref)
    return bow.material.density * bow.limb.width_at(frac) * bow.limb.thickness_at(frac)


def thickness(bow: Bow, s: np.ndarray) -> np.ndarray:
    """Thickness [m] at arc lengths ``s`` [m]."""
    return bow.limb.thickness_at(np.asarray(s, dtype=float) / bow.limb_length)


def outer_fibre(bow: Bow, s: np.ndarray) -> np.ndarray:
    """Distance from the neutral axis to the farther surface [m] at arc lengths ``s`` [m]
    (half the thickness unless layered)."""
    return bow.limb.outer_fibre(np.asarray(s, dtype=float) / bow.limb_length)


def limb_mass(bow: Bow, n: int = 4001) -> float:
    """Mass of one working limb [kg], without the tip mass."""
    s = grid(bow, n)
    return float(np.trapezoid(rhoA(bow, s), s))


@dataclass(frozen=True)
class SmallDeflection:
    """Response of the straight limb, clamped at the handle, to a small force perpendicular to it
    at the tip (the appendix's integrals).

    Attributes
    ----------
    s : ndarray
        Arc length [m].
    x2 : ndarray
        Curvature F·(L1 − s)/EI(s) [1/m].
    x1 : ndarray
        Slope ∫x2 [-].
    x : ndarray
        Deflection perpendicular to the limb line ∫x1 [m].
    y : ndarray
        Position along the limb line ∫√(1 − x1²) [m].  (The paper prints x inside the root; the
        integrand must be the slope x1, since dy/ds = cos(angle) = √(1 − slope²).)
    force : float
        The tip force [N].
    """

    s: np.ndarray
    x2: np.ndarray
    x1: np.ndarray
    x: np.ndarray
    y: np.ndarray
    force: float

    @property
    def tip_deflection(self) -> float:
        """x at the tip [m] (the appendix's ``x(L30)``)."""
        return float(self.x[-1])

    @property
    def compliance(self) -> float:
        """Tip deflection per unit tip force [m/N]."""
        return self.tip_deflection / self.force


def _cumtrapz(f: np.ndarray, s: np.ndarray) -> np.ndarray:
    out = np.zeros_like(f)
    out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s))
    return out


def small_deflection(bow: Bow, force: float = 1.0, n: int = 4001) -> SmallDeflection:
    """Small-deflection response of one limb to a tip force ``force`` [N] perpendicular to it.

    Integrated with the trapezoidal rule on ``n`` points (error O(n⁻²)).
    """
    s = grid(bow, n)
    x2 = force * (bow.limb_length - s) / EI(bow, s)
    x1 = _cumtrapz(x2, s)
    x = _cumtrapz(x1, s)
    y = _cumtrapz(np.sqrt(np.clip(1.0 - x1**2, 0.0, None)), s)
    return SmallDeflection(s=s, x2=x2, x1=x1, x=x, y=y, force=float(force))
