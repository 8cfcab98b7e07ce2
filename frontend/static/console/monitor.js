// Live monitor: refresh the table from /api/v1/researcher/studies/{slug}/monitor every 5 s.
const table = document.getElementById("monitor");
const updated = document.getElementById("updated");
const slug = table.dataset.slug;
// A viewer may watch the monitor but not open timelines: no links then.
const links = table.dataset.links !== "no";

function cell(text, href) {
  const td = document.createElement("td");
  if (href) {
    const a = document.createElement("a");
    a.href = href;
    a.textContent = text;
    td.append(a);
  } else {
    td.textContent = text;
  }
  return td;
}

async function refresh() {
  try {
    const res = await fetch(`/api/v1/researcher/studies/${encodeURIComponent(slug)}/monitor`, { credentials: "same-origin" });
    if (!res.ok) return;
    const data = await res.json();
    const body = document.createElement("tbody");
    for (const r of data.sessions) {
      const tr = document.createElement("tr");
      if (r.flag) tr.className = `flag-${r.flag}`;
      const who = r.code + (r.test ? " (test)" : "") + (r.simulated ? " (simulated)" : "");
      tr.append(
        cell(who, links ? `/console/studies/${encodeURIComponent(slug)}/participants/${encodeURIComponent(r.code)}` : null),
        cell(r.condition || "–"), cell(`${r.kind || r.phase} #${r.seq}`), cell(r.mission || "–"),
        cell(r.building == null ? "–" : String(r.building)), cell(r.last_activity_at.slice(0, 19)),
        cell(`${r.idle_s} s`), cell(r.flag));
      body.append(tr);
    }
    if (!data.sessions.length) {
      const tr = document.createElement("tr");
      const td = cell("No session in progress.");
      td.colSpan = 8;
      tr.append(td);
      body.append(tr);
    }
    table.tBodies[0].replaceWith(body);
    updated.textContent = `${data.now.slice(0, 19)}Z`;
  } catch { /* keep the last table; try again next time */ }
}

setInterval(refresh, 5000);
