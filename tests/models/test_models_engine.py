"""The engine's seams: packed kernel inputs, one compiled signature, old import paths."""

from __future__ import annotations

import numpy as np

from crashlpm.models import Reference, get_model
from crashlpm.models.kernel_sdof import (
    P_HINGE,
    P_LIN,
    P_MINV,
    P_V0,
    S_DT,
    S_HINGES,
    S_N,
    pack_sdof,
    sdof_kernel,
)

M, V0 = 1500.0, 15.0


def test_pack_sdof_puts_body_lines_and_hinges_in_their_named_rows():
    m = get_model("kelvin-piecewise")
    coef = m.element.coefficients(m.vector(m.typical())[None, :])
    body = np.array([[1.0 / M], [V0], [0.0]])
    par, cfg = pack_sdof(coef.lin, coef.hk, coef.hb, coef.hc, coef.hw, body, scheme=1,
                         plastic=0, fast=1, nterm=4, gate=0.0, floor=0.0, dt=1e-4, n=11,
                         store=1)
    nh = coef.hk.shape[0]
    assert par.shape == (P_HINGE + 4 * nh, 1) and cfg[S_HINGES] == nh
    assert par[P_MINV, 0] == 1.0 / M and par[P_V0, 0] == V0
    np.testing.assert_array_equal(par[P_LIN:P_LIN + 10], coef.lin)
    np.testing.assert_array_equal(par[P_HINGE + 3 * nh:], coef.hw)
    assert cfg[S_N] == 11 and cfg[S_DT] == 1e-4


def test_one_mass_kernel_runs_every_path_with_one_compiled_signature():
    runs = [("kelvin-piecewise", {}, "verlet"), ("kelvin-piecewise", {}, "euler-seed"),
            ("kelvin-piecewise", {"breakpoints": 4}, "rk4"),
            ("kelvin-cubic", {"unloading": "plastic"}, "verlet"),
            ("front-structure", {}, "verlet")]
    for name, opts, scheme in runs:
        model = get_model(name, **opts)
        r = model.simulate(model.typical(), mass_kg=M, speed_mps=V0, duration=0.05,
                           scheme=scheme, step_check="flag")
        ref = Reference.from_arrays(r.t, a=r.a, v=r.v, x=r.x)
        terms = model.objective(model.matrix(model.typical()), ref, mass_kg=M, speed_mps=V0,
                                scheme=scheme, terms="sae_a")
        # the run against its own response
        assert terms.sae_a[0, 0] <= 1e-12 * np.abs(r.a).sum()
    assert len(sdof_kernel.signatures) == 1


def test_the_family_modules_still_export_the_engine_they_used_to_hold():
    from crashlpm.models import engine_chain, engine_sdof, kelvin, occupant
    from crashlpm.models.base import Prepared
    from crashlpm.models.engine import Prepared as EnginePrepared

    assert kelvin.contact_limits is engine_sdof.contact_limits
    assert kelvin.run_sdof is engine_sdof.run_sdof and kelvin.KU_RATIO is engine_sdof.KU_RATIO
    assert occupant.run_chain is engine_chain.run_chain
    assert Prepared is EnginePrepared


def test_chain_kernel_runs_every_two_mass_family_with_one_compiled_signature():
    from crashlpm.models.kernel_2dof import _accel, _record2, chain_kernel

    runs = [("occupant", {}, "verlet"), ("occupant", {"variant": "front"}, "rk4"),
            ("occupant", {"variant": "piecewise", "unloading": "plastic"}, "euler-seed"),
            ("double-smd", {}, "verlet")]
    for name, opts, scheme in runs:
        model = get_model(name, **opts)
        r = model.simulate(model.typical(), mass_kg=M, speed_mps=V0, mass2_kg=80.0,
                           duration=0.05, scheme=scheme, step_check="flag")
        assert np.isfinite(r.bodies[1].a).all()
    assert len(chain_kernel.signatures) == 1
    # its helpers compile once too (none when the kernel came from the cache)
    assert len(_accel.signatures) <= 1 and len(_record2.signatures) <= 1
