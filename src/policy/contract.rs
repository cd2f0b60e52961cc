//! The policy ONNX contract of DESIGN.md, checked against a loaded model.
//!
//! Input `obs` float32 [N, 22] (observation layout 1) or [N, 79] (layout
//! 2, [`crate::flight::obs`]); output `logits` float32 [N, 27] with an
//! optional `value` float32 [N, 1]. A Stable-Baselines3 export (its documented
//! recipe wraps `policy(obs, deterministic=True)`, so the first output is the
//! integer action, [N] or [N, 1]) is accepted in place of `logits`; that
//! recipe names its input `input` and fixes the batch at 1, both of which we
//! accept for that form only.

use std::fmt;

use ort::value::{Outlet, TensorElementType, ValueType};

/// Width of the raw observation of layout 1: [`crate::flight::obs`] owns the layouts.
pub const OBS_WIDTH: usize = crate::flight::OBS_DIM;
/// Number of discrete actions, {−1,0,1}³ ([`crate::flight::N_ACTIONS`]).
pub const N_ACTIONS: usize = crate::flight::N_ACTIONS;
/// Observation layout version expected in the metadata (`teevtol.obs_version`).
pub use crate::flight::OBS_VERSION;

/// `obs` float32 [N, 22] or [N, 79], for messages.
fn obs_spec() -> String {
    let widths: Vec<String> = crate::flight::OBS_VERSIONS
        .iter()
        .map(|&v| format!("[N, {}] (obs_version {v})", crate::flight::obs_dim(v).unwrap_or(0)))
        .collect();
    format!("`obs` float32 {}", widths.join(" or "))
}

/// float32 [N, 27], for messages.
fn logits_spec() -> String {
    format!("float32 [N, {N_ACTIONS}]")
}

/// Which of the accepted output layouts the model has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputForm {
    /// `logits` [N, 27] (index of the output), and `value` [N, 1] if present.
    Logits { logits: usize, value: Option<usize> },
    /// An integer action per row (SB3 recipe): output index, element type and
    /// whether it is [N, 1] rather than [N].
    Actions { actions: usize, ty: TensorElementType, column: bool },
}

impl fmt::Display for OutputForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputForm::Logits { value: Some(_), .. } => {
                write!(f, "logits {} + value float32 [N, 1]", logits_spec())
            }
            OutputForm::Logits { value: None, .. } => write!(f, "logits {}", logits_spec()),
            OutputForm::Actions { ty, column, .. } => write!(
                f,
                "SB3-style actions {ty:?} {} (greedy only: sampling falls back to these actions)",
                if *column { "[N, 1]" } else { "[N]" }
            ),
        }
    }
}

/// The checked interface of a model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Contract {
    /// Name of the observation input (`obs`, or `input` for SB3 exports).
    pub input_name: String,
    /// Batch size the graph fixes (`None` when dynamic, the contract case).
    pub fixed_batch: Option<usize>,
    /// Observation width the graph takes (22, 79 or 187) and the layout version
    /// that width is ([`crate::flight::obs::version_of_width`]).
    pub obs_width: usize,
    pub obs_version: u32,
    pub form: OutputForm,
    /// Output names in graph order (to pick the outputs by index).
    pub output_names: Vec<String>,
}

/// A contract violation, before the model path is attached.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    pub what: String,
    pub expected: String,
    pub found: String,
}

fn violation(what: &str, expected: impl Into<String>, found: String) -> Violation {
    Violation { what: what.to_string(), expected: expected.into(), found }
}

/// `float32 [N, 22]`-style description of an outlet, for messages.
pub fn describe(outlet: &Outlet) -> String {
    match outlet.dtype() {
        ValueType::Tensor { ty, shape, .. } => {
            let dims: Vec<String> =
                shape.iter().map(|d| if *d < 0 { "N".to_string() } else { d.to_string() }).collect();
            format!("`{}` {} [{}]", outlet.name(), ty_name(*ty), dims.join(", "))
        }
        other => format!("`{}` {other}", outlet.name()),
    }
}

fn ty_name(ty: TensorElementType) -> String {
    match ty {
        TensorElementType::Float32 => "float32".into(),
        TensorElementType::Float64 => "float64".into(),
        TensorElementType::Int64 => "int64".into(),
        TensorElementType::Int32 => "int32".into(),
        other => format!("{other:?}").to_lowercase(),
    }
}

