"""What bounds the web server's memory (issue 25, 2; docs/limits.md): a task may not ask for more
than MAX_WEB_ROUNDS rounds, and of the ended tasks only the last ENDED_IN_MEMORY stay whole in
memory: the others are summaries whose records are read back from disk (DATA/tasks), as every task
is after a restart. The peak RSS itself (500 ended tasks, 20 tasks at the limits) is a measure, not a
test: `momas bench --web-memory` (docs/performance.md)."""

from __future__ import annotations

import pytest

from momas.limits import MAX_WEB_ROUNDS
from momas.web.schemas import TaskBody
from momas.web.task_store import StoredTask, TaskStore
from momas.web.tasks import ENDED_IN_MEMORY, TaskManager, WebTask

TASKS = ENDED_IN_MEMORY + 2


def test_a_web_task_over_the_rounds_limit_is_refused_naming_the_field(tmp_path):
    from fastapi.testclient import TestClient

    from momas.web.app import create_app

    with TestClient(create_app(tmp_path / "data"), base_url="http://127.0.0.1") as client:
        for rounds in (MAX_WEB_ROUNDS + 1, 10 ** 12):
            response = client.post("/api/tasks", json={"scenario": 1, "max_rounds": rounds})
            assert response.status_code == 422 and "max_rounds" in response.text, response.text
        assert client.post("/api/tasks", json={"scenario": 1, "max_rounds": MAX_WEB_ROUNDS}).status_code == 201


def test_only_the_last_ended_tasks_stay_whole_and_the_others_are_read_back_from_disk(tmp_path):
    store = TaskStore(tmp_path / "tasks")
    manager = TaskManager(store)
    ids, whole_status, whole_trajectory = [], {}, {}
    for n in range(TASKS):  # one after the other: the order of their ends is the order of their ids
        task = manager.create(TaskBody(scenario=1, max_rounds=5 + n, pace_rounds_per_s=None))
        assert task.finished.wait(60), "a 5-round task did not end"
        ids.append(task.id)
        whole_status[task.id] = task.record()["status"]  # what it stores
        whole_trajectory[task.id] = task.trajectory()
    kinds = [type(manager.get(task_id)) for task_id in ids]
    assert kinds == [StoredTask] * (TASKS - ENDED_IN_MEMORY) + [WebTask] * ENDED_IN_MEMORY
    oldest = manager.get(ids[0])
    assert oldest.status() == whole_status[ids[0]]  # read from its record on disk
    assert oldest.trajectory() == whole_trajectory[ids[0]]
    restarted = TaskManager(TaskStore(tmp_path / "tasks"))  # a server started again on the same folder
    assert [type(t) for t in restarted.all()] == [StoredTask] * TASKS
    assert {t.id: t.status() for t in restarted.all()} == whole_status


@pytest.mark.slow
def test_the_memory_benchmark_serves_the_ended_tasks_and_runs_the_tasks_to_their_round_cap():
    """`momas bench --web-memory`'s function on a small case (its figures: docs/performance.md)."""
    from momas.bench_web_memory import bench_web_memory

    data = bench_web_memory(ended_tasks=3, running_tasks=2, rounds=40)
    assert data["ended_tasks_listed"] == 3 and data["rounds_done"] == [40]
    assert 0 < data["peak_rss_mib"] and data["within_bound"] == (data["peak_rss_mib"] < data["bound_mib"])
