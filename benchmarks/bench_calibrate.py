"""Time calibration: the default fit, the seed-sized GA, every optimizer (prints JSON).

    python benchmarks/bench_calibrate.py [--seeds N] [--quick] [--no-study] [--models]
                                         [--out FILE]

Runs on the embedded demo test (``embedded:demo`` channel 1) and, when the
folder is present, on NHTSA test 10146 channel 93 (``../shared/data``; never
copied). The process is pinned to one CPU (``os.sched_setaffinity``, as
``crashlpm.models.bench`` does) and the numba cache is warmed first (one run of
every optimizer with tiny settings), so every figure is a single-core,
warm-cache figure.

Sections of the JSON:

``default``
    :func:`crashlpm.calibrate.session.fit_test` with its defaults, over seeds.
``ga_seed_size``
    optimizer ``ga`` with ``pop_size=200, max_generations=300`` (the population of
    Munyazikwiye et al. 2018).
``others``
    every other optimizer once (seed 0), including the ``A+B`` polishes.
``library_overhead``
    each global optimizer's own time per generation on a problem whose cost
    is free (a numpy quadratic of the same dimension): what the library
    costs with no simulation at all, through the same crashlpm runner.
``time_split``
    the default fit and the GA fit timed with wrappers (no profiler): the
    compiled kernel, crashlpm's Python around it (counted in
    ``result.kernel_s``), decode + counters, and the optimizer library.
``ga_profile``
    cProfile of the pymoo GA fit (v10146 when present): cumulative seconds
    of pymoo's stages (mating = selection + crossover + mutation, survival,
    evaluator bookkeeping, optimum/termination) and the pymoo files with the
    most own time.
``ga_variants``
    the GA with the changes proposed in ``docs/calibration.md``, patched in
    for this process only (``crashlpm.calibrate.optimizers._RUNNERS``): the
    pymoo GA with a vectorised tournament comparator, and pymoo's own GA
    operators (binary tournament, SBX, PM, fitness survival) driven on
    arrays without pymoo's per-individual objects. Both draw the same random
    numbers in the same order as the pymoo GA, so their fits must come out
    identical (``same_cost_as_pymoo_ga``): only the time differs.

Per run: ``total_s`` (whole ``fit_test``: read, condition, calibrate, final
run and metrics), ``elapsed_s`` (the optimization), ``kernel_s`` (inside the
simulation kernel, ``result.kernel_s``), ``overhead_s = elapsed - kernel``
(the optimizer library plus crashlpm's decode, about 0.1 ms per population),
``overhead_per_gen_ms``, ``nfev``, ``generations``, ``cost`` and the metric
errors ``dCm_cm`` (model - test maximum crush, cm) and ``dtm_ms`` (model -
test time of maximum crush, ms). Progress goes to stderr.

``--models`` adds one default fit of the occupant model (demo channels 1 + 2)
and of the two-vehicle model (v07292 channels 145 + 271, 56.7 km/h each).
"""

from __future__ import annotations

import os

# one core means one BLAS thread as well: numpy's OpenBLAS starts its threads at
# import, and sched_setaffinity(0) later pins only the calling thread
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import cProfile  # noqa: E402
import datetime as _dt  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / ".." / "shared" / "data" / "nhtsa"
GA_SEED_SIZE = {"pop_size": 200, "max_generations": 300}
OTHERS = ("cmaes", "pso", "lsq", "slsqp", "ip", "de+lsq", "cmaes+lsq", "ga+lsq")
#: tiny settings used to import every library and warm the kernels
WARM = {"ga": {"pop_size": 10, "max_generations": 3},
        "de": {"pop_size": 24, "max_generations": 3},
        "cmaes": {"pop_size": 6, "max_generations": 3},
        "pso": {"pop_size": 10, "max_generations": 3},
        "lsq": {"starts": 1, "screen": 8, "max_iterations": 3},
        "slsqp": {"starts": 1, "screen": 8, "max_iterations": 3},
        "ip": {"starts": 1, "screen": 8, "max_iterations": 3}}


