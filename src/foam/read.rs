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
use super::foamfile::{existing, FoamFile};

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
/// or a list whose length is not the mesh's cell count.
pub fn read_internal_field(
    path: &Path,
    n_comp: usize,
    n_cells: Option<usize>,
) -> Result<Vec<f64>, FoamError> {
    let f = FoamFile::open(path)?;
    let mut c = f.after_keyword("internalField")?;
    let list_line = f.line_of(c.pos);
    let kind = c.word()?;
    let vals = match kind.as_str() {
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
            out
        }
        "nonuniform" => {
            let ty = c.word()?;
            let want = if n_comp == 1 { "List<scalar>" } else { "List<vector>" };
            if ty != want {
                return Err(c.err(want, &format!("`{ty}`")));
            }
            let start = c.pos;
            let v = c.number_list(n_comp, false)?;
            if let Some(n) = n_cells {
                if v.len() != n * n_comp {
                    c.pos = start;
                    return Err(
                        c.err(&format!("{n} values (one per cell)"), &format!("{}", v.len() / n_comp))
                    );
                }
            }
            v
        }
        other => return Err(c.err("`uniform` or `nonuniform`", &format!("`{other}`"))),
    };
    if let Some(bad) = vals.iter().position(|v| !v.is_finite()) {
        return Err(FoamError::Parse {
            path: f.path.clone(),
            line: list_line,
            expected: "finite values".into(),
            found: format!("non-finite value at item {}", bad / n_comp),
        });
    }
    Ok(vals)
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
    pub fn read(dir: &Path) -> Result<PolyMesh, FoamError> {
        let pf = FoamFile::open(&dir.join("points"))?;
        let p = pf.cursor().number_list(3, false)?;
        let points: Vec<[f64; 3]> = p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let ff = FoamFile::open(&dir.join("faces"))?;
        let mut c = ff.cursor();
        let faces_line = ff.line_of(ff.body);
        let (face_offsets, face_labels) = if ff.class == "faceCompactList" {
            let offsets = c.label_list()?;
            let labels = c.label_list()?;
            (offsets, labels)
        } else {
            c.face_list_ascii()?
        };
        let n_faces = face_offsets.len().saturating_sub(1);
        if face_offsets.last().copied().unwrap_or(0) != face_labels.len()
            || face_offsets.windows(2).any(|w| w[1] < w[0] + 3)
        {
            return Err(FoamError::Parse {
                path: ff.path.clone(),
                line: faces_line,
                expected: "face offsets rising by at least 3 and ending at the label count".into(),
                found: format!("{} offsets for {} labels", face_offsets.len(), face_labels.len()),
            });
        }
        if let Some(bad) = face_labels.iter().find(|&&l| l >= points.len()) {
            return Err(FoamError::Parse {
                path: ff.path.clone(),
                line: faces_line,
                expected: format!("point labels below {}", points.len()),
                found: bad.to_string(),
            });
        }
        let of = FoamFile::open(&dir.join("owner"))?;
        let owner = of.cursor().label_list()?;
        let nf = FoamFile::open(&dir.join("neighbour"))?;
        let neighbour = nf.cursor().label_list()?;
        if owner.len() != n_faces || neighbour.len() > n_faces {
            return Err(FoamError::Parse {
                path: of.path.clone(),
                line: of.line_of(of.body),
                expected: format!("{n_faces} owners (one per face) and at most as many neighbours"),
                found: format!("{} owners, {} neighbours", owner.len(), neighbour.len()),
            });
        }
        let n_cells = owner.iter().chain(&neighbour).copied().max().map_or(0, |m| m + 1);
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

fn processor_dirs(case: &Path) -> Vec<PathBuf> {
    let mut v: Vec<(usize, PathBuf)> = std::fs::read_dir(case)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let i = name.strip_prefix("processor")?.parse::<usize>().ok()?;
            Some((i, e.path()))
        })
        .collect();
    v.sort();
    v.into_iter().map(|(_, p)| p).collect()
}

/// Reads the cell data at `time` (default: the latest time after 0 that has
/// `U`, falling back to 0). Uses the reconstructed case when it has that time,
/// else `processor*/`.
///
/// # Errors
/// [`FoamError::Case`] when the case has no results; parse errors from the files.
pub fn read_case(case: &Path, time: Option<&str>) -> Result<CellData, FoamError> {
    let root_times = time_dirs(case);
    let procs = processor_dirs(case);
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
        (procs, latest_proc.unwrap_or_default())
    } else if let Some(t) = latest_root {
        (vec![case.to_path_buf()], t)
    } else {
        return Err(FoamError::Case {
            path: case.to_path_buf(),
            msg: format!(
                "no time directory with U{}",
                time.map(|t| format!(" at time {t}")).unwrap_or_default()
            ),
        });
    };
    let mut out = CellData { time: t.clone(), decomposed: use_procs, ..Default::default() };
    for d in &dirs {
        let td = d.join(&t);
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
        let e = read_internal_field(&td.join("epsilon"), 1, Some(n))?;
        out.sizes.extend(volumes.iter().map(|v| v.abs().cbrt()));
        out.centres.extend(centres);
        out.u.extend(u);
        out.k.extend(k);
        out.epsilon.extend(e);
    }
    Ok(out)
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
