"""Issue 14 and the CLI traps of issue 11: every bad input gets one clear line (exit 2), never a
traceback, a hang or a confident wrong answer."""

import json
import math
import re
import time
from pathlib import Path

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.bow import BowFileError, dumps, loads, preset
from bowlib.cli import main
from bowlib.fit import virtual_mass_fit
from bowlib.models import detailed, hickman, marlow, simple
from bowlib.recording import RECORDING_KEYS, RecordingError, TOP_KEYS
from bowlib.recording import from_dict as rec_from_dict
from bowlib.recording import load as rec_load
from bowlib.statics import draw_curve
from bowlib.sweep import sweep

KL = preset("kl")
KL_TEXT = dumps(KL)


def run(capsys, *argv):
    """The CLI in-process: (exit code, stdout, stderr)."""
    rc = main([str(a) for a in argv])
    out = capsys.readouterr()
    return rc, out.out, out.err


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("bowlib: error: ")
    assert "Traceback" not in err and "Warning" not in err
    return lines[0]


def bow_file(tmp_path, text, name="bow.toml"):
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


def with_line(key, value, section):
    """KL's file with ``key = value`` set in ``[section]``."""
    lines = KL_TEXT.splitlines()
    start = lines.index(f"[{section}]")
    for i in range(start + 1, len(lines)):
        if lines[i].startswith(key + " ="):
            lines[i] = f"{key} = {value}"
            break
        if lines[i].startswith("["):
            lines.insert(i - 1 if not lines[i - 1] else i, f"{key} = {value}")
            break
    else:
        lines.append(f"{key} = {value}")
    return "\n".join(lines) + "\n"


# --- 3. tracebacks ----------------------------------------------------------------------------

def test_integer_beyond_float_range_in_toml():
    with pytest.raises(BowFileError, match=r"\[material\] E_psi: the number 9+ \.\.\. is far too large"):
        loads(with_line("E_psi", "9" * 400, "material"))


def test_integer_beyond_float_range_in_json():
    from fuzz_designs import base_recording
    text = json.dumps(base_recording()).replace("35.4", "9" * 400)
    with pytest.raises(RecordingError, match=r"force_draw.force_lbf\[5\]: the number 9+ \.\.\. is far too large"):
        bowlib.recording.loads(text)


@pytest.mark.parametrize("depth", [60, 500, 5000])
def test_deep_nesting(depth):
    with pytest.raises(BowFileError, match="nested"):
        loads(with_line("E_psi", "[" * depth + "1" + "]" * depth, "material"))
    from fuzz_designs import base_recording
    text = json.dumps(base_recording()).replace("35.4", "[" * depth + "1" + "]" * depth)
    with pytest.raises(RecordingError, match="force_draw.force_lbf|nested"):
        bowlib.recording.loads(text)


def test_deep_nesting_beyond_the_parser(tmp_path, capsys):
    p = tmp_path / "r.json"
    p.write_text("[" * 100000 + "]" * 100000)
    with pytest.raises(RecordingError, match="nested too deeply"):
        rec_load(p)


@pytest.mark.parametrize("value", [1e300, 1e6, 0.0, -1.0, 1e-300])
def test_uncertainty_out_of_range(value):
    from fuzz_designs import base_recording
    d = base_recording()
    d["uncertainty"]["speed_fps"] = value
    with pytest.raises(RecordingError, match=r"uncertainty.speed_fps: .*(out of range|positive)"):
        rec_from_dict(d)


def test_plot_to_a_missing_folder_fails_before_the_diagnosis(tmp_path, capsys):
    from fuzz_designs import base_recording
    rec = tmp_path / "r.json"
    rec.write_text(json.dumps(base_recording()))
    t0 = time.perf_counter()
    rc, out, err = run(capsys, "diagnose", "kl", rec, "--plot", "/nonexistent/x.png")
    assert rc == 2 and time.perf_counter() - t0 < 1.0
    assert "--plot: the folder '/nonexistent' does not exist" in one_error_line(err)
    rc, out, err = run(capsys, "diagnose", "kl", rec, "--plot", tmp_path / "x.txt")
    assert rc == 2 and "unknown image type" in one_error_line(err)


