"""A real Dask cluster (a scheduler and two workers, each its own process) runs a manifest
through ``crashlpm batch --scheduler``; a batch killed in the middle resumes without losing
or doubling a row."""

from __future__ import annotations

import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time

import pytest

pytest.importorskip("distributed", reason="crashlpm batch runs on dask.distributed")

from batch_helpers import fits, rows, write_manifest

from crashlpm.cli.main import main
from hold import command, held_calls, hold_env

pytestmark = pytest.mark.slow

CLI = [sys.executable, "-m", "crashlpm.cli.main"]
QUIET_ENV = {**os.environ, "DASK_DISTRIBUTED__LOGGING__DISTRIBUTED": "error"}


def _wait(pred, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = pred()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


@pytest.fixture
def cluster(tmp_path):
    """``python -m dask scheduler`` and two ``python -m dask worker`` processes."""
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--no-dashboard",
                               "--host", "127.0.0.1", "--port", "0",
                               "--scheduler-file", str(info)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=QUIET_ENV)]
    try:
        _wait(lambda: info.exists() and info.stat().st_size > 0, 60, "the scheduler file")
        address = json.loads(info.read_text())["address"]
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                 "--nworkers", "1", "--no-dashboard", "--no-nanny"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=QUIET_ENV))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            pids = set(client.run(os.getpid).values())
        yield address, pids, [p.pid for p in procs[1:]]
    finally:
        # the workers are killed (a graceful close waits on the scheduler going away
        # at the same time: seconds for nothing), then the scheduler is stopped
        for p in procs[1:]:
            p.kill()
        procs[0].terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_batch_runs_on_an_existing_cluster(tmp_path, cluster):
    address, worker_pids, proc_pids = cluster
    assert worker_pids == set(proc_pids)  # the workers are the two processes we started
    path = write_manifest(tmp_path, fits(6, extra="predict_speeds_kmh = [40, 56, 72]"))
    done = subprocess.run([*CLI, "batch", str(path), "--scheduler", address, "--json",
                           "--quiet"], capture_output=True, text=True, timeout=300,
                          env=QUIET_ENV)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["workers"] == f"scheduler {address} (2 workers)"
    assert summary["counts"]["fit"]["done"] == 6 and summary["counts"]["predict"]["done"] == 6
    cat = tmp_path / "crashlpm.sqlite"
    got = rows(cat)
    assert [r["status"] for r in got] == ["done"] * 6
    # every task ran on one of the cluster's workers, none in the coordinating process
    used = {int(r["worker"].rsplit(":", 1)[1]) for r in got + rows(cat, "predictions")}
    assert used <= worker_pids and used
    # the same results as in-process (this process: the command, not a new one)
    serial = tmp_path / "serial.sqlite"
    assert main(["batch", str(path), "--workers", "0", "--catalog", str(serial),
                 "--quiet"]) == 0
    for a, b in zip(got, rows(serial)):
        assert a["name"] == b["name"] and a["cost"] == b["cost"]


def test_unreachable_scheduler_is_bad_input(tmp_path):
    path = write_manifest(tmp_path, fits(1))
    done = subprocess.run([*CLI, "batch", str(path), "--scheduler", "tcp://127.0.0.1:9",
                           "--timeout", "1"],
                          capture_output=True, text=True, timeout=120, env=QUIET_ENV)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in lines[0]
    assert not (tmp_path / "crashlpm.sqlite").exists()   # nothing began: no catalog


def test_a_taken_dashboard_port_adds_nothing_to_stderr(tmp_path):
    """Dask's default HTTP port (8787) held by another program (another cluster, say):
    the batch's local cluster takes a free port and says nothing about it."""
    holder = socket.socket()
    try:
        holder.bind(("0.0.0.0", 8787))
        holder.listen()
    except OSError:  # taken already: the same situation
        pass
    try:
        path = write_manifest(tmp_path, fits(1))
        done = subprocess.run([*CLI, "batch", str(path), "--workers", "1", "--quiet"],
                              capture_output=True, text=True, timeout=300, env=QUIET_ENV)
    finally:
        holder.close()
    assert done.returncode == 0 and done.stderr == ""


def _progress_lines(stream, lines: list[str]) -> threading.Thread:
    """Collect the lines of ``stream`` (the batch's stderr) in ``lines``, in a thread."""
    def read():
        for line in stream:
            lines.append(line.rstrip("\n"))
    t = threading.Thread(target=read, daemon=True)
    t.start()
    return t


