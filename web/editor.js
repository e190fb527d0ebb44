// The playground page of `moviola serve`: the editor (CodeMirror 6), the live preview, the
// animation player, examples, uploads and downloads; the pipeline views, pointing at a pixel
// to see what drew it, the build-up slider and share links. Bundled by `npm run build` into
// src/moviola/serve/static/editor.js (committed, so installing Moviola needs no Node).
import { EditorView, basicSetup } from "codemirror";
import { StreamLanguage } from "@codemirror/language";
import { setDiagnostics, lintGutter } from "@codemirror/lint";
import { Compartment, EditorState, StateEffect, StateField } from "@codemirror/state";
import { Decoration } from "@codemirror/view";

// MDL's words come from the server (/api/words, made from the compiler's command table): the
// highlighting knows none until they come, and highlights again then.
const WORDS = { keywords: new Set(), atoms: new Set() };
const language = new Compartment();

const mdl = () => StreamLanguage.define({
  name: "mdl",
  token(stream) {
    if (stream.eatSpace()) return null;
    if (stream.match("//") || stream.peek() === "#") { stream.skipToEnd(); return "comment"; }
    if (stream.match(/^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(?=\s|$)/)) return "number";
    stream.match(/^\S+/);
    const word = stream.current().toLowerCase();
    if (WORDS.keywords.has(word)) return "keyword";
    if (WORDS.atoms.has(word)) return "atom";
    if (word.startsWith(":") || word.includes(".")) return "string";
    return "variableName";
  },
  languageData: { commentTokens: { line: "//" } },
});

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const token = params.get("token");
const withToken = (url) => token ? url + (url.includes("?") ? "&" : "?") + "token=" +
  encodeURIComponent(token) : url;
const STORED = "moviola-script";
// Typing pauses at least this long before an edit is sent: a still renders in tens of ms.
const DEBOUNCE_MS = 50;
const START = "// Type MDL here: the picture follows as you type.\n" +
  "constants shiny 0.2 0.6 0.8  0.2 0.5 0.8  0.2 0.4 0.8\nshading phong\n" +
  "light 255 255 255 0.5 0.7 1\npush\n  move 250 250 0\n  rotate x 30\n" +
  "  sphere shiny 0 0 0 120\npop\n";

const page = { id: null, seq: 0, shown: -1, drawn: -1, sent: null, frames: [], pngs: [],
  index: 0, fps: 50, knobs: null, timer: null, socket: null, mp4: false, debounce: null,
  initial: null, closed: null, pickSeq: 0, pickmap: null, pickFor: null, picked: null };
window.moviola = page; // for the browser tests and the curious

// A page opened with ?script=… shows that script, and the server drew its first picture into
// the HTML (#initial): it stays, with no "rendering…", until this page's own render replaces
// it (so that a headless browser's screenshot of the page shows the picture).
if ($("initial").getAttribute("src")) {
  page.initial = params.get("script");
  status("rendered", "ok");
}

// A line of the editor marked: the one that drew the pixel pointed at, or the build-up's.
const markLine = StateEffect.define();
const marked = Decoration.line({ class: "cm-picked" });
const marking = StateField.define({
  create: () => Decoration.none,
  update(lines, tr) {
    lines = lines.map(tr.changes);
    for (const e of tr.effects) {
      if (!e.is(markLine)) continue;
      const n = e.value;
      lines = n && n <= tr.state.doc.lines ?
        Decoration.set([marked.range(tr.state.doc.line(n).from)]) : Decoration.none;
    }
    return lines;
  },
  provide: (field) => EditorView.decorations.from(field),
});

const view = new EditorView({
  parent: $("editor"),
  state: EditorState.create({
    doc: params.get("script") ?? localStorage.getItem(STORED) ?? START,
    extensions: [basicSetup, language.of(mdl()), lintGutter(), EditorView.lineWrapping, marking,
      EditorView.updateListener.of((u) => { if (u.docChanged) { upToLines(); scheduleEdit(); } })],
  }),
});
page.view = view;

fetch(withToken("/api/words")).then((r) => r.json()).then((words) => {
  WORDS.keywords = new Set([...words.commands, ...words.stop]);
  WORDS.atoms = new Set([...words.shading_modes, ...words.axes, ...words.easings]);
  page.words = words;
  view.dispatch({ effects: language.reconfigure(mdl()) });
});

