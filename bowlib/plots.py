"""Figures of the bow's geometry and statics.  Each takes ``ax=None`` and returns the axes, so
the book, the widgets and scripts share them."""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.patches import Rectangle

from . import limb as _limb
from . import units as u
from .bow import Bow
from .statics import DrawCurve

__all__ = ["plot_plan", "plot_profile", "plot_sections", "plot_draw_curve", "plot_shapes",
           "plot_tip_trajectory"]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots()
    return ax


def _whole_bow(bow: Bow, fn, n: int = 400):
    """Position along the whole bow [in] and fn(s) of the limb, mirrored, handle filled flat."""
    s = np.linspace(0.0, bow.limb_length, n)
    val = fn(s)
    y = (0.5 * bow.handle + s) / u.IN
    pos = np.concatenate((-y[::-1], y))
    return pos, np.concatenate((val[::-1], val))


def plot_plan(bow: Bow, ax=None):
    """Plan view of the limbs (width against position along the bow), the paper's Fig. 6."""
    ax = _axes(ax)
    pos, w = _whole_bow(bow, lambda s: bow.limb.width_at(s / bow.limb_length) / u.IN)
    for sign in (1, -1):
        ax.plot(pos[: len(pos) // 2], sign * w[: len(w) // 2] / 2, "C0")
        ax.plot(pos[len(pos) // 2:], sign * w[len(w) // 2:] / 2, "C0")
    h = bow.handle / 2 / u.IN
    ax.add_patch(Rectangle((-h, -w.max() / 2), 2 * h, w.max(), color="0.6",
                           label="rigid handle"))
    for x in (pos[0], pos[-1]):
        ax.plot([x, x], [-w[0] / 2, w[0] / 2], "C0")
    ax.set_xlabel("position along the bow [in]")
    ax.set_ylabel("width [in]")
    ax.set_ylim(-0.75 * w.max(), 0.75 * w.max())
    ax.legend(loc="lower right", fontsize="small")
    return ax


def plot_profile(bow: Bow, ax=None):
    """Thickness of the limb against arc length from the handle [in]."""
    ax = _axes(ax)
    s = np.linspace(0.0, bow.limb_length, 400)
    ax.plot(s / u.IN, _limb.thickness(bow, s) / u.IN, "C1")
    ax.set_xlabel("s, from the handle end [in]")
    ax.set_ylabel("thickness [in]")
    ax.set_ylim(bottom=0)
    return ax


def plot_sections(bow: Bow, ax=None, imperial: bool = False):
    """EI(s) and ρA(s) along the working limb (the stiffness/density part of Fig. 7), each
    relative to its value at the handle, so that both read on one axis; the legend gives the
    handle values (SI, or lbf in² and gr/in with ``imperial``).  The two curves are told apart by
    line style and markers: where the thickness is constant they coincide (both ∝ width)."""
    ax = _axes(ax)
    s = np.linspace(0.0, bow.limb_length, 401)
    ei, ra = _limb.EI(bow, s), _limb.rhoA(bow, s)
    if imperial:
        ei_text = f"{ei[0] / (u.LBF * u.IN**2):.0f} lbf in²"
        ra_text = f"{ra[0] / (u.GR / u.IN):.0f} gr/in"
    else:
        ei_text, ra_text = f"{ei[0]:.1f} N m²", f"{ra[0]:.3f} kg/m"
    ax.plot(s / u.IN, ei / ei[0], "C0-", lw=2.5, marker="o", markevery=(0, 50),
            label=f"EI(s) / EI(0),  EI(0) = {ei_text}")
    ax.plot(s / u.IN, ra / ra[0], "C3--", lw=1.5, marker="s", markevery=(25, 50), ms=5,
            label=f"ρA(s) / ρA(0),  ρA(0) = {ra_text}")
    ax.set_xlabel("s, from the handle end [in]")
    ax.set_ylabel("relative to the handle")
    ax.set_ylim(0, 1.15 * max(1.0, float(np.max(ei / ei[0])), float(np.max(ra / ra[0]))))
    ax.legend(loc="lower left", fontsize="small")
    return ax


def plot_draw_curve(curve: DrawCurve, ax=None, label: str | None = None, **kwargs):
    """Draw force against draw, brace to full draw."""
    ax = _axes(ax)
    ax.plot(curve.draw / u.IN, curve.force / u.LBF, label=label, **kwargs)
    ax.set_xlabel("draw [in]")
    ax.set_ylabel("draw force [lbf]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    if label:
        ax.legend()
    return ax


def plot_shapes(curve: DrawCurve, indices=None, ax=None, string: bool = True):
    """Limb (and string) shapes at several draw positions; the upper limb and its mirror."""
    ax = _axes(ax)
    if indices is None:
        indices = np.linspace(0, len(curve.draw) - 1, 5).round().astype(int)
    theta0 = curve.chain.theta0()
    un = curve.chain.nodes(theta0) / u.IN
    for sign in (1, -1):
        ax.plot(un[:, 0], sign * un[:, 1], color="0.7", lw=1,
                label="unstrung" if sign == 1 else None)
        ax.plot([0, 0], [sign * curve.chain.y0 / u.IN, 0], color="0.3", lw=4)
    cmap = matplotlib.colormaps["viridis"]
    for k, i in enumerate(indices):
        color = cmap(k / max(len(indices) - 1, 1))
        pts = curve.nodes(i) / u.IN
        b = curve.draw[i] / u.IN
        for sign in (1, -1):
            ax.plot(pts[:, 0], sign * pts[:, 1], color=color,
                    label=f"{b:.1f} in" if sign == 1 else None)
            if string:
                sx, sy = curve.chain.string_point(curve.theta[i])
                ax.plot([sx / u.IN, b], [sign * sy / u.IN, 0], color=color, lw=0.8, ls="--")
    ax.set_aspect("equal")
    ax.set_xlabel("x, toward the archer [in]")
    ax.set_ylabel("y, along the limb line [in]")
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), title="draw")
    return ax


def plot_tip_trajectory(curve: DrawCurve, ax=None, **kwargs):
    """Path of the limb tip from brace to full draw."""
    ax = _axes(ax)
    ax.plot(curve.tip[:, 0] / u.IN, curve.tip[:, 1] / u.IN, marker=".", **kwargs)
    ax.set_aspect("equal")
    ax.set_xlabel("tip x [in]")
    ax.set_ylabel("tip y [in]")
    return ax
