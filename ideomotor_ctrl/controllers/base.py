"""The controller contract: the protocol, the fault, and the base of the package's controllers.

A controller is anything with ``reset()`` and ``step(y, r) -> u``; :func:`simulate` accepts a
user's own class of that shape.  Optional members that the package's controllers provide:

``n_y``, ``n_u``
    Signal counts (measured outputs, actions).
``n_ref`` or ``controlled``
    Reference channels: ``n_ref``, else ``len(controlled)`` (the IDRNN follows the reference on
    its ``controlled`` outputs; its ``n_r`` is the reservoir size), else ``n_y``.
``preview``
    How many ticks ahead the reference must be given (the DRA needs ``r[k + delta]``); ``simulate``
    then passes ``r[k + preview]`` as ``r`` at tick ``k``.  0 when absent.
``signals()``
    Internal signals of the last tick (the IDRNN's prediction, perception, future prediction),
    recorded by ``simulate`` on request.
``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), ``output(y, r)``, ``frozen()``
    Explicit state, the pure action of the coming tick, and a learning-off copy, for the
    python-control adapter and for checkpoints.

The readers of these members (:func:`signal_counts`, :func:`state_floats`,
:func:`normalised_limits`, :func:`declared_dead_time`) live in :mod:`ideomotor_ctrl.protocols`,
the python-control adapter (:func:`controller_iosystem`, :func:`plant_iosystem`,
:func:`time_response`) in :mod:`ideomotor_ctrl.iosys`; both are importable from here too.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path

import numpy as np

from ..protocols import (
    FORMS,
    Controller,
    apparent_lag,
    declared_dead_time,
    inverse_response,
    measured_dead_time,
    normalised_limits,
    onset_ratio,
    signal_counts,
    state_floats,
    step_differences,
    unstable_zero,
)
from ..validation import check_vector

ADAPTER_NAMES = ("controller_iosystem", "plant_iosystem", "time_response")
"""Names of :mod:`ideomotor_ctrl.iosys` that this module still gives (imported on first use)."""


def __getattr__(name: str):
    """The python-control adapter's names, loaded on first use (``control`` is slow to import)."""
    if name in ADAPTER_NAMES:
        from .. import iosys

        return getattr(iosys, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class ControllerFault(RuntimeError):
    """A controller could not produce a finite action; its learned state was left finite.

    Parameters
    ----------
    message : str
        What went wrong, with the tick where known.
    status : str, optional
        The status :func:`~ideomotor_ctrl.simulate` ends the run with (default: the class's
        ``status``, ``"controller-fault"`` here, ``"solver-failed"`` for the NMPC's
        :class:`~ideomotor_ctrl.controllers.nmpc.SolverFailure`).

    Examples
    --------
    >>> ControllerFault("QP failed 5 times", status="solver-failed").status
    'solver-failed'
    >>> ControllerFault("no finite action").status
    'controller-fault'
    """

    status: str = "controller-fault"

    def __init__(self, message: str = "", *, status: str | None = None):
        super().__init__(message)
        if status is not None:
            if not isinstance(status, str) or not status:
                raise TypeError(f"status={status!r} must be a non-empty string")
            self.status = status


CHECKPOINT_FORMAT = 1
"""Version of the checkpoint file layout written by :meth:`StatefulController.save`."""


class Checkpoint(np.ndarray):
    """A controller's state vector (float64) carrying the ``fingerprint`` of the
    configuration and seed it belongs to (:meth:`StatefulController.fingerprint`); what
    :meth:`StatefulController.get_state` returns.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> saved = ic.PID(kp=2.0).get_state()
    >>> saved.shape, len(saved.fingerprint)
    ((5,), 64)
    """

    fingerprint: str | None

    def __new__(cls, values, fingerprint: str | None) -> Checkpoint:
        obj = np.array(values, dtype=float).view(cls)
        obj.fingerprint = fingerprint
        return obj

    def __array_finalize__(self, obj) -> None:
        self.fingerprint = getattr(obj, "fingerprint", None)

    def __reduce__(self):
        return (Checkpoint, (np.asarray(self), self.fingerprint))


def action_limits(u_min, u_max) -> tuple[float, float]:
    """``(u_min, u_max)`` of a single-action controller as floats, checked: real numbers or
    infinities (no booleans, no strings), ``u_min <= u_max``.

    Examples
    --------
    >>> action_limits(-1, math.inf)
    (-1.0, inf)
    """
    out = []
    for name, value in (("u_min", u_min), ("u_max", u_max)):
        if isinstance(value, bool | str | bytes):
            raise ValueError(f"{name}={value!r} is not a real number: give a number or +-inf")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name}={value!r} is not a real number") from None
        if math.isnan(v):
            raise ValueError(f"{name}={value!r} is NaN: give a real number or +-inf")
        out.append(v)
    if out[0] > out[1]:
        raise ValueError(f"u_min={u_min} exceeds u_max={u_max}: need u_min <= u_max")
    return out[0], out[1]


