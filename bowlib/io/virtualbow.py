"""VirtualBow 0.9.x ``.bow`` files: read them into a :class:`bowlib.Bow`, write a Bow as one.

VirtualBow (github.com/bow-simulation/virtualbow) is a finite-element bow simulator; its model files (``.bow``) are
JSON, SI units, with the keys listed in :data:`FILE_KEYS`.  ::

    from bowlib.io import virtualbow
    bow = virtualbow.load("my_design.bow")        # a bowlib.Bow, SI inside
    virtualbow.dump(bow, "back_again.bow")
    python -m bowlib convert my_design.bow my_design.toml     # and back, by the extensions

Conventions, and how they are converted
---------------------------------------
VirtualBow describes the limb by its *back*: the profile curve is the back line, the layers stack
from the back toward the belly, brace height and draw length are measured from ``y = 0``, the back
line at the handle moved by ``handle_setback``, and the string is tied to the *belly* surface at
the tip.  bowlib (Kooi's conventions) describes the limb by its centre line, the line that keeps
its length when the limb bends: the neutral axis.  On reading:

* **Section.**  The layers' heights and the width are tables on the relative position
  ``p = s/L`` that VirtualBow interpolates with monotone cubic splines (a layer is absent outside
  its table's range).  bowlib evaluates the same splines at 201 evenly spaced stations plus every
  table point (and either side of where a layer starts or ends) and keeps them as piecewise-linear
  tables of a layered limb (``[[limb.layers]]``); EI(s) is the exact stiffness of the layered
  rectangular section about its neutral axis, EI = w (I − S²/A) with A = Σ E_i h_i,
  S = Σ E_i h_i z_i, I = Σ E_i (h_i³/12 + h_i z_i²) (z_i: depth of layer i's centroid below the
  back) -- what VirtualBow's beam gives when its axial stiffness C_ee is eliminated,
  C_kk − C_ek²/C_ee -- and ρA(s) = w Σ ρ_i h_i.
* **The width defect of VirtualBow 0.9.1.**  ``ContinuousLimb::get_C`` evaluates the width
  table, defined on p = s/L, at the arc length s in metres, so VirtualBow 0.9.1 computes the
  stiffness of a limb that is not 1 m long and not of constant width from the wrong station
  (its mass per length is right).  bowlib reads a file as the design it means: the width at
  p = s/L everywhere.  (To make VirtualBow 0.9.1 compute that design, write the file in a length
  unit equal to the working limb: ``dump(bow, path, length_unit=bow.limb_length)``, and read such
  a file with ``load(path, length_unit=...)``.)
* **Centre line.**  The neutral axis lies at the depth d(s) = S/A below the back.  With a
  straight (or circular) back and a d(s) that changes along the limb, the centre line is the back
  moved by d(s): bowlib's ``[limb] offset_in`` = d(s) − d(0) (toward the string, perpendicular to
  the set arc), bar j of the chain along the chord of that line.  Its length is the profile's
  length (VirtualBow's beam keeps the neutral axis's length equal to the back's reference length).
* **Brace and draw.**  The centre line at the handle is ``d(0) − handle_setback`` behind
  VirtualBow's ``y = 0`` toward the archer, so bowlib's brace height and draw length are
  VirtualBow's plus ``handle_setback − d(0)``.
* **String.**  Tied on the belly at the tip: ``[limb] string_offset_in = t(L) − d(L)`` (t the
  total thickness), perpendicular to the limb.  EA = ``strand_stiffness × n_strands``; its mass
  is ``strand_density × n_strands`` times the string's rest length, which bowlib's own bracing
  gives (VirtualBow computes it the same way; the difference is the brace height's accuracy).
* **Profile.**  A straight line or one circular arc (several ``line`` or ``arc`` segments of
  one curvature are joined): VirtualBow's positive curvature bends the limb away from the archer
  (reflex), so ``[limb] set_in`` is the tip offset of the arc of radius −R and the profile's
  length.  Spirals, splines, or lines and arcs mixed are refused with an error naming the
  segment: bowlib's unstrung limb is straight or one circular arc (plus the offset table).
* **Handle angle.**  The limb leaves the handle turned by ``handle_angle`` (> 0 away from the
  archer): the centre line's offset table gains −tan(angle)·s (the chain's bars turn by the
  angle, to second order in the angle and the layers' taper), its root moves with the back's
  (``[bow] handle`` grows by 2 d(0) sin(angle), the brace shift is ``handle_setback −
  d(0) cos(angle)``).  Angles beyond 0.2 rad are refused.
* **Masses.**  ``arrow`` → ``[arrow] mass``; ``string_center`` → ``[string] centre_mass``;
  ``limb_tip`` and ``string_tip`` → ``[limb] tip_mass`` (a mass on the string where it is tied
  moves with the tip).
* **Damping.**  ``damping_ratio_limbs`` → ``[material] damping``: the same definition (ratio of
  the first mode of the unbraced limb), but VirtualBow's damping forces act on the nodes'
  absolute velocities while bowlib's are Kelvin–Voigt (strain rate); ``damping_ratio_string``
  has no bowlib counterpart (the string is undamped): a nonzero value is dropped with a warning.
* **Settings** (element counts, time step, sampling) are the solver's, not the design's, and are
  not read; ``arrow_clamp_force`` (bowlib's arrow leaves when the string's push on it ends) is
  dropped with a warning when nonzero.

Writing is the inverse: one material and one layer for a bowlib material and thickness table,
one material per layer of a layered limb, the tables at 201 stations (plus the table points) so
that VirtualBow's splines follow bowlib's piecewise-linear tables, the back as the line or arc of
``set`` (its length the working limb's) turned at the handle by the ``handle_angle`` that brings
VirtualBow's centre line (the back moved by d(s)) closest to bowlib's in the least-squares sense,
``handle_setback = 0``, brace and draw plus d(0)·cos(angle), one strand of stiffness EA (1e7 N
for bowlib's inextensible string), the strand density from the string's rest length in the
written design.  VirtualBow ties the string on the belly and its profile is the back: a bowlib
design whose string is tied elsewhere (``string_offset`` ≠ t(L) − d(L), e.g. Kooi's convention,
on the centre line) or whose centre line is not a turned back moved by d(s) (e.g. a homogeneous
limb of strongly varying thickness with a straight centre line) can only be approximated: the
file then holds the nearest design VirtualBow can describe, and :func:`to_dict` says how far off
it is (a :class:`UserWarning`, and the file's ``comment``).  A file read from VirtualBow is
written back as it was (up to the tables' resampling).
A limb with hysteresis (no VirtualBow counterpart) is refused.

Only VirtualBow files of format 0.9 and 0.9.1 are read (``"version"``); older files can be
converted by opening and saving them in VirtualBow.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import units as u
from ..bow import (Arrow, Bow, BowFileError, Layer, Material, String, layered_limb,
                   layered_reference, validate)

__all__ = ["VirtualBowFileError", "FILE_KEYS", "load", "loads", "from_dict", "dump", "dumps",
           "to_dict", "monotone_spline", "rescale", "profile_length", "STATIONS",
           "EA_INEXTENSIBLE"]

STATIONS = 200            # intervals of the evenly spaced stations (read and written)
EA_INEXTENSIBLE = 1.0e7   # N: the strand stiffness written for bowlib's inextensible string
FORMATS = ("0.9", "0.9.1")      # read: these (and any 0.9.x)
WRITE_VERSION = "0.9.1"


class VirtualBowFileError(BowFileError):
    """A VirtualBow file bowlib cannot read; the message names the entry and what is wrong."""


@dataclass(frozen=True)
class VBKey:
    """One entry of a VirtualBow 0.9.x model file and what bowlib does with it."""

    key: str
    unit: str
    meaning: str


FILE_KEYS: tuple[VBKey, ...] = (
    VBKey("version", "", "file format; bowlib reads \"0.9\" and \"0.9.1\", writes \"0.9.1\""),
    VBKey("comment", "", "free text; written: the bowlib design's name and any approximation"),
    VBKey("settings.*", "", "solver settings (elements, draw steps, time step, sampling); not "
          "read, written with VirtualBow's defaults unless given"),
    VBKey("settings.arrow_clamp_force", "N", "force needed to pull the arrow off the string; "
          "bowlib has none (dropped with a warning when > 0); written 0"),
    VBKey("materials[i].name, .color", "", "the material's name (a layer's name in bowlib if "
          "the layer has none) and colour"),
    VBKey("materials[i].rho", "kg/m^3", "density -> the layer's density"),
    VBKey("materials[i].E", "Pa", "modulus of elasticity -> the layer's E"),
    VBKey("dimensions.brace_height", "m", "from y = 0 (back at the handle + handle_setback) -> "
          "[bow] brace = brace_height + handle_setback - d(0)"),
    VBKey("dimensions.draw_length", "m", "measured like the brace -> [bow] draw likewise"),
    VBKey("dimensions.handle_length", "m", "-> [bow] handle; [bow] length = handle + 2 L"),
    VBKey("dimensions.handle_setback", "m", "moves y = 0 from the back at the handle"),
    VBKey("dimensions.handle_angle", "rad", "the limb's angle at the handle (> 0 away from the "
          "archer) -> [limb] offset_in gains -tan(angle) s; at most 0.2 rad; written: the turn "
          "that fits VirtualBow's centre line to bowlib's"),
    VBKey("profile[i]", "", "the back line: {type: line, parameters: {length}} or {type: arc, "
          "parameters: {length, radius}} segments of one curvature (radius > 0 bends away from "
          "the archer: reflex) -> the working limb's length L and [limb] set; spiral and spline "
          "refused"),
    VBKey("width", "m", "[[p, w], ...] on p = s/L, monotone cubic spline -> [limb] s, width"),
    VBKey("layers[i].name", "", "the layer's name"),
    VBKey("layers[i].material", "", "index into materials"),
    VBKey("layers[i].height", "m", "[[p, h], ...], monotone cubic spline on its range of p, "
          "absent outside -> [[limb.layers]] thickness; layers[0] is the back"),
    VBKey("string.strand_stiffness", "N", "per strand; x n_strands -> [string] EA"),
    VBKey("string.strand_density", "kg/m", "per strand; x n_strands x rest length -> "
          "[string] mass"),
    VBKey("string.n_strands", "", "number of strands"),
    VBKey("masses.arrow", "kg", "-> [arrow] mass"),
    VBKey("masses.string_center", "kg", "-> [string] centre_mass"),
    VBKey("masses.string_tip", "kg", "-> added to [limb] tip_mass"),
    VBKey("masses.limb_tip", "kg", "-> [limb] tip_mass"),
    VBKey("damping.damping_ratio_limbs", "", "-> [material] damping (first mode of the "
          "unbraced limb)"),
    VBKey("damping.damping_ratio_string", "", "not modelled by bowlib (dropped with a warning "
          "when > 0); written 0"),
)

DEFAULT_SETTINGS = {"n_limb_elements": 20, "n_string_elements": 25, "n_draw_steps": 150,
                    "arrow_clamp_force": 0.0, "time_span_factor": 1.5,
                    "time_step_factor": 0.2, "sampling_rate": 1e4}


# --- VirtualBow's monotone cubic spline ---------------------------------------------------------

def monotone_spline(points: Any, where: str = "table"):
    """The interpolant VirtualBow 0.9.x uses for its width and height tables: a C2 cubic spline
    (natural ends) whose slopes are then limited to keep each interval monotone (no overshoot).
    ``points``: [[x, y], ...].  Returns a function of x (extrapolating past the ends, as
    VirtualBow does) and the range (x_min, x_max)."""
    x, y = _table(points, where)
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    if np.any(np.diff(x) <= 0):
        raise VirtualBowFileError(f"{where}: the positions must be distinct")
    n = len(x)
    dx = np.diff(x)
    delta = np.diff(y) / dx
    # tridiagonal system for the slopes (C2, natural ends), as VirtualBow's CubicSpline
    A = np.zeros((n, n))
    r = np.zeros(n)
    for i in range(1, n - 1):
        A[i, i - 1] = dx[i]
        A[i, i] = 2.0 * (dx[i] + dx[i - 1])
        A[i, i + 1] = dx[i - 1]
        r[i] = 3.0 * (delta[i] * dx[i - 1] + delta[i - 1] * dx[i])
    A[0, 0], A[0, 1], r[0] = 4.0, 2.0, 6.0 * delta[0]
    A[n - 1, n - 2], A[n - 1, n - 1], r[n - 1] = 2.0, 4.0, 6.0 * delta[-1]
    m = np.linalg.solve(A, r)
    for i in range(n - 1):
        d = delta[i]
        if np.sign(m[i]) != np.sign(d):
            m[i] = 0.0
        if np.sign(m[i + 1]) != np.sign(d):
            m[i + 1] = 0.0
        if d != 0.0:
            a, b = m[i] / d, m[i + 1] / d
            if a * a + b * b > 9.0:
                tau = 3.0 / math.hypot(a, b)
                m[i], m[i + 1] = tau * a * d, tau * b * d

    def f(arg):
        arg = np.asarray(arg, dtype=float)
        i = np.clip(np.searchsorted(x, arg, side="right") - 1, 0, n - 2)
        h = dx[i]
        t = (arg - x[i]) / h
        h00 = 2 * t ** 3 - 3 * t ** 2 + 1
        h10 = t ** 3 - 2 * t ** 2 + t
        h01 = -2 * t ** 3 + 3 * t ** 2
        h11 = t ** 3 - t ** 2
        return h00 * y[i] + h10 * h * m[i] + h01 * y[i + 1] + h11 * h * m[i + 1]

    return f, (float(x[0]), float(x[-1]))


def _table(points: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    if not isinstance(points, list) or len(points) < 2:
        raise VirtualBowFileError(f"{where}: expected a list of at least two [position, value] "
                                  f"pairs, got {_short(points)}")
    xs, ys = [], []
    for i, pt in enumerate(points):
        if (not isinstance(pt, list) or len(pt) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pt)
                or not all(math.isfinite(v) for v in pt)):
            raise VirtualBowFileError(f"{where}[{i}]: expected a [position, value] pair of "
                                      f"finite numbers, got {_short(pt)}")
        xs.append(float(pt[0]))
        ys.append(float(pt[1]))
    return np.array(xs), np.array(ys)


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# --- reading -------------------------------------------------------------------------------------

def _get(data: dict, path: str, kind: str = "number", *, positive: bool = False,
         nonneg: bool = False, default: Any = None) -> Any:
    node: Any = data
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            if default is not None:
                return default
            raise VirtualBowFileError(f"{path}: missing")
        node = node[part]
    if kind == "number":
        if isinstance(node, bool) or not isinstance(node, (int, float)) or not math.isfinite(node):
            raise VirtualBowFileError(f"{path}: expected a finite number, got {_short(node)}")
        node = float(node)
        if positive and not node > 0:
            raise VirtualBowFileError(f"{path}: must be positive, got {node:g}")
        if nonneg and node < 0:
            raise VirtualBowFileError(f"{path}: must not be negative, got {node:g}")
    elif kind == "int":
        if isinstance(node, bool) or not isinstance(node, int) or node < 1:
            raise VirtualBowFileError(f"{path}: expected a positive whole number, got "
                                      f"{_short(node)}")
    return node


def _profile(data: dict, ell: float) -> tuple[float, float]:
    """Length [m] and curvature [1/m] (VirtualBow's sign: > 0 bends toward +y, away from the
    archer) of the profile, which must be one line or one circular arc."""
    segs = data.get("profile")
    if not isinstance(segs, list) or not segs:
        raise VirtualBowFileError("profile: expected a list of one or more segments")
    total = 0.0
    kappas = []
    for i, seg in enumerate(segs):
        where = f"profile[{i}]"
        if not isinstance(seg, dict) or "type" not in seg:
            raise VirtualBowFileError(f"{where}: expected a segment {{type, parameters}}, got "
                                      f"{_short(seg)}")
        kind = seg["type"]
        par = seg.get("parameters", {})
        if kind in ("spiral", "spline"):
            raise VirtualBowFileError(
                f"{where}: a {kind} segment; bowlib models a limb whose back is a straight line "
                f"or one circular arc (line or arc segments of one curvature)")
        if kind not in ("line", "arc"):
            raise VirtualBowFileError(f"{where}: unknown segment type {_short(kind)}")
        if not isinstance(par, dict):
            raise VirtualBowFileError(f"{where}.parameters: expected a table")
        length = _get({"p": par}, "p.length", positive=True) * ell
        kappa = 0.0
        if kind == "arc":
            radius = _get({"p": par}, "p.radius") * ell
            kappa = 0.0 if radius == 0.0 else 1.0 / radius
        total += length
        kappas.append((i, kind, kappa))
    k0 = kappas[0][2]
    for i, kind, kappa in kappas[1:]:
        if not math.isclose(kappa, k0, rel_tol=1e-9, abs_tol=1e-12):
            raise VirtualBowFileError(
                f"profile[{i}]: a {kind} of curvature {kappa:.6g} 1/m after "
                f"{kappas[0][1]} of curvature {k0:.6g} 1/m; bowlib models a back that is one "
                f"straight line or one circular arc")
    if abs(k0) * total >= math.pi:
        raise VirtualBowFileError(f"profile: the arc turns by {abs(k0) * total:.2f} rad; bowlib "
                                  f"models arcs of less than a half circle")
    return total, k0


def _stations(extra: list[float]) -> np.ndarray:
    ps = set(np.linspace(0.0, 1.0, STATIONS + 1).round(12).tolist())
    ps.update(p for p in extra if 0.0 <= p <= 1.0)
    ps = np.array(sorted(ps))
    keep = np.concatenate([[True], np.diff(ps) > 1e-9])
    return ps[keep]


def from_dict(data: dict, name: str = "virtualbow", *, length_unit: float = 1.0,
              warn: bool = True) -> Bow:
    """A :class:`Bow` from a parsed VirtualBow 0.9.x model (see the module's docstring).
    ``length_unit`` [m]: the file's unit of length (1 for SI; a file written in the unit of its
    working limb's length works round VirtualBow 0.9.1's width defect)."""
    from ..statics import draw_curve
    if not isinstance(data, dict):
        raise VirtualBowFileError("VirtualBow file: expected a JSON object")
    if not (math.isfinite(length_unit) and length_unit > 0):
        raise VirtualBowFileError(f"length_unit: must be positive, got {length_unit!r}")
    ell = float(length_unit)
    version = data.get("version")
    if not (isinstance(version, str) and re.fullmatch(r"0\.9(\.\d+)?", version)):
        if "meta" in data or version is not None:
            got = version if version is not None else data.get("meta", {}).get("version")
            raise VirtualBowFileError(
                f"version: {_short(got)}; bowlib reads VirtualBow files of format 0.9 and "
                f"0.9.1 (open and save older ones in VirtualBow 0.9)")
        raise VirtualBowFileError("version: missing; not a VirtualBow 0.9.x model file")
    notes = []

    # dimensions
    brace = _get(data, "dimensions.brace_height", positive=True) * ell
    draw = _get(data, "dimensions.draw_length", positive=True) * ell
    handle = _get(data, "dimensions.handle_length", nonneg=True) * ell
    setback = _get(data, "dimensions.handle_setback", default=0.0) * ell
    angle = _get(data, "dimensions.handle_angle", default=0.0)
    if abs(angle) > 0.2:
        raise VirtualBowFileError(
            f"dimensions.handle_angle: {angle:g} rad; bowlib models limbs that leave the handle "
            f"within 0.2 rad of the limb line")
    if draw <= brace:
        raise VirtualBowFileError("dimensions.draw_length: must be greater than brace_height")
    L, kappa_vb = _profile(data, ell)

    # materials and layers
    mats = data.get("materials")
    if not isinstance(mats, list) or not mats:
        raise VirtualBowFileError("materials: expected a list of one or more materials")
    materials = []
    for i, m in enumerate(mats):
        if not isinstance(m, dict):
            raise VirtualBowFileError(f"materials[{i}]: expected a table")
        materials.append((str(m.get("name", f"material {i + 1}")),
                          _get({"m": m}, "m.E", positive=True) / ell
                          if "E" in m else _missing(f"materials[{i}].E"),
                          _get({"m": m}, "m.rho", positive=True) / ell ** 3
                          if "rho" in m else _missing(f"materials[{i}].rho")))
    layers_in = data.get("layers")
    if not isinstance(layers_in, list) or not layers_in:
        raise VirtualBowFileError("layers: expected a list of one or more layers")
    width_f, (w_lo, w_hi) = monotone_spline(_get(data, "width", "table"), "width")
    args = [float(p) for p, _ in data["width"]]
    layer_fs = []
    for i, layer in enumerate(layers_in):
        where = f"layers[{i}]"
        if not isinstance(layer, dict):
            raise VirtualBowFileError(f"{where}: expected a table")
        idx = layer.get("material", 0)
        if isinstance(idx, bool) or not isinstance(idx, int) or not 0 <= idx < len(materials):
            raise VirtualBowFileError(f"{where}.material: index {_short(idx)} out of range "
                                      f"(there are {len(materials)} materials)")
        if "height" not in layer:
            raise VirtualBowFileError(f"{where}.height: missing")
        f, (lo, hi) = monotone_spline(layer["height"], f"{where}.height")
        _, hs = _table(layer["height"], f"{where}.height")
        if np.any(hs < 0):
            raise VirtualBowFileError(f"{where}.height: must not be negative")
        layer_fs.append((str(layer.get("name", f"layer {i + 1}")), idx, f, lo, hi))
        args += [float(p) for p, _ in layer["height"]]
        for edge in (lo, hi):
            if 0.0 < edge < 1.0:
                args += [edge - 1e-6, edge + 1e-6]
    ps = _stations(args)
    width = width_f(ps) * ell
    if np.any(width <= 0):
        i = int(np.argmax(width <= 0))
        raise VirtualBowFileError(f"width: not positive at p = {ps[i]:.4g} "
                                  f"({width[i]:.4g} m)")
    layers = []
    eps = 1e-8          # VirtualBow's out-of-range tolerance
    for name_l, idx, f, lo, hi in layer_fs:
        inside = (ps + eps >= lo) & (ps - eps <= hi)
        h = np.where(inside, np.maximum(f(ps), 0.0), 0.0) * ell
        mname, E, rho = materials[idx]
        layers.append(Layer(name=f"{name_l} ({mname})" if mname and mname != name_l else name_l,
                            E=E, density=rho, thickness=tuple(float(v) for v in h)))
    total = np.sum([layer.thickness for layer in layers], axis=0)
    if np.any(total <= 0):
        i = int(np.argmax(total <= 0))
        raise VirtualBowFileError(f"layers: the limb has no thickness at p = {ps[i]:.4g}")

    # string
    n_str = _get(data, "string.n_strands", "int")
    EA = _get(data, "string.strand_stiffness", positive=True) * ell * n_str
    rho_str = _get(data, "string.strand_density", positive=True) / ell * n_str
    # masses, damping, settings
    m_arrow = _get(data, "masses.arrow", positive=True)
    m_centre = _get(data, "masses.string_center", nonneg=True, default=0.0)
    m_stip = _get(data, "masses.string_tip", nonneg=True, default=0.0)
    m_ltip = _get(data, "masses.limb_tip", nonneg=True, default=0.0)
    zeta = _get(data, "damping.damping_ratio_limbs", nonneg=True, default=0.0)
    if zeta >= 1.0:
        raise VirtualBowFileError(f"damping.damping_ratio_limbs: must be below 1, got {zeta:g}")
    zeta_s = _get(data, "damping.damping_ratio_string", nonneg=True, default=0.0)
    if zeta_s > 0:
        notes.append(f"damping.damping_ratio_string = {zeta_s:g} dropped: bowlib's string "
                     f"is undamped")
    clamp = _get(data, "settings.arrow_clamp_force", nonneg=True, default=0.0)
    if clamp > 0:
        notes.append(f"settings.arrow_clamp_force = {clamp * ell:g} N dropped: bowlib's arrow "
                     f"leaves when the string's push on it ends")

    # the centre line: neutral axis below the back; the string on the belly at the tip
    limb0 = layered_limb(tuple(float(p) for p in ps), tuple(float(w) for w in width), layers)
    depth = limb0.neutral_axis(ps)
    offset = depth - depth[0]
    if angle:
        # the limb leaves the handle turned by the handle angle (VirtualBow: > 0 away from the
        # archer): the centre line's offset grows by tan(angle) per unit length toward the back
        offset = offset - math.tan(angle) * ps * L
    kappa_b = -kappa_vb                     # bowlib: > 0 bends toward the string (set)
    set_ = 0.0 if kappa_b == 0.0 else (1.0 - math.cos(kappa_b * L)) / kappa_b
    # bowlib's brace = VirtualBow's + setback - d(0) (the centre line's root, the back's moved
    # d(0) toward the belly, perpendicular to the limb at the handle)
    shift = setback - float(depth[0]) * math.cos(angle)
    handle = handle + 2.0 * float(depth[0]) * math.sin(angle)
    limb = dataclasses.replace(
        limb0, set=set_, tip_mass=m_ltip + m_stip,
        offset=None if np.max(np.abs(offset)) < 1e-12 else tuple(float(v) for v in offset),
        string_offset=float(total[-1] - depth[-1]))
    E_ref, rho_ref = layered_reference(limb)
    bow = Bow(name=name, length=handle + 2.0 * L, handle=handle, brace=brace + shift,
              draw=draw + shift, limb=limb,
              material=Material(E=E_ref, density=rho_ref, damping=zeta),
              string=String(mass=rho_str * 1.0, EA=EA, centre_mass=m_centre),
              arrow=Arrow(mass=m_arrow))
    try:
        validate(bow)
    except BowFileError as exc:
        raise VirtualBowFileError(f"the design read: {exc}") from None
    # the string's mass: its density times its rest length (bowlib's bracing)
    rest = draw_curve(bow, draws=np.array([bow.brace])).string_rest_length
    bow = dataclasses.replace(bow, string=dataclasses.replace(bow.string, mass=rho_str * rest))
    if warn:
        for note in notes:
            warnings.warn(f"{name}: {note}", UserWarning, stacklevel=3)
    return bow


def _missing(where: str):
    raise VirtualBowFileError(f"{where}: missing")


def loads(text: str, name: str = "virtualbow", *, length_unit: float = 1.0,
          warn: bool = True) -> Bow:
    """A :class:`Bow` from the text of a VirtualBow file."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VirtualBowFileError(f"VirtualBow file is not valid JSON: {exc}") from None
    return from_dict(data, name, length_unit=length_unit, warn=warn)


