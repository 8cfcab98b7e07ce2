"""The console's summary: measures per condition × mission, trust per instrument, plots.

The same raw rows and the same ``export.measures`` as the archive's summary table, pooled
over the participants of a condition (shares over trials; injuries and minutes as means per
participant).  Plots are drawn by matplotlib (Agg backend) to SVG on the server.
"""

from __future__ import annotations

import io
import statistics
from typing import Any

from trustscout.export import rows as export_rows
from trustscout.export.dims import occasion_of
from trustscout.export.measures import Tally
from trustscout.services.errors import NotFound
from trustscout.store import export_reads as reads
from trustscout.store import repo
from trustscout.store.database import Database

PLOTS = ("reliance", "agreement", "trust")


def summary(db: Database, slug: str, include_simulated: bool = False, include_test: bool = False) -> dict[str, Any]:
    with db.read() as s:
        study = repo.study_by_slug(s, slug)
        if study is None:
            raise NotFound(f"no study {slug!r}")
        scope = reads.Scope(study.id, include_simulated, include_test)
        ctx = export_rows.Context(s, study.id, slug, scope)
        cond = reads.session_conditions(s, scope)
        tallies: dict[tuple[str, int], Tally] = {}
        people: dict[tuple[str, int], set[int]] = {}
        for e in reads.encounter_measures(s, scope):
            cfg = ctx.config(e["session_id"])
            if e["practice"] or cfg is None:
                continue
            k = e["mission_index"] + (0 if cfg.practice else 1)
            c = cond.get(e["session_id"]) or "(none)"
            for key in ((c, k), (c, 0)):
                tallies.setdefault(key, Tally()).add(e)
                people.setdefault(key, set()).add(e["session_id"])
        trust: dict[tuple[str, str, str], list[float]] = {}
        for sid, answers in export_rows.grouped(reads.survey_responses(s, scope)):
            cfg = ctx.config(sid)
            usable = [a for a in answers if a["placement"] not in ("eligibility", "quiz", "probe")]
            for sc in export_rows.occasion_scales(ctx, usable):
                occ = occasion_of(sc["placement"], sc["mission_index"], bool(cfg and cfg.practice))
                if occ is not None and sc["score"] is not None:
                    name = sc["scale"] if sc["scale"] == sc["survey_id"] else f"{sc['survey_id']}.{sc['scale']}"
                    trust.setdefault((cond.get(sid) or "(none)", name, occ), []).append(sc["score"])
    table = []
    for (c, k), t in sorted(tallies.items()):
        n = len(people[(c, k)])
        m = t.measures()
        m.update({"condition": c, "mission": "all" if k == 0 else str(k), "participants": n,
                  "injuries_pp": t.injuries / n if n else None, "minutes_pp": t.minutes / n if n else None})
        table.append(m)
    scales = [{"condition": c, "scale": name, "occasion": occ, "n": len(v), "mean": statistics.fmean(v),
               "sd": statistics.stdev(v) if len(v) > 1 else None}
              for (c, name, occ), v in sorted(trust.items())]
    return {"rows": table, "scales": scales}


def plot_svg(data: dict[str, Any], name: str) -> bytes:
    """One of ``PLOTS`` as SVG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if name not in PLOTS:
        raise NotFound(f"no plot {name!r}; plots: {', '.join(PLOTS)}")
    fig = Figure(figsize=(7, 3.6), layout="constrained")
    ax = fig.subplots()
    rows = [r for r in data["rows"] if r["mission"] != "all"]
    conds = sorted({r["condition"] for r in rows})
    missions = sorted({int(r["mission"]) for r in rows})
    if name in ("reliance", "agreement"):
        keys = ("compliance_gear", "reliance_safe") if name == "reliance" else ("agree_robot_right", "agree_robot_wrong")
        labels = ("complied with gear advice", "relied on safe advice") if name == "reliance" else (
            "followed when robot right", "followed when robot wrong (over-reliance)")
        groups = [(c, m) for c in conds for m in missions]
        width = 0.38
        for i, (key, label) in enumerate(zip(keys, labels, strict=True)):
            vals = [next((r[key] for r in rows if r["condition"] == c and int(r["mission"]) == m), None) or 0.0
                    for c, m in groups]
            ax.bar([g + (i - 0.5) * width for g in range(len(groups))], vals, width, label=label)
        ax.set_xticks(range(len(groups)), [f"{c}\nmission {m}" for c, m in groups], fontsize=7)
        ax.set_ylim(0, 1)
        ax.set_ylabel("share of buildings")
        ax.legend(fontsize=7, loc="lower right")
    else:
        scales = sorted({s["scale"] for s in data["scales"]})
        for c in conds:
            for sc in scales:
                pts = [(s["occasion"], s["mean"]) for s in data["scales"] if s["condition"] == c and s["scale"] == sc]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"{c}: {sc}")
        ax.set_ylabel("mean scale score")
        ax.set_xlabel("occasion")
        if data["scales"]:
            ax.legend(fontsize=7)
    ax.set_title({"reliance": "Compliance and reliance by condition and mission",
                  "agreement": "Agreement when the robot was right or wrong",
                  "trust": "Trust and other scales by occasion"}[name], fontsize=10)
    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()
