"""The robot state service: power, E-stop, behaviour, gripper and the frame tree.

The transforms snapshot is rooted at `body`, as on Spot: `odom` and `vision` (the same
frame here) and `flat_body` hang from it, and so does `hand`, Spot's hand frame (see
`curiousbot.robots.spot.frames`). `manipulator_state` is filled, so the SDK's
`has_arm()` answers True.
"""

from __future__ import annotations

import math

import grpc
import numpy as np
from bosdyn.api import geometry_pb2, robot_state_pb2, robot_state_service_pb2_grpc
from bosdyn.client.frame_helpers import (
    BODY_FRAME_NAME,
    GRAV_ALIGNED_BODY_FRAME_NAME,
    HAND_FRAME_NAME,
    ODOM_FRAME_NAME,
    VISION_FRAME_NAME,
    add_edge_to_tree,
)
from bosdyn.client.server_util import ResponseContext
from bosdyn.util import now_timestamp, seconds_to_timestamp

from curiousbot.robots.base import Matrix4
from curiousbot.robots.spot.frames import hand_T_gripper, proto_from_matrix
from curiousbot.robots.spot_emulator.robot import EmulatedSpot, Power
from curiousbot.robots.spot_emulator.sim_worker import SimSnapshot
from curiousbot.sim.robot_model import FINGER_MAX_M, SIT_DROP_M

STATE = robot_state_pb2.PowerState
BEHAVIOR = robot_state_pb2.BehaviorState
MANIPULATOR = robot_state_pb2.ManipulatorState


def body_frame_tree(odom_T_body: Matrix4) -> dict[str, geometry_pb2.FrameTreeSnapshot.ParentEdge]:
    """Edges of a snapshot rooted at `body`: odom, vision and flat_body under it."""
    edges: dict[str, geometry_pb2.FrameTreeSnapshot.ParentEdge] = {}
    edges[BODY_FRAME_NAME] = geometry_pb2.FrameTreeSnapshot.ParentEdge()
    body_T_odom = proto_from_matrix(np.linalg.inv(odom_T_body))
    add_edge_to_tree(edges, body_T_odom, BODY_FRAME_NAME, ODOM_FRAME_NAME)
    add_edge_to_tree(edges, body_T_odom, BODY_FRAME_NAME, VISION_FRAME_NAME)
    yaw = math.atan2(odom_T_body[1, 0], odom_T_body[0, 0])
    odom_T_flat = np.eye(4)
    odom_T_flat[:2, :2] = [[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]]
    odom_T_flat[:3, 3] = odom_T_body[:3, 3]
    body_T_flat = proto_from_matrix(np.linalg.inv(odom_T_body) @ odom_T_flat)
    add_edge_to_tree(edges, body_T_flat, BODY_FRAME_NAME, GRAV_ALIGNED_BODY_FRAME_NAME)
    return edges


def robot_state(spot: EmulatedSpot, snapshot: SimSnapshot) -> robot_state_pb2.RobotState:
    state = robot_state_pb2.RobotState()
    stamp = seconds_to_timestamp(snapshot.wall_time_s)
    power = spot.power_state()
    state.power_state.timestamp.CopyFrom(stamp)
    state.power_state.motor_power_state = {
        Power.OFF: STATE.MOTOR_POWER_STATE_OFF,
        Power.POWERING_ON: STATE.MOTOR_POWER_STATE_POWERING_ON,
        Power.ON: STATE.MOTOR_POWER_STATE_ON,
    }[power]
    state.power_state.shore_power_state = STATE.SHORE_POWER_STATE_OFF
    state.power_state.robot_power_state = STATE.ROBOT_POWER_STATE_ON
    state.power_state.locomotion_charge_percentage.value = 100.0
    reason = spot.estop.engaged()
    estop = state.estop_states.add(
        name="software_estop",
        type=robot_state_pb2.EStopState.TYPE_SOFTWARE,
        state=(
            robot_state_pb2.EStopState.STATE_ESTOPPED
            if reason
            else robot_state_pb2.EStopState.STATE_NOT_ESTOPPED
        ),
        state_description=reason,
    )
    estop.timestamp.CopyFrom(stamp)

    kinematic = state.kinematic_state
    kinematic.acquisition_timestamp.CopyFrom(stamp)
    edges = body_frame_tree(snapshot.odom_T_body)
    body_T_hand = (
        np.linalg.inv(snapshot.odom_T_body)
        @ snapshot.odom_T_gripper
        @ np.linalg.inv(hand_T_gripper())
    )
    add_edge_to_tree(edges, proto_from_matrix(body_T_hand), BODY_FRAME_NAME, HAND_FRAME_NAME)
    for child, edge in edges.items():
        kinematic.transforms_snapshot.child_to_parent_edge_map[child].CopyFrom(edge)
    vx, vy, wz = snapshot.body_velocity_odom
    kinematic.velocity_of_body_in_odom.linear.x = vx
    kinematic.velocity_of_body_in_odom.linear.y = vy
    kinematic.velocity_of_body_in_odom.angular.z = wz
    kinematic.velocity_of_body_in_vision.CopyFrom(kinematic.velocity_of_body_in_odom)

    if not spot.has_arm:
        return _behavior(state, spot, power, snapshot)
    manipulator = state.manipulator_state
    manipulator.gripper_open_percentage = 100.0 * snapshot.gripper_width_m / (2 * FINGER_MAX_M)
    manipulator.is_gripper_holding_item = spot.holding()
    manipulator.stow_state = (
        MANIPULATOR.STOWSTATE_STOWED if spot.stowed() else MANIPULATOR.STOWSTATE_DEPLOYED
    )
    manipulator.carry_state = MANIPULATOR.CARRY_STATE_CARRIABLE_AND_STOWABLE
    return _behavior(state, spot, power, snapshot)


def _behavior(
    state: robot_state_pb2.RobotState, spot: EmulatedSpot, power: Power, snapshot: SimSnapshot
) -> robot_state_pb2.RobotState:
    sitting = snapshot.body_height_m < -SIT_DROP_M / 2.0
    if power is not Power.ON:
        state.behavior_state.state = BEHAVIOR.STATE_NOT_READY
    elif spot.moving():
        state.behavior_state.state = BEHAVIOR.STATE_STEPPING
    else:
        state.behavior_state.state = (
            BEHAVIOR.STATE_NOT_READY if sitting else BEHAVIOR.STATE_STANDING
        )
    return state


class RobotStateServicer(robot_state_service_pb2_grpc.RobotStateServiceServicer):
    def __init__(self, spot: EmulatedSpot) -> None:
        self._spot = spot

    def GetRobotState(
        self, request: robot_state_pb2.RobotStateRequest, context: grpc.ServicerContext
    ) -> robot_state_pb2.RobotStateResponse:
        response = robot_state_pb2.RobotStateResponse()
        with ResponseContext(response, request):
            response.robot_state.CopyFrom(robot_state(self._spot, self._spot.worker.snapshot()))
            response.header.response_timestamp.CopyFrom(now_timestamp())
        return response
