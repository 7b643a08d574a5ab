"""The SPADE agents of one process, and `run_spade_task` (the runner of `--runtime spade`).

Without an XMPP server given, the process starts its own: a private Prosody on a free loopback
port, in a temporary folder, with in-band registration and random passwords (nothing to set up,
no configuration file; as root it runs as the `prosody` user). All agents then live in this
process and SPADE's container hands the messages over without the network. With `--xmpp
HOST:PORT` the agents log in to that server with the accounts of the deployment file, and the
contractors and system agents named in `--remote-agents` are expected to be served by other
processes (`momas agents`); the system agents a task needs and that are not remote run here.

SPADE runs on one asyncio event loop per process (its container's), run by a thread of its own
(`momas-spade`): the platform hands it coroutines (`run_on_loop`) from any thread, so callers stay
synchronous, whether or not their thread runs an event loop of its own (a Jupyter notebook, the
web app) and however many tasks run at once: every task is one supervisor behaviour on that loop,
served by the same contractor agents (one conversation each). Platforms and the embedded server are
made once per process under a lock, kept for the life of the process (one server session for many
tasks) and stopped at exit.
"""

from __future__ import annotations

import asyncio
import atexit
import concurrent.futures
import contextlib
import logging
import multiprocessing.util
import os
import secrets
import shutil
import tempfile
import threading
import uuid
from pathlib import Path

from spade.container import Container

from momas.control.contract_terms import KinematicsPool, contractor_roster
from momas.control.moves import SUPERVISOR
from momas.control.robot_backend import RobotBackend
from momas.runtime.run_control import RunControl
from momas.control.supervisor import Supervisor
from momas.control.system_agents import SYSTEM_AGENTS, system_terms
from momas.control.task import Task, TaskResult
from momas.control.trace_log import TraceLog
from momas.errors import InvalidInput, PlatformError
from momas.robot.incremental import IncrementalKinematics
from momas.runtime.options import RuntimeOptions
from momas.runtime.spade.deployment import Deployment, load_deployment
from momas.runtime.spade.desks import SystemDesk
from momas.runtime.spade.hosts import ContractorHost, SupervisorHost
from momas.runtime.spade.prosody import ProsodyServer
from momas.runtime.spade.xmpp_server import PortInUse, XmppServerError, free_port, port_open

log = logging.getLogger("momas.runtime.spade")
CONNECT_TIMEOUT_S = 30.0
STOP_TIMEOUT_S = 5.0


_LOOP_THREAD = "momas-spade"
_loop_lock = threading.Lock()
_loop: asyncio.AbstractEventLoop | None = None
_loop_thread: threading.Thread | None = None


def event_loop() -> asyncio.AbstractEventLoop:
    """SPADE's event loop for this process (its container's), running in the `momas-spade` thread
    (started on first use)."""
    global _loop, _loop_thread
    with _loop_lock:
        if _loop is None:
            started: concurrent.futures.Future = concurrent.futures.Future()
            _loop_thread = threading.Thread(target=_run_loop, args=(started,), name=_LOOP_THREAD, daemon=True)
            _loop_thread.start()
            _loop = started.result()
    return _loop


def _stop_loop() -> None:
    """Stop SPADE's loop and wait for its thread to return: a loop still running in a daemon thread
    while the interpreter finalises can crash the process at exit. The next event_loop() starts it
    again."""
    global _loop, _loop_thread
    with _loop_lock:
        loop, thread, _loop, _loop_thread = _loop, _loop_thread, None, None
    if loop is not None and thread is not None:
        try:  # what still runs on it (slixmpp's filters, SPADE's behaviours) ends first, cancelled
            asyncio.run_coroutine_threadsafe(_cancel_tasks(), loop).result(STOP_TIMEOUT_S)
        except (concurrent.futures.TimeoutError, RuntimeError):
            pass
        loop.call_soon_threadsafe(loop.stop)
        thread.join(STOP_TIMEOUT_S)


