"""Occupant restraint: the force is continuous when the slack is taken up.

With the offset rule the belt's damper force is limited to its spring force
(``|rc s'| <= rk (s - delta)``), so the restraint force starts from zero and
grows with the stretch; checked against scipy's solve_ivp on the same law and
against the former full-strength damper, which stepped within one sample.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from crashlpm.models import get_model

M1, M2, V0 = 1500.0, 78.0, 56.5 / 3.6
P = {"k": 3.0e5, "kn": 2.0e6, "c": 2.0e4, "cn": 20.0, "rk": 6.0e4, "rc": 4.0e3}
SLACK = 0.08
DT = 1e-5
T_END = 0.06   # the vehicle is still in contact with the barrier


def _kernel():
    t = np.arange(round(T_END / DT) + 1) * DT
    r = get_model("occupant", slack_m=SLACK).simulate(P, mass_kg=M1, speed_mps=V0,
                                                     mass2_kg=M2, time=t, scheme="rk4")
    return t, r


def _restraint(s, ds):
    d = s - SLACK
    if d < 0.0:
        return 0.0
    fs = P["rk"] * d
    return max(fs + min(max(P["rc"] * ds, -fs), fs), 0.0)


def test_restraint_force_starts_from_zero_at_engagement():
    _, r = _kernel()
    veh, occ = r.bodies
    s = occ.x - veh.x
    first = int(np.argmax(s >= SLACK))
    assert first > 100
    rel = occ.v[first] - veh.v[first]
    assert rel > 2.0          # the occupant meets the belt at speed
    # the former full-strength damper stepped to rc * s' within one sample
    step = P["rc"] * rel
    assert occ.force[first] <= 2 * P["rk"] * (s[first] - SLACK) + 1e-9
    assert occ.force[first] < 1e-3 * step
    # no step afterwards either: the largest change between samples is small
    jumps = np.abs(np.diff(occ.force[first - 1:first + 200]))
    assert jumps.max() < 0.02 * step


def test_restraint_law_agrees_with_solve_ivp():
    t, r = _kernel()
    _, occ = r.bodies

    def rhs(_, y):
        x1, v1, x2, v2 = y
        f1 = (P["k"] * x1 + P["kn"] * x1 ** 3 + P["c"] * v1 + P["cn"] * v1 ** 3)
        f1 = max(f1, 0.0) if x1 >= 0.0 else 0.0
        f2 = _restraint(x2 - x1, v2 - v1)
        return [v1, (f2 - f1) / M1, v2, -f2 / M2]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, V0, 0.0, V0], method="LSODA", t_eval=t,
                    rtol=1e-10, atol=1e-12, max_step=1e-4)
    assert sol.success
    np.testing.assert_allclose(occ.x, sol.y[2], atol=2e-6)
    np.testing.assert_allclose(occ.v, sol.y[3], atol=2e-4)
    f2 = np.array([_restraint(a - b, c - d) for a, b, c, d in
                   zip(sol.y[2], sol.y[0], sol.y[3], sol.y[1])])
    assert np.max(np.abs(occ.force - f2)) < 1e-3 * np.max(f2)
