"""Sweeps on a dask.distributed cluster (issue 12, item 5): bowlib.sweep.sweep with a
LocalCluster's executor gives bit-identical results to a serial run, shows its progress, and
reports a shot that fails without giving up the sweep; the design atlas's code
(bowlib.paper.atlas) on the same cluster agrees with direct shots."""

from __future__ import annotations

import io
import math
from concurrent.futures import Executor, Future
from contextlib import redirect_stderr

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")
from distributed import LocalCluster, get_task_stream  # noqa: E402

from bowlib import units as u  # noqa: E402
from bowlib.bow import preset  # noqa: E402
from bowlib.cluster import local_cluster  # noqa: E402
from bowlib.models import detailed as d  # noqa: E402
from bowlib.paper import atlas  # noqa: E402
from bowlib.statics import draw_curve  # noqa: E402
from bowlib.sweep import sweep  # noqa: E402

# Kooi's straight string (the bow file's [string] model), not the detailed model's default
# flexible one: with it the light arrow is refused (the flexible string follows the slack
# string and its recontacts and shoots it), which tests the sweep's error reports.  The
# default string on the cluster is tested with the atlas's code (the last test).
KL = preset("kl").replace(string=dict(model="straight"))
DESIGNS = [KL, KL.replace(brace=7 * u.IN), KL.replace(length=66 * u.IN)]
LIGHT = 40 * u.GR                                   # too light for the KL bow: the string goes
ARROWS = [LIGHT, 385 * u.GR, 500 * u.GR]            # slack before it straightens
CHUNK = 2                                           # 9 shots -> 5 tasks
# Kooi's straight string: it refuses the light arrow (the flexible string, the default since
# issue 9, lets it leave the string early and shoots it)
STRAIGHT = dict(string_model="straight")


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of two single-threaded worker processes (the results cross process
    boundaries, pickled), no dashboard; closed at the end of the module."""
    with local_cluster(workers=2) as c:
        yield c


def test_local_cluster(client):
    assert isinstance(client.cluster, LocalCluster)
    assert len(client.scheduler_info()["workers"]) == 2
    info = client.scheduler_info()["workers"].values()
    assert all(w["nthreads"] == 1 for w in info)
    env = client.run(lambda: __import__("os").environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert set(env.values()) == {None}                 # glibc's default (see bowlib.cluster)
    with pytest.raises(ValueError, match="workers: must be at least 1"):
        with local_cluster(workers=0):
            pass


class SerialExecutor(Executor):
    """Runs each task at once, in this process: the serial reference."""

    def submit(self, fn, /, *args, **kwargs):
        f = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # pragma: no cover - passed on to the caller
            f.set_exception(exc)
        return f


@pytest.fixture(scope="module")
def on_cluster(client):
    """The sweep on the cluster (its stderr and the tasks the scheduler ran)."""
    err = io.StringIO()
    with get_task_stream(client) as ts, redirect_stderr(err):
        r = sweep(DESIGNS, ARROWS, executor=client.get_executor(), chunk=CHUNK, **STRAIGHT)
    return r, err.getvalue(), ts.data


@pytest.fixture(scope="module")
def serial():
    return sweep(DESIGNS, ARROWS, executor=SerialExecutor(), chunk=CHUNK, progress=False,
                 **STRAIGHT)


def test_the_cluster_ran_the_shots(on_cluster, client):
    _, _, tasks = on_cluster
    assert len(client.scheduler_info()["workers"]) == 2
    runs = [t for t in tasks if "_run_chunk" in t["key"]]
    assert len(runs) == math.ceil(len(DESIGNS) * len(ARROWS) / CHUNK)
    assert len({t["worker"] for t in runs}) >= 1


def test_bit_identical_to_the_serial_run(on_cluster, serial):
    r, _, _ = on_cluster
    for name in ("arrow_speed", "efficiency"):
        a, b = getattr(r, name), getattr(serial, name)
        assert a.shape == (3, 3)
        assert np.array_equal(a, b, equal_nan=True), name          # bit for bit
    assert np.array_equal(r.stored_energy, serial.stored_energy)
    assert np.array_equal(r.draw_weight, serial.draw_weight)
    assert r.errors == serial.errors
    # and both are the direct shots (a batch differs from one shot in the last bits only)
    for i, bow in enumerate(DESIGNS):
        for j, m in enumerate(ARROWS[1:], start=1):
            assert r.arrow_speed[i, j] == pytest.approx(d.shoot(bow, m, **STRAIGHT).arrow_speed,
                                                          rel=1e-12)


def test_progress_is_shown(on_cluster):
    _, err, _ = on_cluster
    assert err.startswith("\rsweep [")
    last = err.rstrip("\n").split("\r")[-1]
    assert last.startswith("sweep [" + "#" * 30 + "] 9/9 shots")
    assert err.endswith("\n")


def test_a_failed_shot_is_reported_and_the_sweep_goes_on(on_cluster):
    r, _, _ = on_cluster
    assert set(r.errors) == {(0, 0), (1, 0), (2, 0)}
    for msg in r.errors.values():
        assert msg.startswith("[arrow] mass_gr: the arrow (40 gr) is too light")
    assert np.all(np.isnan(r.arrow_speed[:, 0]))
    assert all(r.shots[i][0] is None for i in range(3))
    assert np.all(np.isfinite(r.arrow_speed[:, 1:]))                # the rest were shot
    assert np.all((r.efficiency[:, 1:] > 0.5) & (r.efficiency[:, 1:] < 1.0))


def test_small_atlas_on_the_cluster_matches_direct_shots(client):
    """The atlas's code on the test grid (16 designs), through the cluster, against designs
    built and shot one by one."""
    err = io.StringIO()
    with redirect_stderr(err):
        data = atlas.compute(atlas.SMALL_GRID, executor=client.get_executor())
    assert "limbs [" + "#" * 30 + "] 8/8" in err.getvalue()
    assert "] 16/16 shots" in err.getvalue()
    a = atlas.Atlas(data)
    g = atlas.SMALL_GRID
    assert a.shape == g.shape == (2, 2, 2, 2)
    assert data["run"]["designs"] == 16 and data["run"]["designs_made"] == 16
    assert data["errors"] == []
    arrow = atlas.arrow_mass()
    assert arrow == pytest.approx(400 * u.GR)
    for i, L in enumerate(g.length_in):
        for j, w in enumerate(g.tip_width_in):
            for k, t in enumerate(g.tiller):
                for m, s in enumerate(g.string_gr):
                    bow = atlas.design(L, w, t, s)
                    shot = d.shoot(bow, arrow)
                    assert a.speed[i, j, k, m] == pytest.approx(shot.arrow_speed / u.FPS,
                                                                abs=1e-3)
                    assert a.efficiency[i, j, k, m] == pytest.approx(shot.efficiency,
                                                                     abs=1e-5)
                curve = draw_curve(bow)
                lim = a.limbs
                assert lim["draw_weight_lbf"][i, j, k] == pytest.approx(40.0, abs=1e-3)
                assert lim["stored_energy_ftlb"][i, j, k] == pytest.approx(
                    curve.stored_energy / u.FTLB, abs=1e-4)
                assert lim["strain"][i, j, k] == pytest.approx(curve.full_draw_strain,
                                                               abs=1e-6)
    conv = data["convergence"]
    assert conv["n"] == [16, 32]
    assert 0 < conv["max_diff_pct"] < 0.5
    assert data["settings"] == atlas.model_settings()
    assert atlas.stale_settings(data) == {}
