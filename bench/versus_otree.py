"""TrustScout and oTree side by side on this machine (``make bench-versus`` → ``python -m bench.versus_otree``).

oTree 6.0.15, the established Python platform for online experiments, is installed pinned
into ``var/otree-venv`` (once) and serves a generated equivalent of a TrustScout mission
(``bench.otree_app``: one player, ten rounds of a choice page and a results page, SQLite,
``otree prodserver``).  TrustScout serves its demo study (``trustscout serve``, SQLite, a
fresh database).  Both servers run at once on loopback; bots in this process drive one at a
time, each side with a lean HTTP/1.1 driver of about the same cost (``sim.wire`` for
TrustScout, ``bench.otree_driver`` for oTree), and each run reports the drivers' CPU per
request beside the servers', read from /proc, so one can see that the driver is not what
is measured.

Levels: saturation with no think time at 16, 50 and 200 bots, each bot starting a new
participant as soon as its last one finished; after a warm-up the run is measured over a
fixed window.  Runs are interleaved (for each round, for each level: TrustScout, then
oTree) and each level's figure is the median over the rounds.  Then a wave: participants
arriving evenly, thinking before each screen they submit.

Counted alike on both sides: a *request* is every HTTP request a bot sends (oTree's
redirects too, each followed by a request of its own); a *choice* is a decision submitted
(TrustScout: ``POST /steps`` of an encounter; oTree: the POST of the choice page).  The
decision round trip is what a participant waits for between choosing and seeing the result:
TrustScout's one POST, whose answer holds the outcome; oTree's POST and the redirected GET.

Writes a Markdown report to stdout and, on a full run, the section "Side by side with oTree"
of BENCHMARKS.md (replacing that section only); ``--json`` prints the figures as JSON
instead; ``--quick`` is one short round per level and a small wave (a smoke run).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol
from urllib.parse import urlsplit

from bench.load import DECISION, ROOT, CpuMeter, _cli, latency_table, load_config, pct
from bench.load import wave as trustscout_wave
from bench.otree_app import OTREE_VERSION, ROUNDS, OTreeServer, ensure_otree, write_project
from bench.otree_driver import CHOICE_LABEL, OTreeBot
from bench.timing import machine
from bench.versus_report import markdown, write_section
from trustscout.sim.answers import AnswerKey
from trustscout.sim.bot import Bot, SessionRecord
from trustscout.sim.driver import KEEP_ALIVE_S, think_between
from trustscout.sim.humans import make_model
from trustscout.sim.server import LocalServer, local_preview
from trustscout.sim.wire import LeanClient
from trustscout.study.config import load_file

SLUG = "versus"
#: A first guess of oTree's participants per second, for the size of each run's oTree session
#: (a session holds a fixed number); later runs size it from the rate they measured.
OTREE_GUESS_PER_S = 4.0
#: The longest warm-up, as a multiple of ``--warmup``, waiting for every bot's first choice.
WARMUP_CAP = 3.0


class Player(Protocol):
    record: SessionRecord

    async def run(self) -> SessionRecord: ...


class _TrustScoutPlayer:
    """A ``sim.bot.Bot`` on its own lean keep-alive connection, as each browser has."""

    def __init__(self, url: str, key: AnswerKey, label: str, seed: str, think: Any = None) -> None:
        self.client = LeanClient(url, timeout=30.0, connect_timeout=5.0, keepalive=KEEP_ALIVE_S)
        extra = {"think": think} if think else {}
        self.bot = Bot(self.client, SLUG, label, make_model("follow", 0.5), random.Random(seed), key=key,
                       retry_for=0.0, preview=local_preview(SLUG), **extra)  # type: ignore[arg-type]
        self.record = self.bot.record

    async def run(self) -> SessionRecord:
        try:
            return await self.bot.run()
        finally:
            await self.client.aclose()


class Side:
    """One system under test: its server's process group and how to make a participant."""

    def __init__(self, name: str, pgid: int, make: Callable[[str, Any], Player], choice: str) -> None:
        self.name, self.meter, self.make, self.choice = name, CpuMeter(pgid, postgres=False), make, choice
        self.before_run: Callable[[int, float], None] = lambda bots, seconds: None
        self.per_s = 0.0  # participants started per second in the last run
        self.requests_per_participant = 1.0


def _choices(records: list[SessionRecord], choice: str, t0: float, t1: float) -> int:
    return sum(1 for r in records for q in r.requests
               if q.endpoint == choice and 0 < q.status < 400 and t0 <= q.started + q.seconds < t1)


