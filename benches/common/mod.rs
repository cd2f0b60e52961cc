//! Helpers shared by the flight-stage benchmarks.

/// CPU seconds this process has used (user + system, from /proc; 0 where
/// unavailable). The machine is shared, so wall-clock throughput under load
/// understates the code; per-CPU-second figures show what it costs.
pub fn cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}
