"""The polish's least squares in dim + 1 rows: the same problem for scipy's trf.

:func:`crashlpm.calibrate.polish.compress` replaces the residual vector of
every sample (thousands of rows) and its Jacobian by ``dim + 1`` rows with
the same sum of squares, the same gradient and the same Gauss-Newton
matrix, so the trust-region steps are those of the full problem.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares

from crashlpm.calibrate.polish import compress


def _check(r, J):
    f, Jf = compress(r, J)
    assert f.shape == (J.shape[0] + 1,) and Jf.shape == (J.shape[0] + 1, J.shape[0])
    assert f @ f == pytest.approx(r @ r, rel=1e-12)
    assert np.allclose(Jf.T @ Jf, J @ J.T, rtol=1e-10, atol=1e-10 * np.abs(J @ J.T).max())
    assert np.allclose(Jf.T @ f, J @ r, rtol=1e-9, atol=1e-9 * np.abs(J @ r).max())
    # the Gauss-Newton model of any step is the full problem's
    for p in np.random.default_rng(1).standard_normal((5, J.shape[0])):
        full = np.sum((r + J.T @ p) ** 2)
        assert np.sum((f + Jf @ p) ** 2) == pytest.approx(full, rel=1e-9)


def test_compressed_rows_keep_the_cost_gradient_and_gauss_newton_model():
    rng = np.random.default_rng(0)
    J = rng.standard_normal((6, 3000)) * np.logspace(0, 4, 6)[:, None]
    _check(rng.standard_normal(3000), J)


def test_a_parameter_the_residuals_cannot_see_gets_rows_of_zeros():
    rng = np.random.default_rng(2)
    J = rng.standard_normal((4, 500))
    J[2] = 0.0  # e.g. a force node beyond the test's crush
    _check(rng.standard_normal(500), J)
    f, Jf = compress(rng.standard_normal(500), J)
    assert np.allclose(Jf[:, 2], 0.0) and np.isfinite(f).all()


def test_trf_on_the_compressed_rows_takes_the_full_problems_path():
    """An exponential decay fitted to 2000 noisy samples: trf from the same start
    ends at the same point, in the same number of evaluations, either way."""
    t = np.linspace(0.0, 1.0, 2000)
    y = 2.0 * np.exp(-3.0 * t) + 0.5 + 0.01 * np.random.default_rng(3).standard_normal(t.size)

    def resid(p):
        return p[0] * np.exp(-p[1] * t) + p[2] - y

    def jac_rows(p):
        e = np.exp(-p[1] * t)
        return np.vstack([e, -p[0] * t * e, np.ones_like(t)])

    full = least_squares(resid, [1.0, 1.0, 0.0], jac=lambda p: jac_rows(p).T, method="trf",
                         bounds=([0, 0, -1], [5, 10, 1]), x_scale="jac", ftol=1e-10,
                         xtol=1e-10, gtol=1e-10)
    small = least_squares(lambda p: compress(resid(p), jac_rows(p))[0], [1.0, 1.0, 0.0],
                          jac=lambda p: compress(resid(p), jac_rows(p))[1], method="trf",
                          bounds=([0, 0, -1], [5, 10, 1]), x_scale="jac", ftol=1e-10,
                          xtol=1e-10, gtol=1e-10)
    assert np.allclose(small.x, full.x, rtol=1e-7)
    assert small.cost == pytest.approx(full.cost, rel=1e-10)
    assert small.nfev == full.nfev
