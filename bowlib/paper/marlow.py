"""The chapter "Marlow's model": Marlow's example (Marlow 1981) reproduced on the KL bow — the
string stiffness that gives his 78 % and the energy left at exit, for both ways of counting the
string's kinetic energy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import units as u
from ..bow import Bow
from ..models import lumped, marlow
from ..shot import Shot

__all__ = ["MARLOW", "SWEEP_EA_LBF", "MarlowCase", "sweeps", "marlow_cases", "sweep_table",
           "split_table", "stiffness_table"]

# Marlow's example (Marlow 1981): energy at arrow exit, fractions of the stored energy, with the
# elastic string; with an inextensible one the efficiency is 0.92.
MARLOW = {"arrow": 0.78, "limb_kinetic": 0.11, "string_kinetic": 0.09, "potential": 0.02}
MARLOW_INEXTENSIBLE = 0.92

SWEEP_EA_LBF = np.geomspace(1500, 1e6, 41)     # the chapter's string stiffnesses [lbf]

_PARTS = {"arrow": "arrow (efficiency)", "limb_kinetic": "limb kinetic",
          "string_kinetic": "string kinetic", "potential": "potential"}


@dataclass(frozen=True)
class MarlowCase:
    """Marlow's 78 % on ``bow`` with one way of counting the string's inertia.

    ``roots`` are every stiffness [N] of the sweep's range that gives the efficiency; ``EA`` the
    stiffest of them (real strings are stiff), ``shot`` the shot there, ``stretch_brace`` and
    ``stretch_full`` the string's strain under the brace and full-draw tensions [-]."""

    string_inertia: str
    roots: tuple
    EA: float
    shot: Shot
    stretch_brace: float
    stretch_full: float


def sweeps(bow: Bow, EA_lbf=SWEEP_EA_LBF) -> dict:
    """Marlow's model over the string stiffnesses, for each way of counting the string's
    inertia (:data:`bowlib.models.lumped.STRING_INERTIA`)."""
    EA = np.asarray(EA_lbf, float) * u.LBF
    return {k: marlow.stiffness_sweep(bow, EA, string_inertia=k) for k in lumped.STRING_INERTIA}


def marlow_cases(bow: Bow, sweeps_: dict, efficiency: float = MARLOW["arrow"]) -> dict:
    """For each sweep, the stiffnesses that give Marlow's efficiency and the shot at the
    stiffest."""
    hp = marlow.parameters(bow)
    out = {}
    for k, sw in sweeps_.items():
        roots = tuple(marlow.stiffness_for_efficiency(bow, efficiency, sw, string_inertia=k))
        ea = max(roots)
        lb = marlow.build(bow, hp, EA=ea)
        out[k] = MarlowCase(k, roots, ea, marlow.shoot(bow, EA=ea, params=hp, string_inertia=k),
                            lb.brace_tension / ea, lb.full_tension / ea)
    return out


def sweep_table(sweeps_: dict) -> pd.DataFrame:
    """Efficiency at the softest and stiffest string of the sweep, and Hickman's limit."""
    any_sw = next(iter(sweeps_.values()))
    soft, stiff = any_sw.EA[0] / u.LBF, any_sw.EA[-1] / u.LBF
    return pd.DataFrame({
        f"efficiency, EA {soft:.0f} lbf": [round(sw.efficiency[0], 3) for sw in sweeps_.values()],
        f"efficiency, EA {stiff:.0f} lbf": [round(sw.efficiency[-1], 3)
                                            for sw in sweeps_.values()],
        "inextensible (Hickman)": [round(sw.inextensible_efficiency, 3)
                                   for sw in sweeps_.values()],
    }, index=pd.Index(list(sweeps_), name="string inertia"))


def split_table(cases: dict) -> pd.DataFrame:
    """Energy at arrow exit [% of the stored energy]: Marlow's beside bowlib's for each way of
    counting the string's inertia."""
    cols = {"Marlow 1981 [%]": [round(100 * MARLOW[k]) for k in _PARTS]}
    for name, c in cases.items():
        cols[f"bowlib, {name} string [%]"] = [
            round(100 * c.shot.energy_balance[k] / c.shot.stored_energy, 1) for k in _PARTS]
    return pd.DataFrame(cols, index=pd.Index(list(_PARTS.values()), name="energy at exit"))


def stiffness_table(cases: dict) -> pd.DataFrame:
    """Every stiffness that gives Marlow's 78 %, the one chosen, and the string's stretch
    there under the brace and the full-draw tensions."""
    return pd.DataFrame({
        "EA giving 78 % [lbf]": [", ".join(f"{r / u.LBF:.0f}" for r in c.roots)
                                 for c in cases.values()],
        "EA chosen [lbf]": [round(c.EA / u.LBF) for c in cases.values()],
        "stretch at brace [%]": [round(100 * c.stretch_brace, 2) for c in cases.values()],
        "stretch at full draw [%]": [round(100 * c.stretch_full, 2) for c in cases.values()],
    }, index=pd.Index(list(cases), name="string inertia"))
