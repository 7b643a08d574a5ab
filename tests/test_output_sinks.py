"""Output sinks (momas.outputs): each sink attached through `run_task(outputs=...)` (and `momas.run`)
writes what `momas run --trace/--sniff/--timed-trajectory/--rosbag --json` writes for the same task;
the bag is read back with the rosbags library. A sink's keys reach the one JSON builder; a failed
output leaves no other output behind."""

from __future__ import annotations

import json

import pytest

from conftest import momas_in_process
from momas.api import TaskRequest, resolve, run_task
from momas.errors import InvalidInput
from momas.outputs import (OutputSink, ResultJsonSink, RosBagSink, SniffSink, TimedTrajectorySink, TraceSink,
                           motion_sinks)
from momas.result import result_json
from momas.ros_bag import TOPICS
from momas.schema import DEFAULT_STEP_POLICY

TASK = {"scenario": 2, "max_rounds": 60, "steps": (3.0, 20.0, 3.0)}
CLI_TASK = ["--scenario", "2", "--max-rounds", "60", "--steps", "3,20,3"]
RANDOM_PER_RUN = ("t_s", "conversation_id")  # a sniff record's wall-clock time, the task's random conversation id


def sniff_records(path) -> list[dict]:
    """The sniff file's records without what differs between two runs of one task."""
    return [{k: v for k, v in json.loads(line).items() if k not in RANDOM_PER_RUN}
            for line in path.read_text().splitlines()]


