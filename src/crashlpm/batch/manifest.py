"""Batch manifests (spec section 8): TOML in, a checked list of tasks out.

A manifest has a ``[defaults]`` table and ``[[fit]]`` entries whose keys
are the ``fit`` command's options (``name``, ``path``, ``channel``,
``model``, ``optimizer``, ``seed``, ...), spelt with underscores. A fit
entry may also ask for predictions (``predict_speeds_kmh``,
``predict_masses_kg``). ``[[study]]`` entries are parameter studies: one
fit (of this manifest, or a fit file) run over a grid or a random sample of
speeds and masses.

Everything is checked before any work starts; a wrong key, type or value
raises :class:`~crashlpm.errors.FormatError` naming the manifest, the entry
and, where it can be found, the line.

>>> text = '''
... [defaults]
... model = "kelvin-linear"
... [[fit]]
... name = "demo"
... path = "embedded:demo"
... channel = 1
... '''
>>> m = parse_manifest(text, path="m.toml")
>>> [(t.kind, t.name) for t in m.tasks]
[('fit', 'demo')]
"""

from __future__ import annotations

import hashlib
import json
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import FormatError
from ..metricspec import MK
from .keys import FIT_KEYS, STUDY_KEYS, is_unset

__all__ = ["Task", "Manifest", "read_manifest", "parse_manifest", "FIT_KEYS", "STUDY_KEYS"]


_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$")
#: a fit entry's ``key = false``: the key is removed, [defaults] or not
_UNSET = object()
DEFAULT_CHUNK = 100


# ---------------------------------------------------------------- tasks
@dataclass(frozen=True)
class Task:
    """One unit of work of a batch: a fit, a prediction or a chunk of a study.

    Attributes
    ----------
    kind : {"fit", "predict", "study"}
    name : str
        Unique within its catalog table (``fits`` or ``predictions``).
    config : dict
        Everything the task needs, JSON-ready (absolute paths).
    config_hash : str
        SHA-256 of ``config`` (and of the fit a dependent task uses): the
        catalog reruns a done task whose hash changed.
    fit : str or None
        The manifest fit a prediction or study chunk depends on.
    points : tuple of (mass_kg or None, speed_kmh)
        A study chunk's runs (``None``: the fit's mass).
    study : str or None
        The study a chunk belongs to; ``index0`` its first point's index.
    """

    kind: str
    name: str
    config: dict
    config_hash: str
    fit: str | None = None
    points: tuple = ()
    study: str | None = None
    index0: int = 0

    @property
    def table(self) -> str:
        return "fits" if self.kind == "fit" else "predictions"


@dataclass(frozen=True)
class Study:
    """A parameter study of a manifest (its points are in its chunk tasks)."""

    name: str
    fit: str | None
    metric: str
    plot: Path
    sample: str
    n_points: int
    config: dict = field(repr=False)


@dataclass(frozen=True)
class Manifest:
    """A read manifest: its tasks (fits first) and studies."""

    path: Path
    tasks: tuple[Task, ...]
    studies: tuple[Study, ...]

    def fits(self) -> list[Task]:
        return [t for t in self.tasks if t.kind == "fit"]


