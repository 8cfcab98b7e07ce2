"""Load over loopback against a real server (``make bench-load`` → ``python -m bench.load``).

For each database (SQLite file, PostgreSQL on 127.0.0.1:5432), on a fresh database with the
demo study (its target N lifted so nobody is turned away):

(a) a realistic wave — N participants (default 1,000) arriving evenly over a minute, each
    thinking 2–6 s before every step — latency p50/p95/p99 per endpoint and the error count;
(b) saturation — bots with no think time at rising concurrency; requests/s and latency at
    each level, and the highest sustained rate.

The bots run in this process (asyncio, with the lean HTTP client of ``trustscout.sim.wire``,
one keep-alive connection per bot as each browser has; ``--client httpx`` for the simulate
CLI's shared httpx pool), the server in another (``trustscout serve``), both on the same machine: the figures include the load generator's share of the
two cores, and each run reports CPU milliseconds per request for the server, the bots and
PostgreSQL, read from /proc (PostgreSQL's figure counts only backends alive at both readings,
so in a wave, where connections come and go, it is a lower bound).  Results go to stdout as
Markdown and to ``var/bench/load-<database>.json``; ``--workers N`` sets the server's workers.

(c) faults at full size — the SIGKILL-and-restart test with 100 bots
    (``tests/integration/test_faults_restart.py``; CI runs it with 20).

``--quick`` shrinks everything for a smoke run; ``--db sqlite|postgres`` picks one database.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml
from tests.support.databases import postgres_database

from bench.cpu import group_cpu, machine_busy, own_cpu, postgres_cpu
from bench.timing import machine
from trustscout.sim.answers import AnswerKey
from trustscout.sim.bot import SessionRecord
from trustscout.sim.driver import RunSpec, run_bots, think_between
from trustscout.sim.server import LocalServer, local_preview
from trustscout.study.config import load_file

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "experiment_configs" / "demo.yaml"
DECISION = "POST /steps encounter"


def pct(xs: list[float], q: float) -> float:
    """Nearest-rank percentile (q in [0, 100])."""
    s = sorted(xs)
    return s[max(0, min(len(s) - 1, int(round(q / 100 * len(s) + 0.5)) - 1))]


def _cli(*args: str, env: dict[str, str]) -> None:
    subprocess.run([sys.executable, "-m", "trustscout.cli", *args], env=env, check=True,
                   stdout=subprocess.DEVNULL)


def load_config(tmp: Path, slug: str) -> Path:
    """The demo study under another slug, with a target N no wave reaches."""
    data = yaml.safe_load(DEMO.read_text())
    data["slug"] = slug
    data.setdefault("assignment", {})["target_n"] = 1_000_000
    path = tmp / f"{slug}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return path


@contextmanager
def database(kind: str, tmp: Path) -> Iterator[str]:
    if kind == "sqlite":
        yield f"sqlite:///{tmp / 'load.db'}"
        return
    with postgres_database() as url:
        yield url


def latency_table(records: list[SessionRecord], wall: float) -> dict[str, Any]:
    by: dict[str, list[float]] = defaultdict(list)
    errors: dict[str, int] = defaultdict(int)
    for r in records:
        for q in r.requests:
            by[q.endpoint].append(q.seconds * 1000)
            if q.status == 0 or q.status >= 500:
                errors[q.endpoint] += 1
    rows = {
        ep: {"n": len(xs), "p50": pct(xs, 50), "p95": pct(xs, 95), "p99": pct(xs, 99),
             "errors": errors.get(ep, 0)}
        for ep, xs in sorted(by.items())
    }
    total = sum(len(xs) for xs in by.values())
    return {
        "requests": total,
        "seconds": wall,
        "rps": total / wall if wall else 0.0,
        "endpoints": rows,
        "completed": sum(r.completed for r in records),
        "failed": [r.error or r.final for r in records if not r.completed][:10],
        "errors": sum(errors.values()),
    }


class CpuMeter:
    """CPU milliseconds per request, split by who spent them, over one measured run."""

    def __init__(self, server_pgid: int, postgres: str | None) -> None:
        self.pgid, self.postgres = server_pgid, postgres  # postgres: the database's name

    def read(self) -> tuple[float, float, float, float, float]:
        busy, total = machine_busy()
        pg = postgres_cpu(self.postgres) if self.postgres else 0.0
        return (group_cpu(self.pgid), own_cpu(), pg, busy, total)

    def per_request(self, before: tuple[float, ...], after: tuple[float, ...], requests: int) -> dict[str, float]:
        d = [a - b for a, b in zip(after, before, strict=True)]
        per = 1000 / max(requests, 1)
        return {"server_ms": d[0] * per, "bots_ms": d[1] * per, "postgres_ms": d[2] * per,
                "machine_busy": d[3] / d[4] if d[4] else 0.0}


def wave(url: str, slug: str, key: AnswerKey, n: int, over: float, think: tuple[float, float],
         meter: CpuMeter, lean: bool) -> dict[str, Any]:
    rng = random.Random(0)
    arrivals = sorted(rng.uniform(0, over) for _ in range(n))
    spec = RunSpec(url=url, study=slug, participants=n, concurrency=n, seed=1, retry_for=0.0,
                   preview=local_preview(slug))
    before, t0 = meter.read(), time.perf_counter()
    records = asyncio.run(run_bots(spec, key=key, arrivals=arrivals, lean=lean,
                                   think=lambda r: think_between(think[0], think[1], r)))
    out = latency_table(records, time.perf_counter() - t0)
    out.update(participants=n, arrival_seconds=over, think_seconds=list(think),
               cpu=meter.per_request(before, meter.read(), out["requests"]),
               participant_rps=participant_rate(records))
    return out


def participant_rate(records: list[SessionRecord]) -> float:
    """Median over completed sessions of requests per second, first request sent to last answered."""
    rates = []
    for r in records:
        if r.completed and len(r.requests) > 1:
            span = r.requests[-1].started + r.requests[-1].seconds - r.requests[0].started
            rates.append(len(r.requests) / span)
    return pct(rates, 50) if rates else 0.0


def saturation(url: str, slug: str, key: AnswerKey, levels: list[int], per_level: int,
               meter: CpuMeter, lean: bool) -> dict[str, Any]:
    steps = []
    for c in levels:
        spec = RunSpec(url=url, study=slug, participants=max(per_level, c), concurrency=c, seed=c, retry_for=0.0,
                       preview=local_preview(slug))
        before, t0 = meter.read(), time.perf_counter()
        records = asyncio.run(run_bots(spec, key=key, lean=lean))
        table = latency_table(records, time.perf_counter() - t0)
        allq = [q.seconds * 1000 for r in records for q in r.requests]
        steps.append({"concurrency": c, "rps": table["rps"], "p50": pct(allq, 50), "p99": pct(allq, 99),
                      "decision_p99": table["endpoints"].get(DECISION, {}).get("p99"),
                      "errors": table["errors"], "completed": table["completed"],
                      "participants": spec.participants,
                      "cpu": meter.per_request(before, meter.read(), table["requests"])})
        cpu = steps[-1]["cpu"]
        print(f"  concurrency {c:>3}: {table['rps']:.0f} req/s, p50 {steps[-1]['p50']:.1f} ms, "
              f"p99 {steps[-1]['p99']:.1f} ms, errors {table['errors']}; CPU ms/request: server "
              f"{cpu['server_ms']:.2f}, bots {cpu['bots_ms']:.2f}, postgres {cpu['postgres_ms']:.2f}; "
              f"machine busy {cpu['machine_busy']:.0%}", file=sys.stderr)
    clean = [s for s in steps if s["errors"] == 0] or steps
    best = max(clean, key=lambda s: s["rps"])
    return {"levels": steps, "best": best}


def run_one(kind: str, args: argparse.Namespace) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as d, database(kind, Path(d)) as url:
        tmp = Path(d)
        slug = "loadtest"
        env = {**os.environ, "DATABASE_URL": url}
        cfg_path = load_config(tmp, slug)
        _cli("db", "upgrade", env=env)
        _cli("study", "load", str(cfg_path), "--activate", env=env)
        key = AnswerKey.from_config(load_file(cfg_path))
        result: dict[str, Any] = {"database": kind}
        # a busy shared machine can take most of a minute to start two workers
        with LocalServer(url, workers=args.workers, log=tmp / "server.log", startup_timeout=120) as srv:
            assert srv.proc is not None
            meter = CpuMeter(os.getpgid(srv.proc.pid), postgres=url.rsplit("/", 1)[1] if kind == "postgres" else None)
            lean = args.client == "lean"
            if not args.no_wave:
                print(f"[{kind}] wave: {args.participants} participants over {args.over:g} s", file=sys.stderr)
                result["wave"] = wave(srv.url, slug, key, args.participants, args.over,
                                      (args.think_min, args.think_max), meter, lean)
            if not args.no_saturation:
                print(f"[{kind}] saturation", file=sys.stderr)
                result["saturation"] = saturation(srv.url, slug, key, args.levels, args.per_level, meter, lean)
        return result


def markdown(results: list[dict[str, Any]], workers: int) -> str:
    lines = [f"machine: {machine()}; server: `trustscout serve --workers {workers}`; bots in a second process on the same machine", ""]
    for res in results:
        w = res.get("wave")
        if w:
            lines += [f"**{res['database']}: wave** — {w['participants']} participants arriving over "
                      f"{w['arrival_seconds']:g} s, thinking {w['think_seconds'][0]:g}–{w['think_seconds'][1]:g} s; "
                      f"{w['requests']} requests in {w['seconds']:.0f} s, completed {w['completed']}, "
                      f"errors {w['errors']}", "",
                      "| endpoint | n | p50 ms | p95 ms | p99 ms | errors |", "| --- | --- | --- | --- | --- | --- |"]
            for ep, r in w["endpoints"].items():
                lines.append(f"| `{ep}` | {r['n']} | {r['p50']:.1f} | {r['p95']:.1f} | {r['p99']:.1f} | {r['errors']} |")
            c = w["cpu"]
            lines += ["", f"CPU per request: server {c['server_ms']:.2f} ms, bots {c['bots_ms']:.2f} ms, "
                      f"postgres {c['postgres_ms']:.2f} ms; machine busy {c['machine_busy']:.0%}; "
                      f"{w['rps']:.0f} req/s on average; a participant sent "
                      f"{w.get('participant_rps', 0):.3f} req/s (median)", ""]
        s = res.get("saturation")
        if s:
            lines += [f"**{res['database']}: saturation** (no think time)", "",
                      "| concurrency | req/s | p50 ms | p99 ms | decision p99 ms | errors "
                      "| CPU ms/req server · bots · postgres | machine busy |",
                      "| --- | --- | --- | --- | --- | --- | --- | --- |"]
            for lv in s["levels"]:
                dp = "—" if lv["decision_p99"] is None else f"{lv['decision_p99']:.1f}"
                c = lv["cpu"]
                lines.append(f"| {lv['concurrency']} | {lv['rps']:.0f} | {lv['p50']:.1f} | {lv['p99']:.1f} | {dp} "
                             f"| {lv['errors']} | {c['server_ms']:.2f} · {c['bots_ms']:.2f} · {c['postgres_ms']:.2f} "
                             f"| {c['machine_busy']:.0%} |")
            b = s["best"]
            lines += ["", f"highest sustained: **{b['rps']:.0f} req/s** at concurrency {b['concurrency']} "
                      f"(p50 {b['p50']:.1f} ms, p99 {b['p99']:.1f} ms)", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m bench.load")
    p.add_argument("--db", choices=["sqlite", "postgres", "both"], default="both")
    p.add_argument("--participants", type=int, default=1000)
    p.add_argument("--over", type=float, default=60.0)
    p.add_argument("--think-min", type=float, default=2.0)
    p.add_argument("--think-max", type=float, default=6.0)
    p.add_argument("--levels", type=lambda s: [int(x) for x in s.split(",")], default=[1, 2, 4, 8, 16, 32, 64])
    p.add_argument("--per-level", type=int, default=40, help="Participants per saturation level.")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--client", choices=["lean", "httpx"], default="lean",
                   help="The bots' HTTP client: the lean one (default) or httpx, which costs the bots 3-8 ms CPU a request.")
    p.add_argument("--no-wave", action="store_true")
    p.add_argument("--no-saturation", action="store_true")
    p.add_argument("--no-faults", action="store_true", help="Skip the 100-bot SIGKILL run.")
    p.add_argument("--quick", action="store_true", help="A small smoke run.")
    args = p.parse_args(argv)
    if args.quick:
        args.participants, args.over, args.think_min, args.think_max = 20, 5.0, 0.05, 0.2
        args.levels, args.per_level = [1, 4], 4
    kinds = ["sqlite", "postgres"] if args.db == "both" else [args.db]
    out = ROOT / "var" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    results = []
    for kind in kinds:  # each database's figures are saved as soon as they are in
        results.append(run_one(kind, args))
        (out / f"load-{kind}.json").write_text(json.dumps({"machine": machine(), **results[-1]}, indent=2))
        print(markdown(results[-1:], args.workers), flush=True)
    bad = [r for r in results if r.get("wave", {}).get("errors") or r.get("wave", {}).get("failed")]
    if not (args.no_faults or args.quick):
        print("faults: SIGKILL mid-run with 100 bots, then restart", file=sys.stderr)
        env = {**os.environ, "TRUSTSCOUT_FAULT_BOTS": "100"}
        test = str(ROOT / "tests" / "integration" / "test_faults_restart.py")
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", test],
                              env=env, cwd=ROOT)
        print(f"\nfaults (100 bots, SIGKILL + restart): {'passed' if done.returncode == 0 else 'FAILED'}")
        bad += [{"faults": done.returncode}] if done.returncode else []
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
