"""Summary tables of a validation run's results (``validate_prediction.py --jsonl``).

For every model and configuration, per subset (choose, hold-out): the
worst and median |Cm error| at the speeds not calibrated on and at every
speed, how often the truth lies inside the Cm band, the band widths, the
same of the ensemble's range alone (before the model-form allowance), the
largest tm, ASI and rebound errors and the CPU time of a fit; then, per
reference, the Cm error and band width at each speed.

Example::

    python tools/validation_summary.py /tmp/results.jsonl > /tmp/summary.md
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import references
from harness import CONFIGS, SPEEDS_KMH


def _plain(model: str) -> str:
    """The model spec without ``ensemble=false``."""
    name, _, rest = model.partition(":")
    items = [i for i in rest.split(",") if i and i != "ensemble=false"]
    return name + (":" + ",".join(items) if items else "")


def _load(path: str) -> list[dict]:
    """The results, a run without ensemble and one with it merged into one.

    The run with ``ensemble=false`` gives the plain fit's CPU time
    (``fit_cpu_s``); the run with the ensemble gives the bands and its own
    CPU time (``ensemble_cpu_s``). Their central predictions come from the
    same best fit (same seed); where both exist, the central error of the
    run with the ensemble is kept and ``central_gap_m`` is the largest
    difference of Cm between the two.
    """
    rows = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
    merged: dict[tuple, dict] = {}
    for r in rows:
        if "config" not in r or r.get("status") != "ok":
            continue
        key = (_plain(r["model"]), r["config"], r["ref"], r["seed"])
        plain = _plain(r["model"]) != r["model"]
        cur = merged.setdefault(key, {"model": key[0], "config": key[1], "ref": key[2],
                                      "seed": key[3], "fit_cpu_s": None,
                                      "ensemble_cpu_s": None, "rows": None})
        if plain:
            cur["fit_cpu_s"] = r.get("fit_cpu_s")
        else:
            cur["ensemble_cpu_s"] = r.get("fit_cpu_s")
        if cur["rows"] is not None:
            a = {x["speed_kmh"]: x["max_crush_m"]["pred"] for x in cur["rows"]}
            gap = max(abs(a[x["speed_kmh"]] - x["max_crush_m"]["pred"]) for x in r["rows"])
            cur["central_gap_m"] = max(cur.get("central_gap_m", 0.0), gap)
        if cur["rows"] is None or not plain:
            cur["rows"] = r["rows"]
        if "kappa_scan" in r:
            cur["kappa_scan"] = r["kappa_scan"]
    return list(merged.values())


def _cells(res: dict, key: str, speeds) -> list[dict]:
    return [r[key] for r in res["rows"] if r["speed_kmh"] in speeds and key in r]


def _fmt(x, fmt: str) -> str:
    return "–" if x is None or not math.isfinite(x) else format(x, fmt)


def _groups(results: list[dict]):
    """``(model, config, subset name, results)`` by configuration, model and subset."""
    keys = sorted({(r["model"], r["config"]) for r in results},
                  key=lambda k: (list(CONFIGS).index(k[1]), k[0]))
    for model, config in keys:
        for name, subset in (("choose", references.CHOOSE), ("hold-out", references.HOLDOUT)):
            mine = [r for r in results if r["model"] == model and r["config"] == config
                    and r["ref"] in subset]
            if mine:
                yield model, config, name, mine


def summary(results: list[dict]) -> str:
    head = ("| model | config | set | runs | worst abs dCm, other speeds (cm) | median over "
            "references of their worst | median of all | no Cm | worst abs dCm, all speeds | Cm in band, all speeds | band width median / max "
            "(cm) | Cm in the ensemble's range alone | its width median / max (cm) | worst abs dtm (ms) | worst abs dASI | rebound err 56 max (m/s) | "
            "fit CPU median / max (s) | with ensemble (runs) |")
    out = [head, "|---|---|---|" + "---:|" * 15]
    for model, config, name, mine in _groups(results):
        other = [v for v in SPEEDS_KMH if v not in CONFIGS[config]]
        nan = sum(not math.isfinite(c["error"]) for r in mine
                  for c in _cells(r, "max_crush_m", SPEEDS_KMH))
        per_ref = [max((abs(c["error"]) * 100 for c in _cells(r, "max_crush_m", other)
                        if math.isfinite(c["error"])), default=math.nan) for r in mine]
        e_oth = [abs(c["error"]) * 100 for r in mine for c in _cells(r, "max_crush_m", other)
                 if math.isfinite(c["error"])]
        e_all = [abs(c["error"]) * 100 for r in mine
                 for c in _cells(r, "max_crush_m", SPEEDS_KMH) if math.isfinite(c["error"])]
        ins = [c["inside"] for r in mine for c in _cells(r, "max_crush_m", SPEEDS_KMH)
               if c.get("inside") is not None]
        wid = [c["width"] * 100 for r in mine for c in _cells(r, "max_crush_m", SPEEDS_KMH)
               if c.get("width") is not None]
        ins_e = [c["inside_ensemble"] for r in mine
                 for c in _cells(r, "max_crush_m", SPEEDS_KMH) if "inside_ensemble" in c]
        wid_e = [c["width_ensemble"] * 100 for r in mine
                 for c in _cells(r, "max_crush_m", SPEEDS_KMH) if "width_ensemble" in c]
        tm = [abs(c["error"]) * 1e3 for r in mine
              for c in _cells(r, "time_of_max_crush_s", other)]
        asi = [abs(c["error"]) for r in mine for c in _cells(r, "asi", other)]
        reb = [abs(c["error"]) for r in mine
               for c in _cells(r, "rebound_velocity_mps", (56.0,))]
        cpu = [r["fit_cpu_s"] for r in mine if r.get("fit_cpu_s") is not None]
        ens = [r["ensemble_cpu_s"] for r in mine if r.get("ensemble_cpu_s") is not None]
        band = f"{sum(ins)}/{len(ins)}" if ins else "n/a"
        widths = (f"{statistics.median(wid):.1f} / {max(wid):.1f}" if wid else "n/a")
        widths += " | " + (f"{sum(ins_e)}/{len(ins_e)}" if ins_e else "n/a")
        widths += " | " + (f"{statistics.median(wid_e):.1f} / {max(wid_e):.1f}"
                           if wid_e else "n/a")
        cpus = (f"{statistics.median(cpu):.1f} / {max(cpu):.1f}" if cpu else "–")
        cpus += " | " + (f"{statistics.median(ens):.0f} / {max(ens):.0f} ({len(ens)})"
                         if ens else "–")
        out.append(
            f"| {model} | {config} | {name} | {len(mine)} | {_fmt(max(e_oth), '.1f')} | "
            f"{_fmt(statistics.median(per_ref), '.1f')} | "
            f"{_fmt(statistics.median(e_oth), '.1f')} | {nan} | "
            f"{_fmt(max(e_all), '.1f')} | {band} | "
            f"{widths} | {_fmt(max(tm, default=math.nan), '.1f')} | "
            f"{_fmt(max(asi, default=math.nan), '.2f')} | "
            f"{_fmt(max(reb, default=math.nan), '.1f')} | {cpus} |")
    return "\n".join(out)


def _ordered(results: list[dict]):
    """``(result, subset)`` in the references' order, then by configuration and model."""
    order = list(references.names())
    for res in sorted(results, key=lambda r: (order.index(r["ref"]), r["config"], r["model"])):
        yield res, "choose" if res["ref"] in references.CHOOSE else "hold-out"


