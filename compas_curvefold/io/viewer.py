"""The interactive 3D viewer of ``report.html``: the folded model, its creases, the target and the flat pattern.

three.js (the npm package ``three``, vendored in ``assets/`` with its version
and MIT licence, see ``assets/README.md``) is inlined into the page as text
and imported from a ``blob:`` URL, so the page stays one offline file.  The
scene (model units, z up) holds three groups, each shown or hidden by a
checkbox (``input[data-group]``):

* ``model``: the folded mesh (shaded grey), its creases (mountain red,
  valley blue, flat grey) and its boundary (black);
* ``target``: the target surface, pale blue and translucent, when known;
* ``flat``: the flat pattern beside the model in the model's orientation
  (:func:`~compas_curvefold.io.drawing.flat_placement`, as in ``result.3dm``),
  its creases and boundary.

Drag to turn the view, wheel to zoom.  The page reports what it drew in
``<pre id="viewer-status">`` as JSON (``ready``, ``visible`` per group,
``errors``, ``three`` (the library's revision), ``canvas`` (left, top, width,
height in CSS pixels of the page)), for people and for headless tests; an address ending in
``#click=<id>,<id>`` clicks those checkboxes once the scene is drawn.
"""

import hashlib
import json
from pathlib import Path

import numpy as np

from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import flat_placement

ASSETS = Path(__file__).parent / "assets"
THREE = ASSETS / "three.module.min.js"
THREE_VERSION = "0.160.1"
THREE_SHA256 = "3e690ac7d180b0aadf0891bea39eec643e29e2d3e75c99b18689518665f69ba6"


TARGET_SAMPLES = 25
"""Samples of the target surface along each parameter direction."""


def three_source():
    """The vendored three.js module as text, checked against :data:`THREE_SHA256`."""
    data = THREE.read_bytes()
    if hashlib.sha256(data).hexdigest() != THREE_SHA256:
        raise RuntimeError(f"{THREE} is not three.js {THREE_VERSION}; reinstall compas_curvefold")
    return data.decode("utf-8")


def viewer_data(result):
    """The scene of the viewer as JSON-ready lists (model units).

    Returns
    -------
    dict
        ``model`` and ``flat``: ``points`` (flat list of x, y, z), ``triangles``
        (flat list of vertex indices) and ``lines`` (assignment -> flat list of
        segment end coordinates, ``B`` the boundary); ``target``: ``points`` and
        ``triangles`` of the sampled surface, or None.
    """
    runs = crease_runs(result)
    rotation, offset = flat_placement(result)
    base = float(result.folded[:, 2].min())
    flat = np.column_stack([result.flat @ rotation.T + offset, np.full(len(result.flat), base)])
    return {
        "model": _layer(result, runs, result.folded),
        "flat": _layer(result, runs, flat),
        "target": _target(result.surface),
    }


def viewer_html(result):
    """The viewer's section of the report page: controls, canvas, the inlined library, the scene and the script."""
    data = json.dumps(viewer_data(result), separators=(",", ":")).replace("</", "<\\/")
    target = "" if result.surface is not None else " disabled"
    boxes = [
        ("model", "folded model", ""),
        ("target", "target surface", target),
        ("flat", "flat pattern", ""),
    ]
    controls = " ".join(
        f'<label><input type="checkbox" id="toggle-{name}" data-group="{name}" checked{extra}> {label}</label>'
        for name, label, extra in boxes
    )
    return (
        '<div class="viewer">\n'
        f'<p class="controls">{controls} <span class="hint">drag to turn, wheel to zoom; '
        "mountain red, valley blue</span></p>\n"
        '<canvas id="viewer-canvas"></canvas>\n'
        '<pre id="viewer-status">the 3D view needs JavaScript and WebGL</pre>\n'
        f'<script type="text/plain" id="three-source">{three_source()}</script>\n'
        f'<script type="application/json" id="viewer-data">{data}</script>\n'
        f'<script type="module">{VIEWER_SCRIPT}</script>\n'
        "</div>"
    )


VIEWER_STYLE = """
.viewer canvas { width: 100%; height: 520px; border: 1px solid #ddd; display: block; cursor: grab; }
.viewer .controls label { margin-right: 1.2em; } .viewer .hint { color: #666; font-size: 0.9em; }
#viewer-status { font-size: 0.75em; color: #888; white-space: pre-wrap; }
"""


