"""A run as a ROS 2 bag (rosbag2, MCAP storage), written with the `rosbags` library (no ROS needed).

Topics, in SI units and ROS frames (REP 103: metres, radians, right-handed, z up):

- /joint_states (sensor_msgs/msg/JointState): the base's planar joints base_x, base_y (m) and
  base_yaw (rad) when the base is mobile, then every arm joint (rad; m if prismatic), as the URDF
  of `momas export-urdf` names them. With a timed trajectory: one message per sample, with the
  velocities; without: one per accepted state (trace row).
- /tf (tf2_msgs/msg/TFMessage): at each /joint_states stamp, the tree of that URDF: world ->
  base_x_link -> base_y_link -> base_link (a mobile base; a fixed one: world -> base_link) -> each
  arm link -> effector.
- /momas/target (geometry_msgs/msg/PointStamped, frame world, m): the round's target, once per
  trace row.
- /momas/acl (std_msgs/msg/String): one JSON object per ACL message, as `momas run --sniff` writes
  them (momas.sniffer.sniff_record).

Time line: stamps start at the run's start (wall clock). With a timed trajectory, stamps follow the
trajectory: state k at start + its waypoint time, and the messages of round k at the time the
robot leaves state k-1 (one microsecond apart, in order), as if the agents decided instantly.
Without one, each state and message has the wall-clock time at which the supervisor recorded it.

The bag is a folder (metadata.yaml and one .mcap file) that appears whole under its name or not at
all: it is written in a temporary folder beside it and renamed at the end.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from momas.errors import InvalidInput
from momas.io_atomic import TEMP_SUFFIX, check_output_path, output_error
from momas.optional import require
from momas.robot.export import BASE_JOINTS, EFFECTOR, MM_TO_M, arm_links
from momas.robot.state_key import base_of, joints_of
from momas.robot.transforms import joint_motion, quaternion_wxyz
from momas.sniffer import message_round, sniff_record

BAG_VERSION = 8  # rosbag2's metadata version 8: ROS 2 Iron and newer read it
NS_PER_S = 1_000_000_000
BASE_COORDINATES = 3  # a state key: (x_mm, y_mm, theta_rad, q1..qn)
ROUND_MESSAGE_SPACING_NS = 1_000  # the messages of one round, 1 us apart, in order
TOPICS = {"/joint_states": "sensor_msgs/msg/JointState", "/tf": "tf2_msgs/msg/TFMessage",
          "/momas/target": "geometry_msgs/msg/PointStamped", "/momas/acl": "std_msgs/msg/String"}


def check_bag_path(path: str | Path) -> None:
    """Refuse, before the run, a bag folder that exists already or cannot be made (InvalidInput)."""
    if Path(path).exists():
        raise InvalidInput("rosbag", f"{path} exists already (a bag is a new folder: remove it or name another)")
    check_output_path("rosbag", path)


@dataclass
class RunRecorder:
    """What a run leaves for its bag: each trace row's wall-clock time (ns since the epoch) and each
    ACL message's record (momas.sniffer.sniff_record) and time. `row` is a TraceLog listener,
    `message` an observer of the run's messages."""

    row_ns: list[int] = field(default_factory=list)
    messages: list[dict] = field(default_factory=list)
    message_ns: list[int] = field(default_factory=list)
    _round: int = 0

    def row(self, _row) -> None:
        self.row_ns.append(time.time_ns())

    def message(self, message) -> None:
        now_ns = time.time_ns()
        self._round = message_round(message, self._round)
        record = sniff_record(message, self._round, now_ns / NS_PER_S)
        self.messages.append(record)
        self.message_ns.append(now_ns)


