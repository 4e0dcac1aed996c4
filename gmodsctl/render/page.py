"""``gmodsctl view``: one self-contained HTML page per model (issue 27). The goal model and
the role model as drawn by :mod:`gmodsctl.render.svg`, and for each trace a step slider
over the instance tree after every step (states coloured, keys, assignments, the
operation, its run-log lines, failed ``expect`` lines marked). Clicking a goal shows what
the language server's hover says (:mod:`gmodsctl.model.describe`, as data).

Self-contained: styles, script and data are inline; nothing is fetched. Safe on hostile
models: every text from a model or trace is HTML-escaped, the data travel as JSON with
``<`` escaped, and the script writes them with ``textContent`` only.
"""

from __future__ import annotations

import copy
import json
from dataclasses import field
from html import escape
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.model import Model
from gmodsctl.model.describe import goal_facts
from gmodsctl.model.printer import expr_text
from gmodsctl.runtime.engine import Engine
from gmodsctl.semantics.readings import CORRECTED, Semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import StepLog, run_trace

MAX_STEPS = 1000
"""Steps a page draws per trace by default (each step is a drawing in the page)."""


@dataclass
class StepView:
    step: int
    line: int
    op: str
    ok: bool
    kind: str
    log: list[str]
    error: str | None
    svg: str | None
    state: dict[str, Any]


@dataclass
class TraceView:
    name: str
    semantics: str
    steps: list[StepView] = field(default_factory=list)
    note: str = ""
    """What the trace shows (a verdict, for ``verify --html``)."""


class TooManySteps(ValueError):
    pass


def trace_view(name: str, trace: T.Trace, model: Model, sem: Semantics = CORRECTED,
               max_steps: int = MAX_STEPS, note: str = "") -> TraceView:
    """Runs the trace once (going on after failures, as ``render --trace`` does) and keeps
    every step's drawing and state."""
    from gmodsctl.render.svg import instances_svg
    from gmodsctl.report.runlog import state_json, step_lines

    n = sum(not isinstance(op, T.ModelRef | T.SemanticsOp) for op in trace.ops)
    if n > max_steps:
        raise TooManySteps(f"{name} has {n} steps; a page draws at most {max_steps} per "
                           "trace (pass --max-steps)")
    view = TraceView(name, sem.name, note=note)
    empty: dict[str, Any] = {"instances": [], "agents": {}, "assignments": []}
    view.steps.append(StepView(0, 0, "(before the first operation)", True, "start", [],
                               None, None, empty))

    def observe(log: StepLog, engine: Engine) -> None:
        svg = instances_svg(engine, f"{name}, step {log.step}") if engine.root else None
        view.steps.append(StepView(log.step, log.line, log.op, log.ok, log.kind,
                                   step_lines(engine, log),
                                   log.error, svg,
                                   copy.deepcopy(state_json(engine))))
    run_trace(trace, model, sem, keep_going=True, observe=observe)
    return view


def _plain(markdown: str) -> str:
    return markdown.replace("**", "").replace("`", "")


def model_data(m: Model) -> dict[str, Any]:
    """What a click shows: goals (the hover's facts), roles, capabilities, agents."""
    goals = {}
    for g in m.goals:
        f = goal_facts(m, g.name)
        goals[g.name] = {
            "label": f.label, "kind": f.kind, "parent": f.parent,
            "keys": [{"name": k.name + k.type, "domain": list(k.domain),
                      "sources": _plain(k.sources)}
                     for k in f.keys],
            "triggers_in": [f"{e} {a} from {s}" for e, a, s in f.triggers_in],
            "triggers_out": [f"{e}({', '.join(ks)}) {a} {t}" for e, ks, a, t in f.triggers_out],
            "preceded_by": list(f.preceded_by), "precedes": list(f.precedes),
            "achieved_by": list(f.achieved_by), "leaf": f.leaf,
            "properties": list(f.properties)}
    roles = {r.name: {"achieves": list(r.achieves), "requires": list(r.requires),
                      "needs": list(r.needs), "uses": list(r.uses),
                      "goodness": expr_text(r.goodness) if r.goodness is not None else
                      "the OMACS default (Def. 4.12)"} for r in m.roles}
    agents = {a.name: {"type": a.type, "possesses": m.agent_possesses(a)} for a in m.agents}
    return {"goals": goals, "roles": roles, "agents": agents}


