"""Start-up of the command line: what a user waits for before and around the work.

Every command runs in a fresh process, as a user runs it; times are wall
times (median of ``--repeat`` runs unless said otherwise):

- ``help``: ``crashlpm --help`` and every subcommand's ``--help`` (aim: under
  0.3 s each);
- ``missing_file``: ``crashlpm fit`` of a path that does not exist, until its
  one-line error;
- ``fit``: a warm ``crashlpm fit embedded:demo --channel 1`` against the fit's
  own ``elapsed_s`` in its fit file (aim: wall within 1.5x of it);
- ``predict`` and ``metrics`` of the embedded test, warm;
- ``demo``: ``crashlpm demo`` once on a cold numba cache (a fresh
  ``NUMBA_CACHE_DIR``), then warm on the same cache (aim: cold within 3x of
  warm);
- ``batch``: a three-fit manifest with the batch's default choice, and with
  ``--workers 2`` (two local Dask workers), each from a fresh catalog;
- ``modules``: the heavy libraries that each command imported (``-X
  importtime``), so that a slow start can be traced to its import.

    python benchmarks/bench_startup.py [--repeat 3] [--skip demo,batch] [--out FILE]

The machine's load is recorded beside the numbers: on a shared machine the
wall times follow it.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_calibrate import emit

#: libraries whose import is worth naming when a command pulls them in
HEAVY = ("scipy.signal", "scipy.optimize", "scipy.interpolate", "scipy.stats", "numba",
         "matplotlib", "matplotlib.pyplot", "pymoo", "cma", "dtwalign", "seaborn",
         "pandas", "objective_rating_metrics", "distributed", "dask")

ENTRY = "from crashlpm.cli.main import entry; entry()"

SUBCOMMANDS = ("demo", "inspect", "metrics", "fit", "report", "simulate", "predict", "modal",
               "bench", "batch", "catalog")


class Timed(float):
    """A wall time, s, with the CPU time (user + system) of the same run as ``cpu_s``."""

    cpu_s: float


def run(args: list[str], *, env: dict | None = None, cwd: str | None = None,
        check: bool = True) -> tuple[Timed, subprocess.CompletedProcess]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", ENTRY, *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=900)
    wall = Timed(time.perf_counter() - t0)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall.cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if check and proc.returncode != 0:
        raise SystemExit(f"crashlpm {' '.join(args)} exited {proc.returncode}: "
                         f"{proc.stderr.strip()[-500:]}")
    return wall, proc


def timed(args: list[str], repeat: int, **kw) -> dict:
    """Median wall and CPU time of ``repeat`` runs, s."""
    runs = [run(args, **kw)[0] for _ in range(repeat)]
    return {"wall_s": statistics.median(runs), "cpu_s": statistics.median(r.cpu_s for r in runs)}


def modules(args: list[str]) -> list[str]:
    """The heavy libraries that ``crashlpm ARGS`` imports."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", ENTRY, *args],
                          capture_output=True, text=True, timeout=900)
    seen = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()
            if line.startswith("import time:")}
    return [m for m in HEAVY if m in seen]


def bench_help(repeat: int) -> dict:
    out = {"crashlpm --help": timed(["--help"], repeat)}
    for name in SUBCOMMANDS:
        out[f"crashlpm {name} --help"] = timed([name, "--help"], repeat)
    return {"runs": out, "max_wall_s": max(v["wall_s"] for v in out.values()),
            "max_cpu_s": max(v["cpu_s"] for v in out.values()), "target_s": 0.3,
            "modules": {"--help": modules(["--help"]), "fit --help": modules(["fit", "--help"])}}


def bench_commands(repeat: int, tmp: Path) -> dict:
    fit_file = tmp / "fit.json"
    fit_args = ["fit", "embedded:demo", "--channel", "1", "--out", str(fit_file)]
    predict = ["predict", str(fit_file), "--speeds-kmh", "40,48,56,64,72"]
    metrics = ["metrics", "embedded:demo", "--channel", "1"]
    missing = ["fit", str(tmp / "no-such-test"), "--channel", "1", "--out", str(tmp / "x.json")]
    run(fit_args)                          # warm the numba cache, for the fit and the
    run(predict)                           # kernels that a prediction adds
    walls, cpus, elapsed = [], [], []
    for _ in range(repeat):
        wall, _proc = run(fit_args)
        walls.append(wall)
        cpus.append(wall.cpu_s)
        elapsed.append(json.loads(fit_file.read_text())["elapsed_s"])
    wall, el = statistics.median(walls), statistics.median(elapsed)
    return {
        "fit": {"wall_s": wall, "cpu_s": statistics.median(cpus), "elapsed_s": el,
                "ratio": wall / el, "target_ratio": 1.5, "modules": modules(fit_args)},
        "predict": {**timed(predict, repeat), "modules": modules(predict)},
        "metrics": {**timed(metrics, repeat), "modules": modules(metrics)},
        "missing_file": {**timed(missing, repeat, check=False), "modules": modules(missing)},
    }


def bench_demo(tmp: Path) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "numba-cache"))
    cold, _ = run(["demo", "--out", str(tmp / "demo-cold")], env=env)
    warm, _ = run(["demo", "--out", str(tmp / "demo-warm")], env=env)
    return {"cold_s": cold, "cold_cpu_s": cold.cpu_s, "warm_s": warm, "warm_cpu_s": warm.cpu_s,
            "ratio": cold / warm, "cpu_ratio": cold.cpu_s / warm.cpu_s, "target_ratio": 3.0}


MANIFEST = """[defaults]
path = "embedded:demo"
channel = 1
model = "kelvin-piecewise"

[[fit]]
name = "a"
seed = 1

[[fit]]
name = "b"
seed = 2

[[fit]]
name = "c"
seed = 3
"""


def bench_batch(tmp: Path) -> dict:
    out = {}
    for label, extra in (("default", []), ("workers 2", ["--workers", "2"]),
                         ("workers 0", ["--workers", "0"])):
        folder = tmp / f"batch-{label.replace(' ', '')}"
        folder.mkdir()
        (folder / "m.toml").write_text(MANIFEST, encoding="utf-8")
        wall, proc = run(["batch", str(folder / "m.toml"), *extra], cwd=str(folder))
        out[label] = {"wall_s": wall, "cpu_s": wall.cpu_s,
                      "said": [ln for ln in proc.stdout.splitlines()
                               if "process" in ln or "worker" in ln][:2]}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip", default="", help="comma list of help,commands,demo,batch")
    ap.add_argument("--out", help="write the JSON report here too")
    args = ap.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    report: dict = {"python": sys.version.split()[0], "cpus": os.cpu_count(),
                    "load_before": os.getloadavg()}
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        if "help" not in skip:
            report["help"] = bench_help(args.repeat)
        if "commands" not in skip:
            report.update(bench_commands(args.repeat, tmp))
        if "demo" not in skip:
            report["demo"] = bench_demo(tmp)
        if "batch" not in skip:
            report["batch"] = bench_batch(tmp)
    report["load_after"] = os.getloadavg()
    emit(report, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
