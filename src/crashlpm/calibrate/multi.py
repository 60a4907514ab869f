"""One model for several tests of one design: the summed problem and its calibration.

Tests of one vehicle design at other speeds or masses share one parameter
set. Each test keeps its own :class:`~crashlpm.calibrate.problem.Problem`
(its pulse, window, mass and speed); :class:`MultiProblem` sums their costs,
each test one batched kernel call per population, so that every optimizer
sees one problem, ``(n_pop, dim) -> (n_pop,)``.

The piecewise lines end at the largest test (``x3`` = the largest Cm and
``v3`` = the largest v0 of the tests, so that no test runs beyond them) and
the default bounds are the union of each test's. :func:`calibrate_tests`
is what :func:`crashlpm.calibrate` and
:func:`~crashlpm.calibrate.fit.calibrate_pulses` run, for one test as for
several.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..signals.integrate import Kinematics
from ..units import mps_to_kmh
from . import defaults as _defaults
from . import records as _rec
from .defaults import DEFAULT_OBJECTIVE, DEFAULT_OPTIMIZER
from .fitfile import RANGE_TOLERANCE
from .objectives import Objective, resolve_window
from .optimizers import run_optimizer
from .problem import Counters, Problem
from .records import _check_pulses, _iso18571, _quality, _thin, _warnings, pulse_record
from .result import FIT_FORMAT, Fit, run_settings, status_of
from .space import ParameterSpace, default_bounds

__all__ = ["MultiProblem", "calibrate_tests", "TestPulses"]


@dataclass(frozen=True)
class TestPulses:
    """One test as calibration takes it: its conditioned kinematics and conditions."""

    __test__ = False   # a crash test, not a pytest class

    pulses: tuple[Kinematics, ...]
    mass_kg: float
    speed_mps: float
    mass2_kg: float | None = None
    speed2_mps: float | None = None
    static_crush_m: float | None = None
    provenance: Mapping[str, Any] | None = None
    fixed: Mapping[str, float] | None = None
    #: what the checks of its channels found (:mod:`crashlpm.calibrate.data_checks`)
    warnings: tuple[str, ...] = ()


class MultiProblem:
    """The sum of several tests' problems over one parameter space.

    Parameters
    ----------
    problems : sequence of Problem
        One per test, all over the same :class:`ParameterSpace`.
    weights : sequence of float, optional
        Weight of each test's cost (default 1 each).
    """

    def __init__(self, problems: Sequence[Problem], weights: Sequence[float] | None = None):
        self.problems = list(problems)
        if not self.problems:
            raise InputError("a calibration needs at least one test")
        w = [1.0] * len(self.problems) if weights is None else [float(x) for x in weights]
        if len(w) != len(self.problems) or any(not (math.isfinite(x) and x > 0) for x in w):
            raise InputError(f"test weights: expected {len(self.problems)} positive numbers, "
                             f"got {list(weights or [])}")
        self.weights = np.asarray(w, dtype=float)
        first = self.problems[0]
        self.space = first.space
        self.objective = first.objective
        self.reference = first.reference
        self.model = first.model
        self.counters = Counters()
        self.progress = None

    @property
    def dim(self) -> int:
        return self.space.dim

    def _sync(self, n: int, seconds: float, costs: np.ndarray | None = None) -> None:
        c = self.counters
        c.nfev += n
        c.calls += 1
        c.kernel_s += seconds
        c.penalised = max(p.counters.penalised for p in self.problems)
        c.nonfinite = max(p.counters.nonfinite for p in self.problems)
        c.unstable = max(p.counters.unstable for p in self.problems)
        if costs is not None and costs.size:
            j = int(np.argmin(costs))
            if costs[j] < c.best:
                c.best = float(costs[j])
        c.history.append((c.nfev, c.best))
        if self.progress is not None:
            self.progress(c)

    def per_test_cost(self, Z) -> np.ndarray:
        """Each test's own (unweighted) cost of box points ``Z``: ``(n_tests, n)``."""
        return np.vstack([p.cost(Z) for p in self.problems])

    def cost(self, Z) -> np.ndarray:
        """Weighted sum of the tests' costs of box points ``Z`` (n, dim) -> (n,)."""
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        t0 = time.perf_counter()
        costs = self.weights @ self.per_test_cost(Z)
        costs = np.where(np.isnan(costs), np.inf, costs)
        self._sync(Z.shape[0], time.perf_counter() - t0, costs)
        return costs

    def residuals(self, Z) -> np.ndarray:
        """The tests' residuals side by side, each scaled by the root of its weight."""
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        t0 = time.perf_counter()
        parts = [math.sqrt(w) * p.residuals(Z) for w, p in zip(self.weights, self.problems)]
        self._sync(Z.shape[0], time.perf_counter() - t0)
        return np.concatenate(parts, axis=1)


