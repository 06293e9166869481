"""A hand-made run folder, as `curiousbot explore` writes one, for report tests.

A cabinet (door, handle) that is an obstruction, a chair explored with a toy found
behind it, a cup on the floor seen twice (a second parent); two steps with camera images,
a top-down voxel map with a path, the ground truth and a failure attribution.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
from PIL import Image

from curiousbot.exploration import graph_summary
from curiousbot.graph import ObjectGraph, ObjectNode
from curiousbot.graph.io import save_graph
from curiousbot.graph.serialize import serialize
from curiousbot.mapping.labels import VoxelLabel


def node(node_id, label, center, *, obstruction=False, explored=False) -> ObjectNode:
    c = np.array(center, float)
    return ObjectNode(
        node_id,
        label,
        bounds_min=c - 0.2,
        bounds_max=c + 0.2,
        centroid=c,
        obstruction=obstruction,
        explored=explored,
    )


def example_graph() -> ObjectGraph:
    graph = ObjectGraph()
    graph.add_node(node(1, "cabinet", (2.0, 0.5, 0.4), obstruction=True))
    graph.add_node(node(2, "door", (1.8, 0.5, 0.4)), 1, "of")
    graph.add_node(node(3, "handle", (1.75, 0.7, 0.5)), 2, "of")
    graph.add_node(node(4, "chair", (0.5, 2.0, 0.45), explored=True))
    graph.add_node(node(5, "toy", (0.5, 2.4, 0.05)), 4, "behind")
    graph.add_node(node(6, "table", (2.5, 2.5, 0.7)))
    graph.add_node(node(7, "cup", (2.5, 2.5, 0.8)), 6, "on")
    return graph


def _png(rgb: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, format="PNG")
    return buffer.getvalue()


def camera_image(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    image = np.zeros((120, 160, 3), np.uint8)
    image[:60] = (150, 150, 140)
    image[60:] = (120, 90, 60)
    image[40:90, 50:110] = rng.integers(0, 255, 3)
    return image


def make_run_folder(out: Path, *, attribution: bool = True) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    graph = example_graph()
    save_graph(graph, out / "graph.json")
    (out / "graph.txt").write_text(serialize(graph))
    gt = example_graph()
    gt.node(1).attributes["reveals_with"] = "open"
    save_graph(gt, out / "gt.json")
    steps = []
    for index, (skill, target, ok) in enumerate((("push", 4, True), ("open", 3, False)), 1):
        steps.append(
            {
                "index": index,
                "plan": {"skill": skill, "node_id": target, "reason": f"{skill} {target} first"},
                "result": {
                    "skill": skill,
                    "node_id": target,
                    "success": ok,
                    "reason": None if ok else "no_grasp",
                    "message": "pushed 0.4 m" if ok else "closed on nothing",
                },
                "graph_nodes": 7,
                "robot_start_s": 10.0 * index,
                "robot_time_s": 5.0,
                "graph_seen": graph_summary(graph),
            }
        )
        images = out / "images"
        images.mkdir(exist_ok=True)
        (images / f"step_{index}_before.png").write_bytes(_png(camera_image(index)))
        (images / f"step_{index}_after.png").write_bytes(_png(camera_image(index + 10)))
    (out / "steps.jsonl").write_text("".join(json.dumps(s) + "\n" for s in steps))
    metrics = {
        "scene": "hand_made",
        "seed": 3,
        "success": False,
        "failure": "not revealed: cabinet",
        "object_recovery": 0.75,
        "ged": 2.0,
        "steps": 2,
        "planner": "rule",
    }
    (out / "metrics.json").write_text(json.dumps(metrics))
    labels = np.full((60, 50, 20), VoxelLabel.UNEXPLORED, np.uint8)
    labels[5:45, 5:40, :] = VoxelLabel.FREE
    labels[30:40, 10:20, 2:10] = VoxelLabel.UNKNOWN
    path_xy = np.array([[0.5, 0.5], [1.5, 0.8], [2.0, 1.6]])
    np.savez(
        out / "map.npz",
        labels=labels,
        origin_m=np.zeros(3),
        voxel_size_m=np.float64(0.05),
        path_xy=path_xy,
    )
    if attribution:
        cause = {"category": "action", "reason": "cabinet: open was right", "step": 2}
        (out / "attribution.json").write_text(json.dumps(cause))
    return out
