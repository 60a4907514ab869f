"""``crashlpm predict`` through ``main``: JSON keys, CSV content, table, exit codes."""

from __future__ import annotations

import csv
import json
import math

import pytest
from cli_helpers import run_cli, write_input

METRIC_KEYS = ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps", "delta_v_mps",
               "peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g")
K = 1.0e6
LINEAR = {"model": "kelvin-linear", "parameters": {"k": K, "c": 0.0}, "mass_kg": 1500.0,
          "speed_kmh": 56.0}
FEM = {"model": "kelvin-piecewise", "model_options": {"contact": "bilateral"},
       "parameters": {"k1": 25718.0, "k2": 31444.0, "k3": 45476.0, "k4": 467830.0,
                      "x1": 0.2448, "x2": 0.2923, "x3": 0.7180, "c1": 80827.0, "c2": 7775.0,
                      "c3": 38812.0, "c4": 5703.0, "v1": 4.7855, "v2": 8.2880,
                      "v3": 56.0 / 3.6},
       "mass_kg": 1739.0, "speed_kmh": 56.0, "scheme": "euler-seed"}


def test_json_has_the_contract_keys_and_closed_form_numbers(tmp_path, capsys):
    fit = write_input(tmp_path, "fit.json", LINEAR)
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "40,56,72",
                                   "--mass-kg", "1200,1500", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert {"model", "calibrated_speed_kmh", "extrapolation", "rows", "warnings"} <= set(doc)
    assert doc["model"] == "kelvin-linear" and doc["calibrated_speed_kmh"] == 56.0
    assert doc["extrapolation"] == "linear-floor"
    assert [(r["mass_kg"], r["speed_kmh"]) for r in doc["rows"]] == [
        (1200.0, 40.0), (1200.0, 56.0), (1200.0, 72.0),
        (1500.0, 40.0), (1500.0, 56.0), (1500.0, 72.0)]
    for r in doc["rows"]:
        assert {"speed_kmh", "mass_kg", *METRIC_KEYS, "asi_class", "flags"} <= set(r)
        cm = r["speed_kmh"] / 3.6 * math.sqrt(r["mass_kg"] / K)
        assert r["max_crush_m"] == pytest.approx(cm, rel=3e-6)
    # one grouped line per kind: speed and mass outside the calibrated range (56 km/h
    # and 1500 kg, each +- 3 %), with the rows each concerns; rows keep their own
    assert doc["warnings"] == [
        "40 km/h at 1200 kg; 72 km/h at 1200 kg; 40 km/h at 1500 kg; 72 km/h at 1500 kg: "
        "speed outside the calibrated range (54.32-57.68 km/h)",
        "40 km/h at 1200 kg; 56 km/h at 1200 kg; 72 km/h at 1200 kg: "
        "mass outside the calibrated range (1455-1545 kg)",
        "72 km/h at 1200 kg; 72 km/h at 1500 kg: crush up to 17.21 cm beyond the largest "
        "crush of the calibration tests: outside the tested envelope, the structure there is "
        "unknown"]
    assert sum("mass 1200 kg" in w for r in doc["rows"] for w in r["warnings"]) == 3


def test_csv_holds_the_rows_of_the_json(tmp_path, capsys):
    fit = write_input(tmp_path, "fit.json", FEM)
    out_csv = tmp_path / "sub" / "sweep.csv"
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "40,48,56,64,72",
                                   "--extrapolation", "linear", "--csv", str(out_csv),
                                   "--json"])
    assert code == 0, err
    doc = json.loads(out)
    rows = list(csv.DictReader(out_csv.open(encoding="utf-8")))
    assert len(rows) == 5
    assert list(rows[0])[:3] == ["speed_kmh", "mass_kg", "max_crush_m"]
    assert "mass2_kg" not in rows[0]          # a one-mass model
    for c, j in zip(rows, doc["rows"]):
        assert float(c["speed_kmh"]) == j["speed_kmh"]
        for k in METRIC_KEYS:
            assert float(c[k]) == pytest.approx(j[k], rel=1e-15)
        assert c["unphysical"] == str(int(j["flags"]["unphysical"]))
    # 64 and 72 km/h: the seed's rule takes the damping below zero (clamped, flagged)
    assert [c["unphysical"] for c in rows] == ["0", "0", "0", "1", "1"]
    assert "clamped at zero" in rows[4]["warnings"]
    assert rows[4]["extrapolated_ends"] == "x3 v3"
    assert [c["envelope"] for c in rows] == [j["envelope"] for j in doc["rows"]]
    assert not list(out_csv.parent.glob(".*.tmp"))   # atomic write left no temp file


def test_terminal_table_in_the_manner_of_table_2(tmp_path, capsys):
    fit = write_input(tmp_path, "fit.json", FEM)
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "56,72",
                                   "--extrapolation", "linear"])
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("kelvin-piecewise calibrated at 56 km/h, 1739 kg; "
                               "extrapolation linear, scheme euler-seed")
    head = lines[1].split()
    for word in ("speed", "Cm", "tm", "ASI", "rebound", "peak", "notes"):
        assert word in head
    row56, row72 = lines[3].split(), lines[4].split()
    assert row56[0] == "56" and "cal" in row56 and row72[0] == "72" and "clamp" in row72
    assert any(line.startswith("note: the damping line c(v)") for line in lines)
    assert any(line.startswith("warning: 72 km/h: guard:") for line in lines)


