"""`crashlpm report`: content of the self-contained HTML, figures, bad input,
and a real headless browser rendering it."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from crashlpm.cli.main import main
from crashlpm.report.style import EXCLUDED_LABEL, FIT_COLOURS, PALETTE


@pytest.fixture(scope="module")
def demo_report(demo_fit, tmp_path_factory):
    """``crashlpm report FIT --out r/report.html --figures figs``, run once for the tests
    that read its page and figures: (exit code, stderr, the page, the figures' folder)."""
    folder = tmp_path_factory.mktemp("report")
    out, figs = folder / "r" / "report.html", folder / "figs"
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        code = main(["report", str(demo_fit), "--out", str(out), "--figures", str(figs)])
    return code, err.getvalue(), out, figs


def test_report_has_every_section(demo_fit, demo_report):
    code, err, out, figs = demo_report
    assert code == 0, err
    html = out.read_text()
    for part in ("Test and model", "Metrics", "Force and crush", "Stiffness and damping",
                 "Prediction at other speeds", "Parameters", "Optimizer history", "Provenance",
                 "embedded:demo", "k1", "N/m"):
        assert part in html, part
    assert html.count("<svg") == 7   # six figures and the predicted pulses with their band
    assert "<script" not in html  # nothing to run
    # nothing to fetch: no external stylesheet, image or script
    assert 'src="http' not in html and "<link" not in html and "url(http" not in html
    pngs = sorted(p.name for p in figs.glob("*.png"))
    assert pngs == ["barrier.png", "characteristics.png", "force_crush.png", "history.png",
                    "kinematics.png", "pulses.png", "sweep.png"]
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
    assert out.read_text().count("<svg") == 6  # no optimizer history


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


def _headless(browser, page, tmp_path, *what, height=2400):
    return subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
         "--v=0", f"--window-size=1300,{height}", *what, page.as_uri()],
        capture_output=True, text=True, timeout=120)


def _distinct_colours(img) -> int:
    """How many distinct 8-bit RGB colours the image holds (each packed into one integer)."""
    px = (img[..., :3] * 255).astype(np.uint8).astype(np.uint32)
    packed = (px[..., 0] << 16) | (px[..., 1] << 8) | px[..., 2]
    return int(np.count_nonzero(np.bincount(packed.ravel(), minlength=1 << 24)))


def _pixels_near(img, colour: str, tol: int = 24) -> int:
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    px = (img[..., :3] * 255).astype(int)
    return int((np.abs(px - rgb) <= tol).all(axis=2).sum())


def _stroke(dom: str, gid: str) -> str:
    m = re.search(rf'<g id="{gid}">\s*<path [^>]*?stroke: (#[0-9a-f]{{6}})', dom)
    assert m, gid
    return m.group(1)


@pytest.mark.slow
def test_report_renders_in_headless_chromium(demo_report, tmp_path):
    browser = _chromium()
    code, err, out, _figs = demo_report
    assert code == 0, err
    shot = tmp_path / "shot.png"
    # one launch: the screenshot and the page as the browser built it
    proc = _headless(browser, out, tmp_path, f"--screenshot={shot}", "--dump-dom")
    assert shot.exists(), proc.stderr[-2000:]
    console = [ln for ln in proc.stderr.splitlines() if "CONSOLE" in ln]
    assert not console, console
    from matplotlib.image import imread

    img = imread(shot)[..., :3]
    assert img.shape[0] >= 2000 and img.shape[1] >= 1200
    # not blank: many distinct colours and a good share of non-white pixels (the plots)
    non_white = (img < 0.95).any(axis=2).mean()
    assert non_white > 0.05
    assert _distinct_colours(img) > 100
    # test and model drawn in their own colours, both on the screen
    assert _pixels_near(img, PALETTE["model"]) > 200
    assert _pixels_near(img, PALETTE["prediction"]) > 200
    # the page as the browser built it: the units line, a legend in every figure with
    # several lines, test and model apart, the calibration speed named
    dom = proc.stdout
    units = re.search(r'<p class="units" id="units">(.*?)</p>', dom, flags=re.S)
    assert units and units.group(1).startswith("Units, as on the command line") and dom.count("Units, as on") == 1
    assert dom.index('id="units"') < dom.index("<h2>")
    svgs = re.findall(r"<svg.*?</svg>", dom, flags=re.S)
    assert len(svgs) == 7
    assert sum('id="legend_' in s for s in svgs) == 6     # all but the optimizer history
    test_c, model_c = _stroke(dom, "test-line"), _stroke(dom, "model-line")
    assert test_c == PALETTE["test"].lower() and model_c == PALETTE["model"].lower()
    assert test_c != model_c
    assert "calibration speed 56 km/h" in dom
    assert _stroke(dom, "calibration-line") == PALETTE["calibration"].lower()
    for axis in ("velocity (m/s)", "time from contact (s)", "impact speed (km/h)"):
        assert axis in dom


@pytest.mark.slow
def test_comparison_report_renders_both_fits_and_the_unphysical_rows(demo_fit, fem_fit,
                                                                     tmp_path):
    browser = _chromium()
    out = tmp_path / "compare.html"
    assert main(["report", str(demo_fit), str(fem_fit), "-o", str(out),
                 "--extrapolation", "linear"]) == 0
    shot = tmp_path / "compare.png"
    proc = _headless(browser, out, tmp_path, f"--screenshot={shot}", "--dump-dom", height=3000)
    assert shot.exists(), proc.stderr[-2000:]
    from matplotlib.image import imread

    img = imread(shot)
    for colour in FIT_COLOURS[:2]:      # each fit in its own colour, on the screen
        assert _pixels_near(img, colour) > 200, colour
    dom = proc.stdout
    assert dom.count("Units, as on") == 1
    fits = re.search(r'<table id="fits">(.*?)</table>', dom, flags=re.S).group(1)
    assert fits.count("<tr>") == 3      # heading and two fits
    for label in ("fit: model", "fem: model"):
        assert label in dom
    assert "calibration speed 56 km/h" in dom   # both fits: one speed, one line
    # fem's 64 and 72 km/h are clamped under the linear rule: crosses and marked rows
    assert 'id="unphysical-marker"' in dom and EXCLUDED_LABEL in dom
    rows = re.findall(r'<tr class="unphysical">(.*?)</tr>', dom, flags=re.S)
    fem = [r for r in rows if "<td class=\"l\">fem</td>" in r]
    assert len(fem) == 2 and all("clamped at zero" in r for r in fem)
    assert all("unphysical, excluded from the curves" in r for r in rows)
    svgs = re.findall(r"<svg.*?</svg>", dom, flags=re.S)
    assert len(svgs) == 4 and all('id="legend_' in s for s in svgs)
