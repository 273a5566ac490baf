"""The explorer: ipywidgets that redraw the force-draw curve, the limb shapes and the arrow speed
of a trapezoidal straight-limbed bow as its design changes.

``explorer()`` returns the widget (use it in Jupyter); ``explorer_figure(ExplorerState())``
draws the same figure for a fixed design (the book's static HTML shows that first state).  The
figure is built from the functions of :mod:`bowlib.plots`, which the chapters use too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .. import units as u
from ..bow import Arrow, Bow, Limb, String, validate
from ..statics import draw_curve
from .designs import TIP_THICKNESS_FRACTION, WOODS, trapezoid

__all__ = ["ExplorerState", "explorer_bow", "explorer_figure", "explorer"]


@dataclass(frozen=True)
class ExplorerState:
    """One design of the explorer, in archers' units."""

    length_in: float = 72.0
    handle_in: float = 8.0
    riser_width_in: float = 1.5
    tip_width_in: float = 0.5
    tiller: str = "circular-arc"
    target: str = "draw weight"          # or "thickness"
    draw_weight_lbf: float = 40.0
    thickness_in: float = 0.6            # at the riser, when target == "thickness"
    wood: str = "yew"
    brace_in: float = 6.0
    draw_in: float = 28.0
    arrow_gr: float = 400.0
    string_gr: float = 105.0
    hysteresis: float = 0.0


def explorer_bow(state: ExplorerState) -> Bow:
    """The :class:`Bow` of an explorer state."""
    if state.target == "draw weight":
        bow = trapezoid(state.length_in, state.riser_width_in, state.tip_width_in, state.wood,
                        state.draw_weight_lbf, handle_in=state.handle_in,
                        brace_in=state.brace_in, draw_in=state.draw_in, tiller=state.tiller,
                        string_gr=state.string_gr, arrow_gr=state.arrow_gr)
    elif state.target == "thickness":
        t = state.thickness_in * u.IN
        w = (state.riser_width_in * u.IN, state.tip_width_in * u.IN)
        if state.tiller == "circular-arc":
            limb = Limb(s=(0.0, 1.0), width=w, thickness=None, thickness_rule="circular-arc",
                        thickness_at_handle=t, thickness_min=TIP_THICKNESS_FRACTION * t)
        else:
            limb = Limb(s=(0.0, 1.0), width=w, thickness=(t, t))
        bow = Bow(name="explorer", length=state.length_in * u.IN, handle=state.handle_in * u.IN,
                  brace=state.brace_in * u.IN, draw=state.draw_in * u.IN, limb=limb,
                  material=WOODS[state.wood].material(),
                  string=String(mass=state.string_gr * u.GR), arrow=Arrow(state.arrow_gr * u.GR))
        validate(bow)
    else:
        raise ValueError(f"target: expected 'draw weight' or 'thickness', got {state.target!r}")
    if state.hysteresis:
        bow = bow.replace(material=dict(hysteresis=state.hysteresis))
    return bow


def explorer_figure(state: ExplorerState, fig=None, model: str = "detailed"):
    """Force-draw curve, limb shapes and the arrow speed of ``state``; returns the figure."""
    import matplotlib.pyplot as plt

    from .. import models
    from ..plots import plot_draw_curve, plot_shapes

    if fig is None:
        fig = plt.figure(figsize=(10, 4.2))
    fig.clear()
    ax1, ax2 = fig.subplots(1, 2, width_ratios=(1.1, 1))
    try:
        bow = explorer_bow(state)
        curve = draw_curve(bow)
        shot = models.get(model).shoot(bow)
    except ValueError as exc:          # bad designs say why, in the figure
        ax1.set_axis_off()
        ax2.set_axis_off()
        fig.text(0.5, 0.5, f"no bow: {exc}", ha="center", va="center", wrap=True, color="C3")
        return fig
    plot_draw_curve(curve, ax=ax1)
    ax1.set_title(f"draw weight {curve.draw_weight / u.LBF:.1f} lbf, "
                  f"stored {curve.stored_energy / u.FTLB:.1f} ft-lb")
    ax1.grid(alpha=0.3)
    plot_shapes(curve, ax=ax2)
    ax2.set_title(f"{shot.arrow_mass / u.GR:.0f} gr arrow: {shot.arrow_speed / u.FPS:.1f} ft/s, "
                  f"efficiency {shot.efficiency:.2f}")
    t0 = float(bow.limb.thickness_at(0.0)) / u.IN
    fig.suptitle(f"{state.length_in:g} in {state.wood}, riser {state.riser_width_in:g} x "
                 f"{t0:.3f} in, max strain {100 * curve.full_draw_strain:.2f} %", fontsize=10)
    fig.tight_layout()
    return fig


def explorer(state: ExplorerState | None = None, model: str = "detailed"):
    """The interactive explorer (ipywidgets): sliders for the design, live figure."""
    import ipywidgets as W
    import matplotlib.pyplot as plt
    from IPython.display import display

    state = state or ExplorerState()
    style = {"description_width": "150px"}
    layout = W.Layout(width="420px")

    def slider(name, lo, hi, step, desc):
        return W.FloatSlider(value=getattr(state, name), min=lo, max=hi, step=step,
                             description=desc, style=style, layout=layout,
                             continuous_update=False)

    controls = {
        "length_in": slider("length_in", 48, 80, 1, "length [in]"),
        "handle_in": slider("handle_in", 0, 12, 0.5, "handle [in]"),
        "riser_width_in": slider("riser_width_in", 0.75, 3.0, 0.05, "width at riser [in]"),
        "tip_width_in": slider("tip_width_in", 0.25, 1.5, 0.05, "width at tip [in]"),
        "tiller": W.Dropdown(options=["circular-arc", "constant"], value=state.tiller,
                             description="tiller", style=style, layout=layout),
        "target": W.ToggleButtons(options=["draw weight", "thickness"], value=state.target,
                                  description="set by", style=style),
        "draw_weight_lbf": slider("draw_weight_lbf", 15, 80, 1, "draw weight [lbf]"),
        "thickness_in": slider("thickness_in", 0.25, 1.0, 0.005, "thickness at riser [in]"),
        "wood": W.Dropdown(options=sorted(WOODS), value=state.wood, description="wood",
                           style=style, layout=layout),
        "brace_in": slider("brace_in", 4, 9, 0.25, "brace height [in]"),
        "draw_in": slider("draw_in", 22, 32, 0.5, "draw length [in]"),
        "arrow_gr": slider("arrow_gr", 200, 800, 10, "arrow [gr]"),
        "string_gr": slider("string_gr", 40, 250, 5, "string [gr]"),
        "hysteresis": slider("hysteresis", 0.0, 0.3, 0.01, "internal friction H"),
    }
    out = W.Output()
    with out:
        fig = plt.figure(figsize=(10, 4.2))
        plt.close(fig)

    def redraw(*_):
        values = {k: w.value for k, w in controls.items()}
        new = dataclasses.replace(state, **values)
        explorer_figure(new, fig=fig, model=model)
        with out:
            out.clear_output(wait=True)
            display(fig)

    for w in controls.values():
        w.observe(redraw, names="value")
    redraw()
    return W.HBox([W.VBox(list(controls.values())), out])
