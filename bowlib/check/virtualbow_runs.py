"""bowlib and VirtualBow side by side: the runs behind the chapter ``book/virtualbow.ipynb``.

VirtualBow (0.9.1, github.com/bow-simulation/virtualbow) is an outside reference, never a dependency: this module
runs it when given the path of a folder holding its command-line solver and the runner ``vb.py``
(which writes a VirtualBow model from a bowlib TOML design), and stores what VirtualBow computed in
``book/data/virtualbow.json``; the chapter computes bowlib's side live and reads VirtualBow's::

    python -m bowlib.check.virtualbow_runs PATH/TO/virtualbow --out book/data/virtualbow.json

(``--quick``: fewer cases, for a look.)  Without ``--out`` it prints the results.

Two kinds of comparison:

* **Same design, bowlib's conventions** (``conv="bowlib"`` of the runner: VirtualBow's limb a thin
  layer of the same EI(s) and mass per length, the string on the centre line): statics of the
  designs, arrow speeds over arrow masses and string masses for KL, the tip-width study, and the
  width defect of VirtualBow 0.9.1 (its ``unit_fix`` on and off).
* **VirtualBow's own conventions** (``native``): ``.bow`` files that :mod:`bowlib.io.virtualbow`
  writes for layered designs (and the hand-written test files), run by VirtualBow as they are
  (lengths rescaled to the working limb so that 0.9.1 computes the design the file means), beside
  bowlib's import of the same file; with the file's string, and with a light one (5 % of its mass)
  (the string's dynamics then drop out).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from .. import units as u
from ..bow import Bow, Layer, Material, dumps, layered_limb, layered_reference, preset

__all__ = ["designs", "tip_designs", "native_designs", "native_files", "ARROWS_GR",
           "STRINGS_GR", "LIGHT_STRING", "run", "bowlib_shot", "load_vb"]

ARROWS_GR = (300.0, 385.0, 500.0, 700.0)
STRINGS_GR = (25.0, 105.0, 200.0)
LIGHT_STRING = 0.05          # the light string: this fraction of the file's string mass
DATA_FILES = ("vb_two_layers.bow", "vb_reflex_arc.bow")
HANDLE_ANGLE = 0.1           # rad: the reflex test file with its limbs turned at the handle
REFINED_ELEMENTS = 80        # VirtualBow's limb elements for the refined three-layer run


def load_vb(path: str | Path):
    """Import the runner ``vb.py`` from the folder ``path``."""
    path = Path(path)
    spec = importlib.util.spec_from_file_location("vb", path / "vb.py")
    if spec is None or not (path / "vb.py").is_file():
        raise FileNotFoundError(f"{path}: no vb.py here")
    vb = importlib.util.module_from_spec(spec)
    sys.modules["vb"] = vb
    spec.loader.exec_module(vb)
    return vb


def tip_designs() -> dict[str, Bow]:
    """The tip-width study (c) of the design-studies chapter: 0.25/0.50/0.75 in tips, circular-arc
    tiller and constant thickness, yew, 40 lb at 28 in."""
    from ..paper.design_studies import _tip_bow
    return {f"{t:.2f} in tips, {tiller}": _tip_bow(t, tiller)
            for tiller in ("circular-arc", "constant") for t in (0.25, 0.5, 0.75)}


def designs() -> dict[str, Bow]:
    """The designs compared in bowlib's conventions: KL and the tip-width study."""
    return {"KL": preset("kl"), **tip_designs()}


def _layered(base: Bow, name: str, **limb) -> Bow:
    glass = (5.5e6 * u.PSI, 120.0 * u.LB_FT3)
    layers = (Layer("glass back", *glass, (0.05 * u.IN,) * 3),
              Layer("maple core", 1.6e6 * u.PSI, 43.0 * u.LB_FT3,
                    (0.35 * u.IN, 0.25 * u.IN, 0.20 * u.IN)),
              Layer("glass belly", *glass, (0.04 * u.IN,) * 3))
    lim = layered_limb(base.limb.s, base.limb.width, layers, **limb)
    E, rho = layered_reference(lim)
    return dataclasses.replace(base, name=name, limb=lim, material=Material(E=E, density=rho))


