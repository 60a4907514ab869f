"""``crashlpm report A.json B.json -o OUT``: several fits in one report, each in its own
colour, tables side by side; the one-fit call unchanged; a bad second file stops it."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from crashlpm.cli.main import main
from crashlpm.report.compare import build_compare_report, fit_labels
from crashlpm.report.style import EXCLUDED_LABEL, FIT_COLOURS


@pytest.fixture(scope="module")
def compared(fem_fit, soft_fit):
    rep = build_compare_report([fem_fit, soft_fit], extrapolation="linear")
    yield rep
    rep.close()


def test_each_fit_has_its_colour_and_legend_entry_in_every_figure(compared):
    kin = compared.figures["kinematics"]
    models = {ln.get_label(): ln.get_color().lower() for ln in kin.axes[0].lines
              if ln.get_gid() == "model-line"}
    assert models == {"fem: model": FIT_COLOURS[0].lower(), "soft: model": FIT_COLOURS[1].lower()}
    for name in ("kinematics", "force_crush", "sweep"):
        texts = [t.get_text() for ax in compared.figures[name].axes if ax.get_legend()
                 for t in ax.get_legend().texts]
        assert any(t.startswith("fem") for t in texts) and any(t.startswith("soft") for t in texts)
    sweep = compared.figures["sweep"]
    pred = [ln for ln in sweep.axes[0].lines if ln.get_gid() == "prediction-line"]
    assert [ln.get_color().lower() for ln in pred] == [c.lower() for c in FIT_COLOURS[:2]]
    # two calibration speeds, each named with its fit
    cal = sorted(ln.get_label() for ln in sweep.axes[0].lines if ln.get_gid() == "calibration-line")
    assert cal == ["fem: calibration speed 56 km/h", "soft: calibration speed 40 km/h"]
    # the fem fit's clamped rows: its own colour, one legend entry
    marks = [c for c in sweep.axes[0].collections if c.get_gid() == "unphysical-marker"]
    assert len(marks) == 1 and np.allclose(marks[0].get_edgecolor()[0][:3],
                                           [0xD5 / 255, 0x5E / 255, 0x00])
    assert [t.get_text() for t in sweep.axes[0].get_legend().texts].count(EXCLUDED_LABEL) == 1
    # predicted pulses: one panel per speed, both fits in each
    assert len(compared.figures["pulses"].axes) == 5


def test_tables_set_the_fits_side_by_side(compared, fem_fit):
    html = compared.html
    assert re.search(r"<tr><th>name</th><th>fem</th><th>soft</th><th class=l>unit</th>", html)
    k1 = json.loads(fem_fit.read_text())["parameters"]["k1"]
    assert f"<tr><th>k1</th><td>{k1:.4g}</td><td>&ndash;</td><td class=l>N/m" in html
    assert re.search(r"<tr><th>k</th><td>&ndash;</td><td>5e\+04</td>", html)
    assert "<th>fem: model</th><th>soft: model</th>" in html
    sweep = re.search(r"<table class=sweep>(.*?)</table>", html, flags=re.S).group(1)
    assert sweep.count("<tr") == 1 + 10
    assert sweep.count("<td class=l>fem</td>") == 5 and sweep.count("<td class=l>soft</td>") == 5
    assert sweep.count("<tr class=unphysical>") == 2
    assert html.count("Units, as on the command line") == 1


def test_fit_labels_are_file_names_made_unique():
    assert fit_labels(["a/fit.json", "b/fit.json", "c/other.json"]) == [
        "fit (1)", "fit (2)", "other"]


def test_cli_compares_two_files_and_keeps_the_one_file_call(fem_fit, soft_fit, tmp_path,
                                                            capsys):
    out = tmp_path / "both.html"
    assert main(["report", str(fem_fit), str(soft_fit), "-o", str(out)]) == 0
    text, _ = capsys.readouterr()
    assert f"report written to {out}" in text
    html = out.read_text()
    assert "comparison of fem, soft" in html and html.count("<svg") == 4
    one = tmp_path / "one.html"
    assert main(["report", "--params", str(fem_fit), "--out", str(one)]) == 0
    assert "comparison" not in one.read_text() and one.read_text().count("<svg") == 6


@pytest.mark.parametrize("content", [None, "{", '{"model": "kelvin-linear"}'])
def test_a_bad_second_file_is_named_exit_2_and_nothing_written(fem_fit, tmp_path, capsys,
                                                               content):
    bad = tmp_path / "second.json"
    if content is not None:
        bad.write_text(content)
    out = tmp_path / "cmp.html"
    figs = tmp_path / "figs"
    code = main(["report", str(fem_fit), str(bad), "-o", str(out), "--figures", str(figs)])
    _, err = capsys.readouterr()
    assert code == 2 and str(bad) in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and not (figs.exists() and any(figs.iterdir()))


def test_several_files_and_params_together_are_refused(fem_fit, soft_fit, tmp_path, capsys):
    code = main(["report", str(fem_fit), str(soft_fit), "--params", str(fem_fit),
                 "-o", str(tmp_path / "x.html")])
    _, err = capsys.readouterr()
    assert code == 2 and "--params" in err
