/* limber animate: the player shared by both pages. The data is the JSON the page was written
 * with (limber-data); draw(frame) is the page's. The slider, play/pause, speed and the URL
 * fragment (#t=SECONDS&play=1&KEY=VALUE for the page's number inputs) all go through setFrame,
 * and after each drawing the page's state is written into the DOM (data-status, data-frame,
 * data-time on <body>) so that a test can read it back with chromium --dump-dom. */
var limber = (function () {
  'use strict';
  var body = document.body;
  function fail(msg) {
    var e = document.getElementById('error');
    body.setAttribute('data-status', 'error: ' + msg);
    if (e) { e.hidden = false; e.textContent = 'error: ' + msg; }
  }
  window.addEventListener('error', function (ev) { fail(ev.message || String(ev)); });
  var data = JSON.parse(document.getElementById('limber-data').textContent);
  var t = data.t, n = t.length;
  var slider = document.getElementById('slider'), playBtn = document.getElementById('play');
  var speedSel = document.getElementById('speed'), timeOut = document.getElementById('time');
  var state = { frame: 0, playing: false, simTime: t[0], last: null, draw: null };
  slider.min = 0; slider.max = n - 1; slider.step = 1; slider.value = 0;
  function fmt(x) { return (Math.abs(x) < 1e4 ? x.toFixed(3) : x.toExponential(4)); }
  function show(i) {
    state.frame = i;
    slider.value = i;
    timeOut.textContent = 't = ' + fmt(t[i]) + ' s';
    if (state.draw) { state.draw(i); }
    body.setAttribute('data-frame', String(i));
    body.setAttribute('data-time', String(t[i]));
    if (!/^error/.test(body.getAttribute('data-status') || '')) {
      body.setAttribute('data-status', 'ok');
    }
  }
  /* The last frame at or before time x. */
  function frameAt(x) {
    var lo = 0, hi = n - 1;
    if (!(x > t[0])) { return 0; }
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (t[mid] <= x) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }
  function setPlaying(on) {
    state.playing = on && n > 1;
    playBtn.textContent = state.playing ? 'Pause' : 'Play';
    state.last = null;
    if (state.playing) {
      if (state.frame >= n - 1) { show(0); }
      state.simTime = t[state.frame];
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!state.playing) { return; }
    if (state.last !== null) {
      state.simTime += (now - state.last) / 1000 * Number(speedSel.value);
      if (state.simTime > t[n - 1]) { state.simTime = t[0]; }
      var i = frameAt(state.simTime);
      if (i !== state.frame) { show(i); }
    }
    state.last = now;
    requestAnimationFrame(tick);
  }
  slider.addEventListener('input', function () {
    show(Number(slider.value));
    state.simTime = t[state.frame];
  });
  playBtn.addEventListener('click', function () { setPlaying(!state.playing); });
  function start(draw) {
    state.draw = draw;
    var frag = {}, play = true;
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) { frag[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || ''); }
    });
    Object.keys(frag).forEach(function (k) {
      var el = document.getElementById(k);
      if (el && el.tagName === 'INPUT' && k !== 'slider') {
        if (el.type === 'checkbox') { el.checked = frag[k] === '1'; } else { el.value = frag[k]; }
        el.dispatchEvent(new Event('input'));
      }
    });
    show(0);
    if ('t' in frag) {
      /* as a person would: move the slider, and let its input handler draw */
      slider.value = frameAt(Number(frag.t));
      slider.dispatchEvent(new Event('input'));
      play = frag.play === '1';
    }
    setPlaying(play);
  }
  return { data: data, start: start, redraw: function () { show(state.frame); }, fail: fail };
})();
