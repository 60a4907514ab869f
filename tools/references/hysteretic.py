"""A car whose front is a hysteretic (Bouc-Wen) element, into a rigid barrier.

Written with :func:`scipy.integrate.solve_ivp`, apart from crashlpm's
models, none of which has a smooth hysteresis. The front's force is

    ``F = max(0, alpha k x + (1 - alpha) k z)``  for ``x > 0`` (0 otherwise),
    ``z' = v (A - |z|^n (beta sign(v z) + gamma))``,

the Bouc-Wen law: elastic at stiffness ``k`` for small ``x``, yielding
smoothly to the plateau ``(1 - alpha) k z_u`` (``z_u = (A / (beta +
gamma))^(1/n)``) with the hardening ``alpha k``; it unloads at stiffness
``k (A - (gamma - beta) |z|^n)``, which leaves a permanent set and no
straight unloading line. The barrier never pulls. The truth's permanent
crush is the body's crush where the front's force first returns to zero
after the maximum crush (an event), the energy absorbed the work of the
front's force (a state of the ODE).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .barrier import ASI_LIMIT_G, ASI_WINDOW_S, BarrierReference, BarrierRun
from .sensor import G


@dataclass(frozen=True)
class BoucWen:
    """The Bouc-Wen front (SI)."""

    k_n_per_m: float
    alpha: float
    z_yield_m: float
    n: float = 1.5
    beta_share: float = 0.5

    @property
    def beta(self) -> float:
        return self.beta_share / self.z_yield_m ** self.n

    @property
    def gamma(self) -> float:
        return (1.0 - self.beta_share) / self.z_yield_m ** self.n

    def force(self, x: float, z: float) -> float:
        if x <= 0.0:
            return 0.0
        return max(0.0, self.alpha * self.k_n_per_m * x + (1.0 - self.alpha) * self.k_n_per_m * z)

    def z_rate(self, v: float, z: float) -> float:
        return v * (1.0 - abs(z) ** self.n * (self.beta * np.sign(v * z) + self.gamma))

    def plateau_n(self) -> float:
        """The force the front yields to, before hardening, N."""
        return (1.0 - self.alpha) * self.k_n_per_m * self.z_yield_m


@dataclass(frozen=True)
class HystereticReference(BarrierReference):
    """A one-mass car with a :class:`BoucWen` front (``structure`` is unused)."""

    front: BoucWen | None = None

    def run(self, speed_kmh: float, mass_kg: float | None = None, *,
            dt_s: float | None = None) -> BarrierRun:
        m = self.mass_kg if mass_kg is None else float(mass_kg)
        v0 = speed_kmh / 3.6
        dt = dt_s or 1.0 / self.sensor.rate_hz
        bw = self.front

        def rhs(t, y):
            x, v, z, _w = y
            f = bw.force(x, z)
            dz = bw.z_rate(v, z) if x > 0.0 else 0.0
            return [v, -f / m, dz, f * v]

        def stop(t, y):
            return y[1]
        stop.direction = -1

        def unloaded(t, y):  # the force returns to zero after the maximum crush
            if y[1] >= 0.0:
                return 1.0
            return bw.alpha * y[0] + (1.0 - bw.alpha) * y[2]
        unloaded.direction = -1

        t = np.arange(0.0, self.duration_s + dt / 2, dt)
        sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, v0, 0.0, 0.0], t_eval=t, method="RK45",
                        rtol=1e-9, atol=1e-10, max_step=max(dt, 5e-4), events=(stop, unloaded),
                        dense_output=True)
        y = sol.y
        a = np.array([rhs(ti, yi)[1] for ti, yi in zip(t, y.T)])
        cands_x = np.concatenate((y[0], sol.y_events[0][:, 0] if len(sol.t_events[0]) else []))
        cands_t = np.concatenate((t, sol.t_events[0]))
        j = int(np.argmax(cands_x))
        cm, tm = float(cands_x[j]), float(cands_t[j])
        fine = np.arange(tm, t[-1], 1e-5)
        rebound = min(0.0, float(sol.sol(fine)[1].min())) if fine.size else 0.0
        n = round(ASI_WINDOW_S / dt)
        asi = float((np.abs(y[1][n:] - y[1][:-n]) / (n * dt)).max() / (ASI_LIMIT_G * G))
        ev = sol.y_events[1]
        xp = float(ev[0, 0]) if len(ev) else float("nan")
        ke0 = 0.5 * m * v0 * v0
        truth = {
            "max_crush_m": cm, "time_of_max_crush_s": tm, "rebound_velocity_mps": rebound,
            "asi": asi, "permanent_crush_m": xp, "permanent_crush_event_m": xp,
            "structure_max_crush_m": cm, "engine_max_travel_m": 0.0, "engine_struck": False,
            "energy": {"kinetic_initial_j": ke0, "absorbed_j": float(y[3, -1]),
                       "returned_j": 0.5 * m * float(y[1, -1]) ** 2,
                       "barrier_work_j": float(y[3, -1]), "rate_dissipation_j": 0.0,
                       "mount_dissipation_j": 0.0},
        }
        return BarrierRun(t=t, states=y, a_body=a, a_engine=None, speed_kmh=float(speed_kmh),
                          mass_kg=m, truth=truth)
