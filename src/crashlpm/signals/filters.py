"""Filters for crash signals.

- :func:`cfc_filter`: the channel frequency class filters of SAE J211-1
  (Rev. MAR95 and later, Appendix C; identical in ISO 6487:2015): a
  two-pole Butterworth low-pass run forward and backward, which makes it a
  zero-phase four-pole filter. CFC 60, 180, 600 and 1000 are the classes of
  the standard; any positive class is accepted.
- :func:`fir_lowpass`: Munyazikwiye et al.'s FIR low-pass (window method, Kaiser
  window; order 30 and 500 Hz at 10 kHz in Munyazikwiye et al. 2018), so their pipeline can
  be repeated exactly.

End effects: a recursive filter needs a history it does not have at the
first sample. Both filters pad the signal at each end before filtering and
cut the padding afterwards; the padding is explicit (``pad`` argument):

- ``"odd"`` (default): point reflection about the end sample,
  ``2 x[0] - x[k]``; keeps the end value and slope, the usual choice for
  crash pulses (it is what ``scipy.signal.filtfilt`` does too).
- ``"even"``: mirror reflection ``x[k]``.
- ``"constant"``: repeat the end sample (J211-1 suggests extending the data
  this way when no pre-event data exist).
- ``"none"``: no padding (the filter starts from rest).

The padding length defaults to the filter's settling time (about 1.5 cycles
of its cut-off, at least 10 samples), clipped to the signal length.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .checks import uniform_step

__all__ = [
    "CFC_CLASSES",
    "MIN_RATE_PER_CFC",
    "min_sample_rate_hz",
    "cfc_coefficients",
    "cfc_filter",
    "fir_kaiser_taps",
    "fir_lowpass",
    "parse_filter",
    "apply_filter",
    "filter_name",
]

#: the channel frequency classes named by SAE J211-1 / ISO 6487
CFC_CLASSES = (60, 180, 600, 1000)

_PADS = ("odd", "even", "constant", "none")


#: fewest samples per second per hertz of channel frequency class. SAE
#: J211-1 recommends sampling a data channel at no less than 10 times its
#: class F_H (= CFC, Hz): 10 kHz for CFC 1000. The bilinear formula of
#: Appendix C itself breaks down only below 2 x 2.0775 x CFC (the Nyquist
#: rate of its design frequency), but between the two its response near
#: F_H is warped away from the analogue Butterworth's.
MIN_RATE_PER_CFC = 10.0


def min_sample_rate_hz(cfc: float) -> float:
    """Lowest sample rate, Hz, at which crashlpm applies a CFC ``cfc`` filter.

    ``MIN_RATE_PER_CFC x CFC``: SAE J211-1's recommended minimum sampling
    rate of a channel of that class (10 kHz for CFC 1000, 600 Hz for CFC 60).
    """
    return MIN_RATE_PER_CFC * float(cfc)


def cfc_coefficients(cfc: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of one pass of the SAE J211-1 CFC filter.

    Implements J211-1 Appendix C literally::

        wd = 2 pi CFC 2.0775
        wa = sin(wd T / 2) / cos(wd T / 2)
        a0 = wa^2 / (1 + sqrt(2) wa + wa^2),  a1 = 2 a0,  a2 = a0
        b1 = -2 (wa^2 - 1) / (1 + sqrt(2) wa + wa^2)
        b2 = (-1 + sqrt(2) wa - wa^2) / (1 + sqrt(2) wa + wa^2)
        Y[t] = a0 X[t] + a1 X[t-1] + a2 X[t-2] + b1 Y[t-1] + b2 Y[t-2]

    Parameters
    ----------
    cfc : float
        Channel frequency class, Hz (60, 180, 600, 1000).
    dt : float
        Sample interval T, s; the sample rate 1 / T must be at least
        :func:`min_sample_rate_hz` (10 x CFC).

    Returns
    -------
    b, a : ndarray
        Numerator and denominator in :func:`scipy.signal.lfilter` form
        (``a = [1, -b1, -b2]``).

    Raises
    ------
    InputError
        for a sample rate below 10 x CFC, naming the rate needed.
    """
    if not (np.isfinite(cfc) and cfc > 0):
        raise InputError(f"CFC class must be a positive number of Hz, got {cfc!r}")
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"sample interval must be positive, got {dt!r}")
    need_hz = min_sample_rate_hz(cfc)
    if 1.0 / dt < need_hz * (1.0 - 1e-9):  # 1e-9: a 10 kHz step read from text
        raise InputError(
            f"CFC {cfc:g} needs a sample rate of at least {need_hz:.6g} Hz "
            f"({MIN_RATE_PER_CFC:g} x CFC, as SAE J211-1 recommends); "
            f"the signal has {1 / dt:.6g} Hz"
        )
    wd = 2.0 * np.pi * cfc * 2.0775
    half = wd * dt / 2.0
    wa = np.sin(half) / np.cos(half)
    r2 = np.sqrt(2.0)
    den = 1.0 + r2 * wa + wa * wa
    a0 = wa * wa / den
    b1 = -2.0 * (wa * wa - 1.0) / den
    b2 = (-1.0 + r2 * wa - wa * wa) / den
    return np.array([a0, 2.0 * a0, a0]), np.array([1.0, -b1, -b2])


