"""The exported ONNX policy agrees with PyTorch on real observations, and follows the contract."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train.agent import Agent  # noqa: E402
from teevtol_train.export import export_agent  # noqa: E402
from teevtol_train.testing import random_observations, trained_like  # noqa: E402


def test_onnx_matches_pytorch_on_real_observations(tmp_path, world):
    obs = random_observations(world, 30)
    torch.manual_seed(0)
    agent = Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 64, layer_norm=True, batch_norm=True, dropout=0.02)
    # Non-trivial normaliser and BatchNorm running statistics, as after training.
    agent = trained_like(agent, obs, passes=5)
    path = export_agent(agent, tmp_path / "p.onnx", {"teevtol.strategy": "all", "teevtol.wind_fields": "D000-S08"})
    with torch.no_grad():
        want_logits = agent.logits(torch.as_tensor(obs)).numpy()
        want_value = agent.get_value(torch.as_tensor(obs)).numpy()
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    logits, value = sess.run(["logits", "value"], {"obs": obs})
    max_dlogit = float(np.abs(logits - want_logits).max())
    print(f"max |dlogit| = {max_dlogit:.3g} over {len(obs)} observations")
    assert max_dlogit < 1e-4
    assert np.abs(value - want_value).max() < 1e-4
    assert (logits.argmax(1) == want_logits.argmax(1)).all()


def test_exported_graph_follows_the_contract(tmp_path):
    agent = Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 16)
    path = export_agent(agent, tmp_path / "p.onnx", {"teevtol.strategy": "time", "teevtol.wind_fields": "A,B"})
    m = onnx.load(path)
    (inp,) = m.graph.input
    assert inp.name == "obs" and inp.type.tensor_type.elem_type == onnx.TensorProto.FLOAT
    dims = inp.type.tensor_type.shape.dim
    assert dims[0].dim_param and dims[1].dim_value == 22
    outs = {o.name: o for o in m.graph.output}
    assert set(outs) == {"logits", "value"}
    assert outs["logits"].type.tensor_type.shape.dim[1].dim_value == 27
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta["teevtol.obs_version"] == str(teevtol.OBS_VERSION)
    assert meta["teevtol.strategy"] == "time" and meta["teevtol.wind_fields"] == "A,B"
    # Dynamic batch: 1 and 300 rows both run.
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    for n in (1, 300):
        assert sess.run(["logits"], {"obs": np.zeros((n, 22), np.float32)})[0].shape == (n, 27)
