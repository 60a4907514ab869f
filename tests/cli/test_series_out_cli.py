"""Time histories out: simulate --csv/--isomme, predict --pulses, metrics --csv."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from cli_helpers import run_cli, write_input

from crashlpm.io import open_test

PARAMS = {"k": 800000.0, "c": 20000.0}
SIM = ["--model", "kelvin-linear", "--mass-kg", "1500", "--speed-kmh", "56"]


def _read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    head, body = rows[0], np.array(rows[1:], dtype=float)
    return {h: body[:, i] for i, h in enumerate(head)}


def test_simulate_csv_and_isomme_hold_the_json_series(capsys, tmp_path):
    params = write_input(tmp_path, "p.json", PARAMS)
    out_csv, out_iso = tmp_path / "sim.csv", tmp_path / "iso"
    code, out, _ = run_cli(capsys, ["simulate", *SIM, "--params", params, "--json",
                                    "--csv", str(out_csv), "--isomme", str(out_iso)])
    assert code == 0
    series = json.loads(out)["series"]
    cols = _read_csv(out_csv)
    for key in ("t_s", "x_m", "v_mps", "a_mps2", "force_n"):
        np.testing.assert_allclose(cols[key], series[key], rtol=1e-15, atol=0)
    test = open_test(out_iso)
    by_dim = {test.info(c.number).sensor: test.channel(c.number) for c in test.channels}
    np.testing.assert_array_equal(by_dim["AC"].values, cols["a_mps2"])
    np.testing.assert_array_equal(by_dim["DS"].values, cols["x_m"])
    np.testing.assert_allclose(by_dim["VE"].time, cols["t_s"], atol=1e-12)
    assert test.vehicle(1).mass_kg == 1500


def test_simulate_csv_into_a_folder_is_refused_before_any_work(capsys, tmp_path):
    params = write_input(tmp_path, "p.json", PARAMS)
    code, _, err = run_cli(capsys, ["simulate", *SIM, "--params", params,
                                    "--csv", str(tmp_path)])
    assert code == 2 and "--csv" in err


@pytest.mark.parametrize("fmt", ["csv", "isomme"])
def test_predict_pulses_writes_one_history_per_row(capsys, tmp_path, fmt):
    fit = write_input(tmp_path, "fit.json", {"model": "kelvin-linear", "parameters": PARAMS,
                                             "mass_kg": 1500, "speed_kmh": 56})
    out = tmp_path / "pulses"
    code, _, _ = run_cli(capsys, ["predict", fit, "--speeds-kmh", "40,56", "--pulses",
                                  str(out), "--format", fmt])
    assert code == 0
    names = sorted(p.name for p in out.iterdir())
    if fmt == "csv":
        assert names == ["40kmh_1500kg.csv", "56kmh_1500kg.csv"]
        v = _read_csv(out / "40kmh_1500kg.csv")["v_mps"]
        assert v[0] == pytest.approx(40 / 3.6)
    else:
        assert names == ["40kmh_1500kg", "56kmh_1500kg"]
        test = open_test(out / "56kmh_1500kg")
        assert test.vehicle(1).speed_mps == pytest.approx(56 / 3.6)


def test_metrics_csv_is_the_conditioned_pulse(capsys, tmp_path):
    out = tmp_path / "pulse.csv"
    code, js, _ = run_cli(capsys, ["metrics", "embedded:demo", "--channel", "1", "--json",
                                   "--csv", str(out)])
    assert code == 0
    cols = _read_csv(out)
    assert list(cols) == ["t_s", "a_mps2", "v_mps", "x_m"]
    m = json.loads(js)["metrics"]
    assert cols["x_m"].max() == pytest.approx(m["max_crush_m"], rel=1e-3)
    assert cols["v_mps"][0] == pytest.approx(json.loads(js)["speed_kmh"] / 3.6)


def test_a_simulation_csv_reads_back_with_no_options(capsys, tmp_path):
    """The unit in each column's name and mass and speed in the '# crashlpm:' line:
    crashlpm's own export is a test as it is (no --unit, --mass-kg, --speed-kmh)."""
    params = write_input(tmp_path, "p.json", PARAMS)
    out_csv = tmp_path / "sim.csv"
    code, out, _ = run_cli(capsys, ["simulate", *SIM, "--params", params, "--json",
                                    "--csv", str(out_csv)])
    assert code == 0
    doc = json.loads(out)
    assert out_csv.read_text().splitlines()[0] == \
        "# crashlpm: model=kelvin-linear mass_kg=1500 speed_kmh=56"
    test = open_test(out_csv)
    assert test.vehicle(1).mass_kg == 1500 and test.vehicle(1).speed_mps * 3.6 == pytest.approx(56)
    units = {c.name: (c.unit, c.quantity) for c in test.channels}
    assert units == {"x_m": ("m", "displacement"), "v_mps": ("m/s", "velocity"),
                     "a_mps2": ("m/s2", "acceleration"), "force_n": ("N", "force")}
    np.testing.assert_array_equal(test.channel("a_mps2").values, doc["series"]["a_mps2"])
    # and the metrics of the read-back pulse are the simulation's (CFC 60 filtered)
    code, out, err = run_cli(capsys, ["metrics", str(out_csv), "--channel", "a_mps2", "--json"])
    assert code == 0, err
    back = json.loads(out)
    assert back["mass_kg"] == 1500 and back["speed_kmh"] == pytest.approx(56)
    assert back["metrics"]["max_crush_m"] == pytest.approx(doc["metrics"]["max_crush_m"],
                                                           rel=2e-3)


