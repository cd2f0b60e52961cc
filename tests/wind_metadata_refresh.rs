//! `teevtol winds --refresh-metadata` on a shipped asset: the metadata that
//! `winds` writes today (CF grid mapping with the city's lon/lat, inflow,
//! blockage, margins, measured mesh uncertainty) is added, the arrays and the
//! solver record stay; an asset from other inputs is refused.

use std::path::{Path, PathBuf};
use std::process::Command;

use teevtol::wind::{read_asset, read_header};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn refresh(out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .current_dir(root())
        .args(["winds", "--refresh-metadata", "--conditions", "D090-S12", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn refresh_adds_todays_metadata_and_keeps_the_arrays() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = root().join("assets/winds/D090-S12.h5");
    std::fs::copy(&shipped, dir.path().join("D090-S12.h5")).unwrap();
    let o = refresh(dir.path(), &["--mesh-uncertainty", "openfoam_cases/mesh_uncertainty.json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = dir.path().join("D090-S12.h5");
    let h = read_header(&path).unwrap();
    let frame = h.frame.expect("the city's lon/lat grid mapping");
    assert!((frame.lon0_deg - 24.9).abs() < 0.2 && (frame.lat0_deg - 60.2).abs() < 0.2, "{frame:?}");
    let b: f64 = h.strings["blockage_ratio"].parse().unwrap();
    assert!(b > 0.01 && b < 0.2, "blockage {b}");
    assert!(h.strings["domain_margins_hmax"].contains("top"));
    assert!(h.strings["inflow"].starts_with("uniform"));
    assert!(h.strings.contains_key("mesh_uncertainty_dijkstra_energy_p95_pct"));
    let before = read_header(&shipped).unwrap();
    for k in ["inputs_sha256", "source_case", "solid_mask", "preset"] {
        assert_eq!(h.strings.get(k), before.strings.get(k), "{k} carried over");
    }
    let (a, r) = (read_asset(&shipped).unwrap(), read_asset(&path).unwrap());
    assert_eq!(a.meta, r.meta);
    assert!(
        a.u == r.u && a.v == r.v && a.w == r.w && a.k == r.k && a.epsilon == r.epsilon && a.solid == r.solid
    );
    // Running it again changes nothing that matters and still succeeds.
    assert!(refresh(dir.path(), &[]).status.success());
}

#[test]
fn an_asset_from_other_inputs_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("D090-S12.h5");
    std::fs::copy(root().join("assets/winds/D090-S12.h5"), &p).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    // The medium preset's inputs differ from those the coarse asset was solved with.
    let o = refresh(dir.path(), &["--preset", "medium"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("D090-S12.h5") && err.contains("inputs_sha256"), "{err}");
    assert_eq!(std::fs::read(&p).unwrap(), bytes, "a refused asset is not rewritten");
    // A malformed uncertainty file is named.
    let bad = dir.path().join("u.json");
    std::fs::write(&bad, r#"{"attrs": {"x": 1}}"#).unwrap();
    let o = refresh(dir.path(), &["--mesh-uncertainty", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("u.json") && err.contains("attrs.x"), "{err}");
}

/// What `make winds-metadata` guarantees for every shipped asset.
#[test]
fn every_shipped_asset_records_its_frame_blockage_margins_mesh_uncertainty_and_residual_plateau() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("assets/winds")).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_none_or(|x| x != "h5") {
            continue;
        }
        let h = read_header(&p).unwrap();
        assert!(h.frame.is_some(), "{}: no CF grid mapping (run make winds-metadata)", p.display());
        for k in [
            "inflow",
            "blockage_ratio",
            "domain_margins_hmax",
            "mesh_uncertainty_dijkstra_energy_p95_pct",
            "residual_plateau",
        ] {
            assert!(h.strings.contains_key(k), "{}: no `{k}` (run make winds-metadata)", p.display());
        }
        n += 1;
    }
    assert_eq!(n, 25, "the 20 paper conditions and the five unseen directions");
}
