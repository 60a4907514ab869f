"""Hostile text structure: random bytes, truncation, wrong separators, extra
columns, empty lines, non-UTF-8 text; with :mod:`hostile_numbers`, the
:data:`STRATEGIES` of every class (see :mod:`hostile_case` for what a
:class:`Case` expects).
"""

from __future__ import annotations

import numpy as np
from hostile_case import (
    BAD_UTF8,
    BLANKS,
    CP1252,
    LATIN,
    WIDE,
    Case,
    data_same,
    names_same,
    records,
    section_of,
)
from hostile_files import FileSpec, G, ValidTest, baseline
from hostile_numbers import huge_values, nan_inf, time_stamps
from hypothesis import strategies as st

CLASSES = ("random_bytes", "truncated", "wrong_separators", "extra_columns", "huge_values",
           "nan_inf", "empty_lines", "non_utf8", "time_stamps")


@st.composite
def random_bytes(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    data = draw(st.one_of(
        st.binary(max_size=400),
        st.text(max_size=300).map(lambda s: s.encode("utf-8")),
        st.binary(min_size=1, max_size=64).map(lambda b: f.encode()[:300] + b),
    ))
    return Case("random_bytes", f.rel, data, "either", what=f"{len(data)} random bytes")


@st.composite
def truncated(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    raw = f.encode()
    k = draw(st.integers(0, len(raw) - 1))
    check, label = None, "sane"
    if f.is_data:
        check, label = _prefix(valid.reader, f), "a prefix of the original samples"
    return Case("truncated", f.rel, raw[:k], "either", check=check, label=label,
                what=f"cut at byte {k} of {len(raw)}")


def _prefix(reader: str, f: FileSpec):
    def check(test, loaded):
        for n in (c for c in f.columns if c is not None):
            t0, y0 = baseline(reader).channels[n]
            t, y = loaded[n].time, loaded[n].values
            assert t.size <= t0.size
            np.testing.assert_array_equal(t[:-1], t0[: t.size - 1])
            np.testing.assert_array_equal(y[:-1], y0[: t.size - 1])
    return check


@st.composite
def wrong_separators(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    lines = list(f.lines)
    if f.kind in ("ev5-channel", "csv", "mme-channel"):
        return _data_separators(draw, valid, f, lines)
    if f.kind == "ev5-header":
        return _ev5_header_separators(draw, valid, f, lines)
    if f.kind == "mme":
        return _mme_separators(draw, f, lines)
    return _chn_separators(draw, valid, f, lines)


def _data_separators(draw, valid: ValidTest, f, lines: list[str]) -> Case:
    """A data file's separator or decimal mark changed, from a row on or everywhere."""
    k = "wrong_separators"
    rows = range(f.n_rows)
    r = draw(st.one_of(st.just(0), st.integers(0, f.n_rows - 1)))
    variants = {"ev5-channel": ["sep", "decimal_comma"],
                "csv": ["uniform", "rows", "decimal_comma", "euro"],
                "mme-channel": ["decimal_comma", "colon"]}[f.kind]
    variant = draw(st.sampled_from(variants))
    data_lines = [f.line_no(i) - 1 for i in rows if i >= r]
    if variant == "sep":
        new = draw(st.sampled_from([",", ";", "|", ", ", " ", "   ", " \t ", "\t\t"]))
        for i in data_lines:
            lines[i] = lines[i].replace("\t", new)
        if not new.strip():
            return Case(k, f.rel, f.encode(lines), "same", what=f"tab -> {new!r}")
        return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(r),
                    what=f"tab -> {new!r} from row {r}", message="column")
    if variant == "decimal_comma":
        for i in data_lines:
            lines[i] = lines[i].replace(".", ",")
        return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(r),
                    what=f"decimal comma from row {r}")
    if variant == "uniform":
        new = draw(st.sampled_from([";", "\t", " ", "  ", " ; ", "\t "]))
        for i in range(f.data_start - 1, len(lines)):
            lines[i] = lines[i].replace(",", new)
        return Case(k, f.rel, f.encode(lines), "same", table=False,
                    check=names_same(valid.reader), what=f"',' -> {new!r} everywhere")
    if variant == "rows":
        new = draw(st.sampled_from([";", "\t", " ", "|"]))
        for i in data_lines:
            lines[i] = lines[i].replace(",", new)
        return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(r),
                    what=f"',' -> {new!r} from row {r}")
    if variant == "euro":
        for i in range(f.data_start - 1, len(lines)):
            lines[i] = lines[i].replace(",", ";").replace(".", ",")
        return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(0),
                    message="decimal comma", what="';' separator, decimal comma")
    # colon: one header line of an ISO-MME channel file loses its ':'
    i = draw(st.integers(0, f.data_start - 1))
    lines[i] = lines[i].replace(":", draw(st.sampled_from(["=", " = ", ";"])))
    return Case(k, f.rel, f.encode(lines), "error", what=f"no ':' on line {i + 1}")