def native_designs() -> dict[str, Bow]:
    """Layered designs (glass, tapering maple core, glass) on KL's outline, written as .bow
    files in VirtualBow's conventions: straight, with 1.5 in set, and 1 in reflex; and KL."""
    kl = preset("kl")
    return {"KL (one layer)": kl,
            "layered": _layered(kl, "layered"),
            "layered, 1.5 in set": _layered(kl, "layered-set", set=1.5 * u.IN),
            "layered, 1 in reflex": _layered(kl, "layered-reflex", set=-1.0 * u.IN)}


def native_files() -> dict[str, dict]:
    """The VirtualBow models (SI dicts) of the native comparison: the exporter's files of
    :func:`native_designs` and the hand-written test files."""
    from ..io import virtualbow as vio
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, bow in native_designs().items():
            out[name] = vio.to_dict(bow)
    tests = Path(__file__).resolve().parents[2] / "tests" / "data"
    for f in DATA_FILES:
        if (tests / f).is_file():
            out[f] = json.loads((tests / f).read_text())
    if "vb_two_layers.bow" in out:
        still = json.loads(json.dumps(out["vb_two_layers.bow"]))
        still["damping"] = {"damping_ratio_limbs": 0.0, "damping_ratio_string": 0.0}
        out["vb_two_layers.bow, undamped"] = still
    if "vb_reflex_arc.bow" in out:
        angled = json.loads(json.dumps(out["vb_reflex_arc.bow"]))
        angled["dimensions"]["handle_angle"] = HANDLE_ANGLE
        out["vb_reflex_arc.bow, handle angle"] = angled
    return out


def light_string(data: dict) -> dict:
    """The same VirtualBow model with a string of :data:`LIGHT_STRING` of its mass."""
    d = json.loads(json.dumps(data))
    d["string"]["strand_density"] *= LIGHT_STRING
    return d


def bowlib_shot(bow: Bow, arrow_mass: float | None = None):
    """bowlib's detailed model: one shot."""
    from ..models import detailed
    return detailed.simulate(bow, bow.arrow.mass if arrow_mass is None else arrow_mass).shot


def _vb_native(vb, data: dict) -> dict:
    from ..io import virtualbow as vio
    L = vio.profile_length(data)
    out, wall = vb.solve(vio.rescale(data, L), dynamic=True)
    st = vb._summary_static(out, L)
    return {"draw_weight_lbf": st["draw_weight_lbf"], "stored_energy_ftlb":
            st["stored_energy_ftlb"], "speed_fps": out["dynamics"]["final_vel_arrow"] * L / u.FPS,
            "string_mass_gr": out["setup"]["string_mass"] / u.GR, "wall_s": wall}


def run_native(vb_path: str | Path, names, log=print) -> dict:
    """VirtualBow on the native files ``names`` only (to add cases to a results file)."""
    vb = load_vb(vb_path)
    files = native_files()
    out = {}
    for name in names:
        if name not in files:
            raise KeyError(f"{name!r}: not a native file; known: {', '.join(files)}")
        heavy = _vb_native(vb, files[name])
        light = _vb_native(vb, light_string(files[name]))
        out[name] = {**heavy, "speed_light_fps": light["speed_fps"],
                     "string_mass_light_gr": light["string_mass_gr"]}
        log(f"native {name}: {out[name]}")
    return out


