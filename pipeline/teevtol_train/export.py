"""Export a trained Agent to the policy ONNX contract of DESIGN.md.

``obs`` float32 [N, 22] (raw) → ``logits`` float32 [N, 27] and ``value``
float32 [N, 1], dynamic batch; the observation normaliser is inside the
graph. ``metadata_props``: ``teevtol.obs_version``, ``teevtol.strategy``,
``teevtol.wind_fields`` (and the variant, seed, steps as extra keys).

    python -m teevtol_train.export CHECKPOINT.pt OUT.onnx
"""

from __future__ import annotations

import io
import os
import sys
import tempfile
from pathlib import Path

import onnx
import torch

from .agent import Agent, ExportedPolicy

OBS_VERSION = "1"


def export_agent(agent: Agent, path: str | Path, metadata: dict[str, str], obs_dim: int = 22) -> Path:
    """Writes ``path`` atomically and returns it; the agent is left in eval mode."""
    path = Path(path)
    agent.eval()
    module = ExportedPolicy(agent).eval()
    dummy = torch.zeros(2, obs_dim, dtype=torch.float32)
    buf = io.BytesIO()
    # The TorchScript exporter needs only `onnx`, keeps the batch dynamic and
    # matched onnxruntime 1.31.1 to 3e-8 on this machine (DEPENDENCY_NOTES).
    torch.onnx.export(
        module,
        (dummy,),
        buf,
        input_names=["obs"],
        output_names=["logits", "value"],
        dynamic_axes={"obs": {0: "N"}, "logits": {0: "N"}, "value": {0: "N"}},
        opset_version=17,
        dynamo=False,
    )
    model = onnx.load_from_string(buf.getvalue())
    meta = {"teevtol.obs_version": OBS_VERSION, **metadata}
    del model.metadata_props[:]
    for k, v in sorted(meta.items()):
        entry = model.metadata_props.add()
        entry.key, entry.value = k, str(v)
    onnx.checker.check_model(model)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(model.SerializeToString())
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; the policy is a shipped, readable asset
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def main(argv: list[str]) -> None:
    from .ppo import load_agent_from_checkpoint

    ckpt, out = argv
    agent, meta = load_agent_from_checkpoint(ckpt)
    export_agent(agent, out, meta)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
