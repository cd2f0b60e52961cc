//! Opening HDF5 files without HDF5's advisory lock and without leaking the
//! descriptor into child processes.
//!
//! libhdf5 ≥ 1.10 `flock`s every file it opens and its sec2 driver opens
//! without `O_CLOEXEC`. A thread that forks a child (simpleFoam, the CLI in a
//! test) while another thread has an asset open hands the child the locked
//! descriptor; the lock then outlives the parent's close, and the next open of
//! that file fails with "unable to lock file, errno = 11" until the child
//! exits. Assets are published by an atomic rename, so readers never see a
//! half-written file and the lock protects nothing here: it is turned off, and
//! the descriptor is marked close-on-exec as soon as HDF5 hands it over.

use std::path::Path;

use hdf5_sys::h5i::hid_t;
use hdf5_sys::h5p::H5P_DEFAULT;

/// How a file is opened.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Mode {
    Read,
    #[cfg_attr(not(test), allow(dead_code))]
    ReadWrite,
    Create,
}

/// Opens (or creates, truncating) `path` with locking off and close-on-exec set.
pub(crate) fn open(path: &Path, mode: Mode) -> hdf5::Result<hdf5::File> {
    let mut b = hdf5::File::with_options();
    b.with_fapl(|p| p.file_locking(false));
    let file = match mode {
        Mode::Read => b.open(path)?,
        Mode::ReadWrite => b.open_rw(path)?,
        Mode::Create => b.create(path)?,
    };
    set_cloexec(file.id());
    Ok(file)
}

/// Best effort: a descriptor that stays inheritable costs an open file in a
/// child, not correctness, now that nothing is locked.
fn set_cloexec(file: hid_t) {
    let mut handle: *mut std::ffi::c_void = std::ptr::null_mut();
    let rc = hdf5::sync::sync(|| unsafe { hdf5_sys::h5f::H5Fget_vfd_handle(file, H5P_DEFAULT, &mut handle) });
    if rc < 0 || handle.is_null() {
        return;
    }
    // The default (sec2) driver's handle is a pointer to its `int` descriptor.
    let fd = unsafe { *(handle as *const std::ffi::c_int) };
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFD);
        if flags >= 0 {
            libc::fcntl(fd, libc::F_SETFD, flags | libc::FD_CLOEXEC);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::fd::AsRawFd;

    fn fds_on(path: &Path) -> Vec<i32> {
        let want = path.canonicalize().unwrap();
        std::fs::read_dir("/proc/self/fd")
            .unwrap()
            .filter_map(|e| {
                let e = e.ok()?;
                let target = std::fs::read_link(e.path()).ok()?;
                (target == want).then(|| e.file_name().to_str()?.parse().ok()).flatten()
            })
            .collect()
    }

    #[test]
    fn descriptors_are_close_on_exec() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.h5");
        for mode in [Mode::Create, Mode::ReadWrite, Mode::Read] {
            let f = open(&p, mode).unwrap();
            let fds = fds_on(&p);
            assert!(!fds.is_empty(), "{mode:?}: HDF5 holds no descriptor on {}", p.display());
            for fd in fds {
                let flags = unsafe { libc::fcntl(fd, libc::F_GETFD) };
                assert!(flags & libc::FD_CLOEXEC != 0, "{mode:?}: fd {fd} is inheritable");
            }
            f.close().unwrap();
        }
    }

    #[test]
    fn a_lock_held_elsewhere_does_not_stop_reading() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.h5");
        open(&p, Mode::Create).unwrap().close().unwrap();
        // What a child that inherited a writer's descriptor holds.
        let other = std::fs::File::open(&p).unwrap();
        assert_eq!(unsafe { libc::flock(other.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) }, 0);
        if std::env::var_os("HDF5_USE_FILE_LOCKING").is_none() {
            assert!(hdf5::File::open(&p).is_err(), "libhdf5 no longer locks: this test proves nothing");
        }
        open(&p, Mode::Read).unwrap();
        open(&p, Mode::ReadWrite).unwrap();
    }
}
