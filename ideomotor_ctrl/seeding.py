"""One rule for turning a run's seed into independent random streams.

A comparison seed ``s`` fixes a run bit for bit: the plant's draw and the controller's draw come
from two independent children of ``numpy.random.SeedSequence(s)`` (``spawn(2)``), so the same
``s`` gives every controller the same plant draw, and the controller's weights do not depend on
the plant's.  Every part of the package that draws plants and controllers for a seed (the
comparisons' runner, the tuning) goes through :func:`seed_streams`, so their draws agree; a
scenario may give a controller another stream (``seed_stream``) or further ones
(``streams``), as the paper's heating-tank comparison does for the DRA it learns from.

Examples
--------
>>> import numpy as np
>>> plant_ss, ctrl_ss = seed_streams(3)
>>> a = np.random.default_rng(plant_ss).normal()
>>> b = np.random.default_rng(seed_streams(3)[0]).normal()
>>> a == b
True
>>> np.random.default_rng(ctrl_ss).normal() == a
False
"""

from __future__ import annotations

import numpy as np

from .validation import check_int

STREAMS = ("plant", "controller")
_RANDOM = (np.random.SeedSequence, np.random.BitGenerator, np.random.Generator)


def generator(seed, name: str = "seed") -> np.random.Generator:
    """``numpy.random.default_rng(seed)`` of an allowed ``seed`` (``None``, an integer
    ``>= 0`` or a sequence of them, a ``SeedSequence``, a ``BitGenerator`` or a ``Generator``);
    anything else is refused naming ``name``.

    Examples
    --------
    >>> float(generator(3).normal()) == float(np.random.default_rng(3).normal())
    True
    >>> generator(-1)
    Traceback (most recent call last):
    ...
    ValueError: seed=-1 is out of range: allowed integers in [0, inf]
    """
    if seed is None or isinstance(seed, _RANDOM):
        return np.random.default_rng(seed)
    entropy = list(seed) if isinstance(seed, list | tuple) else [seed]
    for value in entropy:
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise TypeError(f"{name}={seed!r} must be None, an integer >= 0 (or a sequence of "
                            "them), a numpy SeedSequence or a Generator")
        check_int(name, value, low=0)
    return np.random.default_rng(seed)


def seed_streams(seed: int, n: int = 2) -> tuple[np.random.SeedSequence, ...]:
    """The independent streams of seed ``seed``: ``SeedSequence(seed).spawn(n)``.

    Parameters
    ----------
    seed : int
        Non-negative integer seed of the run.
    n : int
        Number of streams; the first two are the plant's and the controller's
        (:data:`STREAMS`), further ones are free for other uses (a teacher controller, noise).

    Returns
    -------
    tuple of numpy.random.SeedSequence
        Pass them to ``numpy.random.default_rng`` or as a factory's ``seed=``.

    Examples
    --------
    >>> [s.spawn_key for s in seed_streams(0)]
    [(0,), (1,)]
    """
    seed = check_int("seed", seed, low=0)
    n = check_int("n", n, low=1)
    return tuple(np.random.SeedSequence(seed).spawn(n))
