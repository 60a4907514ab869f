"""The ensemble: parameter sets that match the test(s) nearly as well as the best one.

One crash pulse cannot tell every parameter apart: along one pulse crush
and crush rate rise and fall together, so a stiffer spring with a weaker
damper (or a larger crush force with a smaller rate factor) draws nearly
the same pulse, and predicts another speed differently. The ensemble keeps
the sets the test(s) cannot tell from the best, so that a prediction can
say how sure it is (``band`` of :func:`crashlpm.predict`).

How near is near (:func:`threshold`): the likelihood-ratio rule for one
profiled quantity, with the noise variance estimated from the best fit's
own residual. With ``N_eff`` independent samples of Gaussian error, a set
is as good as the best at 95 % when ``N_eff ln(cost / best) <=
chi2_{1, 0.95}`` = 3.84, so ``cost <= best exp(3.84 / N_eff)``.
``N_eff = 2 B T`` summed over the tests, with ``B`` the bandwidth of the
test's filter (the -3 dB frequency: 100 Hz for CFC 60; the Nyquist
frequency unfiltered) and ``T`` the window's duration; never more than the
window's samples. (The F-test for all ``k`` free parameters, ``best (1 +
k / (N_eff - k) F_{k, N_eff - k, 0.95})``, needs ``N_eff > k``: a CFC 60
window to tm of about 70 ms has ``N_eff`` of about 14 against 12 free
parameters of the piecewise model, where it admits any set at all.)

Which members (:func:`build_ensemble`):

- the best set;
- a **profile** of the damping or rate parameters (kind ``damping`` or
  ``rate``: ``c``, ``c1``..``c4``, ``cn``, the Cowper-Symonds ``rate_c``):
  they are shifted together in the search box (a common factor on a log
  scale), and every other parameter is refitted by least squares from the
  previous member (a continuation outward, one batched Jacobian of ``d +
  1`` runs per iteration), step by step in each direction until the cost
  passes the threshold;
- the **search's own** sets under the threshold, from the archive the
  optimizer keeps (``problem.counters.archive``,
  :class:`~crashlpm.calibrate.problem.Archive`): the end points of the
  polish's other starts (kind ``polish start k``: other local optima) and
  up to ``population`` of the evaluated sets, each at least
  :data:`MEMBER_APART` of the box from those before it (kind ``search``);
  nothing is run again for them;
- on request (``seeds``, default 0) the best sets of a few other **seeds**
  of the same optimizer, kept when under the threshold; their spread of Cm
  at the calibration speed and 15 km/h either side is reported
  (``ensemble_summary``) whether kept or not. Each seed is a whole search
  again: the search's own sets above cost nothing;
- on request (``forms``; off by default, :data:`FORMS_DEFAULT`) the
  **other model forms** the test(s) may not tell apart, for the models of
  :data:`FORM_ALTERNATIVES`: the same tests
  fitted again (same objective, window, optimizer and seed, crashlpm's
  default bounds) with each other rate law and unloading curve of the
  front structure. One test cannot fix the rate law: along one pulse the
  crush rate is a function of the crush, and a free force table absorbs
  any rate force; so a rate-free, a viscous and a Cowper-Symonds front
  draw the same pulse and predict other speeds differently. Each form's
  best set is a member (kind ``form rate=...``) with its own
  ``model_options``.

Every member carries its likelihood **weight** against the best cost of
all of them, ``(cost_min / cost)^(N_eff / 2)`` (the likelihood ratio of
Gaussian errors with the variance profiled out, the rule of the
threshold), so that a form the tests rule out says so: from one test the
forms fit about equally well (weights near 1), a second test at another
speed drops the wrong ones (weights near 0). A prediction's band
(:mod:`crashlpm.predict.band`) takes the members of weight at least
``exp(-chi2_{1,0.95} / 2)``: the same 95 % rule. Members of another form
are kept in the file whatever their weight, so that the fit shows which
forms its tests ruled out.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..units import kmh_to_mps, mps_to_kmh
from .forms import (
    _DEFAULT_OF,
    FORM_ALTERNATIVES,
    FORMS_DEFAULT,
    form_alternatives,
    likelihood_weight,
)
from .forms import fit_forms as _forms

__all__ = ["build_ensemble", "threshold", "effective_samples", "filter_bandwidth_hz",
           "likelihood_weight", "form_alternatives", "FORM_ALTERNATIVES", "FORMS_DEFAULT",
           "PROFILE_STEPS", "CONFIDENCE", "MEMBER_APART", "POPULATION_MEMBERS"]

#: confidence of the likelihood-ratio rule
CONFIDENCE = 0.95
#: box offsets of the profiled parameters, each direction (cumulative, from the best)
PROFILE_STEPS = (0.03, 0.07, 0.12, 0.2, 0.3, 0.45)
#: the -3 dB frequency of a CFC filter per Hz of its class (SAE J211: 100 Hz for CFC 60)
CFC_3DB_PER_CLASS = 5.0 / 3.0
#: profiled parameters: their kinds
PROFILE_KINDS = ("damping", "rate")
#: tolerance of each profile refit (ftol, xtol, gtol of least squares): a member needs a
#: cost under the threshold (a few per cent above the best), not the last digits of its
#: optimum; 1e-3 ends the refits of NHTSA 10146 and the demo in about half the
#: iterations of 1e-5, their costs within 0.1 %
REFIT_TOL = 1e-3
#: most members taken from the search's evaluated sets
POPULATION_MEMBERS = 6
#: smallest distance (largest coordinate difference in the box) between two such members
MEMBER_APART = 0.02


def filter_bandwidth_hz(filt: Any, dt_s: float) -> float:
    """Bandwidth of a conditioned signal: the filter's -3 dB frequency, Hz
    (the Nyquist frequency ``1 / (2 dt)`` when unfiltered or unknown)."""
    nyquist = 0.5 / dt_s
    cfc = None
    if isinstance(filt, Mapping):
        if filt.get("kind") == "cfc" or "cfc" in filt:
            cfc = filt.get("cfc")
        elif filt.get("kind") == "fir":
            c = filt.get("cutoff_hz")
            return min(nyquist, float(c)) if c else nyquist
    elif isinstance(filt, str) and filt.lower().startswith("cfc"):
        try:
            cfc = float(filt[3:])
        except ValueError:
            cfc = None
    elif isinstance(filt, str) and filt.lower().startswith("fir"):
        return min(nyquist, 500.0)
    if cfc is None or not (float(cfc) > 0):
        return nyquist
    return min(nyquist, CFC_3DB_PER_CLASS * float(cfc))


def effective_samples(window_s: Sequence[float], dt_s: float, filt: Any) -> float:
    """Independent samples of one test's window: ``2 B T``, at most the samples in it."""
    span = max(0.0, float(window_s[1]) - float(window_s[0]))
    n = span / dt_s + 1.0
    return float(min(n, 2.0 * filter_bandwidth_hz(filt, dt_s) * span))


