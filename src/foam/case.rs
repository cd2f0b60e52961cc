//! Case writer: from a [`CaseSet`] to standard OpenFOAM case directories,
//! one shared mesh for all conditions (the dictionary texts come from
//! `dicts`, the domain and presets from `spec`).

use std::collections::BTreeMap;
use std::path::Path;

use super::condition::Condition;
use super::dicts;
use super::error::FoamError;
use super::geometry::Surface;
use super::spec::{CaseSet, MESH_CASE};

impl CaseSet {
    /// The text of every dictionary of a condition's case, path → contents.
    pub fn case_files(&self, c: &Condition) -> BTreeMap<&'static str, String> {
        let mut m = self.mesh_files();
        m.insert("system/controlDict", dicts::control_dict(self, "simpleFoam"));
        m.insert("system/fvSchemes", dicts::fv_schemes());
        m.insert("system/fvSolution", dicts::fv_solution_relaxed(self.u_relaxation()));
        m.insert("system/decomposeParDict", dicts::decompose_par_dict(self.n_procs));
        m.insert("constant/transportProperties", dicts::transport_properties());
        m.insert("constant/turbulenceProperties", dicts::turbulence_properties(&self.inflow));
        for (name, text) in dicts::zero_fields(self, c) {
            m.insert(name, text);
        }
        m.insert("Allrun", dicts::allrun(self, c));
        m.insert("README.case", dicts::case_readme(self, c));
        m
    }

    /// Dictionaries that define the mesh (identical in every case).
    pub fn mesh_files(&self) -> BTreeMap<&'static str, String> {
        let mut m = BTreeMap::new();
        m.insert("system/blockMeshDict", dicts::block_mesh_dict(&self.domain));
        m.insert("system/surfaceFeatureExtractDict", dicts::surface_feature_extract_dict());
        m.insert("system/snappyHexMeshDict", dicts::snappy_hex_mesh_dict(self));
        m.insert("system/controlDict", dicts::control_dict(self, "snappyHexMesh"));
        m.insert("system/fvSchemes", dicts::fv_schemes());
        m.insert("system/fvSolution", dicts::fv_solution_relaxed(self.u_relaxation()));
        m.insert("system/decomposeParDict", dicts::decompose_par_dict(self.n_procs));
        m
    }

    /// Writes the shared mesh case and one case per condition under `root`;
    /// the STL is written once into the mesh case and linked from the others.
    pub fn write_all(
        &self,
        root: &Path,
        surface: &Surface,
        conditions: &[Condition],
    ) -> Result<(), FoamError> {
        let mesh_dir = root.join(MESH_CASE);
        write_files(&mesh_dir, &self.mesh_files())?;
        let tri = mesh_dir.join("constant/triSurface/buildings.stl");
        surface.write_stl(&tri, "buildings", 0.05, -1.0)?;
        for c in conditions {
            self.write_case(root, c)?;
        }
        Ok(())
    }

    /// Writes one condition's case (the mesh case and its STL must exist or
    /// follow; the STL is linked, not copied).
    pub fn write_case(&self, root: &Path, c: &Condition) -> Result<(), FoamError> {
        {
            let dir = root.join(c.name());
            write_files(&dir, &self.case_files(c))?;
            let link = dir.join("constant/triSurface");
            if std::fs::symlink_metadata(&link).is_err() {
                std::os::unix::fs::symlink(
                    Path::new("../../").join(MESH_CASE).join("constant/triSurface"),
                    &link,
                )
                .map_err(FoamError::io(&link))?;
            }
            set_executable(&dir.join("Allrun"))?;
        }
        Ok(())
    }

    /// Hash of everything that determines a condition's result: geometry,
    /// preset and every case file.
    pub fn inputs_hash(&self, c: &Condition) -> String {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        h.update(self.geometry_sha256.as_bytes());
        h.update(self.preset.name().as_bytes());
        for (k, v) in self.case_files(c) {
            if k == "Allrun" || k == "README.case" {
                continue;
            }
            h.update(k.as_bytes());
            h.update([0]);
            h.update(v.as_bytes());
            h.update([0]);
        }
        hex::encode(h.finalize())
    }
}

fn write_files(dir: &Path, files: &BTreeMap<&'static str, String>) -> Result<(), FoamError> {
    for (rel, text) in files {
        let p = dir.join(rel);
        // Unchanged files keep their mtime, so a re-run of `cases` does not
        // look like an edit.
        if std::fs::read_to_string(&p).map(|old| old == *text).unwrap_or(false) {
            continue;
        }
        crate::util::write_atomic(&p, text.as_bytes()).map_err(FoamError::io(&p))?;
    }
    Ok(())
}

fn set_executable(p: &Path) -> Result<(), FoamError> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).map_err(FoamError::io(p))
}