def _json(data: Any) -> str:
    """JSON safe inside ``<script>``: no ``<`` can end the element or open a comment."""
    return json.dumps(data, ensure_ascii=False, sort_keys=True).replace("<", "\\u003c") \
        .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def page_html(m: Model, traces: list[TraceView], title: str | None = None,
              subtitle: str = "") -> str:
    """The page. Deterministic: the same model and traces give byte-identical HTML."""
    from gmodsctl.render.svg import model_svg, role_svg

    title = title or f"{m.title or m.name}"
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           '<meta name="viewport" content="width=device-width, initial-scale=1">',
           "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
           "style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:\">",
           f"<title>{escape(title)} - gmodsctl view</title>", f"<style>{CSS}</style>",
           "</head><body>", '<div id="layout"><main>',
           f'<header><h1 id="title">{escape(title)}</h1>'
           f'<p class="sub">{escape(subtitle)}</p></header>']
    out.append('<nav id="toc"><a href="#goal-model">goal model</a>'
               + (' · <a href="#role-model">role model</a>' if m.roles else "")
               + "".join(f' · <a href="#trace-{k}">{escape(t.name)}</a>'
                         for k, t in enumerate(traces))
               + ' <label class="fit"><input type="checkbox" id="fit" checked> fit drawings '
               "to the width</label></nav>")
    if m.root is not None:
        out.append('<section id="goal-model"><h2>Goal model</h2><div class="drawing">'
                   + model_svg(m) + "</div></section>")
    if m.roles:
        out.append('<section id="role-model"><h2>Role model</h2><div class="drawing">'
                   + role_svg(m) + "</div></section>")
    for k, t in enumerate(traces):
        out.append(_trace_section(k, t))
    out.append("</main>")
    out.append('<aside id="details"><h2>Details</h2><div id="details-body"><p class="hint">'
               "Click a goal, role, capability, agent or instance.</p></div></aside></div>")
    data = {"model": model_data(m),
            "traces": [[s.state for s in t.steps] for t in traces]}
    out.append(f'<script type="application/json" id="gmods-data">{_json(data)}</script>')
    out.append(f"<script>{SCRIPT}</script>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _trace_section(k: int, t: TraceView) -> str:
    n = len(t.steps) - 1
    failed = sum(not s.ok for s in t.steps)
    parts = [f'<section class="trace" id="trace-{k}" data-trace="{k}">',
             f"<h2>Trace {escape(t.name)}</h2>",
             f'<p class="sub">{n} steps, {failed} failed, semantics {escape(t.semantics)}'
             + (f" - {escape(t.note)}" if t.note else "") + "</p>",
             '<div class="controls">'
             f'<button type="button" class="prev" aria-label="previous step">&#9664;</button>'
             f'<input type="range" class="slider" min="0" max="{n}" value="0" '
             f'aria-label="step of {escape(t.name)}">'
             f'<button type="button" class="next" aria-label="next step">&#9654;</button>'
             f'<span class="step-label">step 0 of {n}</span></div>',
             '<div class="trace-body"><ol class="steplist" start="0">']
    for s in t.steps:
        cls = "ok" if s.ok else ("expect-failed" if s.kind == "expect" else "failed")
        mark = "" if s.ok else " ✗"
        where = f"line {s.line}: " if s.line else ""
        parts.append(f'<li data-step="{s.step}" class="{cls}">{escape(where + s.op)}{mark}</li>')
    parts.append('</ol><div class="frames">')
    for s in t.steps:
        hidden = "" if s.step == 0 else " hidden"
        cls = "frame" + ("" if s.ok else " failed")
        parts.append(f'<div class="{cls}" data-step="{s.step}"{hidden}>')
        parts.append(f'<p class="op"><b>step {s.step}</b> {escape(s.op)}</p>')
        if s.error:
            parts.append(f'<p class="error">{escape(s.error)}</p>')
        if s.log:
            parts.append(f'<pre class="log">{escape(chr(10).join(s.log))}</pre>')
        parts.append('<div class="drawing">' + (s.svg or '<p class="hint">nothing is '
                                                 "instantiated yet</p>") + "</div></div>")
    parts.append("</div></div></section>")
    return "\n".join(parts)


CSS = """
body{font-family:Helvetica,Arial,sans-serif;margin:0;color:#111;background:#fafafa}
#layout{display:flex;align-items:flex-start}
main{flex:1;min-width:0;padding:0 16px 40px}
aside{position:sticky;top:0;width:340px;max-height:100vh;overflow:auto;
  background:#fff;border-left:1px solid #ccc;padding:0 14px 20px;box-sizing:border-box}
h1{font-size:22px;margin:16px 0 2px}h2{font-size:17px;margin:22px 0 6px}
.sub{color:#555;margin:2px 0 8px;font-size:13px}
body:not(.actual-size) .drawing svg{max-width:100%;height:auto}
.fit{margin-left:14px;font-size:13px;color:#333}
.drawing{overflow:auto;background:#fff;border:1px solid #ddd;border-radius:4px}
.controls{display:flex;gap:8px;align-items:center;margin:6px 0}
.slider{flex:1;max-width:520px}
.trace-body{display:flex;gap:12px;align-items:flex-start}
.steplist{width:300px;max-height:520px;overflow:auto;font-size:12px;margin:0;
  padding-left:34px;background:#fff;border:1px solid #ddd;font-family:monospace}
.steplist li{cursor:pointer;padding:1px 2px}
.steplist li.current{background:#dbe8ff}
.steplist li.failed,.steplist li.expect-failed{color:#a00000;font-weight:bold}
.frames{flex:1;min-width:0}
.op{margin:2px 0;font-family:monospace}.error{color:#a00000;margin:2px 0}
.log{font-size:11px;background:#f4f4f4;padding:4px;margin:4px 0;white-space:pre-wrap}
g.goal,g.role,g.capability,g.attribute,g.agent,g.instance{cursor:pointer}
g.selected rect{stroke:#0050d0;stroke-width:3}
#details-body dt{font-weight:bold;margin-top:6px}#details-body dd{margin:0 0 0 10px}
.hint{color:#666}
"""

SCRIPT = r"""
(function(){
"use strict";
const DATA = JSON.parse(document.getElementById("gmods-data").textContent);
const body = document.getElementById("details-body");
function el(tag, text, cls){const e=document.createElement(tag);
  if(text!==undefined&&text!==null)e.textContent=String(text); if(cls)e.className=cls; return e;}
function show(title, rows){
  body.replaceChildren(); body.appendChild(el("h3", title));
  const dl=el("dl");
  for(const [k,v] of rows){ if(v===undefined||v===null||(Array.isArray(v)&&!v.length))continue;
    dl.appendChild(el("dt",k));
    for(const item of (Array.isArray(v)?v:[v])) dl.appendChild(el("dd",item)); }
  body.appendChild(dl);
}
function goalRows(name){
  const g=DATA.model.goals[name]; if(!g)return [];
  return [["kind", g.kind+(g.parent?" - child of "+g.parent:" - the root")],
    ["label", g.label!==name?g.label:null],
    ["keys", g.keys.map(k=>k.name+(k.domain.length?" in {"+k.domain.join(", ")+"}":"")
      +" - from "+k.sources)],
    ["triggers in", g.triggers_in], ["triggers out", g.triggers_out],
    ["preceded by", g.preceded_by], ["precedes", g.precedes],
    ["achieved by", g.leaf?(g.achieved_by.length?g.achieved_by:["no role (achievable)"]):null],
    ["properties", g.properties]];
}
function selectBox(g){
  document.querySelectorAll("g.selected").forEach(x=>x.classList.remove("selected"));
  g.classList.add("selected");
  const key=g.getAttribute("data-key"), cls=g.getAttribute("class").split(" ")[0];
  body.setAttribute("data-selected", cls+":"+key);
  if(cls==="goal"){ const name=g.getAttribute("data-goal")||key;
    show("goal "+name, goalRows(name)); return; }
  if(cls==="role"){ const name=key.replace(/^role:/,""), r=DATA.model.roles[name]||{};
    show("role "+name, [["achieves",r.achieves],["requires",r.requires],["needs",r.needs],
      ["uses",r.uses],["goodness",r.goodness]]); return; }
  if(cls==="agent"){ const name=key.replace(/^agent:/,""), a=DATA.model.agents[name]||{};
    show("agent "+name, [["type",a.type],["possesses",Object.entries(a.possesses||{})
      .map(([c,v])=>c+" = "+v)]]); return; }
  if(cls==="capability"||cls==="attribute"){ const name=key.replace(/^[a-z]+:/,"");
    const who=Object.entries(DATA.model.roles).filter(([,r])=>
      (cls==="capability"?r.requires:r.needs).includes(name)).map(([n])=>n);
    const has=cls==="capability"?Object.entries(DATA.model.agents).filter(([,a])=>
      name in (a.possesses||{})).map(([n])=>n):[];
    show(cls+" "+name, [[cls==="capability"?"required by":"needed by",who],
      ["possessed by",has]]); return; }
  if(cls==="instance"){ const frame=g.closest(".frame"), sec=g.closest(".trace");
    const st=DATA.traces[+sec.dataset.trace][+frame.dataset.step];
    const i=st.instances.find(x=>x.id===key)||{};
    const who=st.assignments.filter(a=>a.goal===key).map(a=>a.agent+" as "+a.role);
    show("instance "+key, [["spec goal",i.spec],["state",i.state],["parent",i.parent],
      ["values",Object.entries(i.values||{}).map(([k,v])=>k+" = "+v+
        ((i.inherited||[]).includes(k)?" (from the parent)":""))],
      ["created by",i.trigger],["modified",Object.entries(i.mod||{}).map(([k,v])=>k+" = "+v)],
      ["assigned",who]].concat(goalRows(i.spec).slice(0,1))); return; }
}
const fit=document.getElementById("fit");
fit.addEventListener("change", ()=>document.body.classList.toggle("actual-size", !fit.checked));
document.querySelectorAll("g.goal,g.role,g.capability,g.attribute,g.agent,g.instance")
  .forEach(g=>g.addEventListener("click", ev=>{ev.stopPropagation(); selectBox(g);}));
function setStep(sec, n){
  const slider=sec.querySelector(".slider"), max=+slider.max;
  n=Math.max(0, Math.min(max, n)); slider.value=String(n); slider.setAttribute("value", String(n));
  sec.querySelectorAll(".frame").forEach(f=>{f.hidden=(+f.dataset.step!==n);});
  sec.querySelectorAll(".steplist li").forEach(li=>
    li.classList.toggle("current", +li.dataset.step===n));
  sec.querySelector(".step-label").textContent="step "+n+" of "+max;
  sec.setAttribute("data-current", String(n));
}
document.querySelectorAll("section.trace").forEach(sec=>{
  const slider=sec.querySelector(".slider");
  slider.addEventListener("input", ()=>setStep(sec, +slider.value));
  sec.querySelector(".prev").addEventListener("click", ()=>setStep(sec, +slider.value-1));
  sec.querySelector(".next").addEventListener("click", ()=>setStep(sec, +slider.value+1));
  sec.querySelectorAll(".steplist li").forEach(li=>li.addEventListener("click",
    ()=>setStep(sec, +li.dataset.step)));
  setStep(sec, 0);
});
// #trace=K&step=N&click=KEY: open a step and click a box (links, and the browser tests)
const q=new URLSearchParams(location.hash.replace(/^#/, ""));
const sec=document.getElementById("trace-"+(q.get("trace")||"0"));
if(sec&&q.has("step")){ const s=sec.querySelector(".slider"); s.value=q.get("step");
  s.dispatchEvent(new Event("input")); }
if(q.has("click")){ const key=q.get("click");
  const scope=sec&&q.has("step")?sec.querySelector(".frame:not([hidden])"):document;
  const g=[...scope.querySelectorAll("g[data-key]")].find(x=>x.getAttribute("data-key")===key);
  if(g) g.dispatchEvent(new MouseEvent("click", {bubbles:true})); }
document.body.setAttribute("data-ready", "1");
})();
"""
