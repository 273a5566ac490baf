"""A blind trial of the diagnosis: recordings simulated with concealed effects, diagnosed blind.

    python -m bowlib.trial --cases 100 --seed 2026 --out book/data/blind_trial.json

Each case draws a bow design (the KL bow or a trapezoidal yew or hickory bow of random length,
widths, draw weight, brace, draw and tiller), a concealed truth — ``none``, one effect, or two at
once — and its strengths, a modulus off the file's by up to ±5 %, the nuisances a bowyer knows
only roughly (the real brace height up to ±1/16 in off the file's, the limb's density up to ±3 %),
and realistic noise (0.15 lbf per force reading, 0.7 ft/s per speed).  The static curves come from
bowlib's statics; the arrow speeds from one of **two different simulators**, half the cases each:

* ``detailed``: the detailed model at 48 bars per limb (the diagnosis uses 16 and 32);
* ``mass-spring``: bowlib's independent Cartesian mass-spring solver
  (:mod:`bowlib.check.mass_spring`, 24 bars, a *flexible* 12-segment string, explicit time
  stepping; it shares no dynamics code with the detailed model).  It has no re-contact of string
  and arrow, so a light arrow may leave it early: its recordings use arrows from 7 gr/lb only.
  It has no hysteresis either: this module emulates rate-independent friction there in its own
  way — the limb unloads from the drawn shape with every joint stiffness (1 − H) times the
  loading one, i.e. the shot of a bow of modulus (1 − H)·E — which is the detailed model's law
  without its reversal of friction after exit.

Every effect is applied by this module's own code on the bow-file level; :mod:`bowlib.diagnose`
never imports this module and this module uses nothing of the diagnosis to make a recording.
The diagnosis gets only the nominal design file and the recording.

Scoring: a verdict is right when the diagnosis's ``effects`` are exactly the concealed ones; for a
recording without a let-down curve the two kinds of internal friction (``hysteresis``,
``damping``) count as one (the diagnosis says it cannot tell them apart then, and names the
let-down as the measurement that would).  The results hold every case (truth, verdict, fitted
parameters with their σ), the confusion matrix, the rates, and the coverage: how often the fitted
parameters are within 2σ of the truth for the right verdicts.

Results are written only when asked (``--out``); without it the summary is printed.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path

import numpy as np

from .. import units as u
from ..bow import Bow, preset
from ..bow import dumps as bow_dumps
from ..bow import loads as bow_loads
from ..recording import from_dict

__all__ = ["SINGLES", "PAIRS", "SPECS", "SIMULATORS", "make_case", "run_trial", "summarise",
           "main", "PARAMETER_KEYS"]

SINGLES = ("hysteresis", "damping", "string_elasticity", "string_mass", "limb_set")
PAIRS = (("hysteresis", "string_mass"), ("hysteresis", "string_elasticity"),
         ("hysteresis", "limb_set"), ("damping", "string_mass"), ("damping", "limb_set"),
         ("string_mass", "limb_set"), ("string_elasticity", "limb_set"),
         ("string_mass", "string_elasticity"))
# one cycle of 20 truths: (effects, let-down recorded: True / False / None = at random)
SPECS = ((((), None),) * 2
         + tuple(((e,), None) for e in SINGLES if e != "damping") * 2
         + ((("damping",), True), (("damping",), False))
         + tuple((p, None) for p in PAIRS))
SIMULATORS = ("detailed", "mass-spring")
FRICTION = ("hysteresis", "damping")
FORCE_NOISE_LBF = 0.15
SPEED_NOISE_FPS = 0.7
ARROWS_GPP = {"detailed": (5.0, 7.0, 10.0, 13.0, 16.0), "mass-spring": (7.0, 10.0, 13.0, 16.0)}
SHOTS_PER_ARROW = 3
GENERATION_N = 48      # bars per limb of the detailed model's recordings
MASS_SPRING_N = 24
MASS_SPRING_SEGMENTS = 12
BRACE_OFF_IN = 1.0 / 16.0
DENSITY_OFF = 0.03
E_OFF = 0.05
# the diagnosis's parameter for each effect (and the truth's key for it)
PARAMETER_KEYS = {"hysteresis": "hysteresis", "damping": "damping_ratio",
                  "string_elasticity": "brace_strain", "string_mass": "extra_string_mass_gr",
                  "limb_set": "set_in"}


def _design(rng: np.random.Generator) -> Bow:
    """A nominal design: the KL bow or a trapezoidal bow of random proportions."""
    from ..paper.designs import trapezoid
    if rng.random() < 0.3:
        bow = preset("kl")
        return bow.replace(brace=float(rng.uniform(5.5, 7.0)) * u.IN)
    length = float(rng.choice([60.0, 64.0, 66.0, 68.0, 72.0]))
    riser = float(rng.uniform(1.25, 2.0)) * (72.0 / length) ** 1.5
    return trapezoid(length, round(riser, 2), round(float(rng.uniform(0.4, 0.7)), 2),
                     str(rng.choice(["yew", "hickory"])),
                     draw_weight_lbf=round(float(rng.uniform(35, 55))),
                     brace_in=round(float(rng.uniform(5.5, 7.0)), 2),
                     draw_in=float(rng.choice([26.0, 27.0, 28.0])),
                     tiller=str(rng.choice(["circular-arc", "constant"])),
                     string_gr=round(float(rng.uniform(80, 140))), name="trial")


def _conceal(bow: Bow, effect: str, rng: np.random.Generator) -> tuple[Bow, dict]:
    """The real bow: the design with one concealed effect (this module's own implementation)."""
    from ..statics import brace
    R = dataclasses.replace
    if effect == "hysteresis":
        h = float(rng.uniform(0.04, 0.20))
        return R(bow, material=R(bow.material, hysteresis=h)), {"hysteresis": h}
    if effect == "damping":
        z = float(rng.uniform(0.04, 0.15))
        return R(bow, material=R(bow.material, damping=z)), {"damping_ratio": z}
    if effect == "string_elasticity":
        ea = float(np.exp(rng.uniform(np.log(2000.0), np.log(8000.0)))) * u.LBF
        # the strain under the brace tension of the bow with an inextensible string
        strain = brace(R(bow, string=R(bow.string, EA=float("inf")))).tension / ea
        return R(bow, string=R(bow.string, EA=ea)), {"EA_lbf": ea / u.LBF,
                                                     "brace_strain": strain}
    if effect == "string_mass":
        extra = float(rng.uniform(50.0, 160.0)) * u.GR
        return R(bow, string=R(bow.string, mass=bow.string.mass + extra)), \
            {"extra_string_mass_gr": extra / u.GR}
    if effect == "limb_set":
        mag = float(rng.uniform(0.75, 2.5))
        s = mag if rng.random() < 0.7 else -mag
        s = min(s, 0.6 * bow.brace / u.IN)
        return R(bow, limb=R(bow.limb, set=s * u.IN)), {"set_in": s}
    raise ValueError(f"effect: unknown {effect!r}")


def _speeds(real: Bow, arrows: list[float], simulator: str) -> list[float]:
    """Arrow speeds [m/s] of the real bow by one of the two simulators."""
    R = dataclasses.replace
    if simulator == "detailed":
        from ..models import detailed
        shots = detailed.shoot_many([real] * len(arrows), arrows, n=GENERATION_N, record=False)
        return [s.arrow_speed for s in shots]
    from .mass_spring import mass_spring_many
    H = real.material.hysteresis
    shooter = real
    if H > 0:
        # rate-independent friction, emulated: the limb unloads with (1 - H) times the loading
        # stiffness from the drawn shape
        shooter = R(real, material=R(real.material, E=real.material.E * (1.0 - H),
                                     hysteresis=0.0))
    shots = mass_spring_many([shooter] * len(arrows), arrows, n=MASS_SPRING_N,
                             string_segments=MASS_SPRING_SEGMENTS)
    return [s.arrow_speed for s in shots]


def make_case(seed: int, effects=None, simulator: str = "detailed",
              letdown: bool | None = None) -> dict:
    """One case: the nominal design file, the recording, and the concealed truth.

    ``effects``: a tuple of concealed effects (empty: none; a string is one effect; None: drawn
    from :data:`SPECS`); ``simulator``: one of :data:`SIMULATORS`; ``letdown``: whether the
    recording has a let-down curve (None: at random)."""
    from ..statics import draw_curve, letdown_curve
    if simulator not in SIMULATORS:
        raise ValueError(f"simulator: one of {', '.join(SIMULATORS)}, got {simulator!r}")
    R = dataclasses.replace
    rng = np.random.default_rng(seed)
    nominal = _design(rng)
    if effects is None:
        effects, letdown = SPECS[int(rng.integers(len(SPECS)))]
    if isinstance(effects, str):
        effects = () if effects == "none" else (effects,)
    effects = tuple(effects)
    e_factor = float(rng.uniform(1 - E_OFF, 1 + E_OFF))
    brace_off = float(rng.uniform(-BRACE_OFF_IN, BRACE_OFF_IN))
    density = float(rng.uniform(1 - DENSITY_OFF, 1 + DENSITY_OFF))
    real = R(nominal, brace=nominal.brace + brace_off * u.IN,
             material=R(nominal.material, E=nominal.material.E * e_factor,
                        density=nominal.material.density * density))
    strength: dict = {}
    for e in effects:
        real, s = _conceal(real, e, rng)
        strength.update(s)
    with_letdown = bool(rng.random() < 0.5) if letdown is None else bool(letdown)
    start = np.ceil(nominal.brace / u.IN + 0.5)
    draws = np.arange(start, nominal.draw / u.IN + 1e-9, 1.0) * u.IN
    grid = np.concatenate(([real.brace], draws))
    curve = draw_curve(real, draws=grid)
    force = curve.force[1:] + rng.normal(0, FORCE_NOISE_LBF, draws.size) * u.LBF
    data = {"force_draw": {"draw_in": list(draws / u.IN), "force_lbf": list(force / u.LBF)}}
    ld_noise = rng.normal(0, FORCE_NOISE_LBF, draws.size) * u.LBF
    if with_letdown:
        ld = letdown_curve(curve)[1:] + ld_noise
        data["let_down"] = {"draw_in": list(draws[::-1] / u.IN),
                            "force_lbf": list(ld[::-1] / u.LBF)}
    weight_lbf = round(draw_curve(nominal).draw_weight / u.LBF)
    gpp = ARROWS_GPP[simulator]
    masses = np.repeat([round(g * weight_lbf / 5) * 5 for g in gpp], SHOTS_PER_ARROW)
    arrows = [m * u.GR for m in masses[::SHOTS_PER_ARROW]]
    speeds = np.repeat([v / u.FPS for v in _speeds(real, arrows, simulator)], SHOTS_PER_ARROW)
    speeds = speeds + rng.normal(0, SPEED_NOISE_FPS, speeds.size)
    data["chronograph"] = {"arrow_gr": [float(m) for m in masses], "speed_fps": list(speeds)}
    data["uncertainty"] = {"force_lbf": FORCE_NOISE_LBF, "speed_fps": SPEED_NOISE_FPS}
    return {"seed": seed, "bow_file": bow_dumps(nominal), "recording": data,
            "simulator": simulator,
            "truth": {"effects": list(effects), "label": label(effects), "E_factor": e_factor,
                      "brace_offset_in": brace_off, "density_factor": density, **strength}}


def label(effects) -> str:
    """The name of a set of effects: ``none``, ``a``, or ``a+b`` (in SINGLES order)."""
    effects = sorted(set(effects), key=lambda e: SINGLES.index(e) if e in SINGLES else 99)
    return "+".join(effects) or "none"


def _diagnose_case(case: dict) -> dict:
    from ..diagnose import diagnose
    t0 = time.perf_counter()
    d = diagnose(bow_loads(case["bow_file"]), from_dict(case["recording"]))
    out = dict(case)
    final = d.candidates[0] if d.verdict != "mismatch" else None
    out.update({
        "verdict": d.verdict, "effects": list(d.effects), "explained": d.explained,
        "ambiguous": list(d.ambiguous),
        "label": "mismatch" if d.verdict == "mismatch" else label(d.effects),
        "scores": {c.effect: c.score for c in d.candidates},
        "parameters": final.parameters if final is not None else {},
        "calibrated": d.calibrated, "goodness_of_fit": d.goodness_of_fit,
        "fit_before": d.fit_before, "fit_after": d.fit_after,
        "worst_mismatch": d.mismatch.get("worst", {}), "explanation": d.explanation,
        "seconds": time.perf_counter() - t0})
    return out


def _friction_blind(effects, letdown: bool) -> frozenset:
    """Effects as they can be told apart: without a let-down both friction kinds are one."""
    return frozenset(("friction" if (e in FRICTION and not letdown) else e) for e in effects)


def is_right(c: dict) -> bool:
    if c["verdict"] == "mismatch":
        return False
    ld = "let_down" in c["recording"]
    return _friction_blind(c["effects"], ld) == _friction_blind(c["truth"]["effects"], ld)


def covered(c: dict) -> dict:
    """For a right verdict: is each fitted parameter within 2σ of the truth?  (Only for the
    effects named as concealed: a friction of the other kind, without let-down, has no
    comparable parameter.)"""
    out = {}
    for e in c["truth"]["effects"]:
        if e not in c["effects"]:
            continue
        key = PARAMETER_KEYS[e]
        fit, sig = c["parameters"].get(key), c["parameters"].get(key + "_sigma")
        if fit is None or sig is None:
            continue
        out[e] = {"fit": fit, "sigma": sig, "truth": c["truth"][key],
                  "within_2sigma": bool(abs(fit - c["truth"][key]) <= 2 * sig)}
    return out


def summarise(cases: list[dict]) -> dict:
    """Confusion matrix (truth label -> verdict label counts), the rates the issue sets targets
    for, and the coverage of the fitted parameters."""
    truths = sorted({c["truth"]["label"] for c in cases},
                    key=lambda t: (t.count("+"), t != "none", t))
    labels = sorted({c["label"] for c in cases} | set(truths),
                    key=lambda t: (t == "mismatch", t.count("+"), t != "none", t))
    conf = {t: {v: 0 for v in labels} for t in truths}
    for c in cases:
        conf[c["truth"]["label"]][c["label"]] += 1
    kind = lambda c: ("none", "single", "pair")[len(c["truth"]["effects"])]
    groups = {k: [c for c in cases if kind(c) == k] for k in ("none", "single", "pair")}
    rate = lambda xs: (sum(xs) / len(xs)) if xs else float("nan")
    right = [c for c in cases if is_right(c)]
    cov = [covered(c) for c in right if c["truth"]["effects"]]
    cov = [x for x in cov if x]
    per_sim = {}
    for sim in SIMULATORS:
        sel = [c for c in cases if c["simulator"] == sim]
        if sel:
            per_sim[sim] = {"cases": len(sel), "right": sum(is_right(c) for c in sel)}
    none = groups["none"]
    accused = sum(1 for c in none if c["label"] != "none")
    return {
        "labels": labels, "confusion": conf, "cases": len(cases),
        "accuracy": rate([is_right(c) for c in cases]),
        "singles": len(groups["single"]),
        "singles_right": rate([is_right(c) for c in groups["single"]]),
        "pairs": len(groups["pair"]),
        "pairs_both_named": rate([is_right(c) for c in groups["pair"]]),
        "pairs_one_named": rate([bool(set(c["effects"]) & set(c["truth"]["effects"]))
                                 for c in groups["pair"]]),
        "none_cases": len(none), "none_wrongly_accused": accused,
        "false_accusation_rate": accused / len(none) if none else 0.0,
        "not_explained": sum(1 for c in cases if not c["explained"]),
        "mismatch": sum(1 for c in cases if c["verdict"] == "mismatch"),
        "coverage_cases": len(cov),
        "coverage_2sigma": rate([all(v["within_2sigma"] for v in x.values()) for x in cov]),
        "coverage_2sigma_per_parameter": rate([v["within_2sigma"] for x in cov
                                               for v in x.values()]),
        "E_within_2sigma": rate([abs(c["calibrated"]["E_factor"] - c["truth"]["E_factor"])
                                 <= 2 * c["calibrated"]["E_factor_sigma"] for c in right]),
        "per_simulator": per_sim,
        "seconds_per_diagnosis": float(np.mean([c["seconds"] for c in cases])) if cases
        else float("nan")}


def trial_specs(cases: int, seed: int) -> list[tuple]:
    """The cases of a trial: the 20 truths of :data:`SPECS` in turn, the simulator alternating
    (and swapping between rounds of 20, so every truth meets both)."""
    out = []
    for i in range(cases):
        effects, letdown = SPECS[i % len(SPECS)]
        sim = SIMULATORS[(i + i // len(SPECS)) % 2]
        out.append((seed + i, effects, sim, letdown))
    return out


def run_trial(cases: int = 100, seed: int = 2026, executor: Executor | None = None,
              progress: bool = True, specs: list[tuple] | None = None) -> dict:
    """Make the recordings of :func:`trial_specs` (or the given ``specs``: tuples of
    :func:`make_case`'s arguments) and diagnose them blind, in parallel."""
    specs = trial_specs(cases, seed) if specs is None else list(specs)
    own = executor is None
    ex = executor or ProcessPoolExecutor(max_workers=2)
    try:
        made = list(ex.map(_make, specs))
        results = []
        for i, r in enumerate(ex.map(_diagnose_case, made)):
            results.append(r)
            if progress:
                print(f"\r  diagnosed {i + 1}/{len(specs)}", end="", file=sys.stderr,
                      flush=True)
        if progress:
            print(file=sys.stderr)
    finally:
        if own:
            ex.shutdown()
    return {"config": {"cases": len(specs), "seed": seed,
                       "specs": [[list(e), ld] for e, ld in SPECS],
                       "simulators": list(SIMULATORS),
                       "force_noise_lbf": FORCE_NOISE_LBF, "speed_noise_fps": SPEED_NOISE_FPS,
                       "arrows_gpp": {k: list(v) for k, v in ARROWS_GPP.items()},
                       "shots_per_arrow": SHOTS_PER_ARROW,
                       "E_off": E_OFF, "brace_off_in": BRACE_OFF_IN, "density_off": DENSITY_OFF,
                       "command": f"python -m bowlib.trial --cases {len(specs)} --seed {seed}"},
            "summary": summarise(results), "cases": results}


def _make(spec):
    return make_case(*spec)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="blind trial of the diagnosis")
    p.add_argument("--cases", type=int, default=100)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--out", default=None,
                   help="write the results (JSON) here, e.g. book/data/blind_trial.json; "
                   "without it nothing is written")
    args = p.parse_args(argv)
    if args.cases < 1:
        p.error("--cases: need at least 1")
    t0 = time.perf_counter()
    result = run_trial(args.cases, args.seed)
    result["config"]["wall_seconds"] = time.perf_counter() - t0
    s = result["summary"]
    print(f"{s['cases']} cases: singles right {s['singles_right']:.2f}, pairs with both named "
          f"{s['pairs_both_named']:.2f}, 'none' wrongly accused {s['none_wrongly_accused']}/"
          f"{s['none_cases']}, parameters within 2 sigma {s['coverage_2sigma']:.2f}; "
          f"{s['seconds_per_diagnosis']:.1f} s per diagnosis")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=1))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
