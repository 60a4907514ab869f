"""The catalog: whole rows only, pruned studies, and `crashlpm catalog` listings and exports."""

from __future__ import annotations

import csv
import json

import pytest
from batch_helpers import fits, rows, write_manifest

from crashlpm.batch.catalog import Catalog
from crashlpm.batch.manifest import read_manifest
from crashlpm.batch.runner import run_batch
from crashlpm.cli.main import main

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def done_batch(tmp_path_factory):
    """Two fits with predictions and a 12-point random study, run in this process."""
    tmp = tmp_path_factory.mktemp("cat")
    path = write_manifest(tmp, fits(2, extra="predict_speeds_kmh = [40, 56]") + (
        '[[study]]\nname = "rnd"\nfit = "fit-000"\nsample = "lhs"\nn = 12\nseed = 3\n'
        'speeds_kmh = {min = 40, max = 72}\nmasses_kg = {min = 1200, max = 1800}\nchunk = 5\n'))
    summary = run_batch(path, workers=0)
    assert not summary.failures
    return tmp, path, tmp / "crashlpm.sqlite"


def test_a_failed_write_leaves_the_row_as_it_was(done_batch, tmp_path, monkeypatch):
    _, path, _ = done_batch
    m = read_manifest(path)
    chunk = next(t for t in m.tasks if t.kind == "study")
    cat = Catalog(tmp_path / "c.sqlite")
    run_id = cat.begin_run(str(path), "test", 1, 0)
    cat.queue([chunk], run_id)
    outcome = {"ok": True, "result": {"rows": [
        {"index": 0, "speed_kmh": 50.0, "mass_kg": 1500.0, "max_crush_m": 0.5},
        {"index": 1, "speed_kmh": 60.0}]}}  # the second row has no mass: the insert fails
    with pytest.raises(KeyError):
        cat.record(chunk, outcome)
    row = cat.rows("predictions")[0]
    assert row["status"] == "running" and row["result_json"] is None
    assert cat.rows("study_points") == []  # not the first point either
    cat.close()


def test_a_smaller_study_drops_its_old_chunks(done_batch, tmp_path):
    _base, path, cat_path = done_batch
    cat = tmp_path / "c.sqlite"
    cat.write_bytes(cat_path.read_bytes())
    small = path.read_text().replace("n = 12", "n = 4")
    p2 = tmp_path / "m.toml"
    p2.write_text(small)
    run_batch(p2, workers=0, catalog=cat)
    with Catalog(cat) as c:
        assert [r["name"] for r in c.rows("predictions", name="rnd#*")] == ["rnd#0000"]
        assert len(c.study_rows("rnd")) == 4


