"""The simple model side by side with the detailed model (chapter "The detailed model"): the
bows, the departures, and every number the chapter prints."""

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.paper import detailed_model as study
from bowlib.statics import draw_curve

KL = bowlib.preset("kl")


@pytest.fixture(scope="module")
def sbs():
    return study.side_by_side()


def test_bows_are_at_the_kl_draw_weight():
    bows = study.side_by_side_bows()
    assert list(bows) == ["KL", "short (54 in)", "wide (2.75 in riser)", "heavy tips (80 gr)",
                          "wide tips (1.5 in)"]
    W = draw_curve(KL).draw_weight
    for b in bows.values():
        assert draw_curve(b).draw_weight == pytest.approx(W, rel=1e-4)
    assert bows["short (54 in)"].length == pytest.approx(54 * u.IN)
    assert bows["wide (2.75 in riser)"].limb.width_at(0.0) == pytest.approx(2.75 * u.IN)
    assert bows["heavy tips (80 gr)"].limb.tip_mass == pytest.approx(80 * u.GR)


def test_departures(sbs):
    """The simple model's statics are low (small-deflection matching), most on the short bow;
    its speed follows the energy it leaves in the limbs; with wide tips its arrow leaves
    mid-stroke."""
    dw = {k: r.difference("draw_weight_lbf") for k, r in sbs.items()}
    assert all(v < 0 for v in dw.values())
    assert min(dw, key=dw.get) == "short (54 in)"
    for name, r in sbs.items():
        if name == "wide tips (1.5 in)":
            assert np.all(r.exit_in[0] > 20) and np.all(r.efficiency[0] < 0.05)
            continue
        assert np.all(np.abs(r.exit_in - KL.brace / u.IN) < 1.0)   # both leave near brace
        # more energy left in the simple model's limbs, slower arrow (and the reverse)
        more = r.limbs[0] > r.limbs[1]
        slower = r.efficiency[0] < r.efficiency[1]
        assert np.array_equal(more, slower)
    kl, heavy = sbs["KL"], sbs["heavy tips (80 gr)"]
    cost = heavy.speed_fps / kl.speed_fps - 1
    assert np.all(cost[1] > -0.005) and np.all(cost[0] < -0.015)


def test_chapter_statics(sbs):
    got = {k: (round(r.limb_mass_gr), round(r.M2_fraction, 3), round(r.L20_fraction, 3),
               *np.round(r.draw_weight_lbf, 2), round(100 * r.difference("draw_weight_lbf"), 1),
               *np.round(r.stored_energy_ftlb, 2),
               round(100 * r.difference("stored_energy_ftlb"), 1)) for k, r in sbs.items()}
    assert got == {
        "KL": (2787, 0.194, 0.904, 34.97, 35.50, -1.5, 33.85, 34.01, -0.5),
        "short (54 in)": (1330, 0.194, 0.904, 33.96, 35.49, -4.3, 29.55, 30.18, -2.1),
        "wide (2.75 in riser)": (4312, 0.204, 0.860, 35.12, 35.49, -1.0, 34.03, 34.13, -0.3),
        "heavy tips (80 gr)": (2787, 0.209, 0.934, 34.90, 35.50, -1.7, 33.83, 34.01, -0.5),
        "wide tips (1.5 in)": (4417, 0.291, 0.944, 35.16, 35.50, -1.0, 34.47, 34.57, -0.3),
    }


def test_chapter_shots(sbs):
    rows = {}
    for name, r in sbs.items():
        dv = r.difference("speed_fps")
        rows[name] = [(round(m), round(r.speed_fps[0, j], 2), round(r.speed_fps[1, j], 2),
                       round(100 * dv[j], 1), round(r.efficiency[0, j], 3),
                       round(r.efficiency[1, j], 3), round(r.limbs[0, j], 3),
                       round(r.limbs[1, j], 3), round(r.exit_in[0, j], 2),
                       round(r.exit_in[1, j], 2)) for j, m in enumerate(r.arrow_gr)]
    assert rows == {
        "KL": [(284, 198.94, 196.52, 1.2, 0.737, 0.716, 0.172, 0.185, 5.81, 5.11),
               (426, 167.93, 172.26, -2.5, 0.788, 0.825, 0.148, 0.101, 5.74, 5.31)],
        "short (54 in)": [(284, 191.66, 200.56, -4.4, 0.783, 0.840, 0.120, 0.050, 5.48, 5.31),
                          (426, 164.90, 168.62, -2.2, 0.870, 0.891, 0.059, 0.032, 5.57, 5.53)],
        "wide (2.75 in riser)": [
            (284, 194.67, 174.33, 11.7, 0.702, 0.561, 0.211, 0.356, 5.41, 5.11),
            (426, 168.89, 159.30, 6.0, 0.793, 0.703, 0.142, 0.231, 5.54, 5.13)],
        "heavy tips (80 gr)": [
            (284, 186.78, 196.14, -4.8, 0.650, 0.713, 0.270, 0.188, 5.41, 5.18),
            (426, 164.55, 171.66, -4.1, 0.757, 0.819, 0.181, 0.107, 5.42, 5.36)],
        "wide tips (1.5 in)": [
            (284, 37.46, 185.99, -79.9, 0.026, 0.631, 0.971, 0.284, 27.30, 5.48),
            (426, 31.97, 163.37, -80.4, 0.028, 0.730, 0.970, 0.204, 27.22, 5.55)],
    }
    kl, heavy = sbs["KL"], sbs["heavy tips (80 gr)"]
    cost = heavy.speed_fps / kl.speed_fps - 1
    assert list(np.round(-100 * cost[0], 1)) == [6.1, 2.0]
    assert list(np.round(-100 * cost[1], 1)) == [0.2, 0.3]


def test_chapter_tables(sbs):
    fit, stat, speed, energy = study.side_by_side_tables(sbs)
    assert list(fit.index) == list(sbs) and list(stat.index) == list(sbs)
    assert list(fit.loc["wide tips (1.5 in)"]) == [4417, 0.291, 0.944]
    assert list(stat.columns) == [(q, c) for q in ("draw weight [lbf]", "stored energy [ft-lb]")
                                  for c in ("simple", "detailed", "difference [%]")]
    assert list(stat.loc["short (54 in)"]) == [33.96, 35.49, -4.3, 29.55, 30.18, -2.1]
    assert list(speed.index[:2]) == [("KL", 284), ("KL", 426)]
    assert list(speed.loc[("wide tips (1.5 in)", 284)]) == [37.46, 185.99, -79.9, 27.30, 5.48]
    assert list(speed.loc[("wide (2.75 in riser)", 426)]) == [168.89, 159.30, 6.0, 5.54, 5.13]
    assert list(energy.loc[("heavy tips (80 gr)", 284)]) == [0.650, 0.713, 0.270, 0.188]


def test_the_simple_model_refuses_the_wide_tips_shot(sbs):
    """The chapter's claim: the simple model does not report the wide-tips shot as an ordinary
    one; it refuses it (the side-by-side study keeps it with early_exit="keep")."""
    from bowlib.models import simple
    from bowlib.models.lumped import ModelError
    bow = study.side_by_side_bows()["wide tips (1.5 in)"]
    for m in sbs["wide tips (1.5 in)"].arrow_gr:
        with pytest.raises(ModelError, match=r"\[arrow\] mass_gr: in the simple model"):
            simple.shoot(bow, m * u.GR)
