"""Bands of the same fits under other rules: what each part of crashlpm's band buys.

Reads a validation run kept with its fits (``validate_prediction.py
--keep-fits --jsonl FILE``) and recomputes every fit's band at 40 to 72 km/h
under each rule (:class:`crashlpm.predict.band.BandRule`: with or without
the other model forms, with or without the continuations beyond the tested
crush, the allowance's form coefficient, the softest continuation's
softening), without fitting again. Prints, per rule, configuration and
subset: the truth inside the band of Cm (all speeds; inside and outside the
tested envelope apart), the band's width, the bounds clipped to a metric's
domain, and the central |dCm| inside and outside the tested envelope; then
per reference the Cm error and width at each speed under two rules side by
side.

Example::

    python tools/band_rules.py runs.jsonl --markdown rules.md
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import references
from harness import SPEEDS_KMH, band_scan

#: the rules compared: label -> BandRule keywords ("today": the band before the forms
#: and the envelope, with its coefficient 0.3)
RULES = {"today": {"forms": False, "envelope": False, "coefficient": 0.3},
         "forms, k 0.3": {"forms": True, "envelope": False, "coefficient": 0.3}}
for _k in (0.0, 0.1, 0.2, 0.3):
    for _s in (1.0, 0.75, 0.5):
        RULES[f"forms+env, k {_k:g}, s {_s:g}"] = {"forms": True, "envelope": True,
                                                    "coefficient": _k, "softening": _s}
for _k in (0.1, 0.2, 0.3):
    RULES[f"env, k {_k:g}, s 1"] = {"forms": False, "envelope": True, "coefficient": _k,
                                    "softening": 1.0}
for _r in (1.5, 2.0, 3.0):  # how wide a cut of the forms' costs would have to be
    for _k in (0.0, 0.1, 0.2):
        RULES[f"forms cost <= {_r:g} x, env, k {_k:g}, s 1"] = {
            "forms": True, "envelope": True, "coefficient": _k, "softening": 1.0,
            "cost_ratio": _r}


def _scan(res: dict) -> dict:
    from crashlpm.predict.band import BandRule

    truths = {float(r["speed_kmh"]): {k: v["ref"] for k, v in r.items()
                                      if isinstance(v, dict) and "ref" in v}
              for r in res["rows"]}
    rules = {label: BandRule(**kw) for label, kw in RULES.items()}
    try:
        scan = band_scan(res["fit"], SPEEDS_KMH, rules, truths)
    except Exception as exc:  # a fit that cannot be predicted again is a result too
        return {**{k: res[k] for k in ("ref", "config")}, "error": str(exc)}
    return {"ref": res["ref"], "config": res["config"], "scan": scan,
            "errors": {float(r["speed_kmh"]): r["max_crush_m"]["error"] for r in res["rows"]}}


def _subset(ref: str) -> str:
    return "choose" if ref in references.CHOOSE else "hold-out"


def _f(x, scale=100.0, fmt=".1f") -> str:
    return "–" if x is None or not math.isfinite(x) else format(scale * x, fmt)


def table(scans: list[dict]) -> str:
    head = ("| rule | config | set | Cm in band | inside envelope | outside envelope | "
            "width median / max (cm) | clipped bounds | tm in band | ASI in band |")
    out = [head, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for label in RULES:
        for config in sorted({s["config"] for s in scans}):
            for subset in ("choose", "hold-out"):
                mine = [s for s in scans if s["config"] == config and _subset(s["ref"]) == subset
                        and "scan" in s]
                if not mine:
                    continue
                cells = [c for s in mine for c in s["scan"][label]]
                cm = [c for c in cells if c.get("max_crush_m")]
                ins = [c for c in cm if c["envelope"] == "inside"]
                outs = [c for c in cm if c["envelope"] == "outside"]
                w = [c["max_crush_m"]["width"] for c in cm]
                clip = sum(len(c["clipped"]) for c in cells)

                def frac(cs, key="max_crush_m"):
                    cs = [c for c in cs if c.get(key)]
                    return f"{sum(c[key]['inside'] for c in cs)}/{len(cs)}" if cs else "–"
                out.append(f"| {label} | {config} | {subset} | {frac(cm)} | {frac(ins)} | "
                           f"{frac(outs)} | {_f(statistics.median(w))} / {_f(max(w))} | {clip} "
                           f"| {frac(cells, 'time_of_max_crush_s')} | {frac(cells, 'asi')} |")
    return "\n".join(out)


def central(scans: list[dict]) -> str:
    out = ["| config | set | inside the envelope: worst / median abs dCm (cm), n | outside: "
           "worst / median (cm), n |", "|---|---|---:|---:|"]
    for config in sorted({s["config"] for s in scans}):
        for subset in ("choose", "hold-out"):
            mine = [s for s in scans if s["config"] == config and _subset(s["ref"]) == subset
                    and "scan" in s]
            if not mine:
                continue
            parts = []
            for where in ("inside", "outside"):
                e = [abs(s["errors"][c["speed_kmh"]]) for s in mine
                     for c in s["scan"]["today"] if c["envelope"] == where
                     and s["errors"].get(c["speed_kmh"]) is not None
                     and math.isfinite(s["errors"][c["speed_kmh"]])]
                parts.append(f"{_f(max(e))} / {_f(statistics.median(e))}, {len(e)}" if e
                             else "–")
            out.append(f"| {config} | {subset} | {parts[0]} | {parts[1]} |")
    return "\n".join(out)


def detail(scans: list[dict], a: str, b: str) -> str:
    out = [f"Cm error / band width (cm), {a} -> {b}; `!` the truth outside the band, `>` "
           "outside the tested envelope:", "",
           "| reference | set | config | " + " | ".join(f"{v:g}" for v in SPEEDS_KMH) + " |",
           "|---|---|---|" + "---:|" * len(SPEEDS_KMH)]
    order = {n: i for i, n in enumerate(references.names())}
    for s in sorted([s for s in scans if "scan" in s],
                    key=lambda s: (order.get(s["ref"], 99), s["config"])):
        cells = []
        for ca, cb in zip(s["scan"][a], s["scan"][b]):
            err = s["errors"].get(ca["speed_kmh"])

            def w(c):
                m = c.get("max_crush_m")
                return "–" if not m else _f(m["width"]) + ("" if m["inside"] else " !")
            mark = ">" if cb["envelope"] == "outside" else ""
            cells.append(f"{_f(err, fmt='+.1f')}{mark} / {w(ca)} -> {w(cb)}")
        out.append(f"| {s['ref']} | {_subset(s['ref'])} | {s['config']} | " + " | ".join(cells)
                   + " |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("jsonl", help="results of validate_prediction.py --keep-fits --jsonl")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--markdown", default=None)
    p.add_argument("--json", default=None, help="write the scans to this file")
    p.add_argument("--compare", default="today,forms+env, k 0.1, s 0.5",
                   help="two rule labels for the per-reference table, comma separated")
    args = p.parse_args(argv)
    res = [json.loads(line) for line in Path(args.jsonl).read_text().splitlines()
           if line.strip()]
    res = [r for r in res if r.get("status") == "ok" and "fit" in r]
    if args.jobs > 1:
        with ProcessPoolExecutor(max_workers=min(2, args.jobs)) as pool:
            scans = list(pool.map(_scan, res))
    else:
        scans = [_scan(r) for r in res]
    a, b = args.compare.split(",", 1)
    text = "\n\n".join([table(scans), central(scans), detail(scans, a.strip(), b.strip())])
    bad = [s for s in scans if "error" in s]
    if bad:
        text += "\n\nNot rescored: " + "; ".join(f"{s['ref']} {s['config']}: {s['error']}"
                                                  for s in bad)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n", encoding="utf-8")
    if args.json:
        Path(args.json).write_text(json.dumps(scans) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
