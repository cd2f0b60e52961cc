//! `CityMesh`: named closed triangle solids in the local metric frame, OBJ
//! reading (tobj) and writing, and the checks/repairs every mesh passes
//! before any stage uses it.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use super::error::CityError;
use crate::util::write_atomic;

/// One closed solid (or several disjoint closed shells) under one OBJ group.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshObject {
    pub name: String,
    pub vertices: Vec<[f64; 3]>,
    /// Counter-clockwise seen from outside (outward normals).
    pub triangles: Vec<[u32; 3]>,
}

/// Axis-aligned bounding box, metres.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    pub fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| self.max[a] - self.min[a])
    }
}

/// The city geometry every stage reads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CityMesh {
    pub objects: Vec<MeshObject>,
}

/// What [`CityMesh::load_obj_checked`] repaired.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RepairLog {
    /// Vertices merged because they had identical coordinates.
    pub welded_vertices: usize,
    /// Faces dropped because they had repeated vertices or zero area.
    pub dropped_degenerate_faces: usize,
    /// Faces flipped to agree with their neighbours' winding.
    pub flipped_faces: usize,
    /// Closed shells turned inside out (negative volume) and flipped.
    pub flipped_shells: usize,
    /// Faces dropped because the same triangle appeared twice.
    pub dropped_duplicate_faces: usize,
    /// Pairs of coincident, opposite faces dropped: the wall two touching
    /// solids share, inside their union.
    pub dropped_internal_face_pairs: usize,
    /// Objects whose shells touched along edges and were separated there.
    pub split_objects: usize,
    /// One line per repair or oddity, naming the object.
    pub notes: Vec<String>,
}

/// Horizontal and vertical extent limits of a plausible city in metres.
pub const MIN_EXTENT_M: f64 = 1.0;
pub const MAX_EXTENT_M: f64 = 50_000.0;

impl MeshObject {
    /// Signed enclosed volume (m³); positive for outward winding.
    pub fn signed_volume(&self) -> f64 {
        signed_volume(&self.vertices, &self.triangles)
    }

    pub fn bbox(&self) -> Option<Aabb> {
        bbox_of(self.vertices.iter())
    }
}

fn signed_volume(v: &[[f64; 3]], tris: &[[u32; 3]]) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize]);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum::<f64>()
        / 6.0
}

fn bbox_of<'a>(mut it: impl Iterator<Item = &'a [f64; 3]>) -> Option<Aabb> {
    let first = *it.next()?;
    let mut bb = Aabb { min: first, max: first };
    for p in it {
        for (a, &c) in p.iter().enumerate() {
            bb.min[a] = bb.min[a].min(c);
            bb.max[a] = bb.max[a].max(c);
        }
    }
    Some(bb)
}

impl CityMesh {
    /// Reads an OBJ with tobj and checks it (see [`CityMesh::load_obj_checked`]).
    ///
    /// # Errors
    /// As [`CityMesh::load_obj_checked`].
    pub fn load_obj(path: impl AsRef<Path>) -> Result<CityMesh, CityError> {
        Self::load_obj_checked(path).map(|(m, _)| m)
    }

