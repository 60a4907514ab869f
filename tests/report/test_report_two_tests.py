"""Two calibration tests are two tests everywhere: the fit's repr, the prediction's
calibration rows, and the report's summary, curves, metrics and sweep name both."""

from __future__ import annotations

import re

import numpy as np
import pytest

import crashlpm
from crashlpm.report.fit_report import build_fit_report


@pytest.fixture(scope="module")
def report(two_test_fit):
    rep = build_fit_report(two_test_fit)
    yield rep
    rep.close()


def test_the_fit_names_both_tests(two_test_fit):
    text = repr(crashlpm.load_fit(two_test_fit))
    assert "56 and 64 km/h, 1500 kg" in text
    assert "0.63/0.631 (56 km/h)" in text and "0.701/0.721 (64 km/h)" in text


def test_a_one_test_fit_names_its_one_test():
    fit = crashlpm.Fit.from_dict({"model": "kelvin-linear", "parameters": {"k": 1e6, "c": 0.0},
                                  "mass_kg": 1500.0, "speed_kmh": 56.0})
    assert "56 km/h, 1500 kg" in repr(fit) and " and " not in repr(fit)


def test_tests_of_other_masses_are_named_each_with_its_mass():
    from crashlpm.calibrate.result import calibration_text

    assert calibration_text([{"speed_kmh": 56.0, "mass_kg": 1500.0},
                             {"speed_kmh": 64.0, "mass_kg": 1600.0}]) == \
        "56 km/h at 1500 kg and 64 km/h at 1600 kg"


def test_each_calibration_speed_is_a_calibration_row(two_test_fit):
    pred = crashlpm.predict(two_test_fit, speeds_kmh=[48, 56, 64, 72])
    assert [r.calibration_point for r in pred.rows] == [False, True, True, False]


def test_the_report_summary_names_both_tests(report):
    assert "calibrated at 56 and 64 km/h, 1500 kg (2 tests)" in report.html


def test_the_metrics_table_has_each_test_and_its_model(report):
    head = re.search(r"<h2>Metrics</h2>\s*<table><tr>(.*?)</tr>", report.html).group(1)
    cols = re.findall(r"<th>(.*?)</th>", head)
    assert cols[1:] == ["test 1 (56 km/h)", "model at test 1 (56 km/h)",
                        "test 2 (64 km/h)", "model at test 2 (64 km/h)"]
    row = re.search(r"max dynamic crush C<sub>m</sub></th>(.*?)</tr>", report.html).group(1)
    assert re.findall(r"<td>([0-9.]+)</td>", row) == ["0.6298", "0.6312", "0.7014", "0.7213"]


def test_each_test_is_drawn_against_the_model_at_its_own_speed(report):
    vel = report.figures["kinematics"].axes[1]
    lines = {ln.get_label(): ln for ln in vel.lines if ln.get_gid() in ("test-line",
                                                                        "model-line")}
    assert set(lines) == {"test 1 (56 km/h): vehicle_x_g", "test 2 (64 km/h): vehicle_x_g",
                          "model at test 1 (56 km/h)", "model at test 2 (64 km/h)"}
    for label, kmh in (("test 1 (56 km/h)", 56), ("test 2 (64 km/h)", 64)):
        for name in (f"{label}: vehicle_x_g", f"model at {label}"):
            assert lines[name].get_ydata()[0] == pytest.approx(kmh / 3.6, rel=2e-3), name
    # the second model run is the fit's own at 64 km/h: k x + c v with its parameters
    x = np.asarray(report.figures["kinematics"].axes[2].lines[3].get_ydata())
    assert x.max() == pytest.approx(crashlpm.load_fit(report_source(report)).simulate(
        speed_kmh=64).max_crush_m, rel=1e-3)


def report_source(report):
    return report.prediction["source"]


def test_the_sweep_marks_each_calibration_speed(report):
    sweep = report.figures["sweep"]
    for ax in sweep.axes:
        cal = [ln for ln in ax.lines if ln.get_gid() == "calibration-line"]
        assert sorted(float(ln.get_xdata()[0]) for ln in cal) == [56.0, 64.0]
        assert {ln.get_label() for ln in cal} == {"calibration test 1 (56 km/h)",
                                                  "calibration test 2 (64 km/h)"}
    table = re.search(r"<table class=sweep>(.*?)</table>", report.html, flags=re.S).group(1)
    marked = [re.match(r"<td>([0-9.]+)</td>", r).group(1)
              for r in re.findall(r"<tr[^>]*>(.*?)</tr>", table)[1:] if "calibration test" in r]
    assert marked == ["56", "64"]


def test_the_comparison_draws_and_tabulates_each_test_of_each_fit(two_test_fit, demo_fit):
    from crashlpm.report.compare import build_compare_report

    rep = build_compare_report([two_test_fit, demo_fit], speeds_kmh=[56, 64])
    rep.close()
    head = re.search(r"<h2>Metrics</h2><table><tr>(.*?)</tr>", rep.html).group(1)
    cols = re.findall(r"<th>(.*?)</th>", head)[1:]
    assert cols == ["two: test 1 (56 km/h)", "two: model at test 1 (56 km/h)",
                    "two: test 2 (64 km/h)", "two: model at test 2 (64 km/h)",
                    "fit: test", "fit: model"]
    vel = rep.figures["kinematics"].axes[1]
    models = {ln.get_label(): ln.get_ydata()[0] for ln in vel.lines
              if ln.get_gid() == "model-line"}
    assert models == pytest.approx({"two: model at test 1 (56 km/h)": 56 / 3.6,
                                    "two: model at test 2 (64 km/h)": 64 / 3.6,
                                    "fit: model": 56 / 3.6}, rel=2e-3)
    cal = {ln.get_label() for ln in rep.figures["sweep"].axes[0].lines
           if ln.get_gid() == "calibration-line"}
    assert cal == {"calibration two: test 1 (56 km/h)", "calibration two: test 2 (64 km/h)",
                   "fit: calibration speed 56 km/h"}


def test_the_calibration_band_runs_the_members_as_one_batch_with_the_single_runs_numbers(
        two_test_fit):
    from crashlpm.report.bands import _calibration_band

    fit = crashlpm.load_fit(two_test_fit)
    run = fit.simulate(duration_s=0.15)
    t, (_a_lo, a_hi), _v, (x_lo, x_hi) = _calibration_band(fit, "linear-floor", run)
    runs = [run] + [m.simulate(extrapolation="linear-floor", time=t) for m in fit.members()]
    assert len(runs) == 3
    X = np.vstack([r.bodies[0].x for r in runs])
    A = np.vstack([r.bodies[0].a for r in runs])
    np.testing.assert_allclose(x_lo, X.min(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a_hi, A.max(axis=0), rtol=1e-12, atol=1e-9)
    assert np.max(x_hi - x_lo) > 0.01            # the members do differ
