"""The simulated mobile manipulator: a Spot-like quadruped body with a 6-DoF arm, in MJCF.

Built with `mujoco.MjSpec` so a world adds it to its own spec and compiles once. The base is
holonomic (planar slide x, slide y, hinge yaw, all position-actuated), the body rides on a
vertical slide (`sit` lowers it), the arm follows Spot's joint layout (sh0 yaw, sh1 pitch,
el0 pitch, el1 roll, wr0 pitch, wr1 roll) and ends in a parallel gripper. Legs are visual
(optionally with collision capsules): the base is kinematic in the plane, so walking is not
simulated, pushing is.

Every robot body is gravity-compensated, so the position actuators only track setpoints.
Robot geoms collide with the world but never with each other (contype 2, conaffinity 1
against the world's default 1/1).

Every joint is 0 at the start, and a zero control holds that pose, so a world that steps
physics before any controller runs keeps the robot still: the start pose is baked into the
base body's frame, and the arm chain is built in its stow geometry, so arm joint values are
angles *relative to the stow pose* (Spot's convention, 0 = arm straight forward, is
`q + ARM_STOW_SPOT_RAD`).

Frames. Gripper (site `TCP_SITE`): z = approach direction, y = finger closing axis,
x = y cross z. Cameras follow MuJoCo's convention (look along -z, y up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from curiousbot.robots.base import SE2Pose

PREFIX = "robot/"
FRONT_CAMERA = "robot/front"  # RealSense D455-like: 640x480, ~87 deg HFOV, body front
HAND_CAMERA = "robot/hand"  # on the gripper palm, looking along the approach axis

BASE_BODY = "robot/base"
BODY_BODY = "robot/body"
GRIPPER_BODY = "robot/gripper"
TCP_SITE = "robot/tcp"
LEFT_PAD_GEOM = "robot/finger_left_pad"
RIGHT_PAD_GEOM = "robot/finger_right_pad"

BASE_JOINTS = ("robot/base_x", "robot/base_y", "robot/base_yaw")
BODY_HEIGHT_JOINT = "robot/body_height"
ARM_JOINTS = (
    "robot/arm_sh0",
    "robot/arm_sh1",
    "robot/arm_el0",
    "robot/arm_el1",
    "robot/arm_wr0",
    "robot/arm_wr1",
)
FINGER_JOINTS = ("robot/finger_left", "robot/finger_right")
GRIPPER_ACTUATOR = "robot/gripper"


def actuator_name(joint: str) -> str:
    """Each actuated joint has one position actuator named after it (`robot/act/<joint>`)."""
    return PREFIX + "act/" + joint.removeprefix(PREFIX)


def grasp_weld_name(body: str) -> str:
    """The inactive weld (gripper -> `body`) that a successful grasp activates."""
    return PREFIX + "grasp/" + body


# Dimensions (m) and masses (kg), Spot-like.
BODY_SIZE_M = (1.10, 0.50, 0.19)
BODY_MASS_KG = 30.0
STAND_BODY_HEIGHT_M = 0.52  # body center above the floor when standing
SIT_DROP_M = 0.30  # how far `sit` lowers the body
ARM_MOUNT_M = (0.29, 0.0, BODY_SIZE_M[2] / 2 + 0.08)  # shoulder, in the body frame
UPPER_ARM_M = 0.34
FOREARM_M = 0.41
WRIST_TO_TCP_M = 0.20
FINGER_MAX_M = 0.075  # per finger: a 0.15 m gap takes a ball, a toy or a shoe across
FRONT_CAMERA_POS_M = (BODY_SIZE_M[0] / 2 + 0.02, 0.0, 0.03)  # in the body frame
FRONT_CAMERA_PITCH_RAD = math.radians(20.0)  # looking down
D455_HFOV_RAD = math.radians(87.0)
D455_SIZE_PX = (640, 480)
D455_RANGE_M = (0.4, 6.0)
HAND_CAMERA_HFOV_RAD = math.radians(70.0)


@dataclass(frozen=True)
class JointSpec:
    """One actuated arm joint: axis in its body frame, limits and stow angle in Spot's
    convention (0 = arm straight forward), servo gains."""

    name: str
    axis: tuple[float, float, float]
    spot_range_rad: tuple[float, float]
    stow_spot_rad: float
    kp: float
    damping: float
    armature: float
    force_limit: float

    @property
    def range_rad(self) -> tuple[float, float]:
        """Limits of the model joint (relative to the stow pose)."""
        lo, hi = self.spot_range_rad
        return (lo - self.stow_spot_rad, hi - self.stow_spot_rad)


ARM_SPECS = (
    JointSpec(ARM_JOINTS[0], (0, 0, 1), (-2.62, 3.14), 0.0, 800.0, 60.0, 0.2, 250.0),
    JointSpec(ARM_JOINTS[1], (0, 1, 0), (-3.14, 0.52), -3.05, 800.0, 60.0, 0.2, 250.0),
    JointSpec(ARM_JOINTS[2], (0, 1, 0), (0.0, 3.14), 3.05, 500.0, 35.0, 0.1, 150.0),
    JointSpec(ARM_JOINTS[3], (1, 0, 0), (-2.79, 2.79), 0.0, 150.0, 8.0, 0.05, 50.0),
    JointSpec(ARM_JOINTS[4], (0, 1, 0), (-1.83, 1.83), 0.0, 150.0, 8.0, 0.05, 50.0),
    JointSpec(ARM_JOINTS[5], (1, 0, 0), (-2.88, 2.88), 0.0, 100.0, 5.0, 0.03, 30.0),
)
ARM_STOW_SPOT_RAD = tuple(s.stow_spot_rad for s in ARM_SPECS)
ARM_STOW_Q = (0.0,) * len(ARM_SPECS)
# A bent pose in front of the body (Spot convention): a good IK seed, since the stow pose
# sits at the elbow limit where solving stalls.
ARM_READY_SPOT_RAD = (0.0, -1.2, 2.0, 0.0, 0.8, 0.0)
ARM_READY_Q = tuple(r - s for r, s in zip(ARM_READY_SPOT_RAD, ARM_STOW_SPOT_RAD, strict=True))

_YELLOW = (0.95, 0.78, 0.05, 1.0)
_DARK = (0.15, 0.15, 0.17, 1.0)
_GRAY = (0.45, 0.45, 0.48, 1.0)

# Collision bits (MuJoCo collides a pair when contype of one & conaffinity of the other):
# world and objects 1/1; robot geoms 2/1 touch the world, not each other; the legs 4/1
# touch the world but neither the robot nor cloth, which is 8/3 (objects and the
# gripper, not the legs: a walking robot steps over a cloth rather than sweeping it).
_CONTYPE, _CONAFFINITY = 2, 1
_LEG_CONTYPE = 4


def _angle(spec: mujoco.MjSpec, angle_rad: float) -> float:
    """An angle in the unit the spec's compiler reads (MJCF defaults to degrees)."""
    return math.degrees(angle_rad) if spec.compiler.degree else angle_rad


