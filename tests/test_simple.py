"""The simple model and its matching (chapters "The simple model", "Kooi vs the simple model")."""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import bowlib
from bowlib import limb, units as u
from bowlib.bow import BowFileError
from bowlib.models import chain, lumped, simple
from bowlib.models.lumped import ModelError
from bowlib.statics import draw_curve


@pytest.fixture(scope="module")
def bow():
    return bowlib.preset("kl")


@pytest.fixture(scope="module")
def params(bow):
    return simple.match(bow)


@pytest.fixture(scope="module")
def shot(bow, params):
    return simple.shoot(bow, params=params)


# --- static matching (appendix steps 1-3) ---------------------------------------------------------

TABLE = {  # L20/L1: L10 [in], L21 [in], L21/L20, K1, K2 [in-lbf/rad]
    0.5: (4.000, 12.000, 0.7500, 3234, 1622),
    0.7: (5.599, 16.801, 0.7501, 2178, 1149),
    0.8: (6.339, 19.261, 0.7524, 1865, 869),
    0.9: (6.938, 21.862, 0.7591, 1653, 503),
    0.95: (7.177, 23.223, 0.7639, 1577, 273),
    1.0: (7.373, 24.627, 0.7696, 1515, math.inf),
}


@pytest.mark.parametrize("f", sorted(TABLE))
def test_static_match_table(bow, f):
    sm = simple.static_match(bow, f * bow.limb_length)
    L10, L21, ratio, K1, K2 = TABLE[f]
    assert sm.L10 / u.IN == pytest.approx(L10, abs=6e-4)
    assert sm.L21 / u.IN == pytest.approx(L21, abs=6e-4)
    assert sm.L21 / sm.L20 == pytest.approx(ratio, abs=6e-5)
    assert sm.K1 / (u.LBF * u.IN) == pytest.approx(K1, abs=0.6)
    if math.isinf(K2):
        assert math.isinf(sm.K2) and sm.L32 == 0
    else:
        assert sm.K2 / (u.LBF * u.IN) == pytest.approx(K2, abs=0.6)
    # independent: the F -> 0 limit x(L20)^2 / int x1^2
    assert abs(sm.L21 / sm.L21_limit - 1) < 1e-5
    # the model has the limb's small-deflection tip compliance exactly (by construction)
    assert sm.compliance == pytest.approx(sm.tip_deflection / sm.force, rel=1e-12)
    assert sm.compliance * u.LBF / u.IN == pytest.approx(0.40023, abs=5e-6)


def test_static_match_independent_of_the_force(bow):
    a = simple.static_match(bow, 0.9 * bow.limb_length, force=0.1)
    b = simple.static_match(bow, 0.9 * bow.limb_length, force=1.0)
    for name in ("L10", "L21", "K1", "K2"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-5)


def test_joint_two_goes_where_the_limb_goes(bow):
    sm = simple.static_match(bow, 0.8 * bow.limb_length, force=2.0)
    a1 = math.asin(sm.X2 / sm.L21)
    # X2 = L21 sin a1 and Y2 = L10 + sqrt(L21^2 - X2^2): joint 2 sits at the limb's point L20
    assert sm.L10 + sm.L21 * math.cos(a1) == pytest.approx(sm.Y2, rel=1e-13)


def test_circular_arc_limb_gives_hickmans_three_quarters(bow):
    arc = bow.replace(limb=dict(thickness=None, thickness_rule="circular-arc",
                                thickness_at_handle=0.6 * u.IN, thickness_min=1e-4 * u.IN))
    sm = simple.static_match(arc, arc.limb_length)
    assert round(sm.L21 / sm.L20, 5) == 0.75
    assert sm.L21 / sm.L20 == pytest.approx(0.75, abs=2e-5)