def config_hash(obj: Any) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------- locating lines
class _Lines:
    """Line numbers of ``[[fit]]`` entries and their keys, for messages."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()
        self.heads: dict[str, list[int]] = {}
        head = re.compile(r"^\s*\[\[\s*([A-Za-z_]+)\s*\]\]|^\s*\[\s*([A-Za-z_]+)\s*\]")
        for i, line in enumerate(self.lines):
            m = head.match(line)
            if m:
                self.heads.setdefault(m.group(1) or m.group(2), []).append(i)

    def line(self, section: str, index: int, key: str | None = None) -> int | None:
        starts = self.heads.get(section, [])
        if index >= len(starts):
            return None
        start = starts[index]
        if key is None:
            return start + 1
        every = sorted(i for v in self.heads.values() for i in v)
        end = next((i for i in every if i > start), len(self.lines))
        pat = re.compile(rf"^\s*{re.escape(key)}\s*=|^\s*\"{re.escape(key)}\"\s*=")
        for i in range(start + 1, end):
            if pat.match(self.lines[i]):
                return i + 1
        return start + 1


# ---------------------------------------------------------------- parsing
def read_manifest(path) -> Manifest:
    """Read and check the manifest at ``path`` (see :func:`parse_manifest`)."""
    p = Path(path)
    if not p.is_file():
        raise FormatError("no such manifest file" if not p.exists() else "not a file", path=p)
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FormatError(f"not UTF-8 text (byte {exc.start})", path=p) from None
    return parse_manifest(text, path=p)


def parse_manifest(text: str, *, path) -> Manifest:
    """Parse manifest ``text``; relative paths are taken from ``path``'s folder.

    Raises
    ------
    FormatError
        Bad TOML, unknown keys, wrong types or values, duplicate names, a
        study whose fit is not in the manifest, or a test path that does
        not exist (with the line where it can be found).
    """
    path = Path(path)
    doc = _load_toml(text, path)
    ck = _Checker(text, path)
    defaults, fits, studies = _tables(doc, ck)
    dflt = _defaults(defaults, ck)
    tasks: list[Task] = []
    fit_cfg: dict[str, dict] = {}
    for i, entry in enumerate(fits):
        task = _fit_task(entry, i, dflt, fit_cfg, ck)
        fit_cfg[task.name] = task.config
        tasks.append(task)
    tasks.extend(_predict_tasks(tasks, ck))
    out_studies: list[Study] = []
    for i, entry in enumerate(studies):
        study, chunks = _study_entry(entry, i, {s.name for s in out_studies}, fit_cfg, tasks, ck)
        out_studies.append(study)
        tasks.extend(chunks)
    return Manifest(path=path, tasks=tuple(tasks), studies=tuple(out_studies))


def _load_toml(text: str, path: Path) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise FormatError(f"not valid TOML: {exc}", path=path,
                          line=int(m.group(1)) if m else None) from None


class _Checker:
    """Checks a manifest's entries; a failure names the manifest and the entry's line."""

    def __init__(self, text: str, path: Path) -> None:
        self.path = path
        self.lines = _Lines(text)
        self.base = path.resolve().parent

    def fail(self, msg, section=None, index=0, key=None):
        ln = self.lines.line(section, index, key) if section else None
        raise FormatError(msg, path=self.path, line=ln)

    def entry(self, entry, keys, section: str, index: int, label: str) -> dict:
        """The entry's values, each checked by its key's converter (``_UNSET``: unset)."""
        if not isinstance(entry, dict):
            self.fail(f"{label}: expected a table", section, index)
        out = {}
        for k, v in entry.items():
            if k not in keys:
                near = _near(k, keys)
                self.fail(f"{label}: unknown key {k!r}{near}", section, index, k)
            if keys is FIT_KEYS and is_unset(k, v):
                out[k] = _UNSET
                continue
            try:
                out[k] = keys[k](v)
            except ValueError as exc:
                self.fail(f"{label}: {k}: {exc}", section, index, k)
        return out


def _tables(doc: dict, ck: _Checker) -> tuple[dict, list, list]:
    """The manifest's ``[defaults]``, ``[[fit]]`` and ``[[study]]`` tables."""
    extra = set(doc) - {"defaults", "fit", "study"}
    if extra:
        ck.fail(f"unknown table(s) {', '.join(sorted(extra))} (expected [defaults], [[fit]], "
                "[[study]])")
    defaults = doc.get("defaults", {})
    if not isinstance(defaults, dict):
        ck.fail("[defaults] must be a table")
    fits = doc.get("fit", [])
    studies = doc.get("study", [])
    if not isinstance(fits, list) or not isinstance(studies, list):
        ck.fail("fit and study must be arrays of tables: write [[fit]] and [[study]]")
    if not fits and not studies:
        ck.fail("the manifest has no [[fit]] and no [[study]] entries: nothing to do")
    return defaults, fits, studies


def _defaults(defaults: dict, ck: _Checker) -> dict:
    """The checked ``[defaults]`` of every fit (an unset key is no default)."""
    dflt = {k: v for k, v in ck.entry(defaults, FIT_KEYS, "defaults", 0, "[defaults]").items()
            if v is not _UNSET}
    if "name" in dflt:
        ck.fail("[defaults]: name cannot have a default (every fit has its own)", "defaults", 0,
                "name")
    return dflt


