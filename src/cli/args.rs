//! Argument rules shared by the subcommands: clap value parsers for numbers
//! with a physical range, and the one resolution of a wind argument (a path
//! or a condition name such as `D090-S08` / the paper's `D90-8`).

use std::path::{Path, PathBuf};

use teevtol::foam::Condition;

/// Default folder of the shipped wind assets, where condition names resolve.
pub const WINDS_DIR: &str = "assets/winds";

/// Smallest voxel spacing accepted (m). Below it a city-sized domain needs
/// billions of voxels; urban RANS at building scale does not go finer.
pub const MIN_SPACING_M: f64 = 0.5;
/// Largest voxel spacing accepted (m): coarser than any building.
pub const MAX_SPACING_M: f64 = 1000.0;
/// Most voxels a grid may have (~21 bytes each in memory while resampling:
/// 4.2 GB), so a bad spacing fails with a message, not an allocation abort.
pub const MAX_VOXELS: usize = 200_000_000;

/// clap value parser of a voxel spacing in metres: finite and in
/// [`MIN_SPACING_M`, `MAX_SPACING_M`].
pub fn spacing_m(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number (expected metres, e.g. 10)"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("{s}: expected a positive, finite spacing in metres"));
    }
    if !(MIN_SPACING_M..=MAX_SPACING_M).contains(&v) {
        return Err(format!("{s} m: expected a spacing between {MIN_SPACING_M} m and {MAX_SPACING_M} m"));
    }
    Ok(v)
}

/// Refuses a grid too large to hold in memory, naming what made it.
pub fn check_voxels(grid: &teevtol::Grid, what: &str) -> anyhow::Result<()> {
    let n = grid.shape.iter().try_fold(1usize, |acc, &s| acc.checked_mul(s));
    match n {
        Some(n) if n <= MAX_VOXELS => Ok(()),
        _ => Err(super::exit::usage(format!(
            "{what}: the grid would have {:?} voxels ({} in all), more than the {MAX_VOXELS} this \
             tool holds in memory; use a coarser spacing",
            grid.shape,
            n.map_or_else(|| "overflowing usize".to_string(), |n| n.to_string())
        ))),
    }
}

/// clap value parser of a finite number (speeds, directions).
pub fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{s}`: expected a finite number")),
    }
}

/// The asset a wind argument names: an existing file as given, else a
/// condition name (`D090-S08`, `D90-8`, `d90-s8`) as `<dir>/<D090-S08>.h5`.
/// Every subcommand that takes an asset resolves it here.
///
/// # Errors
/// Exit 66 (no input) naming the path looked at when neither exists, or
/// when the argument is neither a file nor a condition name.
pub fn resolve_wind(arg: &str, dir: &Path) -> anyhow::Result<PathBuf> {
    let p = PathBuf::from(arg);
    if p.is_file() {
        return Ok(p);
    }
    match Condition::parse(arg) {
        Ok(c) => {
            let named = dir.join(format!("{}.h5", c.name()));
            if named.is_file() {
                Ok(named)
            } else {
                Err(super::exit::no_input(format!(
                    "{arg}: no such file, and the condition's asset {} does not exist (make winds writes it)",
                    named.display()
                )))
            }
        }
        Err(_) if p.exists() => {
            Err(super::exit::no_input(format!("{arg}: not a file (expected a .h5 asset)")))
        }
        Err(_) => Err(super::exit::no_input(format!(
            "{arg}: no such file, and not a condition name like D090-S08 or the paper's D90-8"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_refuses_zero_negative_nan_and_absurd_values() {
        assert_eq!(spacing_m("10"), Ok(10.0));
        assert_eq!(spacing_m("0.5"), Ok(0.5));
        for bad in ["0", "-5", "NaN", "inf", "0.001", "1e9", "ten", ""] {
            assert!(spacing_m(bad).is_err(), "{bad} accepted");
        }
        assert!(finite("nan").is_err() && finite("3.5") == Ok(3.5));
    }

    #[test]
    fn voxel_cap_names_the_shape() {
        let g = teevtol::Grid { origin: [0.0; 3], spacing: [0.5; 3], shape: [4000, 4000, 400] };
        let msg = check_voxels(&g, "--spacing 0.5").unwrap_err().to_string();
        assert!(msg.contains("[4000, 4000, 400]") && msg.contains("--spacing 0.5"), "{msg}");
        let g = teevtol::Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [106, 170, 10] };
        assert!(check_voxels(&g, "x").is_ok());
    }

    #[test]
    fn names_and_paths_resolve_to_the_same_asset() {
        let dir = tempfile::tempdir().unwrap();
        let asset = dir.path().join("D090-S08.h5");
        std::fs::write(&asset, b"x").unwrap();
        for name in ["D090-S08", "D90-8", "d90-s8"] {
            assert_eq!(resolve_wind(name, dir.path()).unwrap(), asset, "{name}");
        }
        assert_eq!(resolve_wind(asset.to_str().unwrap(), Path::new("/nonexistent")).unwrap(), asset);
        let e = resolve_wind("D180-S04", dir.path()).unwrap_err();
        assert!(e.to_string().contains("D180-S04.h5"), "{e}");
        assert_eq!(super::super::exit::classify(&e), super::super::exit::Exit::NoInput);
        assert!(resolve_wind("nonsense.h5", dir.path()).unwrap_err().to_string().contains("condition name"));
    }
}
