"""The model front door: parameters in, responses or objective sums out.

Every model is a frozen value (its options fixed at construction) with one
declaration of its parameters and three run methods that share one
compiled kernel:

``simulate(params, ...)``
    one run, a :class:`~crashlpm.models.results.SimulationResult`
    (a batch of one: the same compiled loop as the population);
``simulate_batch(P, ...)``
    a population ``(n_sets, n_params)`` to full responses ``(n_sets,
    n_bodies, n_samples)``;
``objective(P, reference, ...)`` / ``evaluator(reference, ...)(P)``
    a population to objective sums evaluated inside the kernel, without
    materialising any ``(n_sets, n_samples)`` array (calibration's path;
    :class:`~crashlpm.models.objective.Reference` holds the test).

Every run flags each set instead of raising: ``diverged`` (crush beyond
``crush_limit_m``, more kinetic energy at the end than at the start,
non-finite, or a step beyond the scheme's stability limit for the stiffness
and damping the run met), ``nonfinite`` (NaN/inf) and ``unphysical``
(stiffness or damping below zero while in contact, clamped at zero).

The step guard (:mod:`crashlpm.models.stability`): after every run the
sets whose step was beyond the scheme's stability limit for the tangent
stiffness and damping over the range they met are flagged ``unstable`` and
``diverged``. ``simulate`` (one set: a user's explicit input) raises
:class:`~crashlpm.errors.ParameterError` instead, naming ``dt``, the limit
and the parameter behind it, before any result exists
(``step_check="error"``, its default); ``simulate_batch`` (populations:
calibration, predictions, studies) flags (``step_check="flag"``, its
default) so that one bad set never stops the others. Calibration's costs
make flagged sets ``inf``. :meth:`Model.step_limit` gives the limit before
running, over the expected crush.

Integration schemes (``scheme=``):

``"euler-seed"``
    Munyazikwiye et al.'s explicit Euler, exactly Munyazikwiye et al. 2018, Eqs. 3-4:
    ``v(i+1) = v(i) + a(i) dt``, ``x(i+1) = x(i) + v(i) dt``. First order.
``"verlet"`` (default)
    velocity Verlet with a velocity predictor for the damper:
    ``x(i+1) = x + v dt + a dt^2/2``, ``a(i+1) = f(x(i+1), v + a dt)``,
    ``v(i+1) = v + (a + a(i+1)) dt/2``. Second order, one force evaluation
    per step like Euler (so calibration costs the same), symplectic for the
    undamped spring (the energy error stays bounded instead of drifting),
    and at the 10 kHz sample step of a crash test its error against the
    closed-form linear solution is below 1e-5. The default for these
    reasons.
``"rk4"``
    classical Runge-Kutta, fourth order, four force evaluations per step:
    the reference for checks.

The step is the reference's sample step (``objective``) or ``dt`` (default
1e-4 s, the 10 kHz of Munyazikwiye et al.'s and NHTSA's records).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError, ParameterError
from .checks import (
    DEFAULT_DT,
    DEFAULT_DURATION,
    SCHEMES,
    STEP_CHECKS,
    _check_limit,
    _check_step_mode,
    _per_set,
    scheme_code,
    time_grid,
)
from .objective import ObjectiveEvaluator, Reference
from .params import ParameterSpec, parameter_dict, parameter_matrix, parameter_vector
from .results import BatchResult, ObjectiveTerms, SimulationResult
from .runspec import DEFAULT_CRUSH_LIMIT, DEFAULT_SCHEME
from .stability import StepLimit, stable_step

__all__ = [
    "Model",
    "Reference",
    "ObjectiveEvaluator",
    "SCHEMES",
    "DEFAULT_SCHEME",
    "CONTACTS",
    "DEFAULT_DT",
    "DEFAULT_DURATION",
    "DEFAULT_CRUSH_LIMIT",
    "time_grid",
    "STEP_CHECKS",
]

#: contact rules of the barrier element
CONTACTS = ("compression", "bilateral")


@dataclass(frozen=True, eq=False)
class Prepared:
    """Kernel inputs of a population (model specific ``args``)."""

    n_sets: int
    masses: np.ndarray   # (n_sets, n_bodies), kg
    speeds: np.ndarray   # (n_sets, n_bodies), m/s
    args: dict


class Model:
    """Base of every model; subclasses are frozen dataclasses of their options."""

    name: ClassVar[str] = ""
    body_names: ClassVar[tuple[str, ...]] = ("vehicle",)
    #: what mass2/speed2 mean, or None for one-mass models
    second_mass: ClassVar[str | None] = None
    second_speed: ClassVar[bool] = False

    # -- parameters -------------------------------------------------------------------
    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        raise NotImplementedError

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.specs)

    @property
    def n_params(self) -> int:
        return len(self.specs)

    def options(self) -> dict[str, Any]:
        """The model's options, as given to :func:`~crashlpm.models.get_model`."""
        raise NotImplementedError

    def vector(self, params, *, source: str | None = None) -> np.ndarray:
        """Check ``{name: value}`` and order it as the model's vector."""
        return parameter_vector(self.specs, params, model=self.name, source=source)

    def matrix(self, params) -> np.ndarray:
        """A population ``(n_sets, n_params)`` from arrays or mappings."""
        return parameter_matrix(self.specs, params, model=self.name)

    def as_dict(self, vector) -> dict[str, float]:
        return parameter_dict(self.specs, vector)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Default calibration bounds ``(lower, upper)``, SI."""
        return (np.array([s.lower for s in self.specs]), np.array([s.upper for s in self.specs]))

    def typical(self) -> dict[str, float]:
        """A plausible passenger-car parameter set (not a calibration result)."""
        return {s.name: s.typical for s in self.specs}

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.name, "options": self.options(),
                "bodies": list(self.body_names),
                "parameters": [s.to_dict() for s in self.specs]}

    # -- runs -------------------------------------------------------------------------
    def simulate(self, params, *, mass_kg, speed_mps, mass2_kg=None, speed2_mps=None,
                 time=None, dt=None, duration=None, scheme: str = DEFAULT_SCHEME,
                 extrapolation: str = "linear",
                 crush_limit_m: float = DEFAULT_CRUSH_LIMIT,
                 step_check: str = "error") -> SimulationResult:
        """One run (a batch of one). See :meth:`simulate_batch`; here ``step_check``
        defaults to ``"error"``: a step beyond the stability limit raises
        :class:`~crashlpm.errors.ParameterError` naming ``dt``, the limit and
        the parameter behind it."""
        P = self.matrix(params)
        if P.shape[0] != 1:
            raise ParameterError(f"simulate takes one parameter set, got {P.shape[0]}")
        return self.simulate_batch(
            P, mass_kg=mass_kg, speed_mps=speed_mps, mass2_kg=mass2_kg,
            speed2_mps=speed2_mps, time=time, dt=dt, duration=duration, scheme=scheme,
            extrapolation=extrapolation, crush_limit_m=crush_limit_m,
            step_check=step_check).result(0)

    def simulate_batch(self, params, *, mass_kg, speed_mps, mass2_kg=None, speed2_mps=None,
                       time=None, dt=None, duration=None, scheme: str = DEFAULT_SCHEME,
                       extrapolation: str = "linear",
                       crush_limit_m: float = DEFAULT_CRUSH_LIMIT,
                       step_check: str = "flag") -> BatchResult:
        """Full responses of a population.

        Parameters
        ----------
        params : array_like (n_sets, n_params), mapping or list of mappings
        mass_kg, speed_mps : float or array (n_sets,)
            Mass (kg) and impact speed (m/s) of the first body.
        mass2_kg, speed2_mps : float or array, optional
            Second body's mass and speed, for the models that have one.
        time : array_like, optional
            Uniform sample times from 0, s (a test's grid); or ``dt`` (s,
            default 1e-4) and ``duration`` (s, default 0.2).
        scheme : {"verlet", "euler-seed", "rk4"}
        extrapolation : {"linear", "hold"}
            Beyond the piecewise lines' ends: continue the end segments
            (Munyazikwiye et al. 2018, Eq. 6) or hold the end values.
        crush_limit_m : float
            Crush beyond which a set is flagged diverged, m.
        step_check : {"flag", "error"}
            What to do with a set whose step was beyond the scheme's
            stability limit over the range it met: flag it ``unstable`` and
            ``diverged`` (default), or raise
            :class:`~crashlpm.errors.ParameterError` (``simulate``'s default).

        Raises
        ------
        ParameterError
            for parameters that are missing, non-finite or out of sign, and
            (``step_check="error"``) a step beyond the stability limit,
            naming the set, ``dt``, the limit and the parameter behind it.
        InputError
            for a non-positive or non-finite mass, speed, step or duration.
        """
        code = scheme_code(scheme)
        _check_step_mode(step_check)
        _check_limit(crush_limit_m)
        dtv, n = time_grid(time=time, dt=dt, duration=duration)
        P = self.matrix(params)
        prep = self._prepare_all(P, mass_kg, speed_mps, mass2_kg, speed2_mps, extrapolation)
        nb = len(self.body_names)
        ref = np.zeros((nb, 3, n))
        wts = np.zeros((nb, n))
        out, terms, track = self._kernel(prep, ref, wts, code, dtv, n, True, 4)
        t = np.arange(n) * dtv
        x, v, a, f, extra = self._responses(prep, out, t)
        last = out[:, -1]
        flags = self._flags(last, terms, track, crush_limit_m, self._energy_ratio(prep, last))
        after = self._step_limit(prep, dtv, scheme, (last, track), crush_limit_m, P)
        if step_check == "error" and after.unstable.any():
            j = int(np.argmax(after.unstable))
            raise ParameterError(after.message(j, single=P.shape[0] == 1))
        flags["diverged"] = flags["diverged"] | after.unstable
        return BatchResult(
            model=self.name, options=self.options(), parameter_names=self.parameter_names,
            parameters=P, body_names=self.body_names, masses_kg=prep.masses,
            speeds_mps=prep.speeds, t=t, x=x, v=v, a=a, force=f, extra=extra,
            scheme=scheme, dt_s=dtv, extrapolation=extrapolation, **flags,
            unstable=after.unstable, step_limit_s=after.limit_s)

    def step_limit(self, params, *, mass_kg, speed_mps, mass2_kg=None, speed2_mps=None,
                   time=None, dt=None, scheme: str = DEFAULT_SCHEME,
                   extrapolation: str = "linear",
                   crush_limit_m: float = DEFAULT_CRUSH_LIMIT) -> StepLimit:
        """Largest stable step of each set, before running.

        The tangent stiffness and damping of every element over the expected
        range (crush up to the energy bound: the spring alone storing all the
        kinetic energy; speed ``0..v0``) give the highest natural frequency
        ``omega`` and damping rate ``gamma = c/m``, and the limit
        ``2 / (gamma + sqrt(omega^2 + gamma^2))`` of velocity Verlet (see
        :mod:`crashlpm.models.stability` for each scheme).

        Parameters are those of :meth:`simulate_batch`; ``dt`` (or ``time``)
        is the step checked (default 1e-4 s).

        Returns
        -------
        StepLimit
            ``limit_s``, ``omega_rad_s``, ``rate_1_s`` per set, ``unstable``
            and ``message(j)``.
        """
        scheme_code(scheme)
        _check_limit(crush_limit_m)
        if time is not None:
            dtv, _ = time_grid(time=time)
        else:
            dtv = DEFAULT_DT if dt is None else dt
            if not (isinstance(dtv, (int, float)) and math.isfinite(dtv) and dtv > 0):
                raise InputError(f"dt must be a positive number of seconds, got {dtv!r}")
        P = self.matrix(params)
        prep = self._prepare_all(P, mass_kg, speed_mps, mass2_kg, speed2_mps, extrapolation)
        return self._step_limit(prep, float(dtv), scheme, None, crush_limit_m, P)

    def _step_limit(self, prep, dt: float, scheme: str, run, crush_limit_m: float,
                    P=None) -> StepLimit:
        """:class:`StepLimit` of a prepared population: ``run = None`` for the
        expected range, or ``(last state, track)`` of a kernel call."""
        w2, rate, parts = self._step_rates(prep, run, crush_limit_m)
        omega = np.sqrt(w2)
        return StepLimit(dt_s=float(dt), scheme=scheme, limit_s=stable_step(omega, rate, scheme),
                         omega_rad_s=omega, rate_1_s=rate,
                         basis="expected" if run is None else "run", parts_fn=parts,
                         parameters=P)

    def objective(self, params, reference: Reference, *, mass_kg, speed_mps, mass2_kg=None,
                  speed2_mps=None, scheme: str = DEFAULT_SCHEME,
                  extrapolation: str = "linear", crush_limit_m: float = DEFAULT_CRUSH_LIMIT,
                  terms: str = "all") -> ObjectiveTerms:
        """Objective sums of a population against ``reference``, inside the kernel.

        The step is the reference's sample step; no ``(n_sets, n_samples)``
        array is made. ``terms="sae_a"`` computes only ``sum w|a_ref - a|``
        (Munyazikwiye et al. 2018, Eq. 7; the other sums are then zero), ``"all"`` every sum
        of :class:`~crashlpm.models.results.ObjectiveTerms`. For repeated
        calls (calibration) use :meth:`evaluator`.
        """
        return self.evaluator(
            reference, mass_kg=mass_kg, speed_mps=speed_mps, mass2_kg=mass2_kg,
            speed2_mps=speed2_mps, scheme=scheme, extrapolation=extrapolation,
            crush_limit_m=crush_limit_m, terms=terms)(params)

    def evaluator(self, reference: Reference, *, mass_kg, speed_mps, mass2_kg=None,
                  speed2_mps=None, scheme: str = DEFAULT_SCHEME,
                  extrapolation: str = "linear", crush_limit_m: float = DEFAULT_CRUSH_LIMIT,
                  terms: str = "all") -> ObjectiveEvaluator:
        """A callable ``P (n_sets, n_params) -> ObjectiveTerms`` with everything
        but the parameters checked and packed once (pymoo's population view)."""
        return ObjectiveEvaluator(self, reference, mass_kg=mass_kg, speed_mps=speed_mps,
                                  mass2_kg=mass2_kg, speed2_mps=speed2_mps, scheme=scheme,
                                  extrapolation=extrapolation, crush_limit_m=crush_limit_m,
                                  terms=terms)

    # -- shared machinery -------------------------------------------------------------
    def _prepare_all(self, P, mass_kg, speed_mps, mass2_kg, speed2_mps, extrapolation,
                     cache: dict | None = None):
        ns = P.shape[0]
        if ns == 0:
            raise ParameterError("empty parameter population")
        if cache is not None and ns in cache:
            return self._prepare(P, *cache[ns], extrapolation)
        m1 = _per_set(mass_kg, ns, "mass_kg", mass=True)
        v1 = _per_set(speed_mps, ns, "speed_mps", positive=self.second_speed is False)
        if self.second_mass is None:
            if mass2_kg is not None or speed2_mps is not None:
                raise InputError(f"model {self.name!r} has one mass: mass2/speed2 do not apply")
            m2 = v2 = None
        else:
            if mass2_kg is None:
                raise InputError(f"model {self.name!r} needs mass2_kg ({self.second_mass})")
            m2 = _per_set(mass2_kg, ns, "mass2_kg", mass=True)
            if speed2_mps is not None and not self.second_speed:
                raise InputError(f"model {self.name!r}: speed2 does not apply "
                                 "(both bodies start at the impact speed)")
            v2 = None if speed2_mps is None else _per_set(speed2_mps, ns, "speed2_mps",
                                                         positive=False)
        if cache is not None:
            cache[ns] = (m1, v1, m2, v2)
        return self._prepare(P, m1, v1, m2, v2, extrapolation)

    @staticmethod
    def _flags(last, terms, track, crush_limit_m, energy_ratio) -> dict:
        _check_limit(crush_limit_m)
        nonfinite = ~np.isfinite(last).all(axis=0) | ~np.isfinite(terms).all(axis=(0, 1))
        nonfinite |= ~np.isfinite(track[0])
        xmax = track[0].copy()
        # a passive model cannot end with more kinetic energy than it started with
        with np.errstate(invalid="ignore", over="ignore"):
            gained = ~(energy_ratio <= 1.1)
        diverged = nonfinite | (xmax > crush_limit_m) | gained
        unphysical = track[1] < 0
        return {"diverged": diverged, "nonfinite": nonfinite, "unphysical": unphysical,
                "max_crush_m": xmax}

    # -- model hooks ------------------------------------------------------------------
    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        raise NotImplementedError

    def _kernel(self, prep: Prepared, ref, wts, code, dt, n, store, nterm):
        raise NotImplementedError

    def _step_rates(self, prep: Prepared, run, crush_limit_m: float):
        """``(omega^2, gamma, parts)``: per set, the squared highest natural frequency
        and the highest damping rate of the tangent stiffness and damping over
        the expected range (``run`` None) or the range of a run (``(last state,
        track)``), and a callable building the lines' :class:`Part` s."""
        raise NotImplementedError

    def _responses(self, prep: Prepared, out, t):
        raise NotImplementedError

    def _permanent_set(self, prep: Prepared, track) -> np.ndarray | None:
        """Permanent set (m) of each set's spring after the run, from the kernel's
        ``track``; None for models without plastic unloading."""
        return None

    def _energy_ratio(self, prep: Prepared, last) -> np.ndarray:
        """Final over initial kinetic energy of each set (one-mass kernels: row 1 is
        the velocity of the single or effective mass)."""
        v0 = prep.args["body"][1]
        with np.errstate(invalid="ignore", over="ignore"):
            return (last[1] / v0) ** 2

