"""A car into a rigid barrier: body, optional engine block, crushable fronts.

The reference is written with :func:`scipy.integrate.solve_ivp`, apart from
crashlpm's models. The body (mass ``(1 - f) M``) crushes its front
structure against the wall; the engine block (``f M``), held in the body by
elastic mounts, strikes the wall through its own crushable element once it
has travelled ``gap_m``. Both elements remember their largest crush and
unload elasto-plastically (:mod:`references.elements`).

``run(speed_kmh, mass_kg)`` gives the truth: the body's maximum crush Cm
and its time tm (found by an event where the body velocity crosses zero),
the rebound velocity (extreme body velocity after tm), the ASI (50 ms mean
of the body deceleration, from velocity differences of the dense solution)
and the permanent crush (the structure's set, ``p - F(p) / k_u``, and the
body crush at the event where the structure's force returns to zero), with
the energy account. ``write_test`` writes the measured test as crashlpm
reads it (CSV in g with pre-trigger samples, and the options of a fit).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from .elements import Crushable
from .sensor import G, Sensor

ASI_WINDOW_S = 0.050
ASI_LIMIT_G = 12.0


@dataclass(frozen=True)
class Engine:
    """Engine block: a fraction of the mass, its crushable path to the wall, mounts."""

    mass_fraction: float
    element: Crushable
    mount_n_per_m: float = 5.0e5
    mount_n_s_per_m: float = 5.0e3
    #: travel of the engine in its mounts before they bottom out (inf: never) and the
    #: stiffness of the stop beyond it: an engine that strikes the barrier drives its
    #: load through the bottomed mounts into the body
    mount_stop_m: float = float("inf")
    mount_stop_n_per_m: float = 0.0

    def mount_spring(self, u: float) -> float:
        """Elastic force of the mounts at relative travel ``u`` (engine minus body), N."""
        over = abs(u) - self.mount_stop_m
        stop = self.mount_stop_n_per_m * over * np.sign(u) if over > 0.0 else 0.0
        return self.mount_n_per_m * u + stop

    def mount_energy(self, u: float) -> float:
        """Elastic energy of the mounts at relative travel ``u``, J."""
        over = max(0.0, abs(u) - self.mount_stop_m)
        return 0.5 * self.mount_n_per_m * u * u + 0.5 * self.mount_stop_n_per_m * over * over


@dataclass(frozen=True)
class BarrierRun:
    """One run of a barrier reference: the noise-free record and its truth."""

    t: np.ndarray
    states: np.ndarray
    a_body: np.ndarray
    a_engine: np.ndarray | None
    speed_kmh: float
    mass_kg: float
    truth: dict


@dataclass(frozen=True)
class BarrierReference:
    """A vehicle model of one structure type against a rigid barrier.

    Attributes
    ----------
    name, description : str
    mass_kg : float
        Nominal test mass (body + engine).
    structure : Crushable
        The body's front structure.
    engine : Engine or None
    sensor : Sensor
    duration_s : float
        Record length after contact.
    """

    name: str
    description: str
    mass_kg: float
    structure: Crushable
    engine: Engine | None = None
    sensor: Sensor = field(default_factory=Sensor)
    duration_s: float = 0.30
    kind: str = "barrier"

    def masses(self, mass_kg: float | None = None) -> tuple[float, float]:
        m = self.mass_kg if mass_kg is None else float(mass_kg)
        f = self.engine.mass_fraction if self.engine else 0.0
        return m * (1.0 - f), m * f

    def _rhs(self, mb: float, me: float):
        s, eng = self.structure, self.engine

        def rhs(t, y):
            xb, vb, xe, ve, pb, pe = y[:6]
            fb, fbs = s.forces(xb, vb, pb)
            dpb = vb if s.tracks(xb, vb, pb) else 0.0
            d_rate = (fb - fbs) * vb
            if eng is None:
                ab = -fb / mb
                return [vb, ab, 0.0, 0.0, dpb, 0.0, d_rate, 0.0, fb * vb]
            el = eng.element
            fe, fes = el.forces(xe, ve, pe)
            dpe = ve if el.tracks(xe, ve, pe) else 0.0
            fm = eng.mount_spring(xe - xb) + eng.mount_n_s_per_m * (ve - vb)
            ab = (-fb + fm) / mb
            ae = (-fe - fm) / me
            d_rate += (fe - fes) * ve
            return [vb, ab, ve, ae, dpb, dpe, d_rate,
                    eng.mount_n_s_per_m * (ve - vb) ** 2, fb * vb + fe * ve]

        return rhs

    def run(self, speed_kmh: float, mass_kg: float | None = None, *,
            dt_s: float | None = None) -> BarrierRun:
        """Simulate at ``speed_kmh`` (and ``mass_kg``, default nominal); truth included."""
        mb, me = self.masses(mass_kg)
        v0 = speed_kmh / 3.6
        dt = dt_s or 1.0 / self.sensor.rate_hz
        rhs = self._rhs(mb, me)
        s = self.structure

        def stop(t, y):
            return y[1]
        stop.direction = -1

        def unloaded(t, y):
            return (y[0] - y[4]) + s.static(y[4] - s.gap_m) / s.unload_n_per_m
        unloaded.direction = -1

        t = np.arange(0.0, self.duration_s + dt / 2, dt)
        y0 = [0.0, v0, 0.0, v0, 0.0, 0.0, 0.0, 0.0, 0.0]
        sol = solve_ivp(rhs, (0.0, t[-1]), y0, t_eval=t, method="RK45", rtol=1e-9,
                        atol=1e-10, max_step=max(dt, 5e-4), events=(stop, unloaded), dense_output=True)
        y = sol.y
        acc = np.array([rhs(ti, yi) for ti, yi in zip(t, y.T)])
        a_b = acc[:, 1]
        a_e = acc[:, 3] if self.engine else None
        truth = self._truth(sol, t, y, mb, me, v0)
        return BarrierRun(t=t, states=y, a_body=a_b, a_engine=a_e, speed_kmh=float(speed_kmh),
                          mass_kg=mb + me, truth=truth)

    def _truth(self, sol, t, y, mb, me, v0) -> dict:
        ts, ys = sol.t_events[0], sol.y_events[0]
        cands_t = np.concatenate((t, ts))
        cands_x = np.concatenate((y[0], ys[:, 0] if len(ts) else []))
        j = int(np.argmax(cands_x))
        cm, tm = float(cands_x[j]), float(cands_t[j])
        fine = np.arange(tm, t[-1], 1e-5)
        vb_after = sol.sol(fine)[1] if fine.size else np.array([0.0])
        rebound = min(0.0, float(vb_after.min()))
        dt = t[1] - t[0]
        n = round(ASI_WINDOW_S / dt)
        dv = np.abs(y[1][n:] - y[1][:-n]) / (n * dt)
        asi = float(dv.max() / (ASI_LIMIT_G * G))
        s, eng = self.structure, self.engine
        pb_end, pe_end = float(y[4, -1]), float(y[5, -1])
        ke0 = 0.5 * (mb + me) * v0 * v0
        ke_end = 0.5 * mb * y[1, -1] ** 2 + 0.5 * me * y[3, -1] ** 2
        absorbed = s.static_work(float(y[0, -1]), pb_end) + float(y[6, -1] + y[7, -1])
        returned = ke_end
        if eng is not None:
            absorbed += eng.element.static_work(float(y[2, -1]), pe_end)
            returned += eng.mount_energy(float(y[2, -1] - y[0, -1]))
        ev = sol.y_events[1]
        return {
            "max_crush_m": cm,
            "time_of_max_crush_s": tm,
            "rebound_velocity_mps": rebound,
            "asi": asi,
            "permanent_crush_m": s.permanent_set(pb_end),
            "permanent_crush_event_m": float(ev[0, 0]) if len(ev) else float("nan"),
            "structure_max_crush_m": pb_end,
            "engine_max_travel_m": pe_end,
            "engine_struck": bool(eng is not None and pe_end > eng.element.gap_m),
            "mounts_bottomed": bool(eng is not None and np.max(np.abs(y[2] - y[0]))
                                    > eng.mount_stop_m),
            "energy": {"kinetic_initial_j": ke0, "absorbed_j": absorbed,
                       "returned_j": returned, "barrier_work_j": float(y[8, -1]),
                       "rate_dissipation_j": float(y[6, -1]),
                       "mount_dissipation_j": float(y[7, -1])},
        }

    def fit_options(self, speed_kmh: float, mass_kg: float | None = None,
                     run: BarrierRun | None = None) -> dict:
        """Options a fit of this test needs (``fit_test`` keywords)."""
        run = run or self.run(speed_kmh, mass_kg)
        return {"channel": 1, "unit": "g", "mass_kg": run.mass_kg,
                "speed_kmh": float(speed_kmh),
                "static_crush_m": run.truth["permanent_crush_m"]}

    def write_test(self, path, speed_kmh: float, *, mass_kg: float | None = None,
                   seed: int = 0, clean: bool = False, run: BarrierRun | None = None) -> dict:
        """Write the measured test to ``path`` (CSV, g) and ``path.json`` (options, truth).

        Returns the options of a fit of it (``fit_test`` keywords).
        """
        run = run or self.run(speed_kmh, mass_kg)
        path = Path(path)
        tt, body = self.sensor.measure(run.t, run.a_body, seed=seed, clean=clean)
        cols, names = [tt, body], ["time_s", "vehicle_x_g"]
        if run.a_engine is not None:
            cols.append(self.sensor.measure(run.t, run.a_engine, seed=seed + 7919,
                                            clean=clean)[1])
            names.append("engine_x_g")
        lines = [",".join(names)]
        fmt = ",".join(["{:.5f}"] * len(cols))
        lines += [fmt.format(*row) for row in zip(*cols)]
        path.write_text("\n".join(lines) + "\n", encoding="ascii")
        opts = self.fit_options(speed_kmh, mass_kg, run)
        meta = {"reference": self.name, "seed": seed, "clean": clean, "options": opts,
                "truth": {k: v for k, v in run.truth.items() if k != "energy"}}
        path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n", encoding="ascii")
        return opts
