//! Trapped air's scans of a row or box of voxel states eight voxels at a
//! time, as `u64` words: the same voxels, in the same order, as a byte at a
//! time.

use super::OPEN;

/// Bit 7 of each byte of `x` set exactly where that byte is 0 (dry), the
/// other bits clear: Mycroft's exact test (the high bit of `(b & 0x7f) +
/// 0x7f` is set for any nonzero low part; `b`'s own high bit covers the
/// rest), with no carry between bytes.
#[inline(always)]
fn dry_bytes(x: u64) -> u64 {
    const LOW: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    !(((x & LOW) + LOW) | x | LOW)
}

/// Eight voxels (a chunk of 8 bytes) as one word, the first in its low byte.
#[inline(always)]
fn word(chunk: &[u8]) -> u64 {
    u64::from_le_bytes([
        chunk[0], chunk[1], chunk[2], chunk[3], chunk[4], chunk[5], chunk[6], chunk[7],
    ])
}

/// Marks [`OPEN`] the first voxel of each run of dry (0) voxels of `row`,
/// and calls `push` with its index, in increasing order: the voxels a
/// scanline fill seeds beside a run. Eight voxels at a time: a run starts
/// at a dry voxel whose left neighbour (in the row) is not dry.
#[inline(always)]
pub(super) fn open_run_starts(row: &mut [u8], mut push: impl FnMut(usize)) {
    let mut carry = 0u64; // bit 7: the voxel before the chunk was dry
    let mut chunks = row.chunks_exact_mut(8);
    let mut at = 0;
    for chunk in &mut chunks {
        let dry = dry_bytes(word(chunk));
        let mut starts = dry & !((dry << 8) | carry);
        carry = dry >> 56;
        while starts != 0 {
            let i = (starts.trailing_zeros() / 8) as usize;
            starts &= starts - 1;
            chunk[i] = OPEN;
            push(at + i);
        }
        at += 8;
    }
    let mut in_run = carry != 0;
    for (i, v) in chunks.into_remainder().iter_mut().enumerate() {
        let dry = *v == 0;
        if dry && !in_run {
            *v = OPEN;
            push(at + i);
        }
        in_run = dry;
    }
}

/// Calls `f(i, &mut state[i])` for every dry (0) voxel, in order, eight
/// voxels at a time.
#[inline(always)]
pub(super) fn for_each_dry(state: &mut [u8], mut f: impl FnMut(usize, &mut u8)) {
    let mut chunks = state.chunks_exact_mut(8);
    let mut at = 0;
    for chunk in &mut chunks {
        let mut dry = dry_bytes(word(chunk));
        while dry != 0 {
            let i = (dry.trailing_zeros() / 8) as usize;
            dry &= dry - 1;
            f(at + i, &mut chunk[i]);
        }
        at += 8;
    }
    for (i, v) in chunks.into_remainder().iter_mut().enumerate() {
        if *v == 0 {
            f(at + i, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::air::{BLOCKED, BORDER, ENCLOSED, SEEN, WATER};
    use alloc::vec;
    use alloc::vec::Vec;

    /// Rows of voxel states, mostly runs (as air boxes hold them), some
    /// with every value a state takes; every length to past three words.
    fn rows() -> Vec<Vec<u8>> {
        let mut next = crate::math::test_units(7);
        // Bytes with the high bit too (no state has it), for the word test.
        let values = [
            0,
            WATER,
            OPEN,
            ENCLOSED,
            ENCLOSED | SEEN,
            BLOCKED,
            BORDER,
            0x80,
            0xff,
            0x81,
        ];
        let mut out = Vec::new();
        for len in 0..40 {
            for kind in 0..6 {
                let mut row = vec![0u8; len];
                let mut v = 0u8;
                for b in &mut row {
                    let u = next();
                    if kind == 0 {
                        v = values[(u * 10.0) as usize % 10];
                    } else if u < 0.25 {
                        v = if v == 0 { values[1 + kind] } else { 0 };
                    }
                    *b = v;
                }
                out.push(row);
            }
        }
        out.push(vec![0; 64]);
        out.push(vec![WATER; 64]);
        out
    }

    #[test]
    fn the_word_scans_find_the_voxels_of_the_byte_scans() {
        for row in rows() {
            // The scanline's seeds, a voxel at a time.
            let (mut want, mut seeds) = (row.clone(), Vec::new());
            let mut in_run = false;
            for (i, v) in want.iter_mut().enumerate() {
                let dry = *v == 0;
                if dry && !in_run {
                    *v = OPEN;
                    seeds.push(i);
                }
                in_run = dry;
            }
            let (mut got, mut found) = (row.clone(), Vec::new());
            open_run_starts(&mut got, |i| found.push(i));
            assert_eq!((got, found), (want, seeds), "{row:?}");
            // The dry voxels, in order.
            let dry: Vec<usize> = (0..row.len()).filter(|&i| row[i] == 0).collect();
            let (mut got, mut found) = (row.clone(), Vec::new());
            for_each_dry(&mut got, |i, v| {
                *v = ENCLOSED;
                found.push(i);
            });
            assert_eq!(found, dry, "{row:?}");
            assert!(dry.iter().all(|&i| got[i] == ENCLOSED));
            assert!((0..row.len()).all(|i| row[i] == 0 || got[i] == row[i]));
        }
    }
}
