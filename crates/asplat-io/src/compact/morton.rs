//! Morton (Z-order) keys: splats sorted by them follow an octree's
//! depth-first walk, so that each is near the one before it and the
//! previous splat predicts its position, normal, radius and patch.

/// The low 21 bits of `x` spread to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The Morton key of a grid cell whose coordinates take at most `bits`
/// bits: the top 21 of each, interleaved (x lowest).
pub(super) fn key(q: [u32; 3], bits: u32) -> u64 {
    let shift = bits.saturating_sub(21);
    spread((q[0] >> shift) as u64)
        | spread((q[1] >> shift) as u64) << 1
        | spread((q[2] >> shift) as u64) << 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_interleave_the_bits() {
        assert_eq!(key([1, 0, 0], 21), 1);
        assert_eq!(key([0, 1, 0], 21), 2);
        assert_eq!(key([0, 0, 1], 21), 4);
        assert_eq!(key([3, 3, 3], 21), 63);
        assert_eq!(key([1 << 20, 0, 0], 21), 1 << 60);
        // coordinates wider than 21 bits keep their top 21
        assert_eq!(key([1 << 22, 0, 0], 23), 1 << 60);
    }
}