def log(*args) -> None:
    print(*args, file=sys.stderr, flush=True)


# -- environment ----------------------------------------------------------------------

def pin() -> int | None:
    """Pin this process to one CPU (the lowest it may run on); return it or None."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return cpu
    except OSError:
        return None


def emit(report: dict, out: str | None, *, indent: int = 2) -> None:
    """Print ``report`` as JSON (numpy values converted, NaN as null) and, with
    ``out``, write it there atomically."""
    from crashlpm.io.atomic import dumps_json, write_text_atomic

    text = dumps_json(report, indent=indent)
    print(text)
    if out:
        write_text_atomic(out, text + "\n")


def _cpu_name() -> str:
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def machine(pinned: int | None) -> dict:
    import cma
    import numba
    import pymoo
    import scipy

    import crashlpm

    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "cpu": _cpu_name(), "cpus": os.cpu_count(), "pinned_cpu": pinned,
        "platform": platform.platform(), "python": platform.python_version(),
        "crashlpm": crashlpm.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
        "pymoo": pymoo.__version__, "cma": cma.__version__, "numba": numba.__version__,
        "loadavg_start": None if load is None else [round(x, 2) for x in load],
        "command": " ".join([Path(sys.executable).name] + sys.argv),
        "blas_threads": {v: os.environ.get(v) for v in ("OPENBLAS_NUM_THREADS",
                                                          "OMP_NUM_THREADS")},
    }


def fits(*, with_data: bool = True) -> list[dict]:
    """The fits of the benchmark: the demo, and v10146 channel 93 when present."""
    out = [{"name": "demo ch1", "path": "embedded:demo", "channel": 1}]
    v10146 = DATA / "v10146"
    if with_data and v10146.is_dir():
        out.append({"name": "v10146 ch93", "path": str(v10146.resolve()), "channel": 93})
    return out


# -- one fit ------------------------------------------------------------------------

def row(result, total_s: float | None = None) -> dict:
    """The figures of one calibration result."""
    mt, mm = result.metrics_test, result.metrics_model
    gens = max(int(result.generations), 1)
    over = result.elapsed_s - result.kernel_s

    def diff(key, scale):
        a, b = mm.get(key), mt.get(key)
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
            return None
        return round((a - b) * scale, 4)

    return {
        "optimizer": result.optimizer, "seed": result.seed,
        "total_s": None if total_s is None else round(total_s, 4),
        "elapsed_s": round(result.elapsed_s, 4), "kernel_s": round(result.kernel_s, 4),
        "overhead_s": round(over, 4), "overhead_per_gen_ms": round(1e3 * over / gens, 3),
        "kernel_share": round(result.kernel_s / max(result.elapsed_s, 1e-12), 3),
        "nfev": result.nfev, "generations": result.generations, "cost": result.cost,
        "dCm_cm": diff("max_crush_m", 100.0), "dtm_ms": diff("time_of_max_crush_s", 1e3),
        "termination": result.termination,
    }


def run_fit(fit: dict, optimizer: str | None = None, *, seed: int = 0,
            settings: dict | None = None, model=None, **kw) -> dict:
    """One ``fit_test`` of ``fit`` timed; its :func:`row`."""
    from crashlpm.calibrate.session import fit_test
    from crashlpm.models import get_model

    model = model or get_model("kelvin-piecewise")
    args = dict(kw)
    if optimizer is not None:
        args["optimizer"] = optimizer
    if settings:
        args["settings"] = settings
    t0 = time.perf_counter()
    res = fit_test(fit["path"], model, channel=fit["channel"], seed=seed, **args)
    out = row(res, time.perf_counter() - t0)
    out["fit"] = fit["name"]
    if optimizer is None:
        out["optimizer"] = res.optimizer + " (default)"
    if settings:
        out["settings"] = dict(settings)
    return out


def warm(fit_list) -> dict:
    """Import every library and load (or compile) every kernel used; seconds taken."""
    from crashlpm.calibrate import OPTIMIZERS

    t0 = time.perf_counter()
    first = run_fit(fit_list[0])["total_s"]
    for f in fit_list:
        for name in OPTIMIZERS:
            run_fit(f, name, settings=WARM[name])
    return {"first_default_fit_s": first, "warm_all_s": round(time.perf_counter() - t0, 3)}


def summary(rows: list[dict]) -> dict:
    """Median, min and max of the timing columns of repeated runs."""
    out = {"runs": len(rows)}
    for key in ("total_s", "elapsed_s", "kernel_s", "overhead_s", "overhead_per_gen_ms",
                "cost", "dCm_cm", "dtm_ms"):
        vals = [r[key] for r in rows if r.get(key) is not None]
        if vals:
            out[key] = {"median": float(np.median(vals)), "min": float(min(vals)),
                        "max": float(max(vals))}
    return out


# -- library overhead with a free cost ------------------------------------------------

class FreeProblem:
    """A problem with the interface the global runners use and a cost of ~nothing."""

    def __init__(self, dim: int):
        from crashlpm.calibrate.problem import Counters

        self.dim = dim
        self.counters = Counters()
        self.calls = 0
        self.cost_s = 0.0

    def cost(self, Z):
        t0 = time.perf_counter()
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        c = ((Z - 0.3) ** 2).sum(axis=1)
        self.counters.nfev += Z.shape[0]
        self.calls += 1
        j = int(np.argmin(c))
        if c[j] < self.counters.best:
            self.counters.best, self.counters.best_z = float(c[j]), Z[j].copy()
        self.cost_s += time.perf_counter() - t0
        return c


def library_overhead(dim: int, *, repeats: int = 2, ga_gens: int = 300) -> list[dict]:
    """Own time per generation of each global optimizer at its default settings."""
    from crashlpm.calibrate import optimizers as O

    cases = [("ga", O.optimizer_settings("ga", {"max_generations": ga_gens}, dim=dim)),
             ("de", O.optimizer_settings("de", dim=dim)),
             ("cmaes", O.optimizer_settings("cmaes", dim=dim)),
             ("pso", O.optimizer_settings("pso", dim=dim))]
    out = []
    for name, conf in cases:
        best = None
        for _ in range(repeats):
            p = FreeProblem(dim)
            t0 = time.perf_counter()
            nit = O._RUNNERS[name](p, 0, **conf).nit
            el = time.perf_counter() - t0
            if best is None or el < best[0]:
                best = (el, p, max(nit, 1))
        el, p, nit = best
        out.append({"optimizer": name, "settings": conf, "generations": nit,
                    "population": round(p.counters.nfev / max(p.calls, 1), 1),
                    "seconds": round(el, 4), "cost_s": round(p.cost_s, 4),
                    "per_gen_ms": round(1e3 * (el - p.cost_s) / nit, 3)})
    return out


# -- GA variants (the proposed change, patched in for this process only) ---------------

def _tournament_vectorised(pop, P, random_state=None, **kwargs):
    """pymoo's ``comp_by_cv_and_fitness`` for an unconstrained problem, on arrays."""
    F = pop.get("F")[:, 0]
    a, b = P[:, 0], P[:, 1]
    S = np.where(F[a] < F[b], a, b)
    for i in np.flatnonzero(F[a] == F[b]):  # ties: pymoo's own draw, in pymoo's order
        S[i] = random_state.choice([a[i], b[i]])
    return S[:, None].astype(int)


