"""The calibration result and the fit file it writes (spec section 5 and the CLI contract)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from calib_helpers import MASS_KG, SPEED_MPS, T, model_of, nsse, pulses, sim_kwargs

from crashlpm.calibrate import CalibrationResult, calibrate
from crashlpm.io import dumps_json, write_json_atomic
from crashlpm.metrics import METRIC_KEYS
from crashlpm.models import model_from_dict

SPEC_KEYS = ("model", "parameters", "objective", "cost", "optimizer", "seed", "nfev",
             "elapsed_s", "metrics_test", "metrics_model", "mass_kg", "speed_kmh",
             "provenance")
TERMINATIONS = {"converged", "max_generations", "stagnation", "max_evaluations",
                "max_iterations"}
PROV = {"path": "synthetic", "channel": 1, "note": "kelvin-piecewise with 2 % noise"}


@pytest.fixture(scope="module")
def fitted() -> CalibrationResult:
    model = model_of("kelvin-piecewise")
    # a DE search alone: these tests count its generations and its history
    return calibrate(pulses("kelvin-piecewise", 0.02)[0], model, **sim_kwargs(model),
                     seed=3, optimizer="de", settings={"maxiter": 40, "popsize": 8},
                     provenance=PROV)


def test_fit_file_has_every_spec_key(fitted):
    d = fitted.to_dict()
    for key in SPEC_KEYS:
        assert key in d, key
    model = model_of("kelvin-piecewise")
    assert d["model"] == "kelvin-piecewise"
    assert list(d["parameters"]) == list(model.parameter_names)
    assert all(isinstance(v, float) and np.isfinite(v) for v in d["parameters"].values())
    assert d["units"]["k1"] == "N/m" and d["units"]["x1"] == "m" and d["units"]["v1"] == "m/s"
    assert d["objective"]["name"] == "nsse"
    assert d["optimizer"] == "de" and d["seed"] == 3
    assert d["mass_kg"] == MASS_KG and d["speed_kmh"] == pytest.approx(56.0, rel=1e-12)
    assert d["provenance"] == PROV
    assert d["model_options"] == model.options()
    for key in METRIC_KEYS:
        assert key in d["metrics_test"] and key in d["metrics_model"], key
    assert d["window_s"] == [0.0, pytest.approx(d["metrics_test"]["time_of_max_crush_s"])]
    assert "mass2_kg" not in d and "metrics_test2" not in d


def test_nfev_counts_every_parameter_set_the_search_evaluated(monkeypatch):
    """Counted independently: the sets the calibration passed to the model's objective
    (every cost of a DE search is one), whatever the optimizer does per generation."""
    from crashlpm.models.base import Model

    seen = {"sets": 0}
    real = Model.objective

    def counting(self, params, *a, **k):
        seen["sets"] += np.atleast_2d(params).shape[0]
        return real(self, params, *a, **k)

    monkeypatch.setattr(Model, "objective", counting)
    model = model_of("kelvin-piecewise")
    res = calibrate(pulses("kelvin-piecewise", 0.02)[0], model, **sim_kwargs(model),
                    seed=3, optimizer="de", settings={"maxiter": 4, "popsize": 8},
                    ensemble=False)
    assert res.nfev == seen["sets"] > 0
    assert res.history[-1][0] == res.nfev
    assert 0 < res.generations <= 4


def test_counts_times_and_termination(fitted):
    assert 0 < fitted.generations <= 40
    assert fitted.nfev > fitted.generations
    assert fitted.elapsed_s >= fitted.kernel_s > 0
    assert fitted.overhead_s == pytest.approx(fitted.elapsed_s - fitted.kernel_s, abs=1e-12)
    assert isinstance(fitted.termination, str) and fitted.termination in TERMINATIONS
    assert isinstance(fitted.message, str) and fitted.message
    # scipy's meaning: success only when the optimizer's own convergence test passed
    assert fitted.status == (0 if fitted.termination == "converged" else 1)
    assert fitted.success is (fitted.status == 0)
    assert fitted.nit == fitted.generations
    assert isinstance(fitted.x, np.ndarray) and fitted.fun == fitted.cost
    assert fitted.x.tolist() == list(fitted.parameters.values())
    assert list(fitted.parameters) == list(fitted.parameter_names)


def test_history_is_monotone_and_ends_at_the_cost(fitted):
    h = np.asarray(fitted.history, dtype=float)
    assert h.shape[1] == 2 and h.shape[0] == fitted.generations + 2
    assert np.all(np.diff(h[:, 0]) > 0)        # evaluations increase
    assert np.all(np.diff(h[:, 1]) <= 0)       # best cost never increases
    assert h[-1, 0] == fitted.nfev
    assert h[-1, 1] == fitted.cost
    thin = fitted.to_dict()["history"]
    assert len(thin) <= 200 and thin[0] == list(fitted.history[0])
    assert thin[-1] == [fitted.nfev, fitted.cost]
    assert np.all(np.diff([c for _, c in thin]) <= 0)


def test_cost_is_the_objective_of_the_parameters(fitted):
    model = model_of("kelvin-piecewise")
    kin = pulses("kelvin-piecewise", 0.02)
    assert fitted.cost == pytest.approx(nsse(model, fitted.parameters, kin, fitted.window_s),
                                        rel=1e-9)


def test_json_round_trip(fitted, tmp_path):
    d = fitted.to_dict()
    path = write_json_atomic(tmp_path / "fit.json", d)
    back = json.loads(path.read_text(encoding="utf-8"))
    assert [p.name for p in tmp_path.iterdir()] == ["fit.json"]
    assert back == json.loads(dumps_json(d))
    # floats survive exactly; the re-serialised file is the same text
    assert back["parameters"] == d["parameters"] and back["cost"] == d["cost"]
    assert back["history"] == d["history"] and back["nfev"] == d["nfev"]
    assert dumps_json(back) == dumps_json(d)
    # the file is enough to rebuild the model and repeat the fitted run
    model = model_from_dict(back)
    assert model == model_of("kelvin-piecewise")
    run = model.simulate(back["parameters"], time=T, mass_kg=back["mass_kg"],
                         speed_mps=back["speed_kmh"] / 3.6)
    assert run.x.max() == pytest.approx(back["metrics_model"]["max_crush_m"], abs=1e-3)


def test_result_is_frozen(fitted):
    with pytest.raises(dataclasses.FrozenInstanceError):
        fitted.cost = 0.0  # type: ignore[misc]
    assert SPEED_MPS * 3.6 == pytest.approx(fitted.speed_kmh)
