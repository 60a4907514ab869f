"""``fit --channel 93+94``: the mean of two channels as the fitted pulse, the spread
between them in the fit file; ``+`` spells an average in ``metrics`` too, and in
``fit``'s one-channel-per-test list."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
from cli_helpers import run_cli

from crashlpm.analysis import analyze_channel, channel_keys
from crashlpm.calibrate.session import prepare_fit
from crashlpm.cli.fit import _per_test
from crashlpm.errors import InputError
from crashlpm.io import open_test
from crashlpm.models import get_model

G = 9.80665


def test_plus_spells_an_average_and_a_comma_list_still_does_in_metrics():
    assert channel_keys("93+94") == ["93", "94"]
    assert channel_keys("93,94") == ["93", "94"]
    assert channel_keys("93") == ["93"]
    for bad in ("93+", "93+94,12", "+94"):
        with pytest.raises(InputError, match="--channel"):
            channel_keys(bad)


def test_fit_reads_an_average_inside_its_one_channel_per_test_list():
    parse = _per_test(str, "--channel")
    assert parse("93+94,12") == ["93+94", "12"]
    assert parse("93+94") == "93+94"
    with pytest.raises(argparse.ArgumentTypeError):
        parse("93+94,")


@pytest.mark.data
def test_averaged_fit_pulse_is_the_mean_of_the_conditioned_channels(v10146):
    test = open_test(v10146)
    prep = prepare_fit(test, get_model("kelvin-linear"), channel="93+94")
    kin = prep["pulses"][0]
    a93, a94 = (analyze_channel(test, n, filter="cfc60").pulse.kinematics for n in (93, 94))
    n = min(a93.a.size, a94.a.size, kin.a.size)
    assert np.allclose(kin.t[:n], a93.t[:n]) and np.allclose(kin.t[:n], a94.t[:n])
    mean = (a93.a[:n] + a94.a[:n]) / 2
    # bias removal and the CFC 60 filter are linear: filtering the mean = the mean filtered
    assert np.max(np.abs(kin.a[:n] - mean)) / G < 1e-6
    prov = prep["provenance"]
    assert prov["channel"] == "93+94"
    avg = prov["average"]
    assert avg["channels"] == [93, 94]
    # the spread: rms of a93 - a94, raw over the common span and conditioned from contact
    raw93, raw94 = test.channel(93), test.channel(94)
    m = min(raw93.n, raw94.n)
    want_raw = np.sqrt(np.mean((raw93.values[:m] - raw94.values[:m]) ** 2)) / G
    assert avg["spread"]["rms_between_g"] == pytest.approx(want_raw, rel=1e-9)
    want = np.sqrt(np.mean((a93.a[:n] - a94.a[:n]) ** 2)) / G
    assert avg["spread_conditioned"]["rms_between_g"] == pytest.approx(want, rel=1e-9)
    assert avg["spread_conditioned"]["rms_between_g"] == pytest.approx(1.357, abs=0.001)
    # each channel's own Cm, and the mean's between them
    cms = [analyze_channel(test, c).metrics.max_crush_m for c in (93, 94)]
    assert avg["max_crush_m"] == pytest.approx(cms, rel=1e-12)
    assert avg["max_crush_m"] == pytest.approx([0.7505, 0.7415], abs=1e-4)


@pytest.mark.data
def test_metrics_plus_form_is_the_comma_forms_average(v10146, capsys):
    _, out_plus, _ = run_cli(capsys, ["metrics", str(v10146), "--channel", "93+94", "--json"])
    _, out_comma, _ = run_cli(capsys, ["metrics", str(v10146), "--channel", "93,94", "--json"])
    plus, comma = json.loads(out_plus), json.loads(out_comma)
    assert plus["average"]["channels"] == comma["average"]["channels"] == [93, 94]
    assert plus["metrics"]["max_crush_m"] == comma["metrics"]["max_crush_m"]


@pytest.mark.data
@pytest.mark.slow
def test_fit_of_an_average_records_and_prints_the_spread(v10146, capsys, tmp_path):
    out = tmp_path / "fit.json"
    code, text, err = run_cli(capsys, [
        "fit", str(v10146), "--channel", "93+94", "--model", "kelvin-linear", "--optimizer",
        "lsq", "--out", str(out), "--quiet"])
    assert code == 0, err
    fit = json.loads(out.read_text())
    avg = fit["provenance"]["average"]
    assert fit["provenance"]["channel"] == "93+94" and avg["channels"] == [93, 94]
    rms = avg["spread_conditioned"]["rms_between_g"]
    assert f"average of channels 93+94: rms difference between them {rms:.4g} g" in text
    cm = fit["metrics_test"]["max_crush_m"]
    assert min(avg["max_crush_m"]) - 1e-3 <= cm <= max(avg["max_crush_m"]) + 1e-3
    assert f"{avg['max_crush_m'][0]:.4g}, {avg['max_crush_m'][1]:.4g} m" in text


@pytest.mark.data
def test_data_checks_read_an_average_in_the_per_test_list(v10146):
    from crashlpm.cli.data_checks import check_fit_channels

    def args(channel, n):
        return argparse.Namespace(path=[str(v10146)] * n, channel=channel, channel2=None,
                                  unit=None, mass_kg=None, speed_kmh=None, filter="cfc60",
                                  window=None)

    import io

    # test 1 the clean average 93+94, test 2 the truncated engine channel 96
    warned = check_fit_channels(args(["93+94", "96"], 2), stream=io.StringIO())
    assert len(warned) == 1 and "channel 96" in warned[0] and "truncated" in warned[0]
    # every channel of an average is checked
    warned = check_fit_channels(args("93+96", 1), stream=io.StringIO())
    assert len(warned) == 1 and "channel 96" in warned[0]
    assert check_fit_channels(args("93+94", 1), stream=io.StringIO()) == []


def _two_sensor_csv(tmp_path):
    """Two floor sensors of one half-sine pulse, one with a single-sample 100 g spike
    (a loose connector): raw, they differ by 50 g from their mean; filtered, by far less."""
    t = np.arange(-0.01, 0.2, 1e-4)
    pulse = np.where((t > 0) & (t < 0.08), -30.0 * np.sin(np.pi * t / 0.08), 0.0)
    spiked = pulse.copy()
    spiked[np.argmin(np.abs(t - 0.04))] += 100.0
    rows = "\n".join(f"{a:.6f},{b:.6f},{c:.6f}" for a, b, c in zip(t, pulse, spiked))
    path = tmp_path / "two.csv"
    path.write_text("# crashlpm: mass_kg=1500 speed_kmh=56\ntime_s,left_g,right_g\n" + rows)
    return path


def test_metrics_of_an_average_says_which_spread_is_raw_and_gives_no_channel_number(
        tmp_path, capsys):
    path = _two_sensor_csv(tmp_path)
    code, out, err = run_cli(capsys, ["metrics", str(path), "--channel", "1+2", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["channel"]["number"] is None and doc["channel"]["code"] == "1+2"
    raw, cond = doc["average"]["spread"], doc["average"]["spread_conditioned"]
    assert raw["signals"] == "raw" and cond["signals"] == "conditioned"
    assert raw["max_abs_diff_g"] == pytest.approx(50.0, rel=1e-6)   # spike / 2
    assert cond["max_abs_diff_g"] < 0.2 * raw["max_abs_diff_g"]      # CFC 60 smooths it
    code, out, err = run_cli(capsys, ["metrics", str(path), "--channel", "1+2"])
    line = next(x for x in out.splitlines() if x.startswith("average of channels 1, 2"))
    assert f"{cond['max_abs_diff_g']:.4g} g conditioned (cfc60), 50 g raw" in line
