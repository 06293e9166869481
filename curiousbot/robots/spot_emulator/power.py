"""The power service: motors on (refused while the E-stop is engaged) and off."""

from __future__ import annotations

import grpc
from bosdyn.api import power_pb2, power_service_pb2_grpc
from bosdyn.client.server_util import ResponseContext

from curiousbot.robots.spot_emulator.robot import EmulatedSpot


class PowerServicer(power_service_pb2_grpc.PowerServiceServicer):
    def __init__(self, spot: EmulatedSpot) -> None:
        self._spot = spot

    def PowerCommand(
        self, request: power_pb2.PowerCommandRequest, context: grpc.ServicerContext
    ) -> power_pb2.PowerCommandResponse:
        response = power_pb2.PowerCommandResponse()
        with ResponseContext(response, request):
            status, command_id, use = self._spot.power_command(request.request, request.lease)
            response.lease_use_result.CopyFrom(use)
            response.status = status
            response.power_command_id = command_id
        return response

    def PowerCommandFeedback(
        self, request: power_pb2.PowerCommandFeedbackRequest, context: grpc.ServicerContext
    ) -> power_pb2.PowerCommandFeedbackResponse:
        response = power_pb2.PowerCommandFeedbackResponse()
        with ResponseContext(response, request):
            response.status = self._spot.power_feedback(request.power_command_id)
        return response
