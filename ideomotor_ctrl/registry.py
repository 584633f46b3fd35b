"""Named factories: the one registry behind ``plants.make`` and ``controllers.make``.

An entry may carry a ``resolve`` callable ``(params, plant) -> dict`` that returns every
parameter the factory will run with (the given ones and the defaults it fills in); a run's key
is made from these resolved parameters (:mod:`ideomotor_ctrl.compare.keys`).  Without one,
:meth:`Registry.resolve` binds the given parameters over the defaults of the factory's
signature (``seed`` and ``plant`` left out).

A parameter the entry does not take is a ``ValueError`` that lists the ones it takes: those
given to :meth:`Registry.register` as ``parameters``, else those of the factory's signature,
checked before the factory is called; for a factory that passes ``**params`` on to a class, the
class's ``TypeError`` becomes that ``ValueError``, listing the parameters of the class it names
(``PID``, ``IDRNN``) where the factory refers to it.

Examples
--------
>>> reg = Registry("widget")
>>> reg.register("unit", lambda seed=None, **p: ("unit", seed, p), "a test entry")
>>> reg.make("unit", seed=3, size=2)
('unit', 3, {'size': 2})
>>> reg.resolve("unit", {"size": 2})
{'size': 2}
>>> reg.register("fixed", lambda seed=None, size=1: size, "a test entry")
>>> reg.make("fixed", sise=2)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: widget 'fixed': unexpected keyword argument 'sise' (did you mean 'size'?): ...
>>> reg.make("other")
Traceback (most recent call last):
...
ValueError: widget 'other' is unknown: choose one of ['fixed', 'unit']
"""

from __future__ import annotations

