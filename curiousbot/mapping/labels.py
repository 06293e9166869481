"""The four voxel labels of the paper's voxel map (Sec. III-B), stored as uint8."""

from __future__ import annotations

from enum import IntEnum


class VoxelLabel(IntEnum):
    """What the robot knows about one voxel.

    UNEXPLORED: never inside a measured camera ray. FREE: seen through (in front of the
    first measured surface). UNKNOWN: at or behind a measured surface, never seen free, so
    something may hide there. OUTSIDE: beyond the room box; never updated.
    """

    UNEXPLORED = 0
    FREE = 1
    UNKNOWN = 2
    OUTSIDE = 3
