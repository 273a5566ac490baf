"""Bow designs: the frozen :class:`Bow` description and its TOML file format.

Inside bowlib everything is SI.  The file format uses unit-suffixed keys (``length_in``,
``mass_gr``, ``E_psi``); other units of the same dimension are accepted too (``length_mm``,
``mass_g``, ``E_GPa``, ``density_kg_m3``), and a file is always written in archers' units.

Conventions (Kooi's): the unstrung limbs are straight and on one line (the *limb line*); brace
height and draw length are measured perpendicular to that line from its point at the handle's
centre; the string is attached on the limb's centre line at the tip.  Upper and lower limbs are
the same, so one limb is described.

File form (every key documented in :data:`FILE_KEYS`)::

    name = "KL"
    [bow]
    length_in = 72.0      # tip to tip along the unstrung limbs
    handle_in = 8.0       # rigid centre section
    brace_in = 6.0        # brace height
    draw_in = 28.0        # full draw length
    [limb]                # the working limb; upper and lower are the same
    s = [0.0, 0.6667, 1.0]          # fraction of the working limb: 0 handle end, 1 tip
    width_in = [1.5, 0.5, 0.5]      # piecewise linear in s
    thickness_in = [0.6, 0.6, 0.6]  # or: thickness = "circular-arc" (see below)
    [material]
    E_psi = 1.46e6
    density_lb_ft3 = 43.0
    [string]
    mass_gr = 105.0       # whole string
    model = "flexible"    # optional: "flexible" or "straight" (the detailed model's string)
    [arrow]
    mass_gr = 385.0
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from . import units as u

__all__ = [
    "Bow", "Limb", "Layer", "Material", "String", "Arrow", "BowFileError", "FILE_KEYS",
    "load", "loads", "dump", "dumps", "preset", "presets", "load_bow", "with_thickness_scale",
    "layered_limb", "layered_reference",
]


class BowFileError(ValueError):
    """A bow description is invalid.  The message names the key and what is wrong."""


# --- units accepted at the edge -----------------------------------------------------------------

UNITS: dict[str, dict[str, float]] = {
    "length": {"in": u.IN, "ft": u.FT, "mm": 1e-3, "cm": 1e-2, "m": 1.0},
    "mass": {"gr": u.GR, "g": 1e-3, "kg": 1.0, "oz": u.LB / 16.0, "lb": u.LB},
    "force": {"lbf": u.LBF, "N": 1.0, "kN": 1e3},
    "pressure": {"psi": u.PSI, "Pa": 1.0, "MPa": 1e6, "GPa": 1e9},
    "density": {"lb_ft3": u.LB_FT3, "kg_m3": 1.0, "g_cm3": 1e3},
    "fraction": {"": 1.0},
    "layers": {},
}

# Archers' units, used when a file is written.
WRITE_UNIT = {"length": "in", "mass": "gr", "force": "lbf", "pressure": "psi",
              "density": "lb_ft3", "fraction": "", "layers": ""}


@dataclass(frozen=True)
class KeySpec:
    """One documented key of the bow file."""

    section: str      # "" for the top level
    name: str         # base name, without the unit suffix
    dimension: str    # key of UNITS, or "text"
    required: bool
    doc: str


FILE_KEYS: tuple[KeySpec, ...] = (
    KeySpec("", "name", "text", False, "name of the design (default: the file's stem)"),
    KeySpec("bow", "length", "length", True, "tip to tip along the unstrung limbs"),
    KeySpec("bow", "handle", "length", True, "length of the rigid centre section"),
    KeySpec("bow", "brace", "length", True,
            "brace height, perpendicular to the limb line from its point at the handle's centre"),
    KeySpec("bow", "draw", "length", True, "full draw length, measured like the brace height"),
    KeySpec("limb", "s", "fraction", True,
            "stations along the working limb as a fraction of its length: 0 handle end, 1 tip; "
            "strictly increasing from 0 to 1"),
    KeySpec("limb", "width", "length", True, "width at each station (piecewise linear in s)"),
    KeySpec("limb", "thickness", "length", True,
            "thickness at each station (piecewise linear in s), or the text \"circular-arc\" "
            "for a circular-arc tiller: w*t^3 proportional to (1 - s), so that the limb bends in "
            "a circular arc under a tip force"),
    KeySpec("limb", "thickness_at_handle", "length", False,
            "with thickness = \"circular-arc\": the thickness at s = 0 (required there)"),
    KeySpec("limb", "thickness_min", "length", False,
            "with thickness = \"circular-arc\": the thickness is never less than this "
            "(required there; the ideal rule gives zero at the tip)"),
    KeySpec("limb", "set", "length", False,
            "unstrung tip offset toward the string (string follow), perpendicular to the limb "
            "line, the unstrung limb a circular arc of the working length; negative = reflex; "
            "default 0"),
    KeySpec("limb", "tip_mass", "mass", False,
            "extra point mass at each tip (overlay, nock), part of the limb's inertia; "
            "default 0"),
    KeySpec("limb", "offset", "length", False,
            "unstrung shape of the centre line beyond the set arc: its offset toward the string, "
            "perpendicular to the limb (to the set arc), at each station (piecewise linear in s, "
            "0 at s = 0); e.g. the neutral axis of a layered limb with a straight back and "
            "tapering layers; default 0 everywhere"),
    KeySpec("limb", "string_offset", "length", False,
            "where the string is tied at the tip: its offset from the limb's centre line, "
            "perpendicular to the limb, toward the belly (the string side); VirtualBow ties it "
            "on the belly surface; default 0 (on the centre line, Kooi's convention)"),
    KeySpec("limb", "layers", "layers", False,
            "a layered section, [[limb.layers]] tables from the back to the belly, each with "
            "name, E, density and a thickness table at the stations s (a thickness may be 0 "
            "where the layer is absent).  EI(s) is the exact bending stiffness of the layered "
            "rectangular section about its neutral axis (the E-weighted centroid), rhoA(s) the "
            "sum of the layers'; the limb's centre line is the neutral axis.  With layers the "
            "limb has no thickness key and [material] no E or density"),
    KeySpec("limb.layers", "name", "text", False, "name of the layer"),
    KeySpec("limb.layers", "E", "pressure", True, "modulus of elasticity of the layer"),
    KeySpec("limb.layers", "density", "density", True, "density of the layer"),
    KeySpec("limb.layers", "thickness", "length", True,
            "thickness of the layer at each station s (piecewise linear, >= 0)"),
    KeySpec("material", "E", "pressure", True,
            "modulus of elasticity along the grain (not with [[limb.layers]])"),
    KeySpec("material", "density", "density", True,
            "density of the limb material (not with [[limb.layers]])"),
    KeySpec("material", "hysteresis", "fraction", False,
            "internal friction, rate independent: the fraction H of the energy put in while "
            "drawing that a slow draw and let-down loop loses.  E describes the draw (loading) "
            "curve; while the limb unloads its joint moments are (1 - H) times the loading ones, "
            "so the slow let-down curve is (1 - H) times the draw curve (inextensible string) "
            "and the same friction acts in the shot (bowlib.models.detailed); default 0"),
    KeySpec("material", "strain_limit", "fraction", False,
            "the largest surface strain the material takes without damage (set or breakage); "
            "a design strained beyond it at full draw is shot, with a warning; default "
            "0.01, a typical limit of bow woods (yew, osage, hickory in bending: 0.8 to 1.2 %)"),
    KeySpec("material", "damping", "fraction", False,
            "internal friction, viscous (Kelvin-Voigt, stress = E strain + eta strain rate): "
            "the damping ratio of the first bending mode of the unbraced limb clamped at the "
            "handle; higher modes are damped in proportion to their frequency; no effect on "
            "the static curves; default 0"),
    KeySpec("string", "mass", "mass", True,
            "mass of the whole string, spread evenly along it (with [string] model = "
            "\"straight\" each half stays straight in the shot, so a third of it moves with "
            "the arrow at exit; \"flexible\" lets it sag and whip)"),
    KeySpec("string", "EA", "force", False,
            "axial stiffness of the whole string (force per unit strain: tension = EA * "
            "stretch / rest length; it never pushes); omitted = inextensible; from "
            "1e7 lbf on (a stretch below 1e-5 under any bow's tension) the string is taken "
            "as inextensible"),
    KeySpec("string", "centre_mass", "mass", False,
            "extra point mass at the string centre, moving with the arrow (nock point, serving, "
            "silencers); default 0"),
    KeySpec("string", "model", "text", False,
            "how the detailed model treats the string: \"flexible\" (each half string a chain "
            "of point masses that can sag and whip, tension only, with the arrow in unilateral "
            "contact with its centre; bowlib.models.flexible) or \"straight\" (Kooi's classic "
            "model: each half string stays straight and a third of its mass moves with the "
            "arrow at exit); default: the library's (bowlib.models.detailed."
            "DEFAULT_STRING_MODEL)"),
    KeySpec("arrow", "mass", "mass", True, "arrow mass"),
)

STRING_MODELS = ("flexible", "straight")

_SECTIONS = ("bow", "limb", "material", "string", "arrow")

DEFAULT_STRAIN_LIMIT = 0.01    # bow woods in bending: ~0.8-1.2 % before set or breakage
MAX_STATIONS = 1000            # stations in a limb table
EA_RIGID_LBF = 1e7             # a string stiffer than this is taken as inextensible
MAX_FILE_BYTES = 1_000_000     # a bow file is a few hundred bytes
MAX_NESTING = 50               # arrays or tables nested deeper than this are refused

# Limits no real bow exceeds (file units); a value outside is refused, naming the range.
LIMITS: dict[str, tuple[float, float, str]] = {
    "[bow] length_in": (2.0, 240.0, "a bow is 2 to 240 in long"),
    "[bow] draw_in": (0.1, 120.0, "a draw is at most 120 in"),
    "[limb] width_in": (1e-3, 24.0, "a limb is 0.001 to 24 in wide"),
    "[limb] thickness_in": (1e-5, 12.0, "a limb is at most 12 in thick"),
    "[limb] thickness_at_handle_in": (1e-5, 12.0, "a limb is at most 12 in thick"),
    "[limb] thickness_min_in": (1e-5, 12.0, "a limb is at most 12 in thick"),
    "[limb] tip_mass_gr": (0.0, 20000.0, "a tip mass is at most 20 000 gr"),
    "[material] E_psi": (1e4, 1e8, "a limb material's modulus is 1e4 to 1e8 psi (bow woods "
                         "1.2e6 to 2.5e6, glass 6e6, carbon 2e7)"),
    "[material] density_lb_ft3": (1e-3, 1000.0, "a material's density is at most 1000 "
                                  "lb/ft^3 (woods 25 to 60)"),
    "[material] strain_limit": (1e-4, 0.2, "a material breaks between 0.01 % and 20 % strain"),
    "[string] mass_gr": (0.0, 20000.0, "a string is at most 20 000 gr"),
    "[string] centre_mass_gr": (0.0, 20000.0, "a mass at the string centre is at most "
                                "20 000 gr"),
    "[arrow] mass_gr": (0.0, 20000.0, "an arrow is at most 20 000 gr"),
}

MAX_ARROW_MASS = LIMITS["[arrow] mass_gr"][1] * u.GR


def _effective_EA(EA: float) -> float:
    """``[string] EA`` [N] as the models use it: inextensible from :data:`EA_RIGID_LBF` on."""
    return math.inf if EA >= EA_RIGID_LBF * u.LBF else EA


def check_arrow_mass(mass: float, where: str = "[arrow] mass_gr") -> float:
    """An arrow mass [kg], refused unless positive, finite and at most :data:`MAX_ARROW_MASS`."""
    if isinstance(mass, bool) or not isinstance(mass, (int, float, np.floating)):
        raise BowFileError(f"{where}: expected a number, got {_short(mass)}")
    mass = float(mass)
    if not (math.isfinite(mass) and mass > 0):
        raise BowFileError(f"{where}: must be positive, got {mass / u.GR:g} gr")
    if mass > MAX_ARROW_MASS:
        raise BowFileError(f"{where}: {mass / u.GR:g} gr is beyond any arrow (at most "
                           f"{MAX_ARROW_MASS / u.GR:g} gr)")
    return mass


# --- the design -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Layer:
    """One layer of a layered limb (``[[limb.layers]]``), listed from the back to the belly.

    Attributes
    ----------
    name : str
    E : float
        Modulus of elasticity [Pa].
    density : float
        Density [kg/m^3].
    thickness : tuple of float
        Thickness at each of the limb's stations ``Limb.s`` [m] (0 where the layer is absent).
    """

    name: str
    E: float
    density: float
    thickness: tuple[float, ...]


@dataclass(frozen=True)
class Limb:
    """The working limb (one of two identical limbs).

    Attributes
    ----------
    s : tuple of float
        Stations, fraction of the working limb (0 handle end, 1 tip) [-].
    width : tuple of float
        Width at each station [m].
    thickness : tuple of float or None
        Thickness at each station [m]; None with the circular-arc rule; the sum of the layers'
        with layers.
    thickness_rule : str
        ``"table"``, ``"circular-arc"`` or ``"layers"``.
    thickness_at_handle, thickness_min : float
        Parameters of the circular-arc rule [m] (0 for a table).
    set : float
        Unstrung tip offset toward the string [m]; negative = reflex.
    tip_mass : float
        Extra mass at each tip [kg].
    layers : tuple of Layer
        A layered section, back to belly (``thickness_rule == "layers"``); empty otherwise.
    offset : tuple of float or None
        Offset of the unstrung centre line toward the string, perpendicular to the set arc, at
        each station [m] (0 at s = 0); None: none.
    string_offset : float
        The string's attachment at the tip, off the centre line perpendicular to the limb toward
        the belly [m]; 0 = on the centre line.
    """

    s: tuple[float, ...]
    width: tuple[float, ...]
    thickness: tuple[float, ...] | None = None
    thickness_rule: str = "table"
    thickness_at_handle: float = 0.0
    thickness_min: float = 0.0
    set: float = 0.0
    tip_mass: float = 0.0
    layers: tuple[Layer, ...] = ()
    offset: tuple[float, ...] | None = None
    string_offset: float = 0.0

    def width_at(self, s: Any) -> np.ndarray:
        """Width [m] at fractions ``s`` of the working limb."""
        return np.interp(s, self.s, self.width)

    def thickness_at(self, s: Any) -> np.ndarray:
        """Thickness [m] at fractions ``s`` of the working limb (all layers together)."""
        s = np.asarray(s, dtype=float)
        if self.thickness_rule in ("table", "layers"):
            return np.interp(s, self.s, self.thickness)
        # circular-arc tiller: w t^3 = w0 t0^3 (1 - s), bounded below by thickness_min
        w0 = self.width[0]
        ratio = np.clip(1.0 - s, 0.0, None) * w0 / self.width_at(s)
        return np.maximum(self.thickness_at_handle * np.cbrt(ratio), self.thickness_min)

    def offset_at(self, s: Any) -> np.ndarray:
        """Offset of the unstrung centre line toward the string beyond the set arc [m]."""
        s = np.asarray(s, dtype=float)
        if self.offset is None:
            return np.zeros_like(s)
        return np.interp(s, self.s, self.offset)

    def layer_section(self, s: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Of a layered limb at fractions ``s``: bending stiffness about the neutral axis
        EI [N m^2], mass per length rhoA [kg/m], and the neutral axis's depth below the back
        [m].  Exact for a rectangular layered section: with the layers' E_i, thickness h_i and
        centroid depth z_i, A = sum E_i h_i, S = sum E_i h_i z_i, I = sum E_i (h_i^3/12 +
        h_i z_i^2), the neutral axis is at S/A and EI = w (I - S^2/A)."""
        s = np.asarray(s, dtype=float)
        w = self.width_at(s)
        top = np.zeros_like(s)
        A = np.zeros_like(s)
        S = np.zeros_like(s)
        I = np.zeros_like(s)
        m = np.zeros_like(s)
        for layer in self.layers:
            h = np.interp(s, self.s, layer.thickness)
            z = top + 0.5 * h
            A += layer.E * h
            S += layer.E * h * z
            I += layer.E * (h ** 3 / 12.0 + h * z * z)
            m += layer.density * h
            top = top + h
        depth = S / A
        return w * (I - S * depth), w * m, depth

    def neutral_axis(self, s: Any) -> np.ndarray:
        """Depth of the centre line (neutral axis) below the back [m]: half the thickness, or
        for layers the E-weighted centroid."""
        if self.thickness_rule == "layers":
            return self.layer_section(s)[2]
        return 0.5 * self.thickness_at(s)

    def outer_fibre(self, s: Any) -> np.ndarray:
        """Distance from the neutral axis to the farther surface [m] (for strains)."""
        if self.thickness_rule == "layers":
            d = self.layer_section(s)[2]
            return np.maximum(d, self.thickness_at(s) - d)
        return 0.5 * self.thickness_at(s)


