"""NHTSA EV5 reader: synthetic fixture, real tests, bad input, laziness."""

from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from io_helpers import EV5_FIXTURE, copy_tree, mutated

from crashlpm.errors import ChannelError, FormatError, InputError
from crashlpm.io.ev5 import parse_ev5, parse_ev5_channel, read_ev5
from crashlpm.io.test import CrashTest
from crashlpm.units import G

DT = 1e-4


def pulse_g(t):
    return np.where(t >= 0, -25.0 * np.sin(np.pi * t / 0.1), 0.0)


# -- synthetic fixture (no data needed) -------------------------------------------


def test_fixture_header_fields():
    test = read_ev5(EV5_FIXTURE)
    assert test.format == "ev5" and test.test_id == "99001"
    assert test.title == "SYNTHETIC 2024 SEDAN INTO RIGID BARRIER"
    assert test.test_type == "VTB"
    assert test.closing_speed_mps == pytest.approx(56.0 / 3.6)
    (v,) = test.vehicles
    assert v.number == 1 and v.mass_kg == 1500.0
    assert v.speed_mps == pytest.approx(56.0 / 3.6)
    assert v.static_crush_m == pytest.approx((0.300, 0.350, 0.400, 0.400, 0.350, 0.300))
    assert "2024" in v.description and "SYNTH00000000001" in v.description
    assert test.metadata["barrier"][0]["comment"] == "RIGID FLAT BARRIER"
    assert test.metadata["occupants"][0]["type"] == "H3"


def test_fixture_channel_table():
    test = read_ev5(EV5_FIXTURE)
    # the barrier's one force cell (4) is no wall: no barrier force channel of its own
    assert [c.number for c in test.channels] == [1, 2, 3, 4]
    one = test.info(1)
    assert (one.sensor, one.location, one.axis, one.source_unit) == ("AC", "VECG", "XG", "G'S")
    assert (one.quantity, one.unit, one.vehicle, one.status) == ("acceleration", "m/s2", 1, "AM")
    assert one.n_samples == 1100 and one.dt_s == pytest.approx(DT)
    assert test.info(4).vehicle == 0 and test.info(4).unit == "N"
    # a silent description ("NO COMMENTS") gets a name from the codes
    assert test.info(2).name == "VECG ZG AC vehicle 1"


def test_fixture_missing_channel_is_listed_and_warned_not_fatal():
    test = read_ev5(EV5_FIXTURE)
    missing = test.info(3)
    assert not missing.present and missing.file is None
    assert [c.number for c in test.missing_channels] == [3]
    assert len(test.warnings) == 1 and "channel 3" in test.warnings[0]
    with pytest.raises(ChannelError, match="no data file"):
        test.channel(3)


def test_fixture_values_are_si_and_match_the_formula():
    test = read_ev5(EV5_FIXTURE)
    ch = test.channel(1)
    assert ch.n == 1100 and ch.time[0] == pytest.approx(-0.01) and ch.dt == pytest.approx(DT)
    # file has 6 decimals in g: agreement to 5e-7 g
    np.testing.assert_allclose(ch.values, pulse_g(ch.time) * G, atol=5e-7 * G)
    # the half-sine's velocity change 2 A T / pi, from the data read
    dv = np.trapezoid(ch.values, ch.time)
    assert dv == pytest.approx(-2 * 25.0 * G * 0.1 / math.pi, rel=1e-4)
    force = test.channel(4)
    np.testing.assert_allclose(force.values, -1500 * G * pulse_g(force.time), atol=1e-6)


def test_directory_or_header_file_read_the_same(tmp_path):
    a = read_ev5(EV5_FIXTURE)
    b = read_ev5(EV5_FIXTURE / "v99001.EV5")
    assert a.to_dict()["channels"] == b.to_dict()["channels"]
    assert a.vehicles == b.vehicles


