//! Small helpers shared across stages.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary file in the same folder,
/// fsynced, then renamed, so an interrupted run never leaves a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let tmp = tmp_path(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Sibling temporary path used by atomic writers (`.<name>.tmp-<pid>`).
/// Temporaries of the same file left by processes that no longer run (a
/// killed earlier run) are removed first; those of live processes are kept.
pub fn tmp_path(path: &Path) -> std::path::PathBuf {
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    remove_stale_tmps(path, &name);
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Whether process `pid` exists (signal 0 checks without sending anything;
/// EPERM means it exists but belongs to someone else).
pub fn pid_alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else { return false };
    // SAFETY: kill with signal 0 only checks for the process.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Removes `.<name>.tmp-<pid>` siblings of `path` whose pid is not running.
/// Best effort: a folder that cannot be listed just keeps its files.
fn remove_stale_tmps(path: &Path, name: &str) {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!(".{name}.tmp-");
    let me = std::process::id();
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) =
            file.to_str().and_then(|f| f.strip_prefix(&prefix)).and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != me && !pid_alive(pid) {
            let p = e.path();
            // A temporary is a file, or (HDF5 writers) may be left as one; never a folder.
            if p.is_file() {
                let _ = std::fs::remove_file(&p);
            }
        }
    }
}

/// Hex sha256 of a file's bytes.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path)?;
    Ok(hex::encode(Sha256::digest(&bytes)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_temporaries_of_dead_pids_are_removed_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.json");
        // A pid that is not running: a child that has exited and been reaped.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = dir.path().join(format!(".a.json.tmp-{dead}"));
        // pid 1 (init) always runs.
        let live = dir.path().join(".a.json.tmp-1");
        let other = dir.path().join(format!(".b.json.tmp-{dead}"));
        for p in [&stale, &live, &other] {
            std::fs::write(p, b"half").unwrap();
        }
        write_atomic(&out, b"whole").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"whole");
        assert!(!stale.exists(), "the dead run's temporary is removed");
        assert!(live.exists(), "a running process's temporary is kept");
        assert!(other.exists(), "another file's temporary is left to its own writer");
        assert!(!tmp_path(&out).exists());
    }
}