def test_nonlinear_equilibrium_reproduces_the_limb(bow, params):
    """The two-joint limb solved in large rotations under a small tip force."""
    from bowlib.paper.simple_model import nonlinear_equilibrium
    eq = nonlinear_equilibrium(bow, params, 0.01 * u.LBF)
    assert eq["model_tip"] == pytest.approx(eq["limb_tip"], rel=2e-6)
    assert eq["model_tip"] * u.LBF / u.IN == pytest.approx(0.40023, abs=5e-6)
    assert eq["limb_tip"] == pytest.approx(limb.small_deflection(bow, 1.0, n=8001).compliance,
                                           rel=1e-9)
    assert eq["model_joint2"] == pytest.approx(eq["limb_L20"], rel=2e-5)
    assert eq["model_joint2"] * u.LBF / u.IN == pytest.approx(0.33414, abs=5e-6)


# --- step-response fit (appendix step 4) ------------------------------------------------------------

def test_fitted_parameters(bow, params):
    sm = params.static
    assert 1e3 * params.t_fit == pytest.approx(24.4, abs=0.05)
    assert params.t_fit / params.chain_period == pytest.approx(0.5)
    assert sm.L20 / u.IN == pytest.approx(28.93, abs=0.005)
    assert sm.L20 / sm.L1 == pytest.approx(0.904, abs=5e-4)
    assert params.M2 / u.GR == pytest.approx(540, abs=0.5)
    assert params.M2 / params.limb_mass == pytest.approx(0.194, abs=5e-4)
    assert 100 * params.rms == pytest.approx(3.0, abs=0.05)
    tab = params.table()
    assert tab["L10_in"] == pytest.approx(6.96, abs=0.005)
    assert tab["L21_in"] == pytest.approx(21.97, abs=0.005)
    assert tab["L32_in"] == pytest.approx(3.07, abs=0.005)
    assert tab["K1_inlbf_rad"] == pytest.approx(1647, abs=0.5)
    assert tab["K2_inlbf_rad"] == pytest.approx(486, abs=0.5)


def test_fit_is_a_least_squares_minimum(bow, params):
    ch = chain.chain(bow, 6)
    t = np.linspace(0.0, params.t_fit, simple.DEFAULT_SAMPLES)
    target = chain.step_response(ch, t)

    def cost(L20, M2):
        sm = simple.static_match(bow, L20)
        return np.mean((simple.step_response(sm, M2, t) - target) ** 2)

    best = cost(params.static.L20, params.M2)
    for dL, dM in ((1e-3, 0), (-1e-3, 0), (0, 2e-3), (0, -2e-3)):
        assert cost(params.static.L20 * (1 + dL), params.M2 * (1 + dM)) > best


def test_model_step_response_closed_form(params):
    """x(t) of the model against a direct integration of its linearised equations."""
    from scipy.integrate import solve_ivp
    sm, M2 = params.static, params.M2
    J = M2 * sm.L21**2
    # inner limb: J a1'' = -K1 a1 + F L31 (the massless outer limb in balance)
    t = np.linspace(0, params.t_fit, 50)
    sol = solve_ivp(lambda t, y: [y[1], (-sm.K1 * y[0] + sm.L31) / J], (0, t[-1]), [0, 0],
                    t_eval=t, rtol=1e-12, atol=1e-15)
    x = sm.L31 * sol.y[0] + sm.L32**2 / sm.K2
    assert np.allclose(simple.step_response(sm, M2, t), x, rtol=1e-8, atol=1e-12)


# --- statics and the shot ---------------------------------------------------------------------------

def test_statics(bow, params):
    sc = simple.static_curve(bow, params)
    exact = draw_curve(bow)
    assert sc.draw_weight / u.LBF == pytest.approx(34.97, abs=0.005)
    assert exact.draw_weight / u.LBF == pytest.approx(35.55, abs=0.005)
    assert 100 * (sc.draw_weight / exact.draw_weight - 1) == pytest.approx(-1.6, abs=0.05)
    assert sc.stored_energy / u.FTLB == pytest.approx(33.85, abs=0.005)
    assert exact.stored_energy / u.FTLB == pytest.approx(34.06, abs=0.005)
    assert 100 * (sc.stored_energy / exact.stored_energy - 1) == pytest.approx(-0.6, abs=0.05)
    # independent: the stored energy (difference of potentials) is the area under the curve
    fine = lumped.force_draw(simple.build(bow, params), points=401)
    assert np.trapezoid(fine.force, fine.draw) == pytest.approx(sc.stored_energy, rel=1e-5)
    assert np.trapezoid(sc.force, sc.draw) / u.FTLB == pytest.approx(33.85, abs=0.005)
    # tip trajectory starts at the brace height with the string straight
    assert sc.tip[0, 0] == pytest.approx(bow.brace, abs=1e-12)
    assert sc.force[0] == pytest.approx(0.0, abs=1e-9)


