"""The robot's footprint on the floor, as the planner sees it: a capsule around the body.

The body is a rectangle, longer than it is wide. The planner keeps it out of obstacles as a
capsule (a stadium: all points within `radius_m` of a segment of half-length
`half_axis_m` along the heading) that contains the rectangle with `margin_m` to spare on
each side. A capsule is cheap to test against a clearance map (the distance from each cell
to the nearest obstacle): it is free exactly when every point of its axis has clearance of
at least `radius_m`. Driving along a straight segment with the heading along it sweeps a
longer capsule (the segment extended by the half-axis at both ends); turning in place
sweeps, in the worst case, the disc of `turn_radius_m`. So the robot can drive through a
gap of `2 * radius_m` (its width plus margins) but turns only where it has
`turn_radius_m` all around.

Defaults are a Spot-sized body: the simulated robot's collision geometry spans 1.11 m
(the 1.10 m body, the stowed gripper 0.01 m beyond its front; 1.12 m here) by 0.66 m (the legs stand
0.33 m out from the centre line; the body itself is 0.50 m wide) and reaches 0.78 m above
the floor with the arm stowed. A real Spot is 1.10 x 0.50 m with its legs under the body;
pass its own figures for another robot.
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
        """Capsule radius: half the width plus the margin."""
        return self.width_m / 2.0 + self.margin_m

    @property
    def half_axis_m(self) -> float:
        """Half-length of the capsule's axis, so that the capsule contains the rectangle's
        corners: (length/2 - half_axis)^2 + (width/2)^2 <= radius^2."""
        slack = math.sqrt(self.radius_m**2 - (self.width_m / 2.0) ** 2)
        return max(0.0, self.length_m / 2.0 - slack)

    @property
    def turn_radius_m(self) -> float:
        """Radius of the disc a full turn in place sweeps (capsule tip to centre)."""
        return self.half_axis_m + self.radius_m

    @property
    def circumradius_m(self) -> float:
        """Half the rectangle's diagonal: the body alone, no margin."""
        return math.hypot(self.length_m / 2.0, self.width_m / 2.0)