def _axis_quat(axis: tuple[float, float, float], angle_rad: float) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), angle_rad)
    return quat


def _mat_quat(columns: list[tuple[float, float, float]]) -> np.ndarray:
    """Quaternion of the rotation whose columns are the given axes."""
    mat = np.array(columns, dtype=float).T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat.flatten())
    return quat


def _camera_fovy_deg(hfov_rad: float, width: int, height: int) -> float:
    return math.degrees(2.0 * math.atan(math.tan(hfov_rad / 2.0) * height / width))


def _collision_geom(body: mujoco.MjsBody, **kwargs: object) -> mujoco.MjsGeom:
    geom = body.add_geom(**kwargs)
    geom.contype, geom.conaffinity = _CONTYPE, _CONAFFINITY
    return geom


def _visual_geom(body: mujoco.MjsBody, **kwargs: object) -> mujoco.MjsGeom:
    geom = body.add_geom(**kwargs)
    geom.contype, geom.conaffinity = 0, 0
    geom.mass = 1e-3
    geom.group = 1
    return geom


def _position_actuator(
    spec: mujoco.MjSpec,
    joint: str,
    kp: float,
    ctrl_range: tuple[float, float] | None,
    force_limit: float,
) -> None:
    act = spec.add_actuator(name=actuator_name(joint), target=joint)
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_position(kp=kp)
    if ctrl_range is not None:
        act.ctrllimited = True
        act.ctrlrange = ctrl_range
    act.forcelimited = True
    act.forcerange = (-force_limit, force_limit)


