//! The bad-input suite (issue 11): generated corruptions of every reader's
//! input (OpenFOAM fields, polyMesh, decomposed cases, OBJ, HDF5 assets,
//! ONNX policies, OD sets, flight configs) and bad command lines, each run
//! through the real `teevtol` binary. Every case must end with 0 panics, 0
//! aborts (no signal), no exit 0, the sysexits class it belongs to, and a
//! message that names the file (or argument) and says what was expected.
//!
//! Each family starts from a valid input that must succeed (exit 0), so a
//! corruption that "fails" is known to fail because of the corruption.
//!
//! Cases that still fail because of a defect owned by another part of the
//! code are listed in KNOWN_OPEN with their owner; the test fails when an
//! unlisted case fails AND when a listed case passes (remove it then).

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use teevtol::city::{box_object, CityMesh};
use teevtol::wind::{WindField, WindMeta, WriteOptions};
use teevtol::Grid;

const USAGE: i32 = 64;
const DATA: i32 = 65;
const NO_INPUT: i32 = 66;
const CANT_CREATE: i32 = 73;

/// (case, owner, why): failing today because of a defect outside the CLI.
const KNOWN_OPEN: &[(&str, &str, &str)] = &[];

struct Case {
    name: String,
    args: Vec<OsString>,
    /// Accepted exit codes (sysexits class).
    codes: &'static [i32],
    /// Substrings the error message must hold (case-insensitive): the file
    /// or argument, and what was expected.
    must_say: Vec<String>,
}

struct Suite {
    dir: tempfile::TempDir,
    cases: Vec<Case>,
    ort: Option<PathBuf>,
}

fn os(v: &[&str]) -> Vec<OsString> {
    v.iter().map(OsString::from).collect()
}

impl Suite {
    fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    fn add(&mut self, name: &str, args: Vec<OsString>, codes: &'static [i32], must_say: &[&str]) {
        self.cases.push(Case {
            name: name.to_owned(),
            args,
            codes,
            must_say: must_say.iter().map(|s| s.to_lowercase()).collect(),
        });
    }
}

/// Output of one run of the binary, with a wall-clock limit.
struct Run {
    code: Option<i32>,
    signal: Option<i32>,
    stderr: String,
    timed_out: bool,
}

fn run(args: &[OsString], cwd: &Path, ort: Option<&Path>) -> Run {
    use std::os::unix::process::ExitStatusExt;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_teevtol"));
    cmd.args(args).current_dir(cwd).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    if let Some(p) = ort {
        cmd.env("ORT_DYLIB_PATH", p);
    }
    let mut child = cmd.spawn().expect("spawn teevtol");
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stderr, &mut s);
        String::from_utf8_lossy(&s).into_owned()
    });
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            timed_out = true;
            let _ = child.kill();
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Run { code: status.code(), signal: status.signal(), stderr: reader.join().unwrap(), timed_out }
}

// ---------------------------------------------------------------- OpenFOAM

fn header(class: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       {class};\n    object      {object};\n}}\n"
    )
}

/// A structured hex mesh of n cells per axis (spacing 10 m, origin `o`) as
/// the five polyMesh files, outward boundary faces in one wall patch.
fn poly_mesh(n: [usize; 3], o: [f64; 3]) -> BTreeMap<&'static str, String> {
    let [nx, ny, nz] = n;
    let p = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
    let c = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    let mut points = String::new();
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                points += &format!(
                    "({} {} {})\n",
                    o[0] + 10.0 * i as f64,
                    o[1] + 10.0 * j as f64,
                    o[2] + 10.0 * k as f64
                );
            }
        }
    }
    let n_points = (nx + 1) * (ny + 1) * (nz + 1);
    let (mut internal, mut boundary) = (Vec::new(), Vec::new());
    // Faces normal to x at plane i: (i,j,k) (i,j+1,k) (i,j+1,k+1) (i,j,k+1) points +x.
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..=nx {
                let f = [p(i, j, k), p(i, j + 1, k), p(i, j + 1, k + 1), p(i, j, k + 1)];
                if i == 0 {
                    boundary.push((rev(f), c(0, j, k)));
                } else if i == nx {
                    boundary.push((f, c(nx - 1, j, k)));
                } else {
                    internal.push((f, c(i - 1, j, k), c(i, j, k)));
                }
            }
        }
    }
    for k in 0..nz {
        for j in 0..=ny {
            for i in 0..nx {
                let f = [p(i, j, k), p(i, j, k + 1), p(i + 1, j, k + 1), p(i + 1, j, k)];
                if j == 0 {
                    boundary.push((rev(f), c(i, 0, k)));
                } else if j == ny {
                    boundary.push((f, c(i, ny - 1, k)));
                } else {
                    internal.push((f, c(i, j - 1, k), c(i, j, k)));
                }
            }
        }
    }
    for k in 0..=nz {
        for j in 0..ny {
            for i in 0..nx {
                let f = [p(i, j, k), p(i + 1, j, k), p(i + 1, j + 1, k), p(i, j + 1, k)];
                if k == 0 {
                    boundary.push((rev(f), c(i, j, 0)));
                } else if k == nz {
                    boundary.push((f, c(i, j, nz - 1)));
                } else {
                    internal.push((f, c(i, j, k - 1), c(i, j, k)));
                }
            }
        }
    }
    let n_faces = internal.len() + boundary.len();
    let mut faces = String::new();
    let mut owner = String::new();
    let mut neighbour = String::new();
    for (f, o, nb) in &internal {
        faces += &format!("4({} {} {} {})\n", f[0], f[1], f[2], f[3]);
        owner += &format!("{o}\n");
        neighbour += &format!("{nb}\n");
    }
    for (f, o) in &boundary {
        faces += &format!("4({} {} {} {})\n", f[0], f[1], f[2], f[3]);
        owner += &format!("{o}\n");
    }
    let mut m = BTreeMap::new();
    m.insert("points", format!("{}\n{n_points}\n(\n{points})\n", header("vectorField", "points")));
    m.insert("faces", format!("{}\n{n_faces}\n(\n{faces})\n", header("faceList", "faces")));
    m.insert("owner", format!("{}\n{n_faces}\n(\n{owner})\n", header("labelList", "owner")));
    m.insert(
        "neighbour",
        format!("{}\n{}\n(\n{neighbour})\n", header("labelList", "neighbour"), internal.len()),
    );
    m.insert(
        "boundary",
        format!(
            "{}\n1\n(\n    walls\n    {{\n        type wall;\n        nFaces {};\n        startFace {};\n    }}\n)\n",
            header("polyBoundaryMesh", "boundary"),
            boundary.len(),
            internal.len()
        ),
    );
    m
}

fn rev(f: [usize; 4]) -> [usize; 4] {
    [f[0], f[3], f[2], f[1]]
}

