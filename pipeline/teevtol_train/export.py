"""Export a trained Agent to the policy ONNX contract of DESIGN.md.

``obs`` float32 [N, 22] or [N, 79] (raw, observation layout 1 or 2) → ``logits`` float32 [N, 27] and ``value``
float32 [N, 1], dynamic batch; the observation normaliser is inside the
graph. ``metadata_props``: ``teevtol.obs_version``, ``teevtol.strategy``,
``teevtol.wind_fields`` (and the variant, seed, steps as extra keys).

    python -m teevtol_train.export CHECKPOINT.pt OUT.onnx
"""

from __future__ import annotations

import sys
from pathlib import Path

import teevtol
import torch
from teevtol.onnx_file import write_policy_model

from .agent import Agent, ExportedPolicy
from .checkpoint import load_agent_from_checkpoint

OPSET = 18


def export_agent(agent: Agent, path: str | Path, metadata: dict[str, str], obs_dim: int | None = None) -> Path:
    """Writes ``path`` atomically and returns it; the agent is left in eval mode. The input width
    is the agent's (``obs_dim`` overrides it) and ``teevtol.obs_version`` the layout of that width."""
    path = Path(path)
    obs_dim = int(obs_dim if obs_dim is not None else getattr(agent, "obs_dim", teevtol.OBS_DIM))
    version = teevtol.obs_version_of_width(obs_dim)
    agent.eval()
    module = ExportedPolicy(agent).eval()
    # torch's current (dynamo, torch.export-based) exporter; the batch dimension
    # stays symbolic ("N"). The graph is fixed-shape float math (no distributions,
    # so none of the argument checks that stop SB3's export, DEPENDENCY_NOTES).
    program = torch.onnx.export(
        module,
        (torch.zeros(2, obs_dim, dtype=torch.float32),),
        input_names=["obs"],
        output_names=["logits", "value"],
        dynamic_shapes=({0: torch.export.Dim("N")},),
        opset_version=OPSET,
        dynamo=True,
        verbose=False,
    )
    model = program.model_proto
    meta = {"teevtol.obs_version": str(version), **metadata}
    return write_policy_model(model, path, meta)


def main(argv: list[str]) -> None:
    ckpt, out = argv
    agent, meta = load_agent_from_checkpoint(ckpt)
    export_agent(agent, out, meta)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
