// Test sessions (opened from the console's "Play as a test participant" link): a TEST
// banner above every screen and a control to jump ahead to any mission not yet started.
// The server says whether a session is a test one (`test: true` in GET /session and at
// arrival, from its signed preview token); for real participants none of this is drawn,
// and the server refuses their jumps (403).

import { h } from "./dom.js";

/**
 * @param {{api, S, current: () => object, show: (step) => Promise<void>, recover: (err) => Promise<void>}} app
 */
export function enableTestMode(app) {
  if (document.getElementById("test-banner")) return;
  const { api, S } = app;
  const list = h("ul", { class: "test-missions" });
  const problem = h("p", { class: "muted", role: "status" });
  const close = h("button", { class: "btn btn-secondary", type: "button" }, S.test_jump_close);
  const dialog = h("dialog", { class: "dialog", id: "test-jump-dialog", "aria-labelledby": "test-jump-title" },
    h("h2", { id: "test-jump-title" }, S.test_jump_title),
    h("p", {}, S.test_jump_body), problem, list, h("div", { class: "actions" }, close));
  close.addEventListener("click", () => dialog.close());

  const go = async (mission, button) => {
    const step = app.current();
    if (!step) return;
    list.querySelectorAll("button").forEach((b) => { b.disabled = true; });
    try {
      const next = await api.jump(step.seq, mission.index);
      dialog.close();
      await app.show(next);
    } catch (err) {
      dialog.close();
      await app.recover(err);
    }
    button.disabled = false;
  };

  const open = async () => {
    list.replaceChildren();
    problem.textContent = S.loading;
    dialog.showModal();
    let out;
    try {
      out = await api.missions();
    } catch (err) {
      problem.textContent = err.message;
      return;
    }
    problem.textContent = out.reason || "";
    list.replaceChildren(...out.missions.map((m) => {
      const state = S[`test_jump_${m.state}`] || m.state;
      const name = m.practice ? `${m.name} (${S.practice})` : m.name;
      const button = h("button", { class: "btn btn-secondary", type: "button", "data-testid": "test-jump-mission",
        "data-mission": m.id, disabled: !m.can_jump }, name);
      button.addEventListener("click", () => go(m, button));
      return h("li", { "data-state": m.state }, button, m.state === "open" ? null : h("span", { class: "muted" }, ` ${state}`));
    }));
    const first = list.querySelector("button:not([disabled])") || close;
    first.focus();
  };

  const jump = h("button", { class: "btn btn-secondary test-banner-jump", type: "button", "data-testid": "test-jump" },
    S.test_jump);
  jump.addEventListener("click", open);
  const banner = h("aside", { class: "test-banner", id: "test-banner", "data-testid": "test-banner",
    "aria-label": S.test_banner_label },
  h("span", { class: "test-banner-badge" }, S.test_banner), h("span", {}, S.test_banner_body), jump);
  document.querySelector(".site-header").before(banner);
  document.body.append(dialog);
}