def test_shot(bow, shot):
    assert shot.arrow_speed / u.FPS == pytest.approx(175.3, abs=0.05)
    assert shot.efficiency == pytest.approx(0.776, abs=5e-4)
    assert 1e3 * shot.exit_time == pytest.approx(18.0, abs=0.05)
    assert shot.arrow_position[-1] / u.IN == pytest.approx(5.77, abs=0.005)
    fr = {k: v / shot.stored_energy for k, v in shot.energy_balance.items()}
    assert fr["arrow"] == pytest.approx(0.776, abs=5e-4)
    assert fr["string_kinetic"] == pytest.approx(0.071, abs=5e-4)
    assert fr["limb_kinetic"] == pytest.approx(0.142, abs=5e-4)
    assert fr["potential"] == pytest.approx(0.011, abs=5e-4)
    assert fr["dissipated"] == 0.0
    assert sum(fr.values()) == pytest.approx(1.0, abs=1e-6)
    drift = np.max(np.abs(shot.energy_history["total"] - shot.stored_energy)) / shot.stored_energy
    assert drift < 1e-6
    # the string share moves with the arrow: a third of 105 gr
    assert fr["string_kinetic"] / fr["arrow"] == pytest.approx(35 / 385, rel=1e-9)
    # exit by the event: the force on the arrow falls to zero there, positive before
    assert abs(shot.arrow_force[-1]) < 1e-6 * shot.draw_weight
    assert np.all(shot.arrow_force[:-1] > 0)
    # the tip passes the brace line before exit
    assert shot.tip_position[-1, 0] < bow.brace


def test_tolerance_invariance(bow, params, shot):
    tight = simple.shoot(bow, params=params, rtol=1e-12)
    assert f"{shot.arrow_speed / u.FPS:.5f}" == f"{tight.arrow_speed / u.FPS:.5f}" == "175.34475"
    assert f"{1e3 * shot.exit_time:.5f}" == f"{1e3 * tight.exit_time:.5f}" == "17.97618"
    assert tight.efficiency == pytest.approx(shot.efficiency, rel=1e-6)


def test_window_sensitivity(bow):
    sens = simple.window_sensitivity(bow)
    assert sens.periods == pytest.approx([0.25, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0])
    assert sens.L20_fraction == pytest.approx([0.884, 0.906, 0.904, 0.939, 0.934, 0.922, 0.925],
                                              abs=5e-4)
    assert sens.M2 / u.GR == pytest.approx([602, 542, 540, 491, 506, 522, 519], abs=0.5)
    assert sens.speed / u.FPS == pytest.approx([179.5, 174.9, 175.3, 175.9, 173.4, 171.8, 171.7],
                                               abs=0.05)
    assert sens.efficiency == pytest.approx([0.813, 0.772, 0.776, 0.781, 0.760, 0.745, 0.745],
                                            abs=5e-4)
    assert sens.rms == pytest.approx([0.030, 0.032, 0.030, 0.033, 0.033, 0.034, 0.034], abs=5e-4)
    paper = simple.PAPER["simple"]["arrow_speed_fps"]
    assert 100 * (min(sens.speed) / u.FPS / paper - 1) == pytest.approx(-2.5, abs=0.05)
    assert 100 * (max(sens.speed) / u.FPS / paper - 1) == pytest.approx(1.9, abs=0.05)


def test_fit_to_a_finer_chain(bow):
    p48 = simple.match(bow, n_chain=48)
    s48 = simple.shoot(bow, params=p48, samples=3)
    assert p48.static.L20 / bow.limb_length == pytest.approx(0.887, abs=5e-4)
    assert p48.M2 / u.GR == pytest.approx(560, abs=0.5)
    assert s48.arrow_speed / u.FPS == pytest.approx(179.4, abs=0.05)
    assert s48.efficiency == pytest.approx(0.812, abs=5e-4)


