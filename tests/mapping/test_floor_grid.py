"""The floor grid: voxel columns and node boxes become free, blocked and unexplored cells."""

from __future__ import annotations

import math

import numpy as np
import pytest
from floor_scenes import graph_with, room, solid, unexplored

from curiousbot.graph.node import ObjectNode
from curiousbot.mapping.floor_grid import FloorCell, FloorGrid, FloorGridConfig
from curiousbot.mapping.footprint import Footprint
from curiousbot.mapping.labels import VoxelLabel
from curiousbot.robots.base import SE2Pose


def state_at(grid: FloorGrid, x: float, y: float) -> FloorCell:
    i, j = grid.cell_of([x, y])[0]
    return FloorCell(int(grid.state[i, j]))


def test_seen_air_is_free_and_a_box_blocks() -> None:
    vmap = room(4.0, 3.0)
    solid(vmap, (1.0, 1.0), (1.5, 1.5), top_m=0.3)
    grid = FloorGrid.build(vmap)
    assert state_at(grid, 3.0, 2.0) is FloorCell.FREE
    assert state_at(grid, 1.2, 1.2) is FloorCell.BLOCKED
    assert grid.traversable[grid.cell_of([3.0, 2.0])[0][0], grid.cell_of([3.0, 2.0])[0][1]]


def test_unexplored_space_stays_unexplored() -> None:
    vmap = room(4.0, 3.0)
    unexplored(vmap, (2.0, 0.0), (4.0, 3.0))
    grid = FloorGrid.build(vmap)
    assert state_at(grid, 3.0, 1.5) is FloorCell.UNEXPLORED
    assert state_at(grid, 1.0, 1.5) is FloorCell.FREE
    assert not grid.traversable[grid.cell_of([3.0, 1.5])[0][0], grid.cell_of([3.0, 1.5])[0][1]]


def test_what_lies_outside_the_height_band_does_not_block() -> None:
    vmap = room(4.0, 3.0, voxel_m=0.02, height_m=1.6)
    # A 2 cm mat on the floor (below the band) and a shelf board at 1.2 m (above the body).
    vmap.labels[50:60, 50:60, 1] = VoxelLabel.UNKNOWN
    vmap.labels[100:120, 50:60, 60] = VoxelLabel.UNKNOWN
    grid = FloorGrid.build(vmap)
    assert state_at(grid, 1.1, 1.1) is FloorCell.FREE
    assert state_at(grid, 2.2, 1.1) is FloorCell.FREE


def test_a_single_noisy_voxel_does_not_block_but_two_do() -> None:
    vmap = room(4.0, 3.0, voxel_m=0.02)
    vmap.labels[50, 50, 10] = VoxelLabel.UNKNOWN
    vmap.labels[100, 50, 10:12] = VoxelLabel.UNKNOWN
    grid = FloorGrid.build(vmap)  # 4 cm cells over 2 cm voxels
    assert grid.cell_size_m == pytest.approx(0.04)
    assert state_at(grid, 1.01, 1.01) is FloorCell.FREE
    assert state_at(grid, 2.01, 1.01) is FloorCell.BLOCKED


def test_a_column_seen_only_low_down_is_free_but_a_sliver_is_not() -> None:
    vmap = room(4.0, 3.0, voxel_m=0.02)
    vmap.labels[:, :, 1:] = VoxelLabel.UNEXPLORED
    vmap.labels[:, :50, 2:9] = VoxelLabel.FREE  # 0.04-0.18 m seen free
    vmap.labels[:, 100:, 2:4] = VoxelLabel.FREE  # 0.04-0.08 m only
    grid = FloorGrid.build(vmap)
    assert state_at(grid, 2.0, 0.5) is FloorCell.FREE
    assert state_at(grid, 2.0, 2.5) is FloorCell.UNEXPLORED


def test_node_boxes_block_unless_ignored_or_traversable() -> None:
    vmap = room(4.0, 3.0)
    graph = graph_with(
        ("toy", (1.0, 1.0, 0.0), (1.2, 1.2, 0.1)),  # small object on the floor
        ("blanket", (2.5, 1.0, 0.0), (3.2, 1.6, 0.02)),
        ("lamp", (3.5, 2.5, 1.5), (3.7, 2.7, 1.9)),  # above the body
    )
    grid = FloorGrid.build(vmap, graph)
    assert state_at(grid, 1.1, 1.1) is FloorCell.BLOCKED
    assert state_at(grid, 2.8, 1.3) is FloorCell.BLOCKED
    assert state_at(grid, 3.6, 2.6) is FloorCell.FREE
    walk_on = FloorGrid.build(vmap, graph, config=FloorGridConfig(traversable_labels=("blanket",)))
    assert state_at(walk_on, 2.8, 1.3) is FloorCell.FREE
    ignored = FloorGrid.build(vmap, graph, ignore=(1,))
    cell = ignored.cell_of([1.1, 1.1])[0]
    assert ignored.traversable[cell[0], cell[1]]


def test_an_ignored_node_frees_its_voxel_surfaces_but_not_its_neighbors() -> None:
    vmap = room(4.0, 3.0)
    solid(vmap, (1.0, 1.0), (1.6, 1.6), top_m=0.8)  # the chair a push acts on
    solid(vmap, (1.8, 1.0), (2.2, 1.6), top_m=0.8)  # the table beside it
    graph = graph_with(
        ("chair", (1.0, 1.0, 0.0), (1.6, 1.6, 0.8)), ("table", (1.8, 1.0, 0.0), (2.2, 1.6, 0.8))
    )
    grid = FloorGrid.build(vmap, graph, ignore=(1,))
    chair = grid.cell_of([1.3, 1.3])[0]
    table = grid.cell_of([2.0, 1.3])[0]
    assert grid.traversable[chair[0], chair[1]]
    assert not grid.traversable[table[0], table[1]]


