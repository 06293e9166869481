"""The shared label vocabulary: object categories and parts, as strings.

Detectors emit these labels, the simulator's segmentation uses them, ground-truth
graphs carry them and planners map them to skills. A user's own detector may emit other
labels; planners map unknown labels through their synonym tables.
"""

from __future__ import annotations

# Containers and furniture the robot acts on.
CABINET = "cabinet"  # hinged door(s), things inside
DRAWER_UNIT = "drawer_unit"  # sliding drawers
BOX = "box"  # small open-top box, lies upside down over things; flip it
CLOTH = "cloth"  # deformable; lift it to see under
CHAIR = "chair"  # push it aside to see behind
TABLE = "table"  # sit down to look under it; things stand on it
LARGE_BOX = "large_box"  # heavy carton; push it aside to see behind
BLANKET = "blanket"  # where collected objects go
SOFA = "sofa"  # household furniture (not acted on)
SHELF = "shelf"  # household furniture (not acted on)

# Parts (children `of` their object).
DOOR = "door"  # of a cabinet
DRAWER = "drawer"  # of a drawer unit
HANDLE = "handle"  # of a door or a drawer

# Small objects that may be hidden or collected.
SMALL_OBJECTS = ("toy", "cup", "ball", "shoe", "book", "bottle")

FURNITURE = (CABINET, DRAWER_UNIT, BOX, CLOTH, CHAIR, TABLE, LARGE_BOX, BLANKET, SOFA, SHELF)
PARTS = (DOOR, DRAWER, HANDLE)
ALL_LABELS = FURNITURE + PARTS + SMALL_OBJECTS

# Label pairs an open-vocabulary detector mixes up. One table for both sides: the
# simulated detector confuses exactly these (curiousbot.robots.sim.detector), and the
# graph constructor counts a detection lying inside a node of a similar label as a vote on
# that node's label rather than a new object (curiousbot.perception.constructor).
SIMILAR_LABELS: tuple[tuple[str, str], ...] = (
    ("cup", "bottle"),
    ("toy", "ball"),
    ("box", "large_box"),
    (CABINET, DRAWER_UNIT),
    (DOOR, DRAWER),
    ("shoe", "toy"),
    ("book", "box"),
)
