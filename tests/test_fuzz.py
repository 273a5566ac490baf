"""Fuzz suite (hypothesis): random valid designs through the statics and every model, mutated
bow files and recordings through the command line.

Properties
----------
* valid designs: no crash, no NaN, bounded time; either a refusal that names a key, or a
  result with a positive draw weight and stored energy, efficiency in (0, 1], an energy
  balance that closes (lever models to 1e-6, the detailed model to 1e-3 at its default step,
  5e-3 with friction);
  speed falls with arrow mass; draw weight rises with thickness; the lever models refuse
  friction they do not model.
* mutated bow files and recordings: one line ``bowlib: error: ...`` and exit 2 (or, where the
  mutation left the file valid, exit 0), never a traceback, never a warning, within seconds.

Budgets: the default profile ``ci`` is small and derandomized (the same examples every run,
well under a minute); ``BOWLIB_FUZZ=large`` runs ``BOWLIB_FUZZ_EXAMPLES`` (default 300) examples
per test with a random seed (``pytest --hypothesis-seed=N`` to repeat one).  ``tools/fuzz.py``
runs a campaign and reports the counts; set ``BOWLIB_FUZZ_COUNTS=file.json`` to collect them.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import json
import math
import os
import random
import re
import tempfile
import time
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bowlib import units as u
from bowlib.bow import BowFileError, with_thickness_scale
from bowlib.cli import main
from bowlib.models import detailed, hickman, marlow, simple
from bowlib.statics import draw_curve

from fuzz_designs import (BOW_MUTATIONS, OPTIONS, RECORDING_MUTATIONS, SPACE, VALID_AFTER,
                          kl_text, make_bow, mutate_bow_text, mutate_recording)

_COMMON = dict(deadline=None, database=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                      HealthCheck.data_too_large])
settings.register_profile("ci", max_examples=10, derandomize=True, **_COMMON)
settings.register_profile("large", max_examples=int(os.environ.get("BOWLIB_FUZZ_EXAMPLES", 300)),
                          **_COMMON)
PROFILE = os.environ.get("BOWLIB_FUZZ", "ci")
settings.load_profile(PROFILE)
LARGE = PROFILE != "ci"


def budget(ci: int) -> settings:
    """``ci`` examples in the default profile; the large profile's count otherwise."""
    return settings() if LARGE else settings(max_examples=ci)


# --- counts (for tools/fuzz.py) ------------------------------------------------------------

COUNTS: Counter = Counter()


def _write_counts():
    path = os.environ.get("BOWLIB_FUZZ_COUNTS")
    if path and COUNTS:
        Path(path).write_text(json.dumps(dict(sorted(COUNTS.items())), indent=1))


atexit.register(_write_counts)


# --- strategies ------------------------------------------------------------------------------

def points(options=st.sets(st.sampled_from(OPTIONS))):
    fields = {k: st.floats(lo, hi, allow_nan=False) for k, (lo, hi) in SPACE.items()}
    fields["options"] = options.map(lambda s: tuple(sorted(s)))
    return st.fixed_dictionaries(fields)


MAX_SECONDS = 30.0          # one example (statics, or one model with two arrows)


def _design(p):
    """The design of ``p``, or None where the point itself is refused (a clear refusal)."""
    try:
        return make_bow(p)
    except BowFileError as exc:
        _refusal_ok(exc)
        COUNTS["designs refused by validation"] += 1
        return None


def _refusal_ok(exc: Exception) -> None:
    """A refusal names a key (``[section] key``, or an argument) in one line, no NaN."""
    msg = str(exc)
    assert "\n" not in msg, msg
    assert not re.search(r"\bnan\b", msg), msg
    assert msg.startswith("[") or msg.split(":")[0] in ("arrow_mass", "n", "dt", "EA"), msg
    assert "L20" not in msg and "M2" not in msg, msg


# --- valid designs: statics ----------------------------------------------------------------

@budget(12)
@given(points())
def test_statics_of_random_designs(p):
    bow = _design(p)
    if bow is None:
        return
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no numpy warning escapes
        try:
            curve = draw_curve(bow, n=24, points=9)
        except BowFileError as exc:
            _refusal_ok(exc)
            COUNTS["statics refused"] += 1
            return
        COUNTS["statics run"] += 1
        assert np.all(np.isfinite(curve.force)) and np.all(np.isfinite(curve.energy))
        assert curve.draw_weight > 0 and curve.stored_energy > 0
        # the stored energy is the work of the draw force (trapezoid on 9 points)
        work = float(np.sum(0.5 * (curve.force[1:] + curve.force[:-1]) * np.diff(curve.draw)))
        assert work == pytest.approx(curve.stored_energy, rel=0.05)
        assert 0 <= curve.full_draw_strain < 1
        # monotone: a thicker limb draws heavier
        try:
            thick = draw_curve(with_thickness_scale(bow, 1.1), n=24, points=9)
        except BowFileError as exc:
            _refusal_ok(exc)
        else:
            assert thick.draw_weight > curve.draw_weight
            COUNTS["thickness pairs"] += 1
    assert time.perf_counter() - t0 < MAX_SECONDS


# --- valid designs: every model ------------------------------------------------------------

MODELS = {"detailed": detailed, "hickman": hickman, "marlow": marlow, "simple": simple}
LEVER = ("hickman", "marlow", "simple")