    /// Reads an OBJ (each `o`/`g` one object; polygons are triangulated) and
    /// checks every object: finite vertices, indices in range, watertight
    /// (each edge shared by exactly two faces), consistent winding, positive
    /// volume, and a plausible overall extent in metres. Safe repairs are
    /// made and logged: identical vertices welded, degenerate faces dropped,
    /// faces flipped to match their neighbours, inward shells flipped.
    ///
    /// # Errors
    /// [`CityError`] naming the file, the object and the problem.
    pub fn load_obj_checked(path: impl AsRef<Path>) -> Result<(CityMesh, RepairLog), CityError> {
        let path = path.as_ref();
        // tobj reports a missing file as a generic open error; say which file.
        std::fs::metadata(path).map_err(|e| CityError::io(path, e))?;
        let opts = tobj::LoadOptions {
            triangulate: true,
            ignore_points: true,
            ignore_lines: true,
            ..Default::default()
        };
        let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| {
            // tobj names no line or index; find the face it refused.
            let found = match e {
                tobj::LoadError::FaceVertexOutOfBounds => {
                    std::fs::read(path).ok().and_then(|b| find_bad_face_index(path, &b))
                }
                _ => None,
            };
            found.unwrap_or_else(|| CityError::ObjParse { path: path.to_owned(), message: e.to_string() })
        })?;
        let mut objects = Vec::new();
        for m in models {
            let vertices: Vec<[f64; 3]> =
                m.mesh.positions.chunks_exact(3).map(|p| [p[0] as f64, p[1] as f64, p[2] as f64]).collect();
            let triangles: Vec<[u32; 3]> =
                m.mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
            if triangles.is_empty() {
                continue;
            }
            objects.push(MeshObject { name: m.name, vertices, triangles });
        }
        CityMesh { objects }.checked(path)
    }

    /// Runs the checks and repairs of [`CityMesh::load_obj_checked`] on an
    /// in-memory mesh; `path` only labels the messages.
    ///
    /// # Errors
    /// As [`CityMesh::load_obj_checked`].
    pub fn checked(self, path: &Path) -> Result<(CityMesh, RepairLog), CityError> {
        self.checked_with(path, true)
    }

    /// As [`CityMesh::checked`] but without the topology repairs (dropping
    /// coincident faces, separating shells that touch along edges): for
    /// meshes this crate generates, where either would hide a bug.
    ///
    /// # Errors
    /// As [`CityMesh::load_obj_checked`].
    pub fn checked_strict(self, path: &Path) -> Result<(CityMesh, RepairLog), CityError> {
        self.checked_with(path, false)
    }

    fn checked_with(self, path: &Path, topology_repairs: bool) -> Result<(CityMesh, RepairLog), CityError> {
        if self.objects.iter().all(|o| o.triangles.is_empty()) {
            return Err(CityError::EmptyMesh { path: path.to_owned() });
        }
        for o in &self.objects {
            check_finite(o, path)?;
        }
        // The extent goes first: a city in degrees or millimetres has tiny
        // volumes and would otherwise be blamed on one building's shape.
        let raw = self.bbox().ok_or_else(|| CityError::EmptyMesh { path: path.to_owned() })?;
        check_extent(raw, path)?;
        let mut log = RepairLog::default();
        let mut objects = Vec::with_capacity(self.objects.len());
        for o in self.objects {
            objects.push(check_object(o, path, &mut log, topology_repairs)?);
        }
        let mesh = CityMesh { objects };
        // Again after the repairs, which may drop faces and their vertices.
        let bb = mesh.bbox().ok_or_else(|| CityError::EmptyMesh { path: path.to_owned() })?;
        check_extent(bb, path)?;
        if bb.min[2].abs() > 1.0 {
            log.notes.push(format!(
                "lowest vertex is at z = {:.2} m; the grid puts the ground at z = 0 (shift the OBJ if its z is an absolute elevation)",
                bb.min[2]
            ));
        }
        Ok((mesh, log))
    }

    pub fn bbox(&self) -> Option<Aabb> {
        bbox_of(self.objects.iter().flat_map(|o| o.vertices.iter()))
    }

    pub fn n_triangles(&self) -> usize {
        self.objects.iter().map(|o| o.triangles.len()).sum()
    }

    pub fn n_vertices(&self) -> usize {
        self.objects.iter().map(|o| o.vertices.len()).sum()
    }

    /// The OBJ text: a header comment, then per object a `g <name>` line, its
    /// `v` lines (0.1 mm precision) and `f` lines (1-based, global indices).
    /// Both tobj and OpenFOAM's OBJ reader (snappyHexMesh) take it; OpenFOAM
    /// turns each group into a surface region.
    pub fn to_obj_string(&self, header: &str) -> String {
        let mut s = String::with_capacity(64 * self.n_vertices() + 32 * self.n_triangles());
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        let mut base = 1usize;
        for o in &self.objects {
            let _ = writeln!(s, "g {}", o.name);
            for v in &o.vertices {
                let _ = writeln!(s, "v {:.4} {:.4} {:.4}", v[0], v[1], v[2]);
            }
            for t in &o.triangles {
                let _ = writeln!(
                    s,
                    "f {} {} {}",
                    t[0] as usize + base,
                    t[1] as usize + base,
                    t[2] as usize + base
                );
            }
            base += o.vertices.len();
        }
        s
    }

    /// Writes the OBJ atomically.
    ///
    /// # Errors
    /// [`CityError::Io`] when the file cannot be written.
    pub fn write_obj(&self, path: impl AsRef<Path>, header: &str) -> Result<(), CityError> {
        let path = path.as_ref();
        write_atomic(path, self.to_obj_string(header).as_bytes()).map_err(|e| CityError::io(path, e))
    }
}

