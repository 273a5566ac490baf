"""The flexible string of the detailed model (bowlib.models.flexible): conservation, convergence
in bars, string segments and time step, the massless-string limit, the independent mass-spring
solver, VirtualBow 0.9.1's figures, unilateral contact and re-contact, the bow-file key, the API
and the CLI."""

import io
import json
import math
from contextlib import redirect_stdout

import numpy as np
import pytest

import bowlib
from bowlib import units as u
from bowlib.bow import BowFileError, dumps, loads
from bowlib.cli import main
from bowlib.models import detailed as d
from bowlib.models import flexible as fx
from bowlib.check.mass_spring import mass_spring_many

KL = bowlib.preset("kl")
FLEX = dict(string_model="flexible")


def speeds(bows, masses=None, **kw):
    shots = d.shoot_many(bows, masses, record=False, **{**FLEX, **kw})
    return np.array([s.arrow_speed for s in shots])


@pytest.fixture(scope="module")
def kl_flex():
    return d.simulate(KL, **FLEX)


# --- conservation and the contact ------------------------------------------------------------

@pytest.mark.parametrize("bow", [
    KL,
    KL.replace(string=dict(EA=2000 * u.LBF, centre_mass=20 * u.GR)),
    KL.replace(string=dict(mass=300 * u.GR, EA=1e6), limb=dict(set=1.5 * u.IN, tip_mass=15 * u.GR)),
    KL.replace(limb=dict(set=-1.0 * u.IN), arrow=dict(mass=150 * u.GR)),
])
def test_lossless_energy_balance(bow):
    """Without friction the energy at exit adds up to the stored energy (≤ 1e-3; measured
    ≤ 6e-5), and nothing is dissipated."""
    m = d.simulate(bow, **FLEX)
    assert abs(m.energy_error) < 1e-3
    assert abs(m.energy_error) < 2e-4
    assert m.shot.energy_balance["dissipated"] == pytest.approx(0.0, abs=1e-9)
    total = sum(m.energy[k] for k in m.energy)
    # the balance holds all along the shot, not only at exit
    assert np.max(np.abs(total - m.shot.stored_energy)) < 2e-4 * m.shot.stored_energy


