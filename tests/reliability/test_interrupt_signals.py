"""Real signals: Ctrl-C (SIGINT) and a scheduler's ``kill`` (SIGTERM) during long commands.

``crashlpm fit`` runs as a subprocess with its stderr on a pseudo-terminal,
so that it shows its progress line; once the optimizer has reported
progress the signal is sent. The previous fit file must be byte-identical,
no temporary file may remain, the exit code is 130 and the last line names
what was kept. ``crashlpm demo`` (which runs a fit, then writes four files)
gets SIGINT while it calibrates, and its previous folder must be unchanged.
"""

from __future__ import annotations

import os
import pty
import select
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

TALLY: Counter = Counter()

OLD = b"previous fit, not JSON \x00\xff\n"
REPO = Path(__file__).resolve().parents[2]


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("CRASHLPM_DEBUG", None)
    return env


def _default_sigint():  # a parent that ignores SIGINT (a background job) would pass it on
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _cpu_s(pid: int) -> float:
    """CPU time used by process ``pid`` so far, s (Linux /proc)."""
    with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _read(fd: int, buf: bytearray, timeout: float) -> None:
    r, _, _ = select.select([fd], [], [], timeout)
    if r:
        try:
            buf.extend(os.read(fd, 65536))
        except OSError:  # the child closed the terminal
            pass


def _long_fit(tmp_path: Path, sig: int) -> tuple[int, str, Path]:
    out = tmp_path / "FIT.json"
    out.write_bytes(OLD)
    master, slave = pty.openpty()
    cmd = [sys.executable, "-m", "crashlpm.cli.main", "fit", "embedded:demo", "--channel", "1",
           "--optimizer", "ga", "--settings", "pop_size=200,n_gen=100000", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave,
                            cwd=tmp_path, env=_env(), preexec_fn=_default_sigint)
    os.close(slave)
    buf = bytearray()
    try:
        deadline = time.monotonic() + 60
        while b"evaluations" not in buf:  # the optimizer is running and reporting
            assert proc.poll() is None, f"fit ended before the signal: {buf.decode()}"
            assert time.monotonic() < deadline, "no progress from fit within 60 s"
            _read(master, buf, 0.2)
        assert proc.poll() is None
        proc.send_signal(sig)
        rc = proc.wait(timeout=30)
        for _ in range(20):
            n = len(buf)
            _read(master, buf, 0.05)
            if len(buf) == n:
                break
    finally:
        if proc.poll() is None:  # pragma: no cover - only when an assertion failed
            proc.kill()
            proc.wait()
        os.close(master)
        proc.stdout.close()
    return rc, buf.decode("utf-8", "replace"), out


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_fit_keeps_the_previous_fit_file(tmp_path, sig):
    rc, err, out = _long_fit(tmp_path, sig)
    lines = [ln.strip() for ln in err.replace("\r", "\n").splitlines() if ln.strip()]
    assert rc == 130, err
    assert lines[-1] == f"crashlpm fit: interrupted; {out} kept as it was", err
    assert "Traceback" not in err
    assert out.read_bytes() == OLD
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FIT.json"]   # no .FIT.json.*.tmp
    TALLY[f"real {signal.Signals(sig).name} during fit"] += 1


@pytest.mark.slow
def test_sigint_during_demo_leaves_the_previous_folder_unchanged(tmp_path):
    out = tmp_path / "demo"
    out.mkdir()
    files = ("metrics.json", "fit.json", "prediction.csv", "report.html")
    for f in files:
        (out / f).write_bytes(OLD + f.encode())
    cmd = [sys.executable, "-m", "crashlpm.cli.main", "demo", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path, env=_env(),
                            preexec_fn=_default_sigint)
    # the demo needs ~5 s of CPU (start-up ~1 s, then the calibration, the report): send
    # the signal once it has used 1.5 s, i.e. inside its calibration, whatever the load
    deadline = time.monotonic() + 60
    while proc.poll() is None and _cpu_s(proc.pid) < 1.5 and time.monotonic() < deadline:
        time.sleep(0.05)
    if proc.poll() is not None:  # pragma: no cover - a machine much faster than ours
        pytest.skip("demo finished before it could be interrupted")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    text = err.decode()
    assert proc.returncode == 130, text
    last = text.strip().splitlines()[-1]
    assert last == f"crashlpm demo: interrupted; nothing in {out} was changed"
    for f in files:
        assert (out / f).read_bytes() == OLD + f.encode()
    assert sorted(p.name for p in out.iterdir()) == sorted(files)
    TALLY["real SIGINT during demo"] += 1
