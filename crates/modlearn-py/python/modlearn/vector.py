"""Vector adapters of :class:`modlearn.VecEnv` for deep-RL libraries.

One **agent slot per module**: ``num_worlds`` worlds of ``N`` modules are
``num_worlds * N`` environments to the learning library, all sharing one
policy (parameter sharing, as the modules are identical). Each library step
is one turn of every world under decision timing ``turn-start`` (the
Parallel environment's: every module chooses from the observation at the
turn's start, then the moves execute in the turn's order), stepped in Rust
with the GIL released. Slot ``i * N + m`` is module ``m`` of world ``i``;
world ``i`` is seeded ``seed + i`` and equals ``parallel_env(seed=seed + i)``
under the same actions.

- :class:`ModuleVectorEnv` -- a Gymnasium ``VectorEnv`` (Gymnasium >= 1.0,
  same-step autoreset), for CleanRL-style loops and other libraries;
- :class:`modlearn.sb3.ModuleVecEnv` -- a Stable-Baselines3 ``VecEnv``
  (imports SB3, and so torch, only when that module is imported).

Rewards (``reward=``): ``"global"`` (default) -- zero, then the episode's
``R = X(T) - X(0)`` to every module in the last turn (what GAPS learns from);
``"team"`` -- every turn, the turn's change of the centre of mass ``X`` to
every module (the same total ``R``, spread over the turns); ``"local"`` --
each module's own ``x`` change this turn (DGAPS's signal).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium.spaces import Discrete, MultiDiscrete

from . import _config
from ._modlearn import VecEnvCore

__all__ = ["ModuleSlots", "ModuleVectorEnv", "REWARDS"]

#: The reward modes of the adapters.
REWARDS = ("global", "team", "local")


class ModuleSlots:
    """The engine behind the adapters: worlds in parallel mode, flattened into
    one slot per module. ``reset`` and ``step`` return flat numpy arrays."""

    def __init__(
        self,
        num_worlds: int = 1024,
        *,
        reward: str = "global",
        observation_format: str = "index",
        seed: int = 1,
        threads: bool = False,
        **config: Any,
    ) -> None:
        _config.check_keys(config, _config.WORLD_KEYS, "vector adapter")
        if config.get("timing", "turn-start") != "turn-start":
            raise ValueError(
                f"the vector adapters step whole turns, decision timing turn-start, not {config['timing']!r}"
            )
        config.pop("timing", None)
        self.reward = _config.choice("reward", reward, REWARDS)
        self.observation_format = _config.choice("observation_format", observation_format, ("index", "digits"))
        self.threads = _config.optional_bool("threads", threads)
        self._world = _config.world_of(config)
        self._num_worlds = _config.as_uint("num_worlds", num_worlds)
        self._core = self._make(_config.as_uint("seed", seed))
        self.num_worlds = self._core.num_envs
        self.num_modules = n = self._core.n
        self.num_envs = self.num_worlds * n
        self.turns = self._core.turns
        size = self._core.observation_size
        if self.observation_format == "index":
            self.single_observation_space: gymnasium.Space = Discrete(size)
        else:
            self.single_observation_space = MultiDiscrete([2 if size == 256 else 3] * 8)
        self.single_action_space = Discrete(9)
        self._shape = (self.num_worlds, n)

    def _make(self, seed: int) -> VecEnvCore:
        return VecEnvCore(
            self._num_worlds,
            seed=seed,
            parallel=True,
            digits=self.observation_format == "digits",
            global_reward=self.reward == "global",
            threads=self.threads,
            world=self._world,
        )

    def _flat(self, obs: np.ndarray) -> np.ndarray:
        return obs.reshape((self.num_envs,) + obs.shape[2:])

    def reset(self, seed: Optional[int] = None) -> np.ndarray:
        """Starts every world (re-seeded with ``seed + i`` if given)."""
        if seed is not None:
            self._core = self._make(_config.as_uint("seed", seed))
        return self._flat(self._core.reset())

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Optional[np.ndarray]]:
        """One turn of every world. ``actions``: one per slot. Returns the flat
        observations, float32 rewards, the per-world ``dones`` (shape
        ``(num_worlds,)``) and, when some world ended, the flat observations it
        ended on (else ``None``); ended worlds have already restarted."""
        acts = np.asarray(actions)
        if acts.dtype != np.int64:
            if acts.dtype.kind not in "iu":
                raise TypeError(f"actions must be integers 0-8, not an array of {acts.dtype}")
            acts = acts.astype(np.int64)
        if acts.size != self.num_envs:
            raise ValueError(f"expected {self.num_envs} actions (one per module slot), got {acts.size}")
        acts = np.ascontiguousarray(acts.reshape(self._shape))
        obs, rewards, dones, final = self._core.step_turn_final(acts)
        if self.reward == "team":
            rewards = np.repeat(rewards.mean(axis=1, keepdims=True), self.num_modules, axis=1)
        rewards = rewards.reshape(self.num_envs).astype(np.float32)
        return self._flat(obs), rewards, dones, (self._flat(final) if dones.any() else None)

    def episode_returns(self) -> np.ndarray:
        """Each world's last finished episode's global reward ``R`` (NaN before one)."""
        return self._core.episode_returns()

    def episode_counts(self) -> np.ndarray:
        """How many episodes each world has finished."""
        return self._core.episode_counts()


class ModuleVectorEnv(gymnasium.vector.VectorEnv):
    """A Gymnasium ``VectorEnv`` of module slots (see the module doc).

    ``num_envs = num_worlds * N``; ``single_observation_space`` is
    ``Discrete(256)`` (``Discrete(6561)`` ternary) or, with
    ``observation_format="digits"``, ``MultiDiscrete([2 or 3] * 8)``;
    ``single_action_space`` is ``Discrete(9)``. Episodes end after ``T`` turns
    as a truncation (``terminations`` are always False). Autoreset is
    same-step: on the step that ends a world, ``obs`` is already its next
    episode's and ``infos["final_obs"]`` (mask ``infos["_final_obs"]``) holds
    the observations it ended on. ``infos["episode_return"]`` (mask
    ``"_episode_return"``) gives each ended slot's world reward ``R``.
    """

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_worlds: int = 1024,
        *,
        reward: str = "global",
        observation_format: str = "index",
        seed: int = 1,
        threads: bool = False,
        **config: Any,
    ) -> None:
        self.slots = ModuleSlots(
            num_worlds, reward=reward, observation_format=observation_format, seed=seed, threads=threads, **config
        )
        s = self.slots
        self.num_envs = s.num_envs
        self.num_worlds = s.num_worlds
        self.num_modules = s.num_modules
        self.single_observation_space = s.single_observation_space
        self.single_action_space = s.single_action_space
        self.observation_space = gymnasium.vector.utils.batch_space(s.single_observation_space, s.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(s.single_action_space, s.num_envs)
        self.render_mode = None
        self._false = np.zeros(s.num_envs, dtype=bool)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """``(obs, {})``; ``seed`` re-seeds world ``i`` with ``seed + i``."""
        return self.slots.reset(seed), {}

    def step(self, actions: Any):
        """``(obs, rewards, terminations, truncations, infos)`` for one turn."""
        obs, rewards, dones, final = self.slots.step(actions)
        n = self.num_modules
        truncs = np.repeat(dones, n)
        infos: Dict[str, Any] = {}
        if final is not None:
            fo = np.full(self.num_envs, None, dtype=object)
            idx = np.flatnonzero(truncs)
            for i in idx:
                fo[i] = final[i]
            infos["final_obs"] = fo
            infos["_final_obs"] = truncs
            infos["final_info"] = {}
            infos["_final_info"] = truncs
            infos["episode_return"] = np.repeat(self.slots.episode_returns(), n)
            infos["_episode_return"] = truncs
        return obs, rewards, self._false.copy(), truncs, infos

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release."""

    def episode_returns(self) -> np.ndarray:
        """Each world's last finished episode's ``R`` (NaN before one)."""
        return self.slots.episode_returns()

