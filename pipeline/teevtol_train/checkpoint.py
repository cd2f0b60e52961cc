"""Checkpoints: the agent an argument set describes, saving (atomically) and loading, and the
metadata an exported policy carries. The trainer and the exporter both use this module; neither
imports the other's internals."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from types import SimpleNamespace

import torch

from .agent import Agent, obs_columns, reversal_columns


def _fields(args) -> SimpleNamespace:
    """Attribute access for an ``Args`` or the plain dict a checkpoint stores."""
    return SimpleNamespace(**args) if isinstance(args, dict) else args


def make_agent(args, obs_dim: int, n_actions: int) -> Agent:
    """The agent ``args`` describe; checkpoints from before ``rel_features`` existed have none."""
    a = _fields(args)
    rel = None
    if getattr(a, "rel_features", False):
        rel = obs_columns(obs_dim)
    prior = reversal_columns(obs_dim) if getattr(a, "no_reversal", False) else None
    return Agent(obs_dim, n_actions, a.hidden, layer_norm=a.layer_norm, batch_norm=a.batch_norm, dropout=a.dropout,
                 rel_columns=rel, no_reversal=prior)


def export_metadata(args, global_step: int) -> dict[str, str]:
    a = _fields(args)
    return {
        "teevtol.strategy": a.strategy,
        "teevtol.wind_fields": ",".join(Path(w).stem for w in a.winds) or f"synthetic:{a.synthetic}",
        "teevtol.variant": a.variant,
        "teevtol.seed": str(a.seed),
        "teevtol.global_step": str(global_step),
        "teevtol.trainer": "pipeline/teevtol_train/ppo.py",
        # The policy field classes of `teevtol eval` (trained / held-out / unseen) read this key.
        "teevtol.train_fields": ",".join(Path(w).stem for w in a.winds),
        "teevtol.masked_training": str(bool(getattr(a, "mask_actions", False))).lower(),
        # Wind-speed randomisation of the training fields (empty: none).
        "teevtol.wind_scales": ",".join(f"{s:g}" for s in getattr(a, "wind_scales", []) or []),
        # agent.NoReversal inside the graph: the move undoing the previous one is never chosen.
        "teevtol.no_reversal": str(bool(getattr(a, "no_reversal", False))).lower(),
    }


def load_agent_from_checkpoint(path: str | Path) -> tuple[Agent, dict[str, str]]:
    ck = torch.load(path, map_location="cpu", weights_only=False)
    agent = make_agent(ck["args"], ck["obs_dim"], ck["n_actions"])
    agent.load_state_dict(ck["agent"])
    return agent, export_metadata(ck["args"], ck["global_step"])


def atomic_torch_save(obj, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def save_checkpoint(path, args, agent, actor_opt, critic_opt, obs_rms, scaler, global_step, iteration, elapsed,
                    stage, obs_dim, n_actions) -> None:
    atomic_torch_save(
        {
            "args": dataclasses.asdict(args),
            "agent": agent.state_dict(),
            "actor_opt": actor_opt.state_dict(),
            "critic_opt": critic_opt.state_dict(),
            "obs_rms": obs_rms.state_dict(),
            "scaler": scaler.state_dict() if scaler is not None else None,
            "global_step": global_step,
            "iteration": iteration,
            "elapsed_s": elapsed,
            "stage": stage,
            "torch_rng": torch.get_rng_state(),
            "obs_dim": obs_dim,
            "n_actions": n_actions,
        },
        path,
    )