def layered_limb(s, width, layers, **kwargs) -> Limb:
    """A :class:`Limb` with a layered section; its thickness table is the sum of the layers'."""
    layers = tuple(layers)
    total = tuple(float(sum(layer.thickness[i] for layer in layers)) for i in range(len(s)))
    return Limb(s=tuple(s), width=tuple(width), thickness=total, thickness_rule="layers",
                layers=layers, **kwargs)


def layered_reference(limb: Limb) -> tuple[float, float]:
    """Effective modulus 12 EI/(w t^3) and density rhoA/(w t) of a layered section at the
    handle: a layered bow's ``Material.E`` and ``Material.density`` (scaling them scales every
    layer)."""
    EI, rhoA, _ = limb.layer_section(0.0)
    w, t = float(limb.width[0]), float(limb.thickness[0])
    return float(12.0 * EI / (w * t ** 3)), float(rhoA / (w * t))


@dataclass(frozen=True)
class Material:
    """Limb material.

    Attributes
    ----------
    E : float
        Modulus of elasticity along the grain [Pa].  For a layered limb the effective modulus
        of the section at the handle (:func:`layered_reference`); the layers' moduli are scaled
        by ``E / layered_reference(limb)[0]`` (1 as read from a file).
    density : float
        Density [kg/m^3]; for a layered limb the effective density at the handle, scaling the
        layers' densities likewise.
    hysteresis : float
        Rate-independent internal friction: fraction of the draw energy lost in a slow draw and
        let-down loop [-].
    damping : float
        Viscous (Kelvin-Voigt) internal friction: damping ratio of the limb's first mode [-].
    strain_limit : float
        Largest surface strain the material takes without damage [-] (warnings only).
    """

    E: float
    density: float
    hysteresis: float = 0.0
    damping: float = 0.0
    strain_limit: float = 0.01


