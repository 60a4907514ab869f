"""The front-structure model: a tabulated crush force, a rate factor and plastic unloading.

A vehicle of mass ``m`` into a rigid barrier, ``m x'' = -F``, with ``x``
the crush since contact and ``v = x'``. The front structure is what a
crash engineer draws:

force-crush curve
    ``Fs(x)`` piecewise linear through the nodes ``(i xn / n, f_i)``,
    ``i = 0..n`` (``n = segments``): forces ``f0..fn`` (N, each >= 0) at
    fixed fractions of the crush range ``xn`` (m; the test's maximum crush
    Cm at calibration). Between non-negative nodes the curve is
    non-negative by construction; beyond ``xn`` the last segment continues
    (``extrapolation="linear"``, clamped at zero) or ``fn`` holds
    (``"hold"``).
rate law (``rate=``)
    ``"cowper-symonds"`` (default): while the structure crushes, the force
    is ``Fs(x) (1 + (v / C)^(1/p))``, the Cowper-Symonds form of strain-rate
    hardening with ``rate_c`` = C (m/s) and ``rate_p`` = p (>= 1);
    ``"viscous"``: ``Fs(x) + c v`` with ``c`` (N s/m);
    ``"cowper-symonds+viscous"``: both, ``Fs(x) (1 + (v / C)^(1/p)) + c v``
    (a rate factor on the crush force and a viscous force from the first
    contact); ``None``: rate-free. Every law acts while the structure
    crushes, on the loading curve: the unloading curve (the crushed
    structure's spring-back) is rate-free, so the barrier force returns to
    zero at the permanent set.
unloading (``unloading_curve=``)
    elasto-plastic, as every crushed front is: below the largest crush
    ``xm`` reached (force ``Fm = Fs(xm)``) the structure unloads, from its
    own stiffness ``ku`` (N/m) at ``(xm, Fm)``, to the permanent set
    ``xp``, where it leaves the barrier (which never pulls); reloading
    follows the same curve back to ``(xm, Fm)`` and then the loading curve.

    * ``"line"`` (default): ``F = max(0, Fm + ku (x - xm))`` to ``xp = xm -
      Fm / ku``; it gives back ``Fm^2 / (2 ku)``. The recovery ``xm - xp``
      and the energy given back (the rebound) are tied by ``ku``.
    * ``"bilinear"``: a crushed sheet-metal front unloads steeply at first
      (its elastic spring-back) and then recovers a long tail at low force
      (folds and buckled walls springing back). The line of stiffness
      ``ku`` down to the force ``b Fm`` (``b`` =
      :data:`TAIL_FRACTION`), then a line from there to ``(xp, 0)``, with
      ``xp = xm - q Fm / ku`` and the shape ``q = ku_shape >= 1`` (the
      recovery over the line's; ``q = 1`` is the line). The tail's
      stiffness is ``b ku / (q - 1 + b)``; the energy given back
      ``Fm^2 (1 + b (q - 1)) / (2 ku)``: the tail moves the set by ``(q -
      1) Fm / ku`` and adds only the fraction ``b (q - 1)`` to the energy.
    * ``"power"``: ``F = Fm s^q``, ``s = (x - xp) / (xm - xp)``, the same
      ``xp`` and stiffness ``ku`` at ``xm``; it gives back ``q Fm^2 / ((q
      + 1) ku)``. It meets zero force tangentially: for the ``q`` of a
      real test (about 10 to 20) the force is below a millionth of its
      peak a third of the recovery before ``xp``, so the crush at which
      the barrier force returns to zero is not ``xp``; the tail line of
      ``"bilinear"`` ends with a finite stiffness.

Along one crash pulse crush and crush rate rise and fall together, so one
test cannot tell a rate law from the shape of ``Fs``: the curve takes what
the rate law leaves. Tests at two or more speeds identify it; from one test
the rate parameters are free within their bounds and only the product
matters (see docs/calibration.md).

Table roughness (``smoothing=``). A force table fitted to an accelerometer
takes up what the sensor adds: on NHTSA test 10146 the floor accelerometer
rings at about 60 to 100 Hz, which at the crush rate of the first 60 ms
(10 to 15 m/s) is one period every 10 to 25 cm, two to four of the table's
6.3 cm segments, and an unsmoothed 12-segment fit alternated between its
nodes (f4 to f7: 170, 49, 253, 42 kN). A crushing front does not: its force
rises and falls with the folds of its rails over a few centimetres, which
a table of this spacing averages, and with its parts (bumper, rails,
engine, firewall) over tens of centimetres. ``smoothing = w`` adds to the
calibration cost ``w`` times the table's zig-zag: the mean over
neighbouring second differences ``d2_i = f(i-1) - 2 f(i) + f(i+1)`` of
``max(0, -d2_i d2_(i+1)) / fbar^2`` (``fbar`` the table's mean force;
:func:`roughness`). Only alternation costs: a line, a curve that bends one
way and a single corner (the engine meeting the barrier, a firewall) cost
nothing, so the term does not round the corners the structure has. (A
penalty on the second differences themselves did, and moved the
predictions beyond the tested crush by centimetres on the validation
references, docs/validation.md.) It changes the calibration only; a simulation reads
the nodes as they are. ``crashlpm fit`` gives the front structure the
strength chosen on the validation family (``FIT_DEFAULTS``,
docs/validation.md, "Table roughness"); the model's own default is 0.

The kernel is the single-mass one of :mod:`crashlpm.models.kernel_sdof`
with the stiffness line read as a force (``plastic`` 2, 3 and 4 for the
line, power and two-line unloading): one compiled signature for every
one-mass family.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError, ParameterError
from .base import Model
from .elements import ElementCoefficients
from .engine import Prepared
from .engine_sdof import contact_limits, run_sdof
from .front_params import (
    BOUND_REASONS,
    RATE_LAWS,
    SHAPE_MAX,
    SHAPE_TYPICAL,
    TAIL_FRACTION,
    UNLOADING_CURVES,
    front_specs,
    roughness,
    unloading_energy_factor,
)
from .params import ParameterSpec

__all__ = ["FrontStructureModel", "RATE_LAWS", "roughness", "UNLOADING_CURVES", "front_specs",
           "unloading_energy_factor", "BOUND_REASONS", "SHAPE_MAX", "SHAPE_TYPICAL",
           "TAIL_FRACTION"]

#: speed (fraction of v0) at which the Cowper-Symonds tangent damping is taken for
#: the step guard: its slope is infinite at v = 0 for p > 1, but only over the
#: one or two steps around the turn, where the force is bounded
_RATE_GUARD_SPEED = 0.01

@dataclass(frozen=True)
class FrontStructureModel(Model):
    """A vehicle into a rigid barrier: tabulated crush force, rate law, plastic unloading.

    Parameters
    ----------
    segments : int
        Segments of the force-crush table (``segments + 1`` force nodes;
        default 12: on NHTSA test 10146 eight segments of 9.4 cm rated 0.88
        by ISO/TS 18571, twelve 0.91, see docs/calibration.md).
    rate : {"cowper-symonds", "viscous", "cowper-symonds+viscous", None}
        Rate law, see the module docstring.
    contact : {"compression"}
        The barrier pushes only (the only rule: the structure leaves the
        barrier at its permanent set).
    unloading_curve : {"line", "bilinear", "power"}
        Unloading curve, see the module docstring (a curve other than the
        line adds the parameter ``ku_shape``).
    smoothing : float
        Weight ``w >= 0`` of the table's roughness in a calibration's cost
        (module docstring, "Table roughness"; 0: none). A simulation does
        not read it.
    """

    segments: int = 12
    rate: str | None = "cowper-symonds"
    contact: str = "compression"
    unloading_curve: str = "line"
    smoothing: float = 0.0
    _specs: tuple[ParameterSpec, ...] = field(init=False, repr=False)

    body_names: ClassVar[tuple[str, ...]] = ("vehicle",)
    #: the unloading rule (calibration picks its window from it)
    unloading: ClassVar[str] = "plastic"

    def __post_init__(self) -> None:
        if not isinstance(self.segments, (int, np.integer)) or isinstance(
                self.segments, bool) or not 1 <= self.segments <= 64:
            raise InputError(f"segments must be an integer from 1 to 64, got {self.segments!r}")
        if self.rate not in RATE_LAWS:
            raise InputError(f"unknown rate law {self.rate!r} (expected cowper-symonds, "
                             "viscous, cowper-symonds+viscous or None)")
        if self.contact != "compression":
            raise InputError(f"model 'front-structure' has contact 'compression' only, got "
                             f"{self.contact!r}")
        if self.unloading_curve not in UNLOADING_CURVES:
            raise InputError(f"unknown unloading_curve {self.unloading_curve!r} (expected "
                             f"{', '.join(UNLOADING_CURVES)})")
        w = self.smoothing
        if isinstance(w, bool) or not isinstance(w, (int, float, np.floating, np.integer)) \
                or not np.isfinite(w) or w < 0:
            raise InputError(f"smoothing must be a finite number >= 0, got {w!r}")
        object.__setattr__(self, "smoothing", float(w))
        object.__setattr__(self, "_specs", front_specs(int(self.segments), self.rate,
                                                       self.unloading_curve))

    @property
    def name(self) -> str:  # type: ignore[override]
        return "front-structure"

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        return self._specs

    def options(self) -> dict[str, Any]:
        out = {"segments": int(self.segments), "rate": self.rate, "contact": self.contact}
        if self.unloading_curve != "line":
            out["unloading_curve"] = self.unloading_curve
        if self.smoothing > 0:
            out["smoothing"] = self.smoothing
        return out

    def roughness_rows(self, P) -> np.ndarray | None:
        """Residual rows of the table's roughness term, ``(n_sets, n - 2)``:
        ``sqrt(w / (n - 2))`` times :func:`roughness`, so that their sum of
        squares is the term ``w mean_i max(0, -d2_i d2_(i+1)) / fbar^2``; None
        when ``smoothing`` is 0 (no term) or the table has fewer than four
        nodes."""
        n = int(self.segments)
        if self.smoothing <= 0 or n < 3:
            return None
        P = np.atleast_2d(np.asarray(P, dtype=float))
        return np.sqrt(self.smoothing / (n - 2)) * roughness(P[:, :n + 1])

    def _shape(self, P) -> np.ndarray:
        """The unloading shape ``q`` of each set (1 for the line)."""
        if self.unloading_curve == "line":
            return np.ones(P.shape[0])
        return P[:, -1]

    def fixed_without_static_crush(self) -> dict[str, float]:
        """Parameters a calibration holds when the test has no static crush: the
        shape (the line, ``ku_shape = 1``). The pulse alone does not separate
        the recovery from the energy it gives back (its tail is at low force),
        so without a measured set the shape would wander to its bounds."""
        return {} if self.unloading_curve == "line" else {"ku_shape": 1.0}

    # -- the force table as kernel coefficients -----------------------------------------
    def coefficients(self, P, *, extrapolation: str = "linear") -> ElementCoefficients:
        """Kernel coefficients of the force table of each set (rows as
        :class:`~crashlpm.models.elements.ElementCoefficients`; the stiffness
        line is the force ``Fs(x)``, N)."""
        if extrapolation not in ("linear", "hold"):
            raise InputError(f"unknown extrapolation {extrapolation!r} (expected linear, hold)")
        n = int(self.segments)
        P = np.atleast_2d(np.asarray(P, dtype=float))
        ns = P.shape[0]
        f = P[:, :n + 1]
        xn = P[:, n + 1]
        dx = xn / n
        slopes = np.diff(f, axis=1) / dx[:, None]              # (ns, n)
        lin = np.zeros((10, ns))
        lin[0] = f[:, 0]
        lin[1] = slopes[:, 0]
        lin[3] = 0.0
        lin[4] = xn if extrapolation == "hold" else np.inf
        lin[8], lin[9] = -np.inf, np.inf
        c_col = self._viscous_column()
        if c_col is not None:
            lin[5] = P[:, c_col]
        hk = np.ascontiguousarray(np.diff(slopes, axis=1).T)   # (n - 1, ns)
        hb = np.ascontiguousarray(np.arange(1, n)[:, None] * dx[None, :])
        hc = np.zeros_like(hk)
        hw = np.full_like(hb, np.inf)
        return ElementCoefficients(lin, hk, hb, hc, hw)

    @property
    def has_rate_factor(self) -> bool:
        """Whether the rate law has a Cowper-Symonds factor (``rate_c``, ``rate_p``)."""
        return self.rate in ("cowper-symonds", "cowper-symonds+viscous")

    def _viscous_column(self) -> int | None:
        """Column of the viscous ``c`` in a parameter vector (None without one)."""
        if self.rate not in ("viscous", "cowper-symonds+viscous"):
            return None
        return int(self.segments) + (5 if self.has_rate_factor else 3)

    def _rate_rows(self, P) -> tuple[np.ndarray, np.ndarray]:
        """``1/C`` (s/m) and ``1/p`` of each set (0 and 1 without a rate factor)."""
        n = int(self.segments)
        ns = P.shape[0]
        if self.has_rate_factor:
            return 1.0 / P[:, n + 3], 1.0 / P[:, n + 4]
        return np.zeros(ns), np.ones(ns)

    def tangents(self, P, unload, rinv, pinv, vmax) -> tuple[np.ndarray, np.ndarray]:
        """Tangent stiffness and damping of each set for the step guard (N/m, N s/m):
        the steepest segment times the rate factor at the fastest crush ``vmax``,
        or the unloading stiffness ``unload``; the Cowper-Symonds slope
        ``Fmax dR/dv`` at 1 % of ``vmax`` plus the viscous ``c`` (inf where
        not finite)."""
        n = int(self.segments)
        f = P[:, :n + 1]
        steep = np.abs(np.diff(f, axis=1)).max(axis=1) / (P[:, n + 1] / n)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            kt = np.maximum(steep * (1.0 + (vmax * rinv) ** pinv), unload)
            ct = np.zeros(P.shape[0])
            if self.has_rate_factor:
                vg = _RATE_GUARD_SPEED * np.maximum(vmax, 1e-9)
                ct = f.max(axis=1) * pinv * rinv * (vg * rinv) ** (pinv - 1.0)
            c_col = self._viscous_column()
            if c_col is not None:
                ct = ct + P[:, c_col]
        return kt, np.where(np.isfinite(ct), ct, np.inf)

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        n = int(self.segments)
        xn = P[:, n + 1]
        if (xn <= 0).any():
            i = int(np.argmax(xn <= 0))
            raise ParameterError(f"set {i}: parameter 'x{n}' must be > 0 m, got {xn[i]!r}")
        if self.has_rate_factor and (P[:, n + 4] < 1.0).any():
            i = int(np.argmax(P[:, n + 4] < 1.0))
            raise ParameterError(f"set {i}: parameter 'rate_p' must be >= 1, "
                                 f"got {P[i, n + 4]!r}")
        q = self._shape(P)
        if (q < 1.0).any():
            i = int(np.argmax(q < 1.0))
            raise ParameterError(f"set {i}: parameter 'ku_shape' must be >= 1, got {q[i]!r}")
        ns = P.shape[0]
        body = np.zeros((7, ns))
        body[0] = 1.0 / m1
        body[1] = v1
        body[2] = P[:, n + 2]
        body[3], body[4] = self._rate_rows(P)
        body[5] = q
        body[6] = TAIL_FRACTION
        coef = self.coefficients(P, extrapolation=extrapolation)
        return Prepared(n_sets=ns, masses=m1[:, None], speeds=v1[:, None],
                        args={"coef": coef, "body": body, "P": P})

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm=4):
        gate, floor = contact_limits(self.contact)
        maps = np.zeros((1, 2, prep.n_sets))
        return run_sdof(prep.args["coef"], prep.args["body"], maps, ref, wts, code,
                        plastic=UNLOADING_CURVES[self.unloading_curve], gate=gate,
                        floor=floor, dt=dt, n=n,
                        store=store, nterm=nterm, fusable=False)

    def _permanent_set(self, prep, track):
        body = prep.args["body"]   # row 5 is the shape q, 1 for the line: xm - q Fm / ku
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.maximum(track[0] - body[5] * track[2] / body[2], 0.0)

    def _responses(self, prep, out, t):
        x, v, a, f = (np.ascontiguousarray(out[k].T)[:, None, :] for k in range(4))
        return x, v, a, f, {}

    def _step_rates(self, prep, run, crush_limit_m):
        """Tangent stiffness and damping (:meth:`tangents`) over the mass."""
        body = prep.args["body"]
        m_inv, v0 = body[0], body[1]
        vmax = np.abs(v0) if run is None else np.maximum(np.abs(v0), np.abs(run[0][1]))
        kt, ct = self.tangents(prep.args["P"], body[2], body[3], body[4], vmax)
        return kt * m_inv, ct * m_inv, lambda: ()

    # -- the curve ----------------------------------------------------------------------
    def crush_work(self, params, x, v):
        """The run's crush work to its largest crush, the table's and the rate law's
        parts (:func:`crashlpm.models.front_energy.crush_work`)."""
        from .front_energy import crush_work

        return crush_work(self, params, x, v)

    def spring_force(self, params, x, *, extrapolation: str = "linear") -> np.ndarray:
        """Quasi-static loading force ``Fs(x)`` of one set at crushes ``x``, N (>= 0)."""
        P = self.vector(params)[None, :]
        coef = self.coefficients(P, extrapolation=extrapolation)
        x = np.asarray(x, float)
        return np.where(x >= 0, coef.stiffness(x), 0.0)

    def rate_factor(self, params, v) -> np.ndarray:
        """Multiplier of the crush force at crush rate ``v`` (m/s), 1 without a
        Cowper-Symonds law."""
        P = self.vector(params)[None, :]
        rinv, pinv = self._rate_rows(P)
        return 1.0 + (np.maximum(np.asarray(v, float), 0.0) * rinv[0]) ** pinv[0]

    def unloading_force(self, params, x, max_crush_m: float, *,
                        extrapolation: str = "linear") -> np.ndarray:
        """Force (N) of the unloading curve from ``max_crush_m`` at crushes
        ``x <= max_crush_m`` (0 below zero crush), no rate factor."""
        p = self.vector(params)
        ku = float(p[int(self.segments) + 2])
        q = float(self._shape(p[None, :])[0])
        xm = float(max_crush_m)
        fm = float(self.spring_force(params, xm, extrapolation=extrapolation))
        x = np.asarray(x, dtype=float)
        if self.unloading_curve == "line" or q == 1.0:
            f = np.maximum(fm + ku * (x - xm), 0.0)
        elif self.unloading_curve == "power":
            f = fm * np.maximum(1.0 + ku * (x - xm) / (q * max(fm, 1e-300)), 0.0) ** q
        else:
            b = TAIL_FRACTION
            f = np.maximum(np.maximum(fm + ku * (x - xm),
                                      b * (ku * (x - xm) + q * fm) / (q - 1.0 + b)), 0.0)
        return np.where(x >= 0, f, 0.0)

    def hysteresis_force(self, params, x_path, *, extrapolation: str = "linear") -> np.ndarray:
        """Quasi-static structure force (N) along a prescribed crush path ``x_path``
        (m, any sequence of loading, unloading and reloading): the loading curve
        at a new largest crush, else the unloading curve from the largest crush
        so far (:meth:`unloading_force`; the line ``max(0, Fm + ku (x - xm))``
        by default); no rate factor (``v = 0``). The rule of the compiled
        kernel, in plain numpy, for drawing hysteresis loops."""
        x = np.asarray(x_path, dtype=float).ravel()
        fs = self.spring_force(params, x, extrapolation=extrapolation)
        out = np.empty_like(x)
        xm = 0.0
        for i, (xi, fi) in enumerate(zip(x, fs)):
            if xi >= xm:
                xm = xi
                out[i] = fi
            else:
                out[i] = float(self.unloading_force(params, xi, xm,
                                                    extrapolation=extrapolation))
        return out

    def unloading_energy(self, params, max_crush_m: float) -> float:
        """Energy (J) the unloading curve gives back from ``max_crush_m`` to the
        permanent set: ``Fm^2 / ku`` times :func:`unloading_energy_factor` (the
        integral of the curve; a set below zero crush is not cut off here)."""
        p = self.vector(params)
        ku = float(p[int(self.segments) + 2])
        q = float(self._shape(p[None, :])[0])
        fm = float(self.spring_force(params, max_crush_m))
        return fm * fm / ku * float(unloading_energy_factor(self.unloading_curve, q))

    def permanent_set(self, params, max_crush_m: float) -> float:
        """Permanent crush after unloading from ``max_crush_m``: ``xm - q Fs(xm)/ku``, m
        (``q = 1`` for the line)."""
        p = self.vector(params)
        fm = float(self.spring_force(params, max_crush_m))
        q = float(self._shape(p[None, :])[0])
        return float(max_crush_m) - q * fm / float(p[int(self.segments) + 2])