/// The first face whose vertex index tobj must have refused (0, past the
/// vertices the file defines, or counting back past its first vertex), with
/// its 1-based line; `None` if no `f` line is out of range that way.
fn find_bad_face_index(path: &Path, bytes: &[u8]) -> Option<CityError> {
    let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    let is_vertex = |l: &str| l.split_whitespace().next() == Some("v");
    let n_total = lines.iter().filter(|l| std::str::from_utf8(l).is_ok_and(is_vertex)).count();
    // First pass against the whole file; then, since tobj resolves a face
    // when its group ends, against the vertices defined before the face.
    for whole_file in [true, false] {
        let mut before = 0usize;
        for (n, l) in lines.iter().enumerate() {
            let Ok(l) = std::str::from_utf8(l) else { continue };
            let mut words = l.split_whitespace();
            match words.next() {
                Some("v") => before += 1,
                Some("f") => {
                    for w in words {
                        let Ok(index) = w.split('/').next().unwrap_or("").parse::<i64>() else { continue };
                        let (limit, scope) = match (index < 0, whole_file) {
                            (true, _) => (before, "before this line"),
                            (false, true) => (n_total, "in the file"),
                            (false, false) => (before, "before this line"),
                        };
                        if index == 0 || index.unsigned_abs() > limit as u64 {
                            return Some(CityError::ObjFaceIndex {
                                path: path.to_owned(),
                                line: n + 1,
                                index,
                                n_vertices: limit,
                                scope,
                            });
                        }
                    }
                }
                _ => {}
            }
        }
    }
    None
}

fn check_finite(o: &MeshObject, path: &Path) -> Result<(), CityError> {
    for (i, v) in o.vertices.iter().enumerate() {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(CityError::NonFiniteVertex {
                path: path.to_owned(),
                object: o.name.clone(),
                vertex: i,
                value: format!("{v:?}"),
            });
        }
    }
    Ok(())
}

fn check_extent(bb: Aabb, path: &Path) -> Result<(), CityError> {
    let ext = bb.extent();
    let horizontal_ok = ext[..2].iter().all(|e| (MIN_EXTENT_M..=MAX_EXTENT_M).contains(e));
    if !horizontal_ok || ext[2] > MAX_EXTENT_M || ext[2] <= 0.0 {
        return Err(CityError::BadExtent {
            path: path.to_owned(),
            extent_m: ext,
            min_m: MIN_EXTENT_M,
            max_m: MAX_EXTENT_M,
        });
    }
    Ok(())
}