def _ev5_header_separators(draw, valid: ValidTest, f, lines: list[str]) -> Case:
    """One record of an EV5 header with another separator than '|'."""
    k = "wrong_separators"
    i = draw(st.sampled_from(records(f)))
    new = draw(st.sampled_from([",", ";", "\t", " | ", "\u00a6", "/"]))
    lines[i] = lines[i].replace("|", new)
    what = f"'|' -> {new!r} on line {i + 1}"
    if new == " | ":
        return Case(k, f.rel, f.encode(lines, "utf-8"), "same", what=what)
    if section_of(f, i) in ("VEHICLE", "INSTRUMENTATION"):
        return Case(k, f.rel, f.encode(lines, "utf-8"), "error_at", i + 1, what=what)
    return Case(k, f.rel, f.encode(lines, "utf-8"), "read", table=False,
                check=data_same(valid.reader), label="channel data unchanged", what=what)


def _mme_separators(draw, f, lines: list[str]) -> Case:
    """An ISO-MME header with a decimal comma or '=' for ':'."""
    k = "wrong_separators"
    variant = draw(st.sampled_from(["decimal_comma", "colon_all", "colon_one"]))
    if variant == "decimal_comma":
        i = draw(st.sampled_from([f.index("Impact velocity"),
                                  f.index("Velocity test object 1")]))
        lines[i] = lines[i].replace(".", ",")
        return Case(k, f.rel, f.encode(lines), "error_at", i + 1, what="decimal comma")
    if variant == "colon_all":
        return Case(k, f.rel, f.encode([s.replace(":", "=") for s in lines]), "error",
                    what="'=' for ':' everywhere")
    i = draw(st.integers(0, len(lines) - 1))
    lines[i] = lines[i].replace(":", "=")
    return Case(k, f.rel, f.encode(lines), "either", what=f"'=' for ':' on line {i + 1}")


def _chn_separators(draw, valid: ValidTest, f, lines: list[str]) -> Case:
    """An ISO-MME channel list with '=' for ':' on one line."""
    k = "wrong_separators"
    i = draw(st.integers(0, len(lines) - 1))
    lines[i] = lines[i].replace(":", "=")
    if lines[i].startswith(("Number of channels", "Name of channel")):
        return Case(k, f.rel, f.encode(lines), "error", what=f"'=' for ':' on line {i + 1}")
    return Case(k, f.rel, f.encode(lines), "read", table=False, check=data_same(valid.reader),
                label="channel data unchanged", what=f"'=' for ':' on line {i + 1}")

_NUMERIC_MME = ("Impact velocity", "Number of test objects", "Velocity test object 1",
                "Mass test object 1", "Number of channels")


@st.composite
def extra_columns(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    lines = list(f.lines)
    k = "extra_columns"
    extra = draw(st.lists(st.floats(-1e3, 1e3, allow_nan=False).map(lambda v: f"{v:.4f}"),
                          min_size=1, max_size=3))
    if f.is_data:
        sep = f.sep or draw(st.sampled_from([" ", "\t", ","]))
        variants = ["row", "all"] + (["header", "all_named"] if f.kind == "csv" else [])
        variant = draw(st.sampled_from(variants))
        r = draw(st.integers(0, f.n_rows - 1))
        tail = "".join(sep + v for v in extra)
        if variant == "row":
            lines[f.line_no(r) - 1] += tail
            return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(r),
                        what=f"{len(extra)} more fields on row {r}")
        if variant == "all":
            for i in range(f.n_rows):
                lines[f.line_no(i) - 1] += tail
            return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(0),
                        what=f"{len(extra)} more fields on every row")
        if variant == "header":
            lines[f.data_start - 1] += ",extra"
            return Case(k, f.rel, f.encode(lines), "error_at", f.line_no(0),
                        what="a header column without data")
        lines[f.data_start - 1] += ",extra"
        for i in range(f.n_rows):
            lines[f.line_no(i) - 1] += "," + extra[0]
        value = float(extra[0]) * G

        def check(test, loaded):
            data_same(valid.reader)(test, {n: c for n, c in loaded.items() if n != 3})
            assert test.info(3).name == "extra"
            np.testing.assert_array_equal(loaded[3].values, np.full(f.n_rows, value))
        return Case(k, f.rel, f.encode(lines), "read", table=False, check=check,
                    label="a new channel with the values", what="a new column with data")
    if f.kind == "ev5-header":
        i = draw(st.sampled_from(records(f)))
        lines[i] += "".join("|" + v for v in extra)
        return Case(k, f.rel, f.encode(lines), "read", table=False,
                    check=data_same(valid.reader), label="channel data unchanged",
                    what=f"{len(extra)} more fields on line {i + 1}")
    i = draw(st.integers(0, len(lines) - 1))
    lines[i] += " :" + extra[0]
    if lines[i].startswith(_NUMERIC_MME):
        return Case(k, f.rel, f.encode(lines), "error_at", i + 1, what=f"' :x' on line {i + 1}")
    return Case(k, f.rel, f.encode(lines), "read", table=False, check=data_same(valid.reader),
                label="channel data unchanged", what=f"' :x' on line {i + 1}")


