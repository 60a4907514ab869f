"""Physics of the validation references in tools/references (energy, momentum,
permanent set, and their truth metrics against crashlpm's on the same pulse)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import references
from references import Crushable, Sensor

from crashlpm.metrics import pulse_metrics

G = 9.80665


@pytest.fixture(scope="module")
def runs56():
    return {name: references.get(name).run(56.0) for name in references.names()}


def test_family_has_disjoint_choose_and_holdout_subsets_covering_every_reference():
    assert set(references.CHOOSE).isdisjoint(references.HOLDOUT)
    assert set(references.CHOOSE) | set(references.HOLDOUT) == {r.name for r in references.BARRIER}
    assert len(references.BARRIER) >= 6 and len(references.HOLDOUT) >= 2


def test_family_differs_in_structure_rate_law_engine_and_mass():
    fam = references.BARRIER
    assert {r.structure.rate for r in fam} == {"none", "viscous", "cowper-symonds", "johnson-cook"}
    fractions = [r.engine.mass_fraction for r in fam if r.engine]
    assert len(fractions) >= 3 and min(fractions) >= 0.15 and max(fractions) <= 0.30
    assert len({r.engine.element.gap_m for r in fam if r.engine}) >= 3
    masses = [r.mass_kg for r in fam]
    assert min(masses) == 1000.0 and max(masses) == 2500.0
    assert 100.0 <= min(r.sensor.mode_hz for r in fam) and max(r.sensor.mode_hz for r in fam) <= 300


def test_loading_curve_area_is_the_trapezoid_sum_and_continues_past_the_last_point():
    el = Crushable(crush_m=(0.0, 0.1, 0.3), force_n=(0.0, 100e3, 200e3), beyond_n_per_m=1e6)
    assert el.area(0.05) == pytest.approx(0.5 * 0.05 * 50e3)
    assert el.area(0.3) == pytest.approx(5e3 + 0.2 * 150e3)
    assert el.area(0.4) == pytest.approx(5e3 + 30e3 + 0.1 * 200e3 + 0.5 * 1e6 * 0.01)
    assert el.static(0.4) == pytest.approx(300e3)


def test_unloading_line_leaves_the_set_p_minus_force_over_unloading_stiffness():
    el = Crushable(crush_m=(0.0, 0.5), force_n=(0.0, 250e3), unload_n_per_m=5e6)
    p = 0.4
    set_m = el.permanent_set(p)
    assert set_m == pytest.approx(0.4 - 200e3 / 5e6)
    assert el.forces(set_m, -1.0, p)[0] == pytest.approx(0.0, abs=1e-6)
    assert el.forces(0.5 * (set_m + p), -1.0, p)[0] == pytest.approx(100e3)
    # a linear element unloading along its own line is elastic: no set
    lin = Crushable(crush_m=(0.0, 1.0), force_n=(0.0, 8e5), unload_n_per_m=8e5)
    assert lin.permanent_set(0.3) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", references.names())
def test_initial_kinetic_energy_equals_energy_absorbed_plus_returned(runs56, name):
    e = runs56[name].truth["energy"]
    assert e["absorbed_j"] + e["returned_j"] == pytest.approx(e["kinetic_initial_j"], rel=1e-6)
    # the returned part is what a rebound can carry: a small share of a plastic crash
    assert 0.0 < e["returned_j"] < e["kinetic_initial_j"]


@pytest.mark.parametrize("name", references.names())
def test_permanent_crush_at_the_unloading_event_matches_the_unloading_line(runs56, name):
    t = runs56[name].truth
    assert t["permanent_crush_event_m"] == pytest.approx(t["permanent_crush_m"], abs=1e-6)
    assert 0.0 <= t["permanent_crush_m"] <= t["max_crush_m"]


@pytest.mark.parametrize("name", references.names())
def test_truth_metrics_equal_crashlpm_metrics_of_the_noise_free_pulse(runs56, name):
    run = runs56[name]
    m = pulse_metrics(run.t, run.a_body, v0=56.0 / 3.6)
    t = run.truth
    assert m.max_crush_m == pytest.approx(t["max_crush_m"], abs=1e-3)
    assert m.time_of_max_crush_s == pytest.approx(t["time_of_max_crush_s"], abs=2e-4)
    assert m.asi == pytest.approx(t["asi"], rel=5e-3)
    assert m.rebound_velocity_mps == pytest.approx(t["rebound_velocity_mps"], abs=0.02)


def test_structures_that_stiffen_or_soften_beyond_the_56_kmh_crush_do_so(runs56):
    soft = references.get("plateau-softening").structure
    stiff = references.get("compact-stiffening").structure
    cm_soft = runs56["plateau-softening"].truth["max_crush_m"]
    assert soft.static(cm_soft + 0.1) < soft.static(cm_soft)
    assert stiff.static(0.7) > 2.5 * stiff.static(0.45)


def test_late_engine_strikes_only_above_the_calibration_speed(runs56):
    ref = references.get("engine-late")
    assert not runs56["engine-late"].truth["engine_struck"]
    assert ref.run(72.0).truth["engine_struck"]


def test_sensor_keeps_the_mean_adds_offset_before_contact_and_clean_is_exact():
    s = Sensor(noise_g=0.2, offset_g=0.05, mode_hz=200.0, mode_zeta=0.04)
    t = np.arange(0.0, 0.2, 1e-4)
    a = np.full(t.size, -20.0 * G)
    tt, y = s.measure(t, a, seed=3)
    pre = tt < 0
    assert pre.sum() == 200 and tt[1] - tt[0] == pytest.approx(1e-4)
    assert y[pre].mean() == pytest.approx(0.05, abs=3 * 0.2 / np.sqrt(200))
    assert y[tt > 0.1].mean() == pytest.approx(-20.0 + 0.05, abs=0.05)
    _, c = s.measure(t, a, seed=3, clean=True)
    assert np.all(c[pre] == 0.0) and np.allclose(c[~pre], -20.0)


def test_sensor_mode_rings_at_its_frequency_after_a_step():
    s = Sensor(noise_g=0.0, offset_g=0.0, mode_hz=250.0, mode_zeta=0.02)
    t = np.arange(0.0, 0.1, 1e-4)
    _, y = s.measure(t, np.full(t.size, -10.0 * G), seed=0)
    ring = y[200:] + 10.0
    ups = np.flatnonzero((ring[:-1] < 0) & (ring[1:] >= 0))
    assert np.mean(np.diff(ups)) * 1e-4 == pytest.approx(1 / 250.0, rel=0.02)


@pytest.mark.parametrize("ratio", [0.6, 1.6])
def test_v2v_conserves_momentum_and_energy(ratio):
    v2v = references.V2V
    t = v2v.run(56.0, mass2_kg=v2v.mass1_kg * ratio).truth
    assert t["momentum_final"] == pytest.approx(t["momentum_initial"], rel=1e-9)
    e = t["energy"]
    total = e["kinetic_final_j"] + e["absorbed_j"] + e["stored_j"]
    assert total == pytest.approx(e["kinetic_initial_j"], rel=1e-6)
    assert t["crush1_m"] + t["crush2_m"] >= t["max_crush_m"] - 1e-6
    # the lighter car takes the larger velocity change: M1 dv1 = -M2 dv2
    assert v2v.mass1_kg * t["delta_v1_mps"] == pytest.approx(
        -v2v.mass1_kg * ratio * t["delta_v2_mps"], rel=1e-6)


def test_v2v_test_file_is_read_by_crashlpm_with_both_pulses_negative(tmp_path):
    from crashlpm.io import open_test

    opts = references.V2V.write_test(tmp_path / "v2v.csv", 56.0, seed=1, clean=True)
    test = open_test(tmp_path / "v2v.csv", unit="g", mass_kg=opts["mass_kg"],
                     speed_kmh=opts["speed_kmh"])
    assert [c.name for c in test.channels] == ["bullet_x_g", "target_x_g"]
    for n in (1, 2):
        assert np.min(test.channel(n).values) < -5 * G


def test_measured_test_conditioned_by_crashlpm_keeps_cm_and_asi_of_the_truth(runs56, tmp_path):
    """Noise, offset, pre-trigger and sensor mode are what crashlpm's default
    conditioning (pre-trigger bias, CFC 60) removes: the measured file's Cm
    stays within 3 mm of the reference's."""
    from crashlpm.analysis import analyze_channel
    from crashlpm.io import open_test

    for name, run in runs56.items():
        ref = references.get(name)
        path = tmp_path / f"{name}.csv"
        opts = ref.write_test(path, 56.0, seed=5, run=run)
        assert opts["static_crush_m"] == run.truth["permanent_crush_m"]
        test = open_test(path, unit="g", mass_kg=opts["mass_kg"], speed_kmh=56.0)
        m = analyze_channel(test, 1, filter="cfc60").metrics
        if ref.sensor.floor_hz > 0:
            # a floor mode inside the filter's band is not removed: the measured crush
            # differs by about the peak acceleration over the floor's omega^2
            w = 2 * np.pi * ref.sensor.floor_hz
            bias = float(np.max(np.abs(run.a_body))) / w ** 2
            err = abs(m.max_crush_m - run.truth["max_crush_m"])
            assert 1e-3 < err < 2 * bias, name
            continue
        assert m.max_crush_m == pytest.approx(run.truth["max_crush_m"], abs=3e-3), name
        assert m.asi == pytest.approx(run.truth["asi"], abs=0.02), name