def ga_pymoo_vectorised_tournament(problem, seed, pop_size, max_generations, tol=0.0,
                                   period=30):
    """crashlpm's pymoo GA with only the tournament comparator replaced."""
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.operators.selection.tournament import TournamentSelection

    from crashlpm.calibrate import adapters as A

    alg = GA(pop_size=int(pop_size), eliminate_duplicates=False,
             selection=TournamentSelection(func_comp=_tournament_vectorised))
    return A._pymoo(problem, alg, seed, int(max_generations), float(tol), int(period))


def ga_pymoo_operators_on_arrays(problem, seed, pop_size, max_generations, tol=0.0,
                                 period=30):
    """pymoo GA's operators, one generation = numpy arrays only.

    The same steps as ``pymoo.algorithms.soo.nonconvex.ga.GA`` with
    ``eliminate_duplicates=False``: uniform random sampling; binary
    tournament on fitness from random permutations (ties drawn as pymoo draws them);
    pymoo's ``SBX`` (eta 15, crossover probability 0.9 per mating) and ``PM``
    (eta 20, 1/n_var per variable, applied to 90 % of the offspring) through
    their array methods; (mu + lambda) fitness survival. What it leaves out
    is pymoo's ``Individual``/``Population`` bookkeeping.
    """
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM

    from crashlpm.calibrate import adapters as A
    from crashlpm.calibrate import optimizers as O

    n_gen, n0 = int(max_generations), problem.counters.nfev
    rs = np.random.default_rng(O._seed32(seed))
    n, d = int(pop_size), problem.dim
    box = PymooProblem(n_var=d, n_obj=1, xl=0.0, xu=1.0)
    sbx, pm = SBX(), PM()
    X = rs.random((n, d))
    F = O._finite(problem.cost(X))
    n_mat = math.ceil(n / 2)
    n_perm = math.ceil(4 * n_mat / n)
    for _ in range(1, int(n_gen)):
        P = np.concatenate([rs.permutation(n) for _ in range(n_perm)])[: 4 * n_mat]
        P = P.reshape(-1, 2)
        fa, fb = F[P[:, 0]], F[P[:, 1]]
        W = np.where(fa < fb, P[:, 0], P[:, 1])
        for i in np.flatnonzero(fa == fb):  # ties (penalised sets): as pymoo draws them
            W[i] = rs.choice([P[i, 0], P[i, 1]])
        W = W.reshape(n_mat, 2)
        parents = np.stack([X[W[:, 0]], X[W[:, 1]]])
        cross = rs.random(n_mat) < 0.9
        Q = sbx._do(box, parents, random_state=rs)
        off = np.where(cross[None, :, None], Q, parents).reshape(-1, d)[:n]
        mutated = pm._do(box, off, random_state=rs)
        mut = rs.random(n) <= 0.9
        off[mut] = mutated[mut]
        Fo = O._finite(problem.cost(off))
        Xa, Fa = np.vstack([X, off]), np.concatenate([F, Fo])
        keep = np.argsort(Fa, kind="stable")[:n]
        X, F = Xa[keep], Fa[keep]
    return A.finish(problem, "ga", X[0], n_gen, "max_gen", False,
                    f"GA on arrays (pymoo SBX/PM): {n_gen} generations", "max_generations", n0)


