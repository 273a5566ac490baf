"""bowlib.paper.experiment and bowlib.paper.design_studies: the friction fits and the design studies, and every number the chapters
"Comparison with experiment" and "Design studies" print (rounded as they print them)."""

import json
import math

import numpy as np
import pytest

import bowlib
from bowlib.paper import design_studies, experiment
from bowlib import units as u
from bowlib.models import simple
from bowlib.bow import with_thickness_scale
from bowlib.paper.designs import riser_thickness

KL = bowlib.preset("kl")


def rounded(rows, key, k):
    return [round(float(r[key]), k) for r in rows]


# --- friction fits ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def exp():
    return experiment.experiment()


def test_lossless_10gpp(exp):
    det, sim = exp.detailed, exp.simple
    assert round(det.arrow_mass / u.GR, 1) == 355.0
    assert round(det.draw_weight / u.LBF, 2) == 35.50
    assert round(det.arrow_speed / u.FPS, 1) == 184.9
    assert round(exp.detailed_converged_fps, 1) == 185.2
    assert round(sim.arrow_mass / u.GR, 1) == 349.7
    assert round(sim.draw_weight / u.LBF, 2) == 34.97
    assert round(sim.arrow_speed / u.FPS, 1) == 182.6
    assert round(det.efficiency, 3) == 0.792
    assert round(sim.efficiency, 3) == 0.765
    paper = experiment.PAPER_EXPERIMENT["lossless_10gpp_fps"]
    pct = [round(100 * (v / paper - 1), 2) for v in
           (det.arrow_speed / u.FPS, exp.detailed_converged_fps, sim.arrow_speed / u.FPS)]
    assert pct == [0.71, 0.85, -0.52]
    # each model's arrow is 10 gr per lbf of its own draw weight
    assert det.arrow_mass / u.GR == pytest.approx(10 * det.draw_weight / u.LBF)
    assert sim.arrow_mass / u.GR == pytest.approx(10 * sim.draw_weight / u.LBF)


@pytest.mark.parametrize("key, H, lostH, zeta, lostZ, eff, est", [
    ("expert", 0.216, 0.213, 0.349, 0.306, 0.623, 0.213),
    ("less_skilled", 0.347, 0.341, 0.569, 0.432, 0.521, 0.342),
])
def test_friction_fits(exp, key, H, lostH, zeta, lostZ, eff, est):
    fh, fz = exp.fits[key]["hysteresis"], exp.fits[key]["damping"]
    assert fh.reachable and fz.reachable
    assert fh.shot.arrow_speed == pytest.approx(fh.target, rel=1e-6)
    assert fz.shot.arrow_speed == pytest.approx(fz.target, rel=1e-6)
    assert round(fh.value, 3) == H
    assert round(fh.dissipated, 3) == lostH
    assert round(fz.value, 3) == zeta
    assert round(fz.dissipated, 3) == lostZ
    assert round(fh.efficiency, 3) == eff
    assert round(fz.efficiency, 3) == eff
    assert round(experiment.energy_deficit(exp.detailed.arrow_speed, fh.target), 3) == est
    # friction does not change the statics, so neither the stored energy nor the arrow
    assert fh.shot.stored_energy == pytest.approx(exp.detailed.stored_energy, rel=1e-9)
    assert fz.shot.stored_energy == pytest.approx(exp.detailed.stored_energy, rel=1e-9)


def test_energy_at_exit(exp):
    keys = ("arrow", "string_kinetic", "limb_kinetic", "potential", "dissipated")
    shots = [exp.detailed] + [exp.fits[k][kind].shot for k in ("expert", "less_skilled")
                              for kind in ("hysteresis", "damping")]
    table = [[round(s.energy_balance[k] / s.stored_energy, 3) for k in keys] for s in shots]
    assert table == [[0.792, 0.071, 0.088, 0.049, 0.0],
                     [0.623, 0.055, 0.067, 0.043, 0.213],
                     [0.623, 0.047, 0.022, 0.003, 0.306],
                     [0.521, 0.045, 0.054, 0.039, 0.341],
                     [0.521, 0.038, 0.008, 0.002, 0.432]]
    for s in shots:      # the balance closes
        assert sum(s.energy_balance.values()) == pytest.approx(s.stored_energy, rel=2e-3)


