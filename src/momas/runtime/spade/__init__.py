"""The SPADE runtime: the supervisor and the contractors as SPADE agents exchanging FIPA-ACL over XMPP.

bridge: momas ACL messages <-> SPADE messages; agents: the SPADE agents and behaviours that wrap
the control objects; platform: the agents of one process and the task runner; prosody: the XMPP
server (Prosody) and its deployment file.
"""
