"""Gymnasium adapters over the Rust envs: ``UrbanWindEnv`` (single, the
registered ``teevtol/UrbanWind-v0``) and ``UrbanWindVectorEnv`` (batched,
``gym.make_vec``'s fast path; or evaluation mode over explicit cases).

Both take ``world=`` (a ``teevtol.World``) or build one from ``wind=`` /
``od=`` (paths, names, or None for the shipped assets; see
``teevtol.worlds``), so the env's arguments pickle as paths when
``AsyncVectorEnv`` sends them to a worker (a ``World`` pickles as its recipe).
"""

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _teevtol
from .worlds import load_config, load_world

# Key of the per-env episode record in the vector env's info (not
# "episode": Gymnasium's RecordEpisodeStatistics writes that one).
INFO_KEY = "flight"

_MODES = {AutoresetMode.SAME_STEP: "same_step", AutoresetMode.NEXT_STEP: "next_step"}


def _spaces(world, obs_version=_teevtol.OBS_VERSION):
    """Observation and action spaces of layout ``obs_version`` (the env's ``env.obs_version``)."""
    low, high = world.obs_bounds(obs_version)
    obs = gym.spaces.Box(low, high, shape=(_teevtol.OBS_DIMS[obs_version],), dtype=np.float32)
    return obs, gym.spaces.Discrete(_teevtol.N_ACTIONS)


def _world(world, wind, od, config):
    if world is not None:
        if wind is not None or od is not None:
            raise ValueError("pass either world= or wind=/od=, not both")
        return world
    return load_world(wind, od, config)


def _with_max_steps(config, max_episode_steps):
    """``config`` with ``env.max_steps`` set (``gym.make_vec``'s
    ``max_episode_steps``: the Rust env truncates, as TimeLimit would)."""
    if max_episode_steps is None:
        return config
    cfg = load_config(config)
    cfg["env"]["max_steps"] = int(max_episode_steps)
    return cfg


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

    def __init__(self, world=None, strategy="all", config=None, seed=0, *, wind=None, od=None):
        super().__init__()
        self.world = _world(world, wind, od, config)
        self.strategy = strategy
        self._env = _teevtol.FlightEnv(self.world, seed=seed, strategy=strategy, config=config)
        self.observation_space, self.action_space = _spaces(self.world, self._env.obs_version)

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

    ``autoreset_mode`` (declared in ``metadata``): ``NEXT_STEP`` (default,
    Gymnasium's, which its observation wrappers need): the step that ends an
    episode returns its last observation, the next step ignores that env's
    action and returns the first observation of the next episode with reward
    0 and both flags false. ``SAME_STEP``: the ending step already returns the
    next episode's first observation and ``info["final_obs"]`` holds the last
    one where ``info["_final_obs"]``.

    Steps write into arrays allocated once (no copies, no per-env Python
    objects): a returned array stays valid through the next step and is
    overwritten by the one after; copy what you keep longer.
    ``info["flight"]`` (mask ``info["_flight"]``, present when an episode
    ended): that env's episode record, arrays [N].
    """

    def __init__(self, world=None, num_envs=1024, strategy="all", seed=0, config=None, *,
                 autoreset_mode=AutoresetMode.NEXT_STEP, max_episode_steps=None, wind=None, od=None, _raw=None):
        self.world = _world(world, wind, od, config)
        self.strategy = strategy
        autoreset_mode = AutoresetMode(autoreset_mode)
        if autoreset_mode not in _MODES:
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP; got {autoreset_mode}")
        config = _with_max_steps(config, max_episode_steps)
        self._env = _raw if _raw is not None else _teevtol.BatchEnv(
            self.world, int(num_envs), seed=seed, strategy=strategy, config=config,
            autoreset=_MODES[autoreset_mode])
        self.metadata = {"autoreset_mode": autoreset_mode}
        self._same_step = autoreset_mode == AutoresetMode.SAME_STEP
        self.num_envs = self._env.num_envs
        self.render_mode = None
        self.single_observation_space, self.single_action_space = _spaces(self.world, self._env.obs_version)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        # The Rust env's reused arrays, fetched once.
        self._done = self._env.done_mask()
        self._final_obs = self._env.final_obs()
        self._episode = self._env.episode_info(copy=False)

    @classmethod
    def evaluation(cls, world, cases, strategy="all", config=None):
        """One env per case ``(field, origin, dest)``; no auto-reset; paths recorded."""
        cases = [(int(f), tuple(int(x) for x in o), tuple(int(x) for x in d)) for f, o, d in cases]
        raw = _teevtol.BatchEnv.evaluation(world, cases, strategy=strategy, config=config)
        # An evaluation env never restarts: after an end it stays frozen, as NEXT_STEP reads it.
        return cls(world, strategy=strategy, _raw=raw)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        return self._env.reset(seed), {}

    def step(self, actions):
        if not (isinstance(actions, np.ndarray) and actions.dtype == np.int64 and actions.ndim == 1):
            actions = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)
        obs, rew, term, trunc, n_done = self._env.step(actions)
        if not n_done:
            return obs, rew, term, trunc, {}
        info = {INFO_KEY: self._episode, "_" + INFO_KEY: self._done}
        if self._same_step:
            info["final_obs"] = self._final_obs
            info["_final_obs"] = self._done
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
        """Every env's most recent finished episode, arrays [N] (a snapshot)."""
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
