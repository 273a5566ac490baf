"""The chapter "A design atlas": efficiency and arrow speed of ten thousand and more bows.

The atlas is a grid of the trapezoidal bows of the design studies
(:func:`bowlib.paper.designs.trapezoid`): bow length × tip width × tiller (circular-arc or
constant thickness) × string mass.  Everything else is fixed (:data:`FIXED`): yew, 1.5 in wide at
the riser, an 8 in rigid handle, braced at 6 in, every design scaled to 40 lb at 28 in
(:func:`bowlib.statics.scale_to_draw_weight`) and shot with one arrow of 10 gr per lb of draw
weight (400 gr).  Each shot is the detailed model's, with the model's defaults (bars, integrator,
string), batched (:func:`bowlib.models.detailed.shoot_many`) through :func:`bowlib.sweep.sweep`.

The whole grid runs on a dask.distributed cluster (by default a LocalCluster of two worker
processes, :func:`bowlib.cluster.local_cluster`, or any scheduler): the designs are built and
scaled there, then shot there.  The result is cached in ``book/data/atlas.json`` by::

    nice python -m bowlib.paper.atlas --out book/data/atlas.json

(it writes only with ``--out`` and prints its progress on stderr); the chapter reads the file.
The file records the model settings and versions that made it (``settings``), so a stale file
can be told from a current one (:func:`stale_settings`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import units as u
from ..bow import Bow, BowFileError, String
from ..limb import limb_mass
from ..models import detailed as d
from ..statics import draw_curve
from ..sweep import sweep
from .designs import TIP_THICKNESS_FRACTION, riser_thickness, trapezoid

__all__ = ["Grid", "GRID", "SMALL_GRID", "FIXED", "ATLAS_FILE", "ATLAS_COMMAND", "design",
           "compute", "load_atlas", "model_settings", "RESULT_SETTINGS", "stale_settings", "Atlas", "main"]

ATLAS_FILE = Path(__file__).resolve().parents[2] / "book" / "data" / "atlas.json"
ATLAS_COMMAND = "nice python -m bowlib.paper.atlas --out book/data/atlas.json"

# What every design of the atlas shares (the KL-like bow of the paper's tip-width study).
FIXED = {
    "wood": "yew",
    "riser_width_in": 1.5,
    "handle_in": 8.0,
    "brace_in": 6.0,
    "draw_in": 28.0,
    "draw_weight_lbf": 40.0,
    "arrow_gr_per_lbf": 10.0,
    "tip_thickness_fraction": TIP_THICKNESS_FRACTION,
}


def _steps(lo: float, hi: float, step: float) -> tuple[float, ...]:
    k = int(round((hi - lo) / step))
    return tuple(round(lo + i * step, 6) for i in range(k + 1))


@dataclass(frozen=True)
class Grid:
    """The axes of an atlas: every combination is one shot."""

    length_in: tuple[float, ...]
    tip_width_in: tuple[float, ...]
    tiller: tuple[str, ...]
    string_gr: tuple[float, ...]

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return (len(self.length_in), len(self.tip_width_in), len(self.tiller),
                len(self.string_gr))

    @property
    def limbs(self) -> int:
        """Bows to build and scale: length × tip × tiller (the string mass does not change the
        statics)."""
        return math.prod(self.shape[:3])

    @property
    def designs(self) -> int:
        """Designs = shots: length × tip × tiller × string mass."""
        return math.prod(self.shape)

    def as_dict(self) -> dict:
        return {k: list(v) for k, v in dataclasses.asdict(self).items()}


# 33 lengths × 21 tip widths × 2 tillers × 14 string masses = 19 404 designs (1 386 limbs).
GRID = Grid(length_in=_steps(48.0, 80.0, 1.0), tip_width_in=_steps(0.25, 1.5, 0.0625),
            tiller=("circular-arc", "constant"), string_gr=_steps(40.0, 300.0, 20.0))

# The test's version: 16 designs (8 limbs).
SMALL_GRID = Grid(length_in=(60.0, 72.0), tip_width_in=(0.5, 1.25),
                  tiller=("circular-arc", "constant"), string_gr=(60.0, 200.0))


def arrow_mass(fixed: dict = FIXED) -> float:
    """The atlas's arrow [kg]: ``arrow_gr_per_lbf`` × the draw weight."""
    return fixed["arrow_gr_per_lbf"] * fixed["draw_weight_lbf"] * u.GR


