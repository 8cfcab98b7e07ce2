"""Capacity model: app cores and PostgreSQL size for N participants at once, p99 ≤ 50 ms.

``python -m bench.capacity`` reads the measured inputs from ``var/bench/load-postgres.json``
(written by ``python -m bench.load --db postgres``), prints the inputs table and the plan for
5,000 and 20,000 participants as Markdown (BENCHMARKS.md, "Capacity model"); ``--app-ms``,
``--pg-ms`` and ``--rate`` override a measured input (e.g. after a CPU cut), ``--json`` prints
the plan as JSON.

The arithmetic, in one place:
- offered load: λ = participants × requests per participant per second;
- app tier: a ``trustscout serve`` process is one core (one event loop, one GIL), and nginx's
  round-robin gives each process its own queue, so each is an M/M/1 queue with service time
  S = app CPU per request; its response-time p99 is ln(100)·S/(1−ρ).  The highest ρ that
  keeps the whole request's p99 within the target, capped by the utilisation ceiling, sets
  the cores: ⌈λ·S/ρ⌉;
- database tier: PostgreSQL's cores are one shared queue, M/M/c with S = PostgreSQL CPU per
  request (Erlang C; the response time is the hypoexponential sum of wait and service);
- fixed latency on top: statements × network round trip, one WAL flush per commit;
- limits that do not shrink with more cores: the per-study arrival lock, connections, the
  WAL flush rate, one database (``bench/pg_footprint.py`` measures statements, writing
  commits, the arrival lock's hold and bytes per participant; ``var/bench/pg-footprint.json``).
Exponential service times are pessimistic here: measured request times at one bot have a
p99 about 3× their median, an exponential's is 6.6×.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
LOAD = ROOT / "var" / "bench" / "load-postgres.json"
FOOTPRINT = ROOT / "var" / "bench" / "pg-footprint.json"
TARGET_MS = 50.0
#: Per-process pool of ``store.database.make_engine`` on PostgreSQL: pool_size + max_overflow.
POOL, OVERFLOW = 10, 20


@dataclass(frozen=True)
class Inputs:
    app_ms: float  # app (server) CPU ms per request
    pg_ms: float  # PostgreSQL CPU ms per request
    rate: float  # requests per participant per second while in the study (the plan's figure)
    measured_rate: float  # the same, measured in the wave (its latencies lengthen sessions)
    requests_per_session: float
    statements: float = 9.7  # SQL round trips per request (bench/pg_footprint.py)
    write_commits: float = 1.0  # commits that write WAL, per request (bench/pg_footprint.py)
    arrival_lock_ms: float = 52.0  # an arrival holds its study's advisory lock (pg_footprint)
    bytes_per_participant: float = 197_000  # database size (pg_footprint)
    rtt_ms: float = 0.3  # app ↔ database network round trip (assumption: one zone)
    flush_ms: float = 1.0  # WAL flush at commit (assumption: network SSD)
    ceiling: float = 0.6  # utilisation ceiling per core
    source: str = ""


def from_load(paths: list[Path] | None = None, footprint: Path = FOOTPRINT) -> Inputs:
    """Medians over the measured runs in ``bench/load.py``'s JSON files (waves and saturation
    levels), and ``bench/pg_footprint.py``'s figures when its JSON is there."""
    files = [json.loads(p.read_text()) for p in (paths or [LOAD])]
    waves = [d["wave"] for d in files if d.get("wave")]
    levels = [lv for d in files for lv in d.get("saturation", {}).get("levels", [])]
    if not waves or not levels:
        raise SystemExit("needs a wave and saturation levels (python -m bench.load --db postgres)")
    wave = waves[0]
    per = wave["requests"] / wave["participants"]
    think = sum(wave["think_seconds"]) / 2
    extra: dict[str, Any] = {}
    if footprint.exists():
        fp = json.loads(footprint.read_text())
        extra = {"statements": fp["statements_per_request"], "write_commits": fp["write_commits_per_request"],
                 "bytes_per_participant": fp["bytes_per_participant"]}
        if fp.get("arrival_lock_ms_p50"):
            extra["arrival_lock_ms"] = fp["arrival_lock_ms_p50"]
    busy = ", ".join(f"{w['cpu']['machine_busy']:.0%}" for w in waves)
    return Inputs(
        app_ms=statistics.median([w["cpu"]["server_ms"] for w in waves] + [lv["cpu"]["server_ms"] for lv in levels]),
        # PostgreSQL's share: the saturation levels only; in a wave the pool's overflow
        # connections come and go and their CPU is lost with them (a lower bound there).
        pg_ms=statistics.median(lv["cpu"]["postgres_ms"] for lv in levels),
        # at p99 ≤ 50 ms a session lasts its think times: one request, then one per think
        rate=per / ((per - 1) * think),
        measured_rate=statistics.median(w.get("participant_rps", 0.0) for w in waves),
        requests_per_session=per,
        source=f"{len(files)} run(s) of bench.load, {files[0].get('machine', '')}; machine busy in the wave {busy}",
        **extra,
    )


