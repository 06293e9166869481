"""Every built-in scene compiles and renders; cameras, depth and segmentation agree."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiousbot import categories as cat
from curiousbot.errors import SceneError
from curiousbot.sim.scene import list_scenes, load_scene
from curiousbot.sim.world import FRONT_CAMERA, SimWorld

pytestmark = pytest.mark.sim

W, H = 160, 120


def _crosses(a, b, c, d) -> bool:
    """Whether the floor segments a-b and c-d cross."""

    def side(p, q, r) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    return side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0


def _behind_partition(scene, camera_xy, host: str) -> bool:
    """A partition wall lies on the line from the camera to the host's center."""
    pose = scene.object(host).pose
    return any(
        _crosses(camera_xy, (pose.x, pose.y), wall.start, wall.end)
        for wall in scene.room.partitions
    )


# Hidden objects a standing camera may see from the start: through a gap under a table.
SHOWS_FROM_AFAR = {"household": {"toy"}}


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", list_scenes())
def test_scene_compiles_renders_and_hides_what_it_should(name, seed):
    with SimWorld.from_scene(load_scene(name, seed=seed)) as world:
        view = world.render(FRONT_CAMERA, W, H)
        assert view.rgb.shape == (H, W, 3) and view.rgb.dtype == np.uint8
        assert view.depth_m.shape == (H, W) and view.depth_m.dtype == np.float32
        assert view.rgb.std() > 10  # not a blank image
        seen = {view.segment_names[i] for i in np.unique(view.segmentation) if i >= 0}
        hosts = {o.host.split("/")[0] for o in world.scene.hidden_objects}
        unseen = {h for h in hosts if not any(n == h or n.startswith(f"{h}/") for n in seen)}
        # Hosts in the start room are in view (the host or one of its parts); hosts in
        # another room (a partition between them and the camera) are not.
        camera_xy = world.camera_pose(FRONT_CAMERA)[:2, 3]
        elsewhere = {h for h in hosts if _behind_partition(world.scene, camera_xy, h)}
        assert unseen == elsewhere, f"hosts out of view: {unseen}, in another room: {elsewhere}"
        # The household toy shows through its coffee table's 0.22 m gap from afar (the
        # apron was lowered in round 3 so that it comes out under it: docs/scenes.md).
        shows = SHOWS_FROM_AFAR.get(name, set())
        assert not seen & ({o.name for o in world.scene.hidden_objects} - shows)
        assert set(view.segment_labels.values()) <= set(cat.ALL_LABELS)
        for obj in world.objects.values():
            assert set(obj.segment_ids) == {s.name for s in obj.segments}
            assert obj.geom_ids or obj.category == "cloth"  # a cloth collides by its flex
            assert set(world._geom_segment[obj.geom_ids]) <= set(obj.segment_ids.values())
        # ground truth: one node per segment (objects and parts), plus the root
        assert len(world.ground_truth()) == 1 + len(view.segment_names)


def test_depth_back_projects_onto_the_floor_and_walls():
    with SimWorld.from_scene(load_scene("flip_boxes", seed=0)) as world:
        view = world.render(FRONT_CAMERA, W, H)
        k = world.intrinsics(FRONT_CAMERA, W, H)
        world_T_camera = world.camera_pose(FRONT_CAMERA)
        rotation = world_T_camera[:3, :3]
        assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
        assert np.isclose(np.linalg.det(rotation), 1.0)
        # the optical axis looks along the robot's heading, pitched 20 degrees down
        optical_axis = rotation[:, 2]
        assert np.isclose(optical_axis[2], -math.sin(math.radians(20.0)), atol=0.02)
        start = world.scene.robot_start
        heading = math.atan2(optical_axis[1], optical_axis[0])
        assert abs(math.remainder(heading - start.yaw, math.tau)) < 0.02
        assert rotation[2, 1] < 0.0  # image rows run downwards in the world
        v, u = np.nonzero((view.segmentation < 0) & (view.depth_m > 0))
        z = view.depth_m[v, u].astype(np.float64)
        camera_points = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z])
        world_points = rotation @ camera_points + world_T_camera[:3, 3:4]
        bottom = v > 0.8 * H  # the lowest rows see the floor
        assert np.abs(world_points[2, bottom]).max() < 0.01
        sx, sy = world.scene.room.size_m
        x, y = world_points[0], world_points[1]
        assert (x > -0.01).all() and (x < sx + 0.01).all()
        assert (y > -0.01).all() and (y < sy + 0.01).all()
        # something hits the far wall (x = sx) at its true distance
        assert np.abs(x - sx).min() < 0.01


def test_intrinsics_match_the_d455_field_of_view():
    with SimWorld.from_scene(load_scene("cabinet_corner", seed=0)) as world:
        k = world.intrinsics(FRONT_CAMERA, 640, 480)
        hfov_deg = np.degrees(2 * np.arctan(320 / k.fx))
        assert 84.0 < hfov_deg < 90.0
        assert k.fx == pytest.approx(k.fy)
        with pytest.raises(SceneError, match=r"no camera named 'nope'; valid: .*robot/front"):
            world.render("nope", W, H)


def test_segments_separate_parts_from_their_object():
    with SimWorld.from_scene(load_scene("open_drawers", seed=0)) as world:
        view = world.render(FRONT_CAMERA, W, H)
        labels = {view.segment_labels[i] for i in np.unique(view.segmentation) if i >= 0}
        assert {"drawer_unit", "drawer", "handle"} <= labels
        dresser = world.objects["dresser"]
        ids = set(dresser.segment_ids.values())
        assert len(ids) == 1 + 2 * 3  # the unit, three drawers, three handles


def test_same_seed_renders_the_same_view_and_another_seed_does_not():
    views = []
    for seed in (4, 4, 5):
        with SimWorld.from_scene(load_scene("flip_boxes", seed=seed)) as world:
            views.append(world.render(FRONT_CAMERA, W, H))
    assert np.array_equal(views[0].rgb, views[1].rgb)
    assert np.array_equal(views[0].segmentation, views[1].segmentation)
    assert not np.array_equal(views[0].segmentation, views[2].segmentation)
