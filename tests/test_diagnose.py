"""The diagnosis: a small blind trial (the book's trial is the same code, larger), the paper's
case, the JSON contract, and bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.check import trial
from bowlib.diagnose import DEFAULT_EFFECTS, diagnose
from bowlib.recording import RecordingError, from_dict
from bowlib.statics import draw_curve

KL = bowlib.preset("kl")


@pytest.fixture(scope="module")
def small_trial():
    return trial.run_trial(cases=5, seed=11, progress=False)


def test_small_blind_trial_gets_every_effect_right(small_trial):
    s = small_trial["summary"]
    assert s["cases"] == 5
    truths = [c["truth"]["effect"] for c in small_trial["cases"]]
    assert sorted(truths) == sorted(trial.TRUTHS)       # one of each
    assert s["accuracy"] == 1.0
    assert s["none_wrongly_accused"] == 0


def test_trial_recovers_the_concealed_strength(small_trial):
    for c in small_trial["cases"]:
        t, p = c["truth"], c["parameters"]
        assert c["calibrated"]["E_factor"] == pytest.approx(t["E_factor"], rel=0.01)
        if t["effect"] == "hysteresis":
            assert p["hysteresis"] == pytest.approx(t["hysteresis"], abs=0.01)
        elif t["effect"] == "string_mass":
            assert p["extra_string_mass_gr"] == pytest.approx(t["extra_string_mass_gr"], abs=25)
        elif t["effect"] == "limb_set":
            assert p["set_in"] == pytest.approx(t["set_in"], abs=0.2)
        elif t["effect"] == "string_elasticity":
            assert p["brace_strain"] == pytest.approx(t["brace_strain"], rel=0.25)


def _paper_recording(speed_fps):
    """The KL design's own force-draw curve and one 10 gr/lb arrow at the given speed."""
    draws = np.arange(7.0, 28.01, 1.0)
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], draws * u.IN)))
    weight = curve.force[-1] / u.LBF
    return from_dict({"force_draw": {"draw_in": list(draws), "force_lbf": list(curve.force[1:] / u.LBF)},
                      "chronograph": {"arrow_gr": [10 * weight] * 3, "speed_fps": [speed_fps] * 3},
                      "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}})


def test_paper_case_names_hysteresis():
    d = diagnose(KL, _paper_recording(164.0))
    assert d.verdict == "hysteresis"
    assert d.fit_before["chronograph"]["rms"] > 15
    assert d.fit_after["chronograph"]["rms"] < 1
    assert d.mismatch["worst"]["where"].startswith("chronograph")
    js = d.to_json()
    for key in ("verdict", "explanation", "calibrated", "candidates", "fit_before", "fit_after"):
        assert key in js
    for c in js["candidates"]:
        assert {"effect", "parameters", "score", "rms_before", "rms_after"} <= set(c)
    json.dumps(js)


def test_clean_recording_gives_none():
    # the lossless model's own speed: nothing is missing
    from bowlib.models import detailed
    weight = draw_curve(KL).draw_weight / u.LBF
    v = detailed.shoot(KL, arrow_mass=10 * weight * u.GR).arrow_speed / u.FPS
    d = diagnose(KL, _paper_recording(v))
    assert d.verdict == "none"


def test_unknown_effect_and_foreign_recording():
    with pytest.raises(ValueError, match="unknown effect"):
        diagnose(KL, _paper_recording(164.0), effects=["gremlins"])
    rec = _paper_recording(164.0)
    heavy = from_dict({"force_draw": {"draw_in": list(rec.draw / u.IN),
                                      "force_lbf": list(3 * rec.force / u.LBF)},
                       "chronograph": {"arrow_gr": [350], "speed_fps": [170]}})
    with pytest.raises(RecordingError, match="does not belong to this bow"):
        diagnose(KL, heavy)
    low = from_dict({"force_draw": {"draw_in": [2, 3, 4, 5, 6], "force_lbf": [1, 2, 3, 4, 5]},
                     "chronograph": {"arrow_gr": [350], "speed_fps": [170]}})
    with pytest.raises(RecordingError, match="below the bow's brace height"):
        diagnose(KL, low)


def test_cli_diagnose_json_and_plot(tmp_path):
    rec = _paper_recording(164.0)
    from bowlib.recording import dump
    path = tmp_path / "rec.json"
    dump(rec, path)
    png = tmp_path / "res.png"
    r = subprocess.run([sys.executable, "-m", "bowlib", "diagnose", "kl", str(path), "--json",
                        "--plot", str(png)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["verdict"] == "hysteresis"
    assert png.stat().st_size > 10000
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"force_draw": {"draw_in": [7, 8], "force_lbf": [1, 2]},
                               "chronograph": {"arrow_gr": [350], "speed_fps": [170]}}))
    r = subprocess.run([sys.executable, "-m", "bowlib", "diagnose", "kl", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "too few points" in r.stderr and "Traceback" not in r.stderr


def test_default_effects_are_the_issue_s_four():
    assert set(DEFAULT_EFFECTS) == {"hysteresis", "string_elasticity", "string_mass", "limb_set"}


def test_arrow_the_bow_cannot_shoot_is_a_clear_error():
    rec = _paper_recording(164.0)
    light = from_dict({"force_draw": {"draw_in": list(rec.draw / u.IN),
                                      "force_lbf": list(rec.force / u.LBF)},
                       "chronograph": {"arrow_gr": [40, 350], "speed_fps": [300, 170]}})
    with pytest.raises(RecordingError, match=r"chronograph.arrow_gr: the bow cannot shoot 40 gr"):
        diagnose(KL, light)
