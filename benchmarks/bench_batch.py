"""Batch throughput: N fits of the embedded test on 1 and on 2 local Dask workers.

Every fit is the default one (kelvin-piecewise, DE, normalised SSE) of the
embedded test's vehicle channel, with seeds 0..N-1, so the tasks are alike
but not identical. For each worker count, the batch runs from a fresh
catalog and the script reports:

- ``wall_s``: the whole ``run_batch`` call (cluster start, every task,
  catalog writes, shutdown), and ``tasks_per_s`` = N / ``wall_s``;
- ``steady_tasks_per_s``: N over the span from the first task's start to
  the last one's end on the workers (no cluster start or worker warm-up);
- ``fit_s_median``: the median time of one fit on a worker;
- the speed-up of 2 workers over 1, both ways.

    python benchmarks/bench_batch.py [--fits 200] [--workers 1,2] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

from crashlpm.batch.runner import run_batch


def manifest(folder: Path, n: int) -> Path:
    path = folder / "bench.toml"
    body = ['[defaults]\npath = "embedded:demo"\nchannel = 1\nmodel = "kelvin-piecewise"\n']
    body += [f'[[fit]]\nname = "fit-{i:04d}"\nseed = {i}\n' for i in range(n)]
    path.write_text("\n".join(body), encoding="utf-8")
    return path


def once(n: int, workers: int) -> dict:
    import sqlite3

    with tempfile.TemporaryDirectory() as tmp:
        path = manifest(Path(tmp), n)
        t0 = time.perf_counter()
        s = run_batch(path, workers=workers)
        wall = time.perf_counter() - t0
        if s.failures:
            raise SystemExit(f"{len(s.failures)} fits failed: {s.failures[:3]}")
        db = sqlite3.connect(Path(tmp) / "crashlpm.sqlite")
        rows = db.execute("SELECT started_at, finished_at, elapsed_s FROM fits").fetchall()
        db.close()
    start = min(datetime.fromisoformat(r[0]) for r in rows)
    end = max(datetime.fromisoformat(r[1]) for r in rows)
    span = (end - start).total_seconds()
    return {"workers": workers, "fits": n, "wall_s": wall, "tasks_per_s": n / wall,
            "steady_s": span, "steady_tasks_per_s": n / span,
            "fit_s_median": statistics.median(r[2] for r in rows),
            "fit_s_max": max(r[2] for r in rows)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fits", type=int, default=200)
    ap.add_argument("--workers", default="1,2", help="worker counts, comma-separated")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    counts = [int(w) for w in args.workers.split(",")]
    runs = [once(args.fits, w) for w in counts]
    out = {"benchmark": "batch", "runs": runs}
    base = next((r for r in runs if r["workers"] == 1), None)
    if base is not None:
        out["speedup"] = {str(r["workers"]): {
            "wall": base["wall_s"] / r["wall_s"],
            "steady": r["steady_tasks_per_s"] / base["steady_tasks_per_s"]}
            for r in runs if r["workers"] != 1}
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        print()
    else:
        for r in runs:
            print(f"{r['workers']} worker(s): {r['fits']} fits in {r['wall_s']:.1f} s "
                  f"({r['tasks_per_s']:.2f} tasks/s; steady {r['steady_tasks_per_s']:.2f} "
                  f"tasks/s; one fit {r['fit_s_median']:.3f} s median)")
        for w, sp in out.get("speedup", {}).items():
            print(f"speed-up of {w} workers over 1: {sp['wall']:.2f} (wall), "
                  f"{sp['steady']:.2f} (steady)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
