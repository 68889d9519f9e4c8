#!/usr/bin/env python3
"""Shared-parameter PPO (Stable-Baselines3) on modlearn, through the vector
adapter `modlearn.sb3.ModuleVecEnv`: one SB3 environment slot per module, one
policy for all, decision timing turn-start (the Parallel env's semantics), so
that the numbers compare with `modlearn train --timing turn-start`.

    pip install stable-baselines3            # pulls torch
    python examples/ppo_sb3.py --episodes 30720 --seed 1 --out ppo/seed-1.csv

The defaults are the settings of the comparison in docs/python.md (chosen
by two short runs against a first try with 1,024 worlds, 4 epochs of
8,192-step minibatches, lr 1e-3 and the "team" reward, whose sampled reward
after 10,240 episodes was 15.7 against 27.9 here; one seed each), but for
the minibatch: 1,920 module-steps, which divides the rollout of 256 x 9 x 50
= 115,200, where those runs used 2,048 (SB3 cut each epoch's last minibatch
to 512 and warned).

Each PPO iteration is one rollout of `--n-steps` turns in every world (with
the default `--n-steps` = T every world runs exactly one episode per
iteration), then `--epochs` passes of minibatch updates. After every
iteration the script evaluates the greedy (deterministic) policy on
`--eval-worlds` fresh worlds (not counted in the wall time) and writes a row
of the curve CSV:

    iteration, episodes, module_steps, wall_seconds, cpu_seconds,
    rollout_seconds, mean_reward (the iteration's training episodes, sampled
    policy), greedy_reward (mean R of the greedy policy), greedy_std

`cpu_seconds` is this process's CPU time over the same spans as
`wall_seconds` (on a shared machine it is the fairer clock: torch runs on
`--torch-threads` threads).

A summary (settings, final rewards, rollout speed in module-steps per second
of rollout collection) is printed (stdout; the per-iteration lines go to
stderr) and written next to the CSV as JSON. The CSV's folder is made if
missing, and checked before training starts; if it cannot be written at the
end, the files go to the system's temporary folder (the path is printed).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
import time
from typing import Any, Dict, List, Optional

import numpy as np


def parse(argv: Optional[List[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--worlds", type=int, default=256, help="worlds stepped together (SB3 sees worlds x N slots) [256]")
    p.add_argument("--modules", type=int, default=9, help="N [9]")
    p.add_argument("--turns", type=int, default=50, help="T [50]")
    p.add_argument("--motion", default="free", help="free or sliding [free]")
    p.add_argument("--reward", default="global", choices=["global", "team", "local"],
                   help="global: R at the last turn (GAPS's signal); team: each turn's change of X (sums to R); "
                   "local: own x change [global]")
    p.add_argument("--obs", default="digits", choices=["digits", "index"],
                   help="digits: 8 neighbour codes (one-hot 16 inputs); index: Discrete(256) (one-hot 256) [digits]")
    p.add_argument("--episodes", type=int, default=30_720, help="training episodes (world episodes) [30720]")
    p.add_argument("--n-steps", type=int, default=None, help="turns per rollout [T]")
    p.add_argument("--batch-size", type=int, default=None,
                   help="minibatch size, in module-steps [the divisor of the rollout (n-steps x worlds x N) "
                   "nearest 2048: 1920 with the defaults, so no minibatch is cut short]")
    p.add_argument("--epochs", type=int, default=10, help="PPO epochs per rollout [10]")
    p.add_argument("--lr", type=float, default=3e-4, help="Adam learning rate [3e-4]")
    p.add_argument("--gamma", type=float, default=0.99, help="discount [0.99]")
    p.add_argument("--gae-lambda", type=float, default=0.95, help="GAE lambda [0.95]")
    p.add_argument("--ent-coef", type=float, default=0.0, help="entropy bonus [0]")
    p.add_argument("--policy", default="distinct", choices=["distinct", "mlp"],
                   help="distinct: modlearn.sb3.DistinctObsPolicy (MlpPolicy's function, evaluated once per distinct "
                   "observation); mlp: SB3's MlpPolicy [distinct]")
    p.add_argument("--net", default="64,64", help="hidden layers of the policy and value nets [64,64]")
    p.add_argument("--seed", type=int, default=1, help="seed of PPO and of the worlds (world i gets seed + i) [1]")
    p.add_argument("--torch-threads", type=int, default=1, help="torch threads [1: one core]")
    p.add_argument("--eval-worlds", type=int, default=256, help="worlds of the greedy evaluation after each iteration [256]")
    p.add_argument("--out", default="ppo_curve.csv",
                   help="curve CSV (the summary goes to the same name with .json); missing folders are made")
    p.add_argument("--quiet", action="store_true", help="no progress line per iteration (on stderr)")
    return p.parse_args(argv)


def default_batch_size(rollout: int, near: int = 2048) -> int:
    """The divisor of `rollout` (module-steps per PPO iteration) nearest `near`
    (the smaller on a tie): SB3 cuts the last minibatch short, and warns,
    when the batch size does not divide the rollout."""
    divisors = {d for i in range(1, int(rollout ** 0.5) + 1) if rollout % i == 0 for d in (i, rollout // i)}
    return min(divisors, key=lambda d: (abs(d - near), d))


def prepare_output(out: str) -> None:
    """Makes the folders of `out` and checks that it can be written there,
    before any training: a run must not be lost over its output path."""
    folder = os.path.dirname(os.path.abspath(out))
    try:
        os.makedirs(folder, exist_ok=True)
        probe = out + ".tmp"
        with open(probe, "w", encoding="utf-8"):
            pass
        os.remove(probe)
    except OSError as e:
        sys.exit(f"error: cannot write the curve to {out}: {e}")


def write_atomic(path: str, write: Any) -> str:
    """Writes `path` through a temporary file (`write(f)` fills it), making
    its folder if it went missing. If `path` cannot be written (the disk
    filled, the folder became a file) the file goes to the system's temporary
    folder instead, so a finished run is never lost; returns where it went."""
    for target in (path, os.path.join(tempfile.gettempdir(), os.path.basename(path))):
        try:
            os.makedirs(os.path.dirname(os.path.abspath(target)), exist_ok=True)
            with open(target + ".tmp", "w", newline="", encoding="utf-8") as f:
                write(f)
            os.replace(target + ".tmp", target)
        except OSError as e:
            print(f"warning: cannot write {target}: {e}", file=sys.stderr)
            continue
        if target != path:
            print(f"warning: wrote {target} instead of {path}", file=sys.stderr)
        return target
    raise OSError(f"cannot write {path}, nor a copy in {tempfile.gettempdir()}")


def greedy_eval(model: Any, worlds: int, seed: int, world: Dict[str, Any], obs_format: str) -> tuple:
    """Mean and std of R of the deterministic policy, one episode in each of `worlds` worlds."""
    from modlearn.vector import ModuleSlots

    slots = ModuleSlots(worlds, reward="global", observation_format=obs_format, seed=seed, **world)
    obs = slots.reset()
    for _ in range(slots.turns):
        actions, _ = model.predict(obs, deterministic=True)
        obs, _, dones, _ = slots.step(actions)
    assert dones.all()
    r = slots.episode_returns()
    return float(r.mean()), float(r.std(ddof=1))


def main(argv: Optional[List[str]] = None) -> Dict[str, Any]:
    a = parse(argv)
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError as e:
        sys.exit(f"this example needs stable-baselines3 and torch ({e}): pip install stable-baselines3")
    prepare_output(a.out)
    from modlearn.sb3 import DistinctObsPolicy, ModuleVecEnv

    torch.set_num_threads(a.torch_threads)
    world = {"modules": a.modules, "turns": a.turns, "motion": a.motion}
    env = ModuleVecEnv(a.worlds, reward=a.reward, observation_format=a.obs, seed=a.seed, **world)
    n_steps = a.n_steps or a.turns
    if a.batch_size is None:
        a.batch_size = default_batch_size(n_steps * env.num_envs)
    net = [int(x) for x in a.net.split(",") if x]

    class RolloutTimer(BaseCallback):
        """Wall time spent collecting rollouts (policy forward + environment)."""

        def __init__(self) -> None:
            super().__init__()
            self.seconds = 0.0
            self._t0 = 0.0

        def _on_rollout_start(self) -> None:
            self._t0 = time.perf_counter()

        def _on_rollout_end(self) -> None:
            self.seconds += time.perf_counter() - self._t0

        def _on_step(self) -> bool:
            return True

    model = PPO(
        DistinctObsPolicy if a.policy == "distinct" else "MlpPolicy",
        env,
        n_steps=n_steps,
        batch_size=a.batch_size,
        n_epochs=a.epochs,
        learning_rate=a.lr,
        gamma=a.gamma,
        gae_lambda=a.gae_lambda,
        ent_coef=a.ent_coef,
        policy_kwargs={"net_arch": {"pi": net, "vf": net}},
        seed=a.seed,
        device="cpu",
        verbose=0,
    )
    timer = RolloutTimer()
    per_iter = n_steps * env.num_envs
    iterations = max(1, -(-a.episodes * a.turns // (n_steps * a.worlds)))
    rows = []
    wall = cpu = 0.0
    for it in range(1, iterations + 1):
        t, c = time.perf_counter(), time.process_time()
        model.learn(per_iter, reset_num_timesteps=False, callback=timer, progress_bar=False)
        wall += time.perf_counter() - t
        cpu += time.process_time() - c
        episodes = int(env.slots.episode_counts().sum())
        stoch = float(np.nanmean(env.episode_returns()))
        g, gs = greedy_eval(model, a.eval_worlds, 10**9 + a.seed, world, a.obs)
        rows.append({
            "iteration": it,
            "episodes": episodes,
            "module_steps": it * per_iter,
            "wall_seconds": round(wall, 3),
            "cpu_seconds": round(cpu, 3),
            "rollout_seconds": round(timer.seconds, 3),
            "mean_reward": round(stoch, 4),
            "greedy_reward": round(g, 4),
            "greedy_std": round(gs, 4),
        })
        if not a.quiet:
            print(f"iter {it:4d}  episodes {episodes:7d}  wall {wall:7.1f} s  sampled R {stoch:6.2f}  greedy R {g:6.2f}",
                  file=sys.stderr, flush=True)

    def write_curve(f: Any) -> None:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    curve = write_atomic(a.out, write_curve)
    summary = {
        "settings": {k: v for k, v in vars(a).items() if k not in ("out", "quiet")} | {"n_steps": n_steps, "timing": "turn-start"},
        "iterations": iterations,
        "episodes": rows[-1]["episodes"],
        "module_steps": rows[-1]["module_steps"],
        "wall_seconds": rows[-1]["wall_seconds"],
        "cpu_seconds": rows[-1]["cpu_seconds"],
        "rollout_seconds": rows[-1]["rollout_seconds"],
        "rollout_module_steps_per_sec": rows[-1]["module_steps"] / max(timer.seconds, 1e-9),
        "final_mean_reward": rows[-1]["mean_reward"],
        "final_greedy_reward": rows[-1]["greedy_reward"],
        "final_greedy_std": rows[-1]["greedy_std"],
    }
    write_atomic(os.path.splitext(curve)[0] + ".json", lambda f: json.dump(summary, f, indent=2))
    print(
        f"PPO seed {a.seed}: {summary['episodes']} episodes in {summary['wall_seconds']:.1f} s; greedy R "
        f"{summary['final_greedy_reward']:.2f} ± {summary['final_greedy_std']:.2f}, sampled R {summary['final_mean_reward']:.2f}; "
        f"rollouts at {summary['rollout_module_steps_per_sec']:,.0f} module-steps/s; curve in {curve}"
    )
    return summary


if __name__ == "__main__":
    main()
