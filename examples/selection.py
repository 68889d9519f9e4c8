#!/usr/bin/env python3
"""Can a population of learners, keeping the best, beat one learner? (docs/learning.md, "Population")

Reads `modlearn train` run folders (their `summary.json` and `curves/seed-S.csv`,
block means of 100 episodes) and prints, with the Python standard library only:

  predict DIR                      the rank (Spearman) and linear correlation over the
                                   seeds between the mean reward over early windows
                                   and the final reward L (SPEC section 9)
  emulate DIR K E0 BUDGET HAND     the population of K members, E0 episodes each, the
                                   one with the best mean over its last window going on,
                                   emulated exactly from independent runs of the
                                   survivor's length S = BUDGET - (K - 1) * E0 (DIR):
                                   every member of such a population is an independent
                                   run of that configuration, paused at E0. Prints the
                                   population's expected L (mean over all K-subsets of
                                   the seeds), P(L >= HAND), and a 95% bootstrap interval
                                   (over seeds, 2,000 resamples, fixed seed) of the expected L.
"""
import csv
import json
import math
import random
import sys

WINDOWS = [(1500, 2000), (2000, 3000), (4000, 5000), (5000, 6000), (8000, 10000), (10000, 12000), (12000, 14000)]


def load(d):
    runs = json.load(open(f"{d}/summary.json"))["runs"]
    final = {r["seed"]: r["final_mean_reward"] for r in runs}
    curves = {}
    for s in final:
        rows = csv.DictReader(open(f"{d}/curves/seed-{s}.csv"))
        curves[s] = {int(r["episode"]): float(r["mean"]) for r in rows}
    return final, curves


def window(curve, a, b):
    v = [m for e, m in curve.items() if a < e <= b]
    return sum(v) / len(v)


def ranks(x):
    order = sorted(range(len(x)), key=lambda i: x[i])
    r = [0.0] * len(x)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and x[order[j + 1]] == x[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return r


def pearson(a, b):
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    sa = math.sqrt(sum((x - ma) ** 2 for x in a))
    sb = math.sqrt(sum((y - mb) ** 2 for y in b))
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb)


def predict(d):
    final, curves = load(d)
    seeds = sorted(final)
    sets = [seeds[:10], seeds] if len(seeds) > 10 else [seeds]
    for ss in sets:
        print(f"{d}, {len(ss)} seeds")
        last = max(max(c) for c in curves.values())
        for a, b in WINDOWS:
            if b > last:
                continue
            w = [window(curves[s], a, b) for s in ss]
            l = [final[s] for s in ss]
            print(f"  episodes {a + 1:>6}-{b:<6} Spearman {pearson(ranks(w), ranks(l)):+.2f}  Pearson {pearson(w, l):+.2f}")


def population(scored, k):
    """Exact expectation over all k-subsets of (score, L) pairs of the L of the
    subset's best score: the i-th lowest score (from 0) is the best of
    C(i, k-1) of the C(n, k) subsets."""
    scored = sorted(scored)
    n = len(scored)
    total = math.comb(n, k)
    weights = [math.comb(i, k - 1) / total for i in range(n)]
    return weights, [l for _, l in scored]


def emulate(d, k, e0, budget, hand):
    final, curves = load(d)
    seeds = sorted(final)
    w = min(1000, e0 // 2)
    scored = [(window(curves[s], e0 - w, e0), final[s]) for s in seeds]
    weights, ls = population(scored, k)
    mean = sum(p * l for p, l in zip(weights, ls))
    hit = sum(p for p, l in zip(weights, ls) if l >= hand)
    oracle = sorted(final.values())
    n = len(oracle)
    oracle_hit = 1 - math.comb(sum(1 for l in oracle if l < hand), k) / math.comb(n, k)
    rng = random.Random(1)
    boots = []
    for _ in range(2000):
        sample = [scored[rng.randrange(n)] for _ in range(n)]
        bw, bl = population(sample, k)
        boots.append(sum(p * l for p, l in zip(bw, bl)))
    boots.sort()
    survivor = budget - (k - 1) * e0
    print(
        f"{d}: K={k} E0={e0} (window: its last {w}) survivor {survivor} episodes; members' L "
        f"{sum(final.values()) / n:.2f} (max {max(final.values()):.2f}); population L {mean:.2f} "
        f"[{boots[49]:.2f}, {boots[1949]:.2f}], P(L >= {hand}) {hit:.2f} (perfect choice: {oracle_hit:.2f})"
    )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if sys.argv[1] == "predict":
        predict(sys.argv[2])
    elif sys.argv[1] == "emulate":
        emulate(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]))
    else:
        sys.exit(__doc__)
