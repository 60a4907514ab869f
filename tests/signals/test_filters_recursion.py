"""The CFC filter's own recursion against scipy.signal.lfilter, and the imports it spares."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal as sps

from crashlpm.signals.filters import _forward_backward, _recursion, _steady_state, cfc_coefficients


@pytest.mark.parametrize("cfc, dt", [(60, 1e-4), (180, 1e-4), (600, 5e-5), (1000, 1e-4)])
def test_one_pass_is_lfilter_to_the_last_bit(cfc, dt):
    x = np.random.default_rng(cfc).standard_normal(3000).cumsum()
    b, a = cfc_coefficients(cfc, dt)
    zi = sps.lfilter_zi(b, a)
    np.testing.assert_array_equal(np.array(_steady_state(b, a)), zi)
    ref = sps.lfilter(b, a, x, zi=zi * x[0])[0]
    np.testing.assert_array_equal(_recursion(b, a, x, tuple(zi * x[0])), ref)


def test_forward_backward_is_scipys_two_passes_and_holds_a_constant():
    b, a = cfc_coefficients(60, 1e-4)
    x = np.sin(np.linspace(0.0, 20.0, 2000)) + 0.1 * np.random.default_rng(1).standard_normal(2000)
    zi = sps.lfilter_zi(b, a)
    xp = np.concatenate((2 * x[0] - x[40:0:-1], x, 2 * x[-1] - x[-2:-42:-1]))
    y = sps.lfilter(b, a, xp, zi=zi * xp[0])[0]
    y = sps.lfilter(b, a, y[::-1], zi=zi * y[-1])[0][::-1][40:40 + x.size]
    np.testing.assert_allclose(_forward_backward(b, a, x, 40, "odd"), y, rtol=0, atol=1e-12)
    # a steady input stays where it is from the first sample on (no start-up transient)
    np.testing.assert_allclose(_forward_backward(b, a, np.full(500, 3.5), 0, "none"), 3.5,
                               rtol=1e-12)


def test_a_cfc_filter_does_not_import_scipy_signal():
    probe = ("import sys, json, numpy as np; from crashlpm.signals import cfc_filter; "
             "t = np.arange(0, 0.2, 1e-4); cfc_filter(np.sin(60 * t), cfc=60, dt=1e-4); "
             "print(json.dumps([m for m in ('scipy.signal', 'scipy.stats') if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert json.loads(out) == []