def test_chapter_tables(exp):
    """The chapter's tables hold the numbers above, the paper's in their own columns."""
    t = experiment.lossless_table(exp)
    assert list(t.index) == ["detailed, n = 16", "detailed, n → ∞", "simple"]
    assert list(t.columns) == ["arrow [gr]", "draw weight [lbf]", "speed [ft/s]",
                               "paper (Baugh 2011) [ft/s]", "vs paper [%]"]
    assert list(t["speed [ft/s]"]) == [184.9, 185.2, 182.6]
    assert list(t["arrow [gr]"]) == [355.0, "", 349.7]
    assert list(t["paper (Baugh 2011) [ft/s]"]) == [183.6] * 3
    assert list(t["vs paper [%]"]) == [0.71, 0.85, -0.52]
    f = experiment.friction_table(exp)
    assert list(f.index) == ["expert bowyer", "less skilled bowyers"]
    assert f.to_dict("list") == {"measured, paper (Baugh 2011) [ft/s]": [164.0, 150.0],
                                 "hysteresis H [-]": [0.216, 0.347],
                                 "damping ζ [-]": [0.349, 0.569],
                                 "1 − (v/v₀)² [-]": [0.213, 0.342]}
    e = experiment.energy_table(exp)
    assert list(e.columns) == ["arrow", "string", "limb KE", "potential", "friction"]
    assert e.values.tolist() == [[0.792, 0.071, 0.088, 0.049, 0.0],
                                 [0.623, 0.055, 0.067, 0.043, 0.213],
                                 [0.623, 0.047, 0.022, 0.003, 0.306],
                                 [0.521, 0.045, 0.054, 0.039, 0.341],
                                 [0.521, 0.038, 0.008, 0.002, 0.432]]
    assert list(e.index)[1:3] == [("expert bowyer", "hysteresis"), ("expert bowyer", "damping")]


def test_friction_curves_fall(exp):
    for c in exp.curves.values():
        assert np.all(np.diff(c.speed) < 0)
        assert c.speed[0] == pytest.approx(exp.detailed.arrow_speed, rel=1e-12)
        assert c.dissipated[0] == 0.0


def test_kl_strain(exp):
    s = exp.strain
    assert round(100 * s.maximum, 2) == 0.95
    assert round(s.s_max, 2) == 0.67
    assert round(100 * s.at_riser, 2) == 0.77
    assert round(s.where(experiment.PAPER_EXPERIMENT["kl_strain"]), 2) == 0.19
    assert math.isnan(s.where(0.02))
    assert s.maximum == pytest.approx(bowlib.draw_curve(KL).full_draw_strain, rel=1e-3)


def test_fit_unreachable_is_not_negative():
    """A target faster than the lossless model: no friction, never a negative one."""
    fit = experiment.fit_friction(KL, 200 * u.FPS)
    assert not fit.reachable and math.isnan(fit.value) and fit.shot is None
    assert fit.shortfall < 0
    assert math.isnan(fit.efficiency) and math.isnan(fit.dissipated)


def test_fit_ignores_the_bows_own_friction():
    lossy = KL.replace(material=dict(hysteresis=0.1, damping=0.05))
    a = experiment.fit_friction(lossy, 170 * u.FPS)
    b = experiment.fit_friction(KL, 170 * u.FPS)
    assert a.value == pytest.approx(b.value, rel=1e-9)


