"""Two physics checks of the detailed model the diagnosis depends on (a heavier string; Kelvin–
Voigt damping and a light arrow), the independent mass-spring solver they use, and every number
the chapter "The detailed model" prints for them."""


import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.models import detailed as d
from bowlib.check import mass_spring
from bowlib.paper import detailed_model as study

KL = bowlib.preset("kl")


@pytest.fixture(scope="module")
def sm():
    return study.string_mass_check(KL)


@pytest.fixture(scope="module")
def fl():
    return study.string_mass_flexible(KL)


@pytest.fixture(scope="module")
def dc():
    return study.damping_check(KL)


# --- the mass-spring solver ----------------------------------------------------------------------

def test_mass_spring_batch_equals_single():
    free = KL.replace(string=dict(mass=0.0))
    masses = [300 * u.GR, 500 * u.GR]
    batch = mass_spring.mass_spring_many([free, free], masses, string_segments=1)
    for m, r in zip(masses, batch):
        one = mass_spring.mass_spring_shot(free, string_segments=1, arrow_mass=m)
        assert r.arrow_speed == pytest.approx(one.arrow_speed, rel=1e-12)
        assert abs(r.energy_error) < 1e-6
        assert set(r.energy) == {"arrow", "string_kinetic", "limb_kinetic", "potential",
                                 "dissipated"}
        assert r.energy["dissipated"] == 0.0
    # the arrow's share is its kinetic energy
    r = batch[0]
    assert r.energy["arrow"] == pytest.approx(0.5 * masses[0] * r.arrow_speed ** 2, rel=1e-3)


def test_mass_spring_energy_partition_near_detailed():
    """Massless string: where the energy is at exit agrees with the detailed model."""
    free = KL.replace(string=dict(mass=0.0))
    r = mass_spring.mass_spring_shot(free, string_segments=1)
    s = d.shoot(free)
    for key in ("arrow", "limb_kinetic", "potential"):
        assert r.energy[key] / s.stored_energy == pytest.approx(
            s.energy_balance[key] / s.stored_energy, abs=5e-3)


def test_limb_frequencies_first_is_first_mode():
    w = mass_spring.limb_frequencies(KL)
    assert w[0] == pytest.approx(d.first_mode(KL), rel=1e-10)
    assert np.all(np.diff(w) > 0)


def test_mass_spring_bad_input():
    with pytest.raises(ValueError, match="damping"):
        mass_spring.mass_spring_shot(KL.replace(material=dict(damping=0.05)), damping="coulomb")
    with pytest.raises(ValueError, match="hysteresis"):
        mass_spring.mass_spring_shot(KL.replace(material=dict(hysteresis=0.05)))
    with pytest.raises(ValueError):
        mass_spring.mass_spring_many([KL, KL], [1.0])


# --- 2a: a heavier string ----------------------------------------------------------------------

def test_heavier_string_is_hickmans_third_on_the_same_model(sm):
    """The deficit of 100 gr more string is that of 33 gr more arrow in the same model (within
    0.6 points), not that of a constant virtual mass, and it does not grow for light arrows."""
    assert np.all(np.abs(sm.string_change - sm.third_on_arrow) < 0.006)
    assert np.all(np.abs(sm.string_change) < 0.032)
    assert abs(sm.string_change[0]) < abs(sm.constant_K[0]) - 0.02
    # light arrows: the efficiency rises steeply with mass (the virtual mass is not constant)
    gain = sm.efficiency_third - sm.efficiency
    assert np.all(np.diff(gain) < 0)
    # the string's energy at exit is about a third of the string against the arrow, a little
    # more (the tips still move)
    assert np.all(sm.string_share > sm.tips_at_rest_share)
    assert np.all(sm.string_share < 1.2 * sm.tips_at_rest_share)


