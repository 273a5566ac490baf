"""The detailed model: construction, conservation, convergence, independent checks, physics
options, bad input, the sweep, the CLI, and every number the chapter "The detailed model"
prints."""

import io
import json
import math
from concurrent.futures import ThreadPoolExecutor
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.bow import BowFileError
from bowlib.cli import main
from bowlib.models import detailed as d
from bowlib.check import mass_spring
from bowlib.paper import detailed_model as study
from bowlib.shot import ENERGY_KEYS
from bowlib.statics import draw_curve, letdown_curve
from bowlib.sweep import sweep

KL = bowlib.preset("kl")

# This file is Kooi's detailed model, the straight string (the chapter "The detailed model").
# Since issue 9 the default string is the flexible one (tests/test_flexible_string.py), so every
# shot here names the straight string.
STRAIGHT = dict(string_model="straight")


def shoot(*a, **kw):
    return d.shoot(*a, **{**STRAIGHT, **kw})


def simulate(*a, **kw):
    return d.simulate(*a, **{**STRAIGHT, **kw})


def shoot_many(*a, **kw):
    return d.shoot_many(*a, **{**STRAIGHT, **kw})


@pytest.fixture(scope="module")
def kl_motion():
    return simulate(KL)


# --- construction: the statics are the foundation's ------------------------------------------

@pytest.mark.parametrize("bow", [
    KL,
    KL.replace(string=dict(EA=9000 * u.LBF), limb=dict(set=-1.5 * u.IN, tip_mass=20 * u.GR)),
])
def test_model_statics_are_draw_curve(bow):
    """At every static state of draw_curve (same n) the model's forces balance the archer's
    force exactly, and its potential energy is the curve's energy."""
    n = 16
    curve = draw_curve(bow, n=n, points=9)
    p = d._problems([bow], [None], n)[0]
    b = d._Batch([p])
    for i in range(len(curve.draw)):
        q = np.append(curve.theta[i], curve.draw[i])[None, :]
        th, s, c, hs, hc, dx, dy, G = d._geometry(b, q)
        mom, _ = d._moments(b, th, np.zeros_like(th))
        gen = mom.copy()
        gen[:, :-1] -= mom[:, 1:]
        ls = math.hypot(dx[0], dy[0])
        T = curve.tension[i]
        resid = -gen[0] - T * G[0, :n] / ls
        assert np.max(np.abs(resid)) < 1e-8 * np.max(np.abs(gen))
        # the string's pull on the centre is the archer's half of the draw force
        assert T * (q[0, n] - (hs.sum())) / ls == pytest.approx(0.5 * curve.force[i],
                                                                abs=1e-9 * curve.force[-1])
        e = d._energies(b, q, np.zeros_like(q))
        assert e["potential"][0] == pytest.approx(curve.energy[i], abs=1e-9 * curve.energy[-1])


def test_shot_statics_match_foundation(kl_motion):
    shot = kl_motion.shot
    c16 = draw_curve(KL, n=16)
    assert shot.draw_weight == pytest.approx(c16.draw_weight, rel=1e-12)
    assert shot.stored_energy == pytest.approx(c16.stored_energy, rel=1e-12)
    converged = draw_curve(KL, n=96)
    assert abs(shot.draw_weight / converged.draw_weight - 1) < 2e-3
    # the static-force history is the draw curve at the arrow's position
    x = shot.arrow_position
    inside = (x > KL.brace) & (x < KL.draw)
    assert np.max(np.abs(shot.static_force[inside] - c16.force_at(x[inside]))) \
        < 5e-3 * c16.draw_weight


