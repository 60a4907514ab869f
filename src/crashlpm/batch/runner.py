"""Run a manifest: plan against the catalog, hand the tasks to Dask, record each result.

The coordinating process (the one that runs :func:`run_batch`) is the only
writer of the catalog. Workers are ``dask.distributed`` processes: a
:class:`~distributed.LocalCluster` on this machine by default, or the
workers of an existing cluster given its scheduler's address. With
``workers=0`` the tasks run one after the other in this process, without
Dask (for debugging, and where Dask is not installed); by default too, when
the manifest has too few fits to repay starting workers
(:func:`~crashlpm.batch.executors.choose` says which, and why).

Resume: a task whose catalog row is ``done`` with the same configuration
hash is skipped; everything else (failed, interrupted, still ``running``
from a killed run, changed, or new) runs. A fit that runs again takes its
predictions and study chunks with it.
"""

from __future__ import annotations

import json
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import CrashLPMError, InputError
from ..io.atomic import sigterm_as_interrupt
from ..metricspec import MK
from .catalog import Catalog
from .executors import LOOPBACK, Choice, _Dask, _Serial, choose, security_of, warm_models
from .manifest import Manifest, Task, read_manifest
from .progress import Progress
from .tasks import DEPENDENT, prepare_test, run_fit

__all__ = ["run_batch", "plan", "BatchSummary", "BatchInterrupted", "Progress",
           "DEFAULT_CATALOG", "write_surface", "security_of", "LOOPBACK"]

#: catalog file name beside the manifest
DEFAULT_CATALOG = "crashlpm.sqlite"
KINDS = ("fit", "predict", "study")


@dataclass
class BatchSummary:
    """What a batch run did (``crashlpm batch --json`` prints :meth:`to_dict`)."""

    manifest: str
    catalog: str
    run_id: int
    workers: str
    counts: dict[str, dict[str, int]]
    failures: list[dict[str, str]]
    elapsed_s: float
    ran: int
    interrupted: bool = False
    surfaces: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    #: where the tasks ran and why (:class:`~crashlpm.batch.executors.Choice`), or None
    choice: Choice | None = None

    @property
    def n_failed(self) -> int:
        return len(self.failures)

    @property
    def tasks_per_s(self) -> float | None:
        return self.ran / self.elapsed_s if self.ran and self.elapsed_s > 0 else None

    def to_dict(self) -> dict[str, Any]:
        return {"manifest": self.manifest, "catalog": self.catalog, "run_id": self.run_id,
                "workers": self.workers, "counts": self.counts, "failures": self.failures,
                "elapsed_s": self.elapsed_s, "ran": self.ran, "tasks_per_s": self.tasks_per_s,
                "interrupted": self.interrupted, "surfaces": self.surfaces, "notes": self.notes,
                "executor": None if self.choice is None else self.choice.to_dict()}


class BatchInterrupted(CrashLPMError):
    """The batch was stopped (Ctrl-C or SIGTERM); ``summary`` says what was kept."""

    exit_code = 130

    def __init__(self, summary: BatchSummary) -> None:
        done = sum(c["done"] + c["skipped"] for c in summary.counts.values())
        total = sum(c["total"] for c in summary.counts.values())
        super().__init__(
            f"interrupted; the catalog {summary.catalog} keeps {done} of {total} tasks done "
            f"({summary.ran} finished in this run); run the same command again to do the "
            f"other {total - done}")
        self.summary = summary


def plan(manifest: Manifest, catalog: Catalog, *, force: bool = False
         ) -> tuple[list[Task], list[Task]]:
    """``(to_run, skipped)``: the tasks of ``manifest`` not yet done in ``catalog``."""
    have = {"fits": catalog.existing("fits"), "predictions": catalog.existing("predictions")}
    todo, skipped, rerun_fits = [], [], set()
    for t in manifest.tasks:  # fits come first
        row = have[t.table].get(t.name)
        done = (row is not None and row["status"] == "done"
                and row["config_hash"] == t.config_hash and t.fit not in rerun_fits)
        if force or not done:
            todo.append(t)
            if t.kind == "fit":
                rerun_fits.add(t.name)
        else:
            skipped.append(t)
    return todo, skipped