/// Welds, drops degenerate faces, checks edges, orients and checks volume.
fn check_object(
    o: MeshObject,
    path: &Path,
    log: &mut RepairLog,
    topology_repairs: bool,
) -> Result<MeshObject, CityError> {
    let name = o.name.clone();
    for (f, t) in o.triangles.iter().enumerate() {
        if let Some(&bad) = t.iter().find(|&&i| i as usize >= o.vertices.len()) {
            return Err(CityError::BadIndex {
                path: path.to_owned(),
                object: name,
                face: f,
                index: bad as usize,
                n_vertices: o.vertices.len(),
            });
        }
    }

    // Weld identical positions so faces written with their own vertex copies
    // (STL-style exports) still share edges.
    let mut remap = vec![0u32; o.vertices.len()];
    let mut vertices: Vec<[f64; 3]> = Vec::with_capacity(o.vertices.len());
    let mut seen: HashMap<[u64; 3], u32> = HashMap::with_capacity(o.vertices.len());
    for (i, v) in o.vertices.iter().enumerate() {
        // Adding 0.0 turns -0.0 into 0.0 so both weld together.
        let key = v.map(|c| (c + 0.0).to_bits());
        let id = *seen.entry(key).or_insert_with(|| {
            vertices.push(*v);
            (vertices.len() - 1) as u32
        });
        remap[i] = id;
    }
    let welded = o.vertices.len() - vertices.len();
    log.welded_vertices += welded;

    let mut triangles = Vec::with_capacity(o.triangles.len());
    let mut degenerate = 0;
    for t in &o.triangles {
        let t = t.map(|i| remap[i as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || triangle_area(&vertices, t) < 1e-10 {
            degenerate += 1;
            continue;
        }
        triangles.push(t);
    }
    if degenerate > 0 {
        log.dropped_degenerate_faces += degenerate;
        log.notes.push(format!("object '{name}': dropped {degenerate} degenerate face(s)"));
    }
    let (dups, internal) = if topology_repairs { drop_coincident_faces(&mut triangles) } else { (0, 0) };
    if dups > 0 {
        log.dropped_duplicate_faces += dups;
        log.notes.push(format!("object '{name}': dropped {dups} duplicated face(s)"));
    }
    if internal > 0 {
        log.dropped_internal_face_pairs += internal;
        log.notes.push(format!(
            "object '{name}': dropped {internal} pair(s) of coincident opposite faces (walls shared by touching solids)"
        ));
    }
    if triangles.is_empty() {
        return Err(CityError::ZeroVolume { path: path.to_owned(), object: name, volume_m3: 0.0 });
    }
    let split =
        if topology_repairs { split_at_nonmanifold_edges(&mut vertices, &mut triangles) } else { None };
    if let Some(n_shells) = split {
        log.split_objects += 1;
        log.notes
            .push(format!("object '{name}': {n_shells} shells touching along edges were separated there"));
    }

    // Every undirected edge must be used by exactly two faces.
    let mut edges: HashMap<(u32, u32), Vec<(usize, bool)>> = HashMap::with_capacity(triangles.len() * 2);
    for (f, t) in triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let forward = a < b;
            edges.entry(if forward { (a, b) } else { (b, a) }).or_default().push((f, forward));
        }
    }
    let mut bad: Vec<(&(u32, u32), usize)> =
        edges.iter().filter(|(_, fs)| fs.len() != 2).map(|(e, fs)| (e, fs.len())).collect();
    if !bad.is_empty() {
        bad.sort();
        let (&(a, b), count) = bad[0];
        let hint = match (count, degenerate > 0) {
            (1, false) => " (open boundary: a face is missing)",
            (1, true) => {
                " (open boundary, after dropping degenerate faces: a zero-area face carried a needed edge)"
            }
            _ => " (non-manifold: more than two faces meet at the edge)",
        };
        return Err(CityError::NotWatertight {
            path: path.to_owned(),
            object: name,
            a: vertices[a as usize],
            b: vertices[b as usize],
            count,
            hint,
        });
    }

    // Propagate one orientation over each connected shell: neighbours across
    // an edge must traverse it in opposite directions.
    let mut neighbours: Vec<Vec<(usize, bool)>> = vec![Vec::new(); triangles.len()];
    for (&(a, b), fs) in &edges {
        let (f, df) = fs[0];
        let (g, dg) = fs[1];
        let _ = (a, b);
        // `same` = both traverse the edge the same way, so one must flip.
        neighbours[f].push((g, df == dg));
        neighbours[g].push((f, df == dg));
    }
    let mut flip: Vec<Option<bool>> = vec![None; triangles.len()];
    let mut shells: Vec<Vec<usize>> = Vec::new();
    for seed in 0..triangles.len() {
        if flip[seed].is_some() {
            continue;
        }
        flip[seed] = Some(false);
        let mut shell = vec![seed];
        let mut stack = vec![seed];
        while let Some(f) = stack.pop() {
            let ff = flip[f].expect("visited");
            for &(g, same) in &neighbours[f] {
                let want = ff ^ same;
                match flip[g] {
                    None => {
                        flip[g] = Some(want);
                        shell.push(g);
                        stack.push(g);
                    }
                    Some(got) if got != want => {
                        let t = triangles[g];
                        return Err(CityError::NonOrientable {
                            path: path.to_owned(),
                            object: name,
                            a: vertices[t[0] as usize],
                            b: vertices[t[1] as usize],
                        });
                    }
                    Some(_) => {}
                }
            }
        }
        // Flip the minority so a mostly-right shell keeps its faces.
        let n_flip = shell.iter().filter(|&&f| flip[f] == Some(true)).count();
        if 2 * n_flip > shell.len() {
            for &f in &shell {
                flip[f] = flip[f].map(|b| !b);
            }
        }
        shells.push(shell);
    }
    let mut flipped = 0;
    for (f, t) in triangles.iter_mut().enumerate() {
        if flip[f] == Some(true) {
            t.swap(1, 2);
            flipped += 1;
        }
    }
    if flipped > 0 {
        log.flipped_faces += flipped;
        log.notes
            .push(format!("object '{name}': flipped {flipped} face(s) to match their neighbours' winding"));
    }
    // Each shell must enclose volume; an inward shell is turned outward.
    // (Cavities, i.e. shells nested inside another, are not supported.)
    for shell in &shells {
        let tris: Vec<[u32; 3]> = shell.iter().map(|&f| triangles[f]).collect();
        let vol = signed_volume(&vertices, &tris);
        let scale = bbox_of(tris.iter().flat_map(|t| t.iter().map(|&i| &vertices[i as usize])))
            .map_or(0.0, |b| b.extent().iter().product::<f64>());
        if vol.abs() <= 1e-9 * scale.max(1e-12) || vol.abs() < 1e-9 {
            return Err(CityError::ZeroVolume { path: path.to_owned(), object: name, volume_m3: vol });
        }
        if vol < 0.0 {
            for &f in shell {
                triangles[f].swap(1, 2);
            }
            log.flipped_shells += 1;
            log.notes.push(format!(
                "object '{name}': a shell was inside out (volume {vol:.1} m³) and was flipped"
            ));
        }
    }
    Ok(MeshObject { name, vertices, triangles })
}

