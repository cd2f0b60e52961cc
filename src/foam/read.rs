//! Reading finished OpenFOAM cases: `polyMesh` (points, faces, owner,
//! neighbour), `volScalarField`/`volVectorField` internal fields (uniform or
//! nonuniform, ASCII or binary, gzip), reconstructed or decomposed
//! (`processor*/` read directly, cells concatenated in processor order).
//!
//! Cell centres come from the `C` field when the case has one, otherwise
//! they are computed from the mesh exactly as OpenFOAM's
//! `primitiveMesh::makeCellCentresAndVols` does (face centres by triangle
//! decomposition around the face's point average, cell centres as the
//! volume-weighted pyramid centroids about the face-centre average).

use std::path::{Path, PathBuf};

use super::error::FoamError;
use super::foamfile::{existing, FoamFile, Len};

/// Cell-centred data of a case at one time.
#[derive(Clone, Debug, Default)]
pub struct CellData {
    pub centres: Vec<[f64; 3]>,
    pub u: Vec<[f64; 3]>,
    pub k: Vec<f64>,
    pub epsilon: Vec<f64>,
    /// Cube root of each cell's volume (m); empty when unknown.
    pub sizes: Vec<f64>,
    pub time: String,
    pub decomposed: bool,
}

/// Reads an internal field of `n_comp` components for `n_cells` cells.
///
/// # Errors
/// [`FoamError::Parse`] naming file and line on malformed or truncated data,
/// a non-finite value, or a list whose length is not the mesh's cell count.
pub fn read_internal_field(
    path: &Path,
    n_comp: usize,
    n_cells: Option<usize>,
) -> Result<Vec<f64>, FoamError> {
    internal_field(&FoamFile::open(path)?, n_comp, n_cells)
}

/// [`read_internal_field`] on a file already in memory.
///
/// # Errors
/// As [`read_internal_field`].
pub fn internal_field(f: &FoamFile, n_comp: usize, n_cells: Option<usize>) -> Result<Vec<f64>, FoamError> {
    let want_class = if n_comp == 1 { "volScalarField" } else { "volVectorField" };
    if f.class.starts_with("vol") && f.class != want_class {
        return Err(FoamError::Parse {
            path: f.path.clone(),
            line: 1,
            expected: format!("class {want_class}"),
            found: format!("class {}", f.class),
        });
    }
    let mut c = f.after_keyword("internalField")?;
    let kind = c.word()?;
    match kind.as_str() {
        "uniform" => {
            let v = if n_comp == 1 {
                vec![c.scalar()?]
            } else {
                c.expect(b'(')?;
                let v = (0..n_comp).map(|_| c.scalar()).collect::<Result<Vec<_>, _>>()?;
                c.expect(b')')?;
                v
            };
            let n = n_cells.ok_or_else(|| c.err("a nonuniform list (cell count unknown)", "uniform"))?;
            let mut out = Vec::with_capacity(n * n_comp);
            for _ in 0..n {
                out.extend_from_slice(&v);
            }
            Ok(out)
        }
        "nonuniform" => {
            let ty = c.word()?;
            let want = if n_comp == 1 { "List<scalar>" } else { "List<vector>" };
            if ty != want {
                return Err(c.err(want, &format!("`{ty}`")));
            }
            let len = n_cells.map_or(Len::Any, |n| Len::Exactly(n, "one per cell of the mesh"));
            c.number_list_len(n_comp, false, len)
        }
        other => Err(c.err("`uniform` or `nonuniform`", &format!("`{other}`"))),
    }
}

/// The polyMesh of one (sub)domain.
#[derive(Clone, Debug, Default)]
pub struct PolyMesh {
    pub points: Vec<[f64; 3]>,
    pub face_offsets: Vec<usize>,
    pub face_labels: Vec<usize>,
    pub owner: Vec<usize>,
    pub neighbour: Vec<usize>,
    pub n_cells: usize,
}

