"""The validation family: reference vehicles of different structure.

Each differs from the others in structure, not only in numbers: rate law
(none, viscous, Cowper-Symonds), an engine block that strikes early, late
or not at all, a loading curve that stiffens or softens beyond the crush
of a 56 km/h test, masses from 1000 to 2500 kg, unloading from nearly
elastic to steep, and its own sensor. ``CHOOSE`` is the subset on which
defaults may be chosen; ``HOLDOUT`` is kept aside to check the choice.

Five of them are built from ingredients crashlpm's models do not have
(``UNMODELLED``): a honeycomb-like plateau with densification, a
Johnson-Cook logarithmic rate law, a hysteretic Bouc-Wen front, an engine
whose mounts bottom out when it strikes, and a sensor on a flexible floor.
"""

from __future__ import annotations

import numpy as np

from .barrier import BarrierReference, Engine
from .elements import Crushable
from .hysteretic import BoucWen, HystereticReference
from .sensor import Sensor

LINEAR_KELVIN = BarrierReference(
    name="linear-kelvin",
    description="1200 kg, one mass, linear spring and viscous damper, elastic "
                "(no permanent set): the structure of crashlpm's kelvin-linear",
    mass_kg=1200.0,
    structure=Crushable(crush_m=(0.0, 1.0), force_n=(0.0, 8.0e5), beyond_n_per_m=8.0e5,
                        unload_n_per_m=8.0e5, rate="viscous", damping_n_s_per_m=1.0e4),
    sensor=Sensor(noise_g=0.10, offset_g=0.03, mode_hz=180.0, mode_zeta=0.04),
)

PLATEAU_SOFTENING = BarrierReference(
    name="plateau-softening",
    description="1000 kg, one mass, bumper ramp and rail plateau that softens "
                "(folding collapse) beyond 0.45 m, firewall at 0.9 m, no rate effect, "
                "steep unloading",
    mass_kg=1000.0,
    structure=Crushable(
        crush_m=(0.0, 0.04, 0.10, 0.45, 0.60, 0.80, 0.90, 1.00),
        force_n=(0.0, 117e3, 182e3, 215e3, 195e3, 143e3, 143e3, 600e3),
        beyond_n_per_m=5.0e6, unload_n_per_m=8.0e6),
    sensor=Sensor(noise_g=0.20, offset_g=-0.05, mode_hz=250.0, mode_zeta=0.03),
)

ENGINE_EARLY = BarrierReference(
    name="engine-early",
    description="1600 kg, engine 25 % striking after 0.15 m, viscous rate "
                "6 kN s/m, gently rising plateau",
    mass_kg=1600.0,
    structure=Crushable(
        crush_m=(0.0, 0.05, 0.15, 0.50, 0.70), force_n=(0.0, 100e3, 160e3, 180e3, 230e3),
        beyond_n_per_m=1.0e6, unload_n_per_m=1.2e7, rate="viscous", damping_n_s_per_m=6.0e3),
    engine=Engine(0.25, Crushable(crush_m=(0.0, 0.05, 0.30), force_n=(0.0, 120e3, 200e3),
                                  beyond_n_per_m=2.0e6, unload_n_per_m=3.0e7, gap_m=0.15)),
    sensor=Sensor(noise_g=0.15, offset_g=0.02, mode_hz=140.0, mode_zeta=0.05),
)

RATE_STRONG = BarrierReference(
    name="rate-strong",
    description="1800 kg, one mass, rising curve, Cowper-Symonds rate factor (D = 60 /s, "
                "q = 2.5, L = 0.5 m) that grows with speed: x1.67 at 40 km/h to x1.85 at "
                "72 km/h at impact, 1 at rest",
    mass_kg=1800.0,
    structure=Crushable(
        crush_m=(0.0, 0.05, 0.20, 0.60), force_n=(0.0, 90e3, 150e3, 225e3),
        beyond_n_per_m=6.0e5, unload_n_per_m=1.0e7, rate="cowper-symonds",
        cs_rate_per_s=60.0, cs_exponent=2.5, cs_length_m=0.5),
    sensor=Sensor(noise_g=0.25, offset_g=0.08, mode_hz=300.0, mode_zeta=0.02),
)

DEMO_LIKE = BarrierReference(
    name="demo-like",
    description="1500 kg, the structure of crashlpm's demo test (tools/make_demo_test.py) "
                "without the occupant: engine 1/6 after 0.30 m, block that stiffens "
                "beyond 0.62 m, 1.2 kN s/m rate",
    mass_kg=1500.0,
    structure=Crushable(
        crush_m=(0.0, 0.05, 0.12, 0.30, 0.50, 0.62, 0.80),
        force_n=(0.0, 120e3, 190e3, 210e3, 250e3, 420e3, 900e3),
        beyond_n_per_m=2.7e6, unload_n_per_m=2.5e7, rate="viscous", damping_n_s_per_m=1.2e3),
    engine=Engine(250.0 / 1500.0, Crushable(crush_m=(0.0, 1.0), force_n=(0.0, 1.5e6),
                                            beyond_n_per_m=1.5e6, unload_n_per_m=2.0e7,
                                            gap_m=0.30),
                  mount_n_per_m=4.0e5, mount_n_s_per_m=4.0e3),
    sensor=Sensor(noise_g=0.15, offset_g=0.02, mode_hz=140.0, mode_zeta=0.05),
)