def _decisions_ms(records: list[SessionRecord], choice: str, t0: float = 0.0, t1: float = float("inf")) -> list[float]:
    """Decision round trips: the choice request and, on oTree, the redirect that follows it."""
    out = []
    for r in records:
        qs = r.requests
        for i, q in enumerate(qs):
            if q.endpoint != choice or not t0 <= q.started + q.seconds < t1:
                continue
            ms = q.seconds * 1000
            if q.status in (302, 303) and i + 1 < len(qs):
                ms += qs[i + 1].seconds * 1000
            out.append(ms)
    return out


async def _saturate(side: Side, bots: int, warmup: float, seconds: float, tag: str) -> dict[str, Any]:
    """``bots`` bots with no think time, each replaying participants back to back; one window.

    The window opens once every bot has submitted its first choice (so it does not catch
    them all still at the start of a session), no sooner than ``warmup`` seconds and no later
    than ``WARMUP_CAP`` times that.
    """
    loop = asyncio.get_running_loop()
    records: list[SessionRecord] = []
    firsts: list[SessionRecord | None] = [None] * bots
    began = loop.time()
    stop_at = began + warmup * WARMUP_CAP + seconds + 60.0

    async def worker(w: int) -> None:
        await asyncio.sleep(warmup * 0.8 * w / bots)  # staggered, so the window sees every screen
        i = 0
        while loop.time() < stop_at:
            player = side.make(f"{tag}-{w:03d}-{i:04d}", None)
            records.append(player.record)
            firsts[w] = firsts[w] or player.record
            await player.run()
            if player.record.error:
                await asyncio.sleep(0.5)  # do not spin on a failing server
            i += 1

    def all_chose() -> bool:
        return all(r is not None and any(q.endpoint == side.choice for q in r.requests) for r in firsts)

    tasks = [asyncio.create_task(worker(w)) for w in range(bots)]
    await asyncio.sleep(warmup)
    while not all_chose() and loop.time() - began < warmup * WARMUP_CAP:
        await asyncio.sleep(0.25)
    warmed, ready = loop.time() - began, all_chose()
    before, t0 = side.meter.read(), time.time()
    await asyncio.sleep(seconds)
    after, t1 = side.meter.read(), time.time()
    for t in tasks:
        t.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)
    inside = [q for r in records for q in r.requests if t0 <= q.started + q.seconds < t1]
    ms = [q.seconds * 1000 for q in inside]
    wall = t1 - t0
    choices = _choices(records, side.choice, t0, t1)
    failed = [r.error for r in records if r.error]
    return {
        "bots": bots, "warmup": warmed, "all_chose_first": ready, "elapsed": loop.time() - began,
        "seconds": wall, "requests": len(inside), "rps": len(inside) / wall,
        "choices": choices, "choices_per_s": choices / wall,
        "p50": pct(ms, 50) if ms else None, "p99": pct(ms, 99) if ms else None,
        "decision_p99": _p(_decisions_ms(records, side.choice, t0, t1), 99),
        "errors": sum(1 for q in inside if q.status == 0 or q.status >= 500) + len(failed),
        "failures": failed[:3],
        "sessions_completed": sum(1 for r in records if r.completed),
        "cpu": side.meter.per_request(before, after, len(inside)),
        "loadavg": os.getloadavg()[0],
    }


def _p(xs: list[float], q: float) -> float | None:
    return pct(xs, q) if xs else None


def _median(runs: list[dict[str, Any]], key: str) -> float | None:
    vals = [r[key] for r in runs if r.get(key) is not None]
    return statistics.median(vals) if vals else None


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    cpu = {k: statistics.median(r["cpu"][k] for r in runs) for k in ("server_ms", "bots_ms", "machine_busy")}
    return {k: _median(runs, k) for k in ("rps", "choices_per_s", "p50", "p99", "decision_p99")} | {
        "errors": sum(r["errors"] for r in runs), "cpu": cpu, "runs": runs}


