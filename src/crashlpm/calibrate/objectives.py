"""Calibration objectives: what "the model matches the test" means.

All objectives compare model and test over a window of the test (default:
contact to the time of maximum crush, as Munyazikwiye et al. 2018 calibrate) and are
evaluated inside the simulation kernel from its sums
(:class:`~crashlpm.models.results.ObjectiveTerms`):

``sae-accel``
    Munyazikwiye et al. 2018, Eq. 7 (printed garbled; it is) ``E = sum_i |a_test(t_i) -
    a_model(t_i)|``, m/s^2 summed over the window samples. The cost
    reported is this raw sum, as in the seed.
``nsse``
    Munyazikwiye et al. 2017a, Eq. 20, ``sum |Est - Exp|^T |Est - Exp|`` over displacement,
    velocity and acceleration, each normalised by the test's own sum of
    squares over the window so that the three terms are comparable and the
    cost is dimensionless: ``E = wx SSE_x / S_x + wv SSE_v / S_v + wa
    SSE_a / S_a`` (weights 1 by default).
``mix``
    a user-weighted mix of the normalised forms of all four sums,
    ``w_sae sum|da| / sum|a| + wx SSE_x / S_x + wv SSE_v / S_v + wa SSE_a / S_a``.

Permanent set. When the test has a measured static crush ``xs`` (the crush
left after the test) and the model unloads plastically, every objective
adds ``w_xp ((xp - xs) / xs)^2`` (``w_xp`` the weight ``xp``, default
:data:`XP_WEIGHT` = 0.01),
with ``xp`` the model's permanent set: for ``nsse``/``mix`` as it stands
(its scale is that of one normalised term: a 10 % error of the set costs
a hundredth of what a 10 % RMS error of the displacement costs), for
``sae-accel`` times the test's own ``sum |a|`` over the window. The weight
is low on purpose: the static crush is measured on the front after the
test, the dynamic crush at the accelerometer, and with a straight
unloading line from the force at maximum crush the pulse's own rebound
fixes the spring-back (for NHTSA test 10146: 450 kN at Cm = 0.75 m and a
2.5 m/s rebound give back 5.4 kJ, a spring-back of about 2.4 cm, while the
static crush 0.518 m asks for 23 cm, which would return 52 kJ and a
7.8 m/s rebound). A heavier weight buys the set with the pulse: the fit
shortens the crush to shorten the set (weight 0.1 cost the 12-segment
front-structure fit 0.65 cm of Cm on that test). At 0.01 the term decides
the unloading stiffness where the pulse does not (a window that ends at
the maximum crush, a record cut before separation) and leaves the pulse
alone where it does.

Below :data:`XP_SCALE_M` (1 cm) the set's error is taken relative to 1 cm,
not to the static crush itself: a static crush is measured to about a
centimetre, and an elastic test (static crush 0) would otherwise pin the
model's set to a millimetre. With a scale of 1 mm (before) a front-structure
fit of an elastic test ended at cost 0.070 and missed its own Cm by 8 cm
(the set term made a narrow valley of the unloading stiffness and the last
force nodes); with 1 cm it ends at 0.032 and misses Cm by 2.6 cm, its set 3 mm
(docs/validation.md, linear-kelvin).

Table roughness. A model with a tabulated force (the front structure with
``smoothing`` > 0) adds its roughness term to every objective, on the same
scale as the permanent-set term (:meth:`Objective.term_scale`); the
calibration problem adds it (:mod:`crashlpm.calibrate.problem`), since it
depends on the parameters alone, not on the run.

Measured barrier force. A test into a load-cell wall measured the force the
front structure is (:mod:`crashlpm.io.loadcell`). With the weight
``barrier`` > 0 and the wall's force given to the problem, every objective
adds ``w_b sum e_i^2 / sum F_i^2`` over the window, with ``F_i`` the wall's
force and ``e_i = max(0, |F_model,i - F_i| - tol max F)`` its miss beyond a
tolerance ``tol`` (weight ``barrier_tol``, default
:data:`BARRIER_TOLERANCE`): the wall and one floor accelerometer do not
describe one rigid mass exactly (on NHTSA test 10146 the wall's work over the
floor's crush is 1.16 times the kinetic energy), so the model is asked to
stay within a band around the wall, not on it. On the same scale as the
normalised terms (for ``sae-accel`` times the test's ``sum |a|``).

Sets whose simulation went non-finite or diverged cost ``inf`` (a penalty,
never an exception inside a population).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["Objective", "OBJECTIVES", "WINDOWS", "XP_WEIGHT", "XP_SCALE_M", "resolve_window",
           "BARRIER_TOLERANCE", "WEIGHT_KEYS"]

OBJECTIVES = ("sae-accel", "nsse", "mix")
#: default weight of the permanent-set term (see the module docstring)
XP_WEIGHT = 0.01
#: smallest scale of the permanent-set term, m: a static crush is measured to about a
#: centimetre, so below that the term's error is taken relative to 1 cm (see the module)
XP_SCALE_M = 0.01
#: default tolerance of the barrier-force term, a fraction of the wall's peak force
BARRIER_TOLERANCE = 0.1
#: the weights an objective takes
WEIGHT_KEYS = ("sae", "x", "v", "a", "xp", "barrier", "barrier_tol")
#: named windows; a pair of times (s from contact) is accepted as well
WINDOWS = ("contact-tm", "contact-end", "contact-rebound")


def resolve_window(window, *, t_end: float, tm: float | None,
                   t_rebound: float | None = None) -> tuple[float, float]:
    """The window ``(start, end)`` in s from contact.

    Parameters
    ----------
    window : str or (float, float)
        ``contact-tm`` (Munyazikwiye et al. 2018), ``contact-end`` (the whole record after
        contact), ``contact-rebound`` (to the time the rebound velocity is
        reached) or explicit times.
    t_end : float
        Last sample time, s.
    tm, t_rebound : float or None
        The test's time of maximum crush and of separation, s.

    Raises
    ------
    InputError
        for an unknown name or a window outside the signal.
    """
    if isinstance(window, str):
        w = window.strip().lower()
        if w == "contact-tm":
            if tm is None or not np.isfinite(tm):
                raise InputError("window contact-tm: the test has no time of maximum crush "
                                 "(the vehicle never stops); choose another window")
            return 0.0, float(tm)
        if w == "contact-end":
            return 0.0, float(t_end)
        if w == "contact-rebound":
            if t_rebound is None or not np.isfinite(t_rebound):
                raise InputError("window contact-rebound: the test has no separation time")
            return 0.0, float(t_rebound)
        parts = w.replace(",", ":").split(":")
        try:
            times = (float(parts[0]), float(parts[1])) if len(parts) == 2 else None
        except ValueError:
            times = None
        if times is None:
            raise InputError(
                f"unknown window {window!r}; expected {', '.join(WINDOWS)} or START:END (s)")
        # outside the try: a window outside the signal must say so, not "unknown"
        return resolve_window(times, t_end=t_end, tm=tm)
    try:
        lo, hi = float(window[0]), float(window[1])
    except (TypeError, ValueError, IndexError):
        raise InputError(f"window must be a name or two times in s, got {window!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi <= lo or lo >= t_end:
        raise InputError(
            f"window {lo:g}..{hi:g} s is outside the signal (0..{t_end:g} s from contact) "
            "or empty")
    return lo, min(hi, float(t_end))


@dataclass(frozen=True)
class Objective:
    """An objective and its weights.

    Parameters
    ----------
    name : {"sae-accel", "nsse", "mix"}
    weights : dict
        ``sae``, ``x``, ``v``, ``a`` weights (``nsse`` uses x, v, a; ``mix``
        all four). Missing weights are 1 for nsse and 0 for mix except
        ``sae`` (1). ``xp``: weight of the permanent-set term (default 1,
        every objective; used when the test has a static crush and the
        model unloads plastically).
    body_weights : tuple of float, optional
        Weight of each body for models with several (default 1 each).
    """

    name: str = "sae-accel"
    weights: dict[str, float] = field(default_factory=dict)
    body_weights: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.name not in OBJECTIVES:
            raise InputError(f"unknown objective {self.name!r}; expected {', '.join(OBJECTIVES)}")
        for k, w in self.weights.items():
            if k not in WEIGHT_KEYS:
                raise InputError(f"unknown objective weight {k!r}; expected "
                                 f"{', '.join(WEIGHT_KEYS)}")
            if not (np.isfinite(w) and w >= 0):
                raise InputError(f"objective weight {k} must be finite and >= 0, got {w!r}")
        w = self.resolved_weights()
        if not any(v > 0 for k, v in w.items() if k not in ("xp", "barrier_tol")):
            raise InputError("objective weights are all zero")

    def resolved_weights(self) -> dict[str, float]:
        extra = {"xp": float(self.weights.get("xp", XP_WEIGHT)),
                 "barrier": float(self.weights.get("barrier", 0.0)),
                 "barrier_tol": float(self.weights.get("barrier_tol", BARRIER_TOLERANCE))}
        if self.name == "sae-accel":
            return {"sae": 1.0, "x": 0.0, "v": 0.0, "a": 0.0, **extra}
        if self.name == "nsse":
            return {"sae": 0.0, **{k: float(self.weights.get(k, 1.0)) for k in "xva"},
                    **extra}
        base = {"sae": 1.0, "x": 0.0, "v": 0.0, "a": 0.0}
        base.update({k: float(v) for k, v in self.weights.items()})
        base.update(extra)
        return base

    def barrier_rows(self, force_model, force_wall, mask, norms) -> np.ndarray:
        """Residual rows of the barrier-force term, ``(n_sets, n_window)``: the
        signed miss beyond the tolerance over the window, scaled so that their sum
        of squares is the term (see the module docstring)."""
        w = self.resolved_weights()
        fw = np.asarray(force_wall, dtype=float)[mask]
        fm = np.atleast_2d(np.asarray(force_model, dtype=float))[:, mask]
        band = w["barrier_tol"] * float(np.max(np.abs(fw))) if fw.size else 0.0
        d = fm - fw[None, :]
        miss = np.sign(d) * np.maximum(np.abs(d) - band, 0.0)
        scale = w["barrier"] * self.term_scale(norms) / max(float(np.sum(fw * fw)), 1e-300)
        return np.sqrt(scale) * miss

    def norms(self, reference) -> dict[str, np.ndarray]:
        """Per-body normalisers of the test over the window."""
        w = reference.weights
        tiny = 1e-300
        return {
            "sae": np.maximum((w * np.abs(reference.a)).sum(axis=1), tiny),
            "x": np.maximum((w * reference.x**2).sum(axis=1), tiny),
            "v": np.maximum((w * reference.v**2).sum(axis=1), tiny),
            "a": np.maximum((w * reference.a**2).sum(axis=1), tiny),
        }

    def term_scale(self, norms) -> float:
        """Scale of a dimensionless term added to this objective's cost (the
        permanent set, a model's table roughness): 1 for ``nsse``/``mix``,
        whose terms are normalised, the test's own ``sum |a|`` over the window
        for ``sae-accel``, whose cost is a raw sum."""
        return float(norms["sae"][0]) if self.name == "sae-accel" else 1.0

    def permanent_set_cost(self, xp, static_crush_m: float, norms) -> np.ndarray:
        """The permanent-set term of each set (see the module docstring)."""
        w = self.resolved_weights()["xp"]
        rel = (np.asarray(xp, dtype=float) - static_crush_m) / max(static_crush_m, XP_SCALE_M)
        return w * self.term_scale(norms) * rel * rel

    def cost(self, terms, norms: dict[str, np.ndarray], *,
             static_crush_m: float | None = None) -> np.ndarray:
        """Cost of each set from the kernel's sums, shape ``(n_sets,)``; with
        ``static_crush_m`` (m) and a model that reports a permanent set, plus the
        permanent-set term."""
        w = self.resolved_weights()
        nb = terms.sae_a.shape[1]
        bw = np.ones(nb) if self.body_weights is None else np.asarray(self.body_weights, float)
        if bw.size != nb:
            raise InputError(f"body_weights: {bw.size} given for {nb} bodies")
        if self.name == "sae-accel":
            total = (terms.sae_a * bw).sum(axis=1)
        else:
            total = np.zeros(terms.sae_a.shape[0])
            for key, arr in (("sae", terms.sae_a), ("x", terms.sse_x), ("v", terms.sse_v),
                             ("a", terms.sse_a)):
                if w[key] > 0:
                    total = total + w[key] * (arr / norms[key] * bw).sum(axis=1)
        xp = getattr(terms, "permanent_set_m", None)
        if static_crush_m is not None and xp is not None and w["xp"] > 0:
            total = total + self.permanent_set_cost(xp, static_crush_m, norms)
        bad = ~np.isfinite(total) | terms.nonfinite | terms.diverged
        return np.where(bad, np.inf, total)

    def residual_weights(self, norms: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Per-body factors turning raw errors into least-squares residuals.

        For ``sae-accel`` the residual is the acceleration error itself and
        least squares runs with a soft-L1 loss (an L1 norm for errors larger
        than its scale), see :mod:`crashlpm.calibrate.optimizers`.
        """
        w = self.resolved_weights()
        if self.name == "sae-accel":
            return {"a": np.ones_like(norms["a"])}
        out = {}
        for key in "xva":
            if w[key] > 0:
                out[key] = np.sqrt(w[key] / norms[key])
        if w["sae"] > 0:  # L1 term approximated by a squared one of equal scale
            out["a"] = np.sqrt(out.get("a", 0.0) ** 2 + w["sae"] / norms["a"])
        return out

    def to_dict(self) -> dict[str, Any]:
        w = self.resolved_weights()
        if not w["barrier"] > 0:  # no barrier target: the weights as before it existed
            w = {k: v for k, v in w.items() if k not in ("barrier", "barrier_tol")}
        return {"name": self.name, "weights": w,
                "body_weights": None if self.body_weights is None else list(self.body_weights)}
