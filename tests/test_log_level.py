"""--log-level: the command line decides what is logged; library code leaves other libraries'
loggers alone."""

import json
import logging

import pytest
from conftest import momas

from momas.cli.log_level import QUIET_LIBRARIES, configure_logging


@pytest.fixture
def saved_logging():
    root = logging.getLogger()
    saved = root.level, list(root.handlers), {name: logging.getLogger(name).level for name in QUIET_LIBRARIES}
    yield
    root.setLevel(saved[0])
    root.handlers[:] = saved[1]
    for name, level in saved[2].items():
        logging.getLogger(name).setLevel(level)


def _third_party_levels() -> dict[str, int]:
    return {name: logger.level for name, logger in logging.root.manager.loggerDict.items()
            if isinstance(logger, logging.Logger) and not name.startswith("momas")}


def test_loading_robots_and_running_a_task_changes_no_other_library_s_logger():
    from momas.api import run_task
    from momas.robot.catalog import BUILTIN_ROBOTS, load_robot
    from momas.schema import TaskRequest

    logging.getLogger("yourdfpy")  # as a program using yourdfpy would have it

    before = _third_party_levels()
    for name in BUILTIN_ROBOTS:
        load_robot(name)  # kuka_iiwa14: a URDF read by yourdfpy
    run_task(TaskRequest(scenario=1), "direct")
    after = _third_party_levels()
    assert {name: after[name] for name in before} == before and "yourdfpy" in before


def test_by_default_the_command_line_mutes_the_libraries(saved_logging):
    configure_logging(None)
    assert {name: logging.getLogger(name).level for name in QUIET_LIBRARIES} == QUIET_LIBRARIES


def test_a_log_level_turns_the_libraries_back_on(saved_logging):
    configure_logging(None)
    configure_logging("debug")
    assert logging.getLogger().level == logging.DEBUG
    assert all(logging.getLogger(name).getEffectiveLevel() == logging.DEBUG for name in QUIET_LIBRARIES)


@pytest.mark.spade
def test_momas_run_log_level_debug_shows_slixmpp_and_spade():
    quiet = momas("run", "--scenario", "1", "--compat", "thesis", "--runtime", "spade", "--json")
    loud = momas("run", "--scenario", "1", "--compat", "thesis", "--runtime", "spade", "--json", "--log-level", "debug")
    assert quiet.returncode == loud.returncode == 0
    assert json.loads(quiet.stdout)["iterations"] == json.loads(loud.stdout)["iterations"] == 75
    assert "slixmpp" not in quiet.stderr and "spade" not in quiet.stderr
    assert "slixmpp.xmlstream.xmlstream: DEBUG:" in loud.stderr and "spade.Agent: INFO:" in loud.stderr