# -- queueing -------------------------------------------------------------------------------
def erlang_c(c: int, a: float) -> float:
    """P(wait) in M/M/c with offered load a = λ/μ (a < c)."""
    term, total = 1.0, 1.0
    for k in range(1, c):
        term *= a / k
        total += term
    top = term * a / c * c / (c - a)
    return top / (total + top)


def mmc_p99(service_ms: float, c: int, rho: float) -> float:
    """Response-time p99 (ms) of M/M/c at utilisation rho: service Exp(μ), wait Exp(cμ−λ) w.p. C."""
    mu = 1.0 / service_ms
    lam = rho * c * mu
    theta = c * mu - lam
    pw = erlang_c(c, lam / mu)

    def tail(t: float) -> float:
        both = (theta * math.exp(-mu * t) - mu * math.exp(-theta * t)) / (theta - mu) if abs(theta - mu) > 1e-12 \
            else (1 + mu * t) * math.exp(-mu * t)
        return (1 - pw) * math.exp(-mu * t) + pw * both

    lo, hi = 0.0, service_ms
    while tail(hi) > 0.01:
        hi *= 2
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if tail(mid) > 0.01 else (lo, mid)
    return hi


def cores_for(busy: float, service_ms: float, budget_ms: float, ceiling: float, shared: bool,
              least: int = 1) -> tuple[int | None, float]:
    """The fewest cores (≥ least) at utilisation ≤ ceiling whose p99 fits in budget_ms, and that p99.

    shared: one queue in front of all cores (M/M/c: PostgreSQL; nginx ``least_conn`` comes
    close); otherwise a queue per core (M/M/1: one ``trustscout serve`` process per core
    behind round-robin).
    """
    if budget_ms <= 0 or mmc_p99(service_ms, 1, 1e-9) > budget_ms:
        return None, math.inf  # even an idle core's exponential p99, 4.6·S, does not fit
    c = max(least, math.ceil(busy / ceiling))
    while True:
        p99 = mmc_p99(service_ms, c if shared else 1, busy / c)
        if p99 <= budget_ms:
            return c, p99
        c += 1


def plan(inp: Inputs, participants: int) -> dict[str, Any]:
    lam = participants * inp.rate  # requests/s
    fixed = inp.statements * inp.rtt_ms + inp.flush_ms  # round trips and the commit's flush
    pg_busy = lam * inp.pg_ms / 1000
    pg_cores, pg_p99 = cores_for(pg_busy, inp.pg_ms, math.inf, inp.ceiling, shared=True, least=2)
    budget = TARGET_MS - fixed - pg_p99  # what the app's own queue may take
    app_busy = lam * inp.app_ms / 1000
    rr, rr_p99 = cores_for(app_busy, inp.app_ms, budget, inp.ceiling, shared=False)
    lc, lc_p99 = cores_for(app_busy, inp.app_ms, budget, inp.ceiling, shared=True)
    session_s = inp.requests_per_session / inp.rate
    arrivals = participants / session_s  # per second, steady state (everyone replaced as they finish)
    # Little's law: connections in use at once; a request holds its connection for its whole
    # transaction, and the app's own work runs inside it (submit is one db.write())
    in_db = lam * (inp.app_ms + inp.pg_ms + fixed) / 1000
    return {
        "participants": participants, "requests_per_s": lam, "budget_ms": budget, "fixed_ms": fixed,
        "app": {"busy_cores": app_busy, "round_robin": {"cores": rr, "p99_ms": rr_p99},
                "least_conn": {"cores": lc, "p99_ms": lc_p99}},
        "postgres": {"busy_cores": pg_busy, "cores": pg_cores, "rho": pg_busy / (pg_cores or 1),
                     "p99_ms": pg_p99, "in_db_at_once": in_db,
                     "max_connections_direct": (rr or lc or math.ceil(app_busy / inp.ceiling))
                     * (POOL + OVERFLOW) + 10,
                     "wal_flushes_per_s": lam * inp.write_commits,
                     "data_gb": participants * inp.bytes_per_participant / 1e9},
        "arrivals_per_s": arrivals,
        "arrival_lock_busy": arrivals * inp.arrival_lock_ms / 1000,
    }


