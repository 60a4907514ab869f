"""Occupant and double spring-mass-damper fits of NHTSA test 10146 (real data).

Vehicle: left rear seat crossmember (channel 93); occupant: driver chest x
(channel 13, Hybrid III 50th male, 77.7 kg from the OCCUPANT record);
double SMD: top of the engine (channel 95) for the chassis, channel 93 for
the passenger compartment. Default fit settings as ``crashlpm fit`` uses them.
"""

from __future__ import annotations

import pytest

from crashlpm.calibrate.session import fit_test
from crashlpm.models import fit_default_options, get_model

pytestmark = [pytest.mark.slow, pytest.mark.data]


def _default(name):
    return get_model(name, **fit_default_options(name, {}))


def test_v10146_occupant_rebound_and_chest_peak_with_the_file_dummy_mass(v10146):
    res = fit_test(v10146, _default("occupant"), channel=93, channel2=13, seed=0)
    assert res.mass2_kg == 77.7
    assert res.mass_kg == pytest.approx(1719.0 - 77.7)
    mt, mm = res.metrics_test, res.metrics_model
    assert mt["rebound_velocity_mps"] == pytest.approx(-2.506, abs=0.01)
    assert abs(mm["rebound_velocity_mps"] - mt["rebound_velocity_mps"]) < 1.0
    occ = res.data["occupant"]
    # the restraint force grows in from zero (no damper step at engagement): the fit then
    # takes the slack to about zero and misses the chest peak by about 22 % (47.6 g
    # against 39.2 g; 36 g, 8 % low, with the former step)
    assert occ["model"]["chest_peak_g"] == pytest.approx(occ["test"]["chest_peak_g"], rel=0.25)
    # the restraint acts when the test's chest starts to decelerate
    assert occ["model"]["restraint_onset_s"] == pytest.approx(
        occ["test"]["restraint_onset_s"], abs=0.005)


def test_v10146_double_smd_compartment_crush_and_modes(v10146):
    res = fit_test(v10146, _default("double-smd"), channel=95, channel2=93, mass2_kg=1290.0,
                   seed=0)
    assert res.mass_kg == pytest.approx(1719.0 - 1290.0)
    assert res.metrics_test2["max_crush_m"] == pytest.approx(0.7505, abs=5e-4)
    assert abs(res.metrics_model2["max_crush_m"] - res.metrics_test2["max_crush_m"]) < 0.02
    modes = res.data["modes"]
    assert len(modes["natural_frequencies_rad_s"]) == 4
    assert all(0 < z <= 1 for z in modes["damping_ratios"])
