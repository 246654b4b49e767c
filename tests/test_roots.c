/* The FMA square root and reciprocal of the AVX-512 force pass
 * (src/core/roots_avx512.h) must give the bits of the hardware's vsqrtpd and
 * vdivpd, which IEEE 754 rounds correctly, so the trajectories do not depend
 * on which the pass takes. Checked on random doubles over the exponents a
 * grain contact can meet and beyond, on the hardest cases for rounding
 * (roots within |c| 2^-107 of a midpoint between doubles, built by number
 * theory, not by the code under test), and on the reciprocal's known
 * exception (significand all ones), which must be flagged. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "core/roots_avx512.h"

#ifdef IDM__SOFT_ROOTS
static uint64_t state = 0x9E3779B97F4A7C15ull;
static uint64_t next(void)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
}

static double from_bits(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* Checks 8 inputs: the root against vsqrtpd, and 1/root from the root's own
 * 2h against vdivpd wherever it is not flagged; returns the lanes that
 * differ. */
static int check8(const double *a, int *flagged)
{
    const __m512d v = _mm512_loadu_pd(a);
    __m512d h;
    const __m512d s = idm__root_rn(v, &h), hw = _mm512_sqrt_pd(v);
    __mmask8 suspect;
    const __m512d q = idm__recip_rn(hw, _mm512_add_pd(h, h), &suspect);
    const __m512d q_hw = _mm512_div_pd(_mm512_set1_pd(1.0), hw);
    const __mmask8 bad_root = _mm512_cmp_pd_mask(s, hw, _CMP_NEQ_UQ);
    const __mmask8 bad_recip = _mm512_cmp_pd_mask(q, q_hw, _CMP_NEQ_UQ) & (__mmask8)~suspect;
    *flagged += __builtin_popcount(suspect);
    return __builtin_popcount(bad_root) + __builtin_popcount(bad_recip);
}

static void random_inputs_round_as_the_hardware(void **st)
{
    (void)st;
    int bad = 0, flagged = 0;
    double a[8];
    for (int k = 0; k < (1 << 21); k++) {
        for (int l = 0; l < 8; l++) /* exponents 2^-80 .. 2^20, any significand */
            a[l] = from_bits((uint64_t)(1023 - 80 + (int)(next() % 101)) << 52 | (next() & 0x000fffffffffffffull));
        bad += check8(a, &flagged);
    }
    assert_int_equal(bad, 0);
    assert_true(flagged < 4); /* an all-ones significand: 2^-52 a draw */
}

/* x with x^2 = c (mod 2^k), c = 1 (mod 8), by Hensel lifting */
static unsigned __int128 sqrt_mod(__int128 c, int k)
{
    const unsigned __int128 mod = (unsigned __int128)1 << k;
    const unsigned __int128 cc = (unsigned __int128)(c % (__int128)mod + (__int128)mod) % mod;
    unsigned __int128 x = 1;
    for (int j = 3; j < k; j++)
        if (((x * x - cc) & (((unsigned __int128)1 << (j + 1)) - 1)) != 0)
            x += (unsigned __int128)1 << (j - 1);
    return x;
}

/* The midpoint m = o 2^-53 (o odd, 2^53 <= o < 2^54) between two doubles of
 * [1, 2); a = (o^2 - c) 2^-106 is a double when 2^k divides o^2 - c (k = 54
 * for a in [1, 2), 55 for [2, 4)), and sqrt(a) lies within ~|c| 2^-107 of m:
 * a rounding that is not exact to that fraction of an ulp fails here. */
static void hardest_cases_round_as_the_hardware(void **st)
{
    (void)st;
    int bad = 0, flagged = 0, tested = 0, fill = 0;
    double a[8];
    while (tested < (1 << 20)) {
        __int128 c = (__int128)(next() % (1u << 16)) * 8 + 1;
        if (next() & 1)
            c = 2 - c; /* also = 1 mod 8: roots just above the midpoint */
        const int k = next() & 1 ? 55 : 54;
        const unsigned __int128 M = (unsigned __int128)1 << k, x = sqrt_mod(c, k);
        const unsigned __int128 roots[4] = {x, (M - x) % M, (x + M / 2) % M, (M / 2 + M - x) % M};
        for (int q = 0; q < 4; q++) {
            const unsigned __int128 o = roots[q];
            if (o < ((unsigned __int128)1 << 53) || o >= ((unsigned __int128)1 << 54))
                continue;
            const __int128 num = (__int128)(o * o) - c;
            assert_true(num % ((__int128)1 << k) == 0);
            const double v = ldexp((double)(uint64_t)(num >> k), k - 106); /* exact: under 2^53 */
            if (!(v >= (k == 55 ? 2.0 : 1.0) && v < (k == 55 ? 4.0 : 2.0)))
                continue;
            a[fill++] = ldexp(v, 2 * ((int)(next() % 61) - 40)); /* scaled by 4^j: the same digits */
            if (fill == 8) {
                bad += check8(a, &flagged);
                tested += 8;
                fill = 0;
            }
        }
    }
    assert_int_equal(bad, 0);
}

static void reciprocal_exception_is_flagged(void **st)
{
    (void)st;
    const double b[8] = {0x1.fffffffffffffp+0, 0x1.fffffffffffffp-11, 0.0, 1.0, 1.5, 0x1.ffffffffffffep-3, 1e-3, 0x1p-1022};
    const __m512d v = _mm512_loadu_pd(b);
    __m512d y = _mm512_rcp14_pd(v); /* two Newton steps: well within two ulps */
    for (int it = 0; it < 2; it++)
        y = _mm512_fmadd_pd(y, _mm512_fnmadd_pd(v, y, _mm512_set1_pd(1.0)), y);
    __mmask8 suspect;
    const __m512d q = idm__recip_rn(v, y, &suspect);
    assert_int_equal(suspect, 0x07); /* the two all-ones significands and zero */
    const __mmask8 wrong = _mm512_cmp_pd_mask(q, _mm512_div_pd(_mm512_set1_pd(1.0), v), _CMP_NEQ_UQ);
    assert_int_equal(wrong & (__mmask8)~suspect, 0);
    assert_true((wrong & 0x03) != 0); /* the exception is real: unflagged, it would be a wrong bit */
    __m512d h;
    const __m512d zero_root = idm__root_rn(_mm512_setzero_pd(), &h);
    assert_true(zero_root[0] == 0.0);
    assert_true(isnan(idm__root_rn(_mm512_set1_pd(NAN), &h)[0])); /* as vsqrtpd: a NaN distance never touches */
}
#else
static void random_inputs_round_as_the_hardware(void **st)
{
    (void)st;
    skip(); /* built without AVX-512 F and DQ: the pass takes the hardware's roots only */
}
static void hardest_cases_round_as_the_hardware(void **st)
{
    (void)st;
    skip();
}
static void reciprocal_exception_is_flagged(void **st)
{
    (void)st;
    skip();
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_inputs_round_as_the_hardware),
        cmocka_unit_test(hardest_cases_round_as_the_hardware),
        cmocka_unit_test(reciprocal_exception_is_flagged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
