//! The 18 training areas and the origin-destination (OD) pair sets:
//! seeded samples of free cells at flight altitude, connected through free
//! space, classed near / mid / far by straight-line distance.
//!
//! Three disjoint groups of pairs: the training `pools`, the paper's
//! evaluation pairs OD1-3 (`eval`), and the evaluation `population`
//! (fresh pairs per class, drawn with their own seed after the others, so
//! adding it left the pools and OD1-3 of an existing seed unchanged).

use std::collections::HashSet;
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::error::CityError;
use crate::util::write_atomic;
use crate::Grid;

pub const OD_SCHEMA: &str = "teevtol-od/1";
/// Areas along the longer horizontal axis × along the shorter one.
pub const AREAS_LONG: usize = 6;
pub const AREAS_SHORT: usize = 3;

/// A rectangle of columns, half-open cell ranges `[start, end)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Area {
    pub id: usize,
    pub i_range: [usize; 2],
    pub j_range: [usize; 2],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OdClass {
    Near,
    Mid,
    Far,
}

impl OdClass {
    pub const ALL: [OdClass; 3] = [OdClass::Near, OdClass::Mid, OdClass::Far];

    /// The class as the OD file spells it (`near`, `mid`, `far`).
    pub const fn name(self) -> &'static str {
        match self {
            OdClass::Near => "near",
            OdClass::Mid => "mid",
            OdClass::Far => "far",
        }
    }
}

/// Name prefix of the training pool pairs (`pool-near-007`).
pub const POOL_PREFIX: &str = "pool";
/// Name prefix of the evaluation population's pairs (`pop-far-042`).
pub const POPULATION_PREFIX: &str = "pop";

/// The name of pair `i` of `class` in a group (`pool-near-007`): the one
/// naming rule of pool and population pairs.
pub fn pair_name(prefix: &str, class: OdClass, i: usize) -> String {
    format!("{prefix}-{}-{i:03}", class.name())
}

/// THE origin–destination pair of the crate: two free cells `[i, j, k]`,
/// their distance class and a name. OD1-3 carry their names in the file;
/// pool and population pairs are named on load by group, class and index
/// within the class (`pool-near-007`, `pop-far-042`), the names `teevtol
/// eval --pair` takes. The flight environment takes only the two cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdPair {
    pub name: String,
    pub class: OdClass,
    pub origin: [usize; 3],
    pub dest: [usize; 3],
    pub distance_m: f64,
    pub origin_area: usize,
    pub dest_area: usize,
}

impl OdPair {
    /// A pair of `grid` with its distance and areas computed from the grid
    /// (synthetic worlds and tests; OD files carry them).
    pub fn on_grid(
        grid: &Grid,
        name: String,
        class: OdClass,
        origin: [usize; 3],
        dest: [usize; 3],
    ) -> OdPair {
        let areas = areas(grid);
        OdPair {
            name,
            class,
            origin,
            dest,
            distance_m: cell_distance_m(grid, origin, dest),
            origin_area: area_of(&areas, origin[0], origin[1]),
            dest_area: area_of(&areas, dest[0], dest[1]),
        }
    }

    /// The same two cells flown the other way (`<name>-rev`).
    pub fn reversed(&self) -> OdPair {
        OdPair {
            name: format!("{}-rev", self.name),
            origin: self.dest,
            dest: self.origin,
            origin_area: self.dest_area,
            dest_area: self.origin_area,
            ..self.clone()
        }
    }
}

/// A pool or population pair as the OD file stores it: the class is the
/// list it is in and the name follows from its place there.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct PairRecord {
    origin: [usize; 3],
    dest: [usize; 3],
    distance_m: f64,
    origin_area: usize,
    dest_area: usize,
}

impl From<&OdPair> for PairRecord {
    fn from(p: &OdPair) -> Self {
        PairRecord {
            origin: p.origin,
            dest: p.dest,
            distance_m: p.distance_m,
            origin_area: p.origin_area,
            dest_area: p.dest_area,
        }
    }
}

/// Straight-line distance bounds of each class, `[lo, hi)` metres between
/// cell centres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DistanceBounds {
    pub near: [f64; 2],
    pub mid: [f64; 2],
    pub far: [f64; 2],
}

