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

Each takes the run as one :class:`~crashlpm.models.runspec.RunSpec`
(masses, speeds, step, scheme, extrapolation, crush limit) or, the same
thing, its fields as keywords::

    spec = RunSpec(mass_kg=1500.0, speed_mps=15.0, duration=0.1)
    model.simulate(params, spec)
    model.simulate(params, mass_kg=1500.0, speed_mps=15.0, duration=0.1)

The run loop itself (checks, kernel call, flags, result assembly) is
:mod:`crashlpm.models.engine`, shared by every family; a family describes
itself through the hooks at the end of :class:`Model`.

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

from typing import Any, ClassVar

import numpy as np

from ..errors import ParameterError
from . import engine
from .checks import DEFAULT_DT, DEFAULT_DURATION, SCHEMES, STEP_CHECKS, time_grid
from .engine import Prepared
from .engine_sdof import CONTACTS
from .objective import ObjectiveEvaluator, Reference
from .params import ParameterSpec, parameter_dict, parameter_matrix, parameter_vector
from .results import BatchResult, ObjectiveTerms, SimulationResult
from .runspec import (
    DEFAULT_CRUSH_LIMIT,
    DEFAULT_SCHEME,
    STEP_LIMIT_FIELDS,
    RunSpec,
    as_run_spec,
)
from .stability import StepLimit

__all__ = [
    "Model",
    "Prepared",
    "RunSpec",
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


class Model:
    """Base of every model; subclasses are frozen dataclasses of their options."""

    name: ClassVar[str] = ""
    body_names: ClassVar[tuple[str, ...]] = ("vehicle",)
    #: what mass2/speed2 mean, or None for one-mass models
    second_mass: ClassVar[str | None] = None
    second_speed: ClassVar[bool] = False
    #: the structures that crush in a run (their crush: :meth:`front_crushes`)
    front_names: ClassVar[tuple[str, ...]] = ("front",)

    def front_crushes(self, res, params=None) -> dict[str, np.ndarray]:
        """``{front: crush series, m}`` of a run: each structure of
        :attr:`front_names` that crushes (the first body's crush against the barrier)."""
        return {"front": np.asarray(res.bodies[0].x, float)}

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
    # Every run method takes one RunSpec (``run``) or, the keyword form, its
    # fields as keywords: ``mass_kg``, ``speed_mps``, ``mass2_kg``,
    # ``speed2_mps``, ``time``, ``dt``, ``duration``, ``scheme``,
    # ``extrapolation``, ``crush_limit_m`` (see :class:`RunSpec`).
    def simulate(self, params, run: RunSpec | None = None, *, step_check: str = "error",
                 **keywords) -> SimulationResult:
        """One run (a batch of one). See :meth:`simulate_batch`; here ``step_check``
        defaults to ``"error"``: a step beyond the stability limit raises
        :class:`~crashlpm.errors.ParameterError` naming ``dt``, the limit and
        the parameter behind it."""
        spec = as_run_spec(run, keywords, method="simulate")
        P = self.matrix(params)
        if P.shape[0] != 1:
            raise ParameterError(f"simulate takes one parameter set, got {P.shape[0]}")
        return engine.run_batch(self, P, spec, step_check=step_check).result(0)

    def simulate_batch(self, params, run: RunSpec | None = None, *, step_check: str = "flag",
                       **keywords) -> BatchResult:
        """Full responses of a population.

        Parameters
        ----------
        params : array_like (n_sets, n_params), mapping or list of mappings
        run : RunSpec, optional
            The run; or its fields as keywords:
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
        spec = as_run_spec(run, keywords, method="simulate_batch")
        return engine.run_batch(self, params, spec, step_check=step_check)

    def step_limit(self, params, run: RunSpec | None = None, **keywords) -> StepLimit:
        """Largest stable step of each set, before running.

        The tangent stiffness and damping of every element over the expected
        range (crush up to the energy bound: the spring alone storing all the
        kinetic energy; speed ``0..v0``) give the highest natural frequency
        ``omega`` and damping rate ``gamma = c/m``, and the limit
        ``2 / (gamma + sqrt(omega^2 + gamma^2))`` of velocity Verlet (see
        :mod:`crashlpm.models.stability` for each scheme).

        Parameters are those of :meth:`simulate_batch` but ``duration``;
        ``dt`` (or ``time``) is the step checked (default 1e-4 s).

        Returns
        -------
        StepLimit
            ``limit_s``, ``omega_rad_s``, ``rate_1_s`` per set, ``unstable``
            and ``message(j)``.
        """
        spec = as_run_spec(run, keywords, method="step_limit", allowed=STEP_LIMIT_FIELDS)
        return engine.step_limit(self, params, spec)

    def objective(self, params, reference: Reference, run: RunSpec | None = None, *,
                  terms: str = "all", **keywords) -> ObjectiveTerms:
        """Objective sums of a population against ``reference``, inside the kernel.

        The step is the reference's sample step (the run's ``time``, ``dt``
        and ``duration`` play no part); no ``(n_sets, n_samples)`` array is
        made. ``terms="sae_a"`` computes only ``sum w|a_ref - a|``
        (Munyazikwiye et al. 2018, Eq. 7; the other sums are then zero), ``"all"`` every sum
        of :class:`~crashlpm.models.results.ObjectiveTerms`. For repeated
        calls (calibration) use :meth:`evaluator`.
        """
        return self.evaluator(reference, run, terms=terms, **keywords)(params)

    def evaluator(self, reference: Reference, run: RunSpec | None = None, *,
                  terms: str = "all", **keywords) -> ObjectiveEvaluator:
        """A callable ``P (n_sets, n_params) -> ObjectiveTerms`` with everything
        but the parameters checked and packed once (pymoo's population view)."""
        return ObjectiveEvaluator(self, reference, run, terms=terms, **keywords)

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

