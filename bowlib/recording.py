"""Recordings of a real bow: force-draw and let-down curves, chronograph speeds.

JSON format (archers' units; ``let_down``, ``uncertainty``, ``extra`` and ``notes`` optional;
every key is documented in :data:`RECORDING_KEYS`, and any other key is an error)::

    {"force_draw":  {"draw_in": [...], "force_lbf": [...]},
     "let_down":    {"draw_in": [...], "force_lbf": [...]},
     "chronograph": {"arrow_gr": [...], "speed_fps": [...]},
     "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7}}

* ``force_draw``: the static draw force while drawing slowly from brace to full draw (ASTM F1832);
  at least 5 points, draws strictly increasing.
* ``let_down``: the static force while letting the string down slowly from full draw; at least 5
  points, in any order.
* ``chronograph``: arrow masses and their speeds (several shots of one arrow may repeat its mass).
* ``uncertainty``: 1σ noise of one force reading [lbf] and one speed [ft/s].  Where it is left
  out, the force noise is estimated from the scatter of the curve about a smooth fit and the speed
  noise from repeated shots of one arrow (else 1 ft/s); the estimate is reported.
* ``extra``: further channels (e.g. ``{"tip_video": {"time_s": [...], "x_in": [...]}}``), kept
  unread; ``notes``: free text.

CSV helpers read one channel from a two-column file with a header naming the columns
(``draw_in,force_lbf`` or ``arrow_gr,speed_fps``; other unit suffixes as in bow files).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import units as u
from .bow import MAX_ARROW_MASS, _nonfinite, _short, decode_text

__all__ = ["Recording", "RecordingError", "load", "loads", "dumps", "dump", "from_csv",
           "channel_from_csv"]

MIN_CURVE_POINTS = 5

# channel -> (x key, x unit factor, y key, y unit factor)
CHANNELS = {
    "force_draw": ("draw_in", u.IN, "force_lbf", u.LBF),
    "let_down": ("draw_in", u.IN, "force_lbf", u.LBF),
    "chronograph": ("arrow_gr", u.GR, "speed_fps", u.FPS),
}
ALT_UNITS = {"draw": {"in": u.IN, "mm": 1e-3, "cm": 1e-2, "m": 1.0},
             "force": {"lbf": u.LBF, "N": 1.0, "kgf": 9.80665},
             "arrow": {"gr": u.GR, "g": 1e-3, "kg": 1.0},
             "speed": {"fps": u.FPS, "m_s": 1.0}}


class RecordingError(ValueError):
    """A recording is invalid; the message names the channel and field."""


# Every key of the recording file: (key, where, meaning).  Units other than the archers' ones
# (ALT_UNITS) are accepted with the same base name (draw_mm, force_N, arrow_g, speed_m_s).
RECORDING_KEYS: tuple[tuple[str, str, str], ...] = (
    ("force_draw", "top level, required",
     "the static draw force while drawing slowly from brace to full draw: an object with "
     "draw_in and force_lbf, at least 5 points, draws strictly increasing"),
    ("let_down", "top level, optional",
     "the static force while letting the string down slowly from full draw: draw_in and "
     "force_lbf, at least 5 points, in any order"),
    ("chronograph", "top level, required",
     "arrow masses and their speeds: arrow_gr and speed_fps, one entry per shot (several "
     "shots of one arrow repeat its mass)"),
    ("uncertainty", "top level, optional",
     "1 sigma noise of one reading: force_lbf and/or speed_fps; left out, each is estimated "
     "from the data and the estimate reported"),
    ("extra", "top level, optional", "further channels, kept unread (an object)"),
    ("notes", "top level, optional", "free text, kept unread"),
    ("draw_in", "in force_draw and let_down", "draw, measured like the brace height [in]"),
    ("force_lbf", "in force_draw, let_down and uncertainty", "draw force [lbf]"),
    ("arrow_gr", "in chronograph", "arrow mass [gr]"),
    ("speed_fps", "in chronograph and uncertainty", "arrow speed [ft/s]"),
)
TOP_KEYS = ("force_draw", "let_down", "chronograph", "uncertainty", "extra", "notes")

# size caps: a recording is tens of points; far more is a mistake, and would take hours
MAX_CURVE_POINTS = 500
MAX_SHOTS = 500
MAX_ARROWS = 20            # distinct arrow masses (the diagnosis shoots each one)
MAX_FILE_BYTES = 5_000_000
MAX_FORCE = 1000.0 * u.LBF
MAX_DRAW = 120.0 * u.IN
UNCERTAINTY_RANGE = {"force_lbf": (1e-3, 10.0), "speed_fps": (1e-3, 20.0)}


@dataclass(frozen=True)
class Recording:
    """A bow's measurements, SI inside.

    Attributes
    ----------
    draw, force : ndarray
        Force-draw curve: draw [m], force [N].
    arrow_mass, speed : ndarray
        Chronograph: arrow mass [kg], speed [m/s].
    letdown_draw, letdown_force : ndarray or None
        Let-down curve [m], [N], if recorded.
    sigma_force, sigma_speed : float
        1σ noise of one force reading [N] and one speed [m/s].
    sigma_estimated : dict
        Which of the two were estimated from the data rather than given.
    extra : dict
        Further channels as read (the file's ``extra``).
    notes : str
        The file's free text.
    """

    draw: np.ndarray
    force: np.ndarray
    arrow_mass: np.ndarray
    speed: np.ndarray
    letdown_draw: np.ndarray | None = None
    letdown_force: np.ndarray | None = None
    sigma_force: float = 0.15 * u.LBF
    sigma_speed: float = 0.7 * u.FPS
    sigma_estimated: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    notes: str = ""

    @property
    def has_letdown(self) -> bool:
        return self.letdown_draw is not None


def _array(values: Any, where: str, cap: int = MAX_CURVE_POINTS) -> np.ndarray:
    if not isinstance(values, (list, tuple)):
        raise RecordingError(f"{where}: expected a list of numbers, got {_short(values)}")
    if len(values) > cap:
        raise RecordingError(f"{where}: {len(values)} values; at most {cap}")
    out = []
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise RecordingError(f"{where}[{i}]: expected a number, got {_short(v)}")
        try:
            v = float(v)
        except OverflowError:
            raise RecordingError(f"{where}[{i}]: the number {_short(v)} is far too "
                                 f"large") from None
        if not math.isfinite(v):
            raise RecordingError(f"{where}[{i}]: must be a finite number, got "
                                 f"{_nonfinite(v)}")
        out.append(v)
    return np.array(out)


def _find(table: dict, base: str, where: str, cap: int = MAX_CURVE_POINTS
          ) -> tuple[np.ndarray, str]:
    keys = [k for k in table if k.split("_", 1)[0] == base]
    if not keys:
        raise RecordingError(f"{where}: missing {base}_... (e.g. {base}_"
                             f"{next(iter(ALT_UNITS[base]))})")
    if len(keys) > 1:
        raise RecordingError(f"{where}: {base} given twice ({', '.join(keys)})")
    key = keys[0]
    unit = key.split("_", 1)[1] if "_" in key else ""
    if unit not in ALT_UNITS[base]:
        raise RecordingError(f"{where}.{key}: unknown unit {unit!r}; use one of "
                             f"{', '.join(base + '_' + x for x in ALT_UNITS[base])}")
    return _array(table[key], f"{where}.{key}", cap) * ALT_UNITS[base][unit], key


def _channel(data: dict, name: str) -> tuple[np.ndarray, np.ndarray]:
    table = data[name]
    xb, yb = ("arrow", "speed") if name == "chronograph" else ("draw", "force")
    known = f"{xb}_{next(iter(ALT_UNITS[xb]))}, {yb}_{next(iter(ALT_UNITS[yb]))}"
    if not isinstance(table, dict):
        raise RecordingError(f"{name}: expected an object with two arrays ({known})")
    for k in table:
        if not isinstance(k, str) or k.split("_", 1)[0] not in (xb, yb):
            raise RecordingError(f"{name}: unknown key {k!r}; known keys: {known} (other units: "
                                 f"{', '.join(xb + '_' + x for x in list(ALT_UNITS[xb])[1:])}, "
                                 f"{', '.join(yb + '_' + x for x in list(ALT_UNITS[yb])[1:])})")
    cap = MAX_SHOTS if name == "chronograph" else MAX_CURVE_POINTS
    x, xk = _find(table, xb, name, cap)
    y, yk = _find(table, yb, name, cap)
    unknown = [k for k in table if k not in (xk, yk)]
    if unknown:
        raise RecordingError(f"{name}: unknown key {unknown[0]!r}; expected {xk}, {yk}")
    if len(x) != len(y):
        raise RecordingError(f"{name}: {xk} has {len(x)} values but {yk} has {len(y)}; "
                             f"they must have the same length")
    return x, y


def _check_curve(name: str, draw: np.ndarray, force: np.ndarray) -> None:
    """Draws positive and within reach, forces not negative (beyond 1 lbf of noise) and not
    beyond any bow's."""
    if np.any(draw <= 0):
        i = int(np.argmax(draw <= 0))
        raise RecordingError(f"{name}.draw_in[{i}]: draws must be positive, got "
                             f"{draw[i] / u.IN:g} in")
    if np.any(draw > MAX_DRAW):
        i = int(np.argmax(draw > MAX_DRAW))
        raise RecordingError(f"{name}.draw_in[{i}]: {draw[i] / u.IN:g} in is beyond any "
                             f"bow's draw (at most {MAX_DRAW / u.IN:g} in)")
    if np.any(force < -1.0 * u.LBF):
        i = int(np.argmax(force < -1.0 * u.LBF))
        raise RecordingError(f"{name}.force_lbf[{i}]: a negative draw force "
                             f"({force[i] / u.LBF:g} lbf); the string pushes the hand only "
                             f"by the scale's noise")
    if np.any(force > MAX_FORCE):
        i = int(np.argmax(force > MAX_FORCE))
        raise RecordingError(f"{name}.force_lbf[{i}]: {force[i] / u.LBF:g} lbf is beyond any "
                             f"bow's draw force (at most {MAX_FORCE / u.LBF:g} lbf)")


def _smooth_noise(x: np.ndarray, y: np.ndarray) -> float:
    """Noise of a smooth curve's readings from its third differences (exact for white noise on a
    locally quadratic curve): var(Δ³y) = 20 σ² on evenly spaced points."""
    order = np.argsort(x)
    d3 = np.diff(y[order], 3)
    return float(np.sqrt(np.mean(d3**2) / 20.0)) if d3.size else float("nan")


def from_dict(data: dict) -> Recording:
    """Build a :class:`Recording` from the parsed JSON."""
    if not isinstance(data, dict):
        raise RecordingError("recording: expected a JSON object of channels")
    for key in data:
        if key not in TOP_KEYS:
            raise RecordingError(f"{key}: unknown key; known keys: {', '.join(TOP_KEYS)} "
                                 f"(see bowlib.recording.RECORDING_KEYS)")
    for name in ("force_draw", "chronograph"):
        if name not in data:
            raise RecordingError(f"{name}: missing (a recording needs the force-draw curve and "
                                 f"chronograph speeds)")
    draw, force = _channel(data, "force_draw")
    if len(draw) < MIN_CURVE_POINTS:
        raise RecordingError(f"force_draw: too few points ({len(draw)}); need at least "
                             f"{MIN_CURVE_POINTS}")
    if np.any(np.diff(draw) <= 0):
        i = int(np.argmax(np.diff(draw) <= 0)) + 1
        raise RecordingError(f"force_draw.draw_in: must be strictly increasing, but value {i} "
                             f"({draw[i] / u.IN:g} in) follows {draw[i - 1] / u.IN:g} in")
    _check_curve("force_draw", draw, force)
    mass, speed = _channel(data, "chronograph")
    if len(mass) < 1:
        raise RecordingError("chronograph: too few points (0); need at least one shot")
    for i, (m, v) in enumerate(zip(mass, speed)):
        if m <= 0:
            raise RecordingError(f"chronograph.arrow_gr[{i}]: must be positive, got {m / u.GR:g}")
        if m > MAX_ARROW_MASS:
            raise RecordingError(f"chronograph.arrow_gr[{i}]: {m / u.GR:g} gr is beyond any "
                                 f"arrow (at most {MAX_ARROW_MASS / u.GR:g} gr)")
        if v <= 0:
            raise RecordingError(f"chronograph.speed_fps[{i}]: must be positive, got "
                                 f"{v / u.FPS:g}")
        if v > 600 * u.FPS:
            raise RecordingError(f"chronograph.speed_fps[{i}]: {v / u.FPS:g} ft/s is not a "
                                 f"bow's arrow speed")
    distinct = len(np.unique(mass))
    if distinct > MAX_ARROWS:
        raise RecordingError(f"chronograph.arrow_gr: {distinct} different arrows; at most "
                             f"{MAX_ARROWS} (the diagnosis shoots each of them many times)")
    ld_draw = ld_force = None
    if "let_down" in data:
        ld_draw, ld_force = _channel(data, "let_down")
        if len(ld_draw) < MIN_CURVE_POINTS:
            raise RecordingError(f"let_down: too few points ({len(ld_draw)}); need at least "
                                 f"{MIN_CURVE_POINTS}")
        _check_curve("let_down", ld_draw, ld_force)
        order = np.argsort(ld_draw)
        ld_draw, ld_force = ld_draw[order], ld_force[order]
        if np.any(np.diff(ld_draw) <= 0):
            i = int(np.argmax(np.diff(ld_draw) <= 0))
            raise RecordingError(f"let_down.draw_in: the draw {ld_draw[i] / u.IN:g} in is "
                                 f"repeated")
    estimated = {}
    unc = data.get("uncertainty", {})
    if not isinstance(unc, dict):
        raise RecordingError("uncertainty: expected an object")
    for key in unc:
        if key not in ("force_lbf", "speed_fps"):
            raise RecordingError(f"uncertainty: unknown key {key!r}; known keys: force_lbf, "
                                 f"speed_fps")
    for key, value in unc.items():
        v = _array([value], f"uncertainty.{key}")[0]
        lo, hi = UNCERTAINTY_RANGE[key]
        if v <= 0:
            raise RecordingError(f"uncertainty.{key}: must be positive, got {v:g}")
        if not lo <= v <= hi:
            unit = key.split("_", 1)[1].replace("fps", "ft/s")
            raise RecordingError(f"uncertainty.{key}: {v:g} {unit} is out of range [{lo:g}, "
                                 f"{hi:g}] for the 1 sigma noise of one reading")
    if "force_lbf" in unc:
        sf = _array([unc["force_lbf"]], "uncertainty.force_lbf")[0] * u.LBF
    else:
        sf = _smooth_noise(draw, force)
        sf = max(sf, 0.02 * u.LBF) if math.isfinite(sf) else 0.15 * u.LBF
        estimated["force_lbf"] = sf / u.LBF
    if "speed_fps" in unc:
        sv = _array([unc["speed_fps"]], "uncertainty.speed_fps")[0] * u.FPS
    else:
        groups = [speed[mass == m] for m in np.unique(mass)]
        dev = np.concatenate([g - g.mean() for g in groups if g.size > 1]) if any(
            g.size > 1 for g in groups) else np.array([])
        dof = sum(g.size - 1 for g in groups if g.size > 1)
        sv = float(np.sqrt(np.sum(dev**2) / dof)) if dof >= 2 else 1.0 * u.FPS
        sv = max(sv, 0.1 * u.FPS)
        estimated["speed_fps"] = sv / u.FPS
    extra = data.get("extra", {})
    if not isinstance(extra, dict):
        raise RecordingError(f"extra: expected an object of further channels, got "
                             f"{_short(extra)}")
    notes = data.get("notes", "")
    if not isinstance(notes, str):
        raise RecordingError(f"notes: expected text, got {_short(notes)}")
    extra = dict(extra)
    return Recording(draw=draw, force=force, arrow_mass=mass, speed=speed,
                     letdown_draw=ld_draw, letdown_force=ld_force, sigma_force=float(sf),
                     sigma_speed=float(sv), sigma_estimated=estimated, extra=extra,
                     notes=notes)


def _reject_constant(name: str):
    raise RecordingError(f"recording: {name} is not a finite number (JSON has no {name})")


def loads(text: str) -> Recording:
    """Parse a recording from JSON text (a leading UTF-8 byte-order mark is skipped)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise RecordingError(f"recording is not valid JSON: {exc}") from None
    except RecursionError:
        raise RecordingError("recording: arrays or objects nested too deeply") from None
    return from_dict(data)


def load(path: str | Path) -> Recording:
    """Read a recording (JSON)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise RecordingError(f"cannot read recording {str(path)!r}: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise RecordingError(f"{path.name}: {len(raw)} bytes; a recording is at most "
                             f"{MAX_FILE_BYTES} bytes")
    text = decode_text(raw, path.name, RecordingError)
    try:
        return loads(text)
    except RecordingError as exc:
        raise RecordingError(f"{path.name}: {exc}") from None


def to_dict(rec: Recording) -> dict:
    """The JSON object of a recording (archers' units)."""
    out: dict[str, Any] = {
        "force_draw": {"draw_in": list(rec.draw / u.IN), "force_lbf": list(rec.force / u.LBF)},
        "chronograph": {"arrow_gr": list(rec.arrow_mass / u.GR),
                        "speed_fps": list(rec.speed / u.FPS)},
    }
    if rec.has_letdown:
        out["let_down"] = {"draw_in": list(rec.letdown_draw / u.IN),
                           "force_lbf": list(rec.letdown_force / u.LBF)}
    unc = {}
    if "force_lbf" not in rec.sigma_estimated:
        unc["force_lbf"] = rec.sigma_force / u.LBF
    if "speed_fps" not in rec.sigma_estimated:
        unc["speed_fps"] = rec.sigma_speed / u.FPS
    if unc:
        out["uncertainty"] = unc
    if rec.extra:
        out["extra"] = dict(rec.extra)
    if rec.notes:
        out["notes"] = rec.notes
    return out


def dumps(rec: Recording) -> str:
    return json.dumps(to_dict(rec), indent=1)


def dump(rec: Recording, path: str | Path) -> None:
    Path(path).write_text(dumps(rec), encoding="utf-8")


def channel_from_csv(path: str | Path) -> dict[str, list[float]]:
    """One channel from a CSV file with a header row naming its two columns with units, e.g.
    ``draw_in,force_lbf`` or ``arrow_gr,speed_fps``: returns ``{column: values}`` ready to put
    under a channel name of the JSON format."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise RecordingError(f"cannot read {str(path)!r}: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise RecordingError(f"{path.name}: {len(raw)} bytes; at most {MAX_FILE_BYTES}")
    text = decode_text(raw, path.name, RecordingError)
    rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise RecordingError(f"{path.name}: expected a header row and data rows")
    header = [h.strip() for h in rows[0]]
    if len(header) != 2:
        raise RecordingError(f"{path.name}: expected two columns, got {len(header)} ({header})")
    cols: dict[str, list[float]] = {h: [] for h in header}
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != 2:
            raise RecordingError(f"{path.name}, line {lineno}: expected 2 values, got {len(row)}")
        for h, cell in zip(header, row):
            try:
                value = float(cell)
                if not math.isfinite(value):
                    raise ValueError
                cols[h].append(value)
            except ValueError:
                raise RecordingError(f"{path.name}, line {lineno}: {h} is not a number: "
                                     f"{cell!r}") from None
    return cols


def from_csv(force_draw: str | Path, chronograph: str | Path, let_down: str | Path | None = None,
             uncertainty: dict | None = None) -> Recording:
    """A recording from one CSV file per channel."""
    data: dict[str, Any] = {"force_draw": channel_from_csv(force_draw),
                            "chronograph": channel_from_csv(chronograph)}
    if let_down is not None:
        data["let_down"] = channel_from_csv(let_down)
    if uncertainty:
        data["uncertainty"] = dict(uncertainty)
    return from_dict(data)
