"""The diagnosis's speed model error, re-derived: what two independent simulators differ by.

    python -m bowlib.check.model_error [--designs 12] [--seed 0]

A diagnosis must not take for physics what one simulator of a bow differs from another by: the
string (straight or flexible), the discretisation, the exit rule.  This module measures it: for
the blind trial's designs (:func:`bowlib.check.trial._design`, the same random family) and arrows
of 7 to 16 gr/lb, the relative difference between the detailed model's arrow speed, computed as
the diagnosis computes it (its defaults; Richardson-extrapolated from its default bar count and
twice that), and the independent mass-spring solver's (:mod:`bowlib.check.mass_spring`: 24 bars,
a flexible 12-segment string).  Their rms is the 1σ model error of an arrow's speed;
:data:`bowlib.diagnose.MODEL_SPEED_ERROR` should be no smaller (it is set to this rms rounded
up).  Re-run it whenever the detailed model's defaults change (e.g. a flexible string as the
default) and update the constant with what it prints.  The mass-spring solver has no re-contact
of arrow and string, so lighter arrows than 7 gr/lb may leave it early: they are not used.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

from .. import units as u

__all__ = ["SpeedModelError", "speed_model_error", "ARROWS_GPP", "main"]

ARROWS_GPP = (7.0, 10.0, 13.0, 16.0)


@dataclass(frozen=True)
class SpeedModelError:
    """Relative differences (mass-spring − detailed) / detailed of every design and arrow."""

    differences: np.ndarray      # (designs, arrows)
    designs: tuple[str, ...]
    arrows_gr: np.ndarray        # (designs, arrows)

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.differences ** 2)))

    @property
    def max(self) -> float:
        return float(np.max(np.abs(self.differences)))

    @property
    def mean(self) -> float:
        return float(np.mean(self.differences))


def speed_model_error(designs: int = 12, seed: int = 0) -> SpeedModelError:
    """Measure the speed difference between the two simulators on ``designs`` random designs."""
    from ..models import detailed
    from ..statics import draw_curve
    from .mass_spring import mass_spring_many
    from .trial import _design
    n = detailed.DEFAULT_N
    diffs, names, arrows = [], [], []
    for i in range(designs):
        bow = _design(np.random.default_rng(seed + i))
        weight = draw_curve(bow).draw_weight / u.LBF
        ms = [round(g * weight / 5) * 5 * u.GR for g in ARROWS_GPP]
        v1, v2 = ([s.arrow_speed for s in detailed.shoot_many([bow] * len(ms), ms, n=k,
                                                                record=False)]
                  for k in (n, 2 * n))
        vd = np.array(v2) + (np.array(v2) - np.array(v1)) / 3.0
        vm = np.array([s.arrow_speed for s in mass_spring_many([bow] * len(ms), ms, n=24,
                                                               string_segments=12)])
        diffs.append((vm - vd) / vd)
        names.append(f"{bow.name} {bow.length / u.IN:.0f} in, {weight:.0f} lbf")
        arrows.append(np.array(ms) / u.GR)
    return SpeedModelError(np.array(diffs), tuple(names), np.array(arrows))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="the diagnosis's speed model error, re-derived")
    p.add_argument("--designs", type=int, default=12)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    from ..diagnose import MODEL_SPEED_ERROR
    r = speed_model_error(args.designs, args.seed)
    for name, a, d in zip(r.designs, r.arrows_gr, r.differences):
        print(f"{name:28s} " + "  ".join(f"{m:.0f} gr {100 * x:+.2f} %" for m, x in zip(a, d)))
    print(f"mass-spring vs detailed over {r.differences.size} shots: rms {100 * r.rms:.2f} %, "
          f"mean {100 * r.mean:+.2f} %, max {100 * r.max:.2f} %; "
          f"diagnose.MODEL_SPEED_ERROR = {100 * MODEL_SPEED_ERROR:.2f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
