"""Command line: ``python -m bowlib COMMAND …`` (or the ``bowlib`` console script).

``python -m bowlib convert IN OUT`` converts between bowlib TOML (``.toml``) and VirtualBow
0.9.x (``.bow``) bow files, by the extensions (:mod:`bowlib.io.virtualbow`).

Every command takes a preset name (``kl``) or the path of a bow file.  Bad input ends with one
line on stderr naming the key and the problem, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from typing import Sequence

import numpy as np

from . import units as u
from .bow import BowFileError, check_arrow_mass, load_bow, presets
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

PLAUSIBLE_DRAW_WEIGHT_LBF = (1.0, 1000.0)   # outside: warn (check the units of E and t)


def design_warnings(bow, curve) -> list[str]:
    """Warnings about a design that is shot all the same: strained past its material's
    ``[material] strain_limit``, or a draw weight no bow has."""
    out = []
    strain = curve.full_draw_strain
    limit = bow.material.strain_limit
    if strain > limit:
        i = int(np.argmax(curve.max_strain > limit))
        out.append(f"max strain {100 * strain:.2f} % at full draw is beyond the material's "
                   f"limit ([material] strain_limit = {100 * limit:.3g} %; reached at "
                   f"{curve.draw[i] / u.IN:.1f} in of draw): the limbs would take a set or "
                   f"break")
    w = curve.draw_weight / u.LBF
    lo, hi = PLAUSIBLE_DRAW_WEIGHT_LBF
    if not lo <= w <= hi:
        out.append(f"draw weight {w:.4g} lbf is far from any bow's ({lo:g} to {hi:g} lbf): "
                   f"check [material] E_psi and the limb's dimensions and their units")
    return out


def _warn(warnings_: Sequence[str]) -> None:
    for w in warnings_:
        print(f"bowlib: warning: {w}", file=sys.stderr)


def _converged(bow, n: int):
    """Draw weight and stored energy extrapolated to n -> inf (Richardson, O(n^-2), from n and
    n/2 bars) [N], [J]."""
    from .statics import draw_curve
    fine = draw_curve(bow, n=n, points=2)
    coarse = draw_curve(bow, n=max(n // 2, 2), points=2)
    r = (n / max(n // 2, 2)) ** 2
    return ((r * fine.draw_weight - coarse.draw_weight) / (r - 1),
            (r * fine.stored_energy - coarse.stored_energy) / (r - 1))


def cmd_static(args: argparse.Namespace) -> None:
    from .statics import DEFAULT_N, draw_curve
    bow = load_bow(args.bow)
    n = args.elements or DEFAULT_N
    curve = draw_curve(bow, n=n, points=args.points)
    warns = design_warnings(bow, curve)
    w_inf, a_inf = _converged(bow, n)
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
        "bars_per_limb": n,
        "converged": {"draw_weight_lbf": w_inf / u.LBF, "stored_energy_ftlb": a_inf / u.FTLB},
        "strain_limit": bow.material.strain_limit,
        "warnings": warns,
    }
    lines = [
        f"{bow.name}: brace {bow.brace / u.IN:.2f} in, full draw {bow.draw / u.IN:.2f} in "
        f"(exact statics, {n} bars per limb)",
        f"  draw weight     {curve.draw_weight / u.LBF:8.2f} lbf   (n -> inf: "
        f"{w_inf / u.LBF:.2f})",
        f"  stored energy   {curve.stored_energy / u.FTLB:8.2f} ft-lb (n -> inf: "
        f"{a_inf / u.FTLB:.2f})",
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
    _warn(warns)
    _emit(data, args.json, lines)


# --- shoot ----------------------------------------------------------------------------------------

def _parse_masses(text: str, flag: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{flag}: expected a number or a comma-separated list, got {text!r}")
    if not values:
        raise UsageError(f"{flag}: expected a number, got {text!r}")
    if len(values) > MAX_ARROWS:
        raise UsageError(f"{flag}: {len(values)} arrows; at most {MAX_ARROWS} in one command")
    for v in values:
        if not (math.isfinite(v) and v > 0):
            raise UsageError(f"{flag}: must be positive, got {v:g}")
    return values


MAX_ARROWS = 200


def _model_statics(name: str, bow):
    """The model's own draw weight [N] and stored energy [J], without shooting an arrow."""
    if name == "detailed":
        from .models.detailed import CURVE_POINTS, DEFAULT_N
        from .statics import draw_curve
        c = draw_curve(bow, n=DEFAULT_N, points=CURVE_POINTS)
        return c.draw_weight, c.stored_energy
    from . import models
    lb = models.get(name).build(bow)
    return lb.draw_weight, lb.stored_energy


