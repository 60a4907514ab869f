"""Every optimizer on one small problem: it reaches the optimum and is reproducible.

The problem: ``kelvin-linear`` (k, c) calibrated with the default objective
(nsse) to a pulse the model made with k = 4e5 N/m, c = 1e4 N s/m, plus 2 %
noise. Its threshold: the generating parameters are a feasible point, so
an optimizer that works must end at a cost no higher than theirs,
``cost(k_true, c_true)``. The least-squares optimum lies 0.75 % below it
(measured 5.0213e-4 against 5.0591e-4), so the check fails an optimizer
that stops short in the valley; the reduced budgets (a few hundred to 2400
evaluations) reach the optimum within 0.1 % (GA, the worst: 5.0257e-4).
"""

from __future__ import annotations

import functools
import math

import pytest
from calib_helpers import CASES, model_of, nsse, pulses, sim_kwargs

from crashlpm.calibrate import OPTIMIZERS, calibrate
from crashlpm.calibrate.optimizers import DEFAULTS, optimizer_settings
from crashlpm.calibrate.settings import STAGE_DEFAULTS
from crashlpm.errors import InputError

# these tests are about the search and the fit; the ensemble (tested in
# test_multi_ensemble.py) would only triple their cost
calibrate = functools.partial(calibrate, ensemble=False)

SETTINGS = {
    "ga": {"pop_size": 40, "max_generations": 60},
    "de": {"max_generations": 30},
    "cmaes": {"pop_size": 12, "max_generations": 40},
    "pso": {"pop_size": 30, "max_generations": 40},
    "lsq": {"starts": 2, "screen": 32, "max_iterations": 30},
    "slsqp": {"starts": 2, "screen": 32, "max_iterations": 30},
    "ip": {"starts": 1, "screen": 32, "max_iterations": 40},
    "de+lsq": {"max_generations": 10},
    "cmaes+lsq": {"pop_size": 12, "max_generations": 10},
}
TRUE = CASES["kelvin-linear"][2]


def _fit(name, seed):
    model = model_of("kelvin-linear")
    return calibrate(pulses("kelvin-linear", 0.02)[0], model, **sim_kwargs(model),
                     optimizer=name, settings=SETTINGS[name], seed=seed)


def test_every_optimizer_is_covered():
    assert set(OPTIMIZERS) | {"de+lsq", "cmaes+lsq"} == set(SETTINGS)


@pytest.mark.filterwarnings("ignore:delta_grad == 0.0:UserWarning")
@pytest.mark.parametrize("name", list(SETTINGS))
def test_optimizer_reaches_the_optimum_and_is_reproducible(name):
    model = model_of("kelvin-linear")
    kin = pulses("kelvin-linear", 0.02)
    first, again, other = _fit(name, 0), _fit(name, 0), _fit(name, 1)
    c_true = nsse(model, TRUE, kin, first.window_s)
    for res in (first, other):
        assert math.isfinite(res.cost) and res.status in (0, 1)  # converged or at its limit
        assert res.cost <= c_true
        # the reported cost is the objective of the reported parameters
        assert res.cost == pytest.approx(nsse(model, res.parameters, kin, res.window_s),
                                         rel=1e-9)
        # identifiable: both parameters within 2 % (measured 0.3-0.5 %)
        assert res.parameters["k"] == pytest.approx(TRUE["k"], rel=0.02)
        assert res.parameters["c"] == pytest.approx(TRUE["c"], rel=0.02)
        assert res.optimizer == name and res.nfev > 0
    # the same seed: bitwise the same run
    assert again.parameters == first.parameters
    assert again.cost == first.cost and again.nfev == first.nfev
    assert again.history == first.history and again.generations == first.generations
    # another seed: another run (the seed reaches the library)
    assert other.parameters != first.parameters
    assert other.seed == 1


def test_polish_stages_are_recorded_and_never_worsen():
    res = _fit("de+lsq", 0)
    assert [s["method"] for s in res.stages] == ["de", "lsq"]
    assert res.cost == min(s["cost"] for s in res.stages)
    assert sum(s["nfev"] for s in res.stages) == res.nfev
    assert res.settings[0]["max_generations"] == 10
    # a polish's own defaults: two starts to tol 1e-6 (STAGE_DEFAULTS), the rest lsq's
    polish = {**DEFAULTS["lsq"], **STAGE_DEFAULTS["polish"]["lsq"]}
    assert {k: res.settings[1][k] for k in DEFAULTS["lsq"]} == polish
    assert res.stages[1]["starts"] in (1, 2)  # a second start only where one lies apart


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.parametrize("name, settings, needle", [
    ("de", {"popsize": 0}, "popsize must be an integer >= 1"),
    ("de", {"pop_size": 4}, "pop_size must be an integer >= 5"),
    ("ga", {"pop_size": 1}, "pop_size must be an integer >= 2"),
    ("cmaes", {"sigma0": 0.0}, "sigma0"),
    ("de", {"mutation": 2.0}, "mutation"),
    ("lsq", {"starts": 5, "screen": 4}, "must not exceed"),
    ("lsq", {"max_iterations": 2.5}, "integer"),
    ("pso", {"max_generations": True}, "integer"),
    ("de", {"n_gen": 10}, "unknown setting 'n_gen'"),
    ("cmaes", {"seed": 3}, "the seed is not a setting: give it with --seed"),
    ("de", {"maxiter": 10, "max_generations": 20}, "both set 'max_generations' to different"),
])
def test_bad_settings_are_refused_before_any_run(name, settings, needle):
    with pytest.raises(InputError, match=needle):
        optimizer_settings(name, settings)


def test_default_settings_are_valid():
    for name in DEFAULTS:
        assert optimizer_settings(name) == DEFAULTS[name]
    assert DEFAULTS["ga"]["pop_size"] == 200  # Munyazikwiye et al. 2018's population
