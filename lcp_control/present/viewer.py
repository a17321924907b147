"""One self-contained HTML page per run: the robot, its paths and an animation, in meshcat.

The page embeds meshcat's JavaScript viewer (three.js) and every scene command, so it opens
offline from the file system and loads nothing from the network.

    write_html(robot, result, "run.html")        # animated run, desired and actual tip paths
    write_snapshot(robot, q, "pose.html")        # one configuration, no animation

How the scene is built:

* Pinocchio builds the visual geometry model from the robot's checked URDF
  (``pin.buildGeomFromUrdfString``), and ``pin.visualize.MeshcatVisualizer`` turns URDF
  primitives (box, cylinder, sphere) into meshcat objects.
* Mesh files (``.dae``, ``.stl``, ``.obj``, ...) are read with trimesh and sent as plain
  three.js buffer geometry (positions, normals, faces), one mesh per material of the file.
  meshcat 0.3.2's own Collada path merges a file's meshes into one geometry and, when one of
  them has several materials, stores a material *array* in a material slot; three.js then
  silently skips those triangles (UR5's shoulder, upper arm and wrists have gaps). Converting
  the meshes avoids that and keeps each part's colour.
* Before any file is read, every mesh and every texture a Collada file references must lie
  under the URDF's folder or one of its package folders
  (:class:`~lcp_control.core.exceptions.RobotDescriptionError` otherwise).
* No meshcat server is started: the commands go to an in-process recorder (a stand-in for
  meshcat's ZMQ window) that keeps the scene tree the server would keep, and the page is
  written from it, so no subprocess or port is ever opened.

Frames: everything is drawn in the world frame of the URDF root, in metres, z up. Animation
frames are the run's samples nearest to a regular grid of ``fps`` frames per second of
simulated time; meshcat plays them at the same rate (1 s of page time = 1 s of simulation).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import os
import uuid
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from lxml import etree
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from lcp_control.core.exceptions import ParameterError, RobotDescriptionError
from lcp_control.core.files import write_atomic
from lcp_control.model.robot import Robot
from lcp_control.model.urdf import xml_parser
from lcp_control.model.urdf.locations import check_file
from lcp_control.sim.result import SimulationResult

#: Root of the robot's geometry in the meshcat tree (``/meshcat/<ROOT>/visuals/<geometry>``).
ROOT = "robot"
#: Largest animation frame rate accepted [frames per second of simulated time].
MAX_FPS = 120.0
MESH_SUFFIXES = (".dae", ".stl", ".obj", ".ply", ".off", ".glb", ".gltf")

DESIRED_COLOR = 0x1F77B4  # desired path X_d: blue
ACTUAL_COLOR = 0xD62728  # actual tip path X: red
MARKER_COLOR = 0x2CA02C  # current desired point X_d(t): green

_COLLADA_NS = "{http://www.collada.org/2005/11/COLLADASchema}"


# --- public API ------------------------------------------------------------------------------
def write_html(
    robot: Robot,
    result: SimulationResult,
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    animate: bool = True,
    title: str | None = None,
) -> Path:
    """Write one self-contained HTML page showing a run of ``robot``.

    The page shows the robot's URDF visuals, the desired path X_d (blue line), the actual tip
    path X (red line) and a green marker at the current desired point, all in the world frame
    [m]. With ``animate`` the run plays once at real speed (meshcat's "Animations" panel has
    play, pause, reset and a time slider), sampled at ``fps`` frames per second of simulated
    time; without it the page is a still of the run's last sample.

    Args:
        robot: Robot loaded by the toolkit (it must carry its URDF ``description``).
        result: Run of that robot; uses ``t`` [s], ``q``, ``x`` and ``xd`` [m]. Samples after
            the first non-finite configuration (a diverged run) are left out.
        path: Output file; written to a temporary file beside it, then moved into place.
        fps: Animation frame rate [1/s of simulated time], 1 to 120.
        animate: Animate the run (True) or show its last sample only (False).
        title: Page title; default: robot name and controller.

    Returns:
        The path written.
    """
    t, q, x, xd = _finite_samples(robot, result)
    if not 0 < fps <= MAX_FPS or not math.isfinite(fps):
        raise ParameterError(f"fps={fps!r}: expected a frame rate in (0, {MAX_FPS:g}] per second")
    if title is None:
        law = result.controller.get("controller", "")
        title = f"{robot.name} – {law}".rstrip(" –") if law else robot.name
    scene = _Scene(robot)
    scene.add_path("desired", xd, DESIRED_COLOR)
    scene.add_path("actual", x, ACTUAL_COLOR)
    scene.add_marker("desired_point", MARKER_COLOR)
    frames = frame_indices(t, fps) if animate else np.array([len(t) - 1])
    scene.place(q[frames[-1]], marker=xd[frames[-1]])
    if animate:
        scene.animate(q[frames], xd[frames], fps)
    info = {"fps": float(fps) if animate else None, "frames": int(len(frames)),
            "duration_s": float(t[frames[-1]] - t[frames[0]]) if animate else 0.0}
    return _write_page(path, scene.page(title, info))


def write_snapshot(
    robot: Robot,
    q: np.ndarray,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
) -> Path:
    """Write one self-contained HTML page showing ``robot`` at configuration ``q``.

    Args:
        robot: Robot loaded by the toolkit (it must carry its URDF ``description``).
        q: Configuration (size ``robot.nq``).
        path: Output file; written to a temporary file beside it, then moved into place.
        title: Page title; default: the robot's name.

    Returns:
        The path written.
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.size != robot.nq or not np.all(np.isfinite(q)):
        raise ParameterError(f"q: expected {robot.nq} finite values, got {q.size}: {q}")
    scene = _Scene(robot)
    scene.place(q)
    return _write_page(path, scene.page(title or robot.name, {"fps": None, "frames": 1,
                                                               "duration_s": 0.0}))


def frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Indices of the samples nearest to a regular grid of ``fps`` frames per second.

    The grid starts at ``t[0]`` and always ends with the last sample, so the animation shows
    the whole run. Duplicates (a run sampled more coarsely than ``fps``) are removed.
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        raise ParameterError("the run has no samples")
    if t.size == 1:
        return np.array([0])
    grid = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1) / fps
    idx = np.clip(np.searchsorted(t, grid), 1, t.size - 1)
    idx = np.where(grid - t[idx - 1] <= t[idx] - grid, idx - 1, idx)
    return np.unique(np.append(idx, t.size - 1))


def check_assets(robot: Robot) -> list[Path]:
    """Resolved mesh and texture files the robot's visuals use, after checking where they lie.

    Every mesh, and every texture a Collada (``.dae``) mesh references, must exist and lie under
    the URDF's folder or one of ``robot.description.package_dirs``, by the test the URDF's own
    mesh file names pass (:func:`lcp_control.model.urdf.paths.check_file`: symbolic links resolved).

    Raises:
        RobotDescriptionError: a file is missing, outside those folders, or remote.
    """
    geometry = _visual_model(robot)
    roots = _allowed_roots(robot)
    files = []
    for obj in geometry.geometryObjects:
        if not obj.meshPath or Path(obj.meshPath).suffix.lower() not in MESH_SUFFIXES:
            continue
        mesh = check_file(Path(obj.meshPath), roots, f"mesh of visual {obj.name!r}")
        files.append(mesh)
        if mesh.suffix.lower() == ".dae":
            files += [check_file(p, roots, f"texture of {mesh.name}")
                      for p in _collada_images(mesh)]
    return files


# --- scene -----------------------------------------------------------------------------------
class _Recorder:
    """Stand-in for meshcat's ZMQ window: keeps the scene tree the meshcat server would keep.

    ``send`` takes any meshcat command (``SetObject``, ``SetTransform``, ``SetProperty``,
    ``SetAnimation``, ``Delete`` or an object whose ``lower()`` gives such a command) and
    updates the tree as ``meshcat.servers.zmqserver`` does; ``commands`` replays the tree in
    the server's order (objects, then properties, then transforms, parents first) with the
    animation last.
    """

    def __init__(self) -> None:
        self.nodes: dict[tuple[str, ...], dict] = {}
        self.animation: bytes | None = None

    def send(self, command) -> None:
        data = command.lower()
        kind = data["type"]
        path = tuple(p for p in data.get("path", "").split("/") if p)
        packed = umsgpack.packb(data)
        if kind == "set_animation":
            self.animation = packed
            return
        if kind == "delete":
            for key in [k for k in self.nodes if k[: len(path)] == path]:
                del self.nodes[key]
            return
        node = self.nodes.setdefault(path, {"object": None, "properties": [], "transform": None})
        if kind == "set_object":
            node["object"], node["properties"] = packed, []
        elif kind == "set_property":
            node["properties"].append(packed)
        elif kind == "set_transform":
            node["transform"] = packed
        else:
            raise ValueError(f"meshcat command {kind!r} is not supported by the page recorder")

    def commands(self) -> list[bytes]:
        out = []
        for key in sorted(self.nodes, key=len):
            node = self.nodes[key]
            out += [node["object"]] if node["object"] is not None else []
            out += node["properties"]
            out += [node["transform"]] if node["transform"] is not None else []
        return out + ([self.animation] if self.animation is not None else [])