function status(text, kind = "") { const s = $("status"); s.textContent = text; s.className = kind; }

function scheduleEdit() {
  clearTimeout(page.debounce);
  page.debounce = setTimeout(sendEdit, DEBOUNCE_MS);
}

function sendEdit() {
  const source = view.state.doc.toString();
  localStorage.setItem(STORED, source);
  if (page.closed !== null) { connect(); return; } // closed idle or for room: open it again
  if (!page.socket || page.socket.readyState !== WebSocket.OPEN) return;
  // The server closes a connection whose message passes its cap (JSON adds a little).
  if (page.limits && source.length * 1.1 + 100 > page.limits.message_bytes) {
    status(`the script is too long for this server (${page.limits.message_bytes} bytes)`,
      "bad");
    return;
  }
  page.seq += 1;
  page.sent = source;
  page.sentAt = performance.now();
  const upto = $("upto");
  const untilLine = Number(upto.value) < Number(upto.max) ? Number(upto.value) : null;
  page.socket.send(JSON.stringify({ type: "edit", seq: page.seq, source,
    view: $("pipeline").value || null, until_line: untilLine }));
  if (!(source === page.initial && page.drawn < 0)) status("rendering…", "busy");
}

// Close codes of the server (pages.py): idle and for room are not reopened until the next
// edit; a full server is tried again after a while; anything else soon.
const CLOSED_IDLE = 4001, CLOSED_FOR_ROOM = 4002, TRY_LATER = 1013;

function connect() {
  page.closed = null;
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const socket = new WebSocket(withToken(`${proto}//${location.host}/ws`));
  page.socket = socket;
  socket.onmessage = (event) => onMessage(JSON.parse(event.data));
  socket.onclose = (event) => {
    if (socket !== page.socket) return;
    const why = event.reason || `code ${event.code}`;
    if (event.code === CLOSED_IDLE || event.code === CLOSED_FOR_ROOM) {
      page.closed = event.code;
      status(why, "bad");
      return;
    }
    const wait = event.code === TRY_LATER ? 15000 : 2000;
    status(`disconnected (${why}); connecting again in ${wait / 1000} s…`, "bad");
    setTimeout(connect, wait);
  };
}

function onMessage(msg) {
  if (msg.type === "hello") {
    page.id = msg.page; page.mp4 = msg.mp4; page.limits = msg.limits;
    $("get-mp4").hidden = !msg.mp4;
    const views = $("pipeline");
    if (views.options.length === 1) for (const v of msg.views) views.add(new Option(v, v));
    $("limits").textContent = `limits: ${msg.limits.frames} frames, ${msg.limits.pixels} ` +
      `pixels, ${msg.limits.seconds} s a render`;
    sendEdit();
  } else if (msg.type === "result" && msg.seq >= page.shown && msg.seq === page.seq) {
    page.shown = msg.seq;
    page.ok = msg.ok;
    showDiagnostics(msg.diagnostics);
    const took = `${Math.round(performance.now() - page.sentAt)} ms`;
    if (msg.ok) {
      showResult(msg, took);
    } else {
      page.drawn = msg.seq; // drawn: the result shown whole
      report(msg, took);
    }
  } else if (msg.type === "pickmap" && msg.seq === page.pickSeq) {
    if (msg.ok) readPickmap(msg); // else nothing to pick from until the next picture
  } else if (msg.type === "error") {
    status(msg.message, "bad");
  }
}

function offset(doc, line, col) {
  const l = doc.line(Math.min(Math.max(line, 1), doc.lines));
  return Math.min(l.from + Math.max(col - 1, 0), l.to);
}