def chi2_ppf(confidence: float) -> float:
    """``chi2_{1, confidence}`` (3.84 at 95 %)."""
    # scipy.stats.chi2.ppf(confidence, 1) is 2 gammaincinv(1/2, confidence), to the last
    # bit, from scipy.special (loaded with scipy.optimize) instead of scipy.stats (0.35 s)
    from scipy.special import gammaincinv

    return float(2.0 * gammaincinv(0.5, confidence))


def threshold(best_cost: float, n_eff: float, *, confidence: float = CONFIDENCE) -> float:
    """Largest cost of an ensemble member: ``best exp(chi2_{1,conf} / n_eff)``."""
    if not (math.isfinite(best_cost) and n_eff > 0):
        return best_cost
    return float(best_cost * math.exp(chi2_ppf(confidence) / n_eff))


def _local_refit(problem, z0: np.ndarray, free: np.ndarray, *, max_nfev: int = 40,
                 fd_step: float = 1e-4, tol: float = 1e-8) -> tuple[np.ndarray, float]:
    """Least squares of the ``free`` box coordinates from ``z0``, the rest held."""
    from scipy.optimize import least_squares

    from .polish import compress
    from .problem import finite_residuals

    idx = np.flatnonzero(free)
    base = np.asarray(z0, float).copy()
    if idx.size == 0:
        return base, float(problem.cost(base[None])[0])
    cache: dict[str, Any] = {}

    def embed(u):
        z = base.copy()
        z[idx] = u
        return z

    def fun(u):
        steps = np.where(u + fd_step <= 1.0, fd_step, -fd_step)
        U = np.repeat(u[None], u.size + 1, axis=0)
        U[1:] += np.diag(steps)
        Z = np.repeat(base[None], U.shape[0], axis=0)
        Z[:, idx] = U
        R = finite_residuals(problem.residuals(Z))
        f, cache["J"] = compress(R[0], (R[1:] - R[0]) / steps[:, None])
        cache["u"] = u.copy()
        return f

    def jac(u):
        if "u" not in cache or not np.array_equal(cache["u"], u):
            fun(u)
        return cache["J"]

    res = least_squares(fun, np.clip(base[idx], 0.0, 1.0), jac=jac, bounds=(0.0, 1.0),
                        method="trf", max_nfev=max_nfev, x_scale="jac",
                        ftol=tol, xtol=tol, gtol=tol)
    z = embed(res.x)
    return z, float(problem.cost(z[None])[0])