def detail(results: list[dict]) -> str:
    """Cm error (cm) / band width (cm) per speed; ``!`` where the truth is outside the band."""
    head = "| reference | set | model | config | " + " | ".join(
        f"{v:g}" for v in SPEEDS_KMH) + " | rebound 56 err (m/s) |"
    out = [head, "|---|---|---|---|" + "---:|" * (len(SPEEDS_KMH) + 1)]
    for res, subset in _ordered(results):
        cells = []
        for v in SPEEDS_KMH:
            c = next((r["max_crush_m"] for r in res["rows"] if r["speed_kmh"] == v), None)
            if c is None:
                cells.append("–")
                continue
            txt = f"{100 * c['error']:+.1f}"
            if c.get("width") is not None:
                txt += f" / {100 * c['width']:.1f}" + ("" if c["inside"] else " !")
            cells.append(txt + ("*" if v in CONFIGS[res["config"]] else ""))
        reb = next((r["rebound_velocity_mps"]["error"] for r in res["rows"]
                    if r["speed_kmh"] == 56.0 and "rebound_velocity_mps" in r), None)
        out.append(f"| {res['ref']} | {subset} | {res['model']} | {res['config']} | "
                   + " | ".join(cells) + f" | {_fmt(reb, '+.1f')} |")
    return "\n".join(out)


