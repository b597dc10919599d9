"""Exceptions for user-facing input errors.

Every error a user can cause (a broken scenario file, a bad CLI argument, a
path with NaN coordinates, a start inside an obstacle) is raised as a
:class:`KnsError` whose message is one line naming the source and the field.
The command line prints that line and exits with status 2.
"""

__all__ = ["KnsError", "ScenarioError", "ConfigError", "PathError", "PlanningError"]


class KnsError(ValueError):
    """Base class: an input problem the user can fix. ``str(err)`` is one line."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


class ScenarioError(KnsError):
    """A scenario file or scenario name is invalid."""


class ConfigError(KnsError):
    """A benchmark configuration or a command-line parameter is invalid."""


class PathError(KnsError):
    """A waypoint array is malformed (wrong shape, NaN or infinite coordinates)."""


class PlanningError(KnsError):
    """A planning problem cannot be posed (e.g. the goal type is not supported)."""
