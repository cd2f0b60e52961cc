//! Arbitrary bytes as a city OBJ: the checked loader returns a mesh of
//! finite vertices and in-range triangles, or an error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use teevtol::city::CityMesh;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("teevtol-fuzz-{}.obj", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    match CityMesh::load_obj_checked(&path) {
        Ok((mesh, _)) => {
            for o in &mesh.objects {
                assert!(o.vertices.iter().flatten().all(|v| v.is_finite()));
                assert!(o.triangles.iter().flatten().all(|&i| (i as usize) < o.vertices.len()));
            }
        }
        Err(e) => assert!(e.to_string().contains(&path.display().to_string()), "{e}"),
    }
});