function showDiagnostics(list) {
  const doc = view.state.doc;
  const diags = list.map((d) => {
    const from = d.line ? offset(doc, d.line, d.col) : 0;
    let to = d.line ? offset(doc, d.end_line, d.end_col) : Math.min(1, doc.length);
    if (to <= from) to = Math.min(from + 1, doc.length);
    const message = d.message + (d.hint ? `\nhelp: ${d.hint}` : "");
    return { from, to, severity: d.severity === "note" ? "info" : d.severity, message };
  });
  view.dispatch(setDiagnostics(view.state, diags));
  const box = $("messages");
  box.replaceChildren(...list.map((d) => {
    const li = document.createElement("li");
    li.className = d.severity;
    li.textContent = `${d.line ? `${d.line}:${d.col}: ` : ""}${d.severity}: ${d.message}` +
      (d.hint ? ` (${d.hint})` : "");
    if (d.line) li.onclick = () => { view.focus(); view.dispatch({ selection:
      { anchor: offset(view.state.doc, d.line, d.col) }, scrollIntoView: true }); };
    return li;
  }));
}

// A result's frames: in the message (base64 PNGs), or, for a large one, fetched from
// frames_url, their PNGs one after the other (frame_bytes long each).
async function frameBlobs(msg) {
  if (!msg.frames_url) {
    return msg.frames.map((b64) => new Blob([Uint8Array.from(atob(b64),
      (c) => c.charCodeAt(0))], { type: "image/png" }));
  }
  status("fetching the frames…", "busy");
  const r = await fetch(withToken(msg.frames_url));
  if (!r.ok) throw new Error(await r.text());
  const all = await r.arrayBuffer();
  let at = 0;
  return msg.frame_bytes.map((n) => {
    const blob = new Blob([all.slice(at, at + n)], { type: "image/png" });
    at += n;
    return blob;
  });
}

function report(msg, took) {
  const errors = msg.diagnostics.filter((d) => d.severity === "error").length;
  const warnings = msg.diagnostics.length - errors;
  if (!msg.ok) status(`${errors} error${errors === 1 ? "" : "s"}: not rendered`, "bad");
  else status(`rendered in ${took}` + (warnings ? ` (${warnings} warning` +
    `${warnings === 1 ? "" : "s"})` : ""), "ok");
}

async function showResult(msg, took) {
  try {
    await showFrames(msg);
    if (msg.seq === page.drawn) report(msg, took);
  } catch (err) {
    if (msg.seq === page.shown) status(`the frames did not come: ${err.message}`, "bad");
  }
}

async function showFrames(msg) {
  const seq = msg.seq;
  const blobs = await frameBlobs(msg);
  if (seq !== page.shown) return; // a newer result arrived meanwhile
  const bitmaps = await Promise.all(blobs.map((b) => createImageBitmap(b)));
  if (seq !== page.shown) return; // a newer result arrived while decoding
  stop();
  $("initial").hidden = true;
  page.frames = bitmaps; page.pngs = blobs; page.fps = msg.fps; page.knobs = msg.knobs;
  page.drawn = seq; page.pickmap = null; page.pickFor = null;
  $("drawing-lines").replaceChildren(...msg.drawing_lines.map((n) => new Option("", n)));
  const canvas = $("view");
  canvas.width = msg.width; canvas.height = msg.height;
  const animated = bitmaps.length > 1;
  $("player").hidden = !animated;
  $("get-gif").hidden = !animated;
  $("get-mp4").hidden = !(animated && page.mp4);
  $("scrub").max = String(bitmaps.length - 1);
  page.index = Math.min(page.index, bitmaps.length - 1);
  draw(page.index);
  if (animated && $("play").dataset.playing !== "false") play();
}

function draw(index) {
  if (index !== page.index) { page.pickmap = null; page.pickFor = null; }
  page.index = index;
  const canvas = $("view");
  canvas.getContext("2d").drawImage(page.frames[index], 0, 0);
  $("scrub").value = String(index);
  $("frame").textContent = `frame ${index + 1} / ${page.frames.length}`;
  const knobs = page.knobs;
  $("knobs").replaceChildren(...knobs.names.map((name, i) => {
    const li = document.createElement("li");
    li.textContent = `${name} = ${knobs.values[index][i].toFixed(3)}`;
    return li;
  }));
}

function play() {
  stop();
  $("play").dataset.playing = "true"; $("play").textContent = "❚❚ pause";
  page.timer = setInterval(() => draw((page.index + 1) % page.frames.length), 1000 / page.fps);
}

function stop() { clearInterval(page.timer); page.timer = null; }

function pause() {
  stop(); $("play").dataset.playing = "false"; $("play").textContent = "▶ play";
}

