/* limber animate --bending: the elastic line w(x), its slope w'(x) and curvature w''(x) at one
 * instant (the paper's Fig. 5 and 6), and the vehicle's axis deflected at its true length with
 * the deflection exaggerated. Each piece between two stations is the cubic limber computed
 * (anim_spline.c): a cubic Hermite of the values and slopes at its ends, whose second
 * derivative is linear between the stations' curvatures. */
(function () {
  'use strict';
  var D = limber.data, s = D.stations, ns = s.length, nf = D.t.length;
  var canvas = document.getElementById('plot'), ctx = canvas.getContext('2d');
  var exag = document.getElementById('exag'), norm = document.getElementById('normalized');
  var SUB = 16; /* points drawn per interval */
  function maxAbs(rows) {
    var m = 0;
    for (var k = 0; k < rows.length; k++) {
      for (var i = 0; i < rows[k].length; i++) {
        var v = Math.abs(rows[k][i]);
        if (v > m && isFinite(v)) { m = v; }
      }
    }
    return m > 0 ? m : 1;
  }
  var amp = { w: maxAbs(D.w), d1: maxAbs(D.d1), d2: maxAbs(D.d2) };
  var L = s[ns - 1] - s[0];
  function nice(x, down) {
    var p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p;
    var c = down ? (m >= 5 ? 5 : m >= 2 ? 2 : 1) : (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10);
    return c * p;
  }
  if (!(Number(exag.value) > 0)) { exag.value = String(nice(0.06 * L / amp.w, true)); }
  /* The curves of frame f sampled along x: value, slope, curvature. */
  function sample(f) {
    var w = D.w[f], d = D.d1[f], c = D.d2[f], out = { x: [], w: [], d1: [], d2: [] };
    for (var i = 0; i + 1 < ns; i++) {
      var h = s[i + 1] - s[i];
      for (var j = (i === 0 ? 0 : 1); j <= SUB; j++) {
        var u = j / SUB, u2 = u * u, u3 = u2 * u;
        out.x.push(s[i] + u * h);
        out.w.push((2 * u3 - 3 * u2 + 1) * w[i] + (u3 - 2 * u2 + u) * h * d[i] +
                   (-2 * u3 + 3 * u2) * w[i + 1] + (u3 - u2) * h * d[i + 1]);
        out.d1.push((6 * u2 - 6 * u) / h * w[i] + (3 * u2 - 4 * u + 1) * d[i] +
                    (-6 * u2 + 6 * u) / h * w[i + 1] + (3 * u2 - 2 * u) * d[i + 1]);
        out.d2.push((1 - u) * c[i] + u * c[i + 1]);
      }
    }
    return out;
  }
  function ticks(lo, hi, want) {
    var step = nice((hi - lo) / want, false), out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return out;
  }
  function label(v) {
    var a = Math.abs(v);
    return a === 0 ? '0' : (a >= 1e4 || a < 1e-3) ? v.toExponential(1) : String(Number(v.toPrecision(4)));
  }
  var FONT = '12px DejaVu Sans, sans-serif';
  /* One panel: box {x, y, w, h} in CSS pixels, the y range, a curve and the station values. */
  function panel(box, ylo, yhi, title, xs, ys, sv, colour) {
    var X = function (x) { return box.x + (x - s[0]) / L * box.w; };
    var Y = function (y) { return box.y + (yhi - y) / (yhi - ylo) * box.h; };
    ctx.save();
    ctx.font = FONT;
    ctx.strokeStyle = '#ddd'; ctx.lineWidth = 1; ctx.fillStyle = '#333';
    ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
    ticks(ylo, yhi, 4).forEach(function (v) {
      ctx.beginPath(); ctx.moveTo(box.x, Y(v)); ctx.lineTo(box.x + box.w, Y(v)); ctx.stroke();
      ctx.fillText(label(v), box.x - 6, Y(v));
    });
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    ticks(s[0], s[ns - 1], 10).forEach(function (v) {
      ctx.beginPath(); ctx.moveTo(X(v), box.y); ctx.lineTo(X(v), box.y + box.h); ctx.stroke();
      ctx.fillText(label(v), X(v), box.y + box.h + 4);
    });
    ctx.strokeStyle = '#888';
    ctx.beginPath(); ctx.moveTo(box.x, Y(0)); ctx.lineTo(box.x + box.w, Y(0)); ctx.stroke();
    ctx.strokeStyle = '#000'; ctx.strokeRect(box.x, box.y, box.w, box.h);
    ctx.beginPath(); ctx.rect(box.x, box.y, box.w, box.h); ctx.clip();
    ctx.strokeStyle = colour; ctx.lineWidth = 2; ctx.beginPath();
    var pen = false;
    for (var k = 0; k < xs.length; k++) {
      if (!isFinite(ys[k])) { pen = false; continue; }
      if (pen) { ctx.lineTo(X(xs[k]), Y(ys[k])); } else { ctx.moveTo(X(xs[k]), Y(ys[k])); pen = true; }
    }
    ctx.stroke();
    ctx.lineWidth = 1.5; ctx.fillStyle = '#fff';
    for (var i = 0; i < ns; i++) {
      if (!isFinite(sv[i])) { continue; }
      ctx.beginPath(); ctx.arc(X(s[i]), Y(sv[i]), 4.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
    ctx.restore();
    ctx.save();
    ctx.font = FONT; ctx.fillStyle = '#000'; ctx.textAlign = 'left'; ctx.textBaseline = 'bottom';
    ctx.fillText(title, box.x, box.y - 4);
    ctx.restore();
  }
  /* The vehicle's axis at its length, the deflection k w drawn down (+z, body axes), a band
   * of the body's depth around it and the mass points as circles. */
  function vehicle(box, f, sm, k) {
    var scale = box.w / L, r = Math.min(box.h * 0.18, 0.035 * L * scale), cy = box.y + box.h / 2;
    var X = function (x) { return box.x + (x - s[0]) * scale; };
    var Y = function (w) { return cy + k * w * scale; };
    ctx.save();
    ctx.setLineDash([5, 4]); ctx.strokeStyle = '#999'; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(X(s[0]), cy); ctx.lineTo(X(s[ns - 1]), cy); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = 'rgba(31,119,180,0.15)'; ctx.strokeStyle = '#1f77b4';
    ctx.beginPath();
    for (var j = 0; j < sm.x.length; j++) { ctx.lineTo(X(sm.x[j]), Y(sm.w[j]) - r); }
    for (j = sm.x.length - 1; j >= 0; j--) { ctx.lineTo(X(sm.x[j]), Y(sm.w[j]) + r); }
    ctx.closePath(); ctx.fill(); ctx.stroke();
    ctx.lineWidth = 2; ctx.beginPath();
    for (j = 0; j < sm.x.length; j++) { ctx.lineTo(X(sm.x[j]), Y(sm.w[j])); }
    ctx.stroke();
    ctx.fillStyle = '#fff'; ctx.lineWidth = 1.5;
    for (var i = 0; i < ns; i++) {
      ctx.beginPath(); ctx.arc(X(s[i]), Y(D.w[f][i]), 4.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
    ctx.font = FONT; ctx.fillStyle = '#000'; ctx.textBaseline = 'bottom'; ctx.textAlign = 'left';
    ctx.fillText('the axis at its length (nose left), deflection \u00d7 ' + label(k) +
                 ', drawn down as +z', box.x, box.y + 12);
    ctx.restore();
  }
  var U = D.unit || '';
  var units = U === 'm' ? ['m', 'rad', '1/m'] : U ? [U, U + '/m', U + '/m\u00b2'] : ['', '', ''];
  function draw(f) {
    var dpr = window.devicePixelRatio || 1, W = Math.max(canvas.parentNode.clientWidth - 32, 480);
    var H = 760, left = 80, right = 20, pw = W - left - right;
    if (canvas.width !== Math.round(W * dpr)) {
      canvas.width = Math.round(W * dpr); canvas.height = Math.round(H * dpr);
      canvas.style.width = W + 'px'; canvas.style.height = H + 'px';
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, W, H);
    var sm = sample(f), n = norm.checked, k = Number(exag.value);
    vehicle({ x: left, y: 8, w: pw, h: 130 }, f, sm, k > 0 ? k : 1);
    var rows = [['w', D.signal, 'w', units[0]], ['d1', 'slope d' + D.signal + '/dx', 'd1', units[1]],
                ['d2', 'curvature d\u00b2' + D.signal + '/dx\u00b2', 'd2', units[2]]];
    var colours = ['#1f77b4', '#d62728', '#2ca02c'];
    rows.forEach(function (r, j) {
      var a = amp[r[0]], sc = n ? 1 / a : 1, lim = (n ? 1 : a) * 1.1;
      var ys = sm[r[2]].map(function (v) { return v * sc; });
      var sv = D[r[0]][f].map(function (v) { return v * sc; });
      var title = n ? r[1] + ' / max|' + r[1] + '| over the run' : r[1] + (r[3] ? ' (' + r[3] + ')' : '');
      panel({ x: left, y: 178 + j * 190, w: pw, h: 150 }, -lim, lim, title, sm.x, ys, sv, colours[j]);
    });
    ctx.font = FONT; ctx.fillStyle = '#000'; ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    ctx.fillText('station x (m, from the nose)', left + pw / 2, H - 18);
  }
  exag.addEventListener('input', limber.redraw);
  norm.addEventListener('input', limber.redraw);
  norm.addEventListener('change', limber.redraw);
  window.addEventListener('resize', limber.redraw);
  limber.start(draw);
})();
