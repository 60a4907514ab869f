"""Validate ``crashlpm collide`` on pairs of reference vehicles, blind.

For every pair of :data:`PAIRS` (barrier references of different structure,
mass ratios 1:1 to 1:2.1) the tool writes each car's barrier test (56 km/h,
or 40 and 64 km/h with ``--tests 2``: CSV with the reference's sensor),
calibrates crashlpm's default fit on each car's own test(s), and predicts
the head-on at closing speeds of 60 to 130 km/h (:data:`SPEEDS`: both cars
moving, or a parked partner) with :func:`crashlpm.collide`. The truth is
the references' own head-on (:mod:`references.headon`, solve_ivp, apart
from crashlpm). It prints each car's delta-V, own crush and peak, and the
mutual crush against the truth, and whether the truth lies in the band,
with the targets: delta-V within 0.5 m/s, crushes within 3 cm, peak within
10 %.

Examples::

    python tools/validate_collision.py --markdown /tmp/collision.md
    python tools/validate_collision.py --tests 2 --pairs demo-like+demo-like

Fits are kept in ``--work`` (default a folder under the system's temporary
folder) and reused when their file is there.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import references
from harness import ModelSpec, TestFile, calibrate_on
from references.headon import HeadOn

#: the pairs: car a, car b (at least one with a viscous front: see references.headon)
PAIRS = (("demo-like", "demo-like"), ("compact-stiffening", "engine-early"),
         ("plateau-softening", "demo-like"), ("linear-kelvin", "rate-strong"),
         ("linear-kelvin", "suv-progressive"), ("engine-early", "engine-late"))
#: (car a, car b) speeds over the ground toward the other, km/h
SPEEDS = ((30.0, 30.0), (90.0, 0.0), (65.0, 65.0))
#: calibration speeds of each car's barrier test(s), by number of tests
TEST_SPEEDS = {1: (56.0,), 2: (40.0, 64.0)}
#: the targets
TARGET_DV_MPS, TARGET_CRUSH_M, TARGET_PEAK = 0.5, 0.03, 0.10


def _seed(name: str, speed: float) -> int:
    return zlib.crc32(f"collide/{name}/{speed:g}".encode()) % 100_000


def fit_car(name: str, tests: int, work: Path, *, forms: bool = False) -> dict:
    """crashlpm's default fit of one reference car on its own barrier test(s) (with
    ``forms``: its ensemble holds the other model forms too)."""
    out = work / f"fit_{name}_{tests}{'_forms' if forms else ''}.json"
    if out.exists():
        return json.loads(out.read_text())
    ref = references.get(name)
    files = []
    for v in TEST_SPEEDS[tests]:
        path = work / f"{name}_{v:g}kmh.csv"
        opts = ref.write_test(path, v, seed=_seed(name, v))
        files.append(TestFile(str(path), opts))
    fit = calibrate_on(files, ModelSpec.parse("front-structure" + (":forms=true" if forms
                                                                   else "")))
    out.write_text(json.dumps(fit))
    return fit


def _inside(band, value) -> bool | None:
    if not band or band[0] is None or band[1] is None:
        return None
    return band[0] - 1e-9 <= value <= band[1] + 1e-9


def compare_pair(a: str, b: str, fits: dict, speeds) -> list[dict]:
    """Each speed case of one pair: truth, prediction, errors, coverage."""
    import crashlpm

    head = HeadOn(references.get(a), references.get(b))
    rows = []
    for va, vb in speeds:
        truth = head.run(va, vb).truth
        t0 = time.perf_counter()
        col = crashlpm.collide(fits[a], fits[b], speed_kmh=va, speed2_kmh=vb)
        elapsed = time.perf_counter() - t0
        row = {"pair": f"{a}+{b}", "speed_a_kmh": va, "speed_b_kmh": vb,
               "closing_kmh": va + vb, "elapsed_s": elapsed, "cars": [],
               "warnings": list(col.warnings)}
        for i, car in enumerate(col.vehicles):
            tr = truth["cars"][i]
            m = car.metrics
            row["cars"].append({
                "model_dv": m["delta_v_mps"], "true_dv": tr["delta_v_mps"],
                "model_crush": m["max_crush_m"], "true_crush": tr["max_crush_m"],
                "model_peak": m["peak_accel_g"], "true_peak": tr["peak_accel_g"],
                "envelope": car.envelope,
                "in_dv": _inside(col.band.get(f"vehicles.{i}.delta_v_mps"), tr["delta_v_mps"]),
                "in_crush": _inside(col.band.get(f"vehicles.{i}.max_crush_m"),
                                    tr["max_crush_m"]),
                "in_peak": _inside(col.band.get(f"vehicles.{i}.peak_accel_g"),
                                   tr["peak_accel_g"]),
                "band_crush": col.band.get(f"vehicles.{i}.max_crush_m")})
        row.update(model_mutual=col.metrics["max_crush_m"], true_mutual=truth["max_crush_m"],
                   in_mutual=_inside(col.band.get("metrics.max_crush_m"),
                                     truth["max_crush_m"]),
                   band_mutual=col.band.get("metrics.max_crush_m"))
        rows.append(row)
    return rows


def _mark(ok) -> str:
    return "n/a" if ok is None else ("yes" if ok else "**no**")


def _flag(err: float, target: float) -> str:
    return f"{err:+.2f}" if abs(err) <= target else f"**{err:+.2f}**"


def detail_table(rows) -> str:
    head = ("| pair | speeds a/b (km/h) | car | dV err (m/s) | own crush err (cm) | "
            "peak err (%) | envelope | in band dV / crush / peak |\n"
            "|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        for i, c in enumerate(r["cars"]):
            pair = r["pair"] if i == 0 else ""
            spd = f"{r['speed_a_kmh']:g}/{r['speed_b_kmh']:g}" if i == 0 else ""
            lines.append(
                f"| {pair} | {spd} | {'ab'[i]} | {_flag(c['model_dv'] - c['true_dv'], TARGET_DV_MPS)} "
                f"| {_flag(100 * (c['model_crush'] - c['true_crush']), 100 * TARGET_CRUSH_M)} "
                f"| {_flag(100 * (c['model_peak'] / c['true_peak'] - 1), 100 * TARGET_PEAK)} "
                f"| {c['envelope']} | {_mark(c['in_dv'])} / {_mark(c['in_crush'])} / "
                f"{_mark(c['in_peak'])} |")
    return head + "\n".join(lines) + "\n"


def mutual_table(rows) -> str:
    head = ("| pair | speeds a/b (km/h) | mutual crush truth (m) | model (m) | err (cm) | "
            "band (m) | in band |\n|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        b = r["band_mutual"]
        band = "-" if not b or b[0] is None else f"{b[0]:.3f} to {b[1]:.3f}"
        lines.append(f"| {r['pair']} | {r['speed_a_kmh']:g}/{r['speed_b_kmh']:g} | "
                     f"{r['true_mutual']:.3f} | {r['model_mutual']:.3f} | "
                     f"{_flag(100 * (r['model_mutual'] - r['true_mutual']), 100 * TARGET_CRUSH_M)}"
                     f" | {band} | {_mark(r['in_mutual'])} |")
    return head + "\n".join(lines) + "\n"


def summary_table(rows) -> str:
    cars = [c for r in rows for c in r["cars"]]
    dv = [abs(c["model_dv"] - c["true_dv"]) for c in cars]
    cr = [abs(c["model_crush"] - c["true_crush"]) for c in cars]
    pk = [abs(c["model_peak"] / c["true_peak"] - 1) for c in cars]
    mu = [abs(r["model_mutual"] - r["true_mutual"]) for r in rows]

    def cover(key, items):
        got = [x[key] for x in items if x[key] is not None]
        return f"{sum(got)}/{len(got)}"

    def line(name, errs, target, unit, scale, key, items):
        within = sum(e <= target for e in errs)
        med = sorted(errs)[len(errs) // 2]
        return (f"| {name} | {scale * med:.2f} {unit} | {scale * max(errs):.2f} {unit} | "
                f"{within}/{len(errs)} within {scale * target:g} {unit} | "
                f"{cover(key, items)} |")

    return ("| quantity | median abs err | largest | target met | truth in band |\n"
            "|---|---|---|---|---|\n"
            + "\n".join([line("each car's delta-V", dv, TARGET_DV_MPS, "m/s", 1, "in_dv", cars),
                         line("each car's own crush", cr, TARGET_CRUSH_M, "cm", 100,
                              "in_crush", cars),
                         line("each car's peak", pk, TARGET_PEAK, "%", 100, "in_peak", cars),
                         line("mutual crush", mu, TARGET_CRUSH_M, "cm", 100, "in_mutual",
                              rows)])
            + "\n")


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tests", type=int, choices=(1, 2), default=1,
                   help="barrier tests per car: 1 (56 km/h) or 2 (40 and 64 km/h)")
    p.add_argument("--pairs", default=None,
                   help="comma list of A+B pairs (default: all of PAIRS)")
    p.add_argument("--work", default=None, help="folder for the tests and fits")
    p.add_argument("--forms", action="store_true",
                   help="fit each car's ensemble with the other model forms (rate laws, "
                   "unloading curves) too")
    p.add_argument("--markdown", default=None, help="write the tables here too")
    p.add_argument("--json", default=None, help="write every row as JSON here")
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    pairs = PAIRS if args.pairs is None else tuple(
        tuple(p.split("+")) for p in args.pairs.split(","))
    work = Path(args.work or Path(tempfile.gettempdir()) / "crashlpm-collide-validation")
    work.mkdir(parents=True, exist_ok=True)
    cars = sorted({c for p in pairs for c in p})
    t0 = time.perf_counter()
    fits = {c: fit_car(c, args.tests, work, forms=args.forms) for c in cars}
    t_fit = time.perf_counter() - t0
    rows = []
    for a, b in pairs:
        rows += compare_pair(a, b, fits, SPEEDS)
        print(f"{a}+{b} done", file=sys.stderr)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1, default=float))
    speeds = ", ".join(f"{a:g}/{b:g}" for a, b in SPEEDS)
    text = (f"One-mass default fits (front-structure{', with the other model forms' if args.forms else ''}) of each car on {args.tests} barrier "
            f"test(s) at {', '.join(f'{v:g}' for v in TEST_SPEEDS[args.tests])} km/h; "
            f"head-ons at {speeds} km/h (car a / car b); {len(pairs)} pairs; fits "
            f"{t_fit:.0f} s, collisions {sum(r['elapsed_s'] for r in rows):.1f} s in all.\n\n"
            + summary_table(rows) + "\n" + detail_table(rows) + "\n" + mutual_table(rows))
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    bad = [r for r in rows if not all(math.isfinite(c["model_dv"]) for c in r["cars"])]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
