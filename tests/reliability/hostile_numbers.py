"""Hostile numbers and time stamps: huge values, NaN and inf, duplicated or
unordered time stamps (see :mod:`hostile_case` for what a :class:`Case` expects).

The expected outcome comes from the formats' rules: a value must be finite
once in SI and physically possible (crashlpm.io.test.PLAUSIBLE_LIMITS: a
sample beyond 1e5 g is refused, naming the file), time must increase
strictly with a finite span, a header field
that is not a finite number is an error where the format needs it (a mass)
and 'not given' where it may be absent (an EV5 speed).
"""

from __future__ import annotations

import math

import numpy as np
from hostile_case import NONFINITE, Case, data_same, huge_strings, pick, records, set_value
from hostile_files import FileSpec, ValidTest, baseline, column_values
from hypothesis import strategies as st

from crashlpm.io.test import PLAUSIBLE_LIMITS


def _time_oracle(t: np.ndarray) -> int | None:
    """The first row that breaks 'strictly increasing, finite span', else None."""
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(1, t.size):
            if not t[k] > t[k - 1] or not math.isfinite(t[k] - t[0]):
                return k
    return None


def _data_value(draw, valid: ValidTest, f: FileSpec, s: str, klass: str) -> Case:
    """Field (row, column) of a data file set to the number ``s``."""
    r = draw(st.integers(0, f.n_rows - 1))
    col = draw(st.integers(0, len(f.columns) - 1))
    data = f.encode(f.with_field(r, col, s))
    what = f"{s[:30]!r} at row {r}, column {col + 1}"
    v = float(s)
    if not math.isfinite(v):
        return Case(klass, f.rel, data, "error_at", f.line_no(r), what=what)
    chan = f.columns[col]
    if chan is not None:
        si = v * f.factors[col]
        if not math.isfinite(si):
            return Case(klass, f.rel, data, "error_at", f.line_no(r), what=what,
                        message="overflows")
        limit = PLAUSIBLE_LIMITS.get(baseline(valid.reader).quantities.get(chan, ""))
        if limit is not None and abs(si) > limit[0]:
            return Case(klass, f.rel, data, "error", what=what,
                        message="the file is corrupt or its unit is wrong")
        expected = column_values(valid.reader, f, col).copy()
        expected[r] = si

        def check(test, loaded):
            np.testing.assert_array_equal(loaded[chan].values, expected)
        return Case(klass, f.rel, data, "read", check=check, table=False,
                    label="value carried exactly", what=what)
    t = column_values(valid.reader, f, col).copy()
    t[r] = v
    bad = _time_oracle(t)
    if bad is not None:
        return Case(klass, f.rel, data, "error_at", f.line_no(bad), what=what)

    def check_time(test, loaded):
        for n in (c for c in f.columns if c is not None):
            np.testing.assert_array_equal(loaded[n].time, t)
    return Case(klass, f.rel, data, "read", check=check_time, table=False,
                label="value carried exactly", what=what)


def _mme_time_base(f: FileSpec, key: str, s: str, klass: str) -> Case:
    i = f.index(key)
    lines = list(f.lines)
    lines[i] = set_value(lines[i], s)
    data, what = f.encode(lines), f"{key} = {s[:30]!r}"
    if key == "Number of samples":
        return Case(klass, f.rel, data, "error_at", i + 1, what=what)
    v = float(s)
    dt, t0 = (v, -5e-3) if key == "Sampling interval" else (1e-4, v)
    if not math.isfinite(v) or (key == "Sampling interval" and v <= 0):
        return Case(klass, f.rel, data, "error_at", i + 1, what=what)
    with np.errstate(over="ignore", invalid="ignore"):
        time = t0 + np.arange(f.n_rows) * dt
        ok = np.isfinite(time).all() and (np.diff(time) > 0).all() and np.isfinite(
            time[-1] - time[0])
    if not ok:
        return Case(klass, f.rel, data, "error_at", f.index("Sampling interval") + 1, what=what)
    chan = f.columns[0]

    def check(test, loaded):
        np.testing.assert_array_equal(loaded[chan].time, time)
    return Case(klass, f.rel, data, "read", check=check, table=False,
                label="time base carried exactly", what=what)


