"""NHTSA's per-channel signal export ``vNNNNNtsv.CCC``: the name, the zero fill, the window."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from crashlpm.errors import FormatError, InputError
from crashlpm.io import open_test
from crashlpm.io.nhtsa_tsv import FILL_MIN_SAMPLES, parse_nhtsa_tsv
from crashlpm.io.quality import channel_quality
from crashlpm.io.reader import detect_format

FIXTURE = Path(__file__).parent / "fixtures" / "nhtsa_tsv" / "v99999tsv.078"


def test_the_name_gives_the_test_and_the_curve_and_the_unit_is_the_users():
    assert detect_format(FIXTURE) == "nhtsa-tsv"
    test = open_test(FIXTURE, unit="g", mass_kg=1500, speed_kmh=56)
    assert test.format == "nhtsa-tsv" and test.test_id == "99999"
    assert [c.number for c in test.channels] == [78]
    assert test.metadata["curve"] == 78 and test.metadata["nhtsa_test"] == 99999
    ch = test.channel(78)
    assert ch.time[0] == pytest.approx(-0.02) and ch.time[-1] == pytest.approx(0.32)
    assert ch.values.min() < -30 * 9.80665           # g to m/s^2: a 39 g pulse
    v = test.vehicles[0]
    assert v.mass_kg == 1500 and v.speed_mps == pytest.approx(56 / 3.6)


def test_a_zero_filled_tail_is_truncated_data():
    test = open_test(FIXTURE, unit="g")
    q = channel_quality(test, test.channels[0])
    assert "truncated" in q.flags
    assert q.valid_until_s == pytest.approx(0.2, abs=1e-9)
    assert any("zero-filled after 0.2 s (1200 samples" in w for w in test.warnings)


def test_the_analysis_stops_where_the_data_end():
    from crashlpm.analysis import analyze_channel

    res = analyze_channel(open_test(FIXTURE, unit="g", mass_kg=1500, speed_kmh=56), 78)
    t = res.pulse.kinematics.t
    assert t[-1] <= 0.2 + 1e-9
    assert res.metrics_dict()["max_crush_m"] == pytest.approx(0.63, abs=0.01)


def _text(values, dt=1e-4) -> str:
    return "".join(f"{i * dt:.6f}\t{v:.6f}\n" for i, v in enumerate(values))


def test_a_short_run_of_zeros_is_data():
    y = np.r_[np.sin(np.linspace(0, 3, 200)) + 0.1, np.zeros(FILL_MIN_SAMPLES - 1)]
    test = parse_nhtsa_tsv(_text(y), path="v00001tsv.001", unit="g")
    assert test.metadata["channel_comments"] == {} and not test.warnings
    y = np.r_[y, 0.0]
    test = parse_nhtsa_tsv(_text(y), path="v00001tsv.001", unit="g")
    assert "NO VALID DATA AFTER" in test.metadata["channel_comments"][1]


def test_bad_files_name_the_file(tmp_path):
    with pytest.raises(FormatError, match="vNNNNNtsv.CCC"):
        parse_nhtsa_tsv(_text([1.0, 2.0]), path="v0001.txt", unit="g")
    bad = tmp_path / "v00002tsv.005"
    bad.write_text("0.0\t1.0\n0.0001\t2.0\t3.0\n")
    with pytest.raises(FormatError, match="v00002tsv.005"):
        open_test(bad, unit="g")
    with pytest.raises(InputError, match="unit"):
        open_test(FIXTURE)


@pytest.mark.slow
def test_a_fit_records_the_curve_and_stops_before_the_fill():
    import crashlpm

    fit = crashlpm.calibrate(str(FIXTURE), unit="g", mass_kg=1500, speed_kmh=56.5)
    prov = fit.provenance
    assert prov["format"] == "nhtsa-tsv" and prov["channel"] == 78
    assert prov["test_id"] == "99999"
    assert fit.window_s[1] <= 0.2 + 1e-9
