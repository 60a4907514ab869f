"""Where a batch runs by default, and what it leaves when it cannot run at all."""

from __future__ import annotations

import json
import signal
from types import SimpleNamespace

import pytest
from batch_helpers import fits, rows, write_manifest

from crashlpm.batch import executors
from crashlpm.batch.executors import choose, min_tasks_for_cluster
from crashlpm.batch.runner import run_batch
from crashlpm.cli.main import main


def _tasks(n_fits: int, n_predictions: int = 0):
    return ([SimpleNamespace(kind="fit")] * n_fits
            + [SimpleNamespace(kind="predict")] * n_predictions)


def test_local_workers_are_chosen_only_when_the_fits_repay_their_start():
    # N fits of FIT_S save N FIT_S (1 - 1/cpus) on cpus workers; the start costs CLUSTER_START_S
    for cpus in (2, 4, 8):
        n = min_tasks_for_cluster(cpus)
        saved = n * executors.FIT_S * (1 - 1 / cpus)
        assert saved >= executors.CLUSTER_START_S > saved - executors.FIT_S * (1 - 1 / cpus)
    assert min_tasks_for_cluster(2) == 16
    small = choose(_tasks(3, 20), workers=None, scheduler=None, cpus=2)
    assert small.mode == "in-process" and "3 fits" in small.reason and "16" in small.reason
    if executors.have_dask():
        big = choose(_tasks(40), workers=None, scheduler=None, cpus=2)
        assert (big.mode, big.workers) == ("local", 2)
    assert choose(_tasks(40), workers=None, scheduler=None, cpus=1).mode == "in-process"
    assert choose(_tasks(40), workers=0, scheduler=None).mode == "in-process"


def test_a_small_manifest_runs_in_this_process_by_default_and_says_so(tmp_path, capsys):
    path = write_manifest(tmp_path, fits(2))
    assert main(["batch", str(path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "2 tasks ran in" in out and "in this process" in out
    assert "where: this process: 2 fits and study chunks to run, fewer than the" in out
    assert main(["batch", str(path), "--quiet", "--json", "--force"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["workers"] == "in-process"
    assert summary["executor"]["mode"] == "in-process" and summary["executor"]["workers"] == 0
    assert [r["status"] for r in rows(tmp_path / "crashlpm.sqlite")] == ["done", "done"]


@pytest.mark.parametrize("option", [["--workers", "2"], ["--scheduler", "tcp://127.0.0.1:9"]])
def test_workers_without_dask_are_bad_input_and_leave_no_catalog(tmp_path, capsys,
                                                                 monkeypatch, option):
    monkeypatch.setattr(executors, "have_dask", lambda: False)
    path = write_manifest(tmp_path, fits(2))
    assert main(["batch", str(path), *option]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'crashlpm[batch]'" in err
    assert list(tmp_path.iterdir()) == [path]


def test_without_dask_the_default_runs_in_this_process(tmp_path, monkeypatch):
    monkeypatch.setattr(executors, "have_dask", lambda: False)
    monkeypatch.setattr(executors, "min_tasks_for_cluster", lambda cpus: 1)
    s = run_batch(write_manifest(tmp_path, fits(2)))
    assert s.choice.mode == "in-process" and "not installed" in s.choice.reason
    assert s.counts["fit"]["done"] == 2


def test_a_batch_that_never_began_leaves_no_new_catalog_but_an_old_one_as_it_was(
        tmp_path, monkeypatch):
    path = write_manifest(tmp_path, fits(2))

    def refuse(*args, **kwargs):
        raise KeyboardInterrupt   # Ctrl-C while the workers start

    monkeypatch.setattr("crashlpm.batch.runner._Dask", refuse)
    with pytest.raises(KeyboardInterrupt):
        run_batch(path, workers=2)
    assert not (tmp_path / "crashlpm.sqlite").exists()
    run_batch(path, workers=0)
    before = rows(tmp_path / "crashlpm.sqlite")
    with pytest.raises(KeyboardInterrupt):
        run_batch(path, workers=2, force=True)
    assert rows(tmp_path / "crashlpm.sqlite") == before


@pytest.mark.slow
def test_local_workers_are_warm_and_deaf_to_ctrl_c_before_their_first_task():
    pytest.importorskip("distributed")

    def probe():
        import signal as sig
        import sys

        from crashlpm.models.kernel_sdof import sdof_kernel

        return {"tasks": "crashlpm.batch.tasks" in sys.modules,
                "kernel": len(sdof_kernel.signatures),
                "sigint_ignored": sig.getsignal(sig.SIGINT) == sig.SIG_IGN}

    ex = executors._Dask(1, None, warm=[{"model": "kelvin-linear", "path": ""}])
    try:
        got = list(ex.client.run(probe).values())
    finally:
        ex.close()
    assert got == [{"tasks": True, "kernel": 1, "sigint_ignored": True}]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_the_warm_up_runs_each_distinct_model_of_the_fits_once():
    def fit(**cfg):
        return SimpleNamespace(kind="fit", config=cfg)

    tasks = [fit(model="kelvin-linear", path="a.csv", seed=1),
             fit(model="kelvin-linear", path="b.csv", seed=2),          # the same model
             fit(model="kelvin-linear", path=["a", "b"]),               # two tests: other defaults
             fit(model="kelvin-piecewise", path="a", breakpoints=1),
             SimpleNamespace(kind="predict", config={"model": "occupant"})]
    specs = executors.warm_models(tasks)
    assert specs == [{"model": "kelvin-linear", "path": ""},
                     {"model": "kelvin-linear", "path": ["", ""]},
                     {"model": "kelvin-piecewise", "breakpoints": 1, "path": ""}]
    assert executors.warm_up(specs + [{"model": "no-such-model", "path": ""}]) == ["no-such-model"]