def _ev5_field(draw, valid: ValidTest, f: FileSpec, s: str, klass: str) -> Case:
    which = draw(st.sampled_from(["mass", "speed", "closing", "first", "step", "number"]))
    sect, field = {"mass": ("VEHICLE", 11), "speed": ("VEHICLE", 42), "closing": ("TEST", 15),
                   "first": ("INSTRUMENTATION", 15), "step": ("INSTRUMENTATION", 17),
                   "number": ("INSTRUMENTATION", 2)}[which]
    i = records(f, sect)[0]
    lines = list(f.lines)
    parts = lines[i].split("|")
    parts[field - 1] = s
    lines[i] = "|".join(parts)
    data, what = f.encode(lines), f"{which} (field {field}) = {s[:30]!r}"
    try:
        v = float(s)
    except ValueError:
        v = math.nan
    finite = math.isfinite(v)
    if which == "mass" and not (finite and v > 0):
        return Case(klass, f.rel, data, "error_at", i + 1, what=what)
    if which == "number":
        return Case(klass, f.rel, data, "error_at", i + 1, what=what)

    def check(test, loaded):
        if which == "mass":
            assert test.vehicle(1).mass_kg == v
        elif which == "speed":
            assert test.vehicle(1).speed_mps == (v / 3.6 if finite else None)
        elif which == "closing":
            assert test.closing_speed_mps == (v / 3.6 if finite else None)
        elif which == "step":
            ok = finite and v > 0 and v / 1e6 > 0
            assert test.info(1).dt_s == (v / 1e6 if ok else None)
        else:
            assert test.info(1).n_samples is None or test.info(1).n_samples >= 1
        data_same(valid.reader)(test, loaded)
    label = "value carried exactly" if finite else "taken as not given"
    return Case(klass, f.rel, data, "read", check=check, table=False, label=label, what=what)


def _mme_field(draw, f: FileSpec, s: str, klass: str) -> Case:
    key = draw(st.sampled_from(["Mass test object 1", "Velocity test object 1",
                                "Impact velocity", "Number of test objects"]))
    i = f.index(key)
    lines = list(f.lines)
    lines[i] = set_value(lines[i], s)
    data, what = f.encode(lines), f"{key} = {s[:30]!r}"
    try:
        v = float(s)
    except ValueError:
        v = math.nan
    if key == "Number of test objects" or not math.isfinite(v) or (
            key.startswith("Mass") and v < 0):
        return Case(klass, f.rel, data, "error_at", i + 1, what=what)

    def check(test, loaded):
        if key.startswith("Mass"):
            assert test.vehicle(1).mass_kg == (v if v > 0 else None)
        elif key.startswith("Velocity"):
            assert test.vehicle(1).speed_mps == v
        else:
            assert test.closing_speed_mps == v * (1 / 3.6)  # km/h
    return Case(klass, f.rel, data, "read", check=check, table=False,
                label="value carried exactly", what=what)


@st.composite
def huge_values(draw, valid: ValidTest) -> Case:
    f = pick(draw, valid, ("ev5-channel", "csv", "mme-channel", "ev5-header", "mme", "chn"))
    s = draw(huge_strings())
    k = "huge_values"
    if f.kind == "mme-channel" and draw(st.booleans()):
        key = draw(st.sampled_from(["Sampling interval", "Time of first sample",
                                    "Number of samples"]))
        return _mme_time_base(f, key, s, k)
    if f.is_data:
        return _data_value(draw, valid, f, s, k)
    if f.kind == "ev5-header":
        return _ev5_field(draw, valid, f, s, k)
    if f.kind == "mme":
        return _mme_field(draw, f, s, k)
    i = f.index("Number of channels")
    lines = list(f.lines)
    lines[i] = set_value(lines[i], s)
    return Case(k, f.rel, f.encode(lines), "error_at", i + 1, what=f"channels = {s[:30]!r}")


@st.composite
def nan_inf(draw, valid: ValidTest) -> Case:
    f = pick(draw, valid, ("ev5-channel", "csv", "mme-channel", "ev5-header", "mme"))
    s = draw(st.sampled_from(NONFINITE))
    k = "nan_inf"
    if f.kind == "mme-channel" and draw(st.booleans()):
        key = draw(st.sampled_from(["Sampling interval", "Time of first sample"]))
        return _mme_time_base(f, key, s, k)
    if f.is_data:
        return _data_value(draw, valid, f, s, k)
    if f.kind == "ev5-header":
        return _ev5_field(draw, valid, f, s, k)
    return _mme_field(draw, f, s, k)


@st.composite
def time_stamps(draw, valid: ValidTest) -> Case:
    f = pick(draw, valid, ("ev5-channel", "csv", "mme-channel", "ev5-header", "chn"))
    k = "time_stamps"
    lines = list(f.lines)
    if f.kind in ("ev5-channel", "csv"):
        return _table_time_stamps(draw, valid, f, lines, k)
    if f.kind == "mme-channel":
        return _mme_time_stamps(draw, f, lines, k)
    if f.kind == "ev5-header":
        return _ev5_channel_list(draw, valid, f, lines, k)
    return _chn_channel_list(draw, f, lines, k)


