//! A loaded ONNX policy: one ort call per batch of observations.

use std::path::{Path, PathBuf};

use ndarray::{ArrayView2, Axis};
use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;
use ort::value::{TensorElementType, TensorRef};
use rand::Rng;

use super::contract::{self, Contract, OutputForm, N_ACTIONS};
use super::error::PolicyError;
use super::runtime;

/// How actions are chosen from the logits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActionMode {
    /// argmax of the logits (ties: the lowest action index, like `torch.argmax`).
    #[default]
    Greedy,
    /// A draw from softmax(logits) with the caller's seeded RNG.
    Sample,
}

/// Model metadata (`metadata_props`) that the exporter writes.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PolicyMeta {
    pub obs_version: Option<String>,
    pub strategy: Option<String>,
    /// `teevtol.wind_fields` (older exports name the training fields here).
    pub wind_fields: Option<String>,
    /// `teevtol.train_fields`: comma-separated names of the training fields.
    pub train_fields: Option<String>,
}

impl PolicyMeta {
    /// The fields the policy was trained on: `teevtol.train_fields`, else
    /// (older exports) `teevtol.wind_fields`.
    pub fn training_fields(&self) -> Vec<String> {
        let list = self.train_fields.as_deref().or(self.wind_fields.as_deref()).unwrap_or("");
        list.split(',').map(str::trim).filter(|s| !s.is_empty()).map(str::to_string).collect()
    }
}

/// What one inference call returns for N observations.
#[derive(Debug, Clone, PartialEq)]
pub struct Inference {
    /// Row-major [N, 27] logits (logits form only).
    pub logits: Option<Vec<f32>>,
    /// [N] values, if the model has a value head.
    pub values: Option<Vec<f32>>,
    /// Greedy action index per row.
    pub greedy: Vec<usize>,
}

/// A policy behind the ONNX contract, ready for batched inference.
pub struct OnnxPolicy {
    session: Session,
    contract: Contract,
    path: PathBuf,
    meta: PolicyMeta,
}

impl std::fmt::Debug for OnnxPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxPolicy")
            .field("path", &self.path)
            .field("contract", &self.contract)
            .field("meta", &self.meta)
            .finish()
    }
}

impl OnnxPolicy {
    /// Loads `path` with one intra-op thread (evaluation batches are small
    /// MLP calls; the rollout itself is parallel elsewhere).
    ///
    /// # Errors
    /// Runtime not found/loadable, model unreadable, or a contract violation.
    pub fn load(path: &Path) -> Result<Self, PolicyError> {
        Self::load_with_threads(path, 1)
    }

