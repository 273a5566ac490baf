"""The diagnosis: a small blind trial (the book's trial is the same code, larger), both kinds of
friction, pairs, nuisances, recordings that do not belong to the file, the JSON contract, and
bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.check import trial
from bowlib.diagnose import DEFAULT_EFFECTS, EFFECTS, diagnose
from bowlib.models import detailed
from bowlib.recording import RecordingError, from_dict
from bowlib.statics import draw_curve

KL = bowlib.preset("kl")
DRAWS = np.arange(7.0, 28.01, 1.0)
ARROWS = [250.0, 350.0, 450.0, 560.0]

# the small trial: one case of each kind, both simulators
SPECS = [(11, (), "detailed", True),
         (12, ("hysteresis",), "detailed", True),
         (13, ("damping",), "detailed", True),
         (14, ("damping",), "detailed", False),
         (15, ("string_elasticity", "limb_set"), "detailed", None),
         (16, ("string_mass",), "mass-spring", None)]


@pytest.fixture(scope="module")
def small_trial():
    return trial.run_trial(specs=SPECS, progress=False)


def _case(small_trial, seed):
    return next(c for c in small_trial["cases"] if c["seed"] == seed)


def test_small_blind_trial_gets_every_case_right(small_trial):
    s = small_trial["summary"]
    assert s["cases"] == len(SPECS)
    wrong = [(c["truth"]["label"], c["label"]) for c in small_trial["cases"]
             if not trial.is_right(c)]
    assert wrong == []
    assert s["none_wrongly_accused"] == 0
    assert s["pairs_both_named"] == 1.0
    assert set(s["per_simulator"]) == {"detailed", "mass-spring"}


def test_trial_recovers_the_concealed_strengths_within_their_sigma(small_trial):
    # the detailed-model recordings; from the flexible-string simulator the extra string mass
    # reads high (its string carries more of its mass with the arrow than the straight one):
    # the trial's coverage figure counts those too
    n = 0
    for c in small_trial["cases"]:
        if c["simulator"] != "detailed":
            continue
        for effect, v in trial.covered(c).items():
            assert v["within_2sigma"] or abs(v["fit"] - v["truth"]) <= 3 * v["sigma"], (effect, v)
            n += 1
        cal = c["calibrated"]
        assert abs(cal["E_factor"] - c["truth"]["E_factor"]) < 0.02
    assert n >= 4


def test_nuisances_are_calibrated_and_reported(small_trial):
    c = _case(small_trial, 11)
    cal = c["calibrated"]
    for key in ("brace_in", "brace_in_sigma", "limb_density_factor",
                "limb_density_factor_sigma", "E_factor", "E_factor_sigma"):
        assert key in cal
    # the recording's brace is off by up to 1/16 in; the fit stays within its prior
    assert abs(cal["brace_in_offset"] - c["truth"]["brace_offset_in"]) < 3 * cal["brace_in_sigma"] + 0.02
    assert cal["brace_in_sigma"] <= 1 / 16


def test_let_down_separates_the_two_frictions(small_trial):
    hyst, damp = _case(small_trial, 12), _case(small_trial, 13)
    assert hyst["effects"] == ["hysteresis"] and damp["effects"] == ["damping"]
    for c in (hyst, damp):
        assert not set(c["ambiguous"]) >= {"hysteresis", "damping"}
        assert "cannot be told apart" not in c["explanation"]


def test_without_let_down_the_frictions_cannot_be_told_apart(small_trial):
    c = _case(small_trial, 14)
    assert c["effects"][0] in ("hysteresis", "damping")
    assert set(c["ambiguous"]) >= {"hysteresis", "damping"}
    assert "cannot be told apart" in c["explanation"] and "let-down" in c["explanation"]


def test_two_effects_at_once(small_trial):
    c = _case(small_trial, 15)
    assert sorted(c["effects"]) == ["limb_set", "string_elasticity"]
    assert c["verdict"] == c["effects"][0]
    assert "Two effects at once" in c["explanation"]
    assert any("+" in name for name in c["scores"])      # the pairs tried are candidates


def _recording(force=None, speed=None, masses=ARROWS, letdown=None):
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], DRAWS * u.IN)))
    if force is None:
        force = curve.force[1:] / u.LBF
    if speed is None:
        speed = [s.arrow_speed / u.FPS for s in
                 detailed.shoot_many([KL] * len(masses), [m * u.GR for m in masses],
                                     record=False)]
    data = {"force_draw": {"draw_in": list(DRAWS), "force_lbf": list(force)},
            "chronograph": {"arrow_gr": [m for m in masses for _ in range(2)],
                            "speed_fps": [v for v in speed for _ in range(2)]},
            "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}}
    if letdown is not None:
        data["let_down"] = {"draw_in": list(DRAWS), "force_lbf": list(letdown)}
    return from_dict(data)


def _paper_recording(speed_fps):
    """The KL design's own force-draw curve and one 10 gr/lb arrow at the given speed."""
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], DRAWS * u.IN)))
    weight = curve.force[-1] / u.LBF
    return from_dict({"force_draw": {"draw_in": list(DRAWS),
                                     "force_lbf": list(curve.force[1:] / u.LBF)},
                      "chronograph": {"arrow_gr": [10 * weight] * 3, "speed_fps": [speed_fps] * 3},
                      "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}})


@pytest.fixture(scope="module")
def paper164():
    return diagnose(KL, _paper_recording(164.0))


def test_paper_case_names_friction_and_keeps_the_single(paper164):
    d = paper164
    assert d.verdict == "hysteresis" and d.effects == ("hysteresis",) and d.explained
    assert d.fit_before["chronograph"]["rms"] > 15
    assert d.fit_after["chronograph"]["rms"] < 1
    assert d.mismatch["worst"]["where"].startswith("chronograph")
    assert "damping" in d.ambiguous and "let-down" in d.distinguish
    assert "No second effect is needed" in d.explanation
    js = d.to_json()
    for key in ("verdict", "effects", "explained", "explanation", "calibrated", "candidates",
                "fit_before", "fit_after", "goodness_of_fit", "mismatch", "ambiguous",
                "distinguish"):
        assert key in js
    assert js["effects"] == ["hysteresis"]
    for c in js["candidates"]:
        assert {"effect", "effects", "parameters", "score", "rms_before", "rms_after"} <= set(c)
    assert any(len(c["effects"]) == 2 for c in js["candidates"])
    json.dumps(js)


def test_clean_recording_gives_none():
    d = diagnose(KL, _recording())
    assert d.verdict == "none" and d.effects == () and d.explained


@pytest.mark.parametrize("what, change, words", [
    ("forces 3x", dict(force=3.0), "times what the file's bow draws"),
    ("forces x1.9, speeds unchanged", dict(force=1.9), "times what the file's bow draws"),
    ("speeds 25 % above the lossless bow", dict(speed=1.25), "more energy than the bow holds"),
    ("heavier arrows faster", dict(reverse=True), "no bow shoots a heavier arrow faster"),
    ("scrambled forces", dict(scramble=True), "draw force rises with the draw"),
])
def test_recordings_that_do_not_belong_are_a_mismatch(what, change, words):
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], DRAWS * u.IN)))
    force = curve.force[1:] / u.LBF
    speed = np.array([s.arrow_speed / u.FPS for s in
                      detailed.shoot_many([KL] * 4, [m * u.GR for m in ARROWS], record=False)])
    force = force * change.get("force", 1.0)
    speed = speed * change.get("speed", 1.0)
    if change.get("reverse"):
        speed = speed[::-1]
    if change.get("scramble"):
        force = np.random.default_rng(1).permutation(force)
    d = diagnose(KL, _recording(force=force, speed=speed))
    assert d.verdict == "mismatch", what
    assert d.effects == () and not d.explained
    assert words in d.explanation and d.explanation.startswith("Mismatch")
    assert d.to_json()["mismatch_reason"]


