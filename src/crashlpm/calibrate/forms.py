"""The other model forms of an ensemble: the same tests fitted with each other rate law
and unloading curve (see :mod:`crashlpm.calibrate.ensemble`)."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["FORM_ALTERNATIVES", "FORMS_DEFAULT", "likelihood_weight", "form_alternatives",
           "fit_forms"]

#: the model forms fitted beside a model's own, by model name: each a set of options
#: that replaces the model's (a form equal to the model's own is skipped)
FORM_ALTERNATIVES: dict[str, tuple[dict[str, Any], ...]] = {
    "front-structure": ({"rate": None}, {"rate": "viscous"}, {"rate": "cowper-symonds"},
                        {"rate": "cowper-symonds+viscous"}, {"unloading_curve": "line"},
                        {"unloading_curve": "bilinear"}),
}
#: whether a fit's ensemble takes the other model forms by default. Chosen on the validation
#: family (docs/validation.md, "Bands from the forms the tests cannot tell apart"): the forms
#: the tests do not rule out (the two rate terms, the line unloading) predict what the best
#: set predicts, and those that would predict otherwise (rate-free, viscous) fit one test
#: 1.8 to 100 times worse; with them the bands held the truth at the same predictions as
#: without, 0.3 cm wider, for 4.6 times the fit's CPU time (0.39 s -> 1.8 s, the demo)
FORMS_DEFAULT = False


def likelihood_weight(cost: float, best_cost: float, n_eff: float) -> float:
    """``(best / cost)^(n_eff / 2)``: the likelihood ratio of a set of cost ``cost``
    against the best (1 at the best, 0 for a non-finite cost)."""
    if not (math.isfinite(cost) and cost > 0 and math.isfinite(best_cost) and best_cost > 0):
        return 1.0 if cost == best_cost else 0.0
    return float(math.exp(-0.5 * n_eff * max(0.0, math.log(cost / best_cost))))


def form_alternatives(model) -> list[dict[str, Any]]:
    """The other forms of ``model`` (:data:`FORM_ALTERNATIVES`), as full option sets."""
    from ..models import get_model

    own = dict(model.options())
    out, seen = [], [own]
    for alt in FORM_ALTERNATIVES.get(model.name, ()):
        opts = {**own, **alt}
        norm = get_model(model.name, **opts).options()
        if norm not in seen:
            seen.append(norm)
            out.append(opts)
    return out


#: option values a model leaves out of ``options()`` when they are its default
_DEFAULT_OF = {"unloading_curve": "line"}


def _window(cases):
    """The window every case was fitted on, as ``calibrate_tests`` takes it (None: the
    cases' windows differ in a way no one option repeats)."""
    ends = [(tuple(c.win), float(c.ks[0].t[-1])) for c in cases]
    if all(w[0] == 0.0 and abs(w[1] - t_end) <= 1e-9 for w, t_end in ends):
        return "contact-end"
    if len({w for w, _ in ends}) == 1:
        return ends[0][0]
    return None


def fit_forms(problem, model, cases, *, optimizer, seed, settings, polish_settings, forms,
              calibrate_tests) -> list[tuple[dict, dict, float]]:
    """``(options, parameters, cost)`` of the best set of each other model form, each
    calibrated by ``calibrate_tests`` (:func:`crashlpm.calibrate.multi.calibrate_tests`,
    given by the calibration that asks: the forms' fits are calibrations of their own)."""
    from ..models import get_model

    window = _window(cases)
    if window is None:
        return []
    alts = form_alternatives(model) if forms is True else [
        {**model.options(), **dict(f)} for f in forms]
    sim = cases[0].sim
    out = []
    for opts in alts:
        try:
            alt = get_model(model.name, **opts)
            fit = calibrate_tests(
                [c.test for c in cases], alt, objective=problem.objective, window=window,
                optimizer=optimizer, seed=seed, settings=dict(settings or {}),
                polish_settings=dict(polish_settings or {}),
                scheme=sim.get("scheme", "verlet"),
                extrapolation=sim.get("extrapolation", "linear"), ensemble=False)
        except Exception:  # a form that cannot fit the tests is no member
            continue
        cost = float(fit.cost) if fit.cost is not None else math.inf
        if fit.data.get("success") is False or not math.isfinite(cost):
            continue
        out.append((opts, dict(fit.parameters), cost))
    return out
