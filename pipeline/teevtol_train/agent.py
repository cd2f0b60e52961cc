"""The actor-critic of the paper (§III-A "RL algorithm") and its running statistics.

Kept apart from the training loop because the exporter, the evaluation and
the tests import it too. The observation normaliser is a module with buffers
so that ``torch.onnx.export`` puts it INSIDE the graph: the ONNX policy takes
the raw 22-float observation of DESIGN.md.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn
from torch.distributions import Categorical


class RunningMeanStd:
    """Parallel (Chan et al.) running mean/variance, as in gymnasium's wrappers."""

    def __init__(self, shape: tuple[int, ...] = (), epsilon: float = 1e-4):
        self.mean = np.zeros(shape, np.float64)
        self.var = np.ones(shape, np.float64)
        self.count = epsilon

    def update(self, x: np.ndarray) -> None:
        x = np.asarray(x, np.float64).reshape(-1, *self.mean.shape)
        if x.shape[0] == 0:
            return
        b_mean, b_var, b_count = x.mean(0), x.var(0), x.shape[0]
        delta = b_mean - self.mean
        tot = self.count + b_count
        self.mean = self.mean + delta * b_count / tot
        m2 = self.var * self.count + b_var * b_count + delta**2 * self.count * b_count / tot
        self.var = m2 / tot
        self.count = tot

    def state_dict(self) -> dict:
        return {"mean": self.mean, "var": self.var, "count": self.count}

    def load_state_dict(self, d: dict) -> None:
        self.mean, self.var, self.count = np.asarray(d["mean"]), np.asarray(d["var"]), float(d["count"])


class RewardScaler:
    """Divides each reward by the running std of the discounted return (paper §III-A).

    One discounted-return accumulator per env, reset when its episode ends;
    the mean is not subtracted (that would change the sign of rewards).
    """

    def __init__(self, num_envs: int, gamma: float, epsilon: float = 1e-8):
        self.ret = np.zeros(num_envs, np.float64)
        self.rms = RunningMeanStd(())
        self.gamma = gamma
        self.epsilon = epsilon

    def __call__(self, reward: np.ndarray, done: np.ndarray) -> np.ndarray:
        self.ret = self.ret * self.gamma + reward
        self.rms.update(self.ret)
        scaled = reward / np.sqrt(self.rms.var + self.epsilon)
        self.ret[done] = 0.0
        return scaled

    def state_dict(self) -> dict:
        return {"ret": self.ret, "rms": self.rms.state_dict()}

    def load_state_dict(self, d: dict) -> None:
        self.ret = np.asarray(d["ret"])
        self.rms.load_state_dict(d["rms"])


