"""The step guard: the largest stable time step of a model's stiffness and damping.

Every scheme of the engine is explicit, so a step that is too large for the
stiffness (or the damping) makes the response grow from step to step
instead of following the physics. For one mass ``m`` on a spring of
tangent stiffness ``kt`` and a damper of tangent damping ``ct``
(``omega = sqrt(kt / m)``, damping rate ``gamma = ct / m``) the velocity
Verlet scheme of the engine (position step, velocity predictor for the
damper, trapezoidal velocity update) has the amplification matrix
``[[1, dt, dt^2/2], [..]]`` whose spectral radius stays at or below one
exactly while::

    dt <= 2 / (gamma + sqrt(omega^2 + gamma^2))

which is the central-difference limit ``2 / omega`` without damping and
``m / c`` for a damper alone (the predictor halves the ``2 m / c`` of the
plain explicit damper). The limit of each scheme (``SCHEME_FACTOR``):

``"verlet"``      the limit above, exact for a linear element;
``"euler-seed"``  the same limit. Munyazikwiye et al.'s explicit Euler is not stable
                  at any step for an undamped spring (the amplitude grows
                  by ``sqrt(1 + (omega dt)^2)`` per step; at 10 kHz and
                  ``omega`` of a car front that is 7 % over a crash), and
                  with light damping its own limit (``c/k``) is below this
                  one, so for it the guard is the resolution limit beyond
                  which no explicit scheme follows the oscillation, not a
                  guarantee: the scheme exists to repeat Munyazikwiye et al.'s numbers;
``"rk4"``         ``sqrt(2)`` times the limit above: exactly RK4's
                  ``2 sqrt(2) / omega`` without damping, and below RK4's
                  true limit with damping (conservative).

Nonlinear elements use the largest tangent over the range:
``d(k(x) x)/dx`` of the stiffness line (the secant-form ``k(x)`` of
Munyazikwiye et al. 2018, Eq. 5 plus its slope times the crush, i.e. the largest piecewise
slope contribution, or ``k + 3 kn x^2`` of the cubic form) and
``d(c(v) v)/dv`` of the damping line; plastic unloading adds its
unloading stiffness ``r k(xm)``. Two masses in a chain use the largest
eigenvalue of ``M^-1 K_t`` and of ``M^-1 C_t`` (conservative for
non-proportional damping); two fronts in series their series tangent on
the effective mass, each front taken only as far as the other can push
back (both carry one force).

Ranges
    After a run (what ``simulate`` checks, and the flag of every result
    and of calibration's populations) the range is the one the run met:
    crush ``0..max crush`` and speed ``min(v_end, 0)..v0``; a set accepted
    by calibration at a step is therefore accepted by ``simulate`` at it.
    Before a run (:meth:`Model.step_limit`, for choosing a step) the crush
    range is the energy bound: the crush at which the spring alone has
    stored all the kinetic energy (damping only shortens it), capped at the
    crush limit; the speed range is the loading phase, ``0..v0``.

Not public apart from :class:`StepLimit`, :data:`SCHEME_FACTOR` and
:func:`stable_step`; use :meth:`crashlpm.models.base.Model.step_limit`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .kernel_stability import R_CMAX, R_CT, R_KMAX, R_KT, R_VC, R_XK, element_tangents, sdof_rates

__all__ = ["StepLimit", "SCHEME_FACTOR", "stable_step", "Part", "tangents", "sdof_rates",
           "R_KT", "R_XK", "R_KMAX", "R_CT", "R_VC", "R_CMAX"]

#: limit of each scheme as a multiple of the velocity-Verlet limit
SCHEME_FACTOR = {"euler-seed": 1.0, "verlet": 1.0, "rk4": math.sqrt(2.0)}


def stable_step(omega, rate, scheme: str = "verlet"):
    """Largest stable step, s, for natural frequency ``omega`` (rad/s) and damping
    rate ``rate`` = c/m (1/s): ``f 2 / (rate + sqrt(omega^2 + rate^2))`` with
    ``f`` = :data:`SCHEME_FACTOR` of ``scheme``; inf where both are zero."""
    w = np.asarray(omega, dtype=float)
    g = np.asarray(rate, dtype=float)
    out = (2.0 * SCHEME_FACTOR[scheme]) / np.maximum(g + np.hypot(w, g), 1e-300)
    return np.where(out >= 1e299, np.inf, out) if out.ndim else (
        math.inf if out >= 1e299 else float(out))


def _vec(v, ns: int) -> np.ndarray:
    # always a writable, C-contiguous float64 vector: numba types a read-only array (a
    # broadcast scalar) apart from a writable one, and compiled element_tangents once
    # for each mix of them (four signatures seen) instead of once
    if isinstance(v, np.ndarray) and v.shape == (ns,) and v.dtype == np.float64 \
            and v.flags.c_contiguous and v.flags.writeable:
        return v
    out = np.empty(ns)
    out[...] = v
    return out


def tangents(coef, xlo, xhi, vlo, vhi) -> np.ndarray:
    """:func:`element_tangents` of :class:`~crashlpm.models.elements.ElementCoefficients`
    (ranges are numbers or arrays (n_sets,)); ``(6, n_sets)``, rows ``R_*``."""
    ns = coef.n_sets
    out = np.empty((6, ns))
    element_tangents(coef.lin, coef.hk, coef.hb, coef.hc, coef.hw, _vec(xlo, ns),
                     _vec(xhi, ns), _vec(vlo, ns), _vec(vhi, ns), out)
    return out


def line_force(coef, line: str, u) -> np.ndarray:
    """Force ``max(K(u), 0) u`` of the stiffness (``line="k"``) or damping (``"c"``) line
    of ``coef`` at ``u`` (shape (m, n_sets)), N."""
    r = 0 if line == "k" else 5
    hd, hb = (coef.hk, coef.hb) if line == "k" else (coef.hc, coef.hw)
    lin = coef.lin
    u = np.asarray(u, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        uc = np.clip(u, lin[r + 3][None], lin[r + 4][None])
        k = lin[r][None] + lin[r + 1][None] * uc + lin[r + 2][None] * u * u
        for q in range(hd.shape[0]):
            k = k + hd[q][None] * np.maximum(uc - hb[q][None], 0.0)
        return np.maximum(k, 0.0) * u


def energy_reach(coef, energy, limit: float, *, points: int = 400) -> np.ndarray:
    """Crush (m) at which the spring of ``coef`` alone has stored ``energy`` (J) per set,
    ``limit`` where it never does (an upper bound of the crush: damping only
    dissipates). Trapezoid on ``points`` steps up to ``limit``; rounded up."""
    u = np.linspace(0.0, limit, points + 1)
    f = line_force(coef, "k", np.broadcast_to(u[:, None], (u.size, coef.n_sets)))
    with np.errstate(over="ignore", invalid="ignore"):
        w = np.concatenate([np.zeros((1, f.shape[1])),
                            np.cumsum(0.5 * (f[1:] + f[:-1]) * (u[1] - u[0]), axis=0)])
    e = np.broadcast_to(np.asarray(energy, dtype=float), (f.shape[1],))
    reached = w >= e[None]
    idx = np.where(reached.any(axis=0), np.argmax(reached, axis=0), points)
    return u[idx]


def series_reach(cb, ct, line: str, hi, *, points: int = 128) -> tuple[np.ndarray, np.ndarray]:
    """How far each of two elements in series can be deformed (``line`` "k": crush,
    "c": rate) when the total runs over ``0..hi``.

    Both carry one force, so neither carries more than the smaller of the two
    largest forces over the range; an element is reached only up to the first
    deformation at which its own force exceeds that (rounded up to the grid).
    """
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (cb.n_sets,))
    u = np.linspace(0.0, 1.0, points + 1)[:, None] * hi[None]
    fb, ft = line_force(cb, line, u), line_force(ct, line, u)
    cap = np.minimum(fb.max(axis=0), ft.max(axis=0)) * (1.0 + 1e-12)

    def first_over(f):
        over = f > cap[None]
        idx = np.where(over.any(axis=0), np.argmax(over, axis=0), points)
        return np.take_along_axis(u, idx[None], axis=0)[0]

    return first_over(fb), first_over(ft)


@dataclass(frozen=True, eq=False)
class Part:
    """One line's share of the limit, for messages.

    ``kind`` ``"stiffness"`` (``tangent`` N/m at ``at`` m) or ``"damping"``
    (N*s/m at m/s); ``rate`` its own ``omega^2`` (1/s^2) or ``gamma`` (1/s)
    on ``mass``; ``names`` the parameters of the line; ``break_cols`` the
    columns of a piecewise line's breakpoints in the parameter matrix (to
    name the segment).
    """

    element: str
    kind: str
    names: tuple[str, ...]
    tangent: np.ndarray
    at: np.ndarray
    mass: np.ndarray
    rate: np.ndarray
    prefix: str = ""
    piecewise: bool = False
    break_cols: tuple[int, ...] = ()


@dataclass(frozen=True, eq=False)
class StepLimit:
    """Largest stable step of each set of a population.

    Attributes
    ----------
    dt_s : float
        The step checked, s.
    scheme : str
    limit_s : ndarray (n_sets,)
        Largest stable step, s (inf where the sets meet no stiffness or damping).
    omega_rad_s : ndarray (n_sets,)
        Highest natural frequency of the tangent stiffness, rad/s.
    rate_1_s : ndarray (n_sets,)
        Highest damping rate of the tangent damping (c/m), 1/s.
    basis : str
        ``"expected"`` (before a run, energy bound of the crush) or ``"run"``
        (the range the run met).
    parts_fn : callable, optional
        Builds the :class:`Part` of each stiffness and damping line (for
        :meth:`message`; only called when a message is wanted).
    parameters : ndarray, optional
        The population, to name piecewise segments.
    """

    dt_s: float
    scheme: str
    limit_s: np.ndarray
    omega_rad_s: np.ndarray
    rate_1_s: np.ndarray
    basis: str = "run"
    parts_fn: Any = field(default=None, repr=False)
    parameters: np.ndarray | None = field(default=None, repr=False)

    @property
    def parts(self) -> tuple[Part, ...]:
        """Each line's share of the limit."""
        return tuple(self.parts_fn()) if self.parts_fn is not None else ()

    @property
    def unstable(self) -> np.ndarray:
        """Sets whose step is beyond the limit."""
        return self.dt_s > self.limit_s

    def to_dict(self) -> dict[str, Any]:
        return {"dt_s": self.dt_s, "scheme": self.scheme, "limit_s": self.limit_s,
                "omega_rad_s": self.omega_rad_s, "rate_1_s": self.rate_1_s,
                "basis": self.basis, "unstable": self.unstable}

    def cause(self, j: int) -> str:
        """The line that sets the limit of set ``j``, in words."""
        parts = self.parts
        if not parts:
            return "model's stiffness and damping"

        def own(p: Part) -> float:
            r = float(p.rate[j])
            return float(stable_step(math.sqrt(r), 0.0, self.scheme)) if p.kind == "stiffness" \
                else float(stable_step(0.0, r, self.scheme))

        p = min(parts, key=own)
        linear = len(p.names) == 1
        if p.kind == "stiffness":
            at = "" if linear else f" at crush {p.at[j]:.4g} m"
            what = (f"tangent stiffness {p.tangent[j]:.4g} N/m{at} on {p.mass[j]:.4g} kg "
                    f"(omega = {math.sqrt(max(p.rate[j], 0.0)):.4g} rad/s)")
        else:
            at = "" if linear else f" at {p.at[j]:.4g} m/s"
            what = (f"tangent damping {p.tangent[j]:.4g} N*s/m{at} on {p.mass[j]:.4g} kg "
                    f"(c/m = {p.rate[j]:.4g} 1/s)")
        return f"{_segment(p, j, self.parameters)} of the {p.element}: {what}"

    def message(self, j: int, *, single: bool = False) -> str:
        """One line naming the set (unless ``single``), ``dt``, the limit and the
        parameter(s) behind it."""
        lim = float(self.limit_s[j])
        basis = ("over the expected crush (energy bound)" if self.basis == "expected"
                 else "over the range the run met")
        where = "" if single else f"set {j}: "
        return (f"{where}time step dt = {self.dt_s:.4g} s is larger than the stability "
                f"limit {lim:.4g} s of the {self.scheme} scheme {basis}, set by the "
                f"{self.cause(j)}; use dt <= {_round_down(lim):.3g} s or check the parameters")