async def _cancel_tasks() -> None:
    """Cancel every other task of the running loop and wait for them to end."""
    tasks = [task for task in asyncio.all_tasks() if task is not asyncio.current_task()]
    for task in tasks:
        task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)


def _run_loop(started: concurrent.futures.Future) -> None:
    loop = Container().loop  # the container is made here: its loop is this thread's
    asyncio.set_event_loop(loop)
    started.set_result(loop)
    loop.run_forever()


def run_on_loop(coroutine):
    """Run `coroutine` on SPADE's loop and return its result; from any thread but that loop's."""
    loop = event_loop()
    if threading.current_thread().name == _LOOP_THREAD:  # it would wait for itself forever
        coroutine.close()
        raise RuntimeError("run_on_loop on SPADE's own loop (from an observer?): await the coroutine instead")
    future = asyncio.run_coroutine_threadsafe(coroutine, loop)
    try:
        return future.result()
    except BaseException:  # KeyboardInterrupt while waiting: do not leave the coroutine running
        future.cancel()
        raise


# How long the check that a server listens waits for it to accept (s): a refused connection answers
# at once, but a server busy on a loaded machine, or behind a slow link, may take more than 0.5 s to
# accept (it did in the multihost rig, just after an ejabberd restart: "no XMPP server listening").
LISTEN_PROBE_S = 5.0


class SpadePlatform:
    """The agents of this process on one XMPP server: optionally the supervisor, and contractors and
    system agents (`remote`: the names that other processes serve)."""

    def __init__(self, deployment: Deployment, contractors: tuple[str, ...] = (), supervisor: bool = True,
                 remote: tuple[str, ...] = ()):
        self.deployment = deployment
        self.pool = KinematicsPool()
        self.contractors: dict[str, ContractorHost] = {}
        self.remote = frozenset(remote)
        self._wanted = contractors
        self.supervisor: SupervisorHost | None = None
        self._with_supervisor = supervisor

    def start(self) -> None:
        run_on_loop(self.start_async())

    async def start_async(self) -> None:
        agents = [self._host(name) for name in self._wanted]
        if self._with_supervisor:
            self.supervisor = SupervisorHost(self.deployment)
            agents.append(self.supervisor)
        await self._connect(agents)
        self.contractors.update({agent.agent_name: agent for agent in agents if isinstance(agent, ContractorHost)})

    async def _connect(self, agents) -> None:
        d = self.deployment
        if not port_open(d.host, d.port, LISTEN_PROBE_S):
            raise PlatformError("xmpp", f"no XMPP server listening at {d.address} "
                                f"(start one with scripts/xmpp-server start)")
        try:
            await asyncio.wait_for(asyncio.gather(*(agent.connect() for agent in agents)), CONNECT_TIMEOUT_S)
        except PlatformError:  # the agent said why (certificate, password)
            await self._stop_agents(agents)
            raise
        except Exception as exc:  # slixmpp/SPADE raise many kinds; say where it failed
            await self._stop_agents(agents)
            raise PlatformError("xmpp", f"cannot log in to the XMPP server at {d.address} "
                                f"({exc.__class__.__name__}: {str(exc) or 'timed out'})") from None

    def _host(self, name: str) -> ContractorHost:
        return ContractorHost(name, self.deployment, self.pool, SystemDesk(name) if name in SYSTEM_AGENTS else None)

    def ensure_contractors(self, names) -> None:
        """Start the contractors and system agents among `names` that this process does not run yet."""
        with _platforms_lock:
            missing = tuple(n for n in names if n not in self.contractors)
            if missing:
                run_on_loop(self._start_hosts(missing))

    async def _start_hosts(self, names: tuple[str, ...]) -> None:
        agents = [self._host(name) for name in names]  # made on SPADE's loop, as every agent
        await self._connect(agents)
        self.contractors.update({agent.agent_name: agent for agent in agents})

    def run_task(self, task: Task, deadline_s: float, observer=None, robot: RobotBackend | None = None,
                 on_supervisor=None, control: RunControl | None = None) -> TaskResult:
        if self.supervisor is None:
            raise RuntimeError("this platform has no supervisor")
        roster = contractor_roster(task.model)
        supervisor = Supervisor(task, roster, IncrementalKinematics(task.model),
                                conversation_id=f"task-{uuid.uuid4().hex[:12]}", deadline_s=deadline_s,
                                robot=robot, control=control)
        if on_supervisor is not None:
            on_supervisor(supervisor)
        systems = [name for name in supervisor.system_terms if name not in self.remote]  # beside the supervisor
        self.ensure_contractors(systems)
        try:
            run_on_loop(self.supervisor.run_task(supervisor, deadline_s, observer))
        finally:  # End has made them forget the task, unless the run broke off
            for name in systems:
                host = self.contractors[name]
                host.desk.tasks.pop(supervisor.conversation_id, None)
                host.supervisor_of.pop(supervisor.conversation_id, None)
        return supervisor.result("spade")

    def connected(self) -> bool:
        """Every agent of this platform still has its XMPP connection."""
        agents = [*self.contractors.values(), *([self.supervisor] if self.supervisor else [])]
        return all(agent.client.is_connected() for agent in agents)

    def stop(self) -> None:
        agents = [*self.contractors.values(), *([self.supervisor] if self.supervisor else [])]
        run_on_loop(self._stop_agents(agents))
        self.contractors.clear()
        self.supervisor = None

    @staticmethod
    async def _stop_agents(agents) -> None:
        for agent in agents:
            try:
                await asyncio.wait_for(agent.stop(), STOP_TIMEOUT_S)
            except Exception:  # the server may be gone already
                pass
            await _end_filter_task(agent.client)
            agent.container.unregister(agent.jid)