ENGINE_LATE = BarrierReference(
    name="engine-late",
    description="2000 kg, engine 20 % striking only after 0.62 m of engine travel (at 64 "
                "and 72 km/h, not at 56), flat plateau, Cowper-Symonds rate with q = 5: "
                "x1.56 to x1.63 at impact, nearly the same at every speed",
    mass_kg=2000.0,
    structure=Crushable(
        crush_m=(0.0, 0.06, 0.20, 0.70), force_n=(0.0, 200e3, 330e3, 380e3),
        beyond_n_per_m=3.0e5, unload_n_per_m=1.5e7, rate="cowper-symonds",
        cs_rate_per_s=400.0, cs_exponent=5.0, cs_length_m=0.5),
    engine=Engine(0.20, Crushable(crush_m=(0.0, 0.05, 0.20), force_n=(0.0, 250e3, 400e3),
                                  beyond_n_per_m=3.0e6, unload_n_per_m=3.0e7, gap_m=0.62),
                  mount_n_per_m=2.0e6, mount_n_s_per_m=6.0e3),
    sensor=Sensor(noise_g=0.12, offset_g=-0.04, mode_hz=220.0, mode_zeta=0.04),
)

SUV_PROGRESSIVE = BarrierReference(
    name="suv-progressive",
    description="2500 kg, progressive (stiffening) structure, strong viscous rate "
                "12 kN s/m, engine 15 % after 0.30 m, soft unloading (large rebound)",
    mass_kg=2500.0,
    structure=Crushable(
        crush_m=(0.0, 0.10, 0.30, 0.50, 0.70), force_n=(0.0, 100e3, 280e3, 480e3, 700e3),
        beyond_n_per_m=1.2e6, unload_n_per_m=5.0e6, rate="viscous", damping_n_s_per_m=1.2e4),
    engine=Engine(0.15, Crushable(crush_m=(0.0, 0.10), force_n=(0.0, 150e3),
                                  beyond_n_per_m=2.0e6, unload_n_per_m=2.0e7, gap_m=0.30)),
    sensor=Sensor(noise_g=0.30, offset_g=0.05, mode_hz=120.0, mode_zeta=0.06),
)

COMPACT_STIFFENING = BarrierReference(
    name="compact-stiffening",
    description="1100 kg, one mass, bilinear curve stiffening beyond 0.45 m, "
                "Cowper-Symonds rate (q = 3: x1.61 to x1.74 at impact), soft unloading "
                "(15 cm elastic recovery, large rebound)",
    mass_kg=1100.0,
    structure=Crushable(
        crush_m=(0.0, 0.45, 0.70), force_n=(0.0, 150e3, 420e3), beyond_n_per_m=1.5e6,
        unload_n_per_m=2.5e6, rate="cowper-symonds", cs_rate_per_s=100.0, cs_exponent=3.0,
        cs_length_m=0.5),
    sensor=Sensor(noise_g=0.18, offset_g=0.01, mode_hz=200.0, mode_zeta=0.03),
)


# -- ingredients crashlpm's models do not have ---------------------------------------


def _honeycomb_curve(plateau_n: float, lock_m: float, *, ramp_m: float = 0.015,
                     exponent: float = 6.0, top_m: float = 0.86, nodes: int = 44):
    """Nodes of a honeycomb-like crush curve: a ramp to a plateau, then densification
    ``plateau (1 - exp(-e / ramp) + (e / lock)^n / (1 - e / lock))`` toward lock-up."""
    e = np.linspace(0.0, top_m, nodes)
    f = plateau_n * (1.0 - np.exp(-e / ramp_m) + (e / lock_m) ** exponent / (1.0 - e / lock_m))
    slope = float((f[-1] - f[-2]) / (e[-1] - e[-2]))
    return tuple(float(x) for x in e), tuple(float(x) for x in f), slope


_HC_X, _HC_F, _HC_SLOPE = _honeycomb_curve(260e3, 0.90)

HONEYCOMB = BarrierReference(
    name="honeycomb",
    description="1300 kg, one mass, honeycomb-like crush: a 260 kN plateau that densifies "
                "toward lock-up at 0.9 m (1.13 x at 0.55 m, 2 x at 0.70 m, 5.4 x at 0.80 m), "
                "no rate effect, steep unloading: 64 and 72 km/h crush into the densification",
    mass_kg=1300.0,
    structure=Crushable(crush_m=_HC_X, force_n=_HC_F, beyond_n_per_m=_HC_SLOPE,
                        unload_n_per_m=2.0e7),
    sensor=Sensor(noise_g=0.15, offset_g=0.03, mode_hz=190.0, mode_zeta=0.04),
)