# --- 4. hangs: bounded, clear --------------------------------------------------------------------

@pytest.mark.parametrize("text, key", [
    (with_line("E_psi", "1e200", "material"), r"\[material\] E_psi: 1e\+200 is out of range"),
    (with_line("E_psi", "1", "material"), r"\[material\] E_psi: 1 is out of range"),
    (with_line("mass_gr", "1e300", "arrow"), r"\[arrow\] mass_gr: 1e\+300 is out of range"),
    (with_line("mass_gr", "1e300", "string"), r"\[string\] mass_gr: 1e\+300 is out of range"),
    (with_line("density_lb_ft3", "1e9", "material"), r"\[material\] density_lb_ft3: .* out of range"),
    (with_line("hysteresis", "1.0", "material"), r"\[material\] hysteresis: must be a fraction"),
])
def test_values_no_bow_has(text, key):
    t0 = time.perf_counter()
    with pytest.raises(BowFileError, match=key):
        loads(text)
    assert time.perf_counter() - t0 < 0.5


def test_newton_is_bounded_whatever_the_stiffness():
    """The statics' step halving used to loop for ever when every trial point overflowed."""
    import dataclasses        # past validate, on purpose
    bad = dataclasses.replace(KL, material=dataclasses.replace(KL.material, E=1e200 * u.PSI))
    t0 = time.perf_counter()
    with pytest.raises(BowFileError):
        draw_curve(bad)
    assert time.perf_counter() - t0 < 10.0


def test_elements_capped(capsys):
    t0 = time.perf_counter()
    rc, out, err = run(capsys, "static", "kl", "--elements", 3000)
    assert rc == 2 and time.perf_counter() - t0 < 1.0
    assert "--elements: need 2 to 400 bars per limb" in one_error_line(err)
    with pytest.raises(ValueError, match="n: at most 128 bars"):
        detailed.shoot(KL, n=3000)


@pytest.mark.parametrize("kind, k, message", [
    ("points", 20000, r"force_draw.draw_in: 20000 values; at most 500"),
    ("arrows", 2000, r"chronograph.arrow_gr: 2000 values; at most 500"),
    ("arrows", 100, r"chronograph.arrow_gr: 100 different arrows; at most 20"),
])
def test_recording_size_caps(kind, k, message):
    from fuzz_designs import base_recording
    d = base_recording()
    if kind == "points":
        d["force_draw"] = {"draw_in": [6 + 22 * i / k for i in range(1, k + 1)],
                           "force_lbf": [35.0 * i / k for i in range(1, k + 1)]}
    else:
        d["chronograph"] = {"arrow_gr": [300.0 + 0.1 * i for i in range(k)],
                            "speed_fps": [180.0] * k}
    t0 = time.perf_counter()
    with pytest.raises(RecordingError, match=message):
        rec_from_dict(d)
    assert time.perf_counter() - t0 < 0.5


def test_huge_arrow(capsys):
    t0 = time.perf_counter()
    rc, out, err = run(capsys, "shoot", "kl", "--arrow-gr", "1e12")
    assert rc == 2 and time.perf_counter() - t0 < 2.0
    assert "1e+12 gr is beyond any arrow" in one_error_line(err)
    with pytest.raises(BowFileError, match="beyond any arrow"):
        detailed.shoot(KL, 1e12 * u.GR)
    with pytest.raises(BowFileError, match="arrow_mass: .* beyond any arrow"):
        hickman.shoot(KL, 1e12 * u.GR)


def test_the_heaviest_arrow_allowed_is_shot_in_bounded_time():
    t0 = time.perf_counter()
    s = detailed.shoot(KL, 20000 * u.GR)
    assert time.perf_counter() - t0 < 20.0
    assert 0.9 < s.efficiency <= 1.0


# --- 5. wrong refusals -------------------------------------------------------------------------

