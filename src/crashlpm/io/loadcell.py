"""A load-cell barrier read as the test's total barrier force.

A load-cell wall (NHTSA's, vehicle 0 of an EV5 test: rows A to K by columns
01 to 16 of cells, each with a force normal to the wall and two moments) measures
what the car's front pushes on the barrier, the quantity a front-structure
model's force-crush curve is. Its total is the sum of the cells' normal
forces. Three pitfalls of real files decide how cells are chosen:

- a cell is a force by its **measured quantity and unit** (EV5 ``NWT``,
  newtons), never by its axis code alone: NHTSA test 10146 labels channel 109,
  a moment in N m, with the force axis ``XG``;
- a cell that failed says so in the header's description (``No valid
  data``); its file holds noise, so it is left out and named;
- a cell listed without a file is left out and named.

Each cell's pre-trigger mean (t < 0) is removed, as for accelerometers,
before the sum. NHTSA's cells read the wall's push on the car along the
car's x axis, negative in compression; the total is given positive in
compression (its sign taken from its impulse after contact). The sum is filtered at CFC 60, the class SAE J211-1 gives
barrier face forces, unless another class is asked for.

:func:`barrier_force` gives the total as a :class:`BarrierForce`;
:func:`with_barrier_force` adds it to a test's channel table as channel 0
(code :data:`BARRIER_CODE`), so that ``test.channel("BARRIER_FX")`` loads it
like any channel. The EV5 reader does that for every test with a load-cell
barrier.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ChannelError, InputError
from ..signals.checks import uniform_step
from ..signals.conditioning import remove_bias
from ..signals.filters import cfc_filter
from .test import Channel, ChannelInfo, CrashTest

__all__ = ["BarrierForce", "BARRIER_CODE", "BARRIER_CFC", "barrier_cells", "barrier_force",
           "with_barrier_force"]

#: channel code (and name key) of the summed barrier force in a test's channel table
BARRIER_CODE = "BARRIER_FX"
#: SAE J211-1's channel class for barrier face forces
BARRIER_CFC = 60
#: what a header's description says of a cell that failed
_FAILED = ("no valid data",)


@dataclass(frozen=True)
class BarrierForce:
    """The total force of a load-cell barrier.

    Attributes
    ----------
    time : ndarray
        Sample times, s (the cells' common span).
    force_n : ndarray
        Sum of the cells' normal forces, N, positive in compression (the
        car pushing on the wall), bias removed, filtered at ``cfc``.
    cells : tuple of int
        Channels summed.
    failed : tuple of (int, str)
        Force cells left out: the channel and why (failed in the test,
        no file).
    not_forces : tuple of (int, str)
        Barrier channels with a force axis code that are not forces by
        their unit (left out; channel 109 of NHTSA test 10146).
    cfc : int or None
        Filter class of the sum (None: unfiltered).
    """

    time: np.ndarray
    force_n: np.ndarray
    cells: tuple[int, ...]
    failed: tuple[tuple[int, str], ...] = ()
    not_forces: tuple[tuple[int, str], ...] = ()
    cfc: int | None = BARRIER_CFC

    @property
    def peak_n(self) -> float:
        """Largest total force, N."""
        return float(np.max(self.force_n))

    def notes(self) -> list[str]:
        """One line per group of cells left out, for warnings."""
        out = []
        if self.failed:
            out.append(f"barrier: {len(self.failed)} force cell(s) left out: " + "; ".join(
                f"channel {n} ({why})" for n, why in self.failed))
        if self.not_forces:
            out.append("barrier: " + "; ".join(f"channel {n} {why}" for n, why in
                                               self.not_forces))
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"t_s": self.time.tolist(), "force_n": self.force_n.tolist(),
                "cells": list(self.cells), "failed": [list(x) for x in self.failed],
                "not_forces": [list(x) for x in self.not_forces], "cfc": self.cfc,
                "peak_n": self.peak_n}


#: the fewest samples of a cell that takes part in the sum (a filter needs 3)
MIN_SAMPLES = 3
#: a cell whose record spans less than this share of the longest one is left out
SHORT = 0.5
#: the fewest usable force cells that make a load-cell wall, whose total force the test
#: gains as a channel of its own (one cell is its own channel already)
WALL_CELLS = 2


def _is_force_axis(info: ChannelInfo) -> bool:
    return info.axis.strip().upper().startswith("X")


def barrier_cells(test: CrashTest, *, vehicle: int = 0
                  ) -> tuple[list[ChannelInfo], list[tuple[int, str]], list[tuple[int, str]]]:
    """The barrier's normal-force cells: ``(usable, failed, not_forces)``.

    ``usable`` are load cells (sensor ``LC``) of test object ``vehicle`` whose
    quantity is a force in N along x (normal to the wall), with a file and
    not marked failed; ``failed`` the force cells marked failed or without a
    file, with why; ``not_forces`` the cells with an x axis code whose unit
    is not a force (a moment labelled with a force axis).
    """
    usable, failed, not_forces = [], [], []
    for info in test.channels:
        if info.vehicle != vehicle or info.sensor.strip().upper() != "LC" \
                or info.number == 0 or not _is_force_axis(info):
            continue
        if info.quantity != "force" or info.unit != "N":
            not_forces.append((info.number, f"is labelled with the force axis {info.axis} but "
                               f"measures {info.quantity} in {info.source_unit or info.unit}"))
            continue
        low = info.name.casefold()
        if any(word in low for word in _FAILED):
            failed.append((info.number, "marked 'No valid data' in the header"))
        elif not info.present:
            failed.append((info.number, "no data file"))
        else:
            usable.append(info)
    return usable, failed, not_forces


def barrier_force(test: CrashTest, *, vehicle: int = 0,
                  cfc: int | None = BARRIER_CFC) -> BarrierForce:
    """The total force of the test's load-cell barrier (see the module docstring).

    Parameters
    ----------
    test : CrashTest
    vehicle : int
        Test object of the barrier (0 in NHTSA files).
    cfc : int or None
        Filter class of the sum (default 60, SAE J211-1's for barrier
        forces; None leaves it unfiltered).

    Raises
    ------
    ChannelError
        when the test has no usable force cell, naming the test and what
        was left out.
    """
    usable, failed, not_forces = barrier_cells(test, vehicle=vehicle)
    if not usable:
        why = f" ({len(failed)} failed or missing)" if failed else ""
        raise ChannelError(f"{test.source}: no load-cell barrier force: no usable force cell "
                           f"of test object {vehicle}{why}")
    channels = []
    failed = list(failed)
    for info in usable:  # a cell whose record the sum cannot take is left out and named
        ch = test.channel(info.number)
        try:
            uniform_step(ch.time, name="its record")
        except InputError as exc:
            failed.append((info.number, str(exc)))
            continue
        channels.append(ch)
    spans = [float(ch.time[-1]) - float(ch.time[0]) for ch in channels]
    longest = max(spans, default=0.0)
    for ch, span in zip(list(channels), spans):
        if ch.n < MIN_SAMPLES or span < SHORT * longest:
            failed.append((ch.info.number, f"its record spans {span:.6g} s of the others' "
                           f"{longest:.6g} s"))
            channels.remove(ch)
    if not channels:
        raise ChannelError(f"{test.source}: no load-cell barrier force: no force cell of "
                           f"test object {vehicle} has a record the sum can take "
                           f"({'; '.join(f'channel {n}: {why}' for n, why in failed)})")
    t0 = max(float(ch.time[0]) for ch in channels)
    t1 = min(float(ch.time[-1]) for ch in channels)
    base = min(channels, key=lambda ch: ch.n)
    t = base.time[(base.time >= t0 - 1e-12) & (base.time <= t1 + 1e-12)]
    total = np.zeros(t.size)
    for ch in channels:
        y, _bias = remove_bias(ch.time, ch.values)
        same = ch.n == t.size and np.array_equal(ch.time, t)
        total += y if same else np.interp(t, ch.time, y)
    # NHTSA's cells read the wall's push on the car along the car's x: negative in
    # compression. The total is turned so that compression is positive, whatever
    # the lab's convention, by the sign of its impulse after contact
    after = t >= 0
    if after.any() and float(np.trapezoid(total[after], t[after])) < 0:
        total = -total
    if cfc is not None:
        total = cfc_filter(total, cfc=cfc, time=t)
    return BarrierForce(time=np.asarray(t, float), force_n=total,
                        cells=tuple(ch.info.number for ch in channels), failed=tuple(failed),
                        not_forces=tuple(not_forces), cfc=cfc)


def with_barrier_force(test: CrashTest, *, vehicle: int = 0) -> CrashTest:
    """``test`` with the barrier's total force as channel 0 (code
    :data:`BARRIER_CODE`), loaded on demand by :func:`barrier_force`; the test
    as it is when it has fewer than :data:`WALL_CELLS` usable force cells. The cells left out are
    warnings of the test."""
    usable, failed, not_forces = barrier_cells(test, vehicle=vehicle)
    if len(usable) < WALL_CELLS or any(c.number == 0 for c in test.channels):
        return test
    first = usable[0]
    info = ChannelInfo(
        number=0, name=f"BARRIER TOTAL FORCE X (sum of {len(usable)} Fx cells)",
        quantity="force", unit="N", source_unit="N", vehicle=vehicle,
        location="BARRIER", axis="XG", sensor="LC", position="NA", code=BARRIER_CODE,
        cfc=BARRIER_CFC, file=first.file, n_samples=first.n_samples, dt_s=first.dt_s,
        t_start_s=first.t_start_s, t_end_s=first.t_end_s)
    own = test._loader

    def load(i: ChannelInfo) -> Channel:
        if i.number == 0 and i.code == BARRIER_CODE:
            bf = barrier_force(test, vehicle=vehicle)
            return Channel(info=info, time=bf.time, values=bf.force_n)
        assert own is not None
        return own(i)

    notes = BarrierForce(np.zeros(1), np.zeros(1), (), tuple(failed), tuple(not_forces)).notes()
    return dataclasses.replace(test, channels=test.channels + (info,),
                               warnings=test.warnings + tuple(notes), _loader=load,
                               _cache=test._cache)
