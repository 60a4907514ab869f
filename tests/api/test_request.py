"""The fit request declared once: one per-test rule, one usable rule, one default model,
the same fields at every front door, and the data checks below all of them."""

from __future__ import annotations

import argparse
import inspect
from pathlib import Path

import pytest

import crashlpm
from crashlpm.calibrate.fit import is_usable
from crashlpm.calibrate.request import (
    MODEL_SPELLINGS,
    CalibrationOptions,
    TestReading,
    build_request,
    per_test_values,
    request_spellings,
)
from crashlpm.errors import InputError
from crashlpm.spelling import spelled_as

NOVALUE = Path(__file__).resolve().parents[1] / "io" / "fixtures" / "isomme_other" / "novalue"


def _fit_parser():
    from crashlpm.cli import fit as fit_cli

    sub = argparse.ArgumentParser().add_subparsers()
    return fit_cli.add_parser(sub)


def test_the_fit_commands_options_are_the_request_fields():
    """Every option of `crashlpm fit` is a request field, the model's, or the output's."""
    p = _fit_parser()
    options = {s for a in p._actions for s in a.option_strings if s.startswith("--")}
    fields = {s.option for _c, _a, s in request_spellings().values() if s.option}
    model = {s.option for s in MODEL_SPELLINGS.values()}
    assert fields <= options and model <= options
    assert options - fields - model == {"--help", "--out", "--json", "--quiet"}
    # each option writes its field: dest is the field's name
    dests = {a.option_strings[0]: a.dest for a in p._actions if a.option_strings}
    for name, (_c, _a, s) in request_spellings().items():
        if s.option:
            assert dests[s.option] == name


def test_cli_values_and_manifest_values_make_the_same_request():
    p = _fit_parser()
    args = p.parse_args(["a.csv", "b.csv", "--channel", "93+94,12", "--speed-kmh", "48,64",
                         "--mass-kg", "1500", "--window", "contact-end", "--fix", "k=1",
                         "--bounds", "c=0:10", "--filter2", "cfc180", "--out", "f.json"])
    from crashlpm.cli.fit import request_from_args

    cli = request_from_args(args)
    entry = {"channel": ["93+94", "12"], "speed_kmh": [48, 64], "mass_kg": 1500,
             "window": "contact-end", "fix": {"k": 1.0}, "bounds": {"c": [0.0, 10.0]},
             "filter2": "cfc180"}
    assert build_request(entry, by="key") == cli
    reading, options = cli
    assert reading.speed_mps == (48 / 3.6, 64 / 3.6)        # SI inside
    assert reading.speed_kmh == pytest.approx((48.0, 64.0))
    assert options.fixed == {"k": 1.0} and options.bounds == {"c": (0.0, 10.0)}


@pytest.mark.parametrize(("value", "n", "expected"), [
    (1500.0, 3, [1500.0] * 3),
    ([1500.0], 2, [1500.0, 1500.0]),
    ((1.0, 2.0), 2, [1.0, 2.0]),
    (None, 2, [None, None]),
])
def test_one_value_for_all_or_one_per_test(value, n, expected):
    assert per_test_values(value, n, "mass_kg") == expected


def test_a_list_of_the_wrong_length_names_the_field_as_spelt():
    with pytest.raises(InputError, match=r"^mass_kg 1,2: 2 values for 3 tests"):
        per_test_values([1, 2], 3, "mass_kg")
    with spelled_as({"mass_kg": "--mass-kg"}), \
            pytest.raises(InputError, match=r"^--mass-kg 1,2: 2 values for 3 tests"):
        per_test_values([1, 2], 3, "mass_kg")


def test_two_channels_for_one_test_are_refused_naming_their_average():
    for given in ("93,94", ["93", "94"]):
        with pytest.raises(InputError, match=r"to fit their average give channel 93\+94"):
            TestReading(channel=given).per_test(1)
    (one,) = TestReading(channel="93+94").per_test(1)
    assert one.channel == "93+94"
    a, b = TestReading(channel="93,12").per_test(2)      # a comma list names one per test
    assert (a.channel, b.channel) == ("93", "12")