@pytest.mark.parametrize("ea, weight, speed, eff", [(1e5, 34.97, 175.8, 0.781),
                                                     (3e4, 34.99, 176.9, 0.791),
                                                     (1e4, 35.03, 178.7, 0.809)])
def test_elastic_string(bow, params, ea, weight, speed, eff):
    s = simple.shoot(bow, params=params, EA=ea * u.LBF)
    assert s.draw_weight / u.LBF == pytest.approx(weight, abs=0.005)
    assert s.arrow_speed / u.FPS == pytest.approx(speed, abs=0.05)
    assert s.efficiency == pytest.approx(eff, abs=5e-4)
    drift = np.max(np.abs(s.energy_history["total"] - s.stored_energy)) / s.stored_energy
    assert drift < 1e-6
    tight = simple.shoot(bow, params=params, EA=ea * u.LBF, rtol=1e-11, samples=3)
    assert tight.arrow_speed == pytest.approx(s.arrow_speed, rel=1e-5)


def test_elastic_string_from_the_bow_file(bow, params):
    stiff = bow.replace(string=dict(EA=1e5 * u.LBF))
    assert simple.shoot(stiff, params=params).arrow_speed == pytest.approx(
        simple.shoot(bow, params=params, EA=1e5 * u.LBF).arrow_speed, rel=1e-12)
    # a very stiff string approaches the inextensible one
    s = simple.shoot(bow, params=params, EA=1e7 * u.LBF, samples=3)
    assert s.arrow_speed == pytest.approx(simple.shoot(bow, params=params).arrow_speed, rel=5e-3)


# --- Kooi vs simple ------------------------------------------------------------------------------------

def test_kooi_vs_simple(bow, params):
    cmp = simple.kooi_comparison(bow, params)
    assert bow.arrow.mass / u.GR == pytest.approx(385)
    assert bow.string.mass / u.GR == pytest.approx(105)
    assert bow.brace / u.IN == pytest.approx(6.0)
    o = cmp.ours
    assert o["draw_weight_lbf"] == pytest.approx(34.97, abs=0.005)
    assert o["stored_energy_ftlb"] == pytest.approx(33.85, abs=0.005)
    assert o["arrow_speed_fps"] == pytest.approx(175.3, abs=0.05)
    assert o["efficiency"] == pytest.approx(0.776, abs=5e-4)
    assert o["speed_10gpp_fps"] == pytest.approx(182.6, abs=0.05)
    d = {k: 100 * v for k, v in cmp.difference.items()}
    assert d["draw_weight_lbf"] == pytest.approx(0.19, abs=0.005)
    assert d["stored_energy_ftlb"] == pytest.approx(-0.03, abs=0.005)
    assert d["arrow_speed_fps"] == pytest.approx(-0.43, abs=0.005)
    assert d["efficiency"] == pytest.approx(-0.47, abs=0.005)
    assert d["speed_10gpp_fps"] == pytest.approx(-0.52, abs=0.005)
    # the requirement: every entry within 2 % of the paper's
    assert all(abs(v) < 2.0 for v in d.values())
    s10, s10x = cmp.shot_10gpp, cmp.shot_10gpp_exact
    assert s10.arrow_mass / u.GR == pytest.approx(349.7, abs=0.05)
    assert s10.efficiency == pytest.approx(0.765, abs=5e-4)
    assert s10x.arrow_mass / u.GR == pytest.approx(355.5, abs=0.05)
    assert s10x.arrow_speed / u.FPS == pytest.approx(181.4, abs=0.05)
    assert 100 * (s10x.arrow_speed / u.FPS / 183.6 - 1) == pytest.approx(-1.2, abs=0.05)
    assert abs(s10x.arrow_speed / u.FPS / 183.6 - 1) < 0.02
    # the chapter's table: Kooi's and the paper's columns labelled, the difference visible
    from bowlib.paper import kooi_vs_simple
    tab = kooi_vs_simple.table(cmp)
    assert list(tab.columns) == ["Kooi 1983", "simple, paper (Baugh 2011)", "simple, bowlib",
                                 "bowlib vs paper [%]"]
    assert list(tab.index) == ["draw weight at 28 in [lbf]", "stored energy [ft-lb]",
                               "arrow speed [ft/s]", "efficiency [-]",
                               "speed, 10 gr/lbf arrow [ft/s]"]
    assert list(tab["Kooi 1983"]) == [35.08, 33.31, 172.65, 0.765, ""]
    assert list(tab["simple, paper (Baugh 2011)"]) == [34.9, 33.86, 176.1, 0.78, 183.6]
    assert list(tab["simple, bowlib"]) == [34.97, 33.85, 175.3, 0.776, 182.6]
    assert list(tab["bowlib vs paper [%]"]) == [0.19, -0.03, -0.43, -0.47, -0.52]


