// The safeplan viewer: draws the document that safeplan.viewer.document wrote into the page
// (#safeplan-data) with three.js (the global SAFEPLAN_THREE, inlined before this script).
// Every pose is computed in Python; this script only places what it is given. The URL hash
// sets the view: #t=1.5&plan=0&level=2 (t in seconds, "end" for the end of the plan).
(function () {
  'use strict';
  const statusEl = document.getElementById('status');
  function fail(message) {
    statusEl.textContent = 'error: ' + message;
    statusEl.className = 'error';
  }
  window.addEventListener('error', (e) => fail(e.message || String(e)));
  window.addEventListener('unhandledrejection', (e) => fail(String(e.reason)));

  const T = window.SAFEPLAN_THREE;
  const COLORS = { robot: 0x1f77b4, mesh: 0xb8bec6, person: 0xff7f0e, excluded: 0x2ca02c,
    obstacle: 0x7f7f7f, goal: 0xd62728 };

  function el(id) { return document.getElementById(id); }

  function material(color, opacity) {
    return new T.MeshStandardMaterial({ color, roughness: 0.7, metalness: 0.05,
      transparent: opacity < 1, opacity, depthWrite: opacity >= 1 });
  }

  // A capsule from a to b (arrays of 3) of radius r; three's CapsuleGeometry lies along y.
  function capsule(a, b, r, mat) {
    const va = new T.Vector3(...a), vb = new T.Vector3(...b);
    const axis = vb.clone().sub(va);
    const length = axis.length();
    const mesh = new T.Mesh(new T.CapsuleGeometry(r, length, 6, 16), mat);
    mesh.position.copy(va).add(vb).multiplyScalar(0.5);
    if (length > 0) {
      mesh.quaternion.setFromUnitVectors(new T.Vector3(0, 1, 0), axis.normalize());
    }
    return mesh;
  }

  function primitive(s, mat) {
    if (s.type === 'sphere') {
      const m = new T.Mesh(new T.SphereGeometry(s.r, 24, 16), mat);
      m.position.set(...s.c);
      return m;
    }
    if (s.type === 'capsule') return capsule(s.a, s.b, s.r, mat);
    const m = new T.Mesh(new T.BoxGeometry(...s.size), mat);
    const r = s.rot, c = s.c;
    m.matrixAutoUpdate = false;
    m.matrix.set(r[0], r[1], r[2], c[0], r[3], r[4], r[5], c[1], r[6], r[7], r[8], c[2],
      0, 0, 0, 1);
    return m;
  }

  // Balls as one instanced mesh: rows [tag, x, y, z, r]; color(tag) gives each ball's colour.
  function balls(rows, mat, color) {
    const mesh = new T.InstancedMesh(new T.SphereGeometry(1, 12, 8), mat, Math.max(rows.length, 1));
    mesh.count = rows.length;
    const m = new T.Matrix4();
    rows.forEach((b, i) => {
      m.makeScale(b[4], b[4], b[4]).setPosition(b[1], b[2], b[3]);
      mesh.setMatrixAt(i, m);
      mesh.setColorAt(i, new T.Color(color(b[0])));
    });
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
    return mesh;
  }

  function base64Bytes(text) {
    const raw = atob(text);
    const out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out.buffer;
  }

  // An embedded mesh file (base64) as an object to place: STL as one mesh, OBJ as a group of
  // meshes, every one in the mesh colour.
  function parseMesh(format, data, mat) {
    if (format === 'obj') {
      const group = new T.OBJLoader().parse(new TextDecoder().decode(base64Bytes(data)));
      group.traverse((o) => { if (o.isMesh) o.material = mat; });
      return group;
    }
    const geometry = new T.STLLoader().parse(base64Bytes(data));
    geometry.computeVertexNormals();
    return new T.Mesh(geometry, mat);
  }

  function main(doc) {
    el('title').textContent = doc.title;
    const canvas = el('view');
    const renderer = new T.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    const scene = new T.Scene();
    scene.background = new T.Color(0xf4f5f7);
    scene.add(new T.HemisphereLight(0xffffff, 0x8090a0, 1.6));
    const sun = new T.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 5);
    scene.add(sun);
    const camera = new T.PerspectiveCamera(40, 1, 0.01, 100);
    camera.up.set(0, 0, 1);

    // ---- the robot: one group per frame (0 = base, i = link i) ----
    const dof = doc.robot.links.length;
    const frames = [];
    for (let f = 0; f <= dof; f++) {
      const g = new T.Group();
      frames.push(g);
      scene.add(g);
    }
    frames[0].matrixAutoUpdate = false;
    frames[0].matrix.fromArray(doc.robot.base);
    const layers = { capsules: [], meshes: [], robotBalls: [], objects: [], objectBalls: [] };
    const capsuleMat = material(COLORS.robot, doc.meshes.length ? 0.35 : 0.85);
    for (const c of doc.capsules) {
      const m = capsule(c.slice(1, 4), c.slice(4, 7), c[7], capsuleMat);
      frames[c[0]].add(m);
      layers.capsules.push(m);
    }
    const meshMat = material(COLORS.mesh, 1);
    const parsed = {};
    for (const m of doc.meshes) {
      if (!parsed[m.key]) parsed[m.key] = parseMesh(m.format, doc.meshData[m.key], meshMat);
      const mesh = parsed[m.key].clone();
      mesh.matrixAutoUpdate = false;
      mesh.matrix.fromArray(m.matrix);
      frames[m.frame].add(mesh);
      layers.meshes.push(mesh);
    }
    const robotBallMat = material(0xffffff, 0.45);
    doc.robotBalls.forEach((rows, level) => {
      const perFrame = {};
      for (const b of rows) (perFrame[b[0]] = perFrame[b[0]] || []).push(b);
      const group = [];
      for (const f of Object.keys(perFrame)) {
        const m = balls(perFrame[f], robotBallMat, () => COLORS.robot);
        frames[Number(f)].add(m);
        group.push(m);
      }
      layers.robotBalls.push(group);
    });

    // ---- the objects: primitives and balls; excluded regions are coloured apart ----
    const objectMats = doc.objects.map((o) => material(COLORS[o.kind], 0.55));
    doc.objects.forEach((o, i) => {
      const group = new T.Group();
      o.shapes.forEach((s) => group.add(primitive(s, objectMats[i])));
      scene.add(group);
      layers.objects.push(group);
    });
    const objectBallMat = material(0xffffff, 0.4);
    let excluded = new Set();
    const objectColor = (i) => {
      const o = doc.objects[i];
      if (!o) return COLORS.obstacle;
      return excluded.has(o.name) ? COLORS.excluded : COLORS[o.kind];
    };
    doc.objectBalls.forEach((rows) => {
      const m = balls(rows, objectBallMat, objectColor);
      scene.add(m);
      layers.objectBalls.push([m]);
    });
    for (const g of doc.goals) {
      const m = new T.Mesh(new T.SphereGeometry(0.015, 12, 8), material(COLORS.goal, 1));
      m.position.set(...g);
      scene.add(m);
    }
    scene.add(new T.AxesHelper(0.2));

    // ---- a person who moves (an episode, doc.moving): per sample, capsules [a, b, r] then
    // boxes [centre, half extents, world_from_box row-major], placed at t by applyPeople. A
    // capsule keeps the shape of the first sample, scaled to each sample's length and radius
    // (a body segment's length barely changes) ----
    const moving = doc.moving || null;
    const movingParts = { capsules: [], boxes: [] };
    if (moving && doc.plans.length && doc.plans[0].people) {
      const mat = material(COLORS.person, 0.7);
      const first = doc.plans[0].people[0];
      const cube = new T.BoxGeometry(1, 1, 1);
      for (let k = 0; k < moving.capsules; k++) {
        const o = 7 * k, r = first[o + 6];
        const length = Math.hypot(first[o + 3] - first[o], first[o + 4] - first[o + 1],
          first[o + 5] - first[o + 2]);
        const m = new T.Mesh(new T.CapsuleGeometry(r, length, 6, 16), mat);
        scene.add(m);
        layers.objects.push(m);
        movingParts.capsules.push({ mesh: m, r, length });
      }
      for (let k = 0; k < moving.boxes; k++) {
        const m = new T.Mesh(cube, mat);
        m.matrixAutoUpdate = false;
        scene.add(m);
        layers.objects.push(m);
        movingParts.boxes.push(m);
      }
    }

    // ---- controls ----
    const state = { plan: 0, t: 0, level: doc.level, playing: false };
    const planSelect = el('plan');
    doc.plans.forEach((p, i) => {
      const o = document.createElement('option');
      o.value = String(i);
      o.textContent = `${p.name} (${p.status}, ${p.duration.toFixed(2)} s)`;
      planSelect.appendChild(o);
    });
    if (!doc.plans.length) planSelect.disabled = true;
    const levelSelect = el('level');
    doc.robotBalls.forEach((_, i) => {
      const o = document.createElement('option');
      o.value = String(i);
      o.textContent = `level ${i}`;
      levelSelect.appendChild(o);
    });
    const show = { capsules: el('show-capsules'), meshes: el('show-meshes'),
      robotBalls: el('show-robot-balls'), objects: el('show-objects'),
      objectBalls: el('show-object-balls') };
    show.meshes.checked = doc.meshes.length > 0;
    show.meshes.disabled = doc.meshes.length === 0;
    show.robotBalls.checked = doc.showBalls;
    el('notes').textContent = doc.notes.join('\n');

    const slider = el('time');
    const plots = [makePlot(el('plot-danger'), 'danger', (p) => p.danger, ''),
      makePlot(el('plot-clearance'), 'clearance', (p) => p.clearance, ' m')];

    function plan() { return doc.plans[state.plan]; }

    // The sample interval holding t, and the fraction of the way through it.
    function locate(p, t) {
      const ts = p.t;
      if (ts.length < 2 || t <= ts[0]) return [0, 0, 0];
      if (t >= ts[ts.length - 1]) return [ts.length - 1, ts.length - 1, 0];
      let lo = 0, hi = ts.length - 1;
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (ts[mid] <= t) lo = mid; else hi = mid;
      }
      return [lo, hi, (t - ts[lo]) / (ts[hi] - ts[lo])];
    }

    const yAxis = new T.Vector3(0, 1, 0), va = new T.Vector3(), vb = new T.Vector3();
    function applyPeople(p, i, j, u) {
      if (!moving || !p.people) return;
      const A = p.people[i], B = p.people[j];
      const v = (k) => A[k] + u * (B[k] - A[k]);
      movingParts.capsules.forEach((c, k) => {
        const o = 7 * k, r = v(o + 6);
        va.set(v(o), v(o + 1), v(o + 2));
        vb.set(v(o + 3), v(o + 4), v(o + 5));
        const axis = vb.clone().sub(va), length = axis.length();
        c.mesh.position.copy(va).add(vb).multiplyScalar(0.5);
        if (length > 1e-9) c.mesh.quaternion.setFromUnitVectors(yAxis, axis.normalize());
        const across = c.r > 0 ? r / c.r : 1;
        c.mesh.scale.set(across, (length + 2 * r) / Math.max(c.length + 2 * c.r, 1e-9), across);
      });
      movingParts.boxes.forEach((m, k) => {
        const o = 7 * moving.capsules + 15 * k;
        const c = [v(o), v(o + 1), v(o + 2)], size = [2 * v(o + 3), 2 * v(o + 4), 2 * v(o + 5)];
        const r = (row, col) => v(o + 6 + 3 * row + col) * size[col];
        m.matrix.set(r(0, 0), r(0, 1), r(0, 2), c[0], r(1, 0), r(1, 1), r(1, 2), c[1],
          r(2, 0), r(2, 1), r(2, 2), c[2], 0, 0, 0, 1);
      });
    }

    const qa = new T.Quaternion(), qb = new T.Quaternion();
    function applyPose() {
      const p = plan();
      if (!p) return;
      const [i, j, u] = locate(p, state.t);
      applyPeople(p, i, j, u);
      const A = p.poses[i], B = p.poses[j];
      for (let f = 1; f <= dof; f++) {
        const k = 7 * (f - 1);
        frames[f].position.set(A[k] + u * (B[k] - A[k]), A[k + 1] + u * (B[k + 1] - A[k + 1]),
          A[k + 2] + u * (B[k + 2] - A[k + 2]));
        qa.set(A[k + 3], A[k + 4], A[k + 5], A[k + 6]);
        qb.set(B[k + 3], B[k + 4], B[k + 5], B[k + 6]);
        frames[f].quaternion.slerpQuaternions(qa, qb, u);
      }
    }

    function value(series, p) {
      const [i, j, u] = locate(p, state.t);
      const a = series[i], b = series[j];
      if (a === null || b === null) return null;
      return a + u * (b - a);
    }

    function recolour() {
      const p = plan();
      excluded = new Set(p ? p.excluded : []);
      doc.objects.forEach((o, i) => {
        objectMats[i].color.setHex(excluded.has(o.name) ? COLORS.excluded : COLORS[o.kind]);
      });
      layers.objectBalls.forEach(([m], level) => {
        doc.objectBalls[level].forEach((b, i) => m.setColorAt(i, new T.Color(objectColor(b[0]))));
        if (m.instanceColor) m.instanceColor.needsUpdate = true;
      });
    }

    function visibility() {
      for (const key of ['capsules', 'meshes', 'objects']) {
        for (const m of layers[key]) m.visible = show[key].checked;
      }
      for (const key of ['robotBalls', 'objectBalls']) {
        layers[key].forEach((group, level) => {
          for (const m of group) m.visible = show[key].checked && level === state.level;
        });
      }
    }

    function readout() {
      const p = plan();
      if (!p) { el('readout').textContent = 'no plan'; return; }
      const d = value(p.danger, p), c = value(p.clearance, p);
      const [i, j, u] = locate(p, state.t);
      const action = p.actions ? `  ${p.actions[u < 0.5 ? i : j]}` : '';
      el('readout').textContent = `t = ${state.t.toFixed(2)} / ${p.duration.toFixed(2)} s` +
        action +
        `  danger ${d === null ? '-' : d.toFixed(4)}` +
        `  clearance ${c === null ? '-' : c.toFixed(3) + ' m'}` +
        (p.excluded.length ? `  (not obstacles: ${p.excluded.join(', ')})` : '');
    }

    function render() {
      const w = canvas.clientWidth, h = canvas.clientHeight;
      if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) ||
          canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
        renderer.setSize(w, h, false);
        camera.aspect = w / Math.max(h, 1);
        camera.updateProjectionMatrix();
      }
      renderer.render(scene, camera);
    }

    function update() {
      applyPose();
      visibility();
      readout();
      const p = plan();
      slider.max = p ? String(p.duration) : '0';
      slider.value = String(state.t);
      plots.forEach((pl) => pl.draw(p, state.t));
      render();
    }

    function seek(t) {
      const p = plan();
      state.t = p ? Math.min(Math.max(t, 0), p.duration) : 0;
      update();
    }

    function selectPlan(i) {
      state.plan = Math.min(Math.max(i, 0), Math.max(doc.plans.length - 1, 0));
      planSelect.value = String(state.plan);
      recolour();
      seek(state.t);
    }

    function selectLevel(l) {
      state.level = Math.min(Math.max(l, 0), doc.robotBalls.length - 1);
      levelSelect.value = String(state.level);
      update();
    }

    function fromHash() {
      const h = new URLSearchParams(location.hash.replace(/^#/, ''));
      if (h.has('plan')) state.plan = Number(h.get('plan')) || 0;
      if (h.has('level')) state.level = Number(h.get('level'));
      if (h.has('balls')) show.robotBalls.checked = show.objectBalls.checked = h.get('balls') !== '0';
      selectLevel(Number.isFinite(state.level) ? state.level : doc.level);
      selectPlan(state.plan);
      if (h.has('t')) {
        const p = plan();
        seek(h.get('t') === 'end' ? (p ? p.duration : 0) : Number(h.get('t')) || 0);
      }
    }

    let last = null;
    function tick(now) {
      if (!state.playing) return;
      const p = plan();
      if (last !== null) state.t += (now - last) / 1000;
      last = now;
      if (!p || state.t >= p.duration) {
        state.t = p ? p.duration : 0;
        state.playing = false;
        el('play').textContent = 'play';
      }
      update();
      if (state.playing) requestAnimationFrame(tick);
    }
    el('play').addEventListener('click', () => {
      const p = plan();
      state.playing = !state.playing;
      el('play').textContent = state.playing ? 'pause' : 'play';
      if (state.playing) {
        if (p && state.t >= p.duration) state.t = 0;
        last = null;
        requestAnimationFrame(tick);
      }
    });
    slider.addEventListener('input', () => seek(Number(slider.value)));
    planSelect.addEventListener('change', () => selectPlan(Number(planSelect.value)));
    levelSelect.addEventListener('change', () => selectLevel(Number(levelSelect.value)));
    Object.values(show).forEach((box) => box.addEventListener('change', update));
    plots.forEach((pl) => pl.onSeek(seek));
    window.addEventListener('hashchange', fromHash);
    window.addEventListener('resize', update);

    // ---- the camera looks at everything from the front-right, above ----
    applyPose();
    const box = new T.Box3();
    scene.traverse((o) => { if (o.isMesh && !o.isInstancedMesh) box.expandByObject(o); });
    for (const g of frames) box.expandByObject(g);
    const centre = box.getCenter(new T.Vector3());
    const size = Math.max(box.getSize(new T.Vector3()).length(), 0.5);
    camera.position.copy(centre).add(new T.Vector3(0.9, -1.2, 0.8).normalize()
      .multiplyScalar(size * 1.35));
    const controls = new T.OrbitControls(camera, canvas);
    controls.target.copy(centre);
    controls.update();
    controls.addEventListener('change', render);
    const grid = new T.GridHelper(Math.ceil(size * 2), Math.ceil(size * 2) * 10, 0xb0b4ba,
      0xdde0e4);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(centre.x, centre.y, box.min.z);
    scene.add(grid);

    fromHash();
    window.safeplanViewer = { seek, selectPlan, selectLevel, state, doc };
    if (new URLSearchParams(location.hash.replace(/^#/, '')).get('probe') === '1') {
      probe();
    }

    // For the tests (#probe=1): the canvas at the slider's start and end, moved as a user
    // moves it (an input event), and with the robot hidden (at the end, then at the start), as
    // PNG data URLs in #probe.
    function probe() {
      const snap = () => { render(); return canvas.toDataURL('image/png'); };
      const slide = (v) => { slider.value = String(v); slider.dispatchEvent(new Event('input')); };
      const shots = {};
      slide(0);
      shots.start = snap();
      slide(plan() ? plan().duration : 0);
      shots.end = snap();
      frames.forEach((g) => { g.visible = false; });
      shots.hidden = snap();
      slide(0);
      shots.hiddenStart = snap(); // a person who moves (doc.moving) differs from shots.hidden
      frames.forEach((g) => { g.visible = true; });
      render();
      const out = document.createElement('pre');
      out.id = 'probe';
      out.hidden = true;
      out.textContent = JSON.stringify(shots);
      document.body.appendChild(out);
    }
  }

  // A small plot of one series per plan against time, with a cursor at t; a click seeks.
  function makePlot(canvas, label, series, unit) {
    const ctx = canvas.getContext('2d');
    let current = null, seekTo = null;
    function xy(p, t, v, lo, hi) {
      const w = canvas.width, h = canvas.height, pad = 28;
      const x = pad + (p.duration > 0 ? t / p.duration : 0) * (w - pad - 6);
      const y = h - 14 - (hi > lo ? (v - lo) / (hi - lo) : 0.5) * (h - 26);
      return [x, y];
    }
    function draw(p, t) {
      current = p;
      const w = canvas.width, h = canvas.height;
      ctx.clearRect(0, 0, w, h);
      ctx.fillStyle = '#fff';
      ctx.fillRect(0, 0, w, h);
      ctx.font = '11px sans-serif';
      ctx.fillStyle = '#333';
      ctx.textAlign = 'right';
      ctx.fillText(label + (unit ? ` [${unit.trim()}]` : ''), w - 6, 11);
      ctx.textAlign = 'left';
      if (!p) return;
      const s = series(p).filter((v) => v !== null);
      if (!s.length) return;
      const lo = Math.min(0, ...s), hi = Math.max(...s);
      ctx.fillText(hi.toPrecision(3), 2, 20);
      ctx.fillText(lo.toPrecision(2), 2, h - 14);
      ctx.strokeStyle = '#1f77b4';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      let pen = false;
      series(p).forEach((v, i) => {
        if (v === null) { pen = false; return; }
        const [x, y] = xy(p, p.t[i], v, lo, hi);
        if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
        pen = true;
      });
      ctx.stroke();
      const [cx] = xy(p, t, lo, lo, hi);
      ctx.strokeStyle = '#d62728';
      ctx.beginPath();
      ctx.moveTo(cx, 14);
      ctx.lineTo(cx, h - 12);
      ctx.stroke();
      ctx.fillStyle = '#666';
      ctx.fillText('0', 26, h - 2);
      ctx.fillText(p.duration.toFixed(1) + ' s', w - 40, h - 2);
    }
    function pick(e) {
      if (!current || !seekTo) return;
      const r = canvas.getBoundingClientRect();
      const x = (e.clientX - r.left) * (canvas.width / r.width);
      const u = (x - 28) / (canvas.width - 34);
      seekTo(Math.min(Math.max(u, 0), 1) * current.duration);
    }
    canvas.addEventListener('mousedown', (e) => { pick(e); canvas.dataset.drag = '1'; });
    canvas.addEventListener('mousemove', (e) => { if (canvas.dataset.drag) pick(e); });
    window.addEventListener('mouseup', () => { delete canvas.dataset.drag; });
    return { draw, onSeek: (f) => { seekTo = f; } };
  }

  try {
    main(JSON.parse(document.getElementById('safeplan-data').textContent));
    if (statusEl.className !== 'error') statusEl.textContent = 'ready';
  } catch (e) {
    fail((e && e.stack) || String(e));
  }
})();
