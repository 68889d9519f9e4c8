"""A Stable-Baselines3 ``VecEnv`` of module slots (see :mod:`modlearn.vector`).

Importing this module imports Stable-Baselines3 (and so torch); the rest of
the package needs neither. ::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from modlearn.sb3 import ModuleVecEnv

    env = VecMonitor(ModuleVecEnv(1024, reward="global", observation_format="digits"))
    model = PPO("MlpPolicy", env, n_steps=50, batch_size=4096, seed=1)   # seeds world i with 1 + i
    model.learn(2_000_000)

Each SB3 step is one turn of every world (decision timing ``turn-start``),
``num_envs = num_worlds * N`` slots sharing the policy. ``dones`` are True
for every slot of a world on its last turn; ``infos[k]`` then holds
``"terminal_observation"`` and ``"TimeLimit.truncated"`` (False by default:
the episode's ``T`` turns are the whole task, the reward ``R`` is defined at
``T``, so there is nothing to bootstrap; ``bootstrap_truncation=True`` sets it,
and SB3 then evaluates the value net once per ended slot, which is slow).
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError(
        "modlearn.sb3 needs Stable-Baselines3 (and torch): pip install stable-baselines3"
    ) from e

from .vector import ModuleSlots

__all__ = ["ModuleVecEnv"]


class ModuleVecEnv(VecEnv):
    """``num_worlds`` modlearn worlds as ``num_worlds * N`` SB3 environments.

    Keys: ``reward`` (``"global"``, ``"team"``, ``"local"``; see
    :mod:`modlearn.vector`), ``observation_format`` (``"index"`` or
    ``"digits"``; the digits are one-hot encoded by SB3 as 8 x 2 inputs
    instead of 256, which makes the policy's first layer 16 times cheaper),
    ``seed`` (world ``i`` gets ``seed + i``; ``VecEnv.seed(s)``, which
    ``PPO(seed=s)`` calls, re-seeds at the next reset), ``threads`` (step
    large batches on all cores) and the world keys (``modules``, ``turns``,
    ``motion``, ...).
    """

    def __init__(
        self,
        num_worlds: int = 1024,
        *,
        reward: str = "global",
        observation_format: str = "index",
        seed: int = 1,
        threads: bool = False,
        bootstrap_truncation: bool = False,
        **config: Any,
    ) -> None:
        self.slots = ModuleSlots(
            num_worlds, reward=reward, observation_format=observation_format, seed=seed, threads=threads, **config
        )
        self.render_mode = None
        self.bootstrap_truncation = bool(bootstrap_truncation)
        self.num_worlds = self.slots.num_worlds
        self.num_modules = self.slots.num_modules
        super().__init__(self.slots.num_envs, self.slots.single_observation_space, self.slots.single_action_space)
        self._actions: Optional[np.ndarray] = None

    def reset(self) -> np.ndarray:
        seed = self._seeds[0]
        obs = self.slots.reset(seed)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        obs, rewards, dones, final = self.slots.step(self._actions)
        self._actions = None
        slot_dones = np.repeat(dones, self.num_modules)
        infos: List[dict] = [{} for _ in range(self.num_envs)]
        if final is not None:
            trunc = self.bootstrap_truncation
            for k in np.flatnonzero(slot_dones):
                infos[k] = {"terminal_observation": final[k], "TimeLimit.truncated": trunc}
        return obs, rewards, slot_dones, infos

    def close(self) -> None:
        """Nothing to release."""

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> List[Any]:
        value = getattr(self, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"the module slots share one world set: cannot set {attr_name!r} per slot")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> List[Any]:
        method = getattr(self, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> List[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        return [None for _ in range(self.num_envs)]

    def episode_returns(self) -> np.ndarray:
        """Each world's last finished episode's ``R`` (NaN before one)."""
        return self.slots.episode_returns()