@dataclass(frozen=True)
class String:
    """The bowstring.

    Attributes
    ----------
    mass : float
        Mass of the whole string [kg].
    EA : float
        Axial stiffness of the whole string, force per unit strain [N]; ``math.inf`` for an
        inextensible string.
    centre_mass : float
        Extra mass at the string centre (nock point, serving, silencers) [kg].
    model : str or None
        ``"flexible"`` or ``"straight"`` (see ``[string] model``); None: the detailed model's
        default.
    """

    mass: float
    EA: float = math.inf
    centre_mass: float = 0.0
    model: str | None = None

    @property
    def inextensible(self) -> bool:
        return math.isinf(self.EA)


@dataclass(frozen=True)
class Arrow:
    """The arrow.  ``mass`` [kg]."""

    mass: float


@dataclass(frozen=True)
class Bow:
    """A bow design, SI units throughout.

    Attributes
    ----------
    name : str
    length : float
        Tip to tip along the unstrung limbs [m].
    handle : float
        Rigid centre section [m].
    brace : float
        Brace height [m].
    draw : float
        Full draw length [m].
    limb : Limb
    material : Material
    string : String
    arrow : Arrow
    """

    name: str
    length: float
    handle: float
    brace: float
    draw: float
    limb: Limb
    material: Material
    string: String
    arrow: Arrow

    @property
    def limb_length(self) -> float:
        """Length of one working limb [m]."""
        return 0.5 * (self.length - self.handle)

    def replace(self, **changes: Any) -> "Bow":
        """A copy with top-level fields changed; nested ones with ``limb=dict(...)`` etc."""
        for key in ("limb", "material", "string", "arrow"):
            if isinstance(changes.get(key), dict):
                changes[key] = dataclasses.replace(getattr(self, key), **changes[key])
        new = dataclasses.replace(self, **changes)
        validate(new)
        return new


