"""Helpers of the CLI hostile-input suite: running ``main`` in-process, the
one-line error contract, output folders, and hostile fit/parameter JSON.
"""

from __future__ import annotations

import copy
import functools
import json
from dataclasses import dataclass
from pathlib import Path

from hypothesis import strategies as st

import crashlpm.cli.main as cli_main
from crashlpm.cli.main import build_parser, main

#: valid fit files written by hand (spec: model, parameters, mass_kg, speed_kmh)
FITS = {
    "kelvin-linear": {"model": "kelvin-linear", "parameters": {"k": 1.0e6, "c": 2.0e4},
                      "mass_kg": 1500.0, "speed_kmh": 56.0},
    "double-smd": {"model": "double-smd",
                   "parameters": {"k1": 8.0e5, "c1": 1.5e4, "k2": 2.0e5, "c2": 4.0e3},
                   "mass_kg": 1200.0, "mass2_kg": 300.0, "speed_kmh": 56.0},
}
JSON_CLASSES = ("not_json", "wrong_types", "nan_inf", "negative", "missing_keys",
                "unknown_model", "huge")
#: keys of a fit file that the readers of fit files check (predict/fitfile.load_fit)
CHECKED_KEYS = ("model", "parameters", "mass_kg", "speed_kmh", "mass2_kg", "speed2_kmh",
                "model_options", "scheme", "extrapolation", "dt_s", "calibrated_range",
                "metrics_model")
NUMBERS = ("mass_kg", "speed_kmh", "mass2_kg", "speed2_kmh", "dt_s")
PREVIOUS = b"previous output, must survive\n"


@functools.cache
def _parser(command=None):
    """crashlpm's parser (of one command, as ``main`` builds it), built once for the
    thousands of examples (building it takes longer than most of them); each parse
    gets its own copy of the mutable defaults, so that no command sees what an
    earlier one did to them."""
    parser = build_parser(command)
    parse = parser.parse_args

    def parse_args(args=None, namespace=None):
        ns = parse(args, namespace)
        for key, value in vars(ns).items():
            if isinstance(value, (dict, list, set)):
                setattr(ns, key, copy.deepcopy(value))
        return ns

    parser.parse_args = parse_args
    return parser


def run(capsys, argv: list[str]) -> tuple[int, str, str]:
    """``crashlpm ARGV`` in-process (its parser built once): exit code, stdout, stderr."""
    capsys.readouterr()
    build = cli_main.build_parser
    cli_main.build_parser = _parser
    try:
        code = main([str(a) for a in argv])
    finally:
        cli_main.build_parser = build
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(err: str, command: str) -> None:
    """Exit 2's stderr: exactly one non-empty line, the command's prefix, no traceback."""
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    assert err.startswith((f"crashlpm {command}: error: ", "crashlpm: error: ")), repr(err)
    assert len(err.split("error: ", 1)[1].strip()) > 3 and "Traceback" not in err, repr(err)


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (temporary files included) and its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@dataclass
class JsonCase:
    klass: str
    data: bytes
    what: str


def _values():
    return st.recursive(
        st.none() | st.booleans() | st.integers(-10 ** 6, 10 ** 6)
        | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=8),
        lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=5), c, max_size=3),
        max_leaves=4)


def _kind(v) -> str:
    if isinstance(v, bool) or v is None:
        return repr(v)
    if isinstance(v, (int, float)):
        return "number"
    return type(v).__name__


def _numeric_keys(fit: dict) -> list[str]:
    return [k for k in NUMBERS if k in fit] + [f"parameters.{p}" for p in fit["parameters"]]


def _set(obj: dict, key: str, value) -> None:
    if key.startswith("parameters."):
        obj["parameters"][key.split(".", 1)[1]] = value
    else:
        obj[key] = value


def _get(obj: dict, key: str):
    if key.startswith("parameters."):
        return obj["parameters"].get(key.split(".", 1)[1])
    return obj.get(key)