fn field_file(object: &str, n: usize) -> String {
    let (class, kind, values, wall) = if object == "U" {
        (
            "volVectorField",
            "vector",
            (0..n).map(|i| format!("({} 0.5 0)\n", 3.0 + i as f64 * 0.1)).collect::<String>(),
            "(0 0 0)",
        )
    } else {
        (
            "volScalarField",
            "scalar",
            (0..n).map(|i| format!("{}\n", 0.1 + i as f64 * 0.01)).collect::<String>(),
            "0.1",
        )
    };
    let dims = if object == "U" {
        "[0 1 -1 0 0 0 0]"
    } else if object == "k" {
        "[0 2 -2 0 0 0 0]"
    } else {
        "[0 2 -3 0 0 0 0]"
    };
    format!(
        "{}dimensions      {dims};\n\ninternalField   nonuniform List<{kind}>\n{n}\n(\n{values})\n;\n\nboundaryField\n{{\n    walls\n    {{\n        type            fixedValue;\n        value           uniform {wall};\n    }}\n}}\n",
        header(class, object)
    )
}

/// Writes a finished case (mesh + time 100) into `dir`.
fn write_case(dir: &Path, n: [usize; 3], o: [f64; 3]) {
    let mesh = dir.join("constant/polyMesh");
    std::fs::create_dir_all(&mesh).unwrap();
    for (name, text) in poly_mesh(n, o) {
        std::fs::write(mesh.join(name), text).unwrap();
    }
    let t = dir.join("100");
    std::fs::create_dir_all(&t).unwrap();
    let cells = n[0] * n[1] * n[2];
    for f in ["U", "k", "epsilon"] {
        std::fs::write(t.join(f), field_file(f, cells)).unwrap();
    }
    std::fs::create_dir_all(dir.join("system")).unwrap();
}

const N_CASE: [usize; 3] = [4, 4, 2];

fn decompose_dict(n: usize) -> String {
    format!("{}numberOfSubdomains {n};\nmethod simple;\n", header("dictionary", "decomposeParDict"))
}

/// `cellProcAddressing` of processor `p` (2x4x2 cells at x offset 2p) in
/// the whole 4x4x2 mesh: local i + 2(j + 4k) -> global (i + 2p) + 4(j + 4k).
fn cell_proc_addressing(p: usize) -> String {
    let map: String = (0..16).map(|c| format!("{}\n", (c % 2 + 2 * p) + 4 * (c / 2))).collect();
    format!("{}\n16\n(\n{map})\n", header("labelList", "cellProcAddressing"))
}