def write_bag(path: str | Path, task, rows, recorder: RunRecorder, trajectory=None) -> dict:
    """Write the bag of a finished run (trace `rows`: every TraceRow in order) at `path`; returns
    {"path", "storage", "messages": {topic: count}}. InvalidInput("rosbag", "...") if it cannot be written."""
    require("rosbags", "rosbag")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    start_ns = min([*recorder.message_ns[:1], *recorder.row_ns[:1]], default=time.time_ns())
    if trajectory is not None:
        state_ns = [start_ns + round(t * NS_PER_S) for t in trajectory.waypoint_t_s]
        sample_ns = [start_ns + round(t * NS_PER_S) for t in trajectory.t_s]
        keys, velocities = trajectory.keys, trajectory.velocities
        acl_ns = _round_stamps(recorder.messages, state_ns)
    else:
        state_ns = list(recorder.row_ns)
        sample_ns = state_ns
        keys, velocities = np.array([row.state_key for row in rows], dtype=float), None
        acl_ns = list(recorder.message_ns)
    target = Path(path)
    folder = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=TEMP_SUFFIX, dir=target.resolve().parent))
    counts = dict.fromkeys(TOPICS, 0)
    try:
        inner = folder / target.name
        with Writer(inner, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
            topics = {name: writer.add_connection(name, kind, typestore=store) for name, kind in TOPICS.items()}

            def put(topic: str, stamp_ns: int, message) -> None:
                writer.write(topics[topic], stamp_ns, store.serialize_cdr(message, TOPICS[topic]))
                counts[topic] += 1

            builders = _Messages(store, task.model)
            for k, stamp in enumerate(sample_ns):
                key = keys[k]
                put("/joint_states", stamp, builders.joint_state(stamp, key, None if velocities is None else velocities[k]))
                put("/tf", stamp, builders.tf(stamp, key))
            for row, stamp in zip(rows, state_ns):
                put("/momas/target", stamp, builders.point(stamp, row.target_mm or task.target_mm))
            for record, stamp in zip(recorder.messages, acl_ns):
                put("/momas/acl", stamp, builders.string(json.dumps(record, separators=(",", ":"))))
        os.replace(inner, target)
    except OSError as exc:
        raise output_error("rosbag", path, exc) from None
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {"path": str(path), "storage": "mcap", "messages": counts}


def _round_stamps(messages: list[dict], state_ns: list[int]) -> list[int]:
    """Stamps of the ACL messages on a trajectory's time line: round k's at state k-1's time."""
    out, seen = [], {}
    for record in messages:
        r = max(0, min(int(record["round"]) - 1, len(state_ns) - 1))
        index = seen.get(r, 0)
        seen[r] = index + 1
        out.append(state_ns[r] + index * ROUND_MESSAGE_SPACING_NS)
    return out


class _Messages:
    """The ROS messages of one robot (rosbags' typestore classes), SI units."""

    def __init__(self, store, model):
        self.t = store.types
        self.model = model
        self.mobile = model.base.mobile
        self.names = ([name for name, _, _ in BASE_JOINTS] if self.mobile else []) + [s.name for s in model.joints]
        self.scales = np.array(([MM_TO_M, MM_TO_M, 1.0] if self.mobile else [])
                               + [MM_TO_M if s.prismatic else 1.0 for s in model.joints])
        self.links = [(name if spec is not None else None, fixed, frame.joint, spec)
                      for (name, fixed, spec), frame in zip(arm_links(model), model.frames)]

    def header(self, stamp_ns: int, frame: str):
        stamp = self.t["builtin_interfaces/msg/Time"](sec=stamp_ns // NS_PER_S, nanosec=stamp_ns % NS_PER_S)
        return self.t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def joint_state(self, stamp_ns: int, key: np.ndarray, velocity: np.ndarray | None):
        values = key if self.mobile else joints_of(key)
        rates = np.empty(0) if velocity is None else (velocity if self.mobile else joints_of(velocity)) * self.scales
        return self.t["sensor_msgs/msg/JointState"](header=self.header(stamp_ns, ""), name=list(self.names),
                                                    position=np.asarray(values, dtype=float) * self.scales,
                                                    velocity=np.asarray(rates, dtype=float), effort=np.empty(0))

    def transform(self, stamp_ns: int, parent: str, child: str, matrix: np.ndarray):
        x, y, z = (float(v) * MM_TO_M for v in matrix[:3, 3])
        w, qx, qy, qz = quaternion_wxyz(matrix)
        return self.t["geometry_msgs/msg/TransformStamped"](
            header=self.header(stamp_ns, parent), child_frame_id=child,
            transform=self.t["geometry_msgs/msg/Transform"](
                translation=self.t["geometry_msgs/msg/Vector3"](x=x, y=y, z=z),
                rotation=self.t["geometry_msgs/msg/Quaternion"](x=float(qx), y=float(qy), z=float(qz), w=float(w))))

    def tf(self, stamp_ns: int, key: np.ndarray):
        x_mm, y_mm, theta = (float(v) for v in base_of(key))
        if self.mobile:
            chain = [("world", "base_x_link", _pose(x_mm, 0.0, 0.0)), ("base_x_link", "base_y_link", _pose(0.0, y_mm, 0.0)),
                     ("base_y_link", "base_link", _pose(0.0, 0.0, theta))]
        else:
            chain = [("world", "base_link", _pose(x_mm, y_mm, theta))]
        parent = "base_link"
        for name, fixed, joint, spec in self.links:
            child = EFFECTOR if name is None else f"{name}_link"
            motion = np.eye(4) if spec is None else joint_motion(spec.prismatic, float(key[BASE_COORDINATES + joint]))
            chain.append((parent, child, fixed @ motion))
            parent = child
        return self.t["tf2_msgs/msg/TFMessage"](transforms=[self.transform(stamp_ns, p, c, m) for p, c, m in chain])

    def point(self, stamp_ns: int, target_mm):
        x, y, z = (float(v) * MM_TO_M for v in target_mm)
        return self.t["geometry_msgs/msg/PointStamped"](header=self.header(stamp_ns, "world"),
                                                        point=self.t["geometry_msgs/msg/Point"](x=x, y=y, z=z))

    def string(self, text: str):
        return self.t["std_msgs/msg/String"](data=text)


def _pose(x_mm: float, y_mm: float, theta_rad: float) -> np.ndarray:
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return np.array([[c, -s, 0.0, x_mm], [s, c, 0.0, y_mm], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
