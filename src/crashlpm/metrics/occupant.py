"""Virtual-occupant metrics of a vehicle pulse: OLC, THIV and PHD.

Both OLC and THIV follow an unrestrained point that keeps the vehicle's
velocity at contact while the vehicle decelerates. Only the motion relative
to the vehicle matters, ``u(t) = -integral(a)`` and ``s(t) = integral(u)``
(trapezoid rule, velocity linear and displacement quadratic between
samples), so neither needs the impact speed.

OLC, Occupant Load Criterion (Kübler et al. 2008; Euro NCAP MPDB assessment,
protocol version 1.0): the virtual occupant flies free for 65 mm relative to
the vehicle (time ``t1``), then decelerates uniformly until its velocity
equals the vehicle's (time ``t2``) over a further 235 mm:

- ``s(t1) = 0.065``
- ``s(t2) - s(t1) - u(t2) (t2 - t1) / 2 = 0.235``
- ``OLC = u(t2) / (t2 - t1)``

THIV and PHD (EN 1317-1:2010, theoretical head impact velocity and post-impact
head deceleration): the head moves freely in the horizontal plane from the
vehicle's reference point until it has moved ``Dx`` = 0.6 m forward (or
rearward) or ``Dy`` = 0.3 m sideways relative to the vehicle, at time ``T``.
THIV is the magnitude of the head's velocity relative to the vehicle at
``T`` (with yaw, relative to the vehicle's material point it meets:
``U - omega x r``), in km/h. PHD is, as EN 1317-1:2010 defines it, the
highest 10 ms average of the resultant vehicle acceleration after the
theoretical head impact, in g::

    PHD = max over t >= T of |(1 / 0.010) integral_t^(t + 0.010) a dt|

(the resultant of the x and y averages in 2-D): every window lies wholly
after ``T``, starting at ``T`` or later, never straddling it. The value
depends on that convention: on NHTSA test 10146 channel 93 the window
starting at ``T`` gives 4.2 g, one centred on ``T`` 11.7 g and one ending
at ``T`` 19.6 g, because the pulse is still strong just before the head
arrives. In the vehicle frame, the ground-frame vehicle acceleration is
``R(psi) (ax, ay)`` with ``psi = integral(yaw rate)``, zero at contact.

Results in g use ``gravity`` = :data:`crashlpm.units.G` = 9.80665 m/s^2
(Euro NCAP writes 9.81; pass ``gravity=9.81`` to match it).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..units import G, mps_to_kmh
from ._common import (
    Piecewise,
    check_gravity,
    check_positive,
    first_crossing,
    from_contact,
    series,
    window_means,
    window_starts,
)

__all__ = ["OLC", "THIV", "olc", "thiv"]

NAN = float("nan")


@dataclass(frozen=True)
class OLC:
    """Occupant Load Criterion.

    Attributes
    ----------
    value_g : float
        OLC, g (NaN if a phase is not completed within the record).
    value_mps2 : float
        OLC, m/s^2.
    t1_s, t2_s : float
        End of the free flight and of the restraint phase, s after contact.
    notes : tuple of str
    """

    value_g: float
    value_mps2: float
    t1_s: float
    t2_s: float
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["notes"] = list(self.notes)
        return d


@dataclass(frozen=True)
class THIV:
    """Theoretical head impact velocity and post-impact head deceleration.

    Attributes
    ----------
    thiv_kmh : float
        THIV, km/h (NaN if the head does not reach a surface in the record).
    time_s : float
        Head contact time ``T``, s after vehicle contact.
    surface : str or None
        ``"front"``, ``"rear"``, ``"left"`` or ``"right"``: what the head hit.
    phd_g : float
        PHD, g: the highest mean over windows starting at or after ``T``
        (EN 1317-1:2010); NaN if less than one window remains after ``T``.
    phd_time_s : float
        Start of the PHD window (>= ``time_s``), s after contact.
    notes : tuple of str
    """

    thiv_kmh: float
    time_s: float
    surface: str | None
    phd_g: float
    phd_time_s: float
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["notes"] = list(self.notes)
        return d


def _relative(t: np.ndarray, a: np.ndarray) -> Piecewise:
    """Relative velocity u = -int a (linear) and displacement s (quadratic)."""
    u = Piecewise(t, -a).y
    return Piecewise(t, u)


def olc(
    time,
    accel,
    *,
    t0: float | None = None,
    free_flight_m: float = 0.065,
    restraint_m: float = 0.235,
    gravity: float = G,
) -> OLC:
    """Occupant Load Criterion of a vehicle x pulse (Euro NCAP / Kübler).

    Parameters
    ----------
    time : array_like
        Sample times, s.
    accel : array_like
        Vehicle x acceleration, m/s^2, negative while decelerating.
    t0 : float, optional
        Contact time, s (default: the first sample); times are measured
        from it.
    free_flight_m : float
        Free-flight distance relative to the vehicle, m (0.065).
    restraint_m : float
        Restraint-phase distance, m (0.235).
    gravity : float
        g used to express OLC in g, m/s^2.

    Returns
    -------
    OLC
        NaN with a note if the occupant does not complete a phase.

    Examples
    --------
    A constant deceleration D gives exactly
    ``OLC = D (1 + free_flight_m / restraint_m)`` (derived in the tests):

    >>> import numpy as np
    >>> t = np.linspace(0.0, 0.2, 2001)
    >>> round(olc(t, np.full_like(t, -100.0)).value_mps2, 6)
    127.659574
    """
    g = check_gravity(gravity)
    ff = check_positive("free_flight_m", free_flight_m)
    rs = check_positive("restraint_m", restraint_m)
    t, a = series(time, accel, "acceleration")
    t, (a,) = from_contact(t, [a], t0)
    rel = _relative(t, a)
    u, s = rel.r, rel.y

    t1 = first_crossing(t, s - ff, lambda x: float(rel.value(x)) - ff)
    if t1 is None:
        return OLC(NAN, NAN, NAN, NAN, (
            f"OLC undefined: the virtual occupant moves only {s.max():.4g} m "
            f"relative to the vehicle within the record, less than the "
            f"{ff:g} m free flight (pulse too short or too weak)",))
    s1 = float(rel.value(t1))

    def gap(x):
        return float(rel.value(x)) - s1 - 0.5 * float(rel.rate(x)) * (x - t1) - rs

    k = int(np.searchsorted(t, t1, side="right"))
    tt = np.concatenate(([t1], t[k:]))
    samples = s[k:] - s1 - 0.5 * u[k:] * (t[k:] - t1) - rs
    t2 = first_crossing(tt, np.concatenate(([-rs], samples)), gap)
    if t2 is None or t2 <= t1:
        return OLC(NAN, NAN, float(t1), NAN, (
            f"OLC undefined: the virtual occupant does not complete the "
            f"{rs:g} m restraint phase within the record (t1 = {t1:.4g} s)",))
    value = float(rel.rate(t2)) / (t2 - t1)
    return OLC(value_g=value / g, value_mps2=value, t1_s=float(t1), t2_s=float(t2))


def thiv(
    time,
    ax,
    ay=None,
    *,
    yaw_rate=None,
    t0: float | None = None,
    dx_m: float = 0.6,
    dy_m: float = 0.3,
    head_x0_m: float = 0.0,
    head_y0_m: float = 0.0,
    phd_window_s: float = 0.010,
    gravity: float = G,
) -> THIV:
    """THIV and PHD of a vehicle pulse (EN 1317-1:2010).

    Parameters
    ----------
    time : array_like
        Sample times, s.
    ax : array_like
        Vehicle x acceleration (vehicle frame, forward positive), m/s^2.
    ay : array_like, optional
        Vehicle y acceleration (vehicle frame), m/s^2; omitted: 1-D THIV.
    yaw_rate : array_like, optional
        Yaw rate, rad/s (zero at contact); omitted: no rotation.
    t0 : float, optional
        Contact time, s (default: the first sample); times are measured from it.
    dx_m, dy_m : float
        Distances from the head to the front/rear and side surfaces, m
        (EN 1317-1: 0.6 and 0.3).
    head_x0_m, head_y0_m : float
        Head start point relative to the point the accelerations are
        measured at, vehicle frame, m (default: the same point).
    phd_window_s : float
        PHD moving-average window, s (0.010).
    gravity : float
        g used to express PHD in g, m/s^2.

    Returns
    -------
    THIV
        THIV in km/h and PHD in g; NaN with notes where undefined.
    """
    g = check_gravity(gravity)
    dx = check_positive("dx_m", dx_m)
    dy = check_positive("dy_m", dy_m)
    wn = check_positive("phd_window_s", phd_window_s)
    t, axv = series(time, ax, "x acceleration")
    channels = [axv]
    for name, arr in (("y acceleration", ay), ("yaw rate", yaw_rate)):
        if arr is None:
            channels.append(None)
            continue
        channels.append(series(time, arr, name)[1])
    for v in (head_x0_m, head_y0_m):
        if not np.isfinite(v):
            raise InputError(f"head start point must be finite, got {v!r}")
    t, (axv, ayv, wz) = from_contact(t, channels, t0)
    planar = ayv is not None or wz is not None
    ayv = np.zeros_like(axv) if ayv is None else ayv
    wz = np.zeros_like(axv) if wz is None else wz

    psi = Piecewise(t, wz)  # psi(t) = integral of yaw rate, psi(0) = 0
    c, sn = np.cos(psi.y), np.sin(psi.y)
    relx = _relative(t, axv * c - ayv * sn)  # ground-frame head - vehicle
    rely = _relative(t, axv * sn + ayv * c)
    x0, y0 = float(head_x0_m), float(head_y0_m)

    def body(tq):
        """Head position in vehicle axes minus its start, at time(s) tq."""
        p = psi.value(tq)
        X, Y = relx.value(tq) + x0, rely.value(tq) + y0
        cp, sp = np.cos(p), np.sin(p)
        return cp * X + sp * Y - x0, -sp * X + cp * Y - y0

    def gap(tq):
        xb, yb = body(tq)
        return np.maximum(np.abs(xb) - dx, np.abs(yb) - dy)

    bx, by = body(t)
    samples = np.maximum(np.abs(bx) - dx, np.abs(by) - dy)
    T = first_crossing(t, samples, lambda x: float(gap(x)))
    notes: list[str] = []
    if T is None:
        reach = float(np.max(np.abs(bx)))
        notes.append(
            f"THIV and PHD undefined: the head moves at most {reach:.4g} m forward"
            + (f" and {float(np.max(np.abs(by))):.4g} m sideways" if planar else "")
            + " relative to the vehicle within the record "
            f"(surfaces at {dx:g} m" + (f" / {dy:g} m)" if planar else ")"))
        return THIV(NAN, NAN, None, NAN, NAN, tuple(notes))
    xb, yb = body(T)
    if abs(xb) - dx >= abs(yb) - dy:
        surface = "front" if xb > 0 else "rear"
    else:
        surface = "left" if yb > 0 else "right"
    X, Y = float(relx.value(T)) + x0, float(rely.value(T)) + y0
    w = float(psi.rate(T))
    vx = float(relx.rate(T)) + w * Y  # U - omega x r, ground frame
    vy = float(rely.rate(T)) - w * X
    thiv_kmh = mps_to_kmh(float(np.hypot(vx, vy)))

    starts = window_starts(t, wn, after=T)
    if starts.size == 0:
        notes.append(
            f"PHD undefined: less than {wn:g} s of record after head contact "
            f"(T = {T:.4g} s)")
        phd = phd_t = NAN
    else:
        mx = window_means(Piecewise(t, axv), starts, wn)
        my = window_means(Piecewise(t, ayv), starts, wn)
        res = np.hypot(mx, my)
        i = int(np.argmax(res))
        phd, phd_t = float(res[i]) / g, float(starts[i])
    return THIV(thiv_kmh, float(T), surface, phd, phd_t, tuple(notes))
