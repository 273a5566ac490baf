"""VirtualBow .bow files (bowlib.io.virtualbow), layered sections, the string tied off the centre
line, and ``python -m bowlib convert``.  None of these tests needs VirtualBow."""

import dataclasses
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.bow import BowFileError, Layer, Material, layered_limb, layered_reference
from bowlib.cli import main
from bowlib.io import virtualbow as vio
from bowlib.limb import EI, rhoA
from bowlib.statics import draw_curve

DATA = Path(__file__).parent / "data"
KL = bowlib.preset("kl")


def layered_kl():
    layers = (Layer("glass back", 5.5e6 * u.PSI, 120 * u.LB_FT3, (0.05 * u.IN,) * 3),
              Layer("core", 1.6e6 * u.PSI, 43 * u.LB_FT3, (0.35 * u.IN, 0.25 * u.IN, 0.2 * u.IN)),
              Layer("glass belly", 5.5e6 * u.PSI, 120 * u.LB_FT3, (0.04 * u.IN,) * 3))
    limb = layered_limb(KL.limb.s, KL.limb.width, layers)
    E, rho = layered_reference(limb)
    return dataclasses.replace(KL, name="layered", limb=limb, material=Material(E=E, density=rho))


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


# --- the layered section ---------------------------------------------------------------------------

def test_one_layer_is_the_homogeneous_section():
    limb = layered_limb(KL.limb.s, KL.limb.width,
                        [Layer("wood", KL.material.E, KL.material.density, KL.limb.thickness)])
    E, rho = layered_reference(limb)
    assert E == pytest.approx(KL.material.E, rel=1e-12)
    assert rho == pytest.approx(KL.material.density, rel=1e-12)
    bow = dataclasses.replace(KL, limb=limb, material=Material(E=E, density=rho))
    s = np.linspace(0, KL.limb_length, 37)
    assert EI(bow, s) == pytest.approx(EI(KL, s), rel=1e-12)
    assert rhoA(bow, s) == pytest.approx(rhoA(KL, s), rel=1e-12)
    assert draw_curve(bow).draw_weight == pytest.approx(draw_curve(KL).draw_weight, rel=1e-10)


def test_two_layer_section_closed_form():
    # glass (E1, h1) on wood (E2, h2), width w: neutral axis and EI by hand
    E1, h1, E2, h2, w = 40e9, 0.002, 10e9, 0.010, 0.03
    limb = layered_limb((0.0, 1.0), (w, w), [Layer("g", E1, 1900.0, (h1, h1)),
                                               Layer("w", E2, 650.0, (h2, h2))])
    EIs, rA, depth = limb.layer_section(0.5)
    zbar = (E1 * h1 * h1 / 2 + E2 * h2 * (h1 + h2 / 2)) / (E1 * h1 + E2 * h2)
    ei = w * (E1 * (h1 ** 3 / 12 + h1 * (h1 / 2 - zbar) ** 2)
              + E2 * (h2 ** 3 / 12 + h2 * (h1 + h2 / 2 - zbar) ** 2))
    assert depth == pytest.approx(zbar, rel=1e-12)
    assert EIs == pytest.approx(ei, rel=1e-12)
    assert rA == pytest.approx(w * (1900.0 * h1 + 650.0 * h2), rel=1e-12)
    # the stiffer layer pulls the neutral axis toward it
    assert zbar < (h1 + h2) / 2
    assert limb.outer_fibre(0.5) == pytest.approx(h1 + h2 - zbar)