def test_the_api_refuses_two_channels_for_one_test_as_the_command_does(tmp_path, capsys):
    with pytest.raises(InputError, match=r"93\+94"):
        crashlpm.calibrate("embedded:demo", channel="93,94")
    from crashlpm.cli.main import main

    out = tmp_path / "f.json"
    assert main(["fit", "embedded:demo", "--channel", "1,2", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--channel 1,2: one test and 2 channels; to fit their average give --channel 1+2" \
        in err and not out.exists()


@pytest.mark.parametrize(("data", "usable"), [
    ({"success": True, "status": 0, "metrics_model": {"max_crush_m": 0.7}}, True),
    ({"success": False, "status": 1, "metrics_model": {"max_crush_m": 0.7}}, True),
    ({"success": False, "status": 1, "metrics_model": {}}, False),
    ({"success": False, "status": -1, "metrics_model": {}}, False),
])
def test_one_rule_says_whether_a_fit_is_usable(data, usable):
    assert is_usable(data) is usable


def test_the_command_and_a_batch_decide_with_the_one_rule(tmp_path, capsys, monkeypatch):
    """With the rule patched to refuse, both the command (exit 1) and a batch fit (an
    error) refuse the same converged fit."""
    from crashlpm.batch.tasks import run_fit
    from crashlpm.calibrate import fit as fit_module
    from crashlpm.cli.main import main

    monkeypatch.setattr(fit_module, "is_usable", lambda fit: False)
    argv = ["fit", "embedded:demo", "--channel", "1", "--model", "kelvin-linear",
            "--settings", "max_generations=3", "--quiet", "--out", str(tmp_path / "f.json")]
    assert main(argv) == 1 and "the fit failed" in capsys.readouterr().err
    cfg = {"name": "x", "path": "embedded:demo", "channel": 1, "model": "kelvin-linear",
           "settings": {"max_generations": 3}}
    out = run_fit(cfg)
    assert not out["ok"] and "did not converge" in out["error"]
    monkeypatch.setattr(fit_module, "is_usable", lambda fit: True)
    assert run_fit(cfg)["ok"]


def test_one_default_model_for_the_api_the_command_and_a_manifest():
    from crashlpm.batch.manifest import model_of
    from crashlpm.calibrate.defaults import DEFAULT_MODEL

    assert inspect.signature(crashlpm.calibrate).parameters["model"].default == DEFAULT_MODEL
    assert _fit_parser().get_default("model") == DEFAULT_MODEL
    assert model_of({"path": "a.csv"}).name == DEFAULT_MODEL == "front-structure"


def test_a_manifest_with_kelvin_options_and_no_model_says_what_to_give():
    from crashlpm.batch.manifest import model_of

    with pytest.raises(InputError, match=r'breakpoints, unloading shape another model than '
                                         r'the default front-structure: give the model'):
        model_of({"path": "a.csv", "breakpoints": 3, "unloading": "plastic"})
    assert model_of({"path": "a.csv", "model": "kelvin-piecewise", "breakpoints": 3}) \
        .breakpoints == 3


def test_a_gap_in_the_window_is_refused_by_the_api(tmp_path):
    """The data check lives below the command line: crashlpm.calibrate refuses the
    samples without value inside its window (ISO-MME NOVALUE at 30-30.5 ms), and fits
    with a window that avoids them, the gap's warning in the fit's warnings."""
    with pytest.raises(InputError, match=r"samples without value at 0\.03\.\.0\.0305 s, "
                                         r"inside the fit window"):
        crashlpm.calibrate(str(NOVALUE), "kelvin-linear", channel=1,
                           settings={"max_generations": 3}, ensemble=False)
    fit = crashlpm.calibrate(str(NOVALUE), "kelvin-linear", channel=1, window=(0.0, 0.02),
                             settings={"max_generations": 3}, ensemble=False)
    assert any("gaps" in w for w in fit.warnings)


def test_a_gap_is_refused_by_a_batch_fit():
    from crashlpm.batch.tasks import prepare_test

    out = prepare_test({"name": "g", "path": str(NOVALUE), "channel": 1,
                        "model": "kelvin-linear"})
    assert not out["ok"] and "inside the fit window" in out["error"]


def test_the_second_channel_takes_its_own_j211_class_and_records_it():
    from crashlpm.calibrate.session import prepare_fit
    from crashlpm.models import get_model

    occupant = get_model("occupant")
    auto = prepare_fit("embedded:demo", occupant, TestReading(channel=1, channel2=2))
    assert (auto["provenance"]["filter"], auto["provenance"]["filter2"]) == ("cfc60", "cfc180")
    given = prepare_fit("embedded:demo", occupant,
                        TestReading(channel=1, channel2=2, filter="cfc60"))
    assert given["provenance"]["filter2"] == "cfc60"                 # --filter for both
    own = prepare_fit("embedded:demo", occupant,
                      TestReading(channel=1, channel2=2, filter="cfc60", filter2="cfc600"))
    assert own["provenance"]["filter2"] == "cfc600"
    peak = {p["provenance"]["filter2"]: abs(p["pulses"][1].a).max() for p in (auto, given)}
    assert peak["cfc180"] > peak["cfc60"]              # a chest peak is cut by CFC 60


def test_options_of_the_api_are_the_calibration_options():
    fields = {f for f, (cls, _a, _s) in request_spellings().items() if cls is CalibrationOptions}
    assert set(CalibrationOptions().search_keywords()) == fields


def test_the_request_converts_speeds_with_the_one_km_h_factor():
    from crashlpm.calibrate.request import KMH
    from crashlpm.units import KMH_PER_MPS, kmh_to_mps

    assert KMH == KMH_PER_MPS
    reading, _ = build_request({"speed_kmh": [48, 64], "speed2_kmh": 0}, by="key")
    assert reading.speed_mps == (kmh_to_mps(48), kmh_to_mps(64)) and reading.speed2_mps == 0.0
