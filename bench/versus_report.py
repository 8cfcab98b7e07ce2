"""The Markdown of ``bench.versus_otree`` and its section of BENCHMARKS.md."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

HEADING = "## Side by side with oTree"


def _f(x: float | None, digits: int = 1) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def _x(ratio: float | None) -> str:
    return "—" if ratio is None else f"{ratio:.2f}×"


def _warm(res: dict[str, Any]) -> str:
    runs = [r for lv in res["levels"] for side in ("trustscout", "otree") for r in lv[side].get("runs", [])]
    late = sum(1 for r in runs if not r.get("all_chose_first", True))
    return f"{late} of {len(runs)} runs opened at the cap, before every bot had chosen" if late else "every run did"


def markdown(res: dict[str, Any]) -> str:
    s = res["settings"]
    lb, la = res["loadavg_before"], res["loadavg_after"]
    lines = [
        HEADING, "",
        "`make bench-versus` (`python -m bench.versus_otree`): TrustScout's demo study "
        f"(`trustscout serve --workers {res['workers']}`, SQLite) and an equivalent oTree {res['otree']} app "
        "(`bench/otree_app.py`: one player, 10 rounds of a choice page and a results page; `otree prodserver`, "
        "SQLite), both on loopback, driven in turn by bots in one process on the same machine, each side "
        "through a lean HTTP/1.1 driver (`trustscout.sim.wire`, `bench/otree_driver.py`).",
        "",
        f"machine: {res['machine']}; load average {lb[0]:.1f} / {lb[1]:.1f} / {lb[2]:.1f} before, "
        f"{la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f} after (the machine is shared: figures are noisy); "
        f"{s['rounds']} interleaved round(s) per level (TrustScout, then oTree), each a {s['seconds']:g} s window "
        f"opened once every bot had made its first choice (at least {s['warmup']:g} s, at most "
        f"{s['warmup'] * 3:g} s after the bots' staggered start; {_warm(res)}); medians over rounds.",
        "",
        "A *request* is every HTTP request a bot sends (oTree's redirects included); a *choice* is a "
        "decision submitted (TrustScout `POST /steps` encounter, oTree the choice page's POST). The decision "
        "round trip is choosing until the result is in hand (oTree: the POST and the redirected GET). "
        "CPU is milliseconds per request, from /proc: the server's process group, and the driver (this process).",
        "",
        "**Saturation** (no think time)",
        "",
        "| bots | system | req/s | choices/s | p50 ms | p99 ms | decision p99 ms | errors | CPU ms/req server · driver | machine busy |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for lv in res["levels"]:
        for key, name in (("trustscout", "TrustScout"), ("otree", "oTree")):
            x = lv[key]
            c = x["cpu"]
            lines.append(f"| {lv['bots']} | {name} | {x['rps']:.0f} | {x['choices_per_s']:.1f} | {_f(x['p50'])} "
                         f"| {_f(x['p99'])} | {_f(x['decision_p99'])} | {x['errors']} "
                         f"| {c['server_ms']:.2f} · {c['bots_ms']:.2f} | {c['machine_busy']:.0%} |")
    lines += ["", "| bots | ratio req/s | ratio choices/s |", "| --- | --- | --- |"]
    for lv in res["levels"]:
        lines.append(f"| {lv['bots']} | {_x(lv['ratio'])} | {_x(lv['choices_ratio'])} |")
    w = res.get("wave")
    if w:
        lines += ["", f"**Wave**: {w['participants']} participants arriving over {w['arrival_seconds']:g} s, "
                  f"thinking {w['think_seconds'][0]:g}–{w['think_seconds'][1]:g} s before each screen they submit", "",
                  "| system | requests | req/s | choices/s | decision p50 ms | decision p99 ms | completed | errors "
                  "| CPU ms/req server · driver |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for key, name in (("trustscout", "TrustScout"), ("otree", "oTree")):
            x = w[key]
            c = x["cpu"]
            lines.append(f"| {name} | {x['requests']} | {x['rps']:.0f} | {x['choices_per_s']:.1f} "
                         f"| {_f(x['decision_p50'])} | {_f(x['decision_p99'])} | {x['completed']}/{x['participants']} "
                         f"| {x['errors']} | {c['server_ms']:.2f} · {c['bots_ms']:.2f} |")
    return "\n".join(lines) + "\n"


def write_section(path: Path, section: str) -> None:
    """Put ``section`` (starting with HEADING) in place of the old one, or at the end."""
    text = path.read_text() if path.exists() else "# Benchmarks\n"
    pattern = re.compile(rf"^{re.escape(HEADING)}\n.*?(?=^## |\Z)", re.S | re.M)
    body = section.rstrip("\n") + "\n"
    if pattern.search(text):
        text = pattern.sub(lambda _: body + "\n", text, count=1).rstrip("\n") + "\n"
    else:
        text = text.rstrip("\n") + "\n\n" + body
    path.write_text(text)
