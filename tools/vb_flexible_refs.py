"""Reference shots from VirtualBow 0.9.1 for the flexible string (not part of the package).

    python tools/vb_flexible_refs.py --vb /path/to/virtualbow --cases 10 --seed 9 --out FILE.json

Random designs around the KL bow (length, handle, brace, draw, width and thickness tables, E,
density, set or reflex, tip mass, string mass, elastic or inextensible string, a mass at the
string centre), three arrows each from 6 to 14 gr per lb of draw weight.  Each design is written
as a bowlib bow file, checked with bowlib's statics, and shot by VirtualBow with the runner
``vb.py`` (conventions matched to bowlib's: ``conv="bowlib"``, 20 limb and 25 string elements;
an inextensible string is VirtualBow's EA = 1e6 N).  VirtualBow is an outside reference: the
project's tests keep the numbers this writes as literal values and never run it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np


def designs(cases: int, seed: int):
    from bowlib import units as u
    from bowlib.bow import preset
    from bowlib.statics import draw_curve
    rng = np.random.default_rng(seed)
    kl = preset("kl")
    out = []
    while len(out) < cases:
        L = rng.uniform(62.0, 74.0)
        t0 = rng.uniform(0.52, 0.68)
        taper = rng.uniform(0.55, 1.0)
        w0 = rng.uniform(1.2, 1.7)
        wt = rng.uniform(0.35, 0.6)
        s_mid = rng.uniform(0.4, 0.75)
        elastic = rng.random() < 0.6
        bow = kl.replace(
            name=f"random-{len(out)}", length=L * u.IN, handle=rng.uniform(6.0, 10.0) * u.IN,
            brace=rng.uniform(5.5, 7.5) * u.IN, draw=rng.uniform(26.0, 29.0) * u.IN,
            limb=dict(s=(0.0, s_mid, 1.0), width=(w0 * u.IN, (0.5 * (w0 + wt)) * u.IN, wt * u.IN),
                      thickness=(t0 * u.IN, t0 * (0.5 + 0.5 * taper) * u.IN, t0 * taper * u.IN),
                      set=rng.uniform(-1.5, 2.0) * u.IN,
                      tip_mass=(rng.uniform(0.0, 15.0) if rng.random() < 0.5 else 0.0) * u.GR),
            material=dict(E=kl.material.E * rng.uniform(0.85, 1.2),
                          density=kl.material.density * rng.uniform(0.85, 1.2)),
            string=dict(mass=rng.uniform(50.0, 260.0) * u.GR,
                        EA=(rng.uniform(3000.0, 15000.0) * u.LBF) if elastic else math.inf,
                        centre_mass=(rng.uniform(0.0, 25.0) if rng.random() < 0.5 else 0.0)
                        * u.GR))
        try:
            c = draw_curve(bow)
        except Exception:
            continue
        W = c.draw_weight / u.LBF
        if not (20.0 < W < 80.0):
            continue
        gpp = np.sort(rng.uniform(6.0, 14.0, 3))
        out.append((bow, [float(round(g * W, 1)) for g in gpp]))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vb", required=True, help="folder of vb.py and virtualbow-slv")
    ap.add_argument("--cases", type=int, default=10)
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    sys.path.insert(0, a.vb)
    import vb
    from bowlib.bow import dumps
    rows = []
    for bow, arrows in designs(a.cases, a.seed):
        text = dumps(bow)
        r = vb.run(text, arrows)
        rows.append({"bow_file": text, "arrows_gr": arrows,
                     "vb_speed_fps": [s["speed_fps"] for s in r["shots"]],
                     "vb_draw_weight_lbf": r["draw_weight_lbf"],
                     "vb_stored_energy_ftlb": r["stored_energy_ftlb"]})
        print(bow.name, arrows, [round(s["speed_fps"], 2) for s in r["shots"]], flush=True)
        with open(a.out, "w") as f:
            json.dump({"source": "VirtualBow 0.9.1 via vb.py, conv=bowlib, 20 limb / 25 string "
                                 "elements", "seed": a.seed, "cases": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
