"""The ACL envelope and its JSON codec."""

import json

from momas.acl import ACLMessage, Performative, decode, encode, is_end


def test_codec_round_trip():
    message = ACLMessage(Performative.PROPOSE, "joint1", ("supervisor",), "task-1",
                         {"round": 3, "move": "MoveUp", "f_obj_mm": 12.5}, reply_with=None,
                         in_reply_to="round-3", reply_by_s=0.05)
    text = encode(message)
    assert json.loads(text)["performative"] == "propose"
    back = decode(text)
    assert back.to_dict() == message.to_dict()


def test_all_performatives_and_end():
    names = {p.name for p in Performative}
    assert {"INFORM", "CFP", "PROPOSE", "REFUSE", "ACCEPT_PROPOSAL", "REJECT_PROPOSAL"} <= names
    end = ACLMessage(Performative.CANCEL, "supervisor", ("joint1", "base"), "task-1", {"status": "reached"})
    assert is_end(end) and not is_end(decode(encode(ACLMessage(Performative.INFORM, "a", ("b",), "c", {}))))
