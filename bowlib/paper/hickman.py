"""The chapter "Hickman's model": the lever's parameters, statics and shot on the KL bow as
tables, with the closed forms that check the integration."""

from __future__ import annotations

import math

import pandas as pd

from .. import units as u
from ..bow import Bow
from ..models import hickman
from ..statics import draw_curve
from .tables import mixed

__all__ = ["parameters_table", "statics_table", "checks_table", "arrow_table"]


def parameters_table(bow: Bow, params: hickman.HickmanParams) -> pd.DataFrame:
    """Hickman's parameters for ``bow``: hinge, lever, spring, mass."""
    tab = params.table()
    return pd.DataFrame({"value": mixed([
        round(bow.limb_length / u.IN, 1), round(tab["hinge_in"], 1), round(tab["lever_in"], 1),
        round(tab["K_inlbf_rad"]), round(params.target_draw_weight / u.LBF, 2),
        round(tab["M_gr"]), round(tab["M_over_limb_mass"], 3)])},
        index=pd.Index(["working limb B1 [in]", "hinge, from the handle [in]", "lever [in]",
                        "spring K [in-lbf/rad]", "draw weight it is matched to [lbf]",
                        "mass M at the lever's end [gr]", "M / limb mass [–]"],
                       name="Hickman's model"))


def statics_table(bow: Bow, params: hickman.HickmanParams) -> pd.DataFrame:
    """Draw weight, stored energy and brace tension of the lever beside the exact statics."""
    hc = hickman.static_curve(bow, params)
    exact = draw_curve(bow)
    pairs = [("draw weight [lbf]", hc.draw_weight / u.LBF, exact.draw_weight / u.LBF, 2),
             ("stored energy [ft-lb]", hc.stored_energy / u.FTLB, exact.stored_energy / u.FTLB, 2),
             ("brace tension [lbf]", hc.tension[0] / u.LBF, exact.brace_tension / u.LBF, 1)]
    return pd.DataFrame({"Hickman's lever": mixed(round(a, d) for _, a, _, d in pairs),
                         "exact statics": mixed(round(b, d) for _, _, b, d in pairs),
                         "difference [%]": [round(100 * (a / b - 1), 1) + 0.0
                                            for _, a, b, _ in pairs]},
                        index=pd.Index([q for q, *_ in pairs], name="quantity"))


def checks_table(bow: Bow, params: hickman.HickmanParams, shot) -> pd.DataFrame:
    """The integrated shot beside its closed forms: the speed √(2A/M_as), the efficiency
    m_a/(m_a + m_s/3), the exit time by the energy quadrature and the exit tension."""
    lb = hickman.build(bow, params)
    Mas = shot.exit_state["M_as"]
    rows = [("arrow speed [ft/s]", shot.arrow_speed / u.FPS,
             math.sqrt(2 * shot.stored_energy / Mas) / u.FPS, "√(2A / M_as)", 2),
            ("efficiency [–]", shot.efficiency, shot.arrow_mass / Mas, "m_a / (m_a + m_s/3)", 4),
            ("exit time [ms]", 1e3 * shot.exit_time, 1e3 * hickman.exit_time_quadrature(lb, Mas),
             "quadrature ∫ dx / |ẋ|", 4),
            ("string tension at exit [lbf]", shot.exit_state["tension"] / u.LBF,
             hickman.exit_tension(lb, shot.arrow_speed) / u.LBF, "(M L² v²/(l b) + K A₀) / b", 1)]
    return pd.DataFrame({"integrated": mixed(round(a, d) for _, a, _, _, d in rows),
                         "closed form": mixed(round(b, d) for _, _, b, _, d in rows),
                         "formula": [f for *_, f, _ in rows]},
                        index=pd.Index([q for q, *_ in rows], name="quantity"))


def arrow_table(bow: Bow, params: hickman.HickmanParams,
                arrows_gr=(100, 200, 300, 385, 500, 700)) -> pd.DataFrame:
    """Hickman's model with arrows of several masses: speed, efficiency (= m_a/(m_a + m_s/3)),
    Kooi's virtual mass (a third of the string, whatever the arrow) and the string tension at
    exit, absolute and relative to the brace tension."""
    lb = hickman.build(bow, params)
    shots = [hickman.shoot(bow, arrow_mass=gr * u.GR, params=params, samples=3)
             for gr in arrows_gr]
    return pd.DataFrame({
        "arrow [gr]": list(arrows_gr),
        "speed [ft/s]": [round(s.arrow_speed / u.FPS, 1) for s in shots],
        "efficiency [–]": [round(s.efficiency, 3) for s in shots],
        "virtual mass [gr]": [round(s.virtual_mass / u.GR, 1) for s in shots],
        "tension at exit [lbf]": [round(s.exit_state["tension"] / u.LBF) for s in shots],
        "÷ brace tension": [round(s.exit_state["tension"] / lb.brace_tension, 1) for s in shots],
    }).set_index("arrow [gr]")