async def _end_filter_task(client) -> None:
    """Cancel and await, on this loop, the task in which slixmpp runs a client's stanza filters
    (`XMLStream._run_out_filters`, alive across reconnections). Left to the client's `__del__`, it
    is cancelled from whichever thread drops the client, and asyncio prints "Task was destroyed but
    it is pending!" on stderr (seen after `momas agents` lost its server and logged in again)."""
    task = getattr(client, "_run_out_filters", None)
    if task is not None and not task.done():
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await task


EMBEDDED_PREFIX = "momas-xmpp-"
EMBEDDED_PORT_TRIES = 3  # ports picked for the embedded server, each taken by another program at once
OWNER_FILE = "owner"  # in an embedded server's folder: the pid of the process it serves (not *.pid: a server's)


class EmbeddedServer:
    """A private Prosody for this process: loopback, free port, temporary folder, in-band accounts.
    It dies with this process and its folder (keys, data) is removed then (the watchdog); a folder
    a process left anyway (killed before its watchdog ran) is swept by the next one's start."""

    def __init__(self):
        sweep_embedded_folders()
        self.folder = Path(tempfile.mkdtemp(prefix=EMBEDDED_PREFIX))
        (self.folder / OWNER_FILE).write_text(f"{os.getpid()}\n")
        try:
            self.server = self._started_server()
        except XmppServerError as exc:
            shutil.rmtree(self.folder, ignore_errors=True)
            raise PlatformError("runtime", f"cannot start the embedded XMPP server: {exc}") from None

    def _started_server(self) -> ProsodyServer:
        """Prosody started on a free port; on another one when a program took that port between
        the pick and Prosody's bind (EMBEDDED_PORT_TRIES picks in all)."""
        tries_left = EMBEDDED_PORT_TRIES
        while True:
            server = ProsodyServer(self.folder, free_port(), allow_registration=True)
            try:
                server.start(watchdog=True)
                return server
            except PortInUse:
                tries_left -= 1
                if not tries_left:
                    raise

    def deployment(self) -> Deployment:
        deployment = self.server.deployment()
        deployment.register = True
        return deployment

    def stop(self) -> None:
        self.server.stop()
        shutil.rmtree(self.folder, ignore_errors=True)