VARIANTS = {"pymoo GA, vectorised tournament": ga_pymoo_vectorised_tournament,
            "pymoo GA operators on arrays": ga_pymoo_operators_on_arrays}


@contextlib.contextmanager
def ga_runner(fn):
    from crashlpm.calibrate import optimizers as O

    orig = O._RUNNERS["ga"]
    O._RUNNERS["ga"] = fn
    try:
        yield
    finally:
        O._RUNNERS["ga"] = orig


def ga_pymoo_duplicate_elimination(problem, seed, pop_size, max_generations, tol=0.0,
                                   period=30):
    """crashlpm's pymoo GA with pymoo's default duplicate elimination turned back on."""
    from pymoo.algorithms.soo.nonconvex.ga import GA

    from crashlpm.calibrate import adapters as A

    return A._pymoo(problem, GA(pop_size=int(pop_size), eliminate_duplicates=True), seed,
                    int(max_generations), float(tol), int(period))


def free_overhead_variants(dim: int, n_gen: int = 300) -> list[dict]:
    """Own time per generation of the GA variants with a free cost."""
    out = []
    cases = {**VARIANTS, "pymoo GA with duplicate elimination": ga_pymoo_duplicate_elimination}
    for name, fn in cases.items():
        best = None
        for _ in range(2):
            p = FreeProblem(dim)
            t0 = time.perf_counter()
            fn(p, 0, GA_SEED_SIZE["pop_size"], n_gen)
            el = time.perf_counter() - t0
            best = el - p.cost_s if best is None else min(best, el - p.cost_s)
        out.append({"variant": name, "per_gen_ms": round(1e3 * best / n_gen, 3)})
    return out


