"""The numbers the introduction and "The KL bow" chapters print."""

import numpy as np
import pytest

import bowlib
from bowlib import limb, units as u
from bowlib.paper import kl_bow
from bowlib.statics import draw_curve

KL = bowlib.preset("kl")


def test_introduction_numbers():
    limbs = 2 * limb.limb_mass(KL)
    assert round(limbs, 3) == 0.361
    assert round(limbs / (350 * u.GR), 1) == 15.9
    assert round(100 * draw_curve(KL).full_draw_strain, 2) == 0.95


def test_sections_and_small_deflection():
    s = np.array([0.0, 0.5, 2 / 3, 1.0]) * KL.limb_length
    assert np.round(limb.EI(KL, s), 2) == pytest.approx([113.13, 56.56, 37.71, 37.71])
    assert np.round(limb.rhoA(KL, s), 4) == pytest.approx([0.3999, 0.2, 0.1333, 0.1333])
    sd = limb.small_deflection(KL, force=1 * u.LBF)
    assert round(sd.tip_deflection / u.IN, 4) == 0.4002


def test_statics_numbers():
    c = draw_curve(KL)
    assert round(c.draw_weight / u.LBF, 2) == 35.55
    assert round(c.stored_energy / u.FTLB, 2) == 34.06
    assert round(c.string_rest_length / u.IN, 2) == 70.43
    assert round(c.brace_tension / u.LBF, 1) == 60.8
    assert round(c.static_quality, 3) == 0.523


def test_kooi_residual_explained_by_a_quarter_inch_of_draw():
    off = kl_bow.kooi_draw_offset(KL)
    assert round(off["offset_in"], 3) == 0.253
    assert abs(off["energy_difference_pct"]) < 0.05
    assert round(off["modulus_energy_difference_pct"], 2) == 0.90


def test_convergence_table():
    rows = kl_bow.statics_convergence(KL, ns=(12, 24, 48))
    assert [round(r["order_weight"], 1) for r in rows[1:]] == [2.0, 2.0]
    assert rows[2]["rel_error_weight"] < 2e-4


def test_chapter_tables():
    """The tables of "The KL bow" (bowlib.paper.kl_bow), as the chapter shows them."""
    c = draw_curve(KL)
    assert list(kl_bow.statics_table(c)["bowlib"]) == [35.55, 34.06, 70.43, 60.8, 0.95, 0.523]
    kooi = kl_bow.kooi_table(KL)
    assert list(kooi.columns) == ["Kooi 1983", "bowlib", "difference [%]"]
    assert list(kooi["Kooi 1983"]) == [35.08, 33.31]
    assert list(kooi["bowlib"]) == [35.55, 34.06]
    assert list(kooi["difference [%]"]) == [1.34, 2.26]
    sec = kl_bow.sections_table(KL)
    assert list(sec["EI [N m²]"]) == [113.13, 56.56, 37.71, 37.71]
    assert list(kl_bow.strain_table(c)["strain at full draw [%]"]) == \
        [0.769, 0.849, 0.917, 0.946, 0.364]
    conv = kl_bow.convergence_table(kl_bow.statics_convergence(KL, ns=(12, 24, 48)))
    assert list(conv.index) == [12, 24, 48]
    assert list(conv["order"]) == ["—", 2.0, 2.0]
    assert list(conv["draw weight [lbf]"]) == [35.4466, 35.5289, 35.5496]
    w, e = kl_bow.extrapolated_statics(KL)
    assert round(w / u.LBF, 3) == 35.556 and round(e / u.FTLB, 3) == 34.068


def test_introduction_shot():
    """The introduction's lossless KL shot with a 350 gr arrow (detailed model, flexible string)."""
    from bowlib.models import detailed
    shot = detailed.shoot(KL, arrow_mass=350 * u.GR)
    assert round(shot.arrow_speed / u.FPS, 1) == 185.8
    assert round(shot.efficiency, 3) == 0.788
    shares = [round(100 * v / shot.stored_energy, 1) for v in shot.energy_balance.values()]
    assert shares == [78.8, 7.1, 8.9, 5.1, 0.0]
    assert round(shot.arrow_energy / u.FTLB, 1) == 26.8
    assert round(shot.stored_energy / u.FTLB, 1) == 34.0
