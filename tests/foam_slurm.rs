//! The Slurm path for real: a single-node Slurm cluster (Debian's slurm-wlm
//! and munge, installed by `make setup`) started and stopped by this test,
//! the `teevtol winds --slurm` job array submitted for two tiny conditions
//! (two directions: two array tasks sharing one mesh through the lock), and
//! its assets compared with a local `teevtol winds` run of the same inputs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use teevtol::foam::write_boxes_obj;
use teevtol::wind::read_asset;

/// Daemons started here, ended (and waited for) on drop, pass or fail.
struct Daemons(Vec<Child>);

impl Drop for Daemons {
    fn drop(&mut self) {
        for c in &mut self.0 {
            // SAFETY: SIGTERM to our own child.
            unsafe {
                libc::kill(c.id() as i32, libc::SIGTERM);
            }
        }
        for c in &mut self.0 {
            let _ = c.wait();
        }
    }
}

fn need(program: &str) -> PathBuf {
    for dir in ["/usr/sbin", "/usr/bin", "/sbin", "/bin"] {
        let p = Path::new(dir).join(program);
        if p.is_file() {
            return p;
        }
    }
    panic!("{program} not found: install slurm-wlm and munge (`make setup`)");
}

fn hostname() -> String {
    let o = Command::new("hostname").arg("-s").output().unwrap();
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

fn winds(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["winds", "--preset", "tiny", "--conditions", "D000-S04,D090-S04", "--obj"])
        .arg(dir.join("city.obj"))
        .arg("--cases")
        .arg(dir.join(out).join("cases"))
        .arg("--out")
        .arg(dir.join(out).join("assets"))
        .args(extra)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap()
}

#[test]
fn the_slurm_job_array_makes_the_same_assets_as_a_local_run() {
    let (slurmctld, slurmd, munged, sbatch, sinfo) =
        (need("slurmctld"), need("slurmd"), need("munged"), need("sbatch"), need("sinfo"));
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["state", "spool", "munge"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    let host = hostname();
    let port = 20000 + std::process::id() % 10000;
    let sock = dir.join("munge/munge.socket");
    let conf = dir.join("slurm.conf");
    let d = dir.display();
    std::fs::write(
        &conf,
        format!(
            "ClusterName=teevtol-test\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\n\
AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={sock}\n\
SlurmctldPort={port}\nSlurmdPort={p2}\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nMpiDefault=none\n\
SchedulerType=sched/backfill\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
AccountingStorageType=accounting_storage/none\nJobCompType=jobcomp/none\nJobAcctGatherType=jobacct_gather/none\n\
ReturnToService=2\nSlurmdTimeout=30\n\
NodeName={host} CPUs=1 State=UNKNOWN\nPartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            sock = sock.display(),
            p2 = port + 1,
        ),
    )
    .unwrap();
    let mut daemons = Daemons(Vec::new());
    daemons.0.push(
        Command::new(&munged)
            .args(["--foreground", "--force", "--socket"])
            .arg(&sock)
            .arg("--pid-file")
            .arg(dir.join("munge/munged.pid"))
            .arg("--log-file")
            .arg(dir.join("munge/munged.log"))
            .arg("--seed-file")
            .arg(dir.join("munge/munged.seed"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let t0 = Instant::now();
    while !sock.exists() {
        assert!(t0.elapsed() < Duration::from_secs(20), "munged did not start; see {d}/munge/munged.log");
        std::thread::sleep(Duration::from_millis(100));
    }
    for prog in [&slurmctld, &slurmd] {
        daemons.0.push(
            Command::new(prog)
                .args(["-D", "-f"])
                .arg(&conf)
                .env("SLURM_CONF", &conf)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap(),
        );
    }
    let t0 = Instant::now();
    loop {
        let o = Command::new(&sinfo).args(["-h", "-o", "%t"]).env("SLURM_CONF", &conf).output().unwrap();
        let state = String::from_utf8_lossy(&o.stdout).trim().to_string();
        if state.starts_with("idle") {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "node not idle ({state}); see {d}/slurmctld.log, slurmd.log"
        );
        std::thread::sleep(Duration::from_millis(500));
    }

    write_boxes_obj(
        &dir.join("city.obj"),
        &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])],
    )
    .unwrap();
    let grid = teevtol::Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 8, 7] };
    std::fs::write(dir.join("city.grid.json"), serde_json::json!({ "grid": grid }).to_string()).unwrap();

    let script = dir.join("job.sbatch");
    let o = winds(&dir, "slurm", &["--slurm", script.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-1"), "one task per direction:\n{text}");
    assert!(text.contains(&format!("--grid {}", dir.join("city.grid.json").display())), "{text}");

    let bin_dir = Path::new(env!("CARGO_BIN_EXE_teevtol")).parent().unwrap().to_path_buf();
    let path = format!("{}:{}", bin_dir.display(), std::env::var("PATH").unwrap_or_default());
    let o = Command::new(&sbatch)
        .arg("--wait")
        .arg(&script)
        .current_dir(&dir)
        .env("SLURM_CONF", &conf)
        .env("PATH", &path)
        .output()
        .unwrap();
    let logs: String = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-teevtol-"))
        .map(|e| {
            format!("--- {}\n{}", e.path().display(), std::fs::read_to_string(e.path()).unwrap_or_default())
        })
        .collect();
    assert!(
        o.status.success(),
        "sbatch --wait: {}\n{}\n{logs}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );

    let local = winds(&dir, "local", &["--jobs", "1"]);
    assert!(local.status.success(), "{}", String::from_utf8_lossy(&local.stderr));
    for name in ["D000-S04", "D090-S04"] {
        let a = read_asset(&dir.join("slurm/assets").join(format!("{name}.h5")))
            .unwrap_or_else(|e| panic!("{e}\n{logs}"));
        let b = read_asset(&dir.join("local/assets").join(format!("{name}.h5"))).unwrap();
        assert_eq!(a.grid, grid);
        assert_eq!(a.grid, b.grid);
        assert_eq!(a.meta.iterations, b.meta.iterations, "{name}");
        let max =
            a.u.iter()
                .zip(&b.u)
                .chain(a.v.iter().zip(&b.v))
                .chain(a.w.iter().zip(&b.w))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
        assert!(max < 1e-3, "{name}: slurm vs local max |dU| {max} m/s");
        println!("{name}: {} iterations both ways, max |dU| slurm vs local {max:.2e} m/s", a.meta.iterations);
    }
    drop(daemons);
    let _ = std::fs::remove_dir_all(&dir);
}
