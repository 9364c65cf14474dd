// The trip monitor's page: each state the server pushes (server-sent events on /stream) redraws it.
"use strict";

function text(id, value) { document.getElementById(id).textContent = value; }

function fixed(value, digits) { return value === null || value === undefined ? "-" : value.toFixed(digits); }

function broomstick(state) {
  const traces = [];
  if (state.curves) {
    for (const [name, loads] of Object.entries(state.curves.curves)) {
      traces.push({x: loads, y: state.curves.depths_m, mode: "lines", name: name,
                   line: name.startsWith("fitted") ? {color: "black", width: 2, dash: name === "fitted" ? "solid" : "dash"}
                                                   : {dash: name.endsWith("lowering") ? "dashdot" : "dot", width: 1}});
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
  // the hole depth of each restriction an alarm names (the deepest of its candidates), across the plot
  const named = state.events.filter(e => e.alarm === "restriction" && e.depth_m !== null && e.depth_m !== undefined);
  const shapes = named.map(e => ({type: "line", xref: "paper", x0: 0, x1: 1, y0: e.depth_m, y1: e.depth_m,
                                  line: {color: "#d00", width: 1, dash: "dash"}}));
  const annotations = named.map(e => ({xref: "paper", x: 1, xanchor: "right", y: e.depth_m, yanchor: "bottom",
                                       showarrow: false, font: {size: 10, color: "#d00"},
                                       text: `likely ${e.kind.replace("_", " ")}, ${e.depth_m.toFixed(1)} m MD`}));
  Plotly.react("broomstick", traces, {
    shapes: shapes, annotations: annotations,
    margin: {t: 10, r: 10, b: 45, l: 60}, legend: {orientation: "h", y: -0.2},
    xaxis: {title: {text: "steady hook load (kN)"}},
    yaxis: {title: {text: "bit depth at the pull's start (m MD)"}, autorange: "reversed"}});
}

// the colour of each kind of move on the hook-load trace (none: in the slips, left white)
const MOVE_COLOURS = {"pull": "#27c", "left out": "#999", "hanging, block still": "#f80",
                      "working the pipe": "#a3c", "pumping": "#0aa", "rotating": "#c60"};

function trace(state) {
  const t = state.trace;
  if (!t) { return; }
  const start = Date.parse(t.start_utc);
  const at = s => new Date(start + 1000 * s);
  const times = t.time_s.map(at);
  const traces = [{x: times, y: t.hook_load_kN, mode: "lines+markers", name: "measured", marker: {size: 4},
                   line: {color: "#222"}},
                  {x: times, y: t.predicted_kN, mode: "markers", name: "forecast (steady samples)",
                   marker: {size: 6, color: "#27c"}}];
  const shapes = [], annotations = [], kinds = new Set();
  for (const move of state.moves || []) {
    const colour = MOVE_COLOURS[move.kind];
    if (!colour) { continue; }
    kinds.add(move.kind);
    shapes.push({type: "rect", xref: "x", yref: "paper", x0: at(move.start_s), x1: at(move.end_s), y0: 0, y1: 1,
                 fillcolor: colour, opacity: 0.15, line: {width: 0}, layer: "below"});
    const label = move.kind === "pull" ? move.label.replace("pull ", "") : move.label;
    annotations.push({x: at(0.5 * (move.start_s + move.end_s)), y: 1, xref: "x", yref: "paper", yanchor: "bottom",
                      text: label.length > 24 ? label.slice(0, 22) + "..." : label, hovertext: move.label,
                      showarrow: false, font: {size: 9, color: colour}});
  }
  for (const kind of kinds) {
    traces.push({x: [null], y: [null], mode: "markers", name: kind === "pull" ? "pull (its number above)" : kind,
                 marker: {symbol: "square", size: 10, color: MOVE_COLOURS[kind], opacity: 0.4}});
  }
  Plotly.react("trace", traces, {margin: {t: 40, r: 10, b: 45, l: 60}, legend: {orientation: "h", y: -0.2},
                                 shapes: shapes, annotations: annotations,
                                 xaxis: {title: {text: "time (UTC)"}}, yaxis: {title: {text: "hook load (kN)"}}});
}

// the friction factor fitted on each pull alone, against bit depth (left) and log time (right)
function friction(state) {
  const trend = state.friction;
  const alarmText = document.getElementById("friction-alarm");
  if (!trend) { alarmText.hidden = true; return; }
  const pulls = trend.pulls;
  const factors = pulls.map(p => p.factor);
  const bands = pulls.map(p => trend.band_sigma * p.sd);
  const hover = pulls.map(p => `pull ${p.pull}: ${p.factor.toFixed(3)} +/- ${(trend.band_sigma * p.sd).toFixed(3)}, ` +
                               `from ${p.bit_depth_m.toFixed(1)} m MD`);
  const sides = [{x: pulls.map(p => p.bit_depth_m), axis: ""},
                 {x: pulls.map(p => p.time_utc.replace(/(\+00:00|Z)$/, "")), axis: "2"}];
  const traces = [], shapes = [];
  const mean = trend.baseline_mean, scatter = trend.baseline_sd;
  for (const [n, side] of sides.entries()) {
    traces.push({x: side.x, y: factors, xaxis: "x" + side.axis, yaxis: "y", mode: "markers", showlegend: n === 0,
                 name: `factor fitted on the pull, +/- ${trend.band_sigma} sd`, legendgroup: "factor",
                 marker: {size: 6, color: "#27c"}, text: hover, hoverinfo: "text",
                 error_y: {type: "data", array: bands, color: "#27c", thickness: 1}});
    if (mean !== null && scatter !== null) {
      shapes.push({type: "rect", xref: `x${side.axis} domain`, yref: "y", x0: 0, x1: 1, y0: mean - scatter,
                   y1: mean + scatter, fillcolor: "#bbb", opacity: 0.35, line: {width: 0}, layer: "below"});
      shapes.push({type: "line", xref: `x${side.axis} domain`, yref: "y", x0: 0, x1: 1, y0: mean, y1: mean,
                   line: {color: "#555", width: 1}});
    }
  }
  if (mean !== null && scatter !== null) {   // legend entries of the baseline's line and band
    traces.push({x: [null], y: [null], mode: "lines", name: `baseline (first ${trend.baseline_pulls} pulls) ` +
                 `${mean.toFixed(3)}`, line: {color: "#555", width: 1}});
    traces.push({x: [null], y: [null], mode: "markers", name: `baseline +/- its scatter ${scatter.toFixed(3)}`,
                 marker: {symbol: "square", size: 10, color: "#bbb"}});
  }
  const alarm = pulls.find(p => p.pull === trend.alarm_pull);
  if (alarm) {
    for (const [n, side] of sides.entries()) {
      const at = pulls.indexOf(alarm);
      traces.push({x: [side.x[at]], y: [alarm.factor], xaxis: "x" + side.axis, yaxis: "y", mode: "markers",
                   showlegend: n === 0, legendgroup: "alarm", name: `trend alarm (pull ${alarm.pull})`,
                   marker: {symbol: "triangle-up", size: 13, color: "#d00"}});
    }
  }
  // the alarm as it was raised (the factors are fitted again as pulls come, with the latest fit's other values)
  // (past the events the page lists, the trend's own alarm pull)
  const raised = state.events.find(e => e.alarm === "friction_trend");
  alarmText.hidden = !raised && !alarm;
  alarmText.textContent = raised ? raised.message : alarm ? `friction trend: alarm at pull ${alarm.pull}, ` +
    `${alarm.factor.toFixed(3)} against the baseline ${mean.toFixed(3)} +/- ${scatter.toFixed(3)}` : "";
  Plotly.react("friction", traces, {
    shapes: shapes, margin: {t: 10, r: 10, b: 45, l: 60}, legend: {orientation: "h", y: -0.25},
    xaxis: {domain: [0, 0.48], autorange: "reversed", title: {text: "bit depth at the pull's start (m MD)"}},
    xaxis2: {domain: [0.52, 1], type: "date", title: {text: "log time of the pull's start (UTC)"}},
    yaxis: {title: {text: `${trend.parameter.replace("_", " ")} friction factor (-)`}}});
}

function tables(state) {
  const next = state.next_pull;
  text("next", next ? `from ${fixed(next.bit_depth_m, 1)} m MD: ${fixed(next.predicted_kN, 1)} ` +
       `+/- ${fixed(next.band_kN, 1)} kN (fitted on ${next.pulls_fitted} pulls)` : "no forecast yet");
  const fit = document.querySelector("#fit tbody");
  fit.replaceChildren();
  let outside = false;
  for (const factor of state.factors || []) {
    const row = fit.insertRow();
    row.insertCell().textContent = factor.words;
    const value = row.insertCell();
    value.textContent = `${factor.value.toPrecision(3)} +/- ${factor.standard_error.toPrecision(2)}`;
    const range = row.insertCell();
    if (factor.range) {
      range.textContent = `${factor.range[0].toFixed(2)}-${factor.range[1].toFixed(2)}, ${factor.range_source}`;
      if (!factor.inside) { value.className = "outside"; value.textContent += " (outside)"; outside = true; }
    } else {
      range.textContent = "-";
    }
  }
  document.getElementById("fit-caveat").hidden = !outside;
  const setup = document.querySelector("#setup tbody");
  setup.replaceChildren();
  for (const item of state.setup || []) {
    const row = setup.insertRow();
    row.insertCell().textContent = item.name;
    row.insertCell().textContent = item.value;
  }
  if (!(state.setup || []).length) {
    const row = setup.insertRow();
    row.className = "none";
    row.insertCell().textContent = state.settings ? "none needed: the trip file states every value" :
                                                    "not yet: found on the first minutes of the log";
  }
  const alarms = document.querySelector("#alarms tbody");
  alarms.replaceChildren();
  const cleared = new Set(state.events.filter(e => e.kind === "cleared").map(e => e.id.replace(/^cleared-/, "")));
  const raised = state.events.filter(e => e.kind === "alarm");
  if (!raised.length) {
    const row = alarms.insertRow();
    row.className = "none";
    const cell = row.insertCell();
    cell.colSpan = 3;
    cell.textContent = "no alarms";
  }
  for (const event of raised.reverse()) {
    const row = alarms.insertRow();
    row.className = cleared.has(event.id) ? "alarm cleared" : "alarm";
    row.insertCell().textContent = event.log_time_utc.replace("+00:00", "").replace("T", " ");
    row.insertCell().textContent = event.alarm;
    row.insertCell().textContent = event.message;
  }
  const events = document.getElementById("events");
  events.replaceChildren();
  for (const event of state.events.slice(-60).reverse()) {
    const item = document.createElement("li");
    item.textContent = `${event.log_time_utc.replace("+00:00", "").replace("T", " ")} ${event.kind}: ${event.message}`;
    events.appendChild(item);
  }
}

let over = false;

function render(state) {
  text("trip", state.trip || "-");
  text("status", state.status || "");
  over = Boolean(state.over);
  document.getElementById("status").className = over ? "over-note" : "";
  if (over) { connection.textContent = "replay over"; connection.className = "connection over"; }
  const problem = document.getElementById("problem");
  problem.hidden = !state.problem;
  problem.textContent = state.problem || "";
  if (state.pulls) {
    broomstick(state);
    trace(state);
    friction(state);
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
source.onerror = () => {
  if (over) {   // the monitor was stopped after its replay: what is shown is its final state
    connection.textContent = "monitor stopped: its final state";
    connection.className = "connection stopped";
    source.close();
  } else {
    connection.textContent = "reconnecting";
    connection.className = "connection";
  }
};