class _Scene:
    """The meshcat scene of one robot: its visuals, optional paths and marker, placements."""

    def __init__(self, robot: Robot, *, convert_meshes: bool = True) -> None:
        self.robot = robot
        check_assets(robot)
        self.geometry = _visual_model(robot)
        self.recorder = _Recorder()
        self.vis = meshcat.Visualizer(window=self.recorder)
        self.data = robot.model.createData()
        self.geometry_data = pin.GeometryData(self.geometry)
        self.markers: list[str] = []
        viz = (_ConvertingVisualizer if convert_meshes else MeshcatVisualizer)(
            robot.model, None, self.geometry
        )
        viz.initViewer(viewer=self.vis)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            viz.loadViewerModel(rootNodeName=ROOT)
        # Pinocchio reports a geometry it could not load with a warning and goes on without it.
        problems = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
        if problems:
            raise RobotDescriptionError(
                f"{robot.description.path}: visual geometry could not be loaded: "
                + "; ".join(problems)
            )
        self.nodes = [viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
                      for g in self.geometry.geometryObjects]
        self._camera()

    def add_path(self, name: str, points: np.ndarray, color: int) -> None:
        """A polyline through ``points`` (N, 3) [m, world frame]."""
        pts = np.asarray(points, dtype=np.float32)
        if len(pts) < 2:
            return
        self.vis["paths"][name].set_object(
            mg.Line(mg.PointsGeometry(pts.T), mg.LineBasicMaterial(color=color, linewidth=2))
        )

    def add_marker(self, name: str, color: int) -> None:
        """A small sphere (radius 1 % of the robot's reach, at least 5 mm)."""
        radius = max(0.005, 0.01 * self._reach())
        self.vis["markers"][name].set_object(mg.Sphere(radius), mg.MeshPhongMaterial(color=color))
        self.markers.append(name)

    def place(self, q: np.ndarray, *, marker: np.ndarray | None = None) -> None:
        """Static placement of every geometry at ``q`` (and of the markers at ``marker``)."""
        for node, transform in zip(self.nodes, self._placements(q), strict=True):
            self.vis[node].set_transform(transform)
        for name in self.markers if marker is not None else ():
            self.vis["markers"][name].set_transform(_translation(marker))

    def animate(self, qs: np.ndarray, marker: np.ndarray, fps: float) -> None:
        """One keyframe per row of ``qs`` (and of ``marker`` (N, 3) [m]), played at ``fps``."""
        anim = Animation(default_framerate=fps)
        for k, q in enumerate(qs):
            with anim.at_frame(self.vis, k) as frame:
                for node, transform in zip(self.nodes, self._placements(q), strict=True):
                    frame[node].set_transform(transform)
                for name in self.markers:
                    frame["markers"][name].set_transform(_translation(marker[k]))
        self.vis.set_animation(anim, play=True, repetitions=1)

    def page(self, title: str, info: dict) -> str:
        info = {"robot": self.robot.name, "geometries": [f"/meshcat/{n}" for n in self.nodes],
                **info}
        return _html(self.recorder.commands(), title, info)

    # --- helpers ----------------------------------------------------------------------------
    def _placements(self, q: np.ndarray) -> Iterable[np.ndarray]:
        """World placement oMg (4×4, [m]) of every visual geometry at ``q``.

        No scale: mesh scales are baked into the vertices, and meshcat's animation tracks hold
        position and rotation only.
        """
        pin.forwardKinematics(self.robot.model, self.data, q)
        pin.updateGeometryPlacements(self.robot.model, self.data, self.geometry,
                                     self.geometry_data)
        return [m.homogeneous for m in self.geometry_data.oMg]

    def _reach(self) -> float:
        """Distance [m] from the world origin to the farthest joint or tip at the neutral q."""
        pin.framesForwardKinematics(self.robot.model, self.data, self.robot.neutral())
        points = [m.translation for m in self.data.oMf]
        return max(0.3, max(float(np.linalg.norm(p)) for p in points))

    def _camera(self) -> None:
        """Camera looking at the world origin from the front right, far enough to see the arm."""
        direction = np.array([0.75, 0.6, 0.55])
        x, y, z = 1.9 * self._reach() * direction / np.linalg.norm(direction)
        # meshcat's camera node is y-up: (x, y, z) world is (x, z, -y) there.
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])


