//! What `teevtol eval` flies: wind assets by path or condition name, the
//! pairs of an OD set (the paper's OD1-3, the training pools or the
//! evaluation population, optionally a seeded sample), the class of each
//! field for a policy, and the planner references of many pairs.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use teevtol::city::{OdPair, OdSet};
use teevtol::flight::World;
use teevtol::foam::Condition;
use teevtol::plan::{self, PlannedPath, RefRequest};
use teevtol::report::Reference;
use teevtol::wind::WindMeta;

/// Which pairs of the OD set are flown.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairSet {
    /// The paper's evaluation pairs OD1-OD3 (Table I).
    Eval,
    /// The training pools (what the policies were trained on).
    Pools,
    /// The evaluation population: fresh pairs, disjoint from pools and OD1-3.
    Population,
}

impl PairSet {
    pub fn name(self) -> &'static str {
        match self {
            PairSet::Eval => "eval",
            PairSet::Pools => "pools",
            PairSet::Population => "population",
        }
    }
}

/// The pairs of `set` (named by the OD set: `OD1`, `pool-near-007`, `pop-far-042`),
/// restricted to `names` when given, then (`sample = Some(n)`) n of them
/// drawn without replacement with `seed`, in their original order.
///
/// # Errors
/// No population in the file, an unknown name, or a sample larger than the set.
pub fn select_pairs(
    od: &OdSet,
    od_path: &Path,
    set: PairSet,
    names: &[String],
    sample: Option<usize>,
    seed: u64,
) -> anyhow::Result<Vec<OdPair>> {
    let all: Vec<OdPair> = match set {
        PairSet::Eval => od.eval.clone(),
        PairSet::Pools => od.pools.iter().map(|(_, p)| p.clone()).collect(),
        PairSet::Population => {
            let Some(pop) = &od.population else {
                bail!(
                    "{} has no evaluation population (written by `teevtol city` since the population \
                     was added; rerun `make city`)",
                    od_path.display()
                );
            };
            pop.pairs.iter().map(|(_, p)| p.clone()).collect()
        }
    };
    let mut chosen = if names.is_empty() {
        all
    } else {
        let mut v = Vec::new();
        for n in names {
            match all.iter().find(|p| &p.name == n) {
                Some(p) => v.push(p.clone()),
                None => {
                    return Err(super::exit::usage(format!(
                        "--pair {n}: not among the {} pairs of {} (e.g. {})",
                        set.name(),
                        od_path.display(),
                        all.iter().take(3).map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
                    )))
                }
            }
        }
        v
    };
    if let Some(n) = sample {
        if n == 0 || n > chosen.len() {
            bail!("--sample-pairs {n}: the {} set has {} pairs", set.name(), chosen.len());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut idx = rand::seq::index::sample(&mut rng, chosen.len(), n).into_vec();
        idx.sort_unstable();
        chosen = idx.into_iter().map(|i| chosen[i].clone()).collect();
    }
    if chosen.is_empty() {
        bail!("{}: no {} pairs", od_path.display(), set.name());
    }
    Ok(chosen)
}

/// Whether a field's condition is one of the paper's 20 (4-20 m/s by 4,
/// towards 0/90/180/270°).
pub fn is_paper_condition(meta: &WindMeta, name: &str) -> bool {
    let (speed, dir) = if meta.speed_ms > 0.0 {
        (meta.speed_ms, meta.direction_deg)
    } else {
        match Condition::parse(name) {
            Ok(c) => (f64::from(c.speed_ms), f64::from(c.direction_deg)),
            Err(_) => return false,
        }
    };
    let dir = dir.rem_euclid(360.0);
    let on = |x: f64, set: &[f64]| set.iter().any(|v| (x - v).abs() < 1e-6);
    on(speed, &[4.0, 8.0, 12.0, 16.0, 20.0]) && on(dir, &[0.0, 90.0, 180.0, 270.0])
}

/// `trained` if the field is among the policy's training fields, `unseen`
/// if its condition is not one of the paper's 20, else `held-out`.
pub fn field_class(name: &str, meta: &WindMeta, trained: &[String]) -> &'static str {
    if trained.iter().any(|t| t == name) {
        "trained"
    } else if is_paper_condition(meta, name) {
        "held-out"
    } else {
        "unseen"
    }
}

/// Paths for `--wind` arguments: an existing file, or a condition name
/// (`D090-S08`, `D90-8`) looked up as `<dir>/<canonical name>.h5`.
pub fn resolve_winds(args: &[String], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    args.iter().map(|a| super::args::resolve_wind(a, dir).with_context(|| format!("--wind {a}"))).collect()
}

/// Planner references of every (field, pair) through the planners'
/// many-pair API (`plan::references`): the energy optimum, the
/// lexicographic time optimum (least energy among the time-optimal paths)
/// and, for the pairs where `pareto(k)`, the exact Pareto front. Indexed
/// `[field][pair]`.
pub fn references(world: &World, pairs: &[OdPair], pareto: &dyn Fn(usize) -> bool) -> Vec<Vec<Reference>> {
    let fields: Vec<usize> = (0..world.scenes.len()).collect();
    let mut out = vec![vec![Reference::default(); pairs.len()]; fields.len()];
    for with_front in [false, true] {
        let ks: Vec<usize> = (0..pairs.len()).filter(|&k| pareto(k) == with_front).collect();
        if ks.is_empty() {
            continue;
        }
        let od: Vec<OdPair> = ks.iter().map(|&k| pairs[k].clone()).collect();
        let request = RefRequest { energy: true, time: true, pareto: with_front };
        let found = plan::references(world, &fields, &od, request);
        for (f, row) in found.into_iter().enumerate() {
            for (j, r) in row.into_iter().enumerate() {
                let costs = |p: &PlannedPath| (p.energy_j() / 1e3, p.time_s());
                out[f][ks[j]] = Reference {
                    dijkstra_energy: r.energy.as_ref().map(costs),
                    dijkstra_time: r.time.as_ref().map(costs),
                    pareto: r
                        .pareto
                        .map(|front| front.points.iter().map(|p| (p.energy_j / 1e3, p.time_s)).collect())
                        .unwrap_or_default(),
                };
            }
        }
    }
    out
}
