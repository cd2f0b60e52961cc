//! `make bench-dijkstra`: single-source Dijkstra (energy) over the implicit
//! 26-neighbour graph of a seeded ~1M-voxel synthetic city, full solve from
//! one origin to every cell. With `--export DIR` it also writes the same
//! graph as CSR arrays (edge weights from THE move cost) and our distances,
//! so pipeline/bench/bench_dijkstra.py can time scipy.sparse.csgraph.dijkstra
//! on exactly this graph and check it finds the same distances.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::EnergyConfig;
use teevtol::plan::{dijkstra, CellGraph, Objective};

mod common;
use common::cpu_s;

fn write_raw<T: Copy>(path: &PathBuf, data: &[T]) {
    // Plain little-endian arrays for numpy.fromfile; x86-64 is little-endian.
    let bytes =
        unsafe { std::slice::from_raw_parts(data.as_ptr() as *const u8, std::mem::size_of_val(data)) };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).expect("create export file"));
    f.write_all(bytes).expect("write export file");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let export = args.iter().position(|a| a == "--export").map(|i| PathBuf::from(&args[i + 1]));
    let spec = SyntheticSpec {
        shape: [128, 128, 64],
        spacing_m: 10.0,
        wind_m_s: [12.0, 4.0],
        n_pairs: 1,
        building_cover: 0.12,
        ..Default::default()
    };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let n = g.n_cells();
    let n_free = (0..n).filter(|&i| g.is_free(i)).count();
    let source = world.grid().index(world.pools.stages.iter().flatten().next().expect("a pair").origin);
    println!("dijkstra grid {:?} = {} cells ({} free), source {source}", spec.shape, n, n_free);
    let mut times = Vec::new();
    let mut cpu = Vec::new();
    let mut result = None;
    for _ in 0..5 {
        let (t0, c0) = (Instant::now(), cpu_s());
        let sp = dijkstra(&g, Objective::Energy, source, None, false);
        times.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_s() - c0);
        result = Some(sp);
    }
    times.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let sp = result.expect("three runs");
    let reached = sp.dist.iter().filter(|d| d.is_finite()).count();
    println!(
        "dijkstra teevtol implicit graph: build 0 s (none), full solve {:.3} s wall (best of 5; median {:.3} s), {:.2} CPU-s (median), {} cells reached",
        times[0], times[2], cpu[2], reached
    );
    if let Some(dir) = export {
        std::fs::create_dir_all(&dir).expect("create export dir");
        let t0 = Instant::now();
        let mut indptr: Vec<i64> = Vec::with_capacity(n + 1);
        let mut indices: Vec<i32> = Vec::with_capacity(n_free * 26);
        let mut weights: Vec<f64> = Vec::with_capacity(n_free * 26);
        indptr.push(0);
        for u in 0..n {
            if g.is_free(u) {
                // Same neighbour order and cost as the planner.
                let c = world.grid().cell(u);
                for a in teevtol::flight::move_actions() {
                    let d = teevtol::flight::ACTION_OFFSETS[a];
                    let nb = [0, 1, 2].map(|i| c[i] as i64 + d[i] as i64);
                    if !world.grid().contains(nb) {
                        continue;
                    }
                    let v = world.grid().index(nb.map(|x| x as usize));
                    if g.is_free(v) {
                        indices.push(v as i32);
                        weights.push(g.weight(Objective::Energy, a, u, v));
                    }
                }
            }
            indptr.push(indices.len() as i64);
        }
        let build = t0.elapsed().as_secs_f64();
        write_raw(&dir.join("indptr.i64"), &indptr);
        write_raw(&dir.join("indices.i32"), &indices);
        write_raw(&dir.join("weights.f64"), &weights);
        write_raw(&dir.join("dist.f64"), &sp.dist);
        let meta = serde_json::json!({
            "n": n, "n_edges": indices.len(), "source": source, "shape": spec.shape,
            "teevtol_solve_s_best": times[0], "teevtol_solve_s_median": times[2], "teevtol_solve_cpu_s_median": cpu[2],
            "export_csr_build_s": build,
        });
        std::fs::write(dir.join("meta.json"), serde_json::to_string_pretty(&meta).expect("json"))
            .expect("write meta");
        println!(
            "dijkstra exported CSR ({} edges, built in {build:.2} s) to {}",
            indices.len(),
            dir.display()
        );
    }
}
