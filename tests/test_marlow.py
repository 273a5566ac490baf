"""Marlow's model (chapter "Marlow's model")."""

import json
import subprocess
import sys

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.models import hickman, lumped, marlow
from bowlib.models.lumped import ModelError


@pytest.fixture(scope="module")
def bow():
    return bowlib.preset("kl")


@pytest.fixture(scope="module")
def hp(bow):
    return marlow.parameters(bow)


@pytest.fixture(scope="module")
def sweeps(bow):
    EA = np.geomspace(1500, 1e6, 41) * u.LBF
    return {k: marlow.stiffness_sweep(bow, EA, string_inertia=k) for k in lumped.STRING_INERTIA}


def test_inextensible_limit_is_hickman(bow, hp):
    s = marlow.shoot(bow, params=hp)             # the KL preset has no EA
    h = hickman.shoot(bow, params=hp)
    assert s.model == "marlow"
    assert s.arrow_speed == pytest.approx(h.arrow_speed, rel=1e-12)
    assert s.efficiency == pytest.approx(0.917, abs=5e-4)
    assert h.arrow_speed / u.FPS == pytest.approx(192.1, abs=0.05)


def test_sweep_ends(sweeps):
    lum, lin = sweeps["lumped"], sweeps["linear"]
    assert lum.efficiency[0] == pytest.approx(0.798, abs=5e-4)
    assert lum.efficiency[-1] == pytest.approx(0.909, abs=5e-4)
    assert lin.efficiency[0] == pytest.approx(0.779, abs=5e-4)
    assert lin.efficiency[-1] == pytest.approx(0.907, abs=5e-4)
    assert lum.inextensible_efficiency == pytest.approx(0.917, abs=5e-4)
    for sw in sweeps.values():
        assert np.all(sw.efficiency < 1.0)
        assert np.all(sw.efficiency < sw.inextensible_efficiency)
        total = sum(sw.fractions[k] for k in sw.fractions)
        assert np.allclose(total, 1.0, atol=1e-6)      # lossless: the parts add up


def test_marlows_example(bow, hp, sweeps):
    roots = {k: marlow.stiffness_for_efficiency(bow, 0.78, sw, string_inertia=k)
             for k, sw in sweeps.items()}
    assert np.array(roots["lumped"]) / u.LBF == pytest.approx([2112, 4003], abs=0.6)
    assert np.array(roots["linear"]) / u.LBF == pytest.approx([4457, 6536, 8702], abs=0.6)
    expect = {"lumped": (78.0, 13.5, 7.1, 1.4, 1.56, 1.07),
              "linear": (78.0, 10.2, 9.4, 2.4, 0.72, 0.49)}
    for k, (arrow, limbk, stringk, pot, sb, sf) in expect.items():
        ea = max(roots[k])
        s = marlow.shoot(bow, EA=ea, params=hp, string_inertia=k, samples=3)
        fr = {key: 100 * v / s.stored_energy for key, v in s.energy_balance.items()}
        assert fr["arrow"] == pytest.approx(arrow, abs=0.05)
        assert fr["limb_kinetic"] == pytest.approx(limbk, abs=0.05)
        assert fr["string_kinetic"] == pytest.approx(stringk, abs=0.05)
        assert fr["potential"] == pytest.approx(pot, abs=0.05)
        lb = marlow.build(bow, hp, EA=ea)
        assert 100 * lb.brace_tension / ea == pytest.approx(sb, abs=0.005)
        assert 100 * lb.full_tension / ea == pytest.approx(sf, abs=0.005)
    # with the linear string profile, Marlow's 78 / 11 / 9 / 2 within a percentage point each
    s = marlow.shoot(bow, EA=max(roots["linear"]), params=hp, string_inertia="linear")
    fr = {key: v / s.stored_energy for key, v in s.energy_balance.items()}
    for key, target in {"arrow": 0.78, "limb_kinetic": 0.11, "string_kinetic": 0.09,
                        "potential": 0.02}.items():
        assert abs(fr[key] - target) < 0.01
    # the lumped third: the string has m_s/3 / m_a of the arrow's energy
    s = marlow.shoot(bow, EA=max(roots["lumped"]), params=hp, samples=3)
    assert s.energy_balance["string_kinetic"] / s.energy_balance["arrow"] == pytest.approx(
        35 / 385, rel=1e-9)


