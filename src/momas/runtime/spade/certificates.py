"""The XMPP server's certificates: a certificate authority (CA) of the deployment and a server
certificate signed by it, made locally with openssl (ECDSA P-256), and the TLS context the agents
verify the server with.

The CA (`ca.crt`, `ca.key`) is made once per server folder and kept: its certificate is what every
host of the deployment trusts (the deployment file and each credentials file carry it, PEM text),
its key signs the server certificate and never leaves the folder. The server certificate
(`DOMAIN.crt`, `DOMAIN.key`) is made anew at every start, for the XMPP domain (DNS name, what the
agents check: RFC 6120 verifies the domain) and the address the agents connect to (an IP address
or a DNS name). Private keys are 0600 from their first byte (openssl creates them so; checked).
"""

from __future__ import annotations

import ipaddress
import ssl
import subprocess
from pathlib import Path

from momas.io_atomic import SECRET_MODE

CA_DAYS = 3650
SERVER_DAYS = 825  # the longest validity TLS clients accept for a server certificate
CA_NAME = "momas XMPP deployment CA"
_EC_KEY = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]


def subject_alt_names(domain: str, address: str) -> str:
    """The subjectAltName value for `domain` and `address` ("DNS:momas.test,IP:10.0.0.1")."""
    names = [f"DNS:{domain}"]
    try:
        names.append(f"IP:{ipaddress.ip_address(address)}")
    except ValueError:  # a host name
        if address != domain:
            names.append(f"DNS:{address}")
    return ",".join(names)


def make_ca(cert: Path, key: Path) -> None:
    """Make the deployment's CA (self-signed, may sign server certificates only) unless it exists."""
    if cert.exists() and key.exists():
        return
    for old in (cert, key):
        old.unlink(missing_ok=True)  # openssl keeps an existing file's mode: a new key is made 0600
    _openssl("req", "-x509", *_EC_KEY, "-days", str(CA_DAYS), "-subj", f"/CN={CA_NAME}",
             "-addext", "basicConstraints=critical,CA:TRUE,pathlen:0",
             "-addext", "keyUsage=critical,keyCertSign,cRLSign", "-keyout", str(key), "-out", str(cert))
    _check_private(key)


def make_server_certificate(cert: Path, key: Path, ca_cert: Path, ca_key: Path, domain: str, address: str) -> None:
    """Make (anew) the server's certificate for `domain` and `address`, signed by the CA."""
    for old in (cert, key):
        old.unlink(missing_ok=True)  # openssl keeps an existing file's mode: a new key is made 0600
    _openssl("req", "-x509", "-CA", str(ca_cert), "-CAkey", str(ca_key), *_EC_KEY, "-days", str(SERVER_DAYS),
             "-subj", f"/CN={domain}", "-addext", f"subjectAltName={subject_alt_names(domain, address)}",
             "-addext", "basicConstraints=critical,CA:FALSE", "-addext", "keyUsage=critical,digitalSignature",
             "-addext", "extendedKeyUsage=serverAuth", "-keyout", str(key), "-out", str(cert))
    _check_private(key)


def tls_context(ca_pem: str | None) -> ssl.SSLContext:
    """The TLS context an agent verifies the server with: certificate chain and host name (the XMPP
    domain) checked, against the deployment's CA only (`ca_pem`, PEM text) or, without one, the
    system's trusted CAs (a server with a certificate from a public CA)."""
    context = ssl.create_default_context(ssl.Purpose.SERVER_AUTH, cadata=ca_pem) if ca_pem \
        else ssl.create_default_context(ssl.Purpose.SERVER_AUTH)
    context.check_hostname, context.verify_mode = True, ssl.CERT_REQUIRED
    return context


def _openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True, stdin=subprocess.DEVNULL)


def _check_private(key: Path) -> None:
    if key.stat().st_mode & 0o777 != SECRET_MODE:
        raise RuntimeError(f"{key}: openssl made the private key with mode {key.stat().st_mode & 0o777:o}, not 600")