JOHNSON_COOK = BarrierReference(
    name="johnson-cook",
    description="1400 kg, one mass, rising curve, Johnson-Cook logarithmic rate term "
                "1 + 0.12 ln(v / (L e0)) (e0 = 1 /s, L = 0.5 m): x1.41 at 40 km/h to x1.48 "
                "at 72 km/h at impact, 1 below 0.5 m/s",
    mass_kg=1400.0,
    structure=Crushable(
        crush_m=(0.0, 0.05, 0.25, 0.70), force_n=(0.0, 120e3, 170e3, 260e3),
        beyond_n_per_m=5.0e5, unload_n_per_m=1.2e7, rate="johnson-cook", jc_c=0.12,
        jc_rate_per_s=1.0, cs_length_m=0.5),
    sensor=Sensor(noise_g=0.18, offset_g=-0.02, mode_hz=230.0, mode_zeta=0.03),
)

BOUC_WEN = HystereticReference(
    name="bouc-wen",
    description="1400 kg, one mass, a hysteretic Bouc-Wen front (k 9 MN/m, yield at 27 mm "
                "to a 236 kN plateau, hardening 270 kN/m, n = 1.5): smooth yield and a "
                "curved unloading, no rate effect",
    mass_kg=1400.0,
    structure=Crushable(crush_m=(0.0, 1.0), force_n=(0.0, 1.0)),
    front=BoucWen(k_n_per_m=9.0e6, alpha=0.03, z_yield_m=0.027, n=1.5),
    sensor=Sensor(noise_g=0.15, offset_g=0.02, mode_hz=170.0, mode_zeta=0.04),
)

ENGINE_MOUNTS = BarrierReference(
    name="engine-mounts",
    description="1700 kg, engine 22 % striking after 0.35 m; its mounts bottom out after "
                "40 mm of travel (a 20 MN/m stop) and drive the engine's load into the body; "
                "viscous rate 4 kN s/m",
    mass_kg=1700.0,
    structure=Crushable(
        crush_m=(0.0, 0.06, 0.30, 0.80), force_n=(0.0, 150e3, 200e3, 240e3),
        beyond_n_per_m=8.0e5, unload_n_per_m=1.2e7, rate="viscous", damping_n_s_per_m=4.0e3),
    engine=Engine(0.22, Crushable(crush_m=(0.0, 0.05, 0.30), force_n=(0.0, 200e3, 350e3),
                                  beyond_n_per_m=3.0e6, unload_n_per_m=3.0e7, gap_m=0.35),
                  mount_n_per_m=6.0e5, mount_n_s_per_m=5.0e3, mount_stop_m=0.04,
                  mount_stop_n_per_m=2.0e7),
    sensor=Sensor(noise_g=0.15, offset_g=0.01, mode_hz=150.0, mode_zeta=0.05),
)

FLEXIBLE_FLOOR = BarrierReference(
    name="flexible-floor",
    description="1450 kg, one mass, rising curve with a Cowper-Symonds factor (q = 4); the "
                "accelerometer sits on a flexible floor (a 38 Hz mode, damping ratio 0.12, "
                "inside the CFC 60 band) under its own 160 Hz mode",
    mass_kg=1450.0,
    structure=Crushable(
        crush_m=(0.0, 0.05, 0.20, 0.60), force_n=(0.0, 130e3, 190e3, 250e3),
        beyond_n_per_m=4.0e5, unload_n_per_m=1.0e7, rate="cowper-symonds",
        cs_rate_per_s=200.0, cs_exponent=4.0, cs_length_m=0.5),
    sensor=Sensor(noise_g=0.15, offset_g=0.02, mode_hz=160.0, mode_zeta=0.04, floor_hz=38.0,
                  floor_zeta=0.12),
)

BARRIER = (LINEAR_KELVIN, PLATEAU_SOFTENING, ENGINE_EARLY, RATE_STRONG, DEMO_LIKE, HONEYCOMB,
           JOHNSON_COOK, ENGINE_LATE, SUV_PROGRESSIVE, COMPACT_STIFFENING, BOUC_WEN,
           ENGINE_MOUNTS, FLEXIBLE_FLOOR)
CHOOSE = ("linear-kelvin", "plateau-softening", "engine-early", "rate-strong", "demo-like",
          "honeycomb", "johnson-cook")
HOLDOUT = ("engine-late", "suv-progressive", "compact-stiffening", "bouc-wen", "engine-mounts",
           "flexible-floor")
#: the references built from ingredients crashlpm's models do not have
UNMODELLED = ("honeycomb", "johnson-cook", "bouc-wen", "engine-mounts", "flexible-floor")
