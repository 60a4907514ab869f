"""crashlpm's Latin hypercube draws scipy.stats.qmc's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import qmc

from crashlpm.calibrate.sampling import latin_hypercube


@pytest.mark.parametrize("d, n", [(1, 5), (3, 10), (13, 60), (25, 200)])
def test_a_generator_seed_gives_qmcs_points_and_leaves_the_parent_where_qmc_does(d, n):
    mine, theirs = np.random.default_rng(7), np.random.default_rng(7)
    for _ in range(2):   # two draws from one parent: each spawns its own child
        np.testing.assert_array_equal(latin_hypercube(d, n, mine),
                                      qmc.LatinHypercube(d=d, seed=theirs).random(n))
    assert mine.random() == theirs.random()


def test_an_integer_seed_gives_qmcs_points_and_each_column_is_stratified():
    z = latin_hypercube(4, 50, 3)
    np.testing.assert_array_equal(z, qmc.LatinHypercube(d=4, seed=3).random(50))
    for col in z.T:
        np.testing.assert_array_equal(np.sort(np.floor(col * 50)), np.arange(50))
