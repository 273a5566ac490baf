"""The computations of the chapter "The flexible string" (book/flexible_string.ipynb).

Each function returns plain numbers (ft/s, gr, fractions) that the chapter prints and the tests
assert; nothing here is needed by the model itself (:mod:`bowlib.models.flexible`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import units as u
from ..bow import Bow, loads, preset
from ..models import detailed as d

__all__ = ["VB_KL_385", "VB_KL_TABLE", "HICKMAN_1937", "convergence", "virtualbow_table",
           "virtualbow_random", "hickman_1937", "kooi_row", "recontact_sweep",
           "string_energy", "FLEX"]

FLEX = "flexible"

# VirtualBow 0.9.1 (finite elements: 20 limb, 25 string elements) on the KL bow with bowlib's
# conventions (the limb a thin layer of the same EI and mass per length, the string on the
# centre line, brace and draw from the centre line; string EA 1e6 N); the figures of issue 9.
VB_KL_385 = {20.0: 183.17, 52.5: 181.90, 105.0: 179.52, 210.0: 168.27}   # string gr -> ft/s
VB_KL_TABLE = {(105.0, 205.0): 210.1, (105.0, 340.0): 187.9, (105.0, 475.0): 165.7,
               (311.0, 205.0): 208.4, (311.0, 340.0): 175.3, (311.0, 475.0): 154.3}

# Hickman 1937: the arrow speed when the string went from 108 to 254 gr (ft/s).
HICKMAN_1937 = {"yew": (155.0, 148.0), "maple": (139.0, 130.0)}
HICKMAN_STRINGS_GR = (108.0, 254.0)


def _speeds(bows, masses, string_model, n=d.DEFAULT_N, **kw) -> np.ndarray:
    shots = d.shoot_many(bows, masses, n=n, record=False, string_model=string_model,
                         errors="return", **kw)
    return np.array([np.nan if isinstance(s, Exception) else s.arrow_speed / u.FPS
                     for s in shots])


@dataclass(frozen=True)
class FlexConvergence:
    """Arrow speed [ft/s] against bars, string segments and time step (KL)."""

    bars: dict            # n -> speed
    bars_order: list      # observed orders between successive doublings
    bars_reference: float  # Richardson extrapolation of the two finest
    segments: dict        # m -> speed (n = 16)
    time_step: dict       # cfl -> speed (n = 16)
    time_order: float
    energy_error: dict    # n -> energy balance error at exit


def convergence(bow: Bow | None = None, bars=(8, 16, 32, 64), segments=(2, 4, 8, 16, 32),
                cfls=(1.6, 0.8, 0.4)) -> FlexConvergence:
    bow = preset("kl") if bow is None else bow
    vb, ee = {}, {}
    for n in bars:
        m = d.simulate(bow, n=n, string_model=FLEX, record=False)
        vb[n] = m.shot.arrow_speed / u.FPS
        ee[n] = m.energy_error
    v = [vb[n] for n in bars]
    orders = [math.log2((v[i + 1] - v[i]) / (v[i + 2] - v[i + 1])) for i in range(len(v) - 2)]
    ref = v[-1] + (v[-1] - v[-2]) / 3.0
    vs = {m: d.shoot(bow, segments=m, string_model=FLEX).arrow_speed / u.FPS for m in segments}
    vt = {c: d.shoot(bow, cfl=c, string_model=FLEX).arrow_speed / u.FPS for c in cfls}
    t = [vt[c] for c in cfls]
    t_order = math.log2((t[1] - t[0]) / (t[2] - t[1]))
    return FlexConvergence(bars=vb, bars_order=orders, bars_reference=ref, segments=vs,
                           time_step=vt, time_order=t_order, energy_error=ee)


def virtualbow_table(n: int = 32, segments: int | None = None) -> list[dict]:
    """The KL figures of issue 9: VirtualBow 0.9.1 beside the flexible and straight strings
    (``n`` bars, ``segments`` per half string, EA 1e6 N as VirtualBow's)."""
    kl = preset("kl")
    cases = [(s, 385.0, v) for s, v in VB_KL_385.items()] + \
        [(s, a, v) for (s, a), v in VB_KL_TABLE.items()]
    bows = [kl.replace(string=dict(mass=s * u.GR, EA=1e6)) for s, _, _ in cases]
    masses = [a * u.GR for _, a, _ in cases]
    flex = _speeds(bows, masses, FLEX, n=n, segments=segments)
    straight = _speeds(bows, masses, "straight", n=n)
    return [{"string_gr": s, "arrow_gr": a, "virtualbow_fps": v, "flexible_fps": f,
             "straight_fps": st, "flexible_error": f / v - 1.0, "straight_error": st / v - 1.0}
            for (s, a, v), f, st in zip(cases, flex, straight)]


def virtualbow_random(path: str | Path, n: int = d.DEFAULT_N) -> list[dict]:
    """Random designs shot by VirtualBow 0.9.1 (the JSON file of tools/vb_flexible_refs.py)
    beside the flexible and straight strings (default resolution)."""
    data = json.loads(Path(path).read_text())
    rows = []
    for case in data["cases"]:
        bow = loads(case["bow_file"])
        masses = [a * u.GR for a in case["arrows_gr"]]
        if math.isinf(bow.string.EA):
            bow = bow.replace(string=dict(EA=1e6))      # VirtualBow's inextensible string
        flex = _speeds(bow, masses, FLEX, n=n)
        straight = _speeds(bow, masses, "straight", n=n)
        for a, v, f, s in zip(case["arrows_gr"], case["vb_speed_fps"], flex, straight):
            rows.append({"design": bow.name, "string_gr": bow.string.mass / u.GR,
                         "EA_lbf": bow.string.EA / u.LBF, "set_in": bow.limb.set / u.IN,
                         "arrow_gr": a, "virtualbow_fps": v, "flexible_fps": f,
                         "straight_fps": s, "flexible_error": f / v - 1.0,
                         "straight_error": s / v - 1.0})
    return rows


def hickman_1937(bow: Bow | None = None) -> dict:
    """Hickman's string-weight measurement with each string model.  His bows are not described
    beyond their speeds, so each is modelled as the KL bow with the arrow that gives his speed
    with the 108 gr string (flexible string); then the string goes to 254 gr."""
    from scipy.optimize import brentq
    bow = preset("kl") if bow is None else bow
    s0, s1 = HICKMAN_STRINGS_GR
    out = {}
    for wood, (v0, v1) in HICKMAN_1937.items():
        b0 = bow.replace(string=dict(mass=s0 * u.GR))

        def gap(a):
            return d.shoot(b0, a * u.GR, string_model=FLEX).arrow_speed / u.FPS - v0
        arrow = brentq(gap, 200.0, 2000.0, xtol=0.01)
        b1 = bow.replace(string=dict(mass=s1 * u.GR))
        row = {"arrow_gr": arrow, "measured": (v0, v1), "measured_ratio": v1 / v0}
        for model in (FLEX, "straight"):
            w0 = d.shoot(b0, arrow * u.GR, string_model=model).arrow_speed / u.FPS
            w1 = d.shoot(b1, arrow * u.GR, string_model=model).arrow_speed / u.FPS
            row[model] = (w0, w1, w1 / w0)
        out[wood] = row
    return out


def kooi_row(bow: Bow | None = None) -> dict:
    """What reconciles Kooi's .765 with each string model: the string mass (inextensible) or
    the string's EA (105 gr), as :func:`bowlib.paper.detailed_model.reconcile_kooi` finds it
    for the straight string."""
    from .detailed_model import KOOI
    bow = preset("kl") if bow is None else bow
    target = KOOI["efficiency"]
    out = {"target": target}
    for model in (FLEX, "straight"):
        b = bow.replace(string=dict(model=model))
        eff = d.shoot(b).efficiency
        m_s = d.match_efficiency(b, target, "string_mass", 105 * u.GR, 600 * u.GR)
        EA = d.match_efficiency(b, target, "string_EA", 3000 * u.LBF, 40000 * u.LBF)
        out[model] = {"efficiency": eff, "string_mass_gr": m_s / u.GR, "EA_lbf": EA / u.LBF}
    return out


def recontact_sweep(bow: Bow | None = None, arrows_gr=(80, 100, 125, 150, 200, 250, 300, 385),
                    EA: float = 1e6) -> list[dict]:
    """Arrow speeds with re-contact (the arrow may be caught again) and with the exit at the
    first loss of contact, KL with a 1e6 N string."""
    bow = preset("kl") if bow is None else bow
    b = bow.replace(string=dict(EA=EA))
    masses = [a * u.GR for a in arrows_gr]
    shots = d.shoot_many(b, masses, string_model=FLEX, record=False)
    first = d.shoot_many(b, masses, string_model=FLEX, record=False, recontact=False)
    return [{"arrow_gr": a, "speed_fps": s.arrow_speed / u.FPS,
             "first_loss_fps": f.arrow_speed / u.FPS, "recontacts": s.exit_state["recontacts"],
             "impact_loss": s.exit_state["impact_loss"] / s.stored_energy}
            for a, s, f in zip(arrows_gr, shots, first)]


def string_energy(bow: Bow, arrow_gr: float) -> dict:
    """Where the string's energy is at exit, flexible against straight: the string's kinetic
    energy (fraction of the stored energy), the string mass that would carry it at the arrow's
    speed (2 E / v², the "moving with the arrow" share), and the arrow's speed."""
    out = {}
    for model in (FLEX, "straight"):
        s = d.shoot(bow, arrow_gr * u.GR, string_model=model)
        E = s.energy_balance["string_kinetic"]
        out[model] = {"speed_fps": s.arrow_speed / u.FPS, "string_kinetic": E / s.stored_energy,
                      "limb_kinetic": s.energy_balance["limb_kinetic"] / s.stored_energy,
                      "efficiency": s.efficiency,
                      "moving_share": 2.0 * E / s.arrow_speed ** 2 / bow.string.mass}
    return out