@pytest.mark.parametrize("args, match", [
    ((KL, 100 * u.FPS, "damping"), "slower than the model"),
    ((KL, 170 * u.FPS, "coulomb"), "kind"),
    ((KL, -1.0, "hysteresis"), "target_speed"),
    ((KL, math.nan, "damping"), "target_speed"),
])
def test_fit_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        experiment.fit_friction(*args)


def test_with_friction_validates():
    with pytest.raises(ValueError, match=r"\[material\] hysteresis"):
        experiment.with_friction(KL, "hysteresis", 1.5)
    with pytest.raises(ValueError, match="kind"):
        experiment.with_friction(KL, "viscous", 0.1)


# --- (a) lengths -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def lengths():
    return design_studies.study_lengths()


def test_lengths_table(lengths):
    A = lengths
    assert rounded(A, "thickness_in", 3) == [0.632, 0.414, 0.331]
    assert rounded(A, "thickness_simple_in", 4) == [0.6347, 0.4180, 0.3351]
    assert rounded(A, "diff_thickness_pct", 1) == [-0.5, -0.8, -1.2]
    assert rounded(A, "strain", 4) == [0.0084, 0.0088, 0.0093]
    assert rounded(A, "diff_strain_pct", 1) == [-1.2, 0.1, -0.3]
    assert rounded(A, "stored_energy_ftlb", 1) == [38.0, 35.6, 33.5]
    assert rounded(A, "stored_energy_simple40_ftlb", 1) == [38.3, 36.1, 34.2]
    assert rounded(A, "diff_energy_pct", 1) == [5.9, -1.3, -1.8]
    assert rounded(A, "diff_energy_simple40_pct", 1) == [6.7, 0.1, 0.2]
    assert rounded(A, "speed_detailed_fps", 1) == [178.1, 178.7, 177.2]
    assert rounded(A, "speed_simple_fps", 1) == [183.2, 182.4, 179.2]
    assert rounded(A, "diff_speed_detailed_pct", 1) == [-0.2, 0.2, 0.9]
    assert rounded(A, "diff_speed_simple_pct", 1) == [2.6, 2.3, 2.1]
    assert rounded(A, "efficiency_detailed", 3) == [0.743, 0.798, 0.835]
    assert rounded(A, "efficiency_simple", 3) == [0.787, 0.838, 0.867]
    assert rounded(A, "speed_simple40_fps", 1) == [184.2, 184.5, 182.6]
    assert rounded(A, "diff_speed_simple40_pct", 1) == [3.2, 3.5, 4.0]
    assert rounded(A, "simple_draw_weight_lbf", 2) == [39.49, 39.01, 38.50]
    assert rounded(A, "limb_mass_gr", 0) == [3143, 2625, 2188]
    # the paper's values are printed as given
    assert [r["paper_thickness_in"] for r in A] == [0.635, 0.418, 0.335]
    assert [r["paper_stored_energy_ftlb"] for r in A] == [35.9, 36.1, 34.1]
    assert [r["paper_speed_fps"] for r in A] == [178.5, 178.3, 175.6]
    for r in A:
        assert (r["brace_in"], r["string_gr"], r["arrow_gr"], r["riser_in"]) == \
            pytest.approx((6.0, 105.0, 400.0, 8.0))
    # the chapter's tables: the same numbers, the paper's in their own columns
    statics, energy, speed = design_studies.lengths_tables(A)
    paper = design_studies.PAPER_LABEL
    assert list(statics.index) == [(72.0, 1.5), (60.0, 2.5), (54.0, 3.0)]
    t = "thickness at riser [in]"
    assert list(statics[(t, "exact statics")]) == [0.632, 0.414, 0.331]
    assert list(statics[(t, "simple model")]) == [0.6347, 0.4180, 0.3351]
    assert list(statics[(t, paper)]) == [0.635, 0.418, 0.335]
    assert list(statics[(t, "diff. [%]")]) == [-0.5, -0.8, -1.2]
    assert list(statics[("strain at full draw [-]", paper)]) == [0.0085, 0.0088, 0.0093]
    e = "stored energy [ft-lb]"
    assert list(energy[(e, "simple model at 40 lb")]) == [38.3, 36.1, 34.2]
    assert list(energy[(e, paper)]) == [35.9, 36.1, 34.1]
    v = "arrow speed [ft/s]"
    assert list(speed[(v, "detailed")]) == [178.1, 178.7, 177.2]
    assert list(speed[(v, paper)]) == [178.5, 178.3, 175.6]
    assert list(speed[(v, "simple diff. [%]")]) == [2.6, 2.3, 2.1]
    assert list(speed[("efficiency [-]", "detailed")]) == [0.743, 0.798, 0.835]


