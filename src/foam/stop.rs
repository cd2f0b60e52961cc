//! Stopping a wind run from outside (SIGINT/SIGTERM) without orphans.
//!
//! Every OpenFOAM child is started in its own process group, so a terminal's
//! Ctrl-C reaches only teevtol, which then ends each group it registered
//! (mpirun and its ranks included) and reports what it kept. Each child also
//! asks the kernel for SIGTERM when the thread that started it dies, so even
//! a SIGKILL of teevtol leaves no solver running. The CLI installs the
//! signal handler; [`request`] is async-signal-safe (atomics and `kill(2)`).

use std::io;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command};
use std::sync::atomic::{AtomicI32, Ordering};

/// The signal that asked to stop (0 = none).
static STOP: AtomicI32 = AtomicI32::new(0);
const SLOTS: usize = 64;
/// Process-group ids of the running children (0 = free slot).
static GROUPS: [AtomicI32; SLOTS] = [const { AtomicI32::new(0) }; SLOTS];

/// Asks the run to stop and ends every registered child group. Safe to call
/// from a signal handler.
pub fn request(signal: i32) {
    STOP.store(signal.max(1), Ordering::SeqCst);
    for g in &GROUPS {
        let pgid = g.load(Ordering::SeqCst);
        if pgid > 0 {
            // SAFETY: kill(2) is async-signal-safe; a stale pgid only fails with ESRCH.
            unsafe {
                libc::kill(-pgid, libc::SIGTERM);
            }
        }
    }
}

/// The signal that asked to stop, if any.
pub fn requested() -> Option<i32> {
    match STOP.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Clears a stop request (for a later run in the same process, e.g. tests).
pub fn reset() {
    STOP.store(0, Ordering::SeqCst);
}

/// A registered child group; unregistered on drop.
pub struct Registered(Option<usize>);

impl Drop for Registered {
    fn drop(&mut self) {
        if let Some(i) = self.0 {
            GROUPS[i].store(0, Ordering::SeqCst);
        }
    }
}

/// Spawns `cmd` as the leader of a new process group that ends with the
/// calling thread, registered so that [`request`] ends it.
///
/// # Errors
/// The spawn's own error.
pub fn spawn(cmd: &mut Command) -> io::Result<(Child, Registered)> {
    // SAFETY: getpid is async-signal-safe and called before the fork.
    let parent = unsafe { libc::getpid() };
    cmd.process_group(0);
    // SAFETY: the closure calls only async-signal-safe functions (prctl,
    // getppid, _exit) between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong, 0, 0, 0) != 0 {
                return Err(io::Error::last_os_error());
            }
            // The parent died before prctl took effect: nobody would end us.
            if libc::getppid() != parent {
                libc::_exit(1);
            }
            Ok(())
        });
    }
    let child = cmd.spawn()?;
    let pid = child.id() as i32;
    let slot =
        GROUPS.iter().position(|g| g.compare_exchange(0, pid, Ordering::SeqCst, Ordering::SeqCst).is_ok());
    // A stop that arrived between the fork and the registration.
    if requested().is_some() {
        // SAFETY: plain kill(2) on the group just created.
        unsafe {
            libc::kill(-pid, libc::SIGTERM);
        }
    }
    Ok((child, Registered(slot)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_request_ends_the_registered_group_and_its_grandchildren() {
        // `sh` starts a grandchild `sleep`; both sit in the new group.
        let (mut child, _reg) = spawn(Command::new("sh").args(["-c", "sleep 30 & wait"])).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(200));
        let pgid = child.id() as i32;
        request(libc::SIGINT);
        let status = child.wait().unwrap();
        reset();
        assert!(!status.success());
        // Live (non-zombie) members of the group; orphans are reaped by init later.
        let live = || {
            std::fs::read_dir("/proc")
                .unwrap()
                .flatten()
                .filter_map(|e| std::fs::read_to_string(e.path().join("stat")).ok())
                .filter(|st| {
                    let rest = st.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
                    let f: Vec<&str> = rest.split_whitespace().collect();
                    f.len() > 2 && f[2] == pgid.to_string() && f[0] != "Z"
                })
                .count()
        };
        let t0 = std::time::Instant::now();
        while live() > 0 && t0.elapsed() < std::time::Duration::from_secs(5) {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let alive = live() > 0;
        assert!(!alive, "process group {pgid} still has members");
    }
}
