"""The landing page: every published number the paper uses beside bowlib's, computed live.

Each row names whose number it is (``source``): the paper's own (Baugh 2011), or a number the
paper quotes from Kooi (1983) or that comes from Marlow (1981).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import units as u
from .kl_bow import KOOI
from .tables import mixed

__all__ = ["summary", "summary_table", "summary_counts", "SOURCES"]

# whose the published numbers are (the book's bibliography keys)
SOURCES = {"Baugh 2011": "baugh2011", "Kooi 1983": "kooi1983", "Marlow 1981": "marlow1981"}


# --- the landing page's summary: every number of the paper beside bowlib's -----------------------

def _row(section, quantity, published, ours, unit, how, chapter, source="Baugh 2011"):
    if source not in SOURCES:
        raise ValueError(f"source: unknown {source!r} (one of {', '.join(SOURCES)})")
    diff = (100.0 * (ours / published - 1.0)
            if isinstance(published, (int, float)) and published and ours == ours else None)
    return {"section": section, "quantity": quantity, "published": published, "source": source,
            "bowlib": ours, "unit": unit, "difference_pct": diff, "how": how, "chapter": chapter}


def summary() -> list[dict]:
    """Every published number beside bowlib's: rows with ``section``, ``quantity``,
    ``published`` (a number, or text for the paper's bounds such as "> 160"), ``source`` (whose
    number it is: "Baugh 2011", "Kooi 1983" or "Marlow 1981"), ``bowlib``, ``unit``,
    ``difference_pct`` (None where the source gives a bound or nothing), ``how`` (the model or
    method) and ``chapter``.  All computed live; takes ~10 s."""
    from ..bow import preset
    from ..limb import limb_mass
    from ..models import detailed, hickman, marlow, simple
    from . import design_studies, experiment

    kl = preset("kl")
    rows = []
    arrow350 = detailed.shoot(kl, arrow_mass=350 * u.GR)
    rows += [
        _row("Introduction", "mass of both limbs", 0.36, 2 * limb_mass(kl), "kg", "sections", "introduction"),
        _row("Introduction", "limb-to-arrow mass ratio (350 gr arrow)", 16.0,
             2 * limb_mass(kl) / (350 * u.GR), "", "sections", "introduction"),
        _row("Introduction", "efficiency, 350 gr arrow", "> 0.60", arrow350.efficiency, "",
             "detailed model", "introduction"),
        _row("Introduction", "arrow speed, 350 gr arrow", "> 160", arrow350.arrow_speed / u.FPS,
             "ft/s", "detailed model", "introduction"),
    ]
    ex = experiment.experiment()
    strain = ex.strain
    rows.append(_row("Comparison with experiment", "KL strain at full draw", 0.83,
                     100 * strain.maximum, "%", "exact statics, largest", "experiment"))
    hp = hickman.parameters(kl)
    hick = hickman.shoot(kl, params=hp)
    rows.append(_row("Previous work", "Hickman: arrow + string share of the energy", 1.0,
                     (hick.energy_balance["arrow"] + hick.energy_balance["string_kinetic"])
                     / hick.stored_energy, "", "Hickman's model, KL", "hickman"))
    rows.append(_row("Previous work", "Marlow: efficiency, inextensible string", 0.92,
                     hick.efficiency, "", "Hickman's limb on KL", "marlow", "Marlow 1981"))
    EA = np.geomspace(1500, 1e6, 41) * u.LBF
    sweep = marlow.stiffness_sweep(kl, EA, string_inertia="linear")
    ea = max(marlow.stiffness_for_efficiency(kl, 0.78, sweep, string_inertia="linear"))
    ms = marlow.shoot(kl, EA=ea, params=hp, string_inertia="linear")
    for key, label, val in (("limb_kinetic", "limb kinetic", 0.11),
                            ("string_kinetic", "string kinetic", 0.09),
                            ("potential", "potential", 0.02)):
        rows.append(_row("Previous work", f"Marlow: {label} energy at exit (78 % case)", val,
                         ms.energy_balance[key] / ms.stored_energy, "",
                         f"Marlow's model, EA {ea / u.LBF:.0f} lbf", "marlow", "Marlow 1981"))
    det = detailed.shoot(kl)
    kooi = {"draw_weight_lbf": det.draw_weight / u.LBF,
            "stored_energy_ftlb": det.stored_energy / u.FTLB,
            "arrow_speed_fps": det.arrow_speed / u.FPS, "efficiency": det.efficiency}
    units = {"draw_weight_lbf": "lbf", "stored_energy_ftlb": "ft-lb", "arrow_speed_fps": "ft/s",
             "efficiency": ""}
    names = {"draw_weight_lbf": "draw weight at 28 in", "stored_energy_ftlb": "stored energy",
             "arrow_speed_fps": "arrow speed (385 gr)", "efficiency": "efficiency"}
    for k in KOOI:
        rows.append(_row("Comparison with Kooi", f"Kooi: {names[k]}", KOOI[k], kooi[k], units[k],
                         "detailed model, flexible string", "detailed_model", "Kooi 1983"))
    # Kooi's own model keeps the string straight: the dynamics again with that string (the
    # statics, draw weight and stored energy, do not depend on the string model)
    straight = detailed.shoot(kl, string_model="straight")
    for k, v in (("arrow_speed_fps", straight.arrow_speed / u.FPS),
                 ("efficiency", straight.efficiency)):
        rows.append(_row("Comparison with Kooi", f"Kooi: {names[k]}", KOOI[k], v, units[k],
                         "detailed model, straight string", "detailed_model", "Kooi 1983"))
    cmp = simple.kooi_comparison(kl)
    sim = cmp.shot
    simple_vals = {"draw_weight_lbf": sim.draw_weight / u.LBF,
                   "stored_energy_ftlb": sim.stored_energy / u.FTLB,
                   "arrow_speed_fps": sim.arrow_speed / u.FPS, "efficiency": sim.efficiency}
    paper_simple = {"draw_weight_lbf": 34.9, "stored_energy_ftlb": 33.86,
                    "arrow_speed_fps": 176.1, "efficiency": 0.78}
    for k, v in paper_simple.items():
        rows.append(_row("Comparison with Kooi", f"Simple: {names[k]}", v, simple_vals[k],
                         units[k], "simple model", "kooi_vs_simple"))
    rows.append(_row("Comparison with experiment", "lossless KL at 10 gr/lb", 183.6,
                     ex.detailed.arrow_speed / u.FPS, "ft/s", "detailed model", "experiment"))
    rows.append(_row("Comparison with experiment", "lossless KL at 10 gr/lb", 183.6,
                     ex.simple.arrow_speed / u.FPS, "ft/s", "simple model", "experiment"))
    for who, speed in (("expert", 164.0), ("less_skilled", 150.0)):
        fit = ex.fits[who]["hysteresis"]
        rows.append(_row("Comparison with experiment",
                         f"hysteresis H for {speed:g} ft/s ({who.replace('_', ' ')})", "—",
                         fit.value, "", "detailed model, fitted", "experiment"))
    for r in design_studies.study_lengths():
        L = f"{r['length_in']:g} in"
        rows += [
            _row("Design (a): length", f"{L}: thickness at riser", r["paper_thickness_in"],
                 r["thickness_in"], "in", "exact statics", "design_studies"),
            _row("Design (a): length", f"{L}: strain", 100 * r["paper_strain"],
                 100 * r["strain"], "%", "exact statics", "design_studies"),
            _row("Design (a): length", f"{L}: stored energy", r["paper_stored_energy_ftlb"],
                 r["stored_energy_ftlb"], "ft-lb", "exact statics", "design_studies"),
            _row("Design (a): length", f"{L}: arrow speed", r["paper_speed_fps"],
                 r["speed_detailed_fps"], "ft/s", "detailed model", "design_studies"),
            _row("Design (a): length", f"{L}: arrow speed", r["paper_speed_fps"],
                 r["speed_simple_fps"], "ft/s", "simple model", "design_studies")]
    for r in design_studies.study_widths():
        W = f"{r['riser_width_in']:g} in riser"
        rows += [
            _row("Design (b): width", f"{W}: thickness at riser", r["paper_thickness_in"],
                 r["thickness_in"], "in", "exact statics, USDA hickory", "design_studies"),
            _row("Design (b): width", f"{W}: arrow speed", r["paper_speed_fps"],
                 r["speed_detailed_fps"], "ft/s", "detailed model", "design_studies"),
            _row("Design (b): width", f"{W}: arrow speed", r["paper_speed_fps"],
                 r["speed_simple_fps"], "ft/s", "simple model", "design_studies"),
            _row("Design (b): width", f"{W}: relative strain", r["paper_relative_strain"],
                 r["relative_riser_strain"], "", "exact statics, at the riser", "design_studies")]
    for r in design_studies.study_tips():
        T = f"{r['tip_width_in']:.2f} in tips, {r['tiller']}"
        for model in ("detailed", "simple"):
            rows.append(_row("Design (c): tips", f"{T}: arrow speed", r["paper_speed_fps"],
                             r[f"speed_{model}_fps"], "ft/s", f"{model} model", "design_studies"))
    for r in design_studies.study_modern():
        if r["variant"] != "assumed design":
            continue
        rows.append(_row("Design (d): modern", f"{r['material']}: arrow speed, lossless",
                         r["paper_speed_fps"], r["speed_lossless_fps"], "ft/s",
                         "detailed model, assumed design", "design_studies"))
    return rows


def _sig(x, digits=4):
    """x rounded to ``digits`` significant figures (numbers of 1000 and more to whole units)."""
    if isinstance(x, str) or x is None:
        return "—" if x is None else x
    if x == 0 or not math.isfinite(x):
        return float(x)
    if abs(x) >= 1000:
        return float(round(x))
    return float(round(x, digits - 1 - int(math.floor(math.log10(abs(x))))))


def summary_table(rows: list[dict], section: str | None = None) -> pd.DataFrame:
    """The rows of :func:`summary` (those of one ``section`` if given) as a table indexed by the
    quantity: unit,
    the published value and whose it is, bowlib's (4 significant figures), the difference in %
    (one decimal; "—" where the source gives a bound or nothing) and the model that gives
    bowlib's number.  Published numbers are shown as published (to 6 significant figures, which
    only removes the float noise of a unit conversion)."""
    sel = [r for r in rows if section is None or r["section"] == section]
    if not sel:
        raise ValueError(f"section: no rows for {section!r}")
    return pd.DataFrame({
        "quantity": [r["quantity"] for r in sel],
        "unit": [r["unit"] or "–" for r in sel],
        "published": mixed(_sig(r["published"], 6) for r in sel),
        "published by": [r["source"] for r in sel],
        "bowlib": mixed(_sig(r["bowlib"]) for r in sel),
        "difference [%]": mixed("—" if r["difference_pct"] is None
                                else round(r["difference_pct"], 1) + 0.0 for r in sel),
        "bowlib's model": [r["how"] for r in sel],
    }).set_index("quantity")


def summary_counts(rows: list[dict], within_pct: float = 2.0) -> dict:
    """How many rows there are, how many have a published number to compare with, how many of
    those bowlib matches to ``within_pct`` %, and the same split by source."""
    comparable = [r for r in rows if r["difference_pct"] is not None]
    close = [r for r in comparable if abs(r["difference_pct"]) <= within_pct]
    by_source = {src: {"rows": sum(r["source"] == src for r in rows),
                       "comparable": sum(r["source"] == src for r in comparable),
                       "within": sum(r["source"] == src for r in close)} for src in SOURCES}
    return {"rows": len(rows), "comparable": len(comparable), "within": len(close),
            "further": len(comparable) - len(close), "by_source": by_source}
