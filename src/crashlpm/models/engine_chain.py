"""The two-mass chain engine: the call of the chain kernel and what every
chain family shares (prepared inputs, step rates, responses, energy and
permanent set).

Body 1 meets the barrier through element 1; body 2 is tied to body 1 by
element 2 (:mod:`crashlpm.models.kernel_2dof`). Shared by
:mod:`crashlpm.models.occupant` and :mod:`crashlpm.models.doublesmd`.
Not public: use the models.
"""

from __future__ import annotations

import numpy as np

from .engine import Prepared
from .kernel_2dof import chain_kernel, pack_chain
from .stability import R_CT, R_KT, energy_reach, largest_eig, line_parts, tangents

__all__ = ["run_chain", "chain_rates", "chain_responses", "chain_prepared",
           "chain_energy_ratio", "chain_permanent_set"]


def run_chain(e1, e2, body, ref, wts, code, *, gate1, floor1, floor2, dt, n, store, nterm=4,
              plastic=0):
    """Call :func:`~crashlpm.models.kernel_2dof.chain_kernel` with fresh outputs
    (``plastic``: element 1's unloading rule, see the kernel's docstring)."""
    ns = e1.n_sets
    out = np.zeros((8, n if store else 1, ns))
    terms = np.zeros((2, 4, ns))
    track = np.zeros((4, ns))
    track[1] = np.inf
    track[2] = -np.inf
    par, cfg = pack_chain(e1, e2, body, scheme=int(code), nterm=int(nterm), gate1=gate1,
                          floor1=floor1, floor2=floor2, plastic=int(plastic), dt=dt, n=n,
                          store=int(bool(store)))
    c = np.ascontiguousarray
    chain_kernel(par, cfg, c(ref, dtype=np.float64), c(wts, dtype=np.float64), out, terms,
                 track)
    return out, terms, track


def chain_rates(e1, e2, body, run, crush_limit_m, *, elements, offset2: int,
                bilateral1: bool, link_lo: float, shift: float, tangent1=None):
    """``(omega^2, gamma, parts)`` of a two-mass chain (see :mod:`~crashlpm.models.stability`).

    Element 1 (barrier) acts on ``x1``, element 2 on ``d = x2 - x1 - shift``;
    ``link_lo`` is the lowest ``d`` the link acts at (0 for a restraint that
    engages at the slack, -inf for a permanent link). ``tangent1(T1, run)``,
    where given, returns element 1's tangent stiffness and damping (plastic
    unloading, a tabulated force) in place of the line tangents ``T1``.
    """
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        return _chain_rates(e1, e2, body, run, crush_limit_m, elements=elements,
                            offset2=offset2, bilateral1=bilateral1, link_lo=link_lo,
                            shift=shift, tangent1=tangent1)


def _chain_rates(e1, e2, body, run, crush_limit_m, *, elements, offset2, bilateral1, link_lo,
                 shift, tangent1=None):
    m1, m2 = 1.0 / body[0], 1.0 / body[1]
    v0 = body[2]
    if run is None:
        e = 0.5 * (m1 + m2) * v0 * v0
        x1 = energy_reach(e1, e, crush_limit_m)
        d_hi = energy_reach(e2, e, crush_limit_m)
        x1_lo = -x1 if bilateral1 else 0.0
        v1_lo = w_lo = 0.0
        w_hi = v0
    else:
        last, track = run
        x1 = track[0]
        d_hi = track[2] - shift
        x1_lo = np.minimum(last[0], 0.0) if bilateral1 else 0.0
        v1_lo = np.minimum(last[1], 0.0)
        w_lo = np.minimum(last[5] - last[1], 0.0)
        w_hi = v0 - v1_lo
    d_lo = np.maximum(-np.abs(d_hi), link_lo)
    T1 = tangents(e1, x1_lo, x1, v1_lo, v0)
    T2 = tangents(e2, d_lo, d_hi, w_lo, w_hi)
    k1, k2, c1, c2 = T1[R_KT], T2[R_KT], T1[R_CT], T2[R_CT]
    if tangent1 is not None:
        k1, c1 = tangent1(T1, run)
    # M^-1 K of the chain: [[(k1 + k2)/m1, -k2/m1], [-k2/m2, k2/m2]]
    w2 = largest_eig((k1 + k2) / m1, -k2 / m1, -k2 / m2, k2 / m2)
    rate = largest_eig((c1 + c2) / m1, -c2 / m1, -c2 / m2, c2 / m2)

    def parts():
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            mu = m1 * m2 / (m1 + m2)
            return (line_parts(elements[0], T1, offset=0, mass=m1, k_rate=k1 / m1,
                               c_rate=c1 / m1, k_tangent=k1)
                    + line_parts(elements[1], T2, offset=offset2, mass=mu, k_rate=k2 / mu,
                                 c_rate=c2 / mu))

    return w2, rate, parts


def chain_responses(out):
    """``x, v, a, force`` arrays (n_sets, 2, n) of the chain kernel's output."""
    arrs = [np.stack([np.ascontiguousarray(out[k].T), np.ascontiguousarray(out[k + 4].T)],
                     axis=1) for k in range(4)]
    return arrs


def chain_prepared(ns: int, e1, e2, m1, m2, v1, *, unload=None, rate=None, slack=-np.inf,
                   shift=0.0, **args) -> Prepared:
    """The chain kernel's inputs for ``ns`` sets: both elements' coefficients, and
    per set the inverse masses and the common initial speed (both bodies start
    at ``v1``); ``unload`` element 1's unloading stiffness (ratio or N/m) and
    ``rate`` its ``(1/C, 1/p)`` rows, where the model has them; element 2's
    ``slack`` and ``shift`` (m, numbers or per set; -inf: a permanent link)."""
    body = np.zeros((8, ns))
    body[0], body[1], body[2] = 1.0 / m1, 1.0 / m2, v1
    body[3] = 1.0 if unload is None else unload
    body[4], body[5] = (0.0, 1.0) if rate is None else rate
    body[6], body[7] = slack, shift
    return Prepared(n_sets=ns, masses=np.stack([m1, m2], axis=1),
                    speeds=np.stack([v1, v1], axis=1),
                    args={"e1": e1, "e2": e2, "body": body, **args})


def chain_energy_ratio(prep, last) -> np.ndarray:
    """Final over initial kinetic energy of each set of the chain kernel (both
    masses start at the first one's speed; rows 1 and 5 are their velocities)."""
    m = prep.masses
    v0 = prep.speeds[:, 0]
    with np.errstate(invalid="ignore", over="ignore"):
        return (m[:, 0] * last[1] ** 2 + m[:, 1] * last[5] ** 2) / (
            (m[:, 0] + m[:, 1]) * v0 ** 2)


def chain_permanent_set(plastic: int, prep, track) -> np.ndarray | None:
    """Permanent set of element 1 after the run (m; None when it is elastic):
    ``xm (1 - 1/r)`` (``plastic == 1``) or ``max(0, xm - Fm / ku)`` (2)."""
    body = prep.args["body"]
    if plastic == 1:
        return track[0] * (1.0 - 1.0 / body[3])
    if plastic == 2:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.maximum(track[0] - track[3] / body[3], 0.0)
    return None
