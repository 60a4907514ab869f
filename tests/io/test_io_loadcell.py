"""A load-cell barrier read as the test's total barrier force: cells chosen by quantity
and unit, failed cells left out and named, the sum exact on a synthetic EV5 test, and
NHTSA test 10146's wall against its car."""

from __future__ import annotations

import numpy as np
import pytest

from crashlpm.errors import ChannelError
from crashlpm.io.ev5 import read_ev5
from crashlpm.io.loadcell import BARRIER_CODE, barrier_cells, barrier_force

DT = 1e-4
T = np.round(np.arange(-100, 1000) * DT, 6)

_HEAD = """# Source: crashlpm synthetic EV5 fixture - Test Number: 99002
# Date: <1/1/2024>
----- EV5 -----
----- TEST -----
V5|SYNTHETIC SEDAN INTO LOAD-CELL BARRIER|READER TEST|01/JAN/2024|CLPM|NONE|CLPM-2|NCA|VTB|CON|DRY|20|OTH|OTH|56.0|0|0|0|7|SYNTHETIC
----- VEHICLE -----
1|99|01|2024||4S|SYNTH00000000002|4CIF|2.0|AF|1500|1400|2700|4800|1800|1200|UN|UNK|P||0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|56.0|0|0|DE|NA|NA|300|350|400|400|350|300|12FDEW2|1260|0|400|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|0|
----- BARRIER -----
R|LCB|0|0|LOAD CELL BARRIER
----- INSTRUMENTATION -----
"""
_ROW = "{veh}|{n}|{sensor}|NA|{loc}|{axis}|SEC|{unit}|3000|MFG: SYNTH|01/JAN/2024|100|1|56.0|-100|999|100|AM|P|{desc}\n"
#: (channel, sensor, location, axis, unit, description, values)
_SHAPE = np.where(T >= 0, np.sin(np.pi * np.clip(T, 0, 0.08) / 0.08), 0.0)
CELLS = [
    (1, "AC", "VECG", "XG", "G'S", "VEHICLE CG X", -30.0 * _SHAPE),
    (2, "LC", "LC0101", "XG", "NWT", "BARRIER A-01 Fx", -2.0e5 * _SHAPE + 150.0),
    (3, "LC", "LC0101", "YG", "NWM", "BARRIER A-01 My", 900.0 * _SHAPE),
    # a moment labelled with the force axis, as channel 109 of NHTSA test 10146
    (4, "LC", "LC0101", "XG", "NWM", "BARRIER A-01 Mz", 5.0e4 * _SHAPE),
    (5, "LC", "LC0102", "XG", "NWT", "BARRIER A-02 Fx", -1.0e5 * _SHAPE ** 2 - 40.0),
    # a cell that failed: its file holds noise
    (6, "LC", "LC0103", "XG", "NWT", "BARRIER A-03 Fx: No valid data",
     np.random.default_rng(0).normal(0.0, 3.0e4, T.size)),
    (7, "LC", "LC0104", "XG", "NWT", "BARRIER A-04 Fx", -5.0e4 * _SHAPE),
]


@pytest.fixture
def lcb(tmp_path):
    folder = tmp_path / "v99002"
    folder.mkdir()
    rows = "".join(_ROW.format(veh=1 if s == "AC" else 0, n=n, sensor=s, loc=loc, axis=ax,
                               unit=u, desc=d) for n, s, loc, ax, u, d, _ in CELLS)
    (folder / "v99002.EV5").write_text(_HEAD + rows + "----- END -----\n")
    for n, *_rest, y in CELLS:
        if n == 7:
            continue   # listed without a file
        (folder / f"v99002.{n:03d}").write_text(
            "".join(f"{t:.6f}\t{v:.6f}\n" for t, v in zip(T, y)))
    return folder


def test_cells_are_chosen_by_quantity_and_unit_and_the_left_out_named(lcb):
    test = read_ev5(lcb)
    usable, failed, not_forces = barrier_cells(test)
    assert [c.number for c in usable] == [2, 5]
    assert [n for n, _ in failed] == [6, 7]
    assert "No valid data" in failed[0][1] and "no data file" in failed[1][1]
    assert [n for n, _ in not_forces] == [4] and "moment" in not_forces[0][1]
    notes = [w for w in test.warnings if w.startswith("barrier:")]
    assert len(notes) == 2 and "channel 6" in notes[0] and "channel 7" in notes[0]
    assert "channel 4" in notes[1]