impl DistanceBounds {
    pub fn of(&self, class: OdClass) -> [f64; 2] {
        match class {
            OdClass::Near => self.near,
            OdClass::Mid => self.mid,
            OdClass::Far => self.far,
        }
    }

    pub fn classify(&self, d: f64) -> Option<OdClass> {
        OdClass::ALL.into_iter().find(|&c| {
            let [lo, hi] = self.of(c);
            d >= lo && d < hi
        })
    }
}

/// Pairs by class. Every pair's `class` is the list it is in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pools {
    pub near: Vec<OdPair>,
    pub mid: Vec<OdPair>,
    pub far: Vec<OdPair>,
}

/// [`Pools`] as the OD file stores them.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct PoolsRecord {
    near: Vec<PairRecord>,
    mid: Vec<PairRecord>,
    far: Vec<PairRecord>,
}

impl PoolsRecord {
    fn of(&self, class: OdClass) -> &[PairRecord] {
        match class {
            OdClass::Near => &self.near,
            OdClass::Mid => &self.mid,
            OdClass::Far => &self.far,
        }
    }

    fn from_pools(p: &Pools) -> Self {
        let rec = |v: &[OdPair]| v.iter().map(PairRecord::from).collect();
        PoolsRecord { near: rec(&p.near), mid: rec(&p.mid), far: rec(&p.far) }
    }

    /// The pools, every pair named `<prefix>-<class>-<index within the class>`.
    fn into_pools(self, prefix: &str) -> Pools {
        let mut pools = Pools::default();
        for class in OdClass::ALL {
            let pairs = self
                .of(class)
                .iter()
                .map(|r| OdPair {
                    name: String::new(),
                    class,
                    origin: r.origin,
                    dest: r.dest,
                    distance_m: r.distance_m,
                    origin_area: r.origin_area,
                    dest_area: r.dest_area,
                })
                .collect();
            pools.set_named(prefix, class, pairs);
        }
        pools
    }
}

impl Pools {
    pub fn of(&self, class: OdClass) -> &[OdPair] {
        match class {
            OdClass::Near => &self.near,
            OdClass::Mid => &self.mid,
            OdClass::Far => &self.far,
        }
    }

    /// Sets the pairs of `class`, naming them by [`pair_name`].
    fn set_named(&mut self, prefix: &str, class: OdClass, mut pairs: Vec<OdPair>) {
        for (i, p) in pairs.iter_mut().enumerate() {
            p.class = class;
            p.name = pair_name(prefix, class, i);
        }
        match class {
            OdClass::Near => self.near = pairs,
            OdClass::Mid => self.mid = pairs,
            OdClass::Far => self.far = pairs,
        }
    }

    /// Every pair with its class, near first.
    pub fn iter(&self) -> impl Iterator<Item = (OdClass, &OdPair)> {
        OdClass::ALL.into_iter().flat_map(move |c| self.of(c).iter().map(move |p| (c, p)))
    }
}

/// The evaluation population: fresh pairs per class, drawn from their own
/// seed, sharing no cell with a pool pair or OD1-3 (so no pair either).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Population {
    pub seed: u64,
    pub pairs: Pools,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct PopulationRecord {
    seed: u64,
    #[serde(flatten)]
    pairs: PoolsRecord,
}

/// The shipped OD asset (`assets/od/<city>.json`). Read and written through
/// its file form, which stores pool and population pairs without the class
/// and name they get here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "OdSetRecord", into = "OdSetRecord")]
pub struct OdSet {
    pub schema: String,
    pub city: String,
    pub grid: Grid,
    pub seed: u64,
    pub bounds_m: DistanceBounds,
    /// Origins and destinations have cell-centre heights in `[lo, hi]` m.
    pub altitude_m: [f64; 2],
    pub areas: Vec<Area>,
    pub pools: Pools,
    /// The paper's evaluation pairs OD1-3.
    pub eval: Vec<OdPair>,
    /// Absent in sets written before the population existed.
    pub population: Option<Population>,
}

