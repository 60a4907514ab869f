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
from .results import ObjectiveTerms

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

    Built by :meth:`Model.evaluator`; calling it with ``P (n_sets,
    n_params)`` runs the kernel once and returns
    :class:`~crashlpm.models.results.ObjectiveTerms`. Masses and speeds
    are scalars (or arrays matching every population's ``n_sets``).
    """

    def __init__(self, model: Any, reference: Reference, *, mass_kg, speed_mps,
                 mass2_kg, speed2_mps, scheme, extrapolation, crush_limit_m, terms) -> None:
        if not isinstance(reference, Reference):
            raise InputError("reference must be a crashlpm.models.Reference")
        if terms not in TERMS:
            raise InputError(f"unknown terms {terms!r} (expected {', '.join(TERMS)})")
        self.model = model
        self.reference = reference
        self.code = scheme_code(scheme)
        self.scheme = scheme
        self.extrapolation = extrapolation
        self.crush_limit_m = _check_limit(crush_limit_m)
        self.nterm = TERMS[terms]
        self.ref, self.wts = reference.packed(len(model.body_names))
        self.weight_sum = self.wts.sum(axis=1)
        self._masses = (mass_kg, speed_mps, mass2_kg, speed2_mps)
        self._cache: dict = {}

    def __call__(self, params) -> ObjectiveTerms:
        m = self.model
        P = m.matrix(params)
        prep = m._prepare_all(P, *self._masses, self.extrapolation, cache=self._cache)
        dt, n = self.reference._grid
        out, terms, track = m._kernel(prep, self.ref, self.wts, self.code, dt, n, False,
                                      self.nterm)
        last = out[:, 0]
        flags = m._flags(last, terms, track, self.crush_limit_m, m._energy_ratio(prep, last))
        unstable = m._step_limit(prep, dt, self.scheme, (last, track), self.crush_limit_m,
                                 P).unstable
        flags["diverged"] = flags["diverged"] | unstable
        t4 = np.transpose(terms, (2, 0, 1)).copy()  # (n_sets, n_bodies, 4)
        t4[flags["nonfinite"]] = np.inf
        t4[~np.isfinite(t4)] = np.inf
        return ObjectiveTerms(
            sae_a=t4[:, :, 0], sse_x=t4[:, :, 1], sse_v=t4[:, :, 2], sse_a=t4[:, :, 3],
            weight_sum=self.weight_sum, scheme=self.scheme, unstable=unstable,
            permanent_set_m=m._permanent_set(prep, track), **flags)
