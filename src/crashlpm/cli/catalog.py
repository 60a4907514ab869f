"""``crashlpm catalog CATALOG``: list and export what batches recorded.

Tables: ``fits`` (default), ``predictions``, ``points`` (the studies'
points) and ``runs``. ``--json`` prints the rows (a fit's ``result`` is its
fit file); ``--csv OUT.csv`` writes them flat (fits: parameters and both
metric sets as columns; predictions: one line per predicted speed and
mass); ``--surface STUDY --out FILE`` draws a study's response surface;
``--fit NAME --out FIT.json`` writes a fit's file, for ``predict``, ``report``
and ``simulate``.
"""

from __future__ import annotations

import argparse
import csv
import io
import json

from ..metricspec import MK
from .common import check_output, format_table, print_json
from .help_text import ExamplesFormatter, examples

__all__ = ["add_parser", "run", "flat_rows"]

TABLES = {"fits": "fits", "predictions": "predictions", "points": "study_points", "runs": "runs"}


def add_parser(sub) -> argparse.ArgumentParser:
    from ..batch.catalog import STATUSES

    p = sub.add_parser(
        "catalog", help="list and export the results of batches",
        description="List the rows of a batch catalog, export them as CSV or JSON, or draw "
        "a parameter study's response surface.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm catalog crashlpm.sqlite --csv fits.csv",
        "crashlpm catalog crashlpm.sqlite --fit fit-000 --out fit-000.json"))
    p.add_argument("catalog", metavar="CATALOG", help="SQLite catalog of 'crashlpm batch'")
    p.add_argument("--table", choices=tuple(TABLES), default="fits",
                   help="fits (default), predictions, points (of studies) or runs")
    p.add_argument("--status", choices=STATUSES, help="only rows with this status")
    p.add_argument("--name", metavar="GLOB", help="only names matching GLOB (points: study)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.add_argument("--csv", metavar="OUT.csv", help="write the rows as CSV")
    p.add_argument("--surface", metavar="STUDY", help="draw the response surface of STUDY")
    p.add_argument("--metric", default=None, metavar="KEY",
                   help="metric of the surface (default max_crush_m)")
    p.add_argument("--fit", dest="fit_name", metavar="NAME",
                   help="write the fit file of fit NAME to --out")
    p.add_argument("--out", metavar="FILE", help="image of --surface (.png, .svg or .pdf), "
                   "or the fit file of --fit")
    return p


def _parsed(row: dict) -> dict:
    """A row for JSON: ``result_json``/``config_json`` parsed into ``result``/``config``."""
    out = dict(row)
    for key, new in (("result_json", "result"), ("config_json", "config")):
        if key in out:
            text = out.pop(key)
            out[new] = None if text is None else json.loads(text)
    if isinstance(out.get("warnings"), str):
        out["warnings"] = json.loads(out["warnings"])
    return out


def flat_rows(table: str, rows: list[dict]) -> tuple[list[str], list[dict]]:
    """CSV columns and rows of a catalog table (results flattened)."""
    out: list[dict] = []
    if table == "fits":
        for r in rows:
            res = json.loads(r["result_json"]) if r.get("result_json") else {}
            d = {k: r.get(k) for k in ("name", "status", "model", "path", "cost", "attempts",
                                       "elapsed_s", "worker", "finished_at", "error")}
            for key in ("mass_kg", "speed_kmh", "optimizer", "seed", "nfev", "objective"):
                v = res.get(key)
                d[key] = v.get("name") if isinstance(v, dict) else v
            for k, v in (res.get("parameters") or {}).items():
                d[f"param.{k}"] = v
            for which in ("metrics_test", "metrics_model"):
                for k, v in (res.get(which) or {}).items():
                    if isinstance(v, (int, float)) or v is None:
                        d[f"{which.split('_')[1]}.{k}"] = v
            out.append(d)
    elif table == "predictions":
        from ..metricspec import METRIC_KEYS

        for r in rows:
            res = json.loads(r["result_json"]) if r.get("result_json") else {}
            for row in res.get("rows") or [{}]:
                d = {k: r.get(k) for k in ("name", "kind", "fit", "status", "error")}
                for k in ("speed_kmh", "mass_kg", "mass2_kg", "speed2_kmh", *METRIC_KEYS,
                          MK.restitution, MK.asi_class, "model_crush_m"):
                    if k in row:
                        d[k] = row[k]
                if row:
                    d["warnings"] = len(row.get("warnings", []))
                out.append(d)
    else:
        out = [dict(r) for r in rows]
    cols: list[str] = []
    for d in out:
        cols += [k for k in d if k not in cols]
    return cols, out


def _csv_text(cols: list[str], rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in cols})
    return buf.getvalue()


def _short(text, n: int = 60):
    if text is None:
        return None
    text = str(text)
    return text if len(text) <= n else text[:n - 3] + "..."