def test_chapter_string_mass(sm):
    assert round(sm.virtual_mass_gr) == 96
    assert list(np.round(sm.arrow_gr)) == [178, 213, 284, 355, 426, 532]
    assert list(np.round(sm.speed_fps, 2)) == [219.75, 211.53, 196.51, 183.46, 172.25, 158.41]
    assert list(np.round(100 * sm.string_change, 2)) == [-2.98, -3.08, -3.11, -2.96, -2.73, -2.44]
    assert list(np.round(100 * sm.third_on_arrow, 2)) == [-3.52, -3.44, -3.25, -2.98, -2.72,
                                                          -2.38]
    assert list(np.round(100 * sm.constant_K, 2)) == [-5.59, -5.00, -4.12, -3.51, -3.05, -2.55]
    assert list(np.round(sm.efficiency, 3)) == [0.559, 0.622, 0.716, 0.780, 0.825, 0.872]
    assert list(np.round(sm.efficiency_third, 3)) == [0.619, 0.671, 0.749, 0.803, 0.842, 0.883]
    assert list(np.round(sm.string_share, 3)) == [0.231, 0.190, 0.139, 0.110, 0.090, 0.071]
    assert list(np.round(sm.tips_at_rest_share, 3)) == [0.197, 0.164, 0.123, 0.099, 0.082,
                                                        0.066]
    assert list(np.round(sm.limb_share, 3)) == [0.311, 0.260, 0.185, 0.135, 0.101, 0.066]
    speeds, energies = study.string_mass_tables(sm)
    assert list(speeds.index) == [178, 213, 284, 355, 426, 532]
    assert list(speeds.columns) == ["arrow speed [ft/s]", "+100 gr string [%]", "+33 gr arrow [%]",
                                    "+33 gr arrow, constant K [%]"]
    assert list(speeds["+100 gr string [%]"]) == [-2.98, -3.08, -3.11, -2.96, -2.73, -2.44]
    assert list(speeds["+33 gr arrow, constant K [%]"]) == [-5.59, -5.00, -4.12, -3.51, -3.05,
                                                            -2.55]
    assert list(energies["efficiency, +33 gr arrow [-]"]) == [0.619, 0.671, 0.749, 0.803,
                                                              0.842, 0.883]
    assert list(energies["left in the limbs [-]"]) == [0.311, 0.260, 0.185, 0.135, 0.101, 0.066]


def test_flexible_string(fl):
    """A freely flexing string scatters about the straight one by a few per cent; its mean
    deficit does not grow for light arrows."""
    assert np.max(np.abs(fl.difference)) < 0.05
    assert abs(fl.flexible_slope[0]) < abs(fl.flexible_slope[1])
    # with a light string the two agree (no string, no waves)
    assert np.all(np.abs(fl.difference[:, 0]) < 0.015)


def test_chapter_flexible_string(fl):
    assert round(fl.transit_ms, 1) == 3.4
    assert list(np.round(fl.arrow_gr)) == [178, 355, 532]
    assert np.round(fl.straight_fps, 2).tolist() == [[223.24, 219.75, 216.53, 213.20],
                                                     [186.28, 183.46, 180.72, 178.04],
                                                     [160.43, 158.41, 156.45, 154.54]]
    assert np.round(fl.flexible_fps, 2).tolist() == [[226.30, 214.25, 217.49, 220.91],
                                                     [185.69, 184.80, 177.31, 173.14],
                                                     [160.45, 157.80, 157.17, 152.45]]
    assert list(np.round(100 * fl.straight_slope, 2)) == [-3.06, -3.02, -2.49]
    assert list(np.round(100 * fl.flexible_slope, 2)) == [-1.15, -5.03, -3.15]
    assert round(100 * fl.difference.min(), 2) == -2.75
    assert round(100 * fl.difference.max(), 2) == 3.62
    tab = study.flexible_table(fl)
    assert list(tab.index) == [(178, "straight"), (178, "flexible"), (355, "straight"),
                               (355, "flexible"), (532, "straight"), (532, "flexible")]
    assert list(tab.columns) == ["55 gr string [ft/s]", "105 gr string [ft/s]",
                                 "155 gr string [ft/s]", "205 gr string [ft/s]",
                                 "per 100 gr [%]"]
    assert list(tab.loc[(355, "flexible")]) == [185.69, 184.80, 177.31, 173.14, -5.03]
    assert list(tab.loc[(178, "straight")]) == [223.24, 219.75, 216.53, 213.20, -3.06]