# --- parsing ------------------------------------------------------------------------------------

def _where(section: str, key: str) -> str:
    return f"[{section}] {key}" if section else key


def _split_key(section: str, key: str) -> tuple[KeySpec, float]:
    """Find the spec of a file key and its unit factor; raise on an unknown key or unit."""
    specs = sorted((k for k in FILE_KEYS if k.section == section), key=lambda k: -len(k.name))
    for spec in specs:
        if spec.dimension in ("text", "fraction"):
            if key == spec.name:
                return spec, 1.0
            continue
        prefix = spec.name + "_"
        if key.startswith(prefix):
            unit = key[len(prefix):]
            table = UNITS[spec.dimension]
            if unit in table:
                return spec, table[unit]
            if "_" in unit and not any(unit.endswith(x) for x in table if "_" in x):
                continue     # e.g. brace_height_in: not a unit of brace, an unknown key
            raise BowFileError(
                f"{_where(section, key)}: unknown unit {unit!r} for {spec.dimension}; "
                f"use one of {', '.join(spec.name + '_' + x for x in table)}")
    if section == "limb" and key == "thickness":
        return next(k for k in specs if k.name == "thickness"), 1.0
    known = []
    for spec in specs:
        if spec.dimension == "layers":
            known.append("[[limb.layers]]")
        elif spec.dimension in ("text", "fraction"):
            known.append(spec.name)
        else:
            known.append(spec.name + "_" + WRITE_UNIT[spec.dimension])
    raise BowFileError(f"{_where(section, key)}: unknown key; known keys: {', '.join(known)}")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BowFileError(f"{where}: expected a number, got {_short(value)}")
    try:
        value = float(value)
    except OverflowError:
        raise BowFileError(f"{where}: the number {_short(value)} is far too large") from None
    if not math.isfinite(value):
        raise BowFileError(f"{where}: must be a finite number, got {_nonfinite(value)}")
    return value