fn tensor(outlet: &Outlet) -> Option<(TensorElementType, Vec<i64>)> {
    match outlet.dtype() {
        ValueType::Tensor { ty, shape, .. } => Some((*ty, shape.iter().copied().collect())),
        _ => None,
    }
}

fn is_integer(ty: TensorElementType) -> bool {
    matches!(
        ty,
        TensorElementType::Int64
            | TensorElementType::Int32
            | TensorElementType::Int16
            | TensorElementType::Int8
            | TensorElementType::Uint8
            | TensorElementType::Uint16
            | TensorElementType::Uint32
            | TensorElementType::Uint64
    )
}

/// Integer action output: [N] or [N, 1], returning whether it is a column.
fn action_shape(shape: &[i64]) -> Option<bool> {
    match shape {
        [_] => Some(false),
        [_, 1] => Some(true),
        _ => None,
    }
}

/// Checks a model's inputs and outputs against the contract.
///
/// # Errors
/// A [`Violation`] naming the first mismatch with what was expected and found.
pub fn check(inputs: &[Outlet], outputs: &[Outlet]) -> Result<Contract, Violation> {
    let all_inputs = || inputs.iter().map(describe).collect::<Vec<_>>().join(", ");
    if inputs.len() != 1 {
        return Err(violation(
            "inputs",
            format!("exactly one input {}", obs_spec()),
            format!("{} inputs: {}", inputs.len(), all_inputs()),
        ));
    }
    let input = &inputs[0];
    let Some((in_ty, in_shape)) = tensor(input) else {
        return Err(violation("input", format!("a tensor {}", obs_spec()), describe(input)));
    };

    if in_ty != TensorElementType::Float32 {
        return Err(violation("input dtype", obs_spec(), describe(input)));
    }
    let version = match in_shape.as_slice() {
        [_, w] if *w > 0 => crate::flight::obs::version_of_width(*w as usize),
        _ => None,
    };
    let Some(obs_version) = version else {
        return Err(violation("input width", obs_spec(), describe(input)));
    };
    // Input types first (the outputs usually follow them); the output form
    // then decides which input names are acceptable.
    let form = output_form(outputs)?;
    let name_ok =
        input.name() == "obs" || (matches!(form, OutputForm::Actions { .. }) && input.name() == "input");
    if !name_ok {
        return Err(violation(
            "input name",
            "`obs` (or `input` for an SB3 action export)",
            format!("`{}`", input.name()),
        ));
    }
    let fixed_batch = (in_shape[0] >= 0).then_some(in_shape[0] as usize);
    if fixed_batch == Some(0) {
        return Err(violation("input batch", "a dynamic or positive batch dimension", describe(input)));
    }
    Ok(Contract {
        input_name: input.name().to_string(),
        fixed_batch,
        obs_width: in_shape[1] as usize,
        obs_version,
        form,
        output_names: outputs.iter().map(|o| o.name().to_string()).collect(),
    })
}

fn output_form(outputs: &[Outlet]) -> Result<OutputForm, Violation> {
    let listed = || outputs.iter().map(describe).collect::<Vec<_>>().join(", ");
    let expected = || {
        format!(
            "output `logits` {} (+ optional `value` float32 [N, 1]), or an SB3 action output int [N] / [N, 1] first",
            logits_spec()
        )
    };
    if let Some(li) = outputs.iter().position(|o| o.name() == "logits") {
        let o = &outputs[li];
        match tensor(o) {
            Some((TensorElementType::Float32, s)) if s.len() == 2 && s[1] == N_ACTIONS as i64 => {}
            _ => return Err(violation("output `logits`", logits_spec(), describe(o))),
        }
        let value = match outputs.iter().position(|o| o.name() == "value") {
            None => None,
            Some(vi) => match tensor(&outputs[vi]) {
                Some((TensorElementType::Float32, s)) if s.len() == 2 && s[1] == 1 => Some(vi),
                _ => return Err(violation("output `value`", "float32 [N, 1]", describe(&outputs[vi]))),
            },
        };
        return Ok(OutputForm::Logits { logits: li, value });
    }
    let Some(first) = outputs.first() else {
        return Err(violation("outputs", expected(), "no outputs".into()));
    };
    match tensor(first) {
        Some((ty, shape)) if is_integer(ty) => match action_shape(&shape) {
            Some(column) => Ok(OutputForm::Actions { actions: 0, ty, column }),
            None => Err(violation("action output", "int [N] or [N, 1]", describe(first))),
        },
        _ => Err(violation("outputs", expected(), listed())),
    }
}
