'use strict';
// The browser view of tofnav serve. States arrive on the event stream (api/events); the image is
// polled (api/image.png, the next request once the previous one is drawn, at most 10 per
// second). Nothing old may look live: the shown validity is the worse of the server's and this
// page's own watchdog (no event for 150 ms: stale; for 500 ms, or the stream broken: lost), and
// every age shown is the age at sending plus the time since the event arrived.
(() => {
  const STALE_MS = 150;
  const LOST_MS = 500;
  const IMAGE_PERIOD_MS = 100;
  const RANK = { current: 0, unverified: 1, stale: 2, none: 3, lost: 4 };
  const WITH_NUMBERS = ['current', 'stale', 'unverified'];
  const GAUGES = {
    ri: { key: 'radiographic_inclination_deg', min: 0, max: 80, zone: [30, 50] },
    ra: { key: 'radiographic_anteversion_deg', min: -10, max: 50, zone: [5, 25] },
  };
  const HISTORY = 120;  // states remembered by frame index, to match the (older) polled image
  const view = {
    state: null, receivedAt: 0, streamOpen: false, image: null, drawn: '',
    lastCurrent: null,    // {receivedAt, age_ms} of the last current reading: the angles' age
    frames: new Map(),    // state index -> {receivedAt, age_ms}: the age of the image's frame
    overlays: new Map(),  // overlay.image_index -> {overlay, live}: drawn over that image only
  };
  const $ = (id) => document.getElementById(id);

  function setText(id, text) {
    const element = $(id);
    if (element.textContent !== text) element.textContent = text;
  }
  function setData(element, name, value) {
    if (element.dataset[name] !== value) element.dataset[name] = value;
  }
  function formatAge(ms) {
    if (!Number.isFinite(ms)) return '—';
    return ms < 1000 ? `${Math.max(0, Math.round(ms))} ms` : `${(ms / 1000).toFixed(1)} s`;
  }
  function number(value, digits = 1) {
    return typeof value === 'number' && Number.isFinite(value) ? value.toFixed(digits) : '—';
  }

  // The validity to show now: the server's, made worse by the watchdog.
  function shownValidity(now) {
    if (!view.state) return view.streamOpen ? 'waiting' : 'lost';
    const since = now - view.receivedAt;
    let watchdog = 'current';
    if (!view.streamOpen || since > LOST_MS) watchdog = 'lost';
    else if (since > STALE_MS) watchdog = 'stale';
    const server = typeof view.state.validity === 'string' ? view.state.validity : 'none';
    const serverRank = server in RANK ? RANK[server] : RANK.lost;  // unknown: nothing live
    return RANK[watchdog] > serverRank ? watchdog : server;
  }
  function ageNow(now) {
    const sent = view.state && view.state.age_ms;
    return typeof sent === 'number' ? sent + (now - view.receivedAt) : NaN;
  }
  // How old the shown angles are: since their last current reading (else the state's age).
  function anglesAge(now) {
    const last = view.lastCurrent;
    return last && typeof last.age_ms === 'number' ? last.age_ms + (now - last.receivedAt)
      : ageNow(now);
  }

  // Why the watchdog holds the values back ('' while events arrive).
  function watchdogCause(now) {
    if (!view.state) return '';
    if (!view.streamOpen) return 'disconnected';
    const since = now - view.receivedAt;
    return since > STALE_MS ? `no data for ${formatAge(since)}` : '';
  }

  function buildGauge(id) {
    const g = GAUGES[id];
    const gauge = $(`${id}-gauge`);
    const at = (deg) => `${(100 * (deg - g.min)) / (g.max - g.min)}%`;
    const part = (cls, style) => {
      const div = document.createElement('div');
      div.className = cls;
      Object.assign(div.style, style);
      gauge.appendChild(div);
      return div;
    };
    part('track', {});
    part('zone', { left: at(g.zone[0]), width: `calc(${at(g.zone[1])} - ${at(g.zone[0])})` });
    for (let deg = g.min; deg <= g.max; deg += 10) part('tick', { left: at(deg) }).textContent = deg;
    g.plan = part('plan', { display: 'none' });
    g.needle = part('needle', { display: 'none' });
    g.at = at;
  }

  function renderAngle(id, validity, age, cause) {
    const g = GAUGES[id];
    const angles = view.state && view.state.angles;
    const value = angles ? angles[g.key] : undefined;
    const hasNumber = WITH_NUMBERS.includes(validity) && typeof value === 'number';
    let text = '—';
    let flag = validity === 'waiting' ? 'NO DATA' : 'NO READING';
    if (validity === 'lost') {
      text = 'LOST';
      flag = cause ? `LOST · ${cause}` : 'LOST';
    } else if (hasNumber) {
      text = value.toFixed(1);
      flag = validity === 'current' ? ''
        : `${validity.toUpperCase()} · ${formatAge(age)}${cause ? ` · ${cause}` : ''}`;
    }
    setData($(`${id}-card`), 'validity', validity);
    setData($(id), 'validity', validity);
    setText(id, text);
    setText(`${id}-flag`, flag);
    g.needle.style.display = hasNumber ? '' : 'none';
    if (hasNumber) g.needle.style.left = g.at(Math.min(g.max, Math.max(g.min, value)));
    const target = view.state && view.state.target ? view.state.target[g.key] : undefined;
    g.plan.style.display = typeof target === 'number' ? '' : 'none';
    if (typeof target === 'number') g.plan.style.left = g.at(target);
    setText(`${id}-target`, typeof target === 'number' ? `${number(target)}°` : '—');
  }

  function renderStatus(id, status) {
    const element = $(id);
    const text = typeof status === 'string' && status ? status : '—';
    setText(id, text);
    const cls = `chip ${text}`;
    if (element.className !== cls) element.className = cls;
  }

  function renderTools(tools) {
    const body = $('tools');
    const rows = Object.entries(tools || {});
    const signature = JSON.stringify(rows);
    if (body.dataset.signature === signature) return;
    body.dataset.signature = signature;
    body.replaceChildren(...rows.map(([name, status]) => {
      const row = document.createElement('tr');
      const th = document.createElement('th');
      th.textContent = `Tool ${name}`;
      const td = document.createElement('td');
      const chip = document.createElement('span');
      chip.className = `chip ${status}`;
      chip.textContent = status;
      td.appendChild(chip);
      row.append(th, td);
      return row;
    }));
  }

  function renderDetails(validity) {
    const s = view.state || {};
    const live = validity === 'current';
    setText('phase', s.phase ? s.phase.replace(/_/g, ' ') : '—');
    setText('next-step', s.next_step || '—');
    setText('frame-index', typeof s.index === 'number' ? String(s.index) : '—');
    setText('source', s.source || '—');
    renderStatus('reference-status', s.reference_status);
    renderStatus('impactor-status', s.impactor_status);
    setText('impactor-confirmed', s.impactor_confirmed === true ? 'confirmed' :
      s.impactor_confirmed === false ? 'not confirmed' : '');
    renderTools(s.tools);
    setText('reason', s.reason || '—');
    const a = WITH_NUMBERS.includes(validity) ? s.angles || {} : {};
    setText('oi', `${number(a.operative_inclination_deg)}°`);
    setText('oa', `${number(a.operative_anteversion_deg)}°`);
    setText('ai', `${number(a.anatomical_inclination_deg)}°`);
    setText('aa', `${number(a.anatomical_anteversion_deg)}°`);
    const zone = $('safe-zone');
    let zoneText = '—';
    let zoneClass = 'safe-zone old';
    if (WITH_NUMBERS.includes(validity) && typeof s.in_safe_zone === 'boolean') {
      zoneText = s.in_safe_zone ? 'IN SAFE ZONE' : 'OUTSIDE SAFE ZONE';
      zoneClass = live ? `safe-zone ${s.in_safe_zone ? 'in' : 'out'}` : 'safe-zone old';
      if (!live) zoneText += ` (${validity})`;
    }
    setText('safe-zone', zoneText);
    if (zone.className !== zoneClass) zone.className = zoneClass;
    const stats = s.stats || {};
    const latency = stats.latency_ms || {};
    setText('fps', number(stats.fps));
    setText('latency', `${number(latency.p50)} / ${number(latency.p99)} ms`);
    setText('processed', number(stats.frames_processed, 0));
    setText('dropped', number(stats.frames_dropped, 0));
    for (const cls of ['.status-panel', '.other-panel', '.workflow', 'footer']) {
      document.querySelector(cls).classList.toggle('old', !live);
    }
  }

  function remember(map, key, value) {
    map.delete(key);
    map.set(key, value);
    while (map.size > HISTORY) map.delete(map.keys().next().value);
  }

  // The image's age: its frame's age at sending plus the time since, else since it arrived.
  function imageAge(now) {
    const frame = view.frames.get(view.image.index);
    return frame && typeof frame.age_ms === 'number' ? frame.age_ms + (now - frame.receivedAt)
      : now - view.image.receivedAt;
  }

  function drawImage(validity) {
    const canvas = $('image');
    const frame = canvas.parentElement;
    const image = view.image;
    const now = performance.now();
    const age = image ? imageAge(now) : NaN;
    const old = !image || !(age <= LOST_MS) || validity === 'lost';
    frame.classList.toggle('old', old);
    setText('image-flag', image ? 'IMAGE NOT LIVE' : 'NO IMAGE');
    if (!image) return;
    const stateIndex = view.state ? view.state.index : undefined;
    setText('image-caption', `image frame ${image.index}, age ${formatAge(age)}` +
      (typeof stateIndex === 'number' ? ` · angles frame ${stateIndex}` : ''));
    const drawn = `${image.index} ${validity} ${old}`;  // redraw only on a change
    if (view.drawn === drawn) return;
    view.drawn = drawn;
    if (canvas.width !== image.bitmap.width) canvas.width = image.bitmap.width;
    if (canvas.height !== image.bitmap.height) canvas.height = image.bitmap.height;
    const ctx = canvas.getContext('2d');
    ctx.drawImage(image.bitmap, 0, 0);
    const overlay = view.overlays.get(image.index);
    if (overlay && !old) {
      const live = validity === 'current' && overlay.live;
      drawOverlay(ctx, overlay.overlay, live, canvas.width / (overlay.overlay.width || canvas.width));
    }
  }

  function drawOverlay(ctx, overlay, live, scale) {
    ctx.save();
    ctx.scale(scale, scale);
    ctx.lineWidth = 3 / scale;
    const outline = Array.isArray(overlay.impactor) ? overlay.impactor : [];
    if (outline.length > 1) {
      ctx.strokeStyle = live ? '#38c8f0' : '#8796a8';
      ctx.setLineDash(live ? [] : [8, 6]);
      ctx.beginPath();
      outline.forEach(([u, v], k) => (k ? ctx.lineTo(u, v) : ctx.moveTo(u, v)));
      ctx.closePath();
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.strokeStyle = live ? '#3fb950' : '#8796a8';
    for (const [u, v] of Array.isArray(overlay.markers) ? overlay.markers : []) {
      ctx.beginPath();
      ctx.arc(u, v, 9, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.restore();
  }

  function render() {
    const now = performance.now();
    const validity = shownValidity(now);
    const age = ageNow(now);
    document.body.dataset.validity = validity;
    const label = { waiting: 'CONNECTING', none: 'NO READING' }[validity] || validity.toUpperCase();
    setText('validity', label);
    setText('age', formatAge(age));
    setText('stream', view.streamOpen ? 'connected' : 'disconnected');
    const cause = watchdogCause(now);
    renderAngle('ri', validity, anglesAge(now), cause);
    renderAngle('ra', validity, anglesAge(now), cause);
    renderDetails(validity);
    drawImage(validity);
  }

  function connect() {
    const events = new EventSource('api/events');
    events.onopen = () => { view.streamOpen = true; render(); };
    events.onmessage = (message) => {
      let state;
      try { state = JSON.parse(message.data); } catch (e) { return; }
      view.state = state;
      view.receivedAt = performance.now();
      if (state.validity === 'current' && state.angles) {
        view.lastCurrent = { receivedAt: view.receivedAt, age_ms: state.age_ms };
      }
      if (typeof state.index === 'number') {
        remember(view.frames, state.index, { receivedAt: view.receivedAt, age_ms: state.age_ms });
      }
      const overlay = state.overlay;
      if (overlay && typeof overlay.image_index === 'number') {
        remember(view.overlays, overlay.image_index,
          { overlay, live: state.validity === 'current' });
      }
      view.streamOpen = true;
      render();
    };
    events.onerror = () => { view.streamOpen = false; render(); };  // EventSource reconnects
  }

  async function pollImage() {
    const started = performance.now();
    let wait = 0;
    try {
      const response = await fetch('api/image.png', { cache: 'no-store' });
      if (response.ok) {
        const index = Number(response.headers.get('X-Frame-Index'));
        const bitmap = await createImageBitmap(await response.blob());
        if (view.image) view.image.bitmap.close();
        view.image = { bitmap, index, receivedAt: performance.now() };
        drawImage(shownValidity(performance.now()));
      } else {
        wait = 400;
      }
    } catch (e) {
      wait = 400;
    }
    setTimeout(pollImage, Math.max(wait, IMAGE_PERIOD_MS - (performance.now() - started)));
  }

  buildGauge('ri');
  buildGauge('ra');
  render();
  connect();
  pollImage();
  setInterval(render, 25);  // the watchdog: ages and validity move on without events
})();
