"""A blind trial of the diagnosis: recordings simulated with a concealed effect, diagnosed blind.

    python -m bowlib.trial --cases 50 --seed 2026 --out book/data/blind_trial.json

Each case draws a bow design, a concealed effect (or none) and its strength, a modulus off the
file's by up to ±5 %, and realistic noise (0.15 lbf per force reading, 0.7 ft/s per speed); it
simulates the recording with the detailed model and hands the diagnosis only the design file (the
nominal design, without the effect) and the recording.  The effects are applied here by code of
this module's own; :mod:`bowlib.diagnose` never imports this module.

The results file holds every case (truth, verdict, fitted parameters), the confusion matrix, the
accuracy and the rate at which ``none`` cases were wrongly accused.
"""

from __future__ import annotations

import argparse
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

__all__ = ["TRUTHS", "make_case", "run_trial", "main"]

TRUTHS = ("none", "hysteresis", "string_elasticity", "string_mass", "limb_set")
# The "flexible" simulator: bowlib's independent mass-spring solver with a flexible 12-segment
# string (bowlib.check.mass_spring), a different model of the shot from the detailed model's
# straight string; it has no hysteresis, and it lets light arrows leave the string early (no
# re-contact), so its trial uses arrows from 7 gr/lb.
FLEXIBLE_TRUTHS = ("none", "string_elasticity", "string_mass", "limb_set")
FLEXIBLE_ARROWS_GPP = (7.0, 10.0, 13.0, 16.0)
FORCE_NOISE_LBF = 0.15
SPEED_NOISE_FPS = 0.7
ARROWS_GPP = (5.0, 7.0, 10.0, 13.0, 16.0)
SHOTS_PER_ARROW = 3
GENERATION_N = 48      # bars per limb of the simulations that make the recordings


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
    """The real bow: the design with the concealed effect (this module's own implementation)."""
    import dataclasses

    from ..statics import brace
    if effect == "none":
        return bow, {}
    if effect == "hysteresis":
        h = float(rng.uniform(0.04, 0.20))
        return dataclasses.replace(bow, material=dataclasses.replace(bow.material, hysteresis=h)), \
            {"hysteresis": h}
    if effect == "string_elasticity":
        ea = float(np.exp(rng.uniform(np.log(2000.0), np.log(8000.0)))) * u.LBF
        strain = brace(bow).tension / ea
        return dataclasses.replace(bow, string=dataclasses.replace(bow.string, EA=ea)), \
            {"EA_lbf": ea / u.LBF, "brace_strain": strain}
    if effect == "string_mass":
        extra = float(rng.uniform(40.0, 160.0)) * u.GR
        return dataclasses.replace(bow, string=dataclasses.replace(
            bow.string, mass=bow.string.mass + extra)), {"extra_string_mass_gr": extra / u.GR}
    if effect == "limb_set":
        mag = float(rng.uniform(0.75, 2.5))
        s = mag if rng.random() < 0.7 else -mag
        s = min(s, 0.6 * bow.brace / u.IN)
        return dataclasses.replace(bow, limb=dataclasses.replace(bow.limb, set=s * u.IN)), \
            {"set_in": s}
    raise ValueError(f"effect: unknown {effect!r}")


def make_case(seed: int, effect: str | None = None, simulator: str = "detailed") -> dict:
    """One case: the nominal design file, the recording, and the concealed truth.

    ``simulator``: ``"detailed"`` (the detailed model, 48 bars per limb) or ``"flexible"`` (the
    mass-spring solver with a flexible string) makes the chronograph speeds."""
    import dataclasses

    from ..models import detailed
    from ..statics import draw_curve, letdown_curve
    if simulator not in ("detailed", "flexible"):
        raise ValueError(f"simulator: 'detailed' or 'flexible', got {simulator!r}")
    rng = np.random.default_rng(seed)
    nominal = _design(rng)
    effect = effect or str(rng.choice(TRUTHS if simulator == "detailed" else FLEXIBLE_TRUTHS))
    e_factor = float(rng.uniform(0.95, 1.05))
    real = dataclasses.replace(nominal, material=dataclasses.replace(
        nominal.material, E=nominal.material.E * e_factor))
    real, strength = _conceal(real, effect, rng)
    start = np.ceil(nominal.brace / u.IN + 0.5)
    draws = np.arange(start, nominal.draw / u.IN + 1e-9, 1.0) * u.IN
    grid = np.concatenate(([real.brace], draws))
    curve = draw_curve(real, draws=grid)
    force = curve.force[1:] + rng.normal(0, FORCE_NOISE_LBF, draws.size) * u.LBF
    data = {"force_draw": {"draw_in": list(draws / u.IN), "force_lbf": list(force / u.LBF)}}
    if rng.random() < 0.5:
        ld = letdown_curve(curve)[1:] + rng.normal(0, FORCE_NOISE_LBF, draws.size) * u.LBF
        data["let_down"] = {"draw_in": list(draws[::-1] / u.IN), "force_lbf": list(ld[::-1] / u.LBF)}
    weight_lbf = round(draw_curve(nominal).draw_weight / u.LBF)
    gpp = ARROWS_GPP if simulator == "detailed" else FLEXIBLE_ARROWS_GPP
    masses = np.repeat([round(g * weight_lbf / 5) * 5 for g in gpp], SHOTS_PER_ARROW)
    arrows = [m * u.GR for m in masses[::SHOTS_PER_ARROW]]
    if simulator == "detailed":
        # a converged run (48 bars per limb), not the diagnosis's own discretisation
        shots = detailed.shoot_many([real] * len(gpp), arrows, n=GENERATION_N, record=False)
    else:
        from .mass_spring import mass_spring_many
        shots = mass_spring_many([real] * len(gpp), arrows, n=24, string_segments=12)
    speeds = np.repeat([s.arrow_speed / u.FPS for s in shots], SHOTS_PER_ARROW)
    speeds = speeds + rng.normal(0, SPEED_NOISE_FPS, speeds.size)
    data["chronograph"] = {"arrow_gr": [float(m) for m in masses], "speed_fps": list(speeds)}
    data["uncertainty"] = {"force_lbf": FORCE_NOISE_LBF, "speed_fps": SPEED_NOISE_FPS}
    return {"seed": seed, "bow_file": bow_dumps(nominal), "recording": data,
            "simulator": simulator,
            "truth": {"effect": effect, "E_factor": e_factor, **strength}}