def _pad_len(n: int, settle: int, pad_len: int | None) -> int:
    m = max(settle, 10) if pad_len is None else int(pad_len)
    if m < 0:
        raise InputError(f"pad_len must be >= 0, got {pad_len}")
    return min(m, n - 1)


def _padded(x: np.ndarray, m: int, pad: str) -> np.ndarray:
    if pad not in _PADS:
        raise InputError(f"unknown padding {pad!r}; expected one of {', '.join(_PADS)}")
    if pad == "none" or m == 0:
        return x
    head, tail = x[1 : m + 1][::-1], x[-m - 1 : -1][::-1]
    if pad == "odd":
        head, tail = 2.0 * x[0] - head, 2.0 * x[-1] - tail
    elif pad == "constant":
        head, tail = np.full(m, x[0]), np.full(m, x[-1])
    return np.concatenate((head, x, tail))


def _sps():
    """scipy.signal, imported when an FIR filter first runs (it takes most of a second)."""
    from scipy import signal

    return signal


def _steady_state(b, a) -> tuple[float, float]:
    """Initial state of :func:`_recursion` for a unit input held since ever:
    ``scipy.signal.lfilter_zi``'s solve of ``(I - A) z = B`` for two poles."""
    b0, b1, b2 = (float(v) for v in b)
    a1, a2 = float(a[1]), float(a[2])
    z = np.linalg.solve(np.array([[1.0 + a1, -1.0], [a2, 1.0]]),
                        np.array([b1 - a1 * b0, b2 - a2 * b0]))
    return float(z[0]), float(z[1])


def _recursion(b, a, x: np.ndarray, z: tuple[float, float]) -> np.ndarray:
    """One pass of J211-1's difference equation from state ``z`` (``a[0] = 1``).

    The transposed direct form, with the operations in the order of
    ``scipy.signal.lfilter``, so that both give the same numbers. A plain loop:
    a record of crash test length (thousands of samples) takes milliseconds,
    where importing scipy.signal takes most of a second of every command.
    """
    b0, b1, b2 = (float(v) for v in b)
    a1, a2 = float(a[1]), float(a[2])
    z0, z1 = z
    y = []
    append = y.append
    for xn in x.tolist():
        yn = z0 + b0 * xn
        z0 = z1 + xn * b1 - yn * a1
        z1 = xn * b2 - yn * a2
        append(yn)
    return np.array(y)


def _forward_backward(b, a, x, m, pad):
    xp = _padded(x, m, pad)
    # start each pass from the steady state of its first sample, as J211
    # asks for a filter "initialised" on the data (no start-up transient)
    z0, z1 = _steady_state(b, a)
    y = _recursion(b, a, xp, (z0 * xp[0], z1 * xp[0]))
    y = _recursion(b, a, y[::-1], (z0 * y[-1], z1 * y[-1]))[::-1]
    return y[m : m + x.size] if (pad != "none" and m) else y


