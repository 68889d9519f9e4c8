"""SuperSuit's vector-env recipe for modlearn, with its gaps closed.

The standard recipe ::

    env = ss.pettingzoo_env_to_vec_env_v1(parallel_env(reward="global"))
    env = ss.concat_vec_envs_v1(env, 8, num_cpus=2, base_class="stable_baselines3")
    model = PPO("MlpPolicy", env, seed=1)

fails in SuperSuit (3.11), not in modlearn:

- ``PPO(seed=...)`` calls the vector env's ``seed()``, which neither of
  SuperSuit's classes has (``AttributeError: 'ConcatVecEnv' object has no
  attribute 'seed'``, or ``'ProcConcatVec'`` with ``num_cpus > 1``);
- after such a failure (or any other) the worker processes of
  ``ProcConcatVec`` stay alive, and the interpreter hangs at exit waiting
  for them;
- with workers, ``reset(seed=s)`` seeds worker ``w`` with ``s + w`` and its
  copies with ``s + w + j``, so copies of different workers share seeds.

:func:`concat_vec_envs` is the recipe with all three fixed::

    from modlearn.env import parallel_env
    from modlearn.supersuit import concat_vec_envs

    env = concat_vec_envs(parallel_env(reward="global"), 8, num_cpus=2, base_class="stable_baselines3")
    model = PPO("MlpPolicy", env, seed=1)

Copy ``i`` (of ``num_copies``) is seeded ``s + i`` whatever ``num_cpus``,
so the same seed gives the same episodes with and without workers; the
workers are closed if building fails, when the env is closed or collected,
and at the interpreter's exit. :func:`fix` does the same to an env that
``ss.concat_vec_envs_v1`` already built.

This module imports SuperSuit (and, for ``base_class="stable_baselines3"``,
Stable-Baselines3) only when called.
"""

from __future__ import annotations

import atexit
import types
from typing import Any, List, Optional

__all__ = ["concat_vec_envs", "fix"]

_BASES = ("gymnasium", "stable_baselines3")


def concat_vec_envs(env: Any, num_copies: int, num_cpus: int = 0, base_class: str = "gymnasium") -> Any:
    """``ss.concat_vec_envs_v1`` with a working ``seed()``, per-copy seeds and no hanging workers.

    ``env``: a PettingZoo Parallel environment (``modlearn.env.parallel_env``),
    converted with ``ss.pettingzoo_env_to_vec_env_v1``, or an env that
    function made. ``num_copies`` copies of it, on ``num_cpus`` worker
    processes (0 or 1: none), as a Gymnasium vector env
    (``base_class="gymnasium"``) or a Stable-Baselines3 ``VecEnv``
    (``base_class="stable_baselines3"``). If anything fails, the workers
    already started are closed before the error propagates.
    """
    if base_class not in _BASES:
        raise ValueError(f"base_class must be one of {', '.join(_BASES)}, not {base_class!r}")
    import supersuit as ss
    from pettingzoo.utils.env import ParallelEnv

    wrapper = None
    if base_class == "stable_baselines3":
        # Imported before any worker starts: a missing SB3 is an ImportError with nothing to clean up.
        try:
            from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper as wrapper
        except ImportError as e:
            raise ImportError(f"base_class='stable_baselines3' needs stable-baselines3 ({e}): "
                              "pip install stable-baselines3") from e
    if isinstance(env, ParallelEnv):
        env = ss.pettingzoo_env_to_vec_env_v1(env)
    inner = ss.concat_vec_envs_v1(env, num_copies, num_cpus=num_cpus, base_class="gymnasium")
    try:
        _fix_inner(inner, num_copies)
        return wrapper(inner) if wrapper is not None else inner
    except BaseException:
        _close_quietly(inner)
        raise


