"""The chapter "Finding the missing physics": real measurements, diagnosed as far as they allow.

* :data:`HICKMAN_STRING` — Hickman's string-weight experiment (Archery: the technical side,
  "Effect of string weight on arrow velocity and efficiency of bows"): a 5 ft 8 in yew, a 6 ft
  lemonwood and a 5 ft 10 in maple bow in a shooting machine, strings of 12 to 30 strands of linen
  (108 to 254 gr), arrows of 280-680 gr, 26 in long, at full draw, a spark chronograph.  Published
  for each bow: the speed of a 400 gr arrow and the bow's efficiency with the 108 and the 254 gr
  string, and the rule that the arrow slows as if it were a third of the string's extra weight
  heavier.  The bows' dimensions and force-draw curves are not given.
* :func:`hickman_virtual_mass` — the virtual-mass analysis those numbers allow.
* :func:`hickman_diagnosis` — each bow modelled (a trapezoidal straight-limbed bow of its length
  storing the energy its numbers imply; the limb's shape is an assumption) and each of its two
  recordings diagnosed for internal friction: if the model's cost of string mass is right, both
  strings need the same friction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units as u

__all__ = ["HICKMAN_STRING", "HickmanBow", "hickman_virtual_mass", "hickman_design",
           "hickman_diagnosis"]


@dataclass(frozen=True)
class HickmanBow:
    name: str
    length_in: float
    speed_fps: tuple[float, float]       # 400 gr arrow, 108 gr and 254 gr string
    efficiency: tuple[float, float]      # the same two strings


HICKMAN_ARROW_GR = 400.0
HICKMAN_STRINGS_GR = (108.0, 254.0)
HICKMAN_DRAW_IN = 26.0
HICKMAN_STRING = (
    HickmanBow("yew", 68.0, (155.0, 148.0), (0.68, 0.62)),
    HickmanBow("lemonwood", 72.0, (142.0, 136.0), (0.62, 0.59)),
    HickmanBow("maple", 70.0, (139.0, 130.0), (0.67, 0.62)),
)


def _ke(speed_fps: float, mass_gr: float = HICKMAN_ARROW_GR) -> float:
    """Kinetic energy [J] of an arrow."""
    return 0.5 * mass_gr * u.GR * (speed_fps * u.FPS) ** 2


def hickman_virtual_mass():
    """Per bow: the stored energy the speed and efficiency imply (for each string), the virtual
    mass K = m (1/η − 1) for each string, and the extra virtual mass per grain of extra string —
    from the efficiencies, and from the speeds alone (with K of the light string) — beside
    Hickman's one third.  A DataFrame."""
    import pandas as pd
    rows = []
    ds = HICKMAN_STRINGS_GR[1] - HICKMAN_STRINGS_GR[0]
    m = HICKMAN_ARROW_GR
    for b in HICKMAN_STRING:
        A = [_ke(v) / e for v, e in zip(b.speed_fps, b.efficiency)]
        K = [m * (1.0 / e - 1.0) for e in b.efficiency]
        dK_speed = (m + K[0]) * ((b.speed_fps[0] / b.speed_fps[1]) ** 2 - 1.0)
        rows.append({"bow (Hickman)": b.name,
                     "speed 108 gr string [ft/s]": b.speed_fps[0],
                     "speed 254 gr string [ft/s]": b.speed_fps[1],
                     "stored energy, 108 gr string [ft-lb]": A[0] / u.FTLB,
                     "stored energy, 254 gr string [ft-lb]": A[1] / u.FTLB,
                     "virtual mass, 108 gr string [gr]": K[0],
                     "virtual mass, 254 gr string [gr]": K[1],
                     "extra K per gr of string, from efficiencies": (K[1] - K[0]) / ds,
                     "extra K per gr of string, from speeds": dK_speed / ds,
                     "Hickman's rule": 1.0 / 3.0})
    return pd.DataFrame(rows)


def hickman_design(b: HickmanBow, string_gr: float = HICKMAN_STRINGS_GR[0]):
    """A stand-in for one of Hickman's bows: a trapezoidal straight-limbed yew bow of its length
    (1.5 in wide at the riser, 0.5 in at the tips, circular-arc tiller, 6 in brace, 26 in draw)
    whose draw weight makes it store the energy the 108 gr string's speed and efficiency imply.
    The shape is an assumption: Hickman did not publish it."""
    from ..statics import draw_curve
    from .designs import trapezoid
    target = _ke(b.speed_fps[0]) / b.efficiency[0]
    trial = trapezoid(b.length_in, 1.5, 0.5, "yew", draw_weight_lbf=40.0,
                      draw_in=HICKMAN_DRAW_IN, string_gr=string_gr, name=f"Hickman {b.name}")
    weight = 40.0 * target / draw_curve(trial).stored_energy
    return trapezoid(b.length_in, 1.5, 0.5, "yew", draw_weight_lbf=round(weight, 2),
                     draw_in=HICKMAN_DRAW_IN, string_gr=string_gr, name=f"Hickman {b.name}")


def hickman_diagnosis(speed_sigma_fps: float = 1.0):
    """Per bow and string: the stand-in's lossless speed of the 400 gr arrow, the measured one,
    and the internal friction (hysteresis H, with its σ) the diagnosis fits to the recording
    (the stand-in's own force-draw curve, as Hickman's is not published, and three shots at the
    measured speed, ``speed_sigma_fps`` each).  A DataFrame; if the model's cost of string mass
    is right, a bow's two strings need the same H."""
    import pandas as pd

    from ..diagnose import diagnose
    from ..models import detailed
    from ..recording import from_dict
    from ..statics import draw_curve
    rows = []
    for b in HICKMAN_STRING:
        base = hickman_design(b)
        for string_gr, v in zip(HICKMAN_STRINGS_GR, b.speed_fps):
            bow = base.replace(string=dict(mass=string_gr * u.GR))
            draws = np.arange(np.ceil(bow.brace / u.IN + 0.5), HICKMAN_DRAW_IN + 1e-9, 1.0)
            curve = draw_curve(bow, draws=np.concatenate(([bow.brace], draws * u.IN)))
            rec = from_dict({
                "force_draw": {"draw_in": list(draws),
                               "force_lbf": list(curve.force[1:] / u.LBF)},
                "chronograph": {"arrow_gr": [HICKMAN_ARROW_GR] * 3, "speed_fps": [v] * 3},
                "uncertainty": {"force_lbf": 0.15, "speed_fps": speed_sigma_fps}})
            lossless = detailed.shoot(bow, arrow_mass=HICKMAN_ARROW_GR * u.GR).arrow_speed
            d = diagnose(bow, rec, effects=["hysteresis"])
            c = next(c for c in d.candidates if c.effect == "hysteresis")
            rows.append({"bow (Hickman)": b.name, "string [gr]": string_gr,
                         "draw weight of the stand-in [lbf]": curve.draw_weight / u.LBF,
                         "model, lossless [ft/s]": lossless / u.FPS,
                         "measured [ft/s]": v,
                         "verdict": d.verdict,
                         "hysteresis H": c.parameters["hysteresis"],
                         "H sigma": c.parameters["hysteresis_sigma"]})
    return pd.DataFrame(rows)