def _nonfinite(value: float) -> str:
    """How a non-finite input is named in a message ("NaN", "infinity")."""
    if math.isnan(value):
        return "NaN (not a number)"
    return "infinity" if value > 0 else "minus infinity"


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut short for an error message (a non-finite number in words)."""
    if isinstance(value, float) and not math.isfinite(value):
        return _nonfinite(value)
    try:
        text = repr(value)
    except (RecursionError, ValueError):
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[:limit] + " ..."


def _numbers(value: Any, where: str) -> tuple[float, ...]:
    if not isinstance(value, list):
        raise BowFileError(f"{where}: expected a list of numbers, got {_short(value)}")
    if len(value) > MAX_STATIONS:
        raise BowFileError(f"{where}: {len(value)} stations; at most {MAX_STATIONS}")
    return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))


def from_dict(data: dict[str, Any], default_name: str = "unnamed") -> Bow:
    """Build a :class:`Bow` from the parsed TOML tables (file units)."""
    if not isinstance(data, dict):
        raise BowFileError("bow file: expected a table of sections")
    values: dict[tuple[str, str], Any] = {}
    where: dict[tuple[str, str], str] = {}
    for top_key, top_val in data.items():
        if top_key in _SECTIONS:
            if not isinstance(top_val, dict):
                raise BowFileError(f"[{top_key}]: expected a table (section), got "
                                   f"{_short(top_val)}")
            items = [(top_key, k, v) for k, v in top_val.items()]
        elif isinstance(top_val, dict):
            raise BowFileError(f"[{top_key}]: unknown section; known sections: "
                               f"{', '.join(_SECTIONS)}")
        else:
            items = [("", top_key, top_val)]
        for section, key, val in items:
            if section == "limb" and key == "layers":
                if ("limb", "layers") in values:
                    raise BowFileError("[limb] layers: given twice")
                values[("limb", "layers")] = _layers(val)
                where[("limb", "layers")] = "[[limb.layers]]"
                continue
            spec, factor = _split_key(section, key)
            w = _where(section, key)
            ident = (section, spec.name)
            if ident in values:
                raise BowFileError(f"{w}: given twice (also as {where[ident]})")
            where[ident] = w
            if spec.dimension == "text":
                if not isinstance(val, str):
                    raise BowFileError(f"{w}: expected text, got {_short(val)}")
                values[ident] = val
            elif section == "limb" and spec.name == "thickness" and key == "thickness":
                if val != "circular-arc":
                    raise BowFileError(f"{w}: expected \"circular-arc\" (or use thickness_in "
                                       f"with a list), got {_short(val)}")
                values[ident] = "circular-arc"
            elif section == "limb" and spec.name in ("s", "width", "thickness", "offset"):
                values[ident] = tuple(x * factor for x in _numbers(val, w))
            else:
                values[ident] = _number(val, w) * factor

    def need(section: str, name: str) -> Any:
        if (section, name) not in values:
            spec = next(k for k in FILE_KEYS if k.section == section and k.name == name)
            suffix = "" if spec.dimension in ("text", "fraction") else "_" + WRITE_UNIT[spec.dimension]
            raise BowFileError(f"{_where(section, name + suffix)}: missing ({spec.doc})")
        return values[(section, name)]

    def opt(section: str, name: str, default: Any) -> Any:
        return values.get((section, name), default)

    extra = dict(set=opt("limb", "set", 0.0), tip_mass=opt("limb", "tip_mass", 0.0),
                 offset=opt("limb", "offset", None),
                 string_offset=opt("limb", "string_offset", 0.0))
    hyst, damp = opt("material", "hysteresis", 0.0), opt("material", "damping", 0.0)
    strain_limit = opt("material", "strain_limit", DEFAULT_STRAIN_LIMIT)
    if ("limb", "layers") in values:
        for name in ("thickness", "thickness_at_handle", "thickness_min"):
            if ("limb", name) in values:
                raise BowFileError(f"{where[('limb', name)]}: not with [[limb.layers]] (each "
                                   f"layer has its thickness table)")
        for name in ("E", "density"):
            if ("material", name) in values:
                raise BowFileError(f"{where[('material', name)]}: not with [[limb.layers]] "
                                   f"(each layer has its {name})")
        layers = values[("limb", "layers")]
        s = need("limb", "s")
        for i, layer in enumerate(layers):
            if len(layer.thickness) != len(s):
                raise BowFileError(f"[[limb.layers]] {i + 1} ({layer.name}) thickness_in: has "
                                   f"{len(layer.thickness)} values but [limb] s has {len(s)}")
        limb = layered_limb(s, need("limb", "width"), layers, **extra)
        _check_layers(limb)
        E_ref, rho_ref = layered_reference(limb)
        material = Material(E=E_ref, density=rho_ref, hysteresis=hyst, damping=damp,
                            strain_limit=strain_limit)
    else:
        material = None
    thickness = None if material is not None else need("limb", "thickness")
    if material is not None:
        pass
    elif thickness == "circular-arc":
        for name in ("thickness_at_handle", "thickness_min"):
            if ("limb", name) not in values:
                raise BowFileError(f"[limb] {name}_in: missing (required with "
                                   f"thickness = \"circular-arc\")")
        limb = Limb(s=need("limb", "s"), width=need("limb", "width"), thickness=None,
                    thickness_rule="circular-arc",
                    thickness_at_handle=values[("limb", "thickness_at_handle")],
                    thickness_min=values[("limb", "thickness_min")], **extra)
    else:
        for name in ("thickness_at_handle", "thickness_min"):
            if ("limb", name) in values:
                raise BowFileError(f"{where[('limb', name)]}: only used with "
                                   f"thickness = \"circular-arc\"")
        limb = Limb(s=need("limb", "s"), width=need("limb", "width"), thickness=thickness,
                    **extra)
    if material is None:
        material = Material(E=need("material", "E"), density=need("material", "density"),
                            hysteresis=hyst, damping=damp, strain_limit=strain_limit)
    bow = Bow(
        name=opt("", "name", default_name),
        length=need("bow", "length"), handle=need("bow", "handle"),
        brace=need("bow", "brace"), draw=need("bow", "draw"),
        limb=limb,
        material=material,
        string=String(mass=need("string", "mass"),
                      EA=_effective_EA(opt("string", "EA", math.inf)),
                      centre_mass=opt("string", "centre_mass", 0.0),
                      model=opt("string", "model", None)),
        arrow=Arrow(mass=need("arrow", "mass")),
    )
    validate(bow)
    return bow


def _layers(value: Any) -> tuple[Layer, ...]:
    """Parse the ``[[limb.layers]]`` tables."""
    if not isinstance(value, list) or not value or not all(isinstance(v, dict) for v in value):
        raise BowFileError("[limb] layers: expected one or more [[limb.layers]] tables, got "
                           f"{value!r}")
    layers = []
    for i, table in enumerate(value):
        label = f"[[limb.layers]] {i + 1}"
        got: dict[str, Any] = {}
        for key, val in table.items():
            spec, factor = _split_key("limb.layers", key)
            w = f"{label} {key}"
            if spec.name in got:
                raise BowFileError(f"{w}: given twice")
            if spec.dimension == "text":
                if not isinstance(val, str):
                    raise BowFileError(f"{w}: expected text, got {val!r}")
                got[spec.name] = val
            elif spec.name == "thickness":
                got[spec.name] = tuple(x * factor for x in _numbers(val, w))
            else:
                got[spec.name] = _number(val, w) * factor
        for name, unit in (("E", "psi"), ("density", "lb_ft3"), ("thickness", "in")):
            if name not in got:
                raise BowFileError(f"{label} {name}_{unit}: missing")
        layers.append(Layer(name=got.get("name", f"layer {i + 1}"), E=got["E"],
                            density=got["density"], thickness=got["thickness"]))
    return tuple(layers)


def _check_layers(limb: Limb) -> None:
    for i, layer in enumerate(limb.layers):
        label = f"[[limb.layers]] {i + 1} ({layer.name})"
        if not (math.isfinite(layer.E) and layer.E > 0):
            raise BowFileError(f"{label} E_psi: must be positive, got {layer.E / u.PSI:g} psi")
        if not (math.isfinite(layer.density) and layer.density > 0):
            raise BowFileError(f"{label} density_lb_ft3: must be positive, got "
                               f"{layer.density / u.LB_FT3:g} lb/ft^3")
        if len(layer.thickness) != len(limb.s):
            raise BowFileError(f"{label} thickness_in: has {len(layer.thickness)} values but "
                               f"[limb] s has {len(limb.s)}")
        for j, t in enumerate(layer.thickness):
            if not (math.isfinite(t) and t >= 0):
                raise BowFileError(f"{label} thickness_in[{j}]: must not be negative, got "
                                   f"{t / u.IN:g} in")
    for j, t in enumerate(limb.thickness):
        if not t > 0:
            raise BowFileError(f"[[limb.layers]] thickness_in[{j}]: the layers together have "
                               f"no thickness at s = {limb.s[j]:g}")


def validate(bow: Bow) -> None:
    """Check a design; raise :class:`BowFileError` naming the key and the problem."""
    def positive(value: float, key: str) -> None:
        if not (math.isfinite(value) and value > 0):
            raise BowFileError(f"{key}: must be positive, got {_show(value, key)}")

    def nonneg(value: float, key: str) -> None:
        if not (math.isfinite(value) and value >= 0):
            raise BowFileError(f"{key}: must not be negative, got {_show(value, key)}")

    positive(bow.length, "[bow] length_in")
    nonneg(bow.handle, "[bow] handle_in")
    if bow.handle >= bow.length:
        raise BowFileError(f"[bow] handle_in: must be shorter than length_in "
                           f"({bow.handle / u.IN:g} in >= {bow.length / u.IN:g} in)")
    positive(bow.brace, "[bow] brace_in")
    positive(bow.draw, "[bow] draw_in")
    if bow.brace >= bow.draw:
        raise BowFileError(f"[bow] brace_in: must be less than draw_in "
                           f"({bow.brace / u.IN:g} in >= {bow.draw / u.IN:g} in)")
    if bow.brace >= bow.limb_length:
        raise BowFileError(f"[bow] brace_in: {bow.brace / u.IN:g} in cannot be reached by a "
                           f"working limb of {bow.limb_length / u.IN:g} in")
    limb = bow.limb
    s = limb.s
    if len(s) < 2:
        raise BowFileError(f"[limb] s: needs at least two stations (0 and 1), got {len(s)}")
    if s[0] != 0.0 or s[-1] != 1.0:
        raise BowFileError(f"[limb] s: must run from 0 to 1, got {s[0]:g} ... {s[-1]:g}")
    for i in range(1, len(s)):
        if not s[i] > s[i - 1]:
            raise BowFileError(f"[limb] s: must be strictly increasing, but s[{i}] = {s[i]:g} "
                               f"follows s[{i - 1}] = {s[i - 1]:g}")
    tables = {"width_in": limb.width}
    if limb.thickness_rule == "table":
        if limb.thickness is None:
            raise BowFileError("[limb] thickness_in: missing")
        tables["thickness_in"] = limb.thickness
    elif limb.thickness_rule == "layers":
        if not limb.layers:
            raise BowFileError("[limb] layers: thickness_rule \"layers\" without layers")
        _check_layers(limb)
        tables["thickness_in"] = limb.thickness
    elif limb.thickness_rule == "circular-arc":
        positive(limb.thickness_at_handle, "[limb] thickness_at_handle_in")
        positive(limb.thickness_min, "[limb] thickness_min_in")
        if limb.thickness_min > limb.thickness_at_handle:
            raise BowFileError("[limb] thickness_min_in: must not exceed thickness_at_handle_in")
    else:
        raise BowFileError(f"[limb] thickness: unknown rule {limb.thickness_rule!r}")
    for key, table in tables.items():
        if len(table) != len(s):
            raise BowFileError(f"[limb] {key}: has {len(table)} values but s has {len(s)}; "
                               f"the tables must have the same length")
        for i, v in enumerate(table):
            if not (math.isfinite(v) and v > 0):
                raise BowFileError(f"[limb] {key}[{i}]: must be positive, got {v / u.IN:g} in")
    if limb.thickness_rule != "layers" and limb.layers:
        raise BowFileError("[limb] layers: given with a thickness table or rule")
    if limb.offset is not None:
        if len(limb.offset) != len(s):
            raise BowFileError(f"[limb] offset_in: has {len(limb.offset)} values but s has "
                               f"{len(s)}; the tables must have the same length")
        if not all(math.isfinite(v) for v in limb.offset):
            raise BowFileError("[limb] offset_in: must be finite numbers")
        if limb.offset[0] != 0.0:
            raise BowFileError(f"[limb] offset_in[0]: must be 0 (the centre line starts on the "
                               f"limb line), got {limb.offset[0] / u.IN:g} in")
        for i, v in enumerate(limb.offset):
            if abs(v) >= 0.25 * bow.limb_length:
                raise BowFileError(f"[limb] offset_in[{i}]: {v / u.IN:g} in is too large for a "
                                   f"working limb of {bow.limb_length / u.IN:g} in (at most a "
                                   f"quarter of it)")
    if not (math.isfinite(limb.string_offset) and abs(limb.string_offset) < 0.25 * bow.limb_length):
        raise BowFileError(f"[limb] string_offset_in: must be a finite offset smaller than a "
                           f"quarter of the working limb, got {limb.string_offset / u.IN:g} in")
    if not math.isfinite(limb.set):
        raise BowFileError("[limb] set_in: must be a finite number")
    if abs(limb.set) >= 0.5 * bow.limb_length:
        raise BowFileError(f"[limb] set_in: {limb.set / u.IN:g} in is too large for a working "
                           f"limb of {bow.limb_length / u.IN:g} in")
    nonneg(limb.tip_mass, "[limb] tip_mass_gr")
    positive(bow.material.E, "[material] E_psi")
    positive(bow.material.density, "[material] density_lb_ft3")
    h = bow.material.hysteresis
    if not (math.isfinite(h) and 0.0 <= h < 1.0):
        raise BowFileError(f"[material] hysteresis: must be a fraction in [0, 1), got {h:g}")
    z = bow.material.damping
    if not (math.isfinite(z) and 0.0 <= z < 1.0):
        raise BowFileError(f"[material] damping: must be a damping ratio in [0, 1), got {z:g}")
    nonneg(bow.string.mass, "[string] mass_gr")
    nonneg(bow.string.centre_mass, "[string] centre_mass_gr")
    if not (bow.string.EA > 0):
        raise BowFileError(f"[string] EA_lbf: must be positive, got {bow.string.EA / u.LBF:g} lbf")
    if bow.string.model is not None and bow.string.model not in STRING_MODELS:
        raise BowFileError(f"[string] model: must be \"flexible\" or \"straight\", got "
                           f"{bow.string.model!r}")
    positive(bow.arrow.mass, "[arrow] mass_gr")
    sl = bow.material.strain_limit
    if not (isinstance(sl, (int, float)) and math.isfinite(sl)):
        raise BowFileError(f"[material] strain_limit: must be a finite number, got {sl!r}")
    values = {
        "[bow] length_in": [bow.length / u.IN], "[bow] draw_in": [bow.draw / u.IN],
        "[limb] width_in": [w / u.IN for w in limb.width],
        "[limb] thickness_in": ([t / u.IN for t in limb.thickness]
                                if limb.thickness_rule == "table" else []),
        "[limb] thickness_at_handle_in": ([limb.thickness_at_handle / u.IN]
                                          if limb.thickness_rule == "circular-arc" else []),
        "[limb] thickness_min_in": ([limb.thickness_min / u.IN]
                                    if limb.thickness_rule == "circular-arc" else []),
        "[limb] tip_mass_gr": [limb.tip_mass / u.GR],
        "[material] E_psi": [bow.material.E / u.PSI],
        "[material] density_lb_ft3": [bow.material.density / u.LB_FT3],
        "[material] strain_limit": [sl],
        "[string] mass_gr": [bow.string.mass / u.GR],
        "[string] centre_mass_gr": [bow.string.centre_mass / u.GR],
        "[arrow] mass_gr": [bow.arrow.mass / u.GR],
    }
    for key, vals in values.items():
        lo, hi, why = LIMITS[key]
        for i, v in enumerate(vals):
            if not lo <= v <= hi:
                at = f"[{i}]" if len(vals) > 1 else ""
                raise BowFileError(f"{key}{at}: {v:g} is out of range [{lo:g}, {hi:g}]: {why}")
    if len(s) > MAX_STATIONS:
        raise BowFileError(f"[limb] s: {len(s)} stations; at most {MAX_STATIONS}")


def _show(value: float, key: str) -> str:
    """A value in the unit its key names, for error messages."""
    unit = key.rsplit("_", 1)[-1]
    factor = {"in": u.IN, "gr": u.GR, "psi": u.PSI, "ft3": u.LB_FT3, "lbf": u.LBF}.get(unit, 1.0)
    return f"{value / factor:g}" + (f" {unit}" if unit != "ft3" else " lb/ft^3")


def _nesting(text: str, limit: int) -> int | None:
    """The line of the first bracket nested deeper than ``limit`` (outside strings, roughly),
    or None."""
    depth = 0
    quote = None
    comment = False
    line = 1
    for ch in text:
        if ch == "\n":
            line += 1
            comment = False
        if comment:
            continue
        if quote:
            if ch == quote:
                quote = None
            continue
        if ch == "#":
            comment = True
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return line
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return None


def loads(text: str, default_name: str = "unnamed") -> Bow:
    """Parse a bow file from TOML text (a leading UTF-8 byte-order mark is skipped)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    deep = _nesting(text, MAX_NESTING)
    if deep is not None:
        raise BowFileError(f"bow file: line {deep}: arrays or tables nested more than "
                           f"{MAX_NESTING} deep")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise BowFileError(f"bow file is not valid TOML: {exc}") from None
    except RecursionError:
        raise BowFileError("bow file: nested too deeply") from None
    return from_dict(data, default_name)


