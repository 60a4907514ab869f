"""Batches in this process (workers=0) and on local Dask workers: results, resume, failures."""

from __future__ import annotations

import json

import pytest
from batch_helpers import FAST, QUICK, fits, rows, write_manifest

from crashlpm.batch.catalog import Catalog
from crashlpm.batch.runner import run_batch
from crashlpm.calibrate.session import fit_test
from crashlpm.cli.main import main
from crashlpm.errors import FormatError
from crashlpm.models import get_model
from crashlpm.predict import predict

STUDY = ('[[study]]\nname = "surf"\nfit = "fit-000"\nspeeds_kmh = {min = 40, max = 72, n = 5}\n'
         'masses_kg = {min = 1200, max = 1800, n = 3}\nchunk = 4\nplot = "surf.svg"\n')


def test_results_equal_the_fit_and_predict_they_stand_for(tmp_path):
    path = write_manifest(tmp_path, fits(2, extra="predict_speeds_kmh = [40, 56, 72]") + STUDY)
    s = run_batch(path, workers=0)
    assert s.counts["fit"] == {"total": 2, "skipped": 0, "done": 2, "failed": 0}
    assert s.counts["predict"]["done"] == 2 and s.counts["study"]["done"] == 4
    assert not s.failures and s.ran == 8
    cat = tmp_path / "crashlpm.sqlite"
    got = {r["name"]: r for r in rows(cat)}
    for seed in (0, 1):
        direct = fit_test("embedded:demo", get_model("kelvin-linear"), channel=1,
                          optimizer="de", seed=seed, settings=QUICK)
        row = got[f"fit-{seed:03d}"]
        assert row["status"] == "done" and row["attempts"] == 1
        assert row["cost"] == direct.cost
        assert json.loads(row["result_json"])["parameters"] == pytest.approx(direct.parameters,
                                                                             rel=1e-12)
    fit0 = json.loads(got["fit-000"]["result_json"])
    pred = {r["name"]: json.loads(r["result_json"]) for r in rows(cat, "predictions")}
    want = predict(fit0, speeds_kmh=[40, 56, 72])
    assert [r["max_crush_m"] for r in pred["fit-000/predict"]["rows"]] == pytest.approx(
        [r.metrics["max_crush_m"] for r in want.rows], rel=1e-12)
    # the study: 5 speeds x 3 masses, each point as predict() gives it
    with Catalog(cat) as c:
        pts = c.study_rows("surf")
    assert len(pts) == 15 and [p["idx"] for p in pts] == list(range(15))
    grid = predict(fit0, speeds_kmh=[40, 48, 56, 64, 72], masses_kg=[1200, 1500, 1800])
    assert [p["max_crush_m"] for p in pts] == pytest.approx(
        [r.metrics["max_crush_m"] for r in grid.rows], rel=1e-12)
    assert [(p["mass_kg"], p["speed_kmh"]) for p in pts] == [(r.mass_kg, r.speed_kmh)
                                                             for r in grid.rows]
    svg = (tmp_path / "surf.svg").read_text()
    assert svg.startswith("<?xml") and "</svg>" in svg
    assert s.surfaces == [str(tmp_path / "surf.svg")]


def test_resume_skips_done_work_and_reruns_what_changed(tmp_path):
    path = write_manifest(tmp_path, fits(3, extra="predict_speeds_kmh = [48]"))
    run_batch(path, workers=0)
    before = {r["name"]: r for r in rows(tmp_path / "crashlpm.sqlite")}
    again = run_batch(path, workers=0)
    assert again.ran == 0 and again.counts["fit"]["skipped"] == 3
    assert again.counts["predict"]["skipped"] == 3
    # change one fit's seed: that fit and its prediction run, nothing else
    text = path.read_text().replace('name = "fit-001"\nseed = 1', 'name = "fit-001"\nseed = 9')
    path.write_text(text)
    changed = run_batch(path, workers=0)
    assert changed.ran == 2
    assert changed.counts["fit"] == {"total": 3, "skipped": 2, "done": 1, "failed": 0}
    after = {r["name"]: r for r in rows(tmp_path / "crashlpm.sqlite")}
    assert after["fit-001"]["attempts"] == 2
    assert json.loads(after["fit-001"]["result_json"])["seed"] == 9
    for name in ("fit-000", "fit-002"):
        assert after[name] == before[name]
    forced = run_batch(path, workers=0, force=True)
    assert forced.ran == 6 and len(rows(tmp_path / "crashlpm.sqlite")) == 3