$("play").onclick = () => (page.timer ? pause() : play());
$("scrub").oninput = (e) => { pause(); draw(Number(e.target.value)); };

function save(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

$("get-mdl").onclick = () => save(new Blob([view.state.doc.toString()],
  { type: "text/plain" }), "script.mdl");
$("get-png").onclick = () => page.pngs.length && save(page.pngs[page.index],
  page.pngs.length > 1 ? `frame${String(page.index).padStart(3, "0")}.png` : "picture.png");
for (const kind of ["gif", "mp4"]) {
  $(`get-${kind}`).onclick = async () => {
    status(`making the ${kind.toUpperCase()}…`, "busy");
    const r = await fetch(withToken(`/api/pages/${page.id}/download.${kind}`));
    if (r.ok) {
      save(await r.blob(), `animation.${kind}`);
      status(`${kind.toUpperCase()} downloaded`, "ok");
    } else {
      const body = await r.text();
      let text = body;
      try { text = JSON.parse(body).diagnostics.map((d) => d.message).join("; "); } catch {}
      status(`no ${kind.toUpperCase()}: ${text}`, "bad");
    }
  };
}

$("upload").onchange = async (e) => {
  for (const file of e.target.files) {
    const r = await fetch(withToken(`/api/pages/${page.id}/uploads/` +
      encodeURIComponent(file.name)), { method: "POST", body: file });
    status(r.ok ? `uploaded ${file.name}: use mesh :${file.name}` : await r.text(),
      r.ok ? "ok" : "bad");
  }
  e.target.value = "";
  sendEdit();
};

async function loadExamples() {
  const r = await fetch(withToken("/api/examples"));
  if (!r.ok) return;
  const select = $("examples");
  for (const name of await r.json()) select.add(new Option(name, name));
  select.onchange = async () => {
    if (!select.value) return;
    const text = await (await fetch(withToken(`/api/examples/${encodeURIComponent(
      select.value)}`))).text();
    view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
    select.value = "";
  };
}

// --- the pipeline views and the build-up ----------------------------------------------------

$("pipeline").onchange = () => sendEdit();

// The build-up slider runs over the script's lines; at its end, the whole script.
function upToLines() {
  const upto = $("upto");
  const whole = Number(upto.value) >= Number(upto.max);
  upto.max = String(view.state.doc.lines);
  if (whole) upto.value = upto.max;
  showUpTo();
}

function showUpTo() {
  const upto = $("upto");
  const whole = Number(upto.value) >= Number(upto.max);
  $("upto-label").textContent = whole ? "the whole script" : `after line ${upto.value}`;
  view.dispatch({ effects: markLine.of(whole ? null : Number(upto.value)) });
}

$("upto").oninput = () => { showUpTo(); scheduleEdit(); };

// --- pointing at a pixel: what drew it ----------------------------------------------------------

async function pixels(b64, width, height) {
  const blob = new Blob([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))],
    { type: "image/png" });
  const bitmap = await createImageBitmap(blob, { colorSpaceConversion: "none",
    premultiplyAlpha: "none" });
  const canvas = new OffscreenCanvas(width, height);
  const g = canvas.getContext("2d");
  g.drawImage(bitmap, 0, 0);
  return g.getImageData(0, 0, width, height).data;
}

async function readPickmap(msg) {
  const [ids, depth, normals] = await Promise.all([msg.ids, msg.depth, msg.normals].map(
    (b64) => pixels(b64, msg.width, msg.height)));
  if (msg.seq !== page.pickSeq) return;
  page.pickmap = { ...msg, ids, depth, normals };
  if (page.pointer) pickAt(...page.pointer);
}

function pixelOf(event) {
  const canvas = $("view");
  const r = canvas.getBoundingClientRect();
  return [Math.floor((event.clientX - r.left) * canvas.width / r.width),
    Math.floor((event.clientY - r.top) * canvas.height / r.height)];
}

function askPickmap() {
  const key = `${page.drawn}:${page.index}`;
  if (!page.ok || page.pickFor === key || !page.socket ||
    page.socket.readyState !== WebSocket.OPEN) return;
  page.pickFor = key; page.pickmap = null; page.pickSeq += 1;
  page.socket.send(JSON.stringify({ type: "pickmap", seq: page.pickSeq, frame: page.index }));
}