def _profile(problem, z_best, best, limit, group, steps, max_nfev):
    """Members along the profile of the ``group`` coordinates, both directions."""
    out = []
    free = ~group
    for sign in (-1.0, 1.0):
        z_prev = z_best
        for d in steps:
            z0 = z_prev.copy()
            target = np.clip(z_best[group] + sign * d, 0.0, 1.0)
            if np.allclose(target, z_prev[group]):
                break  # at the box's edge
            z0[group] = target
            z, c = _local_refit(problem, z0, free, max_nfev=max_nfev, tol=REFIT_TOL)
            if not (math.isfinite(c) and c <= limit):
                break
            out.append((z, c, f"profile {sign * d:+.2f}"))
            z_prev = z
    return out


def _searched(archive, z_best, limit: float, population: int) -> list:
    """Members from the search's archive: other polished optima, then evaluated sets."""
    if archive is None:
        return []
    out: list[tuple[np.ndarray, float, str]] = []
    taken = [np.asarray(z_best, float)]
    for z, c, origin in archive.optima:
        if math.isfinite(c) and c <= limit and all(
                np.max(np.abs(z - y)) >= MEMBER_APART for y in taken):
            out.append((np.asarray(z, float), float(c), origin))
            taken.append(np.asarray(z, float))
    if population > 0:
        Z, C = archive.points()
        n = 0
        for z, c in zip(Z, C):
            if n >= population or c > limit:
                break
            if all(np.max(np.abs(z - y)) >= MEMBER_APART for y in taken):
                out.append((z.copy(), float(c), "search"))
                taken.append(z)
                n += 1
    return out


def _cm_at(model, params_list, speeds_kmh, run) -> np.ndarray:
    """Cm of each parameter set at each speed (km/h), NaN where a run diverged."""
    from .rules import DEFAULT_EXTRAPOLATION, simulate_with_rule

    out = np.full((len(params_list), len(speeds_kmh)), np.nan)
    for i, p in enumerate(params_list):
        for j, v in enumerate(speeds_kmh):
            try:
                r = simulate_with_rule(model, p, extrapolation=DEFAULT_EXTRAPOLATION,
                                       **dict(run, speed_mps=kmh_to_mps(v)))
            except Exception:  # a member that cannot run has no Cm
                continue
            if not (r.diverged or r.nonfinite):
                out[i, j] = float(r.max_crush_m)
    return out


