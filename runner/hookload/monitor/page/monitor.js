// The trip monitor's page: each state the server pushes (server-sent events on /stream) redraws it.
"use strict";

function text(id, value) { document.getElementById(id).textContent = value; }

function fixed(value, digits) { return value === null || value === undefined ? "-" : value.toFixed(digits); }

function broomstick(state) {
  const traces = [];
  if (state.curves) {
    for (const [name, loads] of Object.entries(state.curves.curves)) {
      traces.push({x: loads, y: state.curves.depths_m, mode: "lines", name: name,
                   line: name === "fitted" ? {color: "black", width: 2} : {dash: "dot", width: 1}});
    }
  }
  const pulls = state.pulls;
  traces.push({x: pulls.map(p => p.predicted_kN), y: pulls.map(p => p.bit_depth_m), mode: "markers",
               name: "forecast and band", marker: {symbol: "line-ns-open", size: 10, color: "#27c"},
               error_x: {type: "data", array: pulls.map(p => p.band_kN), color: "#27c", thickness: 1}});
  traces.push({x: pulls.map(p => p.measured_kN), y: pulls.map(p => p.bit_depth_m), mode: "markers",
               name: "measured", marker: {size: 7, color: pulls.map(p => p.flagged ? "#d00" : "#222")}});
  if (state.next_pull) {
    traces.push({x: [state.next_pull.predicted_kN], y: [state.next_pull.bit_depth_m], mode: "markers",
                 name: "next pull", marker: {size: 11, symbol: "diamond", color: "#f80"},
                 error_x: {type: "data", array: [state.next_pull.band_kN], color: "#f80"}});
  }
  Plotly.react("broomstick", traces, {
    margin: {t: 10, r: 10, b: 45, l: 60}, legend: {orientation: "h", y: -0.2},
    xaxis: {title: {text: "steady pulling hook load (kN)"}},
    yaxis: {title: {text: "bit depth at the pull's start (m MD)"}, autorange: "reversed"}});
}

function trace(state) {
  const t = state.trace;
  if (!t) { return; }
  const start = Date.parse(t.start_utc);
  const times = t.time_s.map(s => new Date(start + 1000 * s));
  const traces = [{x: times, y: t.hook_load_kN, mode: "lines+markers", name: "measured", marker: {size: 4},
                   line: {color: "#222"}},
                  {x: times, y: t.predicted_kN, mode: "markers", name: "forecast (steady samples)",
                   marker: {size: 6, color: "#27c"}}];
  Plotly.react("trace", traces, {margin: {t: 10, r: 10, b: 45, l: 60}, legend: {orientation: "h", y: -0.2},
                                 xaxis: {title: {text: "time (UTC)"}}, yaxis: {title: {text: "hook load (kN)"}}});
}

function tables(state) {
  const next = state.next_pull;
  text("next", next ? `from ${fixed(next.bit_depth_m, 1)} m MD: ${fixed(next.predicted_kN, 1)} ` +
       `+/- ${fixed(next.band_kN, 1)} kN (fitted on ${next.pulls_fitted} pulls)` : "no forecast yet");
  const fit = document.querySelector("#fit tbody");
  fit.replaceChildren();
  if (next) {
    for (const [name, value] of Object.entries(next.fitted)) {
      const row = fit.insertRow();
      row.insertCell().textContent = name;
      row.insertCell().textContent = `${value.toPrecision(4)} +/- ${next.standard_errors[name].toPrecision(2)}`;
    }
  }
  text("settings", state.settings && state.settings.length ?
       "set-up from the log: " + state.settings.join(", ") : "");
  const alarms = document.querySelector("#alarms tbody");
  alarms.replaceChildren();
  const cleared = new Set(state.events.filter(e => e.kind === "cleared").map(e => e.id.replace(/^cleared-/, "")));
  for (const event of state.events.filter(e => e.kind === "alarm").reverse()) {
    const row = alarms.insertRow();
    row.className = cleared.has(event.id) ? "alarm cleared" : "alarm";
    row.insertCell().textContent = event.log_time_utc.replace("+00:00", "");
    row.insertCell().textContent = event.alarm;
    row.insertCell().textContent = event.message;
  }
  const events = document.getElementById("events");
  events.replaceChildren();
  for (const event of state.events.slice(-60).reverse()) {
    const item = document.createElement("li");
    item.textContent = `${event.log_time_utc.replace("+00:00", "")} ${event.kind}: ${event.message}`;
    events.appendChild(item);
  }
}

function render(state) {
  text("trip", state.trip || "-");
  text("status", state.status || "");
  const problem = document.getElementById("problem");
  problem.hidden = !state.problem;
  problem.textContent = state.problem || "";
  if (state.pulls) {
    broomstick(state);
    trace(state);
    tables(state);
  }
  document.body.dataset.version = String(state.version || 0);
}

const connection = document.getElementById("connection");
const source = new EventSource("/stream");
source.addEventListener("state", message => {
  connection.textContent = "live";
  connection.className = "connection live";
  render(JSON.parse(message.data));
});
source.onerror = () => { connection.textContent = "reconnecting"; connection.className = "connection"; };