def test_one_elastic_shot(bow, hp):
    ea = 8702.0 * u.LBF
    s = marlow.shoot(bow, EA=ea, params=hp, string_inertia="linear")
    assert s.arrow_speed / u.FPS == pytest.approx(176.9, abs=0.05)
    assert s.efficiency == pytest.approx(0.780, abs=5e-4)
    assert 1e3 * s.exit_time == pytest.approx(18.33, abs=0.005)
    assert s.arrow_position[-1] / u.IN == pytest.approx(5.09, abs=0.005)
    drift = np.max(np.abs(s.energy_history["total"] - s.stored_energy)) / s.stored_energy
    assert drift < 1e-6
    assert s.string_tension.max() / u.LBF == pytest.approx(112, abs=0.5)
    h = hickman.shoot(bow, params=hp)
    assert h.string_tension.max() / u.LBF == pytest.approx(390, abs=0.5)
    tight = marlow.shoot(bow, EA=ea, params=hp, string_inertia="linear", rtol=1e-12, samples=3)
    assert tight.arrow_speed == pytest.approx(s.arrow_speed, rel=1e-5)
    assert abs(s.arrow_force[-1]) < 1e-6 * s.draw_weight


def test_too_elastic_to_brace(bow, hp):
    with pytest.raises(ModelError, match=r"\[string\] EA_lbf: the string is too elastic to brace"):
        marlow.shoot(bow, EA=1000 * u.LBF, params=hp)
    with pytest.raises(ModelError, match="EA"):
        marlow.shoot(bow, EA=-5.0, params=hp)
    with pytest.raises(ModelError, match="string_inertia"):
        marlow.shoot(bow, EA=1e4 * u.LBF, params=hp, string_inertia="wobbly")


def test_cli_marlow():
    out = subprocess.run([sys.executable, "-m", "bowlib", "shoot", "kl", "--model", "marlow",
                          "--json"], capture_output=True, text=True, check=True).stdout
    row = json.loads(out)
    assert row["model"] == "marlow"
    assert row["efficiency"] == pytest.approx(0.9167, abs=5e-5)


def test_string_stiffness_from_the_bow_file(bow, hp):
    elastic = bow.replace(string=dict(EA=8702.0 * u.LBF))
    # the limb (Hickman's parameters) does not depend on the string
    assert marlow.parameters(elastic) == hp
    a = marlow.shoot(elastic)
    b = marlow.shoot(bow, EA=8702.0 * u.LBF, params=hp)
    assert a.arrow_speed == pytest.approx(b.arrow_speed, rel=1e-12)
    c = marlow.static_curve(bow, hp, EA=8702.0 * u.LBF)
    assert c.draw_weight == pytest.approx(a.draw_weight, rel=1e-9)
    assert c.stored_energy == pytest.approx(a.stored_energy, rel=1e-9)


def test_limb_is_hickmans(bow, hp):
    assert hp == hickman.parameters(bow)
    tab = hp.table()
    assert (round(tab["hinge_in"], 1), round(tab["lever_in"], 1), round(tab["K_inlbf_rad"]),
            round(tab["M_gr"])) == (8.0, 24.0, 1482, 367)


def test_chapter_tables(bow, sweeps):
    """The tables of the chapter "Marlow's model" (bowlib.paper.marlow): Marlow's numbers in
    their own column, bowlib's beside them."""
    from bowlib.paper import marlow as chapter
    st = chapter.sweep_table(sweeps)
    assert list(st.iloc[:, 0]) == [0.798, 0.779]
    assert list(st.iloc[:, 1]) == [0.909, 0.907]
    assert list(st["inextensible (Hickman)"]) == [0.917, 0.917]
    cases = chapter.marlow_cases(bow, sweeps)
    stiff = chapter.stiffness_table(cases)
    assert list(stiff["EA giving 78 % [lbf]"]) == ["2112, 4003", "4457, 6536, 8702"]
    assert list(stiff["EA chosen [lbf]"]) == [4003, 8702]
    assert list(stiff["stretch at brace [%]"]) == [1.56, 0.72]
    assert list(stiff["stretch at full draw [%]"]) == [1.07, 0.49]
    split = chapter.split_table(cases)
    assert list(split.columns) == ["Marlow 1981 [%]", "bowlib, lumped string [%]",
                                   "bowlib, linear string [%]"]
    assert list(split["Marlow 1981 [%]"]) == [78, 11, 9, 2]
    assert list(split["bowlib, lumped string [%]"]) == [78.0, 13.5, 7.1, 1.4]
    assert list(split["bowlib, linear string [%]"]) == [78.0, 10.2, 9.4, 2.4]
