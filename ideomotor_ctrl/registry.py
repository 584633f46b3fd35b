"""Named factories: the one registry behind ``plants.make`` and ``controllers.make``.

An entry may carry a ``resolve`` callable ``(params, plant) -> dict`` that returns every
parameter the factory will run with (the given ones and the defaults it fills in); a run's key
is made from these resolved parameters (:mod:`ideomotor_ctrl.compare.keys`).  Without one,
:meth:`Registry.resolve` binds the given parameters over the defaults of the factory's
signature (``seed`` and ``plant`` left out).

Examples
--------
>>> reg = Registry("widget")
>>> reg.register("unit", lambda seed=None, **p: ("unit", seed, p), "a test entry")
>>> reg.make("unit", seed=3, size=2)
('unit', 3, {'size': 2})
>>> reg.resolve("unit", {"size": 2})
{'size': 2}
>>> reg.make("other")
Traceback (most recent call last):
...
ValueError: widget 'other' is unknown: choose one of ['unit']
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

Resolver = Callable[[dict, object], dict]
NOT_PARAMETERS = ("seed", "plant")


class Registry:
    """Factories ``factory(seed=..., **params)`` by name, each with a one-line description.

    Parameters
    ----------
    kind : str
        What the entries make (``"plant"``, ``"controller"``), used in error messages.
    """

    def __init__(self, kind: str):
        self.kind = kind
        self._entries: dict[str, tuple[Callable, str]] = {}
        self._resolvers: dict[str, Resolver | None] = {}

    def register(self, name: str, factory: Callable, description: str = "", *,
                 resolve: Resolver | None = None) -> None:
        """Add ``factory`` under ``name`` (replacing an entry of that name).

        Parameters
        ----------
        name : str
            The registry name.
        factory : callable
            ``factory(seed=..., **params)``.
        description : str
            One line shown by ``ideomotor-ctrl list``.
        resolve : callable, optional
            ``resolve(params, plant) -> dict``: every parameter the factory runs with for the
            given ``params`` on ``plant`` (``None`` where no plant is known).
        """
        if resolve is not None and not callable(resolve):
            raise TypeError(f"resolve={resolve!r} must be a callable (params, plant) -> dict "
                            "or None")
        self._entries[name] = (factory, description)
        self._resolvers[name] = resolve

    def names(self) -> list[str]:
        """Registered names, in registration order."""
        return list(self._entries)

    def _entry(self, name: str) -> tuple[Callable, str]:
        if name not in self._entries:
            raise ValueError(f"{self.kind} {name!r} is unknown: choose one of "
                             f"{sorted(self._entries)}")
        return self._entries[name]

    def describe(self, name: str) -> str:
        """One-line description of ``name``."""
        return self._entry(name)[1]

    def factory(self, name: str) -> Callable:
        """The factory of ``name`` (to inspect which keywords it accepts)."""
        return self._entry(name)[0]

    def resolve(self, name: str, params: dict, plant=None) -> dict:
        """Every parameter ``name`` runs with for ``params`` (on ``plant``).

        The entry's ``resolve`` callable where it has one; else the defaults of the factory's
        signature (without ``seed`` and ``plant``) updated by ``params``.
        """
        factory, _ = self._entry(name)
        resolver = self._resolvers.get(name)
        if resolver is not None:
            out = resolver(dict(params), plant)
            if not isinstance(out, dict):
                raise TypeError(f"the resolve callable of {self.kind} {name!r} returned "
                                f"{type(out).__name__}, not a dict")
            return out
        defaults = {}
        try:
            signature = inspect.signature(factory)
        except (TypeError, ValueError):
            signature = None
        if signature is not None:
            for pname, param in signature.parameters.items():
                if pname in NOT_PARAMETERS or param.default is inspect.Parameter.empty:
                    continue
                if param.kind in (param.VAR_KEYWORD, param.VAR_POSITIONAL):
                    continue
                defaults[pname] = param.default
        return defaults | dict(params)

    def make(self, name: str, seed=None, **params):
        """Make ``name`` with ``seed`` and ``params``."""
        return self._entry(name)[0](seed=seed, **params)
