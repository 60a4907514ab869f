"""Latin hypercube draws without importing scipy.stats.

:func:`latin_hypercube` draws what ``scipy.stats.qmc.LatinHypercube(d=d,
seed=seed).random(n)`` draws (scrambled, strength 1, no optimization), from the
same random numbers in the same order, so that a seeded calibration gives the
same start either way; crashlpm's tests check that the two agree to the last
bit. Importing scipy.stats for it took about 0.35 s of CPU in every fit,
longer than the draws of a whole calibration.
"""

from __future__ import annotations

import numpy as np

__all__ = ["latin_hypercube"]


def latin_hypercube(d: int, n: int, seed: int | np.random.Generator | None) -> np.ndarray:
    """``n`` points of a Latin hypercube in ``[0, 1)^d``.

    Parameters
    ----------
    d, n : int
        Dimension and number of points.
    seed : int, Generator or None
        An integer or None seeds a new generator; a Generator is not drawn from
        itself: a child generator spawned from it is (as scipy.stats.qmc does),
        so that the parent's own stream stays as it was, less one spawn.

    Returns
    -------
    ndarray, shape (n, d)
        Each column holds one point in each of the ``n`` equal strata.
    """
    if isinstance(seed, np.random.Generator):
        rng = seed.spawn(1)[0]
    else:
        rng = np.random.default_rng(seed)
    samples = rng.uniform(size=(n, d))
    perms = np.tile(np.arange(1, n + 1), (d, 1))
    for i in range(d):
        rng.shuffle(perms[i, :])
    return (perms.T - samples) / n
