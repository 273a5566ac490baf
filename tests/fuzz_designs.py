"""Random valid designs and mutated input files, shared by tests/test_fuzz.py and tools/fuzz.py.

A design is drawn from :data:`SPACE` (ranges real bows cover, in archers' units) and built
by :func:`make_bow`; the optional physics (hysteresis, damping, string elasticity, set,
tip and centre masses, a circular-arc tiller) is switched on at random.  The mutations of a
bow file or a recording (:func:`mutate_bow_text`, :func:`mutate_recording`) are the mistakes
and abuses a user makes: misspelled and unknown keys, wrong types, values beyond any bow,
huge and nested values, overflow, missing keys, broken syntax, bad bytes.
"""

from __future__ import annotations

import json
import math
import random
from typing import Any

from bowlib import units as u
from bowlib.bow import Arrow, Bow, Limb, Material, String, dumps, preset, validate

# ranges of the random designs (archers' units)
SPACE = {
    "length_in": (54.0, 80.0),
    "handle_frac": (0.05, 0.2),       # handle / length
    "brace_in": (5.0, 8.0),
    "draw_in": (24.0, 31.0),
    "width_root_in": (1.0, 2.0),
    "width_tip_frac": (0.25, 0.9),    # tip width / root width
    "thickness_in": (0.4, 0.75),
    "thickness_tip_frac": (0.6, 1.0),
    "E_Mpsi": (1.2, 2.2),
    "density_lb_ft3": (30.0, 55.0),
    "string_gr": (40.0, 200.0),
    "gpp": (7.0, 16.0),               # arrow grains per pound of draw weight (about)
    "hysteresis": (0.02, 0.3),
    "damping": (0.005, 0.1),
    "EA_lbf": (2000.0, 30000.0),
    "set_in": (-1.5, 2.0),
    "tip_mass_gr": (0.0, 100.0),
    "centre_mass_gr": (0.0, 40.0),
}
OPTIONS = ("hysteresis", "damping", "EA_lbf", "set_in", "tip_mass_gr", "centre_mass_gr",
           "circular_arc")


def rough_draw_weight_lbf(p: dict) -> float:
    """A rough draw weight of the design (small-deflection beam estimate, for the arrow)."""
    L1 = 0.5 * p["length_in"] * (1 - p["handle_frac"])
    w = p["width_root_in"] * (1 + p["width_tip_frac"]) / 2
    t = p["thickness_in"] * (1 + p["thickness_tip_frac"]) / 2
    EI = p["E_Mpsi"] * 1e6 * w * t**3 / 12.0
    k = 3 * EI / L1**3                       # lbf per inch of tip travel, one limb
    travel = p["draw_in"] - p["brace_in"]
    return max(2 * k * travel * 0.35, 5.0)


def make_bow(p: dict[str, Any]) -> Bow:
    """The :class:`Bow` of a point ``p`` of :data:`SPACE` (plus ``options``: the set of
    optional physics switched on)."""
    opts = p.get("options", ())
    length = p["length_in"] * u.IN
    handle = p["handle_frac"] * length
    w0 = p["width_root_in"] * u.IN
    wt = w0 * p["width_tip_frac"]
    t0 = p["thickness_in"] * u.IN
    if "circular_arc" in opts:
        limb = Limb(s=(0.0, 1.0), width=(w0, wt), thickness=None, thickness_rule="circular-arc",
                    thickness_at_handle=t0, thickness_min=t0 * 0.45 * p["thickness_tip_frac"])
    else:
        limb = Limb(s=(0.0, 0.5, 1.0), width=(w0, 0.5 * (w0 + wt), wt),
                    thickness=(t0, t0 * (1 + p["thickness_tip_frac"]) / 2,
                               t0 * p["thickness_tip_frac"]))
    import dataclasses
    limb = dataclasses.replace(
        limb, set=p["set_in"] * u.IN if "set_in" in opts else 0.0,
        tip_mass=p["tip_mass_gr"] * u.GR if "tip_mass_gr" in opts else 0.0)
    material = Material(E=p["E_Mpsi"] * 1e6 * u.PSI, density=p["density_lb_ft3"] * u.LB_FT3,
                        hysteresis=p["hysteresis"] if "hysteresis" in opts else 0.0,
                        damping=p["damping"] if "damping" in opts else 0.0)
    string = String(mass=p["string_gr"] * u.GR,
                    EA=p["EA_lbf"] * u.LBF if "EA_lbf" in opts else math.inf,
                    centre_mass=p["centre_mass_gr"] * u.GR if "centre_mass_gr" in opts else 0.0)
    arrow = Arrow(mass=p["gpp"] * rough_draw_weight_lbf(p) * u.GR)
    bow = Bow(name="fuzz", length=length, handle=handle, brace=p["brace_in"] * u.IN,
              draw=p["draw_in"] * u.IN, limb=limb, material=material, string=string,
              arrow=arrow)
    validate(bow)
    return bow


