//! User OBJ checks: broken files get clear errors (never panics), safe
//! problems are repaired, and the message names the object and the problem.

use std::path::PathBuf;

use teevtol::city::{box_object, CityError, CityMesh};

/// A 10 × 20 × 30 m box as OBJ text; `faces` lets a test break it.
fn box_obj(faces: &[&str]) -> String {
    let mut s = String::from("o tower\n");
    for v in &box_object("tower", [0.0, 0.0, 0.0], [10.0, 20.0, 30.0]).vertices {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for f in faces {
        s += &format!("f {f}\n");
    }
    s
}

fn good_faces() -> Vec<String> {
    box_object("t", [0.0; 3], [1.0; 3])
        .triangles
        .iter()
        .map(|t| format!("{} {} {}", t[0] + 1, t[1] + 1, t[2] + 1))
        .collect()
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn load_err(text: &str) -> (CityError, String) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "broken.obj", text);
    let e = CityMesh::load_obj(&p).expect_err("broken OBJ must be refused");
    let msg = e.to_string();
    assert!(msg.contains("broken.obj"), "message names the file: {msg}");
    (e, msg)
}

#[test]
fn good_box_loads_unchanged() {
    let faces = good_faces();
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "ok.obj", &box_obj(&f))).unwrap();
    assert_eq!(m.objects[0].name, "tower");
    assert!((m.objects[0].signed_volume() - 6000.0).abs() < 1e-6);
    assert!(log.notes.is_empty(), "{:?}", log.notes);
}

#[test]
fn missing_face_is_refused_naming_the_object() {
    let faces = good_faces();
    let f: Vec<&str> = faces.iter().skip(1).map(String::as_str).collect();
    let (e, msg) = load_err(&box_obj(&f));
    assert!(matches!(e, CityError::NotWatertight { count: 1, .. }), "{e:?}");
    assert!(msg.contains("'tower'") && msg.contains("missing"), "{msg}");
}

#[test]
fn flipped_face_is_repaired() {
    let mut faces = good_faces();
    let t: Vec<&str> = faces[3].split(' ').collect();
    faces[3] = format!("{} {} {}", t[0], t[2], t[1]);
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "flip.obj", &box_obj(&f))).unwrap();
    assert_eq!(log.flipped_faces, 1);
    assert!((m.objects[0].signed_volume() - 6000.0).abs() < 1e-6);
}

#[test]
fn inside_out_box_is_flipped() {
    let faces: Vec<String> = good_faces()
        .iter()
        .map(|f| {
            let t: Vec<&str> = f.split(' ').collect();
            format!("{} {} {}", t[0], t[2], t[1])
        })
        .collect();
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "inv.obj", &box_obj(&f))).unwrap();
    assert_eq!(log.flipped_shells, 1);
    assert!(m.objects[0].signed_volume() > 0.0);
}

#[test]
fn degenerate_face_is_dropped() {
    let mut faces = good_faces();
    faces.push("1 1 2".into());
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "deg.obj", &box_obj(&f))).unwrap();
    assert_eq!(log.dropped_degenerate_faces, 1);
    assert_eq!(m.objects[0].triangles.len(), 12);
}

#[test]
fn nan_vertex_is_refused() {
    let faces = good_faces();
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let text = box_obj(&f).replacen("v 10 0 0", "v NaN 0 0", 1);
    assert!(text.contains("NaN"));
    let (e, msg) = load_err(&text);
    assert!(matches!(e, CityError::NonFiniteVertex { .. } | CityError::ObjParse { .. }), "{e:?}");
    assert!(msg.contains("tower") || msg.contains("parse"), "{msg}");
}

#[test]
fn empty_and_garbage_files_are_refused() {
    let (e, _) = load_err("");
    assert!(matches!(e, CityError::EmptyMesh { .. }), "{e:?}");
    let (e, _) = load_err("# only a comment\nv 1 2 3\n");
    assert!(matches!(e, CityError::EmptyMesh { .. }), "{e:?}");
    let (e, _) = load_err("f 1 2 3\n");
    assert!(matches!(e, CityError::ObjFaceIndex { line: 1, index: 1, n_vertices: 0, .. }), "{e:?}");
    let (e, _) = load_err("v a b c\nf 1 1 1\n");
    assert!(matches!(e, CityError::ObjParse { .. }), "{e:?}");
}