def test_simple_thickness_is_exact(lengths):
    """The simple model's stiffness is proportional to t³: the predicted thickness draws 40 lb
    in the simple model."""
    r = lengths[0]
    bow = design_studies._length_bow(design_studies.PAPER_LENGTHS[0])
    b40 = with_thickness_scale(bow, r["thickness_simple_in"] * u.IN / riser_thickness(bow))
    w = simple.static_curve(b40, simple.parameters(b40), points=3).draw_weight
    assert w / u.LBF == pytest.approx(40.0, rel=1e-6)
    assert r["simple40_draw_weight_lbf"] == pytest.approx(40.0, rel=1e-6)


def test_lengths_energy_check():
    c = design_studies.lengths_energy_check()
    assert round(c["brace_in"], 2) == 7.78
    assert round(c["speed_simple_fps"], 1) == 175.0
    assert round(c["speed_detailed_fps"], 1) == 171.0
    assert round(c["string_gr"]) == 201
    assert round(c["speed_detailed_string_fps"], 1) == 169.0


# --- (b) widths ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def hickory():
    return design_studies.hickory_reproduction()


@pytest.mark.parametrize("variant, table", [
    ("usda", {"thickness_in": (3, [0.555, 0.504, 0.468]),
              "diff_thickness_pct": (1, [10.3, 10.3, 12.5]),
              "speed_detailed_fps": (1, [168.2, 164.0, 160.5]),
              "speed_simple_fps": (1, [177.9, 174.4, 171.1]),
              "diff_speed_detailed_pct": (1, [-7.1, -8.0, -9.0]),
              "diff_speed_simple_pct": (1, [-1.7, -2.2, -3.0]),
              "relative_strain": (3, [1.0, 0.927, 0.874]),
              "relative_riser_strain": (3, [1.0, 0.909, 0.843]),
              "s_max": (2, [0.46, 0.51, 0.55])}),
    ("length", {"thickness_in": (3, [0.503, 0.457, 0.424]),
                "diff_thickness_pct": (1, [0.0, 0.0, 2.0]),
                "speed_detailed_fps": (1, [171.8, 168.3, 164.9]),
                "speed_simple_fps": (1, [179.9, 177.3, 174.6]),
                "diff_speed_detailed_pct": (1, [-5.1, -5.6, -6.5]),
                "diff_speed_simple_pct": (1, [-0.6, -0.6, -1.0]),
                "relative_strain": (3, [1.0, 0.926, 0.871]),
                "relative_riser_strain": (3, [1.0, 0.909, 0.843])}),
    ("E", {"thickness_in": (3, [0.503, 0.457, 0.424]),
           "diff_thickness_pct": (1, [0.0, 0.0, 2.0]),
           "speed_detailed_fps": (1, [171.3, 167.4, 163.9]),
           "speed_simple_fps": (1, [180.1, 177.0, 174.0]),
           "diff_speed_detailed_pct": (1, [-5.4, -6.1, -7.1]),
           "diff_speed_simple_pct": (1, [-0.5, -0.7, -1.4]),
           "relative_strain": (3, [1.0, 0.927, 0.874]),
           "relative_riser_strain": (3, [1.0, 0.909, 0.843])}),
])
def test_widths_tables(hickory, variant, table):
    if variant == "usda":
        rows = design_studies.study_widths()
        assert rows[0]["length_in"] == 72.0 and rows[0]["E_psi"] == pytest.approx(2.16e6)
    elif variant == "length":
        rows = design_studies.study_widths(length_in=hickory["length_in"])
    else:
        rows = design_studies.study_widths(wood=hickory["wood_E"])
    for key, (k, want) in table.items():
        assert rounded(rows, key, k) == want, key
    assert [r["paper_relative_strain"] for r in rows] == [1.0, 0.909, 0.827]
    statics, speed = design_studies.widths_tables({variant: rows})
    assert list(statics.index) == [(variant, 1.5), (variant, 2.0), (variant, 2.5)]
    s = "strain / strain at 1.5 in [-]"
    for key, col in (("thickness_in", ("thickness at riser [in]", "bowlib")),
                     ("relative_strain", (s, "largest")),
                     ("relative_riser_strain", (s, "at riser")),
                     ("speed_detailed_fps", ("arrow speed [ft/s]", "detailed")),
                     ("speed_simple_fps", ("arrow speed [ft/s]", "simple"))):
        frame = speed if col[0] == "arrow speed [ft/s]" else statics
        if key in table:
            assert list(frame[col]) == table[key][1], key
    assert list(statics[(s, design_studies.PAPER_LABEL)]) == [1.0, 0.909, 0.827]
    assert list(speed[("arrow speed [ft/s]", design_studies.PAPER_LABEL)]) == [181.0, 178.3,
                                                                              176.4]
    assert [r["paper_thickness_in"] for r in rows] == [0.503, 0.457, 0.416]
    # the riser strain falls exactly as the thickness (the circular-arc estimate)
    for r in rows:
        assert r["relative_riser_strain"] == pytest.approx(r["relative_thickness"], rel=2e-3)


