"""Hickman's model (chapter "Hickman's model")."""

import math

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.models import hickman, lumped, simple
from bowlib.models.lumped import ModelError
from bowlib.statics import draw_curve


@pytest.fixture(scope="module")
def bow():
    return bowlib.preset("kl")


@pytest.fixture(scope="module")
def hp(bow):
    return hickman.parameters(bow)


@pytest.fixture(scope="module")
def shot(bow, hp):
    return hickman.shoot(bow, params=hp)


def test_parameters(bow, hp):
    tab = hp.table()
    assert tab["hinge_in"] == pytest.approx(8.0, abs=1e-9)
    assert tab["lever_in"] == pytest.approx(24.0, abs=1e-9)
    assert tab["K_inlbf_rad"] == pytest.approx(1482, abs=0.5)
    assert tab["M_gr"] == pytest.approx(367, abs=0.5)
    assert tab["M_over_limb_mass"] == pytest.approx(0.132, abs=5e-4)
    assert hp.target_draw_weight / u.LBF == pytest.approx(35.55, abs=0.005)
    # the lever's draw weight is the exact draw weight it was matched to
    assert hickman.build(bow, hp).draw_weight == pytest.approx(hp.target_draw_weight, rel=1e-12)


def test_lever_is_the_limit_of_the_simple_model(bow):
    """One core: the simple model's statics with joint 2 moving to the tip (L32 -> 0) converge to
    those of the lever the matching gives at L20 = L1."""
    L1 = bow.limb_length
    lever = simple.build(bow, simple.parameters(bow, L20=L1, M2=0.03))
    assert lever.limb.lever
    errs = []
    for f in (0.99, 0.999, 0.9999):
        near = simple.build(bow, simple.parameters(bow, L20=f * L1, M2=0.03))
        errs.append(abs(near.draw_weight / lever.draw_weight - 1))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-5


def test_statics(bow, hp):
    hc = hickman.static_curve(bow, hp)
    exact = draw_curve(bow)
    assert hc.stored_energy / u.FTLB == pytest.approx(34.41, abs=0.005)
    assert 100 * (hc.stored_energy / exact.stored_energy - 1) == pytest.approx(1.0, abs=0.05)
    assert hc.tension[0] / u.LBF == pytest.approx(62.4, abs=0.05)
    assert exact.brace_tension / u.LBF == pytest.approx(60.8, abs=0.05)
    fine = hickman.static_curve(bow, hp, points=801)
    assert np.trapezoid(fine.force, fine.draw) == pytest.approx(hc.stored_energy, rel=1e-6)


def test_all_energy_to_arrow_and_string(bow, shot):
    Mas = shot.exit_state["M_as"]
    assert Mas == pytest.approx((385 + 35) * u.GR, rel=1e-12)
    assert shot.arrow_speed / u.FPS == pytest.approx(192.1, abs=0.05)
    assert shot.efficiency == pytest.approx(0.9167, abs=5e-5)
    assert shot.efficiency == pytest.approx(shot.arrow_mass / Mas, rel=1e-7)
    share = (shot.energy_balance["arrow"] + shot.energy_balance["string_kinetic"])
    assert share / shot.stored_energy == pytest.approx(1.0, abs=1e-7)
    left = shot.energy_balance["limb_kinetic"] + abs(shot.energy_balance["potential"])
    assert left / shot.stored_energy < 1e-9
    assert shot.arrow_speed == pytest.approx(math.sqrt(2 * shot.stored_energy / Mas), rel=1e-7)
    drift = np.max(np.abs(shot.energy_history["total"] - shot.stored_energy)) / shot.stored_energy
    assert drift < 1e-6


@pytest.mark.parametrize("gr, speed, eff", [(300, 215.1, 0.896), (385, 192.1, 0.917),
                                            (500, 170.2, 0.935), (700, 145.2, 0.952)])
def test_virtual_mass_is_a_third_of_the_string(bow, hp, gr, speed, eff):
    s = hickman.shoot(bow, arrow_mass=gr * u.GR, params=hp, samples=3)
    assert s.arrow_speed / u.FPS == pytest.approx(speed, abs=0.05)
    assert s.efficiency == pytest.approx(eff, abs=5e-4)
    assert s.virtual_mass / u.GR == pytest.approx(35.0, abs=1e-4)


def test_exit_at_brace_and_independent_exit_time(bow, hp, shot):
    lb = hickman.build(bow, hp)
    tq = hickman.exit_time_quadrature(lb, shot.exit_state["M_as"])
    assert shot.exit_time == pytest.approx(tq, rel=1e-7)
    assert 1e3 * shot.exit_time == pytest.approx(17.5030, abs=5e-5)
    assert shot.arrow_position[-1] == pytest.approx(bow.brace, abs=1e-12)
    assert abs(shot.arrow_force[-1]) < 1e-9 * shot.draw_weight
    assert np.all(shot.arrow_force[:-1] > 0)