VIEWER_SCRIPT = r"""
const status = {ready: false, visible: {}, errors: []};
const statusBox = document.getElementById('viewer-status');
const show = () => { statusBox.textContent = JSON.stringify(status); };
window.addEventListener('error', (event) => { status.errors.push(String(event.message)); show(); });
try {
  const source = document.getElementById('three-source').textContent;
  const THREE = await import(URL.createObjectURL(new Blob([source], {type: 'text/javascript'})));
  const data = JSON.parse(document.getElementById('viewer-data').textContent);
  const canvas = document.getElementById('viewer-canvas');
  const renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xffffff);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(-1, -2, 3);
  scene.add(sun);
  const colours = {M: 0xff0000, V: 0x0000ff, F: 0x808080, B: 0x000000};
  const surface = (points, triangles, material) => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
    geometry.setIndex(triangles);
    geometry.computeVertexNormals();
    return new THREE.Mesh(geometry, material);
  };
  const lines = (coordinates, colour) => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(coordinates, 3));
    return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({color: colour}));
  };
  const groups = {};
  const layer = (name, layerData, faceColour) => {
    const group = new THREE.Group();
    const material = new THREE.MeshLambertMaterial({
      color: faceColour, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    group.add(surface(layerData.points, layerData.triangles, material));
    for (const [assignment, coordinates] of Object.entries(layerData.lines)) {
      if (coordinates.length) group.add(lines(coordinates, colours[assignment]));
    }
    groups[name] = group;
    scene.add(group);
  };
  layer('model', data.model, 0xd0d0d0);
  layer('flat', data.flat, 0xf2f2f2);
  if (data.target) {
    const material = new THREE.MeshBasicMaterial({
      color: 0x6fa8dc, transparent: true, opacity: 0.25, side: THREE.DoubleSide, depthWrite: false,
    });
    groups.target = new THREE.Group();
    groups.target.add(surface(data.target.points, data.target.triangles, material));
    scene.add(groups.target);
  }
  const box = new THREE.Box3().setFromObject(scene);
  const centre = box.getCenter(new THREE.Vector3());
  const radius = box.getSize(new THREE.Vector3()).length() / 2;
  const camera = new THREE.PerspectiveCamera(35, 1, radius / 100, radius * 100);
  camera.up.set(0, 0, 1);
  const view = {azimuth: -Math.PI / 2.6, elevation: 0.7, distance: radius / Math.tan(Math.PI * 35 / 360) * 0.8};
  const render = () => {
    const width = canvas.clientWidth, height = canvas.clientHeight;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
    const c = Math.cos(view.elevation);
    camera.position.set(
      centre.x + view.distance * c * Math.cos(view.azimuth),
      centre.y + view.distance * c * Math.sin(view.azimuth),
      centre.z + view.distance * Math.sin(view.elevation),
    );
    camera.lookAt(centre);
    renderer.render(scene, camera);
  };
  let drag = null;
  canvas.addEventListener('pointerdown', (event) => { drag = [event.clientX, event.clientY]; });
  window.addEventListener('pointerup', () => { drag = null; });
  window.addEventListener('pointermove', (event) => {
    if (!drag) return;
    view.azimuth -= (event.clientX - drag[0]) * 0.01;
    view.elevation = Math.max(-1.5, Math.min(1.5, view.elevation + (event.clientY - drag[1]) * 0.01));
    drag = [event.clientX, event.clientY];
    render();
  });
  canvas.addEventListener('wheel', (event) => {
    event.preventDefault();
    view.distance *= Math.exp(event.deltaY * 0.001);
    render();
  }, {passive: false});
  window.addEventListener('resize', render);
  for (const input of document.querySelectorAll('input[data-group]')) {
    const name = input.dataset.group;
    if (!groups[name]) continue;
    status.visible[name] = input.checked;
    input.addEventListener('change', () => {
      groups[name].visible = input.checked;
      status.visible[name] = input.checked;
      render();
      show();
    });
  }
  render();
  status.ready = true;
  status.three = THREE.REVISION;
  const rect = canvas.getBoundingClientRect();
  status.canvas = [rect.left + window.scrollX, rect.top + window.scrollY, rect.width, rect.height];
  const clicks = new URLSearchParams(location.hash.slice(1)).get('click');
  for (const id of clicks ? clicks.split(',') : []) document.getElementById(id).click();
} catch (error) {
  status.errors.push(String(error));
  console.error(error);
}
show();
"""


def _layer(result, runs, points):
    """Points, triangles and crease/boundary segments of one layer (folded or flat) of the scene."""
    faces = np.asarray(result.faces, dtype=int)
    triangles = np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]])
    lines = {}
    for assignment in ("M", "V", "F"):
        pairs = [np.column_stack([run.vertices[:-1], run.vertices[1:]]) for run in runs if run.assignment == assignment]
        lines[assignment] = _segments(points, pairs)
    lines["B"] = _segments(points, [result.edges[np.asarray(result.edge_kind) == "boundary"]])
    return {"points": _rounded(points), "triangles": triangles.ravel().tolist(), "lines": lines}


def _segments(points, pairs):
    """End coordinates of vertex pairs as one flat list, [] for none."""
    pairs = [p for p in pairs if len(p)]
    if not pairs:
        return []
    return _rounded(points[np.concatenate(pairs)].reshape(-1, 3))


def _target(surface):
    """The target surface sampled on a grid as points and triangles, or None."""
    if surface is None:
        return None
    (u0, u1), (v0, v1) = surface.domain
    u, v = np.meshgrid(np.linspace(u0, u1, TARGET_SAMPLES), np.linspace(v0, v1, TARGET_SAMPLES), indexing="ij")
    points = surface.points(np.column_stack([u.ravel(), v.ravel()]))
    k = TARGET_SAMPLES
    corner = (np.arange(k - 1)[:, None] * k + np.arange(k - 1)[None]).ravel()
    quads = np.column_stack([corner, corner + k, corner + k + 1, corner + 1])
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return {"points": _rounded(points), "triangles": triangles.ravel().tolist()}


def _rounded(points):
    """Coordinates as a flat list rounded to 7 significant digits of the float32 the GPU uses."""
    return [float(f"{v:.7g}") for v in np.asarray(points, dtype=float).ravel()]