# ---------------------------------------------------------------- the run
def run_batch(manifest, *, catalog=None, workers: int | None = None,
              scheduler: str | None = None, force: bool = False,
              progress: Callable[[Progress], None] | None = None,
              connect_timeout_s: float = 10.0, tls: dict[str, str] | None = None
              ) -> BatchSummary:
    """Run every fit, prediction and study of a manifest not yet done in the catalog.

    Parameters
    ----------
    manifest : str, PathLike or Manifest
    catalog : str or PathLike, optional
        Default ``crashlpm.sqlite`` beside the manifest.
    workers : int, optional
        Local worker processes; 0 runs the tasks in this process without Dask.
        Default: this process when the fits and study chunks to run are fewer
        than :func:`~crashlpm.batch.executors.min_tasks_for_cluster` (or Dask
        is not installed), else one worker per CPU, at most one per task.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``, or
        ``tls://host:8786``); its workers need crashlpm installed, not the
        tests (this process reads them and sends the pulses with the tasks).
    force : bool
        Run every task again, done or not.
    progress : callable, optional
        Called with a :class:`Progress` after every result.
    connect_timeout_s : float
        How long to try to reach ``scheduler`` before giving up, s.
    tls : dict, optional
        ``{"ca": path, "cert": path, "key": path}`` for a ``tls://``
        scheduler; without it, Dask's own TLS configuration is used.

    Returns
    -------
    BatchSummary

    Raises
    ------
    FormatError, InputError
        A bad manifest or catalog, an unreachable scheduler, workers asked for
        without dask.distributed (before any work; a catalog this call would
        have made is not left behind).
    BatchInterrupted
        On Ctrl-C or SIGTERM, after the catalog has been brought up to date.
    """
    m = manifest if isinstance(manifest, Manifest) else read_manifest(manifest)
    if workers is not None and workers < 0:
        raise InputError(f"--workers must be 0 or more, got {workers}")
    if tls:
        security_of(scheduler, tls)  # bad TLS options stop the batch before anything runs
    # workers or a scheduler asked for without dask.distributed: bad input, nothing written
    choose((), workers=workers, scheduler=scheduler)
    cat_path = Path(catalog) if catalog is not None else m.path.parent / DEFAULT_CATALOG
    fresh = not cat_path.exists()
    began: list[bool] = []
    try:
        with Catalog(cat_path) as cat:
            return _run(m, cat, cat_path, workers=workers, scheduler=scheduler, force=force,
                        progress=progress, connect_timeout_s=connect_timeout_s, tls=tls,
                        began=began)
    except BaseException:
        # a catalog made by this call for a batch that never began (no dask, an
        # unreachable scheduler, Ctrl-C while the workers started) is not left behind
        if fresh and not began:
            _remove_catalog(cat_path)
        raise


def _remove_catalog(path: Path) -> None:
    for p in (path, *(path.with_name(path.name + s) for s in ("-journal", "-wal", "-shm"))):
        try:
            p.unlink()
        except OSError:
            pass


def _run(m: Manifest, cat: Catalog, cat_path: Path, *, workers, scheduler, force, progress,
         connect_timeout_s, tls, began: list[bool]) -> BatchSummary:
    """:func:`run_batch` on an open catalog; ``began`` gets an entry once the run is
    recorded in the catalog (from then on the catalog is kept, whatever happens)."""
    todo, skipped = plan(m, cat, force=force)
    for s in m.studies:
        cat.prune_study(s.name, [t.name for t in m.tasks if t.study == s.name])
    counts = _counts(m, skipped)
    state = Progress(total=len(todo), skipped=len(skipped))
    executor, choice = _executor(todo, workers=workers, scheduler=scheduler,
                                 connect_timeout_s=connect_timeout_s, tls=tls)
    label = executor.label if executor else "none (nothing to do)"
    try:
        run_id = cat.begin_run(str(m.path.resolve()), label, len(m.tasks), len(skipped))
    except BaseException:
        if executor is not None:
            executor.close(fast=True)
        raise
    began.append(True)
    summary = BatchSummary(manifest=str(m.path), catalog=str(cat_path), run_id=run_id,
                           workers=label, counts=counts, failures=[], elapsed_s=0.0, ran=0,
                           choice=choice)
    t0 = state.started = time.perf_counter()
    if executor is not None:
        with sigterm_as_interrupt():
            try:
                _execute(executor, todo, cat, run_id, summary, state, progress)
            except KeyboardInterrupt:
                summary.interrupted = True
            finally:
                summary.elapsed_s = time.perf_counter() - t0
                try:
                    executor.close(fast=summary.interrupted)
                except Exception:
                    pass
    status = "interrupted" if summary.interrupted else (
        "failed" if summary.failures else "done")
    cat.finish_run(run_id, status, state.done, state.failed)
    if summary.interrupted:
        raise BatchInterrupted(summary)
    _write_surfaces(m, todo, cat, summary)
    return summary


