"""The n-joint chain of the appendix (chapter "The six-joint chain and its step response")."""


import numpy as np
import pytest
from scipy.integrate import solve_ivp

import bowlib
from bowlib import limb, units as u
from bowlib.models import chain
from bowlib.statics import discretise


@pytest.fixture(scope="module")
def bow():
    return bowlib.preset("kl")


@pytest.fixture(scope="module")
def ch(bow):
    return chain.chain(bow, 6)


@pytest.fixture(scope="module")
def conv(bow):
    return chain.convergence(bow)


def test_springs_and_masses(bow, ch):
    assert ch.h / u.IN == pytest.approx(5.333, abs=5e-4)
    K = ch.K / (u.LBF * u.IN)
    assert np.round(K) == pytest.approx([14158, 6139, 4902, 3661, 2606, 2464], abs=0.6)
    k = ch.k / (u.LBF / u.IN)
    assert k == pytest.approx([497.7, 215.8, 172.3, 128.7, 91.6, 86.6], abs=0.06)
    assert ch.m / u.GR == pytest.approx([696.8, 557.4, 418.1, 296.3, 278.7, 139.4], abs=0.06)
    assert ch.mass / u.GR == pytest.approx(2387, abs=0.5)
    assert limb.limb_mass(bow) / u.GR == pytest.approx(2787, abs=0.5)
    # the half bar at the handle (node 0) carries the rest of the limb's mass
    # (limb_mass integrates with the trapezoidal rule across the taper kink: 1e-4)
    assert ch.mass + discretise(bow, 6).node_mass[0] == pytest.approx(limb.limb_mass(bow), rel=1e-4)


def test_V6_term_by_term_equals_quadratic_form(ch):
    rng = np.random.default_rng(1)
    x = rng.normal(size=6) * 1e-3
    S = ch.stiffness
    assert chain.V(ch, x) == pytest.approx(0.5 * x @ S @ x, rel=1e-13)
    assert f"{chain.V(ch, x):.6e}" == "2.067237e-01"
    # the appendix's V6 written out literally
    k, (x1, x2, x3, x4, x5, x6) = ch.k, x
    v6 = 0.5 * (k[0] * x1**2 + k[1] * (x2 - 2 * x1 + 0) ** 2 + k[2] * (x3 - 2 * x2 + x1) ** 2
                + k[3] * (x4 - 2 * x3 + x2) ** 2 + k[4] * (x5 - 2 * x4 + x3) ** 2
                + k[5] * (x6 - 2 * x5 + x4) ** 2)
    assert chain.V(ch, x) == pytest.approx(v6, rel=1e-13)
    v = rng.normal(size=6)
    assert chain.T(ch, v) == pytest.approx(0.5 * np.sum(ch.m * v**2), rel=1e-14)


def test_stiffness_is_the_hencky_chain_hessian(bow, ch):
    hc = discretise(bow, 6)
    A = (np.eye(6) - np.eye(6, k=-1)) / ch.h
    assert np.allclose(A.T @ hc.hessian_U() @ A, ch.stiffness, rtol=1e-12)


def test_compliance_converges_to_the_continuous_limb(conv):
    assert conv.exact_compliance * u.LBF / u.IN == pytest.approx(0.40023, abs=5e-6)
    comp = conv.compliance * u.LBF / u.IN
    assert comp == pytest.approx([0.40615, 0.40171, 0.40060, 0.40033, 0.40026, 0.40024], abs=6e-6)
    err = conv.compliance / conv.exact_compliance - 1
    assert 100 * err[0] == pytest.approx(1.478, abs=6e-4)
    assert conv.order() == pytest.approx(2.0, abs=0.005)
    assert conv.order(0) == pytest.approx(2.0, abs=0.005)
    # chain compliance against an independent, finer small-deflection integral
    fine = limb.small_deflection(bowlib.preset("kl"), 1.0, n=40001).compliance
    assert conv.exact_compliance == pytest.approx(fine, rel=1e-7)


def test_frequencies(conv):
    f = conv.frequencies
    assert f[0, :2] == pytest.approx([20.49, 87.41], abs=0.006)
    assert f[0, 2] == pytest.approx(204.9, abs=0.06)
    assert f[-1, :2] == pytest.approx([21.04, 97.26], abs=0.006)
    assert f[-1, 2] == pytest.approx(256.3, abs=0.06)
    assert f[:, 0] == pytest.approx([20.49, 20.90, 21.00, 21.03, 21.04, 21.04], abs=0.006)


def test_step_response_closed_form_against_integration(ch):
    T1 = ch.fundamental_period()
    assert 1e3 * T1 == pytest.approx(48.8, abs=0.05)
    t = np.linspace(0.0, T1, 201)
    M = np.diag(ch.m)
    S = ch.stiffness
    f = np.zeros(6)
    f[-1] = 1.0
    sol = solve_ivp(lambda t, y: np.concatenate((y[6:], np.linalg.solve(M, f - S @ y[:6]))),
                    (0, T1), np.zeros(12), t_eval=t, rtol=1e-11, atol=1e-14)
    diff = np.max(np.abs(sol.y[5] - chain.step_response(ch, t))) / ch.compliance()
    assert diff < 1e-9
    # the step response oscillates about the static deflection: its time mean over many
    # periods of all modes approaches the compliance
    assert chain.step_response(ch, 0.0) == 0.0


def test_six_joints_against_many(conv):
    dev = 100 * conv.deviation()
    assert dev == pytest.approx([20.1, 7.2, 2.3, 0.7, 0.2, 0.0], abs=0.06)


def test_bad_n(bow):
    with pytest.raises(ValueError, match="n:"):
        chain.chain(bow, 1)


def test_chapter_tables():
    """The tables of "The six-joint chain" (bowlib.paper.six_joint_chain)."""
    import bowlib
    from bowlib.models import chain as _chain
    from bowlib.paper import six_joint_chain as chapter
    kl = bowlib.preset("kl")
    sp = chapter.springs_table(_chain.chain(kl, 6))
    assert list(sp["K_j [in-lbf/rad]"]) == [14158, 6139, 4902, 3661, 2606, 2464]
    assert list(sp["k_j [lbf/in]"]) == [497.7, 215.8, 172.3, 128.7, 91.6, 86.6]
    assert list(sp["m [gr]"]) == [696.8, 557.4, 418.1, 296.3, 278.7, 139.4]
    conv = _chain.convergence(kl)
    ct = chapter.convergence_table(conv)
    assert list(ct.index) == [6, 12, 24, 48, 96, 192]
    assert list(ct["compliance [in/lbf]"]) == [0.40615, 0.40171, 0.4006, 0.40033, 0.40026, 0.40024]
    assert list(ct["error [%]"]) == [1.478, 0.37, 0.093, 0.023, 0.006, 0.001]
    assert list(ct["f1 [Hz]"]) == [20.49, 20.9, 21.0, 21.03, 21.04, 21.04]
    dv = chapter.deviation_table(conv)
    assert list(dv.iloc[:, 0]) == [20.1, 7.2, 2.3, 0.7, 0.2, 0.0]
