"""Vehicle-to-vehicle validation: one test of the v2v reference, other closing speeds and masses.

The two-vehicle model is calibrated on the reference's test at a closing
speed of 56 km/h (both cars at 28 km/h over the ground, equal masses) and
predicts the closing speeds and mass ratios of
:data:`references.V2V_SPEEDS_KMH` and :data:`references.V2V_MASS_RATIOS`
(both cars at half the closing speed). Compared: the mutual crush (the
model's crush coordinate, ``model_crush_m``, against the reference's
closing displacement at zero closing speed) and each car's ASI.

Both cars move because crashlpm cannot yet read a CSV test whose target is
parked (speed 0 is refused as an impact speed of the target's channel).
"""

from __future__ import annotations

import math
from pathlib import Path

import references
from harness import ModelSpec, NotAvailable, TestFile, calibrate_on

CAL_CLOSING_KMH = 56.0


def _calibrate(path, opts, model: str, *, seed: int, settings, backend: str, base: dict):
    """``(fit, None)``, or ``(None, result)`` of a fit that was skipped or failed: a
    failed fit is a result of the study, not a crash of it."""
    try:
        return calibrate_on([TestFile(str(path), opts)], ModelSpec.parse(model), seed=seed,
                            settings=settings, backend=backend), None
    except NotAvailable as exc:
        return None, {**base, "status": "skipped", "note": str(exc)}
    except Exception as exc:
        return None, {**base, "status": "failed", "note": f"{type(exc).__name__}: {exc}"}


def run_v2v(model: str, *, seed: int, settings: dict | None, work: Path,
            backend: str = "api") -> dict:
    """Calibrate ``model`` on the 56 km/h v2v test and compare every prediction."""
    from crashlpm.predict import predict

    ref = references.V2V
    half = CAL_CLOSING_KMH / 2
    path = work / f"v2v_{CAL_CLOSING_KMH:g}kmh_s{seed}.csv"
    opts = ref.write_test(path, half, speed2_kmh=half, seed=seed)
    base = {"ref": ref.name, "model": model, "seed": seed}
    fit, failed = _calibrate(path, opts, model, seed=seed, settings=settings,
                             backend=backend, base=base)
    if failed is not None:
        return failed
    rows = []
    for closing in references.V2V_SPEEDS_KMH:
        for ratio in references.V2V_MASS_RATIOS:
            m2 = ref.mass1_kg * ratio
            truth = ref.run(closing / 2, speed2_kmh=closing / 2, mass2_kg=m2).truth
            (row,) = predict(fit, speeds_kmh=[closing / 2], speed2_kmh=closing / 2,
                             mass2_kg=m2).rows
            d = row.to_dict()
            asi2 = (d.get("metrics2") or {}).get("asi", math.nan)
            rows.append({"closing_kmh": closing, "ratio": ratio,
                         "crush_ref": truth["max_crush_m"], "crush_pred": d["model_crush_m"],
                         "asi1_ref": truth["asi1"], "asi1_pred": d["asi"],
                         "asi2_ref": truth["asi2"], "asi2_pred": asi2,
                         "warnings": d["warnings"]})
    return {**base, "status": "ok", "cost": float(fit.get("cost", math.nan)),
            "parameters": fit.get("parameters"), "rows": rows}