def test_hickory_reproduction(hickory):
    assert round(hickory["E_psi"] / 1e6, 2) == 2.90
    assert round(hickory["E_ratio"], 2) == 1.34
    assert round(hickory["length_in"], 1) == 66.9
    # w^(-1/3): the 2.5 in thickness any E or length gives
    assert round(0.503 * (1.5 / 2.5) ** (1 / 3), 3) == 0.424


# --- (c) tips --------------------------------------------------------------------------------

def test_tips_table():
    C = design_studies.study_tips()
    assert [(r["tip_width_in"], r["tiller"]) for r in C] == [
        (0.25, "circular-arc"), (0.25, "constant"), (0.5, "circular-arc"), (0.5, "constant"),
        (0.75, "circular-arc"), (0.75, "constant")]
    assert rounded(C, "speed_detailed_fps", 1) == [183.1, 185.7, 178.1, 182.6, 173.7, 180.0]
    assert rounded(C, "speed_simple_fps", 1) == [186.2, 189.5, 183.2, 181.8, 180.5, 167.8]
    assert [r["paper_speed_fps"] for r in C] == [181.6, 184.3, 178.6, 173.6, 179.6, 164.3]
    assert rounded(C, "diff_speed_detailed_pct", 1) == [0.8, 0.8, -0.3, 5.2, -3.3, 9.6]
    assert rounded(C, "diff_speed_simple_pct", 1) == [2.5, 2.8, 2.6, 4.7, 0.5, 2.1]
    assert rounded(C, "thickness_in", 3) == [0.632, 0.608, 0.632, 0.591, 0.632, 0.578]
    assert rounded(C, "strain", 4) == [0.0088, 0.0089, 0.0084, 0.0091, 0.0081, 0.0095]
    assert rounded(C, "outer_mass_gr", 0) == [431, 518, 546, 732, 649, 940]
    assert rounded(C, "limb_kinetic_detailed", 3) == [0.097, 0.090, 0.137, 0.119, 0.173, 0.143]
    assert rounded(C, "limb_kinetic_simple", 3) == [0.083, 0.079, 0.107, 0.162, 0.128, 0.243]
    assert rounded(C, "M2_gr", 0)[-1] == 883
    assert rounded(C, "L20_fraction", 2)[-1] == 0.92
    assert rounded(C, "tip_thickness_in", 3)[4] == 0.158
    speed, design = design_studies.tips_tables(C)
    assert list(speed.index) == [(r["tip_width_in"], r["tiller"]) for r in C]
    v = "arrow speed [ft/s]"
    assert list(speed[(v, "detailed")]) == [183.1, 185.7, 178.1, 182.6, 173.7, 180.0]
    assert list(speed[(v, design_studies.PAPER_LABEL)]) == [181.6, 184.3, 178.6, 173.6, 179.6,
                                                            164.3]
    assert list(speed[(v, "detailed diff. [%]")]) == [0.8, 0.8, -0.3, 5.2, -3.3, 9.6]
    assert list(design[("design", "outer third [gr]")]) == [431, 518, 546, 732, 649, 940]
    assert list(design[("limb KE at exit / stored [-]", "simple")]) == [0.083, 0.079, 0.107,
                                                                       0.162, 0.128, 0.243]


