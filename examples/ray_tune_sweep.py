#!/usr/bin/env python3
"""A Ray Tune sweep of modlearn.train: a grid over alpha x seed (and any other
config key), one trial per modlearn.train call, the summaries collected.

Each trial is one `modlearn.train(**config)` call: the Rust learner runs with
the GIL released, and its result is the same dict as `modlearn train`'s
summary.json for that config and seed. On a cluster, start Ray there and pass
`--address auto`; on one machine the script starts a local Ray.

    python examples/ray_tune_sweep.py --alphas 0.001,0.003,0.01 --seeds 1..5 \
        --episodes 5000 --set modules=6 --set motion=sliding --out sweep.json

Prints one line per trial and writes every trial's config and summary to
`--out` (JSON), sorted by alpha then seed.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Dict, List, Optional

import modlearn


def trial(config: Dict[str, Any]) -> None:
    """One Ray Tune trial: one modlearn.train call, its summary reported."""
    from ray import tune

    summary = modlearn.train(**config)
    agg = summary["aggregate"]
    tune.report(
        {
            "final_mean_reward": agg["final_mean_reward"],
            "percent_of_t": agg["percent_of_t"],
            "converged": agg["converged"],
            "summary_json": json.dumps(summary),
        }
    )


def parse_value(text: str) -> Any:
    """`--set key=value` values: JSON if they parse (numbers, lists), else strings."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_list(text: str, kind=float) -> List[Any]:
    if ".." in text:
        a, b = text.split("..", 1)
        return list(range(int(a), int(b.lstrip("=")) + 1))
    return [kind(x) for x in text.split(",")]


def sweep(
    alphas: List[float],
    seeds: List[int],
    base: Dict[str, Any],
    grid: Optional[Dict[str, List[Any]]] = None,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    storage: Optional[str] = None,
) -> List[Dict[str, Any]]:
    """Runs the grid on Ray Tune and returns, per trial, its config and summary."""
    import ray
    from ray import tune

    started_here = False
    if not ray.is_initialized():
        ray.init(address=address, num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        started_here = True
    try:
        space: Dict[str, Any] = dict(base)
        space["alpha"] = tune.grid_search(alphas)
        space["seed"] = tune.grid_search(seeds)
        for key, values in (grid or {}).items():
            space[key] = tune.grid_search(values)
        # One CPU per trial: each trial's learner runs one seed on one thread.
        space.setdefault("threads", 1)
        run_config = tune.RunConfig(
            name="modlearn-sweep",
            storage_path=os.path.abspath(storage) if storage else None,
            verbose=0,
        )
        tuner = tune.Tuner(
            tune.with_resources(trial, {"cpu": 1}),
            param_space=space,
            run_config=run_config,
        )
        results = tuner.fit()
        out = []
        for r in results:
            if r.error:
                raise RuntimeError(f"trial {r.config} failed: {r.error}")
            out.append({"config": r.config, "summary": json.loads(r.metrics["summary_json"])})
        out.sort(key=lambda t: (t["config"]["alpha"], t["config"]["seed"], json.dumps(t["config"], sort_keys=True)))
        return out
    finally:
        if started_here:
            ray.shutdown()


def main(argv: Optional[List[str]] = None) -> List[Dict[str, Any]]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--alphas", default="0.001,0.003,0.01", help="comma-separated learning rates")
    p.add_argument("--seeds", default="1..3", help="seeds: 1..5 or 1,2,7")
    p.add_argument("--episodes", type=int, default=2000)
    p.add_argument("--algo", default="gaps")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a fixed config key (repeatable)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2", help="another grid axis (repeatable)")
    p.add_argument("--address", default=None, help="a running Ray cluster (e.g. auto); default: start a local Ray")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray")
    p.add_argument("--storage", default=None, help="where Ray Tune keeps its results [default: ~/ray_results]")
    p.add_argument("--out", default=None, help="write the collected summaries here (JSON)")
    args = p.parse_args(argv)
    if args.out:
        # Made and checked before the sweep: a finished sweep must not be lost over its output path.
        try:
            os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
            with open(args.out + ".tmp", "w", encoding="utf-8"):
                pass
            os.remove(args.out + ".tmp")
        except OSError as e:
            sys.exit(f"error: cannot write {args.out}: {e}")
    base: Dict[str, Any] = {"algo": args.algo, "episodes": args.episodes}
    for kv in args.set:
        key, _, value = kv.partition("=")
        base[key] = parse_value(value)
    grid = {}
    for kv in args.grid:
        key, _, values = kv.partition("=")
        grid[key] = [parse_value(v) for v in values.split(",")]
    trials = sweep(
        parse_list(args.alphas),
        parse_list(args.seeds, int),
        base,
        grid,
        address=args.address,
        num_cpus=args.num_cpus,
        storage=args.storage,
    )
    for t in trials:
        c, agg = t["config"], t["summary"]["aggregate"]
        extra = " ".join(f"{k}={c[k]}" for k in grid)
        print(
            f"alpha={c['alpha']:<8g} seed={c['seed']:<4} {extra} final reward {agg['final_mean_reward']:.3f} "
            f"({agg['percent_of_t']:.1f}% of T), converged {agg['converged']}/{agg['seeds']}"
        )
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out + ".tmp", "w", encoding="utf-8") as f:
            json.dump(trials, f, indent=1)
        os.replace(args.out + ".tmp", args.out)
    return trials


if __name__ == "__main__":
    main(sys.argv[1:])