impl PolyMesh {
    /// Reads `dir` (a `constant/polyMesh`).
    ///
    /// # Errors
    /// [`FoamError::Io`] for a missing file, [`FoamError::Parse`] naming the
    /// file and line for malformed or inconsistent lists.
    pub fn read(dir: &Path) -> Result<PolyMesh, FoamError> {
        let faces = FoamFile::open(&dir.join("faces"))?;
        let points = FoamFile::open(&dir.join("points"))?;
        let owner = FoamFile::open(&dir.join("owner"))?;
        let neighbour = FoamFile::open(&dir.join("neighbour"))?;
        PolyMesh::from_files(&points, &faces, &owner, &neighbour)
    }

    /// A mesh from its four files in memory, every list checked against the
    /// others: point labels below the point count, one owner per face, at
    /// most one neighbour per face, cell labels below the face count (a cell
    /// has at least four faces), every cell closed by at least four faces,
    /// and the counts of the owner file's `note` when it has them.
    ///
    /// # Errors
    /// [`FoamError::Parse`] naming the file and line of the first inconsistency.
    pub fn from_files(
        pf: &FoamFile,
        ff: &FoamFile,
        of: &FoamFile,
        nf: &FoamFile,
    ) -> Result<PolyMesh, FoamError> {
        let mut c = ff.cursor();
        let faces_line = ff.line_of(ff.body);
        let (face_offsets, face_labels) = if ff.class == "faceCompactList" {
            let offsets = c.label_list()?;
            let labels = c.label_list_len(Len::Any, usize::MAX, "point labels")?;
            (offsets, labels)
        } else {
            c.face_list_ascii()?
        };
        let n_faces = face_offsets.len().saturating_sub(1);
        if face_offsets.first().is_some_and(|&o| o != 0)
            || face_offsets.last().copied().unwrap_or(0) != face_labels.len()
            || face_offsets.windows(2).any(|w| w[1] < w[0].saturating_add(3))
        {
            return Err(FoamError::Parse {
                path: ff.path.clone(),
                line: faces_line,
                expected: "face offsets from 0 rising by at least 3 and ending at the label count".into(),
                found: format!("{} offsets for {} labels", face_offsets.len(), face_labels.len()),
            });
        }
        // Every point of a mesh lies on a face: no more points than face labels.
        let p = pf.cursor().number_list_len(
            3,
            false,
            Len::AtMost(face_labels.len(), "no more than face labels"),
        )?;
        let points: Vec<[f64; 3]> = p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        if let Some(bad) = face_labels.iter().find(|&&l| l >= points.len()) {
            return Err(FoamError::Parse {
                path: ff.path.clone(),
                line: faces_line,
                expected: format!(
                    "point labels below {} (the points in {})",
                    points.len(),
                    pf.path.display()
                ),
                found: bad.to_string(),
            });
        }
        let owner = of.cursor().label_list_len(
            Len::Exactly(n_faces, "one per face"),
            n_faces.max(1),
            "a cell label below the face count",
        )?;
        let neighbour = nf.cursor().label_list_len(
            Len::AtMost(n_faces, "at most one per face"),
            n_faces.max(1),
            "a cell label below the face count",
        )?;
        let n_cells = owner.iter().chain(&neighbour).copied().max().map_or(0, |m| m + 1);
        let note_err = |f: &FoamFile, key: &str, want: usize, found: usize| FoamError::Parse {
            path: f.path.clone(),
            line: 1,
            expected: format!("{key}:{want} as its header's note says"),
            found: found.to_string(),
        };
        for (key, found) in [("nCells", n_cells), ("nFaces", n_faces), ("nInternalFaces", neighbour.len())] {
            if let Some(want) = of.note_count(key).filter(|w| *w != found) {
                return Err(note_err(of, key, want, found));
            }
        }
        if let Some(want) = of.note_count("nPoints").filter(|w| *w != points.len()) {
            return Err(note_err(of, "nPoints", want, points.len()));
        }
        let mut faces_of = vec![0u32; n_cells];
        for (f, &o) in owner.iter().enumerate() {
            faces_of[o] += 1;
            if let Some(&n) = neighbour.get(f) {
                if n == o {
                    return Err(FoamError::Parse {
                        path: nf.path.clone(),
                        line: nf.line_of(nf.body),
                        expected: "a neighbour other than the owner".into(),
                        found: format!("cell {n} on both sides of face {f}"),
                    });
                }
                faces_of[n] += 1;
            }
        }
        if let Some(cell) = faces_of.iter().position(|&k| k < 4) {
            return Err(FoamError::Parse {
                path: of.path.clone(),
                line: of.line_of(of.body),
                expected: format!("every cell in 0..{n_cells} closed by at least 4 faces"),
                found: format!("cell {cell} with {} faces", faces_of[cell]),
            });
        }
        Ok(PolyMesh { points, face_offsets, face_labels, owner, neighbour, n_cells })
    }

