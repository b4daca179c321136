"use strict";
// The quadray page's host: runs a compiled quadray shader with WebGPU
// through the renderer's ABI (src/abi.rs) and draws it on the canvas.
//
// document.title says where it stands: "quadray: rendering",
// "quadray: done" or "quadray: error: MESSAGE". window.quadray gives tests
// the 8-bit pixels drawn, the id view and the WGSL compiler's messages.
(() => {
  const TILE = 64; // side of the tiles; one row of tiles is read back at a time
  const SLOT = 256; // uniform and storage offset alignment (WebGPU's default limits)
  const $ = (id) => document.getElementById(id);
  const canvas = $("quadray");
  const context2d = canvas.getContext("2d");

  const state = {
    data: null, // the PageData of the picture on screen (or being drawn)
    device: null,
    programs: new Map(), // "colour" | "id" | "draft" -> { pipeline, table, values, ms } for state.data
    pipelines: new Map(), // WGSL text -> Promise of { pipeline, ms }: a shader seen before compiles once
    drafts: 0, // draft pictures drawn
    draftPixels: null,
    pixels: null, // the last finished frame, 8-bit sRGB RGBA
    messages: [], // every WGSL compilation message the browser gave
    generation: 0, // bumped by every new shader: older renders stop
    diagnostic: null, // set while the last save does not compile
    times: {},
  };

  class Superseded extends Error {}

  function setStatus(text, error) {
    $("status").textContent = text;
    $("status").className = error ? "error" : "";
  }

  function fail(message) {
    setStatus(message, true);
    document.title = "quadray: error: " + message;
  }

  // Linear to 8-bit sRGB with the PNG writer's table: the code is the
  // number of thresholds at or below the clamped value (NaN gives 0).
  function srgb8(v, thresholds) {
    if (!(v > 0)) return 0;
    if (v > 1) v = 1;
    let lo = 0;
    let hi = thresholds.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (thresholds[mid] <= v) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  // A linear value as the shader's display shows it (docs/semantics.md
  // §9.1, as ir::Display::map): exposed, tone mapped in f64, rounded to f32.
  function shown(v, display) {
    if (!display) return v;
    const x = v * display.scale;
    let y = x;
    if (display.tone_map === "Reinhard") y = x / (1 + x);
    else if (display.tone_map === "Aces") {
      y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
      y = y < 0 ? 0 : y > 1 ? 1 : y;
    }
    return Math.fround(y);
  }

  // The 8-bit level of a linear value as `display` shows it.
  function level(v, display, thresholds) {
    return srgb8(shown(v, display), thresholds);
  }

  async function getDevice() {
    if (state.device) return state.device;
    if (!navigator.gpu) {
      throw new Error("this browser has no WebGPU (navigator.gpu is missing); try a current Chrome or Edge, " +
        "or Chromium with --enable-unsafe-webgpu");
    }
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) {
      throw new Error("this browser has WebGPU but gave no adapter (WebGPU may be turned off, or this GPU blocked; " +
        "Chromium on Linux needs --enable-unsafe-webgpu)");
    }
    const info = adapter.info || {};
    $("adapter").textContent =
      [info.vendor, info.architecture, info.device, info.description].filter((s) => s).join(" ") || "unnamed";
    const device = await adapter.requestDevice();
    device.lost.then((lost) => {
      state.device = null;
      if (lost.reason !== "destroyed") fail("the WebGPU device was lost: " + lost.message);
    });
    state.device = device;
    return device;
  }

  function buffer(device, base64, usage) {
    if (base64 === null || base64 === undefined) return null;
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    const made = device.createBuffer({ size: bytes.length, usage: usage | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(made, 0, bytes);
    return made;
  }

  // The table where the shader reads it: a uniform buffer, or an
  // rgba32float texture of shader.table_width texels a row.
  function table(device, shader) {
    if (shader.table_memory !== "texture") return buffer(device, shader.table, GPUBufferUsage.UNIFORM);
    const text = atob(shader.table);
    const width = shader.table_width;
    const height = Math.max(1, Math.ceil(text.length / 16 / width));
    const bytes = new Uint8Array(width * height * 16);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    const made = device.createTexture({
      size: [width, height],
      format: "rgba32float",
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    device.queue.writeTexture({ texture: made }, bytes, { bytesPerRow: width * 16, rowsPerImage: height }, [width, height]);
    return made;
  }

  // The compute pipeline of a WGSL text, made once however often it comes.
  function pipelineOf(device, wgsl, entry, label) {
    if (!state.pipelines.has(wgsl)) {
      const made = (async () => {
        const started = performance.now();
        const module = device.createShaderModule({ label, code: wgsl });
        const info = await module.getCompilationInfo();
        const lines = info.messages.map((m) => m.type + " at line " + m.lineNum + ":" + m.linePos + ": " + m.message);
        state.messages.push(...lines);
        if (info.messages.some((m) => m.type === "error")) {
          throw new Error("the browser's WGSL compiler refused the " + label + " shader: " + lines.join("; "));
        }
        try {
          const pipeline = await device.createComputePipelineAsync({ label, layout: "auto", compute: { module, entryPoint: entry } });
          return { pipeline, ms: performance.now() - started };
        } catch (e) {
          throw new Error("the browser could not make the " + label + " pipeline: " + e.message);
        }
      })();
      state.pipelines.set(wgsl, made);
      made.catch(() => state.pipelines.delete(wgsl));
    }
    return state.pipelines.get(wgsl);
  }

  // What renders one of the page's shaders: its pipeline and buffers.
  async function program(kind) {
    const data = state.data;
    if (state.programs.has(kind)) return state.programs.get(kind);
    const shader = data[kind];
    const device = await getDevice();
    const reused = state.pipelines.has(shader.code);
    const { pipeline, ms } = await pipelineOf(device, shader.code, shader.entry, data.scene + " (" + kind + ")");
    if (data !== state.data) throw new Superseded();
    const made = {
      pipeline,
      ms: reused ? 0 : ms,
      reused,
      table: shader.table ? table(device, shader) : null,
      values: buffer(device, shader.values, GPUBufferUsage.UNIFORM),
    };
    state.programs.set(kind, made);
    return made;
  }

  // Renders the pixels of rect with a program, one row of tiles per
  // submission; onRows(rows done, linear RGBA of the rect) after each.
  // Stops with Superseded when a newer shader arrives.
  // An adaptive shader's refine list (docs/semantics.md §3.1) is bound at
  // 4: `list`, or none listed (its first pass). The shader writes `planes`
  // values a pixel (2: an adaptive first pass with its flat picture), which
  // stay together in the result.
  async function renderRect(kind, rect, onRows, list, planes = 1) {
    const generation = state.generation;
    const prog = await program(kind);
    const device = await getDevice();
    const adaptive = state.data[kind].adaptive !== null && state.data[kind].adaptive !== undefined;
    let refine = null;
    if (adaptive) {
      const words = list || new Uint32Array([0]);
      refine = device.createBuffer({ size: words.byteLength, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(refine, 0, words);
    }
    const workgroup = state.data[kind].workgroup;
    const floats = 4 * planes; // a pixel's floats
    const out = new Float32Array(rect.w * rect.h * floats);
    for (let ty = 0; ty < rect.h; ty += TILE) {
      if (generation !== state.generation) throw new Superseded();
      const th = Math.min(TILE, rect.h - ty);
      const tiles = [];
      for (let tx = 0; tx < rect.w; tx += TILE) tiles.push([rect.x + tx, rect.y + ty, Math.min(TILE, rect.w - tx), th]);
      const uniforms = new Uint32Array((SLOT / 4) * tiles.length);
      tiles.forEach((t, i) => uniforms.set(t, (i * SLOT) / 4));
      const uniform = device.createBuffer({ size: uniforms.byteLength, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(uniform, 0, uniforms);
      const offsets = [];
      let total = 0;
      for (const t of tiles) {
        offsets.push(total);
        total += Math.ceil((t[2] * t[3] * 4 * floats) / SLOT) * SLOT;
      }
      const output = device.createBuffer({ size: total, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
      const readback = device.createBuffer({ size: total, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
      const encoder = device.createCommandEncoder();
      const pass = encoder.beginComputePass();
      pass.setPipeline(prog.pipeline);
      const layout = prog.pipeline.getBindGroupLayout(0);
      tiles.forEach((t, i) => {
        const entries = [
          { binding: 0, resource: { buffer: uniform, offset: i * SLOT, size: 16 } },
          { binding: 1, resource: { buffer: output, offset: offsets[i], size: t[2] * t[3] * 4 * floats } },
        ];
        if (prog.table) {
          const resource = prog.table instanceof GPUTexture ? prog.table.createView() : { buffer: prog.table };
          entries.push({ binding: 2, resource });
        }
        if (prog.values) entries.push({ binding: 3, resource: { buffer: prog.values } });
        if (refine) entries.push({ binding: 4, resource: { buffer: refine } });
        pass.setBindGroup(0, device.createBindGroup({ layout, entries }));
        pass.dispatchWorkgroups(Math.ceil(t[2] / workgroup[0]), Math.ceil(t[3] / workgroup[1]), 1);
      });
      pass.end();
      encoder.copyBufferToBuffer(output, 0, readback, 0, total);
      device.pushErrorScope("validation");
      device.queue.submit([encoder.finish()]);
      const error = await device.popErrorScope();
      if (generation !== state.generation) throw new Superseded();
      if (error) throw new Error("the browser refused a dispatch: " + error.message);
      await readback.mapAsync(GPUMapMode.READ);
      const values = new Float32Array(readback.getMappedRange());
      tiles.forEach((t, i) => {
        const base = offsets[i] / 4;
        for (let y = 0; y < t[3]; y++) {
          const from = base + y * t[2] * floats;
          out.set(values.subarray(from, from + t[2] * floats), ((ty + y) * rect.w + (t[0] - rect.x)) * floats);
        }
      });
      readback.unmap();
      for (const b of [uniform, output, readback]) b.destroy();
      onRows(ty + th, out);
    }
    if (refine) refine.destroy();
    return out;
  }

  // The pixels an adaptive picture refines (docs/semantics.md §3.1, as
  // src/adaptive.rs refine_mask): those whose key (the first pass's
  // alpha − 1) differs from a 4-neighbour's, or whose 8-bit colour bends by
  // more than threshold·255 levels along its row or column (the second
  // difference; a border pixel takes its inward neighbour's). `values` are
  // the first pass's flat picture where it writes one, else its colours.
  function refineList(values, width, height, threshold, display, thresholds) {
    const n = width * height;
    const keys = new Uint32Array(n);
    const levels = new Int32Array(n * 3);
    for (let i = 0; i < n; i++) {
      keys[i] = Math.max(values[i * 4 + 3] - 1, 0);
      for (let c = 0; c < 3; c++) levels[i * 3 + c] = level(values[i * 4 + c], display, thresholds);
    }
    const limit = threshold * 255;
    // Whether the colour bends past the limit at t of an axis len pixels
    // long whose pixel s is image index start + s·stride.
    const bends = (t, len, start, stride) => {
      const m = len >= 3 ? Math.min(Math.max(t, 1), len - 2) : t;
      const at = (s) => start + s * stride;
      const a = at(Math.max(m - 1, 0)), b = at(m), c = at(Math.min(m + 1, len - 1));
      for (let k = 0; k < 3; k++) {
        if (Math.abs(levels[a * 3 + k] - 2 * levels[b * 3 + k] + levels[c * 3 + k]) > limit) return true;
      }
      return false;
    };
    const listed = [];
    for (let i = 0; i < n; i++) {
      const x = i % width;
      const y = (i - x) / width;
      const differs = (j) => keys[j] !== keys[i];
      if ((x > 0 && differs(i - 1)) || (x + 1 < width && differs(i + 1)) ||
          (y > 0 && differs(i - width)) || (y + 1 < height && differs(i + width)) ||
          bends(x, width, y * width, 1) || bends(y, height, x, width)) listed.push(i);
    }
    return listed;
  }

  // An adaptive shader's later pass (docs/semantics.md §3.1) over a batch:
  // samples first .. first + count of each pixel of `listed`, one
  // invocation a sample in a grid data.refine_row wide. Their linear RGBA,
  // count a pixel in list order, alpha 1 + each sample's key (0 if cut).
  async function renderBatch(kind, listed, first, count) {
    const words = new Uint32Array(listed.length + 3);
    words[0] = listed.length;
    words[1] = first;
    words[2] = count;
    words.set(listed, 3);
    const row = state.data.refine_row;
    const invocations = listed.length * count;
    const rect = { x: 0, y: 0, w: Math.min(row, invocations), h: Math.ceil(invocations / row) };
    const values = await renderRect(kind, rect, () => {}, words);
    return values.subarray(0, invocations * 4);
  }

  // Of the second pass's pixels `listed` with `run` samples each in
  // `values`, those that take the rest (as src/adaptive.rs Plan::next):
  // their samples' keys and their centre's are not all one, or their 8-bit
  // levels span more than threshold·255 on some channel.
  function disagreeing(first, listed, values, run, threshold, display, thresholds) {
    const limit = threshold * 255;
    return listed.filter((p, j) => {
      const centre = Math.max(first[p * 4 + 3] - 1, 0);
      const lo = [255, 255, 255];
      const hi = [0, 0, 0];
      let differs = false;
      for (let i = 0; i < run; i++) {
        const at = (j * run + i) * 4;
        if (Math.max(values[at + 3] - 1, 0) !== centre) differs = true;
        for (let c = 0; c < 3; c++) {
          const l = level(values[at + c], display, thresholds);
          lo[c] = Math.min(lo[c], l);
          hi[c] = Math.max(hi[c], l);
        }
      }
      for (let c = 0; c < 3; c++) if (hi[c] - lo[c] > limit) differs = true;
      return differs;
    });
  }

  // Renders the colour picture of state.data onto the canvas, row by row,
  // with the fully baked shader ("colour") or watch's draft ("draft").
  async function renderColour(kind) {
    const data = state.data;
    document.title = "quadray: rendering";
    setStatus(kind === "draft" ? "drawing the edit with the last pipeline" : "compiling the shader");
    $("pipeline-time").textContent = "-";
    $("frame-time").textContent = "-";
    const prog = await program(kind);
    $("pipeline-time").textContent = prog.reused
      ? "none: the " + (kind === "draft" ? "draft's" : "shader's") + " pipeline was made before"
      : prog.ms.toFixed(0) + " ms (shader module and compute pipeline)";
    const { width, height } = data;
    const display = data[kind].display;
    const image = context2d.createImageData(width, height);
    if (state.pixels) image.data.set(state.pixels); // the old picture stays until rows are replaced
    const started = performance.now();
    let drawn = 0;
    let cut = 0;
    // An adaptive first pass with a flat picture (QR_FLAT) writes it after
    // each colour: the colour test reads it (docs/semantics.md §3.1).
    const planes = data[kind].flat ? 2 : 1;
    const f = 4 * planes;
    const written = await renderRect(kind, { x: 0, y: 0, w: width, h: height }, (rows, values) => {
      for (let i = drawn * width; i < rows * width; i++) {
        for (let c = 0; c < 3; c++) image.data[i * 4 + c] = level(values[i * f + c], display, data.srgb);
        image.data[i * 4 + 3] = 255;
        if (values[i * f + 3] === 0) cut++;
      }
      drawn = rows;
      context2d.putImageData(image, 0, 0);
      setStatus("rendering: " + rows + " of " + height + " rows");
    }, undefined, planes);
    const plane = (k) => {
      if (planes === 1) return written;
      const values = new Float32Array(width * height * 4);
      for (let i = 0; i < width * height; i++) values.set(written.subarray(i * f + 4 * k, i * f + 4 * k + 4), i * 4);
      return values;
    };
    const first = plane(0);
    const tested = planes === 2 ? plane(1) : first;
    let samples = data.samples + (data.samples === 1 ? " sample" : " samples");
    const threshold = data[kind].adaptive;
    if (threshold !== null && threshold !== undefined) {
      const listed = refineList(tested, width, height, threshold, display, data.srgb);
      const n = data.samples;
      const run = data.first_run; // src/adaptive.rs first_run(n)
      let rest = [];
      if (listed.length > 0) {
        const second = await renderBatch(kind, listed, 0, run);
        rest = run < n ? disagreeing(first, listed, second, run, threshold, display, data.srgb) : [];
        const third = rest.length > 0 ? await renderBatch(kind, rest, run, n - run) : null;
        // Each pixel's f32 sum of its samples in order times 1/(samples taken), as render averages.
        let k = 0;
        listed.forEach((p, j) => {
          const sum = [0, 0, 0];
          let taken = 0;
          let cutHere = false;
          const add = (values, from, count) => {
            for (let i = from; i < from + count; i++) {
              for (let c = 0; c < 3; c++) sum[c] = Math.fround(sum[c] + values[i * 4 + c]);
              if (values[i * 4 + 3] === 0) cutHere = true;
            }
            taken += count;
          };
          add(second, j * run, run);
          if (k < rest.length && rest[k] === p) add(third, k++ * (n - run), n - run);
          const inv = Math.fround(1 / taken);
          for (let c = 0; c < 3; c++) image.data[p * 4 + c] = level(Math.fround(sum[c] * inv), display, data.srgb);
          if (cutHere) cut++;
        });
        context2d.putImageData(image, 0, 0);
      }
      samples = run < n
        ? "adaptive: 1 sample, " + run + " at " + listed.length + " refined pixels, all " + n + " at " + rest.length + " of them"
        : "adaptive: 1 sample, " + samples + " at " + listed.length + " refined pixels";
    }
    const ms = performance.now() - started;
    if (data !== state.data) throw new Superseded();
    $("frame-time").textContent = ms.toFixed(0) + " ms (" + width + "×" + height + ", " + samples +
      ", read back included)";
    state.times = { pipeline_ms: prog.ms, frame_ms: ms };
    if (cut > 0) {
      throw new Error(cut + " pixel(s) needed more rays than this device runs in one invocation, so the picture " +
        "would be wrong there; raise min_weight or lower max_bounces or samples");
    }
    if (kind === "draft") {
      state.drafts++;
      state.draftPixels = new Uint8ClampedArray(image.data);
      state.pixels = state.draftPixels;
      setStatus("draft drawn; compiling the fully baked shader");
      document.title = "quadray: draft";
      return;
    }
    state.pixels = new Uint8ClampedArray(image.data);
    if (state.diagnostic) {
      // A later save broke the scene while this picture was drawn.
      fail(state.diagnostic);
      return;
    }
    setStatus("done");
    document.title = "quadray: done";
  }

  // The id view of a rect: object index + 1, or 0 at a miss.
  async function ids(rect) {
    const values = await renderRect("id", rect, () => {});
    const out = new Uint32Array(rect.w * rect.h);
    for (let i = 0; i < out.length; i++) out[i] = Math.round(values[i * 4]);
    return out;
  }

  function nameOf(id) {
    return id === 0 ? "background (no object)" : (state.data.names[id - 1] ?? "object " + id);
  }

  canvas.addEventListener("click", async (event) => {
    // The drawn pixels start inside the border and may be scaled.
    const box = canvas.getBoundingClientRect();
    const x = Math.floor(((event.clientX - box.left - canvas.clientLeft) / canvas.clientWidth) * canvas.width);
    const y = Math.floor(((event.clientY - box.top - canvas.clientTop) / canvas.clientHeight) * canvas.height);
    if (!state.data || x < 0 || y < 0 || x >= canvas.width || y >= canvas.height) return;
    try {
      const [id] = await ids({ x, y, w: 1, h: 1 });
      $("picked").textContent = "(" + x + ", " + y + "): " + nameOf(id);
    } catch (e) {
      if (!(e instanceof Superseded)) $("picked").textContent = "(" + x + ", " + y + "): " + e.message;
    }
  });

  // Shows a new shader's data and renders it; the old picture stays on
  // screen until the new one draws over it.
  async function show(data) {
    state.generation++;
    state.diagnostic = null;
    state.data = data;
    for (const prog of state.programs.values()) for (const b of [prog.table, prog.values]) if (b) b.destroy();
    state.programs = new Map();
    $("diagnostic").textContent = "";
    $("scene").textContent = data.scene + (data.watch ? " (watching, version " + data.version + ")" : "");
    if (canvas.width !== data.width || canvas.height !== data.height) {
      canvas.width = data.width;
      canvas.height = data.height;
      state.pixels = null;
    }
    $("wgsl").textContent = data.colour.wgsl;
    $("wgsl-lines").textContent = String(data.colour.wgsl.split("\n").length - 1);
    // Only the shaders of this data stay cached.
    // Pipelines are keyed by code, the text without its rows: a draft
    // after an edit of live values only has the code it had.
    const keep = new Set([data.colour.code, data.id.code, data.draft && data.draft.code]);
    for (const wgsl of [...state.pipelines.keys()]) if (!keep.has(wgsl)) state.pipelines.delete(wgsl);
    try {
      // An edit of values only: the draft pipeline is there, the baked one
      // is not. Draw the draft first, then the baked picture.
      if (data.draft && state.pipelines.has(data.draft.code) && !state.pipelines.has(data.colour.code)) {
        // The baked pipeline compiles while the draft draws.
        const device = await getDevice();
        pipelineOf(device, data.colour.code, data.colour.entry, data.scene + " (colour)").catch(() => {});
        await renderColour("draft");
      }
      await renderColour("colour");
      // Ready for the next edit: the draft's pipeline, made while idle.
      if (data.draft && !state.pipelines.has(data.draft.code)) {
        const device = await getDevice();
        pipelineOf(device, data.draft.code, data.draft.entry, data.scene + " (draft)").catch(() => {});
      }
    } catch (e) {
      if (!(e instanceof Superseded)) fail(e.message);
    }
  }

  // A broken edit: its diagnostic (the text `quadray check` prints) over
  // the last good picture, or alone when no save has compiled yet.
  function showDiagnostic(message) {
    // A picture being drawn is the last good one: it goes on.
    state.diagnostic = state.data
      ? "the scene does not compile (the last good picture stays)"
      : "the scene does not compile (the page draws the first save that does)";
    $("diagnostic").textContent = message.text;
    $("scene").textContent = message.scene + " (watching, version " + message.version + ": not compiled)";
    fail(state.diagnostic);
  }

  function watch(initial) {
    let version = initial.version;
    const events = new EventSource("/events");
    events.addEventListener("scene", (event) => {
      const data = JSON.parse(event.data);
      if (data.version > version) {
        version = data.version;
        show(data);
      }
    });
    events.addEventListener("diagnostic", (event) => {
      const message = JSON.parse(event.data);
      if (message.version > version) {
        version = message.version;
        showDiagnostic(message);
      }
    });
  }

  window.quadray = {
    // The 8-bit sRGB RGBA pixels of the last finished frame, row-major.
    pixels: () => state.pixels,
    // The id view of the whole picture (a Promise of a Uint32Array).
    ids: () => ids({ x: 0, y: 0, w: state.data.width, h: state.data.height }),
    // The name of the object at pixel (x, y) (a Promise).
    objectAt: async (x, y) => nameOf((await ids({ x, y, w: 1, h: 1 }))[0]),
    // Every message the browser's WGSL compiler gave (empty when clean).
    messages: () => state.messages.slice(),
    // Pipeline and frame times of the last picture, in ms.
    times: () => ({ ...state.times }),
    // The version of the shader on screen (watch; 0 before the first).
    version: () => (state.data ? state.data.version : 0),
    // Draft pictures drawn (watch: edits of values only), and the last one.
    drafts: () => state.drafts,
    draftPixels: () => state.draftPixels,
  };

  // A page's data, or (watch, on a scene that has not compiled yet) a
  // diagnostic with no shaders.
  const initial = JSON.parse($("quadray-data").textContent);
  if (initial.watch) watch(initial);
  if ("colour" in initial) show(initial);
  else showDiagnostic(initial);
})();
