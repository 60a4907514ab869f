"""Validate crashlpm's speed predictions on a family of reference vehicles.

For every reference of ``tools/references`` (a "choose" subset, on which
defaults may be chosen, and a "hold-out" subset kept aside), every model
and every configuration (one test at 56 km/h; two at 48 and 64; three at
40, 56 and 72), the harness writes the reference's measured tests (CSV,
noise, offset, pre-trigger, sensor mode), calibrates the model on them,
predicts 40, 48, 56, 64 and 72 km/h and compares Cm, tm and the ASI with
the reference's truth, and whether the truth lies in the prediction band
where the fit gives one ("n/a" otherwise). Configurations this crashlpm
cannot run (several tests) are skipped with a note.

Examples::

    python tools/validate_prediction.py --configs 1@56 --seeds 0,1 --jobs 1 \\
        --markdown /tmp/validation-tables.md
    python tools/validate_prediction.py --models kelvin-linear \\
        "kelvin-piecewise:unloading=plastic" --refs linear-kelvin,demo-like

A run's noise realization and optimizer seed are both the ``--seeds`` value.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import zlib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import references
from harness import CONFIGS, SPEEDS_KMH, evaluate
from v2v_study import CAL_CLOSING_KMH, run_v2v, v2v_table

DEFAULT_MODELS = ("kelvin-piecewise", "kelvin-piecewise:unloading=plastic", "kelvin-linear",
                  "kelvin-cubic")
TRUTH_KEYS = ("max_crush_m", "time_of_max_crush_s", "asi", "rebound_velocity_mps",
              "permanent_crush_m")


def noise_seed(ref: str, speed_kmh: float, seed: int) -> int:
    return zlib.crc32(f"{ref}/{speed_kmh:g}".encode()) % 100_000 * 100 + seed


def prepare(refs, seeds, speeds_needed, work: Path, *, clean: bool = False
            ) -> tuple[dict, dict]:
    """Truth of every reference at every speed, and its test files per (speed, seed).

    With ``clean`` the files hold the noise-free body pulse (no sensor).
    """
    truths, files = {}, {}
    for name in refs:
        ref = references.get(name)
        truths[name] = {}
        for v in SPEEDS_KMH:
            run = ref.run(v)
            truths[name][v] = {k: run.truth[k] for k in TRUTH_KEYS}
            if v not in speeds_needed:
                continue
            for s in seeds:
                path = work / f"{name}_{v:g}kmh_s{s}.csv"
                opts = ref.write_test(path, v, seed=noise_seed(name, v, s), run=run, clean=clean)
                files[(name, v, s)] = {"path": str(path), "options": opts}
    return truths, files


def _f(x, scale: float, fmt: str) -> str:
    return "–" if x is None or not math.isfinite(x) else format(scale * x, fmt)


def _err(res, speed, key):
    for r in res["rows"]:
        if r["speed_kmh"] == speed:
            return r[key]["error"]
    return None


def _band(res) -> str:
    if not res.get("has_band"):
        return "n/a"
    marks = [r["max_crush_m"]["inside"] for r in res["rows"]]
    known = [m for m in marks if m is not None]
    return f"{sum(known)}/{len(known)}" if known else "n/a"


def detail_table(results, config: str) -> str:
    cal = CONFIGS[config]
    head = ["reference", "set", "seed", "cost"]
    head += [f"Cm {v:g}{'*' if v in cal else ''}" for v in SPEEDS_KMH]
    head += ["tm 40", "tm 72", "ASI 40", "ASI 72", "rebound 56", "rebound 72", "Cm in band"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * 4 + "---:|" * (len(head) - 4)]
    for res in results:
        subset = "choose" if res["ref"] in references.CHOOSE else "hold-out"
        if res["status"] != "ok":
            out.append(f"| {res['ref']} | {subset} | {res['seed']} | {res['status']}: "
                       f"{res['note']} |" + " |" * (len(head) - 4))
            continue
        cells = [res["ref"], subset, str(res["seed"]), _f(res["cost"], 1, ".3g")]
        cells += [_f(_err(res, v, "max_crush_m"), 100, "+.1f") for v in SPEEDS_KMH]
        cells += [_f(_err(res, v, "time_of_max_crush_s"), 1e3, "+.1f") for v in (40.0, 72.0)]
        cells += [_f(_err(res, v, "asi"), 1, "+.2f") for v in (40.0, 72.0)]
        cells += [_f(_err(res, v, "rebound_velocity_mps"), 1, "+.2f") for v in (56.0, 72.0)]
        cells.append(_band(res))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def _stats(results, subset, key, scale, speeds):
    errs = [_err(r, v, key) for r in results if r["status"] == "ok" and r["ref"] in subset
            for v in speeds]
    errs = [e for e in errs if e is not None and math.isfinite(e)]
    if not errs:
        return "–", "–"
    rms = math.sqrt(sum(e * e for e in errs) / len(errs))
    return f"{scale * max(abs(e) for e in errs):.1f}", f"{scale * rms:.1f}"


def summary_table(by_model: dict, config: str) -> str:
    """Errors at the speeds not calibrated on, per model and subset."""
    speeds = [v for v in SPEEDS_KMH if v not in CONFIGS[config]]
    head = ("| model | subset | max abs Cm err (cm) | rms Cm err (cm) | max abs tm err (ms) "
            "| max abs ASI err | max abs rebound err (m/s) | Cm in band | runs |")
    out = [head, "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for model, results in by_model.items():
        for name, subset in (("choose", references.CHOOSE), ("hold-out", references.HOLDOUT)):
            mine = [r for r in results if r["ref"] in subset]
            ok = [r for r in mine if r["status"] == "ok"]
            if not mine:
                continue
            if not ok:
                out.append(f"| {model} | {name} | – | – | – | – | – | n/a | 0 of {len(mine)} "
                           f"({mine[0]['status']}) |")
                continue
            cm_max, cm_rms = _stats(ok, subset, "max_crush_m", 100, speeds)
            tm_max, _ = _stats(ok, subset, "time_of_max_crush_s", 1e3, speeds)
            errs = [abs(_err(r, v, "asi")) for r in ok for v in speeds
                    if _err(r, v, "asi") is not None and math.isfinite(_err(r, v, "asi"))]
            asi = f"{max(errs):.2f}" if errs else "–"
            reb, _ = _stats(ok, subset, "rebound_velocity_mps", 1, speeds)
            bands = [_band(r) for r in ok]
            band = "n/a" if all(b == "n/a" for b in bands) else _sum_bands(bands)
            out.append(f"| {model} | {name} | {cm_max} | {cm_rms} | {tm_max} | {asi} | {reb} "
                       f"| {band} "
                       f"| {len(ok)} of {len(mine)} |")
    return "\n".join(out)


def _sum_bands(bands) -> str:
    num = den = 0
    for b in bands:
        if b != "n/a":
            a, c = b.split("/")
            num, den = num + int(a), den + int(c)
    return f"{num}/{den}"


def truth_table(truths) -> str:
    out = ["| reference | set | v (km/h) | Cm (m) | tm (ms) | ASI | rebound (m/s) "
           "| permanent crush (m) |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    for name, rows in truths.items():
        subset = "choose" if name in references.CHOOSE else "hold-out"
        for v, t in rows.items():
            out.append(f"| {name} | {subset} | {v:g} | {t['max_crush_m']:.3f} "
                       f"| {1e3 * t['time_of_max_crush_s']:.1f} | {t['asi']:.2f} "
                       f"| {t['rebound_velocity_mps']:+.2f} | {t['permanent_crush_m']:.3f} |")
    return "\n".join(out)


def _key(res: dict) -> tuple:
    return (res["ref"], res["model"], res["config"], res["seed"])


def _read_jsonl(path) -> dict:
    """Results already in ``path`` (``--jsonl``), by (ref, model, config, seed)."""
    if not path or not Path(path).exists():
        return {}
    rows = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
    return {_key(r): r for r in rows}


def _progress(i: int, n: int, res: dict) -> dict:
    print(f"[{i + 1}/{n}] {res['config']} {res['model']} {res['ref']} seed {res['seed']}: "
          f"{res['status']}", file=sys.stderr, flush=True)
    return res


def _list(text: str) -> list[str]:
    return [x.strip() for x in text.split(",") if x.strip()]


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--models", nargs="+", default=list(DEFAULT_MODELS),
                   help="model specs NAME[:KEY=VALUE,...] (default: the four current ones)")
    p.add_argument("--configs", type=_list, default=list(CONFIGS),
                   help=f"comma list of {', '.join(CONFIGS)} (default all)")
    p.add_argument("--refs", type=_list, default=list(references.names()),
                   help="comma list of references, or 'choose' / 'hold-out'")
    p.add_argument("--seeds", type=lambda s: [int(x) for x in _list(s)], default=[0])
    p.add_argument("--jobs", type=int, default=1, help="worker processes (at most 2)")
    p.add_argument("--settings", default=None,
                   help="optimizer settings as JSON, e.g. '{\"maxiter\": 40}'")
    p.add_argument("--v2v", nargs="*", default=None, metavar="MODEL",
                   help="also the vehicle-to-vehicle study (default model two-vehicle)")
    p.add_argument("--clean", action="store_true",
                   help="noise-free test files (no sensor mode, noise or offset)")
    p.add_argument("--backend", choices=("api", "cli"), default="api")
    p.add_argument("--markdown", default=None, help="write the tables to this file")
    p.add_argument("--json", default=None, help="write every result to this file")
    p.add_argument("--jsonl", default=None,
                   help="append every result to this file as it finishes (one JSON a line); "
                   "runs already in it are read back, not rerun")
    p.add_argument("--work", default=None, help="directory for the test files (default: temp)")
    p.add_argument("--keep-fits", action="store_true",
                   help="keep each fit in its result (without its pulse), so that "
                   "validation_summary.py --rules can recompute its bands without fitting again")
    p.add_argument("--kappas", type=lambda s: [float(x) for x in _list(s)], default=None,
                   help="comma list of form coefficients of the band's allowance to scan "
                   "on every fit (results' kappa_scan; validation_summary.py tabulates it)")
    args = p.parse_args(argv)
    refs = []
    for r in args.refs:
        refs += {"choose": references.CHOOSE, "hold-out": references.HOLDOUT}.get(r, [r])
    for r in refs:
        try:
            references.get(r)
        except KeyError as exc:
            p.error(str(exc.args[0]))
    unknown = [c for c in args.configs if c not in CONFIGS]
    if unknown:
        p.error(f"unknown configuration(s) {unknown}; known: {', '.join(CONFIGS)}")
    args.refs = refs
    args.jobs = max(1, min(2, args.jobs))
    args.settings = json.loads(args.settings) if args.settings else None
    return args


def run(args) -> tuple[str, list[dict]]:
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(args.work) if args.work else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        needed = {v for c in args.configs for v in CONFIGS[c]}
        truths, files = prepare(args.refs, args.seeds, needed, work, clean=args.clean)
        tasks = [{"ref": r, "model": m, "config": c, "seed": s, "settings": args.settings,
                  "backend": args.backend, "truths": truths[r], "kappas": args.kappas,
                  "keep_fit": args.keep_fits,
                  "tests": [files[(r, v, s)] for v in CONFIGS[c]]}
                 for c in args.configs for m in args.models for r in args.refs
                 for s in args.seeds]
        done = _read_jsonl(args.jsonl)
        if args.jsonl:
            kept = [t for t in tasks if _key(t) in done]
            tasks = [t for t in tasks if _key(t) not in done]
        if args.jsonl and args.jobs == 1:
            results = [done[_key(t)] for t in kept]
            for i, t in enumerate(tasks):
                res = _progress(i, len(tasks), evaluate(t))
                with open(args.jsonl, "a", encoding="utf-8") as fh:
                    fh.write(json.dumps(res) + "\n")
                results.append(res)
        elif args.jobs == 1:
            results = [_progress(i, len(tasks), evaluate(t)) for i, t in enumerate(tasks)]
        else:
            with ProcessPoolExecutor(max_workers=args.jobs) as pool:
                results = [_progress(i, len(tasks), r)
                           for i, r in enumerate(pool.map(evaluate, tasks))]
            if args.jsonl:
                with open(args.jsonl, "a", encoding="utf-8") as fh:
                    fh.writelines(json.dumps(r) + "\n" for r in results)
                results = [done[_key(t)] for t in kept] + results
        v2v = [run_v2v(m, seed=s, settings=args.settings, work=work, backend=args.backend)
               for m in (args.v2v or ["two-vehicle"]) for s in args.seeds] \
            if args.v2v is not None else []
    parts = ["## Reference truth (noise-free)\n", truth_table(truths)]
    for c in args.configs:
        mine = [r for r in results if r["config"] == c]
        by_model = {m: [r for r in mine if r["model"] == m] for m in args.models}
        notes = sorted({r["note"] for r in mine if r["status"] == "skipped"})
        parts.append(f"\n## Configuration {c}: calibrated on {', '.join(f'{v:g}' for v in CONFIGS[c])}"
                     " km/h\n")
        if notes:
            parts.append("Skipped: " + "; ".join(notes) + ".\n")
        parts.append("Errors at the speeds not calibrated on (prediction minus truth):\n")
        parts.append(summary_table(by_model, c))
        for m, res in by_model.items():
            if any(r["status"] == "ok" for r in res):
                parts.append(f"\n### {m}, {c}\n\nCm error (cm; * calibrated), tm error (ms), "
                             "ASI error:\n")
                parts.append(detail_table(res, c))
    for res in v2v:
        parts.append(f"\n## Vehicle to vehicle: {res['model']}, seed {res['seed']}, calibrated "
                     f"at {CAL_CLOSING_KMH:g} km/h closing, equal masses\n")
        parts.append(v2v_table(res))
    parts.append(f"\n(runtime {time.perf_counter() - start:.0f} s, {len(results)} runs)")
    return "\n".join(parts) + "\n", results + v2v


def main(argv=None) -> int:
    args = parse_args(argv)
    text, results = run(args)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text, encoding="utf-8")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
