//! The FNV-1a hash that ties generated code to the exact bytes of its geometry file.

/// 64-bit FNV-1a hash of `bytes` (stable across platforms and releases).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