def build_ensemble(problem, z_best, best_cost: float, *, model, cases, optimizer: str,
                   seed: int = 0, settings=None, polish_settings=None, seeds: int = 0,
                   profile: bool = True, steps: Sequence[float] = PROFILE_STEPS,
                   max_nfev: int = 12, confidence: float = CONFIDENCE,
                   population: int = POPULATION_MEMBERS,
                   forms: bool | Sequence[Mapping[str, Any]] = FORMS_DEFAULT,
                   calibrate_tests=None) -> dict[str, Any]:
    """The fit file's ``ensemble``, ``ensemble_rule`` and ``ensemble_summary``.

    Parameters
    ----------
    problem : Problem or MultiProblem
        The calibration's problem (its cost is the fit's).
    z_best, best_cost :
        The best box point and its cost.
    model, cases :
        The model and the tests' cases (window, step, filter of each).
    optimizer, seed, settings, polish_settings :
        The calibration's search, rerun with seeds ``seed + 1 ..
        seed + seeds`` for the seed members.
    seeds : int
        Other seeds to run (0: none, the default: the search's own sets
        stand for them).
    profile : bool
        Profile the damping or rate parameters (when the model has free ones).
    steps : sequence of float
        Box offsets of the profile, each direction.
    max_nfev : int
        Iterations of each profile refit.
    confidence : float
        Of the likelihood-ratio threshold.
    population : int
        Most members taken from the search's evaluated sets (0: none).
    forms : bool or sequence of mapping
        Fit the other model forms of :data:`FORM_ALTERNATIVES` (True), none
        (False), or these option sets (each replacing the model's options).
    calibrate_tests : callable, optional
        What calibrates each other form
        (:func:`crashlpm.calibrate.multi.calibrate_tests`, which passes itself);
        without it no other form is fitted.
    """
    from .optimizers import run_optimizer

    t0 = time.perf_counter()
    n0 = problem.counters.nfev
    space = problem.space
    n_eff = 0.0
    for c in cases:
        t = c.ks[0].t
        filt = (c.test.provenance or {}).get("filter")
        n_eff += effective_samples(c.win, float(t[1] - t[0]), filt)
    limit = threshold(best_cost, n_eff, confidence=confidence)
    z_best = np.asarray(z_best, float)
    members: list[tuple[np.ndarray, float, str]] = [(z_best, best_cost, "best")]
    kinds = {s.name: s.kind for s in model.specs}
    group = np.array([kinds.get(n) in PROFILE_KINDS for n in space.free_names], dtype=bool)
    members += _searched(getattr(problem.counters, "archive", None), z_best, limit,
                         int(population))
    if profile and group.any() and group.size > group.sum() and math.isfinite(best_cost):
        members += _profile(problem, z_best, best_cost, limit, group, steps, max_nfev)
    seed_points = []
    for i in range(1, int(seeds) + 1):
        o = run_optimizer(problem, optimizer, seed=int(seed) + i, settings=dict(settings or {}),
                          polish_settings=dict(polish_settings or {}))
        seed_points.append((np.asarray(o.z, float), float(o.cost), int(seed) + i))
        if math.isfinite(o.cost) and o.cost <= limit:
            members.append((np.asarray(o.z, float), float(o.cost), f"seed {int(seed) + i}"))
    P = space.decode(np.vstack([m[0] for m in members]))
    ensemble = [{"parameters": space.as_dict(p), "cost": float(m[1]), "origin": m[2]}
                for p, m in zip(P, members)]
    t_forms = time.perf_counter()
    alts = (_forms(problem, model, cases, optimizer=optimizer, seed=seed, settings=settings,
                   polish_settings=polish_settings, forms=forms,
                   calibrate_tests=calibrate_tests)
            if forms and calibrate_tests is not None and math.isfinite(best_cost) else [])
    for opts, params, cost in alts:
        own = model.options()
        diff = {k: v for k, v in opts.items() if own.get(k, _DEFAULT_OF.get(k)) != v}
        ensemble.append({"parameters": params, "cost": cost, "model_options": opts,
                         "origin": "form " + ",".join(f"{k}={v}" for k, v in diff.items())})
    t_forms = time.perf_counter() - t_forms
    c_min = min([float(best_cost)] + [c for _o, _p, c in alts])
    for m in ensemble:
        m["weight"] = likelihood_weight(float(m["cost"]), c_min, n_eff)
    summary = _summary(model, space, cases[0], best_cost, z_best, seed_points, seed)
    spread = summary.get("seed_cm_spread_m")
    warn = []
    lower = [(c, s) for _z, c, s in seed_points if math.isfinite(c) and c < best_cost / (
        limit / best_cost if best_cost > 0 else 1.0)]
    if lower:
        c, s = min(lower)
        warn.append(f"seed {s} reached a clearly lower cost ({c:.4g} against {best_cost:.4g}): "
                    f"the search did not find the best set; refit with seed {s} or a larger "
                    "search (the central prediction is this fit's own best)")
    if spread is not None and max(spread) > 0.05:
        warn.append(f"the optimizer's seeds disagree: their best sets' Cm differs by up to "
                    f"{100 * max(spread):.1f} cm at "
                    f"{', '.join(f'{v:.4g}' for v in summary['speeds_kmh'])} km/h")
    return {
        "ensemble": ensemble,
        "ensemble_rule": {
            "rule": "likelihood-ratio", "confidence": confidence, "n_eff": n_eff,
            "free_parameters": int(space.dim), "best_cost": float(best_cost),
            "threshold": limit, "factor": limit / best_cost if best_cost > 0 else None,
            "profiled": [n for n, g in zip(space.free_names, group) if g] if profile else [],
            "seeds": [s for *_r, s in seed_points],
            "nfev": int(problem.counters.nfev - n0), "elapsed_s": time.perf_counter() - t0,
            "weight": "(cost_min / cost)^(n_eff / 2)", "weight_min": math.exp(
                -0.5 * chi2_ppf(confidence)),
            # the other model forms, where they were asked for, and their time
            **({"forms": [m["origin"][5:] for m in ensemble
                          if m["origin"].startswith("form ")],
                "forms_elapsed_s": t_forms} if forms else {}),
        },
        "ensemble_summary": summary,
        "ensemble_warnings": warn,
    }


