"""Turn a validated `SceneFile` into a concrete `Scene`: defaults filled, random draws made.

All randomness comes from the `numpy.random.Generator` passed in, in a fixed order (object
jitter in file order, robot jitter, hosts of hidden objects, distractors), so a seed gives
the same layout every time.
"""

from __future__ import annotations

import math

import numpy as np

from curiousbot.errors import SceneError
from curiousbot.sim.objects import CATEGORY_DEFAULTS, OBJECT_KINDS, object_kind
from curiousbot.sim.objects.kind import HidingRequest, footprint_radius_m
from curiousbot.sim.scene import HiddenSpec, Jitter, PlacedObject, Pose2, Scene, SceneFile

SLOT_GAP_M = 0.02  # between objects hidden side by side in one host
MAX_TRIES = 300


def _jittered(pose: Pose2, jitter: Jitter, rng: np.random.Generator) -> Pose2:
    dx, dy, dyaw = rng.uniform(-1.0, 1.0, size=3) * (jitter.x_m, jitter.y_m, jitter.yaw_rad)
    return Pose2(x=pose.x + dx, y=pose.y + dy, yaw=pose.yaw + dyaw)


def _blocks_floor(obj: PlacedObject) -> bool:
    """Whether others must keep off its footprint (a cloth or a blanket lies flat)."""
    return OBJECT_KINDS[obj.category].blocks_floor


def _diagonal(category: str) -> float:
    """Floor extent of a small object in any direction whatever its (random) yaw."""
    width, depth, _ = CATEGORY_DEFAULTS[category].size_m
    return math.hypot(width, depth)


def _row_offsets(categories: list[str]) -> list[float]:
    """Centers of objects lined up side by side (SLOT_GAP_M apart), the row centered on 0."""
    diagonals = [_diagonal(c) for c in categories]
    span = sum(diagonals) + SLOT_GAP_M * (len(diagonals) - 1)
    offsets, edge = [], -span / 2.0
    for diagonal in diagonals:
        offsets.append(edge + diagonal / 2.0)
        edge += diagonal + SLOT_GAP_M
    return offsets


def _place_hidden(
    spec: HiddenSpec,
    host_name: str,
    placed: dict[str, PlacedObject],
    offset: float,
    robot_start: Pose2,
    rng: np.random.Generator,
) -> PlacedObject:
    """Place `spec` in/under/behind its host, `offset` metres along the host's width (where
    exactly is the host kind's `place_hidden`)."""
    defaults = CATEGORY_DEFAULTS[spec.category]
    host = placed[host_name.split("/")[0]]
    yaw = float(rng.uniform(-math.pi, math.pi))
    place = object_kind(host.category).place_hidden
    assert place is not None  # the schema lets only hosts hide things
    spot = place(HidingRequest(host, host_name, offset, defaults.size_m, robot_start, rng))
    return PlacedObject(
        name=spec.name,
        category=spec.category,
        pose=Pose2(x=float(spot.x_m), y=float(spot.y_m), yaw=yaw),
        z_m=spot.z_m,
        size_m=defaults.size_m,
        mass_kg=defaults.mass_kg,
        rgb=spec.rgb or defaults.rgb,
        hidden=True,
        relation=spec.relation,
        host=spot.host,
    )


def _place_distractors(
    scene_file: SceneFile,
    placed: dict[str, PlacedObject],
    robot_start: Pose2,
    rng: np.random.Generator,
) -> list[PlacedObject]:
    low, high = scene_file.distractors.count
    count = int(rng.integers(low, high + 1))
    sx, sy = scene_file.room.size_m
    margin = 0.25
    out: list[PlacedObject] = []
    for index in range(count):
        category = str(rng.choice(scene_file.distractors.categories))
        defaults = CATEGORY_DEFAULTS[category]
        radius = 0.5 * math.hypot(defaults.size_m[0], defaults.size_m[1])
        for _ in range(MAX_TRIES):
            x, y = rng.uniform([margin, margin], [sx - margin, sy - margin])
            if math.hypot(x - robot_start.x, y - robot_start.y) < 0.9:
                continue
            others = [*placed.values(), *out]
            if all(
                o.on is not None
                or math.hypot(x - o.pose.x, y - o.pose.y) > footprint_radius_m(o) + radius + 0.1
                for o in others
            ):
                break
        else:
            raise SceneError(
                f"scene {scene_file.name!r}: no free floor for distractor {index}; lower"
                " distractors.count"
            )
        name = f"distractor_{index}"
        while name in placed:
            name += "_"
        out.append(
            PlacedObject(
                name=name,
                category=category,
                pose=Pose2(x=float(x), y=float(y), yaw=float(rng.uniform(-math.pi, math.pi))),
                size_m=defaults.size_m,
                mass_kg=defaults.mass_kg,
                rgb=defaults.rgb,
            )
        )
    return out