def fix(env: Any, num_copies: Optional[int] = None) -> Any:
    """Gives an env that ``ss.concat_vec_envs_v1`` made (any ``base_class``)
    :func:`concat_vec_envs`'s fixes, in place; returns it. ``num_copies``:
    the number of copies it was made with (needed with worker processes,
    ``num_cpus > 1``, where SuperSuit does not keep it)."""
    inner = getattr(env, "venv", env)
    if num_copies is None:
        copies = getattr(inner, "vec_envs", None)
        if copies is None:
            raise TypeError(f"fix({type(inner).__name__}) needs num_copies: the number of copies it was made with")
        num_copies = len(copies)
    _fix_inner(inner, num_copies)
    return env


def _is_proc(inner: Any) -> bool:
    """A ``ProcConcatVec`` (copies on worker processes), not a ``ConcatVecEnv``."""
    return hasattr(inner, "procs") and hasattr(inner, "pipes")


def _fix_inner(inner: Any, num_copies: int) -> None:
    if getattr(inner, "_modlearn_fixed", False):
        return
    if num_copies <= 0 or inner.num_envs % num_copies:
        raise ValueError(f"{inner.num_envs} env slots are not {num_copies} equal copies")
    per_copy = inner.num_envs // num_copies
    pending: List[Optional[int]] = [None]
    if _is_proc(inner):
        _fix_workers(inner)
        original_reset = inner.reset

        def reset(self: Any, seed: Optional[int] = None, options: Any = None) -> Any:
            if seed is None:
                seed, pending[0] = pending[0], None
            if seed is None:
                return original_reset(seed=None, options=options)
            return _proc_reset(self, seed, options, per_copy)
    else:
        original_reset = inner.reset

        def reset(self: Any, seed: Optional[int] = None, options: Any = None) -> Any:
            if seed is None:
                seed, pending[0] = pending[0], None
            return original_reset(seed=seed, options=options)

    def seed(self: Any, seed: Optional[int] = None) -> List[Optional[int]]:
        """As SB3's ``VecEnv.seed``: copy ``i`` gets ``seed + i`` at the next reset."""
        pending[0] = seed
        return [None if seed is None else seed + i // per_copy for i in range(self.num_envs)]

    inner.reset = types.MethodType(reset, inner)
    inner.seed = types.MethodType(seed, inner)
    inner._modlearn_fixed = True


def _proc_reset(inner: Any, seed: int, options: Any, per_copy: int) -> Any:
    """``ProcConcatVec.reset`` seeding each worker with ``seed`` plus the
    index of its first copy (SuperSuit adds the worker's index), so copy ``i``
    gets ``seed + i`` as without workers."""
    import copy

    from supersuit.vector.multiproc_vec import numpy_deepcopy

    for start, pipe in zip(inner.idx_starts, inner.pipes):
        pipe.send(("reset", (seed + start // per_copy, options)))
    info = inner._receive_info()
    return numpy_deepcopy(inner.observations_buffers), copy.deepcopy(info)


def _fix_workers(inner: Any) -> None:
    """Closes the workers with the env, when it is collected, and at exit."""
    procs, pipes = list(inner.procs), list(inner.pipes)

    def stop() -> None:
        _stop_workers(procs, pipes)
        atexit.unregister(stop)

    # Registered after multiprocessing's own exit handler (the workers exist),
    # so it runs before that handler waits for them.
    atexit.register(stop)
    original_close = inner.close

    def close(self: Any) -> None:
        try:
            original_close()
        finally:
            stop()

    inner.close = types.MethodType(close, inner)


def _stop_workers(procs: List[Any], pipes: List[Any]) -> None:
    for proc, pipe in zip(procs, pipes):
        if proc.is_alive():
            try:
                pipe.send("terminate")
            except (OSError, ValueError):
                pass
    for proc in procs:
        proc.join(5)
    for proc, pipe in zip(procs, pipes):
        if proc.is_alive():
            proc.kill()
            proc.join(5)
        try:
            pipe.close()
        except OSError:
            pass


def _close_quietly(inner: Any) -> None:
    try:
        inner.close()
    except Exception:
        pass
    if _is_proc(inner):
        _stop_workers(list(inner.procs), list(inner.pipes))