def _otree_wave(side: Side, n: int, over: float, think: tuple[float, float], limit: float) -> dict[str, Any]:
    """As ``bench.load.wave`` for TrustScout: arrivals spread evenly at random, think before each page.

    A wave the server cannot keep up with is stopped after ``limit`` seconds; the
    participants still under way then count as not completed.
    """
    rng = random.Random(0)
    arrivals = sorted(rng.uniform(0, over) for _ in range(n))
    records: list[SessionRecord] = []

    async def go() -> None:
        loop = asyncio.get_running_loop()
        start = loop.time()

        async def one(i: int) -> None:
            await asyncio.sleep(max(0.0, start + arrivals[i] - loop.time()))
            player = side.make(f"wave-{i:05d}", think_between(think[0], think[1], random.Random(f"think:{i}")))
            records.append(player.record)
            await player.run()

        tasks = [asyncio.create_task(one(i)) for i in range(n)]
        _, pending = await asyncio.wait(tasks, timeout=limit)
        for t in pending:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        if pending:
            print(f"  oTree wave stopped after {limit:g} s: {len(pending)} participants under way", file=sys.stderr)

    before, t0 = side.meter.read(), time.perf_counter()
    asyncio.run(go())
    out = latency_table(records, time.perf_counter() - t0)
    out.update(participants=n, cpu=side.meter.per_request(before, side.meter.read(), out["requests"]))
    return _wave_summary(out, side.choice, _decisions_ms(records, side.choice))


def _wave_summary(w: dict[str, Any], choice: str, decisions: list[float] | None = None) -> dict[str, Any]:
    """A wave's figures; the decision round trip is the choice endpoint's unless given."""
    ep = w["endpoints"].get(choice, {})
    return {"participants": w["participants"], "seconds": w["seconds"], "requests": w["requests"],
            "rps": w["rps"], "choices_per_s": ep.get("n", 0) / w["seconds"],
            "decision_p50": _p(decisions, 50) if decisions is not None else ep.get("p50"),
            "decision_p99": _p(decisions, 99) if decisions is not None else ep.get("p99"),
            "completed": w["completed"], "errors": w["errors"], "failed": w["failed"][:3],
            "cpu": w["cpu"], "endpoints": w["endpoints"]}


def run(args: argparse.Namespace) -> dict[str, Any]:
    otree = ensure_otree(ROOT / "var" / "otree-venv")
    project = write_project(ROOT / "var" / "otree-versus")
    (project / "db.sqlite3").unlink(missing_ok=True)  # a fresh database, as TrustScout's
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        url = f"sqlite:///{tmp / 'versus.db'}"
        env = {**os.environ, "DATABASE_URL": url}
        cfg = load_config(tmp, SLUG)
        _cli("db", "upgrade", env=env)
        _cli("study", "load", str(cfg), "--activate", env=env)
        key = AnswerKey.from_config(load_file(cfg))
        with LocalServer(url, workers=args.workers, log=tmp / "trustscout.log") as ts, \
                OTreeServer(otree, project, log=tmp / "otree.log") as ot:
            assert ts.proc is not None and ot.proc is not None
            sides = _sides(ts, ot, key)
            levels = _levels(sides, args)
            wave = None if args.no_wave else _wave(sides, ts, key, args)
    return {"machine": machine(), "otree": OTREE_VERSION, "workers": args.workers,
            "loadavg_before": load0, "loadavg_after": os.getloadavg(),
            "settings": {"rounds": args.rounds, "warmup": args.warmup, "seconds": args.seconds},
            "levels": levels, "wave": wave}


def _sides(ts: LocalServer, ot: OTreeServer, key: AnswerKey) -> dict[str, Side]:
    assert ts.proc is not None and ot.proc is not None
    host = urlsplit(ot.url)
    join = {"path": ""}

    def make_ts(label: str, think: Any) -> Player:
        return _TrustScoutPlayer(ts.url, key, label, label, think)

    def make_ot(label: str, think: Any) -> Player:
        return OTreeBot(host.hostname or "127.0.0.1", host.port or 80, join["path"], label,
                        random.Random(label), **({"think": think} if think else {}))

    ots = Side("oTree", os.getpgid(ot.proc.pid), make_ot, CHOICE_LABEL)
    ots.per_s = OTREE_GUESS_PER_S
    ots.requests_per_participant = 3 + 4 * ROUNDS  # join, its 2 redirects; 2 pages a round, each a GET and a POST

    def fresh_session(bots: int, seconds: float) -> None:
        need = bots + int(max(20.0, 2 * ots.per_s * seconds))
        t = time.perf_counter()
        join["path"] = ot.create_session(need)
        print(f"  (oTree session for {need} participants made in {time.perf_counter() - t:.1f} s)", file=sys.stderr)

    ots.before_run = fresh_session
    return {"trustscout": Side("TrustScout", os.getpgid(ts.proc.pid), make_ts, DECISION), "otree": ots}