def random_point(rng: random.Random) -> dict:
    """A point of :data:`SPACE` with random options (for the campaign, without hypothesis)."""
    p = {k: rng.uniform(*v) for k, v in SPACE.items()}
    p["options"] = tuple(o for o in OPTIONS if rng.random() < 0.3)
    return p


# --- mutations of input files ------------------------------------------------------------------

BOW_MUTATIONS = (
    "misspell_key", "unknown_key", "unknown_section", "wrong_type", "huge", "tiny", "negative",
    "overflow_int", "nan", "nested", "drop_key", "duplicate", "syntax", "bad_bytes", "bom",
    "long_list", "unit", "string_value",
)
RECORDING_MUTATIONS = (
    "misspell_top", "misspell_channel_key", "unknown_uncertainty", "wrong_type", "huge",
    "negative", "overflow_int", "nan", "nested", "drop_channel", "syntax", "bad_bytes",
    "many_points", "many_arrows", "uncertainty_huge", "uncertainty_zero", "short", "letdown_neg",
    "letdown_far", "unsorted",
)

# mutations after which the file is still valid (a BOM is accepted): the CLI must succeed
VALID_AFTER = {"bom"}


def _typo(word: str, rng: random.Random) -> str:
    i = rng.randrange(len(word))
    kind = rng.randrange(3)
    if kind == 0 and len(word) > 2:
        return word[:i] + word[i + 1:]                       # drop a letter
    if kind == 1:
        return word[:i] + word[i] * 2 + word[i + 1:]         # double a letter
    return word[:i] + word[i].upper() + word[i + 1:] if word[i].islower() else word + "x"


def mutate_bow_text(text: str, kind: str, rng: random.Random) -> bytes:
    """The bow file ``text`` with one mistake of ``kind`` (bytes: some are not UTF-8)."""
    lines = text.splitlines()
    keyed = [i for i, ln in enumerate(lines) if "=" in ln and not ln.startswith("name")]
    i = rng.choice(keyed)
    key, _, value = lines[i].partition(" = ")
    if kind == "misspell_key":
        new = _typo(key, rng)
        if new == key:
            new = key + "x"
        lines[i] = f"{new} = {value}"
    elif kind == "unknown_key":
        lines.insert(i + 1, f"{rng.choice(['colour', 'brace_height_in', 'E', 'stiffness_psi'])} = 1.0")
    elif kind == "unknown_section":
        lines.append("[riser]\nlength_in = 8.0")
    elif kind == "wrong_type":
        bad = rng.choice(["true", '"fast"', "{a = 1}", "2026-01-01"])
        lines[i] = f"{key} = {bad}"
    elif kind == "huge":
        lines[i] = f"{key} = {rng.choice(['1e300', '1e200', '1e30', '1e12'])}"
    elif kind == "tiny":
        lines[i] = f"{key} = {rng.choice(['1e-300', '1e-30', '0.0', '1e-9'])}"
    elif kind == "negative":
        lines[i] = f"{key} = -{value.strip('[]').split(',')[0].strip() or '1'}"
    elif kind == "overflow_int":
        lines[i] = f"{key} = {'9' * rng.choice([310, 400, 1000])}"
    elif kind == "nan":
        lines[i] = f"{key} = {rng.choice(['nan', 'inf', '-inf'])}"
    elif kind == "nested":
        depth = rng.choice([3, 60, 500])
        lines[i] = f"{key} = {'[' * depth}1{']' * depth}"
    elif kind == "drop_key":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i + 1, lines[i])
    elif kind == "syntax":
        lines[i] = lines[i].replace("=", rng.choice([":", "==", ""]), 1)
    elif kind == "bad_bytes":
        raw = "\n".join(lines).encode()
        pos = rng.randrange(len(raw))
        return raw[:pos] + bytes([rng.choice([0xff, 0xfe, 0xc3, 0x80])]) + raw[pos:]
    elif kind == "bom":
        return b"\xef\xbb\xbf" + text.encode()
    elif kind == "long_list":
        lines[i] = f"{key} = [{', '.join(['0.5'] * rng.choice([5000, 20000]))}]"
    elif kind == "unit":
        base = key.rsplit("_", 1)[0] if "_" in key else key
        lines[i] = f"{base}_{rng.choice(['furlong', 'inch', 'IN', 'lbs'])} = {value}"
    elif kind == "string_value":
        lines[i] = f'{key} = "{value}"'
    else:
        raise ValueError(kind)
    return ("\n".join(lines) + "\n").encode("utf-8")