def _discretisation(name: str) -> str:
    if name == "detailed":
        from .models.detailed import DEFAULT_N
        return f"the detailed model's chain of {DEFAULT_N} bars per limb"
    return f"the {name} model's own lever"


def cmd_shoot(args: argparse.Namespace) -> None:
    from . import models
    from .statics import DEFAULT_N as STATIC_N, draw_curve
    bow = load_bow(args.bow)
    try:
        model = models.get(args.model)
    except ValueError as exc:
        raise UsageError(str(exc))
    if args.arrow_gr is not None and args.gpp is not None:
        raise UsageError("--arrow-gr and --gpp: give one or the other")
    opts = {}
    if args.string is not None:
        if args.model != "detailed":
            raise UsageError(f"--string: only the detailed model has a string model (got "
                             f"--model {args.model})")
        if args.string not in ("flexible", "straight"):
            raise UsageError(f"--string: flexible or straight, got {args.string!r}")
        opts["string_model"] = args.string
    if args.gpp is not None:
        gpp = _parse_masses(args.gpp, "--gpp")
        # grains per pound of the model's own draw weight (as the paper's 10 gr/lb case),
        # from its statics: the file's own arrow is not shot
        weight_lbf = _model_statics(args.model, bow)[0] / u.LBF
        masses = [g * weight_lbf * u.GR for g in gpp]
        flags = [f"--gpp {g:g} ({g * weight_lbf:.1f} gr)" for g in gpp]
    elif args.arrow_gr is not None:
        masses = [m * u.GR for m in _parse_masses(args.arrow_gr, "--arrow-gr")]
        flags = [f"--arrow-gr {m / u.GR:g}" for m in masses]
    else:
        masses = [bow.arrow.mass]
        flags = ["[arrow] mass_gr"]
    for m, flag in zip(masses, flags):
        if len(masses) == 1:
            check_arrow_mass(m, flag.split(" (")[0])
    static_curve = draw_curve(bow, n=STATIC_N, points=9)
    warns = design_warnings(bow, static_curve)
    if args.model == "marlow" and bow.string.inextensible:
        warns.append("--model marlow: this bow file has no [string] EA_lbf (an inextensible "
                     "string), and Marlow's model of an inextensible string is Hickman's: "
                     "these are Hickman's numbers; give the string's stiffness EA_lbf to see "
                     "its effect")
    w_static, a_static = _converged(bow, STATIC_N)
    shots, refused = [], []
    for m, flag in zip(masses, flags):
        try:
            shots.append(model.shoot(bow, arrow_mass=m, **opts))
        except BowFileError as exc:
            if len(masses) == 1:
                raise
            refused.append({"arrow_gr": m / u.GR, "error": str(exc)})
            warns.append(f"{flag}: refused: {exc}")
    if not shots:
        raise UsageError("every arrow was refused: " + "; ".join(
            f"{r['arrow_gr']:g} gr: {r['error']}" for r in refused))
    labels = {
        "draw_weight": f"the model's own ({_discretisation(args.model)}); the exact statics "
                       f"converged (n -> inf): {w_static / u.LBF:.2f} lbf",
        "virtual_mass_gr": "energy virtual mass of the shot, 2A/v^2 - m: every joule not in "
                           "the arrow counted as moving mass",
    }
    converged = {"draw_weight_lbf": w_static / u.LBF, "stored_energy_ftlb": a_static / u.FTLB}
    string_model = None
    if args.model == "detailed":
        from .models.detailed import _string_model
        string_model = _string_model(bow, args.string)
        label = f"detailed model ({string_model} string)"
    else:
        label = f"{args.model} model"
    if len(masses) == 1:
        s = shots[0]
        data = s.summary()
        if string_model:
            data["string_model"] = string_model
        data["statics_converged"] = converged
        data["labels"] = labels
        data["warnings"] = warns
        lines = [
            f"{bow.name}, {label}, arrow {s.arrow_mass / u.GR:.1f} gr",
            f"  draw weight     {s.draw_weight / u.LBF:8.2f} lbf   ({_discretisation(args.model)}; "
            f"statics n -> inf: {w_static / u.LBF:.2f})",
            f"  stored energy   {s.stored_energy / u.FTLB:8.2f} ft-lb (statics n -> inf: "
            f"{a_static / u.FTLB:.2f})",
            f"  arrow speed     {s.arrow_speed / u.FPS:8.2f} ft/s",
            f"  efficiency      {s.efficiency:8.4f}",
            f"  virtual mass    {s.virtual_mass / u.GR:8.1f} gr    (energy: 2A/v^2 - m)",
            "  energy at arrow exit (fraction of stored energy):",
        ] + [f"    {k:15s} {v / s.stored_energy:7.4f}" for k, v in s.energy_balance.items()]
        _warn(warns)
        _emit(data, args.json, lines)
        return
    from .fit import virtual_mass_fit
    m = np.array([s.arrow_mass for s in shots])
    v = np.array([s.arrow_speed for s in shots])
    fit = None
    if len(shots) >= 2 and np.ptp(m) > 0:
        fit = virtual_mass_fit(m, v, shots[0].stored_energy)
    data = {"model": args.model, "draw_weight_lbf": shots[0].draw_weight / u.LBF,
            "stored_energy_ftlb": shots[0].stored_energy / u.FTLB,
            "statics_converged": converged,
            "shots": [s.summary() for s in shots],
            "refused": refused,
            "labels": dict(labels, virtual_mass_fit=(
                "v^2 = 2 eta_A / (m + K) fitted to the speeds: K from how the speed falls with "
                "arrow mass, eta_A = eta_inf * A at most the stored energy A")),
            "warnings": warns}
    if string_model:
        data["string_model"] = string_model
    lines = [f"{bow.name}, {label} (draw weight {shots[0].draw_weight / u.LBF:.2f} "
             f"lbf, stored energy {shots[0].stored_energy / u.FTLB:.2f} ft-lb)",
             "  arrow_gr  speed_fps  efficiency  virtual_mass_gr (energy: 2A/v^2 - m)"]
    lines += [f"  {s.arrow_mass / u.GR:8.1f}  {s.arrow_speed / u.FPS:9.2f}  {s.efficiency:10.4f}"
              f"  {s.virtual_mass / u.GR:15.1f}" for s in shots]
    lines += [f"  {r['arrow_gr']:8.1f}  refused (see the warning)" for r in refused]
    if fit is not None:
        data["virtual_mass_fit"] = {"eta_A_ftlb": fit.eta_A / u.FTLB,
                                    "virtual_mass_gr": fit.virtual_mass / u.GR,
                                    "rms_fps": fit.rms / u.FPS,
                                    "eta_inf": fit.eta_A / shots[0].stored_energy,
                                    "at_bound": fit.at_bound}
        lines.append(f"  fit v^2 = 2*eta*A/(m + K) (K from the speeds' fall with arrow mass): "
                     f"eta*A = {fit.eta_A / u.FTLB:.3f} ft-lb, K = {fit.virtual_mass / u.GR:.1f} "
                     f"gr, rms {fit.rms / u.FPS:.3f} ft/s")
        if fit.at_bound:
            lines.append("  (eta*A held at the stored energy: unconstrained, the fit would "
                         "exceed it, as K changes with arrow mass over these arrows)")
    _warn(warns)
    _emit(data, args.json, lines)


