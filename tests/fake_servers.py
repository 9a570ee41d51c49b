"""Servers on 127.0.0.1 that are not Dask schedulers, for the scheduler-deadline tests.

Each runs in a daemon thread on a free port and answers every connection its own
way: ``http`` (waits for a request, answers HTTP/1.1, like the Dask dashboard),
``ssh`` (sends an SSH banner first), ``silent`` (accepts and says nothing), ``tls``
(a TLS handshake with a throw-away certificate: it waits for the ClientHello),
``garbage`` (eight bytes that read as a huge frame length), ``closer`` (closes at
once). Stopped by :meth:`FakeServer.close`; every loop is bounded by the socket.
"""

from __future__ import annotations

import socket
import ssl
import subprocess
import threading
from pathlib import Path

KINDS: tuple[str, ...] = ("http", "ssh", "silent", "tls", "garbage", "closer")


def self_signed(folder: Path) -> tuple[Path, Path]:
    """A throw-away certificate and key (openssl), for the TLS server."""
    cert, key = folder / "cert.pem", folder / "key.pem"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1"]
        + ["-subj", "/CN=127.0.0.1", "-keyout", str(key), "-out", str(cert)],
        check=True,
        capture_output=True,
        timeout=60,
    )
    return cert, key


class FakeServer:
    """A server of one of :data:`KINDS` on 127.0.0.1; ``address`` is ``tcp://127.0.0.1:PORT``."""

    def __init__(self, kind: str, folder: Path) -> None:
        self.kind = kind
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.context = None
        if kind == "tls":
            self.context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
            self.context.load_cert_chain(*self_signed(folder))
        self.stopped = threading.Event()
        self.held: list[socket.socket] = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while not self.stopped.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            threading.Thread(target=self._answer, args=(conn,), daemon=True).start()

    def _answer(self, conn: socket.socket) -> None:
        conn.settimeout(30)
        try:
            if self.kind == "http":
                conn.recv(4096)  # a Dask client never sends a request line: this waits
                conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nok")
            elif self.kind == "ssh":
                conn.sendall(b"SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n")
            elif self.kind == "garbage":
                conn.sendall(b"\xff" * 8 + b"more")
            elif self.kind == "closer":
                conn.close()
                return
            elif self.kind == "tls" and self.context is not None:
                self.context.wrap_socket(conn, server_side=True)  # waits for the ClientHello
            self.held.append(conn)
            self.stopped.wait(30)  # hold the connection open, silent
        except OSError:
            pass
        finally:
            conn.close()

    def close(self) -> None:
        """Stop accepting and drop every held connection."""
        self.stopped.set()
        self.sock.close()
        for conn in self.held:
            conn.close()
        self.thread.join(5)
