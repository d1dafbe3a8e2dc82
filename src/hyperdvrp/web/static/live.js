"use strict";
/*
 * The live day: draws the dispatch service's answers, and redraws on every server-sent event.
 * It reads only the JSON API -- GET /days/{id}, /requests, /plan -- and listens to /events, so the
 * page shows exactly what any other client of the service would see, without reloading.
 */
(() => {
  const dayId = document.body.dataset.day;
  const base = `/days/${encodeURIComponent(dayId)}`;
  const status = document.getElementById("status");
  let view = null;

  async function getJSON(path) {
    const answer = await fetch(path, {headers: {Accept: "application/json"}, cache: "no-store"});
    if (!answer.ok) {
      let detail = answer.statusText;
      try { detail = (await answer.json()).detail || detail; } catch (_) { /* not JSON */ }
      throw new Error(`${path}: ${answer.status} ${detail}`);
    }
    return answer.json();
  }

  function algorithmLabel(day) {
    const c = day.choice;
    if (!c) return day.algorithm;
    const source = c.model_source ? `, ${c.model_source} model` : "";
    return `${day.algorithm} (auto: MEMSO/2MPSO predicted ${DayView.num(c.prediction, 3)}${source})`;
  }

  async function refresh() {
    const [day, requests, plan] = await Promise.all([getJSON(base), getJSON(`${base}/requests`), getJSON(`${base}/plan`)]);
    if (!view) view = new DayView.View(document.getElementById("map"), plan.depot, requests);
    document.querySelector("header h1").textContent = day.name;
    document.title = `${day.name} · hyperdvrp`;
    view.render({time: plan.time, slice: day.slice, n_slices: day.n_slices, day_length: day.day_length,
                 algorithm: algorithmLabel(day), distance: day.distance_committed, depot: plan.depot,
                 requests, vehicles: plan.vehicles});
    document.body.dataset.closed = String(day.closed);
    return day;
  }

  // one refresh at a time; events that come during one are folded into a single next one
  let running = false, again = false;
  async function update() {
    if (running) { again = true; return; }
    running = true;
    try {
      do {
        again = false;
        const day = await refresh();
        setStatus(day.closed ? "closed" : live ? "live" : "connecting…");
      } while (again);
    } catch (err) {
      setStatus(String(err.message || err), true);
    } finally {
      running = false;
    }
  }

  function setStatus(text, error = false) {
    status.textContent = text;
    status.classList.toggle("error", error);
  }

  let live = false;
  const events = new EventSource(`${base}/events`);
  for (const name of ["accepted", "rejected", "slice", "committed", "closed"]) events.addEventListener(name, update);
  events.addEventListener("closed", () => events.close()); // the stream ends with the day
  events.onopen = () => { live = true; update(); };
  events.onerror = () => {
    live = false;
    if (events.readyState !== EventSource.CLOSED) setStatus("reconnecting…");
  };
  update();
})();