def _rectangle(x: float, y: float, yaw: float, length_m: float, width_m: float) -> np.ndarray:
    """The 4 floor corners (x, y) of a rectangle centered at (x, y), long side along yaw."""
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * [length_m / 2.0, width_m / 2.0]
    c, s = math.cos(yaw), math.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + [x, y]


def _corners(obj: PlacedObject, shrink_m: float = 0.0) -> np.ndarray:
    """The footprint corners of an object (its depth runs along local x)."""
    return _rectangle(
        obj.pose.x,
        obj.pose.y,
        obj.pose.yaw,
        obj.size_m[1] - 2 * shrink_m,
        obj.size_m[0] - 2 * shrink_m,
    )


def _rectangles_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test for two convex quadrilaterals (4x2 corner arrays)."""
    for quad in (a, b):
        for i in range(4):
            edge = quad[(i + 1) % 4] - quad[i]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _inside_room(corners: np.ndarray, size_m: tuple[float, float]) -> bool:
    return bool(
        corners.min() >= -1e-6
        and (corners[:, 0] <= size_m[0] + 1e-6).all()
        and (corners[:, 1] <= size_m[1] + 1e-6).all()
    )


def _partitions(scene_file: SceneFile) -> list[tuple[str, np.ndarray]]:
    out = []
    for index, wall in enumerate(scene_file.room.partitions):
        (x0, y0), (x1, y1) = wall.start, wall.end
        corners = _rectangle(
            (x0 + x1) / 2.0,
            (y0 + y1) / 2.0,
            math.atan2(y1 - y0, x1 - x0),
            math.hypot(x1 - x0, y1 - y0),
            wall.thickness_m,
        )
        out.append((f"room.partitions[{index}]", corners))
    return out


def _robot_footprint(start: Pose2) -> np.ndarray:
    try:
        from curiousbot.sim.robot_model import BODY_SIZE_M

        length_m, width_m = BODY_SIZE_M[0] + 0.1, BODY_SIZE_M[1] + 0.1
    except ImportError:  # pragma: no cover - only before the robot model exists
        length_m, width_m = 1.2, 0.6
    return _rectangle(start.x, start.y, start.yaw, length_m, width_m)


def _check_placement(
    scene_file: SceneFile, placed: dict[str, PlacedObject], robot_start: Pose2, seed: int
) -> None:
    """Floor objects and the robot must lie inside the room, clear of the partitions and of
    each other (physics would eject overlapping bodies); the error names both parties."""
    where = f"scene {scene_file.name!r} (seed {seed})"
    size = scene_file.room.size_m
    walls = _partitions(scene_file)
    floor = [o for o in placed.values() if o.on is None]
    solid = [o for o in floor if _blocks_floor(o)]
    robot = _robot_footprint(robot_start)
    if not _inside_room(robot, size):
        raise SceneError(f"{where}: robot.start puts the robot through a wall")
    for obj in floor:
        if not _inside_room(_corners(obj), size):
            raise SceneError(
                f"{where}: object {obj.name!r} reaches through a wall; move it into the room"
                " or reduce its jitter"
            )
    shapes = [(f"object {o.name!r}", _corners(o, 0.005)) for o in solid]
    shapes += [(f"wall {name}", corners) for name, corners in walls]
    shapes.append(("the robot at robot.start", robot))
    for i, (name_a, a) in enumerate(shapes):
        for name_b, b in shapes[i + 1 :]:
            if name_a.startswith("wall") and name_b.startswith("wall"):
                continue
            if _rectangles_overlap(a, b):
                raise SceneError(
                    f"{where}: {name_a} and {name_b} overlap; move them apart or reduce the jitter"
                )


def _check_hidden_room(
    scene_file: SceneFile, item: PlacedObject, placed: dict[str, PlacedObject], seed: int
) -> None:
    """An object hidden behind something must land on free floor inside the room."""
    if item.relation != "behind":
        return
    corners = _corners(item)
    blocked = not _inside_room(corners, scene_file.room.size_m)
    blocked = blocked or any(_rectangles_overlap(corners, c) for _, c in _partitions(scene_file))
    blocked = blocked or any(
        _rectangles_overlap(corners, _corners(o, 0.005))
        for o in placed.values()
        if o.on is None and _blocks_floor(o)
    )
    if blocked:
        raise SceneError(
            f"scene {scene_file.name!r} (seed {seed}): no free floor behind {item.host!r} for"
            f" {item.name!r}; move the host away from walls and furniture"
        )


def _inner_floor_m(host: PlacedObject) -> tuple[float, float] | None:
    """Free floor (width, depth) inside or under a host, None where there is no bound."""
    inner = object_kind(host.category).inner_floor_m
    return None if inner is None else inner(host)


def _headroom_m(host: PlacedObject) -> float | None:
    """Height free inside or under a host, None where there is no bound."""
    headroom = object_kind(host.category).headroom_m
    return None if headroom is None else headroom(host)


def _check_fits(host_name: str, items: list[PlacedObject], placed: dict[str, PlacedObject]) -> None:
    """Objects hidden in/under one host must fit it: each its height, all of them side by
    side its inner width, each its inner depth (yaw is random, so an object takes its
    diagonal). The error names the host and the objects."""
    host = placed[host_name.split("/")[0]]
    relation = items[0].relation
    headroom = _headroom_m(host)
    for item in items:
        height = item.size_m[2]
        if headroom is not None and height > headroom:
            raise SceneError(
                f"hidden object {item.name!r} ({item.category}, {height:.2f} m tall) does not"
                f" fit {relation} {host_name!r} ({host.category}, {headroom:.2f} m of room);"
                " use a larger host size_m or a smaller object"
            )
    inner = _inner_floor_m(host)
    if inner is None:
        return
    inner_width, inner_depth = inner
    diagonals = [_diagonal(item.category) for item in items]
    row_m = sum(diagonals) + SLOT_GAP_M * (len(items) - 1)
    names = ", ".join(f"{item.name!r} ({item.category})" for item in items[:3])
    if len(items) > 3:
        names += f" and {len(items) - 3} more"
    if row_m > inner_width or max(diagonals) > inner_depth:
        raise SceneError(
            f"{len(items)} hidden object(s) {names} do not fit {relation} {host_name!r}"
            f" ({host.category}): side by side they need {row_m:.2f} m x {max(diagonals):.2f} m"
            f" of floor, it has {max(inner_width, 0.0):.2f} m x {max(inner_depth, 0.0):.2f} m;"
            " hide fewer objects there or use a larger host size_m"
        )


def realize(scene_file: SceneFile, rng: np.random.Generator, seed: int = 0) -> Scene:
    """Draw the random initial conditions of `scene_file` (see module docstring)."""
    placed: dict[str, PlacedObject] = {}
    supports: dict[str, tuple[Pose2, Pose2]] = {}  # table name -> (file pose, drawn pose)
    for spec in scene_file.objects:
        defaults = CATEGORY_DEFAULTS[spec.category]
        pose = _jittered(spec.pose, spec.jitter, rng)
        z_m = 0.0
        if spec.on_top_of is not None:
            table = placed.get(spec.on_top_of)
            if table is None:
                raise SceneError(
                    f"objects: {spec.name!r} stands on {spec.on_top_of!r}, which must come"
                    " before it in the list"
                )
            file_pose, drawn = supports[spec.on_top_of]
            pose = Pose2(
                x=pose.x + drawn.x - file_pose.x, y=pose.y + drawn.y - file_pose.y, yaw=pose.yaw
            )
            top = object_kind(table.category).top_z_m
            assert top is not None  # the schema lets objects stand on supports only
            z_m = top(table)
        placed[spec.name] = PlacedObject(
            name=spec.name,
            category=spec.category,
            pose=pose,
            z_m=z_m,
            size_m=spec.size_m or defaults.size_m,
            mass_kg=spec.mass_kg or defaults.mass_kg,
            rgb=spec.rgb or defaults.rgb,
            on=spec.on_top_of,
            drawers=spec.drawers,
            upside_down=spec.upside_down,
            skirt_m=spec.skirt_m,
        )
        supports[spec.name] = (spec.pose, pose)
    robot_start = _jittered(scene_file.robot.start, scene_file.robot.jitter, rng)
    _check_placement(scene_file, placed, robot_start, seed)
    chosen = [(h, str(rng.choice(h.host_choices))) for h in scene_file.hidden]
    by_host: dict[str, list[str]] = {}
    for hidden_spec, host in chosen:
        by_host.setdefault(host, []).append(hidden_spec.category)
    offsets = {host: _row_offsets(categories) for host, categories in by_host.items()}
    used: dict[str, int] = {}
    hidden = []
    for hidden_spec, host in chosen:
        slot = used.get(host, 0)
        used[host] = slot + 1
        hidden.append(
            _place_hidden(hidden_spec, host, placed, offsets[host][slot], robot_start, rng)
        )
    for host in dict.fromkeys(str(h.host) for h in hidden):  # a drawer, not its unit
        _check_fits(host, [h for h in hidden if h.host == host], placed)
    for item in hidden:
        _check_hidden_room(scene_file, item, placed, seed)
    for name, obj in placed.items():
        clearance = object_kind(obj.category).drop_clearance_m
        if clearance is not None:  # a drape: dropped from just above what it covers
            covered = [h.z_m + h.size_m[2] for h in hidden if h.host == name]
            if covered:
                placed[name] = obj.model_copy(update={"z_m": max(covered) + clearance})
    occupied = {**placed, **{h.name: h for h in hidden}}
    distractors = _place_distractors(scene_file, occupied, robot_start, rng)
    return Scene(
        name=scene_file.name,
        task=scene_file.task,
        description=scene_file.description,
        seed=seed,
        room=scene_file.room,
        robot_start=robot_start,
        objects=[*placed.values(), *hidden, *distractors],
    )
