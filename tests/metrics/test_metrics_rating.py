"""ISO/TS 18571 rating: crashlpm's own scores against objective-rating-metrics, the
DTW path against a plain dynamic programme, and the imports it does not need."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from crashlpm.errors import InputError
from crashlpm.metrics.iso18571 import dtw_path, phase_shift, rate
from crashlpm.metrics.rating import ISO18571_DT, iso18571
from crashlpm.units import G

T = np.linspace(0.0, 0.1, 1001)


def test_identical_curves_rate_one():
    a = np.sin(40.0 * T) * np.exp(-10.0 * T)
    r = iso18571(T, a, a)
    assert r.overall == pytest.approx(1.0)
    assert min(r.corridor, r.phase, r.magnitude, r.slope) == pytest.approx(1.0)
    assert r.window_s == (0.0, 0.1)


def test_a_curve_further_off_rates_lower():
    a = np.sin(40.0 * T)
    near, far = iso18571(T, a, 1.05 * a), iso18571(T, a, 1.6 * a)
    assert 0.0 <= far.overall < near.overall < 1.0
    assert far.magnitude < near.magnitude


def test_mismatched_lengths_are_bad_input():
    with pytest.raises(InputError, match="lengths differ"):
        iso18571(T, T, T[:-1])


# --- against the reference implementation -------------------------------------------

def _pulse(t, t0=0.0, peak=1.0, width=0.06):
    """A half-sine crash pulse (negative) starting at t0."""
    s = np.clip((t - t0) / width, 0.0, 1.0)
    return -peak * np.sin(np.pi * s) * (t >= t0)


_t = np.arange(0.0, 0.1, ISO18571_DT)
_rng = np.random.default_rng(18571)
PAIRS = {
    "detuned sine": (np.sin(40 * _t), np.sin(41 * _t)),
    "scaled by 1.3": (_pulse(_t), 1.3 * _pulse(_t)),
    "late by 4 ms": (_pulse(_t, 0.01), _pulse(_t, 0.014)),
    "early by 7 ms": (_pulse(_t, 0.01), _pulse(_t, 0.003)),
    "noisy": (_pulse(_t), _pulse(_t) + 0.15 * _rng.standard_normal(_t.size)),
    "flat start, other shape": (_pulse(_t, 0.02, 1.0, 0.05), _pulse(_t, 0.025, 0.9, 0.06) ** 3),
    "far off (scores at 0)": (_pulse(_t), -0.2 * _pulse(_t, 0.05)),
}


def _reference(r, c, dt):
    rating = pytest.importorskip("objective_rating_metrics.rating")
    t = np.arange(r.size) * dt
    o = rating.ISO18571(np.column_stack([t, r]), np.column_stack([t, c]), dt=dt)
    return {"overall": o.overall_rating(-1), "corridor": o.corridor_rating(-1),
            "phase": o.phase_rating(-1), "magnitude": o.magnitude_rating(-1),
            "slope": o.slope_rating(-1), "shift": o._n_eps}


@pytest.mark.parametrize("name", list(PAIRS))
def test_scores_agree_with_objective_rating_metrics(name):
    r, c = PAIRS[name]
    ref = _reference(r, c, ISO18571_DT)
    mine = rate(r, c, dt=ISO18571_DT)
    for key in ("overall", "corridor", "phase", "magnitude", "slope"):
        assert getattr(mine, key) == pytest.approx(ref[key], abs=1e-12), key
    assert abs(mine.shift) == ref["shift"]


def test_the_pairs_cover_shifts_both_ways_and_scores_across_the_range():
    scores = {name: rate(r, c, dt=ISO18571_DT) for name, (r, c) in PAIRS.items()}
    assert scores["late by 4 ms"].shift == 40 and scores["early by 7 ms"].shift == -70
    assert scores["far off (scores at 0)"].magnitude == 0.0
    overall = sorted(s.overall for s in scores.values())
    assert overall[0] < 0.4 and overall[-1] > 0.9


V10146_94 = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "nhtsa" / "v10146" / "v10146.094"


@pytest.mark.data
def test_real_floor_pulses_of_10146_rate_as_the_reference_does(ch93):
    """Left rear floor (93) of NHTSA test 10146 against the right (94), 0..120 ms."""
    t, a93 = ch93
    d = np.loadtxt(V10146_94)
    t94, a94 = d[:, 0], d[:, 1] * G
    a94 = a94 - a94[t94 < 0].mean()
    grid = np.arange(0.0, 0.12, ISO18571_DT)
    r, c = np.interp(grid, t, a93), np.interp(grid, t94, a94)
    ref = _reference(r, c, ISO18571_DT)
    mine = iso18571(grid, r, c)
    for key in ("overall", "corridor", "phase", "magnitude", "slope"):
        assert getattr(mine, key) == pytest.approx(ref[key], abs=1e-12), key
    assert 0.2 < mine.overall < 1.0


# --- the parts ----------------------------------------------------------------------

def _dtw_full(x, y, band):
    """The textbook recurrence on the full matrix, cell by cell (row order)."""
    n = x.size
    D = np.full((n, n), np.inf)
    for i in range(n):
        for j in range(max(0, i - band), min(n, i + band + 1)):
            cost = (x[i] - y[j]) ** 2
            if i == j == 0:
                D[i, j] = cost
                continue
            prev = min(D[i - 1, j] if i else np.inf, D[i, j - 1] if j else np.inf,
                       D[i - 1, j - 1] if i and j else np.inf)
            D[i, j] = prev + cost
    path = [(n - 1, n - 1)]
    i = j = n - 1
    while i or j:
        cand = [D[i - 1, j] if i else np.inf, D[i, j - 1] if j else np.inf,
                D[i - 1, j - 1] if i and j else np.inf]
        k = int(np.argmin(cand))
        i, j = (i - 1, j) if k == 0 else (i, j - 1) if k == 1 else (i - 1, j - 1)
        path.append((i, j))
    return D[n - 1, n - 1], np.array(path[::-1])


@pytest.mark.parametrize("n, band", [(30, 2), (47, 4), (60, 59), (25, 0)])
def test_dtw_path_is_the_full_matrix_dynamic_programme(n, band):
    rng = np.random.default_rng(n)
    x, y = rng.standard_normal(n).cumsum(), rng.standard_normal(n).cumsum()
    total, path = _dtw_full(x, y, band)
    i, j = dtw_path(x, y, band)
    np.testing.assert_array_equal(np.column_stack([i, j]), path)
    assert np.sum((x[i] - y[j]) ** 2) == pytest.approx(total, rel=1e-12)
    assert np.all(np.abs(i - j) <= band)


def test_dtw_path_of_a_curve_and_itself_is_the_diagonal():
    x = np.sin(np.linspace(0, 6, 80))
    i, j = dtw_path(x, x, 8)
    np.testing.assert_array_equal(i, np.arange(80))
    np.testing.assert_array_equal(j, np.arange(80))


def test_phase_shift_finds_a_known_delay_and_prefers_no_shift_for_a_flat_curve():
    r = _pulse(_t, 0.01)
    assert phase_shift(r, _pulse(_t, 0.0125)) == (25, -1)   # comparison late: moved left
    assert phase_shift(r, _pulse(_t, 0.0075)) == (25, 1)
    assert phase_shift(r, np.zeros_like(r)) == (0, 0)


def test_rating_imports_no_plotting_and_no_dtw_library():
    probe = ("import sys, json, numpy as np; from crashlpm.metrics.rating import iso18571; "
             "t = np.linspace(0, 0.1, 1001); iso18571(t, np.sin(40*t), np.sin(41*t)); "
             "print(json.dumps(sorted(m for m in ('dtwalign', 'seaborn', 'matplotlib', "
             "'scipy.stats', 'objective_rating_metrics', 'numba') if m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert json.loads(out) == []
