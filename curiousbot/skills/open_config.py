"""Settings of the `open` skill: one pydantic model, the values found on the simulated Spot.

`docs/skills.md` (section "open") says what each does and how it was measured. Robot
dimensions (body, camera, ready pose) are Spot's; a robot of another size overrides them.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class GraspVariant(BaseModel):
    """One set of grasp parameters; retries walk the list in order.

    Offsets are metres relative to the estimated bar center: `deeper_m` along the approach,
    `along_m` along the bar, `across_m` along the closing axis; `tilt_rad` tilts the
    approach further down; `flip_roll` turns the hand half a turn about the approach.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    deeper_m: float = 0.0
    along_m: float = 0.0
    across_m: float = 0.0
    tilt_rad: float = 0.0
    flip_roll: bool = False


def _default_variants() -> tuple[GraspVariant, ...]:
    return (
        GraspVariant(),
        GraspVariant(deeper_m=0.012),
        GraspVariant(tilt_rad=0.3, deeper_m=0.006),
        GraspVariant(along_m=0.025, flip_roll=True),
        GraspVariant(along_m=-0.025, deeper_m=-0.01),
    )


class OpenConfig(BaseModel):
    """Settings of the `open` skill (SI units). Defaults found on the simulated Spot;
    see docs/skills.md for what each does and how it was measured."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # -- approach and the near look
    view_camera_distance_m: float = Field(0.7, gt=0.0)  # camera to handle, horizontally
    camera_ahead_m: float = Field(0.57, ge=0.0)  # front camera ahead of the base center
    camera_height_m: float = Field(0.57, gt=0.0)
    camera_up_view_rad: float = Field(0.27, gt=0.0)  # optical axis to the top of the view
    near_looks: int = Field(2, ge=0, le=5)
    min_panel_points: int = Field(20, ge=3)
    door_standoff_m: float = Field(1.0, gt=0.3)  # base center to the handle, along the normal
    door_side_m: float = Field(0.10)  # ... and sideways, away from the hinge
    drawer_standoff_m: float = Field(0.85, gt=0.3)
    # (out, sideways) offsets tried in turn until the stand is clear of the graph's boxes
    stand_offsets_m: tuple[tuple[float, float], ...] = (
        (0.0, 0.0),
        (0.0, 0.1),
        (0.0, -0.1),
        (0.1, 0.0),
        (0.1, 0.15),
        (0.1, -0.15),
    )
    # none of those clear: stands facing the handle from as far, turned about it off the
    # normal by each angle in turn (the arm reaches a handle from up to about 0.6 rad off)
    stand_turns_rad: tuple[float, ...] = (0.3, -0.3, 0.45, -0.45, 0.6, -0.6)
    navigation_tolerance_m: float = Field(0.15, gt=0.0)  # a go_to ending nearer is good enough
    # the square view out of reach: other views this much nearer or farther, this far round
    view_range_m: float = Field(0.25, ge=0.0)
    view_max_angle_rad: float = Field(0.75, ge=0.0, le=1.5)
    # from this near, the base drives to the stand itself, straight, where that is clear
    straight_leg_max_m: float = Field(1.2, ge=0.0)
    # heights the voxel map is read at for that leg (walls, seen surfaces)
    leg_check_heights_m: tuple[float, ...] = (0.1, 0.2, 0.3, 0.45, 0.55, 0.65)
    walk_timeout_s: float = Field(30.0, gt=0.0)  # each walk the navigator makes

    # -- grasp
    grasp_depth_m: float = Field(0.012)  # TCP past the bar center (fingers wrap the bar)
    bar_half_thickness_m: float = Field(0.008, ge=0.0)
    pregrasp_m: float = Field(0.12, gt=0.0)  # start this far back along the approach
    tilt_start_height_m: float = Field(0.45)  # handles below this get a downward approach
    tilt_full_height_m: float = Field(0.2)  # ... reaching max_tilt_rad this low
    max_tilt_rad: float = Field(0.6, ge=0.0, le=1.2)
    grasp_variants: tuple[GraspVariant, ...] = Field(default_factory=_default_variants)

    # -- pull
    door_step_rad: float = Field(0.1, gt=0.0, le=0.3)
    door_step_arc_m: float = Field(0.06, gt=0.0)  # wide doors: at most this much arc a step
    door_target_rad: float = Field(1.3, gt=0.0, le=2.0)
    door_success_rad: float = Field(0.9, gt=0.0)
    # True: the arm turns the door as far as it reaches before the base follows round the
    # hinge, and is brought back round the free edge after (the robot ends nearer the
    # opening, but letting go swept doors shut in 2 of 6 trials). False: the base takes
    # over as soon as the arm would wrap round the free edge.
    door_arm_first: bool = False
    hinge_refit_rad: float = Field(0.15, gt=0.0)  # refit the hinge once turned this far
    drawer_step_m: float = Field(0.05, gt=0.0)
    # the longest pull: half the travel (the reveal) of any drawer up to 1.07 m deep; a
    # drawer pulled further stands in the way of the robot's legs to those above it
    drawer_max_m: float = Field(0.4, gt=0.0)
    drawer_success_m: float = Field(0.12, gt=0.0)  # pulled at least this far
    drawer_turn_is_door_rad: float = Field(0.06, gt=0.0)  # a pulled handle turning: a door
    drawer_clear_m: float = Field(0.15, ge=0.0)  # handle this close to the body: base steps back
    stall_fraction: float = Field(0.3, gt=0.0, lt=1.0)  # moved less of a step: stalled
    base_assist_timeout_s: float = Field(4.0, gt=0.0)
    body_half_length_m: float = Field(0.55, gt=0.0)  # the robot's footprint, for the door
    body_half_width_m: float = Field(0.33, gt=0.0)  # sweep (legs included)
    body_top_m: float = Field(0.8, gt=0.0)  # what starts higher, the body passes under
    body_bottom_m: float = Field(0.425, ge=0.0)  # what ends lower, the body passes over ...
    leg_half_length_m: float = Field(0.47, gt=0.0)  # ... and only the legs meet
    sweep_margin_m: float = Field(0.08, ge=0.0)
    leaf_clearance_m: float = Field(0.06, ge=0.0)  # the body keeps this more from a swung door
    orbit_margin_m: float = Field(0.05, ge=0.0)  # the graph's box of a table may fall short
    max_steps: int = Field(40, ge=1)

    # -- release and the look inside
    retract_m: float = Field(0.08, ge=0.0)
    clearance_margin_m: float = Field(0.05, ge=0.0)
    ready_ahead_m: float = Field(0.69, gt=0.0)  # the arm's ready pose: ahead of the base
    ready_height_m: float = Field(0.52, gt=0.0)  # ... this high, pointing down
    hand_margin_m: float = Field(0.12, ge=0.0)  # hand to the door on its way to ready
    retreat_steps_m: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45, 0.6)
    floor_clear_m: float = Field(0.05, ge=0.0)  # boxes lower than this do not block the legs
    door_view_camera_m: float = Field(0.85, gt=0.0)  # camera to the opening, for the look
    drawer_view_camera_m: float = Field(0.6, gt=0.0)
    inside_depth_m: float = Field(0.15, ge=0.0)  # what to look at: this far in from the front
    look_turn_room_rad: float = Field(0.35, ge=0.0)  # the loop's look turns about this far