def _summary(model, space, case, best_cost, z_best, seed_points, seed) -> dict[str, Any]:
    """Cm of the best set and of each seed's best at the calibration speed +-15 km/h."""
    v = mps_to_kmh(case.test.speed_mps)
    speeds = [max(5.0, v - 15.0), v, v + 15.0]
    t = case.ks[0].t
    run = dict(mass_kg=case.test.mass_kg, dt=float(t[1] - t[0]), duration=max(0.2, 3 * float(
        case.m_test.get("time_of_max_crush_s") or 0.07)), scheme=case.sim.get("scheme", "verlet"))
    for k in ("mass2_kg", "speed2_mps"):
        if k in case.sim:
            run[k] = case.sim[k]
    pts = [(z_best, best_cost, int(seed))] + list(seed_points)
    params = [space.as_dict(p) for p in space.decode(np.vstack([p[0] for p in pts]))]
    cm = _cm_at(model, params, speeds, run)
    out: dict[str, Any] = {
        "speeds_kmh": speeds,
        "seeds": [p[2] for p in pts],
        "seed_costs": [p[1] for p in pts],
        "seed_cm_m": [[None if not math.isfinite(x) else float(x) for x in row] for row in cm],
    }
    if len(pts) > 1:
        spread = np.nanmax(cm, axis=0) - np.nanmin(cm, axis=0)
        out["seed_cm_spread_m"] = [None if not math.isfinite(x) else float(x) for x in spread]
        if any(x is None for x in out["seed_cm_spread_m"]):
            out["seed_cm_spread_m"] = [x or 0.0 for x in out["seed_cm_spread_m"]]
    return out
