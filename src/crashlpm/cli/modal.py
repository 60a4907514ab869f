"""``crashlpm modal``: linear analysis of the double spring-mass-damper (Mnyazikwiye et al. 2013).

Prints the state matrix ``A`` (and ``B``, ``C``, ``D``), the eigenvalues
as ``[re, im]`` pairs, the natural frequencies ``|lambda|`` (rad/s; the
MATLAB ``damp`` convention, for a real pole a decay rate), the undamped
natural frequencies ``sqrt(eig(M^-1 K))`` (rad/s), the damping ratios and
the transfer function ``num``/``den`` (highest power first) from the impact
force to the chassis acceleration.
"""

from __future__ import annotations

import argparse

from ..errors import InputError
from .common import format_table, print_json
from .help_text import ExamplesFormatter, examples
from .simulate import add_run_options, resolve

__all__ = ["add_parser", "run"]


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("modal", help="state space, poles and transfer function of double-smd",
                       description="Linear analysis of the double spring-mass-damper model "
                       "(chassis M1 = --mass-kg, compartment M2 = --mass2-kg). Only "
                       "double-smd is linear: the other models' elements are piecewise, "
                       "rate-dependent or unload plastically, and have no state matrix.",
                       formatter_class=ExamplesFormatter, epilog=examples(
                           "crashlpm modal --model double-smd --params P.json "
                           "--mass-kg 1200 --mass2-kg 300",
                           "crashlpm modal --params double-smd-fit.json --json"))
    add_run_options(p, modal=True)
    return p


def _poly(coefs) -> str:
    n = len(coefs) - 1
    terms = []
    for i, c in enumerate(coefs):
        if c == 0:
            continue
        power = n - i
        s = "" if power == 0 else ("s" if power == 1 else f"s^{power}")
        terms.append(f"{c:.6g}{(' ' + s) if s else ''}")
    return " + ".join(terms) or "0"


def run(args: argparse.Namespace) -> int:
    from ..families import FAMILIES

    model, params, masses = resolve(args, modal=True)
    if not FAMILIES[model.name].modal:
        where = "" if args.model else f"{args.params}: "  # the file's model
        modal = ", ".join(n for n, f in FAMILIES.items() if f.modal)
        raise InputError(f"{where}modal analysis is defined for {modal}, not {model.name!r}")
    ss = model.state_space(params, mass_kg=masses["mass_kg"], mass2_kg=masses["mass2_kg"])
    out = ss.to_dict()
    if args.json:
        print_json(out)
        return 0
    print(f"double-smd  M1 {ss.masses_kg[0]:g} kg (chassis), M2 {ss.masses_kg[1]:g} kg "
          "(compartment)")
    print("A =")
    for row in out["A"]:
        print("  " + "  ".join(f"{v:12.6g}" for v in row))
    rows = [[f"{re:.6g}{im:+.6g}j", w, z] for (re, im), w, z in zip(
        out["eigenvalues"], out["natural_frequencies_rad_s"], out["damping_ratios"])]
    print(format_table(["eigenvalue", "|lambda| rad/s", "damping ratio"], rows,
                       align="lrr"))
    print("|lambda|: natural_frequencies_rad_s, MATLAB damp's convention; "
          "a real pole's is a decay rate")
    undamped = ", ".join(f"{w:.6g}" for w in out["undamped_natural_frequencies_rad_s"])
    print(f"undamped natural frequencies sqrt(eig(M^-1 K)): {undamped} rad/s")
    print(f"H(s) = ({_poly(out['num'])}) / ({_poly(out['den'])})")
    return 0
