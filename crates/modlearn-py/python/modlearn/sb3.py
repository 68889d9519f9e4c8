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
    import torch as th
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError(
        "modlearn.sb3 needs Stable-Baselines3 (and torch): pip install stable-baselines3"
    ) from e

from .vector import ModuleSlots

__all__ = ["ModuleVecEnv", "DistinctObsPolicy"]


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


class DistinctObsPolicy(ActorCriticPolicy):
    """SB3's ``MlpPolicy`` (same networks, same parameters, same function),
    evaluated once per *distinct* observation of a batch.

    A module sees one of 256 (binary) or 6,561 (ternary) observations, so a
    batch of thousands of slots holds a few hundred distinct ones: the policy
    and value networks run on those rows only and the results are gathered
    back per slot (gradients flow through the gather, so training computes the
    same loss and gradients, up to floating-point summation order). Sampling
    in rollouts draws each slot's action by inverse CDF from the gathered
    probabilities with torch's generator (seeded by ``PPO(seed=...)``),
    instead of ``torch.multinomial``. For ``Discrete`` and ``MultiDiscrete``
    observations and a ``Discrete`` action space (modlearn's); use it as
    ``PPO(DistinctObsPolicy, env, ...)``.
    """

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, *args: Any, **kwargs: Any) -> None:
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError("DistinctObsPolicy needs a Discrete action space")
        if isinstance(observation_space, spaces.Discrete):
            radix = None
        elif isinstance(observation_space, spaces.MultiDiscrete) and observation_space.nvec.ndim == 1:
            nvec = observation_space.nvec.astype(np.int64)
            radix = np.concatenate([[1], np.cumprod(nvec[:-1])])
        else:
            raise TypeError("DistinctObsPolicy needs a Discrete or a 1-D MultiDiscrete observation space")
        super().__init__(observation_space, action_space, *args, **kwargs)
        self._radix = None if radix is None else th.as_tensor(radix, dtype=th.long)

    def _distinct(self, obs: th.Tensor):
        """The distinct observations of a batch and each row's index among them."""
        n = obs.shape[0]
        flat = obs.reshape(n, -1).long()
        keys = flat[:, 0] if self._radix is None else (flat * self._radix.to(flat.device)).sum(1)
        uniq, inverse = th.unique(keys, return_inverse=True)
        first = th.empty(uniq.shape[0], dtype=th.long, device=obs.device)
        first.scatter_(0, inverse, th.arange(n, device=obs.device))
        return obs[first], inverse

    def _heads(self, obs: th.Tensor, actor: bool = True, critic: bool = True):
        rows, inverse = self._distinct(obs)
        features = self.extract_features(rows)
        if self.share_features_extractor:
            latent_pi, latent_vf = self.mlp_extractor(features)
        else:
            pi_features, vf_features = features
            latent_pi = self.mlp_extractor.forward_actor(pi_features) if actor else None
            latent_vf = self.mlp_extractor.forward_critic(vf_features) if critic else None
        logits = self.action_net(latent_pi) if actor else None
        values = self.value_net(latent_vf) if critic else None
        return logits, values, inverse

    def forward(self, obs: th.Tensor, deterministic: bool = False):
        logits, values, inverse = self._heads(obs)
        log_p = th.log_softmax(logits, dim=1)
        if deterministic:
            actions = th.argmax(log_p, dim=1)[inverse]
        else:
            cdf = th.cumsum(log_p.exp(), dim=1)[inverse]
            u = th.rand((inverse.shape[0], 1), device=cdf.device) * cdf[:, -1:]
            actions = (cdf <= u).sum(dim=1).clamp_(max=cdf.shape[1] - 1)
        log_prob = log_p[inverse, actions]
        return actions.reshape((-1, *self.action_space.shape)), values[inverse], log_prob

    def evaluate_actions(self, obs: th.Tensor, actions: th.Tensor):
        logits, values, inverse = self._heads(obs)
        log_p = th.log_softmax(logits, dim=1)
        entropy = -(log_p.exp() * log_p).sum(dim=1)
        return values[inverse], log_p[inverse, actions.long().reshape(-1)], entropy[inverse]

    def get_distribution(self, obs: th.Tensor):
        logits, _, inverse = self._heads(obs, critic=False)
        return self.action_dist.proba_distribution(action_logits=logits[inverse])

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        _, values, inverse = self._heads(obs, actor=False)
        return values[inverse]
