"""The chapter "bowlib and VirtualBow side by side": bowlib's numbers (live) beside VirtualBow's
(stored in book/data/virtualbow.json by python -m bowlib.check.virtualbow_runs).  VirtualBow is
not needed: its numbers are read from the file."""

import json
from pathlib import Path

import pytest

from bowlib.check import virtualbow_runs as runs

DATA = Path(__file__).resolve().parents[1] / "book" / "data" / "virtualbow.json"


@pytest.fixture(scope="module")
def tables():
    return runs.tables(json.loads(DATA.read_text()))


def test_statics_agree(tables):
    assert tables["statics"]["diff [%]"].abs().max() < 0.5
    assert tables["statics"]["diff E [%]"].abs().max() < 0.5


def test_speeds(tables):
    assert tables["arrows"]["diff [%]"].abs().max() < 2.0
    # the straight string: the heavier it is, the farther from VirtualBow's flexible string
    d = tables["strings"]["diff [%]"]
    assert abs(d.iloc[0]) < abs(d.iloc[-1]) < 5.0
    assert tables["tips"]["diff [%]"].abs().max() < 3.0


def test_width_defect(tables):
    d = tables["defect"]["too much [%]"]
    assert d.loc["KL"] == pytest.approx(9.7, abs=0.3)
    assert (d > 3.0).all()


def test_native_files_within_the_targets(tables):
    n = tables["native"]
    ours = [k for k in n.index if not k.startswith("test file")]
    assert n.loc[ours, "draw weight diff [%]"].abs().max() < 1.0
    assert n.loc[ours, "energy diff [%]"].abs().max() < 1.0
    assert n.loc[ours, "speed diff [%]"].abs().max() < 1.5
    assert n.loc[ours, "light string: speed diff [%]"].abs().max() < 1.0
    # the hand-written files: a layer ending abruptly (VirtualBow's elements average over it)
    assert n["draw weight diff [%]"].abs().max() < 2.0
    assert n["light string: speed diff [%]"].abs().max() < 2.0


def test_damping_laws(tables):
    d = tables["damping"]["loss [%]"]
    # VirtualBow's mass-proportional damping costs more speed than bowlib's Kelvin-Voigt
    assert 0 < d.iloc[0] < d.iloc[1]
    assert tables["refined"]["diff [%]"].abs().iloc[1] < tables["refined"]["diff [%]"].abs().iloc[0]


def test_small_version_of_the_runs_without_virtualbow():
    # the designs and files the runs use are built without VirtualBow
    files = runs.native_files()
    assert set(files) >= set(runs.native_designs())
    light = runs.light_string(files["layered"])
    assert light["string"]["strand_density"] == pytest.approx(
        runs.LIGHT_STRING * files["layered"]["string"]["strand_density"])
    with pytest.raises(FileNotFoundError):
        runs.load_vb(Path(__file__).parent)