def test_layered_toml_round_trip_and_errors():
    bow = layered_kl()
    text = bowlib.dumps(bow)
    assert "[[limb.layers]]" in text and "E_psi" not in text.split("[material]")[1]
    back = bowlib.loads(text)
    s = np.linspace(0, bow.limb_length, 31)
    assert EI(back, s) == pytest.approx(EI(bow, s), rel=1e-10)
    assert [l.name for l in back.limb.layers] == ["glass back", "core", "glass belly"]
    with pytest.raises(BowFileError, match=r"\[material\] E_psi: not with \[\[limb.layers\]\]"):
        bowlib.loads(text.replace("[material]", "[material]\nE_psi = 1e6"))
    bad = text.replace("thickness_in = [0.05, 0.05, 0.05]", "thickness_in = [0.05, 0.05]", 1)
    with pytest.raises(BowFileError, match=r"\[\[limb.layers\]\] 1 \(glass back\) thickness_in"):
        bowlib.loads(bad)
    with pytest.raises(BowFileError, match=r"\[\[limb.layers\]\] 2 density_lb_ft3: missing"):
        bowlib.loads(text.replace("density_lb_ft3 = 43.0\n", "", 1))


def test_scaling_the_material_scales_every_layer():
    bow = layered_kl()
    stiff = bow.replace(material=dict(E=2 * bow.material.E))
    s = np.linspace(0, bow.limb_length, 11)
    assert EI(stiff, s) == pytest.approx(2 * EI(bow, s), rel=1e-12)
    again = bowlib.loads(bowlib.dumps(stiff))
    assert EI(again, s) == pytest.approx(EI(stiff, s), rel=1e-10)


# --- the string tied off the centre line, the offset centre line ----------------------------------

@pytest.mark.parametrize("e_in", [0.3, -0.2])
def test_string_offset_statics_consistent(e_in):
    bow = KL.replace(limb=dict(string_offset=e_in * u.IN), string=dict(EA=9000 * u.LBF))
    c = draw_curve(bow, points=65)
    # the force the geometry gives integrates to the change of elastic energy
    work = np.trapezoid(c.force, c.draw)
    assert work == pytest.approx(c.stored_energy, rel=2e-4)
    # braced: the string point sits at the brace height
    x, _ = c.chain.string_point(c.theta[0])
    assert x == pytest.approx(bow.brace, abs=1e-10)


def test_string_offset_small_is_continuous():
    base = draw_curve(KL).draw_weight
    near = draw_curve(KL.replace(limb=dict(string_offset=1e-6 * u.IN))).draw_weight
    assert near == pytest.approx(base, rel=1e-6)
    toward_belly = draw_curve(KL.replace(limb=dict(string_offset=0.3 * u.IN))).draw_weight
    assert toward_belly < base


def test_offset_table_of_an_arc_is_the_set_arc():
    set_ = 1.5 * u.IN
    arc = KL.replace(limb=dict(set=set_))
    from bowlib.statics import set_curvature
    L = KL.limb_length
    k = set_curvature(set_, L)
    s = tuple(np.linspace(0, 1, 401))
    off = tuple((1 - np.cos(k * np.array(s) * L)) / k)
    table = KL.replace(limb=dict(s=s, width=tuple(KL.limb.width_at(s)),
                                 thickness=tuple(KL.limb.thickness_at(s)), offset=off))
    assert draw_curve(table).draw_weight == pytest.approx(draw_curve(arc).draw_weight, rel=2e-3)


def test_detailed_model_with_string_offset_conserves_energy():
    from bowlib.models import detailed
    bow = KL.replace(limb=dict(string_offset=0.3 * u.IN))
    m = detailed.simulate(bow, bow.arrow.mass)
    assert abs(m.energy_error) < 1e-3
    assert m.shot.arrow_speed < detailed.simulate(KL, KL.arrow.mass).shot.arrow_speed
    tied = m.string(0)[0]
    tip = m.limb(0)[-1]
    assert math.hypot(*(tied - tip)) == pytest.approx(0.3 * u.IN)


# --- VirtualBow files --------------------------------------------------------------------------------

def test_monotone_spline():
    f, _ = vio.monotone_spline([[0.0, 1.0], [0.5, 0.5], [1.0, 0.5]])
    x = np.linspace(0, 1, 201)
    y = f(x)
    assert f(np.array([0.0, 0.5, 1.0])) == pytest.approx([1.0, 0.5, 0.5])
    assert np.all(np.diff(y) <= 1e-15)          # monotone: no overshoot below 0.5
    assert y.min() >= 0.5 - 1e-15
    g, _ = vio.monotone_spline([[0.0, 2.0], [0.3, 1.7], [1.0, 1.0]])
    assert g(x) == pytest.approx(2.0 - x, abs=1e-14)     # a straight line stays straight


