"""Named factories: the one registry behind ``plants.make`` and ``controllers.make``.

Examples
--------
>>> reg = Registry("widget")
>>> reg.register("unit", lambda seed=None, **p: ("unit", seed, p), "a test entry")
>>> reg.make("unit", seed=3, size=2)
('unit', 3, {'size': 2})
>>> reg.make("other")
Traceback (most recent call last):
...
ValueError: widget 'other' is unknown: choose one of ['unit']
"""

from __future__ import annotations

from collections.abc import Callable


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

    def register(self, name: str, factory: Callable, description: str = "") -> None:
        """Add ``factory`` under ``name`` (replacing an entry of that name)."""
        self._entries[name] = (factory, description)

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

    def make(self, name: str, seed=None, **params):
        """Make ``name`` with ``seed`` and ``params``."""
        return self._entry(name)[0](seed=seed, **params)