def single_loop(who: str, y, r) -> tuple[float, float]:
    """``y`` and ``r`` of a single-loop controller as two floats; a ``ValueError`` naming
    ``who`` for any other size.

    Examples
    --------
    >>> single_loop("PID", [0.5], 1.0)
    (0.5, 1.0)
    """
    y = check_vector(y, 1, "y", who, "single-loop")
    r = check_vector(r, 1, "r", who, "single-loop")
    return float(y[0]), float(r[0])


def warn_if_short_of_dead_time(who: str, plant, delay: int, reach: int) -> None:
    """Warn where ``plant`` delays its input (``plant.delay`` ticks,
    :class:`~ideomotor_ctrl.plants.InputDelay`) past the output a controller relates its
    action ``u[k]`` to, ``y[k + delay + reach]`` (the IDRNN: its future read-out's output,
    ``reach = 1``; the DRA: its inverse model's, ``reach = 0``): no action it learns shows there.
    The dead time is the one the plant declares; :func:`~ideomotor_ctrl.controllers.nmpc.dead_time`
    finds any plant's, but in CasADi, which the model-free controllers do not import.

    Examples
    --------
    >>> import warnings, ideomotor_ctrl as ic
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_if_short_of_dead_time("IDRNN", ic.plants.make("rnn-delayed"), 20, 1)
    >>> print(caught[0].message)  # doctest: +NORMALIZE_WHITESPACE
    IDRNN: delay=20 on rnn-delayed, whose input is delayed 50 ticks: u[k] first shows in
    y[k + 51], past y[k + 21], the output IDRNN relates it to; pass delay >= 50 (the paper:
    the dead time + 5)
    """
    dead = declared_dead_time(plant)
    if delay + reach <= dead:
        warnings.warn(f"{who}: delay={delay} on {plant.name}, whose input is delayed {dead} "
                      f"ticks: u[k] first shows in y[k + {dead + 1}], past y[k + "
                      f"{delay + reach}], the output {who} relates it to; pass delay >= "
                      f"{dead + 1 - reach} (the paper: the dead time + 5)", UserWarning,
                      stacklevel=3)


class IOSystemMixin:
    """Gives a controller :meth:`to_iosystem`; needs ``n_y``, ``n_u``, ``state``, ``step``."""

    def to_iosystem(self, **kwargs):
        """This controller as a python-control system: :func:`controller_iosystem`."""
        from ..iosys import controller_iosystem

        return controller_iosystem(self, **kwargs)


