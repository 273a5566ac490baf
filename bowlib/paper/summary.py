"""The landing page: every number of the paper beside bowlib's, computed live."""

from __future__ import annotations

import numpy as np

from .. import units as u
from .kl_bow import KOOI

__all__ = ["summary"]


# --- the landing page's summary: every number of the paper beside bowlib's -----------------------

def _row(section, quantity, paper, ours, unit, how, chapter):
    diff = (100.0 * (ours / paper - 1.0)
            if isinstance(paper, (int, float)) and paper and ours == ours else None)
    return {"section": section, "quantity": quantity, "paper": paper, "bowlib": ours,
            "unit": unit, "difference_pct": diff, "how": how, "chapter": chapter}


def summary() -> list[dict]:
    """Every number of the paper beside bowlib's: rows with ``section``, ``quantity``, ``paper``
    (a number, or text for the paper's bounds such as "> 160"), ``bowlib``, ``unit``,
    ``difference_pct`` (None where the paper gives a bound or nothing), ``how`` (the model or
    method) and ``chapter``.  Takes ~15 s."""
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
                     hick.efficiency, "", "Hickman's limb on KL", "marlow"))
    EA = np.geomspace(1500, 1e6, 41) * u.LBF
    sweep = marlow.stiffness_sweep(kl, EA, string_inertia="linear")
    ea = max(marlow.stiffness_for_efficiency(kl, 0.78, sweep, string_inertia="linear"))
    ms = marlow.shoot(kl, EA=ea, params=hp, string_inertia="linear")
    for key, label, val in (("limb_kinetic", "limb kinetic", 0.11),
                            ("string_kinetic", "string kinetic", 0.09),
                            ("potential", "potential", 0.02)):
        rows.append(_row("Previous work", f"Marlow: {label} energy at exit (78 % case)", val,
                         ms.energy_balance[key] / ms.stored_energy, "",
                         f"Marlow's model, EA {ea / u.LBF:.0f} lbf", "marlow"))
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
                         "detailed model", "detailed_model"))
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