    fn face(&self, f: usize) -> &[usize] {
        &self.face_labels[self.face_offsets[f]..self.face_offsets[f + 1]]
    }

    /// Cell centres as OpenFOAM computes them.
    pub fn cell_centres(&self) -> Vec<[f64; 3]> {
        self.cell_centres_and_volumes().0
    }

    /// Cell centres and volumes as OpenFOAM computes them.
    // Five face-indexed arrays are walked together; an index reads clearest.
    #[allow(clippy::needless_range_loop)]
    pub fn cell_centres_and_volumes(&self) -> (Vec<[f64; 3]>, Vec<f64>) {
        let n_faces = self.owner.len();
        let mut fc = vec![[0.0; 3]; n_faces];
        let mut fa = vec![[0.0; 3]; n_faces];
        for (f, (c, a)) in fc.iter_mut().zip(fa.iter_mut()).enumerate() {
            (*c, *a) = face_centre_area(&self.points, self.face(f));
        }
        let mut est = vec![[0.0; 3]; self.n_cells];
        let mut nfc = vec![0usize; self.n_cells];
        for f in 0..n_faces {
            let o = self.owner[f];
            add(&mut est[o], fc[f], 1.0);
            nfc[o] += 1;
            if let Some(&n) = self.neighbour.get(f) {
                add(&mut est[n], fc[f], 1.0);
                nfc[n] += 1;
            }
        }
        for (e, &k) in est.iter_mut().zip(&nfc) {
            if k > 0 {
                *e = e.map(|v| v / k as f64);
            }
        }
        let mut ctr = vec![[0.0; 3]; self.n_cells];
        let mut vol = vec![0.0f64; self.n_cells];
        for f in 0..n_faces {
            let o = self.owner[f];
            let pv = dot(fa[f], sub(fc[f], est[o]));
            let pc = [0, 1, 2].map(|a| 0.75 * fc[f][a] + 0.25 * est[o][a]);
            add(&mut ctr[o], pc, pv);
            vol[o] += pv;
            if let Some(&n) = self.neighbour.get(f) {
                let pv = dot(fa[f], sub(est[n], fc[f]));
                let pc = [0, 1, 2].map(|a| 0.75 * fc[f][a] + 0.25 * est[n][a]);
                add(&mut ctr[n], pc, pv);
                vol[n] += pv;
            }
        }
        for i in 0..self.n_cells {
            if vol[i].abs() > 1e-300 {
                ctr[i] = ctr[i].map(|v| v / vol[i]);
            } else {
                ctr[i] = est[i];
            }
        }
        (ctr, vol.into_iter().map(|v| v / 3.0).collect())
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn add(acc: &mut [f64; 3], v: [f64; 3], w: f64) {
    for a in 0..3 {
        acc[a] += w * v[a];
    }
}

/// OpenFOAM's `primitiveMesh::makeFaceCentresAndAreas` for one face.
fn face_centre_area(pts: &[[f64; 3]], face: &[usize]) -> ([f64; 3], [f64; 3]) {
    let n = face.len();
    if n == 3 {
        let (a, b, c) = (pts[face[0]], pts[face[1]], pts[face[2]]);
        let ctr = [0, 1, 2].map(|i| (a[i] + b[i] + c[i]) / 3.0);
        let ar = cross(sub(b, a), sub(c, a)).map(|v| 0.5 * v);
        return (ctr, ar);
    }
    let mut avg = [0.0; 3];
    for &p in face {
        add(&mut avg, pts[p], 1.0);
    }
    avg = avg.map(|v| v / n as f64);
    let mut sum_n = [0.0; 3];
    let mut sum_a = 0.0;
    let mut sum_ac = [0.0; 3];
    for i in 0..n {
        let p = pts[face[i]];
        let q = pts[face[(i + 1) % n]];
        let c = [0, 1, 2].map(|a| p[a] + q[a] + avg[a]);
        let nv = cross(sub(q, p), sub(avg, p));
        let a = dot(nv, nv).sqrt();
        add(&mut sum_n, nv, 1.0);
        sum_a += a;
        add(&mut sum_ac, c, a);
    }
    let ctr = if sum_a < 1e-300 { avg } else { sum_ac.map(|v| v / (3.0 * sum_a)) };
    (ctr, sum_n.map(|v| 0.5 * v))
}

/// Numeric time directories of `dir` holding `U`, largest last.
pub fn time_dirs(dir: &Path) -> Vec<(f64, String)> {
    let mut v: Vec<(f64, String)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let t = name.parse::<f64>().ok()?;
            existing(&e.path().join("U")).map(|_| (t, name))
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// `processorN` directories of `case` as (N, path), sorted by N.
fn processor_dirs(case: &Path) -> Vec<(usize, PathBuf)> {
    let mut v: Vec<(usize, PathBuf)> = std::fs::read_dir(case)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let i = name.strip_prefix("processor")?.parse::<usize>().ok()?;
            e.path().is_dir().then(|| (i, e.path()))
        })
        .collect();
    v.sort();
    v
}

fn case_err(path: &Path, msg: String) -> FoamError {
    FoamError::Case { path: path.to_path_buf(), msg }
}

/// The processor directories of a decomposed case, checked complete: exactly
/// `processor0` .. `processor{N-1}`, N from `system/decomposeParDict`'s
/// `numberOfSubdomains` when the case has one, else from the directories.
///
/// # Errors
/// [`FoamError::Case`] naming a missing or surplus `processorN`.
pub fn decomposition(case: &Path) -> Result<Vec<PathBuf>, FoamError> {
    let found = processor_dirs(case);
    if found.is_empty() {
        return Ok(Vec::new());
    }
    let dict = case.join("system/decomposeParDict");
    let declared = match existing(&dict) {
        Some(_) => {
            let f = FoamFile::open(&dict)?;
            let mut c = f.after_keyword("numberOfSubdomains")?;
            let n = c.label()?;
            if n < 1 {
                return Err(c.err("a positive numberOfSubdomains", &n.to_string()));
            }
            Some(usize::try_from(n).unwrap_or(usize::MAX))
        }
        None => None,
    };
    let highest = found.last().map_or(0, |(i, _)| *i);
    let n = declared.unwrap_or(highest + 1);
    let source = match declared {
        Some(n) => format!("system/decomposeParDict says numberOfSubdomains {n}"),
        None => format!("processor{highest} is the highest (no system/decomposeParDict)"),
    };
    let have: std::collections::BTreeSet<usize> = found.iter().map(|(i, _)| *i).collect();
    let missing: Vec<String> =
        (0..n).filter(|i| !have.contains(i)).take(8).map(|i| format!("processor{i}")).collect();
    if !missing.is_empty() {
        return Err(case_err(
            case,
            format!("decomposed case is incomplete: {} missing ({source})", missing.join(", ")),
        ));
    }
    if highest >= n {
        return Err(case_err(
            case,
            format!(
                "processor{highest} does not belong to the decomposition ({source}); \
                 remove stale processor directories or fix numberOfSubdomains"
            ),
        ));
    }
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

/// The cell count of the reconstructed mesh, from the root owner file's
/// header note (only the header is read).
fn root_cell_count(case: &Path) -> Option<usize> {
    use std::io::Read;
    let p = case.join("constant/polyMesh/owner");
    let mut head = vec![0u8; 4096];
    let n = std::fs::File::open(&p).ok()?.read(&mut head).ok()?;
    head.truncate(n);
    // The header alone parses; what follows it does not matter here.
    let end = head.iter().position(|&b| b == b'}')? + 1;
    head.truncate(end);
    FoamFile::from_bytes(p, head).ok()?.note_count("nCells")
}

/// Reads the cell data at `time` (default: the latest time after 0 that has
/// `U`, falling back to 0). Uses the reconstructed case when it has that time,
/// else `processor*/`, which must be complete (see [`decomposition`]) and
/// whose `cellProcAddressing` must map the subdomains' cells one to one onto
/// the whole mesh; cells then come back in the reconstructed order.
///
/// # Errors
/// [`FoamError::Case`] when the case has no results or an incomplete or
/// inconsistent decomposition; parse errors from the files.
pub fn read_case(case: &Path, time: Option<&str>) -> Result<CellData, FoamError> {
    let root_times = time_dirs(case);
    let procs: Vec<PathBuf> = processor_dirs(case).into_iter().map(|(_, p)| p).collect();
    let proc_times = procs.first().map(|p| time_dirs(p)).unwrap_or_default();
    let pick = |ts: &[(f64, String)]| -> Option<String> {
        match time {
            Some(t) => ts.iter().find(|(_, n)| n == t).map(|(_, n)| n.clone()),
            None => ts.last().map(|(_, n)| n.clone()),
        }
    };
    let latest_root = pick(&root_times);
    let latest_proc = pick(&proc_times);
    let as_num = |s: &Option<String>| s.as_ref().and_then(|t| t.parse::<f64>().ok()).unwrap_or(-1.0);
    let use_procs = latest_proc.is_some() && as_num(&latest_proc) > as_num(&latest_root);
    let (dirs, t): (Vec<PathBuf>, String) = if use_procs {
        (decomposition(case)?, latest_proc.unwrap_or_default())
    } else if let Some(t) = latest_root {
        (vec![case.to_path_buf()], t)
    } else {
        return Err(case_err(
            case,
            format!("no time directory with U{}", time.map(|t| format!(" at time {t}")).unwrap_or_default()),
        ));
    };
    let mut parts = Vec::with_capacity(dirs.len());
    for d in &dirs {
        let td = d.join(&t);
        if use_procs && existing(&td.join("U")).is_none() {
            return Err(case_err(
                d,
                format!("subdomain has no time {t} with U (the other subdomains have it)"),
            ));
        }
        parts.push(read_domain(d, &td)?);
    }
    let mut out = CellData { time: t, decomposed: use_procs, ..Default::default() };
    if !use_procs {
        out.append(parts.pop().unwrap_or_default());
        return Ok(out);
    }
    let addressing = cell_addressing(case, &dirs, &parts)?;
    let total = addressing.iter().map(Vec::len).sum::<usize>();
    out.centres = vec![[0.0; 3]; total];
    out.u = vec![[0.0; 3]; total];
    out.k = vec![0.0; total];
    out.epsilon = vec![0.0; total];
    out.sizes = vec![0.0; total];
    for (part, map) in parts.into_iter().zip(&addressing) {
        for (local, &g) in map.iter().enumerate() {
            out.centres[g] = part.centres[local];
            out.u[g] = part.u[local];
            out.k[g] = part.k[local];
            out.epsilon[g] = part.epsilon[local];
            out.sizes[g] = part.sizes[local];
        }
    }
    Ok(out)
}

/// Each subdomain's `cellProcAddressing`, checked to be a one-to-one map of
/// all subdomain cells onto 0..total (and total the reconstructed mesh's
/// cell count when its owner file says it). Subdomains none of which has the
/// file (not made by decomposePar) keep processor order.
fn cell_addressing(case: &Path, dirs: &[PathBuf], parts: &[CellData]) -> Result<Vec<Vec<usize>>, FoamError> {
    let total: usize = parts.iter().map(|p| p.centres.len()).sum();
    if let Some(n) = root_cell_count(case).filter(|n| *n != total) {
        return Err(case_err(
            case,
            format!("the subdomains hold {total} cells, constant/polyMesh/owner says nCells:{n}"),
        ));
    }
    let files: Vec<PathBuf> = dirs.iter().map(|d| d.join("constant/polyMesh/cellProcAddressing")).collect();
    if files.iter().all(|p| existing(p).is_none()) {
        // Not written by decomposePar (hand-made subdomains): processor order.
        let mut next = 0;
        return Ok(parts
            .iter()
            .map(|p| {
                next += p.centres.len();
                (next - p.centres.len()..next).collect()
            })
            .collect());
    }
    let mut seen = vec![false; total];
    let mut maps = Vec::with_capacity(dirs.len());
    for (p, part) in files.iter().zip(parts) {
        if existing(p).is_none() {
            return Err(case_err(
                p,
                "missing while other subdomains have it: the decomposition cannot be checked \
                 (rerun decomposePar)"
                    .into(),
            ));
        }
        let f = FoamFile::open(p)?;
        let n = part.centres.len();
        let map = f.cursor().label_list_len(
            Len::Exactly(n, "one per cell of the subdomain"),
            total,
            "a cell of the whole mesh",
        )?;
        for (local, &g) in map.iter().enumerate() {
            if std::mem::replace(&mut seen[g], true) {
                return Err(case_err(
                    p,
                    format!("cell {local} maps to global cell {g}, which another cell already has"),
                ));
            }
        }
        maps.push(map);
    }
    Ok(maps)
}

/// Cell data of one (sub)domain `d` at time directory `td`.
fn read_domain(d: &Path, td: &Path) -> Result<CellData, FoamError> {
    let mesh_dir = d.join("constant/polyMesh");
    // Volumes always come from the mesh (they tell the resampler where
    // the mesh has no cells); centres from `C` when the case wrote it.
    let (computed, volumes) = PolyMesh::read(&mesh_dir)?.cell_centres_and_volumes();
    let centres: Vec<[f64; 3]> = if existing(&td.join("C")).is_some() {
        to_vec3(read_internal_field(&td.join("C"), 3, Some(computed.len()))?)
    } else {
        computed
    };
    let n = centres.len();
    let u = to_vec3(read_internal_field(&td.join("U"), 3, Some(n))?);
    let k = read_internal_field(&td.join("k"), 1, Some(n))?;
    let epsilon = read_internal_field(&td.join("epsilon"), 1, Some(n))?;
    let sizes = volumes.iter().map(|v| v.abs().cbrt()).collect();
    Ok(CellData { centres, u, k, epsilon, sizes, ..Default::default() })
}

impl CellData {
    fn append(&mut self, o: CellData) {
        self.centres.extend(o.centres);
        self.u.extend(o.u);
        self.k.extend(o.k);
        self.epsilon.extend(o.epsilon);
        self.sizes.extend(o.sizes);
    }
}

fn to_vec3(v: Vec<f64>) -> Vec<[f64; 3]> {
    v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_centre_and_face_math_match_openfoam() {
        // One hexahedral cell, the unit cube shifted by (1, 2, 3), faces outward.
        let pts: Vec<[f64; 3]> = (0..8)
            .map(|k| [1.0 + (k & 1) as f64, 2.0 + ((k >> 1) & 1) as f64, 3.0 + ((k >> 2) & 1) as f64])
            .collect();
        let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut m = PolyMesh { points: pts, n_cells: 1, ..Default::default() };
        m.face_offsets.push(0);
        for f in faces {
            m.face_labels.extend(f);
            m.face_offsets.push(m.face_labels.len());
            m.owner.push(0);
        }
        let c = m.cell_centres();
        for (a, want) in [1.5, 2.5, 3.5].iter().enumerate() {
            assert!((c[0][a] - want).abs() < 1e-12, "{c:?}");
        }
        let (fc, fa) = face_centre_area(&m.points, &[0, 2, 3, 1]);
        assert_eq!(fc, [1.5, 2.5, 3.0]);
        assert!((fa[2] + 1.0).abs() < 1e-12, "bottom face points down: {fa:?}");
    }
}
