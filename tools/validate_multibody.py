"""Figures of the multi-body models on the two NHTSA tests (printed, not asserted).

v07292 (two Ford Taurus, channels 145/271): two-vehicle fit with the defaults;
v10146 (Camry, channels 93 body / 95 engine): body-engine fit, and its barrier
force against the one the accelerometers imply (-(mb ab + me ae)). ISO 18571
ratings (objective-rating-metrics) of model against test on 0.1 ms steps over
the fit window.

    python tools/validate_multibody.py ../shared/data/nhtsa
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from objective_rating_metrics.rating import ISO18571

from crashlpm.analysis import analyze_channel, barrier_force
from crashlpm.calibrate.session import fit_test
from crashlpm.io import open_test
from crashlpm.models import get_model, model_from_dict


def iso(t, ref, cmp_):
    tt = np.arange(0.0, t[-1], 1e-4)
    r = np.interp(tt, t, ref)
    c = np.interp(tt, t, cmp_)
    rating = ISO18571(np.column_stack([tt, r]), np.column_stack([tt, c]), dt=1e-4)
    return {k: round(float(getattr(rating, f"{k}_rating")()), 3)
            for k in ("overall", "corridor", "phase", "magnitude", "slope")}


def main(root: str) -> None:
    root = Path(root)
    t0 = time.perf_counter()
    res = fit_test(root / "v07292", get_model("two-vehicle"), channel=145, channel2=271)
    d = res.to_dict()
    print(f"v07292 two-vehicle: {time.perf_counter() - t0:.1f} s wall, fit {d['elapsed_s']:.1f} s, "
          f"{d['nfev']} evaluations, cost {d['cost']:.4f}")
    for k in ("metrics_test", "metrics_model", "metrics_test2", "metrics_model2"):
        m = d[k]
        print(f"  {k}: Cm {m.get('max_crush_m')}, tm {m.get('time_of_max_crush_s')}, "
              f"dv {m.get('delta_v_mps')}, share {m.get('crush_share_m')}")
    print(f"  momentum ratio of the records {d['momentum_ratio_test']:.3f}; warnings {d['warnings']}")
    model = model_from_dict(d)
    test = open_test(root / "v07292")
    t = np.arange(round(d["window_s"][1] / d["dt_s"]) + 1) * d["dt_s"]
    run = model.simulate(d["parameters"], mass_kg=d["mass_kg"], speed_mps=d["speed_kmh"] / 3.6,
                         mass2_kg=d["mass2_kg"], speed2_mps=d["speed2_kmh"] / 3.6, time=t,
                         step_check="flag")
    for b, ch, v in ((0, 145, d["speed_kmh"]), (1, 271, d["speed_kmh"])):
        k = analyze_channel(test, ch, speed_kmh=v).pulse.kinematics
        print(f"  ISO 18571 channel {ch}: {iso(t, np.interp(t, k.t, k.a), run.bodies[b].a)}")
    # the series node is well posed: the result converges with the step
    conv = []
    for dt in (1.6e-4, 8e-5, 7.99999e-5, 4e-5, 2e-5, 1e-5):
        tt = np.arange(round(0.3 / dt) + 1) * dt
        r = model.simulate(d["parameters"], mass_kg=d["mass_kg"], speed_mps=d["speed_kmh"] / 3.6,
                           mass2_kg=d["mass2_kg"], speed2_mps=d["speed2_kmh"] / 3.6, time=tt,
                           step_check="flag")
        conv.append(f"dt {dt:.6g}: Cm {r.max_crush_m:.5f} m, peak "
                    f"{np.max(np.abs(r.bodies[0].a)) / 9.80665:.3f} g")
    print("  convergence in the step: " + "; ".join(conv))
    print(f"  separation: {[n for n in d['metrics_model'].get('notes', []) if 'part' in n]}")

    t0 = time.perf_counter()
    res = fit_test(root / "v10146", get_model("body-engine"), channel=93, channel2=95)
    d = res.to_dict()
    print(f"v10146 body-engine: {time.perf_counter() - t0:.1f} s wall, fit {d['elapsed_s']:.1f} s, "
          f"cost {d['cost']:.4f}, parameters "
          f"{ {k: round(v, 4) for k, v in d['parameters'].items() if k[0] in 'em'} }")
    mt, mm = d["metrics_test"], d["metrics_model"]
    print(f"  Cm test {mt['max_crush_m']:.4f} model {mm['max_crush_m']:.4f}; tm test "
          f"{mt['time_of_max_crush_s']:.4f} model {mm['time_of_max_crush_s']:.4f}; engine strike "
          f"{mm['engine_strike_time_s']:.4f} s")
    test = open_test(root / "v10146")
    kb = analyze_channel(test, 93).pulse.kinematics
    ke = analyze_channel(test, 95).pulse.kinematics
    n = min(kb.t.size, ke.t.size)
    t = kb.t[:n]
    model = model_from_dict(d)
    run = model.simulate(d["parameters"], mass_kg=d["mass_kg"], speed_mps=d["speed_kmh"] / 3.6,
                         time=t, step_check="flag")
    mb, me = run.bodies[0].mass_kg, run.bodies[1].mass_kg
    f_test = -(mb * kb.a[:n] + me * ke.a[:n])
    f_mod = barrier_force(run)["force_n"]
    w = t <= d["window_s"][1]
    print(f"  barrier force peak: implied {f_test[w].max() / 1e3:.0f} kN at "
          f"{t[np.argmax(f_test * w)]:.4f} s, model {f_mod[w].max() / 1e3:.0f} kN at "
          f"{t[np.argmax(f_mod * w)]:.4f} s; correlation {np.corrcoef(f_test[w], f_mod[w])[0, 1]:.3f}")
    print(f"  ISO 18571 barrier force: {iso(t[w], f_test[w], f_mod[w])}")
    print(f"  ISO 18571 body accel: {iso(t[w], kb.a[:n][w], run.bodies[0].a[w])}")
    rows = []
    for v in (40.0, 48.0, 56.0, 64.0, 72.0):
        r = model.simulate(d["parameters"], mass_kg=d["mass_kg"], speed_mps=v / 3.6,
                           duration=0.2, step_check="flag")
        rows.append(f"{v:g} km/h: {1e3 * model.engine_strike_time(r):.1f} ms")
    print("  engine strike time: " + ", ".join(rows))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/nhtsa")
