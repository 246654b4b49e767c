/* Internal: the lane type the force kernel is written over (force_kernel.h,
 * lane_laws.h). One header per instruction set defines it:
 *
 *   lanes_avx512.h   IDM__VW 8, idm__vd = __m512d, idm__vm = __mmask8
 *   lanes_avx2.h     IDM__VW 4, idm__vd = __m256d, idm__vm = __m256d
 *   lanes_scalar.h   IDM__VW 1, idm__vd = double,  idm__vm = bool
 *
 * and a translation unit includes exactly one of them. Every operation is
 * lane by lane and rounds as IEEE 754 does (sqrt, div and the fused
 * multiply-adds correctly rounded; the scalar header calls fma() where the
 * vector ones have an FMA), so the instances give the same bits wherever
 * they do the same operations. max(a, b) is x86's: a > b ? a : b, so a NaN
 * in a gives b.
 *
 *   idm__vd_set1(a), idm__vd_zero()
 *   idm__vd_add/sub/mul/div(a, b), idm__vd_sqrt(a), idm__vd_max(a, b)
 *   idm__vd_fmadd(a, b, c) = a b + c, idm__vd_fmsub(a, b, c) = a b - c,
 *     idm__vd_fnmadd(a, b, c) = c - a b (one rounding)
 *   idm__vd_abs(a), idm__vd_neg(a) (the sign bit cleared, flipped: exact),
 *     idm__vd_copysign(mag, sgn) (|mag| with the sign of sgn)
 *   idm__vd_lt(a, b), idm__vd_gt(a, b), idm__vd_nlt(a, b) = !(a < b): masks
 *   idm__vm_and/or(m, n), idm__vm_any(m), idm__vm_bits(m) (lane l at bit l),
 *   idm__vm_count(m)
 *   idm__vd_select(m, a, b) = m ? a : b, idm__vd_maskz(m, a) = m ? a : 0
 *   idm__vd_mask_add/sub(m, a, b) = m ? a +- b : a
 *   idm__vd_mask_max(m, acc, v) = m ? max(acc, v) : acc
 *   idm__vd_maskz_max(m, a, b), idm__vd_maskz_fmadd(m, a, b, c): 0 outside m
 *   idm__vd_sqrt_in(m, a): sqrt(a) in the lanes of m, anything elsewhere
 *   idm__vd_load(p), idm__vd_store(p, v) (aligned to the width), idm__vd_loadu(p)
 *   idm__vd_live(count): the idm__vlive of a group whose first count lanes
 *     hold grains (count >= IDM__VW: all), made once for the loads below
 *   idm__vd_load_live(p, live): p[l] in the live lanes, 0 in the others
 *   idm__vd_store_live(p, live, v), idm__vd_zero_dead(v, live)
 *   idm__vd_reduce_max(v)
 *   idm__vd_load_records(rec, off, &x, &y, &vx, &vy): the {x, y, vx, vy}
 *     records at rec + off[l], transposed into one vector per quantity
 *   idm__vd_load_own_records(rec, i0, live, ...): those of grains i0 .. (0
 *     beyond live); idm__vd_store_records(rec, i0, live, x, y, vx, vy)
 *   idm__vd_load_spins(spin, off, &w, &r): the {omega, r} spin records of
 *     the grains whose {x, y, vx, vy} records are at off[l] (grain j's at
 *     spin + 2 j), transposed; idm__vd_load_own_spins(spin, i0, live, ...),
 *     idm__vd_store_own_spins(spin, i0, live, w, r): the frictional kernel's
 *
 * IDM__CONTACT_TEST_ON_ROOT says how the kernel finds a touching pair
 * (force_kernel.h): 1 where the root of every row costs less than the
 * operations of a test before it (AVX-512, whose header then also gives
 * idm__vd_contact_root and idm__vd_contact_inverse, with its FMA roots), 0
 * to test d^2 < rs^2 first and take roots only in rows that touch. */
#ifndef IMPACTDEM_SRC_LANES_H
#define IMPACTDEM_SRC_LANES_H

#define IDM__INLINE static inline __attribute__((always_inline))

#endif