def test_limb_mass_and_first_mode_of_a_uniform_cantilever():
    """Independent closed form: first bending frequency of a uniform cantilever,
    (1.8751)² √(EI/(ρA L⁴))."""
    bow = KL.replace(limb=dict(width=(1.0 * u.IN, 1.0 * u.IN, 1.0 * u.IN)))
    from bowlib.limb import EI, rhoA
    L = bow.limb_length
    exact = 1.875104 ** 2 * math.sqrt(EI(bow, 0.0) / (rhoA(bow, 0.0) * L ** 4))
    assert d.first_mode(bow, n=32) == pytest.approx(exact, rel=3e-3)
    assert abs(d.first_mode(bow, n=64) / exact - 1) < abs(d.first_mode(bow, n=32) / exact - 1)


# --- conservation, integrators, convergence ----------------------------------------------------

def test_energy_balance_closes_and_is_conserved(kl_motion):
    shot = kl_motion.shot
    assert set(shot.energy_balance) == set(ENERGY_KEYS)
    assert all(v >= -1e-9 * shot.stored_energy for v in shot.energy_balance.values())
    total = sum(shot.energy_balance.values())
    assert abs(total / shot.stored_energy - 1) < 1e-3
    assert abs(kl_motion.energy_error) < 1e-3
    # along the whole shot, not only at exit
    E = sum(kl_motion.energy[k] for k in ENERGY_KEYS)
    assert np.max(np.abs(E / shot.stored_energy - 1)) < 1e-3
    assert shot.energy_balance["arrow"] == pytest.approx(shot.arrow_energy, rel=1e-12)


@pytest.mark.parametrize("bow", [
    KL.replace(string=dict(EA=9000 * u.LBF)),
    KL.replace(limb=dict(set=-2 * u.IN)),
    KL.replace(string=dict(mass=0.0, centre_mass=30 * u.GR), limb=dict(tip_mass=40 * u.GR)),
])
def test_lossless_variants_conserve_energy(bow):
    m = simulate(bow, record=False)
    assert abs(m.energy_error) < 1e-3
    assert m.shot.energy_balance["dissipated"] == 0.0


def test_verlet_and_rk4_agree():
    v = shoot(KL).arrow_speed
    m4 = simulate(KL, method="rk4", record=False)
    assert abs(m4.energy_error) < 1e-5
    assert v == pytest.approx(m4.shot.arrow_speed, rel=3e-4)


def test_batch_equals_single():
    """A shot's result does not depend on the other shots of its batch (options mixed)."""
    bows = [KL, KL.replace(material=dict(hysteresis=0.08, damping=0.03),
                           string=dict(EA=12000 * u.LBF, centre_mass=15 * u.GR),
                           limb=dict(set=1 * u.IN, tip_mass=20 * u.GR)),
            KL.replace(string=dict(EA=9000 * u.LBF)), KL.replace(material=dict(hysteresis=0.1)),
            KL.replace(material=dict(damping=0.05)), KL]
    masses = [None] * 5 + [500 * u.GR]
    for b, m, s in zip(bows, masses, shoot_many(bows, masses)):
        assert s.arrow_speed == pytest.approx(shoot(b, m).arrow_speed, rel=1e-11)


def test_massless_limb_gives_everything_to_the_arrow():
    """Closed-form limit: with massless limbs and string all stored energy goes to the arrow."""
    light = KL.replace(material=dict(density=KL.material.density * 1e-3),
                       string=dict(mass=0.0))
    assert shoot(light, n=8).efficiency > 0.99


def test_hickman_one_third_of_the_string_moves_with_the_arrow():
    """Hickman: a heavier string slows the arrow about as much as a third of the extra mass on
    the arrow."""
    dm = 90 * u.GR
    v_string = shoot(KL.replace(string=dict(mass=KL.string.mass + dm))).arrow_speed
    v_arrow = shoot(KL, KL.arrow.mass + dm / 3).arrow_speed
    v0 = shoot(KL).arrow_speed
    assert (v0 - v_string) == pytest.approx(v0 - v_arrow, rel=0.25)


