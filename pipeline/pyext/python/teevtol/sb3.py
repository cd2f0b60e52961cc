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

import os
import tempfile
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from . import _teevtol
from .envs import _spaces, _with_max_steps, _world

_SUCCESS = _teevtol.TERMINATION_NAMES.index("success")


class UrbanWindSB3VecEnv(VecEnv):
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

    @property
    def stage(self):
        return self._env.stage

    @stage.setter
    def stage(self, value):
        self._env.stage = int(value)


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
    import onnx
    import torch

    path = Path(path)
    module = _policy_module(model.policy, vec_normalize).to("cpu")
    dummy = torch.zeros(2, _teevtol.OBS_DIM, dtype=torch.float32)
    batch = torch.export.Dim("N", min=1)
    program = torch.onnx.export(module, (dummy,), None, input_names=["obs"], output_names=["logits", "value"],
                                dynamic_shapes=({0: batch},), dynamo=True, verbose=False)
    proto = program.model_proto
    meta = {"teevtol.obs_version": str(_teevtol.OBS_VERSION), "teevtol.strategy": strategy,
            "teevtol.train_fields": ",".join(train_fields), "teevtol.trainer": "stable-baselines3",
            **(metadata or {})}
    del proto.metadata_props[:]
    for k, v in sorted(meta.items()):
        e = proto.metadata_props.add()
        e.key, e.value = k, str(v)
    onnx.checker.check_model(proto)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(proto.SerializeToString())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
