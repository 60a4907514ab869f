"""Lumped-parameter crash models and their batched, compiled simulation engine.

Front door: :func:`get_model` (or :data:`MODELS`) gives a model value with
one declaration of its parameters (:class:`ParameterSpec`) and the run
methods ``simulate`` (one set), ``simulate_batch`` (a population
``(n_sets, n_params)`` to responses) and ``objective``/``evaluator`` (a
population to objective sums evaluated inside the compiled loop, for
calibration). Every family of the spec's section 4:

===================  ====================================================
``kelvin-linear``    ``m x'' = -k x - c x'``
``kelvin-cubic``     ``k x + kn x^3``, ``c x' + cn x'^3`` (Munyazikwiye et al. 2016)
``kelvin-piecewise`` piecewise-linear ``k(x)``, ``c(v)``, any breakpoints
                     (Munyazikwiye et al. 2018, Eq 5)
``front-structure``  tabulated crush force ``f0..fn``, Cowper-Symonds
                     rate factor, elasto-plastic unloading ``ku``
``occupant``         vehicle + occupant, restraint slack (seeds 002, 003)
``two-vehicle``      bullet + target, elements in series (seeds 001, 002)
``double-smd``       chassis + compartment, linear, state space and seed
                     004's identification
===================  ====================================================

Schemes: ``"euler-seed"`` (Munyazikwiye et al. 2018, Eqs. 3-4), ``"verlet"`` (default) and
``"rk4"``; see :mod:`crashlpm.models.base`.

>>> from crashlpm.models import get_model
>>> m = get_model("kelvin-linear")
>>> r = m.simulate({"k": 1.0e6, "c": 0.0}, mass_kg=1500.0, speed_mps=15.0)
>>> round(r.max_crush_m, 4)   # v0 sqrt(m/k)
0.5809
"""

from .base import (
    CONTACTS,
    DEFAULT_CRUSH_LIMIT,
    DEFAULT_DT,
    DEFAULT_DURATION,
    DEFAULT_SCHEME,
    SCHEMES,
    Model,
    time_grid,
)
from .doublesmd import DoubleSMDModel, StateSpace
from .elements import EXTRAPOLATIONS, Element, ElementCoefficients
from .front import FrontStructureModel
from .identify import ExponentialFit, Identification, fit_exponentials, identify_double_smd
from .kelvin import UNLOADING, KelvinModel
from .objective import ObjectiveEvaluator, Reference
from .occupant import OccupantModel
from .params import ParameterSpec, piecewise_names, piecewise_specs
from .reference import kelvin_piecewise_python
from .registry import (
    FIT_DEFAULTS,
    FIT_DEFAULTS_SEVERAL_TESTS,
    MODEL_OPTIONS,
    MODELS,
    fit_default_options,
    get_model,
    model_for_parameters,
    model_from_dict,
)
from .results import BatchResult, BodyResponse, ObjectiveTerms, SimulationResult
from .runspec import RunSpec
from .stability import SCHEME_FACTOR, StepLimit, stable_step
from .twovehicle import TwoVehicleModel

__all__ = [
    "FrontStructureModel",
    "MODELS",
    "MODEL_OPTIONS",
    "FIT_DEFAULTS",
    "FIT_DEFAULTS_SEVERAL_TESTS",
    "fit_default_options",
    "get_model",
    "model_from_dict",
    "model_for_parameters",
    "Model",
    "KelvinModel",
    "OccupantModel",
    "TwoVehicleModel",
    "DoubleSMDModel",
    "StateSpace",
    "ParameterSpec",
    "piecewise_names",
    "piecewise_specs",
    "Element",
    "ElementCoefficients",
    "Reference",
    "RunSpec",
    "ObjectiveEvaluator",
    "SimulationResult",
    "BatchResult",
    "BodyResponse",
    "ObjectiveTerms",
    "StepLimit",
    "stable_step",
    "SCHEME_FACTOR",
    "ExponentialFit",
    "Identification",
    "fit_exponentials",
    "identify_double_smd",
    "kelvin_piecewise_python",
    "time_grid",
    "SCHEMES",
    "DEFAULT_SCHEME",
    "CONTACTS",
    "EXTRAPOLATIONS",
    "UNLOADING",
    "DEFAULT_DT",
    "DEFAULT_DURATION",
    "DEFAULT_CRUSH_LIMIT",
]
