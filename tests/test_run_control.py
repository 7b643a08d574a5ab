"""The operator's run control (momas.runtime.run_control) at the lowest layer: momas.api.run_task
with a control, on the direct and the spade runtime. Pause holds the task at the round it opened,
before its agents are asked; step lets exactly one more round through; faults and stop apply when
the next round opens; the same script gives the same result on both runtimes. And its async waits
leave the event loop free."""

from __future__ import annotations

import asyncio
import threading

import pytest

from momas.api import TaskRequest, resolve, run_task
from momas.control.contract_terms import contractor_roster
from momas.result import result_json
from momas.runtime.run_control import RunControl
from run_control_helpers import ControlledRun

REQUEST = TaskRequest(scenario=2, compat="thesis")  # 810 rounds: a stop ends it long before


def script(run: ControlledRun) -> dict:
    """Held at round 1; two single rounds; joint 3 broken while held at round 3 (from round 4 on);
    one more round; stop. The result JSON."""
    run.held_at(1)
    assert run.step() == 2 and run.step() == 3
    with pytest.raises(Exception, match="part: must be one of joint1, .*, base"):
        run.control.break_part("joint9")
    run.control.break_part("joint3")
    assert run.step() == 4
    assert run.rounds == [1, 2, 3, 4]  # one round a step, never two
    run.control.stop()
    return run.end()


def test_pause_step_fault_stop_on_the_direct_runtime():
    data = script(ControlledRun(REQUEST, "direct"))
    assert data["status"] == "stopped" and data["rounds"] == 4
    assert data["faults"]["events"] == [{"part": "joint3", "round": 4, "silent": False, "source": "operator"}]
    assert data["faults"]["joints"] == [3]


def test_a_fault_and_a_stop_asked_before_the_task_began_apply_when_its_first_round_opens():
    task = resolve(REQUEST)
    control = RunControl(contractor_roster(task.model))
    control.break_part("base")
    seen = []
    data = result_json(run_task(task, observer=seen.append, control=control))
    assert data["faults"]["events"] == [{"part": "base", "round": 1, "silent": False, "source": "operator"}]
    assert seen[0].content["failed"] == ("base",)  # round 1's INFORM lists it
    control = RunControl(contractor_roster(task.model))
    control.stop()
    data = result_json(run_task(task, control=control))
    assert data["status"] == "stopped" and data["rounds"] == 0  # no round opened


@pytest.mark.spade
def test_pause_step_fault_stop_on_the_spade_runtime_give_the_direct_result():
    spade = script(ControlledRun(REQUEST, "spade"))
    direct = script(ControlledRun(REQUEST, "direct"))
    assert {**spade, "runtime": "direct"} == direct


def test_an_async_wait_leaves_the_loop_free_and_a_step_ends_it():
    control = RunControl(("joint1",))
    control.pause()
    outcome = {}

    async def main() -> None:
        held = asyncio.ensure_future(control.at_round_async())
        await asyncio.sleep(0)  # it starts waiting
        outcome["loop free while held"] = control.held and not held.done()  # this coroutine runs meanwhile
        await asyncio.to_thread(control.step)  # another thread's request
        await held
        outcome["held after the step"] = control.held

    asyncio.run(main())
    assert outcome == {"loop free while held": True, "held after the step": False}
    assert control.paused  # still paused: the next round is held again


def test_stop_releases_an_async_wait():
    control = RunControl(("joint1",))
    control.pause()

    async def main() -> None:
        held = asyncio.ensure_future(control.at_round_async())
        await asyncio.sleep(0)
        assert control.held
        threading.Thread(target=control.stop).start()
        await held

    asyncio.run(main())
    assert not control.held


def test_momas_run_takes_a_control_too():
    import momas

    control = RunControl(contractor_roster(resolve(REQUEST).model))
    control.stop()
    assert momas.run(scenario=2, compat="thesis", control=control).status == "stopped"
