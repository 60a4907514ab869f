"""`crashlpm inspect`, `metrics` and `demo` through main(argv)."""

from __future__ import annotations

import itertools
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from crashlpm.cli.main import main


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# -- the embedded test (always available) ------------------------------------

def test_inspect_embedded(capsys):
    code, out, err = run(capsys, "inspect", "embedded:demo")
    assert code == 0, err
    assert "1500 kg" in out and "56.00 km/h" in out and "vehicle_x_g" in out


def test_metrics_embedded_json_matches_reference_crush(capsys):
    code, out, err = run(capsys, "metrics", "embedded:demo", "--channel", "1", "--json")
    assert code == 0, err
    res = json.loads(out)
    m = res["metrics"]
    # the reference model's noise-free body crush is in the package metadata
    from crashlpm.io import load_demo

    ref = load_demo().metadata["reference"]
    assert m["max_crush_m"] == pytest.approx(ref["max_body_crush_m"], abs=0.005)
    assert m["time_of_max_crush_s"] == pytest.approx(ref["time_of_max_body_crush_s"], abs=0.002)
    for key in ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps", "delta_v_mps",
                "peak_accel_g", "clip3ms_g", "olc_g", "asi", "thiv_kmh", "phd_g"):
        assert key in m
    assert m["delta_v_mps"] < 0 and m["peak_accel_g"] > 0
    assert res["conditioning"]["filter"] == "cfc60"


def test_metrics_requires_a_channel_when_several(capsys):
    code, out, err = run(capsys, "metrics", "embedded:demo")
    assert code == 2 and "--channel" in err and out == ""
    assert len(err.strip().splitlines()) == 1


