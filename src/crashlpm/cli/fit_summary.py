"""The summary ``crashlpm fit`` prints: the search, test against model, the rating.

Test and model side by side for each test and body (the metrics of
:data:`SUMMARY_KEYS`, the permanent set against the measured static crush
among them), the ISO/TS 18571 rating of the model's pulse, the metrics the
model misses by more than the fit's tolerance
(:func:`crashlpm.calibrate.verdict.missed_metrics`), the spread of an averaged
channel (raw and conditioned, named so), the occupant's restraint, the modes
and the ensemble.
"""

from __future__ import annotations

import math

from ..metricspec import FIT_SUMMARY_KEYS, MK, heading
from .common import format_table

__all__ = ["print_summary", "SUMMARY_KEYS"]

#: the metrics of the summary's tables, with their headings: the fit summary's of
#: the metric declarations, and the permanent set against the measured static crush
SUMMARY_KEYS = tuple((k, heading(k)) for k in (*FIT_SUMMARY_KEYS, MK.permanent_crush_m))

#: occupant rows of the summary (keys of :func:`crashlpm.metrics.occupant_restraint_metrics`)
_OCCUPANT_ROWS = (("chest_peak_g", "chest peak (g)"), ("chest_clip3ms_g", "chest 3 ms (g)"),
                  ("restraint_onset_s", "restraint onset (s)"),
                  ("slack_taken_up_s", "slack taken up (s)"),
                  ("max_excursion_m", "excursion (m)"),
                  ("time_of_max_excursion_s", "t excursion (s)"))


def _labels() -> dict[str, str]:
    return dict(SUMMARY_KEYS)


def print_summary(result) -> None:
    """Print the summary of a :class:`~crashlpm.calibrate.Fit` on stdout."""
    data = result.data
    print(f"{result.model} fitted with {result.optimizer} (seed {result.seed}): cost "
          f"{result.cost:.6g}, {result.nfev} evaluations, {result.elapsed_s:.2f} s "
          f"({result.kernel_s:.2f} s in the kernel), {result.termination}")
    mt, mm = result.metrics_test, result.metrics_model or {}
    keys = [(k, lab) for k, lab in SUMMARY_KEYS
            if mt.get(k) is not None or mm.get(k) is not None]
    tests = data.get("tests") or []
    if len(tests) > 1:
        heads, cells = [""], [[lab] for _k, lab in keys]
        for i, t in enumerate(tests, start=1):
            heads += [f"test {i} ({t['speed_kmh']:.4g} km/h)", "model"]
            for row, (k, _lab) in zip(cells, keys):
                row += [t["metrics_test"].get(k), (t["metrics_model"] or {}).get(k)]
        print(format_table(heads, cells, align="l" + "r" * (len(heads) - 1)))
    else:
        print(format_table(["", "test", "model"],
                           [[lab, mt.get(k), mm.get(k)] for k, lab in keys], align="lrr"))
    if result.metrics_test2 is not None and not data.get("occupant"):
        t2, m2 = result.metrics_test2, result.metrics_model2 or {}
        print()
        print(format_table([_second_body(result), "test", "model"],
                           [[lab, t2.get(k), m2.get(k)] for k, lab in SUMMARY_KEYS
                            if t2.get(k) is not None or m2.get(k) is not None],
                           align="lrr"))
    occ = data.get("occupant")
    if occ:
        print()
        print(format_table(["occupant", "test", "model"],
                           [[lab, occ["test"].get(k), occ["model"].get(k)]
                            for k, lab in _OCCUPANT_ROWS], align="lrr"))
    modes = data.get("modes")
    if modes:
        print()
        print(format_table(["mode", "omega (rad/s)", "f (Hz)", "damping ratio"],
                           [[i + 1, w, w / (2 * math.pi), z] for i, (w, z) in
                            enumerate(zip(modes["natural_frequencies_rad_s"],
                                          modes["damping_ratios"]))], align="rrrr"))
    if MK.crush_work_j in mm:  # a front structure: its table's and its rate law's shares
        from ..models.front_energy import crush_work_text

        print(crush_work_text(mm))
    _print_rating(data)
    _print_misses(result)
    _print_averages(data)
    rule = data.get("ensemble_rule")
    if rule:
        print(f"ensemble: {len(result.ensemble or [])} parameter sets within cost "
              f"{rule['threshold']:.6g} ({rule['factor']:.3g} x the best; likelihood "
              f"ratio, N_eff {rule['n_eff']:.3g})")


def _second_body(result) -> str:
    from ..models import get_model

    return get_model(result.model, **result.model_options).body_names[1]


def _print_rating(data) -> None:
    """The ISO/TS 18571 rating of each test's model pulse against the test's."""
    tests = data.get("tests") or [{"iso18571": data.get("iso18571")}]
    for i, t in enumerate(tests, start=1):
        r = t.get("iso18571")
        if not r:
            continue
        where = f"test {i}: " if len(tests) > 1 else ""
        print(f"{where}ISO/TS 18571 rating {r['overall']:.3f} (corridor {r['corridor']:.3f}, "
              f"phase {r['phase']:.3f}, magnitude {r['magnitude']:.3f}, slope "
              f"{r['slope']:.3f}; 1 is a perfect match)")


def _print_misses(result) -> None:
    """Each metric the model misses by more than the fit's tolerance, by name."""
    for line in miss_lines(result):
        print(f"missed: {line}")


def miss_lines(result) -> list[str]:
    """One line per metric the model misses (:func:`crashlpm.calibrate.verdict.missed_metrics`)."""
    from ..calibrate.verdict import MISS_TOLERANCE, missed_metrics

    data = result.data
    labels = _labels()
    pairs = []
    tests = data.get("tests") or []
    if len(tests) > 1:
        pairs += [(f"test {i} ", t["metrics_test"], t["metrics_model"])
                  for i, t in enumerate(tests, start=1)]
    else:
        pairs.append(("", result.metrics_test, result.metrics_model))
    if result.metrics_test2 is not None and not data.get("occupant"):
        pairs.append((f"{_second_body(result)} ", result.metrics_test2, result.metrics_model2))
    out = []
    for where, mt, mm in pairs:
        for m in missed_metrics(mt, mm):
            out.append(f"{where}{labels.get(m['key'], m['key'])} model {m['model']:.4g} against "
                       f"test {m['test']:.4g}, off by more than the fit's tolerance "
                       f"({MISS_TOLERANCE:.0%} of the test's value, at least {m['allowed']:.3g})")
    return out


def _print_averages(data) -> None:
    """One line per averaged channel: the spread between the channels (conditioned, as
    fitted, and raw, as recorded) and their Cm."""
    tests = data.get("tests") or [{"path": (data.get("provenance") or {}).get("path"),
                                   "average": (data.get("provenance") or {}).get("average")}]
    for t in tests:
        avg = t.get("average")
        if not avg:
            continue
        raw, cond = avg.get("spread") or {}, avg.get("spread_conditioned") or {}
        nan = float("nan")
        cms = ", ".join(f"{c:.4g}" for c in avg.get(MK.max_crush_m) or [])
        where = f"{t['path']}: " if len(tests) > 1 else ""
        print(f"{where}average of channels {'+'.join(map(str, avg['channels']))}: rms "
              f"difference between them {cond.get('rms_between_g', nan):.4g} g conditioned "
              f"({raw.get('rms_between_g', nan):.4g} g raw), largest from the mean "
              f"{cond.get('max_abs_diff_g', nan):.4g} g conditioned "
              f"({raw.get('max_abs_diff_g', nan):.4g} g raw); Cm of each {cms} m")
