// diametral report: the robot animation. Reads the samples from #anim-data and moves the
// pre-built SVG elements of #anim-svg. Time runs at true scale times the chosen speed.
(function () {
  'use strict';
  var dataEl = document.getElementById('anim-data');
  var svg = document.getElementById('anim-svg');
  if (!dataEl || !svg) {
    return;
  }
  var D = JSON.parse(dataEl.textContent);
  var n = D.t.length;
  if (n === 0) {
    return;
  }
  var N = D.legs;
  var ends = 2 * N;
  var phi = 180 / N;
  var t0 = D.t[0];
  var tEnd = D.t[n - 1];
  var el = function (id) { return document.getElementById(id); };
  var world = el('world');
  var core = el('core');
  var center = el('center');
  var mark = el('end1-mark');
  var trace = el('trace');
  var status = el('status');
  var timeLabel = el('time');
  var play = el('play');
  var scrub = el('scrub');
  var speedSel = el('speed');
  var legs = [];
  for (var e = 0; e < ends; e++) {
    legs.push(el('end-' + (e + 1)));
  }
  var contactEls = [el('contact-0'), el('contact-1')];
  var px = function (z) { return D.margin + (z - D.zMin) * D.scale; };
  var py = function (y) { return D.baseY - y * D.scale; };
  var tracePts = new Array(n);
  for (var i = 0; i < n; i++) {
    tracePts[i] = px(D.z[i]).toFixed(1) + ',' + py(D.y[i]).toFixed(1);
  }
  var stall = null;
  var fall = null;
  for (var k = 0; k < D.events.length; k++) {
    if (D.events[k].kind === 'stall_apex' && stall === null) { stall = D.events[k]; }
    if (D.events[k].kind === 'fall_back' && fall === null) { fall = D.events[k]; }
  }

  // Last sample index with t[i] <= t (the later row at an event instant: the new mode).
  function rowAt(t) {
    var lo = 0;
    var hi = n - 1;
    if (t <= D.t[0]) { return 0; }
    if (t >= D.t[hi]) { return hi; }
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (D.t[mid] <= t) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }
  function lerp(a, b, s) { return a + (b - a) * s; }
  function fmt(x, d) { return (Math.round(x * Math.pow(10, d)) / Math.pow(10, d)).toFixed(d); }

  var state = { t: t0, playing: false, speed: 1, last: null };

  function contactsOf(phase, cycle) {
    if (phase === 2) { return [(cycle + 1) % ends]; }
    return [cycle % ends, (cycle + 1) % ends];
  }

  function draw() {
    var t = state.t;
    var i = rowAt(t);
    var j = i + 1 < n && D.t[i + 1] > D.t[i] ? i + 1 : i;
    var s = j > i ? (t - D.t[i]) / (D.t[j] - D.t[i]) : 0;
    s = Math.max(0, Math.min(1, s));
    var z = lerp(D.z[i], D.z[j], s);
    var y = lerp(D.y[i], D.y[j], s);
    var ang = lerp(D.angle[i], D.angle[j], s);
    var phase = D.phase[i];
    var cycle = D.cycle[i];
    var cx = px(z);
    var cy = py(y);
    // Camera: follow the robot when the run is wider than the stage.
    var off = 0;
    if (D.worldWidth > D.viewWidth) {
      off = Math.max(0, Math.min(D.worldWidth - D.viewWidth, cx - D.viewWidth / 2));
    }
    world.setAttribute('transform', 'translate(' + (-off).toFixed(1) + ',0)');
    core.setAttribute('cx', cx.toFixed(2));
    core.setAttribute('cy', cy.toFixed(2));
    center.setAttribute('cx', cx.toFixed(2));
    center.setAttribute('cy', cy.toFixed(2));
    var contacts = contactsOf(phase, cycle);
    var stalled = stall !== null && t >= stall.t;
    var colour = stalled ? '#c01c28' : '#0072b2';
    core.setAttribute('stroke', colour);
    core.setAttribute('fill', colour);
    var ci = 0;
    for (var e = 0; e < ends; e++) {
      var p = e < N ? lerp(D.ends[e][i], D.ends[e][j], s) : D.travel - lerp(D.ends[e - N][i], D.ends[e - N][j], s);
      p = Math.max(0, p);
      var a = (ang + e * phi) * Math.PI / 180;
      var ca = Math.cos(a);
      var sa = Math.sin(a);
      var x1 = cx + D.r * D.scale * ca;
      var y1 = cy - D.r * D.scale * sa;
      var x2 = cx + (D.r + p) * D.scale * ca;
      var y2 = cy - (D.r + p) * D.scale * sa;
      var leg = legs[e];
      leg.setAttribute('x1', x1.toFixed(2));
      leg.setAttribute('y1', y1.toFixed(2));
      leg.setAttribute('x2', x2.toFixed(2));
      leg.setAttribute('y2', y2.toFixed(2));
      var isContact = contacts.indexOf(e) >= 0;
      leg.setAttribute('stroke-width', isContact ? '6' : '4');
      leg.setAttribute('stroke', isContact ? '#d55e00' : colour);
      if (isContact && ci < contactEls.length) {
        contactEls[ci].setAttribute('cx', x2.toFixed(2));
        contactEls[ci].setAttribute('cy', y2.toFixed(2));
        contactEls[ci].setAttribute('visibility', 'visible');
        ci++;
      }
      if (e === 0) {
        mark.setAttribute('x1', cx.toFixed(2));
        mark.setAttribute('y1', cy.toFixed(2));
        mark.setAttribute('x2', x1.toFixed(2));
        mark.setAttribute('y2', y1.toFixed(2));
      }
    }
    for (; ci < contactEls.length; ci++) {
      contactEls[ci].setAttribute('visibility', 'hidden');
    }
    var pts = tracePts.slice(0, i + 1);
    if (s > 0) { pts.push(cx.toFixed(1) + ',' + cy.toFixed(1)); }
    trace.setAttribute('points', pts.join(' '));
    // Status line.
    var beta = lerp(D.beta[i], D.beta[j], s);
    var theta = lerp(D.theta[i], D.theta[j], s);
    var text = 't = ' + fmt(t, 3) + ' s \u00b7 cycle ' + cycle + ' \u00b7 ';
    if (phase === 2) {
      text += 'Phase II, pivot end ' + (contacts[0] + 1) + ', \u03b2 = ' + fmt(beta, 2) + '\u00b0';
    } else {
      text += 'Phase I, contacts ends ' + (contacts[0] + 1) + ' and ' + (contacts[1] + 1) +
        ', \u03b8 = ' + fmt(theta, 2) + '\u00b0';
    }
    if (fall !== null && t >= fall.t) {
      text += ' \u2014 fell back at t = ' + fmt(fall.t, 3) + ' s: run ended (stalled)';
    } else if (stalled) {
      text += ' \u2014 Phase II stall at \u03b2 = ' + fmt(stall.beta, 2) + '\u00b0 (t = ' + fmt(stall.t, 3) +
        ' s): falling back';
    }
    // A force check failing now (the shaded intervals of the force plot).
    var failing = null;
    var fails = D.fails || [];
    for (var q = 0; q < fails.length; q++) {
      if (t >= fails[q].t0 && t <= fails[q].t1) { failing = fails[q]; break; }
    }
    if (failing !== null) {
      text += ' \u2014 force check fails: ' + failing.what;
    }
    status.textContent = text;
    status.className = (stalled || failing !== null) ? 'status alert' : 'status';
    svg.setAttribute('data-failing', failing !== null ? '1' : '0');
    timeLabel.textContent = 't = ' + fmt(t, 3) + ' s';
    scrub.value = String(t);
    svg.setAttribute('data-t', fmt(t, 4));
    play.textContent = state.playing ? 'Pause' : 'Play';
  }

  function frame(now) {
    if (!state.playing) { return; }
    if (state.last === null) { state.last = now; }
    var dt = (now - state.last) / 1000;
    state.last = now;
    state.t += dt * state.speed;
    if (state.t >= tEnd) {
      state.t = tEnd;
      state.playing = false;
    }
    draw();
    if (state.playing) { window.requestAnimationFrame(frame); }
  }

  function setTime(t) {
    var x = Number(t);
    if (!isFinite(x)) { return; }
    state.t = Math.max(t0, Math.min(tEnd, x));
    draw();
  }
  function doPlay() {
    if (state.playing) { return; }
    if (state.t >= tEnd) { state.t = t0; }
    state.playing = true;
    state.last = null;
    draw();
    window.requestAnimationFrame(frame);
  }
  function doPause() {
    state.playing = false;
    draw();
  }

  play.addEventListener('click', function () {
    if (state.playing) { doPause(); } else { doPlay(); }
  });
  scrub.addEventListener('input', function () { setTime(scrub.value); state.last = null; });
  speedSel.addEventListener('change', function () {
    var v = Number(speedSel.value);
    state.speed = isFinite(v) && v > 0 ? v : 1;
  });

  function fromHash() {
    var h = window.location.hash;
    var m = /^#t=([0-9.eE+-]+)$/.exec(h);
    if (m) {
      doPause();
      setTime(m[1]);
    } else if (h === '#play') {
      doPlay();
    }
  }
  window.addEventListener('hashchange', fromHash);

  window.diametralAnim = {
    setTime: setTime,
    play: doPlay,
    pause: doPause,
    get t() { return state.t; },
    get playing() { return state.playing; }
  };
  draw();
  fromHash();
}());