# --- diagnose -------------------------------------------------------------------------------------

PLOT_FORMATS = ("png", "pdf", "svg", "jpg", "jpeg", "eps", "ps", "tif", "tiff", "webp")


def _check_output(path: str, flag: str) -> None:
    """A file to be written later: its folder must exist and be writable, its type known
    (checked before a long computation, not after)."""
    import os
    from pathlib import Path
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"{flag}: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{flag}: the folder {str(folder)!r} is not writable")
    if p.is_dir():
        raise UsageError(f"{flag}: {path!r} is a folder; give a file name such as "
                         f"residuals.png")
    ext = p.suffix.lower().lstrip(".")
    if ext not in PLOT_FORMATS:
        raise UsageError(f"{flag}: unknown image type {p.suffix!r}; use one of "
                         f"{', '.join('.' + x for x in PLOT_FORMATS[:4])}")

def cmd_diagnose(args: argparse.Namespace) -> None:
    from .diagnose import diagnose, plot_residuals
    from .recording import load as load_recording
    bow = load_bow(args.bow)
    rec = load_recording(args.recording)
    if args.plot:
        _check_output(args.plot, "--plot")
    effects = None
    if args.effects:
        effects = [e.strip() for e in args.effects.split(",") if e.strip()]
    d = diagnose(bow, rec, effects=effects)
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        if d.fit_before:
            fig = plot_residuals(d, rec)
            try:
                fig.savefig(args.plot, dpi=110)
            except (OSError, ValueError) as exc:
                raise UsageError(f"--plot: cannot write {args.plot!r}: {exc}") from None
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


# --- convert --------------------------------------------------------------------------------------

