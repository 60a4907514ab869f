"""Choose the front structure's table smoothing on the reference family.

For every reference, smoothing strength and configuration, the harness
calibrates ``front-structure:smoothing=W`` (with ``crashlpm fit``'s other
defaults) on the reference's measured tests and records what the strength
is for and what it may cost:

- the table's zig-zag: the largest ``min(|d2_i|, |d2_i+1|)`` over node pairs
  whose second differences alternate in sign, over the table's mean force
  (:func:`zigzag`; a corner of a real curve is one large second difference,
  a ringing sensor taken up by the table is two of opposite sign), beside
  the same index of the reference's own static curve at the same nodes;
- the fit's cost and ISO/TS 18571 rating;
- the central error of Cm at 40 to 72 km/h.

Example::

    python tools/roughness_study.py --weights 0,0.003,0.01,0.03 --configs 1@56 \\
        --refs linear-kelvin,plateau-softening --jsonl /tmp/rough.jsonl
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import references
from harness import CONFIGS, SPEEDS_KMH, ModelSpec, TestFile, calibrate_on, predict_at
from validate_prediction import prepare


def zigzag(forces) -> float:
    """Largest alternating pair of second differences of a table, over its mean."""
    f = np.asarray(forces, dtype=float)
    if f.size < 4 or not np.mean(np.abs(f)) > 0:
        return 0.0
    d2 = np.diff(f, 2) / np.mean(np.abs(f))
    opp = np.sign(d2[:-1]) * np.sign(d2[1:]) < 0
    return float(np.max(np.where(opp, np.minimum(np.abs(d2[:-1]), np.abs(d2[1:])), 0.0)))


def run_one(ref_name: str, weight: float, config: str, files: dict, truths: dict,
            seed: int) -> dict:
    ref = references.get(ref_name)
    speeds = CONFIGS[config]
    tests = [TestFile(**files[(ref_name, v, seed)]) for v in speeds]
    spec = ModelSpec.parse(f"front-structure:smoothing={weight:g}")
    fit = calibrate_on(tests, spec, seed=seed)
    p = fit["parameters"]
    n = int(fit["model_options"]["segments"])
    f = np.array([p[f"f{i}"] for i in range(n + 1)])
    xn = p[f"x{n}"]
    static = np.array([ref.structure.static(i * xn / n) for i in range(n + 1)])
    rows = predict_at(fit, SPEEDS_KMH)
    err = {float(r["speed_kmh"]): float(r["max_crush_m"]) - truths[ref_name][float(
        r["speed_kmh"])]["max_crush_m"] for r in rows}
    iso = (fit.get("iso18571") or {}).get("overall")
    return {"ref": ref_name, "weight": weight, "config": config, "seed": seed,
            "cost": fit.get("cost"), "iso18571": iso, "zigzag": zigzag(f),
            "zigzag_static": zigzag(static), "nodes_n": f.tolist(),
            "dcm_m": err, "warnings": fit.get("warnings", [])}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--weights", default="0,0.003,0.01,0.03")
    p.add_argument("--configs", default="1@56")
    p.add_argument("--refs", default=",".join(references.names()))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jsonl", required=True)
    a = p.parse_args(argv)
    weights = [float(x) for x in a.weights.split(",")]
    configs = a.configs.split(",")
    refs = a.refs.split(",")
    needed = {v for c in configs for v in CONFIGS[c]}
    with tempfile.TemporaryDirectory() as tmp:
        truths, files = prepare(refs, [a.seed], needed, Path(tmp))
        with open(a.jsonl, "a") as out:
            for config in configs:
                for name in refs:
                    for w in weights:
                        try:
                            rec = run_one(name, w, config, files, truths, a.seed)
                        except Exception as exc:  # a failed fit is a result of the study
                            rec = {"ref": name, "weight": w, "config": config,
                                   "failed": f"{type(exc).__name__}: {exc}"}
                        out.write(json.dumps(rec) + "\n")
                        out.flush()
                        print(json.dumps({k: rec.get(k) for k in
                                          ("ref", "weight", "config", "cost", "iso18571",
                                           "zigzag", "zigzag_static", "dcm_m", "failed")}),
                              flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
