/* limber animate --flight: the vehicle in 3D, at the attitude and position of each frame, with
 * its path, the elastic line and the slosh pendulum drawn exaggerated. three.js (Debian's
 * libjs-three, inlined) draws; OrbitControls turns the camera around the vehicle, which it
 * follows. Axes: inertial north-east-down and body x forward, y right, z down
 * (docs/physics/conventions.md) are drawn in three.js's y-up frame as (x, y, z) = (N, -D, E)
 * and (x_b, -z_b, y_b); the quaternion (q0, q1, q2, q3) body to NED is then three.js's
 * (x, y, z, w) = (q1, -q3, q2, q0). */
(function () {
  'use strict';
  var D = limber.data, nf = D.t.length;
  /* the exaggerations' inputs are on the page only when there is bending or slosh to draw */
  var none = { value: '0', addEventListener: function () {} };
  var exag = document.getElementById('exag') || none;
  var sloshK = document.getElementById('slosh_exag') || none;
  var follow = document.getElementById('follow');
  var view = document.getElementById('view');
  var W = Math.max(view.clientWidth - 32, 480), H = 600;
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(W, H);
  renderer.setClearColor(0xeef3f8);
  view.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 0.9));
  var sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(0.3, 1, 0.5);
  scene.add(sun);
  var s0 = D.body[0], s1 = D.body[1], L = s1 - s0, R = D.radius, cg = D.cg;
  var camera = new THREE.PerspectiveCamera(40, W / H, L / 100, L * 4000);
  var origin = D.pos ? D.pos[0] : [0, 0, 0];
  function world(p) { return new THREE.Vector3(p[0] - origin[0], -(p[2] - origin[2]), p[1] - origin[1]); }
  /* the path: all of it faint, the part flown so far bright */
  var path = null, flown = null;
  if (D.pos) {
    var pts = new Float32Array(nf * 3);
    for (var k = 0; k < nf; k++) {
      var v = world(D.pos[k]);
      pts[3 * k] = v.x; pts[3 * k + 1] = v.y; pts[3 * k + 2] = v.z;
    }
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
    path = new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x9aa7b4 }));
    var g2 = g.clone();
    flown = new THREE.Line(g2, new THREE.LineBasicMaterial({ color: 0xd62728 }));
    scene.add(path); scene.add(flown);
  }
  /* a horizontal grid under the vehicle that moves with it by whole cells, so it reads as
   * fixed; one short segment a cell, because a line that runs behind the camera is dropped whole
   * by some renderers (SwiftShader's, headless Chromium's: GridHelper lost one direction) */
  var cell = nice(L / 2), grid = makeGrid(cell, 80);
  scene.add(grid);
  function makeGrid(step, n) {
    var v = [], half = step * n / 2;
    for (var i = 0; i <= n; i++) {
      for (var j = 0; j < n; j++) {
        var k = -half + i * step, a = -half + j * step;
        v.push(a, 0, k, a + step, 0, k, k, 0, a, k, 0, a + step);
      }
    }
    var geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
    return new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ color: 0xc4ccd4 }));
  }
  function nice(x) {
    var p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p;
    return (m < 2 ? 1 : m < 5 ? 2 : 5) * p;
  }
  /* the vehicle: body axes in its group */
  var vehicle = new THREE.Group();
  scene.add(vehicle);
  var SEG = 80;
  var tubeGeo = new THREE.CylinderBufferGeometry(R, R, L, 24, SEG, true);
  tubeGeo.rotateZ(Math.PI / 2); /* its axis along x */
  var tubePos = tubeGeo.attributes.position, base = Float32Array.from(tubePos.array);
  var tubeMat = new THREE.MeshPhongMaterial({ color: 0xb8c4d0, transparent: true, opacity: 0.45,
                                               side: THREE.DoubleSide, depthWrite: false });
  var tube = new THREE.Mesh(tubeGeo, tubeMat);
  vehicle.add(tube);
  /* body x of a station: forward of the CG is positive */
  function bx(st) { return cg - st; }
  var mid = bx((s0 + s1) / 2);
  var nose = new THREE.Mesh(new THREE.ConeBufferGeometry(R, 2.2 * R, 24),
                            new THREE.MeshPhongMaterial({ color: 0x7a8a9a }));
  nose.rotation.z = -Math.PI / 2;
  vehicle.add(nose);
  var nozzle = new THREE.Mesh(new THREE.CylinderBufferGeometry(0.5 * R, 0.8 * R, R, 20),
                              new THREE.MeshPhongMaterial({ color: 0x555555 }));
  nozzle.rotation.z = -Math.PI / 2;
  vehicle.add(nozzle);
  var axis = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x1f77b4 }));
  var axisPts = new Float32Array((SEG + 1) * 3);
  axis.geometry.setAttribute('position', new THREE.BufferAttribute(axisPts, 3));
  vehicle.add(axis);
  var marks = [];
  var st = D.stations || [];
  for (var i = 0; i < st.length; i++) {
    var m = new THREE.Mesh(new THREE.SphereBufferGeometry(R * 0.12, 12, 8),
                           new THREE.MeshPhongMaterial({ color: 0x1f77b4 }));
    vehicle.add(m); marks.push(m);
  }
  /* the slosh pendulum in its tank */
  var tank = null, bob = null, rod = null;
  if (D.slosh) {
    tank = new THREE.Mesh(new THREE.CylinderBufferGeometry(0.85 * R, 0.85 * R, 2 * R, 24, 1, false),
                          new THREE.MeshPhongMaterial({ color: 0x2ca02c, transparent: true, opacity: 0.25,
                                                        depthWrite: false }));
    tank.rotation.z = Math.PI / 2;
    vehicle.add(tank);
    bob = new THREE.Mesh(new THREE.SphereBufferGeometry(0.3 * R, 16, 12), new THREE.MeshPhongMaterial({ color: 0x2ca02c }));
    rod = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x1a601a }));
    rod.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
    vehicle.add(bob); vehicle.add(rod);
  }
  /* the elastic line at station x of frame f (Hermite of the values and slopes), metres */
  function deflection(f, x) {
    if (!D.w) { return 0; }
    var w = D.w[f], d = D.d1[f], n = st.length;
    if (x <= st[0]) { return w[0] + d[0] * (x - st[0]); }
    if (x >= st[n - 1]) { return w[n - 1] + d[n - 1] * (x - st[n - 1]); }
    var i = 0;
    while (i < n - 2 && x > st[i + 1]) { i++; }
    var h = st[i + 1] - st[i], u = (x - st[i]) / h, u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * w[i] + (u3 - 2 * u2 + u) * h * d[i] +
           (-2 * u3 + 3 * u2) * w[i + 1] + (u3 - u2) * h * d[i + 1];
  }
  function maxAbs(rows) {
    var m = 0;
    rows.forEach(function (r) {
      (Array.isArray(r) ? r : [r]).forEach(function (v) { if (isFinite(v) && Math.abs(v) > m) { m = Math.abs(v); } });
    });
    return m;
  }
  if (exag !== none && !(Number(exag.value) > 0)) {
    var aw = D.w ? maxAbs(D.w) : 0;
    exag.value = String(aw > 0 ? niceDown(0.04 * L / aw) : 1);
  }
  if (sloshK !== none && !(Number(sloshK.value) > 0)) {
    var as = D.slosh ? maxAbs(D.slosh) : 0;
    sloshK.value = String(as > 0 ? niceDown(0.5 / as) : 1);
  }
  function niceDown(x) {
    var p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
  }
  var q = new THREE.Quaternion();
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  var home = world(origin);
  camera.position.set(home.x + 0.6 * L, home.y + 0.7 * L, home.z + 1.3 * L);
  controls.target.copy(home);
  controls.update();
  var lastTarget = home.clone();
  function draw(f) {
    var k = Number(exag.value) || 0, ks = Number(sloshK.value) || 0;
    /* the tube: each ring moved down (body +z, three.js -y) by the exaggerated deflection */
    for (var j = 0; j < tubePos.count; j++) {
      var x = base[3 * j] + mid;
      tubePos.array[3 * j] = x;
      tubePos.array[3 * j + 1] = base[3 * j + 1] - k * deflection(f, cg - x);
    }
    tubePos.needsUpdate = true;
    tubeGeo.computeBoundingSphere();
    for (j = 0; j <= SEG; j++) {
      var sx = s0 + j / SEG * L;
      axisPts[3 * j] = bx(sx); axisPts[3 * j + 1] = -k * deflection(f, sx); axisPts[3 * j + 2] = 0;
    }
    axis.geometry.attributes.position.needsUpdate = true;
    nose.position.set(bx(s0) + 1.1 * R, -k * deflection(f, s0), 0);
    nozzle.position.set(bx(s1) - 0.5 * R, -k * deflection(f, s1), 0);
    for (j = 0; j < marks.length; j++) { marks[j].position.set(bx(st[j]), -k * D.w[f][j], 0); }
    if (tank) {
      /* the rod hangs aft from the hinge, turned by the pendulum angle toward +z */
      var hinge = D.tank - 0.6 * R, yc = -k * deflection(f, D.tank), psi = ks * D.slosh[f];
      var len = 1.2 * R, hx = bx(hinge), ex = hx - len * Math.cos(psi), ey = yc - len * Math.sin(psi);
      tank.position.set(bx(D.tank), yc, 0);
      bob.position.set(ex, ey, 0);
      var rp = rod.geometry.attributes.position.array;
      rp[0] = hx; rp[1] = yc; rp[2] = 0; rp[3] = ex; rp[4] = ey; rp[5] = 0;
      rod.geometry.attributes.position.needsUpdate = true;
    }
    var qa = D.quat[f];
    if (qa && isFinite(qa[0])) { q.set(qa[1], -qa[3], qa[2], qa[0]); vehicle.quaternion.copy(q); }
    var p = D.pos ? world(D.pos[f]) : home.clone();
    if (isFinite(p.x) && isFinite(p.y) && isFinite(p.z)) { vehicle.position.copy(p); }
    grid.position.set(Math.round(p.x / cell) * cell, p.y - 1.2 * L, Math.round(p.z / cell) * cell);
    if (flown) { flown.geometry.setDrawRange(0, f + 1); }
    if (follow.checked) {
      /* keep the camera's offset from the vehicle as the user left it */
      camera.position.add(new THREE.Vector3().subVectors(vehicle.position, lastTarget));
      controls.target.copy(vehicle.position);
      controls.update();
    }
    lastTarget.copy(vehicle.position);
    renderer.render(scene, camera);
    var info = document.getElementById('info');
    var e = euler(qa);
    info.textContent = 'roll ' + e[0].toFixed(3) + '\u00b0  pitch ' + e[1].toFixed(3) + '\u00b0  yaw ' +
      e[2].toFixed(3) + '\u00b0' + (D.pos ? '   position N ' + D.pos[f][0].toFixed(1) + ' m, E ' +
      D.pos[f][1].toFixed(1) + ' m, altitude change ' + (origin[2] - D.pos[f][2]).toFixed(2) + ' m' : '');
  }
  /* 3-2-1 Euler angles of the quaternion, degrees (docs/physics/rigid-body.md) */
  function euler(a) {
    if (!a || !isFinite(a[0])) { return [NaN, NaN, NaN]; }
    var r = 180 / Math.PI;
    return [Math.atan2(2 * (a[0] * a[1] + a[2] * a[3]), 1 - 2 * (a[1] * a[1] + a[2] * a[2])) * r,
            Math.asin(Math.max(-1, Math.min(1, 2 * (a[0] * a[2] - a[3] * a[1])))) * r,
            Math.atan2(2 * (a[0] * a[3] + a[1] * a[2]), 1 - 2 * (a[2] * a[2] + a[3] * a[3])) * r];
  }
  controls.addEventListener('change', function () { renderer.render(scene, camera); });
  exag.addEventListener('input', limber.redraw);
  sloshK.addEventListener('input', limber.redraw);
  limber.start(draw);
})();
