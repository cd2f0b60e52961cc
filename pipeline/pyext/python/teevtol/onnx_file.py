"""Writing an exported policy: the one way both exporters (the trainer's and the SB3 recipe's) finish."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_policy_model(proto, path: str | os.PathLike, metadata: dict) -> Path:
    """Replace the model's metadata_props with ``metadata`` (sorted, values as str), check the model and
    write it atomically (temporary file beside it, then rename), readable by everyone."""
    import onnx

    path = Path(path)
    del proto.metadata_props[:]
    for k, v in sorted(metadata.items()):
        entry = proto.metadata_props.add()
        entry.key, entry.value = k, str(v)
    onnx.checker.check_model(proto)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(proto.SerializeToString())
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; the policy is a shipped, readable asset
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
