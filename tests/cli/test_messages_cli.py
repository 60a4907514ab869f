"""Messages built from templates read as sentences and name what the user gave."""

from __future__ import annotations

import numpy as np
import pytest
from cli_helpers import run_cli, write_input

from crashlpm.analysis import analyze_channel, impact_speed
from crashlpm.batch.study import study_points
from crashlpm.errors import InputError
from crashlpm.io import load_demo


def _two_channel_csv(tmp_path):
    t = np.arange(-0.01, 0.15, 1e-4)
    a = np.where((t > 0) & (t < 0.1), -20 * np.sin(np.pi * np.clip(t, 0, 0.1) / 0.1), 0.0)
    rows = "".join(f"{x:.5f},{y:.5f},{0.9 * y:.5f}\n" for x, y in zip(t, a))
    return write_input(tmp_path, "occ.csv", "time_s,vehicle_g,chest_g\n" + rows)


def test_occupant_fit_without_its_mass_names_it_once(tmp_path, capsys):
    path = _two_channel_csv(tmp_path)
    code, _, err = run_cli(capsys, ["fit", path, "--channel", "1", "--channel2", "2",
                                    "--unit", "g", "--mass-kg", "1000", "--speed-kmh", "50",
                                    "--model", "occupant", "--quiet",
                                    "--out", str(tmp_path / "fit.json")])
    assert code == 2
    assert err.strip().endswith("model 'occupant' needs the occupant's mass: give --mass2-kg")
    assert err.count("\n") == 1
    assert not (tmp_path / "fit.json").exists()


def test_speed_message_names_the_option_the_speed_came_from():
    # --speed2-kmh (the second vehicle) used to be reported as --speed-kmh
    test = load_demo()
    with pytest.raises(InputError) as err:
        analyze_channel(test, 1, speed_kmh=-3.0, speed_option="--speed2-kmh")
    assert str(err.value) == "--speed2-kmh must be a positive speed in km/h, got -3"
    with pytest.raises(InputError, match=r"^--speed-kmh must be a positive speed in km/h, got 0$"):
        impact_speed(test, test.info(1), 0.0)


@pytest.mark.data
def test_metrics_of_a_force_channel_says_what_it_is(v10146, capsys):
    code, _, err = run_cli(capsys, ["metrics", str(v10146), "--channel", "7"])
    assert code == 2
    assert err.strip().endswith(
        "channel 7 (DRIVER NECK FX) is not an acceleration channel (quantity: force, unit N); "
        "pulse metrics need an acceleration channel")


def test_latin_hypercube_sample_message_reads_as_a_sentence():
    with pytest.raises(ValueError) as err:
        study_points({"min": 40.0, "max": 60.0}, None, sample="lhs")
    assert str(err.value) == ("a Latin-hypercube (lhs) sample needs n, the number of points "
                              "(at least 1)")