#[test]
fn out_of_range_index_is_refused() {
    let mut faces = good_faces();
    faces[0] = "1 2 99".into();
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let (e, msg) = load_err(&box_obj(&f));
    assert!(matches!(e, CityError::ObjFaceIndex { index: 99, n_vertices: 8, .. }), "{e:?}");
    assert!(msg.contains("line ") && msg.contains("vertex 99") && msg.contains("expected"), "{msg}");
}

#[test]
fn degrees_instead_of_metres_is_refused() {
    let faces = good_faces();
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let text = box_obj(&f).replace("v 10 ", "v 0.001 ").replace(" 20 ", " 0.002 ");
    let (e, msg) = load_err(&text);
    assert!(matches!(e, CityError::BadExtent { .. }), "{e:?}");
    assert!(msg.contains("degrees"), "{msg}");
}

#[test]
fn missing_file_names_the_path() {
    let e = CityMesh::load_obj("/nonexistent/city.obj").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/city.obj"), "{e}");
}

/// Two boxes as STL-style triangle soup (no shared vertex indices) weld into
/// closed solids.
#[test]
fn triangle_soup_is_welded() {
    let b = box_object("soup", [0.0; 3], [4.0; 3]);
    let mut s = String::from("g soup\n");
    for (n, t) in b.triangles.iter().enumerate() {
        for &i in t {
            let v = b.vertices[i as usize];
            s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        s += &format!("f {} {} {}\n", 3 * n + 1, 3 * n + 2, 3 * n + 3);
    }
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "soup.obj", &s)).unwrap();
    assert_eq!(m.objects[0].vertices.len(), 8);
    assert_eq!(log.welded_vertices, 36 - 8);
}

/// Boxes written into one group as a single welded mesh (as exporters that
/// merge vertices do).
fn welded_group(boxes: &[([f64; 3], [f64; 3])]) -> String {
    let mut s = String::from("g block\n");
    let mut n = 0;
    for (a, b) in boxes {
        let o = box_object("x", *a, *b);
        for v in &o.vertices {
            s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for t in &o.triangles {
            s += &format!("f {} {} {}\n", t[0] + 1 + n, t[1] + 1 + n, t[2] + 1 + n);
        }
        n += 8;
    }
    s
}

#[test]
fn touching_solids_sharing_a_wall_are_merged() {
    let dir = tempfile::tempdir().unwrap();
    let text = welded_group(&[([0.0; 3], [10.0, 20.0, 30.0]), ([10.0, 0.0, 0.0], [25.0, 20.0, 30.0])]);
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "wall.obj", &text)).unwrap();
    assert_eq!(log.dropped_internal_face_pairs, 2, "{:?}", log.notes);
    assert_eq!(m.objects.len(), 1);
    assert!((m.objects[0].signed_volume() - 25.0 * 20.0 * 30.0).abs() < 1e-6);
}

#[test]
fn solids_touching_along_an_edge_are_separated() {
    let dir = tempfile::tempdir().unwrap();
    let text = welded_group(&[([0.0; 3], [10.0, 10.0, 10.0]), ([10.0, 10.0, 0.0], [20.0, 20.0, 10.0])]);
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "edge.obj", &text)).unwrap();
    assert_eq!(log.split_objects, 1, "{:?}", log.notes);
    assert!((m.objects[0].signed_volume() - 2000.0).abs() < 1e-6);
}

#[test]
fn duplicated_face_is_dropped() {
    let mut faces = good_faces();
    faces.push(faces[5].clone());
    let f: Vec<&str> = faces.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let (m, log) = CityMesh::load_obj_checked(write(&dir, "dup.obj", &box_obj(&f))).unwrap();
    assert_eq!(log.dropped_duplicate_faces, 1);
    assert_eq!(m.objects[0].triangles.len(), 12);
}