def load(path: str | Path, *, length_unit: float = 1.0, warn: bool = True) -> Bow:
    """Read a VirtualBow 0.9.x ``.bow`` file (the design's name: the file's stem)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise VirtualBowFileError(f"cannot read VirtualBow file {str(path)!r}: "
                                  f"{exc.strerror}") from None
    try:
        return loads(text, path.stem, length_unit=length_unit, warn=warn)
    except BowFileError as exc:
        raise VirtualBowFileError(f"{path.name}: {exc}") from None


def rescale(data: dict, length_unit: float) -> dict:
    """The VirtualBow model ``data`` (SI) rewritten in a unit of length of ``length_unit`` [m]
    (masses in kg and times in s unchanged).  ``rescale(data, L)``, L the working limb's length
    (the profile's), makes VirtualBow 0.9.1 compute the design the file means despite its width
    defect (the width table is then read at s/L = s in that unit)."""
    ell = float(length_unit)
    out = json.loads(json.dumps(data))
    for key in ("brace_height", "draw_length", "handle_length", "handle_setback"):
        if key in out.get("dimensions", {}):
            out["dimensions"][key] /= ell
    for seg in out.get("profile", []):
        par = seg.get("parameters", {})
        if isinstance(par, dict):
            for key in ("length", "radius", "r_start", "r_end"):
                if key in par:
                    par[key] /= ell
        elif seg.get("type") == "spline":
            seg["parameters"] = {"points": [[x / ell, y / ell] for x, y in par["points"]]}
    out["width"] = [[p, w / ell] for p, w in out["width"]]
    for layer in out["layers"]:
        layer["height"] = [[p, h / ell] for p, h in layer["height"]]
    for m in out["materials"]:
        m["E"] *= ell
        m["rho"] *= ell ** 3
    out["string"]["strand_stiffness"] /= ell
    out["string"]["strand_density"] *= ell
    if "arrow_clamp_force" in out.get("settings", {}):
        out["settings"]["arrow_clamp_force"] /= ell
    return out


def profile_length(data: dict) -> float:
    """The length of a VirtualBow model's profile (the working limb) [file units]."""
    return float(sum(seg["parameters"]["length"] for seg in data["profile"]))


# --- writing -------------------------------------------------------------------------------------

def to_dict(bow: Bow, *, length_unit: float = 1.0, settings: dict | None = None,
            warn: bool = True) -> dict:
    """The VirtualBow 0.9.1 model (a dict, JSON-ready) of ``bow`` (see the module's docstring).
    ``length_unit`` [m]: write lengths in this unit (``bow.limb_length`` makes VirtualBow 0.9.1
    compute the design despite its width defect); ``settings``: solver settings to override."""
    from ..statics import draw_curve
    if bow.material.hysteresis:
        raise VirtualBowFileError("[material] hysteresis: VirtualBow has no rate-independent "
                                  "internal friction; set it to 0 to write a .bow file")
    ell = float(length_unit)
    if not (math.isfinite(ell) and ell > 0):
        raise VirtualBowFileError(f"length_unit: must be positive, got {length_unit!r}")
    limb = bow.limb
    L = bow.limb_length
    ps = _stations(list(limb.s))
    # the circular-arc rule's kink, where the minimum thickness starts to bind
    if limb.thickness_rule == "circular-arc":
        t = limb.thickness_at(ps)
        floor = np.nonzero(t <= limb.thickness_min * (1 + 1e-12))[0]
        if len(floor) and floor[0] > 0:
            lo, hi = ps[floor[0] - 1], ps[floor[0]]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if limb.thickness_at(mid) <= limb.thickness_min else (mid, hi)
            ps = _stations(list(ps) + [hi])
    if limb.thickness_rule == "layers":
        fE = bow.material.E / layered_reference(limb)[0]
        frho = bow.material.density / layered_reference(limb)[1]
        entries = [(layer.name, layer.E * fE, layer.density * frho,
                    np.interp(ps, limb.s, layer.thickness)) for layer in limb.layers]
    else:
        entries = [("limb", bow.material.E, bow.material.density, limb.thickness_at(ps))]
    materials, layers, index = [], [], {}
    for name, E, rho, h in entries:
        # a layer read as "Layer (Material)" is written as layer "Layer" of material "Material"
        m = re.fullmatch(r"(.+?) \((.+)\)", name)
        lname, mname = (m.group(1), m.group(2)) if m else (name, name)
        key = (E, rho, mname)
        if key not in index:
            index[key] = len(materials)
            materials.append({"name": mname, "color": _COLOURS[len(materials) % len(_COLOURS)],
                              "rho": rho * ell ** 3, "E": E * ell})
        layers.append({"name": lname, "material": index[key],
                       "height": [[float(p), float(v) / ell] for p, v in zip(ps, h)]})
    # where VirtualBow's conventions put the centre line and the string
    depth = limb.neutral_axis(ps)
    belly = float(limb.thickness_at(1.0) - depth[-1])
    notes = []
    # VirtualBow's centre line is the back moved by the neutral axis's depth; the back is the
    # line or arc of the design's set, turned at the handle (handle_angle) so that the centre
    # line follows bowlib's as closely as a turn can make it (least squares)
    dev = (depth - depth[0]) - limb.offset_at(ps)
    x = ps * L
    slope = float(np.sum(x * dev) / np.sum(x * x))
    angle = math.atan(slope) if abs(slope) > 1e-12 else 0.0
    if abs(angle) > 0.2:
        raise VirtualBowFileError(f"[limb] offset_in: the centre line leaves the handle "
                                  f"{angle:.2f} rad off the back's direction; at most 0.2 rad "
                                  f"can be written")
    rest = float(np.max(np.abs(dev - slope * x)))
    if rest > 1e-6:
        notes.append(f"the back is written as the {'arc' if limb.set else 'line'} of the "
                     f"design's set turned {angle:.4f} rad at the handle, so VirtualBow's centre "
                     f"line (the back moved by the neutral axis's depth) is up to "
                     f"{rest / u.IN:.4f} in off bowlib's")
    if abs(belly - limb.string_offset) > 1e-6:
        notes.append(f"VirtualBow ties the string on the belly, {belly / u.IN:.4f} in off the "
                     f"centre line at the tip; this design ties it "
                     f"{limb.string_offset / u.IN:.4f} in off")
    if limb.set:
        from ..statics import set_curvature
        kappa_b = set_curvature(limb.set, L)
        profile = [{"type": "arc", "parameters": {"length": L / ell,
                                                  "radius": -1.0 / kappa_b / ell}}]
    else:
        profile = [{"type": "line", "parameters": {"length": L / ell}}]
    d0 = float(depth[0])
    EA = EA_INEXTENSIBLE if bow.string.inextensible else bow.string.EA
    sett = dict(DEFAULT_SETTINGS)
    if settings:
        unknown = set(settings) - set(sett)
        if unknown:
            raise VirtualBowFileError(f"settings: unknown {', '.join(sorted(unknown))}; known: "
                                      f"{', '.join(sett)}")
        sett.update(settings)
    sett["arrow_clamp_force"] = sett["arrow_clamp_force"] / ell
    out = {
        "version": WRITE_VERSION,
        "comment": f"{bow.name} (written by bowlib"
                   + (f"; lengths in units of {ell:.6g} m" if ell != 1.0 else "") + ")"
                   + "".join(f"; {n}" for n in notes),
        "settings": sett,
        "materials": materials,
        "dimensions": {"brace_height": (bow.brace + d0 * math.cos(angle)) / ell,
                       "draw_length": (bow.draw + d0 * math.cos(angle)) / ell,
                       "handle_length": (bow.handle - 2.0 * d0 * math.sin(angle)) / ell,
                       "handle_setback": 0.0, "handle_angle": angle},
        "profile": profile,
        "width": [[float(p), float(w) / ell] for p, w in zip(ps, limb.width_at(ps))],
        "layers": layers,
        "string": {"strand_stiffness": EA / ell, "strand_density": 1.0 * ell,
                   "n_strands": 1},
        "masses": {"arrow": bow.arrow.mass, "string_center": bow.string.centre_mass,
                   "string_tip": 0.0, "limb_tip": limb.tip_mass},
        "damping": {"damping_ratio_limbs": bow.material.damping, "damping_ratio_string": 0.0},
    }
    # the strand density: the string's mass over its rest length in the written design
    back = from_dict(out, bow.name, length_unit=ell, warn=False)
    rest = draw_curve(back, draws=np.array([back.brace])).string_rest_length
    out["string"]["strand_density"] = bow.string.mass / rest * ell
    if warn:
        for note in notes:
            warnings.warn(f"{bow.name}: {note}", UserWarning, stacklevel=2)
    return out


_COLOURS = ("#ff9966", "#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#7f7f7f", "#bcbd22", "#17becf")


def dumps(bow: Bow, **kwargs) -> str:
    """The text of a VirtualBow 0.9.1 file of ``bow`` (keywords: :func:`to_dict`)."""
    return json.dumps(to_dict(bow, **kwargs), indent=4) + "\n"


def dump(bow: Bow, path: str | Path, **kwargs) -> None:
    """Write ``bow`` as a VirtualBow 0.9.1 ``.bow`` file (keywords: :func:`to_dict`)."""
    Path(path).write_text(dumps(bow, **kwargs), encoding="utf-8")