def v2v_table(res: dict) -> str:
    if res["status"] != "ok":
        return f"{res['model']}: {res['status']} ({res['note']})"
    out = ["| closing (km/h) | m2/m1 | crush ref (m) | crush err (cm) | ASI 1 ref | ASI 1 err "
           "| ASI 2 ref | ASI 2 err |", "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["rows"]:
        cal = " (cal.)" if r["closing_kmh"] == CAL_CLOSING_KMH and r["ratio"] == 1.0 else ""
        out.append(f"| {r['closing_kmh']:g}{cal} | {r['ratio']:g} | {r['crush_ref']:.3f} "
                   f"| {100 * (r['crush_pred'] - r['crush_ref']):+.1f} | {r['asi1_ref']:.2f} "
                   f"| {r['asi1_pred'] - r['asi1_ref']:+.2f} | {r['asi2_ref']:.2f} "
                   f"| {r['asi2_pred'] - r['asi2_ref']:+.2f} |")
    return "\n".join(out)


#: the parked-target study: the bullet's speed at calibration (km/h, the closing speed)
#: and the closing speeds predicted, 25 % either side and 50 % above
PARKED_CAL_KMH = 56.0
PARKED_SPEEDS_KMH = (42.0, 56.0, 70.0, 84.0)


def run_v2v_parked(model: str = "two-vehicle", *, seed: int, settings: dict | None,
                   work: Path, backend: str = "api") -> dict:
    """Calibrate ``model`` on the v2v reference with the target parked (the bullet at
    :data:`PARKED_CAL_KMH`), predict the closing speeds :data:`PARKED_SPEEDS_KMH`; per
    speed the mutual crush (central and band against the truth), the ensemble's members
    that did not give a row, and the fit's own state (termination, parameters on bounds,
    the bullet's and target's crush against the tested one)."""
    from crashlpm.predict import predict

    ref = references.V2V
    path = work / f"v2v_parked_{PARKED_CAL_KMH:g}kmh_s{seed}.csv"
    opts = ref.write_test(path, PARKED_CAL_KMH, speed2_kmh=0.0, seed=seed)
    base = {"ref": ref.name, "model": model, "seed": seed}
    fit, failed = _calibrate(path, opts, model, seed=seed, settings=settings,
                             backend=backend, base=base)
    if failed is not None:
        return failed
    on_bounds = [w for w in fit.get("warnings", []) if "bound" in w]
    rows = []
    for v in PARKED_SPEEDS_KMH:
        truth = ref.run(v, speed2_kmh=0.0).truth
        (row,) = predict(fit, speeds_kmh=[v], speed2_kmh=0.0).rows
        d = row.to_dict()
        band = (d.get("band") or {}).get("max_crush_m")
        rows.append({"closing_kmh": v, "crush_ref": truth["max_crush_m"],
                     "crush_pred": d["max_crush_m"], "band": band,
                     "inside": (band is not None and band[0] <= truth["max_crush_m"]
                                <= band[1]),
                     "envelope": d.get("envelope"), "extrapolated": d.get("extrapolated"),
                     "warnings": d["warnings"]})
    ens = fit.get("ensemble") or []
    return {**base, "status": "ok", "cost": float(fit.get("cost", math.nan)),
            "termination": fit.get("termination"), "nfev": fit.get("nfev"),
            "elapsed_s": fit.get("elapsed_s"), "members": len(ens),
            "on_bounds": on_bounds, "parameters": fit.get("parameters"), "rows": rows}


def parked_table(res: dict) -> str:
    if res["status"] != "ok":
        return f"{res['model']}: {res['status']} ({res['note']})"
    out = ["| closing (km/h) | Cm ref (m) | error (cm) | band (m) | truth inside | envelope "
           "| notes |", "|---:|---:|---:|---|---|---|---|"]
    for r in res["rows"]:
        cal = " (cal.)" if r["closing_kmh"] == PARKED_CAL_KMH else ""
        band = ("-" if r["band"] is None else f"{r['band'][0]:.3f} .. {r['band'][1]:.3f}")
        notes = "; ".join(w for w in r["warnings"] if "member" in w or "diverg" in w)
        out.append(f"| {r['closing_kmh']:g}{cal} | {r['crush_ref']:.3f} "
                   f"| {100 * (r['crush_pred'] - r['crush_ref']):+.1f} | {band} "
                   f"| {'yes' if r['inside'] else 'no'} | {r['envelope']} | {notes} |")
    return "\n".join(out)


if __name__ == "__main__":
    import json
    import sys
    import tempfile

    seeds = [int(s) for s in (sys.argv[1:] or ["0"])]
    with tempfile.TemporaryDirectory() as tmp:
        for s in seeds:
            res = run_v2v_parked(seed=s, settings=None, work=Path(tmp))
            print(f"seed {s}: cost {res.get('cost')}, {res.get('nfev')} evaluations, "
                  f"{res.get('elapsed_s')} s, termination {res.get('termination')}, "
                  f"{res.get('members')} members; on bounds: {res.get('on_bounds')}")
            print(parked_table(res))
            print(json.dumps([r["warnings"] for r in res.get("rows", [])], indent=1))
