"""Time histories out: CSV and ISO-MME files of a pulse or a simulation.

The subcommands call one function each (``write_pulse_csv`` from
``metrics --csv``, ``add_series_options``/``write_series`` from
``simulate`` and ``predict``), so their own code stays as it is.
Every file is written atomically (:mod:`crashlpm.io.atomic`).
"""

from __future__ import annotations

import csv
import io as _io
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported by the writers, not while the parser is built
    import numpy as np

__all__ = ["write_pulse_csv", "pulse_csv_text", "columns_csv_text", "add_series_options",
           "check_series_options", "simulation_columns", "simulation_channels",
           "write_simulation", "write_prediction_pulses", "simulation_header"]


def columns_csv_text(columns: dict[str, Sequence[float]], *, header: str | None = None) -> str:
    """CSV text of named columns of equal length (full precision; NaN empty), after
    ``header``, a ``# crashlpm:`` comment line (:func:`crashlpm.io.csvtest.header_line`)."""
    import numpy as np

    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    n = arrays[0].size if arrays else 0
    if any(a.size != n for a in arrays):
        raise ValueError("columns of different lengths")
    buf = _io.StringIO()
    if header:
        buf.write(header + "\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in zip(*arrays):
        w.writerow(["" if not np.isfinite(v) else repr(float(v)) for v in row])
    return buf.getvalue()


def pulse_csv_text(pulse, *, mass_kg: float | None = None) -> str:
    """CSV of a conditioned pulse: ``t_s`` from contact, ``a_mps2``, ``v_mps``, ``x_m``,
    after a ``# crashlpm:`` line with the impact speed (and ``mass_kg``), so that it
    reads back as a test with no options."""
    from ..io.csvtest import header_line
    from ..units import mps_to_kmh

    k = pulse.kinematics
    head = header_line(mass_kg=None if mass_kg is None else float(mass_kg),
                       speed_kmh=mps_to_kmh(pulse.speed_mps))
    return columns_csv_text({"t_s": k.t, "a_mps2": k.a, "v_mps": k.v, "x_m": k.x},
                            header=head)


def write_pulse_csv(path: str, pulse, *, mass_kg: float | None = None) -> None:
    """Write :func:`pulse_csv_text` atomically."""
    from ..io import write_text_atomic

    write_text_atomic(path, pulse_csv_text(pulse, mass_kg=mass_kg))


def simulation_header(res) -> str:
    """The ``# crashlpm:`` line of a simulation's CSV: the model, the first body's mass
    and impact speed, a second body's mass (and, for two vehicles, its speed towards
    the first)."""
    from ..io.csvtest import header_line
    from ..units import mps_to_kmh

    b = res.bodies
    two = len(b) > 1 and b[1].name == "target"
    return header_line(model=res.model, mass_kg=float(b[0].mass_kg),
                       speed_kmh=mps_to_kmh(b[0].speed_mps),
                       mass2_kg=float(b[1].mass_kg) if len(b) > 1 else None,
                       speed2_kmh=mps_to_kmh(b[1].speed_mps) if two else None)


# -- simulations ---------------------------------------------------------------
#: ISO-MME test object, position, main location and fine locations of a body
_BODY_CODES = {
    "vehicle": ("1", "0", "VEHC", "CG0000"),
    "bullet": ("1", "0", "VEHC", "CG0000"),
    "target": ("2", "0", "VEHC", "CG0000"),
    "chassis": ("1", "0", "VEHC", "CG0000"),
    "compartment": ("1", "0", "VEHC", "PC0000"),
    "occupant": ("1", "1", "CHST", "0000H3"),
    "body": ("1", "0", "VEHC", "CG0000"),
    "engine": ("1", "0", "ENGN", "000000"),
}
_QUANTITIES = (("x_m", "DS", "displacement"), ("v_mps", "VE", "velocity"),
               ("a_mps2", "AC", "acceleration"), ("force_n", "FO", "force"))


def add_series_options(p, *, predict: bool = False) -> None:
    """``--csv``/``--isomme`` (simulate) or ``--pulses``/``--format`` (predict)."""
    if predict:
        p.add_argument("--pulses", metavar="DIR",
                       help="write each row's time histories into DIR, one file (CSV) or "
                       "one ISO-MME test folder per row")
        p.add_argument("--format", choices=("csv", "isomme"), default="csv",
                       help="format of --pulses: csv (default) or isomme")
        return
    p.add_argument("--csv", metavar="OUT.csv",
                   help="write the time histories: t_s and, per body, x_m, v_mps, a_mps2, "
                   "force_n (and the barrier force where there is one)")
    p.add_argument("--isomme", metavar="DIR",
                   help="write the time histories as an ISO-MME test folder (ISO/TS 13499)")


def check_series_options(args) -> None:
    """Refuse unwritable output paths before any work is done."""
    from .common import check_output

    if getattr(args, "csv", None) and getattr(args, "pulses", "absent") == "absent":
        check_output(args.csv, option="--csv")
    if getattr(args, "isomme", None):
        check_output(args.isomme, option="--isomme", folder=True)
    if getattr(args, "pulses", None):
        check_output(args.pulses, option="--pulses", folder=True)


def _barrier(res):
    """``(t, force)`` of the barrier where the result has one, else None."""
    import numpy as np

    bar = getattr(res, "barrier", None)
    if callable(bar):
        bar = bar()
    if bar is None:
        return None
    get = bar.get if isinstance(bar, dict) else (lambda k, d=None: getattr(bar, k, d))
    force = get("force_n") if get("force_n") is not None else get("force")
    if force is None:
        return None
    return np.asarray(force, dtype=float)


def simulation_columns(res) -> dict[str, np.ndarray]:
    """Named columns of a simulation: ``t_s``, ``<body>_x_m``, ... ``barrier_force_n``."""
    import numpy as np

    cols: dict[str, np.ndarray] = {"t_s": np.asarray(res.t, dtype=float)}
    single = len(res.bodies) == 1
    for b in res.bodies:
        d = b.to_dict()
        for key, _, _ in _QUANTITIES:
            cols[key if single else f"{b.name}_{key}"] = np.asarray(d[key], dtype=float)
    bar = _barrier(res)
    if bar is not None and bar.size == cols["t_s"].size:
        cols["barrier_force_n"] = bar
    return cols


def simulation_channels(res):
    """ISO-MME channels of a simulation: displacement, velocity, acceleration
    and force of each body, the barrier force where there is one."""
    import numpy as np

    from ..io.isomme_write import IsoChannel, channel_code

    t = np.asarray(res.t, dtype=float)
    dt = float(res.dt_s)
    out = []
    used = set()
    for b in res.bodies:
        obj, pos, loc, fine = _BODY_CODES.get(b.name, ("1", "0", "VEHC", "CG0000"))
        d = b.to_dict()
        for key, dim, what in _QUANTITIES:
            code = channel_code(test_object=obj, position=pos, location=loc, fine=fine,
                                dimension=dim)
            while code in used:  # two bodies on one location: number the fine location
                fine = fine[:4] + f"{int(fine[4:]) + 1:02d}" if fine[4:].isdigit() else "000001"
                code = channel_code(test_object=obj, position=pos, location=loc, fine=fine,
                                    dimension=dim)
            used.add(code)
            out.append(IsoChannel(code=code, name=f"{b.name} {what} (model)",
                                  values=np.asarray(d[key], dtype=float), dt_s=dt,
                                  t0_s=float(t[0])))
    bar = _barrier(res)
    if bar is not None and bar.size == t.size:
        out.append(IsoChannel(code=channel_code(test_object=0, location="BARR", dimension="FO"),
                              name="barrier force (model)", values=bar, dt_s=dt,
                              t0_s=float(t[0])))
    return out


def closing_speed_mps(res) -> float:
    """The speed at which the bodies meet what stops them: the first body's impact
    speed, plus a target's own speed towards the bullet (two vehicles)."""
    b = res.bodies
    v = float(b[0].speed_mps)
    if len(b) > 1 and b[1].name == "target":
        v += float(b[1].speed_mps)
    return v


def _fields(res, masses: dict) -> dict:
    fields = {"Title": f"crashlpm {res.model} simulation"}
    for i, b in enumerate(res.bodies, start=1):
        fields[f"Name of test object {i}"] = b.name
        fields[f"Mass test object {i}"] = f"{b.mass_kg:.6g}"
        fields[f"Velocity test object {i}"] = f"{b.speed_mps:.9g}"
    fields["Number of test objects"] = len(res.bodies)
    return fields


def write_simulation(args, res, *, test_number: str = "CLPMSIM") -> list[str]:
    """Write ``--csv``/``--isomme`` of a simulation; what was written, as lines."""
    from ..io import write_text_atomic
    from ..io.isomme_write import write_isomme

    done = []
    if getattr(args, "csv", None):
        write_text_atomic(args.csv, columns_csv_text(simulation_columns(res),
                                                     header=simulation_header(res)))
        done.append(f"time histories written to {args.csv}")
    if getattr(args, "isomme", None):
        mme = write_isomme(args.isomme, test_number, simulation_channels(res),
                           fields=_fields(res, {}),
                           comments=[f"parameters {res.parameters}"],
                           impact_speed_mps=closing_speed_mps(res))
        done.append(f"ISO-MME test written to {mme.parent}")
    return done


def write_prediction_pulses(args, pred) -> list[str]:
    """Write ``--pulses DIR``: one CSV file or ISO-MME folder per prediction row."""
    from pathlib import Path

    from ..io import write_text_atomic
    from ..io.atomic import output_journal
    from ..io.isomme_write import isomme_texts

    if not getattr(args, "pulses", None) or pred.batch is None:
        return []
    base = Path(args.pulses)
    texts: dict[Path, str] = {}
    for j, row in enumerate(pred.rows):
        res = pred.batch.result(j)
        stem = f"{row.speed_kmh:g}kmh_{row.mass_kg:g}kg".replace(".", "p")
        if args.format == "isomme":
            files = isomme_texts("CLPM" + stem.replace("_", ""), simulation_channels(res),
                                 fields=_fields(res, {}),
                                 comments=[f"{pred.model} predicted from {pred.source}"],
                                 impact_speed_mps=closing_speed_mps(res))
            texts.update({base / stem / rel: text for rel, text in files.items()})
        else:
            texts[base / f"{stem}.csv"] = columns_csv_text(simulation_columns(res),
                                                           header=simulation_header(res))
    names = sorted({p.relative_to(base).parts[0] for p in texts})
    with output_journal(list(texts), defer=True):  # all rows or none
        for path, text in texts.items():
            write_text_atomic(path, text)
    return [f"{len(names)} time histories written to {base} ({args.format})"]
