"""A rogue XMPP client for tests: logs in with its own account and sends the supervisor winning
PROPOSEs for a task it is not part of (claiming to be joint1 in the body, too).

    python tests/rogue_agent.py DEPLOYMENT_FILE CONVERSATION_ID FIRST_ROUND LAST_ROUND
"""

import asyncio
import json
import sys

from spade.agent import Agent
from spade.behaviour import OneShotBehaviour
from spade.message import Message

from momas.runtime.spade.deployment import load_deployment


class Propose(OneShotBehaviour):
    async def run(self):
        deployment, conversation, first, last = self.agent.plan
        for round_no in range(first, last + 1):
            body = json.dumps({"round": round_no, "move": "Forward", "f_obj_mm": 0.0, "sender": "joint1"})
            await self.send(Message(to=deployment.jid("supervisor"), body=body, thread=conversation,
                                    metadata={"performative": "propose", "in_reply_to": f"round-{round_no}",
                                              "protocol": "fipa-contract-net"}))
        # The server handles a client's stanzas in order: once a message to itself comes back, the
        # proposals have been routed to the supervisor (no fixed wait before logging out).
        await self.send(Message(to=str(self.agent.jid), body="flushed", thread=conversation))
        assert await self.receive(timeout=60) is not None, "the server never routed the rogue's messages"


async def main():
    deployment = load_deployment(sys.argv[1])
    rogue = Agent(deployment.jid("rogue"), deployment.password("rogue"), port=deployment.port)
    rogue.plan = (deployment, sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    await rogue.start(auto_register=False)
    behaviour = Propose()
    rogue.add_behaviour(behaviour)
    await behaviour.join()
    print("sent", flush=True)
    await rogue.stop()


if __name__ == "__main__":
    asyncio.run(main())