def _as_test(obj) -> TestPulses:
    if isinstance(obj, TestPulses):
        return obj
    if isinstance(obj, Mapping):  # a prepare_fit dict
        return TestPulses(pulses=tuple(obj["pulses"]), mass_kg=float(obj["mass_kg"]),
                          speed_mps=float(obj["speed_mps"]), mass2_kg=obj.get("mass2_kg"),
                          speed2_mps=obj.get("speed2_mps"),
                          static_crush_m=obj.get("static_crush_m"),
                          provenance=obj.get("provenance"), fixed=obj.get("fixed"),
                          warnings=tuple(obj.get("warnings") or ()))
    raise InputError(f"expected a test's kinematics and conditions, got {type(obj).__name__}")


@dataclass
class _Case:
    test: TestPulses
    ks: list
    m_test: dict
    win: tuple
    ref: Any
    sim: dict
    #: a two-vehicle test's mutual crush, momentum and plausibility checks
    pair: Any = None


def _case(test: TestPulses, model, window, scheme, extrapolation) -> _Case:
    from ..models.base import Reference

    ks = list(test.pulses)
    if not ks:
        raise InputError("calibrate needs the test's kinematics")
    _check_pulses(ks)
    t = ks[0].t
    for k in ks[1:]:
        if k.t.size != t.size or not np.allclose(k.t, t, rtol=0, atol=1e-9):
            raise InputError("the bodies' signals must share one time grid from contact")
    pair = _rec._pair_test(model, ks, test.mass_kg, test.mass2_kg, test.speed_mps,
                           test.speed2_mps)
    m_test = (_rec._metrics(ks[0], test.speed_mps, static_crush_m=test.static_crush_m)
              if pair is None else pair.bullet)
    tm = m_test.get("time_of_max_crush_s")
    if pair is not None and not (tm is not None and np.isfinite(tm)) \
            and window == _defaults.DEFAULT_WINDOW:
        window = "contact-end"  # the closing speed never reaches zero in the record
    win = resolve_window(window, t_end=float(t[-1]), tm=tm)
    n_use = min(t.size, int(np.searchsorted(t, win[1] + 1e-12)) + 1)
    ref = Reference.from_arrays(
        t[:n_use], a=np.vstack([k.a[:n_use] for k in ks]),
        v=np.vstack([k.v[:n_use] for k in ks]), x=np.vstack([k.x[:n_use] for k in ks]),
        window=win)
    sim = dict(run_settings(model, mass_kg=test.mass_kg, speed_mps=test.speed_mps,
                            mass2_kg=test.mass2_kg, speed2_mps=test.speed2_mps),
               scheme=scheme, extrapolation=extrapolation)
    return _Case(test=test, ks=ks, m_test=m_test, win=win, ref=ref, sim=sim, pair=pair)


def _crush(case: _Case) -> float:
    cm = case.m_test.get("max_crush_m")
    return cm if cm is not None and math.isfinite(cm) else float(np.max(case.ks[0].x))


