"""The meshcat server, bound to 127.0.0.1 only, run as a subprocess.

meshcat's own ``meshcat.servers.zmqserver`` lets tornado listen on every
interface; this module runs the same bridge but binds its web server to
``127.0.0.1``. ``python -m flexjoint.viewer._server [--port P]`` prints
``zmq_url=...`` and ``web_url=...`` (like meshcat's server), or
``error=port-busy`` and exits with status 3 when the requested port is taken.
"""

from __future__ import annotations

import argparse
import atexit
import os
import select
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flexjoint.viewer.errors import ViewerError

HOST = "127.0.0.1"
#: First port tried when no port is given (meshcat's default).
DEFAULT_PORT = 7000
EXIT_PORT_BUSY = 3


@dataclass
class ServerProcess:
    """A running server subprocess.

    Attributes
    ----------
    process
        The subprocess.
    zmq_url
        ``tcp://127.0.0.1:PORT`` the Python side talks to.
    web_url
        ``http://127.0.0.1:PORT/static/`` a browser opens.
    port
        The web server's port.
    """

    process: subprocess.Popen[bytes]
    zmq_url: str
    web_url: str
    port: int

    def stop(self) -> None:
        """Stop the server (idempotent)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        for stream in (self.process.stdout, self.process.stderr):
            if stream is not None:
                stream.close()


def _read_line(proc: subprocess.Popen[bytes], deadline: float) -> str:
    assert proc.stdout is not None
    fd = proc.stdout.fileno()
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise TimeoutError
        ready, _, _ = select.select([fd], [], [], remaining)
        if ready:
            return proc.stdout.readline().decode("utf-8", "replace").strip()


def start_server(port: int | None = None, *, timeout: float = 20.0) -> ServerProcess:
    """Start a meshcat server on 127.0.0.1.

    Parameters
    ----------
    port
        Web server port; ``None`` takes the first free port from
        :data:`DEFAULT_PORT` on.
    timeout
        Seconds to wait for the server to report its URLs [s].

    Raises
    ------
    ViewerError
        The port is busy, meshcat is missing, or the server did not start.
    """
    if port is not None and not (isinstance(port, int) and 0 < port < 65536):
        raise ViewerError(f"port must be an integer in 1..65535 (or None for any), got {port!r}")
    args = [sys.executable, "-u", "-m", "flexjoint.viewer._server"]
    if port is not None:
        args += ["--port", str(port)]
    env = dict(os.environ)  # make sure the subprocess imports this very flexjoint
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    proc = subprocess.Popen(
        args,
        bufsize=0,  # unbuffered: select() below must see every byte not yet read
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        env=env,
        start_new_session=True,
    )
    deadline = time.monotonic() + timeout
    zmq_url = web_url = ""
    try:
        while not (zmq_url and web_url):
            line = _read_line(proc, deadline)
            if line.startswith("zmq_url="):
                zmq_url = line.split("=", 1)[1]
            elif line.startswith("web_url="):
                web_url = line.split("=", 1)[1]
            elif line.startswith("error="):
                break
            elif not line and proc.poll() is not None:
                break
    except TimeoutError:
        pass
    if not (zmq_url and web_url):
        try:
            code = proc.wait(timeout=max(1.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            code = proc.wait()
        err = proc.stderr.read().decode("utf-8", "replace").strip() if proc.stderr else ""
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
        if code == EXIT_PORT_BUSY:
            raise ViewerError(
                f"port {port} on {HOST} is busy (another program listens there); pass port=None "
                "(CLI: leave out --port) to take the next free port, or choose another port"
            )
        if "No module named 'meshcat'" in err:
            raise ViewerError("the viewer needs meshcat, which is missing: pip install meshcat")
        raise ViewerError(
            f"the meshcat server did not start within {timeout:g} s (exit code {code}): "
            f"{err[-800:] or 'no output'}; check that meshcat, tornado and pyzmq are installed"
        )
    server = ServerProcess(proc, zmq_url, web_url, int(web_url.rsplit(":", 1)[1].split("/")[0]))
    atexit.register(server.stop)
    return server


def _bridge_class() -> Any:
    with warnings.catch_warnings():  # meshcat imports a deprecated pyzmq API
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):
        """meshcat's bridge with its web server bound to 127.0.0.1."""

        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_local(port: int, **kwargs: Any) -> Any:
                return listen(port, address=HOST, **kwargs)

            app.listen = listen_local
            return app

    return LocalBridge


def main(argv: list[str] | None = None) -> int:
    """Run the server until it is terminated."""
    parser = argparse.ArgumentParser(description="flexjoint's meshcat server on 127.0.0.1")
    parser.add_argument("--port", type=int, default=None)
    ns = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.servers.zmqserver as zs

    zs.DEFAULT_FILESERVER_PORT = DEFAULT_PORT
    try:
        bridge = _bridge_class()(host=HOST, port=ns.port)
    except OSError as exc:
        print(f"error=port-busy {exc}", flush=True)
        return EXIT_PORT_BUSY
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
