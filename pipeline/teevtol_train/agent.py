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


class Agent(nn.Module):
    """Separate actor and critic MLPs over the normalised observation."""

    def __init__(
        self,
        obs_dim: int,
        n_actions: int,
        hidden: int = 64,
        *,
        layer_norm: bool = True,
        batch_norm: bool = True,
        dropout: float = 0.0,
    ):
        super().__init__()
        self.obs_norm = ObsNorm(obs_dim)
        kw = dict(layer_norm=layer_norm, batch_norm=batch_norm, dropout=dropout)
        self.actor = mlp(obs_dim, hidden, n_actions, 0.01, **kw)
        self.critic = mlp(obs_dim, hidden, 1, 1.0, **kw)

    def get_value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(self.obs_norm(obs))

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor(self.obs_norm(obs))

    def get_action_and_value(self, obs: torch.Tensor, action: torch.Tensor | None = None):
        x = self.obs_norm(obs)
        logits = self.actor(x)
        dist = Categorical(logits=logits)
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.critic(x)


class ExportedPolicy(nn.Module):
    """What goes into the ONNX file: raw obs → (logits, value), in eval mode."""

    def __init__(self, agent: Agent):
        super().__init__()
        self.agent = agent

    def forward(self, obs: torch.Tensor):
        x = self.agent.obs_norm(obs)
        return self.agent.actor(x), self.agent.critic(x)


@torch.no_grad()
def greedy_actions(agent: Agent, obs: np.ndarray) -> np.ndarray:
    return agent.logits(torch.as_tensor(obs)).argmax(1).numpy()


def sampled_actions(agent: Agent, obs: np.ndarray, gen: torch.Generator) -> np.ndarray:
    with torch.no_grad():
        p = torch.softmax(agent.logits(torch.as_tensor(obs)), 1)
    return torch.multinomial(p, 1, generator=gen).squeeze(1).numpy()