@pytest.mark.parametrize("string_model", ["flexible", "straight"])
def test_hysteresis_with_an_elastic_string_shoots_heavy_arrows(string_model):
    """The friction used to push the limb inside its dead band (feeding the limb's vibration on
    the elastic string), which threw 385 and 2000 gr arrows off as 'too light'.  Both string
    models share the friction law.  The balance at the default step: worst at 2000 gr, measured
    1.06e-3 (flexible) and 6.4e-4 (straight); it is integration error, first order in the step
    where the friction turns (at cfl 0.8 both close to 3e-5)."""
    bow = KL.replace(material=dict(hysteresis=0.4), string=dict(EA=9000 * u.LBF))
    speeds = []
    for m in (385.0, 800.0, 2000.0):
        s = detailed.shoot(bow, m * u.GR, string_model=string_model)
        balance = sum(s.energy_balance.values()) / s.stored_energy - 1.0
        assert abs(balance) < 1.2e-3
        if m == 2000.0:
            fine = detailed.shoot(bow, m * u.GR, string_model=string_model, cfl=0.8)
            assert abs(sum(fine.energy_balance.values()) / fine.stored_energy - 1.0) < 1e-4
        assert 0.4 < s.energy_balance["dissipated"] / s.stored_energy < 0.45
        speeds.append(s.arrow_speed)
    assert speeds[0] > speeds[1] > speeds[2]


def test_friction_never_does_work():
    """The dissipated energy never decreases during a shot."""
    bow = KL.replace(material=dict(hysteresis=0.3), string=dict(EA=5000 * u.LBF))
    m = detailed.simulate(bow, 1500 * u.GR)
    assert np.all(np.diff(m.energy["dissipated"]) >= -1e-12 * m.shot.stored_energy)


def test_draw_curve_does_not_depend_on_the_number_of_points():
    """A long continuation step is walked in shorter ones: a design drawn at 65 points is drawn
    at 3 (the curve's points agree where they coincide)."""
    bow = KL.replace(limb=dict(set=-3.0 * u.IN))
    fine = draw_curve(bow, points=65)
    coarse = draw_curve(bow, points=3)
    assert coarse.draw_weight == pytest.approx(fine.draw_weight, rel=1e-9)
    assert coarse.force[1] == pytest.approx(fine.force[32], rel=1e-9)


# --- 6. silent physics -------------------------------------------------------------------------

@pytest.mark.parametrize("mod, name", [(hickman, "Hickman's model"), (marlow, "Marlow's model"),
                                       (simple, "the simple model")])
@pytest.mark.parametrize("key, value", [("hysteresis", 0.1), ("damping", 0.05)])
def test_lever_models_refuse_friction(mod, name, key, value):
    bow = KL.replace(material={key: value}, string=dict(EA=9000 * u.LBF))
    with pytest.raises(BowFileError, match=rf"\[material\] {key}: {re.escape(name)} has no "
                                           rf"internal friction"):
        mod.shoot(bow)


# --- 7. sweeps go on ---------------------------------------------------------------------------

def test_detailed_sweep_records_a_design_that_cannot_be_drawn():
    bad = KL.replace(brace=25 * u.IN, draw=30 * u.IN)      # cannot be braced
    res = sweep([KL, bad, KL], [400 * u.GR], model="detailed", executor=_Serial(),
                progress=False)
    assert list(res.errors) == [(1, 0)]
    assert "brace" in res.errors[(1, 0)]
    assert np.isfinite(res.arrow_speed[0, 0]) and res.arrow_speed[0, 0] == res.arrow_speed[2, 0]


class _Serial:
    """An executor that runs each task at once (no processes in a unit test)."""

    def submit(self, fn, *args):
        from concurrent.futures import Future
        f = Future()
        f.set_result(fn(*args))
        return f

    def shutdown(self, **kw):
        pass


# --- 8. accuracy of the defaults ---------------------------------------------------------------

@pytest.mark.parametrize("changes", [
    {},
    {"string": {"EA": 9000 * u.LBF}},
    {"material": {"hysteresis": 0.1}},
    {"material": {"damping": 0.05}},
    {"material": {"hysteresis": 0.2}, "string": {"EA": 6000 * u.LBF}},
])
def test_time_step_closes_the_energy_balance(changes):
    bow = KL.replace(**changes)
    assert abs(detailed.simulate(bow, record=False).energy_error) < 4e-4
    assert abs(detailed.simulate(bow, cfl="accurate", record=False).energy_error) < 1.5e-4