#: the first KEPT fits run; the calibrations of the others are held until the signal
KEPT = 3


def _live_in_group(pgid: int) -> list[int]:
    """Processes of the process group ``pgid`` that are still running (not zombies)."""
    live = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = open(f"/proc/{entry}/stat").read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[2]) == pgid and fields[0] != "Z":
            live.append(int(entry))
    return live


@pytest.mark.parametrize("how, workers, to_group",
                         [(signal.SIGINT, "2", False), (signal.SIGINT, "2", True),
                          (signal.SIGTERM, "0", False), (signal.SIGKILL, "0", False)],
                         ids=["sigint-2-workers", "ctrl-c-2-workers", "sigterm-in-process",
                              "sigkill-in-process"])
def test_killed_batch_resumes_without_losing_or_doubling_a_row(tmp_path, capsys, how,
                                                              workers, to_group):
    """The batch runs through ``tests/hold.py``: the calibrations of fits KEPT.. wait on
    a gate that never opens, so when the signal lands exactly KEPT fits are done and
    the batch is still working, however fast or loaded the machine. ``to_group``: the
    signal goes to the whole process group, as a terminal's Ctrl-C does; the workers
    do not take it, the coordinator says one line and leaves no worker running."""
    n = 10
    path = write_manifest(tmp_path, fits(n))
    cat = tmp_path / "crashlpm.sqlite"
    gate = tmp_path / "gate"
    gate.mkdir()
    env = hold_env(gate, seeds=range(KEPT, n), base=QUIET_ENV)
    # no --quiet: on a pipe the progress bar writes one line per tenth of the work,
    # after the catalog and the counts took the result in; its own process group, so
    # that whatever it leaves (Dask workers) can be stopped
    proc = subprocess.Popen(command("batch", path, "--workers", workers),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=True)
    err: list[str] = []
    reader = _progress_lines(proc.stderr, err)
    try:
        _wait(lambda: any(f" {KEPT}/{n}," in ln for ln in err) or proc.poll() is not None,
              600, f"the progress line of {KEPT} fits done")
        _wait(lambda: held_calls(gate) or proc.poll() is not None, 600,
              "a held calibration")
        assert proc.poll() is None, "the batch finished before it could be stopped:\n" + \
            "\n".join(err)
        if to_group:
            os.killpg(proc.pid, how)
        else:
            proc.send_signal(how)
        proc.wait(timeout=120)
        reader.join(timeout=30)
        if to_group:
            _wait(lambda: not _live_in_group(proc.pid), 30, "the workers to be gone")
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # the batch if it still runs, and its workers
        except ProcessLookupError:
            pass
        proc.wait()
        (gate / "open").touch()
    first = {r["name"]: r for r in rows(cat)}
    kept = {k for k, r in first.items() if r["status"] == "done"}
    assert kept == {f"fit-{i:03d}" for i in range(KEPT)}
    assert len(first) == n  # every task has its row, whole
    for r in first.values():
        assert r["status"] in ("done", "running", "interrupted")
        if r["status"] == "done":
            assert json.loads(r["result_json"])["cost"] == r["cost"]
        else:
            assert r["result_json"] is None and r["cost"] is None
    if how == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
    else:
        assert proc.returncode == 130
        lines = [ln for ln in err if not ln.startswith("batch [")]  # not the progress lines
        assert len(lines) == 1, err
        assert f"keeps {KEPT} of {n} tasks done" in lines[0]
        assert {r["status"] for k, r in first.items() if k not in kept} == {"interrupted"}
    # the rerun (nothing held) does the rest, and only the rest (in this process: the
    # signals were the killed process's; the rerun is the command as any other)
    capsys.readouterr()
    assert main(["batch", str(path), "--workers", workers, "--json", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["counts"]["fit"] == {"total": n, "skipped": KEPT,
                                        "done": n - KEPT, "failed": 0}
    final = {r["name"]: r for r in rows(cat)}
    assert len(final) == n and all(r["status"] == "done" for r in final.values())
    for k in kept:  # what was done before is untouched
        assert final[k] == first[k]
    for k in set(final) - kept:
        assert final[k]["attempts"] == 2
    db = sqlite3.connect(cat)
    assert db.execute("SELECT count(*), count(DISTINCT name) FROM fits").fetchone() == (n, n)
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    db.close()