def test_the_sum_is_the_good_cells_with_their_bias_removed_positive_in_compression(lcb):
    test = read_ev5(lcb)
    bf = barrier_force(test, cfc=None)
    expected = 2.0e5 * _SHAPE + 1.0e5 * _SHAPE ** 2   # biases 150 N and -40 N removed
    assert bf.cells == (2, 5) and bf.cfc is None
    np.testing.assert_allclose(bf.force_n, expected, atol=1e-5)
    assert bf.peak_n == pytest.approx(3.0e5, rel=1e-3)
    ch = test.channel(BARRIER_CODE)
    assert ch.info.number == 0 and ch.unit == "N"
    # the channel is filtered at CFC 60: the same peak within the filter's rounding
    assert ch.values.max() == pytest.approx(3.0e5, rel=0.01)
    np.testing.assert_allclose(ch.values, barrier_force(test).force_n)


def test_a_barrier_without_usable_cells_is_one_clear_error(lcb):
    text = (lcb / "v99002.EV5").read_text()
    for n in (2, 5):
        text = text.replace(f"BARRIER A-0{n - 1 if n == 2 else 2} Fx\n",
                            f"BARRIER A-0{n - 1 if n == 2 else 2} Fx: No valid data\n")
    (lcb / "v99002.EV5").write_text(text)
    test = read_ev5(lcb)
    assert all(c.number != 0 for c in test.channels)
    with pytest.raises(ChannelError, match="no usable force cell"):
        barrier_force(test)


@pytest.fixture(scope="module")
def v10146_wall():
    """NHTSA test 10146 and its wall's total force, read once for this module."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "nhtsa" / "v10146"
    if not path.is_dir():
        pytest.skip(f"real crash data not present: {path} (needs ../shared/data beside the repo)")
    test = read_ev5(path)
    return test, barrier_force(test)


@pytest.mark.data
def test_v10146_wall_force_against_its_car(v10146_wall):
    """174 Fx cells (347 and 500 failed, 109 a moment): the peak is about 680 kN,
    and the wall's work over the car's crush (channel 93 integrated twice) a bit
    above the car's kinetic energy."""
    from crashlpm.signals.conditioning import remove_bias
    from crashlpm.signals.filters import cfc_filter
    from crashlpm.signals.integrate import integrate

    test, bf = v10146_wall
    assert len(bf.cells) == 174 and [n for n, _ in bf.failed] == [347, 500]
    assert [n for n, _ in bf.not_forces] == [109]
    assert bf.peak_n == pytest.approx(680e3, rel=0.02)
    ch = test.channel(93)
    a, _ = remove_bias(ch.time, ch.values)
    a = cfc_filter(a, cfc=60, time=ch.time)
    on = ch.time >= 0
    k = integrate(ch.time[on], a[on], v0=57.09 / 3.6)
    after = bf.time >= 0
    x = np.interp(bf.time[after], k.t, k.x)
    im = int(np.argmax(x))
    work = np.trapezoid(bf.force_n[after][:im + 1], x[:im + 1])
    kinetic = 0.5 * 1719.0 * (57.09 / 3.6) ** 2
    assert 1.0 < work / kinetic < 1.3


# -- the report's comparison of a fit with the wall ------------------------------------

def _fit_of(folder, accel_mps2):
    """A hand-written fit of the synthetic test: a front structure, and the test pulse
    as a fit keeps it (the channel integrated from contact at 56 km/h)."""
    from crashlpm.signals.integrate import integrate

    on = T >= 0
    k = integrate(T[on], accel_mps2[on], v0=56.0 / 3.6)
    return {"model": "front-structure", "model_options": {"segments": 4, "rate": None},
            "parameters": {"f0": 1e5, "f1": 2e5, "f2": 3e5, "f3": 3e5, "f4": 3e5,
                           "x4": 0.6, "ku": 2e7},
            "mass_kg": 1500.0, "speed_kmh": 56.0,
            "test_pulse": {"t_s": k.t.tolist(), "a_mps2": k.a.tolist(),
                           "v_mps": k.v.tolist(), "x_m": k.x.tolist()},
            "provenance": {"path": str(folder), "channel": 1}}