def _diagnose_case(case: dict) -> dict:
    from ..diagnose import diagnose
    t0 = time.perf_counter()
    d = diagnose(bow_loads(case["bow_file"]), from_dict(case["recording"]))
    out = {k: v for k, v in case.items()}
    out["verdict"] = d.verdict
    out["ambiguous"] = list(d.ambiguous)
    out["scores"] = {c.effect: c.score for c in d.candidates}
    out["parameters"] = next((c.parameters for c in d.candidates if c.effect == d.verdict),
                             {})
    out["calibrated"] = d.calibrated
    out["fit_before"] = d.fit_before
    out["fit_after"] = d.fit_after
    out["worst_mismatch"] = d.mismatch["worst"]
    out["explanation"] = d.explanation
    out["seconds"] = time.perf_counter() - t0
    return out


def summarise(cases: list[dict], truths: tuple[str, ...] = TRUTHS) -> dict:
    """Confusion matrix (truth -> verdict counts), accuracy, false accusations of ``none``."""
    labels = list(TRUTHS) + sorted({c["verdict"] for c in cases} - set(TRUTHS))
    conf = {t: {v: 0 for v in labels} for t in truths}
    for c in cases:
        conf[c["truth"]["effect"]][c["verdict"]] += 1
    right = sum(conf[t][t] for t in truths)
    nones = sum(conf["none"].values())
    accused = nones - conf["none"]["none"]
    return {"labels": labels, "confusion": conf, "cases": len(cases),
            "accuracy": right / len(cases) if cases else float("nan"),
            "none_cases": nones, "none_wrongly_accused": accused,
            "false_accusation_rate": accused / nones if nones else 0.0,
            "seconds_per_diagnosis": float(np.mean([c["seconds"] for c in cases]))}


def run_trial(cases: int = 50, seed: int = 2026, executor: Executor | None = None,
              progress: bool = True, simulator: str = "detailed") -> dict:
    """Make ``cases`` recordings (effects balanced: each of :data:`TRUTHS` in turn, or of
    :data:`FLEXIBLE_TRUTHS` for the flexible-string simulator) and diagnose them blind, in
    parallel."""
    truths = TRUTHS if simulator == "detailed" else FLEXIBLE_TRUTHS
    specs = [(seed + i, truths[i % len(truths)], simulator) for i in range(cases)]
    own = executor is None
    ex = executor or ProcessPoolExecutor()
    try:
        made = list(ex.map(_make, specs))
        results = []
        for i, r in enumerate(ex.map(_diagnose_case, made)):
            results.append(r)
            if progress:
                print(f"\r  diagnosed {i + 1}/{cases}", end="", file=sys.stderr, flush=True)
        if progress:
            print(file=sys.stderr)
    finally:
        if own:
            ex.shutdown()
    flag = "" if simulator == "detailed" else f" --simulator {simulator}"
    return {"config": {"cases": cases, "seed": seed, "truths": list(truths),
                       "simulator": simulator,
                       "force_noise_lbf": FORCE_NOISE_LBF, "speed_noise_fps": SPEED_NOISE_FPS,
                       "arrows_gpp": list(ARROWS_GPP if simulator == "detailed"
                                          else FLEXIBLE_ARROWS_GPP),
                       "shots_per_arrow": SHOTS_PER_ARROW,
                       "command": f"python -m bowlib.trial --cases {cases} --seed {seed}{flag}"},
            "summary": summarise(results, truths), "cases": results}


def _make(spec):
    return make_case(*spec)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="blind trial of the diagnosis")
    p.add_argument("--cases", type=int, default=50)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--out", default=None,
                   help="results file (default book/data/blind_trial.json, or "
                   "book/data/blind_trial_flexible.json with --simulator flexible)")
    p.add_argument("--simulator", default="detailed", choices=("detailed", "flexible"),
                   help="what makes the recordings' speeds: the detailed model, or the "
                   "mass-spring solver with a flexible string (a different simulator)")
    args = p.parse_args(argv)
    if args.out is None:
        args.out = ("book/data/blind_trial.json" if args.simulator == "detailed"
                    else "book/data/blind_trial_flexible.json")
    t0 = time.perf_counter()
    result = run_trial(args.cases, args.seed, simulator=args.simulator)
    result["config"]["wall_seconds"] = time.perf_counter() - t0
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1))
    s = result["summary"]
    print(f"{s['cases']} cases: accuracy {s['accuracy']:.2f}, 'none' wrongly accused "
          f"{s['none_wrongly_accused']}/{s['none_cases']}; {s['seconds_per_diagnosis']:.1f} s "
          f"per diagnosis; wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
