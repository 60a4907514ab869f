"""The report of the default model draws its own characteristics, explains a PHD the
model cannot have, and writes the provenance and tables for people."""

from __future__ import annotations

import re

import numpy as np
import pytest

import crashlpm
from crashlpm.report.fit_report import build_fit_report

FORCES = (14781.0, 145411.0, 200293.0, 206982.0, 204211.0, 206798.0, 214736.0, 232932.0,
          254626.0, 339313.0, 442379.0, 577010.0, 730129.0)
PARAMS = {**{f"f{i}": f for i, f in enumerate(FORCES)}, "x12": 0.70141, "ku": 3.2e7,
          "rate_c": 586.0, "rate_p": 2.38}
AVERAGE = {"channels": [93, 94],
           "spread": {"signals": "raw", "max_abs_diff_g": 104.53, "rms_between_g": 17.24},
           "spread_conditioned": {"max_abs_diff_g": 4.48, "rms_between_g": 1.357},
           "max_crush_m": [0.7505, 0.7415]}
FIT = {"model": "front-structure", "model_options": {"segments": 12, "rate": "cowper-symonds"},
       "parameters": PARAMS, "mass_kg": 1500.0, "speed_kmh": 56.0,
       "metrics_test": {"phd_g": 1.46, "permanent_crush_m": 0.55},
       "metrics_model": {"phd_g": 0.01, "thiv_time_s": 0.0719},
       "iso18571": {"overall": 0.9658, "corridor": 0.9975, "phase": 0.9891,
                    "magnitude": 0.9824, "slope": 0.8626},
       "provenance": {"path": "embedded:demo", "channel": 1, "average": AVERAGE}}


@pytest.fixture(scope="module")
def report():
    rep = build_fit_report(FIT, speeds_kmh=[56])
    yield rep
    rep.close()


def test_front_structure_draws_its_force_crush_rate_law_and_unloading(report):
    assert "Kelvin models only" not in report.html and not report.notes
    fig = report.figures["characteristics"]
    left, right = fig.axes[0], fig.axes[1]
    model = crashlpm.load_fit(FIT).get_model()
    quasi = next(ln for ln in left.lines if ln.get_label().startswith("crush force Fs(x)"))
    x, fs = (np.asarray(a) for a in quasi.get_data())
    assert np.allclose(fs, model.spring_force(PARAMS, x))
    rates = [ln for ln in left.lines if ln.get_gid() == "rate-line"]
    assert len(rates) == 3
    for ln, q in zip(rates, (0.25, 0.5, 1.0)):   # Fs (1 + (v/C)^(1/p)) at v = q v0
        v = q * 56 / 3.6
        factor = 1 + (v / 586.0) ** (1 / 2.38)
        assert np.allclose(ln.get_ydata(), fs * factor)
        assert f"{v:.3g} m/s" in ln.get_label()
    (unload,) = [ln for ln in left.lines if ln.get_gid() == "unloading-line"]
    xu, fu = (np.asarray(a) for a in unload.get_data())
    xm = xu[-1]        # from the calibration run's largest crush down to the set
    fm = float(model.spring_force(PARAMS, xm))
    assert fu[-1] == pytest.approx(fm) and fu[0] == pytest.approx(0.0, abs=1e-6 * fm)
    assert xu[0] == pytest.approx(xm - fm / 3.2e7)          # set = xm - Fm / ku
    assert any("measured static crush 0.55 m" in t.get_text() for t in left.get_legend().texts)
    assert right.get_xlabel() == "crush rate v (m/s)"


def test_a_model_phd_near_zero_is_explained(report):
    note = re.search(r"<p class=note id=phd-note>(.*?)</p>", report.html, flags=re.S).group(1)
    assert "the test's 1.46 g" in note and "after the head's contact at 0.0719 s" in note
    assert "undefined, not as zero" in note


def test_rating_provenance_and_headers_read_as_words(report):
    html = report.html
    assert re.search(r"<table id=iso18571>.*?<th>overall</th><td>0.9658</td>", html, re.S)
    row = re.search(r"<tr><th>average</th><td class=l>(.*?)</td></tr>", html).group(1)
    assert "{" not in row and "mean of channels 93+94" in row
    assert "raw signals: rms difference between them 17.2 g, largest from the mean 105 g" in row
    assert "conditioned: rms difference between them 1.36 g" in row
    assert "<th class=l>unit</th><th class=l>meaning</th>" in html
