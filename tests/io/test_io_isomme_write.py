"""The ISO-MME writer: what it writes reads back through crashlpm's reader."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.errors import InputError
from crashlpm.io import open_test
from crashlpm.io.isomme_write import IsoChannel, channel_code, isomme_texts, write_isomme


def _channels():
    rng = np.random.default_rng(3)
    t0, dt = -0.01, 1e-4
    acc = -300.0 * np.sin(np.linspace(0, np.pi, 1200)) + rng.normal(0, 1, 1200)
    force = 1e5 * rng.random(800)
    return [
        IsoChannel(code=channel_code(test_object=1, location="VEHC", fine="CG0000",
                                     dimension="AC"), name="vehicle x", values=acc,
                   dt_s=dt, t0_s=t0),
        IsoChannel(code=channel_code(test_object=0, location="BARR", dimension="FO"),
                   name="barrier", values=force, dt_s=2e-4, t0_s=0.0),
    ]


def test_channel_code_has_16_characters_and_the_filter_letter():
    assert channel_code(test_object=1, location="VEHC", fine="CG0000", dimension="AC",
                        cfc=60) == "10VEHCCG0000ACXD"
    with pytest.raises(InputError, match="16"):
        channel_code(test_object=1, location="VEHICLE", dimension="AC")


def test_written_test_reads_back_to_the_same_numbers(tmp_path):
    chans = _channels()
    write_isomme(tmp_path / "T1", "T1", chans, fields={"Velocity test object 1": "15.5",
                                                      "Mass test object 1": "1500"})
    test = open_test(tmp_path / "T1")
    assert test.format == "iso-mme" and test.test_id == "T1"
    assert test.vehicle(1).mass_kg == 1500 and test.vehicle(1).speed_mps == 15.5
    a = test.channel(1)
    assert a.info.code == chans[0].code and a.info.quantity == "acceleration"
    np.testing.assert_array_equal(a.values, chans[0].values)
    np.testing.assert_allclose(a.time, -0.01 + 1e-4 * np.arange(1200), rtol=0, atol=1e-15)
    f = test.channel(2)
    assert f.info.vehicle == 0 and f.info.unit == "N"
    np.testing.assert_array_equal(f.values, chans[1].values)


def test_nan_samples_are_written_as_novalue():
    ch = IsoChannel(code="10VEHCCG0000ACX0", name="x", values=np.array([1.0, np.nan, 2.0]),
                    dt_s=1e-4)
    text = isomme_texts("T2", [ch])["Channel/T2.001"]
    assert text.splitlines()[-2] == "NOVALUE"


def test_bad_test_number_and_step_are_refused():
    ch = _channels()[0]
    with pytest.raises(InputError, match="test number"):
        isomme_texts("../x", [ch])
    with pytest.raises(InputError, match="interval"):
        isomme_texts("T3", [IsoChannel(code=ch.code, name="x", values=ch.values, dt_s=0.0)])


def test_the_closing_speed_of_two_vehicles_reads_back(tmp_path):
    fields = {"Number of test objects": 2, "Velocity test object 1": "13.8888889",
              "Velocity test object 2": "8.33333333"}
    write_isomme(tmp_path / "T2", "T2", _channels(), fields=fields,
                 impact_speed_mps=80.0 / 3.6)
    test = open_test(tmp_path / "T2")
    assert test.closing_speed_mps == pytest.approx(80.0 / 3.6, rel=1e-9)
    assert [round(v.speed_mps, 6) for v in test.vehicles] == [13.888889, 8.333333]
    # without it, two moving cars have no closing speed a reader could trust
    write_isomme(tmp_path / "T3", "T3", _channels(), fields=fields)
    assert open_test(tmp_path / "T3").closing_speed_mps is None
