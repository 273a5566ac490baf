"""The design atlas (bowlib.paper.atlas, chapter "A design atlas"): the cached file
book/data/atlas.json is the atlas of the current code (grid, model settings, spot checks against
direct shots), and the numbers the chapter quotes.  The atlas's code on a dask cluster is tested
in test_sweep_dask.py."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bowlib import units as u
from bowlib.models import detailed as d
from bowlib.models import flexible
from bowlib.paper import atlas
from bowlib.statics import draw_curve


@pytest.fixture(scope="module")
def data():
    return atlas.load_atlas()


@pytest.fixture(scope="module")
def A(data):
    return atlas.Atlas(data)


def test_file_is_small_and_the_full_grid(data):
    assert atlas.ATLAS_FILE.stat().st_size < 2e6
    assert data["axes"] == atlas.GRID.as_dict()
    assert data["fixed"]["arrow_gr"] == pytest.approx(400.0)
    assert {k: v for k, v in data["fixed"].items() if k != "arrow_gr"} == atlas.FIXED
    assert data["run"]["designs"] == atlas.GRID.designs >= 10_000
    assert data["run"]["limbs"] == atlas.GRID.limbs
    assert data["command"] == atlas.ATLAS_COMMAND
    assert data["run"]["workers"] == 2 and data["run"]["scheduler"] == "local"


def test_file_made_with_the_current_model_settings(data):
    """Fails when the detailed model's defaults (bars, integrator, string ...) change: then
    rebuild the file with atlas.ATLAS_COMMAND and re-execute book/atlas.ipynb."""
    assert atlas.stale_settings(data) == {}, f"rebuild: {atlas.ATLAS_COMMAND}"


def test_stale_settings_are_found(data):
    old = json.loads(json.dumps(data))
    old["settings"]["n"] = 8
    old["settings"]["string_defaults"]["EA"] = 1.0
    diff = atlas.stale_settings(old)
    assert set(diff) == {"string_defaults.EA"}        # n is compared as recorded
    old["settings"]["model"] = "simple"
    assert "model" in atlas.stale_settings(old)
    # the settings that change the results are recorded: the string model, the flexible
    # string's segments, the integrator's step, the static curve under each shot
    for group, key, was in (("detailed", "DEFAULT_STRING_MODEL", "straight"),
                            ("flexible", "DEFAULT_SEGMENTS", 4),
                            ("detailed", "DEFAULT_CFL", {"verlet": 1.0, "rk4": 2.2}),
                            ("detailed", "CURVE_POINTS", 9)):
        old = json.loads(json.dumps(data))
        old["settings"][group][key] = was
        assert atlas.stale_settings(old) == {f"{group}.{key}": (was, data["settings"][group][
            key])}


def test_only_settings_that_change_results_are_recorded(data, monkeypatch):
    """Caps on the input (bars, steps) refuse shots but do not change one that runs: a change
    of them does not make the file stale."""
    rec = data["settings"]
    assert rec["detailed"]["DEFAULT_STRING_MODEL"] == d.DEFAULT_STRING_MODEL == "flexible"
    assert rec["flexible"]["DEFAULT_SEGMENTS"] == flexible.DEFAULT_SEGMENTS
    assert {(g, k) for g in ("detailed", "flexible", "statics") for k in rec[g]} == set(
        atlas.RESULT_SETTINGS)
    for name in ("MAX_N", "MAX_STEPS", "MAX_TOTAL_STEPS", "LATE"):
        assert name not in rec["detailed"]
        monkeypatch.setattr(d, name, 2 * getattr(d, name))
    assert atlas.stale_settings(data) == {}
    monkeypatch.setattr(flexible, "DEFAULT_SEGMENTS", 2 * flexible.DEFAULT_SEGMENTS)
    assert set(atlas.stale_settings(data)) == {"flexible.DEFAULT_SEGMENTS"}


def test_arrays_complete(A, data):
    assert A.shape == atlas.GRID.shape
    assert A.limbs["strain"].shape == atlas.GRID.shape[:3]
    bad = np.argwhere(np.isnan(A.speed))
    assert len(bad) == len(data["errors"]) == data["run"]["designs"] - data["run"][
        "designs_made"]
    assert np.all(np.isnan(A.efficiency) == np.isnan(A.speed))
    assert np.all(np.isfinite(A.limbs["strain"]))
    assert np.allclose(A.limbs["draw_weight_lbf"], 40.0, atol=1e-3)
    ok = np.isfinite(A.efficiency)
    assert np.all((A.efficiency[ok] > 0.4) & (A.efficiency[ok] < 1.0))
    # a heavier string is slower for every design on the whole (least-squares slope), but
    # with the flexible string not at every 20 gr step: the string's waves (also with 16
    # segments or 32 bars) make 13 % of the steps a little faster, by at most 1.4 ft/s
    assert np.all(A.string_slope() > 0.3)
    dv = np.diff(A.speed, axis=3)
    assert np.mean(dv >= 0) == pytest.approx(0.134, abs=0.001)
    assert np.nanmax(dv) == pytest.approx(1.42, abs=0.005)


@pytest.mark.parametrize("point", [
    (62.0, 0.25, "constant", 100.0),          # the fastest with the maps' string
    (72.0, 0.5, "circular-arc", 100.0),       # the paper's bow
    (48.0, 1.5, "constant", 300.0),           # corners
    (80.0, 0.25, "circular-arc", 40.0),
])
def test_file_against_direct_shots(A, point):
    idx = A.index(*point)
    assert A.point(*idx) == dict(zip(("length_in", "tip_width_in", "tiller", "string_gr"),
                                     point))
    shot = d.shoot(atlas.design(*point), atlas.arrow_mass())
    assert A.speed[idx] == pytest.approx(shot.arrow_speed / u.FPS, abs=1e-3)
    assert A.efficiency[idx] == pytest.approx(shot.efficiency, abs=1e-5)
    # the limbs' statics are the exact statics' (statics.draw_curve's default bars), the
    # shot's stored energy the detailed model's own (its bars): within 0.5 %
    curve = draw_curve(atlas.design(*point))
    assert A.limbs["stored_energy_ftlb"][idx[:3]] == pytest.approx(
        curve.stored_energy / u.FTLB, abs=1e-4)
    assert A.limbs["strain"][idx[:3]] == pytest.approx(curve.full_draw_strain, abs=1e-6)
    assert shot.stored_energy == pytest.approx(curve.stored_energy, rel=5e-3)


def test_no_design_is_refused(data, A):
    """The straight string refused one design (its string goes slack and would strike the
    arrow again); the flexible string follows that and shoots every design."""
    assert data["errors"] == [] and data["run"]["designs_made"] == data["run"]["designs"]
    q = {"length_in": 80.0, "tip_width_in": 1.5, "tiller": "constant", "string_gr": 40.0}
    flex = d.shoot(atlas.design(**q), atlas.arrow_mass())
    (straight,) = d.shoot_many([atlas.design(**q)], [atlas.arrow_mass()], record=False,
                               errors="return", string_model="straight")
    assert A.speed[A.index(**q)] == pytest.approx(flex.arrow_speed / u.FPS, abs=1e-3)
    assert isinstance(straight, d.DynamicsError)
    assert "too light to separate cleanly" in str(straight)


def test_convergence(data):
    conv = data["convergence"]
    assert conv["n"] == [16, 32] and len(conv["points"]) == 12
    assert conv["max_diff_pct"] == pytest.approx(0.41, abs=0.01)
    assert conv["max_diff_pct"] < 0.5


# --- the chapter's numbers ---------------------------------------------------------------------

def test_chapter_speed_findings(A):
    best = A.best(string_gr=100.0)
    assert (best["length_in"], best["tip_width_in"], best["tiller"]) == (62.0, 0.25, "constant")
    assert best["speed_fps"] == pytest.approx(188.9, abs=0.05)
    assert best["strain"] == pytest.approx(0.01045, abs=5e-5)
    m = A.index(string_gr=100.0)[3]
    assert np.nanmin(A.speed[..., m]) == pytest.approx(154.4, abs=0.5)
    gain = A.tiller_gain(100.0)
    assert np.all(gain > 0)                             # constant thickness faster everywhere
    assert np.nanmin(gain) == pytest.approx(1.95, abs=0.05)
    assert np.nanmax(gain) == pytest.approx(15.2, abs=0.05)
    opt = {(q["tip_width_in"], q["tiller"]): q["fastest_length_in"]
           for q in A.optimum_lengths(100.0)}
    assert opt[(0.25, "circular-arc")] == 62.0 and opt[(1.5, "circular-arc")] == 55.0
    assert opt[(0.25, "constant")] == 62.0 and opt[(1.5, "constant")] == 58.0


def test_chapter_fair_comparison(A):
    i, j, k, m = A.index(72.0, 0.5, "circular-arc", 100.0)
    ref = A.limbs["strain"][i, j, k]
    assert ref == pytest.approx(0.0084, abs=5e-5)
    assert A.speed[i, j, k, m] == pytest.approx(178.2, abs=0.05)
    fair = A.best(string_gr=100.0, max_strain=ref)
    assert (fair["length_in"], fair["tip_width_in"], fair["tiller"]) == (76.0, 0.25,
                                                                          "constant")
    assert fair["speed_fps"] == pytest.approx(183.0, abs=0.05)
    assert fair["strain"] <= ref


def test_chapter_efficiency_and_string(A):
    best = A.best("efficiency", string_gr=100.0)
    assert best["length_in"] == 51.0 and best["efficiency"] == pytest.approx(0.896, abs=5e-4)
    slope = A.string_slope()
    assert np.nanmean(slope) == pytest.approx(0.62, abs=0.005)
    assert np.nanmin(slope) == pytest.approx(0.39, abs=0.005)
    assert np.nanmax(slope) == pytest.approx(0.78, abs=0.005)


def test_string_slope_and_crossover_helpers():
    """The Atlas helpers on a made-up atlas with known answers."""
    g = atlas.SMALL_GRID
    L, W = np.array(g.length_in), np.array(g.tip_width_in)
    S = np.array(g.string_gr)
    v = 200.0 - 0.05 * S[None, None, None, :] + np.zeros(g.shape)
    v[:, :, 1, :] += np.array([2.0, -2.0])[None, :, None]     # constant: +2 then -2 ft/s
    shots = {"arrow_speed_fps": v.tolist(), "efficiency": (0 * v + 0.8).tolist()}
    limbs = {"strain": np.full(g.shape[:3], 0.01).tolist()}
    fake = atlas.Atlas({"axes": g.as_dict(), "shots": shots, "limbs": limbs})
    assert np.allclose(fake.string_slope(), 0.5)
    assert fake.crossover_tip_in(60.0, string_gr=60.0) == pytest.approx(W.mean())
    assert np.isnan(atlas.Atlas({"axes": g.as_dict(), "shots": {
        "arrow_speed_fps": (v * 0 + 1).tolist(), "efficiency": shots["efficiency"]},
        "limbs": limbs}).crossover_tip_in(60.0, string_gr=60.0))
    assert L.size == 2