def test_lazy_channel_files_are_read_only_when_asked(tmp_path):
    folder = copy_tree(EV5_FIXTURE, tmp_path / "v99001")
    test = read_ev5(folder)
    # break channel 2 after the header was read: reading the test did not need it
    (folder / "v99001.002").write_text("0.0\n")
    ch1 = test.channel(1)
    (folder / "v99001.001").unlink()
    assert test.channel(1) is ch1  # cached, the file is not read again
    with pytest.raises(FormatError) as e:
        test.channel(2)
    assert e.value.path == str(folder / "v99001.002")


def test_a_test_object_without_any_file_is_left_out_with_one_note(tmp_path):
    folder = copy_tree(EV5_FIXTURE, tmp_path / "v99001")
    (folder / "v99001.004").unlink()  # the only barrier channel
    test = read_ev5(folder)
    assert [c.number for c in test.channels] == [1, 2, 3]
    assert [c.number for c in test.missing_channels] == [3]
    assert test.metadata["channels_not_exported"] == [{"vehicle": 0, "channels": [4]}]
    assert any("barrier (vehicle 0), channel 4," in w for w in test.warnings)
    # with no channel file at all nothing is hidden: every channel is reported
    for f in folder.glob("v99001.00*"):
        f.unlink()
    bare = read_ev5(folder)
    assert [c.number for c in bare.missing_channels] == [1, 2, 3, 4] and len(bare.warnings) == 4


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)


@pytest.mark.parametrize(
    "edit, line, message",
    [
        (lambda L: [], None, "empty"),
        (lambda L: L[:5] + ["-0.009500\n"] + L[6:], 6, "expected 2 columns, found 1"),
        (lambda L: L[:5] + ["-0.009500\tABC\n"] + L[6:], 6, "not a number"),
        (lambda L: L[:5] + ["-0.009500\tNaN\n"] + L[6:], 6, "not finite"),
        (lambda L: L[:5] + ["-0.009500\tinf\n"] + L[6:], 6, "not finite"),
        (lambda L: L[:5] + [L[4]] + L[6:], 6, "repeats"),
        (lambda L: L[:5] + ["-0.020000\t0.0\n"] + L[6:], 6, "backwards"),
        (lambda L: L[:1], 1, "need at least 2"),
        (lambda L: L[:7] + ["0.1\t0.2\t0.3\n"] + L[8:], 8, "found 3"),
    ],
    ids=["empty", "truncated", "text", "nan", "inf", "duplicate", "backwards", "one", "three"],
)
def test_bad_channel_files_name_file_and_line(tmp_path, edit, line, message):
    folder = copy_tree(EV5_FIXTURE, tmp_path / "v99001")
    file = folder / "v99001.001"
    file.write_text("".join(edit(_lines(file))))
    test = read_ev5(folder)  # the header is fine
    with pytest.raises(FormatError, match=message) as e:
        test.channel(1)
    assert e.value.path == str(file)
    assert e.value.line == line


def _header_with(tmp_path, edit) -> Path:
    folder = copy_tree(EV5_FIXTURE, tmp_path / "v99001")
    header = folder / "v99001.EV5"
    header.write_text(edit(header.read_text()))
    return folder


def _vehicle_fields(text: str, k: int, value: str | None) -> str:
    lines = text.split("\n")
    i = lines.index("----- VEHICLE -----") + 1
    f = lines[i].split("|")
    lines[i] = "|".join(f[: k - 1] if value is None else f[: k - 1] + [value] + f[k:])
    return "\n".join(lines)


@pytest.mark.parametrize("mass", ["", "0", "-1500", "heavy", None],
                         ids=["blank", "zero", "negative", "text", "short"])
def test_vehicle_without_mass_names_header_and_line(tmp_path, mass):
    folder = _header_with(tmp_path, lambda s: _vehicle_fields(s, 11, mass))
    with pytest.raises(FormatError, match="test mass") as e:
        read_ev5(folder)
    assert e.value.path == str(folder / "v99001.EV5")
    assert e.value.line == 7


def test_missing_end_is_a_truncated_header(tmp_path):
    folder = _header_with(tmp_path, lambda s: s[: s.index("0|4|LC")])
    with pytest.raises(FormatError, match="truncated"):
        read_ev5(folder)


