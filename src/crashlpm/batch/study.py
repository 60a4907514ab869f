"""Parameter studies: the sample of speeds and masses, and the response-surface plot.

A study runs one calibrated model over many impact speeds and masses: a
full grid (every speed at every mass), a uniform random sample or a Latin
hypercube (:class:`scipy.stats.qmc.LatinHypercube`, which covers the
rectangle evenly with few points). Its points go into the catalog's
``study_points`` table; :func:`plot_surface` draws a metric over the
(speed, mass) plane.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..metricspec import METRIC_KEYS, METRICS, MK

__all__ = ["study_points", "plot_surface", "METRIC_LABELS"]

#: axis labels of the metrics a study may plot (the declared ones, and the model's crush)
METRIC_LABELS = {
    **{k: (f"{METRICS[k].label} ({METRICS[k].unit})" if METRICS[k].unit != "-"
           else METRICS[k].label)
       for k in (*METRIC_KEYS, MK.restitution)},
    "model_crush_m": "largest crush coordinate (m)",
}


def _axis_values(axis: dict, default_n: int) -> np.ndarray:
    if "values" in axis:
        return np.asarray(axis["values"], dtype=float)
    return np.linspace(axis["min"], axis["max"], int(axis.get("n", default_n)))


#: how messages name each kind of sample, article included
_SAMPLE_NAMES = {"random": "a random", "lhs": "a Latin-hypercube (lhs)"}


def study_points(speeds: dict, masses: dict | None, *, sample: str = "grid",
                 n: int | None = None, seed: int = 0) -> list[tuple[float | None, float]]:
    """The ``(mass_kg, speed_kmh)`` runs of a study.

    Parameters
    ----------
    speeds, masses : dict
        ``{"values": [...]}`` or ``{"min", "max"[, "n"]}`` (km/h, kg).
        ``masses`` None: the fit's mass (the mass of each point is None).
    sample : {"grid", "random", "lhs"}
        ``grid``: every speed at every mass (mass-major; ``n`` per axis
        defaults to 9 speeds and 5 masses). ``random``: ``n`` points
        uniform over the rectangle ``[min, max]``. ``lhs``: ``n`` points of
        a Latin hypercube over it.
    n : int
        Number of points of a random or Latin-hypercube sample.
    seed : int
        Seed of the random and Latin-hypercube samples.

    Raises
    ------
    ValueError
        A sampled axis given as a list, or a missing or bad ``n``.
    """
    if sample == "grid":
        if n is not None:
            raise ValueError("n is for random and lhs samples; a grid takes n per axis "
                             "(speeds_kmh = {min, max, n})")
        vs = _axis_values(speeds, 9)
        ms = [None] if masses is None else _axis_values(masses, 5)
        return [(None if m is None else float(m), float(v)) for m in ms for v in vs]
    kind = _SAMPLE_NAMES.get(sample, f"a {sample!r}")
    if n is None or n < 1:
        raise ValueError(f"{kind} sample needs n, the number of points (at least 1)")
    axes = [("speeds_kmh", speeds)] + ([("masses_kg", masses)] if masses is not None else [])
    for name, ax in axes:
        if "values" in ax:
            raise ValueError(f"{kind} sample needs {name} as {{min = .., max = ..}}")
        if "n" in ax:
            raise ValueError(f"{name}: n per axis is for grids; {kind} sample takes n "
                             "points in all")
    lo = np.array([ax["min"] for _, ax in axes])
    hi = np.array([ax["max"] for _, ax in axes])
    if sample == "random":
        u = np.random.default_rng(seed).random((n, len(axes)))
    else:
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(axes), seed=seed).random(n)
    x = lo + u * (hi - lo)
    if masses is None:
        return [(None, float(v)) for v in x[:, 0]]
    return [(float(m), float(v)) for v, m in x]


def plot_surface(points: Sequence[dict[str, Any]], *, metric: str, title: str,
                 fmt: str = "png", calibration: tuple[float, float] | None = None) -> bytes:
    """The response surface of ``metric`` over speed and mass, as image bytes.

    ``points`` are the catalog's study rows (``speed_kmh``, ``mass_kg``
    and the metric). A grid is drawn with filled contours on the grid
    itself; a scattered sample with contours of its Delaunay triangulation
    and the sample points on top; a study of one mass as a curve. Points
    whose run diverged (metric null) are marked with crosses, and the
    calibration test's ``(speed_kmh, mass_kg)`` with a star.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    v = np.array([p["speed_kmh"] for p in points], dtype=float)
    m = np.array([p["mass_kg"] for p in points], dtype=float)
    z = np.array([_num(p.get(metric)) for p in points], dtype=float)
    ok = np.isfinite(z)
    label = METRIC_LABELS.get(metric, metric)
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    masses = np.unique(m)
    if masses.size == 1:
        order = np.argsort(v)
        ax.plot(v[order], z[order], "o-")
        ax.set_xlabel("impact speed (km/h)")
        ax.set_ylabel(label)
        if calibration is not None:
            ax.axvline(calibration[0], color="0.5", ls="--", lw=0.8, label="calibration speed")
            ax.legend(loc="upper left")
        ax.set_title(f"{title}: {masses[0]:g} kg")
    else:
        speeds = np.unique(v)
        grid = masses.size * speeds.size == v.size and ok.all() and _is_grid(v, m, speeds, masses)
        if grid:
            Z = np.full((masses.size, speeds.size), math.nan)
            Z[np.searchsorted(masses, m), np.searchsorted(speeds, v)] = z
            cs = ax.contourf(speeds, masses, Z, levels=12, cmap="viridis")
            ax.contour(speeds, masses, Z, levels=cs.levels, colors="k", linewidths=0.4)
            ax.plot(v, m, "k.", ms=2)
        elif ok.sum() >= 3:
            cs = ax.tricontourf(v[ok], m[ok], z[ok], levels=12, cmap="viridis")
            ax.plot(v[ok], m[ok], "k.", ms=3)
        else:
            cs = ax.scatter(v[ok], m[ok], c=z[ok], cmap="viridis")
        fig.colorbar(cs, ax=ax, label=label)
        if (~ok).any():
            ax.plot(v[~ok], m[~ok], "rx", ms=6, label="diverged")
        if calibration is not None:
            ax.plot(*calibration, "*", color="w", mec="k", ms=14, label="calibration test")
        if (~ok).any() or calibration is not None:
            ax.legend(loc="upper left")
        ax.set_xlabel("impact speed (km/h)")
        ax.set_ylabel("mass (kg)")
        ax.set_title(title)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=120)
    plt.close("all")
    return buf.getvalue()


def _is_grid(v, m, speeds, masses) -> bool:
    pairs = set(zip(np.searchsorted(masses, m).tolist(), np.searchsorted(speeds, v).tolist()))
    return len(pairs) == v.size


def _num(x) -> float:
    return math.nan if x is None else float(x)