def _fit_task(entry, i: int, dflt: dict, taken: Mapping[str, dict], ck: _Checker) -> Task:
    """The task of the ``i``-th ``[[fit]]`` entry, its paths absolute and its model checked."""
    label = f"[[fit]] {i + 1}"
    cfg = _fit_config(ck.entry(entry, FIT_KEYS, "fit", i, label), dflt, label, i, ck)
    name = cfg["name"]
    label = f"[[fit]] {i + 1} ({name!r})"
    if not _NAME.match(name):
        ck.fail(f"{label}: name may hold letters, digits, '_', '.' and '-' only",
                "fit", i, "name")
    if name in taken:
        ck.fail(f"{label}: the name is already used by another fit", "fit", i, "name")

    def fail(msg, key):
        ck.fail(f"{label}: {msg}", "fit", i, key)

    def bad_path(msg):
        fail(f"path: {msg}", "path")

    cfg["path"] = ([_test_path(p, ck.base, bad_path) for p in cfg["path"]]
                   if isinstance(cfg["path"], list) else _test_path(cfg["path"], ck.base,
                                                                    bad_path))
    _check_model(cfg, fail)
    return Task("fit", name, cfg, config_hash(_fit_part(cfg)))


def _fit_config(e: dict, dflt: dict, label: str, i: int, ck: _Checker) -> dict:
    """A fit entry over the defaults, without its unset keys; it has a name and a path."""
    for req in ("name", "path"):
        if req not in e and req not in dflt:
            ck.fail(f"{label}: {req} is missing", "fit", i)
    cfg = {k: v for k, v in {**dflt, **e}.items() if v is not _UNSET}
    for req in ("name", "path"):
        if req not in cfg:
            ck.fail(f"{label}: {req} is missing (it was unset with {req} = false)", "fit", i,
                    req)
    return cfg


def _predict_tasks(fits: list[Task], ck: _Checker) -> list[Task]:
    """The prediction tasks the fits ask for (``predict_speeds_kmh``)."""
    out = []
    for t in fits:
        cfg = t.config
        if "predict_speeds_kmh" in cfg:
            pcfg = {"fit": t.name, "speeds_kmh": cfg["predict_speeds_kmh"],
                    "masses_kg": cfg.get("predict_masses_kg"),
                    "extrapolation": cfg.get("extrapolation")}
            out.append(Task("predict", f"{t.name}/predict", pcfg,
                            config_hash([pcfg, t.config_hash]), fit=t.name))
        elif "predict_masses_kg" in cfg:
            ck.fail(f"[[fit]] {t.name!r}: predict_masses_kg needs predict_speeds_kmh")
    return out


def _study_entry(entry, i: int, taken, fit_cfg: dict, tasks: list, ck: _Checker):
    """The ``i``-th ``[[study]]`` entry: its study and its chunk tasks."""
    label = f"[[study]] {i + 1}"
    e = ck.entry(entry, STUDY_KEYS, "study", i, label)
    if "name" not in e:
        ck.fail(f"{label}: name is missing", "study", i)
    name = e["name"]
    label = f"[[study]] {i + 1} ({name!r})"
    if not _NAME.match(name) or name in taken:
        ck.fail(f"{label}: the name must be unique and hold letters, digits, '_', '.', '-'",
                "study", i, "name")
    return _study(e, label, ck.base, fit_cfg, tasks,
                  lambda msg, key=None: ck.fail(f"{label}: {msg}", "study", i, key))


def _fit_part(cfg: Mapping[str, Any]) -> dict:
    """The keys that change a fit's result (not its predictions)."""
    return {k: v for k, v in cfg.items()
            if k not in ("predict_speeds_kmh", "predict_masses_kg", "extrapolation")}


def _near(key: str, keys) -> str:
    import difflib

    best = difflib.get_close_matches(key, list(keys), n=1)
    return f" (did you mean {best[0]!r}?)" if best else ""


def _test_path(text: str, base: Path, fail) -> str:
    from ..io.embedded import DEMO_PATH, embedded_name

    if embedded_name(text):
        return embedded_name(text)
    if text.startswith("embedded:"):
        fail(f"unknown embedded test {text!r} (the embedded test is {DEMO_PATH})")
    p = Path(text).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.exists():
        fail(f"{p} does not exist")
    return str(p.resolve())


def _check_model(cfg: dict, fail) -> None:
    """Build the model once here, so a wrong name or option stops the batch up front."""
    from ..errors import CrashLPMError

    try:
        model_of(cfg)
    except CrashLPMError as exc:
        fail(str(exc), "model")
    opt = cfg.get("optimizer")
    if opt is not None:
        from ..calibrate.optimizers import parse_optimizer

        try:
            parse_optimizer(opt)
        except CrashLPMError as exc:
            fail(f"optimizer: {exc}", "optimizer")


