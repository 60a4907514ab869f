"""The validation harness (tools/harness.py, tools/validate_prediction.py)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import references
import validate_prediction
from harness import (
    CONFIGS,
    SPEEDS_KMH,
    ModelSpec,
    compare,
    evaluate,
)


def test_model_spec_splits_model_options_from_calibration_options():
    s = ModelSpec.parse("kelvin-piecewise:unloading=plastic,breakpoints=3,optimizer=cmaes,"
                        "filter=none")
    assert s.name == "kelvin-piecewise"
    assert s.options == {"unloading": "plastic", "breakpoints": 3}
    assert s.fit == {"optimizer": "cmaes", "filter": None}
    assert ModelSpec.parse("kelvin-linear").options == {}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        ModelSpec.parse("kelvin-linear:plastic")


def test_compare_gives_errors_and_band_membership_only_where_a_band_exists():
    truths = {56.0: {"max_crush_m": 0.60, "time_of_max_crush_s": 0.070, "asi": 2.0}}
    rows = [{"speed_kmh": 56.0, "max_crush_m": 0.62, "time_of_max_crush_s": 0.068, "asi": 2.1,
             "band": {"max_crush_m": [0.55, 0.61], "asi": [2.05, 2.3]}}]
    (c,) = compare(rows, truths)
    assert c["max_crush_m"]["error"] == pytest.approx(0.02)
    assert c["time_of_max_crush_s"]["error"] == pytest.approx(-0.002)
    assert c["max_crush_m"]["inside"] is True
    assert c["max_crush_m"]["width"] == pytest.approx(0.06)
    assert c["asi"]["inside"] is False
    assert c["time_of_max_crush_s"]["inside"] is None
    (plain,) = compare([{k: v for k, v in rows[0].items() if k != "band"}], truths)
    assert plain["max_crush_m"]["inside"] is None


def test_configurations_are_one_two_and_three_tests():
    assert CONFIGS == {"1@56": (56.0,), "2@48+64": (48.0, 64.0),
                       "3@40+56+72": (40.0, 56.0, 72.0)}


@pytest.fixture(scope="module")
def linear_files(tmp_path_factory):
    work = tmp_path_factory.mktemp("validation")
    return validate_prediction.prepare(["linear-kelvin"], [0], {48.0, 56.0, 64.0}, work,
                                       clean=True)


def _task(linear_files, config, model):
    truths, files = linear_files
    return {"ref": "linear-kelvin", "model": model, "config": config, "seed": 0,
            "settings": {"maxiter": 40}, "backend": "api", "truths": truths["linear-kelvin"],
            "tests": [files[("linear-kelvin", v, 0)] for v in CONFIGS[config]]}


def test_kelvin_linear_fit_to_the_linear_reference_recovers_cm_within_1_mm(linear_files):
    res = evaluate(_task(linear_files, "1@56", "kelvin-linear:filter=none"))
    assert res["status"] == "ok", res.get("note")
    assert [r["speed_kmh"] for r in res["rows"]] == list(SPEEDS_KMH)
    for r in res["rows"]:
        assert abs(r["max_crush_m"]["error"]) < 1e-3
        assert abs(r["time_of_max_crush_s"]["error"]) < 1e-3
        assert abs(r["asi"]["error"]) < 0.02
    assert res["fit_cpu_s"] > 0 and res["tests"] == 1


def test_multi_test_configuration_runs_or_is_skipped_with_a_note(linear_files):
    from harness import cli_takes_several_paths

    import crashlpm

    res = evaluate(_task(linear_files, "2@48+64", "kelvin-linear:filter=none"))
    available = callable(getattr(crashlpm, "calibrate", None)) or cli_takes_several_paths()
    if available:
        assert res["status"] == "ok"
        assert all(math.isfinite(r["max_crush_m"]["error"]) for r in res["rows"])
    else:
        assert res["status"] == "skipped"
        assert "one PATH" in res["note"]


def test_tables_mark_calibrated_speeds_and_print_na_without_bands():
    res = [{"ref": "linear-kelvin", "seed": 0, "status": "ok", "cost": 0.01, "has_band": False,
            "rows": [{"speed_kmh": v, **{k: {"error": 0.001, "inside": None} for k in
                                         ("max_crush_m", "time_of_max_crush_s", "asi",
                                          "rebound_velocity_mps")}}
                     for v in SPEEDS_KMH]}]
    table = validate_prediction.detail_table(res, "1@56")
    assert "Cm 56*" in table and "Cm 40 |" in table
    assert table.splitlines()[-1].endswith("| n/a |")
    summary = validate_prediction.summary_table({"kelvin-linear": res}, "1@56")
    assert "| kelvin-linear | choose | 0.1 | 0.1 |" in summary
    assert "max abs rebound err" in summary


def test_reference_names_choose_first_then_holdout():
    assert validate_prediction.parse_args(["--refs", "hold-out"]).refs == list(references.HOLDOUT)
    assert validate_prediction.parse_args(["--jobs", "8"]).jobs == 2


@pytest.mark.slow
def test_cli_backend_gives_the_same_recovery_as_the_api(linear_files):
    task = _task(linear_files, "1@56", "kelvin-linear:filter=none")
    res = evaluate({**task, "backend": "cli"})
    assert res["status"] == "ok", res.get("note")
    assert all(abs(r["max_crush_m"]["error"]) < 1e-3 for r in res["rows"])


def test_unknown_reference_or_configuration_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        validate_prediction.parse_args(["--refs", "no-such-car"])
    assert exc.value.code == 2
    assert "unknown reference 'no-such-car'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        validate_prediction.parse_args(["--configs", "2@48,64"])


def _fake_result(ref="linear-kelvin", model="kelvin-linear", config="1@56", err=0.02):
    return {"ref": ref, "model": model, "config": config, "seed": 0, "status": "ok",
            "cost": 1e-3, "has_band": True, "fit_cpu_s": 2.0,
            "rows": [{"speed_kmh": v,
                      "max_crush_m": {"error": err if v != 56.0 else 0.0, "inside": v != 72.0,
                                      "width": 0.01},
                      **{k: {"error": -0.5, "inside": None, "width": None}
                         for k in ("time_of_max_crush_s", "asi", "rebound_velocity_mps")}}
                     for v in SPEEDS_KMH]}


def test_jsonl_results_are_read_back_not_rerun(tmp_path):
    path = tmp_path / "results.jsonl"
    import json

    path.write_text(json.dumps(_fake_result(err=0.123)) + "\n")
    args = validate_prediction.parse_args(["--refs", "linear-kelvin", "--configs", "1@56",
                                           "--models", "kelvin-linear", "--jsonl", str(path)])
    _text, results = validate_prediction.run(args)
    assert len(results) == 1 and results[0]["rows"][0]["max_crush_m"]["error"] == 0.123
    assert len(path.read_text().splitlines()) == 1


def test_summary_counts_band_membership_and_takes_worst_and_median():
    import validation_summary

    res = [_fake_result(err=0.02), _fake_result(ref="plateau-softening", err=-0.04)]
    table = validation_summary.summary(res)
    row = next(line for line in table.splitlines() if "| choose |" in line)
    # other speeds: |dCm| = 2 cm (4 speeds) and 4 cm (4 speeds): worst 4.0, median 3.0
    # per reference the worst is 2 and 4 cm: their median 3.0
    assert "| 2 | 4.0 | 3.0 | 3.0 | 0 | 4.0 | 8/10 | 1.0 / 1.0 |" in row
    line = next(x for x in validation_summary.detail(res).splitlines() if "linear-kelvin" in x)
    cells = [c.strip() for c in line.split("|")]
    assert cells[5:10] == ["+2.0 / 1.0", "+2.0 / 1.0", "+0.0 / 1.0*", "+2.0 / 1.0",
                           "+2.0 / 1.0 !"]


def test_the_harness_fits_the_model_crashlpm_fit_fits():
    from harness import _model

    one = _model(ModelSpec.parse("front-structure"))
    assert (one.unloading_curve, one.rate) == ("bilinear", "cowper-symonds")
    two = _model(ModelSpec.parse("front-structure"), 2)
    assert (two.unloading_curve, two.rate) == ("bilinear", "cowper-symonds+viscous")
    given = _model(ModelSpec.parse("front-structure:rate=viscous,unloading_curve=line"), 2)
    assert (given.unloading_curve, given.rate) == ("line", "viscous")


def test_kappa_scan_widens_the_band_with_the_coefficient_and_restores_crashlpm_s():
    import json

    from harness import kappa_scan

    from crashlpm.predict import band, predict

    fit = json.loads((Path(__file__).resolve().parents[1] / "golden" / "demo_fit.json")
                     .read_text())
    own = band.form_coefficient
    rows = [r.to_dict() for r in predict(fit, speeds_kmh=list(SPEEDS_KMH)).rows]
    central = {float(r["speed_kmh"]): {"max_crush_m": r["max_crush_m"]} for r in rows}
    scan = kappa_scan(fit, SPEEDS_KMH, [0.0, 0.5, 2.0], central)
    assert band.form_coefficient is own
    assert list(scan) == ["0", "0.5", "2"]
    # the central value always lies in its band; the band grows with kappa away from
    # the test (56 km/h) and not at it
    assert all(all(scan[k]["inside"]) for k in scan)
    w0, w1, w2 = (scan[k]["width"] for k in scan)
    i56 = SPEEDS_KMH.index(56.0)
    assert all(a < b < c for i, (a, b, c) in enumerate(zip(w0, w1, w2)) if i != i56)
    assert w0[i56] == pytest.approx(w2[i56], rel=1e-9)


def test_kappa_table_counts_the_band_at_each_scanned_coefficient():
    import validation_summary

    res = _fake_result()
    res["kappa_scan"] = {"0.2": {"inside": [True, False, True, True, False],
                                 "width": [0.02] * 5},
                         "0.3": {"inside": [True] * 5, "width": [0.03] * 5}}
    table = validation_summary.kappa_table([res])
    row = next(line for line in table.splitlines() if "| choose |" in line)
    assert row.endswith("| 3/5, 2.0 cm | 5/5, 3.0 cm |")
    assert validation_summary.kappa_table([_fake_result()]) == ""


def test_forms_in_a_model_spec_ask_the_ensemble_for_the_other_model_forms():
    from harness import _fit_kwargs

    from crashlpm.models import get_model

    spec = ModelSpec.parse("front-structure:forms=true")
    assert spec.fit == {"forms": True} and spec.options == {}
    assert _fit_kwargs(spec, get_model("front-structure")) == {"ensemble": {"forms": True}}
    off = ModelSpec.parse("front-structure:forms=true,ensemble=false")
    assert _fit_kwargs(off, get_model("front-structure")) == {"ensemble": False}


def test_band_scan_recomputes_the_bands_of_a_kept_fit_under_each_rule():
    from harness import band_scan

    from crashlpm.predict import predict
    from crashlpm.predict.band import BandRule

    k, m = 1.0e6, 1500.0
    fit = {"model": "kelvin-linear", "parameters": {"k": k, "c": 0.0}, "mass_kg": m,
           "speed_kmh": 56.0,
           "ensemble": [{"parameters": {"k": 0.9 * k, "c": 0.0}, "cost": 1.0,
                         "origin": "hand"}]}
    truths = {v: {"max_crush_m": v / 3.6 * math.sqrt(m / k)} for v in SPEEDS_KMH}
    rules = {"all": BandRule(), "no envelope": BandRule(envelope=False)}
    out = band_scan(fit, SPEEDS_KMH, rules, truths)
    want = predict(fit, speeds_kmh=list(SPEEDS_KMH)).rows
    for cell, row in zip(out["all"], want):
        lo, hi = row.band["max_crush_m"]
        assert cell["max_crush_m"]["low"] == pytest.approx(lo)
        assert cell["max_crush_m"]["high"] == pytest.approx(hi)
        assert cell["max_crush_m"]["inside"]  # the truth is the best set's own crush
        assert cell["envelope"] == row.envelope
    # beyond the tested crush the envelope widens the band; inside it changes nothing
    for a, b in zip(out["all"], out["no envelope"]):
        wa, wb = a["max_crush_m"]["width"], b["max_crush_m"]["width"]
        assert wa > wb if a["envelope"] == "outside" else wa == pytest.approx(wb)
