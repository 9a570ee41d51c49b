"""Windows that meshcat's ``Visualizer`` sends its commands to.

:class:`RecordingWindow` keeps the scene tree in this process, exactly as
meshcat's server does, and turns it into the same self-contained HTML page
as meshcat's ``static_html()``; it needs no server and no port (HTML export,
unit tests). :class:`ServerWindow` talks to a server started by
:func:`~flexjoint.viewer._server.start_server`, with timeouts so that a dead
server raises :class:`~flexjoint.exceptions.ViewerError` instead of hanging.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from ..exceptions import ViewerError
from ._server import ServerProcess

#: meshcat's own page (``meshcat.servers.zmqserver``), byte for byte.
_HTML = """
                <!DOCTYPE html>
                <html>
                    <head> <meta charset=utf-8> <title>MeshCat</title> </head>
                    <body>
                        <div id="meshcat-pane">
                        </div>
                        <script>
                            {mainminjs}
                        </script>
                        <script>
                            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
                            {commands}
                        </script>
                         <style>
                            body {{margin: 0; }}
                            #meshcat-pane {{
                                width: 100vw;
                                height: 100vh;
                                overflow: hidden;
                            }}
                        </style>
                        <script id="embedded-json"></script>
                    </body>
                </html>
            """  # noqa: E501


def _split(path: str) -> list[str]:
    return [p for p in path.split("/") if p]


def scene_html(tree: Any) -> str:
    """The self-contained HTML page of a meshcat scene tree (meshcat's ``get_scene``)."""
    from meshcat.servers.tree import walk

    with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq API
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

    commands = []
    for node in walk(tree):
        if node.object is not None:
            commands.append(create_command(node.object))
        for p in node.properties:
            commands.append(create_command(p))
        if node.transform is not None:
            commands.append(create_command(node.transform))
        if node.animation is not None:
            commands.append(create_command(node.animation))
    js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
    return _HTML.format(mainminjs=js, commands="".join(commands))


class RecordingWindow:
    """An offline meshcat window: the scene tree lives here, no server is needed.

    Attributes
    ----------
    tree
        meshcat's ``SceneTree`` with msgpack-packed commands in its nodes.
    web_url
        Always None (nothing is served).
    sent
        Number of commands received.
    """

    web_url: str | None = None

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()
        self.sent = 0

    def send(self, command: Any) -> None:
        """Apply a meshcat command (``SetObject``, ``SetTransform``, ...) to the tree."""
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        kind = data["type"]
        path = _split(data.get("path", ""))
        packed = umsgpack.packb(data)
        self.sent += 1
        if kind == "set_transform":
            find_node(self.tree, path).transform = packed
        elif kind == "set_object":
            node = find_node(self.tree, path)
            node.object = packed
            node.properties = []
        elif kind == "set_property":
            find_node(self.tree, path).properties.append(packed)
        elif kind == "set_animation":
            find_node(self.tree, path).animation = packed
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise ViewerError(f"the offline viewer cannot handle meshcat command {kind!r}")

    def node(self, path: str) -> Any:
        """The tree node at ``path`` (e.g. ``"/meshcat/flexjoint/ghost"``), or KeyError."""
        node = self.tree
        for part in _split(path):
            if part not in node:
                raise KeyError(path)
            node = node[part]
        return node

    def decoded(self, path: str, what: str = "transform") -> Any:
        """Unpacked command at ``path``: ``what`` is transform, object or properties."""
        import umsgpack

        node = self.node(path)
        value = getattr(node, what)
        if what == "properties":
            return [umsgpack.unpackb(p) for p in value]
        return None if value is None else umsgpack.unpackb(value)

    def get_scene(self) -> str:
        """The self-contained HTML page of the scene."""
        return scene_html(self.tree)

    def get_image(self) -> Any:
        """Not available offline."""
        raise ViewerError("an offline viewer (server=False) cannot capture images; use a server")

    def open(self) -> RecordingWindow:
        """Nothing to open offline."""
        return self

    def close(self) -> None:
        """Nothing to close."""


def server_window(server: ServerProcess, timeout: float = 10.0) -> Any:
    """A meshcat ``ViewerWindow`` connected to ``server`` whose requests time out.

    Parameters
    ----------
    server
        A running server.
    timeout
        Seconds to wait for each answer [s].
    """
    import zmq
    from meshcat.visualizer import ViewerWindow

    class ServerWindow(ViewerWindow):
        def __init__(self) -> None:  # no server start, no print
            self.server_proc = None
            self.zmq_url = server.zmq_url
            self.web_url = server.web_url
            self.connect_zmq()

        def connect_zmq(self) -> None:
            self.zmq_socket = self.context.socket(zmq.REQ)
            ms = int(timeout * 1000)
            self.zmq_socket.setsockopt(zmq.RCVTIMEO, ms)
            self.zmq_socket.setsockopt(zmq.SNDTIMEO, ms)
            self.zmq_socket.setsockopt(zmq.LINGER, 0)
            self.zmq_socket.connect(self.zmq_url)

        def _guard(self, fn: Any, *args: Any) -> Any:
            try:
                return fn(*args)
            except zmq.ZMQError as exc:
                alive = server.process.poll() is None
                raise ViewerError(
                    f"the meshcat server at {self.web_url} did not answer within {timeout:g} s "
                    f"({exc}; server {'running' if alive else 'stopped'}); close this viewer and "
                    "open a new one"
                ) from None

        def send(self, command: Any) -> None:
            self._guard(super().send, command)

        def get_scene(self) -> str:
            return str(self._guard(super().get_scene))

        def close(self) -> None:
            self.zmq_socket.close(linger=0)
            server.stop()

    return ServerWindow()


__all__ = ["RecordingWindow", "scene_html", "server_window"]