def _counts(m: Manifest, skipped: list[Task]) -> dict[str, dict[str, int]]:
    """Tasks per kind: in the manifest (total) and skipped as done; done and failed
    count up as the run goes."""
    counts = {k: {"total": 0, "skipped": 0, "done": 0, "failed": 0} for k in KINDS}
    for t in m.tasks:
        counts[t.kind]["total"] += 1
    for t in skipped:
        counts[t.kind]["skipped"] += 1
    return counts


def _executor(todo: list[Task], *, workers, scheduler, connect_timeout_s, tls):
    """The executor of the tasks to do (None for none) and the choice it follows."""
    if not todo:
        return None, None
    choice = choose(todo, workers=workers, scheduler=scheduler)
    if choice.mode == "in-process":
        return _Serial(), choice
    return _Dask(choice.workers or None, scheduler, connect_timeout_s, tls,
                 warm=warm_models(todo)), choice


def _write_surfaces(m: Manifest, todo: list[Task], cat: Catalog, summary: BatchSummary) -> None:
    """Draw each study's surface, unless it did not run and its plot is there."""
    ran_studies = {t.study for t in todo if t.kind == "study"}
    for s in m.studies:
        if s.name not in ran_studies and s.plot.exists():
            continue
        path, note = write_surface(cat, s.name, path=s.plot, metric=s.metric)
        if path:
            summary.surfaces.append(str(path))
        if note:
            summary.notes.append(note)


def _execute(executor, todo, cat: Catalog, run_id: int, summary: BatchSummary,
             state: Progress, progress) -> None:
    cat.queue(todo, run_id)
    tag = uuid.uuid4().hex[:8]
    handles: dict[Any, Task] = {}
    fit_handles: dict[str, Any] = {}
    pending = {"fits": {t.name for t in todo if t.table == "fits"},
               "predictions": {t.name for t in todo if t.table == "predictions"}}
    try:
        for t in todo:
            key = f"crashlpm-{t.kind}-{t.name}-{tag}"
            if t.kind == "fit":
                # the test is read and conditioned here, on the coordinator: the
                # workers get the pulses with the task and never open the test's path
                h = executor.submit(run_fit, t.config, prepare_test(t.config), key=key)
                fit_handles[t.name] = h
            else:
                dep = None
                if t.fit is not None:
                    dep = fit_handles.get(t.fit)
                    if dep is None:
                        dep = {"ok": True, "result": cat.result("fits", t.fit)}
                h = executor.submit(DEPENDENT[t.kind], t.config, dep, key=key)
            handles[h] = t
        for h, out in executor.as_completed(handles):
            t = handles[h]
            status = cat.record(t, out)
            pending[t.table].discard(t.name)
            summary.ran += 1
            state.observe(out)
            if status == "done":
                state.done += 1
                summary.counts[t.kind]["done"] += 1
            else:
                state.failed += 1
                summary.counts[t.kind]["failed"] += 1
                summary.failures.append({"kind": t.kind, "name": t.name,
                                         "error": str(out.get("error"))})
            if progress is not None:
                progress(state)
    except KeyboardInterrupt:
        executor.cancel(list(handles))
        cat.interrupt({k: sorted(v) for k, v in pending.items()})
        raise


def write_surface(cat: Catalog, study: str, *, path, metric: str = MK.max_crush_m
                  ) -> tuple[Path | None, str | None]:
    """Draw a study's response surface from the catalog (atomically).

    Returns ``(path written or None, note or None)``; nothing is drawn
    while a chunk of the study is not done.
    """
    from ..io.atomic import write_bytes_atomic
    from .study import plot_surface

    chunks = cat.study_chunks(study)
    missing = [r["name"] for r in chunks if r["status"] != "done"]
    if missing or not chunks:
        return None, (f"study {study!r}: surface not drawn, {len(missing)} of "
                      f"{len(chunks)} chunks not done")
    rows = cat.study_rows(study)
    out = Path(path)
    first = json.loads(chunks[0]["result_json"] or "{}")
    cal = (first.get("calibrated_speed_kmh"), first.get("calibrated_mass_kg"))
    title = f"study {study}"
    if first.get("model"):
        title += f" ({first['model']})"
    data = plot_surface(rows, metric=metric, title=title,
                        fmt=out.suffix.lstrip(".").lower() or "png",
                        calibration=cal if None not in cal else None)
    write_bytes_atomic(out, data)
    return out, None