def _round_down(x: float) -> float:
    """``x`` rounded down to three significant digits (a step that is within the limit)."""
    if not math.isfinite(x) or x <= 0:
        return x
    e = math.floor(math.log10(x)) - 2
    return math.floor(x / 10**e) * 10**e


def _segment(p: Part, j: int, P) -> str:
    """``parameter 'k'``, ``parameters 'k', 'kn'`` or the piecewise segment at ``p.at``."""
    if not p.piecewise or not p.break_cols or P is None:
        names = ", ".join(f"'{n}'" for n in p.names)
        return f"{'parameter' if len(p.names) == 1 else 'parameters'} {names}"
    xs = np.asarray(P[j, list(p.break_cols)], dtype=float)
    u = float(p.at[j])
    letter = "x" if p.kind == "stiffness" else "v"
    y = "k" if p.kind == "stiffness" else "c"
    pre = p.prefix
    i = int(np.searchsorted(xs, u, side="left"))
    n = xs.size
    if i >= n:
        i = n - 1
        tail = f", extrapolated beyond {pre}{letter}{n}"
    else:
        tail = ""
    lo = "0" if i == 0 else f"{pre}{letter}{i}"
    return (f"{p.kind} segment '{pre}{y}{i + 1}'-'{pre}{y}{i + 2}' ({lo}..{pre}{letter}{i + 1}"
            f"{tail})")