def test_tip_floor():
    rows = design_studies.tip_floor_sensitivity()
    assert [(r["tip_width_in"], r["fraction"], round(r["tip_thickness_in"], 3),
             round(r["speed_detailed_fps"], 2)) for r in rows] == [
        (0.25, 0.1, 0.063, 183.08), (0.25, 0.25, 0.158, 183.08), (0.25, 0.4, 0.253, 183.07),
        (0.75, 0.1, 0.063, 173.66), (0.75, 0.25, 0.158, 173.65), (0.75, 0.4, 0.253, 173.58)]


# --- (d) modern materials -----------------------------------------------------------------------

def test_composites_sourced():
    g, c = design_studies.COMPOSITES["glass/epoxy"], design_studies.COMPOSITES["carbon/epoxy"]
    assert (round(g.E / 1e9, 1), round(g.E / u.PSI / 1e6, 2), round(g.density),
            round(g.density / u.LB_FT3)) == (38.6, 5.60, 1858, 116)
    assert (round(c.E / 1e9, 1), round(c.E / u.PSI / 1e6, 2), round(c.density),
            round(c.density / u.LB_FT3)) == (181.0, 26.25, 1600, 100)
    assert "Tsai" in g.source and "SubsTech" in c.source


def test_modern_table():
    D = design_studies.study_modern()
    assert [r["variant"] for r in D] == [v for v, _ in design_studies.MODERN_VARIANTS] * 2
    assert round(D[0]["wood_hysteresis"], 3) == 0.216
    assert rounded(D, "strain", 4) == [0.0085, 0.0083, 0.0087, 0.0080, 0.0088, 0.0069, 0.0085,
                                       0.0052, 0.0051, 0.0053, 0.0048, 0.0054, 0.0042, 0.0052]
    assert rounded(D, "stored_energy_ftlb", 1) == [46.1, 45.6, 46.5, 44.5, 43.1, 48.9, 46.1,
                                                   48.3, 47.8, 48.8, 46.7, 45.3, 51.3, 48.3]
    assert rounded(D, "limb_mass_gr", 0) == [2830, 2862, 2800, 2929, 2800, 4482, 2830,
                                             1480, 1496, 1464, 1531, 1464, 2343, 1480]
    assert rounded(D, "speed_lossless_fps", 1) == [188.7, 188.4, 188.9, 187.7, 181.7, 176.5,
                                                   188.8, 191.8, 191.0, 192.6, 188.9, 185.8,
                                                   190.6, 193.3]
    simple_v = [round(r["speed_simple_fps"], 1) for r in D if not math.isnan(r["speed_simple_fps"])]
    assert simple_v == [191.9, 185.9]
    assert [r["variant"] for r in D if not math.isnan(r["speed_simple_fps"])] == ["no reflex"] * 2
    assert rounded(D, "diff_lossless_pct", 1) == [-0.7, -0.8, -0.6, -1.2, -4.4, -7.1, -0.6,
                                                  -0.2, -0.6, 0.2, -1.7, -3.3, -0.8, 0.6]
    assert [r["reachable"] for r in D] == [False] * 9 + [True] + [False] * 3 + [True]
    assert [round(r["hysteresis_needed"], 4) for r in D if r["reachable"]] == [0.0038, 0.0109]
    assert all(math.isnan(r["hysteresis_needed"]) for r in D if not r["reachable"])
    assert rounded(D, "energy_needed_ftlb", 1) == [46.6, 46.2, 46.9, 45.5, 47.1, 56.5, 46.5,
                                                   48.4, 48.3, 48.5, 48.2, 48.3, 52.0, 47.7]
    assert rounded(D, "speed_wood_friction_fps", 1) == [167.3, 167.1, 167.5, 166.4, 161.2, 156.4,
                                                        167.4, 169.8, 169.1, 170.5, 167.2, 164.5,
                                                        168.8, 171.1]
    assert rounded(D, "speed_h1pct_fps", 1) == [187.8, 187.5, 188.0, 186.8, 180.8, 175.6, 187.9,
                                                190.9, 190.0, 191.6, 187.9, 184.9, 189.7, 192.3]
    assert round(D[5]["efficiency_lossless"], 2) == 0.65
    design, lossless, friction = design_studies.modern_tables(D)
    assert list(lossless.index) == [(r["material"], r["variant"]) for r in D]
    v = "arrow speed [ft/s]"
    assert list(lossless[(v, "detailed, lossless")]) == rounded(D, "speed_lossless_fps", 1)
    assert list(lossless[(v, "simple")]) == ["", "", "", 191.9, "", "", "",
                                             "", "", "", 185.9, "", "", ""]
    assert list(lossless[(v, "measured, " + design_studies.PAPER_LABEL)]) == [190.0] * 7 + \
        [192.2] * 7
    assert list(design[("design", "limb [gr]")])[:2] == [2830, 2862]
    assert list(design[("design", "stored energy [ft-lb]")]) == rounded(D, "stored_energy_ftlb", 1)
    need = "to shoot the measured speed"
    assert list(friction[(need, "H needed [-]")]) == ["none"] * 9 + ["0.0038"] + ["none"] * 3 \
        + ["0.0109"]
    assert list(friction[(v, "with H = 0.216")]) == rounded(D, "speed_wood_friction_fps", 1)
    assert list(friction[(v, "with H = 0.01")]) == rounded(D, "speed_h1pct_fps", 1)
    # each bow draws its weight and has the reflex asked for
    for r in D[:3]:
        b = design_studies.modern_design("glass/epoxy", 50.5, 457, reflex_in=r["reflex_in"])
        assert bowlib.draw_curve(b).draw_weight / u.LBF == pytest.approx(50.5, rel=1e-6)
        assert -b.limb.set / u.IN == pytest.approx(r["reflex_in"])


