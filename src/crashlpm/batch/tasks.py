"""What a worker runs: one fit, one prediction, one chunk of a study.

Each function takes JSON-ready configurations (a fit also the test as the
coordinator read it: :func:`prepare_test`, so that workers never open the
tests' paths) and returns an *outcome* dict; it never raises for a failed
task, so the error text reaches the catalog: ``{"ok", "result", "error",
"started_at", "finished_at", "elapsed_s", "worker"}``. A prediction or study chunk takes the outcome of
its fit (a Dask future resolves to it on the worker) or the fit file's
content from the catalog.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from collections.abc import Callable
from typing import Any

__all__ = ["run_fit", "run_predict", "run_study_chunk", "fit_request", "prepare_test"]


def _worker() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _outcome(work: Callable[[], tuple[Any, str | None]]) -> dict[str, Any]:
    started = time.time()
    t0 = time.perf_counter()
    try:
        result, error = work()
        ok = error is None
    except Exception as exc:  # every failure becomes the task's error text
        from ..errors import CrashLPMError

        result, ok = None, False
        if isinstance(exc, CrashLPMError):
            error = str(exc)
        else:
            last = traceback.extract_tb(exc.__traceback__)[-1:]
            where = f" ({last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno})" if last else ""
            error = f"{type(exc).__name__}: {exc}{where}"
    return {"ok": ok, "result": result, "error": error, "started_at": started,
            "finished_at": time.time(), "elapsed_s": time.perf_counter() - t0,
            "worker": _worker()}


def _json_ready(obj: Any) -> Any:
    """``obj`` as plain JSON values (numpy converted, NaN and inf as None)."""
    import json

    from ..io.atomic import dumps_json

    return json.loads(dumps_json(obj, indent=None))


def fit_request(cfg: dict[str, Any]):
    """``(TestReading, CalibrationOptions)`` of a manifest fit entry: its keys are the
    request's fields (:func:`crashlpm.calibrate.request.build_request`)."""
    from ..calibrate.request import build_request

    return build_request(cfg, by="key")


def _paths(cfg: dict[str, Any]) -> list:
    return list(cfg["path"]) if isinstance(cfg["path"], list) else [cfg["path"]]


def prepare_test(cfg: dict[str, Any]) -> dict[str, Any]:
    """Read and condition the test(s) of the manifest fit ``cfg`` (on the coordinator).

    Returns an outcome whose ``result`` is what
    :func:`~crashlpm.calibrate.session.prepare_tests` made of the tests: the
    conditioned pulses, masses, speeds, provenance and warnings of each. It
    travels to the worker with the task, so a worker never reads ``cfg["path"]``.
    """
    def work():
        from ..calibrate.request import manifest_names
        from ..calibrate.session import prepare_tests
        from ..spelling import spelled_as
        from .manifest import model_of

        with spelled_as(manifest_names()):
            reading, options = fit_request(cfg)
            return prepare_tests(_paths(cfg), model_of(cfg), reading, window=options.window,
                                 free_line_ends=options.free_line_ends), None
    return _outcome(work)


def run_fit(cfg: dict[str, Any], prepared: dict[str, Any] | None = None) -> dict[str, Any]:
    """Calibrate the manifest fit ``cfg``; the result is the fit file's content.

    ``prepared`` is :func:`prepare_test`'s outcome, made where the test can
    be read; without it, the test is read here. The fit is done when it is
    usable (:func:`crashlpm.calibrate.fit.is_usable`, the rule of ``crashlpm fit``).
    """
    if prepared is not None and not prepared.get("ok"):
        return {**prepared, "result": None, "worker": _worker()}

    def work():
        from ..calibrate.fit import is_usable
        from ..calibrate.request import manifest_names
        from ..calibrate.session import calibrate_prepared, prepare_tests
        from ..spelling import spelled_as
        from .manifest import model_of

        with spelled_as(manifest_names()):
            model = model_of(cfg)
            reading, options = fit_request(cfg)
            tests = (prepared["result"] if prepared is not None
                     else prepare_tests(_paths(cfg), model, reading, window=options.window,
                                        free_line_ends=options.free_line_ends))
            res = calibrate_prepared(tests, model, options=options)
        data = _json_ready(res.to_dict())
        error = None if is_usable(res) else (
            f"the fit did not converge ({res.termination}: {res.message})")
        return data, error
    return _outcome(work)


def _fit_of(fit_outcome: dict[str, Any] | None, cfg: dict[str, Any]):
    if cfg.get("fit_dict") is not None:
        return cfg["fit_dict"]
    if not fit_outcome or fit_outcome.get("result") is None:
        from ..errors import CalibrationError

        why = (fit_outcome or {}).get("error") or "no result"
        raise CalibrationError(f"its fit {cfg.get('fit')!r} failed: {why}")
    return fit_outcome["result"]


def run_predict(cfg: dict[str, Any], fit_outcome: dict[str, Any] | None) -> dict[str, Any]:
    """Predict a fit at the speeds and masses of ``cfg``; the result is
    ``crashlpm predict --json``'s object."""
    def work():
        from ..predict import predict

        pred = predict(_fit_of(fit_outcome, cfg), speeds_kmh=cfg["speeds_kmh"],
                       masses_kg=cfg.get("masses_kg"), extrapolation=cfg.get("extrapolation"))
        data = _json_ready(pred.to_dict())
        return data, None if pred.ok else "every run of the prediction diverged"
    return _outcome(work)


def run_study_chunk(cfg: dict[str, Any], fit_outcome: dict[str, Any] | None) -> dict[str, Any]:
    """Run a chunk of a study's points; the result holds one row per point."""
    def work():
        from ..predict import predict

        fit = _fit_of(fit_outcome, cfg)
        mass = float(fit["mass_kg"])
        pts = [(mass if m is None else m, v) for m, v in cfg["points"]]
        pred = predict(fit, points=pts, extrapolation=cfg.get("extrapolation"),
                       mass2_kg=cfg.get("mass2_kg"), speed2_kmh=cfg.get("speed2_kmh"))
        rows = [r.to_dict() for r in pred.rows]
        for i, r in enumerate(rows):
            r["index"] = cfg["index0"] + i
        data = _json_ready({"model": pred.model, "extrapolation": pred.extrapolation,
                       "calibrated_speed_kmh": pred.calibrated_speed_kmh,
                       "calibrated_mass_kg": pred.calibrated_mass_kg, "rows": rows})
        return data, None
    return _outcome(work)


#: kind -> worker function of dependent tasks
DEPENDENT = {"predict": run_predict, "study": run_study_chunk}
