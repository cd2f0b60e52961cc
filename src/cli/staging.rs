//! The output folder of a command written as one unit: everything goes into
//! `<out>.tmp-<pid>` beside `out` and is renamed onto `out` at the end, so a
//! failed or killed run leaves the previous results whole. Leftovers of
//! killed runs (`.tmp-<pid>` folders, and `.old-<pid>` folders of a run
//! killed between its two renames) are removed when the next run starts.

use std::path::{Path, PathBuf};

use anyhow::Context;

pub struct Staging {
    /// Where this run writes.
    pub dir: PathBuf,
    out: PathBuf,
    committed: bool,
}

/// A run that returns with an error removes its own temporary folder (a
/// killed one cannot: the next run does).
impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

impl Staging {
    /// Creates this run's temporary folder beside `out`, after removing the
    /// leftovers of runs that no longer exist.
    ///
    /// # Errors
    /// The parent of `out` cannot be created or listed, or the folder cannot be made.
    pub fn new(out: &Path) -> anyhow::Result<Self> {
        let name = out.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        let tmp_prefix = format!("{name}.tmp-");
        let old_prefix = format!("{name}.old-");
        for e in std::fs::read_dir(parent).with_context(|| format!("listing {}", parent.display()))?.flatten()
        {
            let file = e.file_name().to_string_lossy().into_owned();
            let pid = [&tmp_prefix, &old_prefix]
                .iter()
                .find_map(|p| file.strip_prefix(p.as_str()))
                .and_then(|p| p.parse::<u32>().ok());
            if let Some(pid) = pid {
                if pid != std::process::id() && !teevtol::util::pid_alive(pid) && e.path().is_dir() {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        let dir = parent.join(format!("{tmp_prefix}{}", std::process::id()));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
        }
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Staging { dir, out: out.to_path_buf(), committed: false })
    }

    /// Puts the finished folder in place of `out`. An existing `out` is
    /// swapped with it in one step (`renameat2(RENAME_EXCHANGE)`), so at no
    /// moment is there no `out`: a run killed here leaves either the old or
    /// the new results whole (the old ones then sit in this run's temporary
    /// folder, removed by the next run). Its hand-written README.md is kept.
    ///
    /// # Errors
    /// A rename or removal fails (the message names the folder).
    pub fn commit(mut self) -> anyhow::Result<()> {
        // The folder's hand-written README is not an output of the run: keep it.
        let readme = self.out.join("README.md");
        if readme.is_file() && !self.dir.join("README.md").exists() {
            std::fs::copy(&readme, self.dir.join("README.md"))
                .with_context(|| format!("keeping {}", readme.display()))?;
        }
        if self.out.exists() {
            if exchange(&self.dir, &self.out).is_err() {
                // A file system without RENAME_EXCHANGE: move aside, then in.
                let old = self.out.with_file_name(format!(
                    "{}.old-{}",
                    self.out.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
                    std::process::id()
                ));
                std::fs::rename(&self.out, &old)
                    .with_context(|| format!("moving {} aside", self.out.display()))?;
                std::fs::rename(&self.dir, &self.out)
                    .with_context(|| format!("renaming {} to {}", self.dir.display(), self.out.display()))?;
                std::fs::rename(&old, &self.dir).with_context(|| format!("moving {} away", old.display()))?;
            }
            // self.dir now holds the previous results; Drop removes them.
            return Ok(());
        }
        std::fs::rename(&self.dir, &self.out)
            .with_context(|| format!("renaming {} to {}", self.dir.display(), self.out.display()))?;
        self.committed = true;
        Ok(())
    }
}

/// Swaps two paths atomically (Linux `renameat2` with `RENAME_EXCHANGE`).
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        std::ffi::CString::new(p.as_os_str().as_bytes())
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two valid NUL-terminated paths relative to the working directory.
    let r = unsafe {
        libc::renameat2(libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE)
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_out_keeps_readme_and_leftovers_of_dead_runs_go() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("res");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("README.md"), "hand-written").unwrap();
        std::fs::write(out.join("old.csv"), "old").unwrap();
        // pid 0x7fff_fffe is never a running process here.
        for stale in ["res.tmp-2147483646", "res.old-2147483646"] {
            std::fs::create_dir_all(d.path().join(stale)).unwrap();
        }
        // A live process's folder (ours is the only one known to be alive: pid 1).
        std::fs::create_dir_all(d.path().join("res.tmp-1")).unwrap();
        let s = Staging::new(&out).unwrap();
        assert!(!d.path().join("res.tmp-2147483646").exists());
        assert!(!d.path().join("res.old-2147483646").exists());
        assert!(d.path().join("res.tmp-1").exists(), "a live run's folder is kept");
        std::fs::write(s.dir.join("new.csv"), "new").unwrap();
        // Until commit, out is the old folder, whole.
        assert_eq!(std::fs::read_to_string(out.join("old.csv")).unwrap(), "old");
        s.commit().unwrap();
        assert!(!out.join("old.csv").exists());
        assert_eq!(std::fs::read_to_string(out.join("new.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(out.join("README.md")).unwrap(), "hand-written");
        let left: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
    }

    #[test]
    fn a_run_that_fails_removes_its_folder_and_leaves_out_alone() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("res");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("a.csv"), "kept").unwrap();
        let s = Staging::new(&out).unwrap();
        let tmp = s.dir.clone();
        std::fs::write(tmp.join("a.csv"), "half").unwrap();
        drop(s);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "kept");
    }
}
