"""The numbers the chapter "Finding the missing physics" prints, and the results file it reads
(recomputed in part here, so a stale file fails)."""

import json
from pathlib import Path

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.check import trial
from bowlib.bow import loads as bow_loads
from bowlib.diagnose import diagnose
from bowlib.recording import from_dict
from bowlib.statics import draw_curve

KL = bowlib.preset("kl")
RESULTS = Path(__file__).resolve().parent.parent / "book" / "data" / "blind_trial.json"


def paper_recording(speed_fps):
    draws = np.arange(7.0, 28.01, 1.0)
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], draws * u.IN)))
    arrow_gr = 10 * curve.force[-1] / u.LBF
    return from_dict({
        "force_draw": {"draw_in": list(draws), "force_lbf": list(curve.force[1:] / u.LBF)},
        "chronograph": {"arrow_gr": [arrow_gr] * 3, "speed_fps": [speed_fps] * 3},
        "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}})


@pytest.mark.parametrize("speed, hysteresis", [(164.0, 0.204), (150.0, 0.337)])
def test_paper_cases(speed, hysteresis):
    d = diagnose(KL, paper_recording(speed))
    assert d.verdict == "hysteresis"
    best = d.candidates[0]
    assert round(best.parameters["hysteresis"], 3) == pytest.approx(hysteresis, abs=0.0011)
    assert d.fit_after["chronograph"]["rms"] < 0.1
    assert d.mismatch["worst"]["where"].startswith("chronograph")


@pytest.fixture(scope="module")
def results():
    return json.loads(RESULTS.read_text())


def test_results_file_summary_matches_its_cases(results):
    again = trial.summarise(results["cases"])
    for key in ("accuracy", "none_cases", "none_wrongly_accused", "confusion"):
        assert again[key] == results["summary"][key]
    s = results["summary"]
    assert s["cases"] >= 50
    assert s["accuracy"] >= 0.9
    assert s["none_wrongly_accused"] <= s["none_cases"] / 10
    assert results["config"]["command"].startswith("python -m bowlib.trial")


@pytest.mark.parametrize("index", [1, 4])
def test_results_file_is_reproduced_by_the_current_code(results, index):
    case = results["cases"][index]
    remade = trial.make_case(case["seed"], case["truth"]["effect"])
    for ch, table in case["recording"].items():
        for key, values in table.items():
            assert np.allclose(remade["recording"][ch][key], values, rtol=1e-9, atol=0), (ch, key)
    d = diagnose(bow_loads(case["bow_file"]), from_dict(case["recording"]))
    assert d.verdict == case["verdict"]


def test_misses_are_the_weakest_string_masses(results):
    # the chapter says so in words
    for c in results["cases"]:
        if c["verdict"] != c["truth"]["effect"]:
            assert c["truth"]["effect"] == "string_mass" and c["verdict"] == "none"
            assert c["truth"]["extra_string_mass_gr"] < 65


FLEXIBLE = RESULTS.with_name("blind_trial_flexible.json")


def test_flexible_simulator_trial_file():
    flex = json.loads(FLEXIBLE.read_text())
    s = flex["summary"]
    again = trial.summarise(flex["cases"], tuple(flex["config"]["truths"]))
    assert again["confusion"] == s["confusion"] and again["accuracy"] == s["accuracy"]
    assert flex["config"]["simulator"] == "flexible"
    assert s["none_wrongly_accused"] <= s["none_cases"] / 10
    case = flex["cases"][0]
    remade = trial.make_case(case["seed"], case["truth"]["effect"], simulator="flexible")
    for ch, table in case["recording"].items():
        for key, values in table.items():
            assert np.allclose(remade["recording"][ch][key], values, rtol=1e-9, atol=0), (ch, key)