def test_failed_tasks_are_recorded_listed_and_rerun(tmp_path, capsys):
    body = fits(1) + '[[fit]]\nname = "bad"\nchannel = 77\npredict_speeds_kmh = [50]\n'
    path = write_manifest(tmp_path, body)
    assert main(["batch", str(path), "--workers", "0", "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "2 task(s) failed" in out and "fit bad:" in out and "77" in out
    got = {r["name"]: r for r in rows(tmp_path / "crashlpm.sqlite")}
    assert got["fit-000"]["status"] == "done"
    assert got["bad"]["status"] == "failed" and "77" in got["bad"]["error"]
    assert got["bad"]["result_json"] is None and got["bad"]["cost"] is None
    pred = rows(tmp_path / "crashlpm.sqlite", "predictions")[0]
    assert pred["status"] == "failed" and "its fit 'bad' failed" in pred["error"]
    # the rerun tries the failed ones again, and only those
    s = run_batch(path, workers=0)
    assert s.ran == 2 and s.counts["fit"]["skipped"] == 1
    assert {r["name"]: r["attempts"] for r in rows(tmp_path / "crashlpm.sqlite")} == {
        "fit-000": 1, "bad": 2}


def test_bad_manifest_or_catalog_exits_2_before_any_work(tmp_path, capsys):
    path = write_manifest(tmp_path, '[[fit]]\nname = "a"\noptimiser = "de"\n')
    assert main(["batch", str(path), "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    line = 1 + FAST.count("\n") + 1 + 3   # [defaults], its keys, a blank line, the entry
    assert len(err) == 1 and f"line {line}" in err[0] and "did you mean 'optimizer'" in err[0]
    assert not (tmp_path / "crashlpm.sqlite").exists()
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not a database" * 100)
    good = write_manifest(tmp_path, fits(1), name="good.toml")
    assert main(["batch", str(good), "--workers", "0", "--catalog", str(junk)]) == 2
    assert "not a crashlpm catalog" in capsys.readouterr().err
    assert junk.read_bytes() == b"this is not a database" * 100
    with pytest.raises(FormatError, match="no such catalog"):
        Catalog(tmp_path / "none.sqlite", create=False)
    assert main(["batch", str(good), "--workers", "-1"]) == 2


@pytest.mark.slow
def test_local_dask_workers_give_the_same_results(tmp_path):
    path = write_manifest(tmp_path, fits(4, extra="predict_speeds_kmh = [40, 72]") + STUDY)
    serial = tmp_path / "serial.sqlite"
    run_batch(path, workers=0, catalog=serial)
    s = run_batch(path, workers=2, catalog=tmp_path / "dask.sqlite")
    assert s.workers == "2 local worker processes" and not s.failures and s.ran == 12
    for table in ("fits", "predictions"):
        a = {r["name"]: json.loads(r["result_json"]) for r in rows(serial, table)}
        b = {r["name"]: json.loads(r["result_json"]) for r in rows(tmp_path / "dask.sqlite",
                                                                   table)}
        assert a.keys() == b.keys()
        for name in a:
            for key in ("parameters", "cost", "rows"):
                assert a[name].get(key) == b[name].get(key), (name, key)
    workers = {r["worker"] for r in rows(tmp_path / "dask.sqlite")}
    assert len(workers) <= 2
