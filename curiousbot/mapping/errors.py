"""Errors raised by the voxel map."""

from __future__ import annotations

from curiousbot.errors import CuriousbotError


class VoxelMapError(CuriousbotError):
    """A voxel map configuration or input that cannot be used; the message names it."""
