"""The HTML viewer: file checks, page contents, and the page in a real (headless) browser.

Browser tests open the written page in headless Chromium over the DevTools protocol
(``tests/browser.py``) and check what three.js actually has and draws: no JavaScript errors, no
network request, every visual geometry present with vertices and a usable material, every
triangle drawn, the arm's colour on screen, and the animation moving the robot to the poses
Pinocchio computes for the same simulated time.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
import os
import re
import socket
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from browser import Browser, require_chromium  # tests/browser.py
from lxml import etree

from lcp_control import Experiment, load_robot
from lcp_control.core.exceptions import ParameterError, RobotDescriptionError
from lcp_control.experiment.scenarios import build_run
from lcp_control.model.robot import Robot
from lcp_control.present.viewer import (
    _Scene,
    check_assets,
    frame_indices,
    write_html,
    write_snapshot,
)

# For every visual geometry node: its meshes, and what is wrong with each. Then, with
# frustum culling off and everything else hidden, the triangles three.js draws for that node
# alone, against the triangles its meshes hold. A mesh whose material slot is not a material
# (as meshcat 0.3.2's own Collada loader produces) is skipped by three.js without an error:
# both checks see it.
INSPECT = r"""
(() => {
  const info = window.lcpViewer;
  const nodes = info.geometries.map(p => viewer.scene_tree.find(p.split("/").filter(s => s)));
  const others = ["Grid", "Axes", "paths", "markers"].map(n => viewer.scene_tree.find(
      n === "Grid" || n === "Axes" ? [n] : ["meshcat", n]).object);
  const renderer = viewer.renderer, scene = viewer.scene, camera = viewer.camera;
  const triangles = () => {
    renderer.render(scene, camera);
    return renderer.info.render.triangles;
  };
  const saved = [...nodes.map(n => n.object), ...others].map(o => o.visible);
  others.forEach(o => { o.visible = false; });
  nodes.forEach(n => { n.object.visible = false; });
  const baseline = triangles();
  const report = info.geometries.map((path, k) => {
    const node = nodes[k].object, problems = [];
    let held = 0, meshes = 0;
    node.traverse(o => {
      if (!o.isMesh) return;
      meshes += 1;
      o.frustumCulled = false;
      const g = o.geometry, position = g && g.attributes && g.attributes.position;
      if (!position || position.count === 0) { problems.push("mesh without vertices"); return; }
      const count = g.index ? g.index.count : position.count;
      const mats = Array.isArray(o.material) ? o.material : [o.material];
      const groups = g.groups.length ? g.groups : [{start: 0, count: count, materialIndex: 0}];
      for (const group of groups) {
        const m = Array.isArray(o.material) ? o.material[group.materialIndex] : o.material;
        if (!m || !m.isMaterial) {
          problems.push("group " + group.materialIndex + " has no material (" +
                        (Array.isArray(m) ? "an array" : typeof m) + ")");
        }
        held += Math.min(group.count, count - group.start) / 3;
      }
      if (mats.some(m => !m || !m.isMaterial)) problems.push("material slot is not a material");
    });
    if (meshes === 0) problems.push("no mesh");
    node.visible = true;
    const drawn = triangles() - baseline;
    node.visible = false;
    if (drawn < held) problems.push("drew " + drawn + " of " + held + " triangles");
    return {path: path, meshes: meshes, triangles: held, drawn: drawn, problems: problems};
  });
  [...nodes.map(n => n.object), ...others].forEach((o, i) => { o.visible = saved[i]; });
  viewer.set_dirty();
  return report;
})()
"""

# Placement of every geometry node in the URDF world frame (the "/meshcat" node; three.js's own
# world is y-up), column-major 4×4, after seeking the animation to a time [s].
POSES_AT = r"""
((time) => {
  viewer.animator.pause();
  viewer.animator.seek(time);
  viewer.scene.updateMatrixWorld(true);
  const world = viewer.scene_tree.find(["meshcat"]).object.matrixWorld.clone().invert();
  return window.lcpViewer.geometries.map(p => Array.from(world.clone().multiply(
      viewer.scene_tree.find(p.split("/").filter(s => s)).object.matrixWorld).elements));
})(%r)
"""

# Pause the animation at a time [s] and resolve once the page has drawn that frame.
SHOW_AT = r"""
((time) => {
  viewer.animator.pause();
  viewer.animator.seek(time);
  viewer.set_dirty();
  return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => done(true))));
})(%r)
"""


def _ur5() -> Robot:
    share = Path(str(importlib.metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share")))
    urdf = share / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    return load_robot(urdf, package_dirs=(share,))


@pytest.fixture(scope="module")
def scara_run():
    run = build_run(Experiment().replace({"sim.duration": 2.0}))
    return run.robot, run.simulate()


@pytest.fixture(scope="module")
def ur5() -> Robot:
    return _ur5()


@pytest.fixture(scope="module")
def browser():
    with Browser(require_chromium()) as b:
        yield b


def _open(browser: Browser, page: Path) -> None:
    browser.events.clear()
    browser.open(page)
    browser.wait_for("window.lcpViewer && window.lcpViewer.ready")
    browser.pump(0.3)


def _orange_pixels(image) -> int:
    """Pixels of the SCARA arm's colour rgba(0.85, 0.45, 0.10), lit or shaded."""
    rgb = np.asarray(image, dtype=int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((r > 90) & (r > 1.5 * g) & (g > 1.8 * b) & (r - b > 70)))