class _ConvertingVisualizer(MeshcatVisualizer):
    """Pinocchio's meshcat visualizer, with mesh files converted to buffer geometry."""

    def loadMeshFromFile(self, geometry_object: pin.GeometryObject):  # noqa: N802 (Pinocchio's)
        override = geometry_object.meshColor if geometry_object.overrideMaterial else None
        return _MeshFile(Path(geometry_object.meshPath), np.asarray(geometry_object.meshScale),
                         default_rgba=np.asarray(geometry_object.meshColor), override_rgba=override)


# --- mesh conversion -------------------------------------------------------------------------
@dataclass
class _Part:
    """One material's triangles of a mesh file, in the file's frame scaled to metres."""

    vertices: np.ndarray  # (n, 3) float32 [m]
    normals: np.ndarray  # (n, 3) float32
    faces: np.ndarray  # (m, 3) uint32
    rgba: np.ndarray  # (4,) in [0, 1]
    uv: np.ndarray | None = None  # (n, 2) float32
    texture_png: bytes | None = None


class _MeshFile(mg.Object):
    """A mesh file as a three.js group of meshes: one BufferGeometry and material per part."""

    def __init__(self, path: Path, scale: np.ndarray, *, default_rgba: np.ndarray,
                 override_rgba: np.ndarray | None = None) -> None:
        mg.SceneElement.__init__(self)
        self.parts = _read_mesh(path, scale, default_rgba, override_rgba)
        if not self.parts:
            raise RobotDescriptionError(f"{path}: mesh file holds no triangles")

    def lower(self) -> dict:
        geometries, materials, textures, images, children = [], [], [], [], []
        for k, part in enumerate(self.parts):
            geometry_uuid = str(uuid.uuid4())
            attributes = {"position": mg.pack_numpy_array(part.vertices.T),
                          "normal": mg.pack_numpy_array(part.normals.T)}
            color = int(round(part.rgba[0] * 255)) << 16 | int(round(part.rgba[1] * 255)) << 8 \
                | int(round(part.rgba[2] * 255))
            material = mg.MeshPhongMaterial(color=color, opacity=float(part.rgba[3]))
            lowered = {"uuid": geometry_uuid, "type": "BufferGeometry",
                       "data": {"attributes": attributes,
                                "index": mg.pack_numpy_array(part.faces.T)}}
            lowered_material = material.lower({})
            if part.uv is not None and part.texture_png is not None:
                attributes["uv"] = mg.pack_numpy_array(part.uv.T)
                image = mg.PngImage(part.texture_png)
                texture_uuid = str(uuid.uuid4())
                images.append(image.lower({}))
                textures.append({"uuid": texture_uuid, "wrap": [1000, 1000], "repeat": [1, 1],
                                 "image": image.uuid})
                lowered_material["map"] = texture_uuid
            geometries.append(lowered)
            materials.append(lowered_material)
            children.append({"uuid": f"{self.uuid}-{k}", "type": "Mesh",
                             "geometry": geometry_uuid, "material": material.uuid,
                             "matrix": list(np.eye(4).flatten())})
        data = {"metadata": {"version": 4.5, "type": "Object"}, "geometries": geometries,
                "materials": materials,
                "object": {"uuid": self.uuid, "type": "Group", "children": children,
                           "matrix": list(np.eye(4).flatten())}}
        if textures:
            data["textures"], data["images"] = textures, images
        return data


def _read_mesh(path: Path, scale: np.ndarray, default_rgba: np.ndarray,
               override_rgba: np.ndarray | None) -> list[_Part]:
    """The parts of a mesh file: scene-graph transforms and ``scale`` applied, one per material.

    Colour: the URDF's ``<material>`` when the visual has one, else the file's own material
    colour, else ``default_rgba`` (Pinocchio's default for the geometry).
    """
    import trimesh

    try:
        loaded = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many types on a bad file
        raise RobotDescriptionError(f"{path}: mesh could not be read ({exc})") from None
    parts = []
    for node in loaded.graph.nodes_geometry:
        transform, name = loaded.graph[node]
        mesh = loaded.geometry[name]
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        mesh = mesh.copy()
        mesh.apply_transform(np.diag([*scale, 1.0]) @ transform)
        rgba, uv, png = _mesh_look(mesh, default_rgba)
        if override_rgba is not None:
            rgba = np.asarray(override_rgba, dtype=float)
        parts.append(_Part(np.asarray(mesh.vertices, dtype=np.float32),
                           np.asarray(mesh.vertex_normals, dtype=np.float32),
                           np.asarray(mesh.faces, dtype=np.uint32), rgba, uv, png))
    return parts


