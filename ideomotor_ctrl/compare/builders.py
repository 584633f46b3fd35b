"""From a task's plain description to the objects of a run: plant, controller, reference.

The runner (:mod:`.runner`) and the scenario check (:mod:`.scenario`) both build through here,
so a scenario that loads is one that runs.  This module also registers the controllers that
need a closed loop to be made, which the controllers' own registry (below ``simulate``) cannot:

``idrnn-from-dra``
    An IDRNN initialised from ``ticks`` ticks of a DRA controlling the plant
    (:func:`~ideomotor_ctrl.procedures.initialise.initialise_from`, the paper's heating-tank
    experiment); the run continues from the plant state and the reference tick where the
    recording ended (:class:`Continuation`).
``nepsac-tracking``
    :meth:`NEPSAC.for_tracking <ideomotor_ctrl.controllers.nmpc.NEPSAC.for_tracking>` with the
    plant as its model (the criterion set up to follow a reference known ahead).
``nepsac-identified``
    :class:`~ideomotor_ctrl.controllers.nmpc_identified.IdentifiedNEPSAC`: NEPSAC on a model
    identified from the plant's answer to an experiment of the run's first ticks (the plant
    lends its limits, scaling and sample time, not its equations).

A factory receives, besides ``seed``: the plant (keyword ``plant``, or the one the scenario's
``plant_arg`` names), the run's reference (keyword ``reference``, a
:class:`~ideomotor_ctrl.targets.Target`, when the factory declares it) and further random
streams of the run's seed (the keywords of the scenario's ``streams`` table).

Examples
--------
>>> ref = make_reference({"kind": "sine", "period": 100})
>>> float(ref(np.array([25]))[0, 0])
1.0
>>> shown_reference({"kind": "constant", "value": 2.0, "timing": "announced"}, 3, 0, 2).shape
(5, 1)
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .. import controllers, plants, targets
from ..controllers.idrnn.presets import PAPER_NETWORK
from ..seeding import seed_streams

REFERENCES = {
    "sine": targets.sine,
    "constant": targets.constant,
    "steps": targets.steps,
    "ramp": targets.ramp,
    "piecewise": targets.piecewise_linear,
    "heating-tank": targets.heating_tank_profile,
}
#: How a controller with preview ``p`` sees the reference: ``ahead`` (it is shown ``r[k + p]``
#: at tick ``k``; the goal of ``y[k]`` is ``r[k]``) or ``announced`` (it is shown ``r[k]`` at
#: tick ``k`` whatever its preview; with ``metrics.delay = d`` the goal of ``y[k + d]`` is
#: ``r[k]``, the paper's heating-tank convention).
TIMINGS = ("ahead", "announced")
#: Keys of a reference table that are no parameters of the target's function.
REFERENCE_OPTIONS = ("kind", "timing")
#: Factory keywords the runner fills in itself (never part of the resolved parameters).
FILLED_IN = ("seed", "plant", "reference")


@dataclass
class Continuation:
    """A controller that takes over a run already under way: the loop starts at the plant
    state ``x0`` and the reference tick ``start_tick`` (a recording made before it).

    Attribute look-ups other than these go to ``controller``, so ``simulate`` can run it.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> c = Continuation(controller=SimpleNamespace(kp=1.0), x0=np.zeros(1), start_tick=3)
    >>> c.start_tick, c.kp
    (3, 1.0)
    """

    controller: object
    x0: np.ndarray
    start_tick: int
    details: dict = field(default_factory=dict)

    def __getattr__(self, name):
        if name == "controller":  # not yet set (copy, unpickling)
            raise AttributeError(name)
        return getattr(self.controller, name)


def jsonable(value, depth: int = 0):
    """A JSON-safe copy of ``value`` (arrays to lists, objects to their ``repr``).

    Examples
    --------
    >>> jsonable({"a": np.float64(0.5), "b": (1, 2)})
    {'a': 0.5, 'b': [1, 2]}
    """
    if depth > 6:
        return repr(value)
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, depth + 1) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist() if value.size <= 64 else f"array{value.shape}"
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    return repr(value)


def build_plant(spec: Mapping, seed):
    """The plant ``spec["name"]`` of the registry with ``spec["params"]`` and ``seed``."""
    return plants.make(spec["name"], seed=seed, **spec.get("params", {}))


def make_reference(spec: Mapping) -> targets.Target:
    """The :class:`~ideomotor_ctrl.targets.Target` of a reference table (``kind`` + params)."""
    params = {k: v for k, v in spec.items() if k not in REFERENCE_OPTIONS}
    return REFERENCES[spec["kind"]](**params)


def shown_reference(spec: Mapping, steps: int, start: int, preview: int) -> np.ndarray:
    """What ``simulate`` is given for a run of ``steps`` ticks from reference tick ``start``
    by a controller with ``preview``: ``steps + preview`` rows (:data:`TIMINGS`)."""
    target = make_reference(spec)
    first = start - preview if spec.get("timing", "ahead") == "announced" else start
    return target(np.arange(first, first + steps + preview))


def streams_of(seed: int, spec: Mapping) -> tuple[np.random.SeedSequence, dict]:
    """The controller's stream and its further keyword streams, from the run's ``seed``:
    stream ``seed_stream`` (default 1) of :func:`~ideomotor_ctrl.seeding.seed_streams`, and
    stream ``i`` for each ``keyword = i`` of ``streams``."""
    main = int(spec.get("seed_stream", 1))
    extra = dict(spec.get("streams", {}))
    ss = seed_streams(seed, max([2, main + 1] + [int(i) + 1 for i in extra.values()]))
    return ss[main], {kw: ss[int(i)] for kw, i in extra.items()}


def _plant_keyword(spec: Mapping, factory) -> str:
    arg = spec.get("plant_arg", "auto")
    if arg != "auto":
        return arg
    try:
        return "plant" if "plant" in inspect.signature(factory).parameters else ""
    except (TypeError, ValueError):
        return ""


def _declares(factory, name: str) -> bool:
    try:
        return name in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False


def build_controller(spec: Mapping, plant, seed, *, reference: Mapping | None = None,
                     extra_seeds: Mapping | None = None):
    """The controller of ``spec`` for ``plant``: the plant, the reference and the further
    streams given where its factory asks for them (module docstring)."""
    params = dict(spec.get("params", {}))
    factory = controllers.factory(spec["name"])
    arg = _plant_keyword(spec, factory)
    if arg:
        params[arg] = plant
    if reference is not None and _declares(factory, "reference"):
        params["reference"] = make_reference(reference)
    params |= dict(extra_seeds or {})
    return controllers.make(spec["name"], seed=seed, **params)


def resolved_params(spec: Mapping, plant) -> dict:
    """Every parameter the controller of ``spec`` runs with on ``plant`` (JSON-safe), the
    keywords the runner fills in left out: what a run's key is made of (:mod:`.keys`).  The
    resolver sees the plant only where the factory is given it (``plant_arg``), else ``None``.
    """
    given = {k: v for k, v in spec.get("params", {}).items() if k not in FILLED_IN}
    gets_plant = bool(_plant_keyword(spec, controllers.factory(spec["name"])))
    resolved = controllers.resolve(spec["name"], given, plant if gets_plant else None)
    skip = set(FILLED_IN) | set(spec.get("streams", {})) | {spec.get("plant_arg", "auto")}
    return jsonable({k: v for k, v in resolved.items() if k not in skip})


# --- controllers that need a closed loop ------------------------------------------------------
def idrnn_from_dra(seed=None, plant=None, reference=None, *, teacher_seed=None,
                   ticks: int = 3000, teacher_delay: int = 20, ridge: float = 1e-4,
                   washout: int = 100, p_a: float = 0.002, **params) -> Continuation:
    """An IDRNN (``IDRNN(seed=seed, **params)``, the paper's network: ``params`` may not
    make ``motor_from_perception``, ``future_from_perception`` or ``future_moves`` true)
    initialised from ``ticks`` ticks of the DRA ``DRA.for_plant(plant, seed=teacher_seed,
    delay=teacher_delay)`` controlling ``plant`` (``initialise_from`` with ``ridge``,
    ``washout`` and ``P_a <- p_a I``); the teacher is shown ``reference[k]`` at tick ``k``
    (the announced timing).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("heating-tank")
    >>> c = idrnn_from_dra(seed=1, plant=plant, teacher_seed=2, ticks=300, washout=50,
    ...                    reference=ic.targets.heating_tank_profile(), n_r=20, delay=20,
    ...                    warmup=0)
    >>> c.start_tick, c.x0.shape == plant.x0.shape
    (300, True)
    """
    from ..procedures.initialise import initialise_from

    if plant is None or reference is None:
        raise ValueError("idrnn-from-dra needs plant=... and reference=...: it records a DRA "
                         "controlling the plant")
    idrnn = controllers.IDRNN(seed=seed, **(PAPER_NETWORK | params))
    teacher = controllers.DRA.for_plant(plant, seed=teacher_seed, delay=teacher_delay)
    preview = int(getattr(teacher, "preview", 0) or 0)
    shown = reference(np.arange(-preview, ticks))
    init = initialise_from(teacher, plant, shown, idrnn, ticks=ticks, p_a=p_a, ridge=ridge,
                           washout=washout)
    return Continuation(controller=idrnn, x0=np.asarray(init.x_end), start_tick=int(ticks),
                        details={"fit_error": dict(init.fit_error)})


def nepsac_tracking(seed=None, plant=None, **params):
    """:meth:`NEPSAC.for_tracking` with ``plant`` as its model (``params``: ``horizon``,
    ``lam`` and NEPSAC's keywords)."""
    from ..controllers.nmpc import NEPSAC

    if plant is None:
        raise ValueError("nepsac-tracking needs plant=...: the plant is its model")
    return NEPSAC.for_tracking(plant, **params)


def nepsac_identified(seed=None, plant=None, **params):
    """:class:`~ideomotor_ctrl.controllers.nmpc_identified.IdentifiedNEPSAC` for ``plant``
    (``params``: the experiment's and NEPSAC's keywords), its signal drawn from ``seed``."""
    from ..controllers.nmpc_identified import IdentifiedNEPSAC

    if plant is None:
        raise ValueError("nepsac-identified needs plant=...: it runs its experiment on it")
    return IdentifiedNEPSAC(plant, seed=seed, **params)


def resolve_idrnn_from_dra(params: dict, plant) -> dict:
    """The resolved parameters of :func:`idrnn_from_dra`: its own keywords with their
    defaults, and its IDRNN's as the registry resolves ``idrnn`` without a plant (the IDRNN
    is made as ``IDRNN(seed=..., **(PAPER_NETWORK | params))``).

    Examples
    --------
    >>> resolve_idrnn_from_dra({"delay": 20}, None)["ticks"]
    3000
    """
    own = {name: p.default for name, p in inspect.signature(idrnn_from_dra).parameters.items()
           if p.kind is p.KEYWORD_ONLY and name != "teacher_seed"}
    given = {k: v for k, v in params.items() if k in own}
    rest = {k: v for k, v in params.items() if k not in own and k not in FILLED_IN
            and k != "teacher_seed"}
    return own | given | controllers.resolve("idrnn", PAPER_NETWORK | rest, None)


def register_closed_loop_controllers() -> None:
    """Add :func:`idrnn_from_dra`, :func:`nepsac_tracking` and :func:`nepsac_identified` to
    the controller registry."""
    if "idrnn-from-dra" not in controllers.names():
        controllers.register("idrnn-from-dra", idrnn_from_dra,
                             "IDRNN initialised from recorded DRA control of the plant "
                             "(the paper's heating-tank experiment)",
                             resolve=resolve_idrnn_from_dra)
    if "nepsac-tracking" not in controllers.names():
        controllers.register("nepsac-tracking", nepsac_tracking,
                             "NEPSAC set up to follow a reference known ahead (for_tracking)")
    if "nepsac-identified" not in controllers.names():
        controllers.register("nepsac-identified", nepsac_identified,
                             "NEPSAC on an (N)ARX model identified from a 500-tick experiment "
                             "at the start of the run (the practitioner's NMPC)")


register_closed_loop_controllers()

__all__ = ["FILLED_IN", "REFERENCES", "TIMINGS", "Continuation", "build_controller",
           "build_plant", "idrnn_from_dra", "jsonable", "make_reference", "nepsac_identified",
           "nepsac_tracking",
           "register_closed_loop_controllers", "resolve_idrnn_from_dra", "resolved_params",
           "shown_reference", "streams_of"]