def test_fig9_fig10_numbers(bow, params, shot):
    f, st, x = shot.arrow_force, shot.static_force, shot.arrow_position
    assert f[0] == pytest.approx(st[0], rel=1e-6)      # the geometry fixes the force at release
    mid = (x < 26 * u.IN) & (x > 24 * u.IN)
    late = (x < 21 * u.IN) & (x > 17 * u.IN)
    assert np.mean(f[mid] / st[mid]) == pytest.approx(0.46, abs=0.005)
    assert np.mean(f[late] / st[late]) == pytest.approx(1.14, abs=0.005)
    work = np.sum(0.5 * (f[1:] + f[:-1]) * -np.diff(x))
    ke = shot.energy_balance["arrow"] + shot.energy_balance["string_kinetic"]
    assert work / u.FTLB == pytest.approx(28.67, abs=0.005)
    assert ke / u.FTLB == pytest.approx(28.67, abs=0.005)
    assert work == pytest.approx(ke, rel=2e-4)
    i = np.argmax(shot.string_tension)
    assert shot.string_tension[i] / u.LBF == pytest.approx(89.7, abs=0.05)
    assert i == len(x) - 1                              # greatest just before exit
    sc = simple.static_curve(bow, params)
    assert sc.tension[0] / u.LBF == pytest.approx(61.8, abs=0.05)
    assert sc.tension[-1] / u.LBF == pytest.approx(42.0, abs=0.05)
    # tension consistent with the force on the arrow: F = 2 T sin(phi)
    tip = shot.tip_position
    sinphi = (x - tip[:, 0]) / np.hypot(x - tip[:, 0], tip[:, 1])
    assert np.allclose(f[:-1], 2 * shot.string_tension[:-1] * sinphi[:-1], rtol=1e-8)


def test_cli_simple_json():
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "simple",
                          "--json"], capture_output=True, text=True, check=True).stdout
    row = json.loads(out)
    assert row["draw_weight_lbf"] == pytest.approx(34.97, abs=0.005)
    assert row["stored_energy_ftlb"] == pytest.approx(33.85, abs=0.005)
    assert row["arrow_speed_fps"] == pytest.approx(175.34, abs=0.005)
    assert round(row["efficiency"], 2) == 0.78
    assert row["arrow_mass_gr"] == pytest.approx(385.0)


def test_cli_gpp():
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "simple",
                          "--gpp", "10", "--json"], capture_output=True, text=True,
                         check=True).stdout
    row = json.loads(out)
    # 10 gr per lbf of the simple model's own draw weight (34.97 lbf), as the paper's case
    assert row["arrow_mass_gr"] == pytest.approx(349.7, abs=0.05)
    assert row["arrow_speed_fps"] == pytest.approx(182.6, abs=0.05)
    assert abs(row["arrow_speed_fps"] / 183.6 - 1) < 0.02


# --- bad input --------------------------------------------------------------------------------------

def test_bad_L20(bow):
    for L20 in (0.0, -0.1, 1.2 * bow.limb_length, math.nan):
        with pytest.raises(ModelError, match="L20"):
            simple.static_match(bow, L20)
    with pytest.raises(ModelError, match="L20"):
        simple.parameters(bow, L20=1.5 * bow.limb_length, M2=0.03)


def test_bad_M2(bow):
    with pytest.raises(ModelError, match="M2"):
        simple.parameters(bow, L20=0.9 * bow.limb_length, M2=-1.0)