# --- 9. messages -------------------------------------------------------------------------------

def test_non_utf8_file_names_the_file_and_line(tmp_path, capsys):
    p = bow_file(tmp_path, KL_TEXT.encode().replace(b'name = "KL"', b'name = "K\xffL"'),
                 "weird.toml")
    rc, out, err = run(capsys, "static", p)
    assert rc == 2
    assert "weird.toml: line 1: not UTF-8 text (byte 0xff)" in one_error_line(err)


def test_bom_accepted(tmp_path, capsys):
    p = bow_file(tmp_path, b"\xef\xbb\xbf" + KL_TEXT.encode())
    rc, out, err = run(capsys, "static", p, "--json")
    assert rc == 0 and json.loads(out)["draw_weight_lbf"] == pytest.approx(35.55, abs=0.01)
    from fuzz_designs import base_recording
    r = tmp_path / "r.json"
    r.write_bytes(b"\xef\xbb\xbf" + json.dumps(base_recording()).encode())
    assert rec_load(r).draw.size == 6


def test_rigid_string_is_inextensible():
    bow = loads(with_line("EA_lbf", "1e20", "string"))
    assert bow.string.inextensible
    assert detailed.shoot(bow).arrow_speed == detailed.shoot(KL).arrow_speed
    # from the API too
    s = detailed.shoot(KL.replace(string=dict(EA=1e20 * u.LBF)))
    assert s.arrow_speed == detailed.shoot(KL).arrow_speed


def test_no_internal_parameter_names_in_simple_model_refusals():
    """A limb that no two-joint lever matches: the message names a bow-file key."""
    with pytest.raises(BowFileError) as info:
        simple.shoot(KL.replace(limb=dict(s=(0.0, 0.05, 1.0), width=(0.05 * u.IN, 3.0 * u.IN,
                                                                    3.0 * u.IN),
                                          thickness=(0.05 * u.IN, 1.2 * u.IN, 1.2 * u.IN))))
    assert "L20" not in str(info.value) and "M2" not in str(info.value)


def test_no_numpy_warnings_and_no_nan_in_messages(tmp_path, capsys):
    import warnings
    from fuzz_designs import base_recording
    d = base_recording()
    d["force_draw"]["force_lbf"] = [0.0] * 6
    r = tmp_path / "r.json"
    r.write_text(json.dumps(d))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc, out, err = run(capsys, "diagnose", "kl", r)
    # a recording of zero forces does not belong to the bow: a mismatch, said in words
    assert rc == 0 and "verdict: mismatch" in out
    assert "nan" not in (out + err).lower() and "Warning" not in err


def test_one_refused_arrow_does_not_fail_the_list(capsys):
    bow = "kl"
    rc, out, err = run(capsys, "shoot", bow, "--arrow-gr", "400,1e9,500", "--json")
    assert rc == 0
    data = json.loads(out)
    assert [s["arrow_mass_gr"] for s in data["shots"]] == [400.0, 500.0]
    assert data["refused"][0]["arrow_gr"] == 1e9
    assert "beyond any arrow" in data["refused"][0]["error"]
    assert "--arrow-gr 1e+09: refused" in err


# --- the CLI traps of issue 11 -----------------------------------------------------------------

