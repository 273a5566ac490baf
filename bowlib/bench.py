"""Benchmarks, all in one place: ``python -m bowlib.bench [--only NAME ...] [--quick]``.

The issues name the targets; each figure is the best (minimum) of several repeats, printed with its
goal.  The figures are reported in the issue notes, never asserted in tests (timings depend on the
machine and its load).

* ``statics`` — one converged KL force-draw curve (goal 30 ms);
* ``lumped`` — one simple-model shot (5 ms), the simple model's matching (1 s), Hickman, Marlow;
* ``detailed`` — for each string model (straight, flexible): one default KL shot of the detailed
  model (goal 60 ms) and its error against its own converged speed (goal 0.3 %); a 1 000-shot
  sweep (50 designs × 20 arrows) on all cores (goal 5 s);
* ``diagnosis`` — one diagnosis of a blind-trial recording (five arrows × three shots, let-down);
* ``dask`` — the same 1 000-shot sweep on a dask.distributed LocalCluster (two single-threaded
  worker processes, :func:`bowlib.cluster.local_cluster`) against the default process pool, in
  one run, and the cluster's start-up.
"""

from __future__ import annotations

import argparse
import time
import timeit

import numpy as np

from . import units as u
from .bow import preset, with_thickness_scale
from .models import detailed
from .statics import DEFAULT_N, draw_curve

# --- statics and the diagnosis --------------------------------------------------------------------

def best_time(fn, repeats: int = 7, number: int = 5) -> float:
    """Best mean time of ``number`` calls over ``repeats`` repeats [s]."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def bench_statics() -> dict:
    """One converged KL force-draw curve (n = DEFAULT_N bars, 33 points; goal <= 30 ms)."""
    bow = preset("kl")
    t = best_time(lambda: draw_curve(bow))
    c = draw_curve(bow)
    return {"case": f"KL force-draw curve, n={DEFAULT_N}, 33 points", "seconds": t,
            "goal_seconds": 0.030,
            "result": f"{c.draw_weight / u.LBF:.3f} lbf, {c.stored_energy / u.FTLB:.3f} ft-lb"}


def bench_diagnose() -> dict:
    """One diagnosis of a blind-trial recording (five arrows x three shots; goal 30 s): every
    default effect, the nuisances, the pairs of forward selection."""
    from .bow import loads
    from .check.trial import make_case
    from .diagnose import diagnose
    from .recording import from_dict
    case = make_case(2, ("hysteresis",), "detailed", True)
    bow, rec = loads(case["bow_file"]), from_dict(case["recording"])
    t0 = time.perf_counter()
    d = diagnose(bow, rec)
    t = time.perf_counter() - t0
    return {"case": f"one diagnosis ({len(rec.force)} forces, {len(rec.speed)} speeds, "
                    f"let-down {'yes' if rec.has_letdown else 'no'})", "seconds": t,
            "goal_seconds": 30.0,
            "result": f"verdict {d.verdict}, effects {'+'.join(d.effects) or 'none'}"}


# --- lumped models ---------------------------------------------------------------------------------

def _best(fn, number: int, repeat: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def bench_simple_shot(bow=None, repeat: int = 15, number: int = 10) -> float:
    """Seconds for one simple-model shot of ``bow`` (default KL) with fitted parameters."""
    from .models import simple
    bow = preset("kl") if bow is None else bow
    params = simple.match(bow)
    return _best(lambda: simple.shoot(bow, params=params), number, repeat)


def bench_match(bow=None, repeat: int = 5) -> float:
    """Seconds for the simple model's matching (static matching + step-response fit), uncached."""
    from .models import simple
    bow = preset("kl") if bow is None else bow
    return _best(lambda: simple._match.__wrapped__(bow, 6, None, simple.DEFAULT_SAMPLES,
                                                   simple._GRID), 1, repeat)


def bench_hickman_shot(bow=None, repeat: int = 15, number: int = 10) -> float:
    """Seconds for one Hickman shot with given parameters."""
    from .models import hickman
    bow = preset("kl") if bow is None else bow
    params = hickman.parameters(bow)
    return _best(lambda: hickman.shoot(bow, params=params), number, repeat)


def bench_marlow_shot(bow=None, EA: float = 4.4482216152605e4, repeat: int = 7,
                      number: int = 10) -> float:
    """Seconds for one Marlow shot (default string stiffness 10 000 lbf)."""
    from .models import marlow
    bow = preset("kl") if bow is None else bow
    params = marlow.parameters(bow)
    return _best(lambda: marlow.shoot(bow, EA=EA, params=params), number, repeat)


# --- the detailed model ----------------------------------------------------------------------------

def reference_speed(bow=None, string_model: str = "straight") -> float:
    """Converged arrow speed [m/s] of ``bow`` (default KL): Richardson extrapolation (error
    O(n⁻²)) of shots with 32 and 64 bars — RK4 for the straight string; for the flexible string
    16 segments per half and half the default time step (their segment and time-step errors are
    below 1e-4)."""
    bow = preset("kl") if bow is None else bow
    if string_model == "straight":
        kw = dict(method="rk4", cfl=1.0, string_model="straight")
    else:
        kw = dict(segments=16, cfl=0.8, string_model="flexible")
    v1 = detailed.shoot(bow, n=32, **kw).arrow_speed
    v2 = detailed.shoot(bow, n=64, **kw).arrow_speed
    return v2 + (v2 - v1) / 3.0


def time_one_shot(string_model: str | None = None, repeats: int = 7) -> tuple[float, float]:
    """(minimum wall time [s], arrow speed [m/s]) of one default KL shot (goal 60 ms)."""
    bow = preset("kl")
    kw = {} if string_model is None else {"string_model": string_model}
    detailed.shoot(bow, **kw)                            # warm up imports and caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        shot = detailed.shoot(bow, **kw)
        times.append(time.perf_counter() - t0)
    return min(times), shot.arrow_speed