def test_modern_design_bad_input():
    with pytest.raises(ValueError, match="material"):
        design_studies.modern_design("steel", 50, 450)
    with pytest.raises(ValueError, match="reflex_inches"):
        design_studies.modern_design("glass/epoxy", 50, 450, reflex_inches=1.0)


# --- cached checks ------------------------------------------------------------------------------

CACHED = {
    "(a) 72 in = (c) 0.50 in tips, circ. arc": ([178.1, 178.7, 178.9], 178.9, 178.1, 183.2,
                                                176.4, 187.0, 178.5),
    "(c) 0.75 in tips, circular arc": ([173.7, 174.3, 174.4], 174.5, 173.6, 180.5, 172.8, 185.5,
                                       179.6),
    "(c) 0.75 in tips, constant thickness": ([180.0, 180.2, 180.3], 180.3, 179.6, 167.8, 167.8,
                                             178.0, 164.3),
    "(c) 0.25 in tips, constant thickness": ([185.7, 186.1, 186.2], 186.3, 185.6, 189.5, 185.9,
                                             189.5, 184.3),
    "(b) hickory 1.5 in, 72 in": ([168.2, 168.8, 169.0], 169.1, 168.2, 177.9, 171.7, 181.2,
                                  181.0),
    "(a) 54 in": ([177.2, 177.7, 177.8], 177.8, 177.3, 179.2, 176.6, 179.2, 175.6),
}


