"""Two barrier references head-on: each car's own structure against the other's.

The truth of a collision of two cars whose barrier tests the family writes
(:class:`references.barrier.BarrierReference`), with the references' own
physics and apart from crashlpm's models: each car's body crushes its front
(:class:`references.elements.Crushable`: loading curve, memory, unloading
line, its own rate law on its own crush rate) against the interface where
the two cars meet, and its engine block, on its mounts, strikes that
interface through its own element once it has travelled its gap, as it
strikes the wall in the car's barrier test. The interface is massless.

The integration is a fine fixed step (``dt_s``, default 1e-5 s: a tenth of
the sample step) in plain Python: each car's body and engine by velocity
Verlet; at every step the interface's position is the root (scipy's
``brentq``) of the force balance

    ``F_front_a + F_engine_a = F_front_b + F_engine_b``

with every element at its travel relative to the interface and its rate
over the step (a backward difference). Every element's force rises with
its travel into the interface through its rate, so the balance falls
monotonically from one car's side to the other's and the bracket from
"car a's elements all clear of it" to "car b's all clear" holds the root;
where neither side touches, the force is zero.

Speeds are over the ground toward the other car; each car's quantities in
its own frame (toward the other positive). Records are kept at the sensor's
sample step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .barrier import BarrierReference
from .sensor import G

#: the integration step, s
DT_S = 1.0e-5


@dataclass(frozen=True)
class HeadOnRun:
    """The noise-free record of a head-on and its truth."""

    t: np.ndarray
    states: np.ndarray
    a_body: tuple[np.ndarray, np.ndarray]
    truth: dict


@dataclass(frozen=True)
class HeadOn:
    """Car a and car b, each a barrier reference, meeting front to front."""

    car_a: BarrierReference
    car_b: BarrierReference
    duration_s: float = 0.30

    @property
    def name(self) -> str:
        return f"{self.car_a.name}+{self.car_b.name}"

    def _car(self, ref: BarrierReference, mass_kg: float | None):
        mb, me = ref.masses(mass_kg)
        return ref.structure, ref.engine, mb, me

    def run(self, speed_a_kmh: float, speed_b_kmh: float, *, mass_a_kg: float | None = None,
            mass_b_kg: float | None = None, dt_s: float = DT_S) -> HeadOnRun:
        cars = [self._car(self.car_a, mass_a_kg), self._car(self.car_b, mass_b_kg)]
        h = float(dt_s)
        n = round(self.duration_s / h)
        every = max(1, round(1.0 / self.car_a.sensor.rate_hz / h))
        v0 = (speed_a_kmh / 3.6, speed_b_kmh / 3.6)
        # per car: body travel, speed, engine travel, speed, largest front and engine
        # travel into the interface, their travels a step ago
        st = [dict(x=0.0, v=v, xe=0.0, ve=v, a=0.0, ae=0.0, p=0.0, pe=0.0, t=0.0, te=0.0)
              for v in v0]
        xn = 0.0

        def side(k, c, xn_new, pred):
            """Force of car k's elements on the interface at position xn_new."""
            s_, eng, _mb, _me = cars[k]
            sign = 1.0 if k == 0 else -1.0
            tb = c["x"] - sign * xn_new
            f, _ = s_.forces(tb, (tb - c["t"]) / h, c["p"])
            if eng is not None:
                te = c["xe"] - sign * xn_new
                fe, _ = eng.element.forces(te, (te - c["te"]) / h, c["pe"])
                f += fe
                pred["fe"] = fe
            pred["fb"] = f - pred.get("fe", 0.0)
            pred["tb"], pred["te"] = tb, (c["xe"] - sign * xn_new)
            return f

        rec_t, rec = [], []
        force = 0.0
        for i in range(n + 1):
            if i > 0:
                for c in st:
                    c["x"] += c["v"] * h + 0.5 * c["a"] * h * h
                    c["xe"] += c["ve"] * h + 0.5 * c["ae"] * h * h
                lo = -max(st[1]["x"], st[1]["xe"])      # car b's elements all clear
                hi = max(st[0]["x"], st[0]["xe"])       # car a's elements all clear
                pa, pb = {}, {}

                def g(x, pa=pa, pb=pb):
                    return side(0, st[0], x, pa) - side(1, st[1], x, pb)

                if hi > lo and g(lo) > 0.0 > g(hi):
                    xn = brentq(g, lo, hi, xtol=1e-13)
                else:
                    xn = min(max(xn, lo), hi) if hi > lo else 0.5 * (lo + hi)
                fa = side(0, st[0], xn, pa)
                fb = side(1, st[1], xn, pb)
                force = 0.5 * (fa + fb)
                for c, pr, k in ((st[0], pa, 0), (st[1], pb, 1)):
                    s_, eng, mb, me = cars[k]
                    if s_.tracks(pr["tb"], (pr["tb"] - c["t"]) / h, c["p"]):
                        c["p"] = max(c["p"], pr["tb"])
                    c["t"] = pr["tb"]
                    fb_ = pr["fb"]
                    if eng is None:
                        an = -fb_ / mb
                        c["v"] += 0.5 * h * (c["a"] + an)
                        c["a"] = an
                        c["xe"], c["ve"] = c["x"], c["v"]
                        continue
                    if eng.element.tracks(pr["te"], (pr["te"] - c["te"]) / h, c["pe"]):
                        c["pe"] = max(c["pe"], pr["te"])
                    c["te"] = pr["te"]
                    vb_p, ve_p = c["v"] + c["a"] * h, c["ve"] + c["ae"] * h
                    fm = eng.mount_n_per_m * (c["xe"] - c["x"]) + \
                        eng.mount_n_s_per_m * (ve_p - vb_p)
                    an = (-fb_ + fm) / mb
                    aen = (-pr["fe"] - fm) / me
                    c["v"] += 0.5 * h * (c["a"] + an)
                    c["ve"] += 0.5 * h * (c["ae"] + aen)
                    c["a"], c["ae"] = an, aen
            if i % every == 0:
                rec_t.append(i * h)
                rec.append([st[0]["x"], st[0]["v"], st[0]["xe"], st[0]["ve"], st[0]["p"],
                            st[0]["pe"], st[1]["x"], st[1]["v"], st[1]["xe"], st[1]["ve"],
                            st[1]["p"], st[1]["pe"], xn, force, st[0]["a"], st[1]["a"]])
        t = np.array(rec_t)
        y = np.array(rec).T
        truth = self._truth(t, y, cars, *v0)
        return HeadOnRun(t=t, states=y, a_body=(y[14], y[15]), truth=truth)

    @staticmethod
    def _truth(t, y, cars, va, vb) -> dict:
        d = y[0] + y[6]
        closing = y[1] + y[7]
        c = np.flatnonzero((closing[:-1] > 0) & (closing[1:] <= 0))
        if c.size:
            k = int(c[0])
            tau = (t[k + 1] - t[k]) * closing[k] / (closing[k] - closing[k + 1])
            tm = float(t[k] + tau)
            dm = float(np.interp(tm, t, d))
            dm = max(dm, float(d[k]), float(d[k + 1]))
        else:
            j = int(np.argmax(d))
            tm, dm = float(t[j]), float(d[j])
        out = {"max_crush_m": dm, "time_of_max_crush_s": tm, "cars": []}
        for k, (car, v0) in enumerate(zip(cars, (va, vb))):
            _s, _eng, mb, me = car
            o = 6 * k
            # the car's velocity: its momentum over its mass (the engine's ringing on its
            # mounts after the impact is inside the car)
            v_end = (mb * y[o + 1, -1] + me * y[o + 3, -1]) / (mb + me)
            out["cars"].append({
                "max_crush_m": float(y[o + 4].max()),
                "delta_v_mps": float(v_end - v0),
                "peak_accel_g": float(np.abs(y[14 + k]).max() / G),
                "engine_max_travel_m": float(y[o + 5].max()),
            })
        m = [c_[2] + c_[3] for c_ in cars]
        p0 = m[0] * va - m[1] * vb
        p1 = ((cars[0][2] * y[1, -1] + cars[0][3] * y[3, -1])
              - (cars[1][2] * y[7, -1] + cars[1][3] * y[9, -1]))
        out["momentum_error"] = float(abs(p1 - p0) / (m[0] * va + m[1] * vb))
        out["force_n"] = y[13]
        return out