import difflib
import inspect
import re
from collections.abc import Callable, Iterable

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
        self._parameters: dict[str, tuple[str, ...] | None] = {}

    def register(self, name: str, factory: Callable, description: str = "", *,
                 resolve: Resolver | None = None,
                 parameters: Iterable[str] | None = None) -> None:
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
        parameters : iterable of str, optional
            The parameter names the factory takes, where its signature does not say them (a
            factory with ``**params``); default: found from the factory (module docstring).

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> mine = Registry("controller")  # ic.controllers.register adds to the package's own
        >>> mine.register("p-only", lambda seed=None, kp=1.0: ic.PID(kp=kp),
        ...               "a proportional controller")
        >>> mine.names(), mine.make("p-only", kp=2.0).kp
        (['p-only'], 2.0)
        """
        if not isinstance(name, str) or not name.strip():
            raise TypeError(f"name={name!r} must be a non-empty string (the {self.kind}'s "
                            "registry name)")
        if not callable(factory):
            raise TypeError(f"factory={factory!r} must be a callable factory(seed=..., "
                            f"**params) that makes the {self.kind}")
        if not isinstance(description, str):
            raise TypeError(f"description={description!r} must be a string (one line for "
                            "ideomotor-ctrl list)")
        if resolve is not None and not callable(resolve):
            raise TypeError(f"resolve={resolve!r} must be a callable (params, plant) -> dict "
                            "or None")
        self._entries[name] = (factory, description)
        self._resolvers[name] = resolve
        self._parameters[name] = None if parameters is None else tuple(parameters)

    def names(self) -> list[str]:
        """Registered names, in registration order.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ic.plants.names()[:3]
        ['rnn-converging', 'rnn-oscillatory', 'rnn-diverging']
        """
        return list(self._entries)

    def _entry(self, name: str) -> tuple[Callable, str]:
        if name not in self._entries:
            raise ValueError(f"{self.kind} {name!r} is unknown: choose one of "
                             f"{sorted(self._entries)}")
        return self._entries[name]

    def describe(self, name: str) -> str:
        """One-line description of ``name``.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ic.controllers.describe("pid")  # doctest: +ELLIPSIS
        '...PID...'
        """
        return self._entry(name)[1]

    def factory(self, name: str) -> Callable:
        """The factory of ``name`` (to inspect which keywords it accepts).

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ic.controllers.factory("pid")(seed=None, kp=2.0).kp
        2.0
        """
        return self._entry(name)[0]

    def parameters(self, name: str, callee: str | None = None) -> list[str] | None:
        """The parameter names ``name`` takes (without ``seed`` and ``plant``), sorted; None
        when they cannot be known.  For a factory with ``**params``: those of the class it
        refers to whose name is ``callee`` (or of the only class it refers to).

        Examples
        --------
        >>> from ideomotor_ctrl.controllers import _CONTROLLERS
        >>> "kp" in _CONTROLLERS.parameters("pid")
        True
        """
        factory, _ = self._entry(name)
        given = self._parameters.get(name)
        if given is not None:
            return sorted(given)
        return _parameters_of(factory, callee)

    def check_params(self, name: str, params) -> None:
        """Raise a ``ValueError`` listing the allowed names when ``params`` holds a name the
        entry does not take; only where they are known for sure (registered ``parameters``,
        or a factory without ``**params``)."""
        factory, _ = self._entry(name)
        if self._parameters.get(name) is None and _named_parameters(factory)[1]:
            return
        allowed = self.parameters(name)
        if allowed is None:
            return
        unknown = [k for k in params if k not in allowed and k not in NOT_PARAMETERS]
        if unknown:
            raise ValueError(self._unknown_message(name, unknown, allowed))

    def _unknown_message(self, name: str, unknown: list[str], allowed: list[str]) -> str:
        first = unknown[0]
        close = difflib.get_close_matches(first, allowed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        what = (f"argument {first!r}" if len(unknown) == 1
                else f"arguments {sorted(unknown)}")
        return f"{self.kind} {name!r}: unexpected keyword {what}{hint}: allowed {allowed}"

    def resolve(self, name: str, params: dict, plant=None) -> dict:
        """Every parameter ``name`` runs with for ``params`` (on ``plant``).

        The entry's ``resolve`` callable where it has one; else the defaults of the factory's
        signature (without ``seed`` and ``plant``) updated by ``params``.

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> resolved = ic.controllers.resolve("idrnn", {"delay": 20})
        >>> resolved["delay"], resolved["n_r"]
        (20, 100)
        """
        factory, _ = self._entry(name)
        self.check_params(name, params)
        resolver = self._resolvers.get(name)
        if resolver is not None:
            try:
                out = resolver(dict(params), plant)
            except TypeError as exc:
                raise self._as_unknown(name, exc) from None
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

    def make(self, name: str, /, seed=None, **params):
        """Make ``name`` with ``seed`` and ``params`` (an unknown parameter: ``ValueError``).

        Examples
        --------
        >>> import ideomotor_ctrl as ic
        >>> ic.plants.make("rnn-converging", seed=0).n_y
        1
        >>> ic.controllers.make("pid", kpp=1.0)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: controller 'pid': unexpected keyword argument 'kpp' (did you mean 'kp'?)...
        """
        factory = self._entry(name)[0]
        self.check_params(name, params)
        try:
            return factory(seed=seed, **params)
        except TypeError as exc:
            raise self._as_unknown(name, exc) from None

    def _as_unknown(self, name: str, exc: TypeError) -> Exception:
        """A callee's "unexpected keyword argument" as the registry's ``ValueError`` listing
        the allowed names; any other ``TypeError`` unchanged."""
        text = str(exc)
        found = re.search(r"(\w+)(?:\.__init__)?\(\) got an unexpected keyword argument "
                          r"'(\w+)'", text)
        if found is None:
            return exc
        callee, bad = found.groups()
        allowed = self.parameters(name, callee)
        if allowed is None:
            return ValueError(f"{self.kind} {name!r}: unexpected keyword argument {bad!r} "
                              f"({text})")
        return ValueError(self._unknown_message(name, [bad], allowed))


def _named_parameters(func) -> tuple[set[str], bool]:
    """Keyword names of ``func`` (without ``self``, ``seed``, ``plant``) and whether it also
    takes ``**kwargs``."""
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return set(), True
    names, var = set(), False
    for pname, param in sig.parameters.items():
        if param.kind is param.VAR_KEYWORD:
            var = True
        elif param.kind is not param.VAR_POSITIONAL and pname not in ("self", *NOT_PARAMETERS):
            names.add(pname)
    return names, var


def _parameters_of(factory, callee: str | None = None) -> list[str] | None:
    """The names ``factory`` takes: its signature's, and where it passes ``**params`` on, those
    of the class it refers to (closure or globals) named ``callee``, or of the only class it
    refers to; None when that leaves them unknown."""
    names, var = _named_parameters(factory)
    if not var:
        return sorted(names)
    try:
        refs = inspect.getclosurevars(factory)
    except (TypeError, ValueError):
        return None
    classes = [v for v in (*refs.nonlocals.values(), *refs.globals.values())
               if inspect.isclass(v)]
    if callee is not None:
        classes = [c for c in classes if c.__name__ == callee]
    if len(classes) != 1:
        return None
    for cls in classes:
        more, cls_var = _named_parameters(cls.__init__)
        declared = getattr(cls, "PARAMETERS", None)
        if cls_var and declared is None:
            return None
        names |= more | set(declared or ())
    return sorted(names)