# -- profile of the pymoo GA ----------------------------------------------------------

_STAGES = {
    "mating (selection+crossover+mutation)": ("pymoo/core/mating.py", "_do"),
    "  selection (tournament)": ("pymoo/core/selection.py", "do"),
    "  crossover (SBX + Population.new)": ("pymoo/core/crossover.py", "do"),
    "  mutation (PM)": ("pymoo/core/mutation.py", "do"),
    "  repair (NoRepair: copies X)": ("pymoo/core/repair.py", "do"),
    "survival (FitnessSurvival)": ("pymoo/core/survival.py", "do"),
    "evaluator (incl. the problem)": ("pymoo/core/evaluator.py", "eval"),
    "  problem cost (crashlpm Problem.cost)": ("crashlpm/calibrate/problem.py", "cost"),
    "  simulation kernel (numba)": ("crashlpm/models/kernel_sdof.py", "sdof_kernel"),
    "optimum + termination (_post_advance)": ("pymoo/core/algorithm.py", "_post_advance"),
    "infill (mating + Population.set n_gen, n_iter)": ("pymoo/core/algorithm.py", "infill"),
    "Individual.__init__": ("pymoo/core/individual.py", "__init__"),
    "Population.get": ("pymoo/core/population.py", "get"),
    "Population.set": ("pymoo/core/population.py", "set"),
}


def _cum(st, fname: str, func: str) -> tuple[float, int]:
    """Cumulative seconds and calls of ``func`` in files ending with ``fname``."""
    cum, calls = 0.0, 0
    for (path, _line, name), (_cc, nc, _tt, ct, _callers) in st.items():
        if name == func and path.replace(os.sep, "/").endswith(fname):
            cum += ct
            calls += nc
    return cum, calls


