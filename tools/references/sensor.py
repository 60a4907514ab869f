"""What an accelerometer in a crash test adds to the true body acceleration.

The sensor sits on a local structure with one lightly damped mode
(frequency ``mode_hz``, damping ratio ``mode_zeta``), excited through its
base by the body's motion: the measured acceleration is the body's passed
through ``(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``, which rings at
the mode after every sharp change of the pulse. On top come white noise, a
constant offset (on the whole record, the pre-trigger samples included)
and ``pre_trigger_s`` of pre-trigger samples at ``t < 0``, all at
``rate_hz`` (10 kHz).

A sensor on a flexible floor (``floor_hz`` > 0) sits on a floor panel that
is itself a base-excited mode of the body (``floor_hz``, ``floor_zeta``):
the body's acceleration passes through the floor's mode and then the
sensor's. A floor mode of some tens of hertz lies inside the band of a CFC
60 filter: no filter takes it out, and no model of crashlpm has it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

G = 9.80665


@dataclass(frozen=True)
class Sensor:
    noise_g: float = 0.15
    offset_g: float = 0.02
    mode_hz: float = 180.0
    mode_zeta: float = 0.04
    pre_trigger_s: float = 0.02
    rate_hz: float = 10_000.0
    floor_hz: float = 0.0
    floor_zeta: float = 0.1

    def measure(self, t, a_mps2, *, seed: int, clean: bool = False):
        """``(time_s, measured_g)`` of a pulse sampled at ``1 / rate_hz`` from t = 0.

        With ``clean`` the noise-free body pulse in g, with the same
        pre-trigger samples (zeros) and no mode, noise or offset.
        """
        t = np.asarray(t, dtype=float)
        a = np.asarray(a_mps2, dtype=float) / G
        dt = 1.0 / self.rate_hz
        pre = np.arange(-round(self.pre_trigger_s / dt), 0) * dt
        tt = np.concatenate((pre, t))
        if clean:
            return tt, np.concatenate((np.zeros(pre.size), a))
        if self.floor_hz > 0:
            wf = 2.0 * np.pi * self.floor_hz
            floor = signal.lti([2.0 * self.floor_zeta * wf, wf * wf],
                               [1.0, 2.0 * self.floor_zeta * wf, wf * wf])
            _, a, _ = signal.lsim(floor, a, t)
        w = 2.0 * np.pi * self.mode_hz
        mode = signal.lti([2.0 * self.mode_zeta * w, w * w],
                          [1.0, 2.0 * self.mode_zeta * w, w * w])
        _, ring, _ = signal.lsim(mode, a, t)
        rng = np.random.default_rng(seed)
        y = np.concatenate((np.zeros(pre.size), ring))
        return tt, y + self.offset_g + self.noise_g * rng.standard_normal(tt.size)
