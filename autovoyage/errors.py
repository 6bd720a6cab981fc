"""Exception hierarchy of AutoVoyage.

Every error that a user can cause derives from :class:`AutoVoyageError`; the CLI
catches that base class at the top and prints a one-line message.
"""

from __future__ import annotations

__all__ = [
    "AutoVoyageError",
    "CodegenError",
    "InfeasibleAllocationError",
    "InputError",
    "NoPathError",
]


class AutoVoyageError(Exception):
    """Base class of every error AutoVoyage raises on purpose."""


class InputError(AutoVoyageError, ValueError):
    """An argument, file or scenario value is invalid."""


class NoPathError(AutoVoyageError):
    """No path exists between the requested points."""


class InfeasibleAllocationError(AutoVoyageError):
    """The thrusters cannot produce the requested generalised force."""


class CodegenError(AutoVoyageError):
    """Generated C is missing, stale, fails to compile or fails to load."""
