"""The Python front door: ``import crashlpm`` -> calibrate -> Fit -> predict/simulate/report/save."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import crashlpm
from crashlpm.errors import InputError


def test_the_front_door_runs_as_written(demo_fit, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fit = demo_fit
    assert isinstance(fit, crashlpm.Fit)
    assert fit.parameters and fit.cost > 0 and fit.metrics_test and fit.metrics_model
    assert fit.iso18571 is None or isinstance(fit.iso18571, dict)
    pred = fit.predict(speeds_kmh=[40, 48, 56, 64, 72])
    same = crashlpm.predict(fit, speeds_kmh=[40, 48, 56, 64, 72])
    assert pred.to_dict()["rows"] == same.to_dict()["rows"]
    assert pred.rows[0].metrics["max_crush_m"] < pred.rows[-1].metrics["max_crush_m"]
    run = fit.simulate(speed_kmh=64)
    assert run.t.size > 100 and run.extrapolation == "linear-floor"
    assert fit.report("camry.html").stat().st_size > 10_000
    fit.save("camry.json")
    fit2 = crashlpm.load_fit("camry.json")
    assert fit2.parameters == fit.parameters
    assert fit2.to_dict() == fit.to_dict() and fit2 == fit
    assert fit2.source == "camry.json"


def test_predict_to_dict_is_what_predict_json_prints(demo_fit, tmp_path, capsys):
    from crashlpm.cli.main import main

    path = demo_fit.save(tmp_path / "fit.json")
    assert main(["predict", str(path), "--speeds-kmh", "40,56,72", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    mine = json.loads(crashlpm.io.dumps_json(
        crashlpm.load_fit(path).predict(speeds_kmh=[40, 56, 72]).to_dict()))
    assert printed == mine


def test_import_crashlpm_loads_no_model_or_optimizer():
    code = ("import sys, crashlpm; crashlpm.calibrate; crashlpm.predict; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numba', 'scipy', 'pymoo', 'matplotlib')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
    assert callable(crashlpm.calibrate) and callable(crashlpm.predict)
    assert set(crashlpm.__all__) >= {"open_test", "get_model", "calibrate", "predict",
                                     "load_fit", "Fit"}


def test_the_front_doors_are_plain_functions_with_their_signatures():
    """``crashlpm.calibrate`` and ``crashlpm.predict`` are functions (no module whose
    class was swapped), with real signatures and docstrings, whatever was imported."""
    import inspect
    import types

    import crashlpm.calibrate.fit  # a submodule import leaves them as they are
    from crashlpm.calibrate import calibrate
    from crashlpm.calibrate.front import calibrate as via_front
    from crashlpm.predict import predict

    assert isinstance(crashlpm.calibrate, types.FunctionType)
    assert isinstance(crashlpm.predict, types.FunctionType)
    assert crashlpm.calibrate is calibrate is via_front and crashlpm.predict is predict
    from crashlpm.calibrate import session

    with pytest.warns(FutureWarning, match="removed in crashlpm 0.3"):
        assert session.calibrate is crashlpm.calibrate  # its former home
    sig = inspect.signature(crashlpm.calibrate)
    assert list(sig.parameters)[:2] == ["test", "model"]
    assert sig.parameters["model"].default == "front-structure"
    assert sig.parameters["optimizer"].default == "de+lsq"
    assert sig.parameters["filter"].default == "auto"
    assert all(p.kind is p.KEYWORD_ONLY for p in list(sig.parameters.values())[2:])
    assert not any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
    assert {"channel", "mass_kg", "speed_kmh", "window", "bounds", "ensemble"} <= set(
        sig.parameters)
    assert "Parameters\n    ----------" in crashlpm.calibrate.__doc__
    assert "speeds_kmh" in inspect.signature(crashlpm.predict).parameters
    assert "Returns\n    -------" in crashlpm.predict.__doc__


def test_the_api_keywords_are_the_request_fields():
    """Every field of the request is a keyword of crashlpm.calibrate (speeds in km/h
    and m/s both), and every keyword but the model's and the progress is a field."""
    import inspect

    from crashlpm.calibrate.request import request_spellings

    params = set(inspect.signature(crashlpm.calibrate).parameters)
    apis = {api for _cls, api, _s in request_spellings().values()}
    assert apis <= params
    assert params - apis == {"test", "model", "model_options", "speed_mps", "speed2_mps",
                             "progress", "provenance"}