def test_read_two_layer_file():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bow = vio.load(DATA / "vb_two_layers.bow")
    notes = " ".join(str(w.message) for w in caught)
    assert "damping_ratio_string" in notes and "arrow_clamp_force" in notes
    limb = bow.limb
    assert bow.name == "vb_two_layers"
    assert bow.limb_length == pytest.approx(0.8)
    assert bow.handle == pytest.approx(0.1)
    assert [l.name for l in limb.layers] == ["Back (Glass)", "Core (Wood)", "Belly (Glass)"]
    # the belly layer ends at p = 0.3
    belly = np.array(limb.layers[2].thickness)
    s = np.array(limb.s)
    assert np.all(belly[s < 0.3 - 1e-5] == pytest.approx(0.001))
    assert np.all(belly[s > 0.3 + 1e-5] == 0.0)
    # conventions: brace from the centre line, string on the belly at the tip
    depth0 = float(limb.neutral_axis(0.0))
    assert bow.brace == pytest.approx(0.16 + 0.005 - depth0, abs=1e-12)
    assert bow.draw == pytest.approx(0.7 + 0.005 - depth0, abs=1e-12)
    t_tip = 0.001 + 0.008
    assert limb.thickness[-1] == pytest.approx(t_tip)
    assert limb.string_offset == pytest.approx(t_tip - float(limb.neutral_axis(1.0)))
    # the neutral axis: E-weighted centroid of the tip's glass + wood
    zt = (40e9 * 0.001 * 0.0005 + 12e9 * 0.008 * 0.005) / (40e9 * 0.001 + 12e9 * 0.008)
    assert float(limb.neutral_axis(1.0)) == pytest.approx(zt, rel=1e-9)
    assert limb.offset[-1] == pytest.approx(zt - depth0)
    # string, masses, damping
    assert bow.string.EA == pytest.approx(12 * 3500.0)
    assert bow.string.centre_mass == pytest.approx(0.002)
    assert limb.tip_mass == pytest.approx(0.004)
    assert bow.arrow.mass == pytest.approx(0.025)
    assert bow.material.damping == pytest.approx(0.05)
    rest = draw_curve(bow, points=3).string_rest_length
    assert bow.string.mass == pytest.approx(12 * 0.0005 * rest)
    # the width: VirtualBow's spline through its three points, at s/L
    f, _ = vio.monotone_spline([[0.0, 0.04], [0.5, 0.03], [1.0, 0.012]])
    assert limb.width_at(0.25) == pytest.approx(float(f(0.25)), rel=1e-4)


def test_read_reflex_arc_file():
    bow = vio.load(DATA / "vb_reflex_arc.bow")
    L, R = 0.85, 3.0
    # VirtualBow's radius > 0 bends away from the archer: reflex, bowlib's set < 0
    assert bow.limb.set == pytest.approx(-(1 - math.cos(L / R)) * R, rel=1e-12)
    assert bow.limb_length == pytest.approx(L)
    assert bow.handle == 0.0
    assert bow.brace == pytest.approx(0.15 - 0.01)       # minus half the 20 mm at the handle
    c = draw_curve(bow)
    assert c.draw_weight > 0 and c.stored_energy > 0


