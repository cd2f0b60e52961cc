"""Tiny ONNX models that exercise the policy contract checks in Rust.

Each model is a single linear layer (or an argmax over one) built directly
with ``onnx.helper`` so that the dtype, names and widths are exactly what the
test wants, including the wrong ones. The files are a few kB and are
committed under ``tests/policy_fixtures/``; rerun this script to regenerate
them (``python -m teevtol_train.contract_fixtures tests/policy_fixtures``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import onnx
import teevtol
from onnx import TensorProto, helper, numpy_helper

OBS = teevtol.OBS_DIM
ACTIONS = teevtol.N_ACTIONS


def _linear(name_in: str, width_in: int, width_out: int, seed: int, out: str, elem=TensorProto.FLOAT):
    rng = np.random.default_rng(seed)
    dtype = np.float64 if elem == TensorProto.DOUBLE else np.float32
    w = numpy_helper.from_array(rng.normal(0, 0.3, (width_in, width_out)).astype(dtype), f"W_{out}")
    b = numpy_helper.from_array(rng.normal(0, 0.1, (width_out,)).astype(dtype), f"B_{out}")
    mm = helper.make_node("MatMul", [name_in, w.name], [f"{out}_mm"])
    add = helper.make_node("Add", [f"{out}_mm", b.name], [out])
    return [mm, add], [w, b]


def _model(nodes, inits, inputs, outputs, meta: dict[str, str]) -> onnx.ModelProto:
    graph = helper.make_graph(nodes, "fixture", inputs, outputs, inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    for k, v in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = k, v
    onnx.checker.check_model(model)
    return model


META = {"teevtol.obs_version": "1", "teevtol.strategy": "energy", "teevtol.wind_fields": "fixture"}


def build_all() -> dict[str, onnx.ModelProto]:
    f32 = TensorProto.FLOAT
    models: dict[str, onnx.ModelProto] = {}

    def vi(name, elem, dims):
        return helper.make_tensor_value_info(name, elem, dims)

    # The contract model: logits and value.
    n1, i1 = _linear("obs", OBS, ACTIONS, 1, "logits")
    n2, i2 = _linear("obs", OBS, 1, 2, "value")
    models["good"] = _model(
        n1 + n2, i1 + i2, [vi("obs", f32, ["N", OBS])],
        [vi("logits", f32, ["N", ACTIONS]), vi("value", f32, ["N", 1])], META)
    # Logits only (value is optional).
    models["logits_only"] = _model(
        n1, i1, [vi("obs", f32, ["N", OBS])], [vi("logits", f32, ["N", ACTIONS])], META)
    # Wrong input name.
    n, i = _linear("x", OBS, ACTIONS, 1, "logits")
    models["wrong_name"] = _model(n, i, [vi("x", f32, ["N", OBS])], [vi("logits", f32, ["N", ACTIONS])], META)
    # Wrong input width.
    n, i = _linear("obs", 21, ACTIONS, 1, "logits")
    models["wrong_width"] = _model(n, i, [vi("obs", f32, ["N", 21])], [vi("logits", f32, ["N", ACTIONS])], META)
    # Wrong input dtype (float64 everywhere).
    n, i = _linear("obs", OBS, ACTIONS, 1, "logits", elem=TensorProto.DOUBLE)
    models["wrong_dtype"] = _model(
        n, i, [vi("obs", TensorProto.DOUBLE, ["N", OBS])], [vi("logits", TensorProto.DOUBLE, ["N", ACTIONS])], META)
    # Wrong logits width.
    n, i = _linear("obs", OBS, 26, 1, "logits")
    models["wrong_logits"] = _model(n, i, [vi("obs", f32, ["N", OBS])], [vi("logits", f32, ["N", 26])], META)
    # SB3 export recipe: first output is the deterministic action, int64 [N] ...
    n, i = _linear("obs", OBS, ACTIONS, 1, "scores")
    am = helper.make_node("ArgMax", ["scores"], ["actions"], axis=1, keepdims=0)
    models["sb3_actions"] = _model(
        n + [am], i, [vi("obs", f32, ["N", OBS])], [vi("actions", TensorProto.INT64, ["N"])], {})
    # ... or [N, 1], plus the value head SB3's recipe also returns.
    am1 = helper.make_node("ArgMax", ["scores"], ["actions"], axis=1, keepdims=1)
    n2, i2 = _linear("obs", OBS, 1, 2, "values")
    models["sb3_actions_n1"] = _model(
        n + [am1] + n2, i + i2, [vi("obs", f32, ["N", OBS])],
        [vi("actions", TensorProto.INT64, ["N", 1]), vi("values", f32, ["N", 1])], {})
    # SB3's documented recipe verbatim: input named `input`, batch fixed at 1,
    # outputs (actions, values, log_prob).
    n, i = _linear("input", OBS, ACTIONS, 1, "scores")
    am = helper.make_node("ArgMax", ["scores"], ["actions"], axis=1, keepdims=0)
    n2, i2 = _linear("input", OBS, 1, 2, "values")
    lp = helper.make_node("ReduceMax", ["scores"], ["log_prob"], axes=[1], keepdims=0)
    models["sb3_recipe"] = _model(
        n + [am] + n2 + [lp], i + i2, [vi("input", f32, [1, OBS])],
        [vi("actions", TensorProto.INT64, [1]), vi("values", f32, [1, 1]), vi("log_prob", f32, [1])], {})
    # Observation layout 2 (79 entries): the contract model at that width, its
    # metadata saying so; the same graph with metadata claiming layout 1; and
    # an SB3 action export without metadata (read by its width).
    obs2 = teevtol.OBS_DIMS[2]
    meta2 = {**META, "teevtol.obs_version": "2"}
    n1, i1 = _linear("obs", obs2, ACTIONS, 3, "logits")
    n2, i2 = _linear("obs", obs2, 1, 4, "value")
    models["good_v2"] = _model(
        n1 + n2, i1 + i2, [vi("obs", f32, ["N", obs2])],
        [vi("logits", f32, ["N", ACTIONS]), vi("value", f32, ["N", 1])], meta2)
    models["v2_width_v1_meta"] = _model(
        n1, i1, [vi("obs", f32, ["N", obs2])], [vi("logits", f32, ["N", ACTIONS])], META)
    n, i = _linear("obs", obs2, ACTIONS, 3, "scores")
    am = helper.make_node("ArgMax", ["scores"], ["actions"], axis=1, keepdims=0)
    models["sb3_actions_v2"] = _model(
        n + [am], i, [vi("obs", f32, ["N", obs2])], [vi("actions", TensorProto.INT64, ["N"])], {})
    return models


def main(out_dir: str) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name, model in build_all().items():
        onnx.save(model, out / f"{name}.onnx")
    # The reference outputs of the good model on a fixed batch, so that the
    # Rust test checks numbers, not only shapes.
    import onnxruntime as ort

    obs = np.random.default_rng(7).normal(0, 1, (5, OBS)).astype(np.float32)
    sess = ort.InferenceSession(str(out / "good.onnx"), providers=["CPUExecutionProvider"])
    logits, value = sess.run(None, {"obs": obs})
    np.savetxt(out / "good_obs.txt", obs, fmt="%.9g")
    np.savetxt(out / "good_logits.txt", logits, fmt="%.9g")
    np.savetxt(out / "good_value.txt", value, fmt="%.9g")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "tests/policy_fixtures")