def decode_text(raw: bytes, name: str, error: type = ValueError) -> str:
    """UTF-8 text of a file (a byte-order mark skipped); a file that is not UTF-8 is refused
    with its name and the line of the first bad byte."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise error(f"{name}: line {line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}); save "
                    f"the file as UTF-8") from None


def load(path: str | Path) -> Bow:
    """Read a bow file (TOML)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise BowFileError(f"cannot read bow file {str(path)!r}: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise BowFileError(f"{path.name}: {len(raw)} bytes; a bow file is at most "
                           f"{MAX_FILE_BYTES} bytes")
    text = decode_text(raw, path.name, BowFileError)
    try:
        return loads(text, default_name=path.stem)
    except BowFileError as exc:
        raise BowFileError(f"{path.name}: {exc}") from None


def _fmt(x: float) -> str:
    return repr(round(x, 12))


def dumps(bow: Bow) -> str:
    """The bow file (TOML text, archers' units) of a design; ``loads(dumps(b)) == b`` up to
    rounding to 12 decimals."""
    limb = bow.limb
    lines = [f"name = {_toml_str(bow.name)}", "", "[bow]",
             f"length_in = {_fmt(bow.length / u.IN)}",
             f"handle_in = {_fmt(bow.handle / u.IN)}",
             f"brace_in = {_fmt(bow.brace / u.IN)}",
             f"draw_in = {_fmt(bow.draw / u.IN)}", "", "[limb]",
             "s = [" + ", ".join(repr(float(x)) for x in limb.s) + "]",
             "width_in = [" + ", ".join(_fmt(x / u.IN) for x in limb.width) + "]"]
    if limb.thickness_rule == "table":
        lines.append("thickness_in = [" + ", ".join(_fmt(x / u.IN) for x in limb.thickness) + "]")
    elif limb.thickness_rule == "layers":
        pass
    else:
        lines += ['thickness = "circular-arc"',
                  f"thickness_at_handle_in = {_fmt(limb.thickness_at_handle / u.IN)}",
                  f"thickness_min_in = {_fmt(limb.thickness_min / u.IN)}"]
    if limb.set:
        lines.append(f"set_in = {_fmt(limb.set / u.IN)}")
    if limb.tip_mass:
        lines.append(f"tip_mass_gr = {_fmt(limb.tip_mass / u.GR)}")
    if limb.offset is not None:
        lines.append("offset_in = [" + ", ".join(_fmt(x / u.IN) for x in limb.offset) + "]")
    if limb.string_offset:
        lines.append(f"string_offset_in = {_fmt(limb.string_offset / u.IN)}")
    if limb.thickness_rule == "layers":
        E_ref, rho_ref = layered_reference(limb)
        fE, frho = bow.material.E / E_ref, bow.material.density / rho_ref
        for layer in limb.layers:
            lines += ["", "[[limb.layers]]", f"name = {_toml_str(layer.name)}",
                      f"E_psi = {_fmt(layer.E * fE / u.PSI)}",
                      f"density_lb_ft3 = {_fmt(layer.density * frho / u.LB_FT3)}",
                      "thickness_in = [" + ", ".join(_fmt(x / u.IN) for x in layer.thickness)
                      + "]"]
        lines += ["", "[material]"]
    else:
        lines += ["", "[material]", f"E_psi = {_fmt(bow.material.E / u.PSI)}",
                  f"density_lb_ft3 = {_fmt(bow.material.density / u.LB_FT3)}"]
    if bow.material.hysteresis:
        lines.append(f"hysteresis = {_fmt(bow.material.hysteresis)}")
    if bow.material.damping:
        lines.append(f"damping = {_fmt(bow.material.damping)}")
    if bow.material.strain_limit != DEFAULT_STRAIN_LIMIT:
        lines.append(f"strain_limit = {_fmt(bow.material.strain_limit)}")
    lines += [
              "", "[string]", f"mass_gr = {_fmt(bow.string.mass / u.GR)}"]
    if not bow.string.inextensible:
        lines.append(f"EA_lbf = {_fmt(bow.string.EA / u.LBF)}")
    if bow.string.centre_mass:
        lines.append(f"centre_mass_gr = {_fmt(bow.string.centre_mass / u.GR)}")
    if bow.string.model is not None:
        lines.append(f"model = {_toml_str(bow.string.model)}")
    lines += ["", "[arrow]", f"mass_gr = {_fmt(bow.arrow.mass / u.GR)}", ""]
    return "\n".join(lines)