/// Sorted vertex triple of a face: the same for a face and its duplicate or
/// its reverse.
fn face_key(t: [u32; 3]) -> [u32; 3] {
    let mut k = t;
    k.sort_unstable();
    k
}

/// Drops a face that appears twice with the same winding (one copy) and
/// pairs that appear with opposite windings (both: the shared wall of two
/// touching solids lies inside their union). Returns (duplicates, pairs).
fn drop_coincident_faces(triangles: &mut Vec<[u32; 3]>) -> (usize, usize) {
    let mut groups: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (f, t) in triangles.iter().enumerate() {
        groups.entry(face_key(*t)).or_default().push(f);
    }
    let mut drop = vec![false; triangles.len()];
    let (mut dups, mut pairs) = (0, 0);
    for faces in groups.values().filter(|g| g.len() == 2) {
        let (a, b) = (triangles[faces[0]], triangles[faces[1]]);
        let same_winding = (0..3).any(|r| [b[r], b[(r + 1) % 3], b[(r + 2) % 3]] == a);
        if same_winding {
            drop[faces[1]] = true;
            dups += 1;
        } else {
            drop[faces[0]] = true;
            drop[faces[1]] = true;
            pairs += 1;
        }
    }
    if dups + pairs > 0 {
        let mut f = 0;
        triangles.retain(|_| {
            f += 1;
            !drop[f - 1]
        });
    }
    (dups, pairs)
}

/// Where more than two faces meet at an edge (solids touching along it),
/// groups the faces into shells connected through ordinary two-face edges
/// and gives each shell its own copies of the vertices, so each is checked
/// on its own. Returns the number of shells when it split anything.
fn split_at_nonmanifold_edges(vertices: &mut Vec<[f64; 3]>, triangles: &mut [[u32; 3]]) -> Option<usize> {
    let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, t) in triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    if edges.values().all(|fs| fs.len() <= 2) {
        return None;
    }
    let mut parent: Vec<usize> = (0..triangles.len()).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for fs in edges.values().filter(|fs| fs.len() == 2) {
        let (a, b) = (find(&mut parent, fs[0]), find(&mut parent, fs[1]));
        parent[a] = b;
    }
    let roots: Vec<usize> = (0..triangles.len()).map(|f| find(&mut parent, f)).collect();
    let mut remap: HashMap<(usize, u32), u32> = HashMap::new();
    let mut new_vertices = Vec::with_capacity(vertices.len());
    for (f, t) in triangles.iter_mut().enumerate() {
        for v in t.iter_mut() {
            *v = *remap.entry((roots[f], *v)).or_insert_with(|| {
                new_vertices.push(vertices[*v as usize]);
                (new_vertices.len() - 1) as u32
            });
        }
    }
    *vertices = new_vertices;
    let mut shells: Vec<usize> = roots.clone();
    shells.sort_unstable();
    shells.dedup();
    Some(shells.len())
}

