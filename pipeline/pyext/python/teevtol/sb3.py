"""Stable-Baselines3 on the batched Rust env, and the export of an SB3
policy to the project's ONNX contract (``teevtol eval`` runs it).

- :class:`UrbanWindSB3VecEnv`: an SB3 ``VecEnv`` over ``teevtol.BatchEnv``
  (same-step auto-reset, ``terminal_observation`` and ``TimeLimit.truncated``
  in the infos of the envs that ended, ``episode`` ``{"r", "l"}`` and
  ``is_success`` for SB3's logger) with ``action_masks()`` for sb3-contrib's
  ``MaskablePPO``.
- :func:`export_onnx`: ``obs`` float32 [N, 22] raw → ``logits`` [N, 27] +
  ``value`` [N, 1], with a ``VecNormalize``'s observation statistics folded
  into the graph, through torch's current (dynamo) exporter.

Needs ``stable-baselines3`` (and ``sb3-contrib`` for ``MaskablePPO``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from . import _teevtol
from .envs import _CurriculumView, _spaces, _with_max_steps, _world
from .onnx_file import write_policy_model

_SUCCESS = _teevtol.TERMINATION_NAMES.index("success")


class UrbanWindSB3VecEnv(_CurriculumView, VecEnv):
    """``num_envs`` Rust envs as one SB3 ``VecEnv`` (stepped in Rust, GIL released).

    Arguments as ``teevtol.UrbanWindVectorEnv`` (``world=`` or ``wind=``/``od=``).
    """

    def __init__(self, world=None, num_envs=64, strategy="all", seed=0, config=None, *,
                 max_episode_steps=None, wind=None, od=None):
        self.world = _world(world, wind, od, config)
        self._env = _teevtol.BatchEnv(self.world, int(num_envs), seed=seed, strategy=strategy,
                                      config=_with_max_steps(config, max_episode_steps), autoreset="same_step")
        self._seed = seed
        obs_space, act_space = _spaces(self.world)
        self.render_mode = None
        super().__init__(self._env.num_envs, obs_space, act_space)
        self._final_obs = self._env.final_obs()
        self._episode = self._env.episode_info(copy=False)
        self._actions = None

    def reset(self):
        seed = self._seeds[0]
        self._reset_seeds()
        return self._env.reset(seed)

    def step_async(self, actions):
        self._actions = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self):
        obs, rew, term, trunc, n_done = self._env.step(self._actions)
        dones = term | trunc
        # SB3's API: one dict per env; empty ones are cheap and shared
        # nowhere (SB3 wrappers write into them).
        infos = [{} for _ in range(self.num_envs)]
        if n_done:
            ep = self._episode
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": self._final_obs[i].copy(),
                    "TimeLimit.truncated": bool(trunc[i] and not term[i]),
                    "episode": {"r": float(ep["return"][i]), "l": int(ep["steps"][i])},
                    "is_success": bool(ep["cause"][i] == _SUCCESS),
                    "cause": _teevtol.TERMINATION_NAMES[ep["cause"][i]],
                }
        return obs, rew, dones, infos

    def action_masks(self):
        """Legal actions of every env's current cell, bool [N, 27]."""
        return self._env.action_masks()

    def close(self):
        pass

    # SB3 reaches per-env attributes through these; every env shares this object's.

    def get_attr(self, attr_name, indices=None):
        value = getattr(self, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        if method_name == "action_masks":  # MaskablePPO stacks one row per env
            return list(self.action_masks()[list(self._get_indices(indices))])
        out = getattr(self, method_name)(*method_args, **method_kwargs)
        return [out for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]


class UrbanWindFeatures(BaseFeaturesExtractor):
    """Features for the raw observation: every entry scaled to [0, 1] by the
    observation space's bounds, plus the destination relative to the cell
    (in cells, scaled by the grid size, and its sign). Part of the policy, so
    the ONNX export carries it: pass ``policy_kwargs={"features_extractor_class":
    UrbanWindFeatures}`` and leave ``VecNormalize(norm_obs=False)``."""

    def __init__(self, observation_space):
        import torch

        # The layout's named ranges (flight::obs), never offsets spelled here.
        cell, dest = _teevtol.OBS_SLICES["cell"], _teevtol.OBS_SLICES["dest"]
        super().__init__(observation_space, features_dim=observation_space.shape[0] + 2 * (cell.stop - cell.start))
        low, high = observation_space.low.astype(np.float64), observation_space.high.astype(np.float64)
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        self.register_buffer("low", torch.as_tensor(np.where(finite, low, 0.0), dtype=torch.float32))
        self.register_buffer("inv_span", torch.as_tensor(np.where(finite, 1.0 / np.where(finite, high - low, 1.0), 1.0),
                                                         dtype=torch.float32))
        self.register_buffer("cell_span", torch.as_tensor(high[cell] - low[cell] + 1.0, dtype=torch.float32))
        self.cell, self.dest = cell, dest

    def forward(self, obs):
        import torch

        delta = obs[:, self.dest] - obs[:, self.cell]
        return torch.cat([(obs - self.low) * self.inv_span, delta / self.cell_span, torch.sign(delta)], dim=1)


def _policy_module(policy, vec_normalize: VecNormalize | None):
    import torch

    class Exported(torch.nn.Module):
        """Raw obs → (normalised as VecNormalize did) → SB3 actor logits and critic value."""

        def __init__(self):
            super().__init__()
            self.policy = policy
            if vec_normalize is not None and vec_normalize.norm_obs:
                rms = vec_normalize.obs_rms
                mean, var = rms.mean, rms.var
                eps, clip = vec_normalize.epsilon, vec_normalize.clip_obs
            else:
                n = policy.observation_space.shape[0]
                mean, var, eps, clip = np.zeros(n), np.ones(n) - 1e-8, 1e-8, np.inf
            self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
            self.register_buffer("inv_std", torch.as_tensor(1.0 / np.sqrt(var + eps), dtype=torch.float32))
            self.clip = float(clip)

        def forward(self, obs):
            x = (obs - self.mean) * self.inv_std
            if np.isfinite(self.clip):
                x = torch.clamp(x, -self.clip, self.clip)
            features = self.policy.extract_features(x)
            pi, vf = features if isinstance(features, tuple) else (features, features)
            logits = self.policy.action_net(self.policy.mlp_extractor.forward_actor(pi))
            value = self.policy.value_net(self.policy.mlp_extractor.forward_critic(vf))
            return logits, value

    return Exported().eval()


def export_onnx(model, path, *, vec_normalize: VecNormalize | None = None, strategy: str = "all",
                train_fields=(), metadata: dict | None = None) -> Path:
    """Writes ``model``'s policy (an SB3 ``PPO``/``MaskablePPO`` with a
    ``Discrete(27)`` action space) to ``path`` in the project's contract,
    atomically, and returns the path. The dynamo exporter never sees
    ``torch.distributions`` (logits come from the actor head directly)."""
    import torch

    path = Path(path)
    module = _policy_module(model.policy, vec_normalize).to("cpu")
    width = int(model.observation_space.shape[0])
    version = _teevtol.obs_version_of_width(width)
    dummy = torch.zeros(2, width, dtype=torch.float32)
    batch = torch.export.Dim("N", min=1)
    program = torch.onnx.export(module, (dummy,), None, input_names=["obs"], output_names=["logits", "value"],
                                dynamic_shapes=({0: batch},), dynamo=True, verbose=False)
    proto = program.model_proto
    meta = {"teevtol.obs_version": str(version), "teevtol.strategy": strategy,
            "teevtol.train_fields": ",".join(train_fields), "teevtol.trainer": "stable-baselines3",
            **(metadata or {})}
    return write_policy_model(proto, path, meta)


# The recipe measured on near pairs (pipeline/tests/test_env_sb3.py): small
# minibatches and 10 epochs (many updates per sample), masked actions, the
# scaling + relative features above inside the policy, rewards normalised
# by VecNormalize (observations not: the extractor does it, so the export
# needs nothing else).
RECIPE = {
    "n_steps": 32,
    "batch_size": 64,
    "n_epochs": 10,
    "learning_rate": 1e-3,
    "gamma": 0.99,
    "ent_coef": 0.0,
    "policy_kwargs": {"features_extractor_class": UrbanWindFeatures},
}


def recipe_env(world=None, num_envs=16, strategy="energy", seed=0, config=None, *, max_episode_steps=40,
               wind=None, od=None):
    """The recipe's env: :class:`UrbanWindSB3VecEnv` under ``VecNormalize``
    (rewards only)."""
    base = UrbanWindSB3VecEnv(world, num_envs, strategy, seed, config, max_episode_steps=max_episode_steps,
                              wind=wind, od=od)
    return VecNormalize(base, norm_obs=False, norm_reward=True, gamma=RECIPE["gamma"])


def maskable_ppo(env, seed=0, **overrides):
    """sb3-contrib ``MaskablePPO`` with :data:`RECIPE`'s settings (``overrides`` win)."""
    from sb3_contrib import MaskablePPO

    return MaskablePPO("MlpPolicy", env, seed=seed, device="cpu", **{**RECIPE, **overrides})
