"""What a collision tells its user: envelope, energy, masses, fits unlike each other; and
members of other model forms in the band."""

from __future__ import annotations

import pytest
from collide_helpers import front_fit

import crashlpm
from crashlpm.models import get_model


def _tested(fit: dict, crush_m: float) -> dict:
    """The fit with a calibration record: its test reached ``crush_m``."""
    metrics = {"max_crush_m": crush_m, "delta_v_mps": -18.0, "peak_accel_g": 30.0}
    return dict(fit, metrics_test=metrics, metrics_model=dict(metrics))


def test_a_front_past_its_tested_crush_says_so_and_its_band_grows():
    fit = _tested(front_fit(), 0.45)
    inside = crashlpm.collide(fit, fit, speed_kmh=30, speed2_kmh=30)
    outside = crashlpm.collide(fit, fit, speed_kmh=60, speed2_kmh=60)
    assert [v.envelope for v in inside.vehicles] == ["inside", "inside"]
    assert [v.envelope for v in outside.vehicles] == ["outside", "outside"]
    assert outside.vehicles[0].extrapolated == ("crush",)
    # the tested crush as a prediction of the fit takes it: the measured 0.45 m, or the
    # model's own crush at its test where that is larger
    tested = outside.vehicles[0].tested_crush_m
    assert tested >= 0.45
    assert any(f"past the largest crush its barrier test(s) reached ({tested:.3f} m)" in w
               for w in outside.warnings)
    assert not any("past the largest crush" in w for w in inside.warnings)
    # beyond the tested crush the band holds the stiffest and softest continuations
    lo, hi = outside.band["vehicles.0.max_crush_m"]
    elo, ehi = outside.band_ensemble["vehicles.0.max_crush_m"]
    assert lo < elo and hi > ehi
    cm = outside.vehicles[0].metrics["max_crush_m"]
    assert hi - cm > 0.02    # the softest continuation: the tested force held
    assert outside.to_dict()["vehicles"][0]["envelope"] == "outside"


def test_energy_outside_the_tests_and_a_far_mass_are_named():
    fit = _tested(front_fit(), 0.60)
    col = crashlpm.collide(fit, fit, speed_kmh=25, speed2_kmh=25, mass2_kg=1800)
    text = "\n".join(col.warnings)
    assert "car a" in text and "less than its barrier test(s) put into it" in text
    assert "mass 1800 kg is 1.20 times its test mass 1500 kg" in text
    col = crashlpm.collide(fit, fit, speed_kmh=56, speed2_kmh=56)
    assert not any("energy terms" in w for w in col.warnings)   # each car: its own test


def test_fits_of_different_objectives_or_sample_rates_are_named():
    a = dict(front_fit(), objective={"name": "nsse"}, dt_s=1e-4)
    b = dict(front_fit(), objective={"name": "sae"}, dt_s=8e-5)
    col = crashlpm.collide(a, b, speed_kmh=40, speed2_kmh=40, band=False)
    text = "\n".join(col.warnings)
    assert "different objectives (nsse and sae)" in text
    assert "different sample rates (10000 and 12500 Hz)" in text
    assert col.run.dt_s == pytest.approx(8e-5)      # the finer of the two


def test_members_of_another_rate_law_run_in_the_band():
    """A member with its own model_options (a viscous front instead of the rate
    factor) runs as a pair like any other: the batch mixes the two forms."""
    base = front_fit()
    visc = get_model("front-structure", segments=6, rate="viscous")
    p = {k: v for k, v in base["parameters"].items() if not k.startswith("rate_")}
    member = {"parameters": dict(p, c=2.0e4), "model_options": visc.options(), "cost": 1.0}
    fit = dict(base, ensemble=[member])
    col = crashlpm.collide(fit, fit, speed_kmh=50, speed2_kmh=50)
    assert col.members == (2, 2) and col.pairs_lost == 0
    one = crashlpm.collide(fit, fit, speed_kmh=50, speed2_kmh=50, band=False)
    viscous = dict(base, model_options=visc.options(), parameters=member["parameters"])
    other = crashlpm.collide(viscous, viscous, speed_kmh=50, speed2_kmh=50, band=False)
    lo, hi = col.band_ensemble["metrics.max_crush_m"]
    both = sorted([one.metrics["max_crush_m"], other.metrics["max_crush_m"]])
    assert lo == pytest.approx(min(both[0], lo), abs=1e-12) and lo <= both[0] + 1e-12
    assert hi >= both[1] - 1e-12
    assert abs(both[1] - both[0]) > 0.01     # the two forms differ: the band spans them


def test_every_band_stays_inside_its_physical_domain():
    from crashlpm.metricspec import METRICS

    fit = _tested(front_fit(), 0.45)
    slow = dict(fit, ensemble=[{"parameters": dict(fit["parameters"], f0=5.0e4), "cost": 1.0}])
    col = crashlpm.collide(slow, fit, speed_kmh=8, speed2_kmh=0, mass2_kg=3000)
    vc = 8 / 3.6
    for path, (lo, hi) in col.band.items():
        if lo is None:
            continue
        key = path.rsplit(".", 1)[-1]
        assert lo <= hi, path
        if path.startswith("vehicles.") and key == "rebound_velocity_mps":
            v0 = [8 / 3.6, 0.0][int(path.split(".")[1])]
            assert -vc - 1e-12 <= lo and hi <= v0 + 1e-12, path
        elif path.startswith("vehicles.") and key == "delta_v_mps":
            assert -2 * vc - 1e-12 <= lo and hi <= 0.0, path
        elif key in METRICS:
            d_lo, d_hi = METRICS[key].domain
            assert d_lo <= lo and hi <= d_hi, path
        elif key != "common_velocity_mps":
            assert lo >= 0.0, path
    # at 8 km/h the allowance reaches below zero for some magnitudes: the band says so
    assert col.band_clipped
