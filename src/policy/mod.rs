//! ONNX policies run through ort against the batched environment.
//!
//! [`OnnxPolicy`] loads a model (the ONNX Runtime library is found by
//! [`runtime::find_runtime_library`]: `ORT_DYLIB_PATH` or the project venv),
//! checks it against the contract of DESIGN.md ([`contract::check`]: `obs`
//! float32 [N, 22] → `logits` float32 [N, 27] + optional `value`, or an SB3
//! action export) and answers a whole batch of observations with one ort call
//! ([`OnnxPolicy::infer`], [`OnnxPolicy::act`]). [`rollout`] flies many
//! (policy × field × OD) cases as one evaluation [`crate::flight::BatchEnv`].
//!
//! ```no_run
//! use teevtol::policy::{ActionMode, OnnxPolicy};
//! use rand::SeedableRng;
//! let mut policy = OnnxPolicy::load("assets/policies/energy.onnx".as_ref())?;
//! let obs = vec![0.0f32; 2 * 22];
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! let actions = policy.act(&obs, ActionMode::Greedy, &mut rng)?;
//! assert_eq!(actions.len(), 2);
//! # Ok::<(), teevtol::policy::PolicyError>(())
//! ```

pub mod contract;
mod error;
mod onnx_policy;
mod rollout;
pub mod runtime;

pub use contract::{Contract, OutputForm, N_ACTIONS, OBS_VERSION, OBS_WIDTH};
pub use error::PolicyError;
pub use onnx_policy::{apply_mask, argmax, choose, sample, ActionMode, Inference, OnnxPolicy, PolicyMeta};
pub use rollout::{rollout, Case, Outcome, RolloutConfig};