/// [`OdSet`] as the file stores it (field order = the file's key order).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct OdSetRecord {
    schema: String,
    city: String,
    grid: Grid,
    seed: u64,
    bounds_m: DistanceBounds,
    altitude_m: [f64; 2],
    areas: Vec<Area>,
    pools: PoolsRecord,
    eval: Vec<OdPair>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    population: Option<PopulationRecord>,
}

impl From<OdSetRecord> for OdSet {
    fn from(r: OdSetRecord) -> Self {
        OdSet {
            schema: r.schema,
            city: r.city,
            grid: r.grid,
            seed: r.seed,
            bounds_m: r.bounds_m,
            altitude_m: r.altitude_m,
            areas: r.areas,
            pools: r.pools.into_pools(POOL_PREFIX),
            eval: r.eval,
            population: r
                .population
                .map(|p| Population { seed: p.seed, pairs: p.pairs.into_pools(POPULATION_PREFIX) }),
        }
    }
}

impl From<OdSet> for OdSetRecord {
    fn from(s: OdSet) -> Self {
        OdSetRecord {
            pools: PoolsRecord::from_pools(&s.pools),
            population: s
                .population
                .as_ref()
                .map(|p| PopulationRecord { seed: p.seed, pairs: PoolsRecord::from_pools(&p.pairs) }),
            schema: s.schema,
            city: s.city,
            grid: s.grid,
            seed: s.seed,
            bounds_m: s.bounds_m,
            altitude_m: s.altitude_m,
            areas: s.areas,
            eval: s.eval,
        }
    }
}

/// How OD sets are drawn. Defaults: near [150, 400) m, mid [400, 800) m,
/// far from 800 m to the domain's diagonal; heights 10-60 m (above the
/// typical 5-7 storey roofs of central Helsinki, under the ceiling); 64
/// pairs per pool; a population of 100 pairs per class from its own seed
/// (300 flights per field: at 99 % success the 95 % Wilson interval of one
/// field is about [97.1, 99.7] %).
#[derive(Clone, Debug)]
pub struct OdConfig {
    pub seed: u64,
    pub pool_size: usize,
    /// Population pairs per class; 0 writes no population.
    pub population_size: usize,
    pub population_seed: u64,
    pub near_m: [f64; 2],
    pub mid_m: [f64; 2],
    pub far_min_m: f64,
    pub altitude_m: [f64; 2],
}

impl Default for OdConfig {
    fn default() -> Self {
        OdConfig {
            seed: 20240601,
            pool_size: 64,
            population_size: 100,
            population_seed: 20240602,
            near_m: [150.0, 400.0],
            mid_m: [400.0, 800.0],
            far_min_m: 800.0,
            altitude_m: [10.0, 60.0],
        }
    }
}

/// The 6 × 3 areas: 6 slabs along the longer horizontal axis, 3 along the
/// other, numbered row-major with the x slab fastest
/// (`id = slab_y * n_slabs_x + slab_x`).
pub fn areas(grid: &Grid) -> Vec<Area> {
    let [nx, ny, _] = grid.shape;
    let (ax, ay) = if nx >= ny { (AREAS_LONG, AREAS_SHORT) } else { (AREAS_SHORT, AREAS_LONG) };
    let mut out = Vec::with_capacity(ax * ay);
    for b in 0..ay {
        for a in 0..ax {
            out.push(Area {
                id: b * ax + a,
                i_range: [a * nx / ax, (a + 1) * nx / ax],
                j_range: [b * ny / ay, (b + 1) * ny / ay],
            });
        }
    }
    out
}

/// The area holding column (i, j).
pub fn area_of(areas: &[Area], i: usize, j: usize) -> usize {
    areas
        .iter()
        .find(|a| (a.i_range[0]..a.i_range[1]).contains(&i) && (a.j_range[0]..a.j_range[1]).contains(&j))
        .map_or(0, |a| a.id)
}