def _info(page: str) -> dict:
    """The facts the page publishes as ``window.lcpViewer``."""
    return json.loads(re.search(r"var info = (\{.*?\});", page).group(1))


def _listening_sockets() -> set[str]:
    """Inodes of the TCP sockets this process holds in the listening state (Linux /proc)."""
    listening = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):  # tcp6 is absent without IPv6
        if os.path.exists(table):
            with open(table) as f:
                listening |= {line.split()[9] for line in list(f)[1:] if line.split()[3] == "0A"}
    ours = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            ours.add(target[8:-1])
    return ours & listening


def _children() -> set[int]:
    """Process ids of this process's children, over all its threads (Linux /proc)."""
    pids = set()
    task_dir = "/proc/self/task"
    for task in os.listdir(task_dir):
        try:
            with open(f"{task_dir}/{task}/children") as f:
                pids |= {int(p) for p in f.read().split()}
        except OSError:
            pass
    return pids


# --- without a browser -----------------------------------------------------------------------
def test_frame_indices_regular_grid_and_last_sample() -> None:
    t = np.arange(0, 2.0005, 1e-3)
    idx = frame_indices(t, 30)
    assert idx[0] == 0 and idx[-1] == len(t) - 1
    assert np.allclose(np.diff(t[idx])[:-1], 1 / 30, atol=1e-3)
    assert len(frame_indices(np.array([0.0, 1.0]), 60)) == 2  # coarse run: no duplicates
    assert list(frame_indices(np.array([0.0]), 30)) == [0]


def _proc_is_readable() -> bool:
    """Whether Linux /proc shows this process's sockets, TCP listeners and child processes."""
    task = f"/proc/self/task/{threading.get_native_id()}/children"
    return all(os.path.exists(p) for p in ("/proc/self/fd", "/proc/net/tcp", task))


def test_writing_a_page_starts_no_server(tmp_path: Path, scara_run) -> None:
    """No meshcat server: writing a page starts no process and opens no listening port."""
    if not _proc_is_readable():
        pytest.skip("NOT CHECKED: no Linux /proc (self/fd, net/tcp, task/*/children) to list "
                    "this process's children and listening sockets")
    # The probes see a listening socket and a child process when there are some.
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        assert str(os.fstat(server.fileno()).st_ino) in _listening_sockets()
    child = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"],
                             stdin=subprocess.PIPE)
    try:
        assert child.pid in _children()
    finally:
        child.stdin.close()
        child.wait()

    robot, result = scara_run
    before_children, before_ports = _children(), _listening_sockets()
    write_html(robot, result, tmp_path / "run.html")
    write_snapshot(robot, robot.neutral(), tmp_path / "snap.html")
    assert _children() == before_children and _listening_sockets() == before_ports