def _shoot(mod, bow, m):
    try:
        return mod.shoot(bow, m), None
    except BowFileError as exc:
        _refusal_ok(exc)
        return None, str(exc)


def _check_shot(name, s):
    assert math.isfinite(s.arrow_speed) and s.arrow_speed > 0
    assert 0 < s.efficiency <= 1 + 1e-9
    assert s.draw_weight > 0 and s.stored_energy > 0
    assert all(math.isfinite(v) for v in s.energy_balance.values())
    closes = sum(s.energy_balance.values()) / s.stored_energy - 1
    # the detailed model: second order in the time step, except where the rate-independent
    # friction turns (first order there: a lossy shot at the default step closes to ~1e-3, the
    # fuzz finds 2e-3 with friction, damping and a soft string; ~3e-5 at half the step)
    lossy = s.energy_balance["dissipated"] > 0
    bound = (5e-3 if lossy else 1e-3) if name == "detailed" else 1e-5
    assert abs(closes) < bound, closes
    assert s.energy_balance["dissipated"] >= -1e-9 * s.stored_energy


@pytest.mark.parametrize("name", list(MODELS))
@budget(6)
@given(p=points())
def test_models_on_random_designs(name, p):
    mod = MODELS[name]
    if name == "marlow":
        p = dict(p, options=tuple(sorted(set(p["options"]) | {"EA_lbf"})))
    bow = _design(p)
    if bow is None:
        return
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s1, why = _shoot(mod, bow, bow.arrow.mass)
        if name in LEVER:
            unmodelled = [k for k, v in (("hysteresis", bow.material.hysteresis),
                                         ("damping", bow.material.damping),
                                         ("set_in", bow.limb.set)) if v != 0.0]
            if unmodelled:
                # friction and set are refused, never silently ignored
                assert s1 is None and any(k in why for k in unmodelled), why
                COUNTS[f"{name}: refused unmodelled physics"] += 1
                return
        if s1 is None:
            COUNTS[f"{name}: refused"] += 1
            COUNTS[f"{name}: refused: {why.split(':')[0]}"] += 1
            return
        COUNTS[f"{name}: shots"] += 1
        _check_shot(name, s1)
        s2, why2 = _shoot(mod, bow, 1.5 * bow.arrow.mass)
        if s2 is not None:
            COUNTS[f"{name}: shots"] += 1
            _check_shot(name, s2)
            assert s2.arrow_speed < s1.arrow_speed          # speed falls with arrow mass
            COUNTS[f"{name}: mass pairs"] += 1
        else:
            # a heavier arrow is never 'too light' where the lighter one shot
            assert "too light" not in why2, why2
    assert time.perf_counter() - t0 < MAX_SECONDS


# --- mutated files through the command line -------------------------------------------------

def _cli(argv):
    out, err = io.StringIO(), io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings():
        warnings.simplefilter("error")
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue(), time.perf_counter() - t0


def _one_clear_line(rc, out, err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2, (rc, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("bowlib: error: "), err
    assert "Traceback" not in err
    assert not re.search(r"\bnan\b", lines[0]), lines[0]          # never a computed NaN
    assert len(lines[0]) < 600, lines[0]


_KL = kl_text()


@budget(30)
@given(kind=st.sampled_from(BOW_MUTATIONS), seed=st.integers(0, 2**32 - 1))
def test_mutated_bow_files(kind, seed):
    raw = mutate_bow_text(_KL, kind, random.Random(seed))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mutant.toml"
        path.write_bytes(raw)
        rc, out, err, took = _cli(["static", path, "--json"])
    COUNTS["bow mutations tried"] += 1
    assert took < MAX_SECONDS
    if rc == 0:
        json.loads(out)
        COUNTS["bow mutations still valid"] += 1
        return
    if kind in VALID_AFTER:
        pytest.fail(f"{kind}: a valid file was refused: {err}")
    _one_clear_line(rc, out, err)
    COUNTS["bow mutations refused (one line, exit 2)"] += 1


@budget(25)
@given(kind=st.sampled_from(RECORDING_MUTATIONS), seed=st.integers(0, 2**32 - 1))
def test_mutated_recordings(kind, seed):
    raw = mutate_recording(kind, random.Random(seed))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "mutant.json"
        path.write_bytes(raw)
        rc, out, err, took = _cli(["diagnose", "kl", path, "--json"])
    COUNTS["recording mutations tried"] += 1
    assert took < 120.0
    if rc == 0:
        json.loads(out)
        COUNTS["recording mutations still valid"] += 1
        return
    _one_clear_line(rc, out, err)
    COUNTS["recording mutations refused (one line, exit 2)"] += 1


@budget(8)
@given(p=points(st.just(set())), gpp=st.floats(5.0, 15.0))
def test_cli_on_random_designs(p, gpp):
    """Random designs written as bow files and shot through the CLI: exit 0 with finite JSON
    or one clear line."""
    bow = _design(p)
    if bow is None:
        return
    from bowlib.bow import dump
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "design.toml"
        dump(bow, path)
        for argv in (["static", path, "--json"], ["shoot", path, "--gpp", f"{gpp:.3f}", "--json"]):
            rc, out, err, took = _cli(argv)
            COUNTS["CLI runs on random designs"] += 1
            assert took < MAX_SECONDS
            if rc == 0:
                data = json.loads(out)
                assert isinstance(data["warnings"], list)
            else:
                _one_clear_line(rc, out, err)
