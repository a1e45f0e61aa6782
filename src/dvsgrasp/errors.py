"""The project's exception and warning types.

Every failure that comes from the *data* (a file, a stream, a model directory) is raised as a
:class:`DvsGraspError` subclass with a one-line message saying which file, which byte or event,
and what was expected. The command line prints that line and exits non-zero; anything else
escaping is a bug.
"""

from __future__ import annotations

__all__ = [
    "DvsGraspError",
    "FormatError",
    "CorruptDataError",
    "EventOrderError",
    "ModelError",
    "TruncatedDataWarning",
]


class DvsGraspError(Exception):
    """Base class of every error dvsgrasp raises about its inputs."""


class FormatError(DvsGraspError, ValueError):
    """The file's format is unknown, unsupported, or not the one asked for."""


class CorruptDataError(DvsGraspError, ValueError):
    """The data is in a known format but violates it (bad header, coordinates outside the sensor...)."""


class EventOrderError(CorruptDataError):
    """Timestamps go backwards where the format or the stream promises they do not."""


class ModelError(DvsGraspError):
    """A model directory or file is missing, unreadable or inconsistent."""


class TruncatedDataWarning(UserWarning):
    """A file ended inside a record: every complete event was returned, the tail bytes were dropped."""
