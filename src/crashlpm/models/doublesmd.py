"""Double spring-mass-damper: chassis and passenger compartment (Mnyazikwiye et al. 2013).

The chassis ``M1`` meets the barrier through ``k1``, ``c1``; the passenger
compartment ``M2`` rides on the chassis through ``k2``, ``c2`` (Mnyazikwiye et al. 2013
Eq 1)::

    M1 x1'' + (c1 + c2) x1' + (k1 + k2) x1 - c2 x2' - k2 x2 = u
    M2 x2'' - c2 x1' + c2 x2' + k2 x2 - k2 x1 = 0

``u`` is the impact force on the chassis. The model is a value with its
linear analysis (python-control style): :meth:`DoubleSMDModel.state_space`
gives ``A, B, C, D`` with state ``(x1, x2, x1', x2')``, input ``u`` and
output the chassis acceleration (Mnyazikwiye et al. 2013, Eqs. 23-24), and
:class:`StateSpace` has the eigenvalues, the "natural frequencies"
``|lambda|`` of MATLAB ``damp`` (for a real pole a decay rate), the
undamped natural frequencies ``sqrt(eig(M^-1 K))``, damping ratios
(``-Re lambda / |lambda|``) and the transfer function ``num/den`` (highest
power first)::

    H(s) = (1/M1) s^2 (s^2 + c2/M2 s + k2/M2) / den(s)
    den(s) = s^4 + [(c1+c2)/M1 + c2/M2] s^3
                 + [(k1+k2)/M1 + k2/M2 + c1 c2/(M1 M2)] s^2
                 + (k1 c2 + k2 c1)/(M1 M2) s + k1 k2/(M1 M2)

(the paper's Eq 10). Mnyazikwiye et al.'s (2013) best case (873 kg, chassis 3/4, k1 74681,
k2 45821, c1 18176, c2 11196) gives ``s^4 + 96.16 s^3 + 1818 s^2 +
1.168e4 s + 2.395e4`` and four real poles of magnitude 4.3367, 6.2256,
12.0619 and 73.5347 rad/s (damping ratio 1 each), as the paper prints:
being real, these are decay rates; its undamped natural frequencies are
8.6656 and 17.8577 rad/s;
the paper's numerator terms in ``s`` and ``s^0`` (2.5e-15, 9.1e-5) are
round-off of its numerical conversion, exactly zero here.

Time responses run through the compiled two-mass kernel (barrier contact
per ``contact``; ``"bilateral"`` gives the linear system of the analysis);
:meth:`StateSpace.free_response` is the exact linear impact response.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError
from .base import Model
from .elements import Element
from .engine import Prepared
from .engine_chain import (
    chain_energy_ratio,
    chain_permanent_set,
    chain_prepared,
    chain_rates,
    chain_responses,
    run_chain,
)
from .engine_sdof import KU_RATIO, contact_limits
from .params import ParameterSpec
from .stability import R_CT, R_KMAX, R_KT

__all__ = ["DoubleSMDModel", "StateSpace"]

_SPECS = (
    ParameterSpec("k1", "N/m", 0.0, 1.0e7, 7.5e4, "chassis to barrier stiffness", "stiffness"),
    ParameterSpec("c1", "N*s/m", 0.0, 1.0e6, 1.8e4, "chassis to barrier damping", "damping"),
    ParameterSpec("k2", "N/m", 0.0, 1.0e7, 4.6e4, "chassis to compartment stiffness",
                  "stiffness"),
    ParameterSpec("c2", "N*s/m", 0.0, 1.0e6, 1.1e4, "chassis to compartment damping",
                  "damping"),
)


#: the two links as elements (names k1/c1 and k2/c2), for the step guard's messages
_LINK1 = Element("linear", what="chassis to barrier link")
_LINK2 = Element("linear", what="chassis to compartment link")
object.__setattr__(_LINK1, "specs", _SPECS[:2])
object.__setattr__(_LINK2, "specs", _SPECS[2:])


@dataclass(frozen=True, eq=False)
class StateSpace:
    """Linear model ``x' = A x + B u``, ``y = C x + D u`` of the double SMD.

    Attributes
    ----------
    A : ndarray (4, 4)
    B : ndarray (4, 1)
    C : ndarray (1, 4)
    D : ndarray (1, 1)
    masses_kg : tuple of float
        ``(M1, M2)``.
    parameters : dict
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    masses_kg: tuple[float, float]
    parameters: dict

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``A`` (the poles), sorted by magnitude, 1/s."""
        lam = np.linalg.eigvals(self.A)
        lam = np.where(np.abs(lam.imag) <= 1e-9 * np.abs(lam), lam.real + 0j, lam)
        return lam[np.lexsort((lam.imag, np.abs(lam)))]

    def natural_frequencies(self) -> np.ndarray:
        """``|lambda|`` of each eigenvalue, rad/s (MATLAB ``damp``'s "natural
        frequency", the figures Mnyazikwiye, Karimi and Robbersmyr 2013 print).

        For an underdamped pair this is the undamped frequency of that mode;
        for a real pole (an overdamped system, as their best case) it is a
        decay rate, not a frequency of oscillation: see
        :meth:`undamped_natural_frequencies`.
        """
        return np.abs(self.eigenvalues())

    def undamped_natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies ``sqrt(eig(M^-1 K))``, rad/s, ascending.

        The two frequencies at which the masses would oscillate with the
        dampers removed (``c1 = c2 = 0``); ``M^-1 K`` is minus the lower left
        block of ``A``.
        """
        mk = -self.A[2:, :2]
        w2 = np.sort(np.linalg.eigvals(mk).real)
        return np.sqrt(np.clip(w2, 0.0, None))

    def damping_ratios(self) -> np.ndarray:
        """``-Re(lambda) / |lambda|`` of each eigenvalue (1 for a real pole)."""
        lam = self.eigenvalues()
        mag = np.abs(lam)
        return np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)

    def transfer_function(self) -> tuple[np.ndarray, np.ndarray]:
        """``(num, den)`` from the impact force to the chassis acceleration,
        highest power first (den monic)."""
        m1, m2 = self.masses_kg
        p = self.parameters
        k1, c1, k2, c2 = p["k1"], p["c1"], p["k2"], p["c2"]
        mm = m1 * m2
        den = np.array([1.0, (c1 + c2) / m1 + c2 / m2,
                        (k1 + k2) / m1 + k2 / m2 + c1 * c2 / mm,
                        (k1 * c2 + k2 * c1) / mm, k1 * k2 / mm])
        num = np.array([1.0 / m1, c2 / mm, k2 / mm, 0.0, 0.0])
        return num, den

    def free_response(self, t, *, v0: float) -> np.ndarray:
        """Exact impact response: both masses at ``v0``, springs unloaded,
        ``u = 0``; states ``(4, n)`` = x1, x2, x1', x2' on uniform ``t`` from 0."""
        from scipy.linalg import expm

        t = np.asarray(t, dtype=float)
        dt = float(t[1] - t[0])
        phi = expm(self.A * dt)
        out = np.empty((4, t.size))
        out[:, 0] = (0.0, 0.0, v0, v0)
        for i in range(1, t.size):
            out[:, i] = phi @ out[:, i - 1]
        return out

    def to_dict(self) -> dict[str, Any]:
        """The ``crashlpm modal --json`` object."""
        lam = self.eigenvalues()
        num, den = self.transfer_function()
        return {
            "model": "double-smd",
            "parameters": dict(self.parameters),
            "masses_kg": list(self.masses_kg),
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "eigenvalues": [[float(z.real), float(z.imag)] for z in lam],
            "natural_frequencies_rad_s": self.natural_frequencies().tolist(),
            "undamped_natural_frequencies_rad_s": self.undamped_natural_frequencies().tolist(),
            "damping_ratios": self.damping_ratios().tolist(),
            "num": num.tolist(),
            "den": den.tolist(),
        }