def _shared_space(model, cases: list[_Case], bounds, fixed, free_line_ends) -> ParameterSpace:
    """One space for every test: line ends at the largest test, the union of the bounds."""
    big_x = max(_crush(c) for c in cases)
    big_v = max(c.test.speed_mps for c in cases)
    fixed_all: dict[str, float] = {}
    if not free_line_ends:
        for s in model.specs:
            if s.end_of is None or s.name.rstrip("0123456789") not in ("x", "v"):
                continue
            fixed_all[s.name] = float(big_x if s.end_of == "max_crush" else big_v)
    if not free_line_ends and callable(getattr(model, "line_ends", None)):
        # a family that fixes its lines' ends itself (two vehicles: each car's share)
        fixed_all.update(model.line_ends(
            mutual_crush_m=big_x,
            closing_speed_mps=max(c.test.speed_mps + (c.test.speed2_mps or 0.0) for c in cases)))
    if all(c.test.static_crush_m is None for c in cases) and callable(
            getattr(model, "fixed_without_static_crush", None)):
        # no measured set: the model's own choice for what only the set decides
        fixed_all.update(model.fixed_without_static_crush())
    for c in cases:  # the restraint's ends of each test (occupant): the largest
        for k, v in dict(c.test.fixed or {}).items():
            fixed_all[k] = max(float(v), fixed_all.get(k, -math.inf))
    fixed_all.update(dict(fixed or {}))
    auto: dict[str, tuple[float, float]] = {}
    for c in cases:
        b = default_bounds(model.specs, mass_kg=c.test.mass_kg, speed_mps=c.test.speed_mps,
                           crush_m=max(_crush(c), 1e-3))
        for k, (lo, hi) in b.items():
            a = auto.get(k)
            auto[k] = (lo, hi) if a is None else (min(a[0], lo), max(a[1], hi))
    merged: dict[str, Any] = {k: v for k, v in auto.items() if k not in fixed_all}
    merged.update(dict(bounds or {}))
    for k in fixed_all:
        merged.pop(k, None)
    return ParameterSpace(model.specs, bounds=merged, fixed=fixed_all)


def _test_record(model, case: _Case, params: Mapping[str, float], cost: float) -> dict:
    """One test's entry of the fit file, and the run behind it."""
    t = case.ks[0].t
    full = model.simulate(params, time=t, step_check="flag", **case.sim)
    vk = Kinematics(t=t, a=full.bodies[0].a, v=full.bodies[0].v, x=full.bodies[0].x)
    ok = not (full.nonfinite or full.diverged)
    one = {"x": full.bodies[0].x, "force_n": full.bodies[0].force} \
        if len(model.body_names) == 1 else {}
    m_model = _rec._metrics(vk, case.test.speed_mps, **one) if ok else {}
    if ok and hasattr(model, "crush_work"):  # a front's table and rate law: their shares
        m_model.update(model.crush_work(params, full.bodies[0].x, full.bodies[0].v).to_dict())
    m_model2 = None
    if ok and len(full.bodies) > 1:
        from ..analysis import run_metrics

        if case.pair is not None:  # mutual crush, each car in its own frame
            m_model, m_model2 = run_metrics(full)
        else:  # barrier force, engine strike
            m_model = {**m_model, **{k: v for k, v in run_metrics(full)[0].items()
                                     if m_model.get(k) is None}}
    prov = dict(case.test.provenance or {})
    rec: dict[str, Any] = {
        "path": prov.get("path"), "channel": prov.get("channel"),
        "mass_kg": float(case.test.mass_kg), "speed_kmh": mps_to_kmh(case.test.speed_mps),
        "window_s": list(case.win), "metrics_test": case.m_test, "metrics_model": m_model,
        "cost": float(cost),
        "iso18571": _iso18571(case.ks[0], vk.a, case.m_test.get("time_of_max_crush_s"))
        if ok else None,
    }
    if prov.get("average") is not None:  # an averaged channel: its spread, per test
        rec["average"] = prov["average"]
    return {"record": rec, "full": full, "ok": ok, "vk": vk, "metrics_model2": m_model2}


def _range(cases: list[_Case]) -> dict[str, list[float]]:
    v = [mps_to_kmh(c.test.speed_mps) for c in cases]
    m = [c.test.mass_kg for c in cases]
    tol = RANGE_TOLERANCE
    return {"speed_kmh": [min(v) * (1 - tol), max(v) * (1 + tol)],
            "mass_kg": [min(m) * (1 - tol), max(m) * (1 + tol)]}


