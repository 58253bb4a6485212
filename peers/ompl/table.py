#!/usr/bin/env python3
"""The comparison table of docs/results/ompl.md from merged sweep records.

usage: python3 peers/ompl/table.py [OUT/merged/records.jsonl]   (default out/ompl/merged/...)

Per scenario: covplan's best single-resolution joint-space planner (its executed Σ-length and
time); and at each budget covplan's anytime planner (median executed Σ-length), the best OMPL
planner by median executed Σ-length, and the first-path times (median) of covplan's anytime
planner and of the fastest OMPL planner. "÷ covplan" above 1 means covplan's anytime motion is
shorter. Lengths are also given over the obstacle-free bound.
"""

import json
import statistics
import sys
from collections import defaultdict


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else "out/ompl/merged/records.jsonl"
    with open(path, encoding="utf-8") as lines:
        records = [json.loads(line) for line in lines if line.strip()]
    runs = defaultdict(lambda: defaultdict(list))
    bound = {}
    for record in records:
        if record["solved"]:
            runs[record["problem"]][record["planner"]].append(record)
            bound[record["problem"]] = record["least_sigma_length"]
    budgets = sorted(
        {planner.rsplit("@", 1)[1] for by in runs.values() for planner in by if "@" in planner},
        key=lambda b: float(b.rstrip("s")),
    )
    median = lambda rs, key: statistics.median(r[key] for r in rs)  # noqa: E731
    header = ["scenario", "bound", "covplan, one lattice (best)", "time (ms)"]
    for budget in budgets:
        header += [
            f"covplan anytime at {budget}",
            f"OMPL best at {budget}",
            "÷ covplan",
            "first path (ms): covplan / OMPL",
        ]
    print("| " + " | ".join(header) + " |")
    print("|---" * len(header) + "|")
    for problem in sorted(runs):
        by = runs[problem]
        ours = {p: rs for p, rs in by.items() if not p.startswith(("ompl:", "anytime:"))}
        if not ours:
            print(f"{problem}: no covplan run solved it", file=sys.stderr)
            continue
        # The shortest motion, and of equally short ones the quickest.
        name, best = min(
            ours.items(),
            key=lambda kv: (
                round(median(kv[1], "executed_sigma_length"), 9),
                median(kv[1], "time_total"),
            ),
        )
        length = median(best, "executed_sigma_length")
        took = median(best, "time_total")
        cells = [
            problem.removesuffix("@joint"),
            f"{bound[problem]:.4f}",
            f"{length:.4f} ({length / bound[problem]:.3f}×, {name})",
            f"{1e3 * took:.1f}",
        ]
        for budget in budgets:
            theirs = {
                p: rs for p, rs in by.items() if p.startswith("ompl:") and p.endswith("@" + budget)
            }
            anytime = [
                r
                for p, rs in by.items()
                if p.startswith("anytime:") and p.endswith("@" + budget)
                for r in rs
            ]
            if anytime:
                mine = median(anytime, "executed_sigma_length")
                mine_first = f"{1e3 * median(anytime, 'time_first_solution'):.2f}"
                cells.append(f"{mine:.4f} ({mine / bound[problem]:.3f}×)")
            else:
                mine, mine_first = None, "—"
                cells.append("—")
            if not theirs:
                cells += ["—", "—", f"{mine_first} / —"]
                continue
            planner, rs = min(theirs.items(), key=lambda kv: median(kv[1], "executed_sigma_length"))
            other = median(rs, "executed_sigma_length")
            first = min(median(rs2, "time_first_solution") for rs2 in theirs.values())
            short = planner.removeprefix("ompl:").rsplit("@", 1)[0]
            cells += [
                f"{other:.4f} ({short})",
                f"{other / mine:.3f}" if mine else "—",
                f"{mine_first} / {1e3 * first:.2f}",
            ]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
