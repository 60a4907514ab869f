"""The metric declaration: every reported key declared once, with a domain that bands keep."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from crashlpm import metrics
from crashlpm.metricspec import (
    METRIC_KEYS,
    METRICS,
    MODEL_METRIC_KEYS,
    clip_band,
    heading,
    in_domain,
    keys_for_kind,
    metric,
)


def test_every_key_a_pulse_reports_is_declared():
    import numpy as np

    t = np.linspace(0.0, 0.2, 2001)
    a = -200.0 * np.sin(np.pi * t / 0.1) * (t < 0.1)
    reported = set(metrics.pulse_metrics(t, a, v0=15.0).to_dict()) - {"notes", "impact_speed_mps"}
    assert reported <= set(METRICS), reported - set(METRICS)
    assert set(metrics.METRIC_KEYS) <= set(METRICS) and set(MODEL_METRIC_KEYS) <= set(METRICS)


def test_the_spec_keys_keep_the_spec_order():
    assert METRIC_KEYS == ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps",
                           "delta_v_mps", "peak_accel_g", "clip3ms_g", "olc_g", "asi",
                           "thiv_kmh", "phd_g")


def test_a_unit_in_the_key_is_the_declared_unit():
    suffix = {"_m": "m", "_s": "s", "_mps": "m/s", "_g": "g", "_kmh": "km/h", "_n": "N",
              "_j": "J"}
    for key, spec in METRICS.items():
        for end, unit in suffix.items():
            if key.endswith(end):
                assert spec.unit == unit, key


def test_headings_and_labels_read_as_a_person_reads_them():
    assert heading("max_crush_m") == "Cm (m)"
    assert heading("asi") == "ASI"
    assert METRICS["max_crush_m"].label == "max dynamic crush Cm"
    assert heading("not_a_metric") == "not_a_metric"
    with pytest.raises(KeyError, match="unknown metric 'cm'"):
        metric("cm")


def test_domains_are_those_of_a_frontal_pulse():
    assert METRICS["max_crush_m"].domain == (0.0, math.inf)
    assert METRICS["rebound_velocity_mps"].domain == (-math.inf, 0.0)
    assert METRICS["delta_v_mps"].domain == (-math.inf, 0.0)
    assert METRICS["restitution"].domain == (0.0, 1.0)
    for key in ("peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g",
                "time_of_max_crush_s"):
        assert METRICS[key].domain[0] == 0.0, key
    assert not in_domain("peak_accel_g", -7.2) and in_domain("peak_accel_g", math.nan)


def test_a_band_outside_the_domain_is_clipped_and_says_so():
    assert clip_band("max_crush_m", -0.0003, 0.2) == (0.0, 0.2, True)
    assert clip_band("rebound_velocity_mps", -3.0, 0.28) == (-3.0, 0.0, True)
    assert clip_band("max_crush_m", 0.1, 0.2) == (0.1, 0.2, False)
    assert clip_band("max_crush_m", None, 0.2) == (None, 0.2, False)
    assert clip_band("unknown_key", -1.0, 1.0) == (-1.0, 1.0, False)


@given(st.sampled_from(sorted(k for k, m in METRICS.items() if m.unit)),
       st.floats(-1e6, 1e6), st.floats(-1e6, 1e6))
def test_a_clipped_band_lies_in_the_domain_and_keeps_what_was_inside(key, a, b):
    low, high = min(a, b), max(a, b)
    lo, hi, clipped = clip_band(key, low, high)
    assert in_domain(key, lo) and in_domain(key, hi) and lo <= hi
    assert clipped == (not (in_domain(key, low) and in_domain(key, high)))
    if not clipped:
        assert (lo, hi) == (low, high)


def test_channel_kinds_take_their_metrics_from_the_declaration():
    from crashlpm.signals.channel_class import METRICS_BY_KIND

    assert METRICS_BY_KIND["vehicle"] == keys_for_kind("vehicle")
    assert "excursion_m" in METRICS_BY_KIND["chest"]
    assert "max_crush_m" not in METRICS_BY_KIND["head"]
    assert "peak_barrier_force_n" not in METRICS_BY_KIND["vehicle"]  # a model run's only


def test_code_names_a_metric_through_mk_and_a_misspelt_one_fails():
    from crashlpm.metricspec import MK

    assert MK.max_crush_m == "max_crush_m" and MK.thiv_kmh == "thiv_kmh"
    assert [getattr(MK, k) for k in METRICS] == list(METRICS)
    with pytest.raises(AttributeError):
        MK.max_crush  # noqa: B018
