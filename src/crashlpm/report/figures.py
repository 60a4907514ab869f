"""Figures of a fit report (matplotlib, no screen needed).

Each function takes plain data (SI) and returns a matplotlib Figure; the
report embeds them as inline SVG and ``crashlpm report --figures DIR`` also
saves them as PNG or SVG files. Every figure draws in the units of
:data:`crashlpm.report.style.UNITS_LINE` and the colours of
:data:`crashlpm.report.style.PALETTE`; a figure with more than one line has
a legend, and every reference line is named in it.
"""

from __future__ import annotations

import io

import numpy as np

from ..metricspec import MK
from ..units import G, mps_to_kmh
from .style import EXCLUDED_LABEL, PALETTE, SPEED_COLOURS, asi_class_label, speed_text

__all__ = ["svg_text", "kinematics_figure", "curves_figure", "force_crush_figure",
           "sweep_figure", "history_figure", "pulses_figure",
           "pulses_compare_figure", "barrier_figure", "ASI_BANDS"]

#: EN 1317-2 impact severity classes: (lower, upper, class code, colour)
ASI_BANDS = ((0.0, 1.0, "A", "#e8f4ee"), (1.0, 1.4, "B", "#fdf6d8"),
             (1.4, 1.9, "C", "#fbe9d3"), (1.9, np.inf, "none", "#f6dcd3"))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def close(fig) -> None:
    """Release a figure that is not kept."""
    _plt().close(fig)


