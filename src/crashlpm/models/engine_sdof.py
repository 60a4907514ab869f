"""The one-mass engine: contact rules and the call of the one-mass kernel.

Shared by the one-mass families (:mod:`crashlpm.models.kelvin`,
:mod:`crashlpm.models.front`) and the contact rule of every family.
Not public: use the models.
"""

from __future__ import annotations

import numpy as np

from .._compile_notice import install as _install_compile_notice
from ..errors import InputError
from .elements import ElementCoefficients
from .kernel_sdof import pack_sdof, sdof_kernel
from .params import ParameterSpec

# the first compilation of the one-mass kernel says so on a terminal (crashlpm._compile_notice)
_install_compile_notice()

__all__ = ["CONTACTS", "KU_RATIO", "contact_limits", "run_sdof"]

#: contact rules of the barrier element
CONTACTS = ("compression", "bilateral")

#: the elasto-plastic unloading parameter of a vehicle element (``unloading="plastic"``)
KU_RATIO = ParameterSpec(
    "ku_ratio", "1", 1.0, 50.0, 5.0,
    "unloading stiffness / secant stiffness at maximum crush (>= 1)", "ratio",
    positive=True)


def contact_limits(contact: str) -> tuple[float, float]:
    """``(gate, floor)`` of the kernels for a contact rule."""
    if contact == "compression":
        return 0.0, 0.0
    if contact == "bilateral":
        return -np.inf, -np.inf
    raise InputError(f"unknown contact {contact!r} (expected {', '.join(CONTACTS)})")


def _fused(a: ElementCoefficients) -> bool:
    """Whether the element fits the kernel's fused path (see kernel_sdof)."""
    lin = a.lin
    return (a.hk.shape[0] <= 2 and not lin[2].any() and not lin[7].any()
            and bool(np.isneginf(lin[3]).all() and np.isposinf(lin[4]).all()
                     and np.isneginf(lin[8]).all() and np.isposinf(lin[9]).all()))


def run_sdof(a: ElementCoefficients, body, maps, ref, wts, code: int, *, plastic: int,
             gate: float, floor: float, dt: float, n: int, store: bool, nterm: int = 4,
             fusable: bool | None = None):
    """Call :func:`~crashlpm.models.kernel_sdof.sdof_kernel` with fresh output arrays
    (``body`` its body rows, ``maps`` one row per body: its first axis counts them).

    The fused path is taken when the run allows it (elastic, at most two
    hinges, no clamp, no cubic term, Euler or Verlet).
    """
    ns = a.n_sets
    if fusable is None:
        fusable = _fused(a)
    fast = int(plastic == 0 and code != 2 and fusable)
    par, cfg = pack_sdof(a.lin, a.hk, a.hb, a.hc, a.hw, body, scheme=code, plastic=plastic,
                         fast=fast, nterm=nterm, gate=gate, floor=floor, dt=dt, n=n,
                         store=int(bool(store)), hinges=2 if fast else None)
    out = np.zeros((5, n if store else 1, ns))
    terms = np.zeros((maps.shape[0], 4, ns))   # one row per body
    track = np.zeros((3, ns))
    track[1] = np.inf
    c = np.ascontiguousarray
    sdof_kernel(par, cfg, c(ref, dtype=np.float64), c(wts, dtype=np.float64), out, terms,
                track)
    return out, terms, track
