//! ONNX policies run through ort against the batched environment.
