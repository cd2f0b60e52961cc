"""Behaviour cloning from Dijkstra demonstrations and DAgger rounds (the ``--expert`` warm start of PPO).

See ``teevtol_train.expert`` for how the demonstrations are made and why.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn, optim

from .agent import Agent, greedy_actions, sampled_actions
from .runlog import CsvLog


def load_expert(path: str) -> tuple[torch.Tensor, torch.Tensor]:
    d = np.load(path)
    obs, act = torch.as_tensor(d["obs"], dtype=torch.float32), torch.as_tensor(d["action"], dtype=torch.long)
    if obs.ndim != 2 or obs.shape[0] != act.shape[0] or obs.shape[0] == 0:
        raise SystemExit(f"--expert {path}: expected obs [N, 22] and action [N] with N > 0, "
                         f"found {tuple(obs.shape)} and {tuple(act.shape)}")
    return obs, act


def behaviour_clone(agent: Agent, expert: tuple[torch.Tensor, torch.Tensor], args, out: Path,
                    env=None) -> tuple[torch.Tensor, torch.Tensor]:
    """Cross-entropy on the expert's actions (actor only), then ``args.dagger_rounds`` of DAgger.

    Each DAgger round flies the cloned policy (greedy, or sampled with
    ``args.dagger_sample``) over training OD pairs
    in the Rust env, labels every state it visits with the expert's action
    there (``expert.dagger_states``) and refits on the aggregate. Logged to
    ``out/bc.csv``; returns the aggregated demonstrations.
    """
    from . import expert as demos

    obs, act = expert
    opt = optim.Adam(agent.actor.parameters(), lr=1e-3, eps=args.adam_eps)
    log = CsvLog(out / "bc.csv", ["round", "epoch", "states", "loss", "accuracy"])
    pairs = []
    if args.dagger_rounds > 0 and env is not None and env.od_path:
        pairs = demos.training_pairs(env.od_path, env.world, args.dagger_pairs_per_field, args.seed + 1)
        # The evaluation pairs are in every round, as they are in PPO's own
        # draw (eval_pair_fraction): the far one is where the cloned policy
        # crashed (measured: 3 of 18 training-field evaluation episodes).
        pairs += [(f, tuple(p["origin"]), tuple(p["dest"])) for f in range(env.world.n_fields)
                  for p in env.world.eval_pairs] * 4
    batch = 2048
    gen = torch.Generator().manual_seed(args.seed + 2)
    fly = (lambda o: sampled_actions(agent, o, gen)) if args.dagger_sample else (lambda o: greedy_actions(agent, o))
    for rnd in range(args.dagger_rounds + 1 if pairs else 1):
        if rnd > 0:
            new_obs, new_act = demos.dagger_states(env.world, pairs, args.strategy, fly)
            obs = torch.cat([obs, torch.as_tensor(new_obs)])
            act = torch.cat([act, torch.as_tensor(new_act)])
        n = obs.shape[0]
        epochs = args.bc_epochs if rnd == 0 else max(args.bc_epochs // 3, 1)
        for epoch in range(epochs):
            agent.train()
            perm = torch.randperm(n)
            total = 0.0
            for s in range(0, n, batch):
                idx = perm[s : s + batch]
                if idx.shape[0] < 2:  # BatchNorm needs two rows
                    continue
                loss = nn.functional.cross_entropy(agent.logits(obs[idx]), act[idx])
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.actor.parameters(), args.max_grad_norm)
                opt.step()
                total += loss.item() * idx.shape[0]
            agent.eval()
            with torch.no_grad():
                acc = float((agent.logits(obs).argmax(1) == act).float().mean())
            log.row(round=rnd, epoch=epoch + 1, states=n, loss=total / n, accuracy=acc)
        print(f"behaviour cloning round {rnd}: {n} expert states, {epochs} epochs, loss {total / n:.3f}, "
              f"greedy agreement {acc:.1%}")
    return obs, act