def calibrate_tests(
    tests: Sequence[TestPulses | Mapping[str, Any]],
    model,
    *,
    test_weights: Sequence[float] | None = None,
    objective: str | Objective = DEFAULT_OBJECTIVE,
    weights: Mapping[str, float] | None = None,
    window: str | tuple[float, float] | None = None,
    optimizer: str = DEFAULT_OPTIMIZER,
    seed: int = 0,
    settings: Mapping[str, Any] | None = None,
    polish_settings: Mapping[str, Any] | None = None,
    bounds: Mapping[str, Sequence[float]] | None = None,
    fixed: Mapping[str, float] | None = None,
    free_line_ends: bool = False,
    scheme: str = "verlet",
    extrapolation: str = "linear",
    progress: Callable[[Any], None] | None = None,
    ensemble: bool | Mapping[str, Any] = True,
) -> Fit:
    """Calibrate one parameter set of ``model`` to every test of ``tests``.

    The objective is the sum of the tests' objectives (each weighted by
    ``test_weights``, default 1). The fit's top-level keys (mass, speed,
    metrics, pulse, provenance) are the first test's, ``cost`` the summed
    objective, ``tests`` has one entry per test and ``calibrated_range``
    spans them all. ``ensemble`` (default on; a mapping gives its options,
    see :func:`crashlpm.calibrate.ensemble.build_ensemble`) keeps the
    parameter sets nearly as good as the best. The other arguments are those
    of :func:`~crashlpm.calibrate.fit.calibrate_pulses`.
    """
    from .ensemble import build_ensemble
    from .request import default_window

    items = [_as_test(t) for t in tests]
    if not items:
        raise InputError("calibrate needs at least one test")
    obj = objective if isinstance(objective, Objective) else Objective(
        name=objective, weights=dict(weights or {}))
    if window is None:
        window = default_window(model)
    cases = [_case(t, model, window, scheme, extrapolation) for t in items]
    space = _shared_space(model, cases, bounds, fixed, free_line_ends)
    problems = [Problem(model, c.ref, space, obj, c.sim, static_crush_m=c.test.static_crush_m)
                for c in cases]
    problem = problems[0] if len(problems) == 1 and test_weights is None \
        else MultiProblem(problems, test_weights)
    if progress is not None:
        problem.progress = progress
    settings = _family_settings(model, optimizer, settings)
    polish_settings = _family_settings(model, optimizer, polish_settings, polish=True)
    start = time.perf_counter()
    out = run_optimizer(problem, optimizer, seed=seed, settings=dict(settings or {}),
                        polish_settings=dict(polish_settings or {}))
    elapsed = time.perf_counter() - start
    kernel_s = problem.counters.kernel_s
    best = space.decode(out.z[None])[0]
    params = space.as_dict(best)
    problem.progress = None  # the caller's progress follows the calibration's own search
    for p in problems:
        p.progress = None
    # one test: its cost is the search's own; several: each test's part of the sum
    each = ([float(out.cost)] if len(problems) == 1 and problem is problems[0]
            else [float(p.cost(out.z[None])[0]) for p in problems])
    runs = [_test_record(model, c, params, cst) for c, cst in zip(cases, each)]
    for c, r in zip(cases[1:], runs[1:]):  # the first test's pulse is the file's test_pulse
        r["record"]["test_pulse"] = pulse_record(c.ks[0])
    first, run0 = cases[0], runs[0]
    status = opt_status = status_of(out.termination, float(out.cost))
    message = out.message
    bad = [r for r in runs if not r["ok"]]
    if bad and status != -1:
        # the best set's run over the whole record diverged (crush past the
        # limit, energy gained, an unstable step) or went non-finite: the
        # model has no metrics and the fit is no use whatever its cost, which
        # covers only the window. A stiffness or damping clamped at zero
        # (``unphysical``) does not count: piecewise fits that reproduce their
        # pulse to 2 % touch the clamp routinely.
        full = bad[0]["full"]
        why = "; ".join(n for n in full.notes if "clamped" not in n) or "the run diverged"
        status = -1
        message = (f"the best parameter set's run over the whole record is not usable: "
                   f"{why} (optimizer: {out.message})")
    m1, v1 = first.test.mass_kg, first.test.speed_mps
    data: dict[str, Any] = {
        "crashlpm_fit": FIT_FORMAT, "crashlpm_version": __version__, "model": model.name,
        "model_options": model.options(), "parameters": params,
        "units": {s.name: s.unit for s in model.specs}, "objective": obj.to_dict(),
        "window_s": list(first.win), "cost": float(out.cost), "optimizer": optimizer,
        "optimizer_settings": [st["settings"] for st in out.stages], "seed": int(seed),
        "nfev": int(out.nfev), "generations": int(out.nit), "elapsed_s": elapsed,
        "kernel_s": kernel_s, "overhead_s": max(0.0, elapsed - kernel_s),
        "termination": out.termination, "message": message, "status": status,
        "success": status == 0, "mass_kg": float(m1), "speed_kmh": mps_to_kmh(v1),
        "scheme": scheme, "extrapolation": extrapolation, "calibrated_range": _range(cases),
        "metrics_test": first.m_test, "metrics_model": run0["record"]["metrics_model"],
        "quality": _quality(first.ks[0], run0["full"], first.win)
        if run0["record"]["metrics_model"] else None,
        "warnings": list(dict.fromkeys(w for t in items for w in t.warnings))
        + _warnings(space, params, opt_status, out.termination)
        + ([message] if status == -1 and opt_status != -1 else []),
        "iso18571": run0["record"]["iso18571"],
        "history": _thin(out.history),
        "stages": [{k: v for k, v in st.items() if k != "settings"} for st in out.stages],
        "space": space.to_dict(), "provenance": dict(first.test.provenance or {}),
        "test_pulse": pulse_record(first.ks[0]),
    }
    _second_body(data, first, run0)
    full0 = run0["full"]
    if callable(getattr(model, "slack_of", None)) and len(first.ks) > 1 \
            and len(full0.bodies) > 1 and run0["ok"]:  # a restrained occupant
        data["occupant"] = _rec._occupant_metrics(first.ks, full0, first.ks[0].t,
                                                  model.slack_of(params))
    if callable(getattr(model, "modes", None)) and first.test.mass2_kg is not None:
        data["modes"] = model.modes(params, mass_kg=float(m1),
                                    mass2_kg=float(first.test.mass2_kg))
    data.update({"dt_s": float(first.ks[0].t[1] - first.ks[0].t[0]),
                 "penalised_sets": int(problem.counters.penalised),
                 "unstable_step_sets": int(problem.counters.unstable)})
    data["tests"] = [r["record"] for r in runs]
    if len(cases) > 1:
        data["test_weights"] = [float(w) for w in (test_weights or [1.0] * len(cases))]
    if ensemble:
        opts = dict(ensemble) if isinstance(ensemble, Mapping) else {}
        ens = build_ensemble(problem, out.z, float(out.cost), model=model, cases=cases,
                             optimizer=optimizer, seed=seed, settings=settings,
                             polish_settings=polish_settings, calibrate_tests=calibrate_tests,
                             **opts)
        data.update(ens)
        data["warnings"] = data["warnings"] + ens.get("ensemble_warnings", [])
        data.pop("ensemble_warnings", None)
    return Fit.from_dict(data)


