//! A program that starts child processes (the wind stage starts simpleFoam,
//! a test starts the CLI) while it writes and reads wind assets: no child may
//! inherit an asset's descriptor and its HDF5 lock, or the next open of that
//! asset fails ("unable to lock file, errno = 11") for as long as the child
//! lives. This is the race that once failed CI.

use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use teevtol::flight::synthetic::{synthetic_field, synthetic_solid};
use teevtol::wind::{read_asset, write_asset, WriteOptions};
use teevtol::Grid;

#[test]
fn assets_reopen_while_another_thread_spawns_children() {
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [40, 30, 8] };
    let field = synthetic_field(grid, synthetic_solid(&grid, 0.1, 3), [8.0, 0.0], "D000-S08");
    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        let spawner = s.spawn(|| {
            let mut children: Vec<Child> = Vec::new();
            let mut spawned = 0usize;
            while !stop.load(Ordering::Relaxed) {
                children.push(Command::new("sleep").arg("0.3").spawn().expect("spawning sleep"));
                spawned += 1;
                std::thread::sleep(Duration::from_millis(1));
                children.retain_mut(|c| c.try_wait().unwrap().is_none());
            }
            for mut c in children {
                c.kill().ok();
                c.wait().ok();
            }
            spawned
        });
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            for i in 0..40 {
                let p = dir.path().join(format!("a{}.h5", i % 4));
                write_asset(&p, &field, &WriteOptions::default()).unwrap();
                let back = read_asset(&p).unwrap_or_else(|e| panic!("round {i}: {e}"));
                assert_eq!(back.u, field.u);
            }
        }));
        stop.store(true, Ordering::Relaxed);
        let spawned = spawner.join().unwrap();
        assert!(spawned > 10, "only {spawned} children were started: the race was not exercised");
        if let Err(e) = result {
            std::panic::resume_unwind(e);
        }
    });
}
