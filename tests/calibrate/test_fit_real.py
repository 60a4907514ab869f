"""``crashlpm fit`` on the real NHTSA tests (skipped when ../shared/data is absent).

v10146: 2018 Camry, full frontal into a rigid barrier at 57.09 km/h, 1719 kg;
channel 93 is the left rear floor x acceleration. v07292: two Ford Taurus,
1735 kg and 1730 kg; 145 and 271 are the two cars' left front door sill x
accelerations.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from crashlpm.cli.main import main
from crashlpm.models import model_from_dict


def _fit(tmp_path, capsys, *argv) -> dict:
    out = tmp_path / "fit.json"
    rc = main(["fit", *map(str, argv), "--out", str(out), "--quiet"])
    captured = capsys.readouterr()
    # stderr holds only warnings about the fit (parameters at a bound, the seeds)
    assert all(ln.startswith("crashlpm fit: warning:") for ln in captured.err.splitlines()), \
        captured.err
    d = json.loads(out.read_text(encoding="utf-8"))
    # a search stopped at its limit (status 1) with a usable run is a fit: exit 0
    assert rc == 0 and d["status"] in (0, 1) and d["success"] == (d["status"] == 0)
    return d


@pytest.mark.data
def test_v10146_kelvin_piecewise_fit_matches_cm_and_tm(v10146, tmp_path, capsys):
    d = _fit(tmp_path, capsys, v10146, "--channel", 93, "--model", "kelvin-piecewise")
    mt, mm = d["metrics_test"], d["metrics_model"]
    assert d["model"] == "kelvin-piecewise" and d["optimizer"] == "de+lsq"  # the default
    assert d["mass_kg"] == pytest.approx(1719.0) and d["speed_kmh"] == pytest.approx(57.09)
    # the dynamic crush exceeds the largest static crush of the file (518 mm)
    assert 0.518 < mt["max_crush_m"] < 1.0
    assert abs(mm["max_crush_m"] - mt["max_crush_m"]) < 0.01
    assert abs(mm["time_of_max_crush_s"] - mt["time_of_max_crush_s"]) < 0.002
    assert d["window_s"] == [0.0, pytest.approx(mt["time_of_max_crush_s"])]
    assert d["provenance"]["channel"] == 93 and d["provenance"]["filter"] == "cfc60"
    assert np.isfinite(d["cost"]) and d["success"] is True


@pytest.mark.data
def test_v10146_plastic_unloading_matches_the_rebound(v10146, tmp_path, capsys):
    d = _fit(tmp_path, capsys, v10146, "--channel", 93, "--model", "kelvin-piecewise",
             "--unloading", "plastic")
    mt, mm = d["metrics_test"], d["metrics_model"]
    assert d["model_options"]["unloading"] == "plastic" and d["parameters"]["ku_ratio"] >= 1.0
    # the window runs to the end of the record: the rebound is in it
    assert d["window_s"][1] > 0.29
    assert mt["rebound_velocity_mps"] < 0
    assert abs(mm["rebound_velocity_mps"] - mt["rebound_velocity_mps"]) < 1.0
    assert abs(mm["max_crush_m"] - mt["max_crush_m"]) < 0.01


@pytest.mark.data
@pytest.mark.slow
def test_v07292_two_vehicle_fit_conserves_momentum(v07292, tmp_path, capsys):
    """Speeds as the file gives them (the bullet at 113.4 km/h, the target parked); the
    fitted run conserves momentum whatever the optimizer's seed reached."""
    out = tmp_path / "fit.json"
    rc = main(["fit", str(v07292), "--channel", "145", "--channel2", "271", "--model",
               "two-vehicle", "--option", "variant=linear", "--settings", "maxiter=15", "--out",
               str(out), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 0, err
    d = json.loads(out.read_text(encoding="utf-8"))
    m1, m2 = d["mass_kg"], d["mass2_kg"]
    assert (m1, m2) == (pytest.approx(1735.0), pytest.approx(1730.0))
    assert d["speed_kmh"] == pytest.approx(113.4) and d["speed2_kmh"] == 0.0
    assert np.isfinite(d["cost"]) and d["cost"] <= d["history"][0][1]
    assert d["provenance"]["channel2"] == 271
    # the mutual crush of the records: 2.2 m when the closing speed reaches zero at 0.172 s,
    # more than two fronts can take: fitted anyway, with a warning in the file and on stderr
    mt = d["metrics_test"]
    assert mt["max_crush_m"] == pytest.approx(2.2, abs=0.05)
    assert mt["time_of_max_crush_s"] == pytest.approx(0.172, abs=0.002)
    assert d["window_s"][1] == pytest.approx(mt["time_of_max_crush_s"])
    assert any("mutual crush" in w for w in d["warnings"]) and "mutual crush" in err
    # the records are not momentum-consistent (7 degree oblique, no rail overlap)
    assert d["momentum_ratio_test"] == pytest.approx(1.165, abs=0.01)
    # the model's momentum M1 v1 - M2 v2 is the same at every sample
    model = model_from_dict(d)
    run = model.simulate(d["parameters"], mass_kg=m1, speed_mps=113.4 / 3.6, mass2_kg=m2,
                         speed2_mps=0.0, dt=8e-5, duration=0.3, step_check="flag")
    b, t = run.bodies
    p = m1 * b.v - m2 * t.v
    np.testing.assert_allclose(p, p[0], rtol=0, atol=1e-9 * m1 * b.v[0])
    dv1, dv2 = d["metrics_model"]["delta_v_mps"], d["metrics_model2"]["delta_v_mps"]
    assert m1 * dv1 == pytest.approx(m2 * dv2, rel=1e-6)
    # simulate and predict of the fit give its own metrics at the calibration test, whatever
    # their run length: the rebound and restitution are taken where the fronts part
    import crashlpm
    from crashlpm.analysis import run_metrics

    fit = crashlpm.load_fit(out)
    mm, mm2 = d["metrics_model"], d["metrics_model2"]
    for run in (fit.simulate(), fit.simulate(duration_s=2.0 * fit.default_duration_s())):
        got, got2 = run_metrics(run)
        assert got["rebound_velocity_mps"] == pytest.approx(mm["rebound_velocity_mps"], abs=0.01)
        assert got2["rebound_velocity_mps"] == pytest.approx(mm2["rebound_velocity_mps"],
                                                             abs=0.01)
        assert got["restitution"] == pytest.approx(mm["restitution"], abs=1e-3)
    row = fit.predict(speeds_kmh=[113.4]).rows[0]
    assert row.metrics["rebound_velocity_mps"] == pytest.approx(mm["rebound_velocity_mps"],
                                                                abs=0.01)
    assert row.metrics["max_crush_m"] == pytest.approx(mm["max_crush_m"], abs=1e-3)