def test_no_vehicle_section_and_duplicate_channel(tmp_path):
    folder = _header_with(tmp_path, lambda s: s.replace("----- VEHICLE -----\n", "").replace(
        s.split("\n")[6] + "\n", ""))
    with pytest.raises(FormatError, match="VEHICLE"):
        read_ev5(folder)
    folder2 = _header_with(tmp_path / "b", lambda s: s.replace("|4|LC|", "|1|LC|"))
    with pytest.raises(FormatError, match="listed twice") as e:
        read_ev5(folder2)
    assert e.value.line == 16


def test_unknown_unit_warns_then_fails_on_load_naming_the_file(tmp_path):
    folder = _header_with(tmp_path, lambda s: s.replace("|ZG|SEC|G'S|", "|ZG|SEC|FURLONG|"))
    test = read_ev5(folder)
    assert any("FURLONG" in w for w in test.warnings)
    with pytest.raises(FormatError, match="FURLONG") as e:
        test.channel(2)
    assert e.value.path == str(folder / "v99001.002")
    assert test.channel(1).n == 1100  # the others still load


def test_paths_that_are_not_ev5(tmp_path):
    with pytest.raises(FormatError, match="no such"):
        read_ev5(tmp_path / "missing")
    with pytest.raises(FormatError, match="no \\*.EV5"):
        read_ev5(tmp_path)
    (tmp_path / "a.EV5").write_text("x")
    (tmp_path / "b.ev5").write_text("x")
    with pytest.raises(FormatError, match="several"):
        read_ev5(tmp_path)


# -- real NHTSA data ---------------------------------------------------------------


@pytest.mark.data
def test_v10146_header(v10146):
    test = read_ev5(v10146)
    assert "CAMRY" in test.title and test.test_type == "VTB" and test.test_id == "10146"
    (v,) = test.vehicles
    assert v.mass_kg == 1719.0
    assert v.speed_mps * 3.6 == pytest.approx(57.09)
    assert test.closing_speed_mps * 3.6 == pytest.approx(57.09)
    assert v.static_crush_m == pytest.approx((0.380, 0.466, 0.511, 0.518, 0.489, 0.370))
    assert test.metadata["barrier"][0]["shape"] == "LCB"


@pytest.mark.data
def test_v10146_missing_channels_reported(v10146):
    test = read_ev5(v10146)
    assert [c.number for c in test.missing_channels] == [45, 46, 91, 92]
    for n in (45, 46, 91, 92):
        assert sum(f"channel {n} " in w for w in test.warnings) == 1
        assert test.info(n).file is None and test.info(n).status == "NO"
    # the barrier's 528 load-cell channels (vehicle 0) are all in the table, and
    # their total force is channel 0; the cells left out are the last two warnings
    assert [c.number for c in test.channels] == list(range(1, 635)) + [0]
    assert test.metadata["channels_not_exported"] == []
    assert len(test.warnings) == 6
    assert "347" in test.warnings[4] and "500" in test.warnings[4]
    assert "channel 109" in test.warnings[5] and "moment" in test.warnings[5]


@pytest.mark.data
def test_v10146_channel_93_and_96(v10146):
    test = read_ev5(v10146)
    ch = test.channel(93)
    assert ch.n == 3500 and ch.time[0] == pytest.approx(-0.05) and ch.dt == pytest.approx(1e-4)
    assert ch.info.unit == "m/s2" and ch.info.source_unit == "G'S"
    raw = [line.split("\t") for line in (v10146 / "v10146.093").read_text().splitlines()]
    g = np.array([float(b) for _, b in raw])
    np.testing.assert_allclose(ch.values, g * 9.80665, rtol=1e-15)
    # velocity change from t = 0 to 0.2 s: the 57 km/h impact plus rebound
    a = ch.values - ch.values[ch.time < 0].mean()
    m = (ch.time >= 0) & (ch.time <= 0.2)
    dv_kmh = np.trapezoid(a[m], ch.time[m]) * 3.6
    assert -70.0 < dv_kmh < -57.09
    short = test.channel(96)
    assert short.n == 1170 and short.time[-1] == pytest.approx(0.0669)
    assert short.info.n_samples == 1170 and short.info.status == "CF"