/// Connected components of the free cells (26-neighbour moves); solid cells
/// get `u32::MAX`.
pub fn free_components(grid: &Grid, solid: &[u8]) -> Vec<u32> {
    let mut label = vec![u32::MAX; grid.n_cells()];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for seed in 0..grid.n_cells() {
        if solid[seed] != 0 || label[seed] != u32::MAX {
            continue;
        }
        label[seed] = next;
        stack.push(seed);
        while let Some(c) = stack.pop() {
            let [i, j, k] = grid.cell(c).map(|v| v as i64);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let nb = [i + dx, j + dy, k + dz];
                        if !grid.contains(nb) {
                            continue;
                        }
                        let n = grid.index(nb.map(|v| v as usize));
                        if solid[n] == 0 && label[n] == u32::MAX {
                            label[n] = next;
                            stack.push(n);
                        }
                    }
                }
            }
        }
        next += 1;
    }
    label
}

pub fn cell_distance_m(grid: &Grid, a: [usize; 3], b: [usize; 3]) -> f64 {
    let (pa, pb) = (grid.centre(a), grid.centre(b));
    ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2) + (pa[2] - pb[2]).powi(2)).sqrt()
}

/// Tries per class before giving up on filling a pool.
const MAX_TRIES_PER_CLASS: usize = 400_000;
/// Failed tries from one origin area before the next area gets its turn.
const MAX_MISSES_PER_AREA: usize = 5_000;

/// The flight band of a grid, by area, with its free components: what
/// every draw of pairs samples from.
struct Band<'a> {
    grid: &'a Grid,
    areas: Vec<Area>,
    comp: Vec<u32>,
    cells: Vec<usize>,
    by_area: Vec<Vec<usize>>,
    nonempty: Vec<usize>,
}

impl<'a> Band<'a> {
    fn new(grid: &'a Grid, solid: &[u8], altitude_m: [f64; 2]) -> Result<Self, CityError> {
        let areas = areas(grid);
        let comp = free_components(grid, solid);
        let nz = grid.shape[2];
        // Flight band: free cells with centre height in the band, above the
        // ground layer and below the top layer.
        let cells: Vec<usize> = (0..grid.n_cells())
            .filter(|&c| {
                let cell = grid.cell(c);
                let z = grid.centre(cell)[2];
                solid[c] == 0 && cell[2] >= 1 && cell[2] + 1 < nz && z >= altitude_m[0] && z <= altitude_m[1]
            })
            .collect();
        if cells.is_empty() {
            return Err(CityError::OdSampling(format!(
                "no free cell with centre height in {altitude_m:?} m inside grid {:?}",
                grid.shape
            )));
        }
        let mut by_area: Vec<Vec<usize>> = vec![Vec::new(); areas.len()];
        for &c in &cells {
            let [i, j, _] = grid.cell(c);
            by_area[area_of(&areas, i, j)].push(c);
        }
        let nonempty: Vec<usize> = (0..areas.len()).filter(|&a| !by_area[a].is_empty()).collect();
        Ok(Band { grid, areas, comp, cells, by_area, nonempty })
    }

    /// Up to `want` distinct pairs with distance in `[lo, hi)`, neither cell
    /// in `excluded`. Origins are drawn area by area in turn so every area
    /// contributes; destinations uniformly among the band's cells, kept when
    /// in the origin's connected component. Returns the pairs and the tries.
    fn draw(
        &self,
        rng: &mut ChaCha8Rng,
        class: OdClass,
        [lo, hi]: [f64; 2],
        want: usize,
        excluded: &HashSet<[usize; 3]>,
    ) -> (Vec<OdPair>, usize) {
        let grid = self.grid;
        let mut found: Vec<OdPair> = Vec::with_capacity(want);
        let mut tries = 0;
        let mut turn = 0;
        let mut misses_here = 0;
        while found.len() < want && tries < MAX_TRIES_PER_CLASS {
            tries += 1;
            // An area that cannot produce this class (no destination far
            // enough from it) must not stall the others.
            misses_here += 1;
            if misses_here > MAX_MISSES_PER_AREA {
                turn += 1;
                misses_here = 0;
            }
            let area = self.nonempty[turn % self.nonempty.len()];
            let o = self.by_area[area][rng.random_range(0..self.by_area[area].len())];
            let d = self.cells[rng.random_range(0..self.cells.len())];
            if o == d || self.comp[o] != self.comp[d] {
                continue;
            }
            let (oc, dc) = (grid.cell(o), grid.cell(d));
            let dist = cell_distance_m(grid, oc, dc);
            if dist < lo
                || dist >= hi
                || excluded.contains(&oc)
                || excluded.contains(&dc)
                || found.iter().any(|p| p.origin == oc && p.dest == dc)
            {
                continue;
            }
            turn += 1;
            misses_here = 0;
            found.push(OdPair {
                // Named once the class's list is complete (`Pools::set_named`).
                name: String::new(),
                class,
                origin: oc,
                dest: dc,
                distance_m: dist,
                origin_area: area_of(&self.areas, oc[0], oc[1]),
                dest_area: area_of(&self.areas, dc[0], dc[1]),
            });
        }
        (found, tries)
    }
}

