"""Scenario 2 on the spade runtime across the rig's hosts, timed; a session run on the supervisor's host.

    python -m multihost_rig.timed_task --xmpp HOST:PORT --deployment FILE --remote joint1,...

Logs the platform in once (a 2-round task), prints {"ready": true}, then for each line read on stdin,
a JSON object {"max_rounds": N, "deadline_ms": D, "mark_round": K or null}, times scenario 2 and
prints one line {"rounds", "wall_s", "ms_per_round", "spade": result, "direct": the direct runtime's
result}, or {"error": the one line, "exit_code": N} when the task fails as `momas run` would. With mark_round, it first prints {"mark": K} (flushed) when the supervisor announces round K,
so that the rig can act on the network mid-task. Ends at the end of stdin.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from momas.acl.message import Performative
from momas.api import TaskRequest, result_json, run_task
from momas.errors import MomasError
from momas.runtime.options import RuntimeOptions
from momas.runtime.spade.platform import shutdown

SCENARIO = 2


def say(data: dict) -> None:
    print(json.dumps(data), flush=True)


def timed(options: RuntimeOptions, max_rounds: int, mark_round: int | None) -> dict:
    # The thesis's fixed footsteps: the task runs its max_rounds rounds (the default policy's
    # exact moves reach in a handful), so the rounds are timed and the rig can act mid-task.
    request = TaskRequest(scenario=SCENARIO, step_policy="fixed", max_rounds=max_rounds)

    def mark(message) -> None:
        if (message.performative is Performative.INFORM and message.sender == "supervisor"
                and message.content.get("round") == mark_round):
            say({"mark": mark_round})

    start = time.perf_counter()
    result = run_task(request, "spade", mark if mark_round is not None else None, options)
    wall_s = time.perf_counter() - start
    return {"rounds": result.rounds, "wall_s": wall_s, "ms_per_round": 1000 * wall_s / result.rounds,
            "spade": result_json(result), "direct": result_json(run_task(request))}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--xmpp", required=True)
    parser.add_argument("--deployment", required=True)
    parser.add_argument("--remote", required=True)
    args = parser.parse_args()

    def options(deadline_ms: float) -> RuntimeOptions:
        return RuntimeOptions(deadline_ms=deadline_ms, xmpp=args.xmpp, deployment=args.deployment,
                              remote_agents=tuple(args.remote.split(",")))

    try:
        run_task(TaskRequest(scenario=SCENARIO, max_rounds=2), "spade", None, options(20_000))
        say({"ready": True})
        for line in sys.stdin:
            ask = json.loads(line)
            try:
                say(timed(options(ask["deadline_ms"]), ask["max_rounds"], ask.get("mark_round")))
            except MomasError as exc:  # e.g. the server went away mid-task: what `momas run` says, and exits with
                say({"error": str(exc), "exit_code": exc.exit_code})
    finally:
        shutdown()


if __name__ == "__main__":
    main()
