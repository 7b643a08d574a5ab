"""The message vocabulary: FIPA performatives, the envelope, the JSON codec."""

from momas.acl.codec import decode, encode
from momas.acl.message import END, ACLMessage, Performative, is_end

__all__ = ["ACLMessage", "Performative", "END", "is_end", "encode", "decode"]
