"""The robot command service: commands and their feedback (the SDK polls it)."""

from __future__ import annotations

import grpc
from bosdyn.api import header_pb2, robot_command_pb2, robot_command_service_pb2_grpc
from bosdyn.client.server_util import ResponseContext

from curiousbot.robots.spot_emulator.robot import EmulatedSpot


class RobotCommandServicer(robot_command_service_pb2_grpc.RobotCommandServiceServicer):
    def __init__(self, spot: EmulatedSpot) -> None:
        self._spot = spot

    def RobotCommand(
        self, request: robot_command_pb2.RobotCommandRequest, context: grpc.ServicerContext
    ) -> robot_command_pb2.RobotCommandResponse:
        response = robot_command_pb2.RobotCommandResponse()
        with ResponseContext(response, request):
            status, message, command_id, use = self._spot.command(request.command, request.lease)
            response.lease_use_result.CopyFrom(use)
            response.status = status
            response.message = message
            response.robot_command_id = command_id
        return response

    def RobotCommandFeedback(
        self, request: robot_command_pb2.RobotCommandFeedbackRequest, context: grpc.ServicerContext
    ) -> robot_command_pb2.RobotCommandFeedbackResponse:
        response = robot_command_pb2.RobotCommandFeedbackResponse()
        with ResponseContext(response, request):
            feedback = self._spot.feedback(request.robot_command_id)
            if feedback is None:
                response.header.error.code = header_pb2.CommonError.CODE_INVALID_REQUEST
                response.header.error.message = f"no command {request.robot_command_id}"
            else:
                response.feedback.CopyFrom(feedback)
        return response
