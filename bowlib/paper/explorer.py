"""The explorer: ipywidgets that redraw the force-draw curve, the limb shapes and the arrow speed
of a trapezoidal straight-limbed bow as its design changes.

``explorer()`` returns the widget (use it in Jupyter); ``explorer_figure(state)`` draws the same
figure for a fixed design and ``explorer_numbers(state)`` gives its numbers (the book's static
HTML shows a few such states).  The
figure is built from the functions of :mod:`bowlib.plots`, which the chapters use too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .. import units as u
from ..bow import Arrow, Bow, Limb, String, validate
from ..statics import draw_curve
from .designs import TIP_THICKNESS_FRACTION, WOODS, trapezoid

__all__ = ["ExplorerState", "explorer_bow", "explorer_numbers", "explorer_figure", "explorer"]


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


def explorer_numbers(state: ExplorerState, model: str = "detailed") -> dict:
    """What the explorer reports for ``state``, rounded as it prints them.

    Keys: ``riser_thickness_in``, ``draw_weight_lbf``, ``stored_energy_ftlb``,
    ``max_strain_pct``, ``arrow_gr``, ``speed_fps``, ``efficiency``.  A design that cannot be
    made raises ``ValueError`` naming the field.
    """
    from .. import models

    bow = explorer_bow(state)
    curve = draw_curve(bow)
    shot = models.get(model).shoot(bow)
    return dict(riser_thickness_in=round(float(bow.limb.thickness_at(0.0)) / u.IN, 3),
                draw_weight_lbf=round(curve.draw_weight / u.LBF, 1),
                stored_energy_ftlb=round(curve.stored_energy / u.FTLB, 2),
                max_strain_pct=round(100 * curve.full_draw_strain, 2),
                arrow_gr=round(shot.arrow_mass / u.GR, 0),
                speed_fps=round(shot.arrow_speed / u.FPS, 1),
                efficiency=round(shot.efficiency, 3),
                _curve=curve)


FIGSIZE = (7.0, 4.4)     # inches at 100 dpi: 700 px, the book's column


def explorer_figure(state: ExplorerState, fig=None, model: str = "detailed"):
    """Force-draw curve and limb shapes of ``state``, its numbers in the titles; returns the figure.

    A design that cannot be made says why in the figure, in place of the curves.
    """
    import matplotlib.pyplot as plt

    from ..plots import plot_draw_curve, plot_shapes

    if fig is None:
        fig = plt.figure(figsize=FIGSIZE)
    fig.clear()
    ax1, ax2 = fig.subplots(1, 2, width_ratios=(1.45, 1))
    try:
        n = explorer_numbers(state, model)
    except ValueError as exc:          # bad designs say why, in the figure
        ax1.set_axis_off()
        ax2.set_axis_off()
        fig.text(0.5, 0.5, f"no bow: {exc}", ha="center", va="center", wrap=True, color="C3")
        return fig
    curve = n["_curve"]
    plot_draw_curve(curve, ax=ax1)
    ax1.set_title(f"{n['draw_weight_lbf']:.1f} lbf at {state.draw_in:g} in, "
                  f"{n['stored_energy_ftlb']:.1f} ft-lb stored", fontsize=9)
    ax1.grid(alpha=0.3)
    plot_shapes(curve, ax=ax2)
    ax2.set_title("limb shapes", fontsize=9)
    leg = ax2.get_legend()
    if leg is not None:
        leg.set_title("draw")
        for t in leg.get_texts():
            t.set_fontsize(8)
    fig.suptitle(f"{state.length_in:g} in {state.wood}, riser {state.riser_width_in:g} x "
                 f"{n['riser_thickness_in']:.3f} in, max strain {n['max_strain_pct']:.2f} %\n"
                 f"{n['arrow_gr']:.0f} gr arrow: {n['speed_fps']:.1f} ft/s, "
                 f"efficiency {n['efficiency']:.2f} ({model} model)", fontsize=10)
    fig.tight_layout()
    return fig


def figure_png(fig) -> bytes:
    """The figure as PNG bytes at 100 dpi (its natural size in the book: <= 700 px wide)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def summary_html(state: ExplorerState, model: str = "detailed") -> str:
    """One line of numbers for the widget (or why the design cannot be made)."""
    import html

    try:
        n = explorer_numbers(state, model)
    except ValueError as exc:
        return f'<span style="color: #c0392b">no bow: {html.escape(str(exc))}</span>'
    return (f"riser thickness <b>{n['riser_thickness_in']:.3f} in</b>, draw weight "
            f"<b>{n['draw_weight_lbf']:.1f} lbf</b>, stored <b>{n['stored_energy_ftlb']:.2f} "
            f"ft-lb</b>, max strain <b>{n['max_strain_pct']:.2f} %</b>; "
            f"{n['arrow_gr']:.0f} gr arrow: <b>{n['speed_fps']:.1f} ft/s</b>, efficiency "
            f"<b>{n['efficiency']:.3f}</b>")


def explorer(state: ExplorerState | None = None, model: str = "detailed"):
    """The interactive explorer (ipywidgets): sliders for the design, live figure and numbers.

    Returns a ``VBox``: the controls in two columns, below them an ``Image`` (the figure as PNG
    at its natural 700 px, re-drawn on every change) and an ``HTML`` line of numbers.  The box's ``controls`` (a dict of
    the widgets by :class:`ExplorerState` field), ``image``, ``summary``, ``state()`` (the
    current design) and ``figure`` are there for scripts and tests.  The image is sent to the
    front end as widget state, so it needs no output capture and no inline backend.
    """
    import ipywidgets as W
    import matplotlib.pyplot as plt

    state = state or ExplorerState()
    style = {"description_width": "165px"}
    layout = W.Layout(width="430px")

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
    image = W.Image(format="png", layout=W.Layout(width=f"{int(100 * FIGSIZE[0])}px"))
    summary = W.HTML(layout=W.Layout(width=f"{int(100 * FIGSIZE[0])}px"))
    fig = plt.figure(figsize=FIGSIZE)
    plt.close(fig)                     # drawn only into the Image widget, never shown twice

    def current() -> ExplorerState:
        return dataclasses.replace(state, **{k: w.value for k, w in controls.items()})

    def redraw(*_):
        new = current()
        explorer_figure(new, fig=fig, model=model)
        image.value = figure_png(fig)
        summary.value = summary_html(new, model)

    for w in controls.values():
        w.observe(redraw, names="value")
    redraw()
    names = list(controls)
    half = (len(names) + 1) // 2        # two columns of controls above the full-size figure
    panel = W.HBox([W.VBox([controls[k] for k in names[:half]]),
                    W.VBox([controls[k] for k in names[half:]])])
    box = W.VBox([panel, image, summary])
    box.controls, box.image, box.summary, box.state, box.figure = (controls, image, summary,
                                                                    current, fig)
    return box
