"""Prediction from real fit files: the calibration point, monotonic sweeps, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from crashlpm.errors import FormatError, InputError, ParameterError
from crashlpm.predict import load_fit, predict

METRICS = ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps", "delta_v_mps",
           "peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g")
PIECEWISE = {"k1": 2.0e5, "k2": 6.0e5, "k3": 9.0e5, "k4": 2.0e6, "x1": 0.15, "x2": 0.4,
             "x3": 0.75, "c1": 6.0e4, "c2": 4.0e4, "c3": 1.5e4, "c4": 5.0e3, "v1": 4.0,
             "v2": 9.0, "v3": 15.56}


@pytest.mark.parametrize("rule", ["linear-floor", "linear"])
def test_calibration_point_reproduces_the_fits_own_simulation(demo_fit, rule):
    p = predict(demo_fit, speeds_kmh=[demo_fit["speed_kmh"]], extrapolation=rule)
    r = p.rows[0]
    mm = demo_fit["metrics_model"]
    assert r.metrics["max_crush_m"] == pytest.approx(mm["max_crush_m"], rel=0, abs=1e-9)
    for k in METRICS:
        assert r.metrics[k] == pytest.approx(mm[k], rel=1e-9, abs=1e-9), k
    assert r.calibration_point and r.warnings == () and not any(r.flags.values())
    assert r.mass_kg == demo_fit["mass_kg"] and p.calibrated_speed_kmh == 56.0


def test_a_hand_written_fit_file_is_valid(demo_fit, tmp_path):
    short = {k: demo_fit[k] for k in ("model", "parameters", "mass_kg", "speed_kmh")}
    path = tmp_path / "short.json"
    path.write_text(json.dumps(short), encoding="utf-8")
    full = predict(demo_fit, speeds_kmh=[48.0, 64.0])
    hand = predict(str(path), speeds_kmh=[48.0, 64.0])
    assert hand.source == str(path) and hand.model_options == full.model_options
    for a, b in zip(full.rows, hand.rows):
        assert a.metrics["max_crush_m"] == b.metrics["max_crush_m"]
        # the band's own words (a bound clipped to its domain) only where there is a band
        assert [w for w in a.warnings if not w.startswith("band:")] == list(b.warnings)


def test_piecewise_crush_grows_with_speed_and_mass(demo_fit):
    speeds = list(np.arange(30.0, 91.0, 6.0))
    masses = [1100.0, 1500.0, 1900.0, 2300.0]
    for fit in (demo_fit, {"model": "kelvin-piecewise", "parameters": PIECEWISE,
                           "mass_kg": 1500.0, "speed_kmh": 56.0}):
        p = predict(fit, speeds_kmh=speeds, masses_kg=masses)
        cm = np.array([r.metrics["max_crush_m"] for r in p.rows]).reshape(len(masses), -1)
        assert np.isfinite(cm).all()
        assert (np.diff(cm, axis=1) > 0).all()     # with speed, every mass
        assert (np.diff(cm, axis=0) > 0).all()     # with mass, every speed
        assert all(not r.flags["diverged"] for r in p.rows)


def test_rows_beyond_the_calibration_warn_and_say_which_line(demo_fit):
    p = predict(demo_fit, speeds_kmh=[40.0, 56.0, 72.0], masses_kg=[1500.0, 1800.0])
    by = {(r.mass_kg, r.speed_kmh): r for r in p.rows}
    assert by[(1500.0, 56.0)].warnings == ()
    low = by[(1500.0, 40.0)]
    assert low.flags["outside_range"] and not low.flags["extrapolated"]
    assert [w for w in low.warnings if not w.startswith("band:")] == [
        "speed 40 km/h is outside the calibrated range (54.32-57.68 km/h)"]
    high = by[(1500.0, 72.0)]
    assert high.extrapolated == ("x3", "v3", "crush")
    assert any("beyond v3 = 15.56 m/s (the calibrated v0)" in w for w in high.warnings)
    heavy = by[(1800.0, 56.0)]
    assert any("mass 1800 kg is outside the calibrated range (1455-1545 kg)" == w
               for w in heavy.warnings)
    assert heavy.extrapolated == ("x3", "crush")   # heavier: more crush, same speed
    # one line per kind of warning, naming every row it concerns
    assert ("40 km/h at 1500 kg; 72 km/h at 1500 kg; 40 km/h at 1800 kg; 72 km/h at 1800 kg: "
            "speed outside the calibrated range (54.32-57.68 km/h)") in p.warnings
    assert sum("outside the calibrated range" in w for w in p.warnings) == 2  # speed, mass
    v3 = [w for w in p.warnings if "beyond v3" in w]
    assert v3 == [w for w in v3 if w.startswith("72 km/h at 1500 kg; 72 km/h at 1800 kg: speed "
                                                "up to ")] and len(v3) == 1


def test_calibrated_range_of_the_fit_file_is_respected():
    fit = {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 1.0e4},
           "mass_kg": 1500.0, "speed_kmh": 56.0,
           "calibrated_range": {"speed_kmh": [40.0, 64.0], "mass_kg": [1400.0, 1600.0]}}
    p = predict(fit, speeds_kmh=[40.0, 64.0, 64.5], masses_kg=[1600.0, 1650.0])
    outside = [(r.mass_kg, r.speed_kmh) for r in p.rows if r.flags["outside_range"]]
    assert outside == [(1600.0, 64.5), (1650.0, 40.0), (1650.0, 64.0), (1650.0, 64.5)]
    assert "outside the calibrated range (40-64 km/h)" in p.rows[2].warnings[0]


@pytest.mark.parametrize("fit, err, match", [
    ({"parameters": {"k": 1.0, "c": 0.0}, "mass_kg": 1.0, "speed_kmh": 1.0},
     FormatError, "needs a string \"model\""),
    ({"model": "kelvin-quartic", "parameters": {}, "mass_kg": 1.0, "speed_kmh": 1.0},
     InputError, "unknown model 'kelvin-quartic'"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0, "q": 1.0},
      "mass_kg": 1.0, "speed_kmh": 1.0}, ParameterError, "unknown parameter 'q'"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0}, "mass_kg": 1.0, "speed_kmh": 1.0},
     ParameterError, "missing parameter 'c'"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0}, "speed_kmh": 1.0},
     FormatError, "missing \"mass_kg\""),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0}, "mass_kg": -3,
      "speed_kmh": 1.0}, FormatError, "\"mass_kg\" must be a positive number"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0}, "mass_kg": 1.0,
      "speed_kmh": 1.0, "calibrated_range": {"speed_kmh": [5, 1]}}, FormatError,
     "calibrated_range"),
])
def test_bad_fit_content_names_the_problem(fit, err, match):
    with pytest.raises(err, match=match) as info:
        predict(fit, speeds_kmh=[50.0])
    assert "<fit>" in str(info.value)


def test_bad_files_name_the_file(tmp_path):
    missing = tmp_path / "none.json"
    with pytest.raises(InputError, match="none.json: no such parameter file"):
        load_fit(str(missing))
    bad = tmp_path / "bad.json"
    bad.write_text("{\"model\": ", encoding="utf-8")
    with pytest.raises(FormatError, match="bad.json, line 1: not valid JSON"):
        load_fit(str(bad))
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps({"k": 1.0, "c": 2.0}), encoding="utf-8")
    with pytest.raises(FormatError, match="plain.json: not a fit file"):
        load_fit(str(plain))


@pytest.mark.parametrize("kw, match", [
    ({"speeds_kmh": [50.0, -1.0]}, "speeds_kmh: every value must be positive"),
    ({"speeds_kmh": [math.nan]}, "speeds_kmh: every value must be positive"),
    ({"speeds_kmh": []}, "speeds_kmh is empty"),
    ({"speeds_kmh": ["50"]}, "speeds_kmh: expected numbers"),
    ({"speeds_kmh": [50.0], "masses_kg": [0.0]}, "masses_kg: every value must be positive"),
    ({"speeds_kmh": [50.0], "mass2_kg": 80.0}, "has one mass"),
    ({"speeds_kmh": [50.0], "scheme": "leapfrog"}, "unknown scheme 'leapfrog'"),
    ({"speeds_kmh": [50.0], "duration_s": -1.0}, "duration_s must be a positive number"),
])
def test_bad_options_are_input_errors(kw, match):
    fit = {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 0.0}, "mass_kg": 1500.0,
           "speed_kmh": 56.0}
    with pytest.raises(InputError, match=match):
        predict(fit, **kw)


def test_prediction_to_dict_has_the_contract_keys(demo_fit):
    d = predict(demo_fit, speeds_kmh=[40.0, 72.0]).to_dict()
    assert {"model", "calibrated_speed_kmh", "extrapolation", "rows", "warnings"} <= set(d)
    assert d["extrapolation"] == "linear-floor" and d["calibrated_speed_kmh"] == 56.0
    for row in d["rows"]:
        assert {"speed_kmh", "mass_kg", *METRICS, "asi_class", "flags"} <= set(row)
        assert set(row["flags"]) == {"diverged", "nonfinite", "unphysical", "outside_range",
                                     "extrapolated", "implausible"}
    json.dumps(d, allow_nan=True)   # plain types throughout
