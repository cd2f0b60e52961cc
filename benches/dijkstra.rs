//! `make bench-dijkstra`: single-source Dijkstra (energy) over the implicit
//! 26-neighbour graph of a seeded ~1M-voxel synthetic city, full solve from
//! one origin to every cell. Then, when the shipped assets are there (or
//! `--city-only`), the many-pair references on the city grid (see
//! `city_references`). With `--export DIR` it also writes the same
//! graph as CSR arrays (edge weights from THE move cost) and our distances,
//! so pipeline/bench/bench_dijkstra.py can time scipy.sparse.csgraph.dijkstra
//! on exactly this graph and check it finds the same distances. With
//! `--serve` it builds the same graph and then runs one full solve per line
//! read on stdin, answering each with its time: the Python script drives it
//! so that our solves and scipy's alternate rep by rep (the shared VM drifts
//! by tens of per cent between separate timing windows; interleaved pairs
//! see the same drift), without counting process start-up or graph setup.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::EnergyConfig;
use teevtol::plan::{dijkstra, dijkstra_threads, CellGraph, Objective};

mod common;
use common::{cpu_s, thread_cpu_s};

fn write_raw<T: Copy>(path: &PathBuf, data: &[T]) {
    // Plain little-endian arrays for numpy.fromfile; x86-64 is little-endian.
    let bytes =
        unsafe { std::slice::from_raw_parts(data.as_ptr() as *const u8, std::mem::size_of_val(data)) };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).expect("create export file"));
    f.write_all(bytes).expect("write export file");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--serve") {
        serve_voxel_solves();
        return;
    }
    if !args.iter().any(|a| a == "--city-only") {
        voxel_million(&args);
    }
    if !args.iter().any(|a| a == "--voxel-only") {
        city_references();
    }
}