class ObsNorm(nn.Module):
    """(obs − mean) / std, clipped, with the statistics as buffers (exported in the graph)."""

    def __init__(self, dim: int, clip: float = 10.0):
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("inv_std", torch.ones(dim))
        self.clip = clip

    def set_stats(self, rms: RunningMeanStd) -> None:
        self.mean.copy_(torch.as_tensor(rms.mean, dtype=torch.float32))
        # A constant feature (variance 0) must not blow up: floor the std at 1e-3
        # of its own unit.
        std = np.sqrt(np.maximum(rms.var, 1e-6))
        self.inv_std.copy_(torch.as_tensor(1.0 / std, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.clamp((obs - self.mean) * self.inv_std, -self.clip, self.clip)


def layer_init(layer: nn.Linear, std: float = np.sqrt(2), bias: float = 0.0) -> nn.Linear:
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias)
    return layer


def mlp(
    inp: int, hidden: int, out: int, out_std: float, *, layer_norm: bool, batch_norm: bool, dropout: float
) -> nn.Sequential:
    """Two hidden tanh layers; LayerNorm after the first linear, BatchNorm after the second.

    Both normalisations are in the paper; putting them in different layers keeps
    each one cheap and avoids stacking two normalisers on the same activations.
    """
    layers: list[nn.Module] = [layer_init(nn.Linear(inp, hidden))]
    if layer_norm:
        layers.append(nn.LayerNorm(hidden))
    layers.append(nn.Tanh())
    if dropout > 0:
        layers.append(nn.Dropout(dropout))
    layers.append(layer_init(nn.Linear(hidden, hidden)))
    if batch_norm:
        layers.append(nn.BatchNorm1d(hidden))
    layers.append(nn.Tanh())
    if dropout > 0:
        layers.append(nn.Dropout(dropout))
    layers.append(layer_init(nn.Linear(hidden, out), std=out_std))
    return nn.Sequential(*layers)


# Logit of an illegal action (sb3-contrib's MaskableCategorical uses the same):
# exp(-1e8) is 0 in float32, and unlike -inf it keeps p·log p finite in the entropy.
MASKED_LOGIT = -1e8


def mask_logits(logits: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    """Illegal actions (``mask`` False) get ``MASKED_LOGIT``; ``None`` leaves the logits as they are."""
    return logits if mask is None else logits.masked_fill(~mask, MASKED_LOGIT)


def obs_columns(obs_dim: int | None = None) -> tuple:
    """Slices of the current cell and the destination cell in the raw observation: the named
    ranges the bindings publish from ``flight::obs`` (``teevtol.OBS_SLICES``), so no offset is
    spelled here. For layout 2's width also the move energy and legality slices and the action
    offsets, for layout 3's also the look-ahead energies, for layout 4's also the profile energies
    (the :class:`RelFeatures` arguments)."""
    import teevtol

    cols = (teevtol.OBS_SLICES["cell"], teevtol.OBS_SLICES["dest"])
    version = teevtol.obs_version_of_width(obs_dim) if obs_dim is not None else 1
    if version >= 2:
        cols += (teevtol.OBS_SLICES["move_energy"], teevtol.OBS_SLICES["move_legal"], teevtol.ACTION_OFFSETS)
    if version >= 3:
        cols += (teevtol.OBS_SLICES["ray_energy"],)
    if version >= 4:
        cols += (teevtol.OBS_SLICES["profile_energy"],)
    return cols


def reversal_columns(obs_dim: int) -> tuple:
    """:class:`NoReversal`'s arguments for a layout of width ``obs_dim`` (>= 2: the previous move)."""
    import teevtol

    if teevtol.obs_version_of_width(obs_dim) < 2:
        raise ValueError(f"no_reversal needs the previous move (observation layout >= 2), not width {obs_dim}")
    return teevtol.OBS_SLICES["last_move"], teevtol.ACTION_OFFSETS, teevtol.STAY_ACTION


class RelFeatures(nn.Module):
    """Raw observation → [raw, dest − cell, |dest − cell|, (dest − cell)/|dest − cell|] (+7 columns);
    for observation layout 2 (``move_energy`` given) also, per action a, the progress it makes
    (|dest − cell| − |dest − cell − offset_a|, cells) and its energy above the cheapest legal move
    (kJ) (+54 columns); for layout 3 (``ray_energy`` given) also each look-ahead energy above the
    cheapest legal move (+81 columns); for layout 4 (``profile_energy`` given) also each profile
    energy above it (+80 columns).

    The observation carries absolute cell and destination indices, so without
    this a network must learn the relative vector for every pair; computed
    here it is part of the exported graph and the ONNX input stays the raw
    observation. Layout 2 shows each move's energy; what decides a move is
    energy per progress, which is this layer's work rather than the network's.
    """

    EXTRA = 7

    def __init__(self, cell: slice, dest: slice, move_energy: slice | None = None,
                 move_legal: slice | None = None, offsets: np.ndarray | None = None,
                 ray_energy: slice | None = None, profile_energy: slice | None = None):
        super().__init__()
        self.cell, self.dest = (cell.start, cell.stop), (dest.start, dest.stop)
        self.moves = None
        self.extra = self.EXTRA
        if move_energy is not None:
            self.moves = (move_energy.start, move_energy.stop, move_legal.start, move_legal.stop)
            self.register_buffer("offsets", torch.as_tensor(np.asarray(offsets, np.float32)))
            self.extra += 2 * (move_energy.stop - move_energy.start)
        self.rays = None if ray_energy is None else (ray_energy.start, ray_energy.stop)
        if self.rays is not None:
            self.extra += ray_energy.stop - ray_energy.start
        self.profile = None if profile_energy is None else (profile_energy.start, profile_energy.stop)
        if self.profile is not None:
            self.extra += profile_energy.stop - profile_energy.start

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        rel = obs[:, self.dest[0]:self.dest[1]] - obs[:, self.cell[0]:self.cell[1]]
        dist = torch.sqrt((rel * rel).sum(1, keepdim=True))
        parts = [obs, rel, dist, rel / torch.clamp(dist, min=1e-6)]
        if self.moves is not None:
            e0, e1, l0, l1 = self.moves
            after = rel.unsqueeze(1) - self.offsets.unsqueeze(0)
            progress = dist - torch.sqrt((after * after).sum(2))
            energy, legal = obs[:, e0:e1], obs[:, l0:l1]
            cheapest = torch.where(legal > 0.5, energy, torch.full_like(energy, 1e9)).min(1, keepdim=True).values
            parts += [progress, energy - cheapest]
            if self.rays is not None:
                parts.append(obs[:, self.rays[0]:self.rays[1]] - cheapest)
            if self.profile is not None:
                parts.append(obs[:, self.profile[0]:self.profile[1]] - cheapest)
        return torch.cat(parts, 1)


# How far the undoing move's logit drops under :class:`NoReversal`: far below any learned logit,
# far above MASKED_LOGIT, so in a dead end (every other move illegal) the undoing move still wins.
REVERSAL_PENALTY = 1e4


class NoReversal(nn.Module):
    """The logit of the move that undoes the previous one (observation layout >= 2's
    ``last_move``; none before the first move or after a hover) lowered by
    :data:`REVERSAL_PENALTY`. A shortest path never returns to the cell it has just left (every
    move costs time and energy), and the layout-2 and -3 policies' masked failures were mostly
    two-cell loops, each cell's preferred move leading to the other: the previous move was in
    their observation and their choice did not use it. Part of the network, so training,
    every rollout and the exported graph see the same rule; cloning fits the actor's logits
    before it (``Agent.logits(prior=False)``), since the expert may undo a move the policy
    should not have made."""

    def __init__(self, last_move: slice, offsets: np.ndarray, stay: int):
        super().__init__()
        self.last = (last_move.start, last_move.stop)
        off = np.asarray(offsets, np.float32)
        # DESIGN.md's action index (ax+1)·9 + (ay+1)·3 + (az+1) is stay + offset · (9, 3, 1).
        strides = np.array([9.0, 3.0, 1.0], np.float32)
        if not np.array_equal(stay + off @ strides, np.arange(len(off))):
            raise ValueError("action offsets are not in DESIGN.md's (ax+1)*9 + (ay+1)*3 + (az+1) order")
        self.register_buffer("strides", torch.as_tensor(strides))
        self.register_buffer("actions", torch.arange(len(off), dtype=torch.float32))
        self.stay = float(stay)

    def forward(self, obs: torch.Tensor, logits: torch.Tensor) -> torch.Tensor:
        undo = self.stay - obs[:, self.last[0]:self.last[1]] @ self.strides
        hit = (self.actions.unsqueeze(0) == undo.unsqueeze(1)) & (undo.unsqueeze(1) != self.stay)
        return logits - REVERSAL_PENALTY * hit.to(logits.dtype)


class Agent(nn.Module):
    """Separate actor and critic MLPs over the normalised observation (with ``rel_columns`` =
    (cell slice, dest slice[, move_energy slice, move_legal slice, action offsets]): over the
    observation extended by :class:`RelFeatures`; with ``no_reversal`` = (last_move slice,
    action offsets, stay action) the actor's logits pass :class:`NoReversal`)."""

    def __init__(
        self,
        obs_dim: int,
        n_actions: int,
        hidden: int = 64,
        *,
        layer_norm: bool = True,
        batch_norm: bool = True,
        dropout: float = 0.0,
        rel_columns: tuple[slice, slice] | None = None,
        no_reversal: tuple | None = None,
    ):
        super().__init__()
        self.no_reversal = NoReversal(*no_reversal) if no_reversal is not None else None
        self.obs_dim = obs_dim
        self.features = RelFeatures(*rel_columns) if rel_columns is not None else nn.Identity()
        feat_dim = obs_dim + (self.features.extra if rel_columns is not None else 0)
        self.obs_norm = ObsNorm(feat_dim)
        kw = dict(layer_norm=layer_norm, batch_norm=batch_norm, dropout=dropout)
        self.actor = mlp(feat_dim, hidden, n_actions, 0.01, **kw)
        self.critic = mlp(feat_dim, hidden, 1, 1.0, **kw)

    @torch.no_grad()
    def featurize(self, obs: np.ndarray) -> np.ndarray:
        """What the normaliser sees (its statistics are taken over this)."""
        return self.features(torch.as_tensor(obs, dtype=torch.float32)).numpy()

    def _x(self, obs: torch.Tensor) -> torch.Tensor:
        return self.obs_norm(self.features(obs))

    def get_value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(self._x(obs))

    def _policy_logits(self, obs: torch.Tensor, x: torch.Tensor, prior: bool = True) -> torch.Tensor:
        logits = self.actor(x)
        return self.no_reversal(obs, logits) if prior and self.no_reversal is not None else logits

    def logits(self, obs: torch.Tensor, mask: torch.Tensor | None = None, prior: bool = True) -> torch.Tensor:
        """Masked logits; ``prior=False`` leaves out :class:`NoReversal` (cloning's targets)."""
        return mask_logits(self._policy_logits(obs, self._x(obs), prior), mask)

    def get_action_and_value(self, obs: torch.Tensor, action: torch.Tensor | None = None,
                             mask: torch.Tensor | None = None):
        """MaskablePPO's masked distribution when ``mask`` is given: sampling, log-prob and
        entropy all see only the legal actions."""
        x = self._x(obs)
        dist = Categorical(logits=mask_logits(self._policy_logits(obs, x), mask))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.critic(x)


class ExportedPolicy(nn.Module):
    """What goes into the ONNX file: raw obs → (logits, value), in eval mode (the mask is
    applied by the rollout, from the scene)."""

    def __init__(self, agent: Agent):
        super().__init__()
        self.agent = agent

    def forward(self, obs: torch.Tensor):
        x = self.agent._x(obs)
        return self.agent._policy_logits(obs, x), self.agent.critic(x)


def _mask(mask: np.ndarray | None) -> torch.Tensor | None:
    return None if mask is None else torch.as_tensor(np.asarray(mask, bool))


@torch.no_grad()
def greedy_actions(agent: Agent, obs: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    return agent.logits(torch.as_tensor(obs), _mask(mask)).argmax(1).numpy()


def sampled_actions(agent: Agent, obs: np.ndarray, gen: torch.Generator, mask: np.ndarray | None = None) -> np.ndarray:
    with torch.no_grad():
        p = torch.softmax(agent.logits(torch.as_tensor(obs), _mask(mask)), 1)
    return torch.multinomial(p, 1, generator=gen).squeeze(1).numpy()