def model_of(cfg: Mapping[str, Any]):
    """The model of a fit entry (``model``, ``breakpoints``, ``unloading``, ...), with
    the fit defaults ``crashlpm fit`` gives it for the entry's number of tests; without
    ``model``, crashlpm's default model (front-structure), as ``crashlpm fit`` and
    ``crashlpm.calibrate``."""
    from ..calibrate.defaults import DEFAULT_MODEL
    from ..errors import InputError
    from ..models import fit_default_options, get_model
    from ..models.registry import family_of

    options = dict(cfg.get("options", {}))
    if "breakpoints" in cfg:
        options["breakpoints"] = cfg["breakpoints"]
    if "unloading" in cfg:
        options["unloading"] = None if cfg["unloading"] == "none" else cfg["unloading"]
    if "barrier_contact" in cfg:
        options["contact"] = cfg["barrier_contact"]
    name = cfg.get("model", DEFAULT_MODEL)
    if "model" not in cfg:
        foreign = [k for k in options if k not in family_of(name).options]
        if foreign:
            raise InputError(
                f"{', '.join(foreign)} shape{'s' if len(foreign) == 1 else ''} another model "
                f"than the default {name}: give the model (model = \"kelvin-piecewise\", "
                "the default of manifests before crashlpm 0.2, for the Kelvin options)")
    path = cfg.get("path")
    tests = len(path) if isinstance(path, list) else 1
    return get_model(name, **{**fit_default_options(name, options, tests=tests), **options})


def _study(e: dict, label: str, base: Path, fit_cfg: dict, tasks: list, fail):
    from .study import study_points

    if ("fit" in e) == ("fit_file" in e):
        fail("give exactly one of fit (a [[fit]] name of this manifest) and fit_file")
    fit_name = e.get("fit")
    fit_dict = None
    dep_hash = None
    if fit_name is not None:
        if fit_name not in fit_cfg:
            fail(f"fit {fit_name!r} is not a [[fit]] of this manifest", "fit")
        dep_hash = next(t.config_hash for t in tasks if t.kind == "fit" and t.name == fit_name)
    else:
        from ..errors import CrashLPMError
        from ..predict import read_fit

        p = Path(e["fit_file"]).expanduser()
        p = p if p.is_absolute() else base / p
        try:
            fit_dict = read_fit(str(p))
        except CrashLPMError as exc:
            fail(f"fit_file: {exc}", "fit_file")
    if "speeds_kmh" not in e:
        fail("speeds_kmh is missing", None)
    sample = e.get("sample", "grid")
    try:
        points = study_points(e["speeds_kmh"], e.get("masses_kg"), sample=sample,
                              n=e.get("n"), seed=e.get("seed", 0))
    except ValueError as exc:
        fail(str(exc), "speeds_kmh")
    chunk = e.get("chunk", DEFAULT_CHUNK)
    if chunk < 1:
        fail(f"chunk must be at least 1, got {chunk}", "chunk")
    metric = e.get("metric", MK.max_crush_m)
    from .catalog import POINT_COLUMNS

    if metric not in POINT_COLUMNS:
        fail(f"metric {metric!r} is not a metric of the study's points (one of "
             f"{', '.join(POINT_COLUMNS)})", "metric")
    plot = Path(e.get("plot", f"{e['name']}-surface.png"))
    plot = plot if plot.is_absolute() else base / plot
    if plot.suffix.lower() not in (".png", ".svg", ".pdf"):
        fail(f"plot {plot.name!r}: expected a .png, .svg or .pdf file", "plot")
    common = {"study": e["name"], "fit": fit_name, "fit_dict": fit_dict,
              "extrapolation": e.get("extrapolation"), "mass2_kg": e.get("mass2_kg"),
              "speed2_kmh": e.get("speed2_kmh")}
    chunks = []
    for k in range(0, len(points), chunk):
        pts = tuple(points[k:k + chunk])
        cfg = {**common, "points": [list(p) for p in pts], "index0": k}
        chunks.append(Task("study", f"{e['name']}#{k // chunk:04d}", cfg,
                           config_hash([cfg, dep_hash]), fit=fit_name, points=pts,
                           study=e["name"], index0=k))
    study = Study(name=e["name"], fit=fit_name, metric=metric, plot=plot.resolve(),
                  sample=sample, n_points=len(points), config=dict(e))
    return study, chunks