def _toml_str(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def dump(bow: Bow, path: str | Path) -> None:
    """Write a bow file."""
    Path(path).write_text(dumps(bow), encoding="utf-8")


# --- presets ------------------------------------------------------------------------------------

def presets() -> list[str]:
    """Names of the bows shipped with bowlib."""
    folder = resources.files("bowlib") / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def preset(name: str) -> Bow:
    """A shipped design, e.g. ``preset("kl")`` (Klopsteg's KL bow)."""
    folder = resources.files("bowlib") / "presets"
    res = folder / f"{name}.toml"
    if not res.is_file():
        raise BowFileError(f"unknown preset {name!r}; presets: {', '.join(presets())}")
    return loads(res.read_text(encoding="utf-8"), default_name=name)


def load_bow(name_or_path: str | Path | Bow) -> Bow:
    """A :class:`Bow` from a preset name, a path to a bow file (bowlib TOML, or a VirtualBow
    ``.bow`` file: :mod:`bowlib.io.virtualbow`), or a Bow (returned as is)."""
    if isinstance(name_or_path, Bow):
        return name_or_path
    text = str(name_or_path)
    path = Path(text)
    if path.suffix.lower() == ".bow":
        from .io import virtualbow
        return virtualbow.load(path)
    if path.suffix == ".toml" or path.exists() or "/" in text or "\\" in text:
        return load(path)
    return preset(text)


def with_thickness_scale(bow: Bow, factor: float) -> Bow:
    """The same design with every thickness multiplied by ``factor``."""
    limb = bow.limb
    if limb.thickness_rule == "layers":
        layers = tuple(dataclasses.replace(layer, thickness=tuple(t * factor
                                                                  for t in layer.thickness))
                       for layer in limb.layers)
        new = dataclasses.replace(limb, layers=layers,
                                  thickness=tuple(t * factor for t in limb.thickness),
                                  offset=None if limb.offset is None else
                                  tuple(x * factor for x in limb.offset),
                                  string_offset=limb.string_offset * factor)
        return dataclasses.replace(bow, limb=new)
    if limb.thickness_rule == "table":
        new = dataclasses.replace(limb, thickness=tuple(t * factor for t in limb.thickness))
    else:
        new = dataclasses.replace(limb, thickness_at_handle=limb.thickness_at_handle * factor,
                                  thickness_min=limb.thickness_min * factor)
    return dataclasses.replace(bow, limb=new)
