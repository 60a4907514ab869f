"""The report's barrier force: against time and crush, the model's total and its parts,
and the force the test's accelerometers imply."""

from __future__ import annotations

import json

import numpy as np
import pytest

from crashlpm.analysis import barrier_force
from crashlpm.report.fit_report import _barrier, build_fit_report
from crashlpm.report.fitdata import prepare_fit_data

BODY_ENGINE = {"model": "body-engine", "mass_kg": 1719.0, "speed_kmh": 57.09,
               "parameters": {"k": 9.0e5, "c": 2.0e4, "ek": 3.0e6, "ec": 1.0e4, "eg": 0.35,
                              "mk": 8.0e5, "mc": 1.0e4, "ku": 1.0e7, "eku_ratio": 10.0}}


def _lines(fig, axis: int) -> dict[str, np.ndarray]:
    return {ln.get_label(): np.asarray(ln.get_ydata(), float) for ln in fig.axes[axis].lines}


def test_body_engine_report_draws_the_total_and_each_elements_part():
    report = build_fit_report(BODY_ENGINE)
    assert "<h2>Barrier force</h2>" in report.html
    fig = report.figures["barrier"]
    against_time = _lines(fig, 0)
    assert set(against_time) == {"model, total", "model, front structure",
                                 "model, engine to barrier"}
    total = against_time["model, total"]
    assert np.allclose(total, against_time["model, front structure"]
                       + against_time["model, engine to barrier"])
    # the same force as simulate's ``barrier`` and the crush of the vehicle body
    d = prepare_fit_data(BODY_ENGINE)
    assert np.array_equal(total, barrier_force(d.run)["force_n"])
    assert np.array_equal(fig.axes[1].lines[0].get_xdata(), d.crush)
    assert [ax.get_xlabel() for ax in fig.axes] == ["time (s)", "crush (m)"]
    assert all(ax.get_ylabel() == "barrier force (N)" for ax in fig.axes)


def test_the_tests_barrier_force_is_mass_times_deceleration(demo_fit):
    fit = json.loads(demo_fit.read_text())
    d = prepare_fit_data(fit)
    _t, force, parts, _crush, test = _barrier(d)
    assert list(parts) == ["front structure"]
    _name, _tt, a, _v, x = d.test[0]
    assert np.allclose(test[1], -fit["mass_kg"] * a) and np.array_equal(test[2], x)
    # the model's peak is the fit file's peak barrier force
    assert force.max() == pytest.approx(fit["metrics_model"]["peak_barrier_force_n"], rel=1e-9)
    labels = _lines(build_fit_report(fit).figures["barrier"], 0)
    assert set(labels) == {"test (sum of -m a)", "model, total"}


def test_two_vehicles_have_no_barrier_figure():
    from crashlpm.models import get_model

    fit = {"model": "two-vehicle", "mass_kg": 1500.0, "speed_kmh": 56.0,
           "mass2_kg": 1500.0, "speed2_kmh": 0.0,
           "parameters": dict(get_model("two-vehicle").typical())}
    report = build_fit_report(fit)
    assert "barrier" not in report.figures and "<h2>Barrier force</h2>" not in report.html
