"""Manifests: what they accept, and the message (with line) for what they do not."""

from __future__ import annotations

import numpy as np
import pytest
from batch_helpers import FAST, fits, write_manifest

from crashlpm.batch.manifest import parse_manifest, read_manifest
from crashlpm.batch.study import study_points
from crashlpm.errors import FormatError


def parse(text, tmp_path):
    return parse_manifest(text, path=tmp_path / "m.toml")


def test_defaults_apply_and_entries_override(tmp_path):
    m = parse(f"[defaults]\n{FAST}seed = 3\n" + fits(2) + '[[fit]]\nname = "x"\n', tmp_path)
    cfg = {t.name: t.config for t in m.tasks}
    assert cfg["fit-000"]["seed"] == 0 and cfg["fit-001"]["seed"] == 1
    assert cfg["x"]["seed"] == 3 and cfg["x"]["model"] == "kelvin-linear"
    assert [t.kind for t in m.tasks] == ["fit"] * 3


def test_relative_paths_are_taken_from_the_manifest_folder(tmp_path):
    (tmp_path / "tests").mkdir()
    csv = tmp_path / "tests" / "a.csv"
    csv.write_text("t,a\n0,0\n", encoding="ascii")
    m = parse('[[fit]]\nname = "a"\npath = "tests/a.csv"\n', tmp_path)
    assert m.tasks[0].config["path"] == str(csv.resolve())


def test_predictions_follow_their_fit_and_hash_separately(tmp_path):
    a = parse(f"[defaults]\n{FAST}" + fits(1, extra="predict_speeds_kmh = [40, 56]"), tmp_path)
    b = parse(f"[defaults]\n{FAST}" + fits(1, extra="predict_speeds_kmh = [40, 64]"), tmp_path)
    c = parse(f"[defaults]\n{FAST}" + fits(1, first_seed=5,
                                             extra="predict_speeds_kmh = [40, 56]"), tmp_path)
    assert [(t.kind, t.name, t.fit) for t in a.tasks] == [
        ("fit", "fit-000", None), ("predict", "fit-000/predict", "fit-000")]
    # other prediction speeds: the fit is the same work, the prediction is not
    assert a.tasks[0].config_hash == b.tasks[0].config_hash
    assert a.tasks[1].config_hash != b.tasks[1].config_hash
    # another seed: both change
    assert a.tasks[0].config_hash != c.tasks[0].config_hash
    assert a.tasks[1].config_hash != c.tasks[1].config_hash


@pytest.mark.parametrize("body, line, words", [
    ('[[fit]]\nname = "a"\nsed = 1\n', 3, ["unknown key 'sed'", "did you mean 'seed'"]),
    ('[[fit]]\nname = "a"\nseed = "one"\n', 3, ["seed", "expected an integer"]),
    ('[[fit]]\nname = "a"\nmass_kg = -1200\n', 3, ["mass_kg", "positive"]),
    ('[[fit]]\nname = "a"\nmass_kg = nan\n', 3, ["mass_kg", "finite"]),
    ('[[fit]]\nname = "a"\n[[fit]]\nname = "a"\n', 4, ["already used"]),
    ('[[fit]]\nname = "a b"\n', 2, ["name may hold"]),
    ('[[fit]]\nname = "a"\npath = "nowhere/x.csv"\n', 3, ["path", "does not exist"]),
    ('[[fit]]\nname = "a"\nmodel = "kelvin-quartic"\n', 3, ["kelvin-quartic"]),
    ('[[fit]]\nname = "a"\noptimizer = "hillclimb"\n', 3, ["unknown optimizer"]),
    ('[[fit]]\nname = "a"\nbounds = {k = [5, 1]}\n', 3, ["bounds", "LOWER < UPPER"]),
    ('[[fit]]\nname = "a"\nseed = \n', 3, ["not valid TOML"]),
    ('[[study]]\nname = "s"\nfit = "zzz"\nspeeds_kmh = [40]\n', 3, ["'zzz'", "not a [[fit]]"]),
])
def test_bad_entries_name_the_manifest_line_and_key(tmp_path, body, line, words):
    line += 1 + FAST.count("\n")  # the line in the body, after [defaults] and its keys
    with pytest.raises(FormatError) as err:
        parse(f"[defaults]\n{FAST}" + body, tmp_path)
    assert err.value.line == line
    msg = str(err.value)
    assert "m.toml" in msg and f"line {line}" in msg
    for w in words:
        assert w in msg


def test_manifest_level_errors(tmp_path):
    with pytest.raises(FormatError, match="nothing to do"):
        parse(f"[defaults]\n{FAST}", tmp_path)
    with pytest.raises(FormatError, match="unknown table"):
        parse("[fits]\nname = 'a'\n", tmp_path)
    with pytest.raises(FormatError, match="no such manifest"):
        read_manifest(tmp_path / "missing.toml")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe[[fit]]")
    with pytest.raises(FormatError, match="not UTF-8"):
        read_manifest(tmp_path / "bin.toml")