def sweep_embedded_folders() -> None:
    """Stop the server of, and remove, every embedded server's folder in the temporary folder whose
    owner process is gone (a folder without an owner file is left alone: not one of ours)."""
    for folder in Path(tempfile.gettempdir()).glob(f"{EMBEDDED_PREFIX}*"):
        try:
            owner = int((folder / OWNER_FILE).read_text().strip())
        except (OSError, ValueError):
            continue
        if owner == os.getpid() or Path(f"/proc/{owner}").exists():
            continue
        ProsodyServer(folder).stop()  # only a pid that is this folder's server is signalled
        shutil.rmtree(folder, ignore_errors=True)


class _Accounts(dict):
    """In-band registration: every agent name gets a fresh random password on first use."""

    def __missing__(self, name: str) -> str:
        password = self[name] = secrets.token_urlsafe(18)
        return password


_platforms: dict[tuple, SpadePlatform] = {}
_embedded: list[EmbeddedServer] = []
_platforms_lock = threading.RLock()  # tasks started at once (web app threads) make one of each


def platform_for(options: RuntimeOptions, roster: tuple[str, ...], system: tuple[str, ...] = ()) -> SpadePlatform:
    """The platform of this process for these options (started on first use, kept until exit), for
    a task with these contractors and system agents."""
    remote = tuple(options.remote_agents)
    unknown = [name for name in remote if name not in roster and name not in system]
    if unknown:
        also = f"; system agents: {', '.join(system)}" if system else ""
        raise InvalidInput("remote_agents", f"{', '.join(unknown)} not in the task's roster ({', '.join(roster)}{also})")
    if remote and options.xmpp is None:
        raise InvalidInput("remote_agents", "needs --xmpp HOST:PORT (the server the remote agents use)")
    with _platforms_lock:
        return _platform_for(options, roster, system, remote)


def _platform_for(options: RuntimeOptions, roster: tuple[str, ...], system: tuple[str, ...],
                  remote: tuple[str, ...]) -> SpadePlatform:
    key = (options.xmpp, options.deployment, remote)
    platform = _platforms.get(key)
    if platform is not None and not platform.connected():  # the server went away (restarted?): log in again
        log.warning("xmpp: the agents of this process lost the XMPP server at %s; logging in again",
                    options.xmpp or "(embedded)")
        del _platforms[key]
        platform.stop()
        platform = None
    if platform is None:
        if options.xmpp is None:
            if not _embedded:
                _embedded.append(EmbeddedServer())
                # A worker process of a pool (momas sweep) ends without atexit: stop the server then too.
                multiprocessing.util.Finalize(None, shutdown, exitpriority=10)
            deployment = _embedded[0].deployment()
            deployment.accounts = _Accounts()
        else:
            deployment = load_deployment(options.deployment, options.xmpp)
            for name in (SUPERVISOR, *(n for n in roster if n not in remote)):
                deployment.password(name)  # the accounts this process logs in with: say which is missing
        platform = SpadePlatform(deployment, remote=remote)
        platform.start()
        _platforms[key] = platform
    platform.ensure_contractors(name for name in roster if name not in remote)
    return platform


def shutdown() -> None:
    """Stop every platform and the embedded server of this process, then SPADE's loop."""
    with _platforms_lock:
        while _platforms:
            _, platform = _platforms.popitem()
            platform.stop()
        while _embedded:
            _embedded.pop().stop()
    _stop_loop()


atexit.register(shutdown)


def run_spade_task(task: Task, observer, options: RuntimeOptions, robot: RobotBackend | None = None,
                   on_supervisor=None, control: RunControl | None = None, trace: TraceLog | None = None) -> TaskResult:
    """Run `task` with SPADE agents (the runner of `--runtime spade`); `robot` executes the accepted
    moves (None: the kinematic virtual robot); on_supervisor, control: see momas.api.run_task;
    trace: the supervisor keeps every row, replayed into it at the end (its listeners, a trace
    file, then run in the caller's thread, not on SPADE's loop)."""
    platform = platform_for(options, contractor_roster(task.model), tuple(system_terms(task)))
    result = platform.run_task(task, options.deadline_s, observer, robot, on_supervisor, control)
    if trace is not None:
        trace.replay(result.trace)
    return result
