"""The lever-model core shared by Hickman's, Marlow's and the simple model."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.models import hickman, lumped, simple
from bowlib.models.lumped import LumpedLimb, ModelError


@pytest.fixture(scope="module")
def bow():
    return bowlib.preset("kl")


@pytest.fixture(scope="module")
def setups(bow):
    """Every branch of the core: lever or two joints, inextensible or elastic string."""
    hp = hickman.parameters(bow)
    sp = simple.match(bow)
    ea = 2e4 * u.LBF
    return {
        "lever, inextensible": (lumped.build(hp.limb, bow.brace, bow.draw), "lumped"),
        "lever, elastic": (lumped.build(hp.limb, bow.brace, bow.draw, ea), "lumped"),
        "lever, elastic, linear string": (lumped.build(hp.limb, bow.brace, bow.draw, ea), "linear"),
        "two joints, inextensible": (lumped.build(sp.limb, bow.brace, bow.draw), "lumped"),
        "two joints, elastic": (lumped.build(sp.limb, bow.brace, bow.draw, ea), "lumped"),
    }


@pytest.mark.parametrize("name", ["lever, inextensible", "lever, elastic",
                                  "lever, elastic, linear string", "two joints, inextensible",
                                  "two joints, elastic"])
def test_energy_conservation_and_tolerance(bow, setups, name):
    lb, inertia = setups[name]
    s = lumped.simulate(lb, bow.arrow.mass, bow.string.mass, string_inertia=inertia)
    eh = s.energy_history
    assert np.max(np.abs(eh["total"] - s.stored_energy)) / s.stored_energy < 1e-6
    assert sum(s.energy_balance.values()) == pytest.approx(s.stored_energy, rel=1e-6)
    # results unchanged to (far better than) four digits with tighter tolerances
    t = lumped.simulate(lb, bow.arrow.mass, bow.string.mass, string_inertia=inertia,
                        rtol=1e-12, samples=3)
    assert t.arrow_speed == pytest.approx(s.arrow_speed, rel=1e-5)
    assert t.exit_time == pytest.approx(s.exit_time, rel=1e-5)
    assert t.efficiency == pytest.approx(s.efficiency, rel=1e-5)
    # exit by the event: the string's force on the arrow has fallen to zero
    assert abs(s.arrow_force[-1]) < 1e-6 * lb.draw_weight
    assert s.efficiency < 1.0
    assert s.arrow_velocity[-1] < 0 and s.arrow_speed > 0
    # the potential energy at release is the stored energy: started from static equilibrium
    assert eh["potential"][0] == pytest.approx(s.stored_energy, rel=1e-12)
    assert eh["arrow"][0] == 0.0


@pytest.mark.parametrize("name", ["lever, inextensible", "lever, elastic",
                                  "two joints, inextensible", "two joints, elastic"])
def test_static_curve_energy_is_the_area(setups, name):
    lb, _ = setups[name]
    c = lumped.force_draw(lb, points=801)
    assert np.trapezoid(c.force, c.draw) == pytest.approx(lb.stored_energy, rel=2e-6)
    assert c.force[0] == pytest.approx(0.0, abs=1e-6 * lb.draw_weight)
    assert c.force[-1] == pytest.approx(lb.draw_weight, rel=1e-9)
    # draw force = 2 T sin(phi) at every static state
    sinphi = (c.draw - c.tip[:, 0]) / np.hypot(c.draw - c.tip[:, 0], c.tip[:, 1])
    assert np.allclose(c.force, 2 * c.tension * sinphi, rtol=1e-8, atol=1e-9)


def test_elastic_string_rest_length(setups):
    lb, _ = setups["two joints, elastic"]
    assert lb.l0 == pytest.approx(lb.l / (1 + lb.brace_tension / lb.EA), rel=1e-14)
    lb0, _ = setups["two joints, inextensible"]
    assert lb.brace_tension == pytest.approx(lb0.brace_tension, rel=1e-12)   # same geometry


def test_bad_core_input(bow, setups):
    lb, _ = setups["two joints, inextensible"]
    with pytest.raises(ModelError, match="arrow_mass"):
        lumped.simulate(lb, -1.0, bow.string.mass)
    with pytest.raises(ModelError, match=r"\[string\] mass_gr"):
        lumped.simulate(lb, bow.arrow.mass, -1.0)
    with pytest.raises(ModelError, match="rtol"):
        lumped.simulate(lb, bow.arrow.mass, bow.string.mass, rtol=0.5)
    with pytest.raises(ModelError, match="K1"):
        lumped.build(LumpedLimb(0.1, 0.1, 0.5, 0.1, -1.0, 1.0, 0.03), bow.brace, bow.draw)
    with pytest.raises(ModelError, match="L32"):
        lumped.build(LumpedLimb(0.1, 0.1, 0.5, -0.1, 1.0, 1.0, 0.03), bow.brace, bow.draw)
    with pytest.raises(ModelError, match=r"\[bow\] brace_in"):
        lumped.build(LumpedLimb(0.1, 0.1, 0.1, 0.0, 100.0, 0.0, 0.03), 0.2, 0.7)
    with pytest.raises(ModelError, match=r"\[string\] EA_lbf"):
        lumped.build(lb.limb, bow.brace, bow.draw, EA=-3.0)


@pytest.mark.parametrize("model", ["simple", "hickman", "marlow"])
def test_cli_json_keys(model):
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", model,
                          "--json"], capture_output=True, text=True, check=True).stdout
    row = json.loads(out)
    for key in ("draw_weight_lbf", "stored_energy_ftlb", "arrow_speed_fps", "efficiency",
                "arrow_mass_gr", "energy_balance"):
        assert key in row
    assert all(math.isfinite(v) for v in row["energy_balance"].values())
    assert sum(row["energy_balance"].values()) == pytest.approx(1.0, abs=1e-6)


def test_cli_sweep_and_gpp():
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "hickman",
                          "--gpp", "10", "--json"], capture_output=True, text=True,
                         check=True).stdout
    row = json.loads(out)
    assert row["arrow_mass_gr"] == pytest.approx(355.5, abs=0.05)
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "simple",
                          "--arrow-gr", "300,400,500", "--json"], capture_output=True, text=True,
                         check=True).stdout
    data = json.loads(out)
    speeds = [s["arrow_speed_fps"] for s in data["shots"]]
    assert speeds[0] > speeds[1] > speeds[2]


def test_benchmark_functions_run(bow):
    from bowlib import bench
    assert bench.bench_simple_shot(bow, repeat=1, number=1) > 0
    assert bench.bench_match(bow, repeat=1) > 0


@pytest.mark.parametrize("name", ["lever, inextensible", "lever, elastic, linear string",
                                  "two joints, inextensible", "two joints, elastic"])
def test_lean_dop853_equals_scipy(bow, setups, name):
    """bowlib's lean DOP853 takes the same steps as scipy's solve_ivp(method="DOP853")."""
    lb, inertia = setups[name]
    a = lumped.simulate(lb, bow.arrow.mass, bow.string.mass, string_inertia=inertia,
                        solver="scipy", samples=11)
    b = lumped.simulate(lb, bow.arrow.mass, bow.string.mass, string_inertia=inertia, samples=11)
    assert b.exit_state["steps"] == a.exit_state["steps"]
    assert b.arrow_speed == pytest.approx(a.arrow_speed, rel=1e-12)
    assert b.exit_time == pytest.approx(a.exit_time, rel=1e-12)
    assert np.allclose(b.arrow_position, a.arrow_position, rtol=1e-11, atol=1e-14)
    with pytest.raises(ModelError, match="solver"):
        lumped.simulate(lb, bow.arrow.mass, bow.string.mass, solver="euler")


def test_lean_dop853_harmonic_oscillator():
    from bowlib.models import _dop853
    w = 2 * math.pi * 20.0
    sol = _dop853.integrate(lambda t, y: [y[1], -w * w * y[0]], 0.0, [1.0, 0.0], 1.0, 1e-10,
                            [1e-13, 1e-11], 1e-3, event=lambda t, y: y[0], direction=-1.0)
    assert sol.t_event == pytest.approx(math.pi / 2 / w, rel=1e-10)
    for t in np.linspace(0, sol.t_event, 7):
        assert sol.at(float(t))[0] == pytest.approx(math.cos(w * t), abs=1e-9)
