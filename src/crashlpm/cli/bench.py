"""``crashlpm bench``: engine throughput against a plain Python loop.

Times ``kelvin-piecewise`` with a population of 200 on a 10 kHz, 0.15 s
pulse, the objective of Munyazikwiye et al. 2018 (Eq. 7) summed inside the compiled kernel, and the
same model as a plain Python loop in the same run (see
:mod:`crashlpm.models.bench`).
"""

from __future__ import annotations

import argparse

from .common import positive_float, print_json, whole_number
from .help_text import ExamplesFormatter, examples

__all__ = ["add_parser", "run"]


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("bench", help="time the simulation engine against a plain Python loop",
                       description="Model steps per second of the compiled engine "
                       "(kelvin-piecewise, objective in the kernel) and of a plain Python "
                       "loop of the same model, measured in the same run.",
        formatter_class=ExamplesFormatter, epilog=examples(
        "crashlpm bench",
        "crashlpm bench --model two-vehicle --json"))
    p.add_argument("--model", default="kelvin-piecewise", metavar="NAME",
                   help="model family to time (default kelvin-piecewise, against a plain "
                   "Python loop; any other against kelvin-piecewise's kernel in the same run)")
    p.add_argument("--population", type=whole_number(1), default=200, metavar="N",
                   help="parameter sets per kernel call (default 200)")
    p.add_argument("--scheme", default="verlet", choices=("verlet", "euler-seed"),
                   help="integration scheme (default verlet)")
    p.add_argument("--min-time", type=positive_float, default=1.0, metavar="S",
                   help="time the kernel for at least S seconds (default 1)")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p


def run(args: argparse.Namespace) -> int:
    from ..models.bench import run_benchmark

    res = run_benchmark(model=args.model, population=args.population, scheme=args.scheme,
                        min_time_s=args.min_time)
    if args.json:
        print_json(res.to_dict())
        return 0
    print(f"{res.model}, {res.scheme}, population {res.population}, {res.samples} samples "
          f"at {1 / res.dt_s:g} Hz, objective in the kernel")
    print(f"  engine:      {res.steps_per_second:.3e} model steps/s "
          f"(median {res.steps_per_second_median:.3e}, {res.repeats} calls)")
    if res.python_steps_per_second is None:
        print(f"  kelvin-piecewise kernel, same run: {res.single_vehicle_steps_per_second:.3e} "
              f"model steps/s; {res.model} at {100 * res.relative_to_single:.0f} % of it")
        return 0
    print(f"  plain loop:  {res.python_steps_per_second:.3e} model steps/s "
          f"({res.python_sets} sets)")
    print(f"  ratio:       {res.ratio:.0f}x   (objectives agree to {res.objective_rel_diff:.1e})")
    return 0