def bag_contents(folder) -> dict:
    """The bag read with rosbags: per topic, (stamp from the bag's first stamp, message) with what a
    run cannot repeat (the ACL records' time and conversation id) left out."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {}
    with Reader(folder) as reader:
        start = reader.start_time
        for connection, stamp, raw in reader.messages():
            message = store.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == "/joint_states":
                value = (list(message.name), message.position.tolist(), message.velocity.tolist())
            elif connection.topic == "/momas/acl":
                value = {k: v for k, v in json.loads(message.data).items() if k not in RANDOM_PER_RUN}
            elif connection.topic == "/momas/target":
                value = (message.point.x, message.point.y, message.point.z)
            else:
                value = [(t.child_frame_id, t.transform.translation.x, t.transform.rotation.w) for t in message.transforms]
            out.setdefault(connection.topic, []).append((stamp - start, value))
    return out


@pytest.fixture(scope="module")
def cli_outputs(tmp_path_factory):
    """What `momas run` writes for TASK with every output, and its JSON."""
    folder = tmp_path_factory.mktemp("cli")
    done = momas_in_process("run", *CLI_TASK, "--json", "--trace", str(folder / "t.tsv"), "--sniff",
                            str(folder / "s.jsonl"), "--timed-trajectory", str(folder / "t.json"),
                            "--rosbag", str(folder / "bag"))
    assert done.returncode == 0, done.stderr
    return folder, json.loads(done.stdout)


def test_each_sink_writes_what_the_command_line_writes(cli_outputs, tmp_path, capsys):
    cli, cli_json = cli_outputs
    timed = TimedTrajectorySink(tmp_path / "t.json")
    json_sink = ResultJsonSink()
    result = run_task(TaskRequest(**TASK), outputs=[timed, RosBagSink(tmp_path / "bag", timed),
                                                    TraceSink(tmp_path / "t.tsv"), SniffSink(tmp_path / "s.jsonl"),
                                                    json_sink])
    assert (tmp_path / "t.tsv").read_bytes() == (cli / "t.tsv").read_bytes()
    assert (tmp_path / "t.json").read_bytes() == (cli / "t.json").read_bytes()
    assert sniff_records(tmp_path / "s.jsonl") == sniff_records(cli / "s.jsonl")
    bag = bag_contents(tmp_path / "bag")
    assert bag == bag_contents(cli / "bag") and set(bag) == set(TOPICS) and len(bag["/joint_states"]) > len(bag["/momas/target"])
    printed = json.loads(capsys.readouterr().out)  # the result JSON sink: one line on stdout
    assert printed == json.loads(json.dumps(result_json(result))) == json_sink.data
    for data in (printed, cli_json):
        data["timed_trajectory"].pop("path")
        data["rosbag"].pop("path")
    assert printed == cli_json


def test_the_facade_and_the_sweep_attach_the_trace_the_same_way(cli_outputs, tmp_path):
    import momas
    from momas.experiments.runs import RunSpec, execute_run

    cli, _ = cli_outputs
    result = momas.run(**TASK, outputs=[TraceSink(tmp_path / "t.tsv"), TimedTrajectorySink(tmp_path / "t.json")])
    assert (tmp_path / "t.tsv").read_bytes() == (cli / "t.tsv").read_bytes()
    assert result.to_json()["timed_trajectory"]["samples"] == len(json.loads((cli / "t.json").read_text())["t_s"])
    kept = TraceSink()  # no path: the text, as a sweep's worker keeps it
    run_task(TaskRequest(**TASK), outputs=[kept])
    assert kept.text == (cli / "t.tsv").read_text()
    spec = RunSpec(target_id="s2", scenario=2, target_mm=None, steps=(3.0, 20.0, 3.0), fault="none",
                   max_rounds=60, step_policy=DEFAULT_STEP_POLICY)  # a sweep's run: the thesis's footsteps unless told
    assert execute_run(spec)[1] == (cli / "t.tsv").read_text()


class Counting(OutputSink):
    """A sink of this test: counts the rows and messages it sees, reports them in the result JSON."""

    field = "counting"

    def __init__(self):
        self.rows, self.messages = 0, 0
        self.on_row, self.on_message = self._row, self._message
        self.committed = self.discarded = False

    def _row(self, _row):
        self.rows += 1

    def _message(self, _message):
        self.messages += 1

    def finish(self, result):
        return {"counting": {"rows": self.rows, "messages": self.messages}}

    def commit(self):
        self.committed = True

    def discard(self):
        self.discarded = True


def test_a_new_sink_sees_every_row_and_message_and_its_keys_reach_the_result_json(cli_outputs):
    cli, _ = cli_outputs
    sink = Counting()
    data = result_json(run_task(TaskRequest(**TASK), outputs=[sink]))
    rows = len((cli / "t.tsv").read_text().splitlines()) - 1  # the header
    messages = len((cli / "s.jsonl").read_text().splitlines())
    assert data["counting"] == {"rows": rows, "messages": messages} and sink.committed and not sink.discarded
    assert list(data)[-1] == "counting"  # after the result's own keys, as `momas run --json` puts them


class Failing(OutputSink):
    def finish(self, result):
        raise InvalidInput("failing", "this output cannot be made")


def test_an_output_that_fails_leaves_no_other_output(tmp_path):
    counting = Counting()
    with pytest.raises(InvalidInput, match="failing"):
        run_task(TaskRequest(**TASK), outputs=[TraceSink(tmp_path / "t.tsv"), SniffSink(tmp_path / "s.jsonl"),
                                               counting, Failing()])
    assert list(tmp_path.iterdir()) == [] and counting.discarded and not counting.committed


def test_a_refused_output_is_refused_before_the_run_and_leaves_nothing(tmp_path):
    (tmp_path / "bag").mkdir()
    counting = Counting()
    with pytest.raises(InvalidInput, match="rosbag: .* exists already"):
        run_task(TaskRequest(**TASK), outputs=[TraceSink(tmp_path / "t.tsv"), counting, RosBagSink(tmp_path / "bag")])
    assert [p.name for p in tmp_path.iterdir()] == ["bag"] and counting.rows == 0 and counting.discarded
    with pytest.raises(InvalidInput, match="sample_hz: only with"):
        motion_sinks(None, 50.0, None, "kinematic")
    with pytest.raises(InvalidInput, match="sample_hz: must be"):
        run_task(resolve(TaskRequest(**TASK)), outputs=[TimedTrajectorySink(tmp_path / "t.json", 0.5)])
