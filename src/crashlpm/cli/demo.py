"""``crashlpm demo [--out DIR]``: the whole pipeline on the embedded test.

Reads the synthetic crash test that ships with crashlpm (a 1500 kg car into
a rigid wall at 56 km/h, made by a reference model richer than the fitted
one), computes its pulse metrics, calibrates crashlpm's default model
(``front-structure`` with the fit defaults ``crashlpm fit`` gives it) to
its vehicle channel, predicts 40 to 72 km/h and writes ``fit.json``,
``metrics.json``, ``prediction.csv`` and ``report.html`` into ``DIR``. It
then calibrates the same model to two tests of the car (56 and 64 km/h,
``embedded:demo64``; ``fit2.json``, ``prediction2.csv``; from two tests the
fit defaults add a viscous term to the rate law) and shows
for both fits the prediction, its band (the fit's ensemble widened by the
model-form allowance) and the
generating model's own value, so that a new user sees how far a
prediction can be trusted.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..metricspec import METRICS, SWEEP_KEYS
from .help_text import ExamplesFormatter, examples

DEMO_SPEEDS_KMH = (40.0, 48.0, 56.0, 64.0, 72.0)


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run the pipeline on the embedded test and write a report",
                       description="Fit, predict and report on crashlpm's embedded "
                       "synthetic crash test.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm demo --out crashlpm-demo"))
    p.add_argument("--out", default="crashlpm-demo", metavar="DIR",
                   help="output folder (default: ./crashlpm-demo)")
    p.add_argument("--seed", type=int, default=0, help="calibration seed (default 0)")
    p.add_argument("--json", action="store_true", help="print a summary as JSON")
    return p


def run(args: argparse.Namespace) -> int:
    from ..analysis import analyze_channel
    from ..calibrate import front
    from ..calibrate.defaults import DEFAULT_MODEL
    from ..calibrate.result import calibration_tests, calibration_text
    from ..errors import InputError
    from ..io import DEMO_PATH, open_test, write_json_atomic, write_text_atomic
    from ..io.embedded import DEMO64_PATH, demo_truth
    from ..predict import csv_text, predict
    from ..report.fit_report import build_fit_report
    from .common import format_table, print_json

    start = time.perf_counter()
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    test = open_test(DEMO_PATH)
    channels = [analyze_channel(test, c.number) for c in test.channels]
    # the default model by name: the fit defaults of one and of two tests, as `crashlpm
    # fit` gives them; one other seed beside the profile keeps the demo quick
    fit = front.calibrate(DEMO_PATH, DEFAULT_MODEL, channel=1, seed=args.seed,
                            ensemble={"seeds": 1})
    fit_dict = fit.to_dict()
    pred = predict(fit_dict, speeds_kmh=list(DEMO_SPEEDS_KMH))
    fit2 = front.calibrate([DEMO_PATH, DEMO64_PATH], DEFAULT_MODEL, channel=1,
                             seed=args.seed, ensemble={"seeds": 1})
    pred2 = predict(fit2, speeds_kmh=list(DEMO_SPEEDS_KMH))
    truth = {r["speed_kmh"]: r for r in demo_truth()["rows"]}
    report = build_fit_report(fit_dict, speeds_kmh=DEMO_SPEEDS_KMH, source=str(out / "fit.json"))
    try:
        write_json_atomic(out / "metrics.json",
                          {"test": test.to_dict(), "channels": [r.to_dict() for r in channels]})
        write_json_atomic(out / "fit.json", fit_dict)
        write_text_atomic(out / "prediction.csv", csv_text(pred))
        write_json_atomic(out / "fit2.json", fit2.to_dict())
        write_text_atomic(out / "prediction2.csv", csv_text(pred2))
        path = write_text_atomic(out / "report.html", report.html)
    finally:
        report.close()
    elapsed = time.perf_counter() - start
    if args.json:
        print_json({"report": str(path), "fit": str(out / "fit.json"),
                    "prediction": pred.to_dict(), "fit2": str(out / "fit2.json"),
                    "prediction2": pred2.to_dict(),
                    "truth": [truth[v] for v in DEMO_SPEEDS_KMH if v in truth],
                    "elapsed_s": elapsed})
        return 0
    mt, mm = fit.metrics_test, fit.metrics_model
    print(test.title)
    print(f"fit: {fit.model} ({_options_text(fit.model_options)}), {fit.optimizer}, "
          f"cost {fit.cost:.4g}, {fit.nfev} evaluations in {fit.elapsed_s:.2f} s")
    print(f"     two tests, calibrated at {calibration_text(calibration_tests(fit2.data))}: "
          f"{fit2.model} ({_options_text(fit2.model_options)}), cost {fit2.cost:.4g}")
    print(f"     Cm test {mt['max_crush_m']:.4f} m, model {mm.get('max_crush_m', float('nan')):.4f} m; "
          f"rebound test {mt['rebound_velocity_mps']:.2f} m/s, model "
          f"{mm.get('rebound_velocity_mps', float('nan')):.2f} m/s")
    keys = list(SWEEP_KEYS)
    rows = [[r["speed_kmh"]] + [r.get(k) for k in keys] for r in pred.to_dict()["rows"]]
    print(format_table(["speed (km/h)"] + [METRICS[k].heading for k in keys], rows))
    for w in pred.to_dict().get("warnings", []):
        print(f"warning: {w}")
    print()
    print("How sure is it? Cm (m): the prediction [its band: the fit's ensemble widened by the "
          "model-form allowance] and the "
          "generating model's own value")
    rows = []
    for r1, r2 in zip(pred.rows, pred2.rows):
        t = truth.get(r1.speed_kmh, {}).get("max_crush_m")
        rows.append([r1.speed_kmh, _with_band(r1), _with_band(r2), t])
    print(format_table(["speed (km/h)", "one test (56 km/h)", "two tests (56, 64 km/h)",
                        "truth"], rows, align="rrrr"))
    for w in pred2.warnings:
        if "band of Cm" in w:
            print(f"two tests, warning: {w}")
    print(f"report written to {path} ({elapsed:.1f} s)")
    return 0


def _options_text(options) -> str:
    return ", ".join(f"{k} {v}" for k, v in options.items() if k != "contact")


def _with_band(row) -> str:
    c = row.metrics.get("max_crush_m")
    lo, hi = (row.band or {}).get("max_crush_m", (None, None))
    if c is None or lo is None:
        return "" if c is None else f"{c:.4f}"
    return f"{c:.4f} [{lo:.4f}, {hi:.4f}]"
