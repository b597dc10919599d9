"""The post-processor registry: name -> function with documented parameters.

A post-processor is a plain function ``fn(path, checker, **params) -> (M, d)
ndarray`` over an (N, d) waypoint array [m]; ``checker`` is a
:class:`~kns_ompl.postprocess._checker.PathChecker` (or ``None`` when the
function needs no world). It must not modify ``path``.

Register with the decorator::

    @register("rdp", epsilon=Param(1.0, "m", "distance tolerance"))
    def rdp(path, checker=None, epsilon=1.0): ...

Third-party packages add entries through the entry-point group
``kns_ompl.postprocessors`` (each entry point loads a module or callable
whose import registers with :func:`register`).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

from ..errors import ConfigError

__all__ = ["Param", "PostProcessor", "register", "get", "names", "ENTRY_POINT_GROUP"]

ENTRY_POINT_GROUP = "kns_ompl.postprocessors"


@dataclasses.dataclass(frozen=True)
class Param:
    """A post-processor parameter: default value, unit and one-line meaning.

    ``choices`` restricts string parameters; ``minimum``/``maximum`` bound numbers.
    """

    default: Any
    unit: str = ""
    help: str = ""
    choices: tuple = ()
    minimum: float | None = None
    maximum: float | None = None

    def check(self, owner: str, name: str, value):
        """Validate and coerce ``value``; :class:`ConfigError` naming ``owner:name`` otherwise."""
        where = f"post-processor {owner}: parameter {name}"
        if self.choices:
            if value not in self.choices:
                raise ConfigError(f"{where}: {value!r} is not one of {', '.join(map(str, self.choices))}")
            return value
        default = self.default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise ConfigError(f"{where}: expected true or false, got {value!r}")
            return value
        if isinstance(default, (int, float)) or default is None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                if default is None and value is None:
                    return None
                raise ConfigError(f"{where}: expected a number, got {value!r}")
            if value != value or value in (float("inf"), float("-inf")):
                raise ConfigError(f"{where}: must be finite, got {value!r}")
            if self.minimum is not None and value < self.minimum:
                raise ConfigError(f"{where}: must be >= {self.minimum:g}, got {value!r}")
            if self.maximum is not None and value > self.maximum:
                raise ConfigError(f"{where}: must be <= {self.maximum:g}, got {value!r}")
            if isinstance(default, int) and not isinstance(default, bool):
                if float(value) != int(value):
                    raise ConfigError(f"{where}: expected an integer, got {value!r}")
                return int(value)
            return float(value) if isinstance(default, float) else value
        return value


@dataclasses.dataclass(frozen=True)
class PostProcessor:
    """A registered post-processor."""

    name: str
    fn: Callable
    params: dict
    description: str = ""
    needs_checker: bool = False

    def resolve(self, params: dict) -> dict:
        """Defaults updated with ``params``, each validated; unknown names are an error."""
        unknown = sorted(set(params) - set(self.params))
        if unknown:
            valid = ", ".join(self.params) or "none"
            raise ConfigError(f"post-processor {self.name}: unknown parameter {unknown[0]!r}; valid: {valid}")
        out = {k: p.default for k, p in self.params.items()}
        for key, value in params.items():
            out[key] = self.params[key].check(self.name, key, value)
        return out


_REGISTRY: dict[str, PostProcessor] = {}
_entry_points_loaded = False


def register(name: str, description: str = "", needs_checker: bool = False, **params: Param):
    """Decorator registering ``fn(path, checker, **params)`` under ``name``."""

    def decorate(fn):
        doc = description or ((fn.__doc__ or "").strip().splitlines() or [""])[0]
        _REGISTRY[name] = PostProcessor(name, fn, dict(params), doc, needs_checker)
        return fn

    return decorate


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            ep.load()
        except Exception as exc:  # a broken plug-in must not break the built-ins
            raise ConfigError(f"post-processor plug-in {ep.name!r} ({ep.value}) failed to load: {exc}") from None


def names() -> list[str]:
    """Registered post-processor names, in registration order."""
    _load_entry_points()
    return list(_REGISTRY)


def get(name: str) -> PostProcessor:
    """The post-processor ``name``; :class:`ConfigError` listing the valid names otherwise."""
    _load_entry_points()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ConfigError(f"unknown post-processor {name!r}; valid: {', '.join(_REGISTRY)}") from None
