//! The dense binning two particles at a time on x86_64: the keys, the box
//! and velocity tests, the floors and roundings of both particles in the
//! two lanes of SSE2 registers (the x86_64 baseline, through `safe_arch`).
//! Lane for lane it is the arithmetic of the one-at-a-time path
//! (`Grid::bin_dense`'s `slot_of` and `quantize_velocity`): the same IEEE
//! operations in the same order, so the same bits.

use safe_arch::{
    add_i64_m128i, add_m128d, bitand_m128d, bitand_m128i, bitor_m128i, cast_to_m128d_from_m128i,
    cast_to_m128i_from_m128d, cmp_ge_mask_m128d, cmp_gt_mask_m128d, cmp_le_mask_m128d,
    cmp_lt_mask_m128d, get_i64_from_m128i_s, m128d, m128i, move_mask_m128d, mul_m128d,
    mul_widen_u32_odd_m128i, set_i64_m128i, set_m128d, set_splat_i64_m128i, set_splat_m128d,
    shl_all_u64_m128i, shr_all_u64_m128i, sub_i64_m128i, sub_m128d, unpack_high_i64_m128i,
};

use super::dense::SlotMap;
use super::quantize::SUB_BITS;
use crate::math::{MAGIC, Vec3};

/// Both particles of a pair binned: each one's slot, sub-voxels (packed as
/// `ReachTable::pack` packs them) and quantized velocity.
pub(super) struct Pair {
    pub slot: [usize; 2],
    pub sub: [usize; 2],
    pub q: [[i64; 3]; 2],
}

/// The constants of one binning pass, splatted to both lanes.
pub(super) struct PairKernel {
    origin: [m128d; 3],
    inv: [m128d; 3],
    t_lo: [m128d; 3],
    t_hi: [m128d; 3],
    /// `low << shift` on each axis: `floor(t)` less this is the key's
    /// offset in the box, in sub-voxels.
    low_sub: [m128i; 3],
    stride: [m128i; 3],
    shift: m128i,
    sub_mask: m128i,
    inv_q: m128d,
    q_max: m128d,
    abs: m128d,
    magic: m128d,
    magic_bits: m128i,
}

impl PairKernel {
    /// The kernel of the dense box `slots`, velocities quantized by
    /// `inv_q` up to `q_max` quanta.
    pub(super) fn new(slots: &SlotMap, inv_q: f64, q_max: f64) -> Self {
        let (low, shift) = (slots.low, slots.shift);
        let splat = set_splat_m128d;
        let isplat = set_splat_i64_m128i;
        Self {
            origin: slots.origin.map(splat),
            inv: slots.inv.map(splat),
            t_lo: slots.t_lo.map(splat),
            t_hi: slots.t_hi.map(splat),
            low_sub: low.map(|l| isplat(l << shift)),
            stride: slots.stride.map(isplat),
            shift: set_i64_m128i(0, i64::from(shift)),
            sub_mask: isplat((1i64 << shift) - 1),
            inv_q: splat(inv_q),
            q_max: splat(q_max),
            abs: cast_to_m128d_from_m128i(isplat(i64::MAX)),
            magic: splat(MAGIC),
            magic_bits: isplat(MAGIC.to_bits() as i64),
        }
    }

    /// Both particles binned, or `None` when either fails a test (outside
    /// the box, not finite, too fast): then both take the one-at-a-time
    /// path, which tells the cases apart.
    #[inline(always)]
    pub(super) fn bin(&self, p: [Vec3; 2], v: [Vec3; 2]) -> Option<Pair> {
        // Lane 0 (low) is the first particle.
        let lanes = |a: f32, b: f32| set_m128d(f64::from(b), f64::from(a));
        let t = |axis: usize| {
            mul_m128d(
                sub_m128d(lanes(p[0][axis], p[1][axis]), self.origin[axis]),
                self.inv[axis],
            )
        };
        let w = |axis: usize| mul_m128d(lanes(v[0][axis], v[1][axis]), self.inv_q);
        let (tx, ty, tz) = (t(0), t(1), t(2));
        let (wx, wy, wz) = (w(0), w(1), w(2));
        let inside = |t: m128d, axis: usize| {
            bitand_m128d(
                cmp_ge_mask_m128d(t, self.t_lo[axis]),
                cmp_lt_mask_m128d(t, self.t_hi[axis]),
            )
        };
        let slow = |w: m128d| cmp_le_mask_m128d(bitand_m128d(w, self.abs), self.q_max);
        let ok = bitand_m128d(
            bitand_m128d(
                bitand_m128d(inside(tx, 0), inside(ty, 1)),
                bitand_m128d(inside(tz, 2), slow(wx)),
            ),
            bitand_m128d(slow(wy), slow(wz)),
        );
        if move_mask_m128d(ok) != 0b11 {
            return None;
        }
        // `floor_i64` and `round_even_f64`, lane for lane.
        let nearest = |big: m128d| sub_i64_m128i(cast_to_m128i_from_m128d(big), self.magic_bits);
        let floor = |t: m128d| {
            let big = add_m128d(t, self.magic);
            let above = cmp_gt_mask_m128d(sub_m128d(big, self.magic), t);
            // The mask is -1 where the nearest integer is above `t`.
            add_i64_m128i(nearest(big), cast_to_m128i_from_m128d(above))
        };
        let round = |w: m128d| nearest(add_m128d(w, self.magic));
        // Offsets in the box (non-negative inside it), in sub-voxels.
        let d = [
            sub_i64_m128i(floor(tx), self.low_sub[0]),
            sub_i64_m128i(floor(ty), self.low_sub[1]),
            sub_i64_m128i(floor(tz), self.low_sub[2]),
        ];
        let key = d.map(|d| shr_all_u64_m128i(d, self.shift));
        // Keys and strides are under 2^31: the low halves' products are exact.
        let slot = add_i64_m128i(
            add_i64_m128i(
                mul_widen_u32_odd_m128i(key[0], self.stride[0]),
                mul_widen_u32_odd_m128i(key[1], self.stride[1]),
            ),
            mul_widen_u32_odd_m128i(key[2], self.stride[2]),
        );
        let sub = d.map(|d| bitand_m128i(d, self.sub_mask));
        let bits = |n: u32| set_i64_m128i(0, i64::from(n));
        let packed = bitor_m128i(
            bitor_m128i(
                shl_all_u64_m128i(sub[0], bits(2 * SUB_BITS)),
                shl_all_u64_m128i(sub[1], bits(SUB_BITS)),
            ),
            sub[2],
        );
        let (qx, qy, qz) = (round(wx), round(wy), round(wz));
        let lo = get_i64_from_m128i_s;
        let hi = |a: m128i| get_i64_from_m128i_s(unpack_high_i64_m128i(a, a));
        Some(Pair {
            slot: [lo(slot) as usize, hi(slot) as usize],
            sub: [lo(packed) as usize, hi(packed) as usize],
            q: [[lo(qx), lo(qy), lo(qz)], [hi(qx), hi(qy), hi(qz)]],
        })
    }
}
