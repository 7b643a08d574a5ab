"""Moving targets: the target-localisation agent, a CFP every round, tracking RMS, trace columns."""

import math

from momas.acl.message import Performative
from momas.api import TaskRequest, build_agents, resolve, run_task
from momas.control.trajectory import parse_trajectory
from momas.experiments.tracking import tracking_request, tracking_stats
from momas.runtime.direct import run_direct
from momas.trace import trace_text


def test_circle_is_tracked_within_a_few_mm():
    result = run_task(tracking_request("circle", "fuzzy"))
    assert result.status == "tracked" and len(result.tracking_errors_mm) == 300
    assert tracking_stats(result)["rms_mm"] < 5.0
    # Each round's error is measured against that round's target.
    trajectory = result.task.trajectory
    for row in result.trace[1:]:
        assert row.target_mm == trajectory.target_mm(row.round)
        assert math.dist(row.effector_mm, row.target_mm) == row.error_mm or \
            abs(math.dist(row.effector_mm, row.target_mm) - row.error_mm) < 1e-9


def test_the_target_is_published_and_sent_with_every_round():
    seen = []
    request = TaskRequest(target_mm=(700, 0, 900), trajectory="line", trajectory_params={"rounds": 5, "speed": 3})
    supervisor, contractors = build_agents(resolve(request))
    run_direct(supervisor, contractors, seen.append)
    published = [m for m in seen if m.sender == "target-localisation"]
    cfps = [m for m in seen if m.performative is Performative.CFP]
    assert [m.content["round"] for m in published] == [1, 2, 3, 4, 5]
    assert [m.content["target_mm"] for m in cfps] == [m.content["target_mm"] for m in published]
    assert all(m.content["standing"] is False for m in cfps)
    assert cfps[2].content["target_mm"] == (709.0, 0.0, 900.0)


def test_trace_gains_target_columns_only_when_the_target_moves():
    moving = run_task(TaskRequest(target_mm=(700, 0, 900), trajectory="sine", trajectory_params={"rounds": 3}))
    header = trace_text(moving).splitlines()[0].split("\t")
    assert header[-4:] == ["Error_mm", "X_T", "Y_T", "Z_T"]
    still = run_task(TaskRequest(scenario=1, max_rounds=3))
    assert trace_text(still).splitlines()[0].split("\t")[-1] == "Error_mm"


def test_trajectory_shapes():
    circle = parse_trajectory("circle", {"radius": 100, "speed": 5}, (0, 0, 900))
    assert all(abs(math.dist(circle.target_mm(r), (0, 0, 900)) - 100) < 1e-9 for r in range(50))
    zigzag = parse_trajectory("zigzag", {"amplitude": 50, "period": 20, "speed": 0}, (0, 0, 0))
    ys = [zigzag.target_mm(r)[1] for r in range(41)]
    assert ys[0] == 0 and max(ys) == 50 and min(ys) == -50 and ys[5] == 50
