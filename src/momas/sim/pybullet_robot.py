"""The PyBullet backend: the URDF of momas.robot.export, position-controlled motors, no gravity.

PyBullet's POSITION_CONTROL motors are velocity constraints with a force limit, solved with the
rest of the dynamics each step (240 Hz). Under gravity they sag by about g dt^2 / gain (3e-4 rad at
240 Hz, gain 0.3), far above any useful settle tolerance, and PyBullet has no gravity compensation:
this backend runs without gravity (MuJoCo's compensates it). The effector is read from the link
frame (getLinkState's worldLinkFramePosition).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from momas.robot.export import EFFECTOR, to_urdf
from momas.sim.simulated_robot import SimulatedRobot

TIMESTEP_S = 1.0 / 240.0
MOTOR_FORCE = 1e5  # N m or N: far above what the links need
POSITION_GAIN = 1.0
SOLVER_ITERATIONS = 500


class PyBulletRobot(SimulatedRobot):
    backend = "pybullet"
    settle_position_tol = 2e-5  # its constraint solver leaves residuals of ~1e-5 after base moves

    def _start(self, values_si: np.ndarray) -> None:
        import pybullet

        self._pb = pybullet
        self._client = pybullet.connect(pybullet.DIRECT)
        pybullet.setGravity(0, 0, 0, physicsClientId=self._client)
        pybullet.setPhysicsEngineParameter(fixedTimeStep=TIMESTEP_S, numSolverIterations=SOLVER_ITERATIONS,
                                           physicsClientId=self._client)
        x_mm, y_mm, theta = (0.0, 0.0, 0.0) if self.model.base.mobile else self._base_pose
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "robot.urdf"
            path.write_text(to_urdf(self.model))
            self._body = pybullet.loadURDF(
                str(path), basePosition=(x_mm / 1000.0, y_mm / 1000.0, 0.0),
                baseOrientation=pybullet.getQuaternionFromEuler((0.0, 0.0, theta)),
                useFixedBase=True, physicsClientId=self._client)
        infos = [pybullet.getJointInfo(self._body, j, physicsClientId=self._client)
                 for j in range(pybullet.getNumJoints(self._body, physicsClientId=self._client))]
        self._joints = [info[0] for info in infos if info[2] != pybullet.JOINT_FIXED]
        self._effector = next(info[0] for info in infos if info[12].decode() == EFFECTOR)
        for j, value in zip(self._joints, values_si):
            pybullet.resetJointState(self._body, j, float(value), 0.0, physicsClientId=self._client)
        self._set_targets(values_si)

    def _set_targets(self, values_si: np.ndarray) -> None:
        n = len(self._joints)
        self._pb.setJointMotorControlArray(
            self._body, self._joints, self._pb.POSITION_CONTROL, targetPositions=[float(v) for v in values_si],
            forces=[MOTOR_FORCE] * n, positionGains=[POSITION_GAIN] * n, physicsClientId=self._client)

    def _advance(self, duration_s: float) -> float:
        steps = max(1, math.ceil(duration_s / TIMESTEP_S))
        for _ in range(steps):
            self._pb.stepSimulation(physicsClientId=self._client)
        return steps * TIMESTEP_S

    def _read(self) -> tuple[np.ndarray, np.ndarray]:
        states = self._pb.getJointStates(self._body, self._joints, physicsClientId=self._client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def effector_mm(self) -> tuple[float, float, float]:
        state = self._pb.getLinkState(self._body, self._effector, computeForwardKinematics=True,
                                      physicsClientId=self._client)
        x, y, z = (v * 1000.0 for v in state[4])
        return float(x), float(y), float(z)

    def close(self) -> None:
        if self._pb.isConnected(physicsClientId=self._client):
            self._pb.disconnect(physicsClientId=self._client)
