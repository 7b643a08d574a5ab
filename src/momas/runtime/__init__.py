"""How agents are executed: `direct` (in-process, deterministic) or `spade` (SPADE agents over XMPP).

Every runtime runs the same agent objects (control.agents, control.supervisor); a runtime only
delivers their ACL messages. `runner(name)` gives the function that runs a task on a runtime:
run(task, observer, options, robot, on_supervisor, control, trace) -> TaskResult (the arguments of
momas.api.run_task, which calls it for every runtime).
"""

from __future__ import annotations

RUNTIMES = ("direct", "spade")
_runners: dict = {}  # name -> its runner, once imported


def runner(name: str):
    """The task runner of runtime `name` (imported on demand: SPADE is only loaded when used)."""
    run = _runners.get(name)
    if run is None:
        run = _runners[name] = _import_runner(name)
    return run


def _import_runner(name: str):
    if name == "direct":
        from momas.runtime.direct import run_direct_task

        return run_direct_task
    if name == "spade":
        from momas.runtime.spade.platform import run_spade_task

        return run_spade_task
    from momas.errors import must_be

    raise must_be("runtime", f"one of {', '.join(RUNTIMES)}", f"{name!r}")
