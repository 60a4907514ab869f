"""Where a batch's tasks run: in this process, or on Dask workers; and which, by default.

:func:`choose` picks the executor of a run. Given ``--workers 0``, ``--workers
N`` or ``--scheduler`` it is that one; by default the tasks run in this process
unless there are enough of them to repay starting local workers: each worker
process starts, imports crashlpm, scipy and numba and loads its kernels before
its first task, a few seconds that a small manifest never earns back
(:func:`min_tasks_for_cluster`, docs/batch.md has the measurements).

:class:`_Dask` warms every worker once (:class:`~crashlpm.batch.warm.WarmUp`, a worker plugin: the
imports and the kernels of the manifest's models), and local workers are
started with Ctrl-C ignored, so that an interrupt reaches the coordinator
alone: it records what finished, kills its workers (:meth:`_Dask.close` with
``fast``) and leaves with one line.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import math
import os
import signal
import threading
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["Choice", "choose", "min_tasks_for_cluster", "CLUSTER_START_S", "FIT_S", "LOOPBACK", "security_of",
           "warm_models", "warm_up", "NO_DASK"]

#: seconds that local workers cost before their first task: the cluster's start, each
#: worker's imports and the loading of its kernels (2 workers on 2 busy cores: 1.3-3.8 s
#: to start, 5-6.4 s to warm up; docs/batch.md)
CLUSTER_START_S = 8.0
#: seconds of one manifest fit in this process (the embedded test, warm: 0.6-1.5 s)
FIT_S = 1.0


def min_tasks_for_cluster(cpus: int) -> int:
    """Fits and study chunks from which ``cpus`` local workers beat this process:
    the work they save, ``N FIT_S (1 - 1/cpus)``, must exceed their start-up,
    :data:`CLUSTER_START_S` (16 on 2 CPUs, 10 on 8)."""
    return math.ceil(CLUSTER_START_S / (FIT_S * (1.0 - 1.0 / max(cpus, 2))))

#: the local cluster's scheduler, nannies and workers listen here only
LOOPBACK = "127.0.0.1"

NO_DASK = ("crashlpm batch needs dask.distributed for workers: pip install 'crashlpm[batch]' "
           "(or run in this process with --workers 0)")


@dataclass(frozen=True)
class Choice:
    """Where a run's tasks go: ``mode`` is ``"in-process"``, ``"local"`` or
    ``"scheduler"``; ``workers`` the local processes; ``reason`` says why, for
    people (the batch prints it; ``crashlpm batch --json`` has it)."""

    mode: str
    workers: int
    reason: str

    def to_dict(self) -> dict[str, Any]:
        return {"mode": self.mode, "workers": self.workers, "reason": self.reason}


def have_dask() -> bool:
    """Whether dask.distributed can be imported (without importing it)."""
    return importlib.util.find_spec("distributed") is not None


def choose(tasks: Sequence, *, workers: int | None, scheduler: str | None,
           cpus: int | None = None) -> Choice:
    """The executor of ``tasks`` (the tasks to run) for the options given.

    Raises
    ------
    InputError
        when workers or a scheduler are asked for and dask.distributed is
        missing (before anything is written).
    """
    heavy = sum(1 for t in tasks if getattr(t, "kind", "fit") in ("fit", "study"))
    if cpus is None:
        cpus = os.cpu_count() or 1
    if scheduler:
        if not have_dask():
            raise InputError(NO_DASK)
        return Choice("scheduler", 0, f"--scheduler: the workers of {scheduler}")
    if workers == 0:
        return Choice("in-process", 0, "--workers 0: this process")
    if workers is not None:
        if not have_dask():
            raise InputError(NO_DASK)
        n = workers
        return Choice("local", n, f"--workers {workers}: {n} local worker process"
                      f"{'es' if n > 1 else ''}")
    what = f"{heavy} fit{'s' if heavy != 1 else ''} and study chunks to run"
    if cpus < 2:
        return Choice("in-process", 0, f"this process: {what} on one CPU")
    least = min_tasks_for_cluster(cpus)
    if heavy < least:
        return Choice("in-process", 0, f"this process: {what}, fewer than the {least} that "
                      f"repay starting local workers on {cpus} CPUs (--workers N to use them "
                      "anyway)")
    if not have_dask():
        return Choice("in-process", 0, f"this process: {what}, but dask.distributed is not "
                      "installed (pip install 'crashlpm[batch]' for local workers)")
    n = min(cpus, heavy)
    return Choice("local", n, f"{n} local worker processes: {what} on {cpus} CPUs")


def security_of(scheduler: str | None, tls: dict[str, str] | None):
    """The :class:`distributed.security.Security` of a scheduler address, or None.

    ``tls`` holds ``ca``, ``cert`` and ``key`` file paths (all three, or
    none: then Dask's own configuration, ``distributed.comm.tls.*``, is used
    for a ``tls://`` address).
    """
    tls = {k: v for k, v in (tls or {}).items() if v}
    if not tls:
        if scheduler and scheduler.startswith("tls://"):
            from distributed.security import Security

            if Security().get_connection_args("client").get("ssl_context") is None:
                raise InputError(
                    f"the scheduler {scheduler} speaks TLS: give --tls-ca, --tls-cert and "
                    "--tls-key, or set distributed.comm.tls.ca-file, .client.cert and "
                    ".client.key in Dask's configuration")
        return None
    if not scheduler or not scheduler.startswith("tls://"):
        raise InputError("--tls-ca, --tls-cert and --tls-key are for a tls:// scheduler "
                         f"address (--scheduler tls://HOST:PORT), got {scheduler or 'none'}")
    missing = [f"--tls-{k}" for k in ("ca", "cert", "key") if k not in tls]
    if missing:
        raise InputError(f"TLS needs --tls-ca, --tls-cert and --tls-key together; missing "
                         f"{', '.join(missing)}")
    for k, v in tls.items():
        if not Path(v).is_file():
            raise InputError(f"--tls-{k}: no such file {v}")
    from distributed.security import Security

    return Security(tls_ca_file=str(tls["ca"]), tls_client_cert=str(tls["cert"]),
                    tls_client_key=str(tls["key"]), require_encryption=True)


# ---------------------------------------------------------------- warm-up
#: the keys of a manifest fit that make its model (crashlpm.batch.manifest.model_of)
_MODEL_KEYS = ("model", "options", "breakpoints", "unloading", "barrier_contact")


def warm_models(tasks: Sequence) -> list[dict[str, Any]]:
    """The distinct models of the tasks' fits, each as the manifest keys that make it
    (with ``path`` standing for the number of tests), for the workers' warm-up."""
    seen, out = set(), []
    for t in tasks:
        cfg = getattr(t, "config", None) or {}
        if getattr(t, "kind", None) != "fit":
            continue
        spec = {k: cfg[k] for k in _MODEL_KEYS if k in cfg}
        path = cfg.get("path")
        spec["path"] = [""] * len(path) if isinstance(path, list) else ""
        key = repr(sorted(spec.items()))
        if key not in seen:
            seen.add(key)
            out.append(spec)
    return out


def warm_up(models: Sequence[dict[str, Any]]) -> list[str]:
    """Import what a fit needs and load each model's kernel (one short run of each,
    which reads the compiled kernel from numba's cache, or compiles it once).
    Returns the models that could not be run (a warm-up never fails a worker)."""
    import numpy as np

    from .manifest import model_of
    from .tasks import run_fit  # noqa: F401  the fit's imports: calibrate, scipy.optimize

    missed = []
    for spec in models:
        try:
            model = model_of(spec)
            P = np.array([[p.typical for p in model.specs]])
            kw = {"mass2_kg": 1000.0} if model.second_mass is not None else {}
            model.simulate_batch(P, mass_kg=1000.0, speed_mps=10.0, duration=0.002, **kw)
        except Exception:  # an odd model: its first task loads it instead
            missed.append(str(spec.get("model")))
    return missed


# ---------------------------------------------------------------- executors
class _Call:
    """A task of :class:`_Serial`: run when its turn comes."""

    def __init__(self, fn, args) -> None:
        self.fn, self.args, self.out = fn, args, None


class _Serial:
    """Tasks run in this process, in order (``workers=0``)."""

    label = "in-process"

    def submit(self, fn, *args, key: str):
        return _Call(fn, args)

    def as_completed(self, handles) -> Iterator[tuple[Any, Any]]:
        for h in list(handles):
            h.out = h.fn(*(a.out if isinstance(a, _Call) else a for a in h.args))
            yield h, h.out

    def cancel(self, handles) -> None:
        pass

    def close(self, *, fast: bool = False) -> None:
        pass


@contextlib.contextmanager
def _sigint_ignored():
    """Ctrl-C ignored while worker processes are spawned: a process started
    with SIGINT ignored keeps it ignored (Python installs its own handler only
    over the default one), so a terminal's Ctrl-C, sent to the whole process
    group, reaches the coordinator and not its workers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def _quiet_distributed():
    """No log lines from Dask meanwhile: a cluster torn down at once logs closed
    connections that mean nothing to the user."""
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


class _Dask:
    """Tasks on a Dask cluster: local worker processes, or a scheduler's."""

    def __init__(self, workers: int | None, scheduler: str | None,
                 timeout_s: float = 10.0, tls: dict[str, str] | None = None,
                 warm: Sequence[dict[str, Any]] = ()) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError(NO_DASK) from None
        self.cluster = self.client = None
        if scheduler:
            security = security_of(scheduler, tls)
            kw = {} if security is None else {"security": security}
            try:
                self.client = Client(scheduler, timeout=f"{timeout_s}s", **kw)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}"
                                 ) from None
            n = len(self.client.scheduler_info().get("workers", {}))
            self.label = f"scheduler {scheduler} ({n} workers)"
        else:
            security_of(None, tls)  # TLS options without a scheduler are an error
            n = workers or 1
            # the scheduler's HTTP server on a free port: 8787 may be taken by another
            # cluster, which would print a warning on every batch
            with _sigint_ignored():
                self.cluster = LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, host=LOOPBACK,
                    dashboard_address=None,
                    scheduler_kwargs={"dashboard": False, "dashboard_address": f"{LOOPBACK}:0"},
                    worker_dashboard_address=f"{LOOPBACK}:0", silence_logs=logging.ERROR)
            self.label = f"{n} local worker process{'es' if n > 1 else ''}"
        try:
            if self.client is None:
                self.client = Client(self.cluster)
            if warm:
                # every worker imports crashlpm and loads the manifest's kernels once, as
                # it joins, before its first task (its fits then time the fit alone)
                from .warm import WarmUp

                self.client.register_plugin(WarmUp(warm, warm_up))
        except BaseException:   # Ctrl-C while the workers warm up: no cluster left behind
            self.close(fast=True)
            raise

    def submit(self, fn, *args, key: str):
        return self.client.submit(fn, *args, key=key, pure=False)

    def as_completed(self, handles) -> Iterator[tuple[Any, Any]]:
        from distributed import as_completed

        for f in as_completed(list(handles)):
            try:
                out = f.result()
            except Exception as exc:  # a worker died, or the task could not run
                out = {"ok": False, "result": None, "error": f"{type(exc).__name__}: {exc}"}
            yield f, out

    def cancel(self, handles) -> None:
        try:
            self.client.cancel(list(handles))
        except Exception:  # shutting down: nothing more to save
            pass

    def _kill_local_workers(self) -> None:
        for nanny in list(getattr(self.cluster, "workers", {}).values()):
            proc = getattr(getattr(nanny, "process", None), "process", None)
            with contextlib.suppress(Exception):
                proc.kill()

    def close(self, *, fast: bool = False) -> None:
        """Close the client and the local cluster. The local workers are killed, not
        asked to finish (which takes seconds and, after an interrupt, lines of
        closed-connection errors): by now every result is in the catalog. ``fast``
        (after an interrupt) also waits at most a second for the client."""
        with _quiet_distributed():
            if self.cluster is not None:
                self._kill_local_workers()
            with contextlib.suppress(Exception):
                if self.client is not None:
                    self.client.close(timeout=1 if fast or self.cluster is not None else None)
            if self.cluster is not None:
                with contextlib.suppress(Exception):
                    self.cluster.close(timeout=1)
