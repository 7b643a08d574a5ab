# The names momas/__init__.py loads on first use, for type checkers and editors (SPEC 1 lazy loading).
from momas.api import run_task as run_task
from momas.errors import InvalidInput as InvalidInput
from momas.facade import Controller as Controller, RunResult as RunResult, run as run
from momas.result import result_json as result_json
from momas.robot.catalog import load_robot as load_robot
from momas.robot.model import RobotModel as RobotModel
from momas.robot.state import RobotState as RobotState
from momas.schema import TaskRequest as TaskRequest

__version__: str
__all__: list[str]