def test_a_metrics_pulse_csv_reads_back_as_the_same_pulse(capsys, tmp_path):
    out_csv = tmp_path / "pulse.csv"
    code, out, err = run_cli(capsys, ["metrics", "embedded:demo", "--channel", "1", "--json",
                                      "--csv", str(out_csv)])
    assert code == 0, err
    first = json.loads(out)
    code, out, err = run_cli(capsys, ["metrics", str(out_csv), "--channel", "a_mps2",
                                      "--filter", "none", "--json"])
    assert code == 0, err
    back = json.loads(out)
    assert back["mass_kg"] == first["mass_kg"] == 1500
    assert back["speed_kmh"] == pytest.approx(first["speed_kmh"], rel=1e-9)
    assert back["metrics"]["max_crush_m"] == pytest.approx(first["metrics"]["max_crush_m"],
                                                           rel=1e-3)


def test_a_two_vehicle_csv_reads_back_with_both_cars_and_the_closing_speed(capsys, tmp_path):
    fit = write_input(tmp_path, "tv.json", {
        "model": "two-vehicle", "parameters": {"bk": 1e6, "bc": 1e4, "tk": 1e6, "tc": 1e4},
        "mass_kg": 1500, "mass2_kg": 1200, "speed_kmh": 50, "speed2_kmh": 30})
    out_csv = tmp_path / "tv.csv"
    code, _, err = run_cli(capsys, ["simulate", "--params", fit, "--csv", str(out_csv)])
    assert code == 0, err
    test = open_test(out_csv)
    assert [(v.mass_kg, round(v.speed_mps * 3.6, 9)) for v in test.vehicles] == [(1500, 50),
                                                                            (1200, 30)]
    assert test.closing_speed_mps * 3.6 == pytest.approx(80)
    # and so does its ISO-MME test
    code, _, err = run_cli(capsys, ["simulate", "--params", fit, "--isomme",
                                    str(tmp_path / "iso")])
    assert code == 0, err
    iso = open_test(tmp_path / "iso")
    assert iso.closing_speed_mps * 3.6 == pytest.approx(80)
    assert [v.mass_kg for v in iso.vehicles] == [1500, 1200]
