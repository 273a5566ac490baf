"""The explorer: its designs, its figure (the book's static page), the live widget.

The widget is tested the way ipywidgets tests its own widgets: ``setup_test_comm()`` gives every
widget a ``DummyComm`` that records what the kernel sends to the front end, and a front end's
message (a slider released at a new value) is handed to the widget's ``_handle_msg``.
"""

import dataclasses
import io

import pytest

from bowlib import units as u
from bowlib.models import detailed
from bowlib.statics import draw_curve
from bowlib.paper.explorer import (FIGSIZE, ExplorerState, explorer, explorer_bow,
                                   explorer_figure, explorer_numbers)


def test_first_state_numbers():
    bow = explorer_bow(ExplorerState())
    curve = draw_curve(bow)
    shot = detailed.shoot(bow)
    assert round(float(bow.limb.thickness_at(0.0)) / u.IN, 3) == 0.632
    assert round(curve.draw_weight / u.LBF, 1) == 40.0
    assert round(curve.stored_energy / u.FTLB, 2) == 38.02
    assert round(100 * curve.full_draw_strain, 2) == 0.84
    assert round(shot.arrow_speed / u.FPS, 1) == pytest.approx(178.1, abs=0.05)
    assert round(shot.efficiency, 3) == pytest.approx(0.743, abs=0.0005)
    n = explorer_numbers(ExplorerState())
    assert (n["riser_thickness_in"], n["draw_weight_lbf"], n["stored_energy_ftlb"],
            n["max_strain_pct"], n["arrow_gr"]) == (0.632, 40.0, 38.02, 0.84, 400)
    assert n["speed_fps"] == pytest.approx(178.1, abs=0.05)
    assert n["efficiency"] == pytest.approx(0.743, abs=0.0005)


def test_thickness_target_and_constant_tiller():
    bow = explorer_bow(ExplorerState(target="thickness", thickness_in=0.5, tiller="constant"))
    assert bow.limb.thickness_rule == "table"
    assert bow.limb.thickness[0] == pytest.approx(0.5 * u.IN)
    arc = explorer_bow(ExplorerState(target="thickness", thickness_in=0.5))
    assert arc.limb.thickness_rule == "circular-arc"
    assert draw_curve(arc).draw_weight < draw_curve(bow).draw_weight


def test_hysteresis_slider_lowers_speed():
    base = explorer_bow(ExplorerState())
    lossy = explorer_bow(ExplorerState(hysteresis=0.1))
    assert lossy.material.hysteresis == 0.1
    assert detailed.shoot(lossy).arrow_speed < detailed.shoot(base).arrow_speed


def test_figure_fits_the_book_and_says_a_bad_design_in_words():
    fig = explorer_figure(ExplorerState(brace_in=30))
    assert "brace_in" in " ".join(t.get_text() for t in fig.texts)
    fig = explorer_figure(ExplorerState())
    # natural width at the inline dpi of 100: the book's ~700 px column, never shrunk
    assert fig.get_size_inches()[0] * 100 <= 700
    titles = " ".join([fig._suptitle.get_text()] + [ax.get_title() for ax in fig.axes])
    assert "178.1 ft/s" in titles and "40.0 lbf" in titles and "0.632 in" in titles


def test_state_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ExplorerState().length_in = 60


# --------------------------------------------------------------- the widget, front end simulated

@pytest.fixture
def comm():
    pytest.importorskip("ipywidgets")
    from ipywidgets.widgets.tests.utils import setup_test_comm, teardown_test_comm
    setup_test_comm()
    yield
    teardown_test_comm()


def _front_end_sets(widget, **state):
    """What the browser sends when the reader moves a control: a comm 'update' message."""
    widget._handle_msg({"content": {"data": {"method": "update", "state": state,
                                             "buffer_paths": []}}, "buffers": []})


def _front_end_selects(widget, option):
    """A dropdown or toggle in the browser sends the index of the chosen option."""
    _front_end_sets(widget, index=list(widget.options).index(option))


def _png_size(data: bytes):
    from PIL import Image
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return Image.open(io.BytesIO(data)).size


def _sent_images(image):
    """PNG buffers that the kernel sent to the front end for the Image widget."""
    sent = []
    for args, kwargs in image.comm.messages:
        data = kwargs.get("data", args[0] if args else {})
        if data.get("method") == "update" and "value" in data.get("buffer_paths", [["?"]])[0]:
            sent += [bytes(b) for b in kwargs.get("buffers", [])]
    return sent


def test_widget_opens_with_the_first_state(comm):
    from ipywidgets.widgets.tests.utils import DummyComm
    box = explorer()
    assert all(isinstance(w.comm, DummyComm) for w in [box, box.image, box.summary,
                                                        *box.controls.values()])
    assert set(box.controls) == {f.name for f in dataclasses.fields(ExplorerState)}
    assert box.state() == ExplorerState()
    assert _png_size(box.image.value) == (int(100 * FIGSIZE[0]), int(100 * FIGSIZE[1]))
    assert "178.1 ft/s" in box.summary.value and "40.0 lbf" in box.summary.value


def test_a_slider_released_in_the_browser_redraws(comm):
    box = explorer()
    first = box.image.value
    arrow = box.controls["arrow_gr"]
    assert arrow.description == "arrow [gr]"
    _front_end_sets(arrow, value=500.0)
    assert box.state().arrow_gr == 500.0
    assert "500 gr arrow" in box.summary.value
    assert box.image.value != first
    # the new figure went to the front end as the Image widget's state
    assert _sent_images(box.image)[-1] == box.image.value
    speed = explorer_numbers(ExplorerState(arrow_gr=500.0))["speed_fps"]
    assert f"{speed:.1f} ft/s" in box.summary.value
    assert speed < explorer_numbers(ExplorerState())["speed_fps"]


def test_thickness_target_wood_and_tiller_from_the_browser(comm):
    box = explorer()
    _front_end_selects(box.controls["target"], "thickness")
    _front_end_sets(box.controls["thickness_in"], value=0.55)
    _front_end_selects(box.controls["tiller"], "constant")
    _front_end_selects(box.controls["wood"], "hickory")
    want = ExplorerState(target="thickness", thickness_in=0.55, tiller="constant", wood="hickory")
    assert box.state() == want
    n = explorer_numbers(want)
    assert f"{n['draw_weight_lbf']:.1f} lbf" in box.summary.value
    assert "0.550 in" in box.summary.value


def test_a_design_that_cannot_be_made_says_why(comm, monkeypatch):
    from bowlib.paper import explorer as module
    assert "brace_in" in module.summary_html(ExplorerState(brace_in=30))
    box = explorer()
    real = module.explorer_bow

    def refuse(state):
        if state.length_in < 50:
            raise ValueError("[bow] length_in: too short for this handle")
        return real(state)
    monkeypatch.setattr(module, "explorer_bow", refuse)
    _front_end_sets(box.controls["length_in"], value=49.0)       # no traceback, the reason
    assert "no bow" in box.summary.value and "length_in" in box.summary.value
    assert _png_size(box.image.value)[0] == int(100 * FIGSIZE[0])
    _front_end_sets(box.controls["length_in"], value=72.0)       # and back
    assert "178.1 ft/s" in box.summary.value
