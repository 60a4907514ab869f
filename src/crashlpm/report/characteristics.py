"""The characteristics figures of a report: what the calibrated element is, as the
model runs it (a Kelvin model's stiffness and damping lines; a front structure's
crush force at several crush rates, its unloading and its rate factor)."""

from __future__ import annotations

from .figures import _legend, _plt
from .style import PALETTE

__all__ = ["characteristics_figure", "front_characteristics_figure"]


def characteristics_figure(x, k, v, c, *, x_end=None, v_end=None, rule=None):
    """Stiffness k(x) (N/m) and damping c(v) (N*s/m) of the calibrated element, as
    the model runs them (beyond the lines' ends: under ``rule``, named in the legend)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
    lab = "model" if rule is None else f"model, as run ({rule} beyond the end)"
    a1.plot(x, k, lw=1.6, color=PALETTE["model"], label=lab)
    a2.plot(v, c, lw=1.6, color=PALETTE["model"], label=lab)
    if x_end is not None:
        a1.axvline(x_end, color=PALETTE["line_end"], ls=":", lw=1.4,
                   label=f"end of the calibrated line: {x_end:.4g} m", gid="line-end")
    if v_end is not None:
        a2.axvline(v_end, color=PALETTE["line_end"], ls=":", lw=1.4,
                   label=f"end of the calibrated line: {v_end:.4g} m/s", gid="line-end")
    a1.set_xlabel("crush x (m)")
    a1.set_ylabel("stiffness k(x) (N/m)")
    a2.set_xlabel("crush speed v (m/s)")
    a2.set_ylabel("damping c(v) (N*s/m)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        _legend(ax, loc="lower right")
    fig.tight_layout()
    return fig


def front_characteristics_figure(ch):
    """A front structure's own characteristics: its crush force against crush,
    quasi-static and at a few crush rates, with the unloading curve from the
    calibration run's largest crush to its permanent set (left); the rate factor
    of its Cowper-Symonds law and its viscous force against crush rate (right).

    ``ch``: :func:`crashlpm.report.fitdata.front_characteristics`.
    """
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.6))
    a1.plot(ch["x"], ch["force"], lw=1.8, color=PALETTE["model"],
            label="crush force Fs(x), quasi-static", gid="model-line")
    for (v, f), col in zip(ch["rates"], (PALETTE["prediction"], PALETTE["calibration"],
                                         PALETTE["model2"])):
        a1.plot(ch["x"], f, lw=1.2, ls="--", color=col,
                label=f"loading at crush rate {v:.3g} m/s", gid="rate-line")
    xu, fu = ch["unload"]
    a1.plot(xu, fu, lw=1.6, color=PALETTE["line_end"],
            label=f"unloading from {ch['max_crush_m']:.3g} m to the set "
                  f"{ch['permanent_m']:.3g} m", gid="unloading-line")
    if ch.get("static_crush_m") is not None:
        a1.axvline(ch["static_crush_m"], color=PALETTE["test"], ls=":", lw=1.3,
                   label=f"measured static crush {ch['static_crush_m']:.3g} m")
    a1.set_xlabel("crush x (m)")
    a1.set_ylabel("force (N)")
    a2.plot(ch["v"], ch["factor"], lw=1.6, color=PALETTE["model"],
            label=f"rate factor ({ch.get('rate_law') or 'rate-free'})")
    a2.set_xlabel("crush rate v (m/s)")
    a2.set_ylabel("rate factor on Fs, -")
    if ch.get("viscous") is not None:
        ax = a2.twinx()
        ax.plot(ch["v"], ch["viscous"], lw=1.3, ls="--", color=PALETTE["prediction"],
                label="viscous force c v")
        ax.set_ylabel("viscous force (N)")
        h1, l1 = a2.get_legend_handles_labels()
        h2, l2 = ax.get_legend_handles_labels()
        a2.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")
    else:
        _legend(a2, loc="upper left")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    _legend(a1, loc="upper left")
    fig.tight_layout()
    return fig