def time_split(fit: dict, optimizer: str, settings: dict | None = None, *,
               seed: int = 0) -> dict:
    """Where one fit's optimization time goes, timed (not profiled).

    Wraps, for this one run, the model class's ``_kernel`` (the compiled loop
    and its thin Python call), ``Problem.cost``/``Problem.residuals`` and
    ``ParameterSpace.decode`` with timers. Seconds of: the compiled kernel;
    crashlpm's Python around it that ``result.kernel_s`` also counts
    (parameter checks, coefficient tables, flags, sums to costs); decoding
    box points and the counters; and the optimizer library (the rest).
    """
    from crashlpm.calibrate import fit as FIT
    from crashlpm.calibrate import problem as PR
    from crashlpm.calibrate import space as SP
    from crashlpm.calibrate.session import fit_test
    from crashlpm.models import get_model

    model = get_model("kelvin-piecewise")
    acc = {"kernel": 0.0, "problem": 0.0, "decode": 0.0, "inside": False}

    def timed(fn, key):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                if acc["inside"]:  # only while the optimizer runs
                    acc[key] += time.perf_counter() - t0
        return wrapper

    def inside(fn):
        def wrapper(*a, **k):
            acc["inside"] = True
            try:
                return fn(*a, **k)
            finally:
                acc["inside"] = False
        return wrapper

    cls = type(model)
    saved = [(cls, "_kernel", cls.__dict__.get("_kernel")),
             (PR.Problem, "cost", PR.Problem.cost),
             (PR.Problem, "residuals", PR.Problem.residuals),
             (SP.ParameterSpace, "decode", SP.ParameterSpace.decode),
             (FIT, "run_optimizer", FIT.run_optimizer)]
    FIT.run_optimizer = inside(FIT.run_optimizer)
    cls._kernel = timed(cls._kernel, "kernel")
    PR.Problem.cost = timed(PR.Problem.cost, "problem")
    PR.Problem.residuals = timed(PR.Problem.residuals, "problem")
    SP.ParameterSpace.decode = timed(SP.ParameterSpace.decode, "decode")
    try:
        res = fit_test(fit["path"], model, channel=fit["channel"], optimizer=optimizer,
                       settings=settings, seed=seed)
    finally:
        for owner, name, fn in saved:
            if fn is None:
                delattr(owner, name)  # the method was inherited
            else:
                setattr(owner, name, fn)
    kernel = acc["kernel"]
    split = {
        "compiled kernel": kernel,
        "crashlpm around the kernel (in kernel_s)": res.kernel_s - kernel,
        "decode + counters": acc["problem"] - res.kernel_s,
        "optimizer library": res.elapsed_s - acc["problem"],
    }
    gens = max(res.generations, 1)
    return {"fit": fit["name"], "optimizer": optimizer, "settings": settings,
            "elapsed_s": round(res.elapsed_s, 4), "kernel_s": round(res.kernel_s, 4),
            "generations": res.generations, "nfev": res.nfev,
            "split_s": {k: round(v, 4) for k, v in split.items()},
            "split_per_gen_ms": {k: round(1e3 * v / gens, 3) for k, v in split.items()},
            "split_share": {k: round(v / res.elapsed_s, 3) for k, v in split.items()}}


def ga_profile(fit: dict) -> dict:
    """cProfile of one pymoo GA fit of the seed's size: pymoo's stages.

    Cumulative seconds of mating (selection, crossover, mutation, repair),
    survival, the evaluator (with the problem inside), the optimum and
    termination update, and the pymoo files with the most own time.
    Profiling slows Python code more than compiled code: read shares.
    """
    from crashlpm.calibrate.session import fit_test
    from crashlpm.models import get_model

    model = get_model("kelvin-piecewise")
    prof = cProfile.Profile()
    prof.enable()
    res = fit_test(fit["path"], model, channel=fit["channel"], optimizer="ga",
                   settings=GA_SEED_SIZE, seed=0)
    prof.disable()
    st = pstats.Stats(prof).stats
    run, _ = _cum(st, "crashlpm/calibrate/optimizers.py", "run_optimizer")
    stages = {}
    for label, (fname, func) in _STAGES.items():
        cum, calls = _cum(st, fname, func)
        stages[label] = {"cum_s": round(cum, 4), "share": round(cum / run, 3),
                         "calls": calls}
    own: dict[str, float] = {}
    for (path, _line, _name), (_cc, _nc, tt, _ct, _callers) in st.items():
        p = path.replace(os.sep, "/")
        if "/pymoo/" in p:
            key = "pymoo/" + p.split("/pymoo/", 1)[1]
            own[key] = own.get(key, 0.0) + tt
    top = sorted(own.items(), key=lambda kv: -kv[1])[:10]
    return {"fit": fit["name"], "generations": res.generations,
            "profiled_run_optimizer_s": round(run, 3), "stages": stages,
            "pymoo_own_time_by_file_s": {k: round(v, 4) for k, v in top},
            "pymoo_own_time_total_s": round(sum(own.values()), 4)}