def base_recording() -> dict:
    """A valid recording of KL (its draw curve with 10 % hysteresis, five arrows)."""
    return {
        "force_draw": {"draw_in": [8, 12, 16, 20, 24, 28],
                       "force_lbf": [5.3, 11.7, 17.3, 22.6, 28.8, 35.4]},
        "let_down": {"draw_in": [28, 24, 20, 16, 12, 8],
                     "force_lbf": [31.9, 25.8, 20.4, 15.5, 10.6, 4.7]},
        "chronograph": {"arrow_gr": [300, 300, 400, 400, 500, 500],
                        "speed_fps": [183.9, 183.2, 167.0, 167.5, 154.3, 153.8]},
        "uncertainty": {"force_lbf": 0.15, "speed_fps": 0.7},
    }


def mutate_recording(kind: str, rng: random.Random) -> bytes:
    """:func:`base_recording` with one mistake of ``kind`` (JSON bytes)."""
    d = base_recording()
    ch = rng.choice(["force_draw", "let_down", "chronograph"])
    xk, yk = list(d[ch])
    if kind == "misspell_top":
        key = rng.choice(["let_down", "uncertainty", "chronograph"])
        d[_typo(key, rng) if rng.random() < 0.7 else rng.choice(
            ["letdown", "Let_down", "noise", "uncertainity", "let_dwn"])] = d.pop(key)
    elif kind == "misspell_channel_key":
        k = rng.choice([xk, yk])
        d[ch][_typo(k, rng) + ("" if rng.random() < 0.5 else "s")] = d[ch].pop(k)
    elif kind == "unknown_uncertainty":
        d["uncertainty"][rng.choice(["draw_in", "speed", "force", "arrow_gr"])] = 0.1
    elif kind == "wrong_type":
        d[ch][rng.choice([xk, yk])][rng.randrange(5)] = rng.choice(["12", True, None, [1], {}])
    elif kind == "huge":
        d[ch][rng.choice([xk, yk])][rng.randrange(5)] = rng.choice([1e300, 1e30, 1e9])
    elif kind == "negative":
        d[ch][rng.choice([xk, yk])][rng.randrange(5)] = -rng.choice([20.0, 300.0, 1.5])
    elif kind == "overflow_int":
        return json.dumps(d).replace("35.4", "9" * rng.choice([320, 500])).encode()
    elif kind == "nan":
        return json.dumps(d).replace("35.4", rng.choice(["NaN", "Infinity", "-Infinity"])).encode()
    elif kind == "nested":
        depth = rng.choice([3, 60, 500, 100000])
        return json.dumps(d).replace("35.4", "[" * depth + "1" + "]" * depth).encode()
    elif kind == "drop_channel":
        d.pop(rng.choice(["force_draw", "chronograph"]))
    elif kind == "syntax":
        text = json.dumps(d)
        pos = rng.randrange(len(text))
        return (text[:pos] + rng.choice(["}", ",", "\"", ":"]) + text[pos:]).encode()
    elif kind == "bad_bytes":
        raw = json.dumps(d).encode()
        pos = rng.randrange(len(raw))
        return raw[:pos] + b"\xff" + raw[pos:]
    elif kind == "many_points":
        k = rng.choice([600, 20000])
        d["force_draw"] = {"draw_in": [6.0 + 22.0 * i / k for i in range(1, k + 1)],
                           "force_lbf": [35.0 * i / k for i in range(1, k + 1)]}
    elif kind == "many_arrows":
        k = rng.choice([30, 2000])
        d["chronograph"] = {"arrow_gr": [300.0 + i for i in range(k)],
                            "speed_fps": [180.0 - 0.01 * i for i in range(k)]}
    elif kind == "uncertainty_huge":
        d["uncertainty"][rng.choice(["force_lbf", "speed_fps"])] = rng.choice([1e300, 1e6, 100.0])
    elif kind == "uncertainty_zero":
        d["uncertainty"][rng.choice(["force_lbf", "speed_fps"])] = rng.choice([0.0, -1.0, 1e-300])
    elif kind == "short":
        c = rng.choice(["force_draw", "let_down"])
        d[c] = {k: v[:3] for k, v in d[c].items()}
    elif kind == "letdown_neg":
        d["let_down"]["force_lbf"][-1] = -20.0
    elif kind == "letdown_far":
        d["let_down"]["draw_in"][0] = 100.0
    elif kind == "unsorted":
        d["force_draw"]["draw_in"][2], d["force_draw"]["draw_in"][3] = 20, 16
    else:
        raise ValueError(kind)
    return json.dumps(d).encode()


def kl_text() -> str:
    return dumps(preset("kl"))