def test_study_chunks_cover_every_point_once(tmp_path):
    path = write_manifest(tmp_path, fits(1) + (
        '[[study]]\nname = "s"\nfit = "fit-000"\nspeeds_kmh = {min = 40, max = 72, n = 9}\n'
        'masses_kg = [1200, 1500, 1800]\nchunk = 10\n'))
    m = read_manifest(path)
    chunks = [t for t in m.tasks if t.kind == "study"]
    assert [t.name for t in chunks] == ["s#0000", "s#0001", "s#0002"]
    pts = [p for t in chunks for p in t.points]
    assert len(pts) == 27 == m.studies[0].n_points
    assert [t.index0 for t in chunks] == [0, 10, 20]
    assert pts[0] == (1200.0, 40.0) and pts[8] == (1200.0, 72.0) and pts[9] == (1500.0, 40.0)
    assert all(t.fit == "fit-000" for t in chunks)


def test_grid_random_and_latin_hypercube_samples():
    grid = study_points({"min": 40.0, "max": 72.0, "n": 5}, None)
    assert grid == [(None, v) for v in (40.0, 48.0, 56.0, 64.0, 72.0)]
    rnd = study_points({"min": 40.0, "max": 72.0}, {"min": 1000.0, "max": 2000.0},
                       sample="random", n=300, seed=7)
    a = np.array(rnd)
    assert a.shape == (300, 2)
    assert (a[:, 0] >= 1000).all() and (a[:, 0] <= 2000).all()
    assert (a[:, 1] >= 40).all() and (a[:, 1] <= 72).all()
    assert rnd == study_points({"min": 40.0, "max": 72.0}, {"min": 1000.0, "max": 2000.0},
                               sample="random", n=300, seed=7)
    lhs = np.array(study_points({"min": 40.0, "max": 72.0}, {"min": 1000.0, "max": 2000.0},
                                sample="lhs", n=20, seed=1))
    # a Latin hypercube has exactly one point in each of the n strata of each axis
    for col, (lo, hi) in ((0, (1000, 2000)), (1, (40, 72))):
        strata = np.floor((lhs[:, col] - lo) / (hi - lo) * 20).astype(int)
        assert sorted(strata) == list(range(20))
    with pytest.raises(ValueError, match="needs n"):
        study_points({"min": 40.0, "max": 72.0}, None, sample="lhs")
    with pytest.raises(ValueError, match="min = "):
        study_points({"values": [40.0, 50.0]}, None, sample="random", n=3)


def test_manifest_keys_are_the_fit_commands_options(capsys):
    """Every option ``crashlpm fit --help`` shows is a manifest key (with underscores),
    and the manifest has no fit key the command lacks, but the batch's own."""
    import re

    from crashlpm.batch.manifest import FIT_KEYS
    from crashlpm.cli.main import main

    assert main(["fit", "--help"]) == 0
    help_text = capsys.readouterr().out
    usage = help_text.split("\n\n", 1)[0]
    options = {m.replace("-", "_") for m in re.findall(r"--([a-z0-9][a-z0-9-]*)", usage)}
    assert {"channel", "optimizer", "free_line_ends"} <= options   # the usage was read
    options -= {"help", "out", "json", "quiet"}                  # what a fit file is not
    options = {"options" if o == "option" else o for o in options}
    assert re.search(r"^\s+PATH( \[PATH \.\.\.\])?\s*$", usage, re.MULTILINE)  # the test path(s)
    batch_only = {"name", "predict_speeds_kmh", "predict_masses_kg", "extrapolation"}
    assert set(FIT_KEYS) - batch_only == options | {"path"}


def test_the_example_manifest_reads(tmp_path):
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "batch-demo.toml"
    m = read_manifest(path)
    kinds = [t.kind for t in m.tasks]
    assert kinds == ["fit"] * 3 + ["predict"] * 3 + ["study"]
    assert m.studies[0].n_points == 77 and m.studies[0].plot.parent == path.parent


@pytest.mark.parametrize(("entry", "argv"), [
    ({"model": "front-structure", "path": "a.csv"}, ["a.csv"]),
    ({"model": "front-structure", "path": ["a.csv", "b.csv"]}, ["a.csv", "b.csv"]),
    ({"model": "front-structure", "path": ["a.csv", "b.csv"],
      "options": {"rate": "viscous"}}, ["a.csv", "b.csv", "--option", "rate=viscous"]),
    ({"model": "occupant", "path": "a.csv"}, ["a.csv"]),
    ({"model": "double-smd", "path": "a.csv", "unloading": "none"},
     ["a.csv", "--unloading", "none"]),
])
def test_an_entry_fits_the_model_the_fit_command_fits(entry, argv):
    """The same keys, the same model: the fit defaults of the model and of its number
    of tests (both rate terms from several tests for the front structure)."""
    import argparse

    from crashlpm.batch.manifest import model_of
    from crashlpm.cli import fit as fit_cli

    sub = argparse.ArgumentParser().add_subparsers()
    fit_cli.add_parser(sub)
    args = sub.choices["fit"].parse_args([*argv, "--model", entry["model"], "--out", "f.json"])
    assert model_of(entry) == fit_cli.model_from_args(args)
    if entry["model"] == "front-structure" and "options" not in entry:
        several = isinstance(entry["path"], list)
        assert model_of(entry).rate == ("cowper-symonds+viscous" if several
                                        else "cowper-symonds")
