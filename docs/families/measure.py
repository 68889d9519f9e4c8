#!/usr/bin/env python3
"""The measurements of docs/families.md: a size generalist against per-size
specialists, and a terrain generalist against a flat-ground and a
one-course specialist, each on worlds outside its training family, with
hand-fast beside them.

    python3 docs/families/measure.py [WORKDIR]      (MODLEARN=path/to/modlearn)

Everything is deterministic: the same binary prints the same tables. About
3.5 minutes of CPU on 2 threads. Each learned cell is the mean over 10 seeds
of that seed's mean reward over the evaluation episodes, ± the standard
deviation over the seeds; hand-fast is one evaluation (it learns nothing).
"""
import json
import os
import statistics as st
import subprocess
import sys

M = os.environ.get("MODLEARN", "modlearn")
SEEDS = range(1, 11)
THREADS = "2"


def sh(*args):
    return subprocess.run([M, *args], check=True, capture_output=True, text=True).stdout


def rows(*args):
    v = json.loads(sh(*args, "--json"))
    v = [dict(v, row="world")] if isinstance(v, dict) else v
    return [r for r in v if r["row"] == "world"]


def key(r):
    return (r.get("scenario") or "flat ground", r["modules"])


def learned(label, run, world, episodes):
    per = {}
    for s in SEEDS:
        for r in rows("eval", "--policy", f"{run}/policies/seed-{s}.json", *world, "--episodes", str(episodes)):
            per.setdefault(key(r), []).append(r["mean_reward"])
    return label, {k: (st.mean(v), st.stdev(v)) for k, v in per.items()}


def hand_fast(world, episodes):
    return "hand-fast", {key(r): (r["mean_reward"], None) for r in rows("run", "--controller", "hand-fast", *world, "--episodes", str(episodes))}


def train(out, *args, episodes=20000):
    if not os.path.exists(os.path.join(out, "summary.json")):
        sh("train", "--preset", "best", "--episodes", str(episodes), "--seeds", "1..10", "--threads", THREADS, "-q", "--out", out, *args)


def table(first, res):
    print(f"| {first} | " + " | ".join(label for label, _ in res) + " |")
    print("|---|" + "---:|" * len(res))
    for k in res[0][1]:
        cells = [f"{d[k][0]:.1f} ± {d[k][1]:.1f}" if d[k][1] is not None else f"{d[k][0]:.1f}" for _, d in res]
        print(f"| {k[0] if first == 'world' else k[1]} | " + " | ".join(cells) + " |")
    print()


REPORT_COURSE = """\
// The obstacle course of section V.C: a field of low steps east of the robot.
modules = 9
observation = ternary
...............#.......#.......#.......#........#..........
.......#......##......##...#...##......##...#...##.....#...
"""


def courses():
    if os.path.isdir("train"):
        return
    for kind, seeds, extra, out in [
        ("steps", "1..4", [], "train"),
        ("steps", "5..6", ["--max-step", "3"], "train"),
        ("irregular", "1..2", [], "train"),
        ("overhang", "1..2", [], "train"),
        ("ramps", "1..2", [], "train"),
        ("steps", "101..104", [], "held"),
        ("steps", "201..202", ["--max-step", "3"], "held-mixed"),
        ("irregular", "301..302", [], "held-mixed"),
        ("overhang", "401..402", [], "held-mixed"),
    ]:
        sh("course", "--kind", kind, "--seeds", seeds, *extra, "--out", out)
    for i in range(1, 5):  # flat ground is a quarter of the family
        sh("course", "--kind", "flat", "--seed", str(i), "--out", f"train/flat-00{i}.txt")
    with open("report-course.txt", "w") as f:
        f.write(REPORT_COURSE)


def main():
    work = sys.argv[1] if len(sys.argv) > 1 else "families-measure"
    os.makedirs(work, exist_ok=True)
    os.chdir(work)
    courses()
    train("terrain-gen", "--scenario", "train")
    train("terrain-gen50k", "--scenario", "train", "--tau-episodes", "25000", "--tau-end-start", "35000",
          "--tau-end-episodes", "11250", episodes=50000)
    train("flat-spec")
    train("course-spec", "--scenario", "report-course.txt")
    world = ["--scenario", "held", "--scenario", "held-mixed", "--scenario", "report-course.txt",
             "--scenario", "train/flat-001.txt"]
    table("world", [
        learned("terrain generalist, 20k", "terrain-gen", world, 200),
        learned("terrain generalist, 50k", "terrain-gen50k", world, 200),
        learned("flat specialist (binary)", "flat-spec", world, 200),
        learned("report-course specialist", "course-spec", world, 200),
        hand_fast([*world, "--observation", "ternary"], 200),
    ])
    train("size-gen", "--modules", "4..25")
    for n in (9, 16, 25):
        train(f"size-spec{n}", "--modules", str(n))
    res = []
    for label, run in [("generalist 4..25", "size-gen"), ("specialist 9", "size-spec9"),
                       ("specialist 16", "size-spec16"), ("specialist 25", "size-spec25")]:
        label, a = learned(label, run, ["--modules", "4,9,16,25,100"], 200)
        a.update(learned(label, run, ["--modules", "1000"], 20)[1])
        res.append((label, a))
    _, a = hand_fast(["--modules", "4,9,16,25,100"], 200)
    a.update(hand_fast(["--modules", "1000"], 20)[1])
    res.append(("hand-fast", a))
    table("modules", res)


main()