def test_another_bows_recording_is_a_mismatch():
    from bowlib.paper.designs import trapezoid
    other = trapezoid(62.0, 1.9, 0.6, "hickory", draw_weight_lbf=50, brace_in=6.5, draw_in=26.0,
                      tiller="constant")
    draws = np.arange(7.0, 26.01, 1.0)
    curve = draw_curve(other, draws=np.concatenate(([other.brace], draws * u.IN)))
    speed = [s.arrow_speed / u.FPS for s in
             detailed.shoot_many([other] * 4, [m * u.GR for m in ARROWS], record=False)]
    rec = from_dict({"force_draw": {"draw_in": list(draws),
                                    "force_lbf": list(curve.force[1:] / u.LBF)},
                     "chronograph": {"arrow_gr": ARROWS, "speed_fps": speed},
                     "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}})
    d = diagnose(KL, rec)
    # a bow not far from KL's proportions: either it does not belong, or at least no confident
    # verdict is given over the residuals it leaves
    assert d.verdict == "mismatch" or (not d.explained
                                       and "not a confident verdict" in d.explanation)
    assert not d.explained


def test_residuals_that_no_candidate_explains_are_not_explained():
    # a kink in the middle of the force-draw curve (0.8 lbf over three inches): no candidate
    # effect makes a local kink
    curve = draw_curve(KL, draws=np.concatenate(([KL.brace], DRAWS * u.IN)))
    force = curve.force[1:] / u.LBF + np.where((DRAWS >= 15) & (DRAWS <= 17), 0.8, 0.0)
    d = diagnose(KL, _recording(force=force))
    assert d.verdict != "mismatch"
    assert not d.explained
    g = d.goodness_of_fit["force_draw"]
    assert g["significant"] and g["p"] < 1e-3
    assert "Not explained" in d.explanation and "force-draw" in d.explanation


def test_unknown_effect_and_bad_draws():
    with pytest.raises(ValueError, match="unknown effect"):
        diagnose(KL, _paper_recording(164.0), effects=["gremlins"])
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
                        "--plot", str(png), "--effects", "hysteresis,string_mass"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["verdict"] == "hysteresis" and out["effects"] == ["hysteresis"]
    assert out["explained"] is True
    assert png.stat().st_size > 10000
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"force_draw": {"draw_in": [7, 8], "force_lbf": [1, 2]},
                               "chronograph": {"arrow_gr": [350], "speed_fps": [170]}}))
    r = subprocess.run([sys.executable, "-m", "bowlib", "diagnose", "kl", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "too few points" in r.stderr and "Traceback" not in r.stderr


def test_default_effects_are_both_frictions_and_the_string_and_set():
    assert set(DEFAULT_EFFECTS) == {"hysteresis", "damping", "string_elasticity",
                                    "string_mass", "limb_set"} == set(EFFECTS)


def test_arrow_the_bow_cannot_shoot_is_a_clear_error():
    rec = _paper_recording(164.0)
    light = from_dict({"force_draw": {"draw_in": list(rec.draw / u.IN),
                                      "force_lbf": list(rec.force / u.LBF)},
                       "chronograph": {"arrow_gr": [40, 350], "speed_fps": [300, 170]}})
    # Kooi's straight string cannot shoot it (the flexible string follows the arrow and can)
    straight = KL.replace(string=dict(model="straight"))
    with pytest.raises(RecordingError, match=r"chronograph.arrow_gr: the bow cannot shoot 40 gr"):
        diagnose(straight, light)


def test_predictions_follow_the_detailed_models_defaults(monkeypatch):
    from bowlib import diagnose as dg
    assert dg._levels() == (detailed.DEFAULT_N, 2 * detailed.DEFAULT_N)
    monkeypatch.setattr(detailed, "DEFAULT_N", 12)
    assert dg._levels() == (12, 24)
