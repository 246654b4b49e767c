/* Correctly rounded square root and reciprocal from the AVX-512 estimates
 * and FMAs: the same doubles as vsqrtpd and vdivpd, by fewer cycles where
 * those are slow (on an Intel core a zmm vsqrtpd or vdivpd costs as much as
 * ~50 FMAs; bench/NOTES.md round 6). Since the results are the same bits,
 * the force pass may use either (forces.c chooses by timing), and the
 * trajectories do not depend on the choice. tests/test_roots.c checks both
 * against the hardware on random inputs and on the hardest cases. */
#ifndef IDM_ROOTS_AVX512_H
#define IDM_ROOTS_AVX512_H

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
#define IDM__SOFT_ROOTS 1

/* sqrt(a), correctly rounded, and h ~ 1/(2 sqrt(a)) to about an ulp. From
 * the 14-bit reciprocal-root estimate, two Goldschmidt steps bring s and h to
 * about an ulp; the last step s + (a - s^2) h, with the residual exact in an
 * FMA, rounds as the hardware does (Markstein). a = 0 gives 0 (the estimate
 * is taken of max(a, DBL_MIN)) and NaN gives NaN, as vsqrtpd; a < 0 is not
 * met (a squared distance). Twelve FMA-unit ops. */
static inline __attribute__((always_inline)) __m512d idm__root_rn(__m512d a, __m512d *half_inv_root)
{
    const __m512d half = _mm512_set1_pd(0.5);
    const __m512d y = _mm512_rsqrt14_pd(_mm512_max_pd(a, _mm512_set1_pd(0x1p-1022)));
    __m512d s = _mm512_mul_pd(a, y), h = _mm512_mul_pd(half, y);
    __m512d e = _mm512_fnmadd_pd(s, h, half);
    s = _mm512_fmadd_pd(s, e, s);
    h = _mm512_fmadd_pd(h, e, h);
    e = _mm512_fnmadd_pd(s, h, half);
    s = _mm512_fmadd_pd(s, e, s);
    h = _mm512_fmadd_pd(h, e, h);
    *half_inv_root = h;
    return _mm512_fmadd_pd(_mm512_fnmadd_pd(s, s, a), h, s);
}

/* 1/b correctly rounded, from y within about two ulps of it: y + y (1 - b y)
 * with the residual exact in an FMA (Markstein). That is right for every b
 * but those whose significand is all ones (1/b then lies a hair above a
 * midpoint); *suspect marks those lanes, and b = 0, for the hardware divide. */
static inline __attribute__((always_inline)) __m512d idm__recip_rn(__m512d b, __m512d y, __mmask8 *suspect)
{
    const __m512i significand = _mm512_set1_epi64(0x000fffffffffffffLL);
    const __m512i carried = _mm512_add_epi64(_mm512_castpd_si512(b), _mm512_set1_epi64(1));
    *suspect = _mm512_testn_epi64_mask(carried, significand) | _mm512_fpclass_pd_mask(b, 0x06); /* +-0 */
    return _mm512_fmadd_pd(y, _mm512_fnmadd_pd(b, y, _mm512_set1_pd(1.0)), y);
}
#endif

#endif
