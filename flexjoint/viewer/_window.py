"""Windows that meshcat's ``Visualizer`` sends its commands to.

:class:`RecordingWindow` keeps the scene tree in this process, exactly as
meshcat's server does, and turns it into the same self-contained HTML page
as meshcat's ``static_html()``; it needs no server and no port (HTML export,
unit tests). :class:`ServerWindow` talks to a server started by
:func:`~flexjoint.viewer._server.start_server`, with timeouts so that a dead
server raises :class:`~flexjoint.viewer.errors.ViewerError` instead of hanging.
"""

from __future__ import annotations

import base64
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from flexjoint.viewer._server import ServerProcess
from flexjoint.viewer.errors import ViewerError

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
{renderer}                        <script>
                            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"){renderer_arg});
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


#: The page's renderer: meshcat's own (``WebGLRenderer``, soft shadows), but without
#: multisampling where WebGL is rasterized in software (SwiftShader, llvmpipe): there
#: it doubles the cost of every frame, and such a page is read for its motion.
#: ``flexjoint_software`` says which it found.
_RENDERER = """
var flexjoint_software = false;
function flexjoint_renderer() {
    var pane = document.getElementById("meshcat-pane");
    try {
        var gl = document.createElement("canvas").getContext("webgl");
        var info = gl && gl.getExtension("WEBGL_debug_renderer_info");
        var name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
        flexjoint_software = /swiftshader|llvmpipe|softpipe|software/i.test(name);
        var lose = gl && gl.getExtension("WEBGL_lose_context");
        if (lose) { lose.loseContext(); }
    } catch (e) { flexjoint_software = false; }
    var renderer = new MeshCat.THREE.WebGLRenderer({antialias: !flexjoint_software, alpha: true});
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = MeshCat.THREE.PCFSoftShadowMap;
    pane.appendChild(renderer.domElement);
    return renderer;
}
"""

#: Commands larger than this [bytes] are embedded gzip-compressed (the page inflates them).
COMPRESS_ABOVE = 32_768
#: The page draws nothing until its scene is in, or for at most this long [ms].
HOLD_MS = 30_000

#: A compressed command: inflated with the browser's ``DecompressionStream`` (ES2020+).
_COMPRESSED = """
fetch("data:application/octet-binary;base64,{}")
    .then(res => new Response(res.body.pipeThrough(new DecompressionStream("gzip"))).arrayBuffer())
    .then(buffer => {{ viewer.handle_command_bytearray(new Uint8Array(buffer)); flexjoint_pending -= 1; }});
    """  # noqa: E501

#: Holds the viewer's drawing while the scene loads (one draw at the end, not one per mesh).
_HOLD = """
var flexjoint_pending = {large};
var flexjoint_ready = false;
var flexjoint_held = Date.now();
viewer.render = function () {{}};  /* the prototype's render is back once the scene is in */
function flexjoint_release() {{
    if (flexjoint_held === null) {{ return; }}
    flexjoint_held = null; delete viewer.render; viewer.set_dirty();
}}
"""

#: Gives each shared node a clone of its source's mesh (same geometry, own material).
_SHARE = """
(function () {{
    var shared = {shared};
    var timer = setInterval(function () {{
        if (flexjoint_held !== null && Date.now() - flexjoint_held > {hold_ms}) {{
            flexjoint_release();  /* something never arrived: draw what there is */
        }}
        if (flexjoint_pending > 0) {{ return; }}
        shared = shared.filter(function (s) {{
            var source = viewer.scene_tree.find(s[1]).children["<object>"];
            if (source === undefined || !source.object.isMesh) {{ return true; }}
            var mesh = source.object.clone();  /* a clone shares the geometry */
            if (s[2] !== null) {{  /* null: the source's own material too */
                var material = new MeshCat.THREE.MeshLambertMaterial(
                    {{color: s[2], transparent: s[3] < 1, opacity: s[3]}});
                mesh.material = Array.isArray(mesh.material)
                    ? mesh.material.map(function () {{ return material; }}) : material;
            }}
            viewer.scene_tree.find(s[0].concat(["<object>"])).set_object(mesh);
            return false;
        }});
        if (shared.length === 0) {{
            clearInterval(timer); flexjoint_ready = true; flexjoint_release();
        }}
    }}, 20);
}})();
"""