def design(length_in: float, tip_width_in: float, tiller: str, string_gr: float,
           fixed: dict = FIXED) -> Bow:
    """One design of the atlas, scaled to the draw weight (the same call the atlas makes)."""
    return trapezoid(length_in, fixed["riser_width_in"], tip_width_in, fixed["wood"],
                     fixed["draw_weight_lbf"], handle_in=fixed["handle_in"],
                     brace_in=fixed["brace_in"], draw_in=fixed["draw_in"], tiller=tiller,
                     string_gr=string_gr, arrow_gr=arrow_mass(fixed) / u.GR,
                     tip_thickness_fraction=fixed["tip_thickness_fraction"])


def _build_chunk(specs: list, fixed: dict) -> list:
    """One task: ``specs`` = [(index, length_in, tip_width_in, tiller)] -> [(index, Bow or None,
    statics dict or None, error or None)].  Built with the first string mass; the sweep's
    designs differ from it in the string mass only."""
    out = []
    for idx, L, w, tiller, m in specs:
        try:
            bow = design(L, w, tiller, m, fixed)
            c = draw_curve(bow)
            stat = {"thickness_in": riser_thickness(bow) / u.IN,
                    "tip_thickness_in": float(bow.limb.thickness_at(1.0)) / u.IN,
                    "strain": c.full_draw_strain,
                    "stored_energy_ftlb": c.stored_energy / u.FTLB,
                    "draw_weight_lbf": c.draw_weight / u.LBF,
                    "limb_mass_gr": limb_mass(bow) / u.GR}
            out.append((idx, bow, stat, None))
        except (BowFileError, ValueError) as exc:
            out.append((idx, None, None, str(exc)))
    return out


