"""Behaviour cloning from Dijkstra demonstrations and DAgger rounds (the expert warm start of PPO).

See ``teevtol_train.expert`` for how the demonstrations are made and why.
Demonstrations are (obs float32 [N, W], action int64 [N], mask bool [N, 27],
regrets float32 [N, 27] or [N, 0]): the mask is the scene's legal actions at
each state, so the cloned policy learns the expert's choice among the legal
moves, as it is flown (masked); the regrets (``expert.regret_labels``), when
present and ``Args.bc_temperature`` > 0, turn the expert's single action into
soft labels over all moves, so a near-tie costs the network little and a
costly detour much.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import teevtol
import torch
from torch import nn, optim

from .agent import Agent, greedy_actions, sampled_actions
from .runlog import CsvLog

Demos = tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]


def as_demos(obs: np.ndarray, act: np.ndarray, mask: np.ndarray | None = None,
             regrets: np.ndarray | None = None) -> Demos:
    o = torch.as_tensor(np.asarray(obs, np.float32))
    a = torch.as_tensor(np.asarray(act, np.int64))
    m = torch.ones(o.shape[0], teevtol.N_ACTIONS, dtype=torch.bool) if mask is None else torch.as_tensor(np.asarray(mask, bool))
    r = torch.zeros(o.shape[0], 0) if regrets is None else torch.as_tensor(np.asarray(regrets, np.float32))
    return o, a, m, r


def load_expert(path: str) -> Demos:
    d = np.load(path)
    obs, act = d["obs"], d["action"]
    widths = sorted(teevtol.OBS_DIMS.values())
    if obs.ndim != 2 or obs.shape[1] not in widths or obs.shape[0] != act.shape[0] or obs.shape[0] == 0:
        raise SystemExit(f"--expert {path}: expected obs [N, W] (W one of {widths}) and action [N] with N > 0, "
                         f"found {tuple(obs.shape)} and {tuple(act.shape)}")
    return as_demos(obs, act, *(d[k] if k in d.files else None for k in ("mask", "regrets")))


def soft_targets(regrets: torch.Tensor, temperature: float) -> torch.Tensor:
    """softmax(-regret / temperature) over the actions whose regret is finite (0 elsewhere)."""
    finite = torch.isfinite(regrets)
    z = torch.where(finite, -regrets / temperature, torch.full_like(regrets, -torch.inf))
    return torch.softmax(z, dim=1)


def bc_loss(agent: Agent, demos: Demos, idx: torch.Tensor, masked: bool, temperature: float = 0.0) -> torch.Tensor:
    """Cross-entropy against the expert's action, or with ``temperature`` > 0 and regrets in the
    demonstrations against :func:`soft_targets` of them."""
    obs, act, mask, regrets = demos
    logits = agent.logits(obs[idx], mask[idx] if masked else None, prior=False)
    if temperature > 0 and regrets.shape[1] == teevtol.N_ACTIONS:
        p = soft_targets(regrets[idx], temperature)
        logp = torch.log_softmax(logits, dim=1)
        return -torch.where(p > 0, p * logp, torch.zeros_like(logp)).sum(1).mean()
    return nn.functional.cross_entropy(logits, act[idx])


def behaviour_clone(agent: Agent, demos: Demos, args, out: Path,
                    dagger: Callable[[Callable], tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None,
                    deadline: float | None = None) -> Demos:
    """Cross-entropy on the expert's actions (actor only), then ``args.dagger_rounds`` of DAgger.

    Each DAgger round calls ``dagger(act)``, which flies ``act(obs, mask)``
    (the cloned policy: greedy, or sampled with ``args.dagger_sample``;
    masked with ``args.mask_actions``) and returns the states it visited with
    the expert's labels; they join the aggregate and the policy is refit.
    Past ``deadline`` (a ``time.time()``), the current round stops after its
    epoch and no further round starts (the first epoch always runs).
    Logged to ``out/bc.csv``; returns the aggregated demonstrations.
    """
    masked = bool(getattr(args, "mask_actions", False))
    temperature = float(getattr(args, "bc_temperature", 0.0))
    opt = optim.Adam(agent.actor.parameters(), lr=1e-3, eps=args.adam_eps)
    log = CsvLog(out / "bc.csv", ["round", "epoch", "states", "loss", "accuracy", "wall_s"])
    batch = 4096
    gen = torch.Generator().manual_seed(args.seed + 2)

    def fly(o, m):
        m = m if masked else None
        agent.eval()
        return sampled_actions(agent, o, gen, m) if args.dagger_sample else greedy_actions(agent, o, m)

    import time

    t0 = time.time()
    rounds = args.dagger_rounds + 1 if dagger is not None else 1
    for rnd in range(rounds):
        if rnd > 0 and deadline is not None and time.time() > deadline:
            print(f"behaviour cloning: time is up after round {rnd - 1}", flush=True)
            break
        if rnd > 0:
            new = as_demos(*dagger(fly))
            demos = tuple(torch.cat([a, b]) for a, b in zip(demos, new))
        n = demos[0].shape[0]
        epochs = args.bc_epochs if rnd == 0 else max(args.bc_epochs // 3, 1)
        for epoch in range(epochs):
            agent.train()
            perm = torch.randperm(n)
            total = 0.0
            for s in range(0, n, batch):
                idx = perm[s : s + batch]
                if idx.shape[0] < 2:  # BatchNorm needs two rows
                    continue
                loss = bc_loss(agent, demos, idx, masked, temperature)
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.actor.parameters(), args.max_grad_norm)
                opt.step()
                total += loss.item() * idx.shape[0]
            agent.eval()
            with torch.no_grad():
                sub = torch.randperm(n)[:50_000]
                acc = float((agent.logits(demos[0][sub], demos[2][sub] if masked else None, prior=False).argmax(1)
                             == demos[1][sub]).float().mean())
            log.row(round=rnd, epoch=epoch + 1, states=n, loss=total / n, accuracy=acc, wall_s=time.time() - t0)
            if deadline is not None and time.time() > deadline:
                break
        print(f"behaviour cloning round {rnd}: {n} expert states, {epochs} epochs, loss {total / n:.3f}, "
              f"greedy agreement {acc:.1%} ({time.time() - t0:.0f} s)", flush=True)
    return demos