def test_page_is_offline_and_atomic(tmp_path: Path, scara_run) -> None:
    robot, result = scara_run
    page = write_html(robot, result, tmp_path / "run.html")
    text = page.read_text(encoding="utf-8")
    urls = set(re.findall(r"https?://[^\s\"'<>)\\]+", text))
    assert urls <= {"http://www.w3.org/1999/xhtml"}, urls  # a namespace name, never fetched
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)\s*=", text, re.I)
    info = _info(text)
    assert info["frames"] == 61 and info["fps"] == 30.0  # 2 s at 30 fps, both ends
    assert len(info["geometries"]) == 4
    # A failing write leaves the previous page and no temporary file.
    with pytest.raises(ParameterError, match="fps"):
        write_html(robot, result, page, fps=0)
    assert page.read_text(encoding="utf-8") == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.html"]


def test_still_and_snapshot(tmp_path: Path, scara_run) -> None:
    robot, result = scara_run
    still = write_html(robot, result, tmp_path / "still.html", animate=False).read_text()
    assert _info(still)["frames"] == 1 and _info(still)["fps"] is None
    snap = write_snapshot(robot, robot.neutral(), tmp_path / "snap.html")
    assert snap.stat().st_size < 3_000_000
    with pytest.raises(ParameterError, match="expected 3 finite values"):
        write_snapshot(robot, np.zeros(2), tmp_path / "bad.html")


