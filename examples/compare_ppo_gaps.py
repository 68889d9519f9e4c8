#!/usr/bin/env python3
"""The PPO-against-GAPS table of docs/python.md, from the runs' own files.

    python examples/ppo_sb3.py --seed 1 --out ppo/seed1.csv      # and seeds 2, 3
    modlearn train --preset best --timing turn-start --seeds 1..10 --threads 1 --out gaps-ts
    python examples/compare_ppo_gaps.py --ppo ppo/seed*.csv --gaps gaps-ts

For each PPO seed: its final sampled and greedy reward, episodes and time.
For GAPS: per seed, the first block of 100 training episodes whose mean
reaches PPO's final sampled reward (mean over PPO seeds), and the wall time
to it (the seed's wall time times the fraction of its episodes; GAPS's cost
per episode is constant). Prints markdown.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics as st
from typing import List


def ms(xs: List[float]) -> str:
    return f"{st.mean(xs):.2f} ± {st.stdev(xs):.2f}" if len(xs) > 1 else f"{xs[0]:.2f}"


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--ppo", nargs="+", required=True, help="curve CSVs of examples/ppo_sb3.py (JSON beside each)")
    p.add_argument("--gaps", required=True, help="a `modlearn train` output folder")
    p.add_argument("--milestones", type=lambda v: [int(x) for x in v.split(",")],
                   default=[1000, 2000, 5000, 10000, 20000, 30000, 50000, 100000], help="episode counts of the curve table")
    a = p.parse_args()
    ppo = []
    for path in a.ppo:
        rows = list(csv.DictReader(open(path)))
        summary = json.load(open(os.path.splitext(path)[0] + ".json"))
        ppo.append((rows, summary))
    target = st.mean(float(r[-1]["mean_reward"]) for r, _ in ppo)
    print(f"PPO ({len(ppo)} seeds):\n")
    print("| seed | episodes | wall s | CPU s | final sampled R | final greedy R | best greedy R (episodes) | rollout module-steps/s |")
    print("|---|---|---|---|---|---|---|---|")
    for rows, s in ppo:
        best = max(rows, key=lambda r: float(r["greedy_reward"]))
        print(
            f"| {s['settings']['seed']} | {s['episodes']} | {s['wall_seconds']:.0f} | {s['cpu_seconds']:.0f} | "
            f"{s['final_mean_reward']:.2f} | {s['final_greedy_reward']:.2f} ± {s['final_greedy_std']:.2f} | "
            f"{float(best['greedy_reward']):.2f} ({best['episodes']}) | {s['rollout_module_steps_per_sec']:,.0f} |"
        )
    summary = json.load(open(os.path.join(a.gaps, "summary.json")))
    reach_eps, reach_s, walls, finals = [], [], [], []
    for run in summary["runs"]:
        rows = list(csv.DictReader(open(os.path.join(a.gaps, "curves", f"seed-{run['seed']}.csv"))))
        walls.append(run["wall_seconds"])
        finals.append(run["final_mean_reward"])
        hit = next((int(r["episode"]) for r in rows if float(r["mean"]) >= target), None)
        if hit is not None:
            reach_eps.append(hit)
            reach_s.append(run["wall_seconds"] * hit / run["episodes"])
    print(f"\nGAPS ({len(summary['runs'])} seeds, {summary['episodes']} episodes, timing {summary['timing']}):"
          f" final training mean {ms(finals)}, wall {ms(walls)} s per seed")
    print(f"PPO's final sampled reward (mean over seeds) {target:.2f}: reached by {len(reach_eps)}/{len(summary['runs'])} GAPS seeds"
          + (f" after {ms([float(e) for e in reach_eps])} episodes, {ms(reach_s)} s" if reach_eps else ""))
    print("\nReward against episodes (PPO: mean over seeds of the sampled training reward and of the greedy"
          " evaluation; GAPS: mean over seeds of the block of 100 training episodes ending there):\n")
    print("| episodes | PPO sampled R | PPO greedy R | PPO wall s (CPU s) | GAPS R | GAPS wall s |")
    print("|---|---|---|---|---|---|")
    gaps_curves = {run["seed"]: list(csv.DictReader(open(os.path.join(a.gaps, "curves", f"seed-{run['seed']}.csv"))))
                   for run in summary["runs"]}
    last_ppo = min(int(r[-1]["episodes"]) for r, _ in ppo)
    for e in [m for m in a.milestones if m <= max(last_ppo, summary["episodes"])]:
        cells = []
        at = [next((row for row in r if int(row["episodes"]) >= e), None) for r, _ in ppo]
        if all(x is not None for x in at):
            cells += [ms([float(x["mean_reward"]) for x in at]), ms([float(x["greedy_reward"]) for x in at]),
                      f"{st.mean(float(x['wall_seconds']) for x in at):.0f} ({st.mean(float(x['cpu_seconds']) for x in at):.0f})"]
        else:
            cells += ["", "", ""]
        g = [next((float(row["mean"]) for row in c if int(row["episode"]) >= e), None) for c in gaps_curves.values()]
        if all(x is not None for x in g) and e <= summary["episodes"]:
            gw = st.mean(run["wall_seconds"] * e / run["episodes"] for run in summary["runs"])
            cells += [ms(g), f"{gw:.2f}"]
        else:
            cells += ["", ""]
        print(f"| {e:,} | " + " | ".join(cells) + " |")
    ppo_wall = st.mean(s["wall_seconds"] for _, s in ppo)
    ppo_cpu = st.mean(s["cpu_seconds"] for _, s in ppo)
    if reach_s:
        print(f"PPO wall {ppo_wall:.0f} s (CPU {ppo_cpu:.0f} s) / GAPS time to PPO's reward {st.mean(reach_s):.2f} s"
              f" = {ppo_wall / st.mean(reach_s):.0f}x")


if __name__ == "__main__":
    main()
