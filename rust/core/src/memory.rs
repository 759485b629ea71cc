//! How much memory a request may take.

use crate::error::{Error, Result};

/// Bytes the operating system reports as available (MemAvailable), if it says.
pub fn available_bytes() -> Option<u128> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Requests up to this many bytes are not checked against the system's memory: reading it costs
/// more than a short run (tens of µs), and an allocation this small that fails is still refused
/// (as [`Error::TooLarge`], by the fallible allocation itself).
const UNCHECKED_BYTES: u128 = 64 << 20;

/// Refuse a request of `bytes` that cannot fit in the memory available (keeping a margin).
pub fn check_fits(bytes: u128) -> Result<()> {
    if bytes <= UNCHECKED_BYTES {
        return Ok(());
    }
    if let Some(available) = available_bytes() {
        if bytes > available / 10 * 9 {
            return Err(Error::TooLarge { bytes, available });
        }
    } else if bytes > (1u128 << 46) {
        return Err(Error::TooLarge {
            bytes,
            available: 1u128 << 46,
        });
    }
    Ok(())
}
