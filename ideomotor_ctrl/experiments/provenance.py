"""What a generated table's runs were made with: a short fingerprint per run.

Each ``reproduce`` experiment stores beside every run a fingerprint of the parameters its
controller ran with (and of the run's case), so a committed table made with other parameters
shows as stale: the tests rebuild the controllers the code would run now and compare.  Floats
enter at 10 significant digits, so a parameter identified on the plant (a relay-tuned PID
gain) fingerprints alike on machines whose round-off differs.

Examples
--------
>>> fingerprint("rnn-delayed 6000 ", settings({"tau": 0.1, "u_min": -10.0}))
'b68e0055802c'
>>> settings({"du_max": [float("inf")], "n_r": 100})
[('du_max', ['inf']), ('n_r', 100)]
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Hashable, Iterable, Mapping

import numpy as np


def fingerprint(*parts) -> str:
    """The first 12 hex digits of the SHA-1 of the parts: a string as it is, anything else as
    its ``repr``."""
    text = "".join(p if isinstance(p, str) else repr(p) for p in parts)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def settings(params: Mapping) -> list[tuple]:
    """``params`` sorted by name (:func:`without_neutral`), with floats (also in arrays and
    lists) written at 10 significant digits: what :func:`fingerprint` takes of a controller's
    ``params``."""
    return [(k, _plain(v)) for k, v in sorted(without_neutral(params).items())]


def without_neutral(params: Mapping) -> dict:
    """``params`` without the options added since the stored tables were made that are at
    their neutral value (:data:`~ideomotor_ctrl.controllers.presets.NEUTRAL`).

    Examples
    --------
    >>> without_neutral({"n_r": 100, "forgetting_schedule": None})
    {'n_r': 100}
    """
    from ..controllers.presets import NEUTRAL

    return {k: v for k, v in params.items()
            if k not in NEUTRAL or _plain(v) != _plain(NEUTRAL[k])}


def _plain(v):
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, float | np.floating):
        return f"{float(v):.10g}"
    if isinstance(v, np.integer | np.bool_):
        return v.item()
    return v


def stale(rows: Iterable[dict], group: Callable[[dict], Hashable],
          made_with: Callable[[dict], str | None], column: str = "fingerprint") -> list:
    """The groups (``group(row)``) of stored ``rows`` whose first row's fingerprint (its
    ``column``) is not ``made_with(row)``, the fingerprint the code makes now for that row
    (``None`` for a row the code no longer makes): the groups of a table made with other
    parameters."""
    first: dict = {}
    for r in rows:
        first.setdefault(group(r), r)
    return [k for k, r in first.items() if (now := made_with(r)) is None or now != r.get(column)]
