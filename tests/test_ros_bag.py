"""ROS 2 bags of runs (momas.ros_bag, momas run --rosbag), read back with the rosbags library and
checked against the trace file and the sniff file of the same run: types, counts, stamps, values
(SI units, REP 103). The /tf tree is composed here with scipy's rotations, independently of momas."""

import csv
import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from momas.api import TaskRequest, resolve, run_task
from momas.control.trace_log import TraceLog
from momas.ros_bag import TOPICS, RunRecorder, check_bag_path, write_bag
from momas.errors import InvalidInput
from momas.sniffer import SniffLog, read_sniff
from momas.trace import TraceFile

NS = 1_000_000_000


def read_bag(path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    out = {topic: [] for topic in TOPICS}
    with Reader(path) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        for connection, stamp, raw in reader.messages():
            out[connection.topic].append((stamp, store.deserialize_cdr(raw, connection.msgtype)))
    return out


def read_trace(path):
    with open(path) as f:
        rows = list(csv.reader(f, delimiter="\t"))
    return rows[0], [[float(v) for v in row] for row in rows[1:]]


def stamp_ns(header) -> int:
    return header.stamp.sec * NS + header.stamp.nanosec


def effector_from_tf(message) -> np.ndarray:
    """Compose world -> ... -> effector from one TFMessage (metres)."""
    parent_of = {t.child_frame_id: t for t in message.transforms}
    frame, chain = "effector", []
    while frame != "world":
        t = parent_of[frame]
        chain.append(t)
        frame = t.header.frame_id
    pose = np.eye(4)
    for t in reversed(chain):
        r = t.transform.rotation
        step = np.eye(4)
        step[:3, :3] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
        step[:3, 3] = [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z]
        pose = pose @ step
    return pose[:3, 3]


def check_bag(bag, trace_path, sniff_path, trajectory=None) -> None:
    """Everything a bag must say about the run of `trace_path` and `sniff_path` (and its timed trajectory)."""
    topics = read_bag(bag)
    header, rows = read_trace(trace_path)
    records = read_sniff(sniff_path)
    n = header.index("X_Base") - 1
    joints, targets, acl, tfs = topics["/joint_states"], topics["/momas/target"], topics["/momas/acl"], topics["/tf"]
    samples = len(rows) if trajectory is None else len(trajectory["t_s"])
    assert len(joints) == len(tfs) == samples and len(targets) == len(rows) and len(acl) == len(records)
    stamps = [stamp for stamp, _ in joints]
    assert stamps == [stamp_ns(m.header) for _, m in joints] == [stamp_ns(m.transforms[0].header) for _, m in tfs]
    assert all(b >= a for a, b in zip(stamps, stamps[1:]))
    start = stamps[0]
    first = joints[0][1]
    assert list(first.name[:3]) == ["base_x", "base_y", "base_yaw"] and len(first.name) == 3 + n
    if trajectory is None:
        for (_, m), (_, tf), row in zip(joints, tfs, rows):
            q_deg, base = row[1:1 + n], row[1 + n:4 + n]
            assert m.position == pytest.approx([base[0] / 1e3, base[1] / 1e3, math.radians(base[2]),
                                                *map(math.radians, q_deg)], abs=1e-12)
            assert effector_from_tf(tf) == pytest.approx(np.array(row[4 + n:7 + n]) / 1e3, abs=1e-9)
    else:
        assert [(s - start) / NS for s in stamps] == pytest.approx(trajectory["t_s"], abs=1e-9)
        b = trajectory["base"]
        for k in (0, samples // 3, samples // 2, samples - 1):
            m = joints[k][1]
            assert m.position == pytest.approx([b["x_mm"][k] / 1e3, b["y_mm"][k] / 1e3, math.radians(b["theta_deg"][k]),
                                                *map(math.radians, trajectory["q"][k])], abs=1e-12)
            assert m.velocity[3:] == pytest.approx([math.radians(v) for v in trajectory["qd"][k]], abs=1e-12)
        assert [(s - start) / NS for s, _ in targets] == pytest.approx(trajectory["waypoint_t_s"], abs=1e-9)
        assert effector_from_tf(tfs[-1][1]) == pytest.approx(np.array(rows[-1][4 + n:7 + n]) / 1e3, abs=1e-9)
    for stamp, m in targets:
        assert m.header.frame_id == "world" and stamp == stamp_ns(m.header)
    for (stamp, m), record in zip(acl, records):
        sent = json.loads(m.data)
        assert {k: v for k, v in sent.items() if k != "t_s"} == {k: v for k, v in record.items() if k != "t_s"}
    assert all(b >= a for (a, _), (b, _) in zip(acl, acl[1:]))


def test_untimed_bag_matches_trace_and_sniff(tmp_path):
    task = resolve(TaskRequest(scenario=3, max_rounds=40))
    recorder = RunRecorder()
    trace_file = TraceFile(tmp_path / "t.tsv", task)
    trace = TraceLog(listeners=[trace_file, recorder.row])
    sniff = SniffLog(tmp_path / "s.jsonl")
    run_task(task, observer=lambda message: (sniff(message), recorder.message(message)), trace=trace)
    sniff.close()
    trace_file.commit()
    summary = write_bag(tmp_path / "bag", task, trace.rows, recorder)
    assert summary["messages"]["/momas/target"] == len(trace.rows)
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == ["bag.mcap", "metadata.yaml"]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary folder left
    check_bag(tmp_path / "bag", tmp_path / "t.tsv", tmp_path / "s.jsonl")
    target = read_bag(tmp_path / "bag")["/momas/target"][0][1].point
    assert [target.x, target.y, target.z] == pytest.approx([v / 1e3 for v in task.target_mm])
    with pytest.raises(InvalidInput, match="rosbag: .* exists already"):
        check_bag_path(tmp_path / "bag")