def detail_tm_asi(results: list[dict]) -> str:
    """tm error (ms) and ASI error per speed, each with ``!`` where the truth lies outside
    the band of that metric."""
    def cell(res, v, key, scale, fmt):
        c = next((r.get(key) for r in res["rows"] if r["speed_kmh"] == v), None)
        if not c or c.get("error") is None or not math.isfinite(c["error"]):
            return "–"
        mark = "" if c.get("inside") in (None, True) else " !"
        return f"{scale * c['error']:{fmt}}{mark}" + ("*" if v in CONFIGS[res["config"]] else "")

    head = ("| reference | set | model | config | "
            + " | ".join(f"tm {v:g}" for v in SPEEDS_KMH) + " | "
            + " | ".join(f"ASI {v:g}" for v in SPEEDS_KMH) + " |")
    out = [head, "|---|---|---|---|" + "---:|" * (2 * len(SPEEDS_KMH))]
    for res, subset in _ordered(results):
        if res.get("status", "ok") != "ok":
            continue
        cells = [cell(res, v, "time_of_max_crush_s", 1e3, "+.1f") for v in SPEEDS_KMH]
        cells += [cell(res, v, "asi", 1.0, "+.2f") for v in SPEEDS_KMH]
        out.append(f"| {res['ref']} | {subset} | {res['model']} | {res['config']} | "
                   + " | ".join(cells) + " |")
    return "\n".join(out)


def kappa_table(results: list[dict]) -> str:
    """Per model, configuration and subset, for each scanned form coefficient: the
    truth of Cm in the band at every speed, and the band width median (cm)."""
    scanned = [r for r in results if r.get("kappa_scan")]
    if not scanned:
        return ""
    kappas = sorted({k for r in scanned for k in r["kappa_scan"]}, key=float)
    out = ["| model | config | set | " + " | ".join(f"kappa {k}" for k in kappas) + " |",
           "|---|---|---|" + "---:|" * len(kappas)]
    for model, config, name, mine in _groups(scanned):
        cells = []
        for k in kappas:
            marks = [m for r in mine for m in r["kappa_scan"].get(k, {}).get("inside", [])
                     if m is not None]
            widths = [w for r in mine for w in r["kappa_scan"].get(k, {}).get("width", [])
                      if w is not None and math.isfinite(w)]
            cells.append(f"{sum(marks)}/{len(marks)}, "
                         f"{_fmt(100 * statistics.median(widths) if widths else None, '.1f')} cm")
        out.append(f"| {model} | {config} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("jsonl", help="results of validate_prediction.py --jsonl")
    args = p.parse_args(argv)
    results = _load(args.jsonl)
    gaps = [r["central_gap_m"] for r in results if "central_gap_m" in r]
    if gaps:
        print(f"(central Cm with and without the ensemble: {len(gaps)} pairs, largest "
              f"difference {100 * max(gaps):.2f} cm)\n")
    print(summary(results))
    print()
    print(detail(results))
    print()
    print(detail_tm_asi(results))
    scan = kappa_table(results)
    if scan:
        print()
        print(scan)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
