"""What a contributor relies on: a new model family needs only its own files and
one registration, and a section that the docs or the code cite by name exists.

The family below is a linear spring and damper (``m x'' = -k x - c x'``)
under a name of its own, built on the Kelvin model's kernel the way
``kelvin-linear`` is. It is declared with :class:`crashlpm.families.Family`
and registered in the registry's tables; nothing else in crashlpm names it.
Everything a user does with a family then works with it: the registry
builds it, the fit searches its declared parameters, calibrates it to a
pulse, saves and reloads the fit file, predicts other speeds (checked
against the closed form of the damped oscillator), and the command line
fits and predicts it.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import crashlpm
from crashlpm import families
from crashlpm.calibrate import Fit
from crashlpm.calibrate.space import ParameterSpace, default_bounds
from crashlpm.cli.main import main
from crashlpm.metricspec import MK
from crashlpm.models import get_model, registry
from crashlpm.models.kelvin import KelvinModel
from crashlpm.predict.allowance import FORM_COEFFICIENT, form_coefficient
from crashlpm.units import G, kmh_to_mps

NAME = "toy-spring"
MASS_KG = 1500.0
SPEED_KMH = 56.0
TRUE = {"k": 4.0e5, "c": 1.0e4}


@dataclass(frozen=True)
class ToySpring(KelvinModel):
    """A linear spring and damper into a rigid barrier, under its own name."""

    kind: str = "linear"

    @property
    def name(self) -> str:  # type: ignore[override]
        return NAME

    def options(self) -> dict[str, Any]:
        return {"contact": self.contact}


def make(**options: Any) -> ToySpring:
    return ToySpring(**options)


def read_names(names) -> dict[str, Any]:
    return {}


FAMILY = families.Family(NAME, f"{__name__}:make", ("contact",), f"{__name__}:read_names",
                         "toy-spring (a linear spring and damper)")


def _tables() -> dict[str, dict]:
    """The registry's tables a family is registered in."""
    return {"FAMILIES": families.FAMILIES, "MODELS": registry.MODELS,
            "MODEL_OPTIONS": registry.MODEL_OPTIONS}


@pytest.fixture(scope="module")
def registered():
    """The one registration: the family's declaration in the registry, and out again.

    ``crashlpm.families`` offers no registration call: a family is an entry of
    ``FAMILIES``, from which the registry builds ``MODELS`` and ``MODEL_OPTIONS``
    when it is imported, so a family declared after that goes into all three."""
    before = {k: dict(v) for k, v in _tables().items()}
    assert NAME not in families.FAMILIES
    families.FAMILIES[NAME] = FAMILY
    registry.MODELS[NAME] = FAMILY.load("make")
    registry.MODEL_OPTIONS[NAME] = FAMILY.options
    try:
        yield FAMILY
    finally:
        for key, table in _tables().items():
            table.pop(NAME, None)
            assert table == before[key], key


def _cm_closed_form(k: float, c: float, m: float, v0: float) -> float:
    """Maximum crush of the damped oscillator from x = 0, x' = v0 (underdamped)."""
    wn = math.sqrt(k / m)
    z = c / (2.0 * m * wn)
    wd = wn * math.sqrt(1.0 - z * z)
    tm = math.atan(wd / (z * wn)) / wd
    return v0 / wd * math.exp(-z * wn * tm) * math.sin(wd * tm)


@pytest.fixture(scope="module")
def pulse_csv(registered, tmp_path_factory):
    """The family's own pulse at 56 km/h as a test file, in g."""
    hand = Fit.from_dict({"model": NAME, "parameters": TRUE, "mass_kg": MASS_KG,
                          "speed_kmh": SPEED_KMH})
    run = hand.simulate()
    path = tmp_path_factory.mktemp("toy") / "toy.csv"
    np.savetxt(path, np.column_stack([run.t, run.bodies[0].a / G]), delimiter=",",
               header="time_s,vehicle_x_g", comments="")
    return path, run


def test_the_registry_builds_the_new_family_and_lists_it(registered):
    model = get_model(NAME)
    assert isinstance(model, ToySpring) and model.name == NAME
    assert model.parameter_names == ("k", "c")
    assert NAME in families.family_names()
    assert "toy-spring (a linear spring and damper)" in families.model_help()
    with pytest.raises(crashlpm.errors.InputError, match="no option 'breakpoints'"):
        get_model(NAME, breakpoints=2)


def test_the_fit_searches_the_parameters_the_family_declares(registered):
    model = get_model(NAME)
    v0 = kmh_to_mps(SPEED_KMH)
    cm = _cm_closed_form(TRUE["k"], TRUE["c"], MASS_KG, v0)
    bounds = default_bounds(model.specs, mass_kg=MASS_KG, speed_mps=v0, crush_m=cm)
    assert set(bounds) == {"k", "c"}
    for name, value in TRUE.items():
        lo, hi = bounds[name]
        assert 0 < lo < value < hi
    space = ParameterSpace(model.specs, bounds=bounds)
    sets = space.decode(np.random.default_rng(0).random((16, space.dim)))
    assert space.dim == 2 and np.all(sets > 0)