def _mesh_look(mesh, default_rgba: np.ndarray) -> tuple[np.ndarray, np.ndarray | None,
                                                         bytes | None]:
    """(rgba in [0, 1], uv or None, PNG texture or None) of a trimesh mesh."""
    visual = mesh.visual
    if visual.kind == "texture" and getattr(visual, "material", None) is not None:
        material = visual.material
        rgba = np.asarray(getattr(material, "main_color", default_rgba * 255), dtype=float) / 255
        image = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
        if image is not None and visual.uv is not None and len(visual.uv) == len(mesh.vertices):
            buffer = io.BytesIO()
            image.save(buffer, format="PNG")
            return rgba, np.asarray(visual.uv, dtype=np.float32), buffer.getvalue()
        return rgba, None, None
    if visual.kind == "face" or visual.kind == "vertex":
        return np.asarray(visual.main_color, dtype=float) / 255, None, None
    return np.asarray(default_rgba, dtype=float), None, None


# --- files -----------------------------------------------------------------------------------
def _visual_model(robot: Robot) -> pin.GeometryModel:
    description = robot.description
    if description is None:
        raise RobotDescriptionError(
            f"robot {robot.name!r} has no URDF description; load it with "
            "lcp_control.load_robot so the viewer can read its visuals"
        )
    dirs = [str(d) for d in description.package_dirs]
    try:
        return pin.buildGeomFromUrdfString(robot.model, description.xml, pin.GeometryType.VISUAL,
                                           package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        raise RobotDescriptionError(
            f"{description.path}: Pinocchio could not build the visual geometry ({exc})"
        ) from None


def _allowed_roots(robot: Robot) -> list[Path]:
    description = robot.description
    return [Path(description.path).resolve().parent,
            *(Path(d).resolve() for d in description.package_dirs)]


def _collada_images(dae: Path) -> list[Path]:
    """Files named by a Collada file's ``<library_images>`` (relative to the file's folder)."""
    parser = xml_parser()
    try:
        root = etree.parse(str(dae), parser).getroot()
    except etree.XMLSyntaxError as exc:
        raise RobotDescriptionError(f"{dae}: not well-formed Collada XML ({exc})") from None
    files = []
    for element in root.iter(f"{_COLLADA_NS}init_from", "init_from"):
        parent = element.getparent()
        if parent is None or etree.QName(parent).localname != "image":
            continue  # <init_from> of a <surface> names an image id, not a file
        ref = (element.text or "").strip()
        url = urlparse(ref)
        if url.scheme in ("http", "https", "ftp"):
            raise RobotDescriptionError(f"{dae}: texture {ref!r} is remote; only local files")
        if url.scheme == "data" or not ref:
            continue
        local = Path(unquote(url.path if url.scheme == "file" else ref))
        files.append(local if local.is_absolute() else dae.parent / local)
    return files


def _finite_samples(robot: Robot, result: SimulationResult):
    q = np.asarray(result.q, dtype=float)
    if q.ndim != 2 or q.shape[1] != robot.nq or len(q) == 0:
        raise ParameterError(f"result.q: expected (N ≥ 1, {robot.nq}) samples, got {q.shape}")
    ok = np.all(np.isfinite(q), axis=1)
    n = len(q) if ok.all() else int(np.argmin(ok))
    if n == 0:
        raise ParameterError("result.q: the first configuration is not finite")
    x = np.asarray(result.x, dtype=float)[:n]
    xd = np.asarray(result.xd, dtype=float)[:n]
    return np.asarray(result.t, dtype=float)[:n], q[:n], x, xd


def _translation(p: np.ndarray) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = p
    return transform


_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [
{commands}
  ];
  for (var k = 0; k < commands.length; k++) {{
    var text = atob(commands[k]);
    var bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }}
  var info = {info};
  info.ready = true;
  window.lcpViewer = info;
}})();
</script>
</body>
</html>
"""


def _html(commands: list[bytes], title: str, info: dict) -> str:
    js_path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    viewer_js = js_path.read_text(encoding="utf-8")
    if "</script" in viewer_js.lower():
        raise RuntimeError(f"{js_path} contains '</script' and cannot be inlined")
    lines = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    return _TEMPLATE.format(
        title=html.escape(title), viewer_js=viewer_js, commands=lines,
        info=json.dumps(info).replace("</", "<\\/"),
    )


def _write_page(path: str | os.PathLike[str], text: str) -> Path:
    """Write the page atomically (:func:`lcp_control.core.files.write_atomic`), folders created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(path, text)
