//! The host's memory, so that a turbulence box (or, in windarena, a farm) too large for it is
//! refused before anything is allocated, with both sizes in the message, instead of the
//! process being killed. It lives in this crate, the lowest that needs it ([`crate::shared`]
//! checks every box against it); windarena's physics, env and command line use it from here
//! for farms and for the benchmarks' memory figures.

/// `MemAvailable` of `/proc/meminfo` in bytes; `None` where it cannot be read (not Linux).
pub fn available() -> Option<u64> {
    proc_kb_field("/proc/meminfo", "MemAvailable:")
}

/// This process's resident memory (`VmRSS` of `/proc/self/status`) in bytes; `None` where it
/// cannot be read (not Linux). What a benchmark differences to measure what a structure holds.
pub fn resident() -> Option<u64> {
    proc_kb_field("/proc/self/status", "VmRSS:")
}

/// This process's peak resident memory so far (`VmHWM` of `/proc/self/status`) in bytes;
/// `None` where it cannot be read.
pub fn peak_resident() -> Option<u64> {
    proc_kb_field("/proc/self/status", "VmHWM:")
}

/// The value of the `key` line ("Key:   1234 kB") of a `/proc` file, in bytes.
fn proc_kb_field(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// A byte count for people: `1.5 GiB`.
pub fn format_bytes(b: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let (mut v, mut u) = (b as f64, 0);
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{v:.1} {}", UNITS[u])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_counts_read_in_binary_units() {
        assert_eq!(format_bytes(512), "512.0 B");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
        if let Some(b) = available() {
            assert!(b > 0);
        }
        if let (Some(b), Some(peak)) = (resident(), peak_resident()) {
            assert!(b > 0 && peak >= b, "resident {b} B, peak {peak} B");
        }
    }
}