def test_gpp_does_not_shoot_the_files_arrow(tmp_path, capsys):
    """A file whose own arrow (60 gr) is far too light still shoots --gpp 10."""
    p = bow_file(tmp_path, with_line("mass_gr", "60.0", "arrow"))
    rc, out, err = run(capsys, "shoot", p, "--gpp", "10", "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert data["arrow_mass_gr"] == pytest.approx(10 * data["draw_weight_lbf"], rel=1e-9)
    rc, out, err = run(capsys, "shoot", p, "--gpp", "10", "--model", "hickman", "--json")
    assert rc == 0, err


def test_marlow_without_ea_says_it_is_hickman(capsys):
    rc, out, err = run(capsys, "shoot", "kl", "--model", "marlow", "--json")
    assert rc == 0
    data = json.loads(out)
    assert any("Marlow's model of an inextensible string is Hickman's" in w
               for w in data["warnings"])
    assert "bowlib: warning: --model marlow" in err


def test_static_and_shoot_label_their_discretisation(capsys):
    rc, out_s, _ = run(capsys, "static", "kl", "--json")
    rc, out_d, _ = run(capsys, "shoot", "kl", "--json")
    st, sh = json.loads(out_s), json.loads(out_d)
    assert st["bars_per_limb"] == 48
    assert st["converged"] == sh["statics_converged"]
    # the shot's own (16-bar) statics converge to the same value
    assert sh["draw_weight_lbf"] == pytest.approx(st["converged"]["draw_weight_lbf"], rel=3e-3)
    assert st["draw_weight_lbf"] == pytest.approx(st["converged"]["draw_weight_lbf"], rel=5e-4)
    assert "16 bars" in sh["labels"]["draw_weight"]
    rc, text, _ = run(capsys, "shoot", "kl")
    assert "(the detailed model's chain of 16 bars per limb; statics n -> inf: 35.56)" in text


def test_virtual_mass_fit_never_exceeds_the_stored_energy(capsys):
    rc, out, _ = run(capsys, "shoot", "kl", "--arrow-gr", "300,400,500", "--json")
    data = json.loads(out)
    fit = data["virtual_mass_fit"]
    assert fit["eta_A_ftlb"] <= data["stored_energy_ftlb"] * (1 + 1e-9)
    assert fit["eta_inf"] <= 1 + 1e-9
    assert "energy virtual mass" in data["labels"]["virtual_mass_gr"]
    # a lossy bow's fit is below the bound, and recovers Kooi's relation where it holds
    m = np.array([300.0, 400.0, 500.0]) * u.GR
    v = np.sqrt(2 * 30.0 / (m + 100 * u.GR))
    f = virtual_mass_fit(m, v, 34.0)
    assert f.eta_A == pytest.approx(30.0, rel=1e-9) and not f.at_bound
    assert f.virtual_mass == pytest.approx(100 * u.GR, rel=1e-7)


def test_readme_recording_example_is_accepted(tmp_path, capsys):
    readme = Path(__file__).parents[1] / "README.md"
    block = re.search(r"```json\n(.*?)```", readme.read_text(), re.S).group(1)
    r = tmp_path / "recording.json"
    r.write_text(block)
    rec = rec_load(r)
    assert rec.draw.size >= 5 and rec.has_letdown
    rc, out, err = run(capsys, "diagnose", "kl", r, "--json")
    assert rc == 0, err
    assert json.loads(out)["verdict"] == "hysteresis"


def test_strain_warning(tmp_path, capsys):
    p = bow_file(tmp_path, with_line("draw_in", "60.0", "bow"))
    rc, out, err = run(capsys, "static", p, "--json")
    data = json.loads(out)
    assert data["draw_weight_lbf"] == pytest.approx(627, abs=1)
    assert data["max_strain"] == pytest.approx(0.0397, abs=2e-4)
    assert len(data["warnings"]) == 1 and "beyond the material's limit" in data["warnings"][0]
    assert "bowlib: warning: max strain 3.97 %" in err
    rc, out, err = run(capsys, "static", "kl", "--json")
    assert json.loads(out)["warnings"] == [] and err == ""
    # a material of its own: a strain limit in the file
    text = with_line("strain_limit", "0.05", "material").replace("draw_in = 28.0", "draw_in = 60.0")
    p = bow_file(tmp_path, text, "glass.toml")
    rc, out, err = run(capsys, "static", p, "--json")
    assert rc == 0 and json.loads(out)["warnings"] == []
    assert loads(text).material.strain_limit == 0.05
    assert "strain_limit = 0.05" in dumps(loads(text))


def test_strain_warning_in_shoot(tmp_path, capsys):
    p = bow_file(tmp_path, with_line("draw_in", "40.0", "bow"))
    rc, out, err = run(capsys, "shoot", p, "--model", "hickman", "--json")
    assert rc == 0
    assert any("strain" in w for w in json.loads(out)["warnings"])


# --- 10.5: recordings checked like bow files ---------------------------------------------------

@pytest.mark.parametrize("key", ["let_dwn", "letdown", "Let_down", "uncertainity", "noise",
                                 "tip_video"])
def test_unknown_recording_key(tmp_path, capsys, key):
    from fuzz_designs import base_recording
    d = base_recording()
    d[key] = d.pop("let_down") if key.lower().startswith("let") else {"x": 1}
    r = tmp_path / "r.json"
    r.write_text(json.dumps(d))
    rc, out, err = run(capsys, "diagnose", "kl", r)
    line = one_error_line(err)
    assert rc == 2
    assert f"{key}: unknown key; known keys: " + ", ".join(TOP_KEYS) in line


@pytest.mark.parametrize("channel, key", [("force_draw", "forse_lbf"), ("chronograph", "arow_gr"),
                                          ("let_down", "draw_inches")])
def test_unknown_channel_key(channel, key):
    from fuzz_designs import base_recording
    d = base_recording()
    old = [k for k in d[channel] if k[:3] == key[:3] or k[0] == key[0]][0]
    d[channel][key] = d[channel].pop(old)
    with pytest.raises(RecordingError, match=rf"{channel}(\.{key})?: unknown (key|unit)"):
        rec_from_dict(d)


def test_every_recording_key_documented():
    documented = {k for k, _, _ in RECORDING_KEYS}
    assert set(TOP_KEYS) <= documented
    assert {"draw_in", "force_lbf", "arrow_gr", "speed_fps"} <= documented
    assert all(meaning for _, _, meaning in RECORDING_KEYS)


def test_extra_channels_and_notes_are_kept():
    from fuzz_designs import base_recording
    d = base_recording()
    d["extra"] = {"tip_video": {"time_s": [0, 1], "x_in": [0, 1]}}
    d["notes"] = "KL, 15 Dec"
    rec = rec_from_dict(d)
    assert rec.extra == d["extra"] and rec.notes == "KL, 15 Dec"
    assert bowlib.recording.to_dict(rec)["extra"] == d["extra"]


def test_negative_letdown_force_refused():
    from fuzz_designs import base_recording
    d = base_recording()
    d["let_down"]["force_lbf"][0] = -20.0
    with pytest.raises(RecordingError, match=r"let_down.force_lbf\[0\]: a negative draw force"):
        rec_from_dict(d)


def test_letdown_far_beyond_full_draw_named_as_letdown(tmp_path, capsys):
    from fuzz_designs import base_recording
    d = base_recording()
    d["let_down"]["draw_in"][0] = 100.0
    r = tmp_path / "r.json"
    r.write_text(json.dumps(d))
    rc, out, err = run(capsys, "diagnose", "kl", r)
    line = one_error_line(err)
    assert rc == 2 and "let_down.draw_in: 100 in is far beyond" in line


def test_hickman_light_arrow_leaves_at_brace():
    """A light arrow still pushed when the string straightens: the lever comes to rest at brace
    and the arrow leaves there (the integrator used to step out of the geometry and refuse)."""
    from fuzz_designs import make_bow
    p = {"length_in": 54.0, "handle_frac": 0.125, "brace_in": 5.0, "draw_in": 25.29,
         "width_root_in": 1.0, "width_tip_frac": 0.5, "thickness_in": 0.5,
         "thickness_tip_frac": 1.0, "E_Mpsi": 2.0, "density_lb_ft3": 30.0, "string_gr": 40.0,
         "gpp": 7.0, "hysteresis": 0.25, "damping": 0.0625, "EA_lbf": 2000.0, "set_in": 0.0,
         "tip_mass_gr": 0.0, "centre_mass_gr": 0.0, "options": ()}
    bow = make_bow(p)
    speeds = []
    for f in (0.8, 1.0, 1.5):
        s = hickman.shoot(bow, f * bow.arrow.mass)
        assert s.arrow_position[-1] == pytest.approx(bow.brace, abs=1e-6 * u.IN)
        assert sum(s.energy_balance.values()) == pytest.approx(s.stored_energy, rel=1e-6)
        speeds.append(s.arrow_speed)
    assert speeds[0] > speeds[1] > speeds[2]