const fixed = (v) => v.toFixed(2);

function pickAt(x, y) {
  const m = page.pickmap;
  if (!m || x < 0 || y < 0 || x >= m.width || y >= m.height) return;
  const i = 4 * (y * m.width + x);
  const id = m.ids[i] | (m.ids[i + 1] << 8) | (m.ids[i + 2] << 16);
  const info = $("picked");
  const rgb = $("view").getContext("2d").getImageData(x, y, 1, 1).data;
  if (!id || id > m.commands.length) {
    page.picked = null;
    info.textContent = `(${x}, ${y}): background`;
    view.dispatch({ effects: markLine.of(null) });
    return;
  }
  const c = m.commands[id - 1];
  const [lo, hi] = m.depth_range;
  const depth = lo + ((m.depth[i] * 256 + m.depth[i + 1]) / 65535) * (hi - lo);
  let normal = "none (a line)";
  if (c.normal) {
    const n = [0, 1, 2].map((k) => m.normals[i + k] / 127.5 - 1);
    const len = Math.hypot(...n) || 1;
    normal = `(${n.map((v) => fixed(v / len)).join(", ")})`;
  }
  page.picked = { x, y, id, ...c, depth };
  info.textContent = `(${x}, ${y}): line ${c.line}: ${c.text ?? c.command}\n` +
    `depth ${depth.toPrecision(5)} · normal ${normal} · colour (${rgb[0]}, ${rgb[1]}, ` +
    `${rgb[2]}) · ${c.coords} · ${c.shading}`;
  view.dispatch({ effects: markLine.of(c.line) });
}

$("view").onpointermove = (e) => {
  page.pointer = pixelOf(e);
  askPickmap();
  pickAt(...page.pointer);
};
$("view").onpointerleave = () => {
  page.pointer = null; page.picked = null; $("picked").textContent = "";
  showUpTo();
};
$("view").onclick = () => {
  const p = page.picked;
  if (!p || !p.line) return;
  const line = view.state.doc.line(Math.min(p.line, view.state.doc.lines));
  view.dispatch({ selection: { anchor: line.from + Math.max((p.column || 1) - 1, 0) },
    scrollIntoView: true });
};

// --- share: the script in the link's fragment -------------------------------------------------

const LINK = "#mdl=";

async function linkOf(text) {
  const stream = new Blob([new TextEncoder().encode(text)]).stream()
    .pipeThrough(new CompressionStream("deflate-raw"));
  const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  let binary = "";
  for (const b of bytes) binary += String.fromCharCode(b);
  const data = btoa(binary).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
  return location.origin + location.pathname + location.search + LINK + data;
}

async function scriptOf(hash) {
  const data = hash.slice(LINK.length).replace(/-/g, "+").replace(/_/g, "/");
  const padded = data + "=".repeat((4 - (data.length % 4)) % 4);
  const bytes = Uint8Array.from(atob(padded), (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate-raw"));
  return await new Response(stream).text();
}

$("share").onclick = async () => {
  if (!page.limits) { status("not connected yet: try again in a moment", "busy"); return; }
  const link = await linkOf(view.state.doc.toString());
  const box = $("share-link");
  const most = page.limits.link_chars; // the server's: moviola.teach.links.MAX_LINK
  if (link.length > most) {
    box.hidden = true;
    status(`the script is too long for a link: ${link.length} characters, and browsers ` +
      `take ${most}; share the file instead (download: script)`, "bad");
    return;
  }
  box.value = link; box.hidden = false; box.select();
  try {
    await navigator.clipboard.writeText(link);
    status("link copied: it holds the script itself (nothing is stored)", "ok");
  } catch {
    status("link made: copy it from the box (it holds the script itself)", "ok");
  }
};

async function openLink() {
  if (!location.hash.startsWith(LINK)) return;
  try {
    const text = await scriptOf(location.hash);
    view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
    history.replaceState(null, "", location.pathname + location.search);
    status("opened the script of the link", "ok");
  } catch {
    status("this link's script could not be read (is the link whole?)", "bad");
  }
}

upToLines();
openLink();
loadExamples();
connect();