def test_contact_force_and_tension_never_pull(kl_flex):
    """Unilateral contact and tension-only segments: the string's push on the arrow and every
    segment's tension are never negative; at release the push is a little less than the draw
    force (the string's centre node takes its share)."""
    assert np.all(kl_flex.contact_force >= 0.0)
    assert np.all(kl_flex.segment_tension >= 0.0)
    W = kl_flex.shot.draw_weight
    assert 0.7 * W < kl_flex.contact_force[0] < W
    assert kl_flex.string_nodes.shape == (len(kl_flex.time), fx.DEFAULT_SEGMENTS + 1, 2)
    # the string centre stays on the line of aim; the tip node is the limb's tip
    assert np.all(kl_flex.string_nodes[:, -1, 1] == 0.0)
    tip = np.array([kl_flex.limb(i)[-1] for i in (0, len(kl_flex.time) // 2, -1)])
    assert np.allclose(kl_flex.string_nodes[[0, len(kl_flex.time) // 2, -1], 0], tip)


def test_string_flexes(kl_flex):
    """The string is straight at release and visibly bent during the power stroke (its middle
    node leaves the tip-centre line)."""
    X = kl_flex.string_nodes
    mid = X[:, fx.DEFAULT_SEGMENTS // 2]
    chord = 0.5 * (X[:, 0] + X[:, -1])
    off = np.hypot(*(mid - chord).T)
    assert off[0] < 1e-9
    assert off.max() > 2e-3          # millimetres: a heavy (105 gr) string sags and whips


def test_friction_is_accounted():
    """Hysteresis and Kelvin–Voigt damping: the balance still closes (the friction work is in
    'dissipated'), and the speed change by damping matches the mass-spring solver's."""
    for bow in (KL.replace(material=dict(hysteresis=0.1)),
                KL.replace(material=dict(damping=0.05))):
        m = d.simulate(bow, **FLEX)
        assert abs(m.energy_error) < 2e-4
        assert m.shot.energy_balance["dissipated"] > 0.02 * m.shot.stored_energy
    damped = KL.replace(material=dict(damping=0.05))
    f = speeds([KL, damped])
    ms = [s.arrow_speed for s in mass_spring_many([KL, damped], string_segments=8)]
    assert (f[1] / f[0] - 1.0) == pytest.approx(ms[1] / ms[0] - 1.0, abs=1e-3)


# --- convergence -----------------------------------------------------------------------------

def test_convergence_in_bars():
    """Second order in the bars (as the limb chain's statics): KL speeds at 8, 16, 32 bars
    (measured 178.569, 179.715, 179.891 ft/s; observed order 2.7)."""
    v = np.array([d.shoot(KL, n=n, **FLEX).arrow_speed for n in (8, 16, 32)])
    order = math.log2((v[1] - v[0]) / (v[2] - v[1]))
    assert 1.7 < order < 3.5
    assert np.round(v / u.FPS, 2).tolist() == pytest.approx([178.57, 179.72, 179.89], abs=0.02)
    # the default resolution is within 0.3 % of the converged speed (Richardson)
    ref = v[2] + (v[2] - v[1]) / 3.0
    assert abs(v[1] / ref - 1.0) < 3e-3


def test_convergence_in_segments():
    """The string's segments converge fast: 2, 4, 8, 16, 32 segments per half string (KL, 16
    bars): the change halves the error at least every doubling, and 8 segments are within
    0.1 % of 32."""
    v = np.array([d.shoot(KL, segments=m, **FLEX).arrow_speed for m in (2, 4, 8, 16, 32)])
    diffs = np.abs(np.diff(v))
    assert np.all(diffs[1:] < 0.5 * diffs[:-1])
    assert abs(v[2] / v[4] - 1.0) < 1e-3
    assert abs(v[3] / v[4] - 1.0) < 1e-4


def test_convergence_in_time_step():
    """Second order in dt (velocity Verlet): cfl 1.6, 0.8, 0.4; the default step is within
    1e-4 of the converged speed."""
    v = np.array([d.shoot(KL, cfl=c, **FLEX).arrow_speed for c in (1.6, 0.8, 0.4)])
    order = math.log2((v[1] - v[0]) / (v[2] - v[1]))
    assert 1.5 < order < 3.5
    assert abs(v[0] / v[2] - 1.0) < 1e-4


def test_stiff_string_keeps_the_time_step():
    """A stiff string does not shrink the time step: EA from 2 000 lbf to 1e9 N (and
    inextensible) all integrate with the limb's step, and the speed converges to the
    inextensible one."""
    steps = []
    v = []
    for EA in (2000 * u.LBF, 1e6, 1e9, math.inf):
        m = d.simulate(KL.replace(string=dict(EA=EA)), record=False, **FLEX)
        steps.append(m.dt)
        v.append(m.shot.arrow_speed)
    assert max(steps) / min(steps) < 1.01
    assert abs(v[2] / v[3] - 1.0) < 2e-4
    assert v[0] < v[1] < v[3] * 1.0005


# --- limits and the independent solver ------------------------------------------------------

def test_massless_string_limit_is_the_straight_model():
    """As the string's mass goes to zero the flexible string becomes the straight one: at 8, 2
    and 0.5 gr the difference shrinks, and it is below 1e-4 at 0.5 gr (against the straight
    model at a converged step; both with the flexible model's stand-in stiffness); a string of
    no mass is the straight model exactly."""
    diffs = []
    for gr in (8.0, 2.0, 0.5):
        b = KL.replace(string=dict(mass=gr * u.GR, EA=fx.INEXT_EA_FACTOR * 270.3313971019964))
        f = d.shoot(b, **FLEX).arrow_speed
        s = d.shoot(b, string_model="straight", cfl=0.4).arrow_speed
        diffs.append(abs(f / s - 1.0))
    assert diffs[0] > diffs[2]
    assert diffs[2] < 1e-4
    b0 = KL.replace(string=dict(mass=0.0))
    assert d.shoot(b0, **FLEX).arrow_speed == d.shoot(b0, string_model="straight").arrow_speed


@pytest.mark.parametrize("bow", [
    KL,
    KL.replace(string=dict(EA=2000 * u.LBF)),
    KL.replace(string=dict(mass=300 * u.GR)),
    KL.replace(string=dict(centre_mass=30 * u.GR)),
    KL.replace(limb=dict(set=2.0 * u.IN)),
    KL.replace(limb=dict(set=-1.0 * u.IN), arrow=dict(mass=150 * u.GR), string=dict(EA=5.4e6)),
    KL.replace(material=dict(damping=0.05)),
], ids=["kl", "EA2000", "string300", "centre30", "set2", "reflex-light", "damped"])
def test_mass_spring_solver(bow):
    """The project's independent Cartesian mass-spring solver (flexible string of 8 point
    masses, elastic bars, explicit integration, the arrow leaves at the first loss of contact;
    an inextensible string is its EA = 2e4 x brace tension, 5.4e6 N on the KL, given explicitly
    for the light arrow, whose exit follows the string's snap at brace) agrees to 0.15 %
    (measured ≤ 0.08 %, where the straight string is off by up to 1.8 %)."""
    f = d.shoot(bow, recontact=False, **FLEX).arrow_speed
    ms = mass_spring_many([bow], string_segments=8)[0].arrow_speed
    assert f == pytest.approx(ms, rel=1.5e-3)


# --- VirtualBow 0.9.1 ------------------------------------------------------------------------

# VirtualBow 0.9.1 (finite elements, 20 limb and 25 string elements), with bowlib's conventions
# (vb.py conv="bowlib": the limb a thin layer of the same EI and mass, string on the centre line,
# brace from the centre line), string EA 1e6 N: the figures of issue 9 (ft/s).
VB_KL_385 = {20.0: 183.17, 52.5: 181.90, 105.0: 179.52, 210.0: 168.27}      # string gr -> speed
VB_KL_TABLE = {(105.0, 205.0): 210.1, (105.0, 340.0): 187.9, (105.0, 475.0): 165.7,
               (311.0, 205.0): 208.4, (311.0, 340.0): 175.3, (311.0, 475.0): 154.3}


def test_virtualbow_issue_table():
    """The KL figures of issue 9 (32 bars, 12 segments per half string, as VirtualBow's 25
    elements for the whole string): every shot within 0.5 % of VirtualBow, where the straight
    string is off by up to 4.2 %.  (A light arrow on a heavy string meets the string's
    transverse waves at exit: there the speed depends on the segments by ±0.5 %, in every
    flexible-string code; see the chapter.)"""
    cases = [(s, 385.0, v) for s, v in VB_KL_385.items()] + \
        [(s, a, v) for (s, a), v in VB_KL_TABLE.items()]
    bows = [KL.replace(string=dict(mass=s * u.GR, EA=1e6)) for s, _, _ in cases]
    masses = [a * u.GR for _, a, _ in cases]
    vb = np.array([v for _, _, v in cases])
    f = speeds(bows, masses, n=32, segments=12) / u.FPS
    err = f / vb - 1.0
    assert np.max(np.abs(err)) < 5e-3
    assert math.sqrt(np.mean(err ** 2)) < 2.5e-3
    # the heavy string hardly slows the light arrow (VirtualBow: 210.1 -> 208.4 ft/s)
    light = {s: v for (s, a, _), v in zip(cases, f) if a == 205.0}
    assert light[311.0] / light[105.0] - 1.0 == pytest.approx(208.4 / 210.1 - 1.0, abs=6e-3)
    straight = speeds(bows[-3:-2] + bows[-6:-5], [205 * u.GR] * 2, string_model="straight")
    assert straight[0] / straight[1] - 1.0 < -0.05      # the straight string: 6 % slower


# VirtualBow 0.9.1 on random designs (tools/vb_flexible_refs.py --cases 10 --seed 9; vb.py
# conv="bowlib", 20 limb and 25 string elements; an inextensible string is VirtualBow's EA = 1e6
# N): each design as (length, handle, brace, draw [in], s_mid, width [in] x3, thickness [in] x3,
# set [in], tip mass [gr], E factor, density factor, string [gr], EA [lbf] or None, centre mass
# [gr]), the arrows [gr] and VirtualBow's speeds [ft/s].
VB_RANDOM = json.loads(r"""[
 {"design": [72.44299, 9.672951, 5.553175, 27.311744, 0.720383, [1.588767, 1.058893, 0.529019], [0.565891, 0.515361, 0.464832], 0.197305, 0.084391, 1.1407175, 1.19415579, 214.768069, null, 17.633343], "arrows_gr": [334.9, 341.2, 484.8], "vb_fps": [170.918, 170.042, 157.154]},
 {"design": [71.391091, 9.692953, 5.679462, 27.110395, 0.647872, [1.641431, 1.109817, 0.578203], [0.678039, 0.675939, 0.67384], 0.620786, 11.892868, 0.91828024, 0.87178872, 76.568866, 14553.379019, 5.652458], "arrows_gr": [587.5, 716.0, 798.7], "vb_fps": [191.914, 178.337, 170.517]},
 {"design": [62.943787, 7.069873, 5.838786, 28.299402, 0.608584, [1.360482, 0.878908, 0.397333], [0.668998, 0.633292, 0.597587], 0.854363, 0.0, 0.92685184, 1.10312299, 65.66699, 3088.055934, 19.551067], "arrows_gr": [747.5, 777.9, 791.9], "vb_fps": [182.509, 179.888, 178.714]},
 {"design": [69.630598, 9.618351, 6.70509, 28.372793, 0.419132, [1.207333, 0.825819, 0.444305], [0.571665, 0.535728, 0.49979], 0.620019, 0.0, 1.12823806, 1.06810249, 157.166066, 9678.514676, 0.0], "arrows_gr": [295.9, 313.4, 384.1], "vb_fps": [179.243, 176.562, 166.05]},
 {"design": [69.854208, 7.324123, 6.965859, 28.535887, 0.673755, [1.54653, 0.953196, 0.359862], [0.597564, 0.56374, 0.529917], 0.245827, 10.971895, 1.1435409, 0.9590368, 95.896269, null, 0.0], "arrows_gr": [317.2, 392.1, 525.0], "vb_fps": [219.238, 205.587, 185.362]},
 {"design": [64.608102, 8.275417, 6.630068, 28.146356, 0.537337, [1.458527, 0.946895, 0.435263], [0.613059, 0.552233, 0.491406], 1.979626, 0.0, 1.02169297, 1.1919555, 76.271726, 14432.2184, 0.0], "arrows_gr": [501.2, 552.2, 649.8], "vb_fps": [181.564, 175.308, 164.736]},
 {"design": [71.859198, 6.532674, 6.039145, 28.429773, 0.667342, [1.524417, 0.966739, 0.409062], [0.579028, 0.520873, 0.462718], 0.164316, 2.966366, 1.04723576, 0.8713072, 116.379012, 5538.212888, 0.0], "arrows_gr": [248.3, 310.9, 332.8], "vb_fps": [180.019, 175.069, 173.234]},
 {"design": [72.817394, 7.689263, 6.808112, 27.230336, 0.59869, [1.410766, 0.926816, 0.442866], [0.584641, 0.470985, 0.35733], 1.811929, 13.094144, 0.96665004, 0.9899275, 198.040535, 9465.657408, 0.0], "arrows_gr": [168.6, 174.9, 266.5], "vb_fps": [155.728, 154.218, 135.771]},
 {"design": [69.742415, 9.193559, 6.011808, 26.352757, 0.450108, [1.653073, 1.045843, 0.438612], [0.646841, 0.51759, 0.388339], 0.589925, 0.0, 0.95964999, 1.02873353, 131.654674, 14307.816351, 0.0], "arrows_gr": [258.0, 328.3, 458.5], "vb_fps": [175.022, 165.359, 152.318]},
 {"design": [67.011256, 9.404924, 6.409027, 28.458241, 0.728417, [1.551984, 1.003236, 0.454488], [0.610289, 0.578693, 0.547098], -0.566687, 1.134733, 1.13061606, 1.19159729, 112.446294, null, 0.0], "arrows_gr": [574.3, 634.2, 952.7], "vb_fps": [215.194, 207.95, 179.535]}
]""")


def _design(p):
    L, H, br, dr, sm, w, t, st, tm, Ef, rf, sg, EA, cm = p
    return KL.replace(length=L * u.IN, handle=H * u.IN, brace=br * u.IN, draw=dr * u.IN,
                      limb=dict(s=(0.0, sm, 1.0), width=tuple(x * u.IN for x in w),
                                thickness=tuple(x * u.IN for x in t), set=st * u.IN,
                                tip_mass=tm * u.GR),
                      material=dict(E=KL.material.E * Ef, density=KL.material.density * rf),
                      string=dict(mass=sg * u.GR, EA=1e6 if EA is None else EA * u.LBF,
                                  centre_mass=cm * u.GR))


def test_virtualbow_random_designs():
    """Random designs with set and reflex, elastic strings, heavy and light strings, centre and
    tip masses, three arrows each, at the default resolution (16 bars, 8 segments): median error
    ≤ 0.35 %, worst ≤ 0.9 % (measured 0.29 % and 0.82 %, mostly the bars' O(n⁻²) error: 0.15 %
    and 0.55 % with 24 bars; the straight string: see the chapter)."""
    err = []
    for case in VB_RANDOM:
        f = speeds(_design(case["design"]), [a * u.GR for a in case["arrows_gr"]]) / u.FPS
        err += list(f / np.array(case["vb_fps"]) - 1.0)
    err = np.abs(err)
    assert len(err) == 30
    assert np.median(err) < 3.5e-3
    assert np.max(err) < 9e-3


# --- re-contact ------------------------------------------------------------------------------

def test_recontact_light_arrow():
    """A light arrow (100 gr on the KL, EA 1e6 N) leaves the string early, is caught again and
    leaves for good much faster; the plastic impact's loss is in 'dissipated' and the balance
    still closes.  Taking the first separation as the exit (as other simulators do) gives the
    early, slow speed."""
    b = KL.replace(string=dict(EA=1e6), arrow=dict(mass=100 * u.GR))
    m = d.simulate(b, **FLEX)
    first = d.shoot(b, recontact=False, **FLEX)
    assert m.recontacts >= 1 and m.separations == m.recontacts + 1
    assert m.shot.arrow_speed > 1.3 * first.arrow_speed
    assert m.shot.exit_state["impact_loss"] > 0.0
    assert m.shot.energy_balance["dissipated"] == pytest.approx(
        m.shot.exit_state["impact_loss"], rel=1e-6)
    assert abs(m.energy_error) < 2e-4
    assert np.all(m.contact_force >= 0.0)
    # while apart, the arrow is ahead of the string centre
    apart = m.contact_force == 0.0
    assert np.all(m.arrow[apart] <= m.centre[apart] + 1e-12)


def test_batch_equals_single():
    """A vectorised batch gives each shot's single result."""
    bows = [KL, KL.replace(string=dict(EA=3000 * u.LBF)), KL.replace(limb=dict(set=1 * u.IN))]
    masses = [300 * u.GR, 400 * u.GR, 500 * u.GR]
    batch = speeds(bows, masses)
    single = [d.shoot(b, m, **FLEX).arrow_speed for b, m in zip(bows, masses)]
    assert batch == pytest.approx(single, rel=1e-7)     # LAPACK batch vs single: rounding


# --- the bow file, the API and the CLI -------------------------------------------------------

def test_bow_file_string_model():
    text = dumps(KL).replace("[string]\n", '[string]\nmodel = "flexible"\n')
    b = loads(text)
    assert b.string.model == "flexible"
    assert loads(dumps(b)) == b
    assert d.shoot(b).arrow_speed == d.shoot(KL, string_model="flexible").arrow_speed
    assert d.shoot(b, string_model="straight").arrow_speed == \
        d.shoot(KL, string_model="straight").arrow_speed
    with pytest.raises(BowFileError, match=r"\[string\] model"):
        loads(text.replace('"flexible"', '"bent"'))
    with pytest.raises(BowFileError, match=r"\[string\] model"):
        loads(text.replace('"flexible"', "3"))


def test_api_errors():
    with pytest.raises(ValueError, match="string_model"):
        d.shoot(KL, string_model="wobbly")
    with pytest.raises(ValueError, match="segments"):
        d.shoot(KL, segments=0, **FLEX)
    with pytest.raises(ValueError, match="method"):
        d.shoot(KL, method="rk4", **FLEX)
    with pytest.raises(ValueError, match="dt"):
        d.shoot(KL, dt=1.0, **FLEX)


def test_cli_string_flag():
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["shoot", "kl", "--string", "flexible", "--json"]) == 0
    data = json.loads(out.getvalue())
    assert data["string_model"] == "flexible"
    assert data["arrow_speed_fps"] == pytest.approx(
        d.shoot(KL, **FLEX).arrow_speed / u.FPS, rel=1e-7)
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["shoot", "kl", "--string", "straight"]) == 0
    assert "straight string" in out.getvalue()
    err = io.StringIO()
    from contextlib import redirect_stderr
    with redirect_stderr(err):
        assert main(["shoot", "kl", "--string", "bent"]) == 2
        assert main(["shoot", "kl", "--model", "simple", "--string", "flexible"]) == 2
    assert "--string" in err.getvalue()


# --- the chapter's numbers (book/flexible_string.ipynb) ---------------------------------------

def test_chapter_kooi_row_and_hickman():
    """What reconciles Kooi's .765 with each string model, and Hickman's string-weight ratios
    (the chapter's numbers)."""
    from bowlib.paper import flexible_string as fs
    kr = fs.kooi_row(KL)
    assert kr["straight"]["string_mass_gr"] == pytest.approx(183.1, abs=0.3)
    assert kr["straight"]["EA_lbf"] == pytest.approx(10169, rel=2e-3)
    assert kr["flexible"]["string_mass_gr"] == pytest.approx(150.5, abs=0.5)
    assert kr["flexible"]["EA_lbf"] == pytest.approx(7962, rel=3e-3)
    hk = fs.hickman_1937(KL)
    assert hk["yew"]["flexible"][2] == pytest.approx(0.945, abs=1.5e-3)
    assert hk["maple"]["flexible"][2] == pytest.approx(0.962, abs=1.5e-3)
    assert hk["yew"]["straight"][2] == pytest.approx(0.965, abs=1.5e-3)
    assert hk["maple"]["straight"][2] == pytest.approx(0.968, abs=1.5e-3)


def test_chapter_recontact_and_string_energy():
    from bowlib.paper import flexible_string as fs
    rc = {r["arrow_gr"]: r for r in fs.recontact_sweep(KL, arrows_gr=(100, 125, 385))}
    assert rc[100]["speed_fps"] == pytest.approx(250.5, abs=0.2)
    assert rc[100]["first_loss_fps"] == pytest.approx(148.9, abs=0.2)
    assert rc[125]["recontacts"] == 0 and rc[385]["recontacts"] == 0
    e = fs.string_energy(KL.replace(string=dict(mass=311 * u.GR, EA=1e6)), 205.0)
    assert e["straight"]["moving_share"] == pytest.approx(0.37, abs=0.01)
    assert e["flexible"]["moving_share"] == pytest.approx(0.25, abs=0.01)
    assert e["flexible"]["speed_fps"] - e["straight"]["speed_fps"] > 9.0


def test_slack_string_after_exit():
    """With heavy friction the limbs stop before brace, the string goes slack and its centre
    coasts along behind the arrow; the shot ends with the arrow's exit (not an error)."""
    b = KL.replace(material=dict(hysteresis=0.9))
    m = d.simulate(b, 355 * u.GR, **FLEX)
    s = d.shoot(b, 355 * u.GR, string_model="straight")
    assert m.shot.arrow_speed == pytest.approx(s.arrow_speed, rel=0.02)
    assert m.shot.exit_state["free_time"] > m.shot.exit_time
    assert abs(m.energy_error) < 2e-4


# --- the string tied off the centre line ([limb] string_offset_in) ----------------------------

OFFSETS = [0.3, -0.2]


@pytest.mark.parametrize("e_in", OFFSETS)
def test_string_offset_energy_balance_and_tie_point(e_in):
    """Node 0 of the string is the tip moved e perpendicular to the last bar (the straight
    model's and the statics' tie point) all along the shot, and the lossless balance closes
    (measured 2.6e-5 at +0.3 in, 3.0e-5 at −0.2 in)."""
    bow = KL.replace(limb=dict(string_offset=e_in * u.IN))
    m = d.simulate(bow, **FLEX)
    assert abs(m.energy_error) < 2e-4
    total = sum(m.energy[k] for k in m.energy)
    assert np.max(np.abs(total - m.shot.stored_energy)) < 2e-4 * m.shot.stored_energy
    for i in (0, len(m.time) // 2, -1):
        th = m.theta[i]
        tip = m.limb(i)[-1]
        tied = tip + e_in * u.IN * np.array([math.cos(th[-1]), -math.sin(th[-1])])
        assert np.allclose(m.string_nodes[i, 0], tied, atol=1e-12)
        assert np.allclose(m.shot.tip_position[i], tip, atol=1e-12)    # the limb's tip itself
    # toward the belly the bow is weaker and slower, as in the straight model
    base = d.shoot(KL, **FLEX).arrow_speed
    assert (m.shot.arrow_speed < base) == (e_in > 0)


@pytest.mark.parametrize("e_in", OFFSETS)
def test_string_offset_massless_limit_is_the_straight_model(e_in):
    """With an offset, a nearly massless flexible string (0.5 gr) still gives the straight
    model's speed to < 1e-4 (measured 8e-6, 1.3e-5), lossless and with hysteresis (the same
    friction law; measured 2.7e-5, 3.2e-5) and with Kelvin–Voigt damping (the offset in the
    implicit damping step; measured 8.7e-6 at +0.3 in); a string of no mass is the straight
    model exactly."""
    EA = fx.INEXT_EA_FACTOR * 270.3313971019964
    for mat in ({}, {"hysteresis": 0.1}, {"damping": 0.05}):
        b = KL.replace(limb=dict(string_offset=e_in * u.IN), material=mat,
                       string=dict(mass=0.5 * u.GR, EA=EA))
        f = d.shoot(b, **FLEX).arrow_speed
        s = d.shoot(b, string_model="straight", cfl=0.4).arrow_speed
        assert abs(f / s - 1.0) < 1e-4
    b0 = KL.replace(limb=dict(string_offset=e_in * u.IN), string=dict(mass=0.0))
    assert d.shoot(b0, **FLEX).arrow_speed == d.shoot(b0, string_model="straight").arrow_speed


@pytest.mark.parametrize("e_in", OFFSETS)
def test_string_offset_statics_at_brace_and_release(e_in):
    """The flexible model's string ends where bowlib.statics ties it: at brace the tie point
    is at the brace height, and at release its straight string from the tie point to the
    centre has the statics' full-draw length (the rest length stretched by the full-draw
    tension)."""
    bow = KL.replace(limb=dict(string_offset=e_in * u.IN), string=dict(EA=9000 * u.LBF))
    p = d._problems([bow], [bow.arrow.mass], d.DEFAULT_N)[0]
    b = fx._FBatch([p], fx.DEFAULT_SEGMENTS)
    b._derived_flex()
    th_b = np.asarray(p.curve.theta[0])[None]
    _, _, _, _, x, y = fx._limb_kin(b, th_b)
    sx, sy = p.curve.chain.string_point(p.curve.theta[0])
    assert (float(x[0]), float(y[0])) == pytest.approx((sx, sy), abs=1e-12)
    assert sx == pytest.approx(bow.brace, abs=1e-10)
    th0, Z0 = fx._initial(b, [p])
    X = fx._nodes(b, *fx._limb_kin(b, th0)[4:], Z0)[0]
    seg = np.hypot(*np.diff(X, axis=0).T)
    T_full = p.curve.tension[-1]
    assert seg.sum() == pytest.approx(p.l0 * (1.0 + T_full / bow.string.EA), rel=1e-9)
    assert np.allclose(seg, seg[0], rtol=1e-9)


@pytest.mark.parametrize("extra", [{}, {"damping": 0.05}], ids=["hysteresis", "hyst+damping"])
def test_lossy_massless_limit_is_the_straight_model(extra):
    """The same rate-independent friction law (resting inside its dead band) in both string
    models: a lossy KL shot (hysteresis 0.2) with a nearly massless string agrees to 1e-4 in
    speed (measured 4.7e-5; with damping 3.4e-5) and to 1e-3 in the dissipated energy."""
    b = KL.replace(material=dict(hysteresis=0.2, **extra),
                   string=dict(mass=0.5 * u.GR, EA=fx.INEXT_EA_FACTOR * 270.3313971019964))
    f = d.shoot(b, **FLEX)
    s = d.shoot(b, string_model="straight", cfl=0.4)
    assert abs(f.arrow_speed / s.arrow_speed - 1.0) < 1e-4
    Df, Ds = f.energy_balance["dissipated"], s.energy_balance["dissipated"]
    assert abs(Df / Ds - 1.0) < 1e-3