# --- 2b: damping and a light arrow -------------------------------------------------------------

def test_damping_gain_is_converged_and_independent(dc):
    """Kelvin–Voigt damping speeds up a light arrow: converged in bars and step, energy
    accounted for, reproduced by the independent solver; damping laws that do not grow with
    frequency slow every arrow."""
    for ch in dc.resolution.values():
        assert ch[0] > 0.008 and np.all(ch[1:] < -0.015)
    assert np.all(dc.dissipated > 0) and np.all(np.abs(dc.energy_error) < 1e-3)
    kv, ms = dc.independent["detailed, Kelvin–Voigt"], dc.independent["mass-spring, kelvin-voigt"]
    assert np.all(np.abs(kv - ms) < 5e-4)
    assert np.all(dc.independent["mass-spring, mass"] < 0)
    assert np.all(dc.independent["mass-spring, rayleigh"] < 0)
    assert dc.independent_energy_error < 1e-6
    # the light arrow gains what the limbs no longer keep, net of the dissipation
    gain = dc.arrow[1, 0] - dc.arrow[0, 0]
    assert gain > 0
    assert dc.limbs[0, 0] - dc.limbs[1, 0] > dc.dissipated[0]
    # Kelvin–Voigt: zeta proportional to the frequency
    w = mass_spring.limb_frequencies(KL)
    assert np.allclose(dc.mode_zeta, 0.05 * w[:4] / w[0])


def test_chapter_damping(dc):
    assert list(np.round(dc.mode_zeta, 2)) == [0.05, 0.23, 0.59, 1.11]
    assert list(np.round(dc.arrow_gr)) == [178, 355, 532]
    got = got_res = {k: list(np.round(100 * v, 2)) for k, v in dc.resolution.items()}
    assert got == {"n = 16, cfl = 1.6 (default)": [1.18, -1.97, -2.49],
                   "n = 16, cfl = 0.2": [1.27, -1.92, -2.46],
                   "n = 32, cfl = 1.6": [0.99, -1.96, -2.53],
                   "n → ∞ (Richardson, 16 and 32)": [0.92, -1.96, -2.54]}
    assert list(np.round(dc.dissipated, 3)) == [0.099, 0.067, 0.051]
    assert [f"{x:.0e}" for x in dc.energy_error] == ["-4e-04", "-2e-04", "-1e-04"]
    assert np.round(dc.arrow, 3).tolist() == [[0.559, 0.780, 0.872], [0.573, 0.750, 0.829]]
    assert np.round(dc.limbs, 3).tolist() == [[0.311, 0.135, 0.066], [0.201, 0.102, 0.061]]
    assert list(np.round(dc.independent_arrow_gr)) == [178, 532]
    got = {k: list(np.round(100 * v, 2)) for k, v in dc.independent.items()}
    assert got == {"detailed, Kelvin–Voigt": [2.91, -2.32],
                   "mass-spring, kelvin-voigt": [2.92, -2.30],
                   "mass-spring, mass": [-2.20, -1.98],
                   "mass-spring, rayleigh": [-0.81, -2.04]}
    assert f"{dc.independent_energy_error:.0e}" == "2e-07"
    change, energy, indep = study.damping_tables(dc)
    assert list(change.columns) == ["178 gr", "355 gr", "532 gr"]
    assert {k: list(v) for k, v in change.iterrows()} == got_res
    assert list(energy.loc["arrow, damping"]) == [0.573, 0.750, 0.829]
    assert list(energy.loc["left in the limbs, no damping"]) == [0.311, 0.135, 0.066]
    assert list(energy.loc["dissipated"]) == [0.099, 0.067, 0.051]
    assert {k: list(v) for k, v in indep.iterrows()} == got


def test_plot_damping_force_returns_axes():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ax = study.plot_damping_force(KL)
    assert len(ax.get_lines()) == 2
    plt.close(ax.figure)
