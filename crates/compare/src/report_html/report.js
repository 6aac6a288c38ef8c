// The report page's behaviour: decode the embedded pixel data, draw the four
// views, keep their zoom and pan in step, and show the pixel under the
// pointer. Everything the page needs is in the page; it makes no request.
//
// Data (see embed.rs): float planes (R plane, G plane, B plane; row 0 on top)
// as half floats or f32, byte-shuffled, zlib, base64; the diff image as PNG,
// base64. Tests drive the page through window.strahlReport.
'use strict';
(() => {
  const byId = (id) => document.getElementById(id);
  const metrics = JSON.parse(byId('strahl-metrics').textContent);
  const W = metrics.width;
  const H = metrics.height;
  const N = W * H;
  const MIN_ZOOM = 1 / 64;
  const MAX_ZOOM = 512;

  // fitted: the views show the whole image, and follow the window's size.
  const state = { zoom: 1, ox: 0, oy: 0, exposure: 0, srgb: true, flipped: false, fitted: true };
  const pixels = { test: null, reference: null, flip: null };
  const names = ['test', 'reference', 'diff', 'flip'];
  const views = names.map((name) => {
    const figure = byId('view-' + name);
    const viewport = figure.querySelector('.viewport');
    return { name, figure, viewport, canvas: viewport.querySelector('canvas') };
  });
  const view = (name) => views[names.indexOf(name)];

  // ---- decoding ----------------------------------------------------------

  function bytesOf(id) {
    const node = byId(id);
    const text = node.textContent.trim();
    node.textContent = ''; // the text is no longer needed; let it go
    if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
    const binary = atob(text);
    const out = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
    return out;
  }

  // One zlib stream, inflated into a buffer of the size it must have.
  async function inflate(bytes, size, id) {
    const ds = new DecompressionStream('deflate');
    const writer = ds.writable.getWriter();
    // A corrupt stream rejects these too; the reader below reports it.
    writer.write(bytes).catch(() => {});
    writer.close().catch(() => {});
    const out = new Uint8Array(size);
    const reader = ds.readable.getReader();
    let at = 0;
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      if (at + value.length > size) throw new Error(`${id}: more data than ${size} bytes`);
      out.set(value, at);
      at += value.length;
    }
    if (at !== size) throw new Error(`${id}: ${at} bytes, expected ${size}`);
    return out;
  }

  // Every half float's value, by its 16 bits.
  const HALF = (() => {
    const t = new Float32Array(65536);
    for (let h = 0; h < 65536; h++) {
      const sign = h & 0x8000 ? -1 : 1;
      const e = (h >> 10) & 31;
      const m = h & 1023;
      if (e === 0) t[h] = sign * m * 2 ** -24;
      else if (e === 31) t[h] = m ? NaN : sign * Infinity;
      else t[h] = sign * (1 + m / 1024) * 2 ** (e - 15);
    }
    return t;
  })();

  // Decoded floats. Half floats stay as their two byte planes, unconverted
  // (a pass over millions of values costs more than the lookups): value(i)
  // reads one, and painting maps their 16 bits to display codes by table.
  class Floats {
    constructor(kind, bytes, count) {
      this.half = kind === 'f16';
      this.count = count;
      this.bytes = bytes;
      this.f32 = this.half ? null : new Float32Array(count);
      if (!this.half) {
        const bits = new Uint32Array(this.f32.buffer);
        const b = bytes;
        for (let i = 0; i < count; i++) {
          bits[i] = (b[i] | (b[count + i] << 8) | (b[2 * count + i] << 16) | (b[3 * count + i] << 24)) >>> 0;
        }
        this.bytes = null;
      }
    }

    value(i) {
      return this.half ? HALF[this.bytes[i] | (this.bytes[this.count + i] << 8)] : this.f32[i];
    }
  }

  async function floats(id, count) {
    const kind = byId(id).dataset.kind;
    if (kind === 'none') return null;
    if (kind !== 'f16' && kind !== 'f32') throw new Error(`${id}: unknown data kind ${kind}`);
    const bytes = await inflate(bytesOf(id), (kind === 'f16' ? 2 : 4) * count, id);
    return new Floats(kind, bytes, count);
  }

  async function pngBitmap(id) {
    return createImageBitmap(new Blob([bytesOf(id)], { type: 'image/png' }), {
      colorSpaceConversion: 'none',
      premultiplyAlpha: 'none',
    });
  }

  // ---- drawing -----------------------------------------------------------

  // Display code of every linear value in [0, 1], in steps of 1/65535, and
  // of every half float at the current exposure.
  const ENCODE = new Uint8Array(65536);
  const HALF_CODE = new Uint8Array(65536);
  const encode = (v) => ENCODE[v > 0 ? (v < 65535 ? (v + 0.5) | 0 : 65535) : 0]; // v in 1/65535; NaN: 0
  function buildCodes() {
    for (let i = 0; i < 65536; i++) {
      const v = i / 65535;
      const d = !state.srgb ? v : v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
      ENCODE[i] = Math.round(255 * d);
    }
    const m = 2 ** state.exposure * 65535;
    for (let h = 0; h < 65536; h++) HALF_CODE[h] = encode(HALF[h] * m);
  }

  const images = new Map(); // one ImageData per canvas, reused
  function imageFor(canvas) {
    if (!images.has(canvas)) images.set(canvas, canvas.getContext('2d').createImageData(W, H));
    return images.get(canvas);
  }

  // RGBA as one 32-bit word, in the platform's byte order.
  const LITTLE = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;
  const rgba = LITTLE
    ? (r, g, b) => (0xff000000 | (b << 16) | (g << 8) | r) >>> 0
    : (r, g, b) => ((r << 24) | (g << 16) | (b << 8) | 0xff) >>> 0;

  function paintLinear(canvas, img) {
    const image = imageFor(canvas);
    const d = new Uint32Array(image.data.buffer);
    if (img.half) {
      const b = img.bytes;
      const hi = img.count; // where the high bytes start
      const code = (k) => HALF_CODE[b[k] | (b[hi + k] << 8)];
      for (let i = 0; i < N; i++) d[i] = rgba(code(i), code(N + i), code(2 * N + i));
    } else {
      const f = img.f32;
      const m = 2 ** state.exposure * 65535;
      for (let i = 0; i < N; i++) d[i] = rgba(encode(f[i] * m), encode(f[N + i] * m), encode(f[2 * N + i] * m));
    }
    canvas.getContext('2d').putImageData(image, 0, 0);
  }

  function paintFlip(canvas, img) {
    const ramp = JSON.parse(byId('strahl-flip-colours').textContent);
    const colours = Uint32Array.from(ramp, ([r, g, b]) => rgba(r, g, b));
    const top = colours.length - 1;
    const index = (v) => (v > 0 ? (v < 1 ? Math.round(v * top) : top) : 0);
    const image = imageFor(canvas);
    const d = new Uint32Array(image.data.buffer);
    if (img.half) {
      const lut = new Uint32Array(65536);
      for (let h = 0; h < 65536; h++) lut[h] = colours[index(HALF[h])];
      const b = img.bytes;
      for (let i = 0; i < N; i++) d[i] = lut[b[i] | (b[N + i] << 8)];
    } else {
      for (let i = 0; i < N; i++) d[i] = colours[index(img.f32[i])];
    }
    canvas.getContext('2d').putImageData(image, 0, 0);
  }

  function displayText() {
    const ev = state.exposure;
    return `${ev >= 0 ? '+' : ''}${ev.toFixed(1)} EV · ${state.srgb ? 'sRGB' : 'linear'}`;
  }

  function paintImages() {
    if (!pixels.test) return;
    const shown = state.flipped ? pixels.reference : pixels.test;
    paintLinear(view('test').canvas, shown);
    paintLinear(view('reference').canvas, pixels.reference);
    for (const name of ['test', 'reference']) {
      view(name).figure.querySelector('.display-state').textContent = displayText();
    }
    byId('exposure-value').textContent = `${state.exposure >= 0 ? '+' : ''}${state.exposure.toFixed(1)} EV`;
  }

  // ---- zoom and pan, the same for every view ------------------------------

  function viewportSize() {
    const r = views[0].viewport.getBoundingClientRect();
    return [r.width, r.height];
  }

  function applyTransform() {
    const t = `translate(${state.ox}px, ${state.oy}px) scale(${state.zoom})`;
    for (const v of views) {
      v.canvas.style.transform = t;
      v.viewport.classList.toggle('pixelated', state.zoom >= 1);
    }
    const z = state.zoom;
    byId('zoom-value').textContent = z >= 1 ? `${+z.toFixed(2)}×` : `1/${+(1 / z).toFixed(2)}`;
  }

  // Zoom to z keeping the image point under (sx, sy) (viewport px) in place.
  function zoomAt(z, sx, sy) {
    const ix = (sx - state.ox) / state.zoom;
    const iy = (sy - state.oy) / state.zoom;
    state.zoom = z;
    state.fitted = false;
    state.ox = sx - ix * z;
    state.oy = sy - iy * z;
    applyTransform();
  }

  function zoomCentred(z) {
    const [vw, vh] = viewportSize();
    zoomAt(z, vw / 2, vh / 2);
  }

  function fit() {
    const [vw, vh] = viewportSize();
    const z = Math.min(vw / W, vh / H) || 1;
    state.zoom = z;
    state.fitted = true;
    state.ox = (vw - W * z) / 2;
    state.oy = (vh - H * z) / 2;
    applyTransform();
  }

  const clampZoom = (z) => Math.min(MAX_ZOOM, Math.max(MIN_ZOOM, z));

  // ---- the pixel under the pointer ----------------------------------------

  const fmt = (v) => (Number.isNaN(v) ? 'NaN' : v === 0 ? '0' : Math.abs(v) >= 1e5 || Math.abs(v) < 1e-3 ? v.toExponential(3) : v.toPrecision(5));

  function readout(x, y) {
    const rows = byId('readout').querySelectorAll('tbody tr');
    const cells = (row) => rows[row].querySelectorAll('td');
    if (x === null || !pixels.test) {
      byId('readout-pixel').textContent = 'point at a pixel';
      for (let r = 0; r < 3; r++) for (const td of cells(r)) td.textContent = '';
      byId('readout-flip').textContent = '';
      return;
    }
    const i = y * W + x;
    const t = [0, 1, 2].map((c) => pixels.test.value(c * N + i));
    const r = [0, 1, 2].map((c) => pixels.reference.value(c * N + i));
    byId('readout-pixel').textContent = `pixel (${x}, ${y})`;
    [t, r, t.map((v, c) => v - r[c])].forEach((rgb, row) => {
      cells(row).forEach((td, c) => (td.textContent = fmt(rgb[c])));
    });
    byId('readout-flip').textContent = pixels.flip ? `HDR-FLIP ${pixels.flip.value(i).toFixed(4)}` : '';
  }

  function pixelUnder(viewport, clientX, clientY) {
    const r = viewport.getBoundingClientRect();
    const x = Math.floor((clientX - r.left - state.ox) / state.zoom);
    const y = Math.floor((clientY - r.top - state.oy) / state.zoom);
    return x >= 0 && y >= 0 && x < W && y < H ? [x, y] : null;
  }

  // ---- input ---------------------------------------------------------------

  function setFlipped(flipped) {
    state.flipped = flipped;
    const v = view('test');
    v.figure.classList.toggle('flipped', flipped);
    v.figure.querySelector('.name').textContent = flipped ? 'reference (flipped)' : 'test';
    byId('flip-button').textContent = flipped ? '⇄ test' : '⇄ reference';
    paintImages();
  }

  function setExposure(ev) {
    state.exposure = Math.min(12, Math.max(-12, Math.round(ev * 10) / 10));
    byId('exposure').value = String(state.exposure);
    buildCodes();
    paintImages();
  }

  function setSrgb(srgb) {
    state.srgb = srgb;
    for (const input of document.querySelectorAll('input[name=display]')) input.checked = (input.value === 'srgb') === srgb;
    buildCodes();
    paintImages();
  }

  function listen() {
    for (const v of views) {
      const vp = v.viewport;
      let drag = null;
      vp.addEventListener(
        'wheel',
        (e) => {
          e.preventDefault();
          const r = vp.getBoundingClientRect();
          const step = e.deltaMode === 1 ? 0.05 : 0.0015; // lines or pixels
          zoomAt(clampZoom(state.zoom * Math.exp(-e.deltaY * step)), e.clientX - r.left, e.clientY - r.top);
        },
        { passive: false },
      );
      vp.addEventListener('pointerdown', (e) => {
        drag = { x: e.clientX, y: e.clientY };
        vp.setPointerCapture(e.pointerId);
        vp.classList.add('dragging');
      });
      vp.addEventListener('pointermove', (e) => {
        if (drag) {
          state.ox += e.clientX - drag.x;
          state.oy += e.clientY - drag.y;
          state.fitted = false;
          drag = { x: e.clientX, y: e.clientY };
          applyTransform();
        }
        const p = pixelUnder(vp, e.clientX, e.clientY);
        readout(p ? p[0] : null, p ? p[1] : null);
      });
      const end = () => {
        drag = null;
        vp.classList.remove('dragging');
      };
      vp.addEventListener('pointerup', end);
      vp.addEventListener('pointercancel', end);
      vp.addEventListener('pointerleave', () => readout(null, null));
      vp.addEventListener('dblclick', fit);
    }
    byId('flip-button').addEventListener('click', () => setFlipped(!state.flipped));
    byId('zoom-fit').addEventListener('click', fit);
    byId('zoom-one').addEventListener('click', () => zoomCentred(1));
    byId('exposure').addEventListener('input', (e) => setExposure(Number(e.target.value)));
    for (const input of document.querySelectorAll('input[name=display]')) {
      input.addEventListener('change', () => setSrgb(input.value === 'srgb'));
    }
    document.addEventListener('keydown', (e) => {
      if (e.ctrlKey || e.metaKey || e.altKey || (e.target instanceof HTMLInputElement && e.target.type !== 'radio')) return;
      const keys = {
        f: () => setFlipped(!state.flipped),
        0: fit,
        1: () => zoomCentred(1),
        '+': () => zoomCentred(clampZoom(state.zoom * 2)),
        '=': () => zoomCentred(clampZoom(state.zoom * 2)),
        '-': () => zoomCentred(clampZoom(state.zoom / 2)),
        '[': () => setExposure(state.exposure - 0.5),
        ']': () => setExposure(state.exposure + 0.5),
        s: () => setSrgb(!state.srgb),
      };
      const action = keys[e.key.length === 1 ? e.key.toLowerCase() : e.key];
      if (action) {
        e.preventDefault();
        action();
      }
    });
    window.addEventListener('resize', () => state.fitted && fit());
  }

  // ---- the scripting hook --------------------------------------------------

  const api = {
    metrics,
    get zoom() {
      return state.zoom;
    },
    setZoom(z) {
      if (!(Number.isFinite(z) && z > 0)) throw new RangeError(`zoom must be a number > 0, not ${z}`);
      zoomCentred(z);
    },
    valueAt(x, y) {
      if (!pixels.test) throw new Error('not decoded yet: await strahlReport.ready');
      if (!(Number.isInteger(x) && Number.isInteger(y) && x >= 0 && y >= 0 && x < W && y < H)) {
        throw new RangeError(`(${x}, ${y}) is outside the ${W}x${H} image`);
      }
      const i = y * W + x;
      const rgb = (p) => [p.value(i), p.value(N + i), p.value(2 * N + i)];
      return { test: rgb(pixels.test), reference: rgb(pixels.reference) };
    },
    readyMs: null,
    // When each step of the start was done, in ms since navigation.
    timings: {},
    ready: null,
  };
  window.strahlReport = api;

  async function start() {
    const mark = (name) => (api.timings[name] = Math.round(performance.now()));
    mark('script');
    listen();
    fit();
    buildCodes();
    // The PNG decodes off the main thread: start it first.
    const [diff, test, reference, flip] = await Promise.all([
      pngBitmap('strahl-diff'),
      floats('strahl-test', 3 * N),
      floats('strahl-reference', 3 * N),
      floats('strahl-flip', N),
    ]);
    mark('decoded');
    Object.assign(pixels, { test, reference, flip });
    paintImages();
    view('diff').canvas.getContext('2d').drawImage(diff, 0, 0);
    if (flip) paintFlip(view('flip').canvas, flip);
    mark('painted');
    api.readyMs = performance.now();
    document.body.dataset.ready = 'true';
    byId('status').textContent = '';
    return api;
  }

  api.ready = start().catch((e) => {
    byId('status').textContent = `cannot show the images: ${e.message}`;
    byId('status').classList.add('fail');
    throw e;
  });
})();
