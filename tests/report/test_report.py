"""`crashlpm report`: content of the self-contained HTML, figures, bad input,
and a real headless browser rendering it."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from crashlpm.cli.main import main


def test_report_has_every_section(demo_fit, tmp_path, capsys):
    out = tmp_path / "r" / "report.html"
    code = main(["report", str(demo_fit), "--out", str(out), "--figures", str(tmp_path / "figs")])
    _text, err = capsys.readouterr()
    assert code == 0, err
    html = out.read_text()
    for part in ("Test and model", "Metrics", "Force and crush", "Stiffness and damping",
                 "Prediction at other speeds", "Parameters", "Optimizer history", "Provenance",
                 "embedded:demo", "k1", "N/m"):
        assert part in html, part
    assert html.count("<svg") == 6   # five figures and the predicted pulses with their band
    assert "<script" not in html  # nothing to run
    # nothing to fetch: no external stylesheet, image or script
    assert 'src="http' not in html and "<link" not in html and "url(http" not in html
    pngs = sorted(p.name for p in (tmp_path / "figs").glob("*.png"))
    assert pngs == ["characteristics.png", "force_crush.png", "history.png", "kinematics.png",
                    "pulses.png", "sweep.png"]
    fit = json.loads(demo_fit.read_text())
    # the metrics table shows the fit file's numbers
    assert f"{fit['metrics_model']['max_crush_m']:.4g}" in html


def test_report_of_a_hand_written_fit_file(tmp_path, capsys):
    fit = tmp_path / "hand.json"
    fit.write_text(json.dumps({"model": "kelvin-linear", "parameters": {"k": 8e5, "c": 2e4},
                               "mass_kg": 1500, "speed_kmh": 56}))
    out = tmp_path / "hand.html"
    assert main(["report", str(fit), "--out", str(out)]) == 0
    text, _ = capsys.readouterr()
    assert "model curves only" in text  # no test to compare with, said so
    assert out.read_text().count("<svg") == 5  # no optimizer history


@pytest.mark.parametrize("content, needle", [
    ("{", "JSON"),
    ('{"model": "kelvin-linear"}', "parameters"),
    ('{"model": "nope", "parameters": {}, "mass_kg": 1, "speed_kmh": 1}', "unknown model"),
])
def test_bad_fit_file_exit_2_and_no_output(tmp_path, capsys, content, needle):
    fit = tmp_path / "bad.json"
    fit.write_text(content)
    out = tmp_path / "out.html"
    code = main(["report", str(fit), "--out", str(out)])
    _, err = capsys.readouterr()
    assert code == 2 and needle in err and str(fit) in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no Chromium on this machine (.ci/run installs Debian's chromium)")


@pytest.mark.slow
def test_report_renders_in_headless_chromium(demo_fit, tmp_path):
    browser = _chromium()
    out = tmp_path / "report.html"
    assert main(["report", str(demo_fit), "--out", str(out)]) == 0
    shot = tmp_path / "shot.png"
    proc = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
         "--v=0", "--window-size=1300,2400", f"--screenshot={shot}", out.as_uri()],
        capture_output=True, text=True, timeout=120)
    assert shot.exists(), proc.stderr[-2000:]
    console = [ln for ln in proc.stderr.splitlines() if "CONSOLE" in ln]
    assert not console, console
    from matplotlib.image import imread

    img = imread(shot)[..., :3]
    assert img.shape[0] >= 2000 and img.shape[1] >= 1200
    # not blank: many distinct colours and a good share of non-white pixels (the plots)
    non_white = (img < 0.95).any(axis=2).mean()
    assert non_white > 0.05
    assert np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0).shape[0] > 100