def cfc_filter(
    values,
    *,
    cfc: float,
    dt: float | None = None,
    time=None,
    pad: str = "odd",
    pad_len: int | None = None,
) -> np.ndarray:
    """Filter a signal with an SAE J211-1 / ISO 6487 CFC filter.

    Parameters
    ----------
    values : array_like, shape (n,)
        Samples (any unit; the filter is linear).
    cfc : float
        Channel frequency class, Hz.
    dt, time :
        The sample interval in s, or the (uniform) sample times to take it
        from; exactly one.
    pad : {"odd", "even", "constant", "none"}
        End padding (module notes).
    pad_len : int, optional
        Padding samples at each end; default ~1.5 cut-off periods.

    Returns
    -------
    ndarray, shape (n,)
        The filtered signal, zero phase.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 0.2, 1e-4)
    >>> y = cfc_filter(np.sin(2 * np.pi * 10 * t), cfc=60, dt=1e-4)
    >>> bool(abs(y[1000] - np.sin(2 * np.pi * 10 * t[1000])) < 1e-2)
    True
    """
    dt = _step(dt, time)
    x = _signal(values, "CFC")
    b, a = cfc_coefficients(cfc, dt)
    settle = int(np.ceil(1.5 / (cfc * dt)))
    return _forward_backward(b, a, x, _pad_len(x.size, settle, pad_len), pad)


def fir_kaiser_taps(*, order: int = 30, cutoff_hz: float = 500.0, fs_hz: float = 10_000.0,
                    beta: float = 0.5) -> np.ndarray:
    """Taps of a window-method FIR low-pass with a Kaiser window.

    Munyazikwiye et al. design it as MATLAB ``fir1(order, cutoff / (fs / 2),
    kaiser(order + 1, beta))``; MATLAB's default Kaiser ``beta`` is 0.5,
    used here unless given. The taps are normalised to unit gain at 0 Hz.

    Parameters
    ----------
    order : int
        Filter order (number of taps minus one); 30 in Munyazikwiye et al. 2018.
    cutoff_hz : float
        Cut-off (-6 dB) frequency, Hz; 500 in Munyazikwiye et al. 2018.
    fs_hz : float
        Sample rate, Hz; 10 000 in Munyazikwiye et al. 2018.
    beta : float
        Kaiser window shape parameter.
    """
    if order < 1 or int(order) != order:
        raise InputError(f"FIR order must be a positive integer, got {order!r}")
    if not (0 < cutoff_hz < fs_hz / 2):
        raise InputError(
            f"FIR cut-off {cutoff_hz:g} Hz must lie between 0 and half the sample rate "
            f"({fs_hz / 2:g} Hz)"
        )
    return _sps().firwin(int(order) + 1, cutoff_hz, window=("kaiser", float(beta)),
                       fs=fs_hz, scale=True)


def fir_lowpass(
    values,
    *,
    dt: float | None = None,
    time=None,
    order: int = 30,
    cutoff_hz: float = 500.0,
    beta: float = 0.5,
    zero_phase: bool = True,
    pad: str = "odd",
) -> np.ndarray:
    """Low-pass a signal with Munyazikwiye et al.'s FIR Kaiser filter.

    Parameters
    ----------
    values : array_like, shape (n,)
        Samples.
    dt, time :
        Sample interval (s) or uniform sample times; exactly one.
    order, cutoff_hz, beta :
        See :func:`fir_kaiser_taps`; the sample rate is ``1 / dt``.
    zero_phase : bool
        True (default): run forward and backward (no delay, squared
        magnitude response). False: one causal pass as MATLAB ``filter``
        does, compensated for the filter's group delay of ``order / 2``
        samples so that the pulse is not shifted in time.
    pad : {"odd", "even", "constant", "none"}
        End padding, ``order`` samples at each end.
    """
    dt = _step(dt, time)
    x = _signal(values, "FIR")
    taps = fir_kaiser_taps(order=order, cutoff_hz=cutoff_hz, fs_hz=1.0 / dt, beta=beta)
    m = min(int(order), x.size - 1) if pad != "none" else 0
    xp = _padded(x, m, pad)
    if zero_phase:
        y = _sps().filtfilt(taps, [1.0], xp, padtype=None)
    else:
        delay = int(order) // 2
        ext = np.concatenate((xp, np.full(delay, xp[-1])))
        y = _sps().lfilter(taps, [1.0], ext)[delay:]
    return y[m : m + x.size] if m else y


