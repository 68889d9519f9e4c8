#!/usr/bin/env python3
"""Benchmarks of the Python package (report these figures in docs/python.md).

1. AEC env: module-steps per second through agent_iter()/last()/step() with a
   random policy (target >= 200,000/s);
2. VecEnv: module-actions per second, AEC mode (one action per world per call)
   and parallel mode (one turn per world per call) (target >= 5,000,000/s);
3. modlearn.train against the CLI's `modlearn train` on the same config
   (target: within 10%);
4. with --sb3 (needs stable-baselines3 and torch): module-steps per second of
   SB3 PPO rollout collection (one torch thread), through the adapter
   `modlearn.sb3.ModuleVecEnv` and through SuperSuit's standard recipe
   (target for the adapter: >= 1,000,000/s).

    python crates/modlearn-py/bench.py [--cli target/release/modlearn] [--quick] [--sb3]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import tempfile
import time

import numpy as np

import modlearn
from modlearn.env import aec_env


def bench_aec(steps: int) -> float:
    env = aec_env(seed=1)
    rng = random.Random(0)
    actions = [rng.randrange(9) for _ in range(4096)]
    env.reset()
    done = 0
    k = 0
    t = time.perf_counter()
    while done < steps:
        for agent in env.agent_iter():
            obs, reward, termination, truncation, info = env.last()
            if termination or truncation:
                env.step(None)
                continue
            env.step(actions[k & 4095])
            k += 1
        done = k
        env.reset()
    return k / (time.perf_counter() - t)


def bench_vec(num_envs: int, calls: int, mode: str, threads: bool) -> float:
    v = modlearn.VecEnv(num_envs, mode=mode, seed=1, threads=threads)
    v.reset()
    rng = np.random.default_rng(0)
    shape = (num_envs,) if mode == "aec" else (num_envs, v.num_modules)
    acts = [rng.integers(0, 9, size=shape, dtype=np.int64) for _ in range(8)]
    per_call = num_envs if mode == "aec" else num_envs * v.num_modules
    t = time.perf_counter()
    for i in range(calls):
        v.step(acts[i & 7])
    return calls * per_call / (time.perf_counter() - t)


def bench_train(cli: str | None, episodes: int) -> dict:
    cfg = {"episodes": episodes, "seed": 1, "threads": 1}
    t = time.perf_counter()
    s = modlearn.train(**cfg)
    py_wall = time.perf_counter() - t
    out = {"python_wall": py_wall, "python_actions_per_sec": s["runs"][0]["actions_per_sec"]}
    if cli:
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            subprocess.run(
                [cli, "train", "--episodes", str(episodes), "--seed", "1", "--threads", "1", "--quiet", "--out", os.path.join(d, "r")],
                check=True,
                capture_output=True,
            )
            cli_wall = time.perf_counter() - t
            with open(os.path.join(d, "r", "summary.json")) as f:
                c = json.load(f)
        out.update(cli_wall=cli_wall, cli_actions_per_sec=c["runs"][0]["actions_per_sec"])
        out["ratio_wall"] = py_wall / cli_wall
    return out


def bench_sb3_rollouts(make_env, rollouts: int = 2, n_steps: int = 50, policy: object = "MlpPolicy") -> tuple:
    """Module-steps per second of PPO.collect_rollouts (policy forward, sampling,
    environment, buffer), after one warm-up rollout: per second of wall time
    and per second of this process's CPU time (one torch thread; on a shared
    machine the CPU figure is the one-core speed)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList

    torch.set_num_threads(1)
    env = make_env()
    model = PPO(policy, env, n_steps=n_steps, batch_size=n_steps * env.num_envs, n_epochs=1, device="cpu", seed=1)
    model._setup_learn(10**12, None)
    cb = CallbackList([])
    cb.init_callback(model)
    model.collect_rollouts(env, cb, model.rollout_buffer, n_steps)
    t, c = time.perf_counter(), time.process_time()
    for _ in range(rollouts):
        model.collect_rollouts(env, cb, model.rollout_buffer, n_steps)
    steps = rollouts * n_steps * env.num_envs
    return steps / (time.perf_counter() - t), steps / (time.process_time() - c)


def sb3_benches(quick: bool) -> None:
    from modlearn.env import parallel_env
    from modlearn.sb3 import DistinctObsPolicy, ModuleVecEnv

    for policy in ("MlpPolicy", DistinctObsPolicy):
        name = getattr(policy, "__name__", policy)
        for fmt in ("digits", "index"):
            w, c = bench_sb3_rollouts(
                lambda: ModuleVecEnv(1024, observation_format=fmt, reward="team"), 1 if quick else 3, policy=policy
            )
            print(f"SB3 PPO rollouts, {name}, modlearn.sb3.ModuleVecEnv (1,024 worlds, {fmt}): "
                  f"{w:,.0f} module-steps/s wall, {c:,.0f} per CPU-second")
    try:
        import supersuit as ss
    except ImportError:
        print("SuperSuit is not installed: its rollout speed not measured")
        return

    def supersuit_env():
        # SuperSuit's recipe through the package's helper (SuperSuit's env has no seed(); docs/python.md).
        from modlearn.supersuit import concat_vec_envs

        return concat_vec_envs(parallel_env(reward="global"), 64, num_cpus=0, base_class="stable_baselines3")

    w, c = bench_sb3_rollouts(supersuit_env, 1)
    print(f"SB3 PPO rollouts, MlpPolicy, SuperSuit (parallel_env, concat_vec_envs_v1 x 64, num_cpus=0): "
          f"{w:,.0f} module-steps/s wall, {c:,.0f} per CPU-second")


def main() -> None:
    p = argparse.ArgumentParser()
    here = os.path.dirname(os.path.abspath(__file__))
    default_cli = os.path.join(here, "..", "..", "target", "release", "modlearn")
    p.add_argument("--cli", default=default_cli if os.path.exists(default_cli) else None)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--sb3", action="store_true", help="also SB3 PPO rollout speed (needs stable-baselines3, torch)")
    p.add_argument("--only-sb3", action="store_true", help="only the SB3 figures")
    a = p.parse_args()
    if a.sb3 or a.only_sb3:
        sb3_benches(a.quick)
        if a.only_sb3:
            return
    q = a.quick
    aec = max(bench_aec(100_000 if q else 400_000) for _ in range(1 if q else 3))
    print(f"AEC env, last()/step(), random actions: {aec:,.0f} module-steps/s")
    for mode in ("aec", "parallel"):
        for b in (1024, 16384):
            for threads in (False, True):
                calls = max(10, (2_000_000 if q else 20_000_000) // (b * (1 if mode == "aec" else 9)))
                r = bench_vec(b, calls, mode, threads)
                print(f"VecEnv {mode:8} num_envs={b:<6} threads={threads!s:5}: {r:,.0f} module-actions/s")
    t = bench_train(a.cli, 2000 if q else 20000)
    line = f"modlearn.train (gaps, N=9, T=50, {2000 if q else 20000} episodes, 1 thread): {t['python_wall']:.2f} s, {t['python_actions_per_sec']:,.0f} actions/s"
    if "cli_wall" in t:
        line += f"; CLI {t['cli_wall']:.2f} s, {t['cli_actions_per_sec']:,.0f} actions/s; Python/CLI wall = {t['ratio_wall']:.3f}"
    print(line)


if __name__ == "__main__":
    main()
