"""``crashlpm collide``: the JSON the spec lists, the band, the exports, bad input."""

from __future__ import annotations

import json
import math

import pytest
from collide_helpers import front_fit, linear_fit

from crashlpm.cli.main import main
from crashlpm.metricspec import METRIC_KEYS
from crashlpm.models import get_model


def _write(tmp_path, name, obj) -> str:
    p = tmp_path / name
    p.write_text(json.dumps(obj), encoding="utf-8")
    return str(p)


def _with_members(fit: dict, scales=(0.95, 1.05)) -> dict:
    """The fit with an ensemble: members with the force table scaled."""
    members = []
    for s in scales:
        p = dict(fit["parameters"])
        for k in p:
            if k[0] == "f" and k[1:].isdigit():
                p[k] *= s
        members.append({"parameters": p, "cost": 1.0})
    return dict(fit, ensemble=members)


@pytest.fixture(scope="module")
def fits(tmp_path_factory):
    d = tmp_path_factory.mktemp("fits")
    a = _write(d, "a.json", _with_members(front_fit()))
    b = _write(d, "b.json", _with_members(front_fit(scale=1.4, mass_kg=2100.0)))
    return a, b


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_json_has_the_keys_the_spec_lists(fits, capsys):
    code, out, err = _run(capsys, ["collide", *fits, "--speed-kmh", "50", "--speed2-kmh",
                                   "40", "--json"])
    assert code == 0, err
    d = json.loads(out)
    assert d["model"] == "collision"
    assert [v["fit"] for v in d["vehicles"]] == list(fits)          # in the order A, B
    assert [v["mass_kg"] for v in d["vehicles"]] == [1500.0, 2100.0]  # the fits' masses
    assert [v["speed_kmh"] for v in d["vehicles"]] == [50.0, 40.0]
    for v in d["vehicles"]:
        assert set(METRIC_KEYS) | {"max_crush_m", "energy_absorbed_j"} <= set(v["metrics"])
        assert v["envelope"] is None     # a hand-written fit records no test crush
    for key in ("max_crush_m", "time_of_max_crush_s", "closing_speed_kmh",
                "separation_time_s", "common_velocity_mps"):
        assert isinstance(d["metrics"][key], float), key
    assert d["metrics"]["closing_speed_kmh"] == pytest.approx(90.0)
    # the mutual crush is the sum of the fronts' crushes while they touch
    own = [v["metrics"]["max_crush_m"] for v in d["vehicles"]]
    assert d["metrics"]["max_crush_m"] <= sum(own) + 1e-9
    assert isinstance(d["warnings"], list)
    # the band: 3 x 3 member pairs, the central value inside every band
    assert d["members"] == [3, 3] and d["pairs_lost"] == 0
    assert d["band"]["metrics.max_crush_m"][0] < d["metrics"]["max_crush_m"] \
        < d["band"]["metrics.max_crush_m"][1]
    for path, (lo, hi) in d["band"].items():
        part, *rest = path.split(".")
        value = (d["metrics"] if part == "metrics" else
                 d["vehicles"][int(rest[0])]["metrics"])[rest[-1]]
        if value is not None and lo is not None:
            assert lo - 1e-9 <= value <= hi + 1e-9, path


def test_a_heavier_sister_vehicle_and_a_parked_partner(fits, capsys):
    code, out, err = _run(capsys, ["collide", *fits, "--speed-kmh", "60", "--speed2-kmh",
                                   "0", "--mass-kg", "1800", "--json", "--no-band"])
    assert code == 0, err
    d = json.loads(out)
    a, b = d["vehicles"]
    assert a["mass_kg"] == 1800.0
    # momentum: M1 dv1 = M2 dv2 (both negative in their own frames)
    assert 1800.0 * a["metrics"]["delta_v_mps"] == pytest.approx(
        2100.0 * b["metrics"]["delta_v_mps"], rel=1e-6)
    assert any("1800 kg is 1.20 times its test mass" in w for w in d["warnings"])
    assert d["band"] == {}


def test_exports_and_report(fits, capsys, tmp_path):
    csv, mme, html = tmp_path / "c.csv", tmp_path / "mme", tmp_path / "c.html"
    code, out, err = _run(capsys, ["collide", *fits, "--speed-kmh", "50", "--speed2-kmh",
                                   "50", "--csv", str(csv), "--isomme", str(mme),
                                   "--report", str(html)])
    assert code == 0, err
    head = csv.read_text().splitlines()[0].split(",")
    for col in ("t_s", "bullet_a_mps2", "target_v_mps", "bullet_crush_m", "target_crush_m",
                "mutual_crush_m"):
        assert col in head
    assert len(list((mme / "Channel").glob("*.0*"))) == 8    # 4 quantities per car
    page = html.read_text()
    assert page.count("<svg") == 2 and "id=collision" in page
    assert "Cm (m)" in out and "mutual" in out


def test_bad_input_exits_2_naming_the_file_and_writes_nothing(fits, capsys, tmp_path):
    csv = tmp_path / "never.csv"
    missing = str(tmp_path / "missing.json")
    code, _, err = _run(capsys, ["collide", fits[0], missing, "--speed-kmh", "50",
                                 "--speed2-kmh", "50", "--csv", str(csv)])
    assert code == 2 and "missing.json" in err and err.count("\n") == 1
    be = get_model("body-engine")
    engine = _write(tmp_path, "engine.json", {"model": "body-engine",
                                              "model_options": be.options(),
                                              "parameters": be.typical(), "mass_kg": 1500.0,
                                              "speed_kmh": 56.0})
    code, _, err = _run(capsys, ["collide", engine, fits[1], "--speed-kmh", "50",
                                 "--speed2-kmh", "50", "--csv", str(csv)])
    assert code == 2 and "engine.json" in err and "body-engine" in err
    code, _, err = _run(capsys, ["collide", *fits, "--speed-kmh", "-5", "--speed2-kmh", "50",
                                 "--csv", str(csv)])
    assert code == 2 and "speed_kmh" in err
    code, _, err = _run(capsys, ["collide", *fits, "--speed-kmh", "0", "--speed2-kmh", "0"])
    assert code == 2 and "closing speed" in err
    assert not csv.exists()


def test_an_elastic_pair_gives_back_the_closing_speed(tmp_path, capsys):
    a = _write(tmp_path, "ka.json", linear_fit(5e5))
    b = _write(tmp_path, "kb.json", linear_fit(5e5, mass_kg=1500.0))
    code, out, err = _run(capsys, ["collide", a, b, "--speed-kmh", "30", "--speed2-kmh", "30",
                                   "--json", "--dt", "2e-5"])
    assert code == 0, err
    d = json.loads(out)
    assert d["metrics"]["restitution"] == pytest.approx(1.0, abs=1e-4)
    for v in d["vehicles"]:
        assert v["metrics"]["rebound_velocity_mps"] == pytest.approx(-30 / 3.6, abs=1e-3)
        assert math.isclose(v["metrics"]["energy_absorbed_j"], 0.0, abs_tol=1.0)
