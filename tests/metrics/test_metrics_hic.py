"""HIC15 / HIC36: closed form of a half-sine, brute force, crashmetrics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from crashmetrics.pedestrian.hic import calculate_hic
from scipy.optimize import brentq

from crashlpm.errors import InputError
from crashlpm.metrics import head_metrics, hic, hic15, hic36
from crashlpm.units import G


def half_sine_g(A_g, T, dt=1e-5, pad=0.01):
    """Resultant head acceleration, m/s^2: A sin(pi t / T) on [0, T], zero
    for ``pad`` s either side."""
    t = np.arange(-pad, T + pad + dt / 2, dt)
    tau = np.clip(t, 0.0, T)
    return t, A_g * G * np.sin(np.pi * tau / T)


def hic_half_sine(A, T, W):
    """Closed form. A window of length w centred on the peak holds
    (2AT/pi) sin(pi w / 2T), so HIC(w) = w^-1.5 [(2AT/pi) sin u]^2.5 with
    u = pi w / 2T; it grows while tan u > (5/3) u and is largest at the
    root u* of tan u = (5/3) u, or at the longest window W if shorter."""
    u_star = brentq(lambda u: math.tan(u) - 5 * u / 3, 0.5, 1.5, xtol=1e-15)
    w = min(2 * T * u_star / np.pi, W)
    u = np.pi * w / (2 * T)
    value = w ** -1.5 * (2 * A * T / np.pi * math.sin(u)) ** 2.5
    return value, T / 2 - w / 2, T / 2 + w / 2


@pytest.mark.parametrize("A, T", [(80.0, 0.010), (60.0, 0.030)])
def test_hic_of_half_sine(A, T):
    t, a = half_sine_g(A, T)
    for W in (0.015, 0.036):
        value, t1, t2 = hic_half_sine(A, T, W)
        r = hic(t, a, window_s=W)
        # trapezoid error of the integral (pi dt / T)^2 / 12 = 8e-7 at
        # T = 10 ms, times 2.5 in HIC
        assert r.value == pytest.approx(value, rel=4e-6)
        assert r.t1_s == pytest.approx(t1, abs=1.5e-5)
        assert r.t2_s == pytest.approx(t2, abs=1.5e-5)
        assert r.t2_s - r.t1_s <= W * (1 + 1e-9)
    # T = 10 ms: the optimum (0.667 T) fits both windows; T = 30 ms: HIC15
    # is held to 15 ms and smaller than HIC36
    h15, h36 = hic15(t, a).value, hic36(t, a).value
    if T == 0.010:
        assert h15 == pytest.approx(h36, rel=1e-12)
    else:
        assert h15 < h36
        assert hic15(t, a).t2_s - hic15(t, a).t1_s == pytest.approx(0.015, abs=1e-9)


def brute_force(t, a_g, W):
    best = (-1.0, 0, 0)
    F = np.concatenate(([0.0], np.cumsum(0.5 * (a_g[1:] + a_g[:-1]) * np.diff(t))))
    for i in range(t.size):
        for j in range(i + 1, t.size):
            d = t[j] - t[i]
            if d > W * (1 + 1e-9):
                break
            val = d * ((F[j] - F[i]) / d) ** 2.5
            if val > best[0]:
                best = (val, i, j)
    return best[0], t[best[1]], t[best[2]]


@pytest.mark.parametrize("jitter", [False, True])
def test_hic_equals_brute_force_double_loop(jitter):
    rng = np.random.default_rng(11)
    n = 300
    t = np.arange(n) * 1e-4
    if jitter:  # non-uniform sampling
        t = t + rng.uniform(-3e-5, 3e-5, n)
    a = np.abs(60 * np.sin(np.pi * t / t[-1]) + rng.normal(0, 8, n)) * G
    for W in (0.015, 0.036):
        v, t1, t2 = brute_force(t, a / G, W)
        r = hic(t, a, window_s=W)
        assert r.value == pytest.approx(v, rel=1e-12)
        assert (r.t1_s, r.t2_s) == (t1, t2)


def test_hic_matches_crashmetrics_on_noisy_pulse():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 0.06, 1e-4)
    a = np.abs(70 * np.sin(np.pi * np.clip(t - 0.01, 0, 0.025) / 0.025)
               + rng.normal(0, 3, t.size))
    for W in (15.0, 36.0):
        ours = hic(t, a * G, window_s=W / 1000)
        theirs = calculate_hic(t, a, window_ms=W)
        assert ours.value == pytest.approx(theirs.value, rel=1e-10)
        assert ours.t1_s == pytest.approx(theirs.start_time, abs=1e-12)
        assert ours.t2_s == pytest.approx(theirs.end_time, abs=1e-12)


@pytest.mark.data
def test_head_metrics_real_driver_head(driver_head):
    t, (ax, ay, az) = driver_head
    h = head_metrics(t, ax, ay, az)
    r = np.sqrt(ax**2 + ay**2 + az**2) / G
    c15 = calculate_hic(t, r, window_ms=15.0)
    c36 = calculate_hic(t, r, window_ms=36.0)
    assert h.hic15 == pytest.approx(c15.value, rel=1e-10)
    assert h.hic36 == pytest.approx(c36.value, rel=1e-10)
    assert (h.hic15_t1_s, h.hic15_t2_s) == pytest.approx((c15.start_time, c15.end_time), abs=1e-12)
    assert h.hic15 == pytest.approx(139.976, abs=1e-3)
    assert h.hic36 == pytest.approx(268.837, abs=1e-3)
    assert h.peak_resultant_g == pytest.approx(47.400, abs=1e-3)
    assert h.clip3ms_resultant_g == pytest.approx(41.737, abs=1e-3)


def test_head_metrics_resultant_of_components():
    # the same half-sine split over three axes gives the 1-D values
    t, a = half_sine_g(80.0, 0.010)
    ux, uy, uz = np.array([2.0, -3.0, 6.0]) / 7.0
    h = head_metrics(t, ux * a, uy * a, uz * a)
    assert h.hic15 == pytest.approx(hic_half_sine(80.0, 0.010, 0.015)[0], rel=4e-6)
    assert h.hic15 == pytest.approx(hic15(t, a).value, rel=1e-12)
    assert h.hic15 == pytest.approx(h.hic36, rel=1e-12)
    assert h.peak_resultant_g == pytest.approx(80.0, rel=1e-12)
    assert h.clip3ms_resultant_g == pytest.approx(80 * math.cos(np.pi * 0.003 / 0.020), rel=1e-8)


def test_hic_constant_and_errors():
    t = np.linspace(0.0, 0.05, 501)
    a = np.full_like(t, 40 * G)
    assert hic15(t, a).value == pytest.approx(0.015 * 40**2.5, rel=1e-12)
    assert hic36(t, a).value == pytest.approx(0.036 * 40**2.5, rel=1e-12)
    assert hic15(t, np.zeros_like(t)).value == 0.0
    with pytest.raises(InputError, match="negative"):
        hic(t, -a)
    with pytest.raises(InputError, match="window_s"):
        hic(t, a, window_s=0.0)


@pytest.mark.data
def test_hic_of_analyzed_head_channel_matches_crashmetrics_chain(v10146):
    # the documented chain, built from crashmetrics alone on the raw files:
    # pre-trigger mean off, CFC 1000, resultant of channels 1-3, from contact
    from crashmetrics.signals import cfc_filter

    from crashlpm.analysis import analyze_channel
    from crashlpm.io import open_test

    comps = []
    for n in (1, 2, 3):
        d = np.loadtxt(v10146 / f"v10146.{n:03d}")
        t, a_g = d[:, 0], d[:, 1]
        comps.append(cfc_filter(t, a_g - a_g[t < 0].mean(), 1000))
    r = np.sqrt(sum(c**2 for c in comps))
    keep = t >= 0.0
    c15 = calculate_hic(t[keep], r[keep], window_ms=15.0)
    c36 = calculate_hic(t[keep], r[keep], window_ms=36.0)
    h = analyze_channel(open_test(v10146), 1).head
    assert h.channels == (1, 2, 3)
    assert h.hic15 == pytest.approx(c15.value, rel=1e-4)
    assert h.hic36 == pytest.approx(c36.value, rel=1e-4)
    assert (h.hic15_t1_s, h.hic15_t2_s) == pytest.approx((c15.start_time, c15.end_time), abs=1e-6)


def test_a_tie_of_windows_gives_the_earliest_whatever_the_clock():
    # a 60 g plateau of 30 ms: every 15 ms window inside has the same HIC; rounding of a
    # shifted clock must not move the window found (the earliest of the equal ones)
    t = np.arange(0.0, 0.1, 1e-4)
    a = np.where((t >= 0.02) & (t < 0.05), 60.0 * 9.80665, 0.0)
    h0 = hic15(t, a)
    for shift in (0.5, 1.7, 123.4):
        h = hic15(t + shift, a)
        assert h.value == pytest.approx(h0.value, rel=1e-9)
        assert h.t1_s - shift == pytest.approx(h0.t1_s, abs=1e-9)
        assert h.t2_s - shift == pytest.approx(h0.t2_s, abs=1e-9)
    assert h0.t1_s == pytest.approx(0.02, abs=1e-9) and h0.t2_s - h0.t1_s == pytest.approx(0.015, abs=2e-4)
