"""Time of a collision of two front-structure fits with its band.

A collision runs every pair of the two fits' members (the best sets
included) in one batched kernel call, then takes each pair's metrics. This
benchmark times a whole ``crashlpm.collide`` call, warm (after one call
that compiles the kernel or loads it from the numba cache), over
``--repeat`` calls, for two cases:

- ``demo x demo``: crashlpm's default fit of the embedded demo against
  itself, 50 and 30 km/h, the second car at 2000 kg (the fit's ensemble
  gives the number of member pairs);
- ``demo x demo, no band``: the best sets alone.

With ``--fit FILE`` the given fit is used instead of fitting the demo
(which takes half a minute). Prints JSON: wall and CPU time (median, min,
max), the member pairs, and the split between the kernel and the rest. The
process is pinned to one CPU where it can be; on a shared machine the CPU
time is the figure to compare.

Run ``python benchmarks/bench_collide.py [--repeat 5] [--fit FIT.json] [--out FILE]``.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_calibrate import emit  # noqa: E402


def _stats(vals) -> dict:
    return {"median": statistics.median(vals), "min": min(vals), "max": max(vals)}


def _time(call, repeat: int) -> dict:
    call()   # warm: the kernel compiled or loaded from the cache
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        call()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {"wall_s": _stats(wall), "cpu_s": _stats(cpu)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--fit", default=None, help="a fit file (default: fit the embedded demo)")
    p.add_argument("--out", default=None, help="write the JSON report here too")
    args = p.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    import crashlpm
    import crashlpm.models.collision as mc

    fit = (crashlpm.load_fit(args.fit) if args.fit else
           crashlpm.calibrate("embedded:demo", channel=1))
    kw = {"speed_kmh": 50.0, "speed2_kmh": 30.0, "mass2_kg": 2000.0}
    kernel = []
    run = mc.run_collision

    def timed(*a, **k):
        t0 = time.perf_counter()
        out = run(*a, **k)
        kernel.append(time.perf_counter() - t0)
        return out

    mc.run_collision = timed
    import crashlpm.collide.run as cr
    cr.run_collision = timed
    report = {"cases": {}}
    for name, band in (("demo x demo", True), ("demo x demo, no band", False)):
        kernel.clear()
        col = crashlpm.collide(fit, fit, band=band, **kw)
        kernel.clear()
        res = _time(lambda b=band: crashlpm.collide(fit, fit, band=b, **kw), args.repeat)
        res["member_pairs"] = col.members[0] * col.members[1]
        res["kernel_s_median"] = statistics.median(kernel)
        res["samples"] = int(col.t.size)
        report["cases"][name] = res
    report["load_average"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    emit(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
