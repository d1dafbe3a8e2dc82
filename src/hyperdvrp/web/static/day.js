"use strict";
/*
 * Draws one moment of a day: the depot, the requests coloured by state, every vehicle's
 * committed route, its tentative rest and where it is now, and the day's numbers.
 *
 * Both pages feed it the same "frame", the shape of the dispatch service's answers:
 *   {time, slice (slices planned so far), n_slices, day_length?, algorithm, distance, depot: {x, y},
 *    requests: [{id, x, y, demand, service, posted, state, slice, reason?, arrival?, vehicle?}],
 *    vehicles: [{vehicle, committed: [{request, depart, arrival}], tentative: [id], position: {x, y},
 *                returned?}]}
 * so the replay of a finished run and the live day are drawn, and tested, by one code path.
 */
const DayView = (() => {
  const NS = "http://www.w3.org/2000/svg";
  const STATES = ["known", "pending", "committed", "served", "rejected"];
  // Paired-like colours, darker first, so routes stay apart from the state colours of the dots
  const PALETTE = ["#6a3d9a", "#b15928", "#1f78b4", "#33a02c", "#e7298a", "#8c6d31", "#17becf",
                   "#7f7f7f", "#bcbd22", "#393b79", "#ad494a", "#637939"];

  function el(tag, attrs, parent) {
    const node = document.createElementNS(NS, tag);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
    if (parent) parent.appendChild(node);
    return node;
  }

  function num(x, digits = 1) {
    return x === undefined || x === null ? "–" : Number(x).toFixed(digits);
  }

  function vehicleColour(k) {
    return PALETTE[k % PALETTE.length];
  }

  /** A tooltip that follows the pointer over any element given a text with `tip(el, text)`. */
  const tips = new WeakMap();
  function tip(node, text) {
    tips.set(node, text);
  }
  function attachTooltip(svg, box) {
    svg.addEventListener("pointermove", (ev) => {
      let node = ev.target;
      while (node && node !== svg && !tips.has(node)) node = node.parentNode;
      if (!node || node === svg) {
        box.hidden = true;
        return;
      }
      box.textContent = tips.get(node);
      box.hidden = false;
      const pad = 14;
      const w = box.offsetWidth, h = box.offsetHeight;
      box.style.left = `${Math.min(ev.clientX + pad, window.innerWidth - w - 4)}px`;
      box.style.top = `${Math.min(ev.clientY + pad, window.innerHeight - h - 4)}px`;
    });
    svg.addEventListener("pointerleave", () => { box.hidden = true; });
  }

  class View {
    /**
     * @param {SVGSVGElement} svg  the map
     * @param {object} depot  {x, y}
     * @param {Array<{x, y}>} points  points the plane must show from the start (may grow later)
     */
    constructor(svg, depot, points) {
      this.svg = svg;
      this.depot = depot;
      this.bounds = null;
      this.requests = new Map(); // id -> circle
      this.vehicles = new Map(); // k -> {group, done, rest, truck}
      this.layers = {
        routes: el("g", {class: "routes"}, svg),
        requests: el("g", {class: "requests"}, svg),
      };
      this.depotMark = el("rect", {class: "depot"}, svg);
      this.layers.trucks = el("g", {class: "trucks"}, svg); // on top: a vehicle at the depot stays in sight
      this.extend([depot, ...points]);
      tip(this.depotMark, `depot\nat (${num(depot.x)}, ${num(depot.y)})`);
      this.place();
      attachTooltip(svg, document.getElementById("tip"));
    }

    /** Grow the plane to hold `points`; it never shrinks, so the picture does not jump. */
    extend(points) {
      let b = this.bounds, grew = false;
      for (const p of points) {
        if (!b) { b = {x0: p.x, x1: p.x, y0: p.y, y1: p.y}; grew = true; continue; }
        if (p.x < b.x0) { b.x0 = p.x; grew = true; }
        if (p.x > b.x1) { b.x1 = p.x; grew = true; }
        if (p.y < b.y0) { b.y0 = p.y; grew = true; }
        if (p.y > b.y1) { b.y1 = p.y; grew = true; }
      }
      this.bounds = b;
      return grew;
    }

    /** The view box and the mark sizes follow the bounds; y grows upwards as in the instance. */
    place() {
      const b = this.bounds;
      const span = Math.max(b.x1 - b.x0, b.y1 - b.y0, 1);
      const pad = span * 0.05;
      this.r = span / 110;
      this.svg.setAttribute("viewBox", `${b.x0 - pad} ${-b.y1 - pad} ${b.x1 - b.x0 + 2 * pad} ${b.y1 - b.y0 + 2 * pad}`);
      this.svg.setAttribute("preserveAspectRatio", "xMidYMid meet");
      const s = this.r * 2.6;
      Object.entries({x: this.depot.x - s / 2, y: -this.depot.y - s / 2, width: s, height: s})
        .forEach(([k, v]) => this.depotMark.setAttribute(k, v));
      for (const c of this.requests.values()) c.setAttribute("r", this.r);
      for (const v of this.vehicles.values()) v.truck.setAttribute("d", this.diamond());
    }

    /** A vehicle is a diamond, bigger than a request's dot, so it is not taken for one. */
    diamond() {
      const s = this.r * 2.1;
      return `M0,${-s}L${s},0L0,${s}L${-s},0Z`;
    }

    point(p) {
      return `${p.x},${-p.y}`;
    }

    render(frame) {
      this.time = frame.time;
      if (this.extend(frame.requests)) this.place();
      const byId = new Map(frame.requests.map((r) => [String(r.id), r]));
      this.renderRequests(frame.requests);
      this.renderVehicles(frame.vehicles, byId);
      this.renderInfo(frame);
    }

    renderRequests(requests) {
      const seen = new Set();
      for (const r of requests) {
        const key = String(r.id);
        seen.add(key);
        let c = this.requests.get(key);
        if (!c) {
          c = el("circle", {class: "req", "data-request": key, cx: r.x, cy: -r.y, r: this.r}, this.layers.requests);
          this.requests.set(key, c);
        }
        if (c.getAttribute("data-state") !== r.state) c.setAttribute("data-state", r.state);
        const lines = [`request ${r.id} · ${r.state}`, `at (${num(r.x)}, ${num(r.y)})`,
                       `demand ${num(r.demand, 0)}, service ${num(r.service)}`,
                       `posted ${num(r.posted)}, slice ${r.slice ?? "–"}`];
        if (r.vehicle !== undefined && r.vehicle !== null) lines.push(`vehicle ${r.vehicle}, arrives ${num(r.arrival)}`);
        if (r.reason) lines.push(`rejected: ${r.reason}`);
        tip(c, lines.join("\n"));
      }
      for (const [key, c] of this.requests) {
        if (!seen.has(key)) { c.remove(); this.requests.delete(key); }
      }
    }

    renderVehicles(vehicles, byId) {
      const seen = new Set();
      const depot = this.depot;
      const where = (id) => byId.get(String(id));
      for (const v of vehicles) {
        const key = String(v.vehicle);
        seen.add(key);
        let m = this.vehicles.get(key);
        if (!m) {
          const colour = vehicleColour(Number(v.vehicle) || 0);
          const group = el("g", {class: "vehicle", "data-vehicle": key}, this.layers.routes);
          m = {
            group,
            done: el("polyline", {class: "done", stroke: colour}, group),
            rest: el("polyline", {class: "rest", stroke: colour}, group),
            truck: el("path", {class: "truck", "data-truck": key, fill: colour, d: this.diamond()}, this.layers.trucks),
          };
          this.vehicles.set(key, m);
        }
        const done = [depot, ...v.committed.map((s) => where(s.request)).filter(Boolean)];
        const rest = [done[done.length - 1], ...(v.tentative || []).map(where).filter(Boolean), depot];
        if (v.returned) done.push(depot);
        m.done.setAttribute("points", done.map((p) => this.point(p)).join(" "));
        m.rest.setAttribute("points", v.returned ? "" : rest.map((p) => this.point(p)).join(" "));
        const pos = v.position || depot;
        m.truck.setAttribute("transform", `translate(${pos.x},${-pos.y})`);
        const stops = v.committed.map((s) => s.request);
        const next = v.committed.find((s) => s.arrival > this.time);
        const lines = [`vehicle ${v.vehicle}`, `at (${num(pos.x)}, ${num(pos.y)})`,
                       `committed (${stops.length}): ${stops.join(" → ") || "–"}`,
                       `tentative (${(v.tentative || []).length}): ${(v.tentative || []).join(" → ") || "–"}`];
        if (v.committed.length) lines.push(`left the depot at ${num(v.committed[0].depart)}`);
        if (next) lines.push(`next: request ${next.request}, arrives ${num(next.arrival)}`);
        const text = lines.join("\n");
        tip(m.group, text);
        tip(m.truck, text);
      }
      for (const [key, m] of this.vehicles) {
        if (!seen.has(key)) { m.group.remove(); m.truck.remove(); this.vehicles.delete(key); }
      }
    }

    renderInfo(frame) {
      const clock = document.getElementById("clock");
      clock.setAttribute("data-clock", String(frame.time));
      clock.textContent = num(frame.time);
      document.getElementById("day-length").textContent = frame.day_length ? ` of ${num(frame.day_length)}` : "";
      document.getElementById("slice").textContent = `${frame.slice} of ${frame.n_slices}`;
      document.getElementById("algorithm").textContent = frame.algorithm;
      document.getElementById("distance").textContent = num(frame.distance, 2);
      const counts = Object.fromEntries(STATES.map((s) => [s, 0]));
      for (const r of frame.requests) counts[r.state] = (counts[r.state] || 0) + 1;
      for (const s of STATES) document.querySelector(`[data-count="${s}"]`).textContent = counts[s];
      document.getElementById("vehicles").textContent = frame.vehicles.length;
    }
  }

  return {View, num};
})();