def line_parts(element, T: np.ndarray, *, offset: int, mass, k_rate, c_rate,
               label: str | None = None, k_tangent=None) -> tuple[Part, Part]:
    """The stiffness and damping :class:`Part` of one element.

    ``T`` is :func:`tangents`' output; ``offset`` the element's first column in
    the parameter matrix; ``k_rate``/``c_rate`` the lines' own omega^2 and c/m.
    """
    specs = element.specs

    def names(*kinds):
        return tuple(s.name for s in specs if s.kind in kinds)

    def cols(kind):
        return tuple(offset + i for i, s in enumerate(specs) if s.kind == kind)

    pw = element.kind == "piecewise"
    what = label or element.what
    m = np.broadcast_to(np.asarray(mass, dtype=float), T[R_KT].shape)
    return (
        Part(what, "stiffness", names("stiffness", "breakpoint_crush"),
             T[R_KT] if k_tangent is None else k_tangent, T[R_XK], m, k_rate,
             element.prefix, pw, cols("breakpoint_crush")),
        Part(what, "damping", names("damping", "breakpoint_speed"), T[R_CT], T[R_VC], m,
             c_rate, element.prefix, pw, cols("breakpoint_speed")),
    )


def largest_eig(a11, a12, a21, a22) -> np.ndarray:
    """Largest eigenvalue of the 2x2 matrices ``[[a11, a12], [a21, a22]]`` with real
    eigenvalues (``M^-1 K`` of a chain), per set."""
    with np.errstate(over="ignore", invalid="ignore"):
        tr = a11 + a22
        det = a11 * a22 - a12 * a21
        out = 0.5 * (tr + np.sqrt(np.maximum(tr * tr - 4.0 * det, 0.0)))
    return np.where(np.isnan(out), np.inf, out)


def series(a, b) -> np.ndarray:
    """Series combination ``a b / (a + b)`` (0 where both are 0)."""
    s = a + b
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        out = np.where(s > 0, a * b / np.where(s > 0, s, 1.0), 0.0)
    return np.where(np.isnan(out), np.minimum(a, b), out)
