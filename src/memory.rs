//! Memory budget: large allocations are checked against the memory the system can give
//! before they are made, so a model too large for the machine ends in a clear error instead of
//! the kernel's out-of-memory killer.
//!
//! The budget is `MemAvailable` of `/proc/meminfo` (Linux: free memory plus reclaimable
//! caches). Where it cannot be read the check passes: the limits of
//! [`crate::design::MAX_ELEMENTS`] and [`crate::design::MAX_MODES`] still refuse absurd sizes up front.

/// Bytes the system can still give this process, if known.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_mem_available(&text)
}

/// `MemAvailable: N kB` → bytes.
fn parse_mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// `Err((needed, available))` when `needed` bytes exceed `available` (unknown: no limit).
pub fn check(needed: u64, available: Option<u64>) -> Result<(), (u64, u64)> {
    match available {
        Some(a) if needed > a => Err((needed, a)),
        _ => Ok(()),
    }
}

/// "1.5 GiB", "12 MiB".
pub fn format_bytes(bytes: u64) -> String {
    let gib = bytes as f64 / (1u64 << 30) as f64;
    if gib >= 1.0 {
        format!("{gib:.1} GiB")
    } else {
        format!("{:.0} MiB", bytes as f64 / (1u64 << 20) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_mem_available_in_bytes() {
        let text =
            "MemTotal:       24000000 kB\nMemFree:         1000 kB\nMemAvailable:   20000000 kB\n";
        assert_eq!(parse_mem_available(text), Some(20_000_000 * 1024));
        assert_eq!(parse_mem_available("MemTotal: 5 kB\n"), None);
    }

    #[test]
    fn refuses_only_what_does_not_fit() {
        assert_eq!(check(10, Some(5)), Err((10, 5)));
        assert_eq!(check(5, Some(5)), Ok(()));
        assert_eq!(check(u64::MAX, None), Ok(()));
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
        assert_eq!(format_bytes(12 << 20), "12 MiB");
    }

    #[test]
    fn this_machine_reports_its_budget() {
        if cfg!(target_os = "linux") {
            assert!(available_bytes().is_some_and(|b| b > 0));
        }
    }
}
