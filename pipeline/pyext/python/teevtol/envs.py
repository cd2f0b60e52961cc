"""Gymnasium adapters over the Rust envs: ``UrbanWindEnv`` (single, the
registered ``teevtol/UrbanWind-v0``) and ``UrbanWindVectorEnv`` (batched,
same-step auto-reset, or evaluation mode over explicit cases)."""

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _teevtol


def _spaces(world):
    obs = gym.spaces.Box(world.obs_low, world.obs_high, shape=(_teevtol.OBS_DIM,), dtype=np.float32)
    return obs, gym.spaces.Discrete(_teevtol.N_ACTIONS)


class _CurriculumView:
    """Curriculum stage and rolling success rate of the wrapped Rust env
    (`self._env`), shared by the single and the vector env."""

    @property
    def stage(self):
        return self._env.stage

    @stage.setter
    def stage(self, value):
        self._env.stage = int(value)

    @property
    def success_rate(self):
        return self._env.success_rate


class UrbanWindEnv(_CurriculumView, gym.Env):
    """One eVTOL episode over a ``teevtol.World`` (Rust ``FlightEnv``)."""

    metadata = {"render_modes": []}

    def __init__(self, world, strategy="all", config=None, seed=0):
        super().__init__()
        self.world = world
        self.strategy = strategy
        self._env = _teevtol.FlightEnv(world, seed=seed, strategy=strategy, config=config)
        self.observation_space, self.action_space = _spaces(world)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = options or {}
        if "origin" in options:
            obs = self._env.reset_to(int(options.get("field", 0)), tuple(options["origin"]), tuple(options["dest"]))
        else:
            obs = self._env.reset(seed)
        return obs, {}

    def reset_to(self, field, origin, dest):
        """Starts an explicit pair on ``field`` (no shaping); returns the observation."""
        return self._env.reset_to(int(field), tuple(origin), tuple(dest))

    def step(self, action):
        obs, reward, terminated, truncated, info = self._env.step(int(action))
        return obs, float(reward), bool(terminated), bool(truncated), info

    def path(self):
        """Path of the current episode: cells [M+1, 3], energy_j [M], time_s [M], totals."""
        return self._env.path()

    def action_masks(self):
        """Legal actions from the current cell, bool [27] (MaskablePPO's method)."""
        return self._env.action_masks()


class UrbanWindVectorEnv(_CurriculumView, VectorEnv):
    """``num_envs`` Rust envs stepped in parallel with the GIL released.

    Auto-reset happens in the same step (``AutoresetMode.SAME_STEP``): the
    returned observation of an env that ended starts its next episode and
    ``info["final_obs"]`` holds its last one where ``info["_final_obs"]``.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, world, num_envs=1024, strategy="all", seed=0, config=None, _raw=None):
        self.world = world
        self.strategy = strategy
        self._env = _raw if _raw is not None else _teevtol.BatchEnv(
            world, int(num_envs), seed=seed, strategy=strategy, config=config
        )
        self.num_envs = self._env.num_envs
        self.single_observation_space, self.single_action_space = _spaces(world)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @classmethod
    def evaluation(cls, world, cases, strategy="all", config=None):
        """One env per case ``(field, origin, dest)``; no auto-reset; paths recorded."""
        cases = [(int(f), tuple(int(x) for x in o), tuple(int(x) for x in d)) for f, o, d in cases]
        raw = _teevtol.BatchEnv.evaluation(world, cases, strategy=strategy, config=config)
        return cls(world, strategy=strategy, _raw=raw)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        return self._env.reset(seed), {}

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)
        obs, rew, term, trunc, n_done = self._env.step(actions)
        info = {}
        if n_done:
            done = term | trunc
            info["final_obs"] = self._env.final_obs()
            info["_final_obs"] = done
            info["episode"] = self._env.episode_info()
            info["_episode"] = done
        return obs, rew, term, trunc, info

    def action_masks(self):
        """Legal actions from every env's current cell (after auto-reset: the
        new origin), bool [N, 27] (MaskablePPO's method)."""
        return self._env.action_masks()

    # Evaluation mode ---------------------------------------------------------

    @property
    def finished(self):
        return self._env.finished

    @property
    def all_finished(self):
        return self._env.all_finished

    def paths(self):
        return self._env.paths()

    def episode_info(self):
        return self._env.episode_info()

    # Curriculum and statistics (stage, success_rate: _CurriculumView) --------

    @property
    def promotions(self):
        return self._env.promotions

    @property
    def cause_counts(self):
        return self._env.cause_counts

    def best_cost(self, field, pair_id):
        return self._env.best_cost(int(field), int(pair_id))