def test_a_rigid_car_matches_its_wall_and_the_section_says_so(lcb):
    """An accelerometer whose -m a is the wall's force: R^2 of -m a against the wall
    near 1 over the crush, the work over the crush the kinetic energy given up."""
    from crashlpm.report.figures import close
    from crashlpm.report.loadcell import compare_load_cells, load_cell_section

    wall = 2.0e5 * _SHAPE + 1.0e5 * _SHAPE ** 2
    fit = _fit_of(lcb, -wall / 1500.0)
    cmp = compare_load_cells(fit)
    assert cmp is not None and cmp.cells == 2
    assert cmp.r2_accel > 0.99
    assert cmp.wall_peak_n == pytest.approx(3.0e5, rel=0.01)
    on = T >= 0
    v = 56.0 / 3.6 - np.concatenate([[0.0], np.cumsum(0.5 * (wall[on][1:] + wall[on][:-1])
                                                      * DT / 1500.0)])
    given_up = 0.5 * 1500.0 * (v[0] ** 2 - v[np.argmin(np.abs(v))] ** 2)
    assert cmp.wall_work_j == pytest.approx(min(given_up, cmp.kinetic_j), rel=0.03)
    assert np.isfinite(cmp.r2_model) and cmp.iso18571 is not None
    sec = load_cell_section(fit)
    try:
        assert "load-cell barrier" in sec.html and "channel 6" in sec.html
        assert len(sec.figure.axes[0].lines) == 3
    finally:
        close(sec.figure)


def test_a_test_without_a_load_cell_barrier_has_no_comparison(tmp_path):
    from crashlpm.report.loadcell import compare_load_cells, front_structure_section

    fit = _fit_of(tmp_path / "nowhere", -1e3 * _SHAPE)
    assert compare_load_cells(fit) is None
    sec = front_structure_section(fit)   # the crush work alone
    assert sec.figure is None and "force table" in sec.html and "load-cell" not in sec.html
    kelvin = {"model": "kelvin-linear", "parameters": {"k": 4e5, "c": 1e4},
              "mass_kg": 1500.0, "speed_kmh": 56.0}
    assert front_structure_section(kelvin) is None


def test_the_front_structure_section_has_the_crush_work_and_the_wall(lcb):
    from crashlpm.report.figures import close
    from crashlpm.report.loadcell import front_structure_section

    sec = front_structure_section(_fit_of(lcb, -1e3 * _SHAPE))
    try:
        assert "rate law&#x27;s share of the crush work" in sec.html
        assert "0 %" in sec.html     # a rate-free table does all the work
        assert "load-cell barrier" in sec.html and sec.comparison.cells == 2
    finally:
        close(sec.figure)


#: the default fit of NHTSA test 10146's channel 93 (crashlpm fit, seed 0, before the
#: front structure had a roughness term): its table alternates with the floor's pulse
V10146_FIT = {"f0": 5196.04, "f1": 24219.6, "f2": 57929.7, "f3": 174087.0, "f4": 169875.0,
              "f5": 48902.0, "f6": 253210.0, "f7": 41712.3, "f8": 134091.0, "f9": 275325.0,
              "f10": 164645.0, "f11": 329657.0, "f12": 398469.0, "x12": 0.750545,
              "ku": 19203600.0, "rate_c": 15.860294, "rate_p": 4.330881, "ku_shape": 9.92622}


@pytest.mark.data
def test_v10146_floor_and_fit_against_the_wall(v10146_wall):
    """The rear-floor accelerometer's -m a does not follow the wall between 0.38 and
    0.55 m (the wall 580 to 680 kN, -m a down to about 100 kN), so neither does a
    one-mass fit of it: R^2 over crush near 0 for both."""
    from crashlpm.report.loadcell import compare_load_cells
    from crashlpm.signals.conditioning import remove_bias
    from crashlpm.signals.filters import cfc_filter
    from crashlpm.signals.integrate import integrate

    test, _wall = v10146_wall
    ch = test.channel(93)
    a, _ = remove_bias(ch.time, ch.values)
    a = cfc_filter(a, cfc=60, time=ch.time)
    on = ch.time >= 0
    k = integrate(ch.time[on] - ch.time[on][0], a[on], v0=57.09 / 3.6)
    fit = {"model": "front-structure",
           "model_options": {"segments": 12, "rate": "cowper-symonds",
                             "unloading_curve": "bilinear"},
           "parameters": V10146_FIT, "mass_kg": 1719.0, "speed_kmh": 57.09,
           "test_pulse": {"t_s": k.t.tolist(), "a_mps2": k.a.tolist(),
                          "v_mps": k.v.tolist(), "x_m": k.x.tolist()},
           "provenance": {"path": test.source, "channel": 93},
           "iso18571": {"window_s": [0.0, 0.1124]}}
    cmp = compare_load_cells(fit, test)
    assert cmp.cells == 174 and cmp.wall_peak_n == pytest.approx(680e3, rel=0.02)
    assert cmp.r2_accel < 0.2 and cmp.r2_model < 0.2
    mid = (cmp.crush_m > 0.40) & (cmp.crush_m < 0.50)
    assert cmp.wall_force_n[mid].min() > 550e3 and cmp.accel_force_n[mid].min() < 150e3
    assert 1.0 < cmp.wall_work_j / cmp.kinetic_j < 1.3