def round_trip_checks(bow, back, rel=2e-4):
    s = np.linspace(0, bow.limb_length, 97)
    assert EI(back, s) == pytest.approx(EI(bow, s), rel=rel)
    assert rhoA(back, s) == pytest.approx(rhoA(bow, s), rel=rel)
    for key in ("length", "handle", "brace", "draw"):
        assert getattr(back, key) == pytest.approx(getattr(bow, key), abs=1e-9), key
    assert back.limb.set == pytest.approx(bow.limb.set, abs=1e-9)
    assert back.string.mass == pytest.approx(bow.string.mass, rel=1e-9)
    assert back.limb.string_offset == pytest.approx(bow.limb.string_offset, abs=1e-9)
    assert back.arrow.mass == pytest.approx(bow.arrow.mass, rel=1e-12)
    assert back.string.centre_mass == pytest.approx(bow.string.centre_mass)
    assert back.limb.tip_mass == pytest.approx(bow.limb.tip_mass)
    assert back.material.damping == pytest.approx(bow.material.damping)
    a, b = draw_curve(bow), draw_curve(back)
    assert b.draw_weight == pytest.approx(a.draw_weight, rel=rel)
    assert b.stored_energy == pytest.approx(a.stored_energy, rel=rel)


@pytest.mark.parametrize("name", ["vb_two_layers.bow", "vb_reflex_arc.bow"])
def test_file_round_trip(name, tmp_path):
    bow = quiet(vio.load, DATA / name)
    path = tmp_path / name
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # nothing approximated: the design is VirtualBow's
        vio.dump(bow, path)
    back = vio.load(path)
    back = dataclasses.replace(back, name=bow.name)
    round_trip_checks(bow, back)
    assert [l.name for l in back.limb.layers] == [l.name for l in bow.limb.layers]
    assert len(json.loads(path.read_text())["materials"]) == len(
        json.loads((DATA / name).read_text())["materials"])
    # through bowlib's TOML too
    toml = bowlib.loads(bowlib.dumps(back))
    round_trip_checks(bow, toml)


@pytest.mark.parametrize("unit", [1.0, "L"])
def test_layered_design_round_trip(unit, tmp_path):
    bow = layered_kl().replace(limb=dict(set=1.0 * u.IN, tip_mass=20 * u.GR),
                               string=dict(EA=6000 * u.LBF, centre_mass=15 * u.GR),
                               material=dict(damping=0.03))
    ell = bow.limb_length if unit == "L" else 1.0
    data = quiet(vio.to_dict, bow, length_unit=ell)
    assert data["version"] == "0.9.1" and len(data["materials"]) == 3
    assert data["dimensions"]["handle_setback"] == 0.0
    back = vio.from_dict(data, "layered", length_unit=ell)
    # the exporter writes VirtualBow's conventions: the string on the belly, the back straight
    belly = float(bow.limb.thickness_at(1.0) - bow.limb.neutral_axis(1.0))
    assert back.limb.string_offset == pytest.approx(belly, abs=1e-9)
    once = back
    twice = vio.from_dict(vio.to_dict(once, length_unit=ell), "layered", length_unit=ell)
    round_trip_checks(once, twice)


def test_handle_angle_turns_the_limb():
    data = _file(dimensions__handle_angle=0.05)
    bow = vio.from_dict(data, "angled")
    flat = vio.from_dict(_file(), "flat")
    from bowlib.statics import discretise
    th = discretise(bow).theta0() - discretise(flat).theta0()
    assert th == pytest.approx(-0.05, abs=2e-4)       # every bar turned away from the archer
    d0 = float(flat.limb.neutral_axis(0.0))
    assert bow.handle == pytest.approx(flat.handle + 2 * d0 * math.sin(0.05))
    assert bow.brace == pytest.approx(0.15 - d0 * math.cos(0.05))


def test_rescale_is_the_length_unit():
    data = json.loads((DATA / "vb_two_layers.bow").read_text())
    L = vio.profile_length(data)
    scaled = vio.rescale(data, L)
    assert vio.profile_length(scaled) == pytest.approx(1.0)
    a = quiet(vio.from_dict, data, "a")
    b = quiet(vio.from_dict, scaled, "a", length_unit=L)
    round_trip_checks(a, b, rel=1e-9)


