"""The `open` program in the simulator, from rendered pixels to physics.

Each test builds a scene on the skill bench (noisy sim detector, `rgbd` SLAM, graph
constructor with voxel map), names a node as a planner would, runs `OpenSkill`, then
does what the loop does (`notify_action`, one look) and judges the outcome from the
physics (`reveal_state`): door >= 0.8 rad, drawer >= half its travel. Low resolution
(320x240) keeps them fast; one seed each.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curiousbot import categories as cat
from curiousbot.graph.relation import Relation
from curiousbot.skills.open import OpenSkill

from .harness import SkillBench, skill_bench

pytestmark = pytest.mark.sim

SCENES = Path(__file__).parent / "scenes"


def _nearest(bench: SkillBench, labels: tuple[str, ...], xyz: np.ndarray) -> object:
    nodes = [
        n for n in bench.graph.non_root_nodes() if n.label in labels and n.centroid is not None
    ]
    assert nodes, f"the survey found no {labels}"
    best = min(nodes, key=lambda n: float(np.linalg.norm(n.centroid - xyz)))
    assert float(np.linalg.norm(best.centroid - xyz)) < 0.3, "no such node near the truth"
    return best.id


def _open_and_look(bench: SkillBench, node_id: object) -> object:
    result = OpenSkill().run(bench.context, node_id)  # type: ignore[arg-type]
    bench.explorer.constructor.notify_action("open", node_id)  # type: ignore[arg-type]
    bench.context.look()
    return result


def _inside(bench: SkillBench, labels: tuple[str, ...]) -> bool:
    return any(
        node.label in labels and any(r is Relation.INSIDE for _, r in bench.graph.parents(node.id))
        for node in bench.graph.non_root_nodes()
    )


def test_opens_the_cabinet_door_by_its_handle_and_sees_inside() -> None:
    from curiousbot.sim.reveal_state import host_states

    with skill_bench("cabinet_corner", 0, width=320, height=240) as bench:
        handle = bench.world.body_pose("cabinet/door/handle")[:3, 3]
        node_id = _nearest(bench, (cat.HANDLE,), handle)
        result = _open_and_look(bench, node_id)
        assert result.success, result.message
        state = host_states(bench.world)["cabinet"]
        assert state.revealed, state
        assert state.measure >= 1.0  # margin over the 0.8 rad threshold
        assert bench.robot.held_body() is None  # let go
        assert _inside(bench, ("bottle", "cup"))  # the detector may take one for the other


def test_opens_a_drawer_named_by_its_drawer_node() -> None:
    from curiousbot.sim.reveal_state import host_states

    with skill_bench("open_drawers", 0, width=320, height=240) as bench:
        host = "nightstand/drawer_1"
        drawer = bench.world.body_pose(host)[:3, 3]
        node_id = _nearest(bench, (cat.DRAWER, cat.DOOR), drawer)
        result = _open_and_look(bench, node_id)
        assert result.success, result.message
        bench.world.settle(1.0)  # a drawer creeps back after release
        state = host_states(bench.world)[host]
        assert state.revealed, state
        assert bench.robot.held_body() is None


def test_opens_a_low_drawer_named_by_its_unit() -> None:
    from curiousbot.sim.reveal_state import host_states

    with skill_bench(str(SCENES / "open_drawers_low.yaml"), 0, width=320, height=240) as bench:
        unit = bench.world.scene.object("low_box")
        center = np.array([unit.pose.x, unit.pose.y, 0.17])
        node_id = _nearest(bench, (cat.DRAWER_UNIT, cat.CABINET, cat.DRAWER), center)
        result = _open_and_look(bench, node_id)
        assert result.success, result.message
        bench.world.settle(1.0)
        state = host_states(bench.world)["low_box/drawer_0"]
        assert state.revealed, state
