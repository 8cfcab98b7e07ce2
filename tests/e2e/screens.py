"""Helpers for the participant-screen tests: test sessions, the mission jump, map label boxes."""

from __future__ import annotations

from typing import Any

from playwright.sync_api import Page

from tests.e2e.player import Player
from trustscout.sim.server import local_preview

#: The steps a participant can be on once consent is given and before the first mission.
AFTER_CONSENT = ("survey", "instructions", "quiz", "mission_intro")


def open_test_session(page: Page, base: str, slug: str) -> Player:
    """A test participant (the console's signed link), past consent."""
    player = Player(page)
    page.goto(f"{base}/s/{slug}?preview={local_preview(slug, 'test', hours=1)}")
    player.wait_for_step()
    player.play_until(*AFTER_CONSENT)
    return player


def jump_with_the_control(player: Player, mission_id: str) -> dict[str, Any]:
    """Open the TEST banner's control and jump to ``mission_id``; returns the step shown."""
    page = player.page
    before = player.step()["seq"]
    page.get_by_test_id("test-jump").click()
    button = page.locator(f"[data-testid=test-jump-mission][data-mission='{mission_id}']")
    button.wait_for()
    button.click()
    return player.wait_for_step(before)


#: Every map label's box, the map's and the compass's, in viewport pixels; and what each
#: building says in full (its title and aria-label).
MAP_BOXES = """() => {
    const box = (el) => { const r = el.getBoundingClientRect();
        return {left: r.left, top: r.top, right: r.right, bottom: r.bottom}; };
    const map = document.querySelector(".map");
    const compass = map.querySelector("[data-testid=map-compass]");
    const labels = [...map.querySelectorAll("[data-testid=map-label]")].map((el) => {
        const building = el.closest(".map-building");
        return {text: el.textContent, box: box(el), shown: el.checkVisibility(),
                cut: el.scrollWidth > el.clientWidth + 1,
                title: building.getAttribute("title"), aria: building.getAttribute("aria-label")};
    });
    return {map: box(map), compass: compass ? box(compass) : null, labels,
            buildings: map.querySelectorAll(".map-building").length};
}"""

#: Resolves after two frames: a resize is laid out, and whatever reacts to it has run.
TWO_FRAMES = "() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))"


def intersect(a: dict[str, float], b: dict[str, float]) -> bool:
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]


def within(inner: dict[str, float], outer: dict[str, float]) -> bool:
    return (inner["left"] >= outer["left"] and inner["right"] <= outer["right"]
            and inner["top"] >= outer["top"] and inner["bottom"] <= outer["bottom"])


def label_problems(page: Page) -> list[str]:
    """What is wrong with the map labels on screen now (empty: nothing)."""
    page.wait_for_selector(".map")
    page.evaluate(TWO_FRAMES)
    seen = page.evaluate(MAP_BOXES)
    out: list[str] = []
    if seen["compass"] is None:
        out.append("no compass on the map")
    if len(seen["labels"]) != seen["buildings"] or not seen["labels"]:
        out.append(f"{len(seen['labels'])} labels for {seen['buildings']} buildings")
    shown = [lab for lab in seen["labels"] if lab["shown"]]
    for lab in seen["labels"]:
        name = lab["text"].removeprefix("✓ ")
        if not lab["shown"]:
            out.append(f"{name!r} has no label on the map")
        if lab["title"] != name or not (lab["aria"] or "").startswith(name):
            out.append(f"{name!r}: the building's title/aria-label do not give the full name")
    for i, a in enumerate(shown):
        if not within(a["box"], seen["map"]):
            out.append(f"{a['text']!r} extends past the map")
        if seen["compass"] and intersect(a["box"], seen["compass"]):
            out.append(f"{a['text']!r} covers the compass")
        for b in shown[i + 1:]:
            if intersect(a["box"], b["box"]):
                out.append(f"{a['text']!r} overlaps {b['text']!r}")
    return out