def test_export_says_what_it_approximates():
    with pytest.warns(UserWarning, match="ties the string on the belly"):
        data = vio.to_dict(KL)
    assert "belly" in data["comment"]
    back = vio.from_dict(data, "kl")
    assert back.limb.string_offset == pytest.approx(0.3 * u.IN)
    assert back.brace == pytest.approx(KL.brace)
    assert data["dimensions"]["brace_height"] == pytest.approx(KL.brace + 0.3 * u.IN)
    assert back.string.mass == pytest.approx(KL.string.mass)
    with pytest.raises(BowFileError, match=r"\[material\] hysteresis"):
        vio.to_dict(KL.replace(material=dict(hysteresis=0.05)))


def _file(**changes):
    data = json.loads((DATA / "vb_reflex_arc.bow").read_text())
    for path, value in changes.items():
        node = data
        keys = path.split("__")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        last = keys[-1]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return data


@pytest.mark.parametrize("changes, message", [
    ({"profile": [{"type": "spiral", "parameters": {"length": 0.8, "r_start": 0, "r_end": 2}}]},
     r"profile\[0\]: a spiral segment"),
    ({"profile": [{"type": "spline", "parameters": {"points": [[0.4, 0.0], [0.8, 0.05]]}}]},
     r"profile\[0\]: a spline segment"),
    ({"profile": [{"type": "line", "parameters": {"length": 0.4}},
                  {"type": "arc", "parameters": {"length": 0.4, "radius": 2.0}}]},
     r"profile\[1\]: a arc of curvature 0.5 1/m after line"),
    ({"profile": [{"type": "wiggle", "parameters": {}}]}, r"profile\[0\]: unknown segment type"),
    ({"dimensions__handle_angle": 0.3}, r"dimensions.handle_angle: 0.3 rad"),
    ({"version": "0.8"}, r"version: '0.8'; bowlib reads VirtualBow files of format 0.9"),
    ({"layers__0__material": 3}, r"layers\[0\].material: index 3 out of range"),
    ({"width": [[0.0, 0.03]]}, r"width: expected a list of at least two"),
    ({"string__n_strands": 0}, r"string.n_strands: expected a positive whole number"),
    ({"masses__arrow": -1.0}, r"masses.arrow: must be positive"),
    ({"dimensions__brace_height": "high"}, r"dimensions.brace_height: expected a finite number"),
])
def test_refused_with_a_clear_error(changes, message):
    with pytest.raises(vio.VirtualBowFileError, match=message):
        vio.from_dict(_file(**changes), "x")


def test_bad_json(tmp_path):
    path = tmp_path / "broken.bow"
    path.write_text("{ not json")
    with pytest.raises(vio.VirtualBowFileError, match="broken.bow: VirtualBow file is not valid JSON"):
        vio.load(path)


# --- python -m bowlib convert ----------------------------------------------------------------------

def test_convert_cli_round_trip(tmp_path, capsys):
    toml = tmp_path / "kl.toml"
    bowlib.dump(KL, toml)
    vb_file = tmp_path / "kl.bow"
    assert main(["convert", str(toml), str(vb_file)]) == 0
    err = capsys.readouterr().err
    assert "note:" in err and "belly" in err
    data = json.loads(vb_file.read_text())
    assert data["version"] == "0.9.1"
    back = tmp_path / "back.toml"
    assert main(["convert", str(vb_file), str(back), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["from"] == "VirtualBow" and out["to"] == "bowlib TOML"
    bow = bowlib.load(back)
    assert bow.limb.string_offset == pytest.approx(0.3 * u.IN)
    # --vb091-units: lengths in units of the working limb
    scaled = tmp_path / "kl091.bow"
    assert main(["convert", str(toml), str(scaled), "--vb091-units"]) == 0
    d2 = json.loads(scaled.read_text())
    assert vio.profile_length(d2) == pytest.approx(1.0)


def test_convert_cli_errors(tmp_path, capsys):
    assert main(["convert", str(DATA / "vb_reflex_arc.bow"), str(tmp_path / "x.txt")]) == 2
    assert "OUT" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "missing.bow"), str(tmp_path / "x.toml")]) == 2
    assert "cannot read VirtualBow file" in capsys.readouterr().err
    bad = tmp_path / "spiral.bow"
    bad.write_text(json.dumps(_file(profile=[{"type": "spiral", "parameters": {
        "length": 0.8, "r_start": 0, "r_end": 2}}])))
    assert main(["convert", str(bad), str(tmp_path / "x.toml")]) == 2
    err = capsys.readouterr().err
    assert "spiral" in err and err.count("\n") == 1


