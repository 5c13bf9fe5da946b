// The demo report's 3-D views (report_html.py): one three.js scene per run, ENU metres, z up.
// Drag to orbit, right-drag to pan, wheel to zoom; the legend's boxes show or hide each layer.
// Each view writes what it drew into its element (data-drawn="1", the number of voxels and path
// points, the share of its pixels that differ from the background) and the page counts the views
// drawn in #views-status, so a headless browser can tell that every view rendered.
(function () {
  "use strict";
  var BACKGROUND = 0xffffff;
  var LAYERS = [
    { key: "voxels", label: "map: occupied voxels", color: "#ff7f0e" },
    { key: "truth", label: "flown (truth)", color: "#d62728" },
    { key: "estimate", label: "estimate", color: "#1f77b4", dashed: true },
    { key: "setpoints", label: "setpoints", color: "#9467bd" },
    { key: "ends", label: "start / goal", color: "#2ca02c" },
    { key: "frame", label: "ground grid and axes", color: "#888888" },
  ];
  var selfCheck = window.location.hash === "#check";

  function positions(flat) {
    var attr = new THREE.BufferAttribute(new Float32Array(flat), 3);
    var g = new THREE.BufferGeometry();
    g.setAttribute("position", attr);
    return g;
  }

  // The learned map: one instanced cube per occupied voxel, shaded from dark (low) to light (high).
  function voxelLayer(d) {
    var n = d.voxels.length / 3;
    if (n === 0) return null;
    var size = (d.resolution || 0.2) * 0.92;
    var geometry = new THREE.BoxBufferGeometry(size, size, size);
    var colors = new Float32Array(3 * n);
    var zmin = Infinity, zmax = -Infinity, i;
    for (i = 0; i < n; ++i) {
      zmin = Math.min(zmin, d.voxels[3 * i + 2]);
      zmax = Math.max(zmax, d.voxels[3 * i + 2]);
    }
    var c = new THREE.Color();
    for (i = 0; i < n; ++i) {
      var h = zmax > zmin ? (d.voxels[3 * i + 2] - zmin) / (zmax - zmin) : 0.5;
      c.setHSL(0.07 + 0.06 * h, 0.9, 0.35 + 0.3 * h);
      colors.set([c.r, c.g, c.b], 3 * i);
    }
    // An instanced "color" attribute: three.js draws it once per cube (vertex colours).
    geometry.setAttribute("color", new THREE.InstancedBufferAttribute(colors, 3));
    var material = new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors });
    var mesh = new THREE.InstancedMesh(geometry, material, n);
    var m = new THREE.Matrix4();
    for (i = 0; i < n; ++i) {
      m.makeTranslation(d.voxels[3 * i], d.voxels[3 * i + 1], d.voxels[3 * i + 2]);
      mesh.setMatrixAt(i, m);
    }
    mesh.instanceMatrix.needsUpdate = true;
    // three.js culls an instanced mesh by the bounds of one cube at the origin, not of its instances.
    mesh.frustumCulled = false;
    return mesh;
  }

  function pathLayer(flat, color, dashed) {
    if (flat.length < 6) return null;
    var material = dashed
      ? new THREE.LineDashedMaterial({ color: color, dashSize: 0.3, gapSize: 0.2 })
      : new THREE.LineBasicMaterial({ color: color });
    var line = new THREE.Line(positions(flat), material);
    if (dashed) line.computeLineDistances();
    return line;
  }

  // A tube along the samples (a WebGL line is one pixel wide); repeated samples are dropped.
  function tubeLayer(flat, color, radius) {
    var pts = [];
    for (var i = 0; i + 2 < flat.length; i += 3) {
      var p = new THREE.Vector3(flat[i], flat[i + 1], flat[i + 2]);
      if (pts.length === 0 || pts[pts.length - 1].distanceTo(p) > 1e-3) pts.push(p);
    }
    if (pts.length < 2) return null;
    var path = new THREE.CurvePath();
    for (var k = 1; k < pts.length; ++k) path.add(new THREE.LineCurve3(pts[k - 1], pts[k]));
    var geometry = new THREE.TubeBufferGeometry(path, pts.length - 1, radius, 6, false);
    return new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ color: color }));
  }

  function pointLayer(flat, color) {
    if (flat.length < 3) return null;
    var material = new THREE.PointsMaterial({ color: color, size: 3, sizeAttenuation: false });
    return new THREE.Points(positions(flat), material);
  }

  function endsLayer(d) {
    var group = new THREE.Group();
    var r = Math.max(d.radius || 0.3, 0.15);
    [[d.start, 0x2ca02c], [d.goal, 0xffd700]].forEach(function (e) {
      if (!e[0]) return;
      var s = new THREE.Mesh(new THREE.SphereBufferGeometry(r, 16, 12), new THREE.MeshLambertMaterial({ color: e[1] }));
      s.position.set(e[0][0], e[0][1], e[0][2]);
      group.add(s);
    });
    return group;
  }

  function label(text, at, scale) {
    var canvas = document.createElement("canvas");
    canvas.width = 256;
    canvas.height = 64;
    var ctx = canvas.getContext("2d");
    ctx.font = "36px sans-serif";
    ctx.fillStyle = "#333";
    ctx.fillText(text, 4, 44);
    var material = new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas), transparent: true });
    var sprite = new THREE.Sprite(material);
    sprite.scale.set(scale, scale / 4, 1);
    sprite.position.copy(at);
    return sprite;
  }

  // A 1 m ground grid over the view at the ground's height, and x/y/z axes below the start.
  function frameLayer(d, lo, hi) {
    var group = new THREE.Group();
    var z = d.ground !== null && d.ground !== undefined ? d.ground : d.vehicle === "car" ? d.start[2] : lo.z;
    var size = Math.ceil(Math.max(hi.x - lo.x, hi.y - lo.y));
    var step = size > 120 ? 5 : 1;
    var grid = new THREE.GridHelper(size, Math.ceil(size / step), 0xbbbbbb, 0xdddddd);
    grid.rotation.x = Math.PI / 2;
    grid.position.set((lo.x + hi.x) / 2, (lo.y + hi.y) / 2, z - 0.01);
    group.add(grid);
    var corner = d.start ? new THREE.Vector3(d.start[0], d.start[1], z) : new THREE.Vector3(lo.x, lo.y, z);
    var len = Math.max(1, Math.round(size / 8));
    var axes = new THREE.AxesHelper(len);
    axes.position.copy(corner);
    group.add(axes);
    var s = Math.max(1.5, len * 0.8);
    group.add(label("x east", corner.clone().add(new THREE.Vector3(len + s * 0.4, 0, 0)), s));
    group.add(label("y north", corner.clone().add(new THREE.Vector3(0, len + s * 0.2, 0)), s));
    group.add(label("z up", corner.clone().add(new THREE.Vector3(0, 0, len + s * 0.2)), s));
    return group;
  }

  // Pixels of the drawing buffer that are not the background; read right after a render.
  function drawnPixels(renderer) {
    var gl = renderer.getContext();
    var w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var bg = new THREE.Color(BACKGROUND), r = bg.r * 255, g = bg.g * 255, b = bg.b * 255, n = 0;
    for (var i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - r) + Math.abs(px[i + 1] - g) + Math.abs(px[i + 2] - b) > 24) ++n;
    }
    return { drawn: n, total: w * h };
  }

  // Where the camera starts, from the view's centre: looking across the long horizontal side,
  // from above at about 37 degrees, far enough that the whole box fits.
  function viewpoint(size, camera) {
    var across = size.y > size.x;
    var long = Math.max(size.x, size.y), short = Math.min(size.x, size.y);
    var dir = across ? new THREE.Vector3(-1, -0.3, 0) : new THREE.Vector3(-0.3, -1, 0);
    dir.normalize().setZ(0.75).normalize();
    var vfov = camera.fov * Math.PI / 180, hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect);
    var dist = Math.max(long / 2 / Math.tan(hfov / 2), (0.6 * short + 0.8 * size.z) / 2 / Math.tan(vfov / 2));
    return dir.multiplyScalar(0.9 * dist + short / 4);
  }

  function draw(el) {
    var d = JSON.parse(document.getElementById(el.dataset.source).textContent);
    var box = el.querySelector(".view-canvas");
    var renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(box.clientWidth, box.clientHeight);
    renderer.setClearColor(BACKGROUND);
    box.appendChild(renderer.domElement);

    var lo = new THREE.Vector3().fromArray(d.view_min || [-10, -10, 0]);
    var hi = new THREE.Vector3().fromArray(d.view_max || [10, 10, 5]);
    var centre = lo.clone().add(hi).multiplyScalar(0.5);
    var extent = hi.clone().sub(lo).length();

    var scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(0.4, -0.6, 1);
    scene.add(sun);

    var layers = {
      voxels: voxelLayer(d),
      truth: tubeLayer(d.truth, 0xd62728, Math.max(0.03, extent / 800)),
      estimate: pathLayer(d.estimate, 0x1f77b4, true),
      setpoints: pointLayer(d.setpoints, 0x9467bd),
      ends: endsLayer(d),
      frame: frameLayer(d, lo, hi),
    };
    Object.keys(layers).forEach(function (k) { if (layers[k]) scene.add(layers[k]); });

    var camera = new THREE.PerspectiveCamera(45, box.clientWidth / box.clientHeight, extent / 1000, extent * 10);
    camera.up.set(0, 0, 1);
    camera.position.copy(centre).add(viewpoint(hi.clone().sub(lo), camera));
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.update();
    controls.saveState();

    function render() { renderer.render(scene, camera); }
    controls.addEventListener("change", render);
    window.addEventListener("resize", function () {
      renderer.setSize(box.clientWidth, box.clientHeight);
      camera.aspect = box.clientWidth / box.clientHeight;
      camera.updateProjectionMatrix();
      render();
    });

    var legend = el.querySelector(".view-legend");
    LAYERS.forEach(function (l) {
      if (!layers[l.key]) return;
      var row = document.createElement("label");
      var tick = document.createElement("input");
      tick.type = "checkbox";
      tick.checked = true;
      tick.addEventListener("change", function () { layers[l.key].visible = tick.checked; render(); });
      var swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = l.dashed
        ? "repeating-linear-gradient(90deg, " + l.color + " 0 6px, transparent 6px 10px)" : l.color;
      row.appendChild(tick);
      row.appendChild(swatch);
      row.appendChild(document.createTextNode(l.label));
      legend.appendChild(row);
    });
    var reset = document.createElement("button");
    reset.textContent = "reset view";
    reset.addEventListener("click", function () { controls.reset(); });
    legend.appendChild(reset);

    // Self-check: each layer alone, its pixels counted (data-px-LAYER).
    if (selfCheck) {
      Object.keys(layers).forEach(function (k) {
        if (!layers[k]) return;
        Object.keys(layers).forEach(function (o) { if (layers[o]) layers[o].visible = o === k; });
        render();
        el.setAttribute("data-px-" + k, drawnPixels(renderer).drawn);
      });
      Object.keys(layers).forEach(function (o) { if (layers[o]) layers[o].visible = true; });
    }
    render();
    var px = drawnPixels(renderer);
    var rect = renderer.domElement.getBoundingClientRect();
    el.dataset.voxels = d.voxels.length / 3;
    el.dataset.truthPoints = d.truth.length / 3;
    el.dataset.estimatePoints = d.estimate.length / 3;
    el.dataset.setpoints = d.setpoints.length / 3;
    el.dataset.drawnShare = (px.drawn / px.total).toFixed(4);
    el.dataset.rect = [rect.left + window.scrollX, rect.top + window.scrollY, rect.width, rect.height]
      .map(Math.round).join(",");
    el.querySelector(".view-message").textContent = (d.voxels.length / 3) + " occupied voxels, " +
      (d.truth.length / 3) + " path samples (10 Hz), " + (d.setpoints.length / 3) + " setpoints";
    el.dataset.drawn = "1";
  }

  var views = Array.prototype.slice.call(document.querySelectorAll(".run-view"));
  var drawn = 0;
  views.forEach(function (el) {
    try {
      if (typeof THREE === "undefined" || !THREE.OrbitControls) throw new Error("three.js did not load (three/)");
      draw(el);
      ++drawn;
    } catch (e) {
      el.dataset.drawn = "error: " + e.message;
      el.querySelector(".view-message").textContent = "3-D view not drawn: " + e.message;
    }
  });
  document.body.dataset.viewsDrawn = drawn;
  document.getElementById("views-status").textContent =
    "3-D views drawn: " + drawn + " of " + views.length + " (drag to orbit, right-drag to pan, wheel to zoom).";
})();
