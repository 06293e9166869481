"""Which skill fits which object: the affordance table, label synonyms, part resolution.

Labels come from any detector, so a label is first mapped to a known category
(`Affordances.category`): exact name, then a normalized form (case, spaces, plurals,
irregular ones too: "shelves" -> shelf), then the synonym table, then the last word of a
multi-word label ("office chair" -> chair), then a close spelling (difflib). Words that
also name something else ("can", "glass") are in `EXACT_SYNONYMS`: they count only as the
whole label, so "trash can" is not a bottle and "glasses" not a cup. Extend the
vocabulary by passing `extra_synonyms` (label -> known category) or `extra_affordances`
(category -> skill) through `Affordances(...)` or the planners' configs; see
docs/planning.md.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping

from curiousbot import categories as cat
from curiousbot.graph.node import NodeId, ObjectNode
from curiousbot.graph.object_graph import ObjectGraph, id_sort_key
from curiousbot.graph.relation import Relation
from curiousbot.graph.skill import Skill
from curiousbot.planning.base import SKILLS, PlannerError

AFFORDANCES: dict[str, Skill] = {
    cat.CABINET: Skill.OPEN,
    cat.DRAWER_UNIT: Skill.OPEN,
    cat.DOOR: Skill.OPEN,
    cat.DRAWER: Skill.OPEN,
    cat.HANDLE: Skill.OPEN,
    cat.BOX: Skill.FLIP,
    cat.CLOTH: Skill.LIFT,
    cat.CHAIR: Skill.PUSH,
    cat.LARGE_BOX: Skill.PUSH,
    cat.TABLE: Skill.SIT,
    **{label: Skill.COLLECT for label in cat.SMALL_OBJECTS},
}
"""Category -> the one skill that acts on it. Categories absent here are not acted on."""

OPENABLE: tuple[str, ...] = (cat.CABINET, cat.DRAWER_UNIT, cat.DOOR, cat.DRAWER, cat.HANDLE)

SYNONYMS: dict[str, str] = {
    # containers with doors or drawers
    "cupboard": cat.CABINET,
    "wardrobe": cat.CABINET,
    "closet": cat.CABINET,
    "locker": cat.CABINET,
    "sideboard": cat.CABINET,
    "kitchen_cabinet": cat.CABINET,
    "fridge": cat.CABINET,
    "refrigerator": cat.CABINET,
    "dresser": cat.DRAWER_UNIT,
    "chest_of_drawers": cat.DRAWER_UNIT,
    "nightstand": cat.DRAWER_UNIT,
    "bedside_table": cat.DRAWER_UNIT,
    "filing_cabinet": cat.DRAWER_UNIT,
    "drawers": cat.DRAWER_UNIT,
    "cabinet_door": cat.DOOR,
    "knob": cat.HANDLE,
    "door_handle": cat.HANDLE,
    "drawer_handle": cat.HANDLE,
    # things to flip, lift, push, sit at
    "crate": cat.BOX,
    "storage_bin": cat.BOX,
    "basket": cat.BOX,
    "tray": cat.BOX,
    "small_box": cat.BOX,
    "cardboard_box": cat.BOX,
    "towel": cat.CLOTH,
    "bed_sheet": cat.CLOTH,
    "bedsheet": cat.CLOTH,
    "clothes": cat.CLOTH,
    "fabric": cat.CLOTH,
    "rag": cat.CLOTH,
    "tablecloth": cat.CLOTH,
    "jacket": cat.CLOTH,
    "shirt": cat.CLOTH,
    "stool": cat.CHAIR,
    "armchair": cat.CHAIR,
    "office_chair": cat.CHAIR,
    "carton": cat.LARGE_BOX,
    "big_box": cat.LARGE_BOX,
    "moving_box": cat.LARGE_BOX,
    "desk": cat.TABLE,
    "coffee_table": cat.TABLE,
    "dining_table": cat.TABLE,
    "bench": cat.TABLE,
    # furniture that is not acted on
    "couch": cat.SOFA,
    "bookshelf": cat.SHELF,
    "bookcase": cat.SHELF,
    "rug": cat.BLANKET,
    "mat": cat.BLANKET,
    # small objects
    "teddy_bear": "toy",
    "doll": "toy",
    "plush": "toy",
    "stuffed_animal": "toy",
    "mug": "cup",
    "tumbler": "cup",
    "drinking_glass": "cup",
    "wine_glass": "cup",
    "water_glass": "cup",
    "sneaker": "shoe",
    "boot": "shoe",
    "notebook": "book",
    "soda_can": "bottle",
    "drink_can": "bottle",
    "tin_can": "bottle",
    "tennis_ball": "ball",
}
"""Label -> known category (keys in normalized form: lower case, `_` between words)."""

EXACT_SYNONYMS: dict[str, str] = {
    "can": "bottle",  # not "trash can"
    "glass": "cup",  # not "glasses", "magnifying glass"
    "pull": cat.HANDLE,  # not "pull-up bar"
    "sheet": cat.CLOTH,  # not "baking sheet"
    "bin": cat.BOX,  # not "trash bin"
}
"""Ambiguous words: they stand for the category only as the whole label, never as the
last word of a longer one, a plural or a close spelling."""

IRREGULAR_PLURALS: dict[str, str] = {
    "shelves": cat.SHELF,
    "bookshelves": "bookshelf",
    "clothes": "clothes",  # a synonym of cloth itself
    "glasses": "glasses",  # eyeglasses; not two drinking glasses
    "knives": "knife",
    "leaves": "leaf",
    "teeth": "tooth",
    "feet": "foot",
    "mice": "mouse",
    "people": "person",
    "children": "child",
}
"""Plural words the suffix rules get wrong (word -> its singular)."""

_CLOSE_MATCH_CUTOFF = 0.85


def normalize_label(label: str) -> str:
    """Lower case, words joined by `_` ("Office Chair" -> "office_chair")."""
    return "_".join(label.strip().lower().replace("-", " ").replace("_", " ").split())


def _singular(word: str) -> str:
    if word in IRREGULAR_PLURALS:
        return IRREGULAR_PLURALS[word]
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith(("ches", "shes", "xes", "sses")):
        return word[:-2]
    if word.endswith("s") and not word.endswith("ss") and len(word) > 3:
        return word[:-1]
    return word


class Affordances:
    """The label -> category -> skill mapping a planner uses (extendable per instance)."""

    def __init__(
        self,
        extra_synonyms: Mapping[str, str] | None = None,
        extra_affordances: Mapping[str, str | None] | None = None,
    ) -> None:
        self.affordances: dict[str, Skill] = dict(AFFORDANCES)
        for category, skill in (extra_affordances or {}).items():
            key = normalize_label(category)
            if skill is None:
                self.affordances.pop(key, None)
                continue
            if skill not in SKILLS:
                raise PlannerError(
                    f"affordance {category!r} -> {skill!r}: unknown skill; valid: "
                    + ", ".join(SKILLS)
                )
            self.affordances[key] = Skill(skill)
        self.known: set[str] = set(cat.ALL_LABELS) | set(self.affordances)
        self.synonyms: dict[str, str] = dict(SYNONYMS)
        self.exact_synonyms: dict[str, str] = dict(EXACT_SYNONYMS)
        for label, category in (extra_synonyms or {}).items():
            key, target = normalize_label(label), normalize_label(category)
            if target not in self.known:
                raise PlannerError(
                    f"synonym {label!r} -> {category!r}: {category!r} is not a known category; "
                    "known: " + ", ".join(sorted(self.known))
                )
            self.synonyms[key] = target
            self.exact_synonyms.pop(key, None)  # the user's entry is not ambiguous
        self._cache: dict[str, str | None] = {}

    def category(self, label: str) -> str | None:
        """The known category a label stands for, or None when nothing is close."""
        if label in self._cache:
            return self._cache[label]
        result = self._resolve(label)
        self._cache[label] = result
        return result

    def _resolve(self, label: str) -> str | None:
        key = normalize_label(label)
        if key in self.exact_synonyms:
            return self.exact_synonyms[key]
        return self._resolve_key(key)

    def _resolve_key(self, key: str) -> str | None:
        """Resolution without the exact-only synonyms (used for parts of a label too)."""
        for candidate in (key, "_".join(_singular(w) for w in key.split("_"))):
            if candidate in self.known:
                return candidate
            if candidate in self.synonyms:
                return self.synonyms[candidate]
        words = key.split("_")
        if len(words) > 1:
            # The head noun of an English compound is its last word ("wooden cabinet").
            head = self._resolve_key(words[-1])
            if head is not None:
                return head
        vocabulary = sorted(self.known | set(self.synonyms))
        close = difflib.get_close_matches(key, vocabulary, n=1, cutoff=_CLOSE_MATCH_CUTOFF)
        if close:
            return close[0] if close[0] in self.known else self.synonyms[close[0]]
        return None

    def skill_for(self, label: str) -> Skill | None:
        """The skill that acts on an object with this label (None: not actionable)."""
        category = self.category(label)
        return None if category is None else self.affordances.get(category)

    def actions(self, node: ObjectNode) -> list[str]:
        """Available actions of a node, for `serialize(graph, actions=...)`."""
        skill = self.skill_for(node.label)
        return [] if skill is None else [skill.value]

    def fits(self, skill: Skill | str, node: ObjectNode) -> bool:
        """Whether `skill` may act on `node` (open takes any part of what opens)."""
        return self.skill_for(node.label) == skill


def xy_distance_m(node: ObjectNode, robot_xy_m: tuple[float, float] | None) -> float:
    """Planar distance from the robot to the node's center; inf without geometry."""
    center = node_center(node)
    if center is None:
        return math.inf
    origin = (0.0, 0.0) if robot_xy_m is None else robot_xy_m
    return math.hypot(center[0] - origin[0], center[1] - origin[1])


