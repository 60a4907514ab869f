"""Where a front structure's crush work goes: closed forms for the table's part and
the rate law's, and the energy balance of a run (the work to Cm is the kinetic energy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_models_unloading import DT, V0, M, _table

from crashlpm.metricspec import METRICS
from crashlpm.models import get_model
from crashlpm.models.front_energy import CRUSH_WORK_KEYS, crush_work, crush_work_text


def _run(model, p):
    return model.simulate(p, mass_kg=M, speed_mps=V0, dt=DT, duration=0.3)


def test_a_rate_free_constant_force_puts_all_the_work_in_the_table():
    model = get_model("front-structure", segments=4, rate=None)
    F = 3.2e5
    p = _table(model, [F] * 5, 1.0, 4e6)
    r = _run(model, p)
    w = crush_work(model, p, r.x, r.v)
    xm = M * V0**2 / (2 * F)
    assert w.max_crush_m == pytest.approx(xm, rel=1e-4)
    assert w.table_crush_work_j == pytest.approx(F * w.max_crush_m, rel=1e-12)
    assert w.crush_work_j == pytest.approx(0.5 * M * V0**2, rel=1e-3)
    assert w.rate_crush_work_j == 0.0 and w.rate_work_share == 0.0
    assert w.rate_factor_at_impact == 1.0


def test_the_cowper_symonds_share_is_the_closed_form():
    """Constant F0, p = 1: m v dv/dx = -F0 (1 + v / C), so x(v) = (m C / F0)((v0 - v)
    - C ln((C + v0) / (C + v))); the table does F0 xm, the rest of 1/2 m v0^2 is the
    factor's."""
    model = get_model("front-structure", segments=2, rate="cowper-symonds")
    F0, C = 2.5e5, 20.0
    p = _table(model, [F0] * 3, 1.5, 5e6, rate_c=C, rate_p=1.0)
    r = _run(model, p)
    w = crush_work(model, p, r.x, r.v)
    xm = M * C / F0 * (V0 - C * math.log1p(V0 / C))
    kinetic = 0.5 * M * V0**2
    assert w.max_crush_m == pytest.approx(xm, rel=1e-4)
    assert w.table_crush_work_j == pytest.approx(F0 * xm, rel=1e-4)
    assert w.crush_work_j == pytest.approx(kinetic, rel=1e-3)
    assert w.rate_work_share == pytest.approx(1 - F0 * xm / kinetic, abs=2e-3)
    assert w.rate_factor_at_impact == pytest.approx(1 + V0 / C)


def test_a_viscous_term_is_counted_with_the_rate_law():
    model = get_model("front-structure", segments=3, rate="viscous")
    p = _table(model, [1e5, 2e5, 3e5, 4e5], 1.2, 1e7, c=8e3)
    r = _run(model, p)
    w = crush_work(model, p, r.x, r.v)
    im = int(np.argmax(r.x))
    viscous = np.trapezoid(8e3 * r.v[:im + 1], r.x[:im + 1])
    assert w.rate_crush_work_j == pytest.approx(viscous, rel=1e-9)
    assert w.crush_work_j == pytest.approx(0.5 * M * V0**2, rel=1e-3)
    # the table's work of a rising line to xm: (f0 + Fs(xm)) xm / 2
    fm = float(model.spring_force(p, w.max_crush_m))
    assert w.table_crush_work_j == pytest.approx((1e5 + fm) * w.max_crush_m / 2, rel=1e-9)


def test_the_keys_are_declared_and_the_summary_line_reads_them():
    assert all(k in METRICS for k in CRUSH_WORK_KEYS)
    line = crush_work_text({"crush_work_j": 216e3, "table_crush_work_j": 114e3,
                            "rate_crush_work_j": 102e3, "rate_work_share": 102 / 216,
                            "rate_factor_at_impact": 2.0})
    assert "216 kJ" in line and "114 kJ (53 %)" in line and "102 kJ (47 %" in line
    assert "2.00 at impact" in line


def test_crush_work_of_runs_the_model_and_skips_other_models():
    from crashlpm.models.front_energy import crush_work_of

    model = get_model("front-structure", segments=4, rate=None)
    F = 3.2e5
    p = _table(model, [F] * 5, 1.0, 4e6)
    w = crush_work_of(model, p, mass_kg=M, speed_mps=V0)
    assert w.crush_work_j == pytest.approx(0.5 * M * V0**2, rel=2e-3)
    assert crush_work_of(get_model("kelvin-linear"), {"k": 4e5, "c": 1e4}, mass_kg=M,
                         speed_mps=V0) is None
