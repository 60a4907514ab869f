"""A CSV test's header says its units and its vehicle: column names with a unit
(``a_mps2``, ``accel [g]``) and a ``# crashlpm:`` line, so crashlpm's own exports read
back as they are; options still win, and a file that says neither is refused."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.errors import ChannelError, FormatError, InputError
from crashlpm.io.csvtest import column_unit, header_line, parse_csv
from crashlpm.units import G

TEXT = """# crashlpm: model=kelvin-linear mass_kg=1500 speed_kmh=64
t_s,x_m,v_mps,a_mps2,accel [g],force_n
0.0,0.0,17.5,-10.0,-1.0,1000.0
0.001,0.0175,17.49,-20.0,-2.0,2000.0
0.002,0.035,17.47,-30.0,-3.0,3000.0
"""


@pytest.mark.parametrize("name, unit", [
    ("a_mps2", "m/s2"), ("vehicle_x_g", "g"), ("x_m", "m"), ("v_mps", "m/s"),
    ("force_n", "N"), ("barrier_force_n", "N"), ("accel [g]", "g"), ("a (m/s2)", "m/s2"),
    ("sled_x", None), ("g", None), ("chest", None), ("accel [furlong]", None)])
def test_a_column_name_says_its_unit_or_none(name, unit):
    assert column_unit(name) == unit


def test_each_column_in_its_own_unit_and_the_vehicle_from_the_header_line():
    test = parse_csv(TEXT)
    assert test.vehicle(1).mass_kg == 1500
    assert test.vehicle(1).speed_mps == pytest.approx(64 / 3.6)
    assert test.closing_speed_mps == pytest.approx(64 / 3.6)
    q = {c.name: (c.quantity, c.unit) for c in test.channels}
    assert q["x_m"] == ("displacement", "m") and q["force_n"] == ("force", "N")
    np.testing.assert_allclose(test.channel("a_mps2").values, [-10.0, -20.0, -30.0])
    np.testing.assert_allclose(test.channel("accel [g]").values, [-G, -2 * G, -3 * G])


def test_options_override_the_header_line_and_a_given_unit_every_column():
    test = parse_csv(TEXT, mass_kg=1200, speed_kmh=50, unit="g")
    assert test.vehicle(1).mass_kg == 1200
    assert test.vehicle(1).speed_mps == pytest.approx(50 / 3.6)
    np.testing.assert_allclose(test.channel("a_mps2").values, [-10 * G, -20 * G, -30 * G])


def test_the_header_line_round_trips_its_numbers():
    line = header_line(model="front-structure", mass_kg=1499.123456789, speed_kmh=55.5,
                       mass2_kg=None)
    assert line == "# crashlpm: model=front-structure mass_kg=1499.123457 speed_kmh=55.5"
    test = parse_csv(line + "\nt_s,a_g\n0,1\n0.001,2\n")
    assert test.vehicle(1).mass_kg == pytest.approx(1499.123457)


def test_a_file_that_names_no_unit_needs_one_and_says_which_columns():
    with pytest.raises(InputError, match=r"needs the unit.*'sled_x', 'chest'"):
        parse_csv("time,sled_x,chest,a_g\n0,1,2,3\n0.001,1,2,3\n", path="mine.csv")


def test_a_bad_number_in_the_header_line_names_the_line():
    with pytest.raises(FormatError, match=r"mine.csv.*line 1.*mass_kg must be a number"):
        parse_csv("# crashlpm: mass_kg=heavy\nt_s,a_g\n0,1\n0.001,2\n", path="mine.csv")


def test_an_unknown_column_is_refused_with_the_column_names():
    test = parse_csv(TEXT)
    with pytest.raises(ChannelError) as exc:
        test.info("a_g")
    msg = str(exc.value)
    assert "1 'x_m'" in msg and "4 'accel [g]'" in msg and "1..5" not in msg
