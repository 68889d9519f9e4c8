"""`modlearn.supersuit.concat_vec_envs`: SuperSuit's standard recipe with its
gaps closed, with and without worker processes: a `seed()` (which
`PPO(seed=...)` calls; SuperSuit's `ConcatVecEnv` and `ProcConcatVec` have
none), copy i seeded seed + i whatever the worker count, and no worker left
running (the interpreter hung at exit) when something fails. The PPO part is
in test_sb3.py (it needs torch)."""

import multiprocessing
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from modlearn.env import parallel_env

ss = pytest.importorskip("supersuit", reason="SuperSuit is not installed (pip install supersuit): recipe not tested")

from modlearn import supersuit as mss  # noqa: E402

WORLD = dict(modules=4, turns=6, reward="global")


ACTIONS = np.random.default_rng(0).integers(0, 9, size=(14, 16))


def rollout(venv, seed=None, actions=ACTIONS):
    """Observations, rewards and truncations (steps x slots) under a fixed action sequence."""
    obs, _ = venv.reset() if seed is None else venv.reset(seed=seed)
    rows = [np.asarray(obs).reshape(venv.num_envs, -1)]
    rews, truncs = [], []
    for a in actions:
        obs, rew, _, trunc, _ = venv.step(a)
        rows.append(np.asarray(obs).reshape(venv.num_envs, -1))
        rews.append(np.asarray(rew))
        truncs.append(np.asarray(trunc))
    return np.stack(rows), np.stack(rews), np.stack(truncs)


def assert_same(a, b):
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def copies(num_cpus, num_copies=4, **kw):
    return mss.concat_vec_envs(parallel_env(**WORLD), num_copies, num_cpus=num_cpus, **kw)


def no_workers_left():
    return [p for p in multiprocessing.active_children() if p.is_alive()] == []


@pytest.mark.parametrize("num_cpus", [0, 2])
def test_seed_exists_and_seeds_the_next_reset(num_cpus):
    """What PPO(seed=s) does: `seed(s)`, then `reset()` without a seed."""
    venv = copies(num_cpus)
    try:
        assert venv.seed(7) == [7 + i // 4 for i in range(16)]
        a = rollout(venv)
        b = rollout(venv, seed=7)
        assert_same(a, b)
    finally:
        venv.close()
    assert no_workers_left()


def test_every_copy_is_seeded_as_without_workers():
    """4 copies on 2 workers: SuperSuit alone seeds worker w's copy j with
    seed + w + j, so copies 1 and 2 would share seed + 1; here copy i is the
    world of seed + i with or without workers."""
    results = []
    for num_cpus in (0, 2):
        venv = copies(num_cpus)
        try:
            results.append(rollout(venv, seed=11))
        finally:
            venv.close()
    assert_same(results[0], results[1])
    obs, rew, trunc = results[1]
    for i in range(4):
        alone = ss.pettingzoo_env_to_vec_env_v1(parallel_env(**WORLD))
        slots = slice(4 * i, 4 * i + 4)
        one = rollout(alone, seed=11 + i, actions=ACTIONS[:, slots])
        assert_same(one, (obs[:, slots], rew[:, slots], trunc[:, slots]))
    assert no_workers_left()


def test_fix_repairs_an_env_made_by_supersuit():
    vec = ss.pettingzoo_env_to_vec_env_v1(parallel_env(**WORLD))
    inline = mss.fix(ss.concat_vec_envs_v1(vec, 4, num_cpus=0))
    procs = mss.fix(ss.concat_vec_envs_v1(vec, 4, num_cpus=2), num_copies=4)
    try:
        inline.seed(3)
        procs.seed(3)
        assert_same(rollout(inline), rollout(procs))
    finally:
        inline.close()
        procs.close()
    assert no_workers_left()
    with pytest.raises(TypeError, match="num_copies"):
        mss.fix(object())


def test_a_failed_build_closes_its_workers(monkeypatch):
    def broken(inner, num_copies):
        raise RuntimeError("broken on purpose")

    monkeypatch.setattr(mss, "_fix_inner", broken)
    with pytest.raises(RuntimeError, match="on purpose"):
        copies(2)
    assert no_workers_left()


def test_sb3_missing_is_said_before_any_worker_starts():
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("stable-baselines3 is installed")
    with pytest.raises(ImportError, match="pip install stable-baselines3"):
        copies(2, base_class="stable_baselines3")
    assert no_workers_left()


def test_a_bad_base_class_starts_nothing():
    with pytest.raises(ValueError, match="base_class"):
        copies(2, base_class="stable_baselines")
    assert no_workers_left()


SCRIPT = """
import sys
from modlearn.env import parallel_env
{build}
env.reset(seed=1)
print("built", flush=True)
raise RuntimeError("the user's code fails after the env is built")
"""

OURS = "from modlearn.supersuit import concat_vec_envs\nenv = concat_vec_envs(parallel_env(modules=4, turns=6), 4, num_cpus=2)"


def run_to_exit(script, cwd, timeout=60):
    """Runs `script` in its own process group; on a hang kills the group
    (the workers too) and returns None."""
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=str(cwd), start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return None
    return proc.returncode, out, err


def test_an_error_after_the_build_does_not_hang_the_interpreter(tmp_path):
    """The issue: PPO(seed=1) raised, then the interpreter hung at exit with
    both workers alive (multiprocessing waits for them). With the helper it
    exits with the error, at once."""
    script = tmp_path / "fails.py"
    script.write_text(SCRIPT.format(build=OURS))
    result = run_to_exit(script, tmp_path)
    assert result is not None, "the interpreter hung at exit with SuperSuit's workers alive"
    code, out, err = result
    assert code == 1, err
    assert "built" in out and "the user's code fails" in err
