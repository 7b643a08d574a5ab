"""The MuJoCo backend: the MJCF of momas.robot.export, position servos, gravity compensated."""

from __future__ import annotations

import math

import numpy as np

from momas.robot.export import EFFECTOR, to_mjcf
from momas.sim.simulated_robot import SimulatedRobot


class MujocoRobot(SimulatedRobot):
    backend = "mujoco"

    def _start(self, values_si: np.ndarray) -> None:
        import mujoco

        self._mujoco = mujoco
        self._sim = mujoco.MjModel.from_xml_string(to_mjcf(self.model, fixed_base_pose=self._base_pose))
        self._data = mujoco.MjData(self._sim)
        self._site = self._sim.site(EFFECTOR).id
        self._data.qpos[:] = values_si
        self._data.ctrl[:] = values_si
        mujoco.mj_forward(self._sim, self._data)

    def _set_targets(self, values_si: np.ndarray) -> None:
        self._data.ctrl[:] = values_si

    def _advance(self, duration_s: float) -> float:
        steps = max(1, math.ceil(duration_s / self._sim.opt.timestep))
        self._mujoco.mj_step(self._sim, self._data, nstep=steps)
        return steps * self._sim.opt.timestep

    def _read(self) -> tuple[np.ndarray, np.ndarray]:
        return self._data.qpos.copy(), self._data.qvel.copy()

    def effector_mm(self) -> tuple[float, float, float]:
        self._mujoco.mj_kinematics(self._sim, self._data)
        x, y, z = self._data.site_xpos[self._site] * 1000.0
        return float(x), float(y), float(z)