def _table_time_stamps(draw, valid: ValidTest, f, lines: list[str], k: str) -> Case:
    """Data rows repeated, swapped, reversed or shuffled, or a time set back."""
    n = f.n_rows
    rows = [lines[f.line_no(i) - 1] for i in range(n)]
    head = lines[: f.data_start]
    variant = draw(st.sampled_from(["dup", "swap", "same_time", "backwards", "reverse",
                                    "append_block", "shuffle"]))
    t = column_values(valid.reader, f, 0)
    r = draw(st.integers(1, n - 2))
    sep = f.sep
    if variant == "dup":
        rows.insert(r + 1, rows[r])
        bad, msg = r + 1, "repeats"
    elif variant == "swap":
        rows[r], rows[r + 1] = rows[r + 1], rows[r]
        bad, msg = r + 1, "backwards"
    elif variant == "same_time":
        rows[r] = rows[r - 1].split(sep)[0] + sep + rows[r].split(sep, 1)[1]
        bad, msg = r, "repeats"
    elif variant == "backwards":
        delta = draw(st.sampled_from([1e-9, 5e-5, 1e-4, 1.0]))
        rows[r] = repr(float(t[r - 1] - delta)) + sep + rows[r].split(sep, 1)[1]
        bad, msg = r, "backwards"
    elif variant == "reverse":
        rows.reverse()
        bad, msg = 1, "backwards"
    elif variant == "append_block":
        m = draw(st.integers(1, 20))
        rows += rows[r - 1: r - 1 + m]
        bad, msg = n, None
    else:
        perm = draw(st.permutations(range(n)))
        rows = [rows[p] for p in perm]
        bad = _time_oracle(np.asarray(t)[list(perm)])
        msg = None
        if bad is None:
            return Case(k, f.rel, f.encode(head + rows), "same", what="shuffled: identity")
    return Case(k, f.rel, f.encode(head + rows), "error_at", f.data_start + bad + 1,
                message=msg, what=f"{variant} at row {r}")


def _mme_time_stamps(draw, f, lines: list[str], k: str) -> Case:
    """An ISO-MME channel's time base: a bad interval or sample count, or given twice."""
    variant = draw(st.sampled_from(["interval", "dup_interval", "dup_t0", "nsamples"]))
    if variant == "interval":
        s = draw(st.sampled_from(["0", "0.0", "-1.000000E-04", "-0", "-5e-4", "0E+00"]))
        return _mme_time_base(f, "Sampling interval", s, k)
    if variant == "nsamples":
        s = str(draw(st.sampled_from([349, 351, 0, 1, 700, 35])))
        return _mme_time_base(f, "Number of samples", s, k)
    key, values, same = (("Sampling interval", ["2.000000E-04", "1e-4", "0.0001", "5E-05"],
                          1e-4) if variant == "dup_interval" else
                         ("Time of first sample", ["-5.000000E-03", "0.0", "-1e-2",
                                                   "-0.005"], -5e-3))
    value = draw(st.sampled_from(values))
    at = draw(st.integers(0, f.data_start))
    orig = f.index(key)
    lines.insert(at, f"{key:<28}:{value}")
    what = f"{key} given twice ({value})"
    if float(value) == same:
        return Case(k, f.rel, f.encode(lines), "same", what=what)
    second = max(at, orig + (1 if at <= orig else 0)) + 1
    return Case(k, f.rel, f.encode(lines), "error_at", second, what=what,
                message="given twice")


def _ev5_channel_list(draw, valid: ValidTest, f, lines: list[str], k: str) -> Case:
    """An EV5 header's channel or vehicle line given twice, or two channel lines swapped."""
    variant = draw(st.sampled_from(["dup_channel", "dup_vehicle", "swap_channels"]))
    inst = records(f, "INSTRUMENTATION")
    if variant == "swap_channels":
        a, b = draw(st.permutations(inst))[:2]
        lines[a], lines[b] = lines[b], lines[a]
        order = [int(lines[i].split("|")[1]) for i in inst]

        def check(test, loaded):
            assert [c.number for c in test.channels] == order
            data_same(valid.reader)(test, loaded)
        return Case(k, f.rel, f.encode(lines), "read", check=check, table=False,
                    label="channel data unchanged", what="two channel lines swapped")
    src = draw(st.sampled_from(inst)) if variant == "dup_channel" else records(
        f, "VEHICLE")[0]
    end = inst[-1] if variant == "dup_channel" else src
    at = draw(st.integers(src + 1, end + 1))
    lines.insert(at, lines[src])
    return Case(k, f.rel, f.encode(lines), "error_at", at + 1, message="listed twice",
                what=f"{variant} of line {src + 1}")


def _chn_channel_list(draw, f, lines: list[str], k: str) -> Case:
    """An ISO-MME channel list with two names swapped or one given twice."""
    names = [i for i, s in enumerate(lines) if s.startswith("Name of channel")]
    if draw(st.booleans()):
        a, b = draw(st.permutations(names))[:2]
        lines[a], lines[b] = lines[b], lines[a]
        return Case(k, f.rel, f.encode(lines), "same", what="two channel names swapped")
    src = draw(st.sampled_from(names))
    at = draw(st.integers(src + 1, len(lines)))
    lines.insert(at, lines[src])
    return Case(k, f.rel, f.encode(lines), "error_at", at + 1, message="listed twice",
                what=f"line {src + 1} given twice")
