"""Every band stays inside its metric's physical domain (crashlpm.metricspec), at any
speed and mass, and the row says where a bound was clipped."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import crashlpm
from crashlpm.metricspec import METRICS, in_domain
from crashlpm.models import get_model

MODEL = get_model("front-structure")
BASE = MODEL.typical()


def _fit(scale: float, spread: float, miss: float) -> dict:
    """A front-structure fit of a 56 km/h test like NHTSA 10146's: its force table
    scaled, an ensemble of tables spread about it, and a miss of the test."""
    params = {k: (v * scale if k.startswith("f") else v) for k, v in BASE.items()}
    rng = np.random.default_rng(int(1e6 * scale))
    members = []
    for _ in range(3):
        m = {k: (v * (1.0 + spread * rng.standard_normal()) if k.startswith("f") else v)
             for k, v in params.items()}
        m = {k: (abs(v) if k.startswith("f") else v) for k, v in m.items()}
        members.append({"parameters": m, "cost": 1.0, "origin": "search", "weight": 1.0})
    fit = crashlpm.load_fit({"model": "front-structure", "parameters": params,
                             "mass_kg": 1719.0, "speed_kmh": 56.0})
    cal = fit.predict(speeds_kmh=[56.0], band=False).rows[0].metrics
    test = {k: (v * (1.0 + miss) if isinstance(v, float) and math.isfinite(v) else v)
            for k, v in cal.items() if k in METRICS}
    return {**fit.to_dict(), "metrics_model": cal, "metrics_test": test,
            "ensemble": members}


def _check(rows) -> None:
    for r in rows:
        for key, (lo, hi) in (r.band or {}).items():
            for x in (lo, hi):
                assert x is None or in_domain(key, x), (r.label, key, lo, hi)
        c = r.metrics.get("rebound_velocity_mps")
        if r.band and math.isfinite(c):
            lo, hi = r.band["rebound_velocity_mps"]
            assert hi <= 0.0 and lo <= c <= hi


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scale=st.floats(0.6, 1.6), spread=st.floats(0.0, 0.3), miss=st.floats(-0.1, 0.1),
       speed=st.floats(2.0, 90.0), mass=st.floats(800.0, 2500.0))
def test_no_band_leaves_its_domain_at_any_speed_and_mass(scale, spread, miss, speed, mass):
    fit = crashlpm.load_fit(_fit(scale, spread, miss))
    _check(fit.predict(speeds_kmh=[speed], masses_kg=[mass]).rows)


def test_slow_rows_clip_their_bands_and_say_so(tmp_path, capsys):
    from crashlpm.cli.main import main

    path = tmp_path / "fit.json"
    path.write_text(json.dumps(_fit(1.0, 0.1, 0.05)), encoding="utf-8")
    assert main(["predict", str(path), "--speeds-kmh", "3,10,20", "--mass-kg", "1000,1719",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    clipped = []
    for row in out["rows"]:
        for key, (lo, hi) in row["band"].items():
            assert lo is None or (in_domain(key, lo) and in_domain(key, hi)), (key, lo, hi)
        clipped += row["band_clipped"]
        if row["band_clipped"]:
            assert any("clipped to the metric's physical domain" in w for w in row["warnings"])
    # 3 km/h: the allowance alone would take Cm and the peaks below zero
    assert {"max_crush_m", "rebound_velocity_mps"} & set(clipped)
    assert any("band clipped to the physical domain" in w for w in out["warnings"])
    lo, hi = out["rows"][0]["band"]["max_crush_m"]
    assert lo == 0.0 < out["rows"][0]["max_crush_m"] <= hi


@pytest.mark.parametrize("key", ["max_crush_m", "peak_accel_g", "asi", "time_of_max_crush_s"])
def test_magnitudes_and_times_are_never_negative_in_the_band(key):
    fit = crashlpm.load_fit(_fit(1.0, 0.2, 0.1))
    rows = fit.predict(speeds_kmh=[3.0, 5.0, 8.0]).rows
    assert all(r.band[key][0] >= 0.0 for r in rows)
