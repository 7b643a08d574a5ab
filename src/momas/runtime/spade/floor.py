"""SPADE's own message floor: a Contract-Net-shaped round of 21 messages with no work.

The initiator sends 7 messages, each of 7 echo agents answers one, the initiator sends 7 more
(1 + 6, like ACCEPT / REJECT). Plain SPADE messages with metadata, no momas code on the path:
what `momas bench --runtime spade` reports beside its own figure. The echo agents run in this
process (embedded) or, with --xmpp, in a child process (`python -m momas.runtime.spade.floor`).
"""

from __future__ import annotations

import argparse
import asyncio
import signal
import sys
import time

from spade.behaviour import CyclicBehaviour, OneShotBehaviour
from spade.message import Message

from momas.runtime.spade.login import XmppAgent
from momas.runtime.spade.deployment import Deployment, load_deployment
from momas.runtime.spade.platform import SpadePlatform, event_loop, run_on_loop

THREAD = "floor"


class Echo(CyclicBehaviour):
    async def run(self) -> None:
        message = await self.receive(timeout=3600)
        if message is not None and message.get_metadata("performative") == "inform":
            await self.send(Message(to=str(message.sender), body=message.body, thread=THREAD,
                                    metadata={"performative": "propose"}))


class EchoAgent(XmppAgent):
    async def setup(self) -> None:
        self.add_behaviour(Echo())


class Rounds(OneShotBehaviour):
    def __init__(self, peers: list[str], rounds: int):
        super().__init__()
        self.peers, self.rounds = peers, rounds
        self.elapsed_s = 0.0

    async def run(self) -> None:
        peers = self.peers
        start = time.perf_counter()
        for _ in range(self.rounds):
            for peer in peers:
                await self.send(Message(to=peer, body='{"round":1}', thread=THREAD, metadata={"performative": "inform"}))
            for _peer in peers:
                await self.receive(timeout=30)
            await self.send(Message(to=peers[0], body="{}", thread=THREAD, metadata={"performative": "accept-proposal"}))
            for peer in peers[1:]:
                await self.send(Message(to=peer, body="{}", thread=THREAD, metadata={"performative": "reject-proposal"}))
        self.elapsed_s = time.perf_counter() - start


def start_echo_agents(deployment: Deployment, names) -> list[EchoAgent]:
    async def start() -> list[EchoAgent]:
        agents = [EchoAgent(name, deployment) for name in names]  # made on SPADE's loop, as every agent
        await SpadePlatform(deployment, supervisor=False)._connect(agents)
        return agents

    return run_on_loop(start())


def measure_floor(deployment: Deployment, initiator: str, peers, rounds: int) -> float:
    """Seconds per round of `rounds` floor rounds from `initiator` to the echo agents `peers`."""
    platform = SpadePlatform(deployment, supervisor=False)
    behaviour = Rounds([deployment.jid(p) for p in peers], rounds)

    async def go() -> None:
        agent = XmppAgent(initiator, deployment)
        await platform._connect([agent])
        try:
            agent.add_behaviour(behaviour)
            await behaviour.join()
        finally:
            await platform._stop_agents([agent])

    run_on_loop(go())
    return behaviour.elapsed_s / rounds


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m momas.runtime.spade.floor")
    parser.add_argument("--xmpp", required=True)
    parser.add_argument("--deployment")
    parser.add_argument("--agents", required=True)
    args = parser.parse_args(argv)
    deployment = load_deployment(args.deployment, args.xmpp)
    agents = start_echo_agents(deployment, args.agents.split(","))
    stop, loop = asyncio.Event(), event_loop()
    signal.signal(signal.SIGTERM, lambda *_: loop.call_soon_threadsafe(stop.set))
    print("ready", flush=True)
    run_on_loop(stop.wait())
    run_on_loop(SpadePlatform._stop_agents(agents))
    return 0


if __name__ == "__main__":
    sys.exit(main())
