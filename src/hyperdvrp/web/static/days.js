"use strict";
/* The list of days on the service: GET /days, refreshed every few seconds. */
(() => {
  const body = document.querySelector("#days tbody");
  const status = document.getElementById("status");
  const empty = document.getElementById("empty");

  function cell(row, text, cls) {
    const td = row.insertCell();
    td.textContent = text;
    if (cls) td.className = cls;
    return td;
  }

  async function refresh() {
    try {
      const answer = await fetch("/days", {headers: {Accept: "application/json"}, cache: "no-store"});
      if (!answer.ok) throw new Error(`/days: ${answer.status} ${answer.statusText}`);
      const days = await answer.json();
      body.replaceChildren();
      for (const d of days) {
        const row = body.insertRow();
        row.dataset.day = d.id;
        const link = document.createElement("a");
        link.href = `/days/${encodeURIComponent(d.id)}/view`;
        link.textContent = d.name;
        cell(row, "").appendChild(link);
        cell(row, d.algorithm);
        cell(row, d.time.toFixed(1), "num");
        cell(row, `${d.slice} of ${d.n_slices}`, "num");
        const c = d.counts;
        cell(row, `${c.pending} / ${c.committed} / ${c.served} / ${c.rejected}`, "num");
        cell(row, d.distance_committed.toFixed(2), "num");
        cell(row, d.closed ? "closed" : "open");
      }
      empty.hidden = days.length > 0;
      status.textContent = `${days.length} day${days.length === 1 ? "" : "s"}`;
      status.classList.remove("error");
    } catch (err) {
      status.textContent = String(err.message || err);
      status.classList.add("error");
    }
  }

  refresh();
  setInterval(refresh, 5000);
})();