def run(vb_path: str | Path, quick: bool = False, log=print) -> dict:
    """Run VirtualBow on every case; return the results (VirtualBow's numbers)."""
    vb = load_vb(vb_path)
    res: dict = {"virtualbow": "0.9.1", "conv": {"bowlib": "thin layer, centre-line "
                 "conventions (vb.py conv='bowlib', thin=0.05)", "native": "real sections, "
                 "VirtualBow's conventions"}, "settings": {"n_limb": 20, "n_string": 25}}
    ds = designs()
    if quick:
        ds = dict(list(ds.items())[:2])
    res["statics"] = {}
    res["defect"] = {}
    for name, bow in ds.items():
        text = dumps(bow)
        fixed = vb.run(text, dynamic=False)
        raw = vb.run(text, dynamic=False, unit_fix=False)
        res["statics"][name] = {"draw_weight_lbf": fixed["draw_weight_lbf"],
                                "stored_energy_ftlb": fixed["stored_energy_ftlb"]}
        res["defect"][name] = {"draw_weight_lbf": raw["draw_weight_lbf"],
                               "stored_energy_ftlb": raw["stored_energy_ftlb"]}
        log(f"statics {name}: {fixed['draw_weight_lbf']:.2f} lbf (0.9.1 as is "
            f"{raw['draw_weight_lbf']:.2f})")
    kl = preset("kl")
    kl_text = dumps(kl)
    arrows = ARROWS_GR[:2] if quick else ARROWS_GR
    r = vb.run(kl_text, list(arrows))
    res["arrows"] = {f"{s['arrow_gr']:g}": s["speed_fps"] for s in r["shots"]}
    res["timing"] = {"virtualbow_bowlib_conv_s": r["shots"][1]["dynamic_wall_s"]}
    r_raw = vb.run(kl_text, [385.0], unit_fix=False)
    res["defect_speed_fps"] = {"KL": r_raw["shots"][0]["speed_fps"]}
    log(f"arrows: {res['arrows']}")
    res["strings"] = {}
    for m in (STRINGS_GR[:2] if quick else STRINGS_GR):
        r = vb.run(kl_text, [385.0], string_mass=m * u.GR)
        res["strings"][f"{m:g}"] = r["shots"][0]["speed_fps"]
    log(f"strings: {res['strings']}")
    res["tips"] = {}
    for name, bow in tip_designs().items():
        if quick and len(res["tips"]) >= 2:
            break
        r = vb.run(dumps(bow), [bow.arrow.mass / u.GR])
        res["tips"][name] = {"draw_weight_lbf": r["draw_weight_lbf"],
                             "stored_energy_ftlb": r["stored_energy_ftlb"],
                             "speed_fps": r["shots"][0]["speed_fps"]}
        log(f"tips {name}: {res['tips'][name]}")
    res["native"] = {}
    for name, data in native_files().items():
        if quick and len(res["native"]) >= 2:
            break
        heavy = _vb_native(vb, data)
        light = _vb_native(vb, light_string(data))
        res["native"][name] = {**heavy, "speed_light_fps": light["speed_fps"],
                               "string_mass_light_gr": light["string_mass_gr"]}
        log(f"native {name}: {res['native'][name]}")
    res["timing"]["virtualbow_native_s"] = res["native"]["KL (one layer)"]["wall_s"]
    # the three-layer file (a layer ends abruptly) with finer VirtualBow elements
    files = native_files()
    if "vb_two_layers.bow" in files and not quick:
        fine = json.loads(json.dumps(files["vb_two_layers.bow"]))
        fine["settings"]["n_limb_elements"] = REFINED_ELEMENTS
        from ..io import virtualbow as vio
        L = vio.profile_length(fine)
        out, _ = vb.solve(vio.rescale(fine, L), dynamic=False)
        st = vb._summary_static(out, L)
        res["refined"] = {"vb_two_layers.bow": {"n_limb_elements": REFINED_ELEMENTS,
                                                "draw_weight_lbf": st["draw_weight_lbf"],
                                                "stored_energy_ftlb": st["stored_energy_ftlb"]}}
        log(f"refined: {res['refined']}")
    # bowlib's time for the same shot, measured in this run
    t0 = time.perf_counter()
    reps = 5
    for _ in range(reps):
        bowlib_shot(kl)
    res["timing"]["bowlib_detailed_s"] = (time.perf_counter() - t0) / reps
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Run VirtualBow 0.9.1 beside bowlib (the chapter "
                                 "'bowlib and VirtualBow side by side')")
    ap.add_argument("vb_path", help="folder with VirtualBow's solver (virtualbow-slv) and vb.py")
    ap.add_argument("--out", default=None, help="write the results here (JSON), e.g. "
                    "book/data/virtualbow.json")
    ap.add_argument("--quick", action="store_true", help="fewer cases")
    ap.add_argument("--native", default=None, metavar="NAME[;NAME]",
                    help="only these native files, merged into the --out file's results")
    a = ap.parse_args(argv)
    if a.native:
        res = json.loads(Path(a.out).read_text()) if a.out and Path(a.out).is_file() else {}
        res.setdefault("native", {}).update(run_native(a.vb_path, a.native.split(";")))
    else:
        res = run(a.vb_path, quick=a.quick)
    text = json.dumps(res, indent=1, sort_keys=True)
    if a.out:
        Path(a.out).write_text(text + "\n")
        print(f"wrote {a.out}")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


