"""CPU time of crashlpm's default fits against their time budgets (prints JSON).

    python benchmarks/bench_fit_time.py [--seeds 3] [--case NAME ...]
                                           [--profile NAME] [--out FILE]

Cases (the default search, ``de+lsq``, with the ensemble, as ``crashlpm fit``
runs it); the budget is for the median CPU time over the seeds:

========================= ================================================ ========
case                      what                                             budget
========================= ================================================ ========
``demo``                  ``embedded:demo`` channel 1, front-structure     2 s
``v10146``                NHTSA 10146 channel 93, front-structure          2 s
``demo+demo64``           the embedded demo at 56 and 64 km/h, one model   3 s
``v07292 two-vehicle``    NHTSA 7292, channels 145 + 271, two-vehicle      5 s
``v10146 body-engine``    NHTSA 10146, channels 93 + 95, body-engine       a few s
========================= ================================================ ========

The NHTSA cases run when ``../shared/data`` is present (never copied). The
process is pinned to one CPU with one BLAS thread, and every case is run
once first (seed 0, not counted) so that the numba cache is warm and the
libraries imported. CPU time is ``time.process_time`` of the whole
``crashlpm.calibrate`` call (read, condition, search, polish, final runs,
metrics, ISO/TS 18571 rating, ensemble); on a machine shared with other work
it is the figure to compare, the wall time grows with the load.

Per run: ``cpu_s``, ``wall_s``, the split of the wall time (``search_s``: the
global stage, ``polish_s``, ``ensemble_s``, ``rest_s``: reading,
conditioning, final runs, metrics and rating), the evaluations, the cost,
the test's and the model's Cm, tm and rebound, the ISO/TS 18571 overall
rating, and for two vehicles the mutual crush. ``--profile NAME`` adds
cProfile's 25 functions of most cumulative time of one more run (seed 0).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import cProfile  # noqa: E402
import io  # noqa: E402
import pstats  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "nhtsa"


def cases() -> dict[str, dict]:
    """The cases present on this machine, with their CPU budgets (s)."""
    out = {"demo": {"test": "embedded:demo", "model": "front-structure",
                    "kw": {"channel": 1}, "budget_s": 2.0}}
    v10146, v07292 = DATA / "v10146", DATA / "v07292"
    if v10146.is_dir():
        out["v10146"] = {"test": str(v10146.resolve()), "model": "front-structure",
                         "kw": {"channel": 93}, "budget_s": 2.0}
    out["demo+demo64"] = {"test": ["embedded:demo", "embedded:demo64"],
                          "model": "front-structure", "kw": {"channel": 1}, "budget_s": 3.0}
    if v07292.is_dir():
        out["v07292 two-vehicle"] = {"test": str(v07292.resolve()), "model": "two-vehicle",
                                     "kw": {"channel": 145, "channel2": 271},
                                     "budget_s": 5.0}
    if v10146.is_dir():
        out["v10146 body-engine"] = {"test": str(v10146.resolve()), "model": "body-engine",
                                     "kw": {"channel": 93, "channel2": 95}, "budget_s": 5.0}
    return out


def _fit(case: dict, seed: int):
    import crashlpm

    return crashlpm.calibrate(case["test"], case["model"], seed=seed, **case["kw"])


def one(case: dict, seed: int) -> dict:
    """One timed default fit: its times and figures."""
    t0, c0 = time.perf_counter(), time.process_time()
    fit = _fit(case, seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    d = fit.data
    rule = d.get("ensemble_rule") or {}
    stages = d.get("stages") or []
    search = sum(st["seconds"] for st in stages[:1])
    polish = sum(st["seconds"] for st in stages[1:])
    ens = float(rule.get("elapsed_s") or 0.0)
    mm, mt = d["metrics_model"] or {}, d["metrics_test"]
    keys = ("max_crush_m", "time_of_max_crush_s", "rebound_velocity_mps")
    out = {
        "seed": seed, "cpu_s": round(cpu, 3), "wall_s": round(wall, 3),
        "search_s": round(search, 3), "polish_s": round(polish, 3),
        "ensemble_s": round(ens, 3), "rest_s": round(wall - search - polish - ens, 3),
        "nfev": d["nfev"], "ensemble_nfev": rule.get("nfev"),
        "ensemble_size": len(d.get("ensemble") or []), "cost": d["cost"],
        "test": {k: mt.get(k) for k in keys}, "model": {k: mm.get(k) for k in keys},
        "iso18571": (d.get("iso18571") or {}).get("overall"),
        "stages": [{k: st.get(k) for k in ("method", "nfev", "iterations", "seconds",
                                           "termination")} for st in stages],
    }
    if len(d.get("tests") or []) > 1:
        out["tests"] = [{"cost": t["cost"], "cm_test": t["metrics_test"].get("max_crush_m"),
                         "cm_model": (t["metrics_model"] or {}).get("max_crush_m")}
                        for t in d["tests"]]
    return out


def profile(case: dict, top: int = 25) -> str:
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    _fit(case, 0)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(top)
    return buf.getvalue()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0 .. N-1 (3)")
    ap.add_argument("--case", action="append", help="run only these cases (repeatable)")
    ap.add_argument("--profile", help="cProfile one more run of this case")
    ap.add_argument("--out", help="also write the JSON to this file")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_calibrate import emit, pin

    cpu = pin()
    t_import, c_import = time.perf_counter(), time.process_time()
    from crashlpm.calibrate import session  # noqa: F401
    import_s = {"wall_s": time.perf_counter() - t_import,
                "cpu_s": time.process_time() - c_import}
    todo = cases()
    if args.case:
        unknown = [c for c in args.case if c not in todo]
        if unknown:
            ap.error(f"unknown or absent case(s) {unknown}; present: {list(todo)}")
        todo = {k: v for k, v in todo.items() if k in args.case}
    report: dict = {"load_average": list(os.getloadavg()), "pinned_cpu": cpu,
                    "import": import_s, "cases": {}}
    for name, case in todo.items():
        c0 = time.process_time()
        _fit(case, 0)  # warm: numba cache, imports, embedded tests
        warm_s = time.process_time() - c0
        rows = [one(case, s) for s in range(max(1, args.seeds))]
        cpus = [r["cpu_s"] for r in rows]
        med = statistics.median(cpus)
        report["cases"][name] = {"cpu_s_median": med, "cpu_s": cpus,
                                 "budget_s": case["budget_s"], "met": med <= case["budget_s"],
                                 "warm_cpu_s": round(warm_s, 3), "rows": rows}
        print(f"{name}: cpu median {med:.2f} s ({', '.join(f'{c:.2f}' for c in cpus)}), "
              f"budget {case['budget_s']:g} s; costs "
              + ", ".join(f"{r['cost']:.5g}" for r in rows), file=sys.stderr, flush=True)
    if args.profile:
        report["profile"] = {"case": args.profile, "text": profile(cases()[args.profile])}
    report["load_average_end"] = list(os.getloadavg())
    emit(report, args.out, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