def _add_base_and_body(spec: mujoco.MjSpec, start: SE2Pose) -> mujoco.MjsBody:
    base = spec.worldbody.add_body(
        name=BASE_BODY, pos=[start.x, start.y, 0.0], quat=_axis_quat((0, 0, 1), start.yaw)
    )
    base.explicitinertial = True
    base.mass = 5.0
    base.inertia = [0.5, 0.5, 0.5]
    base.gravcomp = 1.0
    # Holonomic base. Joint damping (integrated implicitly) keeps the stiff servos stable.
    for joint, axis, kind in (
        (BASE_JOINTS[0], (1, 0, 0), mujoco.mjtJoint.mjJNT_SLIDE),
        (BASE_JOINTS[1], (0, 1, 0), mujoco.mjtJoint.mjJNT_SLIDE),
        (BASE_JOINTS[2], (0, 0, 1), mujoco.mjtJoint.mjJNT_HINGE),
    ):
        base.add_joint(
            name=joint,
            type=kind,
            axis=axis,
            damping=1500.0 if kind == mujoco.mjtJoint.mjJNT_SLIDE else 250.0,
            armature=1.0,
        )
    _position_actuator(spec, BASE_JOINTS[0], 10000.0, None, 1000.0)
    _position_actuator(spec, BASE_JOINTS[1], 10000.0, None, 1000.0)
    _position_actuator(spec, BASE_JOINTS[2], 2500.0, None, 400.0)

    body = base.add_body(name=BODY_BODY, pos=[0.0, 0.0, STAND_BODY_HEIGHT_M])
    body.gravcomp = 1.0
    body.add_joint(
        name=BODY_HEIGHT_JOINT,
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=(0, 0, 1),
        range=(-SIT_DROP_M, 0.0),
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        damping=1500.0,
        armature=1.0,
    )
    _position_actuator(spec, BODY_HEIGHT_JOINT, 20000.0, (-SIT_DROP_M, 0.0), 2000.0)

    half = [s / 2 for s in BODY_SIZE_M]
    _collision_geom(
        body,
        name="robot/body_box",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half,
        rgba=_YELLOW,
        mass=BODY_MASS_KG,
    )
    # Dark top plate and nose, so the robot reads as Spot-like in images.
    _visual_geom(
        body,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half[0] * 0.8, half[1] * 0.9, 0.01],
        pos=[0, 0, half[2] + 0.005],
        rgba=_DARK,
    )
    _visual_geom(
        body,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.02, half[1] * 0.7, half[2] * 0.7],
        pos=[half[0], 0, 0],
        rgba=_DARK,
    )
    # Legs: hip at the body, straight down to the floor when standing (visual only).
    leg_len = STAND_BODY_HEIGHT_M - 0.03
    for sx in (1, -1):
        for sy in (1, -1):
            hip = [sx * (half[0] - 0.12), sy * (half[1] + 0.04), 0.0]
            _visual_geom(
                body,
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[0.04, 0.0, 0.0],
                fromto=[*hip, hip[0] + 0.05 * sx, hip[1], -leg_len / 2],
                rgba=_DARK,
            )
            _visual_geom(
                body,
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[0.03, 0.0, 0.0],
                fromto=[hip[0] + 0.05 * sx, hip[1], -leg_len / 2, hip[0], hip[1], -leg_len],
                rgba=_GRAY,
            )

    # Front RGB-D camera (D455-like), pitched down: forward (cos, 0, -sin), up (sin, 0, cos).
    p = FRONT_CAMERA_PITCH_RAD
    forward = (math.cos(p), 0.0, -math.sin(p))
    up = (math.sin(p), 0.0, math.cos(p))
    body.add_camera(
        name=FRONT_CAMERA,
        pos=list(FRONT_CAMERA_POS_M),
        quat=_mat_quat([(0.0, -1.0, 0.0), up, (-forward[0], -forward[1], -forward[2])]),
        fovy=_camera_fovy_deg(D455_HFOV_RAD, *D455_SIZE_PX),
    )
    _visual_geom(
        body,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.013, 0.062, 0.013],
        pos=[FRONT_CAMERA_POS_M[0] - 0.015, 0.0, FRONT_CAMERA_POS_M[2]],
        rgba=_GRAY,
    )
    return body