    /// As [`OnnxPolicy::load`] with `threads` intra-op threads.
    ///
    /// # Errors
    /// As [`OnnxPolicy::load`].
    pub fn load_with_threads(path: &Path, threads: usize) -> Result<Self, PolicyError> {
        let env = runtime::environment()?;
        let load_err = |e: &dyn std::fmt::Display| PolicyError::ModelLoad {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        if !path.is_file() {
            return Err(load_err(&"no such file"));
        }
        let session = Session::builder(env)
            .map_err(|e| load_err(&e))?
            .with_optimization_level(GraphOptimizationLevel::All)
            .map_err(|e| load_err(&e))?
            .with_intra_threads(threads.max(1))
            .map_err(|e| load_err(&e))?
            .commit_from_file(path)
            .map_err(|e| load_err(&e))?;
        let contract =
            contract::check(session.inputs(), session.outputs()).map_err(|v| PolicyError::Contract {
                path: path.to_path_buf(),
                what: v.what,
                expected: v.expected,
                found: v.found,
            })?;
        let meta = match session.metadata() {
            Ok(m) => PolicyMeta {
                obs_version: m.custom("teevtol.obs_version"),
                strategy: m.custom("teevtol.strategy"),
                wind_fields: m.custom("teevtol.wind_fields"),
                train_fields: m.custom("teevtol.train_fields"),
            },
            Err(_) => PolicyMeta::default(),
        };
        // The metadata, where present, must name the layout the input's
        // width is; a model without it (a bare SB3 export) is read by width.
        if let Some(v) = &meta.obs_version {
            if *v != contract.obs_version.to_string() {
                return Err(PolicyError::Contract {
                    path: path.to_path_buf(),
                    what: "metadata teevtol.obs_version".into(),
                    expected: format!(
                        "{} (the layout of its input width {})",
                        contract.obs_version, contract.obs_width
                    ),
                    found: v.clone(),
                });
            }
        }
        Ok(Self { session, contract, path: path.to_path_buf(), meta })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Observation width the model takes (22: layout 1, 79: layout 2).
    pub fn obs_width(&self) -> usize {
        self.contract.obs_width
    }

    /// Observation layout version the model takes.
    pub fn obs_version(&self) -> u32 {
        self.contract.obs_version
    }

    pub fn contract(&self) -> &Contract {
        &self.contract
    }

    pub fn form(&self) -> &OutputForm {
        &self.contract.form
    }

    pub fn meta(&self) -> &PolicyMeta {
        &self.meta
    }

    /// Number of ort calls a batch of `n` observations takes: one, unless
    /// the graph fixes its batch size (SB3's recipe fixes 1).
    pub fn calls_for(&self, n: usize) -> usize {
        match self.contract.fixed_batch {
            None => usize::from(n > 0),
            Some(b) => n.div_ceil(b),
        }
    }

    /// Runs the model on `obs`, row-major [N, width] with the width of its
    /// observation layout ([`OnnxPolicy::obs_width`]: 22, 79 or 187).
    ///
    /// # Errors
    /// [`PolicyError::ObsWidth`] if `obs.len()` is not a multiple of the width,
    /// [`PolicyError::Inference`] / [`PolicyError::BadOutput`] from the run.
    pub fn infer(&mut self, obs: &[f32]) -> Result<Inference, PolicyError> {
        let width = self.contract.obs_width;
        if !obs.len().is_multiple_of(width) {
            return Err(PolicyError::ObsWidth { expected: width, found: obs.len() % width });
        }
        let n = obs.len() / width;
        let view = ArrayView2::from_shape((n, width), obs)
            .map_err(|e| PolicyError::Inference { path: self.path.clone(), message: e.to_string() })?;
        let chunk = self.contract.fixed_batch.unwrap_or(n.max(1));
        let mut out = Inference {
            logits: matches!(self.contract.form, OutputForm::Logits { .. }).then(Vec::new),
            values: None,
            greedy: Vec::with_capacity(n),
        };
        if n == 0 {
            return Ok(out);
        }
        for rows in view.axis_chunks_iter(Axis(0), chunk) {
            if rows.nrows() == chunk {
                self.run_chunk(rows, rows.nrows(), &mut out)?;
            } else {
                // A graph with a fixed batch gets its last chunk zero-padded;
                // the padding rows' outputs are dropped.
                let mut padded = ndarray::Array2::<f32>::zeros((chunk, width));
                padded.slice_mut(ndarray::s![..rows.nrows(), ..]).assign(&rows);
                self.run_chunk(padded.view(), rows.nrows(), &mut out)?;
            }
        }
        Ok(out)
    }

    fn run_chunk(
        &mut self,
        rows: ArrayView2<f32>,
        keep: usize,
        out: &mut Inference,
    ) -> Result<(), PolicyError> {
        let n = rows.nrows();
        let path = self.path.clone();
        let run_err = |e: ort::Error| PolicyError::Inference { path: path.clone(), message: e.to_string() };
        let rows = rows.as_standard_layout();
        let input = TensorRef::from_array_view(rows.view()).map_err(run_err)?;
        let name = self.contract.input_name.clone();
        let outputs = self.session.run(ort::inputs![name.as_str() => input]).map_err(run_err)?;
        let bad = |output: &str, expected: String, found: String| PolicyError::BadOutput {
            path: self.path.clone(),
            output: output.to_string(),
            expected,
            found,
        };
        match self.contract.form {
            OutputForm::Logits { logits, value } => {
                let lname = &self.contract.output_names[logits];
                let (shape, data) = outputs[logits].try_extract_tensor::<f32>().map_err(run_err)?;
                if data.len() != n * N_ACTIONS {
                    return Err(bad(lname, format!("[{n}, {N_ACTIONS}]"), format!("{shape:?}")));
                }
                let data = &data[..keep * N_ACTIONS];
                for row in data.chunks_exact(N_ACTIONS) {
                    out.greedy.push(argmax(row));
                }
                if let Some(l) = out.logits.as_mut() {
                    l.extend_from_slice(data);
                }
                if let Some(vi) = value {
                    let (shape, v) = outputs[vi].try_extract_tensor::<f32>().map_err(run_err)?;
                    if v.len() != n {
                        let vname = &self.contract.output_names[vi];
                        return Err(bad(vname, format!("[{n}, 1]"), format!("{shape:?}")));
                    }
                    out.values.get_or_insert_with(Vec::new).extend_from_slice(&v[..keep]);
                }
            }
            OutputForm::Actions { actions, ty, .. } => {
                let aname = &self.contract.output_names[actions];
                let raw: Vec<i64> = match ty {
                    TensorElementType::Int64 => {
                        outputs[actions].try_extract_tensor::<i64>().map_err(run_err)?.1.to_vec()
                    }
                    TensorElementType::Int32 => outputs[actions]
                        .try_extract_tensor::<i32>()
                        .map_err(run_err)?
                        .1
                        .iter()
                        .map(|&a| i64::from(a))
                        .collect(),
                    other => return Err(bad(aname, "int64 or int32 actions".into(), format!("{other:?}"))),
                };
                if raw.len() != n {
                    return Err(bad(aname, format!("{n} actions"), format!("{}", raw.len())));
                }
                for a in raw.into_iter().take(keep) {
                    if !(0..N_ACTIONS as i64).contains(&a) {
                        return Err(bad(aname, format!("action index in 0..{N_ACTIONS}"), a.to_string()));
                    }
                    out.greedy.push(a as usize);
                }
            }
        }
        Ok(())
    }

    /// One action per observation row, chosen by `mode`.
    ///
    /// Sampling needs logits; an SB3 action export always yields its own
    /// (deterministic) actions, which [`OutputForm`]'s `Display` says.
    ///
    /// # Errors
    /// As [`OnnxPolicy::infer`].
    pub fn act<R: Rng>(
        &mut self,
        obs: &[f32],
        mode: ActionMode,
        rng: &mut R,
    ) -> Result<Vec<usize>, PolicyError> {
        Ok(self.act_masked(obs, None, mode, rng)?.0)
    }

    /// Whether [`OnnxPolicy::act_masked`] can apply an action mask: only a
    /// model with logits can (an SB3 action output has already chosen).
    pub fn maskable(&self) -> bool {
        matches!(self.contract.form, OutputForm::Logits { .. })
    }

    /// As [`OnnxPolicy::act`], with the logits of illegal actions set to
    /// −∞ before argmax or sampling when `mask` (row-major [N, 27], 1 =
    /// legal) is given. Returns the actions and whether the mask was
    /// applied (false for an SB3 action output, which cannot be masked).
    ///
    /// # Errors
    /// As [`OnnxPolicy::infer`]; [`PolicyError::ObsWidth`]-style length
    /// mismatch of the mask is a [`PolicyError::Case`].
    pub fn act_masked<R: Rng>(
        &mut self,
        obs: &[f32],
        mask: Option<&[u8]>,
        mode: ActionMode,
        rng: &mut R,
    ) -> Result<(Vec<usize>, bool), PolicyError> {
        choose(self.infer(obs)?, mask, mode, rng)
    }
}

/// The actions of an [`Inference`] (see [`OnnxPolicy::act_masked`]): kept
/// apart from the ort call so that several policies can infer at once and
/// still draw from one sampler in a fixed order.
///
/// # Errors
/// A mask whose length is not the logits' is a [`PolicyError::Case`].
pub fn choose<R: Rng>(
    inf: Inference,
    mask: Option<&[u8]>,
    mode: ActionMode,
    rng: &mut R,
) -> Result<(Vec<usize>, bool), PolicyError> {
    let Some(mut logits) = inf.logits else {
        return Ok((inf.greedy, false));
    };
    let masked = if let Some(m) = mask {
        if m.len() != logits.len() {
            return Err(PolicyError::Case(format!(
                "action mask of {} entries for {} logits ([N, {N_ACTIONS}] each)",
                m.len(),
                logits.len()
            )));
        }
        apply_mask(&mut logits, m);
        true
    } else {
        false
    };
    let actions = match mode {
        ActionMode::Sample => logits.chunks_exact(N_ACTIONS).map(|row| sample(row, rng)).collect(),
        ActionMode::Greedy if masked => logits.chunks_exact(N_ACTIONS).map(argmax).collect(),
        ActionMode::Greedy => inf.greedy,
    };
    Ok((actions, masked))
}

/// Sets the logit of every illegal action (mask byte 0) to −∞; a row whose
/// mask allows nothing is left as it is (the stay action is always legal in
/// the flight stage's masks, so this only guards foreign input).
pub fn apply_mask(logits: &mut [f32], mask: &[u8]) {
    for (row, m) in logits.chunks_exact_mut(N_ACTIONS).zip(mask.chunks_exact(N_ACTIONS)) {
        if m.iter().all(|&b| b == 0) {
            continue;
        }
        for (l, &b) in row.iter_mut().zip(m) {
            if b == 0 {
                *l = f32::NEG_INFINITY;
            }
        }
    }
}

/// Index of the largest logit; the first one on ties, NaN never wins.
pub fn argmax(row: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in row.iter().enumerate() {
        if x > row[best] || row[best].is_nan() {
            best = i;
        }
    }
    best
}

/// A draw from softmax(row), computed with the max subtracted for stability.
pub fn sample<R: Rng>(row: &[f32], rng: &mut R) -> usize {
    let m = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let weights: Vec<f64> = row.iter().map(|&x| f64::from(x - m).exp()).collect();
    let total: f64 = weights.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return argmax(row);
    }
    let mut u = rng.random::<f64>() * total;
    for (i, w) in weights.iter().enumerate() {
        if u < *w {
            return i;
        }
        u -= w;
    }
    row.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn argmax_takes_the_first_of_ties() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0, 2.0]), 1);
        assert_eq!(argmax(&[f32::NAN, 0.5, 0.2]), 1);
    }

    #[test]
    fn sampling_follows_the_softmax() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        // p = softmax([ln 1, ln 3]) = (0.25, 0.75).
        let row = [0.0f32, 3.0f32.ln()];
        let ones = (0..20_000).filter(|_| sample(&row, &mut rng) == 1).count();
        let p = ones as f64 / 20_000.0;
        assert!((p - 0.75).abs() < 0.015, "p(1) = {p}");
    }

    #[test]
    fn masking_removes_exactly_the_illegal_actions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        // Row 0: the best logit (26) is illegal; row 1: everything legal.
        let mut logits: Vec<f32> = (0..2 * N_ACTIONS).map(|i| (i % N_ACTIONS) as f32).collect();
        let mut mask = vec![1u8; 2 * N_ACTIONS];
        mask[26] = 0;
        mask[3] = 0;
        apply_mask(&mut logits, &mask);
        let rows: Vec<&[f32]> = logits.chunks_exact(N_ACTIONS).collect();
        assert_eq!(argmax(rows[0]), 25);
        assert_eq!(argmax(rows[1]), 26);
        for (a, &l) in rows[0].iter().enumerate() {
            assert_eq!(l == f32::NEG_INFINITY, a == 26 || a == 3, "action {a}");
        }
        assert!(rows[1].iter().all(|l| l.is_finite()));
        for _ in 0..2000 {
            let a = sample(rows[0], &mut rng);
            assert!(a != 26 && a != 3);
        }
    }

    #[test]
    fn sampling_never_picks_a_minus_infinity_logit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let row = [f32::NEG_INFINITY, 0.0, f32::NEG_INFINITY];
        assert!((0..1000).all(|_| sample(&row, &mut rng) == 1));
    }
}