def test_a_simulated_run_is_the_damped_oscillator(pulse_csv):
    _, run = pulse_csv
    v0 = kmh_to_mps(SPEED_KMH)
    assert run.max_crush_m == pytest.approx(_cm_closed_form(TRUE["k"], TRUE["c"], MASS_KG, v0),
                                            rel=1e-4)


def test_calibration_save_load_and_prediction_work_with_the_new_family(pulse_csv, tmp_path):
    path, _ = pulse_csv
    fit = crashlpm.calibrate(str(path), NAME, channel="vehicle_x_g", unit="g",
                             mass_kg=MASS_KG, speed_kmh=SPEED_KMH, filter="none", seed=0)
    assert fit.success and fit.model == NAME
    for name, value in TRUE.items():
        assert fit.parameters[name] == pytest.approx(value, rel=2e-3)
    saved = fit.save(tmp_path / "toy.json")
    back = crashlpm.load_fit(saved)
    assert back.to_dict() == fit.to_dict()
    pred = back.predict(speeds_kmh=[40.0, 56.0, 72.0])
    k, c = back.parameters["k"], back.parameters["c"]
    widths = []
    for row, v_kmh in zip(pred.rows, (40.0, 56.0, 72.0)):
        cm = _cm_closed_form(k, c, MASS_KG, kmh_to_mps(v_kmh))
        assert row.metrics[MK.max_crush_m] == pytest.approx(cm, rel=1e-3)
        lo, hi = row.band[MK.max_crush_m]
        assert lo <= row.metrics[MK.max_crush_m] <= hi
        widths.append(hi - lo)
    # a family not validated on the reference vehicles takes the widest form allowance,
    # and its band grows with the distance from the calibration speed
    assert form_coefficient(NAME) == FORM_COEFFICIENT
    assert widths[1] < widths[0] and widths[1] < widths[2]
    assert pred.rows[2].envelope == "outside" and pred.rows[0].envelope == "inside"


def test_the_command_line_fits_and_predicts_the_new_family(pulse_csv, tmp_path, capsys):
    path, _ = pulse_csv
    out = tmp_path / "toy-cli.json"
    assert main(["fit", str(path), "--model", NAME, "--channel", "vehicle_x_g", "--unit", "g",
                 "--mass-kg", str(MASS_KG), "--speed-kmh", str(SPEED_KMH), "--filter", "none",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["predict", str(out), "--speeds-kmh", "40,72", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    fit = json.loads(out.read_text())
    assert printed["model"] == fit["model"] == NAME
    for name, value in TRUE.items():
        assert fit["parameters"][name] == pytest.approx(value, rel=2e-3)
    rows = printed["rows"]
    k, c = fit["parameters"]["k"], fit["parameters"]["c"]
    for row, v_kmh in zip(rows, (40.0, 72.0)):
        assert row[MK.max_crush_m] == pytest.approx(
            _cm_closed_form(k, c, MASS_KG, kmh_to_mps(v_kmh)), rel=1e-3)


REPO = Path(__file__).resolve().parents[1]

#: ``docs/page.md, "Section"`` (or ``docs/page.md`, "Section"``, ``docs/page.md),
#: "Section"``) wherever it stands, a comment's line breaks and ``#:`` folded away
_CITATION = re.compile(r'(docs/[\w./-]+\.md)`?\)?,?\s"([A-Z][^"()]*)"')


def _citing_files() -> list[Path]:
    return sorted([*REPO.glob("docs/*.md"), *REPO.glob("docs/studies/*.md"),
                   REPO / "README.md", REPO / "CONTRIBUTING.md",
                   *REPO.glob("src/crashlpm/**/*.py")])


def _titles(page: Path) -> list[str]:
    """The page's headings and the run-in titles of its paragraphs (``*Name.*``)."""
    lines = page.read_text(encoding="utf-8").splitlines()
    return ([re.sub(r"^#+\s*", "", line) for line in lines if line.startswith("#")]
            + [line.lstrip("*") for line in lines if line.startswith("*")])


def test_every_section_cited_by_name_exists():
    cited, missing = 0, []
    for path in _citing_files():
        text = re.sub(r"\s*\n\s*(#:?\s*)?", " ", path.read_text(encoding="utf-8"))
        for doc, section in _CITATION.findall(text):
            page = REPO / doc
            cited += 1
            if not page.is_file():
                missing.append(f"{path.relative_to(REPO)}: {doc} (no such page)")
            elif not any(t.startswith(section) for t in _titles(page)):
                missing.append(f"{path.relative_to(REPO)}: {doc}, \"{section}\"")
    assert cited >= 20        # the pattern still finds the citations
    assert missing == []