def _levels(sides: dict[str, Side], args: argparse.Namespace) -> list[dict[str, Any]]:
    runs: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for rnd in range(args.rounds):
        for bots in args.levels:
            for name, side in sides.items():
                side.before_run(bots, args.warmup * WARMUP_CAP + args.seconds)
                res = asyncio.run(_saturate(side, bots, args.warmup, args.seconds, f"r{rnd}b{bots}"))
                if res["rps"]:  # participants started per second, from the requests one takes
                    side.per_s = res["rps"] / side.requests_per_participant
                runs.setdefault((name, bots), []).append(res)
                c = res["cpu"]
                print(f"round {rnd + 1} · {bots:>3} bots · {side.name:<10}: {res['rps']:6.1f} req/s, "
                      f"{res['choices_per_s']:5.1f} choices/s, p50 {res['p50'] or 0:.1f} ms, p99 {res['p99'] or 0:.1f} ms, "
                      f"errors {res['errors']}; CPU ms/req server {c['server_ms']:.2f}, driver {c['bots_ms']:.2f}; "
                      f"machine busy {c['machine_busy']:.0%}, load {res['loadavg']:.1f}", file=sys.stderr)
    out = []
    for bots in args.levels:
        a, b = _summary(runs[("trustscout", bots)]), _summary(runs[("otree", bots)])
        out.append({"bots": bots, "trustscout_rps": a["rps"], "otree_rps": b["rps"],
                    "ratio": a["rps"] / b["rps"] if b["rps"] else None,
                    "trustscout_choices_per_s": a["choices_per_s"], "otree_choices_per_s": b["choices_per_s"],
                    "choices_ratio": a["choices_per_s"] / b["choices_per_s"] if b["choices_per_s"] else None,
                    "trustscout": a, "otree": b})
    return out


def _wave(sides: dict[str, Side], ts: LocalServer, key: AnswerKey, args: argparse.Namespace) -> dict[str, Any]:
    n, over, think = args.wave_participants, args.wave_over, (args.think_min, args.think_max)
    print(f"wave: {n} participants over {over:g} s, thinking {think[0]:g}–{think[1]:g} s", file=sys.stderr)
    w_ts = trustscout_wave(ts.url, SLUG, key, n, over, think, sides["trustscout"].meter, lean=True)
    print("  TrustScout done", file=sys.stderr)
    o = sides["otree"]
    o.before_run(n, 0.0)
    return {"participants": n, "arrival_seconds": over, "think_seconds": list(think),
            "trustscout": _wave_summary(w_ts, DECISION), "otree": _otree_wave(o, n, over, think, args.wave_limit)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m bench.versus_otree")
    p.add_argument("--levels", type=lambda s: [int(x) for x in s.split(",")], default=[16, 50, 200])
    p.add_argument("--rounds", type=int, default=2, help="Interleaved rounds per level (A/B/A/B).")
    p.add_argument("--warmup", type=float, default=10.0,
                   help="Seconds before each measured window, over which the bots' starts are spread.")
    p.add_argument("--seconds", type=float, default=30.0, help="Each measured window, in seconds.")
    p.add_argument("--wave-participants", type=int, default=100)
    p.add_argument("--wave-over", type=float, default=30.0)
    p.add_argument("--think-min", type=float, default=1.0)
    p.add_argument("--think-max", type=float, default=3.0)
    p.add_argument("--workers", type=int, default=1, help="TrustScout's server workers (oTree runs one process).")
    p.add_argument("--wave-limit", type=float, default=240.0,
                   help="Seconds after which an oTree wave that has not finished is stopped.")
    p.add_argument("--no-wave", action="store_true")
    p.add_argument("--json", action="store_true", help="Print the figures as JSON instead of Markdown.")
    p.add_argument("--quick", action="store_true", help="One short round per level and a small wave (smoke run).")
    args = p.parse_args(argv)
    if args.quick:
        args.rounds, args.warmup, args.seconds = 1, 3.0, 6.0
        args.wave_participants, args.wave_over, args.think_min, args.think_max = 8, 3.0, 0.05, 0.2
        args.wave_limit = 60.0
    result = run(args)
    out = ROOT / "var" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "versus-otree.json").write_text(json.dumps(result, indent=2))
    text = markdown(result)
    if not args.quick:
        write_section(ROOT / "BENCHMARKS.md", text)
    print(json.dumps({"levels": result["levels"], "wave": result["wave"]}, indent=2) if args.json else text)
    bad = [lv for lv in result["levels"] for s in ("trustscout", "otree") if lv[s]["errors"]]
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