@dataclass(frozen=True)
class DoubleSMDModel(Model):
    """Chassis ``M1`` (``mass_kg``) and compartment ``M2`` (``mass2_kg``), linear.

    Parameters
    ----------
    contact : {"compression", "bilateral"}
        Barrier contact of the chassis element; the chassis-compartment link
        acts both ways always.
    unloading : {None, "plastic"}
        ``None`` (default): the linear spring ``k1`` of Mnyazikwiye, Karimi and
        Robbersmyr 2013, which gives back all its energy. ``"plastic"`` adds
        ``ku_ratio`` (r >= 1): the chassis-barrier spring unloads
        elasto-plastically as the one-mass models do (from the largest crush
        ``(xm, k1 xm)`` along the stiffness ``r k1`` to the permanent set
        ``xm (1 - 1/r)``, compression only). The linear analysis
        (:meth:`state_space`, :meth:`modes`) is the loading phase's.
    """

    contact: str = "compression"
    unloading: str | None = None
    link: Element = field(init=False, repr=False)

    name: ClassVar[str] = "double-smd"
    body_names: ClassVar[tuple[str, ...]] = ("chassis", "compartment")
    second_mass: ClassVar[str | None] = "the passenger compartment's mass M2"

    #: both bodies are parts of the test vehicle: its mass is M1 + M2 in any format
    parts_of_test_mass: ClassVar[tuple[str, ...]] = ("ev5", "iso-mme", "csv", "embedded")

    def __post_init__(self) -> None:
        contact_limits(self.contact)
        if self.unloading not in (None, "plastic"):
            raise InputError(f"unknown unloading {self.unloading!r} (expected plastic or None)")
        object.__setattr__(self, "link", Element("linear"))

    @property
    def specs(self) -> tuple[ParameterSpec, ...]:
        return _SPECS + ((KU_RATIO,) if self.unloading == "plastic" else ())

    def options(self) -> dict[str, Any]:
        return {"contact": self.contact, "unloading": self.unloading}

    def modes(self, params, *, mass_kg: float, mass2_kg: float) -> dict[str, Any]:
        """Natural frequencies (``|lambda|``, rad/s), undamped natural frequencies
        and damping ratios of the loading phase's linear model, lowest first:
        the fit file's ``modes``."""
        ss = self.state_space(params, mass_kg=mass_kg, mass2_kg=mass2_kg)
        lam = ss.eigenvalues()
        p = ss.parameters
        m1, m2 = ss.masses_kg
        k1, k2 = p["k1"], p["k2"]
        # undamped: eigenvalues of M^-1 K
        w2 = np.linalg.eigvals(np.array([[(k1 + k2) / m1, -k2 / m1], [-k2 / m2, k2 / m2]]))
        return {
            "eigenvalues": [[float(z.real), float(z.imag)] for z in lam],
            "natural_frequencies_rad_s": ss.natural_frequencies().tolist(),
            "damping_ratios": ss.damping_ratios().tolist(),
            "undamped_natural_frequencies_rad_s": np.sort(np.sqrt(np.maximum(w2.real, 0.0)))
            .tolist(),
            "masses_kg": [m1, m2],
        }

    def state_space(self, params, *, mass_kg: float, mass2_kg: float) -> StateSpace:
        """The linear model (Mnyazikwiye et al. 2013, Eqs. 22-24) of one parameter set."""
        p = self.as_dict(self.vector(params))
        m1, m2 = float(mass_kg), float(mass2_kg)
        for name, m in (("mass_kg (M1, chassis)", m1), ("mass2_kg (M2, compartment)", m2)):
            if not (np.isfinite(m) and m > 0):
                raise InputError(f"{name} must be positive, got {m!r}")
        k1, c1, k2, c2 = p["k1"], p["c1"], p["k2"], p["c2"]
        A = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-(k1 + k2) / m1, k2 / m1, -(c1 + c2) / m1, c2 / m1],
            [k2 / m2, -k2 / m2, c2 / m2, -c2 / m2],
        ])
        B = np.array([[0.0], [0.0], [1.0 / m1], [0.0]])
        C = A[2:3].copy()
        D = np.array([[1.0 / m1]])
        return StateSpace(A=A, B=B, C=C, D=D, masses_kg=(m1, m2), parameters=p)

    def _prepare(self, P, m1, v1, m2, v2, extrapolation) -> Prepared:
        ns = P.shape[0]
        e1 = self.link.coefficients(P[:, [0, 1]])
        e2 = self.link.coefficients(P[:, [2, 3]])
        unload = P[:, 4] if self.unloading == "plastic" else None
        return chain_prepared(ns, e1, e2, m1, m2, v1, unload=unload, slack=-np.inf, shift=0.0)

    @property
    def _plastic(self) -> int:
        return 1 if self.unloading == "plastic" else 0

    def _kernel(self, prep, ref, wts, code, dt, n, store, nterm):
        gate, floor = contact_limits(self.contact)
        return run_chain(prep.args["e1"], prep.args["e2"], prep.args["body"], ref, wts, code,
                         gate1=gate, floor1=floor, floor2=-np.inf, dt=dt, n=n, store=store, nterm=nterm,
                         plastic=self._plastic)

    def _step_rates(self, prep, run, crush_limit_m):
        body = prep.args["body"]
        tangent1 = None
        if self._plastic:
            def tangent1(T1, run):
                return np.maximum(T1[R_KT], body[3] * T1[R_KMAX]), T1[R_CT]
        return chain_rates(prep.args["e1"], prep.args["e2"], body, run,
                           crush_limit_m, elements=(_LINK1, _LINK2), offset2=2,
                           bilateral1=self.contact == "bilateral", link_lo=-np.inf, shift=0.0,
                           tangent1=tangent1)

    def _permanent_set(self, prep, track):
        return chain_permanent_set(self._plastic, prep, track)

    def _energy_ratio(self, prep, last):
        return chain_energy_ratio(prep, last)

    def barrier_parts(self, result) -> dict:
        """Force of each element on the barrier, N (``{name: series}``): the
        chassis to barrier element, which carries all of it."""
        return {"chassis to barrier": result.bodies[0].force}

    def _responses(self, prep, out, t):
        x, v, a, f = chain_responses(out)
        return x, v, a, f, {}

    def identify(self, t, x, *, mass_kg: float, mass2_kg: float, speed_mps: float | None = None,
                 body: str = "chassis"):
        """Mnyazikwiye et al.'s (2013) identification; see :func:`crashlpm.models.identify.identify_double_smd`."""
        from .identify import identify_double_smd

        return identify_double_smd(t, x, m1=mass_kg, m2=mass2_kg, v0=speed_mps, body=body)
