"""ejabberd, the faster of the project's XMPP servers (an `xmpp_server.XmppServer`): configuration, accounts.

ejabberd.yml under the server's folder: one c2s listener with STARTTLS required and no traffic
shaper, no s2s, HTTP, MQTT or STUN listeners, no offline storage; passwords stored as SCRAM hashes
(`auth_password_format: scram`), never in plain text. Its Erlang node is named after
the port (`momas<port>@localhost`, so several can run) and, like epmd, listens on loopback only.
ejabberd routes a round's stanzas with about half of Prosody's CPU on this machine class, and on
both cores (`momas bench --runtime spade --xmpp ...` prints the round time and each process's CPU). Needs the Debian
package `ejabberd` (`make deps`); Debian's ejabberdctl runs it as the `ejabberd` user and
is run by root or that user only.
"""

from __future__ import annotations

import os
import pwd
import shutil
from xml.sax.saxutils import quoteattr

from momas.io_atomic import SECRET_MODE, write_text_atomic
from momas.runtime.spade.xmpp_server import XmppServer, private_folder


class EjabberdServer(XmppServer):
    kind = service_user = "ejabberd"
    program = "ejabberdctl"
    executables = ("beam",)  # Erlang's VM (beam.smp)

    def _own_path(self):
        return self.folder / "data"  # -mnesia dir "FOLDER/data"; its configuration comes in the environment

    @property
    def node(self) -> str:
        return f"momas{self.port}@localhost"

    def _ctl(self, *command: str) -> list[str]:
        f = self.folder
        return ["ejabberdctl", "--config-dir", str(f), "--ctl-config", str(f / "ejabberdctl.cfg"),
                "--spool", str(f / "data"), "--logs", str(f), "--node", self.node, *command]

    def _write_config(self) -> None:
        f = self.folder
        shutil.rmtree(f / "data", ignore_errors=True)  # the accounts are made anew, with new passwords, at every start
        private_folder(f / "data")
        pem = f / f"{self.domain}.pem"
        write_text_atomic(pem, self.key.read_text() + self.cert.read_text(), SECRET_MODE)
        (f / "ejabberdctl.cfg").write_text(f"""# Written by momas (momas.runtime.spade.ejabberd); rewritten at every start.
ERL_OPTIONS="-env ERL_CRASH_DUMP_BYTES 0"
EJABBERD_PID_PATH={self.pidfile}
ERL_EPMD_ADDRESS=127.0.0.1
INET_DIST_INTERFACE=127.0.0.1
""")
        registration = "\n  mod_register:\n    access: register\n    ip_access: all" if self.allow_registration else ""
        (f / "ejabberd.yml").write_text(f"""# Written by momas (momas.runtime.spade.ejabberd); rewritten at every start.
hosts:
  - "{self.domain}"
loglevel: warning
certfiles:
  - "{pem}"
listen:
  -
    port: {self.port}
    ip: "{self.interface}"
    module: ejabberd_c2s
    starttls_required: true
    shaper: none
auth_method: internal
auth_password_format: scram
access_rules:
  register:
    allow: all
  c2s:
    allow: all
shaper_rules:
  c2s_shaper: none
modules:
  mod_roster: {{}}
  mod_disco: {{}}
  mod_ping: {{}}{registration}
""")

    def _command(self) -> list[str]:
        return self._ctl("foreground")  # ejabberdctl itself changes to the ejabberd user when root

    def _create_account(self, name: str, password: str) -> None:
        """ejabberdctl import_piefxis of a 0600 XEP-0227 file holding the account (the file, not the
        command line, has the password; removed at once). ejabberdctl changes user, as above."""
        pie = self.folder / f"account-{name}.xml"
        write_text_atomic(pie, f"<?xml version='1.0' encoding='UTF-8'?>\n<server-data xmlns='urn:xmpp:pie:0'>"
                               f"<host jid={quoteattr(self.domain)}><user name={quoteattr(name)} "
                               f"password={quoteattr(password)}/></host></server-data>\n", SECRET_MODE)
        try:
            if os.geteuid() == 0:  # the node runs as the ejabberd user and reads the file itself
                service = pwd.getpwnam(self.service_user)
                os.chown(pie, service.pw_uid, service.pw_gid)
            self._run_tool(self._ctl("import_piefxis", str(pie)))
        finally:
            pie.unlink(missing_ok=True)
