"""The 4-label voxel map (unexplored / free / unknown / outside) and obstruction scoring."""

from curiousbot.mapping.errors import VoxelMapError
from curiousbot.mapping.grid import VoxelGrid
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.mapping.obstruction import ObstructionConfig, ObstructionResult, score_node
from curiousbot.mapping.voxel_map import (
    IntegrationResult,
    VoxelMap,
    VoxelMapConfig,
    check_voxel_map_config,
)

__all__ = [
    "IntegrationResult",
    "ObstructionConfig",
    "ObstructionResult",
    "VoxelGrid",
    "VoxelLabel",
    "VoxelMap",
    "VoxelMapConfig",
    "VoxelMapError",
    "check_voxel_map_config",
    "score_node",
]
