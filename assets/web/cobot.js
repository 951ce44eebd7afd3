// The page of `cobot serve`: a terminal emulator (xterm.js) that shows the
// frames the server draws and sends the keys and the size back. The game
// runs on the server; nothing here knows its rules.
"use strict";
(function () {
  const term = new Terminal({ fontFamily: "DejaVu Sans Mono, Menlo, Consolas, monospace", fontSize: 16,
                              cursorBlink: false, scrollback: 0, disableStdin: false });
  const fit = new FitAddon.FitAddon();
  term.loadAddon(fit);
  term.open(document.getElementById("term"));
  fit.fit();
  term.focus();
  const status = document.getElementById("status");
  function say(text) { status.textContent = text; status.style.display = text ? "block" : "none"; }

  // The participant (or room) of this visit: from the address, else the one
  // the server assigned on an earlier visit from this browser.
  const query = new URLSearchParams(location.search);
  if (!query.has("participant") && !query.has("PROLIFIC_PID")) {
    const kept = localStorage.getItem("cobot-participant");
    if (kept) query.set("participant", kept);
  }
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  const base = location.pathname.replace(/[^/]*$/, "");
  let ws = null, ended = false, tries = 0;

  function send(msg) { if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg)); }
  function sendSize() { send({ t: "size", cols: term.cols, rows: term.rows }); }

  function connect() {
    ws = new WebSocket(scheme + "//" + location.host + base + "ws?" + query.toString());
    ws.binaryType = "arraybuffer";
    ws.onopen = () => { tries = 0; say(""); term.reset(); sendSize(); };
    ws.onmessage = (ev) => {
      if (typeof ev.data !== "string") { term.write(new Uint8Array(ev.data)); return; }
      const m = JSON.parse(ev.data);
      if (m.t === "participant") {
        // Kept so that a reload or a closed tab resumes this participant.
        localStorage.setItem("cobot-participant", m.id);
        query.set("participant", m.id);
        history.replaceState(null, "", location.pathname + "?" + query.toString());
      } else if (m.t === "redirect") {
        ended = true;
        say("Done. Taking you back…");
        location.assign(m.url);
      } else if (m.t === "end") {
        ended = true;
        say(m.text);
      }
    };
    ws.onclose = () => {
      if (ended) return;
      // A lost connection: the server keeps the session; come back to it.
      tries += 1;
      say("The connection was lost. Reconnecting…");
      setTimeout(connect, Math.min(10000, 500 * tries));
    };
  }

  // Keys go to the server as the browser names them; the browser's own
  // shortcuts (reload, devtools, zoom) are left alone.
  const NAMED = new Set(["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", "Enter", "Escape", "Tab", "Backspace",
                         "Delete", "Home", "End", "PageUp", "PageDown", "F1"]);
  term.attachCustomKeyEventHandler((e) => {
    if (e.type !== "keydown") return false;
    const game = NAMED.has(e.key) || (e.key.length === 1 && !e.metaKey && (!e.ctrlKey || e.key === "c"));
    if (!game) return true;
    e.preventDefault();
    send({ t: "key", key: e.key, ctrl: e.ctrlKey, alt: e.altKey, shift: e.shiftKey });
    return false;
  });
  term.onResize(sendSize);
  window.addEventListener("resize", () => fit.fit());
  // For tests and screen readers: the screen as text.
  window.cobotScreen = () => {
    const b = term.buffer.active, lines = [];
    for (let y = 0; y < term.rows; y++) lines.push(b.getLine(y).translateToString(true));
    return lines.join("\n");
  };
  connect();
})();