def _family_settings(model, optimizer: str, settings, *, polish: bool = False
                     ) -> dict[str, Any]:
    """``settings`` with the model family's own defaults (``model.fit_settings``) for
    ``optimizer`` added where neither spelling of the key is given. A two-stage
    optimizer (``de+lsq``) takes the family's defaults of its global stage (``de``):
    ``settings`` are that stage's; with ``polish`` they are its polish's (``lsq``;
    none for a one-stage optimizer)."""
    from .optimizers import parse_optimizer
    from .settings import DEPRECATED

    family = getattr(model, "fit_settings", None) or {}
    first, second = parse_optimizer(optimizer)
    optimizer = second if polish else first
    out = dict(settings or {})
    if optimizer is None:
        return out
    old = {new: o for o, new in DEPRECATED.get(optimizer, {}).items()}
    for k, v in family.get(optimizer, {}).items():
        if k not in out and old.get(k) not in out:
            out[k] = v
    return out


def _second_body(data: dict, first: _Case, run0: dict) -> None:
    t = first.test
    if t.mass2_kg is not None:
        data["mass2_kg"] = float(t.mass2_kg)
    if t.speed2_mps is not None:
        data["speed2_kmh"] = mps_to_kmh(t.speed2_mps)
    ks, full = first.ks, run0["full"]
    if first.pair is not None:
        data["metrics_test2"] = first.pair.target
        data["metrics_model2"] = run0["metrics_model2"] or {}
        data["test_pulse2"] = pulse_record(ks[1])
        data["warnings"] = list(first.pair.warnings) + list(data.get("warnings") or [])
        data["momentum_ratio_test"] = first.pair.momentum_ratio
    elif len(ks) > 1 and len(full.bodies) > 1:
        v2 = float(ks[1].v[0])
        if v2 > 0:
            data["metrics_test2"] = _rec._metrics(ks[1], v2)
            b = full.bodies[1]
            data["metrics_model2"] = _rec._metrics(Kinematics(t=ks[1].t, a=b.a, v=b.v, x=b.x), v2) \
                if run0["ok"] else {}
        data["test_pulse2"] = pulse_record(ks[1])
