"""Errors raised by perception and graph construction."""

from __future__ import annotations

from curiousbot.errors import CuriousbotError


class PerceptionError(CuriousbotError):
    """Bad input to a detector or the graph constructor; the message names the value."""