def _signal(values, what: str) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < 3:
        raise InputError(f"{what} filter needs a 1-D signal of 3 samples or more, got shape {x.shape}")
    if not np.isfinite(x).all():
        raise InputError(f"{what} filter: signal holds NaN or inf")
    return x


def _step(dt, time) -> float:
    if (dt is None) == (time is None):
        raise InputError("give exactly one of dt (s) and time (array of s)")
    if dt is None:
        return uniform_step(time)
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"sample interval must be positive, got {dt!r}")
    return dt


#: the largest FIR order parse_filter takes (Munyazikwiye et al.'s filter is of order 30)
MAX_FIR_ORDER = 10_000


def parse_filter(spec: str | None) -> dict | None:
    """Parse a filter name as given on the command line.

    Accepted: ``none``, ``cfc60``, ``cfc180``, ``cfc600``, ``cfc1000``,
    ``cfc<N>`` for another class, ``fir`` (Munyazikwiye et al.'s order-30 Kaiser
    500 Hz FIR) and ``fir:<order>:<cutoff_hz>``.

    Returns
    -------
    dict or None
        ``{"kind": "cfc", "cfc": 60}`` / ``{"kind": "fir", "order": 30,
        "cutoff_hz": 500.0}``; None for no filter.
    """
    if spec is None:
        return None
    s = spec.strip().lower().replace(" ", "")
    if s in ("", "none", "raw", "off"):
        return None
    if s.startswith("cfc"):
        num = s[3:].lstrip("-_")
        try:
            cfc = float(num)
        except ValueError:
            cfc = float("nan")
        if not (np.isfinite(cfc) and cfc > 0):
            raise InputError(
                f"unknown filter {spec!r}; expected none, cfc60, cfc180, cfc600, cfc1000 or fir"
            )
        return {"kind": "cfc", "cfc": int(cfc) if cfc < 1e6 and cfc == int(cfc) else cfc}
    if s == "fir":
        return {"kind": "fir", "order": 30, "cutoff_hz": 500.0}
    if s.startswith("fir:"):
        parts = s.split(":")
        try:
            order, cutoff = int(parts[1]), float(parts[2])
            if len(parts) != 3:
                raise ValueError
        except (ValueError, IndexError):
            raise InputError(f"filter {spec!r}: expected fir:<order>:<cutoff_hz>") from None
        if not 1 <= order <= MAX_FIR_ORDER:
            raise InputError(f"filter {spec!r}: the FIR order must be 1 to {MAX_FIR_ORDER}, "
                             f"got {order}")
        return {"kind": "fir", "order": order, "cutoff_hz": cutoff}
    raise InputError(
        f"unknown filter {spec!r}; expected none, cfc60, cfc180, cfc600, cfc1000 or fir"
    )


def apply_filter(values, *, dt: float, spec: dict | str | None) -> np.ndarray:
    """Apply a filter described by :func:`parse_filter` (or its text)."""
    if isinstance(spec, str) or spec is None:
        spec = parse_filter(spec)
    if spec is None:
        return np.asarray(values, dtype=float).copy()
    if spec["kind"] == "cfc":
        return cfc_filter(values, cfc=spec["cfc"], dt=dt)
    return fir_lowpass(values, dt=dt, order=spec["order"], cutoff_hz=spec["cutoff_hz"])


def filter_name(spec: dict | None) -> str:
    """Canonical short name of a filter spec (``"cfc60"``, ``"fir:30:500"``, ``"none"``)."""
    if spec is None:
        return "none"
    if spec["kind"] == "cfc":
        return f"cfc{spec['cfc']}"
    return f"fir:{spec['order']}:{spec['cutoff_hz']:g}"