@st.composite
def empty_lines(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    lines = list(f.lines)
    blanks = draw(st.lists(st.sampled_from(BLANKS), min_size=1, max_size=5))
    for blank in blanks:
        lines.insert(draw(st.integers(0, len(lines))), blank)
    # a no-break space makes the file UTF-8, which the ISO-MME metadata records
    return Case("empty_lines", f.rel, f.encode(lines, "utf-8"), "same",
                table="".join(blanks).isascii(), what=f"blank lines {blanks!r} inserted")


def _name_line(f: FileSpec, entry, name: str) -> list[str]:
    """The lines with a name field (``entry`` of ``ValidTest.names``) set to ``name``."""
    index, kind, channel = entry
    lines = list(f.lines)
    line = lines[index]
    if kind == "title" and f.kind == "ev5-header":
        parts = line.split("|")
        parts[1] = name
        lines[index] = "|".join(parts)
    elif kind == "title" or f.kind == "chn":
        head = line.partition(":")[0]
        code = line.partition(":")[2].partition("/")[0] + "/ " if f.kind == "chn" else ""
        lines[index] = f"{head}:{code}{name}"
    elif f.kind == "ev5-header":
        parts = line.split("|")
        parts[-1] = name
        lines[index] = "|".join(parts)
    else:  # csv header: the signal column of channel 1
        parts = line.split(",")
        parts[channel] = name
        lines[index] = ",".join(parts)
    return lines


@st.composite
def non_utf8(draw, valid: ValidTest) -> Case:
    f = draw(st.sampled_from(valid.files))
    k = "non_utf8"
    named = valid.names.get(f.rel, ())
    variant = draw(st.sampled_from(["reencode", "bad_bytes_data", "bad_bytes_name", "nul"]))
    if variant == "bad_bytes_data" and f.is_data:
        r = draw(st.integers(0, f.n_rows - 1))
        lines = [s.encode("ascii") for s in f.lines]
        i = f.line_no(r) - 1
        lines[i] = lines[i][:1] + draw(st.sampled_from(BAD_UTF8)) + lines[i][1:]
        nl = f.newline.encode()
        return Case(k, f.rel, b"".join(s + nl for s in lines), "error_at", f.line_no(r),
                    what=f"invalid UTF-8 in row {r}")
    if variant == "bad_bytes_name" and named:
        entry = draw(st.sampled_from(named))
        bad = draw(st.sampled_from(BAD_UTF8))
        codec = "latin-1" if any(b in bad for b in (0x81, 0x8D, 0x8F, 0x90, 0x9D)) else "cp1252"
        name = (b"Na" + bad + b"me").decode(codec)
        data = f.encode(_name_line(f, entry, "\x00")).replace(b"\x00", b"Na" + bad + b"me")
        return Case(k, f.rel, data, "read", check=_expect_name(valid, entry, name),
                    table=False, label="name decoded", what=f"invalid UTF-8 {bad!r} in a name")
    if variant == "nul":
        raw = f.encode()
        at = draw(st.integers(0, len(raw)))
        nul = b"\x00" * draw(st.integers(1, 3))
        return Case(k, f.rel, raw[:at] + nul + raw[at:], "error", what=f"NUL at byte {at}")
    codec = draw(st.sampled_from(["cp1252", "latin-1", "utf-8", "utf-8-sig", "utf-16",
                                  "utf-32", "utf-16-le", "utf-16-be"]))
    lines, check, label = list(f.lines), data_same(valid.reader), "channel data unchanged"
    if named and draw(st.booleans()):
        chars = LATIN + (CP1252 if codec == "cp1252" else "") + (
            CP1252 + WIDE if codec.startswith("utf") else "")
        name = "Name " + draw(st.text(alphabet=chars, min_size=1, max_size=12)) + " end"
        entry = draw(st.sampled_from(named))
        read_as = name
        if codec in ("cp1252", "latin-1"):  # bytes that are valid UTF-8 too read as UTF-8
            try:
                read_as = name.encode(codec).decode("utf-8")
            except UnicodeDecodeError:
                pass
        lines, check, label = _name_line(f, entry, name), _expect_name(valid, entry, read_as), \
            "name decoded"
    expect = "either" if codec in ("utf-16-le", "utf-16-be") else "read"
    return Case(k, f.rel, f.encode(lines, codec), expect, check=check, table=False,
                label=label, what=f"encoded as {codec}")


def _expect_name(valid, entry, name):
    _index, kind, channel = entry

    def check(test, loaded):
        got = test.title if kind == "title" else test.info(channel).name
        assert got == name, (got, name)
        data_same(valid.reader)(test, loaded)
    return check


STRATEGIES = {"random_bytes": random_bytes, "truncated": truncated,
              "wrong_separators": wrong_separators, "extra_columns": extra_columns,
              "huge_values": huge_values, "nan_inf": nan_inf, "empty_lines": empty_lines,
              "non_utf8": non_utf8, "time_stamps": time_stamps}