LEG_SWEEP_BOTTOM_M = 0.05  # what is lower than this (a book, a cloth) passes under the legs


def _add_leg_collisions(spec: mujoco.MjSpec, base: mujoco.MjsBody) -> None:
    """Leg capsules on the base and the volume the legs sweep between them (hidden: group 3),
    so walking into a toy or a box pushes it or stops the robot.

    Walking itself is not simulated, so a real Spot's stepping legs, which would kick
    anything low standing between them, are stood in for by one box from hip to hip under
    the body. They do not sink when the body sits, and they skip the floor and walls (the
    base is kinematic in the plane; the body box meets the walls).
    """
    top = STAND_BODY_HEIGHT_M - 0.1
    hip_x, hip_y = BODY_SIZE_M[0] / 2 - 0.12, BODY_SIZE_M[1] / 2 + 0.04
    for sx in (1, -1):
        for sy in (1, -1):
            x, y = sx * hip_x, sy * hip_y
            leg = _collision_geom(
                base,
                name=f"robot/leg_{'f' if sx > 0 else 'r'}{'l' if sy > 0 else 'r'}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[0.04, 0.0, 0.0],
                fromto=[x, y, LEG_SWEEP_BOTTOM_M, x, y, top],
                rgba=(0.0, 0.0, 0.0, 0.0),
                mass=1.0,
            )
            leg.group, leg.contype = 3, _LEG_CONTYPE
    sweep = _collision_geom(
        base,
        name="robot/leg_sweep",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hip_x, hip_y, (top - LEG_SWEEP_BOTTOM_M) / 2],
        pos=[0.0, 0.0, (top + LEG_SWEEP_BOTTOM_M) / 2],
        rgba=(0.0, 0.0, 0.0, 0.0),
        mass=1.0,
    )
    sweep.group, sweep.contype = 3, _LEG_CONTYPE
    spec.add_exclude(bodyname1=BASE_BODY, bodyname2="world")


def _add_arm(spec: mujoco.MjSpec, body: mujoco.MjsBody) -> None:
    """Spot's joint layout, built in the stow geometry (joint value 0 = stowed)."""
    sh0, sh1, el0, el1, wr0, wr1 = ARM_SPECS
    offsets = {  # child body position in the parent link frame
        sh0.name: list(ARM_MOUNT_M),
        sh1.name: [0.0, 0.0, 0.0],
        el0.name: [UPPER_ARM_M, 0.0, 0.0],
        el1.name: [0.12, 0.0, 0.0],
        wr0.name: [FOREARM_M - 0.12, 0.0, 0.0],
        wr1.name: [0.0, 0.0, 0.0],
    }
    parent = body
    links: dict[str, mujoco.MjsBody] = {}
    for joint in ARM_SPECS:
        name = "robot/gripper" if joint is wr1 else "robot/link_" + joint.name.split("_")[-1]
        link = parent.add_body(
            name=name, pos=offsets[joint.name], quat=_axis_quat(joint.axis, joint.stow_spot_rad)
        )
        link.gravcomp = 1.0
        link.add_joint(
            name=joint.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=joint.axis,
            range=[_angle(spec, a) for a in joint.range_rad],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            damping=joint.damping,
            armature=joint.armature,
        )
        # No ctrlrange on hinges (its unit would depend on the compiler); the joint limits
        # bound the motion and SimRobot clips its setpoints.
        _position_actuator(spec, joint.name, joint.kp, None, joint.force_limit)
        links[joint.name] = link
        parent = link

    capsule = mujoco.mjtGeom.mjGEOM_CAPSULE
    _visual_geom(
        links[sh0.name],
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.06, 0.05, 0],
        pos=[0, 0, -0.03],
        rgba=_DARK,
    )
    _collision_geom(
        links[sh1.name],
        type=capsule,
        size=[0.045, 0, 0],
        fromto=[0.0, 0, 0, UPPER_ARM_M, 0, 0],
        rgba=_YELLOW,
        mass=2.0,
    )
    _collision_geom(
        links[el0.name],
        type=capsule,
        size=[0.04, 0, 0],
        fromto=[0.0, 0, 0, 0.12, 0, 0],
        rgba=_DARK,
        mass=0.8,
    )
    _collision_geom(
        links[el1.name],
        type=capsule,
        size=[0.035, 0, 0],
        fromto=[0.0, 0, 0, FOREARM_M - 0.12, 0, 0],
        rgba=_YELLOW,
        mass=1.2,
    )
    _collision_geom(
        links[wr0.name],
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.035, 0.04, 0],
        quat=_axis_quat((1, 0, 0), math.pi / 2),
        rgba=_DARK,
        mass=0.4,
    )
    _add_gripper(spec, links[wr1.name])