def node_center(node: ObjectNode) -> tuple[float, float, float] | None:
    if node.centroid is not None:
        return (float(node.centroid[0]), float(node.centroid[1]), float(node.centroid[2]))
    if node.bounds_min is not None and node.bounds_max is not None:
        mid = (node.bounds_min + node.bounds_max) / 2.0
        return (float(mid[0]), float(mid[1]), float(mid[2]))
    return None


def nearest_first(
    nodes: Iterable[ObjectNode], robot_xy_m: tuple[float, float] | None
) -> list[ObjectNode]:
    """Nodes sorted by planar distance to the robot, ties broken by id."""
    return sorted(nodes, key=lambda n: (xy_distance_m(n, robot_xy_m), id_sort_key(n.id)))


def part_descendants(graph: ObjectGraph, node_id: NodeId) -> list[ObjectNode]:
    """Every node hanging `of` this one, transitively (doors, drawers, their handles)."""
    found: list[ObjectNode] = []
    stack = [node_id]
    seen = {node_id}
    while stack:
        current = stack.pop()
        for child, relation in graph.children(current):
            if relation is Relation.OF and child not in seen:
                seen.add(child)
                found.append(graph.node(child))
                stack.append(child)
    return found


_NearestKey = tuple[float, tuple[int, int, str]]  # (distance to the robot, id order)