def test_efficiency_rises_with_arrow_mass():
    sw = study.arrow_sweep(KL)
    assert np.all(np.diff(sw["efficiency"]) > 0)
    assert np.all(np.diff(sw["speed_fps"]) < 0)


# --- physics options ---------------------------------------------------------------------------

def test_hysteresis():
    base = shoot(KL)
    for H in (0.05, 0.10):
        bow = KL.replace(material=dict(hysteresis=H))
        curve = draw_curve(bow)
        # E describes the loading curve: the draw curve does not change
        assert curve.draw_weight == pytest.approx(draw_curve(KL).draw_weight, rel=1e-12)
        down = letdown_curve(curve)
        assert np.all(down <= curve.force + 1e-12)
        loss = 1 - np.trapezoid(down, curve.draw) / np.trapezoid(curve.force, curve.draw)
        assert loss == pytest.approx(H, abs=1e-12)
        m = simulate(bow)
        assert m.shot.arrow_speed < base.arrow_speed
        assert abs(m.energy_error) < 1e-3
        assert 0.9 * H < m.shot.energy_balance["dissipated"] / m.shot.stored_energy < 1.1 * H
    # rate independent: RK4 and Verlet agree
    bow = KL.replace(material=dict(hysteresis=0.1))
    assert shoot(bow).arrow_speed == pytest.approx(shoot(bow, method="rk4").arrow_speed,
                                                     rel=3e-4)
    assert d.hysteresis_factor(0.1) == pytest.approx(0.1 / 1.9)


def test_letdown_elastic_string_and_cli():
    bow = KL.replace(material=dict(hysteresis=0.1), string=dict(EA=9000 * u.LBF))
    curve = draw_curve(bow, points=9)
    down = letdown_curve(curve)
    assert np.all(down >= 0) and np.all(down <= curve.force + 1e-9)
    loss = 1 - np.trapezoid(down, curve.draw) / np.trapezoid(curve.force, curve.draw)
    assert 0.09 < loss < 0.11
    assert np.array_equal(letdown_curve(draw_curve(KL, points=5)), draw_curve(KL, points=5).force)