/// `--quick`: point-to-point figures only.
fn args_city_quick() -> bool {
    std::env::args().any(|a| a == "--quick")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The shipped city grid with every shipped wind field, and 300 pairs with
/// the population's class mix (the 192 training-pool pairs and the first
/// 108 of them reversed: distinct destinations, as in a fresh population).
/// Prints, each next to the per-pair Dijkstra it replaces in the same run:
/// point-to-point query latency (A* energy, lexicographic time), the
/// references of every field x pair (energy + lexicographic time), and what
/// the exact Pareto front costs per pair.
fn city_references() {
    use teevtol::city::OdPair;
    use teevtol::flight::load_world;
    use teevtol::plan::{
        astar, lexicographic_time_path, references, shortest_path, LowerBound, RefRequest, Workspace,
    };
    let winds: Vec<PathBuf> = std::fs::read_dir("assets/winds")
        .map(|d| {
            let mut v: Vec<PathBuf> = d
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "h5"))
                .collect();
            v.sort();
            v
        })
        .unwrap_or_default();
    let od = std::path::Path::new("assets/od/helsinki.json");
    if winds.is_empty() || !od.is_file() {
        println!("city references: skipped (no assets/winds/*.h5 or assets/od/helsinki.json)");
        return;
    }
    let aw = load_world(&winds, od, &EnergyConfig::default()).expect("shipped assets load");
    let world = &aw.world;
    let grid = world.grid();
    let pool: Vec<OdPair> = world.pools.stages.iter().flatten().cloned().collect();
    let mut pairs = pool.clone();
    pairs.extend(pool.iter().take(300 - pool.len().min(300)).map(OdPair::reversed));
    let nf = world.scenes.len();
    println!(
        "city references: grid {:?} ({} cells), {} fields, {} pairs, {} rayon threads",
        grid.shape,
        grid.n_cells(),
        nf,
        pairs.len(),
        rayon::current_num_threads()
    );

    // Point-to-point latency, one thread, the strongest-wind field (last by name).
    let field = nf - 1;
    let g = CellGraph::new(&world.scenes[field], &world.model);
    let mut ws = Workspace::new(g.n_cells());
    let mut t_dij = vec![];
    let mut want = vec![];
    for p in &pairs {
        let (o, d) = (grid.index(p.origin), grid.index(p.dest));
        let c0 = thread_cpu_s();
        let b = shortest_path(&g, Objective::Energy, o, d).expect("reachable");
        t_dij.push(thread_cpu_s() - c0);
        want.push(b.energy_j());
    }
    let dij_med = median(&mut t_dij.clone());
    for k in [0usize, 8, 16] {
        let t0 = Instant::now();
        let bound = LowerBound::new(&g, Objective::Energy).with_landmarks(&g, Objective::Energy, k);
        let bound_s = t0.elapsed().as_secs_f64();
        let (mut t_astar, mut expanded) = (vec![], vec![]);
        let mut worst_rel = 0.0f64;
        for (p, w) in pairs.iter().zip(&want) {
            let (o, d) = (grid.index(p.origin), grid.index(p.dest));
            let c0 = thread_cpu_s();
            let a = astar(&g, Objective::Energy, &bound, o, d, &mut ws).expect("reachable");
            t_astar.push(thread_cpu_s() - c0);
            expanded.push(ws.expanded as f64);
            worst_rel = worst_rel.max((a.energy_j() - w).abs() / w);
        }
        let p95 = {
            let mut v = t_astar.clone();
            v.sort_by(f64::total_cmp);
            v[v.len() * 95 / 100]
        };
        println!(
            "point-to-point energy on {} ({} pairs, 1 thread): A* with {k} landmarks median {:.2} CPU-ms (p95 {:.2} ms, {:.0} nodes expanded median; bound built once per field in {:.0} ms) vs Dijkstra (early stop) median {:.2} CPU-ms = {:.1}x; max relative difference {:.1e} (target <= 5 ms median; per-query thread CPU time, which load inflates least)",
            world.scenes[field].name,
            pairs.len(),
            median(&mut t_astar.clone()) * 1e3,
            p95 * 1e3,
            median(&mut expanded),
            bound_s * 1e3,
            dij_med * 1e3,
            dij_med / median(&mut t_astar),
            worst_rel,
        );
    }
    let (mut t_lex, mut t_dij_t) = (vec![], vec![]);
    for p in &pairs {
        let (o, d) = (grid.index(p.origin), grid.index(p.dest));
        let c0 = thread_cpu_s();
        let l = lexicographic_time_path(&g, o, d).expect("reachable");
        t_lex.push(thread_cpu_s() - c0);
        let c0 = thread_cpu_s();
        let t = shortest_path(&g, Objective::Time, o, d).expect("reachable");
        t_dij_t.push(thread_cpu_s() - c0);
        assert!((l.time_s() - t.time_s()).abs() < 1e-9 && l.energy_j() <= t.energy_j() * (1.0 + 1e-12));
    }
    println!(
        "point-to-point lexicographic time (fastest, least energy among the fastest) median {:.2} CPU-ms vs Dijkstra time (early stop, arbitrary among the fastest) median {:.2} CPU-ms",
        median(&mut t_lex) * 1e3,
        median(&mut t_dij_t) * 1e3,
    );
    if args_city_quick() {
        return;
    }

    // Every field x pair: the many-pair API against per-pair Dijkstra (as
    // `teevtol eval` computed them before), the latter on two fields and scaled.
    let fields: Vec<usize> = (0..nf).collect();
    let (t0, c0) = (Instant::now(), cpu_s());
    let refs = references(world, &fields, &pairs, RefRequest::default());
    let (api_s, api_cpu) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    let sample = [0, nf - 1];
    let (t0, c0) = (Instant::now(), cpu_s());
    let mut worst = 0.0f64;
    for &f in &sample {
        let g = CellGraph::new(&world.scenes[f], &world.model);
        for (i, p) in pairs.iter().enumerate() {
            let (o, d) = (grid.index(p.origin), grid.index(p.dest));
            let e = shortest_path(&g, Objective::Energy, o, d).expect("reachable");
            let t = shortest_path(&g, Objective::Time, o, d).expect("reachable");
            let r = &refs[f][i];
            let (re, rt) = (r.energy.as_ref().expect("energy"), r.time.as_ref().expect("time"));
            worst = worst.max((re.energy_j() - e.energy_j()).abs() / e.energy_j());
            assert!((rt.time_s() - t.time_s()).abs() < 1e-9, "time reference equals Dijkstra-time");
        }
    }
    let (old_s, old_cpu) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    let scale = nf as f64 / sample.len() as f64;
    println!(
        "references, {nf} fields x {} pairs (energy + lexicographic time): many-pair API {:.2} s wall, {:.2} CPU-s; per-pair Dijkstra energy + time (1 thread) {:.2} s for {} fields -> {:.1} s for {nf} fields ({:.2} CPU-s scaled) = {:.1}x wall, {:.1}x CPU; max relative energy difference {:.1e}",
        pairs.len(),
        api_s,
        api_cpu,
        old_s,
        sample.len(),
        old_s * scale,
        old_cpu * scale,
        old_s * scale / api_s,
        old_cpu * scale / api_cpu.max(1e-9),
        worst,
    );

    // The exact front: per pair, BOA* with both reverse searches of its own
    // (pareto_front) against the API (time-to-go shared by the fields).
    let few: Vec<OdPair> = pairs.iter().step_by(30).cloned().collect();
    let (t0, c0) = (Instant::now(), cpu_s());
    let front_refs = references(world, &sample, &few, RefRequest { energy: true, time: true, pareto: true });
    let (par_s, par_cpu) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    let t0 = Instant::now();
    let mut points = 0;
    for (k, &f) in sample.iter().enumerate() {
        let g = CellGraph::new(&world.scenes[f], &world.model);
        for (i, p) in few.iter().enumerate() {
            let front = teevtol::plan::pareto_front(&g, grid.index(p.origin), grid.index(p.dest));
            let api = front_refs[k][i].pareto.as_ref().expect("front");
            assert_eq!(front.points.len(), api.points.len(), "same front");
            points += front.points.len();
        }
    }
    let old_par = t0.elapsed().as_secs_f64();
    let n = (sample.len() * few.len()) as f64;
    println!(
        "Pareto fronts ({} field x pair, {:.1} points each): API {:.1} ms per pair wall ({:.1} CPU-ms), per-pair pareto_front (1 thread) {:.1} ms; a population of {nf} x {} pairs would take {:.0} s wall with the API",
        n,
        points as f64 / n,
        par_s / n * 1e3,
        par_cpu / n * 1e3,
        old_par / n * 1e3,
        pairs.len(),
        par_s / n * (nf * pairs.len()) as f64,
    );
}