fn triangle_area(v: &[[f64; 3]], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| v[i as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

/// An axis-aligned box as a closed outward solid (12 triangles); used by
/// tests and benchmarks as the analytic reference shape.
pub fn box_object(name: &str, min: [f64; 3], max: [f64; 3]) -> MeshObject {
    let v = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { min[0] } else { max[0] },
                if i & 2 == 0 { min[1] } else { max[1] },
                if i & 4 == 0 { min[2] } else { max[2] },
            ]
        })
        .collect();
    // Vertex i has bit 0 = x, bit 1 = y, bit 2 = z; each face counter-clockwise from outside.
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    MeshObject { name: name.to_string(), vertices: v, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_is_outward_and_passes_checks() {
        let b = box_object("b", [0.0; 3], [2.0, 3.0, 4.0]);
        assert!((b.signed_volume() - 24.0).abs() < 1e-12);
        let mesh = CityMesh { objects: vec![b.clone()] };
        let (checked, log) = mesh.checked(Path::new("mem")).unwrap();
        assert_eq!(checked.objects[0], b);
        assert_eq!(log.flipped_faces + log.flipped_shells + log.dropped_degenerate_faces, 0);
    }

    #[test]
    fn extent_is_checked_before_volume() {
        // A 20 x 30 x 40 m box in degrees-like units: each solid is far below
        // the zero-volume threshold, but the extent is what is wrong.
        let b = box_object("tower", [0.0; 3], [2e-4, 3e-4, 4e-4]);
        let e = CityMesh { objects: vec![b] }.checked(Path::new("city.obj")).unwrap_err();
        assert!(matches!(e, CityError::BadExtent { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.starts_with("city.obj: ") && msg.contains("expected metres"), "{msg}");
        assert!(msg.contains("between 1 m and 50000 m"), "{msg}");
    }

    fn box_obj_file(faces_edit: impl Fn(&mut Vec<String>)) -> (tempfile::TempDir, std::path::PathBuf) {
        let text =
            CityMesh { objects: vec![box_object("b", [0.0; 3], [10.0, 20.0, 30.0])] }.to_obj_string("");
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        faces_edit(&mut lines);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.obj");
        std::fs::write(&p, lines.join("\n")).unwrap();
        (dir, p)
    }

    #[test]
    fn face_index_error_names_line_index_and_count() {
        // Line 1 is "g b", 2-9 the vertices, 10 the first face.
        let cases: [(&str, i64, usize, &str); 3] = [
            ("f 1 2 9999", 9999, 8, "in the file"),
            ("f 0 1 2", 0, 8, "in the file"),
            ("f 1 2 -9", -9, 8, "before this line"),
        ];
        for (face, index, n, scope) in cases {
            let (_d, p) = box_obj_file(|l| {
                assert!(l[9].starts_with("f "));
                l[9] = face.into();
            });
            let e = CityMesh::load_obj(&p).unwrap_err();
            let msg = e.to_string();
            match e {
                CityError::ObjFaceIndex { line, index: i, n_vertices, .. } => {
                    assert_eq!((line, i, n_vertices), (10, index, n), "{face}: {msg}");
                }
                other => panic!("{face}: {other:?}"),
            }
            assert!(msg.contains("bad.obj") && msg.contains("line 10"), "{msg}");
            assert!(msg.contains(&format!("vertex {index}")) && msg.contains(scope), "{msg}");
            assert!(msg.contains("expected an index in 1..=8"), "{msg}");
        }
    }

    #[test]
    fn forward_reference_past_its_group_is_found() {
        // Face of group a refers to vertex 9, defined only in group c: tobj
        // refuses it when group a ends.
        let text = "g a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\ng c\nv 0 0 1\nv 1 1 1\nv 2 2 2\nv 3 3 3\nv 4 4 4\nv 5 5 5\n";
        let e = find_bad_face_index(Path::new("x.obj"), text.as_bytes()).unwrap();
        match e {
            CityError::ObjFaceIndex { line, index, n_vertices, scope, .. } => {
                assert_eq!((line, index, n_vertices, scope), (5, 9, 3, "before this line"));
            }
            other => panic!("{other:?}"),
        }
        assert!(find_bad_face_index(Path::new("x.obj"), b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -3\n").is_none());
    }

    #[test]
    fn inward_box_is_flipped() {
        let mut b = box_object("b", [0.0; 3], [2.0, 3.0, 4.0]);
        for t in &mut b.triangles {
            t.swap(1, 2);
        }
        let (checked, log) = CityMesh { objects: vec![b] }.checked(Path::new("mem")).unwrap();
        assert_eq!(log.flipped_shells, 1);
        assert!(checked.objects[0].signed_volume() > 0.0);
    }
}