/// A decomposed case: two processors of 2x4x2 cells side by side, with the
/// decomposeParDict and cellProcAddressing that decomposePar writes.
fn write_decomposed(dir: &Path) {
    std::fs::create_dir_all(dir.join("system")).unwrap();
    std::fs::write(dir.join("system/decomposeParDict"), decompose_dict(2)).unwrap();
    for p in 0..2 {
        let proc = dir.join(format!("processor{p}"));
        write_case(&proc, [2, 4, 2], [20.0 * p as f64, 0.0, 0.0]);
        std::fs::write(proc.join("constant/polyMesh/cellProcAddressing"), cell_proc_addressing(p)).unwrap();
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

/// Text edits of one file: (label, edit).
type TextEdit = (&'static str, Box<dyn Fn(&str) -> Option<String>>);

fn replace_once(text: &str, from: &str, to: &str) -> Option<String> {
    text.find(from).map(|i| format!("{}{to}{}", &text[..i], &text[i + from.len()..]))
}

/// Replaces the list count (the first line that is a bare integer after the header).
fn set_count(text: &str, to: &str) -> Option<String> {
    let body = text.find('}')?;
    let rest = &text[body..];
    let mut off = body;
    for line in rest.split_inclusive('\n') {
        let t = line.trim();
        if !t.is_empty() && t.chars().all(|c| c.is_ascii_digit()) {
            return Some(format!("{}{to}\n{}", &text[..off], &text[off + line.len()..]));
        }
        if t.starts_with("internalField") && t.ends_with('>') {
            // The count is the next line.
        }
        off += line.len();
    }
    None
}

/// The n-th line inside the list (after "(\n"), 0-based.
fn list_line(text: &str, n: usize, to: &str) -> Option<String> {
    let start = text.find("\n(\n")? + 3;
    let mut off = start;
    for (i, line) in text[start..].split_inclusive('\n').enumerate() {
        if i == n {
            return Some(format!("{}{to}\n{}", &text[..off], &text[off + line.len()..]));
        }
        off += line.len();
    }
    None
}

fn field_edits() -> Vec<TextEdit> {
    vec![
        ("empty", Box::new(|_| Some(String::new()))),
        ("truncated-half", Box::new(|t| Some(t[..t.len() / 2].to_owned()))),
        ("truncated-before-close", Box::new(|t| t.rfind(")\n;").map(|i| t[..i].to_owned()))),
        ("header-only", Box::new(|t| t.find("}\n").map(|i| t[..i + 2].to_owned()))),
        ("count-too-big", Box::new(|t| set_count(t, "33"))),
        ("count-too-small", Box::new(|t| set_count(t, "31"))),
        ("count-huge", Box::new(|t| set_count(t, "999999999999"))),
        ("count-negative", Box::new(|t| set_count(t, "-3"))),
        (
            "nan-value",
            Box::new(|t| list_line(t, 3, if t.contains("List<vector>") { "(nan 0 0)" } else { "nan" })),
        ),
        (
            "inf-value",
            Box::new(|t| list_line(t, 4, if t.contains("List<vector>") { "(1e400 0 0)" } else { "1e400" })),
        ),
        (
            "word-in-list",
            Box::new(|t| list_line(t, 2, if t.contains("List<vector>") { "(1 banana 0)" } else { "banana" })),
        ),
        (
            "wrong-arity",
            Box::new(|t| list_line(t, 1, if t.contains("List<vector>") { "(1 2)" } else { "(1 2 3)" })),
        ),
        ("unbalanced-paren", Box::new(|t| replace_once(t, ")\n;", ";"))),
        (
            "compact-huge",
            Box::new(|t| {
                let a = t.find("internalField")?;
                let b = t[a..].find(";\n")? + a;
                let kind = if t.contains("List<vector>") {
                    "vector> 99999999999{(1 0 0)}"
                } else {
                    "scalar> 99999999999{1}"
                };
                Some(format!("{}internalField   nonuniform List<{kind};{}", &t[..a], &t[b + 1..]))
            }),
        ),
        (
            "uniform-wrong-arity",
            Box::new(|t| {
                let a = t.find("internalField")?;
                let b = t[a..].find(";\n")? + a;
                let v = if t.contains("List<vector>") { "uniform (1 2)" } else { "uniform (1 2 3)" };
                Some(format!("{}internalField   {v}{}", &t[..a], &t[b..]))
            }),
        ),
        (
            "binary-header-ascii-body",
            Box::new(|t| replace_once(t, "format      ascii;", "format      binary;")),
        ),
        (
            "arch-lies",
            Box::new(|t| {
                replace_once(
                    t,
                    "format      ascii;",
                    "format      binary;\n    arch        \"LSB;label=64;scalar=32\";",
                )
            }),
        ),
        (
            "garbage-bytes",
            Box::new(|t| Some(t.chars().map(|c| if c.is_ascii_digit() { '\u{7f}' } else { c }).collect())),
        ),
        ("no-foamfile-header", Box::new(|t| t.find("}\n").map(|i| t[i + 2..].to_owned()))),
        ("no-internalField", Box::new(|t| replace_once(t, "internalField", "externalField"))),
    ]
}

fn mesh_edits(file: &'static str) -> Vec<TextEdit> {
    let mut v: Vec<TextEdit> = vec![
        ("empty", Box::new(|_| Some(String::new()))),
        ("truncated-half", Box::new(|t| Some(t[..t.len() / 2].to_owned()))),
        ("count-too-big", Box::new(|t| set_count(t, "100000"))),
        ("count-huge", Box::new(|t| set_count(t, "999999999999"))),
        ("word-in-list", Box::new(|t| list_line(t, 2, "banana"))),
    ];
    match file {
        "points" => {
            v.push(("nan-point", Box::new(|t| list_line(t, 0, "(nan 0 0)"))));
            v.push(("inf-point", Box::new(|t| list_line(t, 1, "(1e400 0 0)"))));
            v.push(("huge-point", Box::new(|t| list_line(t, 1, "(1e30 1e30 1e30)"))));
            v.push(("short-point", Box::new(|t| list_line(t, 1, "(1 2)"))));
        }
        "faces" => {
            v.push(("label-out-of-range", Box::new(|t| list_line(t, 0, "4(0 1 999999 2)"))));
            v.push(("label-huge", Box::new(|t| list_line(t, 0, "4(0 1 99999999999999 2)"))));
            v.push(("label-negative", Box::new(|t| list_line(t, 0, "4(0 1 -7 2)"))));
            v.push(("two-point-face", Box::new(|t| list_line(t, 0, "2(0 1)"))));
            v.push(("face-size-lies", Box::new(|t| list_line(t, 0, "9(0 1 2 3)"))));
        }
        "owner" => {
            v.push(("label-huge", Box::new(|t| list_line(t, 0, "1099511627776"))));
            v.push(("label-negative", Box::new(|t| list_line(t, 0, "-1"))));
            v.push(("label-beyond-cells", Box::new(|t| list_line(t, 0, "5000"))));
        }
        "neighbour" => {
            v.push(("label-huge", Box::new(|t| list_line(t, 0, "1099511627776"))));
            v.push(("count-beyond-faces", Box::new(|t| set_count(t, "1000"))));
        }
        _ => {}
    }
    v
}

fn foam_cases(s: &mut Suite) {
    let good = s.path("foam/good");
    write_case(&good, N_CASE, [0.0; 3]);
    let out = |s: &Suite, name: &str| s.path(&format!("out/{name}.h5")).into_os_string();
    let args = |case: &Path, name: &str, s: &Suite| -> Vec<OsString> {
        let mut a = os(&["import"]);
        a.push(case.as_os_str().to_owned());
        a.push("--out".into());
        a.push(out(s, name));
        a
    };
    let good_args = args(&good, "good", s);
    s.add("foam/good (must succeed)", good_args, &[0], &[]);
    for f in ["U", "k", "epsilon"] {
        let text = std::fs::read_to_string(good.join("100").join(f)).unwrap();
        for (label, edit) in field_edits() {
            let Some(bad) = edit(&text) else { panic!("edit {label} does not apply to {f}") };
            let name = format!("foam-field-{f}-{label}");
            let case = s.path(&format!("foam/{name}"));
            copy_dir(&good, &case);
            std::fs::write(case.join("100").join(f), bad).unwrap();
            let a = args(&case, &name, s);
            s.add(&name, a, &[DATA], &[&format!("100/{f}"), "expected"]);
        }
    }
    for f in ["points", "faces", "owner", "neighbour"] {
        let text = std::fs::read_to_string(good.join("constant/polyMesh").join(f)).unwrap();
        for (label, edit) in mesh_edits(f) {
            let Some(bad) = edit(&text) else { panic!("edit {label} does not apply to {f}") };
            let name = format!("foam-mesh-{f}-{label}");
            let case = s.path(&format!("foam/{name}"));
            copy_dir(&good, &case);
            std::fs::write(case.join("constant/polyMesh").join(f), bad).unwrap();
            let a = args(&case, &name, s);
            if label == "huge-point" {
                // A finite 1e30 point is not malformed; the grid it spans is refused by size.
                s.add(&name, a, &[USAGE, DATA], &[&name, "voxels", "coarser spacing"]);
            } else {
                s.add(&name, a, &[DATA], &[&format!("polyMesh/{f}"), "expected"]);
            }
        }
    }
    for f in ["100/U", "constant/polyMesh/faces", "constant/polyMesh/owner"] {
        let name = format!("foam-missing-{}", f.replace('/', "-"));
        let case = s.path(&format!("foam/{name}"));
        copy_dir(&good, &case);
        std::fs::remove_file(case.join(f)).unwrap();
        let a = args(&case, &name, s);
        let what = if f == "100/U" { "no time directory with U" } else { f };
        s.add(&name, a, &[NO_INPUT, DATA], &[what]);
    }
    let name = "foam-no-time-dir";
    let case = s.path(&format!("foam/{name}"));
    copy_dir(&good, &case);
    std::fs::remove_dir_all(case.join("100")).unwrap();
    let a = args(&case, name, s);
    s.add(name, a, &[DATA, NO_INPUT], &[name, "time"]);
    let name = "foam-case-missing";
    let a = args(&s.path("foam/nonexistent"), name, s);
    s.add(name, a, &[NO_INPUT], &["nonexistent"]);
    let name = "foam-time-not-there";
    let mut a = args(&good, name, s);
    a.extend(os(&["--time", "555"]));
    s.add(name, a, &[DATA, NO_INPUT, USAGE], &["555"]);

    // Decomposed.
    let dgood = s.path("foam/decomposed-good");
    write_decomposed(&dgood);
    let a = args(&dgood, "decomposed-good", s);
    s.add("foam/decomposed-good (must succeed)", a, &[0], &[]);
    let decomposed = |s: &mut Suite, label: &str, edit: &dyn Fn(&Path), must: &[&str]| {
        let name = format!("foam-decomposed-{label}");
        let case = s.path(&format!("foam/{name}"));
        copy_dir(&dgood, &case);
        edit(&case);
        let a = args(&case, &name, s);
        s.add(&name, a, &[DATA, NO_INPUT], must);
    };
    decomposed(
        s,
        "processor1-missing",
        &|c| std::fs::remove_dir_all(c.join("processor1")).unwrap(),
        &["processor1"],
    );
    decomposed(
        s,
        "processor1-time-missing",
        &|c| std::fs::remove_dir_all(c.join("processor1/100")).unwrap(),
        &["processor1"],
    );
    decomposed(
        s,
        "processor1-U-short",
        &|c| {
            let p = c.join("processor1/100/U");
            let t = std::fs::read_to_string(&p).unwrap();
            std::fs::write(&p, set_count(&t, "15").unwrap()).unwrap();
        },
        &["processor1", "expected"],
    );
    decomposed(
        s,
        "dict-says-three",
        &|c| std::fs::write(c.join("system/decomposeParDict"), decompose_dict(3)).unwrap(),
        &["decomposeParDict", "3"],
    );
    decomposed(
        s,
        "addressing-duplicate",
        &|c| {
            let p = c.join("processor1/constant/polyMesh/cellProcAddressing");
            let t = std::fs::read_to_string(&p).unwrap();
            std::fs::write(&p, list_line(&t, 1, "2").unwrap()).unwrap();
        },
        &["cellProcAddressing"],
    );
    decomposed(
        s,
        "processor1-faces-corrupt",
        &|c| {
            let p = c.join("processor1/constant/polyMesh/faces");
            let t = std::fs::read_to_string(&p).unwrap();
            std::fs::write(&p, list_line(&t, 0, "4(0 1 999999 2)").unwrap()).unwrap();
        },
        &["processor1", "faces", "expected"],
    );
}

// --------------------------------------------------------------------- OBJ

fn obj_cases(s: &mut Suite) {
    let mut objects = Vec::new();
    for i in 0..3 {
        let x = i as f64 * 60.0;
        objects.push(box_object(&format!("b{i}"), [x, 0.0, 0.0], [x + 30.0, 30.0, 20.0 + 5.0 * i as f64]));
    }
    let good = s.path("obj/good.obj");
    std::fs::create_dir_all(good.parent().unwrap()).unwrap();
    CityMesh { objects }.write_obj(&good, "bad-input suite").unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    let obj_args = |s: &Suite, input: &Path, name: &str| -> Vec<OsString> {
        let mut a = os(&["city", "--obj"]);
        a.push(input.as_os_str().to_owned());
        a.push("--out".into());
        a.push(s.path(&format!("out/city-{name}/c.obj")).into_os_string());
        a
    };
    let a = obj_args(s, &good, "good");
    s.add("obj/good (must succeed)", a, &[0], &[]);
    let first_f = |t: &str| t.lines().position(|l| l.starts_with("f ")).unwrap();
    type ObjEdit = (&'static str, Box<dyn Fn(&str) -> String>, &'static [&'static str]);
    let edits: Vec<ObjEdit> = vec![
        ("empty", Box::new(|_| String::new()), &["expected"]),
        ("garbage", Box::new(|_| "\u{0}\u{1}\u{2}binary\u{ff}junk\n".repeat(40)), &[]),
        ("truncated-half", Box::new(|t: &str| t[..t.len() / 2].to_owned()), &[]),
        ("nan-vertex", Box::new(|t: &str| t.replacen("\nv ", "\nv nan 0 0\n#", 1)), &["not finite"]),
        ("inf-vertex", Box::new(|t: &str| t.replacen("\nv ", "\nv 1e400 0 0\n#", 1)), &["finite"]),
        (
            "index-out-of-range",
            Box::new(move |t: &str| {
                let mut l: Vec<String> = t.lines().map(str::to_owned).collect();
                let i = first_f(t);
                l[i] = "f 1 2 9999".into();
                l.join("\n")
            }),
            &["9999"],
        ),
        (
            "index-zero",
            Box::new(move |t: &str| {
                let mut l: Vec<String> = t.lines().map(str::to_owned).collect();
                let i = first_f(t);
                l[i] = "f 0 1 2".into();
                l.join("\n")
            }),
            &[],
        ),
        (
            "face-removed",
            Box::new(move |t: &str| {
                let mut l: Vec<&str> = t.lines().collect();
                l.remove(first_f(t));
                l.join("\n")
            }),
            &["watertight", "expected"],
        ),
        (
            "no-faces",
            Box::new(|t: &str| t.lines().filter(|l| !l.starts_with("f ")).collect::<Vec<_>>().join("\n")),
            &["no faces", "expected"],
        ),
        ("degrees-extent", Box::new(|t: &str| scale_obj(t, 1e-5)), &["extent", "expected"]),
        ("huge-extent", Box::new(|t: &str| scale_obj(t, 1e5)), &["extent", "expected"]),
        ("flat-building", Box::new(|t: &str| flatten_obj(t)), &[]),
        ("word-as-coordinate", Box::new(|t: &str| t.replacen("\nv ", "\nv east 0 0\n#", 1)), &[]),
    ];
    for (label, edit, must) in edits {
        let name = format!("obj-{label}");
        let p = s.path(&format!("obj/{name}.obj"));
        std::fs::write(&p, edit(&text)).unwrap();
        let a = obj_args(s, &p, &name);
        let mut m = vec![format!("{name}.obj")];
        m.extend(must.iter().map(|x| x.to_string()));
        let m: Vec<&str> = m.iter().map(String::as_str).collect();
        s.add(&name, a, &[DATA], &m);
    }
    let a = obj_args(s, &s.path("obj/nonexistent.obj"), "missing");
    s.add("obj-missing", a, &[NO_INPUT], &["nonexistent.obj"]);
    let a = obj_args(s, &s.path("obj"), "dir");
    s.add("obj-is-a-directory", a, &[NO_INPUT, DATA], &["obj"]);
}

fn scale_obj(t: &str, f: f64) -> String {
    t.lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("v ") {
                let v: Vec<f64> = rest.split_whitespace().map(|x| x.parse::<f64>().unwrap() * f).collect();
                format!("v {} {} {}", v[0], v[1], v[2])
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn flatten_obj(t: &str) -> String {
    t.lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("v ") {
                let v: Vec<f64> = rest.split_whitespace().map(|x| x.parse::<f64>().unwrap()).collect();
                format!("v {} {} 0", v[0], v[1])
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

// ------------------------------------------------------------- HDF5 assets

const ASSET_GRID: Grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [8, 6, 4] };

fn write_good_asset(path: &Path) {
    let n = ASSET_GRID.n_cells();
    let mut solid = vec![0u8; n];
    for k in 0..2 {
        solid[ASSET_GRID.index([3, 3, k])] = 1;
    }
    let mut f = WindField::uniform(ASSET_GRID, solid, [2.0, 1.0, 0.0]);
    f.meta = WindMeta {
        name: "D000-S04".into(),
        speed_ms: 4.0,
        direction_deg: 0.0,
        converged: true,
        convergence_criterion: "synthetic".into(),
        solver: "synthetic".into(),
        ..f.meta.clone()
    };
    teevtol::wind::write_asset(path, &f, &WriteOptions::default()).unwrap();
}

fn h5_edit(path: &Path, edit: &dyn Fn(&hdf5::File) -> hdf5::Result<()>) {
    let f = hdf5::File::open_rw(path).unwrap();
    edit(&f).unwrap();
    f.close().unwrap();
}

/// Sets a grid attribute under its old name and, where the asset has it,
/// its axis-named twin (`origin` and `origin_xyz`), so the lie is consistent.
fn set_f64s(f: &hdf5::File, name: &str, v: &[f64]) -> hdf5::Result<()> {
    for n in [name.to_owned(), format!("{name}_xyz")] {
        if f.attr(&n).is_ok() {
            f.delete_attr(&n)?;
            f.new_attr_builder().with_data(v).create(n.as_str())?;
        }
    }
    Ok(())
}

fn replace_ds<T: hdf5::H5Type>(f: &hdf5::File, name: &str, shape: &[usize], data: &[T]) -> hdf5::Result<()> {
    f.unlink(name)?;
    f.new_dataset::<T>().shape(shape.to_vec()).create(name)?.write_raw(data)
}

fn asset_cases(s: &mut Suite) {
    let good = s.path("h5/good.h5");
    std::fs::create_dir_all(good.parent().unwrap()).unwrap();
    write_good_asset(&good);
    let bytes = std::fs::read(&good).unwrap();
    let [nx, ny, nz] = ASSET_GRID.shape;
    let n = nx * ny * nz;
    let info = |p: &Path| -> Vec<OsString> {
        let mut a = os(&["info", "--stats"]);
        a.push(p.as_os_str().to_owned());
        a
    };
    s.add("h5/good info (must succeed)", info(&good), &[0], &[]);
    let mut export = os(&["export", "vti"]);
    export.push(good.clone().into_os_string());
    export.push("--out".into());
    export.push(s.path("out/good.vti").into_os_string());
    s.add("h5/good export (must succeed)", export, &[0], &[]);

    let byte_edits: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("truncated-10pct", bytes[..bytes.len() / 10].to_vec()),
        ("truncated-half", bytes[..bytes.len() / 2].to_vec()),
        ("truncated-last-byte", bytes[..bytes.len() - 1].to_vec()),
        ("text", b"this is not an HDF5 file\n".repeat(100)),
        ("superblock-zeroed", {
            let mut b = bytes.clone();
            b[..64].fill(0);
            b
        }),
    ];
    for (label, b) in byte_edits {
        let name = format!("h5-{label}");
        let p = s.path(&format!("h5/{name}.h5"));
        std::fs::write(&p, b).unwrap();
        s.add(&name, info(&p), &[DATA], &[&format!("{name}.h5")]);
    }
    type H5Edit = Box<dyn Fn(&hdf5::File) -> hdf5::Result<()>>;
    let nan_u = {
        let mut v = vec![1.0f32; n];
        v[5] = f32::NAN;
        v
    };
    let inf_k = {
        let mut v = vec![0.1f32; n];
        v[7] = f32::INFINITY;
        v
    };
    let edits: Vec<(&str, H5Edit, &[&str])> = vec![
        (
            "schema-wrong",
            Box::new(|f| {
                use std::str::FromStr;
                f.delete_attr("schema")?;
                let v = hdf5::types::VarLenUnicode::from_str("teevtol-wind/9").unwrap();
                f.new_attr::<hdf5::types::VarLenUnicode>().shape(()).create("schema")?.write_scalar(&v)
            }),
            &["schema", "expected"],
        ),
        ("schema-missing", Box::new(|f| f.delete_attr("schema")), &["schema"]),
        ("k-missing", Box::new(|f| f.unlink("k")), &["`k`"]),
        ("shape-attr-lies", Box::new(|f| set_f64s(f, "shape", &[9.0, 6.0, 4.0])), &["expected"]),
        ("shape-attr-fraction", Box::new(|f| set_f64s(f, "shape", &[8.5, 6.0, 4.0])), &["shape", "expected"]),
        ("shape-attr-huge", Box::new(|f| set_f64s(f, "shape", &[1e12, 1e12, 1e12])), &["shape"]),
        (
            "spacing-negative",
            Box::new(|f| set_f64s(f, "spacing", &[-10.0, 10.0, 10.0])),
            &["spacing", "expected"],
        ),
        ("spacing-zero", Box::new(|f| set_f64s(f, "spacing", &[0.0, 10.0, 10.0])), &["spacing", "expected"]),
        ("origin-nan", Box::new(|f| set_f64s(f, "origin", &[f64::NAN, 0.0, 0.0])), &["origin", "expected"]),
        ("origin-short", Box::new(|f| set_f64s(f, "origin", &[0.0, 0.0])), &["origin", "expected"]),
        (
            "solid-float-half",
            Box::new(move |f| replace_ds(f, "solid", &[nz, ny, nx], &vec![0.5f32; n])),
            &["solid", "expected"],
        ),
        (
            "solid-value-7",
            Box::new(move |f| replace_ds(f, "solid", &[nz, ny, nx], &vec![7u8; n])),
            &["solid", "expected"],
        ),
        (
            "u-int16",
            Box::new(move |f| replace_ds(f, "u", &[nz, ny, nx], &vec![1i16; n])),
            &["`u`", "expected"],
        ),
        ("u-nan", Box::new(move |f| replace_ds(f, "u", &[nz, ny, nx], &nan_u)), &["`u`", "expected"]),
        ("k-inf", Box::new(move |f| replace_ds(f, "k", &[nz, ny, nx], &inf_k)), &["`k`", "expected"]),
        (
            "v-wrong-shape",
            Box::new(move |f| replace_ds(f, "v", &[nx, ny, nz], &vec![1f32; n])),
            &["`v`", "expected"],
        ),
        (
            "w-short",
            Box::new(move |f| replace_ds(f, "w", &[n - 1], &vec![1f32; n - 1])),
            &["`w`", "expected"],
        ),
        (
            "epsilon-2d",
            Box::new(move |f| replace_ds(f, "epsilon", &[nz * ny, nx], &vec![1f32; n])),
            &["epsilon", "expected"],
        ),
    ];
    for (label, edit, must) in edits {
        let name = format!("h5-{label}");
        let p = s.path(&format!("h5/{name}.h5"));
        std::fs::copy(&good, &p).unwrap();
        h5_edit(&p, &*edit);
        let mut m = vec![format!("{name}.h5")];
        m.extend(must.iter().map(|x| x.to_string()));
        let m: Vec<&str> = m.iter().map(String::as_str).collect();
        s.add(&name, info(&p), &[DATA], &m);
    }
    s.add("h5-missing", info(&s.path("h5/nonexistent.h5")), &[NO_INPUT], &["nonexistent.h5"]);
    std::fs::create_dir_all(s.path("h5/dir.h5")).unwrap();
    s.add("h5-is-a-directory", info(&s.path("h5/dir.h5")), &[NO_INPUT], &["dir.h5"]);
    // export writes where it cannot: a path below a regular file.
    let mut a = os(&["export", "vti"]);
    a.push(good.clone().into_os_string());
    a.push("--out".into());
    a.push(good.join("x.vti").into_os_string());
    s.add("export-out-below-a-file", a, &[CANT_CREATE], &["x.vti"]);
}

// -------------------------------------------- OD sets, consumers, configs

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn od_cases(s: &mut Suite) {
    let od_text = std::fs::read_to_string(repo("assets/od/helsinki.json")).unwrap();
    let od: serde_json::Value = serde_json::from_str(&od_text).unwrap();
    let wind = repo("assets/winds/D000-S04.h5");
    let field = teevtol::wind::read_asset(&wind).unwrap();
    let solid_cell =
        (0..field.grid.n_cells()).find(|&i| field.solid[i] == 1 && i % field.grid.shape[0] > 10).unwrap();
    let [nx, ny, _] = field.grid.shape;
    let solid_ijk = [solid_cell % nx, (solid_cell / nx) % ny, solid_cell / (nx * ny)];
    let base = |s: &Suite, od: &Path, name: &str| -> Vec<OsString> {
        let mut a = os(&["baselines", "--pairs", "OD1", "--no-pareto", "--wind"]);
        a.push(wind.clone().into_os_string());
        a.push("--od".into());
        a.push(od.as_os_str().to_owned());
        a.push("--out".into());
        a.push(s.path(&format!("out/baselines-{name}")).into_os_string());
        a.push("--slices".into());
        a.push(s.path(&format!("out/slices-{name}")).into_os_string());
        a
    };
    std::fs::create_dir_all(s.path("od")).unwrap();
    let good = s.path("od/good.json");
    std::fs::write(&good, &od_text).unwrap();
    let a = base(s, &good, "good");
    s.add("od/good baselines (must succeed)", a, &[0], &[]);
    type JsonEdit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(&str, JsonEdit, &[&str])> = vec![
        ("schema-wrong", Box::new(|v| v["schema"] = "teevtol-od/9".into()), &["schema", "expected"]),
        ("grid-missing", Box::new(|v| drop(v.as_object_mut().unwrap().remove("grid"))), &["grid"]),
        ("eval-missing", Box::new(|v| drop(v.as_object_mut().unwrap().remove("eval"))), &["eval"]),
        ("grid-origin-shifted", Box::new(|v| v["grid"]["origin"][0] = (-520.0).into()), &["grid"]),
        ("grid-shape-other", Box::new(|v| v["grid"]["shape"] = serde_json::json!([103, 168, 11])), &["grid"]),
        (
            "grid-spacing-zero",
            Box::new(|v| v["grid"]["spacing"] = serde_json::json!([0.0, 10.0, 10.0])),
            &["spacing"],
        ),
        (
            "pair-origin-is-dest",
            Box::new(|v| v["eval"][0]["dest"] = v["eval"][0]["origin"].clone()),
            &["OD1"],
        ),
        (
            "pair-dest-outside-grid",
            Box::new(|v| v["eval"][0]["dest"] = serde_json::json!([999, 0, 1])),
            &["OD1"],
        ),
        (
            "pair-origin-negative",
            Box::new(|v| v["eval"][0]["origin"] = serde_json::json!([-1, 0, 1])),
            &["expected"],
        ),
        (
            "pair-cell-two-coords",
            Box::new(|v| v["eval"][0]["origin"] = serde_json::json!([1, 2])),
            &["expected"],
        ),
        ("pair-distance-string", Box::new(|v| v["eval"][0]["distance_m"] = "far".into()), &["expected"]),
        ("pair-class-unknown", Box::new(|v| v["eval"][0]["class"] = "medium".into()), &["medium"]),
        (
            "pool-dest-outside-grid",
            Box::new(|v| {
                let pools = v["pools"].as_object_mut().unwrap();
                let first = pools.values_mut().next().unwrap();
                first[0]["dest"] = serde_json::json!([5000, 5000, 5000]);
            }),
            &["5000"],
        ),
    ];
    for (label, edit, must) in edits {
        let name = format!("od-{label}");
        let p = s.path(&format!("od/{name}.json"));
        let mut v = od.clone();
        edit(&mut v);
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        let a = base(s, &p, &name);
        let mut m = vec![format!("{name}.json")];
        m.extend(must.iter().map(|x| x.to_string()));
        let m: Vec<&str> = m.iter().map(String::as_str).collect();
        s.add(&name, a, &[DATA], &m);
    }
    // An OD pair inside a building is "solid", not "unreachable".
    let name = "od-pair-origin-in-building";
    let p = s.path(&format!("od/{name}.json"));
    let mut v = od.clone();
    v["eval"][0]["origin"] = serde_json::json!(solid_ijk);
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    let a = base(s, &p, name);
    s.add(name, a, &[DATA], &[&format!("{name}.json"), "solid"]);
    for (label, text) in [
        ("empty", String::new()),
        ("truncated", od_text[..od_text.len() / 2].to_owned()),
        ("not-json", "schema = 'x'".into()),
    ] {
        let name = format!("od-{label}");
        let p = s.path(&format!("od/{name}.json"));
        std::fs::write(&p, text).unwrap();
        let a = base(s, &p, &name);
        s.add(&name, a, &[DATA], &[&format!("{name}.json")]);
    }
    let a = base(s, &s.path("od/nonexistent.json"), "missing");
    s.add("od-missing", a, &[NO_INPUT], &["nonexistent.json"]);

    // Consumers refuse an asset whose grid differs from the OD set's, and an unconverged one.
    let other = s.path("od/other-grid.h5");
    write_good_asset(&other);
    let mut a = os(&["baselines", "--pairs", "OD1", "--no-pareto", "--od"]);
    a.push(good.clone().into_os_string());
    a.push("--wind".into());
    a.push(other.into_os_string());
    a.push("--out".into());
    a.push(s.path("out/b-other").into_os_string());
    a.push("--slices".into());
    a.push(s.path("out/b-other-s").into_os_string());
    s.add("baselines-wind-grid-differs", a, &[DATA], &["other-grid.h5", "grid"]);
    let unconverged = s.path("od/unconverged.h5");
    std::fs::copy(&wind, &unconverged).unwrap();
    h5_edit(&unconverged, &|f| {
        f.delete_attr("converged")?;
        f.new_attr::<i64>().shape(()).create("converged")?.as_writer().write_scalar(&0i64)
    });
    let mut a = os(&["baselines", "--pairs", "OD1", "--no-pareto", "--od"]);
    a.push(good.clone().into_os_string());
    a.push("--wind".into());
    a.push(unconverged.into_os_string());
    a.push("--out".into());
    a.push(s.path("out/b-unconv").into_os_string());
    a.push("--slices".into());
    a.push(s.path("out/b-unconv-s").into_os_string());
    s.add("baselines-unconverged-asset", a, &[DATA], &["unconverged.h5", "converged"]);
}

fn onnx_cases(s: &mut Suite) {
    let Some(_) = s.ort.clone() else {
        eprintln!("bad_input: no onnxruntime library found; ONNX cases skipped");
        return;
    };
    let fixtures = repo("tests/policy_fixtures");
    let eval = |s: &Suite, policy: &Path, name: &str| -> Vec<OsString> {
        let mut a = os(&["eval", "--pair", "OD1", "--no-baselines", "--wind"]);
        a.push(repo("assets/winds/D000-S04.h5").into_os_string());
        a.push("--od".into());
        a.push(repo("assets/od/helsinki.json").into_os_string());
        a.push("--policy".into());
        a.push(policy.as_os_str().to_owned());
        a.push("--out".into());
        a.push(s.path(&format!("out/eval-{name}")).into_os_string());
        a
    };
    let good = fixtures.join("good.onnx");
    let a = eval(s, &good, "good");
    s.add("onnx/good eval (must succeed)", a, &[0], &[]);
    for f in ["wrong_dtype", "wrong_name", "wrong_width", "wrong_logits"] {
        let a = eval(s, &fixtures.join(format!("{f}.onnx")), f);
        s.add(&format!("onnx-{f}"), a, &[DATA], &[&format!("{f}.onnx"), "expected"]);
    }
    let bytes = std::fs::read(&good).unwrap();
    std::fs::create_dir_all(s.path("onnx")).unwrap();
    for (label, b) in [
        ("empty", Vec::new()),
        ("truncated-half", bytes[..bytes.len() / 2].to_vec()),
        ("truncated-tail", bytes[..bytes.len() - 7].to_vec()),
        ("text", b"not a model\n".to_vec()),
        ("zeros", vec![0u8; 4096]),
    ] {
        let name = format!("onnx-{label}");
        let p = s.path(&format!("onnx/{name}.onnx"));
        std::fs::write(&p, b).unwrap();
        let a = eval(s, &p, &name);
        s.add(&name, a, &[DATA], &[&format!("{name}.onnx")]);
    }
    let a = eval(s, &s.path("onnx/nonexistent.onnx"), "missing");
    s.add("onnx-missing", a, &[NO_INPUT], &["nonexistent.onnx"]);
    // eval's own grid check: an asset on another grid than the OD set.
    let other = s.path("onnx/other-grid.h5");
    write_good_asset(&other);
    let mut a = eval(s, &good, "other-grid");
    let i = a.iter().position(|x| x == "--wind").unwrap();
    a[i + 1] = other.into_os_string();
    s.add("eval-wind-grid-differs-from-od", a, &[DATA], &["other-grid.h5", "grid"]);
}

fn config_cases(s: &mut Suite) {
    std::fs::create_dir_all(s.path("config")).unwrap();
    let good = s.path("config/good.toml");
    std::fs::write(&good, "[energy]\nmass_kg = 2.0\n").unwrap();
    let show = |p: &Path| -> Vec<OsString> {
        let mut a = os(&["config", "show", "--config"]);
        a.push(p.as_os_str().to_owned());
        a
    };
    s.add("config/good (must succeed)", show(&good), &[0], &[]);
    let cases: [(&str, &str, &[&str]); 14] = [
        ("syntax.toml", "[energy\nmass_kg = 2\n", &[]),
        ("wrong-type.toml", "[energy]\nmass_kg = \"heavy\"\n", &["mass_kg"]),
        ("unknown-key.toml", "[energy]\nmas_kg = 2.0\n", &["mas_kg"]),
        ("unknown-section.toml", "[energi]\nmass_kg = 2.0\n", &["energi"]),
        ("negative-mass.toml", "[energy]\nmass_kg = -2.0\n", &["mass_kg", "expected"]),
        ("nan-mass.toml", "[energy]\nmass_kg = nan\n", &["mass_kg", "expected"]),
        ("eta-above-one.toml", "[energy]\neta_motor = 1.5\n", &["eta_motor", "expected"]),
        ("ground-speed-zero.toml", "[energy]\nground_speed_m_s = 0.0\n", &["ground_speed_m_s", "expected"]),
        (
            "airspeed-min-above-max.toml",
            "[energy]\nairspeed_min_m_s = 50.0\nairspeed_max_m_s = 10.0\n",
            &["airspeed", "expected"],
        ),
        ("max-steps-zero.toml", "[env]\nmax_steps = 0\n", &["max_steps", "expected"]),
        ("syntax.json", "{\"energy\": {\"mass_kg\": }", &[]),
        ("wrong-type.json", "{\"energy\": {\"mass_kg\": [1]}}", &["expected f64", "line 1 column"]),
        ("empty.json", "", &[]),
        ("config.yaml", "energy:\n  mass_kg: 2\n", &[]),
    ];
    for (file, text, must) in cases {
        let p = s.path(&format!("config/{file}"));
        std::fs::write(&p, text).unwrap();
        let mut m = vec![file.to_string()];
        m.extend(must.iter().map(|x| x.to_string()));
        let m: Vec<&str> = m.iter().map(String::as_str).collect();
        s.add(&format!("config-{file}"), show(&p), &[DATA], &m);
    }
    s.add("config-missing", show(&s.path("config/nonexistent.toml")), &[NO_INPUT], &["nonexistent.toml"]);
}

fn cli_cases(s: &mut Suite) {
    let case = s.path("foam/good").into_os_string();
    let out = s.path("out/cli.h5").into_os_string();
    for v in ["0", "-5", "NaN", "inf", "0.001", "1e9", "ten"] {
        let mut a = os(&["import"]);
        a.push(case.clone());
        a.push("--out".into());
        a.push(out.clone());
        a.push(format!("--spacing={v}").into());
        s.add(&format!("cli-import-spacing-{v}"), a, &[USAGE], &["--spacing", v]);
    }
    for v in ["0", "-1", "nan"] {
        s.add(
            &format!("cli-city-spacing-{v}"),
            os(&["city", "--obj", "x.obj", "--out", "y.obj", &format!("--spacing={v}")]),
            &[USAGE],
            &["--spacing"],
        );
        s.add(
            &format!("cli-winds-spacing-{v}"),
            os(&["winds", &format!("--spacing={v}")]),
            &[USAGE],
            &["--spacing"],
        );
    }
    let mut a = os(&["import"]);
    a.push(case.clone());
    a.extend(os(&["--out", "x.h5", "--speed", "nan"]));
    s.add("cli-import-speed-nan", a, &[USAGE], &["--speed"]);
    let mut a = os(&["import"]);
    a.push(case);
    a.extend(os(&["--out", "x.h5", "--compression", "lzma"]));
    s.add("cli-import-compression-unknown", a, &[USAGE], &["lzma", "expected"]);
    s.add("cli-unknown-subcommand", os(&["fly"]), &[USAGE], &["fly"]);
    s.add("cli-no-subcommand", os(&[]), &[USAGE], &["usage"]);
    s.add("cli-info-no-file", os(&["info"]), &[USAGE], &["<FILE>"]);
    s.add("cli-info-unknown-flag", os(&["info", "x.h5", "--jsn"]), &[USAGE], &["--jsn"]);
    s.add("cli-info-bad-condition", os(&["info", "D999-S08"]), &[NO_INPUT], &["D999-S08", "condition name"]);
    s.add("cli-info-condition-not-shipped", os(&["info", "D045-S08"]), &[NO_INPUT], &["D045-S08.h5"]);
    s.add("cli-export-unknown-format", os(&["export", "pdf", "D000-S04"]), &[USAGE], &["pdf"]);
    s.add(
        "cli-city-bad-bbox",
        os(&["city", "--osm", "x.pbf", "--bbox", "1,2,3", "--out", "y.obj"]),
        &[USAGE, NO_INPUT],
        &[],
    );
    s.add("cli-config-no-action", os(&["config"]), &[USAGE], &[]);
    s.add(
        "cli-winds-bad-condition",
        os(&["winds", "--conditions", "D90-0", "--mesh-only"]),
        &[USAGE],
        &["D90-0"],
    );
    let mut a = os(&["cases", "--conditions", "north", "--out"]);
    a.push(s.path("out/cases").into_os_string());
    s.add("cli-cases-bad-condition", a, &[USAGE], &["north"]);
    s.add(
        "cli-baselines-bad-wind-name",
        os(&["baselines", "--wind", "D90-99999"]),
        &[NO_INPUT],
        &["D90-99999"],
    );
    let mut a = os(&["baselines", "--wind", "D000-S04", "--pairs", "OD99", "--out"]);
    a.push(s.path("out/b-od99").into_os_string());
    s.add("cli-baselines-unknown-pair", a, &[USAGE], &["OD99"]);
    let empty = s.path("emptydir");
    std::fs::create_dir_all(&empty).unwrap();
    let mut a = os(&["baselines", "--winds"]);
    a.push(empty.into_os_string());
    s.add("cli-baselines-no-assets-in-dir", a, &[NO_INPUT], &["emptydir"]);
    s.add(
        "cli-report-missing-eval",
        os(&["report", "--eval", "nonexistent/eval.json"]),
        &[NO_INPUT],
        &["eval.json"],
    );
    if s.ort.is_some() {
        s.add(
            "cli-eval-unknown-pair",
            os(&[
                "eval",
                "--policy",
                "tests/policy_fixtures/good.onnx",
                "--wind",
                "D000-S04",
                "--pair",
                "OD99",
                "--no-baselines",
            ]),
            &[USAGE],
            &["OD99"],
        );
    }
    if s.ort.is_some() {
        s.add(
            "cli-eval-policy-missing",
            os(&["eval", "--policy", "x.onnx", "--wind", "D7"]),
            &[NO_INPUT],
            &["x.onnx"],
        );
        s.add(
            "cli-eval-wind-name-unknown",
            os(&["eval", "--policy", "tests/policy_fixtures/good.onnx", "--wind", "D7"]),
            &[NO_INPUT],
            &["D7"],
        );
    }
}

/// The onnxruntime library of the venv's onnxruntime package, if any.
fn find_ort() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH") {
        return Some(PathBuf::from(p));
    }
    if let Ok(p) = teevtol::policy::runtime::find_runtime_library() {
        return Some(p);
    }
    let py = repo(".venv/bin/python");
    let out = Command::new(py)
        .args(["-c", "import onnxruntime, os, glob; print(sorted(glob.glob(os.path.join(os.path.dirname(onnxruntime.__file__), 'capi', 'libonnxruntime.so*')))[-1])"])
        .output()
        .ok()?;
    let p = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    p.is_file().then_some(p)
}

#[test]
fn bad_inputs_fail_cleanly_with_the_right_code_and_message() {
    let mut s = Suite { dir: tempfile::tempdir().unwrap(), cases: Vec::new(), ort: find_ort() };
    foam_cases(&mut s);
    obj_cases(&mut s);
    asset_cases(&mut s);
    od_cases(&mut s);
    onnx_cases(&mut s);
    config_cases(&mut s);
    cli_cases(&mut s);
    let n_bad = s.cases.iter().filter(|c| !c.codes.contains(&0)).count();
    assert!(n_bad >= 100, "only {n_bad} bad-input cases");

    let cwd = repo("");
    let mut failures: BTreeMap<String, String> = BTreeMap::new();
    let mut by_code: BTreeMap<i32, usize> = BTreeMap::new();
    for c in &s.cases {
        let r = run(&c.args, &cwd, s.ort.as_deref());
        let err = r.stderr.to_lowercase();
        let mut problems = Vec::new();
        if r.timed_out {
            problems.push("timed out (killed after 120 s)".to_string());
        }
        if err.contains("panicked") {
            problems.push("PANIC".into());
        }
        if let Some(sig) = r.signal {
            problems.push(format!("killed by signal {sig} (abort?)"));
        }
        if let Some(code) = r.code {
            *by_code.entry(code).or_default() += 1;
            if !c.codes.contains(&code) {
                problems.push(format!("exit {code}, expected {:?}", c.codes));
            }
        }
        if !c.codes.contains(&0) {
            for m in &c.must_say {
                if !err.contains(m.as_str()) {
                    problems.push(format!("message lacks {m:?}"));
                }
            }
        }
        if !problems.is_empty() {
            let msg = r.stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim().to_owned();
            failures
                .insert(c.name.clone(), format!("{}; stderr: {}", problems.join(", "), truncate(&msg, 300)));
        }
    }
    eprintln!("bad_input: {} cases ({n_bad} bad), exit codes {by_code:?}", s.cases.len());
    let known: BTreeMap<&str, (&str, &str)> = KNOWN_OPEN.iter().map(|(c, o, w)| (*c, (*o, *w))).collect();
    let mut unexpected = Vec::new();
    for (name, why) in &failures {
        match known.get(name.as_str()) {
            Some((owner, _)) => eprintln!("known-open ({owner}): {name}: {why}"),
            None => unexpected.push(format!("{name}: {why}")),
        }
    }
    let fixed: Vec<&str> = known.keys().filter(|k| !failures.contains_key(**k)).copied().collect();
    for c in s.cases.iter().filter(|c| c.codes.contains(&0)) {
        assert!(
            !failures.contains_key(&c.name),
            "a valid input failed, the suite proves nothing: {}",
            failures[&c.name]
        );
    }
    assert!(
        unexpected.is_empty() && fixed.is_empty(),
        "{} unexpected failures:\n{}\nknown-open cases that now pass (remove them from KNOWN_OPEN): {fixed:?}",
        unexpected.len(),
        unexpected.join("\n")
    );
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        format!("{}…", s.chars().take(n).collect::<String>())
    }
}