def test_catalog_lists_exports_and_draws(done_batch, tmp_path, capsys):
    _, _, cat = done_batch
    assert main(["catalog", str(cat)]) == 0
    out = capsys.readouterr().out
    assert "fit-000" in out and "fit-001" in out and "2 row(s) in fits" in out
    assert main(["catalog", str(cat), "--table", "points", "--json"]) == 0
    pts = json.loads(capsys.readouterr().out)["rows"]
    assert len(pts) == 12 and all(1200 <= p["mass_kg"] <= 1800 for p in pts)
    assert all(isinstance(p["warnings"], list) for p in pts)
    assert main(["catalog", str(cat), "--json", "--status", "done"]) == 0
    fits_json = json.loads(capsys.readouterr().out)["rows"]
    stored = {r["name"]: json.loads(r["result_json"]) for r in rows(cat)}
    assert {r["name"]: r["result"] for r in fits_json} == stored
    # CSV: a fit per line with its parameters and both metric sets
    out_csv = tmp_path / "fits.csv"
    assert main(["catalog", str(cat), "--csv", str(out_csv)]) == 0
    table = list(csv.DictReader(out_csv.open()))
    assert [r["name"] for r in table] == ["fit-000", "fit-001"]
    for r in table:
        res = stored[r["name"]]
        assert float(r["cost"]) == res["cost"]
        assert float(r["param.k"]) == res["parameters"]["k"]
        assert float(r["model.max_crush_m"]) == res["metrics_model"]["max_crush_m"]
        assert float(r["test.max_crush_m"]) == res["metrics_test"]["max_crush_m"]
    # predictions: a line per predicted speed
    pred_csv = tmp_path / "pred.csv"
    assert main(["catalog", str(cat), "--table", "predictions", "--name", "fit-*",
                 "--csv", str(pred_csv)]) == 0
    lines = list(csv.DictReader(pred_csv.open()))
    assert [(r["name"], float(r["speed_kmh"])) for r in lines] == [
        ("fit-000/predict", 40.0), ("fit-000/predict", 56.0),
        ("fit-001/predict", 40.0), ("fit-001/predict", 56.0)]
    capsys.readouterr()
    png = tmp_path / "s.png"
    assert main(["catalog", str(cat), "--surface", "rnd", "--metric", "asi",
                 "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == PNG


@pytest.mark.parametrize("extra, words", [
    (["--surface", "nope", "--out", "x.png"], "no study 'nope'"),
    (["--surface", "rnd"], "needs --out"),
    (["--surface", "rnd", "--out", "x.gif"], "expected a .png"),
    (["--surface", "rnd", "--metric", "speed", "--out", "x.png"], "--metric 'speed'"),
    (["--out", "x.png"], "give --surface"),
    (["--fit", "fit-000"], "--fit needs --out"),
    (["--fit", "nope", "--out", "f.json"], "no fit 'nope' (fits: fit-000, fit-001)"),
    (["--fit", "fit-000", "--surface", "rnd", "--out", "f.json"], "not both"),
    (["--table", "runs", "--status", "done"], "does not apply"),
    (["--table", "everything"], "invalid choice"),
])
def test_catalog_bad_options_exit_2_and_write_nothing(done_batch, tmp_path, capsys,
                                                     monkeypatch, extra, words):
    _, _, cat = done_batch
    monkeypatch.chdir(tmp_path)
    assert main(["catalog", str(cat), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert list(tmp_path.iterdir()) == []


def test_catalog_of_a_missing_or_foreign_file_exits_2(tmp_path, capsys):
    assert main(["catalog", str(tmp_path / "none.sqlite")]) == 2
    assert "no such catalog file" in capsys.readouterr().err
    import sqlite3

    other = tmp_path / "other.sqlite"
    db = sqlite3.connect(other)
    db.execute("CREATE TABLE t (x)")
    db.commit()
    db.close()
    before = other.read_bytes()
    assert main(["catalog", str(other)]) == 2
    assert "not a crashlpm catalog" in capsys.readouterr().err
    assert other.read_bytes() == before


def test_every_stored_point_column_has_a_plot_label():
    from crashlpm.batch.catalog import POINT_COLUMNS
    from crashlpm.batch.study import METRIC_LABELS

    assert set(METRIC_LABELS) == set(POINT_COLUMNS)


def test_catalog_writes_a_fit_file_that_predicts_as_the_batch_did(done_batch, tmp_path, capsys):
    _, _, cat = done_batch
    out = tmp_path / "fit.json"
    assert main(["catalog", str(cat), "--fit", "fit-001", "--out", str(out)]) == 0
    assert "fit fit-001 (" in capsys.readouterr().out
    stored = {r["name"]: json.loads(r["result_json"]) for r in rows(cat)}
    assert json.loads(out.read_text()) == stored["fit-001"]
    # the file is a fit: its prediction is the one the batch recorded
    assert main(["predict", str(out), "--speeds-kmh", "40,56", "--json"]) == 0
    now = json.loads(capsys.readouterr().out)["rows"]
    with Catalog(cat, create=False) as c:
        then = c.result("predictions", "fit-001/predict")["rows"]
    assert [r["max_crush_m"] for r in now] == pytest.approx([r["max_crush_m"] for r in then],
                                                            rel=1e-9)