@st.composite
def json_case(draw, klass: str, fit: dict) -> JsonCase:
    """A hostile fit file: ``klass`` of JSON_CLASSES applied to the valid ``fit``."""
    obj = copy.deepcopy(fit)
    valid = json.dumps(obj, indent=1)
    if klass == "not_json":
        data = draw(st.one_of(
            st.binary(max_size=200),
            st.text(max_size=120).map(str.encode),
            st.integers(0, len(valid) - 1).map(lambda k: valid[:k].encode()),
            st.sampled_from(["{'model': 'kelvin-linear'}", valid + " trailing", valid + "}",
                             "// comment\n" + valid, "", "\ufeff" + valid, "nul\x00l",
                             valid.replace('"', "'")]).map(str.encode)))
        return JsonCase(klass, data, f"{len(data)} bytes that are not a JSON fit")
    if klass == "wrong_types":
        key = draw(st.sampled_from(list(CHECKED_KEYS) + [f"parameters.{p}"
                                                         for p in obj["parameters"]]))
        old = _get(obj, key)
        value = draw(_values().filter(lambda v: _kind(v) != _kind(old) and v is not None))
        _set(obj, key, value)
        return JsonCase(klass, json.dumps(obj).encode(), f"{key} = {value!r}")
    if klass == "nan_inf":
        key = draw(st.sampled_from(_numeric_keys(obj)))
        token = draw(st.sampled_from(["NaN", "Infinity", "-Infinity", "1e999", "-1e999"]))
        _set(obj, key, "@@")
        return JsonCase(klass, json.dumps(obj).replace('"@@"', token).encode(),
                        f"{key} = {token}")
    if klass == "negative":
        key = draw(st.sampled_from(_numeric_keys(obj)))
        old = _get(obj, key) or 1.0
        value = draw(st.sampled_from([-abs(old), 0, -0.0, -1e-300, -1e308]))
        _set(obj, key, value)
        return JsonCase(klass, json.dumps(obj).encode(), f"{key} = {value!r}")
    if klass == "missing_keys":
        keys = list(obj) + [f"parameters.{p}" for p in obj["parameters"]]
        gone = draw(st.lists(st.sampled_from(keys), min_size=1, max_size=3, unique=True))
        for key in gone:
            if key.startswith("parameters."):
                if isinstance(obj.get("parameters"), dict):
                    obj["parameters"].pop(key.split(".", 1)[1], None)
            else:
                obj.pop(key, None)
        return JsonCase(klass, json.dumps(obj).encode(), f"without {gone}")
    if klass == "unknown_model":
        name = draw(st.one_of(st.text(max_size=20), st.sampled_from(
            ["Kelvin-Linear", "kelvin_linear", "kelvin-linear ", "", "kelvin", "double-smd2",
             "KELVIN-LINEAR", "kelvin-linear\x00", "occupant-piecewise"])))
        obj["model"] = name
        return JsonCase(klass, json.dumps(obj).encode(), f"model {name!r}")
    # huge: finite numbers at the ends of the float range (integers beyond it: see the xfail)
    key = draw(st.sampled_from(_numeric_keys(obj)))
    value = draw(st.sampled_from([1e308, 1.7976931348623157e308, -1e308, 1e300, 1e200,
                                  5e-324, 1e-300]))
    _set(obj, key, value)
    return JsonCase(klass, json.dumps(obj).encode(), f"{key} = {value!r}")


# -- bad options: (argv, what stderr must say) --------------------------------------------

DEMO = "embedded:demo"
FIT = "@fit"  # replaced by a valid fit file
OUT = "@out"  # replaced by an output path (pre-existing or not)

