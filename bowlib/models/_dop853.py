"""A lean DOP853 integrator for the few-degree-of-freedom lumped models.

The algorithm, coefficients, error norm and step-size control are those of
:class:`scipy.integrate.DOP853` (Hairer, Nørsett & Wanner's DOP853, order 8 with a 5(3) error
estimate and a 7th-order dense output), written for states of a handful of plain floats: with
four unknowns the array overhead of the general solver costs more than the right-hand side.
Events are located like :func:`scipy.integrate.solve_ivp` does, by Brent's method on the dense
output.  The tests compare it with ``solve_ivp(method="DOP853")``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from scipy.integrate._ivp import dop853_coefficients as _c
from scipy.optimize import brentq

__all__ = ["integrate", "Solution"]

_NS = _c.N_STAGES                                      # 12
_A = [[float(v) for v in row] for row in _c.A]
_C = [float(v) for v in _c.C]
_B = [float(v) for v in _c.B]
_E3 = [float(v) for v in _c.E3]
_E5 = [float(v) for v in _c.E5]
_D = [[float(v) for v in row] for row in _c.D]
# stage s combines the earlier stages j with nonzero A[s][j]
_AS = [[(j, _A[s][j]) for j in range(s) if _A[s][j] != 0.0] for s in range(_c.N_STAGES_EXTENDED)]
_BS = [(j, b) for j, b in enumerate(_B) if b != 0.0]
_E3S = [(j, e) for j, e in enumerate(_E3) if e != 0.0]
_E5S = [(j, e) for j, e in enumerate(_E5) if e != 0.0]
_DS = [[(j, d) for j, d in enumerate(row) if d != 0.0] for row in _D]

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / 8.0
_EPS = 2.220446049250313e-16


@dataclass
class _Step:
    t_old: float
    h: float
    y_old: list
    y: list
    f_old: list
    f: list
    K: list
    F: list | None = None


@dataclass
class Solution:
    """Result of :func:`integrate`: accepted step times and states, the event, the counts."""

    t: list
    y: list
    t_event: float | None
    y_event: list | None
    nfev: int
    steps: list = field(repr=False)
    fun: object = field(repr=False)

    def _dense(self, st: _Step):
        if st.F is None:
            K, h, n = st.K, st.h, len(st.y_old)
            for s in range(_NS + 1, _c.N_STAGES_EXTENDED):
                yy = [st.y_old[i] + h * sum(a * K[j][i] for j, a in _AS[s]) for i in range(n)]
                K.append(self.fun(st.t_old + _C[s] * h, yy))
                self.nfev += 1
            dy = [st.y[i] - st.y_old[i] for i in range(n)]
            F = [dy, [h * st.f_old[i] - dy[i] for i in range(n)],
                 [2.0 * dy[i] - h * (st.f[i] + st.f_old[i]) for i in range(n)]]
            for row in _DS:
                F.append([h * sum(d * K[j][i] for j, d in row) for i in range(n)])
            st.F = F
        return st.F

    def at(self, t: float, st: _Step | None = None) -> list:
        """State at time ``t`` from the dense output."""
        if st is None:
            st = self.steps[max(0, min(len(self.steps) - 1,
                                       _bisect(self.t, t) - 1))]
        F = self._dense(st)
        x = (t - st.t_old) / st.h
        n = len(st.y_old)
        y = [0.0] * n
        for k, f in enumerate(reversed(F)):
            w = x if k % 2 == 0 else 1.0 - x
            for i in range(n):
                y[i] = (y[i] + f[i]) * w
        return [y[i] + st.y_old[i] for i in range(n)]


def _bisect(ts: list, t: float) -> int:
    lo, hi = 0, len(ts)
    while lo < hi:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid + 1
        else:
            hi = mid
    return lo


def integrate(fun, t0: float, y0, t_max: float, rtol: float, atol, first_step: float,
              event=None, direction: float = -1.0, reject_outside: bool = False) -> Solution:
    """Integrate ``y' = fun(t, y)`` (lists of floats) from ``t0`` until ``event(t, y)`` crosses
    zero in ``direction`` (terminal) or ``t_max``.  With ``reject_outside``, a step whose stage
    raises ValueError (outside ``fun``'s domain) is rejected and retried shorter.

    Raises
    ------
    RuntimeError
        If the step size underflows.
    """
    n = len(y0)
    y = [float(v) for v in y0]
    atol = [float(a) for a in atol]
    t = float(t0)
    f = list(fun(t, y))
    nfev = 1
    h_abs = float(first_step)
    ts, ys, steps = [t], [y], []
    g_old = event(t, y) if event is not None else None
    sol = Solution(t=ts, y=ys, t_event=None, y_event=None, nfev=0, steps=steps, fun=fun)
    while t < t_max:
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        rejected = False
        while True:
            if h_abs < min_step:
                raise RuntimeError("step size too small")
            h = min(h_abs, t_max - t)
            K = [f]
            try:
                for s in range(1, _NS):
                    yy = [y[i] + h * sum(a * K[j][i] for j, a in _AS[s]) for i in range(n)]
                    K.append(list(fun(t + _C[s] * h, yy)))
                y_new = [y[i] + h * sum(b * K[j][i] for j, b in _BS) for i in range(n)]
                f_new = list(fun(t + h, y_new))
            except ValueError:
                if not reject_outside:
                    raise
                # a stage left the domain of ``fun``: a shorter step
                h_abs = 0.25 * h
                rejected = True
                continue
            nfev += _NS
            K.append(f_new)
            e5 = e3 = 0.0
            for i in range(n):
                sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                r5 = sum(e * K[j][i] for j, e in _E5S) / sc
                r3 = sum(e * K[j][i] for j, e in _E3S) / sc
                e5 += r5 * r5
                e3 += r3 * r3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs = h * factor
                break
            h_abs = h * max(MIN_FACTOR, SAFETY * err**_EXPONENT)
            rejected = True
        st = _Step(t_old=t, h=h, y_old=y, y=y_new, f_old=f, f=f_new, K=K)
        steps.append(st)
        t, y, f = t + h, y_new, f_new
        ts.append(t)
        ys.append(y)
        if event is not None:
            g = event(t, y)
            if (direction < 0 and g_old > 0 >= g) or (direction > 0 and g_old < 0 <= g):
                sol.nfev = nfev

                def g_at(tt, st=st):
                    return event(tt, sol.at(tt, st))

                if g == 0.0:
                    te = t
                else:
                    te = brentq(g_at, st.t_old, t, xtol=4 * _EPS, rtol=4 * _EPS)
                sol.t_event = te
                sol.y_event = sol.at(te, st)
                return sol
            g_old = g
    sol.nfev = nfev
    return sol
