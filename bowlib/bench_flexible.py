"""Benchmarks of the flexible string: ``python -m bowlib.bench_flexible [--quick]``.

1. One KL shot with the flexible string at the default resolution (``n`` = 16 bars, 8 string
   segments per half, velocity Verlet at 1.6/omega_max): wall time (minimum of repeats) and the
   error of its arrow speed against its own converged speed (Richardson extrapolation in n of
   shots with 32 and 64 bars, 16 segments, half the time step; their segment and time-step errors
   are below 1e-4).  Goal: <= 60 ms at <= 0.3 %.
2. The same 1 000-shot sweep as :mod:`bowlib.bench_detailed` (50 designs x 20 arrows) with the
   flexible string, on all cores through :func:`bowlib.sweep.sweep`.  Goal: <= 5 s on 2 cores.

Timings depend on the machine and its load (the figures are reported in the issue notes, not
asserted in tests).
"""

from __future__ import annotations

import argparse
import time

from . import units as u
from .bow import preset
from .models import detailed


def reference_speed(bow=None) -> float:
    """Converged flexible-string arrow speed [m/s] of ``bow`` (default KL)."""
    bow = preset("kl") if bow is None else bow
    v1 = detailed.shoot(bow, n=32, segments=16, cfl=0.8, string_model="flexible").arrow_speed
    v2 = detailed.shoot(bow, n=64, segments=16, cfl=0.8, string_model="flexible").arrow_speed
    return v2 + (v2 - v1) / 3.0


def time_one_shot(repeats: int = 7) -> tuple[float, float]:
    """(minimum wall time [s], arrow speed [m/s]) of one default flexible KL shot."""
    bow = preset("kl")
    detailed.shoot(bow, string_model="flexible")          # warm up imports and caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        shot = detailed.shoot(bow, string_model="flexible")
        times.append(time.perf_counter() - t0)
    return min(times), shot.arrow_speed


def time_straight_shot(repeats: int = 7) -> float:
    """Minimum wall time [s] of one default straight-string KL shot (for the load caveat: the
    ratio of the two is what the machine's load does not change)."""
    bow = preset("kl")
    detailed.shoot(bow, string_model="straight")
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        detailed.shoot(bow, string_model="straight")
        best = min(best, time.perf_counter() - t0)
    return best


def time_sweep() -> tuple[float, int, int]:
    """(wall time [s], shots, failed shots) of the 1 000-shot flexible sweep on all cores."""
    from .bench_detailed import sweep_designs
    from .sweep import sweep
    designs, arrows = sweep_designs()
    t0 = time.perf_counter()
    result = sweep(designs, arrows, string_model="flexible")
    return time.perf_counter() - t0, len(designs) * len(arrows), len(result.errors)


def bench_flexible(quick: bool = False) -> dict:
    """All figures as a dict (seconds, m/s)."""
    t, v = time_one_shot()
    out = {"one_shot_s": t, "speed": v, "straight_shot_s": time_straight_shot()}
    if not quick:
        ref = reference_speed()
        out["reference_speed"] = ref
        out["error"] = (v - ref) / ref
    out["sweep_s"], out["shots"], out["failed"] = time_sweep()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m bowlib.bench_flexible", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="skip the converged reference")
    args = p.parse_args(argv)
    r = bench_flexible(args.quick)
    print(f"one KL shot, flexible string (n = {detailed.DEFAULT_N}): "
          f"{1e3 * r['one_shot_s']:.1f} ms (goal 60 ms), arrow speed {r['speed'] / u.FPS:.3f} "
          f"ft/s; straight string {1e3 * r['straight_shot_s']:.1f} ms on this machine now")
    if "error" in r:
        print(f"  converged (n = 32 and 64, Richardson): {r['reference_speed'] / u.FPS:.3f} ft/s;"
              f" error {100 * r['error']:+.3f} % (goal 0.3 %)")
    print(f"sweep, flexible string: {r['shots']} shots ({r['failed']} failed) in "
          f"{r['sweep_s']:.2f} s ({1e3 * r['sweep_s'] / r['shots']:.2f} ms per shot; goal 5 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