def test_truth_at_another_mass_scales_both_body_and_engine(runs56):
    ref = references.get("engine-early")
    heavy = ref.run(56.0, mass_kg=2000.0)
    assert heavy.mass_kg == pytest.approx(2000.0)
    assert ref.masses(2000.0) == pytest.approx((1500.0, 500.0))
    assert heavy.truth["max_crush_m"] > runs56["engine-early"].truth["max_crush_m"] + 0.05
    e = heavy.truth["energy"]
    assert e["kinetic_initial_j"] == pytest.approx(0.5 * 2000.0 * (56 / 3.6) ** 2)


def test_unmodelled_ingredients_act_as_described(runs56):
    """Each reference built from an ingredient crashlpm lacks shows it at 56 km/h."""
    hc = references.get("honeycomb").structure
    assert hc.static(0.80) > 5.0 * hc.static(0.30)          # densification beyond 64 km/h
    assert hc.static(0.55) < 1.2 * hc.static(0.30)          # a plateau below it
    jc = references.get("johnson-cook").structure
    f, fs = jc.forces(0.3, 20.0, 0.3)
    assert f / fs == pytest.approx(1.0 + 0.12 * np.log(20.0 / 0.5))
    assert jc.forces(0.3, 0.2, 0.3)[0] == jc.forces(0.3, 0.2, 0.3)[1]  # no rate below e0 L
    bw = references.get("bouc-wen")
    t = runs56["bouc-wen"].truth
    assert 0.0 < t["permanent_crush_m"] < t["max_crush_m"] and t["rebound_velocity_mps"] < 0
    # the Bouc-Wen force saturates at its plateau plus the hardening
    x = np.linspace(0.0, 0.5, 2001)
    z = np.zeros_like(x)
    for i in range(1, x.size):  # quasi-static loading: dz/dx = 1 - |z|^n (beta + gamma)
        z[i] = z[i - 1] + (x[i] - x[i - 1]) * bw.front.z_rate(1.0, z[i - 1])
    assert bw.front.force(0.5, z[-1]) == pytest.approx(
        bw.front.plateau_n() + bw.front.alpha * bw.front.k_n_per_m * 0.5, rel=1e-3)
    assert runs56["engine-mounts"].truth["mounts_bottomed"]
    assert not runs56["engine-late"].truth["mounts_bottomed"]