def _listing(table: str, rows: list[dict]) -> str:
    if table == "fits":
        heads = ["name", "status", "model", "cost", "Cm test (m)", "Cm model (m)", "time (s)",
                 "tries", "error"]
        body = []
        for r in rows:
            res = json.loads(r["result_json"]) if r.get("result_json") else {}
            body.append([r["name"], r["status"], r["model"], r["cost"],
                         (res.get("metrics_test") or {}).get(MK.max_crush_m),
                         (res.get("metrics_model") or {}).get(MK.max_crush_m),
                         r["elapsed_s"], r["attempts"], _short(r["error"])])
    elif table == "predictions":
        heads = ["name", "kind", "fit", "status", "rows", "warnings", "time (s)", "error"]
        body = []
        for r in rows:
            res = json.loads(r["result_json"]) if r.get("result_json") else {}
            prow = res.get("rows") or []
            body.append([r["name"], r["kind"], r["fit"], r["status"], len(prow),
                         sum(len(x.get("warnings", [])) for x in prow), r["elapsed_s"],
                         _short(r["error"])])
    elif table == "study_points":
        heads = ["study", "idx", "speed (km/h)", "mass (kg)", "Cm (m)", "tm (s)", "peak (g)",
                 "ASI", "diverged"]
        body = [[r["study"], r["idx"], r["speed_kmh"], r["mass_kg"], r[MK.max_crush_m],
                 r[MK.time_of_max_crush_s], r[MK.peak_accel_g], r[MK.asi], bool(r["diverged"])]
                for r in rows]
    else:
        heads = ["run", "started", "status", "workers", "tasks", "skipped", "done", "failed"]
        body = [[r["run_id"], r["started_at"], r["status"], r["workers"], r["n_tasks"],
                 r["n_skipped"], r["n_done"], r["n_failed"]] for r in rows]
    return format_table(heads, body)


def run(args: argparse.Namespace) -> int:
    from ..batch.catalog import Catalog
    from ..errors import InputError
    from ..io import write_text_atomic

    if args.fit_name is not None and args.surface is not None:
        raise InputError("give --fit NAME or --surface STUDY, not both")
    if args.surface is None and args.fit_name is None and args.out is not None:
        raise InputError("--out is the image of --surface or the fit file of --fit: give "
                         "--surface STUDY or --fit NAME too (for a table, use --csv)")
    if args.fit_name is not None and args.out is None:
        raise InputError("--fit needs --out FIT.json, the fit file to write")
    for option, value in (("--csv", args.csv), ("--out", args.out)):
        if value:
            check_output(value, option=option)
    with Catalog(args.catalog, create=False) as cat:
        if args.surface is not None:
            return _surface(cat, args)
        if args.fit_name is not None:
            return _fit_file(cat, args)
        table = TABLES[args.table]
        if args.status is not None and table in ("study_points", "runs"):
            raise InputError(f"--status does not apply to the {args.table} table")
        rows = cat.rows(table, status=args.status, name=args.name)
    if args.csv:
        cols, flat = flat_rows(table, rows)
        write_text_atomic(args.csv, _csv_text(cols, flat))
    if args.json:
        print_json({"catalog": str(args.catalog), "table": args.table,
                    "rows": [_parsed(r) for r in rows]})
    else:
        print(_listing(table, rows))
        print(f"{len(rows)} row(s) in {args.table} of {args.catalog}")
        if args.csv:
            print(f"table written to {args.csv}")
    return 0


def _fit_file(cat, args) -> int:
    """Write the fit file of ``--fit NAME``, checked as ``predict`` reads it."""
    from ..calibrate import Fit

    data = cat.fit_file(args.fit_name)
    fit = Fit.from_dict(data, source=f"{args.catalog}: fit {args.fit_name!r}")
    path = fit.save(args.out)
    print(f"fit {args.fit_name} ({fit.model}, calibrated at "
          f"{_calibration(fit)}) written to {path}")
    return 0


def _calibration(fit) -> str:
    from ..calibrate.result import calibration_tests, calibration_text

    return calibration_text(calibration_tests(fit.data))


def _surface(cat, args) -> int:
    from ..batch.catalog import POINT_COLUMNS
    from ..batch.runner import write_surface
    from ..errors import InputError

    if args.out is None:
        raise InputError("--surface needs --out FILE (.png, .svg or .pdf)")
    if not str(args.out).lower().endswith((".png", ".svg", ".pdf")):
        raise InputError(f"--out {args.out}: expected a .png, .svg or .pdf file")
    if args.metric is not None and args.metric not in POINT_COLUMNS:
        raise InputError(f"--metric {args.metric!r}: expected one of "
                         f"{', '.join(POINT_COLUMNS)}")
    studies = cat.studies()
    if args.surface not in studies:
        raise InputError(f"{args.catalog}: no study {args.surface!r} (studies: "
                         f"{', '.join(sorted(studies)) or 'none'})")
    metric = args.metric or MK.max_crush_m
    path, note = write_surface(cat, args.surface, path=args.out, metric=metric)
    if path is None:
        from ..errors import SimulationError

        raise SimulationError(note)
    print(f"response surface of {args.surface} ({metric}) written to {path}")
    return 0