/// Draws the OD set. Each class gets `pool_size` training pairs plus one
/// evaluation pair (the class's median-distance candidate, kept out of the
/// pool): OD1 near, OD2 mid, OD3 far. Then, from `population_seed`, the
/// population: `population_size` pairs per class none of whose cells is a
/// cell of a pool pair or of OD1-3.
///
/// # Errors
/// [`CityError::OdSampling`] when the band holds no free cell or a class
/// gets no pair at all (the domain is too small for its bounds).
pub fn sample_od_set(city: &str, grid: &Grid, solid: &[u8], cfg: &OdConfig) -> Result<OdSet, CityError> {
    if solid.len() != grid.n_cells() {
        return Err(CityError::MaskSize { shape: grid.shape, expected: grid.n_cells(), found: solid.len() });
    }
    let band = Band::new(grid, solid, cfg.altitude_m)?;
    let up = grid.upper();
    let diag = ((up[0] - grid.origin[0]).powi(2)
        + (up[1] - grid.origin[1]).powi(2)
        + (up[2] - grid.origin[2]).powi(2))
    .sqrt();
    let bounds = DistanceBounds {
        near: cfg.near_m,
        mid: cfg.mid_m,
        far: [cfg.far_min_m, diag.max(cfg.far_min_m) + 1.0],
    };
    let no_pair = |class: OdClass, what: &str, tries: usize| {
        let [lo, hi] = bounds.of(class);
        CityError::OdSampling(format!(
            "no {class:?} {what} pair ({lo}..{hi} m) found among {} flight-band cells in {tries} tries",
            band.cells.len()
        ))
    };

    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut pools = Pools::default();
    let mut eval = Vec::new();
    for (n, class) in OdClass::ALL.into_iter().enumerate() {
        let (mut found, tries) =
            band.draw(&mut rng, class, bounds.of(class), cfg.pool_size + 1, &HashSet::new());
        if found.is_empty() {
            return Err(no_pair(class, "pool", tries));
        }
        let mut order: Vec<usize> = (0..found.len()).collect();
        order.sort_by(|&a, &b| found[a].distance_m.total_cmp(&found[b].distance_m));
        let median = order[order.len() / 2];
        let e = found.remove(median);
        eval.push(OdPair { name: format!("OD{}", n + 1), ..e });
        found.truncate(cfg.pool_size);
        pools.set_named(POOL_PREFIX, class, found);
    }

    let mut set = OdSet {
        schema: OD_SCHEMA.to_string(),
        city: city.to_string(),
        grid: *grid,
        seed: cfg.seed,
        bounds_m: bounds.clone(),
        altitude_m: cfg.altitude_m,
        areas: band.areas.clone(),
        pools,
        eval,
        population: None,
    };
    if cfg.population_size > 0 {
        let excluded = set.training_and_eval_cells();
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.population_seed);
        let mut pairs = Pools::default();
        for class in OdClass::ALL {
            let (found, tries) =
                band.draw(&mut rng, class, set.bounds_m.of(class), cfg.population_size, &excluded);
            if found.is_empty() {
                return Err(no_pair(class, "population", tries));
            }
            pairs.set_named(POPULATION_PREFIX, class, found);
        }
        set.population = Some(Population { seed: cfg.population_seed, pairs });
    }
    Ok(set)
}

