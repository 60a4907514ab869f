"""Fit times with the ensemble: the default fit of one and of two tests.

Prints JSON: for each case the median, min and max wall and CPU time of a
whole ``crashlpm.calibrate`` call (read, condition, search, polish, final
run, ensemble) over seeds 0, 1, 2, after one warm-up run (numba cache),
the ensemble's size, the evaluations of the search and of the ensemble, the
cost and the metric errors against the test. Cases:

- ``demo (one test)``: the embedded demo, channel 1;
- ``v10146 ch93 (one test)``: NHTSA test 10146 channel 93, when
  ``../shared/data`` is present;
- ``demo + demo64 (two tests)``: the embedded demo at 56 and 64 km/h.

Run ``python benchmarks/bench_ensemble.py [--seeds 3] [--model NAME]
[--out FILE]`` (default model: crashlpm's default). The process is pinned
to one CPU (as ``bench_calibrate.py``); on a machine shared with other work
the CPU time (``time.process_time``) is the figure to compare, the wall
time grows with the load (``load_average``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "nhtsa"


def cases() -> dict:
    out = {"demo (one test)": {"test": "embedded:demo", "channel": 1}}
    v10146 = DATA / "v10146"
    if v10146.is_dir():
        out["v10146 ch93 (one test)"] = {"test": str(v10146.resolve()), "channel": 93}
    out["demo + demo64 (two tests)"] = {"test": ["embedded:demo", "embedded:demo64"],
                                        "channel": 1}
    return out


def _stats(vals: list[float]) -> dict:
    return {"median": statistics.median(vals), "min": min(vals), "max": max(vals)}


def one(case: dict, model, seed: int) -> dict:
    import crashlpm

    t0, c0 = time.perf_counter(), time.process_time()
    fit = crashlpm.calibrate(case["test"], model, channel=case["channel"], seed=seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    d = fit.data
    rule = d.get("ensemble_rule") or {}
    mm, mt = d["metrics_model"], d["metrics_test"]
    return {
        "seed": seed, "wall_s": wall, "cpu_s": cpu, "optimizer_s": d["elapsed_s"],
        "ensemble_s": rule.get("elapsed_s"), "ensemble_size": len(d.get("ensemble") or []),
        "nfev": d["nfev"], "ensemble_nfev": rule.get("nfev"), "cost": d["cost"],
        "stages": [{k: st.get(k) for k in ("method", "nfev", "iterations", "termination")}
                   for st in d.get("stages", [])],
        "dCm_cm": 100 * (mm["max_crush_m"] - mt["max_crush_m"]),
        "dtm_ms": 1e3 * (mm["time_of_max_crush_s"] - mt["time_of_max_crush_s"]),
        "iso18571": (d.get("iso18571") or {}).get("overall"),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--model", default=None, help="model name (default: crashlpm's)")
    ap.add_argument("--out", help="also write the JSON to this file")
    args = ap.parse_args(argv)
    import crashlpm
    from crashlpm.calibrate import DEFAULT_MODEL, DEFAULT_OPTIMIZER

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_calibrate import emit, pin

    cpu = pin()
    model = args.model or DEFAULT_MODEL
    t0 = time.perf_counter()
    crashlpm.calibrate("embedded:demo", model, channel=1,
                       settings={"max_generations": 3})  # warm the numba cache
    out = {"load_average": list(os.getloadavg()), "model": model, "pinned_cpu": cpu,
           "optimizer": DEFAULT_OPTIMIZER,
           "warm_s": time.perf_counter() - t0, "cases": {}}
    for name, case in cases().items():
        rows = [one(case, model, seed) for seed in range(args.seeds)]
        out["cases"][name] = {
            "wall_s_median": statistics.median(r["wall_s"] for r in rows),
            "cpu_s_median": statistics.median(r["cpu_s"] for r in rows),
            "wall_s": [r["wall_s"] for r in rows], "cpu_s": [r["cpu_s"] for r in rows],
            "cpu": _stats([r["cpu_s"] for r in rows]),
            "optimizer_s": [r["optimizer_s"] for r in rows],
            "ensemble_s": [r["ensemble_s"] for r in rows],
            "ensemble_size": [r["ensemble_size"] for r in rows], "rows": rows}
        print(f"{name}: cpu " + ", ".join(f"{r['cpu_s']:.2f}" for r in rows)
              + " s; wall " + ", ".join(f"{r['wall_s']:.2f}" for r in rows) + " s",
              file=sys.stderr, flush=True)
    out["load_average_end"] = list(os.getloadavg())
    emit(out, args.out, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
