"""Command line: ``python -m bowlib COMMAND …`` (or the ``bowlib`` console script).

Every command takes a preset name (``kl``) or the path of a bow file.  Bad input ends with one
line on stderr naming the key and the problem, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Sequence

import numpy as np

from . import units as u
from .bow import BowFileError, load_bow, presets
from .recording import RecordingError

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input."""


def _round(x: float, digits: int = 6) -> float:
    return float(f"{x:.{digits}g}")


def _json_ready(obj):
    if isinstance(obj, dict):
        return {k: _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        if not math.isfinite(obj):
            raise UsageError(f"internal: a result is not finite ({obj})")
        return _round(float(obj), 8)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _emit(data: dict, as_json: bool, lines: Sequence[str]) -> None:
    if as_json:
        print(json.dumps(_json_ready(data), indent=2))
    else:
        print("\n".join(lines))


# --- static ---------------------------------------------------------------------------------------

def cmd_static(args: argparse.Namespace) -> None:
    from .statics import DEFAULT_N, draw_curve
    bow = load_bow(args.bow)
    curve = draw_curve(bow, n=args.elements or DEFAULT_N, points=args.points)
    data = {
        "name": bow.name,
        "draw_weight_lbf": curve.draw_weight / u.LBF,
        "stored_energy_ftlb": curve.stored_energy / u.FTLB,
        "max_strain": curve.full_draw_strain,
        "string_length_in": curve.string_rest_length / u.IN,
        "brace_in": bow.brace / u.IN,
        "draw_in_full": bow.draw / u.IN,
        "brace_tension_lbf": curve.brace_tension / u.LBF,
        "static_quality": curve.static_quality,
    }
    lines = [
        f"{bow.name}: brace {bow.brace / u.IN:.2f} in, full draw {bow.draw / u.IN:.2f} in",
        f"  draw weight     {curve.draw_weight / u.LBF:8.2f} lbf",
        f"  stored energy   {curve.stored_energy / u.FTLB:8.2f} ft-lb",
        f"  max strain      {curve.full_draw_strain:8.5f}  ({100 * curve.full_draw_strain:.2f} %)",
        f"  string length   {curve.string_rest_length / u.IN:8.2f} in (unstretched, tip to tip)",
        f"  brace tension   {curve.brace_tension / u.LBF:8.2f} lbf",
    ]
    if args.curve:
        data["draw_in"] = list(curve.draw / u.IN)
        data["force_lbf"] = list(curve.force / u.LBF)
        lines.append("  draw_in   force_lbf")
        lines += [f"  {d / u.IN:7.3f}  {f / u.LBF:9.3f}" for d, f in zip(curve.draw, curve.force)]
        if bow.material.hysteresis > 0:
            from .statics import letdown_curve  # provided with the hysteresis model
            down = letdown_curve(curve)
            data["letdown_force_lbf"] = list(down / u.LBF)
            lines.append("  let-down force_lbf: " + ", ".join(f"{f / u.LBF:.3f}" for f in down))
    _emit(data, args.json, lines)


# --- shoot ----------------------------------------------------------------------------------------

def _parse_masses(text: str, flag: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{flag}: expected a number or a comma-separated list, got {text!r}")
    if not values:
        raise UsageError(f"{flag}: expected a number, got {text!r}")
    for v in values:
        if not (math.isfinite(v) and v > 0):
            raise UsageError(f"{flag}: must be positive, got {v:g}")
    return values


def cmd_shoot(args: argparse.Namespace) -> None:
    from . import models
    bow = load_bow(args.bow)
    try:
        model = models.get(args.model)
    except ValueError as exc:
        raise UsageError(str(exc))
    if args.arrow_gr is not None and args.gpp is not None:
        raise UsageError("--arrow-gr and --gpp: give one or the other")
    if args.gpp is not None:
        gpp = _parse_masses(args.gpp, "--gpp")
        # grains per pound of the model's own draw weight (as the paper's 10 gr/lb case)
        weight_lbf = model.shoot(bow).draw_weight / u.LBF
        masses = [g * weight_lbf * u.GR for g in gpp]
    elif args.arrow_gr is not None:
        masses = [m * u.GR for m in _parse_masses(args.arrow_gr, "--arrow-gr")]
    else:
        masses = [bow.arrow.mass]
    shots = [model.shoot(bow, arrow_mass=m) for m in masses]
    if len(shots) == 1:
        s = shots[0]
        data = s.summary()
        lines = [
            f"{bow.name}, {args.model} model, arrow {s.arrow_mass / u.GR:.1f} gr",
            f"  draw weight     {s.draw_weight / u.LBF:8.2f} lbf",
            f"  stored energy   {s.stored_energy / u.FTLB:8.2f} ft-lb",
            f"  arrow speed     {s.arrow_speed / u.FPS:8.2f} ft/s",
            f"  efficiency      {s.efficiency:8.4f}",
            "  energy at arrow exit (fraction of stored energy):",
        ] + [f"    {k:15s} {v / s.stored_energy:7.4f}" for k, v in s.energy_balance.items()]
        _emit(data, args.json, lines)
        return
    from .fit import virtual_mass_fit
    m = np.array([s.arrow_mass for s in shots])
    v = np.array([s.arrow_speed for s in shots])
    fit = virtual_mass_fit(m, v, shots[0].stored_energy)
    data = {"model": args.model, "draw_weight_lbf": shots[0].draw_weight / u.LBF,
            "stored_energy_ftlb": shots[0].stored_energy / u.FTLB,
            "shots": [s.summary() for s in shots],
            "virtual_mass_fit": {"eta_A_ftlb": fit.eta_A / u.FTLB,
                                 "virtual_mass_gr": fit.virtual_mass / u.GR,
                                 "rms_fps": fit.rms / u.FPS}}
    lines = [f"{bow.name}, {args.model} model",
             "  arrow_gr  speed_fps  efficiency"]
    lines += [f"  {s.arrow_mass / u.GR:8.1f}  {s.arrow_speed / u.FPS:9.2f}  {s.efficiency:10.4f}"
              for s in shots]
    lines.append(f"  fit v^2 = 2*eta*A/(m + K): eta*A = {fit.eta_A / u.FTLB:.3f} ft-lb, "
                 f"K = {fit.virtual_mass / u.GR:.1f} gr, rms {fit.rms / u.FPS:.3f} ft/s")
    _emit(data, args.json, lines)


# --- diagnose -------------------------------------------------------------------------------------

def cmd_diagnose(args: argparse.Namespace) -> None:
    from .diagnose import diagnose, plot_residuals
    from .recording import load as load_recording
    bow = load_bow(args.bow)
    rec = load_recording(args.recording)
    effects = None
    if args.effects:
        effects = [e.strip() for e in args.effects.split(",") if e.strip()]
    d = diagnose(bow, rec, effects=effects)
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        if d.fit_before:
            fig = plot_residuals(d, rec)
            fig.savefig(args.plot, dpi=110)
    data = d.to_json()
    cal = d.calibrated
    lines = [f"verdict: {d.verdict}" + (f" (about equally: {', '.join(d.ambiguous[1:])})"
                                        if d.ambiguous else ""),
             f"effects: {', '.join(d.effects) or 'none'}; explained: "
             f"{'yes' if d.explained else 'no'}",
             f"calibrated E: {cal['E_psi']:.4g} psi ({cal['E_factor']:.3f} x the file's)"
             + (f"; brace {cal['brace_in']:.3f} in, limb density x "
                f"{cal['limb_density_factor']:.3f}" if "brace_in" in cal else ""),
             "", d.explanation, "",
             f"{'candidate':18s} {'score (BIC)':>11s} {'better by':>9s}  parameters"]
    for c in data["candidates"]:
        par = ", ".join(f"{k}={v:.4g}" for k, v in c["parameters"].items()
                        if not k.endswith("_sigma"))
        lines.append(f"{c['effect']:18s} {c['score']:11.1f} {c['delta_score']:9.1f}  {par}")
    lines.append("")
    for ch in d.fit_before:
        b, a = d.fit_before[ch], d.fit_after[ch]
        lines.append(f"{ch:12s} rms before {b['rms']:.3f} {b['unit']}, after {a['rms']:.3f} "
                     f"{a['unit']}")
    if args.plot:
        lines.append(f"residual plot: {args.plot}")
    _emit(data, args.json, lines)


# --- main -----------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # exit 2 with one line, as for bad input
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="bowlib", description="Mechanics of the bow and arrow. BOW is a preset "
                f"({', '.join(presets())}) or the path of a bow file (TOML).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    st = sub.add_parser("static", help="braced state, force-draw curve, stored energy")
    st.add_argument("bow")
    st.add_argument("--json", action="store_true", help="print JSON")
    st.add_argument("--curve", action="store_true",
                    help="add the force-draw curve (draw_in, force_lbf) from brace to full draw")
    st.add_argument("--points", type=int, default=33, help="draw positions on the curve")
    st.add_argument("--elements", type=int, default=None, help="bars per limb")
    st.set_defaults(func=cmd_static)

    sh = sub.add_parser("shoot", help="shoot an arrow: speed, efficiency, energy balance")
    sh.add_argument("bow")
    sh.add_argument("--model", default="detailed",
                    help="hickman, marlow, simple or detailed (default)")
    sh.add_argument("--arrow-gr", default=None,
                    help="arrow mass [gr]; a comma-separated list sweeps arrows")
    sh.add_argument("--gpp", default=None,
                    help="arrow mass in grains per pound of the model's draw weight (e.g. 10)")
    sh.add_argument("--json", action="store_true", help="print JSON")
    sh.set_defaults(func=cmd_shoot)

    dg = sub.add_parser("diagnose", help="compare a bow file with recordings: locate the "
                        "mismatch, name and fit the missing physics")
    dg.add_argument("bow")
    dg.add_argument("recording", help="recording (JSON: force_draw, let_down, chronograph)")
    dg.add_argument("--json", action="store_true", help="print JSON")
    dg.add_argument("--plot", default=None, metavar="FILE.png",
                    help="save the residuals before and after, per channel")
    dg.add_argument("--effects", default=None,
                    help="comma-separated candidates (default: hysteresis, string_elasticity, "
                    "string_mass, limb_set; also: damping)")
    dg.set_defaults(func=cmd_diagnose)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if getattr(args, "points", 2) < 2:
            raise UsageError("--points: need at least 2")
        if getattr(args, "elements", None) is not None and args.elements < 2:
            raise UsageError("--elements: need at least 2")
        args.func(args)
    except (BowFileError, RecordingError, UsageError, ValueError) as exc:
        # every input error is a ValueError naming the key; one line, no traceback
        print(f"bowlib: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