impl OdSet {
    /// Reads and checks an OD set: schema, 18 areas, cells inside the grid.
    ///
    /// # Errors
    /// [`CityError::Io`], [`CityError::Json`] or [`CityError::Schema`].
    pub fn load(path: impl AsRef<Path>) -> Result<OdSet, CityError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| CityError::io(path, e))?;
        let set: OdSet = serde_json::from_str(&text).map_err(|e| CityError::Json {
            path: path.to_owned(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        })?;
        if set.schema != OD_SCHEMA {
            return Err(CityError::Schema { path: path.to_owned(), expected: OD_SCHEMA, found: set.schema });
        }
        let bad = |message: String| CityError::Json { path: path.to_owned(), message };
        if set.areas.len() != AREAS_LONG * AREAS_SHORT {
            return Err(bad(format!(
                "expected {} areas, found {}",
                AREAS_LONG * AREAS_SHORT,
                set.areas.len()
            )));
        }
        let named = |group: &'static str| {
            move |(c, p): (OdClass, &OdPair)| (format!("{group} {c:?} pair"), p.origin, p.dest)
        };
        let population = set.population.as_ref().map(|p| &p.pairs);
        let all = set
            .pools
            .iter()
            .map(named("pool"))
            .chain(set.eval.iter().map(|e| (format!("eval pair {}", e.name), e.origin, e.dest)))
            .chain(population.into_iter().flat_map(|p| p.iter().map(named("population"))));
        for (what, o, d) in all {
            for c in [o, d] {
                if !set.grid.contains(c.map(|v| v as i64)) {
                    return Err(bad(format!(
                        "{what} {o:?} -> {d:?}: cell {c:?} lies outside grid shape {:?}",
                        set.grid.shape
                    )));
                }
            }
            if o == d {
                return Err(bad(format!("{what} {o:?} -> {d:?}: origin and destination are the same cell")));
            }
        }
        if let Some(pop) = population {
            let taken: HashSet<([usize; 3], [usize; 3])> = set
                .pools
                .iter()
                .map(|(_, p)| (p.origin, p.dest))
                .chain(set.eval.iter().map(|e| (e.origin, e.dest)))
                .flat_map(|(o, d)| [(o, d), (d, o)])
                .collect();
            if let Some((c, p)) = pop.iter().find(|(_, p)| taken.contains(&(p.origin, p.dest))) {
                return Err(bad(format!(
                    "population {c:?} pair {:?} -> {:?} is also a pool or evaluation pair \
                     (the population must be disjoint from them)",
                    p.origin, p.dest
                )));
            }
        }
        Ok(set)
    }

    /// Writes the set atomically as pretty JSON.
    ///
    /// # Errors
    /// [`CityError::Io`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), CityError> {
        let path = path.as_ref();
        let text = serde_json::to_string_pretty(self).expect("OdSet serialises");
        write_atomic(path, text.as_bytes()).map_err(|e| CityError::io(path, e))
    }

    pub fn eval_pair(&self, name: &str) -> Option<&OdPair> {
        self.eval.iter().find(|e| e.name == name)
    }

    /// Every cell that is an endpoint of a pool pair or of OD1-3.
    pub fn training_and_eval_cells(&self) -> HashSet<[usize; 3]> {
        self.pools
            .iter()
            .map(|(_, p)| (p.origin, p.dest))
            .chain(self.eval.iter().map(|e| (e.origin, e.dest)))
            .flat_map(|(o, d)| [o, d])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eighteen_areas_partition_the_columns() {
        let g = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [23, 50, 5] };
        let a = areas(&g);
        assert_eq!(a.len(), 18);
        let mut count = vec![0; g.shape[0] * g.shape[1]];
        for ar in &a {
            for j in ar.j_range[0]..ar.j_range[1] {
                for i in ar.i_range[0]..ar.i_range[1] {
                    count[j * 23 + i] += 1;
                }
            }
        }
        assert!(count.iter().all(|&c| c == 1));
        // y is longer here: 3 slabs along x, 6 along y.
        assert_eq!(a[2].i_range[1], 23);
        assert_eq!(a[17].j_range[1], 50);
    }

    #[test]
    fn a_wall_splits_components() {
        let g = Grid { origin: [0.0; 3], spacing: [1.0; 3], shape: [5, 3, 3] };
        let mut solid = vec![0u8; g.n_cells()];
        for k in 0..3 {
            for j in 0..3 {
                solid[g.index([2, j, k])] = 1;
            }
        }
        let c = free_components(&g, &solid);
        assert_ne!(c[g.index([0, 0, 0])], c[g.index([4, 0, 0])]);
        assert_eq!(c[g.index([0, 0, 0])], c[g.index([1, 2, 2])]);
    }

    fn small_set(cfg: &OdConfig) -> (Grid, OdSet) {
        let g = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [120, 60, 6] };
        let mut solid = vec![0u8; g.n_cells()];
        // A block in the middle, so that free space is not trivial.
        for k in 0..4 {
            for j in 20..30 {
                for i in 50..60 {
                    solid[g.index([i, j, k])] = 1;
                }
            }
        }
        (g, sample_od_set("small", &g, &solid, cfg).unwrap())
    }

    #[test]
    fn population_shares_no_cell_with_pools_or_eval_pairs() {
        let cfg = OdConfig { pool_size: 16, population_size: 30, ..OdConfig::default() };
        let (_, set) = small_set(&cfg);
        let pop = set.population.as_ref().unwrap();
        let taken = set.training_and_eval_cells();
        assert_eq!(pop.seed, cfg.population_seed);
        for (_, p) in pop.pairs.iter() {
            assert!(!taken.contains(&p.origin) && !taken.contains(&p.dest), "{p:?}");
        }
        assert_eq!(pop.pairs.iter().count(), 90);
    }

    #[test]
    fn pairs_are_named_by_group_class_and_index_and_the_names_survive_a_round_trip() {
        let cfg = OdConfig { pool_size: 8, population_size: 5, ..OdConfig::default() };
        let (_, set) = small_set(&cfg);
        assert_eq!(set.pools.mid[3].name, "pool-mid-003");
        assert_eq!(set.population.as_ref().unwrap().pairs.far[4].name, "pop-far-004");
        assert_eq!(set.eval.iter().map(|e| e.name.as_str()).collect::<Vec<_>>(), ["OD1", "OD2", "OD3"]);
        for (class, p) in set.pools.iter().chain(set.population.as_ref().unwrap().pairs.iter()) {
            assert_eq!(p.class, class, "{p:?}");
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("od.json");
        set.save(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        // The file keeps its form: pool and population pairs carry no name or class.
        let raw: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert!(
            raw["pools"]["near"][0].get("name").is_none() && raw["pools"]["near"][0].get("class").is_none()
        );
        assert_eq!(raw["eval"][0]["name"], "OD1");
        let back = OdSet::load(&path).unwrap();
        let names = |s: &OdSet| s.pools.iter().map(|(_, p)| p.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&back), names(&set));
        let pop_names = |s: &OdSet| {
            s.population.as_ref().unwrap().pairs.iter().map(|(_, p)| p.name.clone()).collect::<Vec<_>>()
        };
        assert_eq!(pop_names(&back), pop_names(&set));
        // Saved again, the file has the same form (no name or class written into pools).
        back.save(&path).unwrap();
        let again: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
        assert_eq!(keys(&again["pools"]["mid"][0]), keys(&raw["pools"]["mid"][0]));
        assert_eq!(keys(&again["population"]["far"][0]), keys(&raw["population"]["far"][0]));
    }

    #[test]
    fn load_refuses_same_cell_pairs_and_a_population_pair_that_is_a_pool_pair() {
        let cfg = OdConfig { pool_size: 8, population_size: 5, ..OdConfig::default() };
        let (_, set) = small_set(&cfg);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("od.json");
        set.save(&path).unwrap();
        OdSet::load(&path).unwrap();

        let mut same = set.clone();
        same.eval[1].dest = same.eval[1].origin;
        same.save(&path).unwrap();
        let e = OdSet::load(&path).unwrap_err().to_string();
        assert!(e.contains("eval pair OD2") && e.contains("same cell"), "{e}");

        let mut overlap = set.clone();
        let pool = overlap.pools.mid[3].clone();
        // Reversed: the same two cells flown the other way is the same pair.
        overlap.population.as_mut().unwrap().pairs.mid[0] = pool.reversed();
        overlap.save(&path).unwrap();
        let e = OdSet::load(&path).unwrap_err().to_string();
        assert!(e.contains("population Mid pair") && e.contains("disjoint"), "{e}");
    }
}