def _add_gripper(spec: mujoco.MjSpec, gripper: mujoco.MjsBody) -> None:
    """Palm along +x of the last link, two fingers sliding along y, TCP between the pads."""
    _collision_geom(
        gripper,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.04, 0.09, 0.03],
        pos=[0.07, 0, 0],
        rgba=_DARK,
        mass=0.5,
    )
    finger_len = 0.09
    pad_half = (finger_len / 2, 0.006, 0.018)
    for joint, side in ((FINGER_JOINTS[0], 1.0), (FINGER_JOINTS[1], -1.0)):
        finger = gripper.add_body(name=joint, pos=[0.11, 0, 0])
        finger.gravcomp = 1.0
        finger.add_joint(
            name=joint,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=(0, side, 0),
            range=(0.0, FINGER_MAX_M),
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            damping=30.0,
            armature=0.2,
        )
        pad = _collision_geom(
            finger,
            name=LEFT_PAD_GEOM if side > 0 else RIGHT_PAD_GEOM,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(pad_half),
            pos=[pad_half[0], side * pad_half[1], 0.0],
            rgba=_GRAY,
            mass=0.05,
        )
        pad.friction = [1.5, 0.02, 0.001]
        pad.condim = 4
    # One actuator drives the left finger; an equality mirrors it on the right one.
    _position_actuator(spec, FINGER_JOINTS[0], 2000.0, (0.0, FINGER_MAX_M), 40.0)
    spec.add_equality(
        name="robot/finger_mirror",
        type=mujoco.mjtEq.mjEQ_JOINT,
        name1=FINGER_JOINTS[1],
        name2=FINGER_JOINTS[0],
        data=[0.0, 1.0, 0.0, 0.0, 0.0] + [0.0] * (mujoco.mjNEQDATA - 5),
    )
    # TCP: between the pads near their tips; z along the approach (+x of the link).
    gripper.add_site(
        name=TCP_SITE,
        pos=[WRIST_TO_TCP_M, 0, 0],
        quat=_axis_quat((0, 1, 0), math.pi / 2),
        size=[0.01, 0, 0],
        rgba=(1, 0, 0, 0.0),
    )
    # Hand camera on top of the palm, looking along the approach axis (+x), up = +z.
    gripper.add_camera(
        name=HAND_CAMERA,
        pos=[0.08, 0, 0.045],
        quat=_mat_quat([(0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0)]),
        fovy=_camera_fovy_deg(HAND_CAMERA_HFOV_RAD, *D455_SIZE_PX),
    )


def add_robot(
    spec: mujoco.MjSpec,
    start: SE2Pose,
    graspable_bodies: list[str],
    leg_collisions: bool = True,
) -> None:
    """Add the mobile manipulator at `start` (and one inactive grasp weld per graspable body).

    Call after the room and objects exist (the welds name their bodies). Everything added is
    named `robot/...`. `leg_collisions` gives the (otherwise visual) legs collision geoms,
    so the robot pushes what it walks into, or is stopped by it, instead of straddling it.
    """
    body = _add_base_and_body(spec, start)
    if leg_collisions:
        _add_leg_collisions(spec, spec.body(BASE_BODY))
    _add_arm(spec, body)
    for name in graspable_bodies:
        spec.add_equality(
            name=grasp_weld_name(name),
            type=mujoco.mjtEq.mjEQ_WELD,
            name1=GRIPPER_BODY,
            name2=name,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            active=False,
        )


def build_arm_model() -> mujoco.MjModel:
    """The arm alone on a fixed body at the origin: the IK model (targets in the body frame).

    Same chain, joint names and TCP site as in `add_robot`, so joint values carry over.
    """
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    body = spec.worldbody.add_body(name=BODY_BODY)
    _add_arm(spec, body)
    return spec.compile()
