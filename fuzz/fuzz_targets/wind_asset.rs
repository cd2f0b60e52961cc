//! Structured fuzzing of the asset reader: a valid `teevtol-wind/1` asset is
//! written, then the input bytes pick edits made with plain HDF5 (a dataset
//! replaced by another dtype, shape or values including NaN, inf, negative
//! k and solid 0.5; a root attribute replaced, mistyped or deleted; a
//! coordinate shifted). Whatever reads back must satisfy the schema: right
//! lengths, float32 data that are finite, k and epsilon >= 0, solid in {0, 1}.
//! (Raw byte corruption of HDF5 would fuzz libhdf5, not this reader.)
#![no_main]

use hdf5::types::VarLenUnicode;
use libfuzzer_sys::fuzz_target;
use teevtol::wind::{read_asset, write_asset, WindField, WriteOptions};
use teevtol::Grid;

struct Input<'a>(&'a [u8]);

impl Input<'_> {
    fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    fn pick<T: Copy>(&mut self, table: &[T]) -> T {
        table[self.byte() as usize % table.len()]
    }
}

const VALUES: [f64; 12] = [0.0, 1.0, -1.0, 0.5, 3.25, 1e30, -1e-30, f64::NAN, f64::INFINITY, -f64::INFINITY, 255.0, 2.0];
const DATA: [&str; 9] = ["u", "v", "w", "k", "epsilon", "solid", "x", "y", "z"];
const ATTRS: [&str; 12] = [
    "schema", "origin", "spacing", "shape", "origin_xyz", "spacing_xyz", "shape_xyz", "converged", "speed_ms",
    "iterations", "final_residuals", "n_cfd_cells",
];

fn base(path: &std::path::Path) -> Grid {
    let grid = Grid { origin: [-20.0, 10.0, 0.0], spacing: [10.0, 10.0, 5.0], shape: [3, 2, 2] };
    let n = grid.n_cells();
    let solid: Vec<u8> = (0..n).map(|i| u8::from(i % 5 == 0)).collect();
    let mut f = WindField::uniform(grid, solid, [2.0, -1.0, 0.5]);
    f.k = vec![0.25; n];
    f.meta.converged = true;
    write_asset(path, &f, &WriteOptions::default()).expect("the base asset is valid");
    grid
}

fn values(inp: &mut Input<'_>, n: usize) -> Vec<f64> {
    let fill = inp.pick(&VALUES);
    let mut v = vec![fill; n];
    for _ in 0..inp.byte() % 4 {
        let i = inp.byte() as usize % n.max(1);
        if let Some(x) = v.get_mut(i) {
            *x = inp.pick(&VALUES);
        }
    }
    v
}

fn edit_dataset(file: &hdf5::File, inp: &mut Input<'_>, grid: &Grid) -> hdf5::Result<()> {
    let name = inp.pick(&DATA);
    let [nx, ny, nz] = grid.shape;
    let shape: Vec<usize> = match (name, inp.byte() % 6) {
        ("x", _) => vec![nx],
        ("y", _) => vec![ny],
        ("z", _) => vec![nz],
        (_, 0) => vec![nz, ny, nx + 1],
        (_, 1) => vec![nx * ny * nz],
        _ => vec![nz, ny, nx],
    };
    let n: usize = shape.iter().product();
    let v = values(inp, n);
    let _ = file.unlink(name);
    let b = file.new_dataset_builder();
    match inp.byte() % 5 {
        0 => b.with_data(&ndarray::ArrayD::from_shape_vec(shape, v).unwrap()).create(name)?,
        1 => b.with_data(&ndarray::ArrayD::from_shape_vec(shape, v.iter().map(|x| *x as i16).collect()).unwrap()).create(name)?,
        2 => b.with_data(&ndarray::ArrayD::from_shape_vec(shape, v.iter().map(|x| *x as u8).collect()).unwrap()).create(name)?,
        _ => b.with_data(&ndarray::ArrayD::from_shape_vec(shape, v.iter().map(|x| *x as f32).collect()).unwrap()).create(name)?,
    };
    Ok(())
}

fn edit_attr(file: &hdf5::File, inp: &mut Input<'_>) -> hdf5::Result<()> {
    let name = inp.pick(&ATTRS);
    let _ = file.delete_attr(name);
    match inp.byte() % 5 {
        0 => {} // deleted
        1 => {
            let s = inp.pick(&["teevtol-wind/1", "other/2", "", "{\"p\": 1e-5}", "{bad"]);
            file.new_attr::<VarLenUnicode>().shape(()).create(name)?.write_scalar(&s.parse::<VarLenUnicode>().unwrap())?;
        }
        2 => file.new_attr::<f64>().shape(()).create(name)?.write_scalar(&inp.pick(&VALUES))?,
        _ => {
            let len = 1 + inp.byte() as usize % 4;
            let v = values(inp, len);
            file.new_attr_builder().with_data(&v).create(name)?;
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let dir = std::path::Path::new(if std::path::Path::new("/dev/shm").is_dir() { "/dev/shm" } else { "/tmp" });
    let path = dir.join(format!("teevtol-fuzz-{}.h5", std::process::id()));
    let grid = base(&path);
    let mut inp = Input(data);
    {
        let Ok(file) = hdf5::File::open_rw(&path) else { return };
        for _ in 0..1 + inp.byte() % 4 {
            let _ = if inp.byte() % 2 == 0 { edit_dataset(&file, &mut inp, &grid) } else { edit_attr(&file, &mut inp) };
        }
    }
    match read_asset(&path) {
        Ok(f) => {
            let n = f.grid.n_cells();
            for a in [&f.u, &f.v, &f.w, &f.k, &f.epsilon] {
                assert_eq!(a.len(), n);
                assert!(a.iter().all(|x| x.is_finite()), "non-finite value read");
            }
            assert!(f.k.iter().chain(&f.epsilon).all(|x| *x >= 0.0), "negative k/epsilon read");
            assert_eq!(f.solid.len(), n);
            assert!(f.solid.iter().all(|s| *s <= 1), "solid outside {{0, 1}} read");
        }
        Err(e) => assert!(e.to_string().contains(&path.display().to_string()), "{e}"),
    }
});