class _Bar:
    """A plain-text progress line on stderr (the sweep draws its own for the shots)."""

    def __init__(self, label: str, total: int, stream=None):
        self.label, self.total, self.done = label, total, 0
        self.stream = sys.stderr if stream is None else stream
        self.t0 = self.last = time.perf_counter()

    def update(self, k: int) -> None:
        self.done += k
        now = time.perf_counter()
        if self.done < self.total and now - self.last < 0.5:
            return
        self.last = now
        bar = "#" * round(30 * self.done / self.total)
        self.stream.write(f"\r{self.label} [{bar:<30}] {self.done}/{self.total} "
                          f"{now - self.t0:6.1f} s")
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    if isinstance(v, (list, tuple)):
        return [_json_value(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _json_value(x) for k, x in v.items()}
    if isinstance(v, (np.floating, np.integer)):
        return _json_value(v.item())
    return v


def _git_commit() -> str | None:
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "bowlib"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() + ("+changes" if dirty.stdout.strip() else "")


# The settings that determine the atlas's numbers (module, constant): the detailed model's
# bars, integrator, time step and string model, the flexible string's segments and its exit
# and time-step rules, the static curve each shot is built on.  Caps on the input (MAX_N,
# MAX_STEPS, MAX_TOTAL_STEPS, LATE, ...) refuse shots but do not change the result of one
# that runs, so they are not recorded.
RESULT_SETTINGS = (
    ("detailed", "DEFAULT_N"), ("detailed", "DEFAULT_METHOD"), ("detailed", "DEFAULT_CFL"),
    ("detailed", "DEFAULT_STRING_MODEL"), ("detailed", "CURVE_POINTS"),
    ("detailed", "HYSTERESIS_PLAY"), ("detailed", "SLACK_SEPARATION"),
    ("flexible", "DEFAULT_SEGMENTS"), ("flexible", "FREE_GAP"), ("flexible", "FREE_TIME"),
    ("flexible", "TENSION_FACTOR"), ("flexible", "INEXT_EA_FACTOR"),
    ("statics", "DEFAULT_N"), ("statics", "DEFAULT_POINTS"),
)


def model_settings(n: int | None = None) -> dict:
    """What made the shots: the settings that determine the results (:data:`RESULT_SETTINGS`:
    the detailed model's default bars, integrator, CFL numbers and string model, the flexible
    string's default segments, the static curve's points, ...), ``n`` used, the string's
    defaults (:class:`bowlib.bow.String`'s fields other than the mass) and bowlib's version."""
    import importlib

    import bowlib
    groups: dict[str, dict] = {}
    for mod, name in RESULT_SETTINGS:
        m = importlib.import_module({"statics": "bowlib.statics"}.get(mod, f"bowlib.models.{mod}"))
        groups.setdefault(mod, {})[name] = json.loads(json.dumps(_json_value(getattr(m, name))))
    string = {f.name: _json_value(f.default) for f in dataclasses.fields(String)
              if f.default is not dataclasses.MISSING}
    return {"model": "detailed", "n": d.DEFAULT_N if n is None else int(n),
            "detailed": groups["detailed"], "flexible": groups["flexible"],
            "statics": groups["statics"], "string_defaults": string,
            "bowlib_version": bowlib.__version__}


def stale_settings(atlas: dict) -> dict:
    """The settings in which a cached atlas differs from the current code: ``{key: (file,
    now)}`` (empty if the file is current)."""
    rec = atlas["settings"]
    now = model_settings(rec["n"])
    diff = {}
    for key in ("model", "n", "bowlib_version"):
        if rec.get(key) != now[key]:
            diff[key] = (rec.get(key), now[key])
    for group in ("detailed", "flexible", "statics", "string_defaults"):
        a, b = rec.get(group, {}), now[group]
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                diff[f"{group}.{k}"] = (a.get(k), b.get(k))
    return diff


def _round(a: np.ndarray, digits: int):
    """Nested lists rounded to ``digits`` decimals, NaN as None (compact JSON)."""
    if a.ndim == 0:
        x = float(a)
        return None if not math.isfinite(x) else round(x, digits)
    return [_round(x, digits) for x in a]


DIGITS = {"arrow_speed_fps": 3, "efficiency": 5, "thickness_in": 5, "tip_thickness_in": 5,
          "strain": 6, "stored_energy_ftlb": 4, "draw_weight_lbf": 4, "limb_mass_gr": 2}


def compute(grid: Grid = GRID, executor: Executor | None = None, n: int | None = None,
            fixed: dict = FIXED, progress: bool = True, chunk: int | None = None,
            design_chunk: int = 8, check: bool = True) -> dict:
    """The atlas over ``grid``: designs built and scaled on ``executor``, then shot by
    :func:`bowlib.sweep.sweep` on the same executor.

    Parameters
    ----------
    grid : Grid
    executor : concurrent.futures.Executor, optional
        E.g. a dask.distributed client's ``get_executor()`` (default: the sweep's process pool,
        and the designs built here).
    n : int, optional
        Bars per limb of the detailed model (default the model's).
    progress : bool
        Progress lines on stderr (designs, then shots).
    chunk : int, optional
        Shots per sweep task (the sweep's default if None).
    check : bool
        Shoot the corners and the centre of the grid again with twice the bars
        (``convergence``: the atlas's resolution error).

    Returns
    -------
    dict
        The atlas (what :func:`main` writes): ``settings``, ``fixed``, ``axes``, per design
        (length × tip × tiller) ``limbs``, per design (× string mass) ``shots``, ``errors``
        and ``run`` (counts and timings).
    """
    t0 = time.perf_counter()
    nL, nW, nT, nS = grid.shape
    specs = [((i, j, k), L, w, t, grid.string_gr[0])
             for i, L in enumerate(grid.length_in) for j, w in enumerate(grid.tip_width_in)
             for k, t in enumerate(grid.tiller)]
    parts = [specs[a:a + design_chunk] for a in range(0, len(specs), design_chunk)]
    built = []
    bar = _Bar("limbs", len(specs)) if progress else None
    if executor is None:
        for p in parts:
            built += _build_chunk(p, fixed)
            if bar:
                bar.update(len(p))
    else:
        for fut in as_completed([executor.submit(_build_chunk, p, fixed) for p in parts]):
            part = fut.result()
            built += part
            if bar:
                bar.update(len(part))
    t_build = time.perf_counter() - t0
    stats = {k: np.full((nL, nW, nT), np.nan) for k in DIGITS if k not in
             ("arrow_speed_fps", "efficiency")}
    errors = []
    bows, where = [], []
    for idx, bow, stat, err in sorted(built, key=lambda r: r[0]):
        if bow is None:
            errors.append({"limb": list(idx), "string_gr": None, "error": err})
            continue
        for key, v in stat.items():
            stats[key][idx] = v
        for m, s_gr in enumerate(grid.string_gr):
            bows.append(bow.replace(string=dict(mass=s_gr * u.GR)))
            where.append(idx + (m,))
    speed = np.full(grid.shape, np.nan)
    eff = np.full(grid.shape, np.nan)
    opts = {} if n is None else {"n": n}
    t1 = time.perf_counter()
    if bows:
        res = sweep(bows, [arrow_mass(fixed)], model="detailed", executor=executor,
                    chunk=chunk, progress=progress, **opts)
        v, e = res.arrow_speed[:, 0], res.efficiency[:, 0]
        for r, idx in enumerate(where):
            speed[idx], eff[idx] = v[r] / u.FPS, e[r]
        for (r, _), msg in sorted(res.errors.items()):
            i, j, k, m = where[r]
            errors.append({"limb": [i, j, k], "string_gr": grid.string_gr[m], "error": msg})
    t_end = time.perf_counter()
    conv = _convergence(grid, speed, bows, where, executor, n, fixed) if check else None
    shots = {"arrow_speed_fps": speed, "efficiency": eff}
    return {
        "about": "bowlib design atlas: trapezoidal bows (bowlib.paper.designs.trapezoid) scaled "
                 "to one draw weight, shot with one arrow by the detailed model through "
                 "bowlib.sweep on a dask cluster; arrays indexed [length][tip width][tiller]"
                 "[string mass] (limbs: without the string-mass index; their statics are "
                 "bowlib.statics.draw_curve's with its default bars, the efficiency is the "
                 "shot's, over the detailed model's own stored energy); null = not made",
        "command": ATLAS_COMMAND,
        "settings": model_settings(n),
        "fixed": dict(fixed, arrow_gr=arrow_mass(fixed) / u.GR),
        "axes": grid.as_dict(),
        "limbs": {k: _round(a, DIGITS[k]) for k, a in stats.items()},
        "shots": {k: _round(a, DIGITS[k]) for k, a in shots.items()},
        "errors": errors,
        "convergence": conv,
        "run": {"limbs": len(specs), "designs": grid.designs,
                "designs_made": int(np.isfinite(speed).sum()), "build_s": round(t_build, 2),
                "shoot_s": round(t_end - t1, 2), "wall_s": round(t_end - t0, 2),
                "designs_per_s": round(grid.designs / max(t_end - t0, 1e-9), 2)},
    }


def _convergence(grid: Grid, speed: np.ndarray, bows: list, where: list,
                 executor: Executor | None, n: int | None, fixed: dict) -> dict:
    """The grid's corners and centre (both tillers, the middle string mass) shot with ``2 n``
    bars: the atlas's resolution error."""
    nL, nW, nT, nS = grid.shape
    m = nS // 2
    picks = [(i, j, k, m) for i in sorted({0, nL // 2, nL - 1}) for j in sorted({0, nW - 1})
             for k in range(nT)]
    pos = {w: r for r, w in enumerate(where)}
    picks = [p for p in picks if p in pos and math.isfinite(speed[p])]
    n1 = d.DEFAULT_N if n is None else int(n)
    out = {"n": [n1, 2 * n1], "points": [], "speed_fps": []}
    if not picks:
        return out
    res = sweep([bows[pos[p]] for p in picks], [arrow_mass(fixed)], model="detailed",
                executor=executor, chunk=1, progress=False, n=2 * n1)
    for r, p in enumerate(picks):
        v2 = res.arrow_speed[r, 0] / u.FPS
        out["points"].append(list(p))
        out["speed_fps"].append([round(float(speed[p]), 3),
                                 None if not math.isfinite(v2) else round(float(v2), 3)])
    diffs = [abs(a - b) / b for a, b in out["speed_fps"] if b is not None]
    out["max_diff_pct"] = round(100 * max(diffs), 4) if diffs else None
    return out


def load_atlas(path: Path | str | None = None) -> dict:
    """The cached atlas (``book/data/atlas.json``)."""
    path = ATLAS_FILE if path is None else Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise FileNotFoundError(f"{path}: {exc.strerror}; regenerate it with "
                                f"`{ATLAS_COMMAND}`") from None


# --- reading an atlas -----------------------------------------------------------------------------

class Atlas:
    """An atlas (the dict of :func:`compute` or :func:`load_atlas`) as arrays, with the
    findings the chapter quotes."""

    def __init__(self, data: dict):
        self.data = data
        ax = data["axes"]
        self.length_in = np.array(ax["length_in"], float)
        self.tip_width_in = np.array(ax["tip_width_in"], float)
        self.tiller = tuple(ax["tiller"])
        self.string_gr = np.array(ax["string_gr"], float)
        arr = lambda x: np.array(x, dtype=float)          # None -> nan
        self.speed = arr(data["shots"]["arrow_speed_fps"])
        self.efficiency = arr(data["shots"]["efficiency"])
        self.limbs = {k: arr(v) for k, v in data["limbs"].items()}

    @property
    def shape(self):
        return self.speed.shape

    def index(self, length_in=None, tip_width_in=None, tiller=None, string_gr=None) -> tuple:
        """Indices of the grid point nearest to the given values (None: all)."""
        def near(axis, x):
            return slice(None) if x is None else int(np.argmin(np.abs(axis - x)))
        return (near(self.length_in, length_in), near(self.tip_width_in, tip_width_in),
                slice(None) if tiller is None else self.tiller.index(tiller),
                near(self.string_gr, string_gr))

    def point(self, i, j, k, m) -> dict:
        """The axes' values at one grid point."""
        return {"length_in": float(self.length_in[i]), "tip_width_in":
                float(self.tip_width_in[j]), "tiller": self.tiller[k],
                "string_gr": float(self.string_gr[m])}

    def best(self, key: str = "speed", tiller: str | None = None, string_gr=None,
             max_strain: float | None = None) -> dict:
        """The grid point of the highest ``key`` ("speed" or "efficiency") [for one tiller,
        one string mass, limbs whose full-draw strain is at most ``max_strain``], with its
        speed, efficiency and strain."""
        a = getattr(self, key).copy()
        if max_strain is not None:
            a[~(self.limbs["strain"] <= max_strain)] = np.nan
        if tiller is not None:
            keep = np.zeros(len(self.tiller), bool)
            keep[self.tiller.index(tiller)] = True
            a[:, :, ~keep, :] = np.nan
        if string_gr is not None:
            m = self.index(string_gr=string_gr)[3]
            mask = np.ones(a.shape[3], bool)
            mask[m] = False
            a[..., mask] = np.nan
        idx = np.unravel_index(np.nanargmax(a), a.shape)
        return dict(self.point(*idx), speed_fps=float(self.speed[idx]),
                    efficiency=float(self.efficiency[idx]),
                    strain=float(self.limbs["strain"][idx[:3]]),
                    index=tuple(int(x) for x in idx))

    def optimum_lengths(self, string_gr, tips=None) -> list[dict]:
        """Per tip width and tiller: the length of the fastest bow and of the most efficient
        one (one string mass)."""
        m = self.index(string_gr=string_gr)[3]
        rows = []
        for w in (self.tip_width_in if tips is None else tips):
            j = self.index(tip_width_in=w)[1]
            for k, t in enumerate(self.tiller):
                v, e = self.speed[:, j, k, m], self.efficiency[:, j, k, m]
                i, ie = int(np.nanargmax(v)), int(np.nanargmax(e))
                rows.append({"tip_width_in": float(self.tip_width_in[j]), "tiller": t,
                             "fastest_length_in": float(self.length_in[i]),
                             "speed_fps": float(v[i]), "efficiency": float(e[i]),
                             "strain": float(self.limbs["strain"][i, j, k]),
                             "most_efficient_length_in": float(self.length_in[ie]),
                             "best_efficiency": float(e[ie])})
        return rows

    def string_slope(self) -> np.ndarray:
        """Loss of arrow speed per 10 gr of string, per design (least squares over the string
        masses) [ft/s per 10 gr]."""
        x = self.string_gr - self.string_gr.mean()
        v = self.speed
        vm = v - np.nanmean(v, axis=3, keepdims=True)
        return -10.0 * np.nansum(vm * x, axis=3) / np.sum(x * x)

    def tiller_gain(self, string_gr=None) -> np.ndarray:
        """Speed of constant thickness minus circular-arc tiller, (length × tip) [ft/s]."""
        m = self.index(string_gr=string_gr)[3] if string_gr is not None else slice(None)
        c = self.speed[:, :, self.tiller.index("constant"), m]
        a = self.speed[:, :, self.tiller.index("circular-arc"), m]
        return c - a

    def crossover_tip_in(self, length_in: float, string_gr=None) -> float:
        """Tip width [in] above which the circular-arc tiller is faster than constant thickness
        (linear interpolation of the speed difference; NaN if no sign change)."""
        i = self.index(length_in=length_in)[0]
        g = self.tiller_gain(string_gr)[i]
        if g.ndim > 1:
            g = g[:, 0]
        for j in range(len(g) - 1):
            if g[j] > 0 >= g[j + 1]:
                w0, w1 = self.tip_width_in[j], self.tip_width_in[j + 1]
                return float(w0 + (w1 - w0) * g[j] / (g[j] - g[j + 1]))
        return math.nan

    def map(self, key: str, tiller: str, string_gr) -> np.ndarray:
        """A (length × tip) map of ``key`` ("speed", "efficiency" or a design quantity such as
        "strain") for one tiller [and string mass]."""
        k = self.tiller.index(tiller)
        if key in ("speed", "efficiency"):
            return getattr(self, key)[:, :, k, self.index(string_gr=string_gr)[3]]
        return self.limbs[key][:, :, k]


def plot_map(atlas: Atlas, key: str, tiller: str, string_gr=None, ax=None, levels=None,
             label: str | None = None, cmap: str = "viridis", contour_fmt: str = "%.0f",
             vmin=None, vmax=None, scale: float = 1.0):
    """A heat map of one quantity (times ``scale``) over bow length (x) and tip width (y), with
    contour lines at ``levels``; cells that could not be shot stay blank."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 4.2))
    z = scale * atlas.map(key, tiller, string_gr).T
    L, W = atlas.length_in, atlas.tip_width_in
    mesh = ax.pcolormesh(L, W, z, shading="nearest", cmap=cmap, vmin=vmin, vmax=vmax)
    cs = ax.contour(L, W, z, levels=levels if levels is not None else 8, colors="k",
                    linewidths=0.7)
    ax.clabel(cs, fmt=contour_fmt, fontsize=8)
    ax.figure.colorbar(mesh, ax=ax, label=label or key)
    ax.set_xlabel("bow length [in]")
    ax.set_ylabel("tip width [in]")
    return ax


# --- command line ---------------------------------------------------------------------------------

def main(argv: Sequence[str] | None = None) -> int:
    """``python -m bowlib.paper.atlas [--out PATH] [--workers K] [--scheduler ADDRESS] [--n N]
    [--small]``: compute the atlas on a dask cluster; with ``--out``, write it there."""
    import argparse
    p = argparse.ArgumentParser(prog="python -m bowlib.paper.atlas",
                                description="the design atlas, computed on a dask cluster")
    p.add_argument("--out", default=None, help="results file, e.g. book/data/atlas.json "
                   "(without it, nothing is written)")
    p.add_argument("--workers", type=int, default=2,
                   help="worker processes of the local cluster (default 2)")
    p.add_argument("--scheduler", default=None,
                   help="address of a running dask scheduler (instead of a local cluster)")
    p.add_argument("--n", type=int, default=None, help="bars per limb (default the model's)")
    p.add_argument("--small", action="store_true", help="the test's 16-shot grid")
    p.add_argument("--chunk", type=int, default=None, help="shots per task")
    args = p.parse_args(argv)
    if args.workers < 1:
        p.error(f"--workers: must be at least 1, got {args.workers}")
    if args.n is not None and args.n < 1:
        p.error(f"--n: must be at least 1, got {args.n}")
    from contextlib import contextmanager

    from distributed import Client

    from ..cluster import local_cluster

    @contextmanager
    def remote(address):
        client = Client(address)
        try:
            yield client
        finally:
            client.close()

    grid = SMALL_GRID if args.small else GRID
    t0 = time.perf_counter()
    with (remote(args.scheduler) if args.scheduler else local_cluster(args.workers)) as client:
        workers = len(client.scheduler_info()["workers"])
        print(f"atlas: {grid.designs} designs ({grid.limbs} limbs × {len(grid.string_gr)} "
              f"string masses) on {workers} dask workers", file=sys.stderr)
        data = compute(grid, executor=client.get_executor(), n=args.n, chunk=args.chunk)
    data["run"]["workers"] = workers
    data["run"]["scheduler"] = "remote" if args.scheduler else "local"
    data["run"]["command_s"] = round(time.perf_counter() - t0, 2)
    data["settings"]["git_commit"] = _git_commit()
    import dask
    import distributed
    data["settings"]["versions"] = {"dask": dask.__version__,
                                    "distributed": distributed.__version__,
                                    "numpy": np.__version__,
                                    "python": sys.version.split()[0]}
    r = data["run"]
    print(f"atlas: {r['designs_made']}/{r['designs']} designs shot, {len(data['errors'])} "
          f"errors; {r['wall_s']:.1f} s wall ({r['build_s']:.1f} s building {r['limbs']} limbs, "
          f"{r['shoot_s']:.1f} s shooting), {r['designs_per_s']:.1f} designs/s; "
          f"{r['command_s']:.1f} s with the cluster's start, the resolution check and its "
          f"close", file=sys.stderr)
    text = json.dumps(data, separators=(",", ":"))
    if args.out is None:
        return 0
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text + "\n", encoding="utf-8")
    print(f"wrote {path} ({len(text) / 1e3:.0f} kB)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