class StatefulController(IOSystemMixin):
    """Base of the package's controllers: checkpoints of the explicit ``state``
    (a :class:`~ideomotor_ctrl.state.StateVector`) and :meth:`to_iosystem`.

    A checkpoint belongs to one configuration and seed (:meth:`fingerprint`): :meth:`set_state`
    and :meth:`load` refuse one of another configuration or seed, or a non-finite one.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.PID(kp=1.0)
    >>> saved = ctrl.get_state()
    >>> ctrl.set_state(saved)
    >>> ic.PID(kp=2.0).set_state(saved)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: the state belongs to another configuration or seed of PID ...
    """

    checkpoint_seed = True
    """Whether the seed is part of the :meth:`fingerprint` (False for a deterministic
    controller such as the PID)."""

    def configuration(self) -> dict:
        """What fixes this controller besides its seed, as JSON-ready data: its ``params``
        and its ``n_y``, ``n_u``, ``learn`` and ``preset`` where it has them."""
        params = getattr(self, "params", None)
        out = dict(params) if isinstance(params, Mapping) else {}
        for attr in ("n_y", "n_u", "learn", "preset"):
            if hasattr(self, attr) and attr not in out:
                out[attr] = getattr(self, attr)
        model = getattr(self, "model", None)
        if model is not None and "model" not in out:
            out["model"] = getattr(model, "name", type(model).__name__)
        return _jsonable(out)

    def fingerprint(self) -> str:
        """SHA-256 (hex) of the class, the :meth:`configuration` and the seed: a state is
        only valid for a controller of the same fingerprint.  A seed that names no fixed
        draws (``None``, a ``Generator``) is left out."""
        identity = {"class": f"{type(self).__module__}.{type(self).__qualname__}",
                    "configuration": self.configuration(),
                    "seed": _seed_identity(getattr(self, "seed", None))
                    if self.checkpoint_seed else None}
        return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()

    def get_state(self) -> Checkpoint:
        """A copy of the whole state (a checkpoint, carrying the :meth:`fingerprint`)."""
        return Checkpoint(self.state.flat, self.fingerprint())

    def set_state(self, flat) -> None:
        """Resume from :meth:`get_state`'s vector, bit for bit.  A :class:`Checkpoint` is
        checked against this controller's configuration and seed; a plain vector (a
        checkpoint saved with ``np.save``, a state of a python-control response) only for its
        shape and finiteness: :meth:`save` and :meth:`load` keep the check.

        Raises
        ------
        ValueError
            A state of another shape, configuration or seed (a :class:`Checkpoint` of
            another fingerprint), or with non-finite entries.
        """
        given = getattr(flat, "fingerprint", None)
        values = np.asarray(flat, dtype=float)
        if values.shape != self.state.flat.shape:
            raise ValueError(f"state has shape {values.shape}: {type(self).__name__} has "
                             f"{self.state.flat.shape}")
        if given is not None and given != self.fingerprint():
            raise ValueError(f"the state belongs to another configuration or seed of "
                             f"{type(self).__name__} (fingerprint {given[:12]}, this one "
                             f"{self.fingerprint()[:12]}): make the controller with the "
                             "configuration and seed it was saved from")
        bad = _first_non_finite(self.state, values)
        if bad is not None:
            raise ValueError(f"the state has non-finite entries ({bad}): refused")
        self.state.copy_from(values)

    def save(self, path: str | Path) -> Path:
        """Write a checkpoint file (``.npz``): the state and JSON metadata (class,
        configuration, seed, fingerprint, package and numpy versions, a checksum).

        Examples
        --------
        >>> import tempfile, ideomotor_ctrl as ic
        >>> path = ic.PID(kp=1.5).save(tempfile.mkdtemp() + "/pid.npz")
        >>> ic.PID(kp=1.5).load(path).kp
        1.5
        """
        path = Path(path)
        state = np.ascontiguousarray(self.state.flat, dtype=float)
        meta = {"format": CHECKPOINT_FORMAT,
                "class": f"{type(self).__module__}.{type(self).__qualname__}",
                "configuration": self.configuration(),
                "seed": _seed_identity(getattr(self, "seed", None)),
                "fingerprint": self.fingerprint(),
                "versions": {"ideomotor-ctrl": _version("ideomotor-ctrl"),
                             "numpy": np.__version__},
                "layout": {k: list(v) for k, v in self.state.layout.items()}}
        meta["checksum"] = _checkpoint_checksum(state, meta)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        with open(tmp, "wb") as fh:
            np.savez(fh, state=state, meta=np.array(json.dumps(meta, sort_keys=True)))
        tmp.replace(path)
        return path

    def load(self, path: str | Path):
        """Resume from a file of :meth:`save`; returns the controller.

        Raises
        ------
        ValueError
            A damaged file (checksum), another class, configuration or seed, or a
            non-finite state.
        FileNotFoundError
            No such file.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                state = np.array(z["state"], dtype=float)
                meta = json.loads(str(z["meta"]))
        except FileNotFoundError:
            raise
        except Exception as exc:  # noqa: BLE001 - any unreadable file is one clear error
            raise ValueError(f"checkpoint {path} is unreadable: {type(exc).__name__}: "
                             f"{exc}") from None
        stored = meta.pop("checksum", None)
        if stored != _checkpoint_checksum(state, meta):
            raise ValueError(f"checkpoint {path} is damaged: its checksum does not match")
        mine = f"{type(self).__module__}.{type(self).__qualname__}"
        if meta.get("class") != mine:
            raise ValueError(f"checkpoint {path} is of {meta.get('class')}, not {mine}")
        if meta.get("fingerprint") != self.fingerprint():
            diff = sorted(k for k in set(meta.get("configuration", {})) | set(
                self.configuration()) if meta.get("configuration", {}).get(k)
                != self.configuration().get(k))
            what = f"configuration differs in {diff}" if diff else "the seed differs"
            raise ValueError(f"checkpoint {path} belongs to another {type(self).__name__} "
                             f"({what}): make the controller it was saved from")
        self.set_state(Checkpoint(state, meta["fingerprint"]))
        return self


def _jsonable(value):
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return repr(value)


def _seed_identity(seed):
    """A seed as data: an integer, a SeedSequence's entropy and spawn key; None for a seed
    that names no fixed draws (None, a Generator)."""
    if isinstance(seed, bool):
        return repr(seed)
    if isinstance(seed, int | np.integer):
        return int(seed)
    if isinstance(seed, np.random.SeedSequence):
        return {"entropy": _jsonable(seed.entropy), "spawn_key": list(seed.spawn_key)}
    return None


def _first_non_finite(state, values: np.ndarray) -> str | None:
    finite = np.isfinite(values)
    if finite.all():
        return None
    for name, part in getattr(state, "slices", {}).items():
        if not finite[part].all():
            return f"{name} = {values[part][~finite[part]][0]}"
    return "state"


def _checkpoint_checksum(state: np.ndarray, meta: dict) -> str:
    h = hashlib.sha256(np.ascontiguousarray(state, dtype=float).tobytes())
    h.update(json.dumps({k: v for k, v in meta.items() if k != "checksum"},
                        sort_keys=True).encode())
    return h.hexdigest()


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:  # pragma: no cover - an uninstalled checkout
        return "absent"


__all__ = ["CHECKPOINT_FORMAT", "FORMS", "Checkpoint", "Controller", "ControllerFault",
           "IOSystemMixin", "StatefulController", "apparent_lag",
           "declared_dead_time", "inverse_response", "measured_dead_time", "normalised_limits",
           "onset_ratio", "signal_counts", "step_differences",
           "state_floats", "unstable_zero",
           "warn_if_short_of_dead_time"]
