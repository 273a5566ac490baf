"""Bow designs of the paper's design studies, and the woods they are made of.

A *trapezoidal* bow has straight limbs whose width falls linearly from the riser (handle end) to
the tip; its thickness follows either the circular-arc tiller rule (w·t³ ∝ 1 − s, so a tip force
bends the limb in a circular arc) or is constant, and is scaled to reach a target draw weight at
the draw length.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import units as u
from ..bow import Arrow, Bow, Limb, Material, String, validate
from ..statics import scale_to_draw_weight

__all__ = ["WOODS", "Wood", "trapezoid"]


@dataclass(frozen=True)
class Wood:
    """A bow wood: modulus E [Pa] and density [kg/m³], with where the numbers come from."""

    name: str
    E: float
    density: float
    source: str

    def material(self) -> Material:
        return Material(E=self.E, density=self.density)


WOODS = {
    "yew": Wood("yew", 1.46e6 * u.PSI, 43.0 * u.LB_FT3,
                "the paper's KL bow (Klopsteg): E = 1.46 million psi, 43 lb/ft³"),
    # USDA Wood Handbook, shagbark hickory at 12 % moisture: MOE 2.16 million psi, specific
    # gravity 0.72 (oven-dry weight, volume at 12 %); density = 0.72 * 1.12 * 62.43 lb/ft³.
    "hickory": Wood("hickory", 2.16e6 * u.PSI, 0.72 * 1.12 * 62.43 * u.LB_FT3,
                    "USDA Wood Handbook, shagbark hickory at 12 % moisture: E = 2.16 million "
                    "psi, specific gravity 0.72 (50.3 lb/ft³ at 12 % moisture)"),
}

# Circular-arc tillering makes the ideal thickness vanish at the tip; a real tip keeps some wood
# for the string nock.  bowlib keeps the thickness at least this fraction of the riser thickness
# (it binds only in the last few per cent of the limb; the design-study chapter shows the effect).
TIP_THICKNESS_FRACTION = 0.25


def trapezoid(length_in: float, riser_width_in: float, tip_width_in: float, wood: str | Wood,
              draw_weight_lbf: float = 40.0, *, handle_in: float = 8.0, brace_in: float = 6.0,
              draw_in: float = 28.0, tiller: str = "circular-arc", string_gr: float = 105.0,
              arrow_gr: float = 400.0, tip_thickness_fraction: float = TIP_THICKNESS_FRACTION,
              name: str | None = None) -> Bow:
    """A straight-limbed bow with trapezoidal width, scaled to ``draw_weight_lbf`` at ``draw_in``.

    Parameters
    ----------
    length_in, riser_width_in, tip_width_in : float
        Overall length, width at the riser and at the tips [in].
    wood : str or Wood
        A key of :data:`WOODS` or a :class:`Wood`.
    tiller : str
        ``"circular-arc"`` (w·t³ ∝ 1 − s) or ``"constant"`` thickness.
    """
    if isinstance(wood, str):
        if wood not in WOODS:
            raise ValueError(f"wood: unknown wood {wood!r}; woods: {', '.join(WOODS)}")
        wood = WOODS[wood]
    if tiller not in ("circular-arc", "constant"):
        raise ValueError(f"tiller: expected 'circular-arc' or 'constant', got {tiller!r}")
    t0 = 0.5 * u.IN     # a first guess; scaled below
    if tiller == "circular-arc":
        limb = Limb(s=(0.0, 1.0), width=(riser_width_in * u.IN, tip_width_in * u.IN),
                    thickness=None, thickness_rule="circular-arc", thickness_at_handle=t0,
                    thickness_min=tip_thickness_fraction * t0)
    else:
        limb = Limb(s=(0.0, 1.0), width=(riser_width_in * u.IN, tip_width_in * u.IN),
                    thickness=(t0, t0))
    bow = Bow(name=name or f"{length_in:g} in {wood.name}, {riser_width_in:g}/{tip_width_in:g} in "
              f"{tiller}", length=length_in * u.IN, handle=handle_in * u.IN,
              brace=brace_in * u.IN, draw=draw_in * u.IN, limb=limb, material=wood.material(),
              string=String(mass=string_gr * u.GR), arrow=Arrow(mass=arrow_gr * u.GR))
    validate(bow)
    return scale_to_draw_weight(bow, draw_weight_lbf * u.LBF)


def riser_thickness(bow: Bow) -> float:
    """Thickness at the riser end of the working limb [m]."""
    return float(bow.limb.thickness_at(0.0))