@pytest.mark.data
def test_v07292_two_vehicles_all_channels(v07292):
    test = read_ev5(v07292)
    assert test.test_type == "VTV" and test.closing_speed_mps * 3.6 == pytest.approx(113.4)
    assert [v.mass_kg for v in test.vehicles] == [1735.0, 1730.0]
    assert len(test.channels) == 316 and not test.missing_channels and not test.warnings
    loaded = [test.channel(c.number) for c in test.channels]
    assert all(c.n == 4126 and c.fs == pytest.approx(12500.0) for c in loaded)
    assert test.info(285).source_unit == "RP2" and test.info(285).unit == "rad/s2"
    # both cars decelerate by roughly half the closing speed (equal masses)
    for n in (145, 271):
        ch = test.channel(n)
        a = ch.values - ch.values[ch.time < 0].mean()
        m = (ch.time >= 0) & (ch.time <= 0.2)
        assert -65.0 < np.trapezoid(a[m], ch.time[m]) * 3.6 < -40.0


@pytest.mark.data
def test_real_files_copied_and_broken(tmp_path, v10146):
    folder = tmp_path / "v10146"
    folder.mkdir()
    shutil.copy(v10146 / "v10146.EV5", folder)
    shutil.copy(v10146 / "v10146.093", folder)
    lines = (folder / "v10146.093").read_text().splitlines(keepends=True)
    (folder / "v10146.093").write_text("".join(lines[:1000] + [lines[1000].split("\t")[0] + "\n"]
                                               + lines[1001:]))
    test = read_ev5(folder)
    assert len(test.channels) == 106 and [c.number for c in test.channels if c.present] == [93]
    with pytest.raises(FormatError, match="expected 2 columns") as e:
        test.channel(93)
    assert e.value.line == 1001


# -- property tests ---------------------------------------------------------------

def _noise(size):
    return st.binary(max_size=size).map(lambda b: b.decode("latin-1"))


_HEADER = (EV5_FIXTURE / "v99001.EV5").read_text()
_CHANNEL = "".join((EV5_FIXTURE / "v99001.001").read_text().splitlines(keepends=True)[95:140])


@settings(derandomize=True, max_examples=200, deadline=None)
@given(text=mutated(_HEADER))
def test_mutated_headers_parse_or_raise_format_error(text):
    try:
        header = parse_ev5(text, path="v99001.EV5")
    except FormatError as e:
        assert e.path == "v99001.EV5"
        return
    assert header.vehicles and all(v.mass_kg > 0 for v in header.vehicles)
    assert len({c.number for c in header.channels}) == len(header.channels)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(text=st.one_of(mutated(_CHANNEL), st.text(max_size=200)))
def test_mutated_channel_files_parse_or_raise_format_error(text):
    try:
        t, y = parse_ev5_channel(text, path="x.001")
    except FormatError as e:
        assert e.path == "x.001"
        return
    assert t.size >= 2 and t.size == y.size
    assert np.isfinite(t).all() and np.isfinite(y).all() and (np.diff(t) > 0).all()


@settings(derandomize=True, max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(header=st.one_of(mutated(_HEADER), _noise(300)),
       data=st.one_of(mutated(_CHANNEL, 2), _noise(100)))
def test_read_ev5_on_broken_folders_only_raises_format_errors(header, data):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "v99001.EV5").write_bytes(header.encode("latin-1", "replace"))
        (folder / "v99001.001").write_bytes(data.encode("latin-1", "replace"))
        try:
            test = read_ev5(folder)
            assert isinstance(test, CrashTest)
            for info in test.channels:
                if info.present:
                    test.channel(info.number)
        except (FormatError, InputError):
            pass
