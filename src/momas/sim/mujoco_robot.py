"""The MuJoCo backend: the MJCF of momas.robot.export, position servos, gravity compensated."""

from __future__ import annotations

import math

import numpy as np

from momas.robot.export import EFFECTOR, to_mjcf
from momas.robot.kinematics import effector_poses
from momas.robot.state_key import base_of
from momas.sim.simulated_robot import MM_TO_M, SimulatedRobot


HOLD_AFTER_S = 1.0  # simulated seconds the last setpoint is held after a trajectory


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


def track_trajectory(trajectory) -> dict:
    """Execute a timed trajectory (momas.robot.timed_trajectory) in MuJoCo, in simulated real time:
    at every physics step the position servos' setpoints are the trajectory's state at that time
    (linear between its samples); at every sample the effector the simulator computes is compared
    with the effector of the commanded state (forward kinematics). Returns the tracking error
    (max and RMS over the samples, mm, world frame), the error once the last setpoint has been held
    for HOLD_AFTER_S (mm) and the simulated time of the trajectory (s)."""
    import mujoco

    model = trajectory.model
    mobile = model.base.mobile
    first = trajectory.keys[0]
    sim = mujoco.MjModel.from_xml_string(to_mjcf(model, fixed_base_pose=tuple(base_of(first))))
    data = mujoco.MjData(sim)
    site = sim.site(EFFECTOR).id
    scales = np.array(([MM_TO_M, MM_TO_M, 1.0] if mobile else []) + [MM_TO_M if s.prismatic else 1.0 for s in model.joints])
    commanded = (trajectory.keys if mobile else trajectory.keys[:, 3:]) * scales
    data.qpos[:] = commanded[0]
    data.ctrl[:] = commanded[0]
    mujoco.mj_forward(sim, data)
    dt = sim.opt.timestep
    steps = math.ceil(trajectory.duration_s / dt - 0.5)
    step_times = dt * np.arange(1, steps + 1)
    setpoints = np.column_stack([np.interp(step_times, trajectory.t_s, column) for column in commanded.T])
    # The samples measured after each physics step: sample k once the simulated time reaches it.
    measure_after = np.searchsorted(step_times, trajectory.t_s - dt / 2)
    expected = effector_poses(model, trajectory.keys[:, :3], trajectory.keys[:, 3:])[:, :3, 3]
    errors = np.empty(len(trajectory.t_s))
    k = 0
    while k < len(errors) and measure_after[k] == 0:
        errors[k] = _site_error_mm(mujoco, sim, data, site, expected[k])
        k += 1
    for step in range(steps):
        data.ctrl[:] = setpoints[step]
        mujoco.mj_step(sim, data)
        while k < len(errors) and measure_after[k] <= step + 1:
            errors[k] = _site_error_mm(mujoco, sim, data, site, expected[k])
            k += 1
    values = errors[:k]
    mujoco.mj_step(sim, data, nstep=math.ceil(HOLD_AFTER_S / dt))  # the last setpoint held: the servos settle
    final_mm = _site_error_mm(mujoco, sim, data, site, expected[-1])
    return {"backend": "mujoco", "tracking_error_mm": {"max": float(values.max()), "rms": float(np.sqrt(np.mean(values ** 2)))},
            "final_error_mm": final_mm, "hold_after_s": HOLD_AFTER_S, "samples": len(values), "simulated_time_s": float(steps * dt), "timestep_s": dt,
            "servo": "position actuators (kp per unit of joint value, critically damped), setpoints linear between samples"}


def _site_error_mm(mujoco, sim, data, site: int, expected_mm: np.ndarray) -> float:
    mujoco.mj_kinematics(sim, data)
    return float(np.linalg.norm(data.site_xpos[site] * 1000.0 - expected_mm))