def test_demo_fits_predicts_and_writes_report(tmp_path, capsys):
    code, out, err = run(capsys, "demo", "--out", tmp_path / "demo")
    assert code == 0, err
    folder = tmp_path / "demo"
    report = folder / "report.html"
    assert str(report) in out
    html = report.read_text()
    assert html.startswith("<!DOCTYPE html>") and html.count("<svg") >= 4
    for heading in ("Test and model", "Metrics", "Force and crush", "Prediction at other speeds",
                    "Parameters", "Provenance"):
        assert heading in html
    assert "<script" not in html  # self-contained, opens offline
    fit = json.loads((folder / "fit.json").read_text())
    ref = json.loads((folder / "metrics.json").read_text())["test"]["metadata"]["reference"]
    # the fitted model's crush matches the reference model's within 1 cm
    assert fit["metrics_model"]["max_crush_m"] == pytest.approx(ref["max_body_crush_m"], abs=0.01)
    # crashlpm's default model with its fit defaults: from one test the rate factor
    # alone, from two both rate terms
    from crashlpm.calibrate.defaults import DEFAULT_MODEL

    assert fit["model"] == DEFAULT_MODEL
    assert fit["model_options"]["unloading_curve"] == "bilinear"
    assert fit["model_options"]["rate"] == "cowper-symonds"
    fit2 = json.loads((folder / "fit2.json").read_text())
    assert fit2["model_options"]["rate"] == "cowper-symonds+viscous"
    assert len(fit2["tests"]) == 2
    # rebound within 1 m/s of the test's
    assert fit["metrics_model"]["rebound_velocity_mps"] == pytest.approx(
        fit["metrics_test"]["rebound_velocity_mps"], abs=1.0)
    rows = (folder / "prediction.csv").read_text().strip().splitlines()
    assert len(rows) == 6 and rows[0].startswith("speed_kmh")
    speeds = [float(r.split(",")[0]) for r in rows[1:]]
    crush = [float(r.split(",")[2]) for r in rows[1:]]
    assert speeds == [40.0, 48.0, 56.0, 64.0, 72.0]
    assert all(a < b for a, b in itertools.pairwise(crush))  # Cm grows with speed
    assert not list(folder.glob(".*.tmp"))


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["metrics", "embedded:demo", "--channel", "7"], "no channel 7"),
        (["metrics", "embedded:demo", "--channel", "1", "--filter", "butter"], "unknown filter"),
        (["metrics", "embedded:demo", "--channel", "1", "--bogus"], "unrecognized arguments"),
        (["metrics", "embedded:demo", "--channel", "1", "--speed-kmh", "-3"], "positive"),
        (["metrics", "embedded:demo", "--channel", "1", "--speed-kmh", "nan"], "finite"),
        (["inspect", "/nonexistent/test/folder"], "/nonexistent/test/folder"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_usage_is_one_line_exit_2(capsys, argv, needle):
    code, _out, err = run(capsys, *argv)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_module_entry_point_runs():
    proc = subprocess.run([sys.executable, "-m", "crashlpm", "--version"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("crashlpm ")


# -- the real NHTSA tests ----------------------------------------------------

@pytest.mark.data
def test_inspect_v10146(v10146, capsys):
    code, out, err = run(capsys, "inspect", v10146)
    assert code == 0, err
    assert "1719 kg" in out and "57.09 km/h" in out and "VTB" in out
    assert "listed without a data file: 45, 46, 91, 92" in out
    code, out, err = run(capsys, "inspect", v10146, "--json")
    info = json.loads(out)
    assert info["vehicles"][0]["mass_kg"] == 1719
    assert info["vehicles"][0]["speed_kmh"] == pytest.approx(57.09)
    assert info["test_type"] == "VTB"
    assert sorted(info["missing_channels"]) == [45, 46, 91, 92]


@pytest.mark.data
def test_metrics_v10146_channel_93(v10146, capsys):
    code, out, err = run(capsys, "metrics", v10146, "--channel", "93", "--json")
    assert code == 0, err
    m = json.loads(out)["metrics"]
    assert 0.72 <= m["max_crush_m"] <= 0.77
    assert 0.070 <= m["time_of_max_crush_s"] <= 0.078
    # 57.09 km/h plus about 2.5 m/s of rebound
    assert m["delta_v_mps"] == pytest.approx(-18.3, abs=0.5)
    assert m["rebound_velocity_mps"] == pytest.approx(m["delta_v_mps"] + 57.09 / 3.6, abs=1e-9)


@pytest.mark.data
def test_metrics_head_channel_reports_hic(v10146, capsys):
    code, out, err = run(capsys, "metrics", v10146, "--channel", "1", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["head"]["channels"] == [1, 2, 3]
    assert res["head"]["filter"] == "cfc1000"
    assert 0 < res["head"]["hic15"] <= res["head"]["hic36"]


def _broken_copy(src: Path, dst: Path, channel_text: str | None = None,
                 header_edit=None) -> Path:
    dst.mkdir()
    header = (src / "v10146.EV5").read_text(encoding="latin-1")
    if header_edit is not None:
        header = header_edit(header)
    (dst / "v10146.EV5").write_text(header, encoding="latin-1")
    if channel_text is None:
        shutil.copy(src / "v10146.093", dst / "v10146.093")
    else:
        (dst / "v10146.093").write_text(channel_text)
    return dst


def _drop_mass(header: str) -> str:
    lines = header.splitlines(keepends=True)
    i = next(k for k, ln in enumerate(lines) if ln.startswith("----- VEHICLE"))
    fields = lines[i + 1].split("|")
    fields[10] = ""
    lines[i + 1] = "|".join(fields)
    return "".join(lines)


@pytest.mark.data
@pytest.mark.parametrize(
    "case, text, edit, needle",
    [
        ("empty", "", None, "empty"),
        ("truncated", "-0.0500\t0.1\n-0.0499\n", None, "line 2"),
        ("non-numeric", "-0.0500\t0.1\n-0.0499\tabc\n-0.0498\t0.2\n", None, "line 2"),
        ("nan", "-0.0500\t0.1\n-0.0499\tnan\n-0.0498\t0.2\n", None, "line 2"),
        ("backwards", "-0.0500\t0.1\n-0.0499\t0.2\n-0.0501\t0.2\n", None, "line 3"),
        ("no-mass", None, _drop_mass, "mass"),
    ],
)
def test_bad_ev5_input_exit_2(v10146, tmp_path, capsys, case, text, edit, needle):
    folder = _broken_copy(v10146, tmp_path / case, text, edit)
    code, out, err = run(capsys, "metrics", folder, "--channel", "93", "--json")
    assert code == 2, (out, err)
    assert out == ""
    assert needle in err.lower() or needle in err
    assert ("v10146.093" in err) or ("v10146.EV5" in err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.data
def test_unknown_channel_real(v10146, capsys):
    code, _out, err = run(capsys, "metrics", v10146, "--channel", "777")
    assert code == 2 and "777" in err and str(v10146) in err
    code, _out, err = run(capsys, "metrics", v10146, "--channel", "45")
    assert code == 2 and "no data file" in err