def sweep_designs() -> tuple[list, np.ndarray]:
    """50 KL variants (thickness × length) and 20 arrows from 250 to 650 gr."""
    bow = preset("kl")
    designs = [with_thickness_scale(bow, f).replace(length=L * u.IN)
               for f in np.linspace(0.9, 1.1, 10) for L in (66.0, 69.0, 72.0, 75.0, 78.0)]
    return designs, np.linspace(250.0, 650.0, 20) * u.GR


def time_sweep(string_model: str | None = None) -> tuple[float, int, int]:
    """(wall time [s], shots, failed shots) of the 1 000-shot sweep on all cores (goal 5 s)."""
    from .sweep import sweep
    designs, arrows = sweep_designs()
    kw = {} if string_model is None else {"string_model": string_model}
    t0 = time.perf_counter()
    result = sweep(designs, arrows, progress=False, **kw)
    return time.perf_counter() - t0, len(designs) * len(arrows), len(result.errors)


# --- the harness ------------------------------------------------------------------------------------

def _print(r: dict) -> None:
    ok = "ok" if r["seconds"] <= r["goal_seconds"] else "OVER GOAL"
    print(f"{r['case']}: {1e3 * r['seconds']:.1f} ms (goal {1e3 * r['goal_seconds']:.0f} ms, "
          f"{ok}) -> {r['result']}")


def run_statics(quick: bool) -> None:
    _print(bench_statics())


def run_lumped(quick: bool) -> None:
    print("lumped models (KL bow, minimum of repeats)")
    print(f"  simple model, one shot      {1e3 * bench_simple_shot():7.2f} ms   (goal <= 5 ms)")
    print(f"  simple model, matching      {1e3 * bench_match():7.1f} ms   (goal <= 1000 ms)")
    print(f"  Hickman, one shot           {1e3 * bench_hickman_shot():7.2f} ms")
    print(f"  Marlow (EA 10000 lbf), shot {1e3 * bench_marlow_shot():7.2f} ms")


def run_detailed(quick: bool) -> None:
    for model in detailed.STRING_MODELS:
        t, v = time_one_shot(model)
        print(f"detailed model, {model} string, one KL shot (n = {detailed.DEFAULT_N}, "
              f"{detailed.DEFAULT_METHOD}): {1e3 * t:.1f} ms (goal 60 ms), "
              f"arrow speed {v / u.FPS:.3f} ft/s")
        if not quick:
            ref = reference_speed(string_model=model)
            print(f"  converged (n = 32 and 64, Richardson): {ref / u.FPS:.3f} ft/s; "
                  f"error {100 * (v - ref) / ref:+.3f} % (goal 0.3 %)")
        ts, shots, failed = time_sweep(model)
        print(f"  sweep: {shots} shots ({failed} failed) in {ts:.2f} s on all cores (goal 5 s; "
              f"{1e3 * ts / shots:.2f} ms per shot)")
    print(f"  (default string model: {detailed.DEFAULT_STRING_MODEL})")


def run_diagnosis(quick: bool) -> None:
    _print(bench_diagnose())


def time_sweep_dask(workers: int = 2, repeats: int = 2) -> dict:
    """The 1 000-shot sweep on a LocalCluster of ``workers`` single-threaded processes and on
    the default process pool, alternately ``repeats`` times each: best wall times [s], the
    cluster's start-up [s], and whether the two gave bit-identical arrow speeds."""
    from .cluster import local_cluster
    from .sweep import sweep
    designs, arrows = sweep_designs()
    t0 = time.perf_counter()
    t_dask = t_pool = float("inf")
    with local_cluster(workers) as client:
        start = time.perf_counter() - t0
        ex = client.get_executor()
        sweep(designs[:2], arrows[:1], executor=ex, progress=False)     # imports in the workers
        for _ in range(repeats):
            t1 = time.perf_counter()
            on_dask = sweep(designs, arrows, executor=ex, progress=False)
            t_dask = min(t_dask, time.perf_counter() - t1)
            t2 = time.perf_counter()
            on_pool = sweep(designs, arrows, progress=False)
            t_pool = min(t_pool, time.perf_counter() - t2)
    return {"shots": len(designs) * len(arrows), "start_s": start, "dask_s": t_dask,
            "pool_s": t_pool, "failed": len(on_dask.errors),
            "identical": bool(np.array_equal(on_dask.arrow_speed, on_pool.arrow_speed,
                                             equal_nan=True))}


def run_dask(quick: bool) -> None:
    r = time_sweep_dask()
    print(f"dask sweep (best of 2, alternating): {r['shots']} shots on a 2-worker "
          f"LocalCluster {r['dask_s']:.2f} s "
          f"({1e3 * r['dask_s'] / r['shots']:.2f} ms per shot; cluster start-up "
          f"{r['start_s']:.1f} s), default process pool {r['pool_s']:.2f} s; ratio "
          f"{r['dask_s'] / r['pool_s']:.2f}; bit-identical: {r['identical']}")


BENCHMARKS = {"statics": run_statics, "lumped": run_lumped, "detailed": run_detailed,
              "diagnosis": run_diagnosis, "dask": run_dask}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m bowlib.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", nargs="+", choices=sorted(BENCHMARKS), default=None,
                   help="run only these benchmarks")
    p.add_argument("--quick", action="store_true", help="skip the converged references")
    args = p.parse_args(argv)
    for name in args.only or BENCHMARKS:
        BENCHMARKS[name](args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
