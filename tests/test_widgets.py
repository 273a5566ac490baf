"""The explorer: its designs, its figure (the book's first state), the live widget."""

import dataclasses

import pytest

from bowlib import units as u
from bowlib.models import detailed
from bowlib.statics import draw_curve
from bowlib.paper.explorer import ExplorerState, explorer, explorer_bow, explorer_figure


def test_first_state_numbers():
    bow = explorer_bow(ExplorerState())
    curve = draw_curve(bow)
    shot = detailed.shoot(bow)
    assert round(float(bow.limb.thickness_at(0.0)) / u.IN, 3) == 0.632
    assert round(curve.draw_weight / u.LBF, 1) == 40.0
    assert round(curve.stored_energy / u.FTLB, 2) == 38.02
    assert round(100 * curve.full_draw_strain, 2) == 0.84
    assert round(shot.arrow_speed / u.FPS, 1) == pytest.approx(176.8, abs=0.05)
    assert round(shot.efficiency, 3) == pytest.approx(0.732, abs=0.0005)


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


def test_figure_shows_a_bad_design_in_words():
    fig = explorer_figure(ExplorerState(brace_in=30))
    assert "brace_in" in " ".join(t.get_text() for t in fig.texts)
    fig = explorer_figure(ExplorerState())
    titles = [ax.get_title() for ax in fig.axes]
    assert any("ft/s" in t for t in titles) and any("lbf" in t for t in titles)


def test_widget_redraws_on_a_slider_change(monkeypatch):
    import bowlib.paper.explorer as w
    seen = []
    monkeypatch.setattr(w, "explorer_figure", lambda state, fig=None, model="detailed":
                        seen.append(state))
    box = explorer()
    controls = box.children[0].children
    arrow = next(c for c in controls if c.description == "arrow [gr]")
    arrow.value = 500
    assert [s.arrow_gr for s in seen] == [400.0, 500.0]


def test_state_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ExplorerState().length_in = 60
