"""Prosody, the project's default XMPP server (an `xmpp_server.XmppServer`): its configuration and accounts.

prosody.cfg.lua under the server's folder: c2s on one port with TLS required, no s2s, no HTTP, no
offline storage; small stanzas written at once (no Nagle; a routed stanza goes out before the next
turn of Prosody's event loop). Needs the Debian package `prosody`; Prosody refuses to run as root:
as root it runs as the `prosody` user.
"""

from __future__ import annotations

from momas.runtime.spade.xmpp_server import XmppServer


class ProsodyServer(XmppServer):
    kind = program = service_user = "prosody"
    executables = ("lua",)  # /usr/bin/prosody is a Lua script

    def _own_path(self):
        return self.config

    @property
    def config(self):
        return self.folder / "prosody.cfg.lua"

    def _write_config(self) -> None:
        f = self.folder
        registration = '; "register"' if self.allow_registration else ""
        self.config.write_text(f"""-- Written by momas (momas.runtime.spade.prosody); rewritten at every start.
pidfile = "{self.pidfile}"
data_path = "{f / 'data'}"
certificates = "{f}"
log = {{ info = "{f / 'prosody.log'}" }}
umask = "077"  -- mod_posix sets it (its default, 027, lets the group read the data)
interfaces = {{ "{self.interface}" }}
c2s_ports = {{ {self.port} }}
c2s_direct_tls_ports = {{ }}
legacy_ssl_ports = {{ }}
s2s_ports = {{ }}
http_ports = {{ }}
-- Small stanzas go out at once: no Nagle (meeting delayed ACKs it costs ~40 ms a round), and a
-- routed stanza is written at once, not on the next turn of the event loop (the receiver starts
-- on a contractor's messages while the server still routes the others of the round).
network_settings = {{ nagle = false; opportunistic_writes = true }}
https_ports = {{ }}
modules_enabled = {{ "roster"; "saslauth"; "tls"; "disco"; "ping"; "posix"{registration} }}
modules_disabled = {{ "offline"; "s2s" }}
authentication = "internal_hashed"
allow_registration = {'true' if self.allow_registration else 'false'}
c2s_require_encryption = true
VirtualHost "{self.domain}"
    ssl = {{ certificate = "{self.cert}"; key = "{self.key}" }}
""")

    def _command(self) -> list[str]:
        return self._as_service_user(["prosody", "-F", "--config", str(self.config)])

    def _create_account(self, name: str, password: str) -> None:
        """prosodyctl adduser (passwd when the account exists) reads the password from stdin, twice."""
        exists = (self.folder / "data" / _datastore_name(self.domain) / "accounts" / f"{_datastore_name(name)}.dat").exists()
        command = ["prosodyctl", "--config", str(self.config), "passwd" if exists else "adduser", f"{name}@{self.domain}"]
        self._run_tool(self._as_service_user(command), stdin_text=f"{password}\n{password}\n")


def _datastore_name(name: str) -> str:
    """Prosody's file name of a host or user in its data folder (util.datamanager: every byte but
    ASCII letters and digits as %xx)."""
    return "".join(c if c.isascii() and c.isalnum() else "".join(f"%{b:02x}" for b in c.encode()) for c in name)