def rho_table(inp: Inputs) -> list[tuple[float, float]]:
    return [(r, mmc_p99(inp.app_ms, 1, r)) for r in (0.2, 0.3, 0.4, 0.5, 0.6)]


def _cores(c: int | None, p99: float) -> str:
    return "none" if c is None else f"{c} ({p99:.0f} ms)"


def markdown(inp: Inputs, plans: list[dict[str, Any]]) -> str:
    f = inp
    lines = [
        "| input | value | from |", "| --- | --- | --- |",
        f"| app CPU per request | {f.app_ms:.2f} ms | median of the wave and the saturation levels |",
        f"| PostgreSQL CPU per request | {f.pg_ms:.2f} ms | median of the saturation levels |",
        f"| requests per participant per second | {f.rate:.3f} (measured {f.measured_rate:.3f}) "
        f"| {f.requests_per_session:.0f} requests, a 2–6 s think before each but the first |",
        f"| SQL round trips per request | {f.statements:.1f} | pg_footprint (pre-ping, BEGIN, COMMIT included) |",
        f"| WAL-writing commits per request | {f.write_commits:.2f} | pg_footprint |",
        f"| arrival's hold of the study lock | {f.arrival_lock_ms:.0f} ms | pg_footprint, median |",
        f"| database size per participant | {f.bytes_per_participant / 1000:.0f} kB | pg_footprint |",
        f"| app ↔ database round trip | {f.rtt_ms:g} ms | assumption (one zone) |",
        f"| WAL flush at commit | {f.flush_ms:g} ms | assumption (network SSD) |",
        f"| utilisation ceiling per core | {f.ceiling:.0%} | chosen |",
        "", f"Source: {f.source}", "",
        "An app process's p99 (M/M/1, S = app CPU per request) by utilisation: "
        + ", ".join(f"ρ {r:.0%} → {p:.0f} ms" for r, p in rho_table(inp)) + ".", "",
        "| participants | req/s | app cores busy | app cores, round-robin (p99) | app cores, least_conn (p99) "
        "| PostgreSQL cores (ρ, p99) | budget left for the app | connections in use "
        "| max_connections, pool 10+20 direct | WAL flushes/s | data | arrivals/s · study lock busy |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for p in plans:
        a, g = p["app"], p["postgres"]
        lines.append(
            f"| {p['participants']:,} | {p['requests_per_s']:,.0f} | {a['busy_cores']:.1f} "
            f"| {_cores(a['round_robin']['cores'], a['round_robin']['p99_ms'])} "
            f"| {_cores(a['least_conn']['cores'], a['least_conn']['p99_ms'])} "
            f"| {g['cores']} ({g['rho']:.0%}, {g['p99_ms']:.1f} ms) | {p['budget_ms']:.0f} ms "
            f"| {g['in_db_at_once']:.0f} | {g['max_connections_direct']:,} | {g['wal_flushes_per_s']:,.0f} "
            f"| {g['data_gb']:.1f} GB | {p['arrivals_per_s']:.0f} · {p['arrival_lock_busy']:.0%} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m bench.capacity")
    p.add_argument("--load", type=Path, nargs="+", default=[LOAD], help="bench/load.py's PostgreSQL JSON (several: medians over all).")
    p.add_argument("--participants", type=lambda s: [int(x) for x in s.split(",")], default=[5000, 20000])
    names = ("app-ms", "pg-ms", "rate", "statements", "rtt-ms", "flush-ms", "ceiling", "arrival-lock-ms")
    for name in names:
        p.add_argument(f"--{name}", type=float, help="Override this input.")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    inp = from_load(args.load)
    keys = [n.replace("-", "_") for n in names]
    over = {k: getattr(args, k) for k in keys if getattr(args, k) is not None}
    inp = replace(inp, **over)
    plans = [plan(inp, n) for n in args.participants]
    if args.json:
        json.dump({"inputs": asdict(inp), "plans": plans}, sys.stdout, indent=2)
        print()
    else:
        print(markdown(inp, plans))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