def test_cached_checks_as_printed():
    data = design_studies.load_design_checks()
    assert data["command"] == design_studies.DESIGN_CHECKS_COMMAND == design_studies.DESIGN_CHECKS_COMMAND
    assert data["ns"] == [16, 32, 64]
    assert data["windows"] == list(design_studies.WINDOWS)
    w = data["windows"].index(0.5)
    got = {}
    for r in data["designs"]:
        sw = r["simple_window_fps"]
        got[r["name"]] = ([round(x, 1) for x in r["speed_n_fps"]],
                          round(r["speed_converged_fps"], 1), round(r["mass_spring_fps"], 1),
                          round(sw[w], 1), round(min(sw), 1), round(max(sw), 1),
                          r["paper_speed_fps"])
    assert got == CACHED
    det, sim = design_studies.checks_tables(data)
    assert list(det.index) == list(CACHED) == list(sim.index)
    for name, (ns, conv, ms, w05, lo, hi, paper) in CACHED.items():
        assert list(det.loc[name]) == ns + [conv, ms, paper]
        assert list(sim.loc[name]) == [w05, lo, hi, paper]


def test_cached_checks_are_current():
    """A small version: the first design recomputed (all bars, mass-spring, two windows) agrees
    with the cache, and the cache's 16-bar speeds are the studies'."""
    data = design_studies.load_design_checks()
    name, make, paper = design_studies.CHECK_DESIGNS[0]
    small = design_studies.design_checks(designs=[design_studies.CHECK_DESIGNS[0]], windows=(0.25, 0.5))
    row, cached = small["designs"][0], data["designs"][0]
    assert row["name"] == cached["name"] == name
    assert row["speed_n_fps"] == pytest.approx(cached["speed_n_fps"], rel=1e-9)
    assert row["mass_spring_fps"] == pytest.approx(cached["mass_spring_fps"], rel=1e-9)
    assert row["simple_window_fps"] == pytest.approx(
        [cached["simple_window_fps"][0], cached["simple_window_fps"][2]], rel=1e-9)
    # the studies shoot in one batch (shoot_many), the checks one by one (shoot): with the
    # flexible string the two paths agree to ~2e-9, far below the 0.1 ft/s the chapter prints
    tips = design_studies.study_tips()
    assert cached["speed_n_fps"][0] == pytest.approx(tips[2]["speed_detailed_fps"], rel=1e-7)
    assert data["designs"][2]["speed_n_fps"][0] == pytest.approx(tips[5]["speed_detailed_fps"],
                                                                 rel=1e-7)


def test_checks_command_writes_file(tmp_path, monkeypatch):
    monkeypatch.setattr(design_studies, "design_checks", lambda: {"command": design_studies.DESIGN_CHECKS_COMMAND,
                                                      "designs": []})
    out = tmp_path / "sub" / "checks.json"
    assert design_studies.main(["--out", str(out)]) == 0
    assert json.loads(out.read_text())["command"] == design_studies.DESIGN_CHECKS_COMMAND
    assert design_studies.load_design_checks(out)["designs"] == []


def test_missing_cache_names_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match="python -m bowlib.paper.design_studies"):
        design_studies.load_design_checks(tmp_path / "none.json")
