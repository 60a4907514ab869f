"""What an objective compares with, and the evaluator calibration calls.

:class:`Reference` holds the measured kinematics on a uniform grid with
per-sample weights (the window); :class:`ObjectiveEvaluator` is built by
:meth:`crashlpm.models.base.Model.evaluator` and maps a population to
:class:`~crashlpm.models.results.ObjectiveTerms` with one kernel call.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from .checks import _check_limit, scheme_code, time_grid
from .engine import objective_terms
from .results import ObjectiveTerms
from .runspec import EVALUATOR_FIELDS, RunSpec, as_run_spec

__all__ = ["Reference", "ObjectiveEvaluator", "TERMS"]


@dataclass(frozen=True, eq=False)
class Reference:
    """Measured kinematics an objective compares a model with.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Uniform time from contact (``t[0] = 0``), s.
    x, v, a : ndarray, shape (n_bodies, n)
        Displacement (m), velocity (m/s), acceleration (m/s^2) per body, in
        the model's body order and each body's own frame.
    weights : ndarray, shape (n_bodies, n)
        Per-sample weights: 1 inside the window, 0 outside, by default.
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    weights: np.ndarray

    def __post_init__(self) -> None:
        dt, n = time_grid(time=self.t)
        object.__setattr__(self, "_grid", (dt, n))
        object.__setattr__(self, "_packed", {})

    @property
    def dt(self) -> float:
        """Sample step, s."""
        return self._grid[0]

    def packed(self, n_bodies: int) -> tuple[np.ndarray, np.ndarray]:
        """Kernel arrays ``ref (n_bodies, 3, n)`` and ``wts (n_bodies, n)``, cached."""
        if n_bodies not in self._packed:
            if self.n_bodies not in (1, n_bodies):
                raise InputError(
                    f"the model has {n_bodies} bodies; the reference has {self.n_bodies}"
                )
            n = self._grid[1]
            ref = np.zeros((n_bodies, 3, n))
            wts = np.zeros((n_bodies, n))
            k = self.n_bodies
            ref[:k, 0], ref[:k, 1], ref[:k, 2] = self.x, self.v, self.a
            wts[:k] = self.weights
            self._packed[n_bodies] = (ref, wts)
        return self._packed[n_bodies]

    @classmethod
    def from_arrays(cls, t, *, a, v, x, window: tuple[float, float] | None = None,
                    weights=None) -> Reference:
        """Build a reference from 1-D (one body) or 2-D (bodies x samples) arrays.

        ``window = (start_s, end_s)`` keeps samples with start <= t <= end
        (e.g. contact .. tm, Munyazikwiye et al. 2018); ``weights`` gives them explicitly.
        """
        t = np.asarray(t, dtype=float)
        arrs = [np.atleast_2d(np.asarray(q, dtype=float)) for q in (x, v, a)]
        for name, q in zip("xva", arrs):
            if q.shape[1] != t.size:
                raise InputError(f"reference {name}: {q.shape[1]} samples for {t.size} times")
            if not np.isfinite(q).all():
                raise InputError(f"reference {name} has non-finite samples")
        nb = arrs[0].shape[0]
        if any(q.shape[0] != nb for q in arrs):
            raise InputError("reference x, v and a must have the same number of bodies")
        if weights is not None:
            w = np.array(np.broadcast_to(np.atleast_2d(weights), (nb, t.size)), dtype=float)
            if not np.isfinite(w).all() or (w < 0).any():
                raise InputError("reference weights must be finite and >= 0")
        else:
            w = np.ones((nb, t.size))
        if window is not None:
            lo, hi = (float(window[0]), float(window[1]))
            if not (lo <= hi):
                raise InputError(f"window {window!r}: start must not be after end")
            w = w * ((t >= lo) & (t <= hi))[None, :]
            if not w.any():
                raise InputError(f"window {window!r} holds no sample of the reference")
        return cls(t=t, x=arrs[0], v=arrs[1], a=arrs[2], weights=w)

    @property
    def n_bodies(self) -> int:
        return int(self.x.shape[0])



#: objective term selections -> kernel code
TERMS = {"all": 4, "sae_a": 1}


class ObjectiveEvaluator:
    """Objective of one model against one reference, for many populations.

    Built by :meth:`Model.evaluator` from a
    :class:`~crashlpm.models.runspec.RunSpec` (or its keywords but the
    step's: the step is the reference's); calling it with ``P (n_sets,
    n_params)`` runs the kernel once and returns
    :class:`~crashlpm.models.results.ObjectiveTerms`. Masses and speeds
    are scalars (or arrays matching every population's ``n_sets``).
    """

    def __init__(self, model: Any, reference: Reference, run: RunSpec | None = None, *,
                 terms: str = "all", **keywords) -> None:
        spec = as_run_spec(run, keywords, method="evaluator", allowed=EVALUATOR_FIELDS)
        if not isinstance(reference, Reference):
            raise InputError("reference must be a crashlpm.models.Reference")
        if terms not in TERMS:
            raise InputError(f"unknown terms {terms!r} (expected {', '.join(TERMS)})")
        self.model = model
        self.reference = reference
        self.spec = spec
        self.code = scheme_code(spec.scheme)
        self.scheme = spec.scheme
        self.extrapolation = spec.extrapolation
        self.crush_limit_m = _check_limit(spec.crush_limit_m)
        self.nterm = TERMS[terms]
        self.ref, self.wts = reference.packed(len(model.body_names))
        self.weight_sum = self.wts.sum(axis=1)
        self._cache: dict = {}

    def __call__(self, params) -> ObjectiveTerms:
        dt, n = self.reference._grid
        return objective_terms(self.model, params, self.spec, self.ref, self.wts,
                               self.weight_sum, code=self.code, dt=dt, n=n, nterm=self.nterm,
                               cache=self._cache)
