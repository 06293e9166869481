"""Grasp detection from finger-pad contacts, and the runtime weld that holds the object.

Friction grasps in a rigid-body simulator slip and jitter under the large forces of
pulling a door. So, as the issue allows, a grasp holds through a weld: each graspable body
has an inactive weld to the gripper (made by `add_robot`); when both finger pads touch the
same body (or a flex vertex of it), that weld is activated at the current relative pose.
Nothing is welded unless the fingers really touch it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from curiousbot.sim.robot_model import GRIPPER_BODY, LEFT_PAD_GEOM, PREFIX, RIGHT_PAD_GEOM

FLEX_GRASP_RADIUS_M = 0.06  # a cloth counts as grasped at its vertex if touched this close


class GraspWelds:
    """The pre-made grasp welds of one compiled world, looked up by body."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.gripper_body = model.body(GRIPPER_BODY).id
        self.pad_geoms = (model.geom(LEFT_PAD_GEOM).id, model.geom(RIGHT_PAD_GEOM).id)
        self.weld_by_body: dict[int, int] = {}
        for eq_id in range(model.neq):
            name = model.equality(eq_id).name
            if (
                name.startswith(PREFIX + "grasp/")
                and model.eq_type[eq_id] == mujoco.mjtEq.mjEQ_WELD
            ):
                self.weld_by_body[int(model.eq_obj2id[eq_id])] = eq_id
        self._flex_graspable: list[int | None] = []
        for flex in range(model.nflex):
            adr, num = model.flex_vertadr[flex], model.flex_vertnum[flex]
            bodies = [int(b) for b in model.flex_vertbodyid[adr : adr + num]]
            graspable = [b for b in bodies if b in self.weld_by_body]
            self._flex_graspable.append(graspable[0] if graspable else None)
        robot_root = model.body("robot/base").id
        self._robot_bodies = {b for b in range(model.nbody) if _has_ancestor(model, b, robot_root)}

    def pad_contact_bodies(self, data: mujoco.MjData) -> tuple[set[int], set[int]]:
        """Non-robot bodies touched by the left and by the right finger pad."""
        touched: tuple[set[int], set[int]] = (set(), set())
        for i in range(data.ncon):
            contact = data.contact[i]
            for side in (0, 1):
                if contact.geom[side] in self.pad_geoms:
                    pad = self.pad_geoms.index(int(contact.geom[side]))
                    other = self._contact_body(data, contact, 1 - side)
                    if other >= 0 and other not in self._robot_bodies:
                        touched[pad].add(other)
        return touched

    def _contact_body(self, data: mujoco.MjData, contact: mujoco.MjContact, side: int) -> int:
        geom = int(contact.geom[side])
        if geom >= 0:
            return int(self.model.geom_bodyid[geom])
        flex = int(contact.flex[side])
        if flex < 0:
            return -1
        # A flex (cloth) is one object: touching it near its graspable vertex counts as
        # touching that vertex (the pads touch neighboring elements as often as the vertex).
        graspable = self._flex_graspable[flex]
        if graspable is not None:
            distance = float(np.linalg.norm(data.xpos[graspable] - contact.pos))
            if distance < FLEX_GRASP_RADIUS_M:
                return graspable
        m = self.model
        vertex = int(contact.vert[side])
        if vertex < 0 and contact.elem[side] >= 0:
            dim = int(m.flex_dim[flex])
            vertex = int(m.flex_elem[m.flex_elemdataadr[flex] + contact.elem[side] * (dim + 1)])
        if vertex < 0:
            return -1
        return int(m.flex_vertbodyid[m.flex_vertadr[flex] + vertex])

    def graspable_ancestor(self, body: int) -> int | None:
        """The nearest body at or above `body` that has a grasp weld, if any."""
        while body > 0:
            if body in self.weld_by_body:
                return body
            body = int(self.model.body_parentid[body])
        return None

    def activate(self, data: mujoco.MjData, body: int) -> int:
        """Weld `body` to the gripper at their current relative pose; returns the weld id."""
        eq_id = self.weld_by_body[body]
        world_T_gripper = _body_pose(data, self.gripper_body)
        world_T_body = _body_pose(data, body)
        gripper_T_body = np.linalg.inv(world_T_gripper) @ world_T_body
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, gripper_T_body[:3, :3].flatten())
        self.model.eq_data[eq_id, 0:3] = 0.0  # anchor at the object's origin
        self.model.eq_data[eq_id, 3:6] = gripper_T_body[:3, 3]
        self.model.eq_data[eq_id, 6:10] = quat
        data.eq_active[eq_id] = 1
        return eq_id

    def release_all(self, data: mujoco.MjData) -> None:
        for eq_id in self.weld_by_body.values():
            data.eq_active[eq_id] = 0

    def active_body(self, data: mujoco.MjData) -> int | None:
        """The body currently welded to the gripper, if any."""
        for body, eq_id in self.weld_by_body.items():
            if data.eq_active[eq_id]:
                return body
        return None


def _body_pose(data: mujoco.MjData, body: int) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = data.xmat[body].reshape(3, 3)
    pose[:3, 3] = data.xpos[body]
    return pose


def _has_ancestor(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return False