def svg_text(fig) -> str:
    """The figure as inline SVG, its text as text (a legend the page can be searched
    for, and that a browser renders in the page's font)."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        fig.savefig(buf, format="svg", bbox_inches="tight")
    text = buf.getvalue()
    return text[text.find("<svg"):]


def _legend(ax, **kw) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, **kw)


def curves_figure(series, *, band=None):
    """Acceleration (g), velocity (m/s) and displacement (m) against time (s).

    ``series``: list of ``(label, t, a, v, x, colour, kind)``, ``kind``
    ``"test"`` (thin solid) or ``"model"`` (dashed); ``band``: ``(t, (a_lo,
    a_hi), (v_lo, v_hi), (x_lo, x_hi))`` over the fit's ensemble, shaded in the
    model's colour.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for label, t, a, v, x, colour, kind in series:
        style = (dict(lw=1.1, ls="-", alpha=0.8) if kind == "test"
                 else dict(lw=1.6, ls="--"))
        for ax, y in zip(axes, (np.asarray(a) / G, v, x)):
            ax.plot(t, y, color=colour, label=label, gid=f"{kind}-line", **style)
    if band is not None:  # shaded and edged, so that a narrow band still shows
        from matplotlib.colors import to_rgba

        for ax, (lo, hi), scale in zip(axes, band[1:], (1 / G, 1.0, 1.0)):
            ax.fill_between(band[0], lo * scale, hi * scale,
                            facecolor=to_rgba(PALETTE["model"], 0.35),
                            edgecolor=to_rgba(PALETTE["model"], 0.9), lw=0.7,
                            label="model: ensemble band", zorder=1, gid="ensemble-band")
    for ax, lab in zip(axes, ("acceleration (g)", "velocity (m/s)", "displacement (m)")):
        ax.set_xlabel("time from contact (s)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    _legend(axes[0])
    fig.tight_layout()
    return fig


def kinematics_figure(test, bodies, *, labels=("test", "model"), band=None, tests=None):
    """Acceleration, velocity and displacement of test and model against time.

    ``test``: list of (name, t, a, v, x) or None; ``bodies``: list of
    (name, t, a, v, x) of the model; ``band``: see :func:`curves_figure`.
    Test in :data:`PALETTE`'s test colours, model in its model colours.
    ``tests``: several calibration tests instead, each ``(label, test, bodies,
    test colour, model colour)``: each test drawn against the model's run at its
    own speed and mass (the first body of each).
    """
    if tests:
        series = []
        for label, tst, bod, tc, mc in tests:
            if tst:
                name, t, a, v, x = tst[0]
                series.append((f"{label}: {name}", t, a, v, x, tc, "test"))
            name, t, a, v, x = bod[0]
            series.append((f"model at {label}", t, a, v, x, mc, "model"))
        return curves_figure(series, band=band)
    tc, mc = (PALETTE["test"], PALETTE["test2"]), (PALETTE["model"], PALETTE["model2"])
    series = [(f"{labels[0]} {name}", t, a, v, x, tc[min(i, 1)], "test")
              for i, (name, t, a, v, x) in enumerate(test or [])]
    series += [(f"{labels[1]} {name}", t, a, v, x, mc[min(i, 1)], "model")
               for i, (name, t, a, v, x) in enumerate(bodies)]
    return curves_figure(series, band=band)


def force_crush_figure(test_xf, model_xf, *, models=None, tests=None):
    """Force (N) against crush (m): the test's ``-m a`` and the model's element force
    (``models``: several, as ``(label, x, f, colour)``, instead of ``model_xf``;
    ``tests``: several tests' ``-m a``, as ``(label, x, f, colour)``, instead of
    ``test_xf``)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    if test_xf is not None:
        ax.plot(test_xf[0], test_xf[1], lw=1.1, alpha=0.8, color=PALETTE["test"],
                label="test (-m a)", gid="test-line")
    for label, x, f, colour in tests or []:
        ax.plot(x, f, lw=1.1, alpha=0.8, color=colour, label=f"{label} (-m a)",
                gid="test-line")
    for label, x, f, colour in models or [("model", model_xf[0], model_xf[1],
                                            PALETTE["model"])]:
        ax.plot(x, f, lw=1.6, ls="--", color=colour, label=label, gid="model-line")
    ax.set_xlabel("crush (m)")
    ax.set_ylabel("force (N)")
    ax.grid(alpha=0.3)
    _legend(ax)
    fig.tight_layout()
    return fig


def barrier_figure(t, force_n, parts, crush_m, *, test=None):
    """The force on the barrier (N) against time and against crush.

    ``t``, ``force_n``: the model's total; ``parts``: ``{element: series}``, each
    element's part (drawn when there are several); ``crush_m``: the vehicle's crush
    at ``t``. ``test``: ``(t, force, crush)`` the force the test's accelerometers
    imply (the barrier is the only outside force: the sum over the bodies of mass
    times deceleration), or None.
    """
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.6))
    if test is not None:
        a1.plot(test[0], test[1], lw=1.1, alpha=0.8, color=PALETTE["test"],
                label="test (sum of -m a)", gid="test-line")
        a2.plot(test[2], test[1], lw=1.1, alpha=0.8, color=PALETTE["test"],
                label="test (sum of -m a)", gid="test-line")
    a1.plot(t, force_n, lw=1.6, color=PALETTE["model"], label="model, total", gid="model-line")
    a2.plot(crush_m, force_n, lw=1.6, color=PALETTE["model"], label="model, total",
            gid="model-line")
    if len(parts) > 1:
        for (name, f), colour in zip(parts.items(), (PALETTE["model2"], PALETTE["line_end"],
                                                     PALETTE["prediction"])):
            a1.plot(t, f, lw=1.1, ls="--", color=colour, label=f"model, {name}")
    a1.set_xlabel("time (s)")
    a2.set_xlabel("crush (m)")
    for ax in (a1, a2):
        ax.set_ylabel("barrier force (N)")
        ax.grid(alpha=0.3)
        _legend(ax)
    fig.tight_layout()
    return fig


def _excluded_markers(ax, x, y, excluded, colour, labelled: bool) -> None:
    """Rows left out of the curve: a hollow crossed marker at their value, or at the
    top edge when they have none (a diverged run); one legend entry per axes."""
    from matplotlib.transforms import blended_transform_factory

    idx = np.flatnonzero(excluded)
    if idx.size == 0:
        return
    label = None if labelled else EXCLUDED_LABEL
    fin = idx[np.isfinite(y[idx])]
    style = dict(marker="X", s=70, facecolors="none", edgecolors=colour,
                 linewidths=1.4, zorder=4, gid="unphysical-marker")
    if fin.size:
        ax.scatter(x[fin], y[fin], label=label, **style)
        label = None
    nan = idx[~np.isfinite(y[idx])]
    if nan.size:
        tr = blended_transform_factory(ax.transData, ax.transAxes)
        ax.scatter(x[nan], np.full(nan.size, 0.95), transform=tr, label=label, **style)


def sweep_figure(curves, *, calibrated_mps=None, calibrated_range_mps=None):
    """Maximum crush (m) and ASI against impact speed (drawn in km/h), with the ASI
    classes.

    ``curves``: list of dicts with ``label``, ``colour``, ``speed_mps``, ``cm``,
    ``asi``, ``excluded`` (bool per row: drawn as hollow crossed markers, left out
    of the line, in ``excluded_colour``, default the palette's), optional
    ``outside`` (bool per row: beyond the crush the calibration tests reached,
    drawn as hollow circles on the line) and optional ``cm_band``/``asi_band``
    (``(low, high)`` arrays over the fit's ensemble, shaded). ``calibrated_mps``:
    the calibration speed (a labelled dotted line), or several as ``(speed_mps,
    label, colour)``; ``calibrated_range_mps``: ``(lo, hi)``, shaded when it is a
    range. Speeds are given in m/s (SI) and drawn in km/h, as typed.
    """
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.5, 3.8))
    # the axis holds every value and its band's top
    asi_all = np.concatenate([np.asarray(c[MK.asi], float) for c in curves]
                             + [np.asarray(c["asi_band"][1], float) for c in curves
                                if c.get("asi_band") is not None]) if curves else []
    fin = np.isfinite(asi_all)
    top = max(2.0, float(np.nanmax(asi_all[fin])) * 1.15) if np.any(fin) else 2.0
    from matplotlib.transforms import blended_transform_factory

    # the class names right of the axes, where no marker can cover them
    at_right = blended_transform_factory(a2.transAxes, a2.transData)
    for lo, hi, code, col in ASI_BANDS:
        if lo < top:
            a2.axhspan(lo, min(hi, top), color=col, zorder=0)
            a2.text(1.01, (lo + min(hi, top)) / 2, f"class {asi_class_label(code)}",
                    transform=at_right, fontsize=7, va="center", ha="left", zorder=1,
                    clip_on=False, gid="asi-class")
    marked: list = []
    outside_labelled: list = []
    for c in curves:
        sp = mps_to_kmh(np.asarray(c["speed_mps"], float))
        ex = np.asarray(c.get("excluded", np.zeros(sp.size, bool)), bool)
        out = np.asarray(c.get("outside", np.zeros(sp.size, bool)), bool) & ~ex
        for ax, key in ((a1, "cm"), (a2, MK.asi)):
            y = np.asarray(c[key], float)
            ok = ~ex
            ax.plot(sp[ok], y[ok], "o-", lw=1.5, color=c["colour"], label=c["label"],
                    zorder=3, gid="prediction-line")
            if out.any():
                lab = None if any(m is ax for m in outside_labelled) else \
                    "beyond the tested crush"
                ax.scatter(sp[out], y[out], s=70, facecolors="white", edgecolors=c["colour"],
                           linewidths=1.6, zorder=4, label=lab, gid="outside-marker")
                outside_labelled.append(ax)
            band = c.get(f"{key}_band")
            if band is not None:
                ax.fill_between(sp[ok], np.asarray(band[0])[ok], np.asarray(band[1])[ok],
                                color=c["colour"], alpha=0.2, lw=0, zorder=2,
                                label=f"{c['label']}: ensemble band")
            _excluded_markers(ax, sp, y, ex, c.get("excluded_colour", PALETTE["unphysical"]),
                              any(m is ax for m in marked))
            if ex.any():
                marked.append(ax)
    for ax in (a1, a2):
        if calibrated_range_mps is not None and calibrated_range_mps[1] > calibrated_range_mps[0]:
            ax.axvspan(*mps_to_kmh(np.asarray(calibrated_range_mps, float)), color=PALETTE["range"],
                       alpha=0.15, lw=0, label="calibrated range", zorder=0)
        for v, lab, col in _calibration_lines(calibrated_mps):
            ax.axvline(mps_to_kmh(v), color=col, ls=":", lw=1.6, label=lab, gid="calibration-line")
        ax.set_xlabel("impact speed (km/h)")
        ax.grid(alpha=0.3)
    _legend(a1)
    _legend(a2, loc="upper left")
    speeds = np.concatenate([mps_to_kmh(np.asarray(c["speed_mps"], float)) for c in curves]) \
        if curves else np.zeros(1)
    lo, hi = float(speeds.min()), float(speeds.max())
    pad = 0.05 * (hi - lo) if hi > lo else 0.5
    for ax in (a1, a2):  # every row on the axis, a diverged one (no value) too
        x0, x1 = ax.get_xlim()
        ax.set_xlim(min(x0, lo - pad), max(x1, hi + pad))
    a1.set_ylabel("max dynamic crush Cm (m)")
    a2.set_ylim(0, top)
    a2.set_ylabel("ASI (EN 1317), -")
    fig.tight_layout()
    return fig


def _calibration_lines(calibrated):
    if calibrated is None:
        return []
    if isinstance(calibrated, (int, float, np.floating)):
        v = float(calibrated)
        return [(v, f"calibration speed {speed_text(v)}", PALETTE["calibration"])]
    return [(float(v), f"calibration {lab}" if speed_text(float(v)) in lab
             else f"{lab}: calibration speed {speed_text(float(v))}", col)
            for v, lab, col in calibrated]


def history_figure(history):
    """Best cost against model evaluations."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    h = np.asarray(history, dtype=float)
    if h.size:
        ax.plot(h[:, 0], h[:, 1], lw=1.5, color=PALETTE["model"])
        if (h[:, 1] > 0).all():
            ax.set_yscale("log")
    ax.set_xlabel("model evaluations")
    ax.set_ylabel("best cost")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _pulse_lines(ax, pulses, colours, label_of):
    for i, p in enumerate(pulses):
        v, t, a, lo, hi = p[:5]
        reason = p[5] if len(p) > 5 else ""
        if reason:  # not a prediction: named in the legend, not drawn
            ax.plot([], [], ls="none", marker="X", mfc="none", color=PALETTE["unphysical"],
                    label=f"{label_of(i, v)}: {EXCLUDED_LABEL}")
            continue
        c = colours[i % len(colours)]
        ax.plot(t, np.asarray(a) / G, color=c, lw=1.3, label=label_of(i, v),
                gid="prediction-line")
        if lo is not None:
            ax.fill_between(t, lo / G, hi / G, color=c, alpha=0.2, lw=0)


def pulses_figure(pulses):
    """Predicted vehicle acceleration (g) at each sweep speed against time (s), the
    ensemble's band shaded.

    ``pulses``: list of ``(speed_kmh, t, a, a_lo, a_hi[, excluded reason])``
    (``a_lo``/``a_hi`` None without an ensemble), SI but for the speed; a row with a
    reason is named in the legend and not drawn.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(10, 3.6))
    _pulse_lines(ax, pulses, SPEED_COLOURS, lambda i, v: speed_text(v / 3.6))
    ax.set_xlabel("time from contact (s)")
    ax.set_ylabel("acceleration (g)")
    ax.grid(alpha=0.3)
    _legend(ax, ncol=2)
    fig.tight_layout()
    return fig


def pulses_compare_figure(fits):
    """Predicted pulses of several fits, one panel per speed.

    ``fits``: list of ``(label, colour, pulses)`` with ``pulses`` as in
    :func:`pulses_figure`; the fits' speeds are matched by value.
    """
    plt = _plt()
    speeds = sorted({round(float(p[0]), 6) for _l, _c, ps in fits for p in ps})
    n = max(1, len(speeds))
    fig, axes = plt.subplots(1, n, figsize=(min(3.2 * n, 16), 3.4), squeeze=False,
                             sharey=True)
    for ax, v in zip(axes[0], speeds):
        for label, colour, ps in fits:
            mine = [p for p in ps if round(float(p[0]), 6) == v]
            _pulse_lines(ax, mine, (colour,), lambda i, _v, lab=label: lab)
        ax.set_title(speed_text(v / 3.6), fontsize=8)
        ax.set_xlabel("time from contact (s)")
        ax.grid(alpha=0.3)
        _legend(ax)
    axes[0][0].set_ylabel("acceleration (g)")
    fig.tight_layout()
    return fig