# -- main -----------------------------------------------------------------------------

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3, help="seeds of the repeated fits (3)")
    ap.add_argument("--quick", action="store_true", help="demo only, one seed, no study")
    ap.add_argument("--no-study", action="store_true",
                    help="skip the library-overhead study, the profile and the GA variants")
    ap.add_argument("--models", action="store_true",
                    help="add one occupant (demo) and one two-vehicle (v07292) fit")
    ap.add_argument("--out", help="also write the JSON to this file")
    args = ap.parse_args(argv)
    seeds = range(1 if args.quick else max(1, args.seeds))
    cpu = pin()
    report = {"machine": machine(cpu)}
    fl = fits(with_data=not args.quick)
    t_start = time.perf_counter()
    log("warming the numba cache and importing the optimizer libraries ...")
    report["warm"] = warm(fl)
    report["fits"] = [f["name"] for f in fl]

    report["default"], report["ga_seed_size"], report["others"] = [], [], []
    for f in fl:
        rows = [run_fit(f, seed=s) for s in seeds]
        report["default"].append({"fit": f["name"], "rows": rows, "summary": summary(rows)})
        log(f"default {f['name']}: " + ", ".join(f"{r['elapsed_s']:.2f}s" for r in rows))
        rows = [run_fit(f, "ga", seed=s, settings=GA_SEED_SIZE) for s in seeds]
        report["ga_seed_size"].append({"fit": f["name"], "rows": rows,
                                       "summary": summary(rows)})
        log(f"ga 200x300 {f['name']}: " + ", ".join(f"{r['elapsed_s']:.2f}s" for r in rows))
        for name in OTHERS:
            r = run_fit(f, name, seed=0)
            report["others"].append(r)
            log(f"{name} {f['name']}: {r['elapsed_s']:.2f}s cost {r['cost']:.4g}")

    if not (args.quick or args.no_study):
        from crashlpm.calibrate.session import fit_test
        from crashlpm.models import get_model

        dim = len(fit_test(fl[0]["path"], get_model("kelvin-piecewise"), channel=fl[0]["channel"],
                           settings={"max_generations": 1}).space["free"])
        log("library overhead with a free cost ...")
        report["library_overhead"] = {"dim": dim, "rows": library_overhead(dim),
                                      "ga_variants": free_overhead_variants(dim)}
        log("time split of the default fit and the GA; profile of the pymoo GA ...")
        report["time_split"] = [time_split(f, name, conf) for f in fl
                                for name, conf in (("de", None), ("ga", GA_SEED_SIZE))]
        report["ga_profile"] = ga_profile(fl[-1])
        report["ga_variants"] = []
        for vname, fn in VARIANTS.items():
            with ga_runner(fn):
                for f in fl:
                    rows = [run_fit(f, "ga", seed=s, settings=GA_SEED_SIZE) for s in seeds]
                    ref = next(b["rows"] for b in report["ga_seed_size"] if b["fit"] == f["name"])
                    for r, r0 in zip(rows, ref):
                        r["same_cost_as_pymoo_ga"] = r["cost"] == r0["cost"]
                    report["ga_variants"].append({"variant": vname, "fit": f["name"],
                                                  "rows": rows, "summary": summary(rows)})
                    log(f"{vname} {f['name']}: "
                        + ", ".join(f"{r['elapsed_s']:.2f}s" for r in rows))

    if args.models:
        from crashlpm.models import get_model

        demo = {"name": "demo ch1+ch2 occupant", "path": "embedded:demo", "channel": 1}
        report["models"] = [run_fit(demo, model=get_model("occupant"), channel2=2,
                                    mass2_kg=75.0)]
        report["models"][-1]["model"] = "occupant"
        v07292 = DATA / "v07292"
        if v07292.is_dir():
            tv = {"name": "v07292 ch145+ch271 two-vehicle", "path": str(v07292.resolve()),
                  "channel": 145}
            report["models"].append(run_fit(tv, model=get_model("two-vehicle"), channel2=271,
                                            speed_kmh=56.7, speed2_kmh=56.7))
            report["models"][-1]["model"] = "two-vehicle"
        for r in report["models"]:
            log(f"{r['model']} {r['fit']}: {r['elapsed_s']:.2f}s")

    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    report["machine"]["loadavg_end"] = None if load is None else [round(x, 2) for x in load]
    report["wall_s"] = round(time.perf_counter() - t_start, 2)
    emit(report, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
