"use strict";
/*
 * Replays a finished run from the timeline embedded in the page (hyperdvrp.web.timeline):
 * the slider sets the clock, the play button moves it; every moment is turned into the same
 * frame the live page gets from the service, and drawn by DayView.
 */
(() => {
  const day = JSON.parse(document.getElementById("day-data").textContent);
  const T = day.day_length;
  const view = new DayView.View(document.getElementById("map"), day.depot, day.requests);
  const slider = document.getElementById("time");
  const play = document.getElementById("play");
  const speed = document.getElementById("speed");
  const requestAt = new Map(day.requests.map((r) => [r.id, r]));

  function stateAt(r, t) {
    if (r.rejected !== undefined && t >= r.rejected) return "rejected";
    if (r.arrival !== undefined && t >= r.arrival) return "served";
    if (r.committed !== undefined && t >= r.committed) return "committed";
    if (t >= r.revealed) return "pending";
    return "known";
  }

  function lerp(a, b, f) {
    return {x: a.x + (b.x - a.x) * f, y: a.y + (b.y - a.y) * f};
  }

  function dist(a, b) {
    return Math.hypot(b.x - a.x, b.y - a.y);
  }

  /** Where vehicle `v` is at `t` and how far it has driven: legs from its stops' depart/arrival. */
  function drive(v, t) {
    let at = day.depot, travelled = 0;
    const legs = v.stops.map((s) => ({to: requestAt.get(s.request), depart: s.depart, arrival: s.arrival}));
    const last = v.stops[v.stops.length - 1];
    legs.push({to: day.depot, depart: last.start + requestAt.get(last.request).service, arrival: v.return});
    for (const leg of legs) {
      if (t < leg.depart) break;
      const length = dist(at, leg.to);
      if (t < leg.arrival) {
        const f = (t - leg.depart) / (leg.arrival - leg.depart);
        return {position: lerp(at, leg.to, f), travelled: travelled + f * length};
      }
      travelled += length;
      at = leg.to;
    }
    return {position: at, travelled};
  }

  function frameAt(t) {
    const requests = [];
    for (const r of day.requests) {
      if (t < r.posted) continue;
      const state = stateAt(r, t);
      requests.push({...r, state, vehicle: state === "committed" || state === "served" ? r.vehicle : undefined});
    }
    let distance = 0;
    const vehicles = [];
    for (const v of day.vehicles) {
      const committed = v.stops.filter((s) => t >= s.committed);
      if (!committed.length) continue;
      const {position, travelled} = drive(v, t);
      distance += travelled;
      vehicles.push({vehicle: v.vehicle, committed, tentative: [], position,
                     returned: committed.length === v.stops.length && t >= v.return});
    }
    // slice s is planned at its start t_s: by t, every slice with t_s <= t has been (the service's "slice")
    const slice = Math.min(day.n_slices, Math.floor((t * day.n_slices) / T + 1e-9) + 1);
    return {time: t, slice, n_slices: day.n_slices, day_length: T, depot: day.depot, requests, vehicles,
            distance, algorithm: `${day.algorithm} · seed ${day.seed}`};
  }

  function show() {
    view.render(frameAt(Number(slider.value)));
  }

  let playing = null;
  function stop() {
    if (playing !== null) cancelAnimationFrame(playing);
    playing = null;
    play.textContent = "▶ play";
  }
  function start() {
    if (Number(slider.value) >= T) slider.value = 0;
    play.textContent = "❚❚ pause";
    let last = performance.now();
    const step = (now) => {
      const t = Math.min(T, Number(slider.value) + ((now - last) / 1000) * (T / Number(speed.value)));
      last = now;
      slider.value = t;
      show();
      playing = t < T ? requestAnimationFrame(step) : null;
      if (playing === null) stop();
    };
    playing = requestAnimationFrame(step);
  }

  slider.max = T;
  slider.addEventListener("input", show);
  play.addEventListener("click", () => (playing === null ? start() : stop()));
  show();
})();