def test_toml_keys_offset_and_string_offset():
    bow = KL.replace(limb=dict(string_offset=0.25 * u.IN, offset=(0.0, 0.05 * u.IN, 0.1 * u.IN)))
    text = bowlib.dumps(bow)
    assert "string_offset_in = 0.25" in text and "offset_in = [0.0, 0.05, 0.1]" in text
    back = bowlib.loads(text)
    assert back.limb.string_offset == pytest.approx(bow.limb.string_offset)
    assert back.limb.offset == pytest.approx(bow.limb.offset)
    assert draw_curve(back).draw_weight == pytest.approx(draw_curve(bow).draw_weight, rel=1e-10)
    with pytest.raises(BowFileError, match=r"\[limb\] offset_in\[0\]: must be 0"):
        bowlib.loads(text.replace("offset_in = [0.0,", "offset_in = [0.1,"))
    with pytest.raises(BowFileError, match=r"\[limb\] offset_in: has 2 values but s has 3"):
        bowlib.loads(text.replace("offset_in = [0.0, 0.05, 0.1]", "offset_in = [0.0, 0.05]"))
    with pytest.raises(BowFileError, match=r"\[limb\] string_offset_in: must be a finite offset"):
        bowlib.loads(text.replace("string_offset_in = 0.25", "string_offset_in = 20.0"))


def test_commands_take_a_bow_file(capsys):
    assert main(["static", str(DATA / "vb_reflex_arc.bow"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    bow = vio.load(DATA / "vb_reflex_arc.bow")
    assert out["draw_weight_lbf"] == pytest.approx(draw_curve(bow).draw_weight / u.LBF, rel=1e-6)


def test_string_offset_jacobians():
    # the Newton systems' Jacobians with the string tied off the tip, against finite differences
    from bowlib.statics import _brace_system, _draw_system, discretise
    bow = KL.replace(limb=dict(string_offset=0.3 * u.IN, set=1.0 * u.IN))
    c = draw_curve(bow, points=9)
    chain = discretise(bow)
    q = np.append(c.theta[4], c.tension[4])
    for fun in (_draw_system(chain, float(c.draw[4]), 0.5 * c.string_rest_length, 9000 * u.LBF),
                _brace_system(chain, bow.brace)):
        _, J = fun(q)
        Jn = np.empty_like(J)
        for i in range(len(q)):
            dq = np.zeros_like(q)
            dq[i] = 1e-7
            Jn[:, i] = (fun(q + dq)[0] - fun(q - dq)[0]) / 2e-7
        assert np.max(np.abs(Jn - J)) < 1e-7 * np.max(np.abs(J))


def test_import_converges_with_the_stations(monkeypatch):
    # VirtualBow's splines sampled at 200 intervals: within 2e-6 of the finer sampling
    weights = []
    for n in (100, 200, 400):
        monkeypatch.setattr(vio, "STATIONS", n)
        weights.append(draw_curve(quiet(vio.load, DATA / "vb_two_layers.bow")).draw_weight)
    assert abs(weights[1] / weights[2] - 1) < 2e-6
    assert abs(weights[1] - weights[2]) < abs(weights[0] - weights[2])


def test_layered_bow_scales_to_a_draw_weight():
    from bowlib.statics import scale_to_draw_weight
    bow = scale_to_draw_weight(layered_kl(), 40 * u.LBF)
    assert draw_curve(bow).draw_weight == pytest.approx(40 * u.LBF, rel=1e-6)
    f = bow.limb.layers[1].thickness[0] / layered_kl().limb.layers[1].thickness[0]
    assert bow.limb.layers[0].thickness[0] == pytest.approx(0.05 * u.IN * f)
