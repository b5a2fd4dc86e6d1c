// The fsmcheck trace explorer. Every reaction shown here was computed by fsmcheck's
// engine and embedded in #fsm-data (fsmcheck/explorer/data.py): this script looks up
// which of a state's reactions match the inputs turned on, and never decides one itself.
// Names written by the user reach the page only through textContent and setAttribute.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("fsm-data").textContent);
  var SVGNS = "http://www.w3.org/2000/svg";
  var KEYWORDS = ("machine system import input output states initial stutter var bool " +
    "true false when else do compose async hide check not deterministic receptive never " +
    "always reachable refines simulates equivalent ltl ctl").split(" ");

  function $(id) { return document.getElementById(id); }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) { Object.keys(attrs).forEach(function (k) { e.setAttribute(k, attrs[k]); }); }
    if (text !== undefined && text !== null) { e.textContent = String(text); }
    return e;
  }
  function svgEl(tag, attrs, text) {
    var e = document.createElementNS(SVGNS, tag);
    Object.keys(attrs).forEach(function (k) { e.setAttribute(k, String(attrs[k])); });
    if (text !== undefined) { e.textContent = String(text); }
    return e;
  }

  // -- names ---------------------------------------------------------------------------
  var members = D.members;
  var varNames = D.variables.map(function (v) { return v.name; });
  var varInfo = {};
  D.variables.forEach(function (v) { varInfo[v.name] = v; });
  var signals = {};
  D.inputs.concat(D.outputs).forEach(function (s) { signals[s] = true; });

  function modeName(si, k) { return members[k].states[D.states[si].m[k]]; }
  function show(v) { return typeof v === "boolean" ? (v ? "true" : "false") : String(v); }
  function stateText(si) {
    if (!D.system) { return modeName(si, 0); }
    return "{" + members.map(function (m, k) { return m.name + ": " + modeName(si, k); })
      .join(", ") + "}";
  }
  function stateJson(si) {
    if (!D.system) { return modeName(si, 0); }
    var o = {};
    members.forEach(function (m, k) { o[m.name] = modeName(si, k); });
    return o;
  }
  function varsOf(si) {
    var o = {};
    varNames.forEach(function (n, k) { o[n] = D.states[si].v[k]; });
    return o;
  }
  function varsText(si) {
    return varNames.map(function (n, k) { return n + "=" + show(D.states[si].v[k]); }).join(", ");
  }
  function namesOf(mask, names) {
    var out = [];
    names.forEach(function (n, k) { if (mask & (1 << k)) { out.push(n); } });
    return out;
  }
  function symbolText(mask, names) {
    var xs = namesOf(mask, names);
    return xs.length ? "{" + xs.join(", ") + "}" : "absent";
  }
  function sorted(xs) { return xs.slice().sort(function (a, b) { return a < b ? -1 : a > b ? 1 : 0; }); }

  // -- the history ---------------------------------------------------------------------
  var start = D.initial[0];
  var hist = [];        // steps: {from: state, edge: index in D.states[from].e, input: mask}
  var cursor = 0;       // position: 0 .. hist.length (hist.length = after the last reaction)
  var loopStart = null;
  var loaded = null;    // the embedded trace the history came from, while unchanged
  var watches = [];     // {text, tree}
  var status = {text: "", kind: ""};

  function edgeOf(step) { return D.states[step.from].e[step.edge]; }
  function stateAt(pos) { return pos === 0 ? start : edgeOf(hist[pos - 1])[2]; }
  function matching(si, x) {
    var es = D.states[si].e, out = [];
    if (!es) { return null; }
    for (var k = 0; k < es.length; k++) {
      if (((x ^ es[k][1]) & es[k][0]) === 0) { out.push(k); }
    }
    return out;
  }
  function inputMask() {
    var x = 0;
    D.inputs.forEach(function (s, k) { if (toggles[k].checked) { x |= 1 << k; } });
    return x;
  }

  function take(si, k, x) {
    var e = D.states[si].e[k];
    if (e[2] < 0) {
      setStatus("this reaction leaves a variable's range: " + e[5], "bad");
      render();
      return;
    }
    if (cursor < hist.length) {
      hist = hist.slice(0, cursor);
      if (loaded !== null) { loaded = null; loopStart = null; }
    }
    hist.push({from: si, edge: k, input: x});
    cursor = hist.length;
    setStatus("", "");
    render();
  }
  function react(pick) {
    var si = stateAt(cursor), x = inputMask(), ks = matching(si, x);
    if (ks === null) { setStatus(beyondBound(), "warn"); render(); return; }
    if (ks.length === 0) {
      setStatus("no reaction: no transition is enabled in " + stateText(si) + " on " +
        symbolText(x, D.inputs) + " (not receptive there)", "bad");
      render();
      return;
    }
    if (pick === "random") { take(si, ks[Math.floor(Math.random() * ks.length)], x); return; }
    if (typeof pick === "number") { take(si, ks[pick], x); return; }
    if (ks.length > 1) {
      setStatus(ks.length + " possible updates: choose one below (or random)", "warn");
      render();
      return;
    }
    take(si, ks[0], x);
  }
  function beyondBound() {
    return "this state is beyond the bound of " + (byLimit() ? D.bound.explored + " explored " +
      "states (" + D.stopped : D.bound.max_states + " explored states (--max-states") +
      "): its reactions were not computed";
  }
  function go(pos) {
    cursor = Math.max(0, Math.min(hist.length, pos));
    setStatus("", "");
    if (cursor < hist.length) { setToggles(hist[cursor].input); }
    render();
  }
  function setStatus(text, kind) { status = {text: text, kind: kind}; }
  function loadTrace(t) {
    var tr = D.traces[t];
    start = tr.start;
    hist = [];
    var si = start;
    tr.steps.forEach(function (s) {
      hist.push({from: si, edge: s[0], input: s[1]});
      si = D.states[si].e[s[0]][2];
    });
    loopStart = tr.loop_start;
    loaded = t;
    tr.watch.forEach(function (w) {
      if (!watches.some(function (o) { return o.text === w[0]; })) {
        watches.push({text: w[0], tree: w[1]});
      }
    });
    tableRows = [];
    go(0);
  }
  function restart(initial) {
    start = initial;
    hist = [];
    loopStart = null;
    loaded = null;
    $("trace-select").value = "";
    go(0);
  }

  // -- expressions: the .fsm guard language (fsmcheck/lang/fsm.lark) ---------------------
  function tokenize(text) {
    var toks = [], i = 0, m;
    var re = /\s+|([A-Za-z_][A-Za-z0-9_]*)|([0-9]+)|(\|\||&&|==|!=|<=|>=|[∨∧¬!<>+\-*().])/y;
    while (i < text.length) {
      re.lastIndex = i;
      m = re.exec(text);
      if (!m) { throw new Error("unexpected character '" + text[i] + "' at column " + (i + 1)); }
      if (m[1] !== undefined) { toks.push({k: "name", v: m[1], at: i}); }
      else if (m[2] !== undefined) { toks.push({k: "int", v: parseInt(m[2], 10), at: i}); }
      else if (m[3] !== undefined) {
        var op = {"∨": "||", "∧": "&&", "¬": "!"}[m[3]] || m[3];
        toks.push({k: op, v: op, at: i});
      }
      i = re.lastIndex;
    }
    toks.push({k: "end", v: "end of text", at: text.length});
    return toks;
  }
  function parse(text) {
    var toks = tokenize(text), p = 0;
    function peek() { return toks[p]; }
    function next() { return toks[p++]; }
    function fail(t) {
      throw new Error("unexpected " + (t.k === "end" ? "end of text" : "'" + t.v + "'") +
        " at column " + (t.at + 1));
    }
    function expect(k) { var t = next(); if (t.k !== k) { fail(t); } return t; }
    function nary(kind, op, sub) {
      var args = [sub()];
      while (peek().k === op) { next(); args.push(sub()); }
      return args.length === 1 ? args[0] : {kind: kind, args: args};
    }
    function orExpr() { return nary("or", "||", andExpr); }
    function andExpr() { return nary("and", "&&", cmpExpr); }
    function cmpExpr() {
      var left = sum(), t = peek();
      if (["==", "!=", "<=", ">=", "<", ">"].indexOf(t.k) >= 0) {
        next();
        return {kind: "cmp", op: t.k, args: [left, sum()]};
      }
      return left;
    }
    function chain(sub, ops) {
      var node = sub();
      while (ops.indexOf(peek().k) >= 0) {
        var op = next().k;
        node = {kind: "arith", op: op, args: [node, sub()]};
      }
      return node;
    }
    function sum() { return chain(product, ["+", "-"]); }
    function product() { return chain(unary, ["*"]); }
    function unary() {
      var t = peek();
      if (t.k === "!") { next(); return {kind: "not", args: [unary()]}; }
      if (t.k === "-") { next(); return {kind: "neg", args: [unary()]}; }
      return atom();
    }
    function atom() {
      var t = next();
      if (t.k === "int") { return {kind: "int", value: t.v}; }
      if (t.k === "(") { var e = orExpr(); expect(")"); return e; }
      if (t.k === "name") {
        if (t.v === "true" || t.v === "false") { return {kind: "bool", value: t.v === "true"}; }
        if (KEYWORDS.indexOf(t.v) >= 0) { fail(t); }
        var parts = [t.v];
        while (peek().k === ".") {
          next();
          var n = expect("name");
          if (KEYWORDS.indexOf(n.v) >= 0) { fail(n); }
          parts.push(n.v);
        }
        return {kind: "name", parts: parts};
      }
      return fail(t);
    }
    var tree = orExpr();
    if (peek().k !== "end") { fail(peek()); }
    return tree;
  }

  // Names resolved as fsmcheck/lang/lower.py resolves a check's guard.
  function lower(node, want) {
    var k = node.kind, args;
    if (k === "bool") { if (want === "int") { bad("expected a number, found a condition"); } return ["const", node.value]; }
    if (k === "int") { if (want === "bool") { bad("expected a condition, found a number"); } return ["int", node.value]; }
    if (k === "name") { return lowerName(node.parts, want); }
    if (k === "not") { return ["not", lower(node.args[0], "bool")]; }
    if (k === "neg") { return ["neg", lower(node.args[0], "int")]; }
    if (k === "and" || k === "or") {
      if (want === "int") { bad("expected a number, found a condition"); }
      args = node.args.map(function (a) { return lower(a, "bool"); });
      return [k, args];
    }
    if (k === "arith") {
      if (want === "bool") { bad("expected a condition, found a number"); }
      return ["arith", node.op, lower(node.args[0], "int"), lower(node.args[1], "int")];
    }
    if (k === "cmp") {
      if (want === "int") { bad("expected a number, found a comparison"); }
      var side = "int";
      if ((node.op === "==" || node.op === "!=") &&
          (isBoolean(node.args[0]) || isBoolean(node.args[1]))) { side = "bool"; }
      return ["cmp", node.op, lower(node.args[0], side), lower(node.args[1], side)];
    }
    throw new Error("unknown expression");
  }
  function bad(message) { throw new Error(message); }
  function ownersOfVar(name) {
    return varNames.filter(function (v) { return v.slice(-name.length - 1) === "." + name; });
  }
  function isBoolean(node) {
    if (["bool", "not", "and", "or", "cmp"].indexOf(node.kind) >= 0) { return true; }
    if (node.kind === "name" && (node.parts.length === 1 || D.system)) {
      var name = node.parts.join(".");
      if (D.system && !(name in varInfo)) {
        var owners = ownersOfVar(name);
        if (owners.length === 1) { name = owners[0]; }
      }
      var v = varInfo[name];
      return v ? v.bool : signals[name] === true;
    }
    return false;
  }
  function memberIndex(name) {
    for (var k = 0; k < members.length; k++) { if (members[k].name === name) { return k; } }
    return -1;
  }
  function lowerMemberName(parts) {
    var name, k;
    if (parts.length >= 2) {
      if (parts.join(".") in varInfo) { return null; }
      var member = parts.slice(0, -1).join(".");
      name = parts[parts.length - 1];
      k = memberIndex(member);
      if (k < 0) { bad("'" + member + "' is not a member of " + D.subject); }
      if (members[k].states.indexOf(name) >= 0) { return ["in", member, name]; }
      bad("'" + name + "' is not a state or variable of " + member);
    }
    name = parts[0];
    var owners = members.filter(function (m) { return m.states.indexOf(name) >= 0; });
    if (owners.length === 0) { return null; }
    if (signals[name] === true || owners.length > 1) {
      bad("'" + name + "' is " + (owners.length === 1 ? "a signal and a state" :
        "a state of several members") + " in " + D.subject + ": write '" + owners[0].name +
        "." + name + "' for the state");
    }
    return ["in", owners[0].name, name];
  }
  function lowerName(parts, want) {
    if (D.system) {
      var atom = lowerMemberName(parts);
      if (atom !== null) { return atom; }
      if (parts.length >= 2) { parts = [parts.join(".")]; }
      else if (!(parts[0] in varInfo)) {
        var owners = ownersOfVar(parts[0]);
        if (owners.length === 1) { parts = [owners[0]]; }
      }
    }
    if (parts.length > 1) {
      if (parts.length === 2 && parts[0] === D.subject) { parts = parts.slice(1); }
      else { bad("'" + parts.join(".") + "' names a member of a system, but " + D.subject + " is a machine"); }
    }
    var name = parts[0], v = varInfo[name];
    var isSignal = signals[name] === true;
    var isState = !D.system && members[0].states.indexOf(name) >= 0;
    if (v) {
      if (want === "int" && v.bool) { bad("variable '" + name + "' is a bool; expected a number"); }
      if (want === "bool" && !v.bool) { bad("variable '" + name + "' is a number; expected a condition"); }
      return ["var", name];
    }
    if (want === "int" && (isSignal || isState)) { bad("'" + name + "' is a signal, not a number"); }
    if (isSignal && isState) { bad("'" + name + "' is both a signal and a state of " + D.subject); }
    if (isSignal) { return ["sig", name]; }
    if (isState) { return ["in", null, name]; }
    bad("undeclared name '" + name + "' in " + D.subject);
  }
  function compile(text) { return lower(parse(text), "bool"); }

  // The value of an expression tree, as fsmcheck.model.expr.value_of computes it.
  function value(t, ctx) {
    switch (t[0]) {
      case "const": return t[1];
      case "sig": return ctx.present[t[1]] === true;
      case "var":
        if (!(t[1] in ctx.env)) { throw new Error("no value for variable '" + t[1] + "'"); }
        return ctx.env[t[1]];
      case "in": return ctx.state[t[1] === null ? "" : t[1]] === t[2];
      case "int": return t[1];
      case "neg": return -Number(value(t[1], ctx));
      case "arith": {
        var a = Number(value(t[2], ctx)), b = Number(value(t[3], ctx));
        return t[1] === "+" ? a + b : t[1] === "-" ? a - b : a * b;
      }
      case "cmp": {
        // Python compares True == 1; so do numbers here.
        var x = Number(value(t[2], ctx)), y = Number(value(t[3], ctx));
        switch (t[1]) {
          case "==": return x === y;
          case "!=": return x !== y;
          case "<": return x < y;
          case "<=": return x <= y;
          case ">": return x > y;
          default: return x >= y;
        }
      }
      case "not": return !value(t[1], ctx);
      case "and": return t[1].every(function (a) { return Boolean(value(a, ctx)); });
      case "or": return t[1].some(function (a) { return Boolean(value(a, ctx)); });
    }
    throw new Error("not an expression");
  }
  function contextAt(pos) {
    var si = stateAt(pos), present = {}, state = {};
    if (pos < hist.length) {
      var e = edgeOf(hist[pos]);
      namesOf(hist[pos].input, D.inputs).forEach(function (s) { present[s] = true; });
      namesOf(e[3], D.outputs).forEach(function (s) { present[s] = true; });
    }
    members.forEach(function (m, k) { state[m.name] = modeName(si, k); });
    if (!D.system) { state[""] = modeName(si, 0); }
    return {present: present, env: varsOf(si), state: state};
  }
  function holdsAt(tree, pos) { return Boolean(value(tree, contextAt(pos))); }

  // -- page elements -------------------------------------------------------------------
  $("title").textContent = D.subject + (D.system ? " (system)" : "") +
    (D.source ? " — " + D.source : "");
  var b = D.bound;
  // Stopped by the time or memory limit rather than by the bound on states explored.
  function byLimit() { return !!D.stopped && D.stopped.indexOf("--max-states") < 0; }
  if (b.complete) {
    $("bound").textContent = b.found + " reachable states, all explored.";
  } else {
    $("bound").textContent = (byLimit() ?
      "Stopped at " + D.stopped + ": " + b.explored + " states explored, " :
      "Bound reached: " + b.explored + " states explored (--max-states " + b.max_states +
      "), ") + b.found + " found; states beyond the bound are shown but their " +
      "reactions were not computed.";
    $("bound").className = "note bound-cut";
  }
  // An enumerated signal's values (`x=a`, `x=b`) are exclusive: ticking one clears the others.
  function groupOf(s) { var i = s.indexOf("="); return i < 0 ? null : s.slice(0, i); }
  var toggles = D.inputs.map(function (s) {
    var box = el("input", {type: "checkbox", "data-signal": s});
    box.addEventListener("change", function () {
      var g = groupOf(s);
      if (box.checked && g !== null) {
        D.inputs.forEach(function (o, k) {
          if (o !== s && groupOf(o) === g) { toggles[k].checked = false; }
        });
      }
      setStatus("", "");
      render();
    });
    var label = el("label");
    label.appendChild(box);
    label.appendChild(document.createTextNode(" " + s));
    $("inputs").appendChild(label);
    return box;
  });
  $("no-inputs").hidden = D.inputs.length > 0;
  function setToggles(x) { toggles.forEach(function (t, k) { t.checked = (x & (1 << k)) !== 0; }); }

  if (D.initial.length > 1) {
    var box = $("initials");
    box.hidden = false;
    box.appendChild(el("span", {"class": "label"}, "initial state: "));
    D.initial.forEach(function (si, k) {
      var btn = el("button", {type: "button", "data-initial": String(k)}, stateText(si));
      btn.addEventListener("click", function () { restart(si); });
      box.appendChild(btn);
    });
  }
  var select = $("trace-select");
  select.appendChild(el("option", {value: ""}, "(your own)"));
  D.traces.forEach(function (t, k) { select.appendChild(el("option", {value: String(k)}, t.name)); });
  select.disabled = D.traces.length === 0;
  select.addEventListener("change", function () {
    if (select.value !== "") { loadTrace(Number(select.value)); }
  });

  function on(action, f) {
    document.querySelectorAll('[data-action="' + action + '"]').forEach(function (n) {
      n.addEventListener("click", f);
    });
  }
  on("react", function () { react(null); });
  on("random", function () { react("random"); });
  on("back", function () { go(cursor - 1); });
  on("forward", function () { go(cursor + 1); });
  on("jump", function () { go(Number($("jump-to").value) || 0); });
  on("reset", function () { restart(D.initial[0]); });
  on("export-json", function () {
    download(D.subject + ".trace.json", JSON.stringify(traceJson(), null, 2) + "\n", "application/json");
  });
  on("export-inputs", function () { download(D.subject + ".inputs.txt", inputsText(), "text/plain"); });
  on("export-vcd", function () { download(D.subject + ".vcd", vcdText(), "text/plain"); });
  // Arrow keys step through the history (except while typing a watch expression).
  document.addEventListener("keydown", function (ev) {
    var t = ev.target;
    if (t && (t.tagName === "INPUT" && t.type !== "checkbox" || t.tagName === "SELECT")) { return; }
    if (ev.key === "ArrowLeft") { go(cursor - 1); ev.preventDefault(); }
    else if (ev.key === "ArrowRight") { go(cursor + 1); ev.preventDefault(); }
  });
  $("only-changed").addEventListener("change", function () {
    $("trace-table").classList.toggle("only-changed", $("only-changed").checked);
  });
  $("watch-form").addEventListener("submit", function (ev) {
    ev.preventDefault();
    var text = $("watch-text").value.trim();
    if (!text) { return; }
    try {
      watches.push({text: text, tree: compile(text)});
      $("watch-error").textContent = "";
      $("watch-text").value = "";
      tableRows = [];
      render();
    } catch (err) {
      $("watch-error").textContent = err.message;
    }
  });

  // -- rendering -----------------------------------------------------------------------
  var tableRows = [];   // the steps the table rows show, in order (identity compared)
  var tableLoop = null; // the loop start the rows were drawn with

  function render() {
    var si = stateAt(cursor), n = hist.length;
    $("current").textContent = stateText(si);
    $("current-vars").textContent = varNames.length ? varsText(si) : "";
    $("position").textContent = "step " + cursor + " of " + n +
      (loopStart !== null ? " (lasso: the loop starts at step " + loopStart + ")" : "");
    $("status").textContent = status.text;
    $("status").className = "status " + status.kind;
    if (!status.text && D.states[si].e === null) {
      $("status").textContent = beyondBound();
      $("status").className = "status warn";
    } else if (!status.text && cursor === n && loaded !== null && D.traces[loaded].blocked) {
      $("status").textContent = "the trace ends here: " + D.traces[loaded].blocked;
      $("status").className = "status bad";
    }
    $("back").disabled = cursor === 0;
    $("forward").disabled = cursor === n;
    $("jump-to").max = String(n);
    $("jump-to").value = String(cursor);
    $("trace-note").textContent = loaded !== null ? D.traces[loaded].note : "";
    renderChoices(si);
    renderDiagrams(si);
    renderWatches();
    renderTable();
    renderWave();
  }
  function renderChoices(si) {
    var box = $("choices");
    box.textContent = "";
    var x = inputMask(), ks = matching(si, x);
    $("react").disabled = ks === null || ks.length === 0;
    $("random").disabled = ks === null || ks.length < 2;
    if (ks === null || ks.length < 2) { return; }
    box.appendChild(el("div", {"class": "label"}, ks.length + " possible updates on " +
      symbolText(x, D.inputs) + ":"));
    ks.forEach(function (k, j) {
      var e = D.states[si].e[k];
      var text = e[2] < 0 ? "leaves a variable's range: " + e[5] :
        "→ " + stateText(e[2]) + (varNames.length ? " (" + varsText(e[2]) + ")" : "") +
        " / " + symbolText(e[3], D.outputs);
      var btn = el("button", {type: "button", "data-choice": String(j)}, text);
      btn.addEventListener("click", function () { react(j); });
      box.appendChild(btn);
    });
  }
  function renderDiagrams(si) {
    document.querySelectorAll(".diagram .current, .diagram .taken, .diagram text.taken").forEach(function (n) {
      n.classList.remove("current", "taken");
    });
    // The reaction the table's cursor row shows (the one taken in this state); after the
    // last one, the reaction that led here.
    var shown = cursor < hist.length ? hist[cursor] : cursor > 0 ? hist[cursor - 1] : null;
    var last = shown ? edgeOf(shown) : null;
    members.forEach(function (m, k) {
      var fig = document.querySelector('figure[data-member="' + k + '"]');
      if (!fig) { return; }
      var node = fig.querySelector('[data-node="' + D.states[si].m[k] + '"]');
      if (node) { node.classList.add("current"); }
      var mark = last ? last[4][k] : -1;
      if (mark !== -1) {
        var edge = fig.querySelector('[data-edge="' + mark[0] + '"]');
        if (edge) {
          edge.classList.add("taken");
          // One label line per transition: mark the one taken (others stay plain).
          var lines = edge.querySelectorAll("text");
          if (lines.length > 1 && mark[1] >= 0 && mark[1] < lines.length) {
            lines[mark[1]].classList.add("taken");
          }
        }
      }
    });
  }
  function renderWatches() {
    var list = $("watch-list");
    list.textContent = "";
    watches.forEach(function (w, k) {
      var li = el("li", {"data-watch": String(k)});
      li.appendChild(el("code", null, w.text));
      var v;
      try { v = show(holdsAt(w.tree, cursor)); } catch (err) { v = err.message; }
      li.appendChild(document.createTextNode(" = "));
      li.appendChild(el("b", {"data-watch-value": String(k)}, v));
      var rm = el("button", {type: "button", "data-action": "unwatch"}, "remove");
      rm.addEventListener("click", function () { watches.splice(k, 1); tableRows = []; render(); });
      li.appendChild(document.createTextNode(" "));
      li.appendChild(rm);
      list.appendChild(li);
    });
  }
  // A system's state takes one column per member, so "only changed" shows who moved.
  var stateColumns = D.system ? members.map(function (m) { return m.name; }) : ["state"];
  function rowCells(pos) {
    var si = stateAt(pos), cells = [String(pos < hist.length ? pos : "final")];
    members.forEach(function (m, k) { if (D.system || k === 0) { cells.push(modeName(si, k)); } });
    if (pos < hist.length) {
      cells.push(symbolText(hist[pos].input, D.inputs), symbolText(edgeOf(hist[pos])[3], D.outputs));
    } else {
      cells.push("", "");
    }
    if (varNames.length) { cells.push(varsText(si)); }
    watches.forEach(function (w) {
      try { cells.push(show(holdsAt(w.tree, pos))); } catch (err) { cells.push("error"); }
    });
    return cells;
  }
  function makeRow(pos, prev) {
    var cells = rowCells(pos), final = pos === hist.length;
    var tr = el("tr", final ? {"data-final": ""} : {"data-step": String(pos)});
    cells.forEach(function (c, j) {
      var td = el("td", null, c);
      if (j > 0 && prev && prev[j] === c) { td.classList.add("same"); }
      else if (j > 0 && prev) { td.classList.add("changed"); }
      if (j >= cells.length - watches.length) { td.classList.add(c === "true" ? "w-true" : "w-false"); }
      tr.appendChild(td);
    });
    if (loopStart !== null && pos >= loopStart && !final) { tr.classList.add("loop"); }
    if (final && loopStart !== null) {
      tr.lastChild.textContent = tr.lastChild.textContent;
      tr.firstChild.textContent = "final ↻ " + loopStart;
      tr.title = "a lasso: from here the run continues at step " + loopStart;
    }
    tr.addEventListener("click", function () { go(pos); });
    tr._cells = cells;
    return tr;
  }
  function renderTable() {
    var head = $("trace-head");
    var names = ["step"].concat(stateColumns, ["input", "output"], varNames.length ? ["vars"] : [])
      .concat(watches.map(function (w) { return w.text; }));
    if (head.childNodes.length !== names.length ||
        names.some(function (n, j) { return head.childNodes[j].textContent !== n; })) {
      head.textContent = "";
      names.forEach(function (n) { head.appendChild(el("th", null, n)); });
      tableRows = [];
    }
    var body = $("trace-body");
    if (tableLoop !== loopStart) { tableRows = []; tableLoop = loopStart; }  // rows mark the loop
    if (tableRows.length === 0) { body.textContent = ""; }
    var keep = 0;
    while (keep < tableRows.length && keep < hist.length && tableRows[keep] === hist[keep]) { keep++; }
    while (body.childNodes.length > keep) { body.removeChild(body.lastChild); }
    var frag = document.createDocumentFragment();
    var prev = keep > 0 ? body.childNodes[keep - 1]._cells : null;
    for (var i = keep; i < hist.length; i++) {
      var tr = makeRow(i, prev);
      prev = tr._cells;
      frag.appendChild(tr);
    }
    frag.appendChild(makeRow(hist.length, prev));
    body.appendChild(frag);
    tableRows = hist.slice();
    var rows = body.childNodes;
    for (var r = 0; r < rows.length; r++) { rows[r].classList.toggle("cursor", r === cursor); }
  }

  // The timing diagram of fsmcheck/render/wave.py, drawn over the last WINDOW reactions.
  var WINDOW = 300, ROW = 30, HIGH = 7, LOW = 23, CHAR = 7.4;
  var ROLE = {input: "#1f4e9a", output: "#1a7f37", state: "#24292f", "var": "#8250df"};
  var PALETTE = ["#fde68a", "#bfdbfe", "#bbf7d0", "#fecaca", "#e9d5ff", "#fed7aa", "#a5f3fc",
    "#f5d0fe", "#d9f99d", "#e5e7eb"];
  function waveRows(lo, hi) {
    var rows = [], p;
    function states(f) { var out = []; for (p = lo; p <= hi; p++) { out.push(f(stateAt(p))); } return out; }
    if (D.system) {
      members.forEach(function (m, k) {
        rows.push({name: m.name, kind: "data", role: "state", values: states(function (si) { return modeName(si, k); })});
      });
    } else {
      rows.push({name: "state", kind: "data", role: "state", values: states(function (si) { return modeName(si, 0); })});
    }
    D.inputs.forEach(function (s, k) {
      var vs = [];
      for (p = lo; p < hi; p++) { vs.push((hist[p].input & (1 << k)) !== 0); }
      rows.push({name: s, kind: "bit", role: "input", values: vs});
    });
    D.outputs.forEach(function (s, k) {
      var vs = [];
      for (p = lo; p < hi; p++) { vs.push((edgeOf(hist[p])[3] & (1 << k)) !== 0); }
      rows.push({name: s, kind: "bit", role: "output", values: vs});
    });
    varNames.forEach(function (n, k) {
      rows.push({name: n, kind: "data", role: "var", values: states(function (si) { return show(D.states[si].v[k]); })});
    });
    return rows;
  }
  function renderWave() {
    var box = $("wave-box"), hi = hist.length, lo = Math.max(0, hi - WINDOW);
    var rows = waveRows(lo, hi), n = hi - lo;
    var longest = 1;
    rows.forEach(function (r) { if (r.kind === "data") { r.values.forEach(function (v) { longest = Math.max(longest, String(v).length); }); } });
    var col = Math.max(34, longest * CHAR + 16);
    var left = 18 + Math.max.apply(null, rows.map(function (r) { return r.name.length; }).concat([8])) * CHAR + 24;
    var top = 34, bottom = top + rows.length * ROW;
    var width = left + (n + 1) * col + 16, height = bottom + 40;
    var x = [];
    for (var i = 0; i < n + 2; i++) { x.push(left + i * col); }
    var svg = svgEl("svg", {width: width, height: height, viewBox: "0 0 " + width + " " + height,
      "font-family": "Helvetica, Arial, sans-serif", "font-size": 12, "data-wave": ""});
    svg.appendChild(svgEl("rect", {width: "100%", height: "100%", fill: "white"}));
    svg.appendChild(svgEl("text", {x: left, y: 20, "font-size": 14, "font-weight": "bold"},
      D.subject + (lo > 0 ? " (reactions " + lo + " to " + (hi - 1) + ")" : "")));
    svg.appendChild(svgEl("rect", {x: x[n], y: top, width: col, height: rows.length * ROW, fill: "#f6f8fa"}));
    if (cursor >= lo) {
      svg.appendChild(svgEl("rect", {x: x[cursor - lo], y: top, width: col, height: rows.length * ROW,
        fill: "#dbeafe", "fill-opacity": 0.6, "data-wave-cursor": String(cursor)}));
    }
    for (i = 0; i < n + 2; i++) {
      svg.appendChild(svgEl("line", {x1: x[i], y1: top, x2: x[i], y2: bottom, stroke: "#d0d7de", "stroke-dasharray": "3,3"}));
    }
    var colors = {};
    rows.forEach(function (row, k) {
      var y0 = top + k * ROW, color = ROLE[row.role];
      var g = svgEl("g", {"class": "row " + row.role, "data-name": row.name});
      g.appendChild(svgEl("text", {x: left - 12, y: y0 + 19, "text-anchor": "end", fill: color}, row.name));
      if (row.kind === "bit") {
        var pts = [], j;
        for (j = 0; j < row.values.length; j++) {
          var y = y0 + (row.values[j] ? HIGH : LOW);
          if (row.values[j]) {
            g.appendChild(svgEl("rect", {x: x[j], y: y0 + HIGH, width: x[j + 1] - x[j], height: LOW - HIGH, fill: color, "fill-opacity": 0.12}));
          }
          if (pts.length && pts[pts.length - 1][1] !== y) { pts.push([x[j], y]); }
          else if (!pts.length) { pts.push([x[0], y]); }
          pts.push([x[j + 1], y]);
        }
        if (pts.length) {
          g.appendChild(svgEl("polyline", {points: pts.map(function (q) { return q[0] + "," + q[1]; }).join(" "),
            fill: "none", stroke: color, "stroke-width": 2}));
        }
      } else {
        var a0 = 0;
        while (a0 < row.values.length) {
          var b0 = a0;
          while (b0 + 1 < row.values.length && row.values[b0 + 1] === row.values[a0]) { b0++; }
          var v = String(row.values[a0]);
          if (!(v in colors)) { colors[v] = PALETTE[Object.keys(colors).length % PALETTE.length]; }
          var xa = x[a0] + 1, xb = x[b0 + 1] - 1;
          var poly = [[xa, y0 + 15], [xa + 5, y0 + 5], [xb - 5, y0 + 5], [xb, y0 + 15], [xb - 5, y0 + 25], [xa + 5, y0 + 25]];
          g.appendChild(svgEl("polygon", {points: poly.map(function (q) { return q[0] + "," + q[1]; }).join(" "),
            fill: colors[v], stroke: "#57606a"}));
          g.appendChild(svgEl("text", {x: (xa + xb) / 2, y: y0 + 19, "text-anchor": "middle"}, v));
          a0 = b0 + 1;
        }
      }
      svg.appendChild(g);
    });
    svg.appendChild(svgEl("line", {x1: left, y1: bottom + 6, x2: x[n + 1], y2: bottom + 6, stroke: "#57606a"}));
    for (i = 0; i <= n; i++) {
      var cx = (x[i] + x[i + 1]) / 2;
      svg.appendChild(svgEl("text", {x: cx, y: bottom + 23, "text-anchor": "middle", fill: "#57606a"},
        i < n ? String(lo + i) : "final"));
    }
    svg.appendChild(svgEl("text", {x: left - 12, y: bottom + 23, "text-anchor": "end", fill: "#57606a"}, "reaction"));
    box.textContent = "";
    box.appendChild(svg);
  }

  // -- export --------------------------------------------------------------------------
  function traceJson() {
    var steps = hist.map(function (s) {
      return {state: stateJson(s.from), input: sorted(namesOf(s.input, D.inputs)),
        output: sorted(namesOf(edgeOf(s)[3], D.outputs)), vars: varsOf(s.from)};
    });
    var last = stateAt(hist.length);
    var out = {steps: steps, final: stateJson(last), loop_start: loopStart};
    if (varNames.length) { out.final_vars = varsOf(last); }
    return out;
  }
  function inputsText() {
    return hist.map(function (s) {
      var xs = namesOf(s.input, D.inputs);
      return xs.length ? xs.join(" ") : "absent";
    }).join("\n") + (hist.length ? "\n" : "");
  }
  function vcdText() {
    // As fsmcheck/render/wave.py writes it: reaction i at time i, every signal low and
    // the state final at time n; one scope per member of a system.
    var out = ["$timescale 1 s $end", "$version fsmcheck $end"];
    var top = D.subject.split(/\s+/).join("_").replace(/\./g, "_") || "machine";
    var vars = [], id = 0, n = hist.length, p;
    function ident() { var c = String.fromCharCode(33 + (id % 94)) + (id >= 94 ? String(Math.floor(id / 94)) : ""); id++; return c; }
    function tok(s) { return String(s).split(/\s+/).join("_"); }
    function states(f) { var vs = []; for (p = 0; p <= n; p++) { vs.push(f(stateAt(p))); } return vs; }
    out.push("$scope module " + top + " $end");
    if (!D.system) {
      vars.push({name: "state", type: "string", values: states(function (si) { return modeName(si, 0); })});
    }
    D.inputs.forEach(function (s, k) {
      var vs = []; for (p = 0; p < n; p++) { vs.push(hist[p].input & (1 << k) ? 1 : 0); } vs.push(0);
      vars.push({name: s, type: "wire", values: vs});
    });
    D.outputs.forEach(function (s, k) {
      var vs = []; for (p = 0; p < n; p++) { vs.push(edgeOf(hist[p])[3] & (1 << k) ? 1 : 0); } vs.push(0);
      vars.push({name: s, type: "wire", values: vs});
    });
    if (!D.system) {
      varNames.forEach(function (v, k) {
        vars.push({name: v, type: varInfo[v].bool ? "wire" : "integer",
          values: states(function (si) { var x = D.states[si].v[k]; return typeof x === "boolean" ? (x ? 1 : 0) : x; })});
      });
    }
    vars.forEach(function (v) { v.id = ident(); out.push(declare(v)); });
    if (D.system) {
      members.forEach(function (m, k) {
        out.push("$scope module " + tok(m.name) + " $end");
        var sv = {name: "state", type: "string", values: states(function (si) { return modeName(si, k); })};
        sv.id = ident(); out.push(declare(sv)); vars.push(sv);
        varNames.forEach(function (v, j) {
          if (v.slice(0, m.name.length + 1) !== m.name + ".") { return; }
          var vv = {name: v.slice(m.name.length + 1), type: varInfo[v].bool ? "wire" : "integer",
            values: states(function (si) { var x = D.states[si].v[j]; return typeof x === "boolean" ? (x ? 1 : 0) : x; })};
          vv.id = ident(); out.push(declare(vv)); vars.push(vv);
        });
        out.push("$upscope $end");
      });
    }
    out.push("$upscope $end", "$enddefinitions $end");
    function declare(v) {
      var size = 1;
      if (v.type === "integer") {
        var big = Math.max.apply(null, v.values.map(function (q) { return Math.abs(q); }).concat([0]));
        size = Math.max(1, big.toString(2).length + 1);
      }
      return "$var " + v.type + " " + size + " " + v.id + " " + tok(v.name) + " $end";
    }
    function change(v, q) {
      if (v.type === "string") { return "s" + tok(q) + " " + v.id; }
      if (v.type === "integer") { return "b" + (q < 0 ? (q >>> 0).toString(2) : q.toString(2)) + " " + v.id; }
      return String(q) + v.id;
    }
    for (var t = 0; t <= n; t++) {
      var lines = [];
      vars.forEach(function (v) {
        if (t === 0 || v.values[t] !== v.values[t - 1]) { lines.push(change(v, v.values[t])); }
      });
      if (t === 0) { out.push("#0", "$dumpvars"); out.push.apply(out, lines); out.push("$end"); }
      else if (lines.length) { out.push("#" + t); out.push.apply(out, lines); }
    }
    return out.join("\n") + "\n";
  }
  function download(name, text, type) {
    var a = el("a", {download: name});
    a.href = URL.createObjectURL(new Blob([text], {type: type}));
    document.body.appendChild(a);
    a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 0);
  }

  // For scripts and tests: the same functions the page uses.
  window.fsmExplorer = {
    compile: compile, parse: parse, value: value, traceJson: traceJson, vcd: vcdText,
    inputs: inputsText, holdsAt: holdsAt, load: loadTrace,
    length: function () { return hist.length; }
  };
  if (D.traces.length) { select.value = "0"; loadTrace(0); } else { go(0); }
  document.body.setAttribute("data-ready", "1");
}());