def open_target(
    graph: ObjectGraph,
    node_id: NodeId,
    affordances: Affordances,
    robot_xy_m: tuple[float, float] | None = None,
    skip: set[NodeId] | None = None,
) -> NodeId | None:
    """What `open` grasps for this node: the nearest unexplored handle among its parts.

    A cabinet opens through a handle of one of its doors; a drawer unit through a
    handle of one of its drawers. A node without handles is its own target (the open
    skill then works from the door or drawer geometry). None: every handle it has is
    explored or in `skip`, so nothing is left to open.
    """
    return open_targets(graph, [node_id], affordances, robot_xy_m, skip)[node_id]


def open_targets(
    graph: ObjectGraph,
    node_ids: Iterable[NodeId],
    affordances: Affordances,
    robot_xy_m: tuple[float, float] | None = None,
    skip: set[NodeId] | None = None,
) -> dict[NodeId, NodeId | None]:
    """`open_target` of each of `node_ids`, in one pass over the graph: O(V + E).

    Walking the parts of every node separately is quadratic in a chain of parts; here
    each node's nearest usable handle below it (by `of` edges, transitively) and whether
    it has any handle come from its parts' answers, children before parents.
    """
    skip = skip or set()
    nearest: dict[NodeId, tuple[_NearestKey, NodeId] | None] = {}
    has_handle: dict[NodeId, bool] = {}
    for current in reversed(graph.topological_order()):
        best: tuple[_NearestKey, NodeId] | None = None
        handles = False
        for child, relation in graph.children(current):
            if relation is not Relation.OF:
                continue
            options = [nearest[child]]
            part = graph.node(child)
            if affordances.category(part.label) == cat.HANDLE:
                handles = True
                if not part.explored and child not in skip:
                    key = (xy_distance_m(part, robot_xy_m), id_sort_key(child))
                    options.append((key, child))
            handles = handles or has_handle[child]
            for option in options:
                if option is not None and (best is None or option[0] < best[0]):
                    best = option
        nearest[current], has_handle[current] = best, handles
    targets: dict[NodeId, NodeId | None] = {}
    for node_id in node_ids:
        node = graph.node(node_id)
        found = nearest[node_id]
        if affordances.category(node.label) == cat.HANDLE:
            targets[node_id] = node_id
        elif found is not None:
            targets[node_id] = found[1]
        else:
            targets[node_id] = None if has_handle[node_id] else node_id
    return targets
