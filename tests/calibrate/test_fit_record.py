"""What a front-structure fit of several tests records: its crush work and every test's pulse."""

from __future__ import annotations

import numpy as np
import pytest

import crashlpm


@pytest.fixture(scope="module")
def two_test_fit():
    return crashlpm.calibrate(["embedded:demo", "embedded:demo64"], "front-structure",
                              channel=1, settings={"max_generations": 3}, ensemble=False)


def test_the_crush_work_splits_into_table_and_rate_law_and_is_the_kinetic_energy(two_test_fit):
    mm = two_test_fit.metrics_model
    total, table, rate = mm["crush_work_j"], mm["table_crush_work_j"], mm["rate_crush_work_j"]
    assert total == pytest.approx(table + rate, rel=1e-9)
    assert mm["rate_work_share"] == pytest.approx(rate / total, rel=1e-9)
    # to the largest crush the front absorbs the car's kinetic energy (1500 kg, 56 km/h),
    # less what the run's own time step misses
    kinetic = 0.5 * two_test_fit.mass_kg * two_test_fit.speed_mps ** 2
    assert total == pytest.approx(kinetic, rel=0.02)


def test_every_further_test_keeps_its_conditioned_pulse(two_test_fit):
    tests = two_test_fit.to_dict()["tests"]
    assert "test_pulse" not in tests[0]  # the first test's is the file's own test_pulse
    pulse = tests[1]["test_pulse"]
    t, v = np.asarray(pulse["t_s"]), np.asarray(pulse["v_mps"])
    assert t[0] == pytest.approx(0.0, abs=1e-9)
    assert v[0] == pytest.approx(tests[1]["speed_kmh"] / 3.6, rel=1e-3)
    assert max(pulse["x_m"]) == pytest.approx(tests[1]["metrics_test"]["max_crush_m"], rel=1e-3)