OPTIONS = [
    # (argv, what stderr must say)
    (["inspect", DEMO, "--bogus"], "unrecognized arguments"),
    (["inspect"], "required"),
    (["inspect", DEMO, "--unit", "furlong"], "invalid choice"),
    (["inspect", DEMO, "--mass-kg", "-1"], "positive"),
    (["inspect", DEMO, "--mass-kg", "nan"], "finite"),
    (["inspect", DEMO, "--mass-kg", "1e400"], "finite"),
    (["inspect", DEMO, "--speed-kmh", "abc"], "number"),
    (["inspect", "no/such/test.csv", "--unit", "g"], "no such file"),
    (["metrics", DEMO, "--channel", "999"], "no channel 999"),
    (["metrics", DEMO, "--channel", "no such channel"], "no channel"),
    (["metrics", DEMO, "--channel", "1", "--filter", "bogus"], "unknown filter"),
    (["metrics", DEMO, "--channel", "1", "--filter", "fir:0:0"], "FIR order"),
    (["metrics", DEMO, "--channel", "1", "--filter", "fir:31:1e308"], "cut-off"),
    (["metrics", DEMO, "--channel", "1", "--contact", "bogus"], "contact"),
    (["metrics", DEMO, "--channel", "1", "--contact", "1e308"], "outside the signal"),
    (["metrics", DEMO, "--channel", "1", "--sign", "2"], "auto, 1 or -1"),
    (["metrics", DEMO, "--channel", "1", "--unknown-option"], "unrecognized arguments"),
    (["fit", DEMO, "--channel", "1", "--model", "nosuch", "--out", OUT], "unknown model"),
    (["fit", DEMO, "--channel", "999", "--out", OUT], "no channel 999"),
    (["fit", DEMO, "--channel", "1", "--optimizer", "bogus", "--out", OUT], "unknown optimizer"),
    (["fit", DEMO, "--channel", "1", "--objective", "bogus", "--out", OUT], "unknown objective"),
    (["fit", DEMO, "--channel", "1", "--window", "bogus", "--out", OUT], "unknown window"),
    (["fit", DEMO, "--channel", "1", "--window", "5:1", "--out", OUT], "window"),
    (["fit", DEMO, "--channel", "1", "--settings", "pop_size=abc", "--out", OUT], "number"),
    (["fit", DEMO, "--channel", "1", "--optimizer", "de", "--settings", "bogus=1", "--out", OUT],
     "unknown setting"),
    (["fit", DEMO, "--channel", "1", "--model", "kelvin-linear", "--bounds", "k=5:1",
      "--out", OUT], "contradict"),
    (["fit", DEMO, "--channel", "1", "--model", "kelvin-linear", "--fix", "zz=1", "--out", OUT],
     "unknown parameter"),
    (["fit", DEMO, "--channel", "1", "--weights", "sae=nan", "--out", OUT], "finite"),
    (["fit", DEMO, "--channel", "1", "--scheme", "bogus", "--out", OUT], "invalid choice"),
    (["fit", DEMO, "--channel", "1", "--option", "bogus", "--out", OUT], "KEY=VALUE"),
    (["fit", DEMO, "--channel", "1", "--model", "kelvin-linear", "--option", "unknown=1",
      "--out", OUT], "no option"),
    (["fit", DEMO, "--channel", "1", "--seed", "-1", "--out", OUT], "seed"),
    (["fit", DEMO, "--channel", "1", "--model", "occupant", "--channel2", "999", "--out", OUT],
     "no channel 999"),
    (["fit", DEMO, "--channel", "1"], "required"),
    (["fit", DEMO, "--channel", "1", "--out", "@folder"], "is a folder"),
    (["fit", DEMO, "--channel", "1", "--out", "@below-file"], "is a file, not a folder"),
    (["predict", FIT, "--speeds-kmh", "a,b", "--csv", OUT], "speeds-kmh"),
    (["predict", FIT, "--speeds-kmh", "", "--csv", OUT], "speeds-kmh"),
    (["predict", FIT, "--speeds-kmh", "nan", "--csv", OUT], "speeds-kmh"),
    (["predict", FIT, "--speeds-kmh", "-5", "--csv", OUT], "speeds-kmh"),
    (["predict", FIT, "--mass-kg", "0", "--csv", OUT], "mass-kg"),
    (["predict", FIT, "--dt", "0", "--csv", OUT], "positive"),
    (["predict", FIT, "--duration", "nan", "--csv", OUT], "finite"),
    (["predict", FIT, "--extrapolation", "bogus", "--csv", OUT], "invalid choice"),
    (["predict", FIT, "--mass2-kg", "80", "--csv", OUT], "one mass"),
    (["predict", "no/such/fit.json", "--csv", OUT], "no such"),
    (["predict", "@folder", "--csv", OUT], "folder"),
    (["predict", FIT, "--csv", "@folder"], "is a folder"),
    (["predict", FIT, "--csv", "@below-file"], "is a file, not a folder"),
    (["simulate", "--params", FIT, "--model", "nosuch"], "'nosuch'"),
    (["simulate", "--params", FIT, "--model", "double-smd"], "but --model is"),
    (["simulate", "--params", FIT, "--dt", "-1"], "positive"),
    (["simulate", "--params", FIT, "--duration", "0"], "positive"),
    (["simulate", "--params", FIT, "--mass2-kg", "80"], "one mass"),
    (["simulate", "--params", FIT, "--speed2-kmh", "10"], "does not apply"),
    (["simulate", "--params", FIT, "--extrapolation", "bogus"], "invalid choice"),
    (["simulate", "--params", "no/such/params.json"], "no such"),
    (["simulate"], "required"),
    (["report", FIT, "--out", "@folder"], "is a folder"),
    (["report", FIT, "--out", "@below-file"], "is a file, not a folder"),
    (["report", FIT, "--out", OUT, "--figures", "@below-file"], "is a file"),
    (["report", FIT, "--out", OUT, "--speeds-kmh", "x"], "speeds-kmh"),
    (["report", FIT, "--out", OUT, "--format", "bmp"], "invalid choice"),
    (["report", "no/such/fit.json", "--out", OUT], "no such"),
    (["modal", "--params", FIT], "double-smd"),
    (["modal", "--params", FIT, "--model", "double-smd"], "but --model is"),
    (["modal", "--params", FIT, "--mass-kg", "nan"], "finite"),
]


def materialise(argv: list, folder: Path, out: Path) -> list:
    """``argv`` with FIT, OUT, ``@folder`` and ``@below-file`` made real in ``folder``."""
    fit = folder / "fit.json"
    fit.write_text(json.dumps(FITS["kelvin-linear"]))
    (folder / "a folder").mkdir(exist_ok=True)
    (folder / "plain file").write_text("x")
    table = {FIT: fit, OUT: out, "@folder": folder / "a folder",
             "@below-file": folder / "plain file" / "out.json"}
    return [table.get(a, a) for a in argv]