def cmd_convert(args: argparse.Namespace) -> None:
    """Convert a bow file between bowlib's TOML (.toml) and VirtualBow's JSON (.bow)."""
    import warnings
    from pathlib import Path
    from .bow import load, dump
    from .io import virtualbow
    kinds = {".toml": "bowlib TOML", ".bow": "VirtualBow"}
    src, dst = Path(args.input), Path(args.output)
    for path, what in ((src, "IN"), (dst, "OUT")):
        if path.suffix.lower() not in kinds:
            raise UsageError(f"{what} {str(path)!r}: unknown kind of bow file "
                             f"{path.suffix or '(no extension)'!r}; use .toml (bowlib) or "
                             f".bow (VirtualBow)")
    if src.suffix.lower() == ".toml" and not src.exists() and "/" not in args.input:
        bow = load_bow(src.stem)            # a preset name given as NAME.toml
    else:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            bow = virtualbow.load(src) if src.suffix.lower() == ".bow" else load(src)
        for w in caught:
            print(f"bowlib: note: {w.message}", file=sys.stderr)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if dst.suffix.lower() == ".bow":
            unit = bow.limb_length if args.vb091_units else 1.0
            text = virtualbow.dumps(bow, length_unit=unit)
        else:
            from .bow import dumps
            text = dumps(bow)
    for w in caught:
        print(f"bowlib: note: {w.message}", file=sys.stderr)
    try:
        dst.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UsageError(f"OUT {str(dst)!r}: cannot write: {exc.strerror}")
    data = {"input": str(src), "output": str(dst), "from": kinds[src.suffix.lower()],
            "to": kinds[dst.suffix.lower()], "name": bow.name}
    _emit(data, args.json, [f"{src} ({data['from']}) -> {dst} ({data['to']})"])


# --- main -----------------------------------------------------------------------------------------

class _notes_on_stderr:
    """While a command runs, a UserWarning (e.g. what a VirtualBow import drops) is one line on
    stderr, ``bowlib: note: ...``."""

    def __enter__(self):
        import warnings
        self._saved = warnings.showwarning
        warnings.showwarning = lambda message, *a, **k: print(f"bowlib: note: {message}",
                                                             file=sys.stderr)
        return self

    def __exit__(self, *exc):
        import warnings
        warnings.showwarning = self._saved
        return False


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
    sh.add_argument("--string", default=None, metavar="flexible|straight",
                    help="detailed model: the string flexes (a chain of point masses, the "
                    "arrow in unilateral contact) or stays straight (Kooi's model); default: "
                    "the bow file's [string] model, else the library's default")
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

    cv = sub.add_parser("convert", help="convert a bow file between bowlib TOML (.toml) and "
                        "VirtualBow 0.9.x (.bow), by the extensions")
    cv.add_argument("input", metavar="IN", help="bow file to read (.toml or .bow)")
    cv.add_argument("output", metavar="OUT", help="bow file to write (.toml or .bow)")
    cv.add_argument("--vb091-units", action="store_true",
                    help="write the .bow in a length unit equal to the working limb, so that "
                    "VirtualBow 0.9.1 computes the design despite its width defect (read it "
                    "back with bowlib.io.virtualbow.load(path, length_unit=...))")
    cv.add_argument("--json", action="store_true", help="print JSON")
    cv.set_defaults(func=cmd_convert)
    return p


MAX_POINTS = 2001
MAX_ELEMENTS = 400      # --elements (the API allows up to statics.MAX_N)


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        MAX_N = MAX_ELEMENTS
        if not 2 <= getattr(args, "points", 2) <= MAX_POINTS:
            raise UsageError(f"--points: need 2 to {MAX_POINTS}, got {args.points}")
        if getattr(args, "elements", None) is not None and not 2 <= args.elements <= MAX_N:
            raise UsageError(f"--elements: need 2 to {MAX_N} bars per limb, got "
                             f"{args.elements} (the default 48 is within 0.05 % of the "
                             f"converged draw weight)")
        with np.errstate(all="ignore"), warnings.catch_warnings(), _notes_on_stderr():
            # a non-finite intermediate is caught and said in words, never printed raw
            warnings.simplefilter("ignore", RuntimeWarning)
            args.func(args)
    except (BowFileError, RecordingError, UsageError, ValueError) as exc:
        # every input error is a ValueError naming the key; one line, no traceback
        print(f"bowlib: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (ArithmeticError, RecursionError, MemoryError) as exc:
        print(f"bowlib: error: cannot compute this input ({type(exc).__name__}: "
              f"{_one_line(exc)})", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
