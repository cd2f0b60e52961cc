//! Helpers shared by the flight-stage benchmarks.

/// CPU seconds this process has used (user + system, all threads, from
/// getrusage: microseconds, where /proc's ticks were 10 ms, too coarse for a
/// 6 ms parse). The machine is shared, so wall-clock throughput under load
/// understates the code; per-CPU-second figures show what it costs.
pub fn cpu_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return 0.0;
    }
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// CPU seconds of the calling thread (nanosecond clock): per-query CPU
/// time, which a loaded machine inflates far less than wall time.
#[allow(dead_code)]
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes into the timespec we own.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