def test_a_rotated_node_blocks_its_hull_not_its_whole_box() -> None:
    vmap = room(4.0, 4.0)
    # A 0.6 m square turned 45 degrees: its box is 0.85 m wide, its corners' triangles free.
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
    u, v = np.meshgrid(np.linspace(-0.3, 0.3, 13), np.linspace(-0.3, 0.3, 13))
    xy = np.stack([2.0 + c * u - s * v, 2.0 + s * u + c * v], axis=-1).reshape(-1, 2)
    points = np.column_stack([xy, np.full(len(xy), 0.4)])
    graph = graph_with()
    graph.add_node(ObjectNode(id=1, label="chair", points=points))
    hull = FloorGrid.build(vmap, graph)
    box = FloorGrid.build(vmap, graph, config=FloorGridConfig(node_shape="box"))
    corner = (2.0 + 0.38, 2.0 + 0.38)
    assert state_at(hull, *corner) is FloorCell.FREE
    assert state_at(box, *corner) is FloorCell.BLOCKED
    assert state_at(hull, 2.0, 2.0) is FloorCell.BLOCKED
    assert np.count_nonzero(hull.state == FloorCell.BLOCKED) < np.count_nonzero(
        box.state == FloorCell.BLOCKED
    )


def test_the_robot_stands_on_traversable_cells_whatever_the_map_says() -> None:
    vmap = room(4.0, 3.0)
    unexplored(vmap, (0.0, 0.0), (4.0, 3.0))  # nothing seen yet
    graph = graph_with(("box", (1.5, 1.2, 0.0), (1.75, 1.4, 0.3)))  # overlaps the body by noise
    pose = SE2Pose(1.2, 1.5, 0.0)
    grid = FloorGrid.build(vmap, graph, robot_pose=pose, config=FloorGridConfig(near_field_m=0.0))
    body = grid.rectangle(pose, grid.footprint.length_m, grid.footprint.width_m)
    assert np.all(grid.traversable[body])
    assert not grid.traversable[grid.cell_of([3.0, 1.5])[0][0], grid.cell_of([3.0, 1.5])[0][1]]


def test_unexplored_floor_near_the_robot_is_assumed_free() -> None:
    vmap = room(4.0, 3.0)
    unexplored(vmap, (0.0, 0.0), (4.0, 3.0))
    solid(vmap, (2.0, 1.0), (2.2, 1.2))
    pose = SE2Pose(1.5, 1.5, 0.0)
    grid = FloorGrid.build(vmap, robot_pose=pose, config=FloorGridConfig(near_field_m=1.0))
    near = grid.cell_of([1.5, 2.4])[0]
    far = grid.cell_of([1.5 + 1.2, 1.5])[0]
    blocked = grid.cell_of([2.1, 1.1])[0]
    assert grid.traversable[near[0], near[1]]
    assert not grid.traversable[far[0], far[1]]
    assert not grid.traversable[blocked[0], blocked[1]]  # a seen surface still blocks
    assert state_at(grid, 1.5, 2.4) is FloorCell.UNEXPLORED  # the map itself is unchanged


def test_clearance_is_the_distance_to_the_nearest_obstacle_or_edge() -> None:
    vmap = room(4.0, 3.0)
    solid(vmap, (2.0, 0.0), (2.2, 3.0))  # a wall across the room
    grid = FloorGrid.build(vmap)
    assert grid.clearance_at([[1.5, 1.5]])[0] == pytest.approx(0.5, abs=0.05)
    assert grid.clearance_at([[0.3, 1.5]])[0] == pytest.approx(0.3, abs=0.05)  # the edge
    assert grid.clearance_at([[2.1, 1.5]])[0] == 0.0


def test_footprint_radii_follow_the_body() -> None:
    foot = Footprint(length_m=1.0, width_m=0.6, margin_m=0.1)
    assert foot.radius_m == pytest.approx(0.4)
    assert foot.turn_radius_m == pytest.approx(math.hypot(0.5, 0.3) + 0.1)
    assert foot.turn_radius_m > foot.radius_m


def test_an_outside_room_box_reads_outside() -> None:
    from curiousbot.mapping.voxel_map import VoxelMap, VoxelMapConfig

    vmap = VoxelMap(
        VoxelMapConfig(
            voxel_size_m=0.04,
            workspace_max_m=(4.0, 3.0, 1.0),
            room_min_m=(0.0, 0.0, 0.0),
            room_max_m=(3.0, 3.0, 1.0),
        )
    )
    grid = FloorGrid.build(vmap)
    assert state_at(grid, 3.5, 1.5) is FloorCell.OUTSIDE
    assert state_at(grid, 1.5, 1.5) is FloorCell.UNEXPLORED


def test_floor_the_body_has_stood_on_is_free_even_unseen() -> None:
    vmap = room(4.0, 3.0)
    unexplored(vmap, (0.0, 0.0), (4.0, 3.0))
    solid(vmap, (1.4, 0.9), (1.5, 1.0))  # a seen surface under the old pose stays
    grid = FloorGrid.build(vmap, visited=[SE2Pose(1.0, 1.0, 0.0)])
    assert state_at(grid, 1.3, 1.2) is FloorCell.FREE
    assert state_at(grid, 1.45, 0.95) is FloorCell.BLOCKED
    assert state_at(grid, 1.0, 1.5) is FloorCell.UNEXPLORED  # beyond the body's side
    assert state_at(grid, 3.0, 2.0) is FloorCell.UNEXPLORED