def test_a_two_test_fit_is_calibrated_at_both_speeds_and_marks_both_rows(tmp_path, capsys):
    two = dict(LINEAR, calibrated_range={"speed_kmh": [54.32, 65.92], "mass_kg": [1455, 1545]},
               tests=[{"path": "embedded:demo", "channel": 1, "mass_kg": 1500.0,
                       "speed_kmh": 56.0},
                      {"path": "embedded:demo64", "channel": 1, "mass_kg": 1500.0,
                       "speed_kmh": 64.0}])
    fit = write_input(tmp_path, "fit.json", two)
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "48,56,64,72"])
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("kelvin-linear calibrated at 56 and 64 km/h, 1500 kg; ")
    marks = {line.split()[0]: "cal" in line.split() for line in lines[3:7]}
    assert marks == {"48": False, "56": True, "64": True, "72": False}
    assert "  cal      a calibration test's speed and mass" in lines
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "48,56,64", "--json"])
    assert [r["calibration_point"] for r in json.loads(out)["rows"]] == [False, True, True]


def test_default_speeds_are_the_seeds_sweep(tmp_path, capsys):
    fit = write_input(tmp_path, "fit.json", LINEAR)
    code, out, err = run_cli(capsys, ["predict", fit, "--json"])
    assert code == 0, err
    assert [r["speed_kmh"] for r in json.loads(out)["rows"]] == [40.0, 48.0, 56.0, 64.0, 72.0]


def test_a_fit_written_by_crashlpm_fit(tmp_path, capsys):
    fit = str(tmp_path / "demo.json")
    code, out, err = run_cli(capsys, ["fit", "embedded:demo", "--channel", "1", "--out", fit,
                                   "--model", "kelvin-piecewise", "--quiet"])
    assert code == 0, err
    data = json.loads(open(fit, encoding="utf-8").read())
    code, out, err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "56", "--json"])
    assert code == 0, err
    row = json.loads(out)["rows"][0]
    assert row["max_crush_m"] == pytest.approx(data["metrics_model"]["max_crush_m"], abs=1e-9)
    assert row["asi"] == pytest.approx(data["metrics_model"]["asi"], abs=1e-9)


def test_every_run_diverged_exits_1_with_null_metrics(tmp_path, capsys):
    soft = {"model": "kelvin-linear", "parameters": {"k": 10.0, "c": 0.0}, "mass_kg": 1500.0,
            "speed_kmh": 56.0}
    fit = write_input(tmp_path, "soft.json", soft)
    code, out, _err = run_cli(capsys, ["predict", fit, "--speeds-kmh", "56,72", "--json"])
    assert code == 1
    doc = json.loads(out)
    assert all(r["flags"]["diverged"] and r["max_crush_m"] is None for r in doc["rows"])
    assert [w for w in doc["warnings"] if "diverged" in w] == [
        "56, 72 km/h: guard: the run diverged (crush beyond 3 m or energy gained): the "
        "structure did not stop the mass; metrics are null"]
    assert all(any("diverged" in w for w in r["warnings"]) for r in doc["rows"])


@pytest.mark.parametrize("argv, where", [
    (["--speeds-kmh", "40,-5"], "--speeds-kmh"),
    (["--speeds-kmh", "40,,48"], "--speeds-kmh"),
    (["--speeds-kmh", "forty"], "--speeds-kmh"),
    (["--speeds-kmh", "40,inf"], "--speeds-kmh"),
    (["--mass-kg", "0"], "--mass-kg"),
    (["--mass-kg", "1500;1600"], "--mass-kg"),
    (["--extrapolation", "cubic"], "--extrapolation"),
    (["--mass2-kg", "80"], "has one mass"),
])
def test_bad_options_exit_2_with_one_line_and_no_output(tmp_path, capsys, argv, where):
    fit = write_input(tmp_path, "fit.json", LINEAR)
    out_csv = tmp_path / "out.csv"
    code, out, err = run_cli(capsys, ["predict", fit, *argv, "--csv", str(out_csv)])
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and where in err
    assert out == "" and not out_csv.exists()


@pytest.mark.parametrize("content, what", [
    (None, "no such parameter file"),
    ("{\"model\": \"kelvin-linear\",", "not valid JSON"),
    ({"model": "kelvin-quadratic", "parameters": {"k": 1.0}, "mass_kg": 1.0,
      "speed_kmh": 1.0}, "unknown model 'kelvin-quadratic'"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0, "kk": 2.0},
      "mass_kg": 1.0, "speed_kmh": 1.0}, "unknown parameter 'kk'"),
    ({"model": "kelvin-linear", "parameters": {"k": 1.0, "c": 0.0}, "speed_kmh": 1.0},
     "missing \"mass_kg\""),
    ({"k": 1.0, "c": 0.0}, "not a fit file"),
])
def test_bad_fit_files_exit_2_naming_the_file(tmp_path, capsys, content, what):
    path = str(tmp_path / "fit.json") if content is None else write_input(tmp_path, "fit.json",
                                                                      content)
    out_csv = tmp_path / "out.csv"
    code, out, err = run_cli(capsys, ["predict", path, "--csv", str(out_csv)])
    assert code == 2
    line = err.strip()
    assert len(line.splitlines()) == 1 and "fit.json" in line and what in line
    assert out == "" and not out_csv.exists()