@pytest.mark.parametrize(("name", "get"), [
    ("fit_test", lambda: __import__("crashlpm.calibrate", fromlist=["x"]).fit_test),
    ("CalibrationResult",
     lambda: __import__("crashlpm.calibrate", fromlist=["x"]).CalibrationResult),
    ("FitInput", lambda: __import__("crashlpm.predict", fromlist=["x"]).FitInput),
])
def test_former_names_warn_naming_the_release_that_removes_them(name, get):
    with pytest.warns(FutureWarning, match=rf"{name} is removed in crashlpm 0\.3"):
        assert get() is not None


def test_former_modules_warn_and_crashlpm_uses_none_of_them():
    import importlib
    import subprocess
    import sys
    from pathlib import Path

    for mod in ("crashlpm.predict.rules", "crashlpm.predict.fitfile"):
        sys.modules.pop(mod, None)
        with pytest.warns(FutureWarning, match="removed in crashlpm 0.3"):
            importlib.import_module(mod)
    src = Path(crashlpm.__file__).parent
    former = {"from ..predict.rules", "from ..predict.fitfile", "import fit_test",
              "fit_test(", "CalibrationResult", "FitInput"}
    defining = {"calibrate/__init__.py", "calibrate/session.py", "calibrate/result.py",
                "predict/__init__.py", "predict/fitfile.py", "predict/rules.py"}
    users = []
    for p in src.rglob("*.py"):
        rel = p.relative_to(src).as_posix()
        text = p.read_text(encoding="utf-8")
        found = {o for o in former if o in text}
        if p.parent.name == "predict":
            found |= {o for o in ("from .rules import", "from .fitfile import") if o in text}
        if found and rel not in defining:
            users.append((rel, sorted(found)))
    assert users == []
    # a fresh interpreter runs a prediction with warnings as errors
    code = ("import warnings; warnings.simplefilter('error', FutureWarning); import crashlpm; "
            "crashlpm.predict({'model': 'kelvin-linear', 'parameters': {'k': 1e6, 'c': 0.0}, "
            "'mass_kg': 1500.0, 'speed_kmh': 56.0}, speeds_kmh=[40], band=False)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def test_several_tests_give_one_fit_with_an_entry_per_test():
    fit = crashlpm.calibrate(["embedded:demo", "embedded:demo64"], "kelvin-linear", channel=1,
                             settings={"max_generations": 20}, ensemble=False)
    tests = fit.data["tests"]
    assert [round(t["speed_kmh"]) for t in tests] == [56, 64]
    assert fit.speed_kmh == pytest.approx(56.0) and fit.calibrated_range["speed_kmh"][1] > 64
    with pytest.raises(InputError, match="2 values for 3 tests"):
        crashlpm.calibrate(["embedded:demo"] * 3, "kelvin-linear", channel=[1, 1])


def test_calibrate_takes_a_crash_test_and_a_list_of_one(tmp_path):
    test = crashlpm.open_test("embedded:demo")
    a = crashlpm.calibrate(test, "kelvin-linear", channel=1, settings={"max_generations": 8})
    b = crashlpm.calibrate([test], "kelvin-linear", channel=1, settings={"max_generations": 8})
    c = crashlpm.calibrate("embedded:demo", "kelvin-linear", channel=1, settings={"max_generations": 8},
                           speed_mps=56.0 / 3.6)
    assert a.parameters == b.parameters == c.parameters
    assert a.provenance["path"] == "embedded:demo"


def test_speeds_in_either_unit_give_the_same_runs(demo_fit):
    kmh = demo_fit.predict(speeds_kmh=[36.0, 72.0]).to_dict()["rows"]
    mps = demo_fit.predict(speeds_mps=[10.0, 20.0]).to_dict()["rows"]
    assert [r["max_crush_m"] for r in kmh] == pytest.approx([r["max_crush_m"] for r in mps],
                                                            rel=1e-12)
    a = demo_fit.simulate(speed_kmh=72.0)
    b = demo_fit.simulate(speed_mps=20.0)
    assert np.array_equal(a.x, b.x)
    with pytest.raises(InputError, match="speed_kmh or speed_mps, not both"):
        demo_fit.simulate(speed_kmh=72.0, speed_mps=20.0)
