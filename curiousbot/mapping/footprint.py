"""The robot's footprint on the floor, as the planner sees it: a rectangle with a margin.

The body is a rectangle, longer than it is wide. It is free at a pose when every point of
its outline has at least `margin_m` of clearance (distance to the nearest obstacle cell)
and the cells under it are clear (see `curiousbot.mapping.path_search.rectangle_free`).
Driving straight along a segment with the heading along it sweeps a longer rectangle
(the segment's length plus the body's), so the robot drives through a gap of
`2 * radius_m` (its width plus the margins); turning in place sweeps up to the disc of
`turn_radius_m` (half the diagonal plus the margin), so it turns only where it has more
room. The search itself treats the robot as a disc of `radius_m`, the clearance it needs
across its path; the segments and turns are then checked with the rectangle.

Defaults are a Spot-sized body: the simulated robot's collision geometry spans 1.11 m
(the 1.10 m body, the stowed gripper 0.01 m beyond its front; 1.12 m here) by 0.66 m (the
legs stand 0.33 m out from the center line; the body itself is 0.50 m wide) and reaches
0.78 m above the floor with the arm stowed. A real Spot is 1.10 x 0.50 m with its legs
under the body; pass its own figures for another robot.
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field


class Footprint(BaseModel):
    """Body size on the floor (metres, base frame: x forward) and the planner's margin."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    length_m: float = Field(1.12, gt=0.0)  # along the heading
    width_m: float = Field(0.66, gt=0.0)  # across it
    margin_m: float = Field(0.10, gt=0.0)  # kept free beyond the body's sides
    height_m: float = Field(0.80, gt=0.0)  # top of the body (arm stowed) above the floor

    @property
    def radius_m(self) -> float:
        """Clearance the center needs across the path: half the width plus the margin."""
        return self.width_m / 2.0 + self.margin_m

    @property
    def turn_radius_m(self) -> float:
        """Clearance at the center that lets the body turn all the way round."""
        return math.hypot(self.length_m / 2.0, self.width_m / 2.0) + self.margin_m