def scene_html(tree: Any, shared: Mapping[str, tuple[str, int | None, float]] | None = None) -> str:
    """The self-contained HTML page of a meshcat scene tree (meshcat's ``get_scene``).

    Three additions keep large scenes small and quick to draw; a scene without large
    commands or shared nodes gives meshcat's page unchanged.

    - Commands above :data:`COMPRESS_ABOVE` bytes are embedded gzip-compressed.
    - ``shared`` maps a node path to ``(source path, colour 0xRRGGBB, opacity)``:
      once the page has loaded the source's mesh, the node gets a clone of it
      (the geometry is stored once) in a Lambert material of that colour, or with the
      source's own material when the colour is None.
    - The renderer multisamples only where WebGL runs on a GPU (:data:`_RENDERER`):
      on a software rasterizer that halves the cost of a frame (the Panda replay's
      load, ``benchmarks/bench_replay_load.py``).

    With either, ``flexjoint_ready`` becomes true in the page once every
    compressed command is handled and every clone made; until then (at most
    :data:`HOLD_MS`) the page draws nothing, so that the scene is drawn once, whole,
    instead of once per mesh as it arrives (each draw of a full-detail arm costs a
    software-rendering browser a good part of a second).
    """
    import json
    import zlib

    from meshcat.servers.tree import walk

    with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq API
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

    packed: list[bytes] = []
    for node in walk(tree):
        if node.object is not None:
            packed.append(node.object)
        packed.extend(node.properties)
        if node.transform is not None:
            packed.append(node.transform)
        if node.animation is not None:
            packed.append(node.animation)
    commands, large = [], 0
    for data in packed:
        if len(data) > COMPRESS_ABOVE:
            gz = zlib.compressobj(6, zlib.DEFLATED, 31)  # 31: gzip container
            body = gz.compress(data) + gz.flush()
            commands.append(_COMPRESSED.format(base64.b64encode(body).decode("ascii")))
            large += 1
        else:
            commands.append(create_command(data))
    if large or shared:
        rows = [
            [_split(t), _split(s), None if c is None else int(c), float(o)]
            for t, (s, c, o) in (shared or {}).items()
        ]
        commands.insert(0, _HOLD.format(large=large))
        commands.append(_SHARE.format(shared=json.dumps(rows), hold_ms=HOLD_MS))
    js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
    tuned = bool(large or shared)
    return _HTML.format(
        mainminjs=js,
        renderer=f"<script>{_RENDERER}</script>" if tuned else "",
        renderer_arg=", undefined, flexjoint_renderer()" if tuned else "",
        commands="".join(commands),
    )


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
    shared
        ``{node path: (source path, colour 0xRRGGBB or None, opacity)}``: nodes whose
        mesh is a clone of another node's in the page (see :meth:`share`).
    """

    web_url: str | None = None

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()
        self.sent = 0
        self.shared: dict[str, tuple[str, int | None, float]] = {}

    def share(self, path: str, source: str, color: int | None, opacity: float = 1.0) -> bool:
        """Draw node ``path`` with the mesh of node ``source`` (stored once in the page).

        Returns False (and shares nothing) when ``source`` has no object.

        Parameters
        ----------
        path, source
            meshcat paths (e.g. ``"/meshcat/flexjoint/ghost/visuals/link1_0"``).
        color
            ``0xRRGGBB`` of the clone's material; None: the source's material.
        opacity
            In [0, 1] (1: opaque); with a colour only.
        """
        try:
            if self.node(source).object is None:
                return False
        except KeyError:
            return False
        self.shared["/".join(_split(path))] = (
            "/".join(_split(source)),
            None if color is None else int(color),
            float(opacity),
        )
        return True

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
            prefix = "/".join(path)
            self.shared = {
                k: v
                for k, v in self.shared.items()
                if prefix and not (k + "/").startswith(prefix + "/")
            }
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
        return scene_html(self.tree, self.shared)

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
