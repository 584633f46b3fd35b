"""Where scenario files are: embedded in the package or under ``comparisons/``, and how a
report names them (never with this machine's absolute paths).

Examples
--------
>>> sorted(available("no-such-folder"))
['default']
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import tomllib

from .validate import ScenarioError


def shown(source: str) -> str:
    """A scenario file as a reader can find it: inside the package or relative to the working
    directory (a committed report or ``scenario.json`` must not carry this machine's absolute
    paths); any other source as it is.

    Examples
    --------
    >>> shown(str(find(None)))
    'embedded ideomotor_ctrl/scenarios/default.toml'
    >>> shown("command line")
    'command line'
    """
    path = Path(source).resolve()
    package = Path(__file__).resolve().parents[1]
    if path.is_relative_to(package):
        return "embedded " + path.relative_to(package.parent).as_posix()
    if path.is_relative_to(Path.cwd().resolve()):
        return path.relative_to(Path.cwd().resolve()).as_posix()
    return source


def available(folder: str | Path = "comparisons") -> dict[str, Path]:
    """Scenario files by name: ``folder/*.toml`` (usually ``comparisons/``) over embedded ones."""
    found: dict[str, Path] = {}
    embedded = resources.files("ideomotor_ctrl") / "scenarios"
    if embedded.is_dir():
        for f in sorted(embedded.iterdir(), key=lambda f: f.name):
            if f.name.endswith(".toml"):
                found[f.name[:-5]] = Path(str(f))
    folder = Path(folder)
    if folder.is_dir():
        for f in sorted(folder.glob("*.toml")):
            found[f.stem] = f
    return found


def find(name_or_path: str | None, folder: str | Path = "comparisons") -> Path:
    """The scenario file for a path, a name in ``folder`` or an embedded name (``None``:
    the embedded ``default``)."""
    if name_or_path is None:
        return Path(str(resources.files("ideomotor_ctrl") / "scenarios" / "default.toml"))
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise ScenarioError(f"{p}: no such scenario file")
        return p
    known = available(folder)
    if name_or_path not in known:
        raise ScenarioError(f"scenario {name_or_path!r} is unknown: choose one of "
                            f"{sorted(known)} (the package's and those of "
                            f"{Path(folder).resolve()}; the published comparisons are in the "
                            "repository's comparisons/) or give a path to a .toml file")
    return known[name_or_path]


def description_of(path: Path) -> str:
    """The ``[scenario].description`` of a file, without validating it."""
    try:
        return str(tomllib.loads(path.read_text("utf-8")).get("scenario", {})
                   .get("description", ""))
    except (OSError, tomllib.TOMLDecodeError):
        return "(unreadable)"
