//! Loading what `teevtol eval` flies through: wind assets (by path or by
//! condition name), the evaluation pairs of an OD set, and the World.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use teevtol::city::{ObstacleDistances, OdSet};
use teevtol::flight::{EnergyConfig, OdPools, Scene, World};
use teevtol::plan::{pareto_front, shortest_path, CellGraph, Objective, PlannedPath};
use teevtol::report::Reference;

/// An evaluation pair of the OD set, as `teevtol eval` reports it.
#[derive(Debug, Clone)]
pub struct EvalPairSpec {
    pub name: String,
    pub class: String,
    pub origin: [usize; 3],
    pub dest: [usize; 3],
}

/// The `eval` pairs of an OD set, read (and schema-checked) by the city
/// stage's own loader so there is one reader of the format.
pub fn read_eval_pairs(path: &Path) -> anyhow::Result<Vec<EvalPairSpec>> {
    let set = OdSet::load(path).context("reading the OD set (make city writes it)")?;
    set.eval
        .into_iter()
        .map(|p| {
            let class = serde_json::to_value(p.class)?.as_str().unwrap_or_default().to_owned();
            Ok(EvalPairSpec { name: p.name, class, origin: p.origin, dest: p.dest })
        })
        .collect()
}

/// Paths for `--wind` arguments: an existing file, or a condition name
/// (`D090-S08`, `D90-8`) looked up as `<dir>/<canonical name>.h5`.
pub fn resolve_winds(args: &[String], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    args.iter().map(|a| super::args::resolve_wind(a, dir).with_context(|| format!("--wind {a}"))).collect()
}

/// One scene per asset on a shared grid; returns the world and the field names.
pub fn load_world(
    paths: &[PathBuf],
    energy: &EnergyConfig,
    pools: OdPools,
) -> anyhow::Result<(Arc<World>, Vec<String>)> {
    let mut scenes = Vec::new();
    let mut names = Vec::new();
    for p in paths {
        let field =
            teevtol::wind::read_asset(p).with_context(|| format!("reading wind asset {}", p.display()))?;
        let d = ObstacleDistances::compute(&field.grid, &field.solid);
        let scene = Scene::from_parts(&field, [&d.front, &d.back, &d.left, &d.right, &d.up, &d.down])
            .with_context(|| format!("building the scene of {}", p.display()))?;
        let name = if field.meta.name.is_empty() {
            p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
        } else {
            field.meta.name.clone()
        };
        names.push(name);
        scenes.push(scene);
    }
    let world = World::new(scenes, energy, pools).context("building the world from the wind assets")?;
    Ok((world, names))
}

/// Dijkstra-energy, Dijkstra-time and (optionally) the exact Pareto front of
/// one (field, pair), in kJ and s.
pub fn reference(world: &World, field: usize, pair: &EvalPairSpec, with_pareto: bool) -> Reference {
    let graph = CellGraph::new(&world.scenes[field], &world.model);
    let grid = world.grid();
    let (o, d) = (grid.index(pair.origin), grid.index(pair.dest));
    let costs = |p: PlannedPath| (p.energy_j() / 1e3, p.time_s());
    Reference {
        dijkstra_energy: shortest_path(&graph, Objective::Energy, o, d).map(costs),
        dijkstra_time: shortest_path(&graph, Objective::Time, o, d).map(costs),
        pareto: if with_pareto {
            pareto_front(&graph, o, d).points.iter().map(|p| (p.energy_j / 1e3, p.time_s)).collect()
        } else {
            Vec::new()
        },
    }
}
