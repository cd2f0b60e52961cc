//! `teevtol winds --refresh-metadata`: brings the metadata of finished
//! assets up to what `teevtol winds` writes today (CF names and the city's
//! lon/lat grid mapping, inflow, blockage ratio, domain margins, and the
//! measured mesh uncertainty) without solving again. Only an asset made from
//! exactly these inputs (its `inputs_sha256` and solid mask match) is
//! touched; its arrays are read back after the rewrite and must be equal.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use teevtol::foam::winds::asset_is_current;
use teevtol::foam::{CaseSet, Condition};
use teevtol::wind::{read_asset, read_header, write_asset, Compression, WriteOptions};

/// Root string attributes that the writer derives from the field itself; the
/// others (provenance such as `inputs_sha256`, `source_case`) are carried over.
const WRITER_OWNED: [&str; 15] = [
    "schema",
    "Conventions",
    "title",
    "name",
    "axis_order_of_origin_spacing_shape",
    "axis_order_of_arrays",
    "geometry_sha256",
    "openfoam_version",
    "solver",
    "convergence_criterion",
    "final_residuals",
    "generator_version",
    "created",
    "compression",
    "grid_mapping",
];

/// Measured uncertainty attributes, from a JSON file `{"attrs": {name: text}}`.
pub fn read_uncertainty(path: &Path) -> anyhow::Result<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: expected JSON with an object `attrs` of strings", path.display()))?;
    let Some(attrs) = v.get("attrs").and_then(|a| a.as_object()) else {
        bail!("{}: expected an object `attrs` of strings at the top level", path.display());
    };
    let mut out = BTreeMap::new();
    for (k, v) in attrs {
        let Some(s) = v.as_str() else {
            bail!("{}: attrs.{k}: expected a string, found {v}", path.display())
        };
        out.insert(k.clone(), s.to_owned());
    }
    Ok(out)
}

/// What one refresh does.
pub struct Refresh<'a> {
    pub cases: &'a CaseSet,
    pub solid_source: &'a str,
    pub assets: &'a Path,
    pub frame: Option<teevtol::city::LocalFrame>,
    pub uncertainty: BTreeMap<String, String>,
}

impl Refresh<'_> {
    /// Rewrites the metadata of `<assets>/<NAME>.h5` for condition `c`.
    ///
    /// # Errors
    /// The asset is missing, was made from other inputs (then it must be
    /// solved, not relabelled), or its arrays would change.
    pub fn one(&self, c: &Condition) -> anyhow::Result<PathBuf> {
        let path = self.assets.join(format!("{}.h5", c.name()));
        let header = read_header(&path).with_context(|| format!("reading {}", path.display()))?;
        let hash = self.cases.inputs_hash(c);
        if !asset_is_current(&path, &hash)
            || header.strings.get("solid_mask").map(String::as_str) != Some(self.solid_source)
        {
            bail!(
                "{}: its inputs_sha256 or solid_mask differ from the inputs of this command (preset {}, \
                 expected inputs_sha256 {hash}): solve it with `teevtol winds`, its metadata cannot be refreshed",
                path.display(),
                self.cases.preset.name()
            );
        }
        let field = read_asset(&path).with_context(|| format!("reading {}", path.display()))?;
        let compression: Compression = header
            .strings
            .get("compression")
            .map(|s| s.parse().map_err(|e: String| anyhow::anyhow!("{}: compression: {e}", path.display())))
            .transpose()?
            .unwrap_or_default();
        let mut extra: BTreeMap<String, String> =
            header.strings.into_iter().filter(|(k, _)| !WRITER_OWNED.contains(&k.as_str())).collect();
        extra.extend(self.cases.asset_attrs(c));
        extra.extend(self.uncertainty.clone());
        let opts = WriteOptions { compression, extra_attrs: extra, frame: self.frame, ..Default::default() };
        write_asset(&path, &field, &opts).with_context(|| format!("rewriting {}", path.display()))?;
        let back = read_asset(&path).with_context(|| format!("reading back {}", path.display()))?;
        // Assets hold finite values only (checked on read), so equality is exact.
        if back != field {
            bail!("{}: the arrays or the solver record changed on rewrite", path.display());
        }
        Ok(path)
    }
}