@pytest.mark.parametrize("m", [0.0, -1e-3, math.nan, math.inf])
def test_bad_arrow_mass(bow, params, m):
    with pytest.raises(ModelError, match="arrow_mass"):
        simple.shoot(bow, arrow_mass=m, params=params)


def test_draw_not_beyond_brace(bow, params):
    with pytest.raises(BowFileError, match=r"\[bow\] brace_in"):
        bow.replace(draw=bow.brace)
    unchecked = dataclasses.replace(bow, draw=bow.brace)      # bypasses validation
    with pytest.raises(BowFileError, match=r"\[bow\] brace_in"):
        simple.shoot(unchecked, params=params)
    with pytest.raises(ModelError, match=r"\[bow\] draw_in"):
        lumped.build(params.limb, bow.brace, 0.5 * bow.brace)


def test_string_too_elastic(bow, params):
    with pytest.raises(ModelError, match=r"\[string\] EA_lbf: the string is too elastic"):
        simple.shoot(bow, params=params, EA=500 * u.LBF)


def test_set_not_modelled(bow):
    with pytest.raises(ModelError, match=r"\[limb\] set_in"):
        simple.match(bow.replace(limb=dict(set=1.0 * u.IN)))


def test_cli_bad_arrow():
    r = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "simple",
                        "--arrow-gr", "-5"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "--arrow-gr" in r.stderr and "Traceback" not in r.stderr


def test_arrow_thrown_off_before_brace_is_refused():
    # the KL bow with 1.5 in wide tips: the matched mass is so heavy and far out that the arrow
    # leaves the string just after release; the simple model refuses that shot
    from bowlib.paper import detailed_model
    bow = detailed_model.side_by_side_bows()["wide tips (1.5 in)"]
    with pytest.raises(ModelError, match=r"\[arrow\] mass_gr: in the simple model the arrow"):
        simple.shoot(bow, 400 * u.GR)
    kept = simple.shoot(bow, 400 * u.GR, early_exit="keep")
    assert kept.arrow_position[-1] > bow.brace + 0.5 * (bow.draw - bow.brace)


def test_chapter_tables(bow, params, shot):
    """The tables of "The simple model" (bowlib.paper.simple_model): the paper's numbers in
    their own column."""
    from bowlib.paper import simple_model as chapter
    mt = chapter.matching_table(bow)
    assert list(mt["L21/L20"]) == [0.75, 0.7501, 0.7524, 0.7591, 0.7639, 0.7696]
    assert list(mt["K1 [in-lbf/rad]"]) == [3234, 2178, 1865, 1653, 1577, 1515]
    assert list(mt["K2 [in-lbf/rad]"]) == [1622, 1149, 869, 503, 273, "∞"]
    assert all(mt["limit check"])
    nc = chapter.nonlinear_check(bow, params)
    assert list(nc["simple model [in/lbf]"]) == list(nc["limb [in/lbf]"]) == [0.40023, 0.33414]
    assert list(chapter.parameters_table(params)["value"]) == \
        [6.96, 28.93, 21.97, 3.07, 1647, 486, 540, 0.194]
    st = chapter.statics_table(bow, params)
    assert list(st["simple model"]) == [34.97, 33.85]
    assert list(st["paper (Baugh 2011)"]) == [34.9, 33.86]
    assert list(st["vs paper [%]"]) == [0.2, 0.0]
    assert list(st["vs exact [%]"]) == [-1.6, -0.6]
    sh = chapter.shot_table(shot)
    assert list(sh["simple model"]) == [175.3, 0.776]
    assert list(sh["paper (Baugh 2011)"]) == [176.1, 0.78]
    assert list(sh["difference [%]"]) == [-0.4, -0.5]
    assert list(chapter.energy_table(shot).iloc[:, 0]) == [0.776, 0.071, 0.142, 0.011, 0.0]
    wt = chapter.window_table(simple.window_sensitivity(bow, periods=(0.5,)))
    assert list(wt.loc[0.5]) == [0.904, 540, 0.03, 175.3, 0.776]
    el = chapter.elastic_table(bow, params)
    assert list(el["speed [ft/s]"]) == [175.8, 176.9, 178.7]
    assert list(el["efficiency [–]"]) == [0.781, 0.791, 0.809]