# --- the chapter's tables: bowlib live beside VirtualBow's stored numbers --------------------------

NATIVE_LABELS = {"vb_two_layers.bow": "test file: three layers", "vb_reflex_arc.bow":
                 "test file: reflex arc", "vb_reflex_arc.bow, handle angle":
                 "test file: reflex arc, handle angle 0.1 rad", "vb_two_layers.bow, undamped":
                 "test file: three layers, undamped"}


def _pct(a, b):
    return 100.0 * (a / b - 1.0)


def tables(data: dict) -> dict:
    """The chapter's tables (pandas DataFrames): bowlib computed now, VirtualBow's numbers from
    ``data`` (the file :func:`run` wrote).  Keys: statics, arrows, strings, tips, defect, native,
    timing."""
    import pandas as pd
    from ..io import virtualbow as vio
    from ..statics import draw_curve
    out = {}
    ds = designs()
    rows = []
    for name in [k for k in ds if k in data["statics"]]:
        vbr = data["statics"][name]
        c = draw_curve(ds[name])
        rows.append({"design": name, "bowlib [lbf]": c.draw_weight / u.LBF,
                     "VirtualBow [lbf]": vbr["draw_weight_lbf"],
                     "diff [%]": _pct(c.draw_weight / u.LBF, vbr["draw_weight_lbf"]),
                     "bowlib [ft-lb]": c.stored_energy / u.FTLB,
                     "VirtualBow [ft-lb]": vbr["stored_energy_ftlb"],
                     "diff E [%]": _pct(c.stored_energy / u.FTLB, vbr["stored_energy_ftlb"])})
    out["statics"] = pd.DataFrame(rows).set_index("design")
    kl = preset("kl")
    rows = []
    for m, v in sorted(data["arrows"].items(), key=lambda kv: float(kv[0])):
        s = bowlib_shot(kl, float(m) * u.GR)
        rows.append({"arrow [gr]": float(m), "bowlib [ft/s]": s.arrow_speed / u.FPS,
                     "VirtualBow [ft/s]": v, "diff [%]": _pct(s.arrow_speed / u.FPS, v)})
    out["arrows"] = pd.DataFrame(rows).set_index("arrow [gr]")
    rows = []
    for m, v in sorted(data["strings"].items(), key=lambda kv: float(kv[0])):
        b = kl.replace(string=dict(mass=float(m) * u.GR))
        s = bowlib_shot(b)
        rows.append({"string [gr]": float(m), "bowlib [ft/s]": s.arrow_speed / u.FPS,
                     "VirtualBow [ft/s]": v, "diff [%]": _pct(s.arrow_speed / u.FPS, v)})
    out["strings"] = pd.DataFrame(rows).set_index("string [gr]")
    tips = tip_designs()
    rows = []
    for name in [k for k in tips if k in data["tips"]]:
        vbr = data["tips"][name]
        b = tips[name]
        s = bowlib_shot(b)
        rows.append({"design": name, "arrow [gr]": b.arrow.mass / u.GR,
                     "bowlib [ft/s]": s.arrow_speed / u.FPS,
                     "VirtualBow [ft/s]": vbr["speed_fps"],
                     "diff [%]": _pct(s.arrow_speed / u.FPS, vbr["speed_fps"])})
    out["tips"] = pd.DataFrame(rows).set_index("design")
    rows = []
    for name in [k for k in ds if k in data["defect"]]:
        raw = data["defect"][name]
        fixed = data["statics"][name]
        rows.append({"design": name, "as meant [lbf]": fixed["draw_weight_lbf"],
                     "0.9.1 as is [lbf]": raw["draw_weight_lbf"],
                     "too much [%]": _pct(raw["draw_weight_lbf"], fixed["draw_weight_lbf"]),
                     "energy too much [%]": _pct(raw["stored_energy_ftlb"],
                                                 fixed["stored_energy_ftlb"])})
    out["defect"] = pd.DataFrame(rows).set_index("design")
    files = native_files()
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in [k for k in files if k in data["native"]]:
            vbr = data["native"][name]
            bow = vio.from_dict(files[name], name)
            light = vio.from_dict(light_string(files[name]), name)
            c = draw_curve(bow)
            s, sl = bowlib_shot(bow), bowlib_shot(light)
            rows.append({"file": NATIVE_LABELS.get(name, name),
                         "draw weight diff [%]": _pct(c.draw_weight / u.LBF,
                                                      vbr["draw_weight_lbf"]),
                         "energy diff [%]": _pct(c.stored_energy / u.FTLB,
                                                 vbr["stored_energy_ftlb"]),
                         "speed diff [%]": _pct(s.arrow_speed / u.FPS, vbr["speed_fps"]),
                         "light string: speed diff [%]": _pct(sl.arrow_speed / u.FPS,
                                                              vbr["speed_light_fps"])})
    out["native"] = pd.DataFrame(rows).set_index("file")
    pair = ("vb_two_layers.bow", "vb_two_layers.bow, undamped")
    if all(k in data["native"] and k in files for k in pair):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v_b = [bowlib_shot(vio.from_dict(files[k], k)).arrow_speed / u.FPS for k in pair]
        v_v = [data["native"][k]["speed_fps"] for k in pair]
        out["damping"] = pd.DataFrame([
            {"code": "bowlib (Kelvin-Voigt)", "undamped [ft/s]": v_b[1], "damped [ft/s]": v_b[0],
             "loss [%]": -_pct(v_b[0], v_b[1])},
            {"code": "VirtualBow (absolute velocities)", "undamped [ft/s]": v_v[1],
             "damped [ft/s]": v_v[0], "loss [%]": -_pct(v_v[0], v_v[1])}]).set_index("code")
    if "refined" in data and "vb_two_layers.bow" in files:
        name = "vb_two_layers.bow"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            w = draw_curve(vio.from_dict(files[name], name)).draw_weight / u.LBF
        coarse = files[name]["settings"]["n_limb_elements"]
        fine = data["refined"][name]
        out["refined"] = pd.DataFrame([
            {"VirtualBow limb elements": coarse,
             "VirtualBow [lbf]": data["native"][name]["draw_weight_lbf"], "bowlib [lbf]": w,
             "diff [%]": _pct(w, data["native"][name]["draw_weight_lbf"])},
            {"VirtualBow limb elements": fine["n_limb_elements"],
             "VirtualBow [lbf]": fine["draw_weight_lbf"], "bowlib [lbf]": w,
             "diff [%]": _pct(w, fine["draw_weight_lbf"])}]).set_index(
            "VirtualBow limb elements")
    t = data["timing"]
    out["timing"] = pd.DataFrame([
        {"one KL shot": "VirtualBow, thin layer (bowlib's conventions)",
         "time / bowlib's": t["virtualbow_bowlib_conv_s"] / t["bowlib_detailed_s"]},
        {"one KL shot": "VirtualBow, real section (its conventions)",
         "time / bowlib's": t["virtualbow_native_s"] / t["bowlib_detailed_s"]},
        {"one KL shot": "bowlib, detailed model", "time / bowlib's": 1.0}]).set_index(
        "one KL shot")
    return out
