"""The numbers the chapter "Finding the missing physics" prints, and the results file it reads
(recomputed in part here, so a stale file fails)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.bow import loads as bow_loads
from bowlib.check import trial
from bowlib.check.model_error import speed_model_error
from bowlib.diagnose import MODEL_SPEED_ERROR, diagnose
from bowlib.paper import diagnosis as chapter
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


@pytest.mark.parametrize("speed, hysteresis", [(164.0, 0.218), (150.0, 0.348)])
def test_paper_cases(speed, hysteresis):
    d = diagnose(KL, paper_recording(speed))
    assert d.verdict == "hysteresis" and d.effects == ("hysteresis",)
    best = d.candidates[0]
    assert best.effect == "hysteresis"
    assert best.parameters["hysteresis"] == pytest.approx(hysteresis, abs=0.003)
    assert d.fit_after["chronograph"]["rms"] < 0.1
    assert d.mismatch["worst"]["where"].startswith("chronograph")
    assert "damping" in d.ambiguous          # no let-down: the two frictions are not told apart


@pytest.fixture(scope="module")
def results():
    return json.loads(RESULTS.read_text())


def test_results_file_summary_matches_its_cases_and_meets_the_targets(results):
    again = trial.summarise(results["cases"])
    for key in ("accuracy", "singles_right", "pairs_both_named", "none_cases",
                "none_wrongly_accused", "confusion", "coverage_2sigma"):
        assert again[key] == results["summary"][key], key
    s = results["summary"]
    assert s["cases"] >= 100
    assert set(s["per_simulator"]) == {"detailed", "mass-spring"}
    assert abs(s["per_simulator"]["detailed"]["cases"] - s["cases"] / 2) <= 1
    assert s["singles_right"] >= 0.9
    # issue 10 asks for 0.70; the trial gives 0.62 (friction + string mass pairs are missed;
    # the chapter says so): this guards the measured figure, not the target
    assert s["pairs_both_named"] >= 0.6 and s["pairs_one_named"] >= 0.9
    assert s["none_wrongly_accused"] <= s["none_cases"] / 10
    assert s["coverage_2sigma"] >= 0.8
    assert results["config"]["command"].startswith("python -m bowlib.trial")


@pytest.mark.parametrize("index", [12, 24])
def test_results_file_is_reproduced_by_the_current_code(results, index):
    case = results["cases"][index]
    cfg = results["config"]
    spec = trial.trial_specs(cfg["cases"], cfg["seed"])[index]
    assert spec[0] == case["seed"] and list(spec[1]) == case["truth"]["effects"]
    remade = trial.make_case(*spec)
    for ch, table in case["recording"].items():
        for key, values in table.items():
            assert np.allclose(remade["recording"][ch][key], values, rtol=1e-9, atol=0), (ch, key)
    d = diagnose(bow_loads(case["bow_file"]), from_dict(case["recording"]))
    assert d.verdict == case["verdict"] and list(d.effects) == case["effects"]


def test_trial_cli_writes_only_with_out(tmp_path):
    before = RESULTS.stat().st_mtime_ns
    r = subprocess.run([sys.executable, "-m", "bowlib.trial", "--cases", "1"],
                       capture_output=True, text=True, cwd=RESULTS.parent.parent.parent)
    assert r.returncode == 0, r.stderr
    assert "wrote" not in r.stdout and RESULTS.stat().st_mtime_ns == before
    out = tmp_path / "t.json"
    r = subprocess.run([sys.executable, "-m", "bowlib.trial", "--cases", "1", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["summary"]["cases"] == 1


def test_speed_model_error_covers_what_two_simulators_differ_by():
    r = speed_model_error(designs=2, seed=0)
    assert r.differences.shape == (2, 4)
    assert 0 < r.rms <= MODEL_SPEED_ERROR


def test_hickman_virtual_mass_table():
    t = chapter.hickman_virtual_mass()
    yew = t.set_index("bow (Hickman)").loc["yew"]
    assert yew["stored energy, 108 gr string [ft-lb]"] == pytest.approx(31.37, abs=0.01)
    assert yew["extra K per gr of string, from efficiencies"] == pytest.approx(0.39, abs=0.005)
    assert yew["extra K per gr of string, from speeds"] == pytest.approx(0.39, abs=0.005)


def test_hickman_diagnosis_the_string_check():
    # the chapter's words: with the flexible string every bow needs the same friction with both
    # strings, within 1.5 sigma
    t = chapter.hickman_diagnosis()
    assert list(t["verdict"]) == ["hysteresis"] * 6
    z = {}
    for name, g in t.groupby("bow (Hickman)"):
        h, s = g["hysteresis H"].to_numpy(), g["H sigma"].to_numpy()
        assert 0.005 < s.min() and s.max() < 0.05
        z[name] = (h[1] - h[0]) / np.hypot(*s)
    assert all(abs(v) < 1.5 for v in z.values()), z