def test_diverged_run_is_cut_at_first_non_finite_sample(tmp_path: Path, scara_run) -> None:
    robot, result = scara_run
    broken = dataclasses.replace(result, q=result.q.copy())
    broken.q[len(broken.q) // 2 :] = np.nan
    page = write_html(robot, broken, tmp_path / "diverged.html").read_text()
    assert _info(page)["frames"] == 31


def _with_mesh(robot: Robot, mesh: Path) -> Robot:
    """``robot`` with its first visual drawn by the mesh file ``mesh`` (absolute path)."""
    xml = re.sub(r"<box size=\"[^\"]*\"/>", f'<mesh filename="{mesh}"/>',
                 robot.description.xml, count=1)
    description = dataclasses.replace(robot.description, xml=xml)
    return Robot(robot.model, robot.tip, description=description)


def _write_stl(path: Path) -> Path:
    import trimesh

    trimesh.creation.box(extents=(0.1, 0.1, 0.1)).export(path)
    return path


def test_mesh_outside_robot_folders_is_refused(tmp_path: Path, scara_run) -> None:
    robot, _ = scara_run
    outside = _write_stl(tmp_path / "outside.stl")
    with pytest.raises(RobotDescriptionError, match="outside.stl.*lies outside"):
        write_snapshot(_with_mesh(robot, outside), robot.neutral(), tmp_path / "x.html")
    assert not (tmp_path / "x.html").exists()


def test_symlink_out_of_robot_folder_is_refused(tmp_path: Path, scara_run) -> None:
    robot, _ = scara_run
    folder = Path(robot.description.path).parent
    package = tmp_path / "pkg"
    package.mkdir()
    _write_stl(tmp_path / "real.stl")
    (package / "link.stl").symlink_to(tmp_path / "real.stl")
    description = dataclasses.replace(robot.description, package_dirs=(folder, package))
    repackaged = Robot(robot.model, robot.tip, description=description)
    with pytest.raises(RobotDescriptionError, match="link.stl .*real.stl.*lies outside"):
        check_assets(_with_mesh(repackaged, package / "link.stl"))
    inside = _write_stl(package / "inside.stl")
    assert check_assets(_with_mesh(repackaged, inside)) == [inside.resolve()]


COLLADA = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_images><image id="tex"><init_from>{texture}</init_from></image></library_images>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def test_collada_texture_outside_robot_folders_is_refused(tmp_path: Path, scara_run) -> None:
    robot, _ = scara_run
    package = tmp_path / "pkg"
    package.mkdir()
    (tmp_path / "secret.png").write_bytes(b"\x89PNG")
    mesh = package / "part.dae"
    mesh.write_text(COLLADA.format(texture="../secret.png"))
    description = dataclasses.replace(robot.description,
                                      package_dirs=(*robot.description.package_dirs, package))
    textured = _with_mesh(Robot(robot.model, robot.tip, description=description), mesh)
    with pytest.raises(RobotDescriptionError, match="texture of part.dae.*secret.png"):
        write_snapshot(textured, robot.neutral(), tmp_path / "x.html")
    mesh.write_text(COLLADA.format(texture="http://example.com/t.png"))
    with pytest.raises(RobotDescriptionError, match="remote"):
        check_assets(textured)


def test_robot_without_description_is_refused(tmp_path: Path, scara_run) -> None:
    robot, _ = scara_run
    bare = Robot(robot.model, robot.tip)
    with pytest.raises(RobotDescriptionError, match="no URDF description"):
        write_snapshot(bare, robot.neutral(), tmp_path / "x.html")


# --- in the browser --------------------------------------------------------------------------
@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.lowest_versions
def test_scara_page_draws_and_animates(tmp_path: Path, scara_run, browser: Browser) -> None:
    robot, result = scara_run
    page = write_html(robot, result, tmp_path / "scara.html", fps=30)
    _open(browser, page)
    assert browser.evaluate("document.querySelectorAll('canvas').length") >= 1
    assert browser.evaluate("!!viewer.renderer.getContext()")
    report = browser.evaluate(INSPECT)
    assert len(report) == 4 and all(not r["problems"] for r in report), report

    # The page starts playing the whole run (once it has played its 2 s it pauses at the end,
    # showing the time it reached: a loaded machine may get there before this line); then,
    # paused at two times, the arm is drawn in two places (seeking, not waiting: nothing here
    # depends on how fast the page runs).
    assert browser.evaluate("viewer.animator.playing || viewer.animator.time > 0")
    assert browser.evaluate("viewer.animator.duration") == pytest.approx(2.0, abs=1 / 30)
    shots = []
    for time in (0.0, 1.0):
        browser.evaluate(SHOW_AT % time)
        shots.append(browser.screenshot())
        shots[-1].save(tmp_path / f"scara_{time:g}.png")
        assert _orange_pixels(shots[-1]) > 500
    changed = np.abs(np.asarray(shots[0], int) - np.asarray(shots[1], int)).sum(axis=2) > 30
    assert changed.sum() > 50  # the arm moved on screen

    # The page's pose at simulated time 1.5 s is Pinocchio's pose of the nearest frame.
    frames = frame_indices(result.t, 30)
    k = frames[45]  # keyframe 45 of 30 fps is at 1.5 s
    scene = _Scene(robot)
    expected = [m.T.reshape(-1) for m in scene._placements(result.q[k])]
    poses = browser.evaluate(POSES_AT % 1.5)
    assert np.allclose(poses, expected, atol=1e-4)
    assert browser.errors() == []
    assert all(u.startswith(("file:", "data:")) for u in browser.requests()), browser.requests()


def _collada_triangles(path: Path) -> int:
    """Triangles a Collada file's visual scene instantiates, counted from its XML alone.

    Per ``<instance_geometry>`` of the scene: the ``count`` of each ``<triangles>`` of the
    geometry it names, plus n − 2 per polygon of a ``<polylist>``.
    """
    ns = {"c": "http://www.collada.org/2005/11/COLLADASchema"}
    root = etree.parse(str(path)).getroot()
    per_geometry = {}
    for geometry in root.iterfind(".//c:library_geometries/c:geometry", ns):
        count = sum(int(t.get("count")) for t in geometry.iterfind(".//c:triangles", ns))
        for polylist in geometry.iterfind(".//c:polylist", ns):
            count += sum(int(n) - 2 for n in polylist.findtext("c:vcount", namespaces=ns).split())
        per_geometry[geometry.get("id")] = count
    scene_id = root.find("c:scene/c:instance_visual_scene", ns).get("url").lstrip("#")
    scene = root.find(f".//c:visual_scene[@id='{scene_id}']", ns)
    return sum(per_geometry[i.get("url").lstrip("#")]
               for i in scene.iterfind(".//c:instance_geometry", ns))


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.lowest_versions
def test_ur5_meshes_are_all_drawn(tmp_path: Path, ur5: Robot, browser: Browser) -> None:
    """Every triangle of UR5's Collada files reaches three.js, and three.js draws it."""
    q = np.array([0.0, -1.2, 1.6, -1.0, -1.57, 0.0])
    page = write_snapshot(ur5, q, tmp_path / "ur5.html")
    assert page.stat().st_size < 20_000_000
    _open(browser, page)
    report = {r["path"].rsplit("/", 1)[-1]: r for r in browser.evaluate(INSPECT)}
    geometry = pin.buildGeomFromUrdfString(
        ur5.model, ur5.description.xml, pin.GeometryType.VISUAL,
        package_dirs=[str(d) for d in ur5.description.package_dirs])
    in_files = {g.name: _collada_triangles(Path(g.meshPath)) for g in geometry.geometryObjects}
    assert len(in_files) == 7 and set(report) == set(in_files), report
    for name, r in report.items():
        assert not r["problems"], r
        assert r["triangles"] == in_files[name] and r["drawn"] >= in_files[name], (name, r)
    browser.screenshot().save(tmp_path / "ur5.png")
    assert browser.errors() == []
    assert all(u.startswith(("file:", "data:")) for u in browser.requests())


# Break one mesh in each of three geometry nodes the way a bad conversion would: a material
# array without geometry groups (three.js silently draws none of its triangles), a material
# slot holding an array (what meshcat 0.3.2's own Collada loader produces), and a geometry
# without vertices.
BREAK = r"""
(() => {
  const first = path => {
    let found = null;
    viewer.scene_tree.find(path.split("/").filter(s => s)).object.traverse(
        o => { if (o.isMesh && !found) found = o; });
    return found;
  };
  const paths = window.lcpViewer.geometries;
  const a = first(paths[1]), b = first(paths[2]), c = first(paths[3]);
  a.geometry.clearGroups();
  a.material = [a.material];
  b.geometry.clearGroups();
  b.material = [[b.material]];
  c.geometry = new c.geometry.constructor();
  return paths.slice(1, 4).map(p => p.split("/").pop());
})()
"""


@pytest.mark.browser
@pytest.mark.slow
def test_inspection_reports_meshes_three_js_skips(tmp_path: Path, ur5: Robot,
                                                  browser: Browser) -> None:
    """The page inspection above is itself a test: it must flag each kind of broken mesh."""
    page = write_snapshot(ur5, ur5.neutral(), tmp_path / "ur5.html")
    _open(browser, page)
    undrawn, no_material, empty = browser.evaluate(BREAK)
    report = {r["path"].rsplit("/", 1)[-1]: r["problems"] for r in browser.evaluate(INSPECT)}
    counts = [re.fullmatch(r"drew (\d+) of (\d+) triangles", p) for p in report[undrawn]]
    [(drawn, held)] = [(int(m[1]), int(m[2])) for m in counts if m]
    assert drawn < held, report
    assert "group 0 has no material (an array)" in report[no_material], report
    assert "mesh without vertices" in report[empty], report
    broken = {undrawn, no_material, empty}
    assert all(not problems for name, problems in report.items() if name not in broken), report