def test_damping():
    bow = KL.replace(material=dict(damping=0.05))
    m = simulate(bow)
    assert m.shot.arrow_speed < shoot(KL).arrow_speed
    assert m.shot.energy_balance["dissipated"] > 0.02 * m.shot.stored_energy
    assert abs(m.energy_error) < 1e-3
    assert draw_curve(bow).draw_weight == draw_curve(KL).draw_weight
    # the first mode of the unbraced limb has the damping ratio the file says
    from scipy.linalg import eig
    from bowlib.statics import discretise
    n = 16
    chain = discretise(bow, n)
    K = d._hessian(chain.k)
    M = d._limb_mass_matrix(chain.theta0(), chain.h, d._mass_outboard(chain.node_mass[1:]))
    C = 2 * 0.05 / d.first_mode(bow, n) * K
    Z, I = np.zeros((n, n)), np.eye(n)
    lam = eig(np.block([[Z, I], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))[0]
    first = lam[np.argmin(np.abs(lam))]
    assert -first.real / abs(first) == pytest.approx(0.05, rel=1e-6)
    with pytest.raises(ValueError, match="rk4"):
        shoot(bow, method="rk4")


def test_string_elasticity_lowers_efficiency():
    effs = [shoot(KL.replace(string=dict(EA=EA))).efficiency
            for EA in (math.inf, 20000 * u.LBF, 10000 * u.LBF, 5000 * u.LBF)]
    assert np.all(np.diff(effs) < 0)


def test_string_and_centre_and_tip_masses_lower_speed():
    v0 = shoot(KL).arrow_speed
    assert shoot(KL.replace(string=dict(mass=200 * u.GR))).arrow_speed < v0
    assert shoot(KL.replace(string=dict(mass=0.0))).arrow_speed > v0
    v_centre = shoot(KL.replace(string=dict(centre_mass=30 * u.GR))).arrow_speed
    v_tip = shoot(KL.replace(limb=dict(tip_mass=30 * u.GR))).arrow_speed
    assert v_centre < v_tip < v0


def test_set_and_reflex():
    base = draw_curve(KL)
    follow = draw_curve(KL.replace(limb=dict(set=2 * u.IN)))
    reflex = draw_curve(KL.replace(limb=dict(set=-2 * u.IN)))
    assert follow.draw_weight < base.draw_weight < reflex.draw_weight
    assert follow.stored_energy < base.stored_energy < reflex.stored_energy
    v = [shoot(KL.replace(limb=dict(set=s * u.IN))).arrow_speed for s in (2, 0, -2)]
    assert v[0] < v[1] < v[2]


# --- bad input ---------------------------------------------------------------------------------

def test_too_light_arrow_is_refused():
    with pytest.raises(d.DynamicsError, match=r"\[arrow\] mass_gr.*too light.*slack"):
        shoot(KL, 60 * u.GR)
    assert shoot(KL, 80 * u.GR).arrow_speed / u.FPS == pytest.approx(252.3, abs=0.05)
    with pytest.raises(d.DynamicsError, match="too light"):
        shoot(KL.replace(string=dict(EA=9000 * u.LBF)), 20 * u.GR)


def test_snap_through_is_refused():
    bow = KL.replace(limb=dict(set=-10 * u.IN), brace=1.5 * u.IN)
    with pytest.raises(d.DynamicsError, match=r"\[limb\] set_in.*snaps through"):
        shoot(bow)


def test_bad_parameters():
    for kw in ({"n": 1}, {"n": 2.5}, {"cfl": 2.5}, {"cfl": 0}, {"dt": -1.0},
               {"method": "euler"}):
        with pytest.raises(ValueError):
            shoot(KL, **kw)
    with pytest.raises(BowFileError, match="mass_gr"):
        shoot(KL, -1.0)
    with pytest.raises(ValueError, match="stability limit"):
        shoot(KL, dt=1e-3)          # far beyond the stability limit: a message, not a NaN


def test_shoot_many_returns_errors():
    out = shoot_many(KL, [40 * u.GR, 400 * u.GR], errors="return", record=False)
    assert isinstance(out[0], d.DynamicsError)
    assert math.isfinite(out[1].arrow_speed)
    with pytest.raises(d.DynamicsError):
        shoot_many(KL, [40 * u.GR])
    with pytest.raises(ValueError):
        shoot_many([KL, KL], [1.0])


# --- sweep and CLI -----------------------------------------------------------------------------

def test_sweep_with_any_executor():
    designs = [KL, KL.replace(brace=7 * u.IN)]
    arrows = [40 * u.GR, 385 * u.GR, 500 * u.GR]
    err = io.StringIO()
    with ThreadPoolExecutor(2) as ex, redirect_stderr(err):
        r = sweep(designs, arrows, executor=ex, chunk=2, **STRAIGHT)
    assert set(r.errors) == {(0, 0), (1, 0)}
    assert np.isnan(r.arrow_speed[0, 0])
    assert r.arrow_speed[0, 1] == pytest.approx(shoot(KL).arrow_speed, rel=1e-12)
    assert r.arrow_speed[1, 2] == pytest.approx(
        shoot(designs[1], 500 * u.GR).arrow_speed, rel=1e-12)
    assert "6/6 shots" in err.getvalue()
    assert r.stored_energy[1] == pytest.approx(shoot(designs[1]).stored_energy, rel=1e-12)
    assert r.draw_weight.shape == (2,)
    with pytest.raises(ValueError):
        sweep(designs, [], progress=False)


def test_sweep_default_process_pool():
    r = sweep([KL], [385 * u.GR, 450 * u.GR], progress=False, **STRAIGHT)
    assert not r.errors
    assert r.efficiency.shape == (1, 2)
    assert r.arrow_speed[0, 0] == pytest.approx(shoot(KL).arrow_speed, rel=1e-12)


def _cli(args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def test_cli_shoot():
    code, out, _ = _cli(["shoot", "kl", "--string", "straight", "--json"])
    assert code == 0
    data = json.loads(out)
    assert data["model"] == "detailed"
    assert set(data["energy_balance"]) == set(ENERGY_KEYS)
    assert data["arrow_speed_fps"] == pytest.approx(178.53, abs=0.01)
    code, out, _ = _cli(["shoot", "kl", "--string", "straight", "--arrow-gr", "300,400,500"])
    assert code == 0 and "K =" in out and "176.17" in out
    code, _, err = _cli(["shoot", "kl", "--string", "straight", "--arrow-gr", "30"])
    assert code == 2 and "[arrow] mass_gr" in err and "Traceback" not in err


# --- the chapter's numbers ---------------------------------------------------------------------

def test_chapter_shot(kl_motion):
    s = kl_motion.shot
    assert round(s.draw_weight / u.LBF, 2) == 35.50
    assert round(s.stored_energy / u.FTLB, 2) == 34.01
    assert round(s.arrow_speed / u.FPS, 2) == 178.53
    assert round(s.efficiency, 3) == 0.801
    assert round(s.virtual_mass / u.GR) == 96
    assert round(1e3 * s.exit_time, 2) == 18.54
    assert round(s.arrow_position[-1] / u.IN, 2) == 5.24
    assert round(draw_curve(KL, n=16).tension[-1] / u.LBF, 1) == 42.5
    assert round(kl_motion.tension[0] / u.LBF, 1) == 39.4
    assert round(kl_motion.tension[-1] / u.LBF, 1) == 144.2
    fr = {k: round(v / s.stored_energy, 3) for k, v in s.energy_balance.items()}
    assert fr == {"arrow": 0.801, "string_kinetic": 0.080, "limb_kinetic": 0.077,
                  "potential": 0.042, "dissipated": 0.0}
    assert f"{abs(kl_motion.energy_error):.0e}" == "3e-04"


def test_chapter_kooi_rows():
    rows = study.kooi_rows(KL)
    r16, rinf = rows["detailed, n = 16"], rows["detailed, n → ∞"]
    assert [round(r16[k], 2) for k in ("draw_weight_lbf", "stored_energy_ftlb",
                                       "arrow_speed_fps")] == [35.50, 34.01, 178.53]
    assert [round(rinf[k], 2) for k in ("draw_weight_lbf", "stored_energy_ftlb",
                                        "arrow_speed_fps")] == [35.56, 34.07, 178.79]
    assert round(r16["efficiency"], 3) == 0.801 and round(rinf["efficiency"], 3) == 0.802
    # the chapter's table: Kooi's column labelled as his, the difference of n → ∞ from it
    tab = study.kooi_table(rows)
    assert list(tab.columns) == ["Kooi 1983", "bowlib detailed, n = 16", "bowlib detailed, n → ∞",
                                 "bowlib n → ∞ vs Kooi [%]"]
    assert list(tab.index) == ["draw weight [lbf]", "stored energy [ft-lb]",
                               "arrow speed [ft/s]", "efficiency [-]"]
    assert list(tab["Kooi 1983"]) == [35.08, 33.31, 172.65, 0.765]
    assert list(tab["bowlib detailed, n → ∞"]) == [35.56, 34.07, 178.79, 0.802]
    assert list(tab["bowlib n → ∞ vs Kooi [%]"].round(1)) == [1.4, 2.3, 3.6, 4.8]


def test_chapter_reconciliation():
    rec = study.reconcile_kooi(KL)
    got = {k: tuple(round(x, r) for x, r in zip(v, (3, 2, 2))) for k, v in rec.cases.items()}
    assert got == {
        "preset: 105 gr string, inextensible": (0.801, 178.53, 34.01),
        "massless string": (0.853, 184.25, 34.01),
        "string lumped: half its mass at the centre": (0.775, 175.65, 34.01),
        "brace 7 in": (0.794, 175.41, 33.14),
        "no rigid handle (same length)": (0.764, 149.59, 25.04),
        "string 183 gr, inextensible": (0.765, 174.47, 34.01),
        "105 gr string, EA = 10169 lbf": (0.765, 174.23, 33.92),
        "arrow 336 gr": (0.765, 186.74, 34.01),
    }
    assert round(rec.string_EA_lbf) == 10169
    tab = study.reconcile_table(rec)
    assert list(tab.columns) == ["efficiency [-]", "arrow speed [ft/s]", "stored energy [ft-lb]"]
    assert {k: tuple(v) for k, v in tab.iloc[:-1].iterrows()} == got
    assert tab.index[-1] == "Kooi 1983" and tuple(tab.iloc[-1]) == (0.765, 172.65, 33.31)
    assert round(100 * rec.brace_stretch, 2) == 0.60


def test_chapter_convergence():
    cn = study.convergence_n(KL)
    assert round(cn.reference_fps, 3) == 178.806
    assert list(np.round(cn.speed_fps, 3)) == [172.269, 177.391, 178.499, 178.724]
    assert list(np.round(100 * cn.error, 3)) == [-3.656, -0.791, -0.172, -0.046]
    assert list(np.round(cn.order, 2)) == [2.21, 2.20, 1.90]
    assert np.all(np.abs(cn.energy_error) < 1e-5)
    ct = study.convergence_dt(KL)
    assert round(ct.reference_fps, 4) == 178.4992
    assert list(np.round(ct.speed_fps, 4)) == [178.5312, 178.5073, 178.5012, 178.4997]
    assert list(np.round(100 * ct.error, 4)) == [0.0179, 0.0045, 0.0011, 0.0003]
    assert list(np.round(ct.order, 2)) == [1.99, 2.06, 2.04]
    assert [f"{e:.1e}" for e in ct.energy_error] == ["2.9e-04", "7.2e-05", "1.8e-05", "4.5e-06"]
    tn, tt = study.convergence_table(cn, "n"), study.convergence_table(ct, "dt")
    assert list(tn.index) == [4, 8, 16, 32] and tn.index.name == "bars per limb n"
    assert list(tn["arrow speed [ft/s]"]) == [172.269, 177.391, 178.499, 178.724]
    assert list(tn["error [%]"]) == [-3.656, -0.791, -0.172, -0.046]
    assert list(tn["observed order"]) == ["", "2.21", "2.20", "1.90"]
    assert list(tt.index) == [1.6, 0.8, 0.4, 0.2]
    assert list(tt["error [%]"]) == [0.0179, 0.0045, 0.0011, 0.0003]
    assert list(tt["energy error [-]"]) == ["2.9e-04", "7.2e-05", "1.8e-05", "4.5e-06"]


def test_chapter_independent_mass_spring():
    free = KL.replace(string=dict(mass=0.0))
    ms_free = mass_spring.mass_spring_shot(free, n=16, string_segments=1)
    v_free = shoot(free, n=16).arrow_speed
    assert round(ms_free.arrow_speed / u.FPS, 2) == 184.18
    assert round(v_free / u.FPS, 2) == 184.25
    assert round(100 * (ms_free.arrow_speed / v_free - 1), 2) == -0.04
    assert abs(ms_free.energy_error) < 1e-5
    ms_12 = mass_spring.mass_spring_shot(KL, n=16, string_segments=12)
    assert round(ms_12.arrow_speed / u.FPS, 2) == 179.60
    assert round(100 * (ms_12.arrow_speed / shoot(KL).arrow_speed - 1), 2) == 0.60


def test_chapter_options():
    opts = study.option_effects(KL)
    cols = ("draw_weight_lbf", "stored_energy_ftlb", "arrow_speed_fps", "efficiency",
            "loop_loss", "dissipated")
    digits = (2, 2, 2, 3, 3, 3)
    got = {k: tuple(round(float(r[c]), g) for c, g in zip(cols, digits)) for k, r in opts.items()}
    assert got == {
        "KL (no options)": (35.50, 34.01, 178.53, 0.801, 0.0, 0.0),
        "hysteresis H = 0.05": (35.50, 34.01, 174.04, 0.761, 0.050, 0.049),
        "hysteresis H = 0.10": (35.50, 34.01, 169.43, 0.721, 0.100, 0.099),
        "damping ζ = 0.05": (35.50, 34.01, 174.76, 0.767, 0.0, 0.063),
        "string EA = 10000 lbf": (35.56, 33.91, 174.16, 0.764, 0.0, 0.0),
        "string 200 gr": (35.50, 34.01, 173.63, 0.758, 0.0, 0.0),
        "string follow 2 in": (30.48, 27.30, 163.10, 0.833, 0.0, 0.0),
        "reflex 2 in": (40.51, 40.69, 191.37, 0.769, 0.0, 0.0),
        "tip masses 50 gr": (35.50, 34.01, 178.14, 0.797, 0.0, 0.0),
        "centre mass 30 gr": (35.50, 34.01, 173.88, 0.760, 0.0, 0.0),
    }
    tab = study.option_table(opts)
    assert list(tab.columns) == ["draw weight [lbf]", "stored energy [ft-lb]",
                                 "arrow speed [ft/s]", "efficiency [-]", "loop loss [-]",
                                 "dissipated [-]"]
    assert {k: tuple(v) for k, v in tab.iterrows()} == got
    hb = KL.replace(material=dict(hysteresis=0.10))
    curve = draw_curve(hb)
    down = letdown_curve(curve)
    assert round(1 - np.trapezoid(down, curve.draw) / np.trapezoid(curve.force, curve.draw),
                 3) == 0.100


def test_chapter_arrow_sweep():
    sw = study.arrow_sweep(KL)
    assert list(np.round(sw["speed_fps"], 2)) == [226.90, 214.48, 193.39, 176.17, 162.31,
                                                  141.25, 119.46, 85.74]
    assert list(np.round(sw["efficiency"], 3)) == [0.504, 0.601, 0.732, 0.810, 0.860, 0.912,
                                                   0.932, 0.960]
    assert list(np.round(sw["virtual_mass_gr"])) == [148, 133, 110, 94, 82, 68, 73, 84]
    tab = study.arrow_sweep_table(sw)
    assert list(tab.index) == [150, 200, 300, 400, 500, 700, 1000, 2000]
    assert list(tab["arrow speed [ft/s]"]) == list(np.round(sw["speed_fps"], 2))
    assert list(tab["virtual mass K [gr]"]) == [148, 133, 110, 94, 82, 68, 73, 84]


def test_plots_return_axes(kl_motion):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for f in (lambda: d.plot_model(KL, n=8), lambda: d.plot_shapes(kl_motion, count=4),
              lambda: d.plot_energy(kl_motion)):
        ax = f()
        assert ax is not None and ax.has_data()
        plt.close(ax.figure)
    m = kl_motion
    assert m.limb(0).shape == (17, 2) and m.string(-1).shape == (2, 2)
    assert m.sample(m.time[-1]) == len(m.time) - 1


def test_cli_static_letdown(tmp_path):
    path = tmp_path / "klh.toml"
    bowlib.dump(KL.replace(material=dict(hysteresis=0.1)), path)
    code, out, _ = _cli(["static", str(path), "--curve", "--points", "5", "--json"])
    assert code == 0
    data = json.loads(out)
    assert np.allclose(data["letdown_force_lbf"], 0.9 * np.array(data["force_lbf"]), atol=1e-5)