def test_exit_tension(bow, hp, shot):
    lb = hickman.build(bow, hp)
    Te = shot.exit_state["tension"]
    assert Te / u.LBF == pytest.approx(390, abs=0.5)
    assert Te / lb.brace_tension == pytest.approx(6.2, abs=0.05)
    assert lb.brace_tension / u.LBF == pytest.approx(62.4, abs=0.05)
    assert Te == pytest.approx(hickman.exit_tension(lb, shot.arrow_speed), rel=1e-7)
    i = np.searchsorted(-shot.arrow_position, -(bow.brace + 1 * u.IN))
    assert shot.string_tension[i] / u.LBF == pytest.approx(289, abs=0.5)
    # the tension is greatest at exit and rises steeply over the last inch
    assert np.argmax(shot.string_tension) == len(shot.string_tension) - 1
    # away from brace the tension agrees with the arrow's equation F = 2 T sin(phi)
    x, tip = shot.arrow_position, shot.tip_position
    sinphi = (x - tip[:, 0]) / np.hypot(x - tip[:, 0], tip[:, 1])
    far = x > bow.brace + 0.5 * u.IN
    assert np.allclose(shot.arrow_force[far], 2 * shot.string_tension[far] * sinphi[far],
                       rtol=1e-7)


@pytest.mark.parametrize("gr, speed, T, ratio", [(100, 338.8, 1081, 17.3), (200, 256.8, 648, 10.4),
                                                 (385, 192.1, 390, 6.2), (700, 145.2, 250, 4.0)])
def test_exit_tension_grows_as_the_arrow_gets_lighter(bow, hp, gr, speed, T, ratio):
    lb = hickman.build(bow, hp)
    s = hickman.shoot(bow, arrow_mass=gr * u.GR, params=hp, samples=3)
    assert s.arrow_speed / u.FPS == pytest.approx(speed, abs=0.05)
    assert s.exit_state["tension"] / u.LBF == pytest.approx(T, abs=0.5)
    assert s.exit_state["tension"] / lb.brace_tension == pytest.approx(ratio, abs=0.05)


def test_tolerance_invariance(bow, hp, shot):
    tight = hickman.shoot(bow, params=hp, rtol=1e-12, samples=3)
    assert tight.arrow_speed == pytest.approx(shot.arrow_speed, rel=1e-7)
    assert tight.exit_time == pytest.approx(shot.exit_time, rel=1e-7)
    assert tight.exit_state["tension"] == pytest.approx(shot.exit_state["tension"], rel=1e-6)


def test_cli_hickman():
    import json, subprocess, sys
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "hickman",
                          "--json"], capture_output=True, text=True, check=True).stdout
    row = json.loads(out)
    assert row["arrow_speed_fps"] == pytest.approx(192.1, abs=0.05)
    assert row["efficiency"] == pytest.approx(0.9167, abs=5e-5)


def test_bad_input(bow, hp):
    for lever in (0.0, 1.5, math.nan):
        with pytest.raises(ModelError, match="lever"):
            hickman.parameters(bow, lever=lever)
    with pytest.raises(ModelError, match="arrow_mass"):
        hickman.shoot(bow, arrow_mass=0.0, params=hp)
    with pytest.raises(ModelError, match=r"\[limb\] set_in"):
        hickman.parameters(bow.replace(limb=dict(set=-1.0 * u.IN)))
    with pytest.raises(ModelError, match="mass"):
        hickman.parameters(bow, mass=-1.0)


def test_force_at_release(bow, hp, shot):
    lb = hickman.build(bow, hp)
    A, A1 = lumped._eval_lever(hp.limb, lb.l, bow.draw)[:2]
    m_release = shot.exit_state["M_as"] + 2 * hp.limb.M2 * hp.limb.L21**2 * A1**2
    ratio = shot.arrow_force[0] / shot.static_force[0]
    assert ratio == pytest.approx(shot.exit_state["M_as"] / m_release, rel=1e-9)
    assert ratio == pytest.approx(0.703, abs=5e-4)
    assert shot.static_force[0] == pytest.approx(shot.draw_weight, rel=1e-9)


def test_chapter_tables(bow, hp, shot):
    """The tables of the chapter "Hickman's model" (bowlib.paper.hickman)."""
    from bowlib.paper import hickman as chapter
    par = chapter.parameters_table(bow, hp)["value"]
    assert list(par) == [32.0, 8.0, 24.0, 1482, 35.55, 367, 0.132]
    st = chapter.statics_table(bow, hp)
    assert list(st.columns) == ["Hickman's lever", "exact statics", "difference [%]"]
    assert list(st["Hickman's lever"]) == [35.55, 34.41, 62.4]
    assert list(st["exact statics"]) == [35.55, 34.06, 60.8]
    assert list(st["difference [%]"]) == [0.0, 1.0, 2.6]
    ck = chapter.checks_table(bow, hp, shot)
    assert list(ck["integrated"]) == list(ck["closed form"]) == [192.1, 0.9167, 17.503, 390.0]
    ar = chapter.arrow_table(bow, hp)
    assert list(ar.index) == [100, 200, 300, 385, 500, 700]
    assert list(ar["speed [ft/s]"]) == [338.8, 256.8, 215.1, 192.1, 170.2, 145.2]
    assert list(ar["efficiency [–]"]) == [0.741, 0.851, 0.896, 0.917, 0.935, 0.952]
    assert set(ar["virtual mass [gr]"]) == {35.0}
    assert list(ar["tension at exit [lbf]"]) == [1081, 648, 473, 390, 320, 250]
    assert list(ar["÷ brace tension"]) == [17.3, 10.4, 7.6, 6.2, 5.1, 4.0]
