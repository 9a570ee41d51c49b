"""Is an address a Dask scheduler? A check with a deadline before ``distributed.Client``.

``distributed.Client(address, timeout=T)`` bounds the TCP connect by ``T`` but
then waits for the peer's handshake without a deadline: pointed at a port that
speaks another protocol it hangs (an HTTP server such as the dashboard port, a
TLS port, a silent one) or reads another protocol's bytes as a frame length
(an SSH banner: a ``MemoryError`` of exabytes). :func:`probe_scheduler` connects
itself and reads the handshake a Dask scheduler sends first on every new
connection (distributed's TCP comm: an 8-byte frame length, then msgpack frames
holding ``compression``, ``python``, ``pickle-protocol``), all within the
deadline, so any other peer is refused with "not a Dask scheduler".
"""

from __future__ import annotations

import math
import socket
import struct
import time

from flexjoint.sweeps.errors import SchedulerError

#: A Dask handshake is a few hundred bytes; anything claiming more than this is not one.
MAX_HANDSHAKE = 1 << 20
#: Keys of the handshake dictionary (distributed.comm.core.Comm.handshake_info).
HANDSHAKE_KEYS: tuple[bytes, ...] = (b"compression", b"pickle-protocol")


def check_timeout(timeout: object) -> float:
    """``timeout`` [s] as a float, finite and > 0, or a :class:`SchedulerError` naming it."""
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)):
        raise SchedulerError(f"timeout (--timeout) must be a number of seconds, got {timeout!r}")
    t = float(timeout)
    if not (math.isfinite(t) and t > 0):
        raise SchedulerError(f"timeout (--timeout) must be finite and > 0 [s], got {timeout!r}")
    return t


def split_address(address: str) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of ``"tcp://HOST:PORT"`` (``tcp`` when no scheme is given)."""
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    host, colon, port_text = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise SchedulerError(
            f"scheduler address {address!r} is not tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786)"
        )
    return scheme, host, int(port_text)


def _read(sock: socket.socket, count: int, deadline: float) -> bytes:
    data = b""
    while len(data) < count:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError
        sock.settimeout(left)
        chunk = sock.recv(count - len(data))
        if not chunk:
            raise ConnectionResetError("the peer closed the connection")
        data += chunk
    return data


def probe_scheduler(address: str, timeout: float) -> float:
    """Check that ``address`` answers with a Dask handshake within ``timeout`` [s].

    Returns the seconds left of ``timeout``. Addresses of schemes other than
    ``tcp`` (``tls``, ``ucx``, ``inproc``, ...) are not probed here (their
    handshake runs inside their own transport), only parsed.

    Raises
    ------
    SchedulerError
        Nothing listens there, nothing answers within the deadline, or what
        answers is not a Dask scheduler; the message names the address.
    """
    start = time.monotonic()
    deadline = start + timeout
    scheme, host, port = split_address(address)
    if scheme != "tcp":
        return timeout
    hint = (
        "start one (`dask scheduler`, docs/scaling.md) or drop --scheduler to use local "
        "workers; nothing was written"
    )
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as exc:
        raise SchedulerError(
            f"cannot reach the Dask scheduler {address!r} within {timeout:g} s "
            f"({exc.strerror or type(exc).__name__}); {hint}"
        ) from None
    try:
        head = _read(sock, 8, deadline)
        (size,) = struct.unpack("Q", head)
        if not 0 < size <= MAX_HANDSHAKE:
            raise SchedulerError(
                f"{address!r} is not a Dask scheduler: it answered {head!r}, not a Dask "
                f"handshake (another protocol on that port?); {hint}"
            )
        body = _read(sock, size, deadline)
        if not all(key in body for key in HANDSHAKE_KEYS):
            raise SchedulerError(
                f"{address!r} is not a Dask scheduler: its first message {body[:40]!r} is not "
                f"a Dask handshake; {hint}"
            )
    except TimeoutError:
        raise SchedulerError(
            f"{address!r} is not a Dask scheduler: it sent no Dask handshake within "
            f"{timeout:g} s (a silent port, an HTTP server such as the dashboard, or a TLS port "
            f"given as tcp://?); {hint}"
        ) from None
    except OSError as exc:
        raise SchedulerError(
            f"{address!r} is not a Dask scheduler: the connection ended before a Dask handshake "
            f"({exc.strerror or exc}); {hint}"
        ) from None
    finally:
        sock.close()
    return max(timeout - (time.monotonic() - start), 0.1 * timeout)


__all__ = ["HANDSHAKE_KEYS", "MAX_HANDSHAKE", "check_timeout", "probe_scheduler", "split_address"]