/// The seeded ~1M-voxel synthetic city of the full-solve figures and the
/// source cell (the first pair's origin); the same in every mode.
fn voxel_world() -> (std::sync::Arc<teevtol::flight::World>, SyntheticSpec, usize) {
    let spec = SyntheticSpec {
        shape: [128, 128, 64],
        spacing_m: 10.0,
        wind_m_s: [12.0, 4.0],
        n_pairs: 1,
        building_cover: 0.12,
        ..Default::default()
    };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let source = world.grid().index(world.pools.stages.iter().flatten().next().expect("a pair").origin);
    (world, spec, source)
}

/// XOR of the distances' bit patterns: equal for two solves only if they
/// found the same distances bit for bit (with overwhelming likelihood), so
/// the served solves can be checked against the exported distances cheaply.
fn dist_fingerprint(dist: &[f64]) -> u64 {
    dist.iter().fold(0, |acc, d| acc ^ d.to_bits())
}

/// `--serve`: prints `ready` once the graph is built, then for each line on
/// stdin one full solve, answered with one line `wall_s thread_cpu_s
/// fingerprint` (hex); ends at end of input.
fn serve_voxel_solves() {
    use std::io::BufRead;
    let (world, _, source) = voxel_world();
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready").and_then(|_| out.flush()).expect("write to the driver");
    // One request per line: "solve" (one thread) or "solve N" (N threads).
    for line in std::io::stdin().lock().lines() {
        let line = line.expect("read from the driver");
        let threads = line.split_whitespace().nth(1).map_or(1, |t| t.parse().expect("solve [THREADS]"));
        let (t0, c0) = (Instant::now(), thread_cpu_s());
        let sp = dijkstra_threads(&g, Objective::Energy, source, &[], false, threads);
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), thread_cpu_s() - c0);
        writeln!(out, "{wall:.9} {cpu:.9} {:016x}", dist_fingerprint(&sp.dist))
            .and_then(|_| out.flush())
            .expect("write to the driver");
    }
}

fn voxel_million(args: &[String]) {
    let export = args.iter().position(|a| a == "--export").map(|i| PathBuf::from(&args[i + 1]));
    let (world, spec, source) = voxel_world();
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let n = g.n_cells();
    let n_free = (0..n).filter(|&i| g.is_free(i)).count();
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
    // The same solve with each large bucket split between two threads.
    let mut split = Vec::new();
    for _ in 0..5 {
        let t0 = Instant::now();
        let two = dijkstra_threads(&g, Objective::Energy, source, &[], false, 2);
        split.push(t0.elapsed().as_secs_f64());
        assert!(two.parent == sp.parent && dist_fingerprint(&two.dist) == dist_fingerprint(&sp.dist));
    }
    split.sort_by(f64::total_cmp);
    println!(
        "dijkstra teevtol, 2 threads (split buckets, same distances and parents bit for bit): full solve {:.3} s wall (best of 5; median {:.3} s), {:.2}x one thread (medians)",
        split[0], split[2], times[2] / split[2]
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
            "dist_fingerprint": format!("{:016x}", dist_fingerprint(&sp.dist)),
            // How bench_dijkstra.py starts this binary to time one solve per request.
            "serve_cmd": [std::env::current_exe().expect("own path"), PathBuf::from("--serve")],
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
