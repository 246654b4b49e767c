/* The contact force pass: grain-grain pairs from the full list in sliced
 * ELL layout (neighbour.h), the three walls, and the projectile on its own
 * list.
 *
 * Each grain sums the forces of its own contacts (owner computes): every
 * pair is evaluated twice, once from each side, with exactly opposite
 * results (the arithmetic is symmetric), and nothing is scattered. Threads
 * own contiguous slices, so there are no atomics and no reduction, and the
 * forces do not depend on the thread count. The projectile pass is serial
 * and runs last, in list order.
 *
 * A slice of IDM__LANES grains is one vector: with AVX-512 each neighbour
 * row loads the neighbours' {x, y, vx, vy} records, transposes them and
 * evaluates the contact law over 8 lanes; with AVX2, as two halves of 4
 * lanes; otherwise the same loop runs lane by lane. Square roots and the
 * divide are correctly rounded: the hardware's, or with AVX-512 the contact
 * root and the divide by estimates and FMAs to the same bits
 * (roots_avx512.h), which is 1.2x faster on an Intel core where vsqrtpd and
 * vdivpd are slow; the first fused passes time both and keep the faster
 * (IDM_ROOTS overrides; bench/NOTES.md round 6). The pass
 * is bound by its count of vector operations (roots and cross-lane
 * shuffles the dearest, NOTES round 5), so work that can be skipped is:
 * the walls are tested only in the slices marked near one at the last
 * rebuild. The kernel is specialised on clamp_attraction at compile time
 * (a constant argument of an always-inlined function).
 */
#include "neighbour.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

#include "impactdem/contact.h"
#include "roots_avx512.h"
#include "util/clock.h"

/* What a slice range reports: the largest overlap, and for the fused step
 * the largest squared displacement since the rebuild and the count of
 * non-finite new positions. */
typedef struct step_acc {
    double max_ov, max_d2;
    long bad;
} step_acc;

typedef struct step_consts {
    double dt, hdt, g, keep;
} step_consts;

/* A grain's stiffness against a wall (a flat of infinite radius), made
 * where a grain touches one (a few per cent of the grains) instead of
 * stored: 8 bytes per grain less to hold and to stream. The same call as
 * the world used to store (world.c). */
static double wall_stiffness(const idm_world *w, double k_ref, double r)
{
    return idm_pair_stiffness(k_ref, w->params.material.grain_diameter / 4.0, w->params.contact.stiffness, r, INFINITY);
}

/* k_ref of the walls' stiffness: made once per pass (its root cost ~0.7 %
 * of a fast impact when made per wall contact) */
static double wall_k_ref(const idm_world *w)
{
    return idm_params_k_ref(&w->params) * w->k_scale;
}

static inline step_consts step_constants(const idm_world *w)
{
    const double dt = w->params.integration.dt;
    return (step_consts){dt, 0.5 * dt, w->params.integration.gravity,
                         w->drag > 0 ? 1.0 / (1.0 + w->drag * dt) : 1.0};
}

#if defined(__AVX512F__)
/* Four registers of two {x, y, vx, vy} records each (grains 0-1, 2-3, 4-5,
 * 6-7) into one register per quantity: 8 shuffles. */
static inline __attribute__((always_inline)) void
transpose_records(__m512d z01, __m512d z23, __m512d z45, __m512d z67, __m512d *x, __m512d *y, __m512d *vx, __m512d *vy)
{
    /* per 128-bit lane: lo = {x, vx}, hi = {y, vy} of records (0,2), (1,3) */
    const __m512d a_lo = _mm512_unpacklo_pd(z01, z23), a_hi = _mm512_unpackhi_pd(z01, z23);
    const __m512d b_lo = _mm512_unpacklo_pd(z45, z67), b_hi = _mm512_unpackhi_pd(z45, z67);
    const __m512i first = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13);
    const __m512i second = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
    *x = _mm512_permutex2var_pd(a_lo, first, b_lo);
    *vx = _mm512_permutex2var_pd(a_lo, second, b_lo);
    *y = _mm512_permutex2var_pd(a_hi, first, b_hi);
    *vy = _mm512_permutex2var_pd(a_hi, second, b_hi);
}

/* The {x, y, vx, vy} records at the offsets off[0..7] (idm__rec),
 * transposed into one vector per quantity: 8 loads of 32 bytes and 12
 * shuffles, where gathers would cost four times as much. */
static inline __attribute__((always_inline)) void
load_records(const double *restrict rec, const uint32_t *restrict off, __m512d *x, __m512d *y, __m512d *vx, __m512d *vy)
{
    const __m512d z01 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(rec + off[0])),
                                           _mm256_load_pd(rec + off[1]), 1);
    const __m512d z23 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(rec + off[2])),
                                           _mm256_load_pd(rec + off[3]), 1);
    const __m512d z45 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(rec + off[4])),
                                           _mm256_load_pd(rec + off[5]), 1);
    const __m512d z67 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(rec + off[6])),
                                           _mm256_load_pd(rec + off[7]), 1);
    transpose_records(z01, z23, z45, z67, x, y, vx, vy);
}

/* The records of the 8 consecutive grains i0 .. i0 + 7: four aligned loads
 * of two records each, no inserts. */
static inline __attribute__((always_inline)) void
load_own_records(const double *restrict rec, uint32_t i0, __m512d *x, __m512d *y, __m512d *vx, __m512d *vy)
{
    const double *p = rec + 4 * (size_t)i0;
    transpose_records(_mm512_load_pd(p), _mm512_load_pd(p + 8), _mm512_load_pd(p + 16), _mm512_load_pd(p + 24),
                      x, y, vx, vy);
}

/* The inverse: lanes of x, y, vx, vy back into the records of grains
 * i0 .. i0 + live - 1; a whole slice as four aligned stores of two records
 * after 8 two-source permutes. */
static inline __attribute__((always_inline)) void
store_records(double *restrict rec, uint32_t i0, uint32_t live, __m512d x, __m512d y, __m512d vx, __m512d vy)
{
    const __m512i lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
    const __m512d xy03 = _mm512_permutex2var_pd(x, lo, y), xy47 = _mm512_permutex2var_pd(x, hi, y); /* {x0 y0 x1 y1 ..} */
    const __m512d v03 = _mm512_permutex2var_pd(vx, lo, vy), v47 = _mm512_permutex2var_pd(vx, hi, vy);
    const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), second = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    const __m512d r01 = _mm512_permutex2var_pd(xy03, first, v03), r23 = _mm512_permutex2var_pd(xy03, second, v03);
    const __m512d r45 = _mm512_permutex2var_pd(xy47, first, v47), r67 = _mm512_permutex2var_pd(xy47, second, v47);
    double *q = rec + 4 * (size_t)i0;
    if (live >= IDM__LANES) {
        _mm512_store_pd(q, r01);
        _mm512_store_pd(q + 8, r23);
        _mm512_store_pd(q + 16, r45);
        _mm512_store_pd(q + 24, r67);
        return;
    }
    double t[32] __attribute__((aligned(64)));
    store_records(t, 0, IDM__LANES, x, y, vx, vy);
    memcpy(q, t, 4 * live * sizeof(double));
}

/* A row's distances, correctly rounded: the hardware's root, or with soft
 * the same bits by FMAs, which also give ~1/(2 dist) for the reciprocal. */
static inline __attribute__((always_inline)) __m512d contact_root(__m512d d2, const bool soft, __m512d *half_inv)
{
#ifdef IDM__SOFT_ROOTS
    if (soft)
        return idm__root_rn(d2, half_inv);
#else
    (void)soft;
#endif
    *half_inv = _mm512_setzero_pd();
    return _mm512_sqrt_pd(d2);
}

/* 1/dist in the touching lanes, correctly rounded: the hardware's divide, or
 * with soft the FMA correction of 2 half_inv (the divide only where that
 * one is not exact: roots_avx512.h). */
static inline __attribute__((always_inline)) __m512d contact_inverse(__m512d dist, __m512d half_inv, __mmask8 hit,
                                                                      const bool soft)
{
#ifdef IDM__SOFT_ROOTS
    if (soft) {
        __mmask8 suspect;
        const __m512d inv = idm__recip_rn(dist, _mm512_add_pd(half_inv, half_inv), &suspect);
        if (__builtin_expect((suspect & hit) == 0, 1))
            return inv;
    }
#else
    (void)soft;
    (void)half_inv;
#endif
    return _mm512_maskz_div_pd(hit, _mm512_set1_pd(1.0), dist);
}

static inline __attribute__((always_inline)) void
slice_range(idm_world *restrict w, uint32_t s0, uint32_t s1, const bool clamp, const bool fused, const bool soft,
            step_acc *acc)
{
    const idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n;
    const double *restrict x = w->x, *restrict y = w->y;
    const double *restrict vx = w->vx, *restrict vy = w->vy;
    const double *restrict r = w->r;
    const double *restrict pk = nb->packed;
    double *restrict fx = w->fx, *restrict fy = w->fy;
    const uint32_t *restrict row_of = nb->slice_row, *restrict erec = nb->ell_rec;
    const double *restrict ek = nb->ell_k, *restrict ers = nb->ell_rs;
    const __m512d gamma = _mm512_set1_pd(w->params.contact.gamma);
    const __m512d width = _mm512_set1_pd(w->width);
    const __m512d zero = _mm512_setzero_pd();
    const step_consts k_ = step_constants(w);
    const double k_wall = wall_k_ref(w);
    const __m512d dt = _mm512_set1_pd(k_.dt), hdt = _mm512_set1_pd(k_.hdt), g = _mm512_set1_pd(k_.g);
    const __m512d keep = _mm512_set1_pd(k_.keep), inf = _mm512_set1_pd(INFINITY);
    __m512d max_ov = zero, max_d2 = zero;
    long bad = 0;

    for (uint32_t s = s0; s < s1; s++) {
        const uint32_t i0 = s * IDM__LANES;
        const __mmask8 live = n - i0 >= IDM__LANES ? 0xff : (__mmask8)((1u << (n - i0)) - 1u);
        __m512d xi, yi, vxi, vyi;
        if (fused && live == 0xff) { /* inside a call the state is in the records (x, y, vx, vy are stale) */
            load_own_records(pk, i0, &xi, &yi, &vxi, &vyi);
        } else if (fused) { /* the last slice, short */
            uint32_t own[IDM__LANES];
            for (uint32_t l = 0; l < IDM__LANES; l++)
                own[l] = idm__rec(i0 + l < n ? i0 + l : i0);
            load_records(pk, own, &xi, &yi, &vxi, &vyi);
            xi = _mm512_maskz_mov_pd(live, xi);
            yi = _mm512_maskz_mov_pd(live, yi);
            vxi = _mm512_maskz_mov_pd(live, vxi);
            vyi = _mm512_maskz_mov_pd(live, vyi);
        } else {
            xi = _mm512_maskz_loadu_pd(live, x + i0);
            yi = _mm512_maskz_loadu_pd(live, y + i0);
            vxi = _mm512_maskz_loadu_pd(live, vx + i0);
            vyi = _mm512_maskz_loadu_pd(live, vy + i0);
        }
        __m512d fxi = zero, fyi = zero;
        for (uint32_t row = row_of[s]; row < row_of[s + 1]; row++) {
            const __m512d rs = _mm512_load_pd(ers + (size_t)row * IDM__LANES);
            __m512d xj, yj, vxj, vyj;
            load_records(pk, erec + (size_t)row * IDM__LANES, &xj, &yj, &vxj, &vyj);
            const __m512d dx = _mm512_sub_pd(xi, xj);
            const __m512d dy = _mm512_sub_pd(yi, yj);
            const __m512d d2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
            /* the root of every row (86 % of rows have a touching lane) and
             * one test dist < rs: two operations fewer than d2 < rs^2 then
             * rs - dist > 0, which a rounded root needs (bench/NOTES.md) */
            __m512d half_inv;
            const __m512d dist = contact_root(d2, soft, &half_inv);
            const __mmask8 hit = _mm512_cmp_pd_mask(dist, rs, _CMP_LT_OQ);
            if (!hit)
                continue;
            const __m512d inv = contact_inverse(dist, half_inv, hit, soft);
            const __m512d nx = _mm512_mul_pd(dx, inv), ny = _mm512_mul_pd(dy, inv);
            const __m512d ov = _mm512_sub_pd(rs, dist);
            /* approach rate: the overlap grows when i moves towards j */
            const __m512d dvx = _mm512_sub_pd(vxj, vxi);
            const __m512d dvy = _mm512_sub_pd(vyj, vyi);
            const __m512d rate = _mm512_fmadd_pd(dvx, nx, _mm512_mul_pd(dvy, ny));
            const __m512d k = _mm512_load_pd(ek + (size_t)row * IDM__LANES);
            /* lanes that miss carry garbage up to here: the masks of the
             * last operations zero them (an op each saved: the pass is
             * bound by the count of vector operations) */
            const __m512d elastic = _mm512_mul_pd(_mm512_mul_pd(k, ov), _mm512_maskz_sqrt_pd(hit, ov));
            const __m512d f = clamp ? _mm512_maskz_max_pd(hit, _mm512_fmadd_pd(gamma, rate, elastic), zero)
                                    : _mm512_maskz_fmadd_pd(hit, gamma, rate, elastic);
            fxi = _mm512_fmadd_pd(f, nx, fxi);
            fyi = _mm512_fmadd_pd(f, ny, fyi);
            max_ov = _mm512_mask_max_pd(max_ov, hit, max_ov, ov);
        }
        /* walls: left x = 0, right x = width, bottom y = 0, tested only in
         * the slices near one (neighbour.c) */
        if (nb->wall_slice[s]) {
            const __m512d ri = _mm512_maskz_loadu_pd(live, r + i0);
            const __m512d ovl = _mm512_max_pd(_mm512_sub_pd(ri, xi), zero);
            const __m512d ovr = _mm512_max_pd(_mm512_sub_pd(_mm512_add_pd(xi, ri), width), zero);
            const __m512d ovb = _mm512_max_pd(_mm512_sub_pd(ri, yi), zero);
            /* dead lanes were loaded as r = 0, x = y = 0: they never touch */
            const __mmask8 hl = _mm512_cmp_pd_mask(ovl, zero, _CMP_GT_OQ);
            const __mmask8 hr = _mm512_cmp_pd_mask(ovr, zero, _CMP_GT_OQ);
            const __mmask8 hb = _mm512_cmp_pd_mask(ovb, zero, _CMP_GT_OQ);
            if (hl | hr | hb) {
                double kl[IDM__LANES] = {0};
                for (uint32_t l = 0; l < IDM__LANES; l++)
                    if ((hl | hr | hb) >> l & 1)
                        kl[l] = wall_stiffness(w, k_wall, r[i0 + l]);
                const __m512d kwi = _mm512_loadu_pd(kl);
                __m512d fl = _mm512_fmsub_pd(_mm512_mul_pd(kwi, ovl), _mm512_sqrt_pd(ovl), _mm512_mul_pd(gamma, vxi));
                __m512d fr = _mm512_fmadd_pd(_mm512_mul_pd(kwi, ovr), _mm512_sqrt_pd(ovr), _mm512_mul_pd(gamma, vxi));
                __m512d fb = _mm512_fmsub_pd(_mm512_mul_pd(kwi, ovb), _mm512_sqrt_pd(ovb), _mm512_mul_pd(gamma, vyi));
                if (clamp) {
                    fl = _mm512_max_pd(fl, zero);
                    fr = _mm512_max_pd(fr, zero);
                    fb = _mm512_max_pd(fb, zero);
                }
                fxi = _mm512_mask_add_pd(fxi, hl, fxi, fl);
                fxi = _mm512_mask_sub_pd(fxi, hr, fxi, fr);
                fyi = _mm512_mask_add_pd(fyi, hb, fyi, fb);
                max_ov = _mm512_max_pd(max_ov, _mm512_max_pd(ovl, _mm512_max_pd(ovr, ovb)));
            }
        }
        if (!fused) {
            _mm512_mask_storeu_pd(fx + i0, live, fxi);
            _mm512_mask_storeu_pd(fy + i0, live, fyi);
            continue;
        }
        /* the step, as kick_drift in world.c: mul and add kept apart (no FMA) */
        if (nb->proj_slice[s]) {
            fxi = _mm512_add_pd(fxi, _mm512_maskz_loadu_pd(live, fx + i0));
            fyi = _mm512_add_pd(fyi, _mm512_maskz_loadu_pd(live, fy + i0));
        }
        const __m512d im = _mm512_maskz_loadu_pd(live, w->inv_m + i0);
        const __m512d ax = _mm512_mul_pd(fxi, im), ay = _mm512_sub_pd(_mm512_mul_pd(fyi, im), g);
        const __m512d hax = _mm512_mul_pd(hdt, ax), hay = _mm512_mul_pd(hdt, ay);
        const __m512d ux = _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(vxi, hax), hax), keep);
        const __m512d uy = _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(vyi, hay), hay), keep);
        const __m512d nx = _mm512_add_pd(xi, _mm512_mul_pd(dt, ux)), ny = _mm512_add_pd(yi, _mm512_mul_pd(dt, uy));
        store_records(nb->packed_next, i0, n - i0 >= IDM__LANES ? IDM__LANES : n - i0, nx, ny, ux, uy);
        const __m512d ddx = _mm512_sub_pd(nx, _mm512_maskz_loadu_pd(live, nb->x_ref + i0));
        const __m512d ddy = _mm512_sub_pd(ny, _mm512_maskz_loadu_pd(live, nb->y_ref + i0));
        const __m512d d2 = _mm512_maskz_mov_pd(live, _mm512_add_pd(_mm512_mul_pd(ddx, ddx), _mm512_mul_pd(ddy, ddy)));
        max_d2 = _mm512_max_pd(d2, max_d2); /* a NaN keeps the old: it is counted below */
        bad += __builtin_popcount((unsigned)_mm512_mask_cmp_pd_mask(live, d2, inf, _CMP_NLT_UQ));
    }
    acc->max_ov = _mm512_reduce_max_pd(max_ov);
    acc->max_d2 = _mm512_reduce_max_pd(max_d2);
    acc->bad = bad;
}
#elif defined(__AVX2__) && defined(__FMA__)
/* The {x, y, vx, vy} records at the offsets off[0..3] (idm__rec), transposed */
static inline __attribute__((always_inline)) void
load_records(const double *restrict rec, const uint32_t *restrict off, __m256d *x, __m256d *y, __m256d *vx, __m256d *vy)
{
    const __m256d r0 = _mm256_load_pd(rec + off[0]), r1 = _mm256_load_pd(rec + off[1]);
    const __m256d r2 = _mm256_load_pd(rec + off[2]), r3 = _mm256_load_pd(rec + off[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    *x = _mm256_permute2f128_pd(t0, t2, 0x20);
    *vx = _mm256_permute2f128_pd(t0, t2, 0x31);
    *y = _mm256_permute2f128_pd(t1, t3, 0x20);
    *vy = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/* 4 lanes of a grain array from i0, zero beyond n */
static inline __attribute__((always_inline)) __m256d load4(const double *restrict a, uint32_t i0, uint32_t live)
{
    if (live >= 4)
        return _mm256_loadu_pd(a + i0);
    double t[4] = {0, 0, 0, 0};
    for (uint32_t l = 0; l < live; l++)
        t[l] = a[i0 + l];
    return _mm256_loadu_pd(t);
}

static inline __attribute__((always_inline)) void store4(double *restrict a, uint32_t i0, uint32_t live, __m256d v)
{
    if (live >= 4) {
        _mm256_storeu_pd(a + i0, v);
        return;
    }
    double t[4];
    _mm256_storeu_pd(t, v);
    for (uint32_t l = 0; l < live; l++)
        a[i0 + l] = t[l];
}

/* The inverse of load_records: lanes back into the records of grains
 * i0 .. i0 + live - 1 */
static inline __attribute__((always_inline)) void
store_records(double *restrict rec, uint32_t i0, uint32_t live, __m256d x, __m256d y, __m256d vx, __m256d vy)
{
    const __m256d a = _mm256_unpacklo_pd(x, y), b = _mm256_unpackhi_pd(x, y); /* {x0 y0 x2 y2}, {x1 y1 x3 y3} */
    const __m256d c = _mm256_unpacklo_pd(vx, vy), d = _mm256_unpackhi_pd(vx, vy);
    const __m256d r[4] = {_mm256_permute2f128_pd(a, c, 0x20), _mm256_permute2f128_pd(b, d, 0x20),
                          _mm256_permute2f128_pd(a, c, 0x31), _mm256_permute2f128_pd(b, d, 0x31)};
    for (uint32_t l = 0; l < 4 && l < live; l++)
        _mm256_store_pd(rec + 4 * ((size_t)i0 + l), r[l]);
}

/* AVX2: a slice of 8 lanes as two halves of 4 */
static inline __attribute__((always_inline)) void
slice_range(idm_world *restrict w, uint32_t s0, uint32_t s1, const bool clamp, const bool fused, const bool soft,
            step_acc *acc)
{
    (void)soft; /* the hardware's roots: no estimate instructions here */
    const idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n;
    const double *restrict x = w->x, *restrict y = w->y;
    const double *restrict vx = w->vx, *restrict vy = w->vy;
    const double *restrict r = w->r;
    const double *restrict pk = nb->packed;
    double *restrict fx = w->fx, *restrict fy = w->fy;
    const uint32_t *restrict row_of = nb->slice_row, *restrict erec = nb->ell_rec;
    const double *restrict ek = nb->ell_k, *restrict ers = nb->ell_rs;
    const __m256d gamma = _mm256_set1_pd(w->params.contact.gamma);
    const __m256d width = _mm256_set1_pd(w->width);
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const step_consts k_ = step_constants(w);
    const double k_wall = wall_k_ref(w);
    const __m256d dt = _mm256_set1_pd(k_.dt), hdt = _mm256_set1_pd(k_.hdt), g = _mm256_set1_pd(k_.g);
    const __m256d keep = _mm256_set1_pd(k_.keep);
    __m256d max_ov = zero;
    double max_d2 = 0.0;
    long bad = 0;

    for (uint32_t s = s0; s < s1; s++) {
        for (uint32_t h = 0; h < IDM__LANES; h += 4) {
            const uint32_t i0 = s * IDM__LANES + h;
            if (i0 >= n)
                break;
            const uint32_t live = n - i0;
            __m256d xi, yi, vxi, vyi;
            if (fused && live >= 4) { /* inside a call the state is in the records */
                const uint32_t own[4] = {idm__rec(i0), idm__rec(i0 + 1), idm__rec(i0 + 2), idm__rec(i0 + 3)};
                load_records(pk, own, &xi, &yi, &vxi, &vyi);
            } else if (fused) {
                double t[4][4] = {{0}};
                for (uint32_t l = 0; l < live; l++)
                    for (int c = 0; c < 4; c++)
                        t[c][l] = pk[4 * ((size_t)i0 + l) + c];
                xi = _mm256_loadu_pd(t[0]);
                yi = _mm256_loadu_pd(t[1]);
                vxi = _mm256_loadu_pd(t[2]);
                vyi = _mm256_loadu_pd(t[3]);
            } else {
                xi = load4(x, i0, live);
                yi = load4(y, i0, live);
                vxi = load4(vx, i0, live);
                vyi = load4(vy, i0, live);
            }
            __m256d fxi = zero, fyi = zero;
            for (uint32_t row = row_of[s]; row < row_of[s + 1]; row++) {
                const size_t q = (size_t)row * IDM__LANES + h;
                const __m256d rs = _mm256_load_pd(ers + q);
                __m256d xj, yj, vxj, vyj;
                load_records(pk, erec + q, &xj, &yj, &vxj, &vyj);
                const __m256d dx = _mm256_sub_pd(xi, xj), dy = _mm256_sub_pd(yi, yj);
                const __m256d d2 = _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
                const __m256d touch = _mm256_cmp_pd(d2, _mm256_mul_pd(rs, rs), _CMP_LT_OQ);
                if (!_mm256_movemask_pd(touch))
                    continue;
                const __m256d dist = _mm256_sqrt_pd(_mm256_blendv_pd(one, d2, touch));
                const __m256d inv = _mm256_div_pd(one, dist);
                const __m256d nx = _mm256_mul_pd(dx, inv), ny = _mm256_mul_pd(dy, inv);
                /* d2 < rs^2 can still round to dist >= rs: such a lane does not touch */
                const __m256d ov_raw = _mm256_sub_pd(rs, dist);
                const __m256d hit = _mm256_and_pd(touch, _mm256_cmp_pd(ov_raw, zero, _CMP_GT_OQ));
                const __m256d ov = _mm256_and_pd(hit, ov_raw);
                /* approach rate: the overlap grows when i moves towards j */
                const __m256d rate = _mm256_fmadd_pd(_mm256_sub_pd(vxj, vxi), nx, _mm256_mul_pd(_mm256_sub_pd(vyj, vyi), ny));
                const __m256d k = _mm256_load_pd(ek + q);
                const __m256d elastic = _mm256_mul_pd(_mm256_mul_pd(k, ov), _mm256_sqrt_pd(ov));
                __m256d f = _mm256_fmadd_pd(gamma, rate, elastic);
                if (clamp)
                    f = _mm256_max_pd(f, zero);
                f = _mm256_and_pd(hit, f);
                fxi = _mm256_fmadd_pd(f, nx, fxi);
                fyi = _mm256_fmadd_pd(f, ny, fyi);
                max_ov = _mm256_max_pd(max_ov, ov);
            }
            /* walls: left x = 0, right x = width, bottom y = 0, in the
             * slices near one (dead lanes have r = 0 and never touch) */
            const __m256d ri = load4(r, i0, live);
            const __m256d ovl = _mm256_max_pd(_mm256_sub_pd(ri, xi), zero);
            const __m256d ovr = _mm256_max_pd(_mm256_sub_pd(_mm256_add_pd(xi, ri), width), zero);
            const __m256d ovb = _mm256_max_pd(_mm256_sub_pd(ri, yi), zero);
            const __m256d hl = _mm256_cmp_pd(ovl, zero, _CMP_GT_OQ), hr = _mm256_cmp_pd(ovr, zero, _CMP_GT_OQ);
            const __m256d hb = _mm256_cmp_pd(ovb, zero, _CMP_GT_OQ);
            const int walls = nb->wall_slice[s] ? _mm256_movemask_pd(_mm256_or_pd(_mm256_or_pd(hl, hr), hb)) : 0;
            if (walls) {
                double kl[4] = {0, 0, 0, 0};
                for (uint32_t l = 0; l < 4; l++)
                    if (walls >> l & 1)
                        kl[l] = wall_stiffness(w, k_wall, r[i0 + l]);
                const __m256d kwi = _mm256_loadu_pd(kl);
                __m256d fl = _mm256_fmsub_pd(_mm256_mul_pd(kwi, ovl), _mm256_sqrt_pd(ovl), _mm256_mul_pd(gamma, vxi));
                __m256d fr = _mm256_fmadd_pd(_mm256_mul_pd(kwi, ovr), _mm256_sqrt_pd(ovr), _mm256_mul_pd(gamma, vxi));
                __m256d fb = _mm256_fmsub_pd(_mm256_mul_pd(kwi, ovb), _mm256_sqrt_pd(ovb), _mm256_mul_pd(gamma, vyi));
                if (clamp) {
                    fl = _mm256_max_pd(fl, zero);
                    fr = _mm256_max_pd(fr, zero);
                    fb = _mm256_max_pd(fb, zero);
                }
                fxi = _mm256_add_pd(fxi, _mm256_and_pd(hl, fl));
                fxi = _mm256_sub_pd(fxi, _mm256_and_pd(hr, fr));
                fyi = _mm256_add_pd(fyi, _mm256_and_pd(hb, fb));
                max_ov = _mm256_max_pd(max_ov, _mm256_max_pd(ovl, _mm256_max_pd(ovr, ovb)));
            }
            if (!fused) {
                store4(fx, i0, live, fxi);
                store4(fy, i0, live, fyi);
                continue;
            }
            /* the step, as kick_drift in world.c: mul and add kept apart (no FMA) */
            if (nb->proj_slice[s]) {
                fxi = _mm256_add_pd(fxi, load4(fx, i0, live));
                fyi = _mm256_add_pd(fyi, load4(fy, i0, live));
            }
            const __m256d im = load4(w->inv_m, i0, live);
            const __m256d ax = _mm256_mul_pd(fxi, im), ay = _mm256_sub_pd(_mm256_mul_pd(fyi, im), g);
            const __m256d hax = _mm256_mul_pd(hdt, ax), hay = _mm256_mul_pd(hdt, ay);
            const __m256d ux = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(vxi, hax), hax), keep);
            const __m256d uy = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(vyi, hay), hay), keep);
            const __m256d nx = _mm256_add_pd(xi, _mm256_mul_pd(dt, ux));
            const __m256d ny = _mm256_add_pd(yi, _mm256_mul_pd(dt, uy));
            store_records(nb->packed_next, i0, live, nx, ny, ux, uy);
            const __m256d ddx = _mm256_sub_pd(nx, load4(nb->x_ref, i0, live));
            const __m256d ddy = _mm256_sub_pd(ny, load4(nb->y_ref, i0, live));
            double d2[4];
            _mm256_storeu_pd(d2, _mm256_add_pd(_mm256_mul_pd(ddx, ddx), _mm256_mul_pd(ddy, ddy)));
            for (uint32_t l = 0; l < 4 && l < live; l++) {
                max_d2 = d2[l] > max_d2 ? d2[l] : max_d2;
                bad += !(d2[l] < INFINITY);
            }
        }
    }
    double m[4];
    _mm256_storeu_pd(m, max_ov);
    acc->max_ov = fmax(fmax(m[0], m[1]), fmax(m[2], m[3]));
    acc->max_d2 = max_d2;
    acc->bad = bad;
}
#else
/* Portable fallback: the same loop lane by lane, the neighbours read from
 * the records (which the fused step leaves untouched while it moves x, y) */
static inline __attribute__((always_inline)) void
slice_range(idm_world *restrict w, uint32_t s0, uint32_t s1, const bool clamp, const bool fused, const bool soft,
            step_acc *acc)
{
    (void)soft;
    const idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n;
    const double *restrict x = w->x, *restrict y = w->y;
    const double *restrict vx = w->vx, *restrict vy = w->vy;
    const double *restrict r = w->r, *restrict pk = nb->packed;
    double *restrict fx = w->fx, *restrict fy = w->fy;
    const uint32_t *restrict row_of = nb->slice_row, *restrict erec = nb->ell_rec;
    const double *restrict ek = nb->ell_k, *restrict ers = nb->ell_rs;
    const double gamma = w->params.contact.gamma, width = w->width;
    const step_consts k_ = step_constants(w);
    const double k_wall = wall_k_ref(w);
    double max_ov = 0.0, max_d2 = 0.0;
    long bad = 0;

    for (uint32_t s = s0; s < s1; s++) {
        for (uint32_t l = 0; l < IDM__LANES; l++) {
            const uint32_t i = s * IDM__LANES + l;
            if (i >= n)
                break;
            /* inside a call the state is in the records (x, y, vx, vy are stale) */
            const double *own = pk + 4 * (size_t)i;
            const double xi = fused ? own[0] : x[i], yi = fused ? own[1] : y[i];
            const double vxi = fused ? own[2] : vx[i], vyi = fused ? own[3] : vy[i], ri = r[i];
            double fxi = 0.0, fyi = 0.0;
            for (uint32_t row = row_of[s]; row < row_of[s + 1]; row++) {
                const size_t q = (size_t)row * IDM__LANES + l;
                const double *rj = pk + erec[q];
                const double rs = ers[q], dx = xi - rj[0], dy = yi - rj[1];
                const double d2 = dx * dx + dy * dy;
                if (!(d2 < rs * rs))
                    continue;
                const double dist = sqrt(d2), inv = 1.0 / dist;
                const double nx = dx * inv, ny = dy * inv, ov = rs - dist;
                if (!(ov > 0.0))
                    continue; /* d2 < rs^2 rounded to dist >= rs */
                /* approach rate: the overlap grows when i moves towards j */
                const double rate = (rj[2] - vxi) * nx + (rj[3] - vyi) * ny;
                const double f = idm_contact_force(ek[q], gamma, ov, rate, clamp);
                max_ov = ov > max_ov ? ov : max_ov;
                fxi += f * nx;
                fyi += f * ny;
            }
            /* walls: left x = 0, right x = width, bottom y = 0 */
            const double kw = ri > xi || xi + ri > width || ri > yi ? wall_stiffness(w, k_wall, ri) : 0.0;
            double ov = ri - xi;
            if (ov > 0.0) {
                fxi += idm_contact_force(kw, gamma, ov, -vxi, clamp);
                max_ov = ov > max_ov ? ov : max_ov;
            }
            ov = xi + ri - width;
            if (ov > 0.0) {
                fxi -= idm_contact_force(kw, gamma, ov, vxi, clamp);
                max_ov = ov > max_ov ? ov : max_ov;
            }
            ov = ri - yi;
            if (ov > 0.0) {
                fyi += idm_contact_force(kw, gamma, ov, -vyi, clamp);
                max_ov = ov > max_ov ? ov : max_ov;
            }
            if (!fused) {
                fx[i] = fxi;
                fy[i] = fyi;
                continue;
            }
            /* the step, exactly as kick_drift in world.c */
            if (nb->proj_slice[s]) {
                fxi += fx[i];
                fyi += fy[i];
            }
            const double ax = fxi * w->inv_m[i], ay = fyi * w->inv_m[i] - k_.g;
            const double ux = ((vxi + k_.hdt * ax) + k_.hdt * ax) * k_.keep;
            const double uy = ((vyi + k_.hdt * ay) + k_.hdt * ay) * k_.keep;
            const double nx = xi + k_.dt * ux, ny = yi + k_.dt * uy;
            double *rec = nb->packed_next + 4 * (size_t)i;
            rec[0] = nx;
            rec[1] = ny;
            rec[2] = ux;
            rec[3] = uy;
            const double ddx = nx - nb->x_ref[i], ddy = ny - nb->y_ref[i];
            const double d2 = ddx * ddx + ddy * ddy;
            max_d2 = d2 > max_d2 ? d2 : max_d2;
            bad += !(d2 < INFINITY);
        }
    }
    acc->max_ov = max_ov;
    acc->max_d2 = max_d2;
    acc->bad = bad;
}
#endif

static void thread_slices(idm_world *w, int t, const bool clamp, const bool fused, const bool soft)
{
    idm__neighbour *nb = w->nb;
    step_acc acc = {0, 0, 0};
    const uint32_t s0 = nb->tslice[t], s1 = nb->tslice[t + 1];
    /* each combination a kernel of its own (constant arguments) */
#define IDM__SLICES(c, f)                                                                                              \
    (soft ? slice_range(w, s0, s1, c, f, true, &acc) : slice_range(w, s0, s1, c, f, false, &acc))
    if (fused)
        clamp ? IDM__SLICES(true, true) : IDM__SLICES(false, true);
    else
        clamp ? IDM__SLICES(true, false) : IDM__SLICES(false, false);
#undef IDM__SLICES
    nb->thread_max_overlap[t] = acc.max_ov;
    nb->thread_max_disp2[t] = acc.max_d2;
    nb->thread_nonfinite[t] = acc.bad;
}

/* The grain pass over every thread's slices; the largest overlap goes to
 * w->max_overlap. Each thread's time in its range feeds the balance of
 * the partition (neighbour.h). */
static void grain_pass(idm_world *w, const bool fused)
{
    idm__neighbour *nb = w->nb;
    const bool clamp = w->params.contact.clamp_attraction;
    const int T = nb->nthreads;
    /* IDM_ROOTS=auto: the first fused passes alternate the two root kernels
     * and the faster by its best time is kept; both give the same bits */
    const bool trial = fused && nb->roots == IDM__ROOTS_AUTO;
    const bool soft = trial ? (nb->root_trials & 1) != 0 : nb->roots == IDM__ROOTS_SOFT;
    const double t0 = trial ? idm_clock_seconds() : 0.0;
    if (T == 1) {
        thread_slices(w, 0, clamp, fused, soft);
    } else {
#pragma omp parallel num_threads(T)
        {
#ifdef _OPENMP
            int first = omp_get_thread_num(), stride = omp_get_num_threads();
#else
            int first = 0, stride = 1;
#endif
            /* ranges are fixed by the partition; a smaller team than asked
             * for only runs them in a different order */
            for (int t = first; t < T; t += stride) {
                const double start = idm_clock_seconds();
                thread_slices(w, t, clamp, fused, soft);
                nb->busy[t] += idm_clock_seconds() - start;
            }
        }
        idm__balance_window(w);
    }
    if (trial) {
        const double spent = idm_clock_seconds() - t0;
        double *best = &nb->root_best[soft];
        *best = nb->root_trials < 2 || spent < *best ? spent : *best;
        if (++nb->root_trials == 2 * IDM__ROOT_TRIALS)
            nb->roots = nb->root_best[1] < nb->root_best[0] ? IDM__ROOTS_SOFT : IDM__ROOTS_HARDWARE;
    }
    w->max_overlap = 0.0;
    for (int t = 0; t < T; t++)
        if (nb->thread_max_overlap[t] > w->max_overlap)
            w->max_overlap = nb->thread_max_overlap[t];
}

static void projectile_pass(idm_world *w, const bool clamp, const bool fused)
{
    idm__neighbour *nb = w->nb;
    idm_projectile *p = &w->proj;
    const double gamma = w->params.contact.gamma;
    double pfx = 0.0, pfy = 0.0, max_ov = 0.0;
    int contacts = 0;
    if (fused) {
        w->max_overlap = 0.0;
        for (int q = 0; q < nb->proj_n; q++) {
            const uint32_t s = nb->proj_j[q] / IDM__LANES;
            if (nb->proj_slice[s])
                continue;
            nb->proj_slice[s] = 1;
            for (uint32_t i = s * IDM__LANES; i < (s + 1) * IDM__LANES && i < (uint32_t)w->n; i++)
                w->fx[i] = w->fy[i] = 0.0;
        }
    }
    for (int q = 0; q < nb->proj_n; q++) {
        const uint32_t j = nb->proj_j[q];
        const double *g = nb->packed + 4 * (size_t)j; /* the records: current in both passes */
        const double dx = p->x - g[0], dy = p->y - g[1], rs = p->r + w->r[j];
        const double d2 = dx * dx + dy * dy;
        if (d2 >= rs * rs)
            continue;
        const double dist = sqrt(d2), inv = 1.0 / dist;
        const double nx = dx * inv, ny = dy * inv, ov = rs - dist;
        if (!(ov > 0.0))
            continue; /* d2 < rs^2 rounded to dist >= rs */
        const double rate = (g[2] - p->vx) * nx + (g[3] - p->vy) * ny;
        const double f = idm_contact_force(nb->proj_k[q], gamma, ov, rate, clamp);
        max_ov = ov > max_ov ? ov : max_ov;
        pfx += f * nx;
        pfy += f * ny;
        w->fx[j] -= f * nx;
        w->fy[j] -= f * ny;
        contacts++;
    }
    /* the projectile against the walls */
    const double k_ref = idm_params_k_ref(&w->params) * w->k_scale;
    const double kw = idm_pair_stiffness(k_ref, w->params.material.grain_diameter / 4.0,
                                         w->params.contact.stiffness, p->r, INFINITY);
    double ov = p->r - p->x;
    if (ov > 0.0) pfx += idm_contact_force(kw, gamma, ov, -p->vx, clamp);
    ov = p->x + p->r - w->width;
    if (ov > 0.0) pfx -= idm_contact_force(kw, gamma, ov, p->vx, clamp);
    ov = p->r - p->y;
    if (ov > 0.0) pfy += idm_contact_force(kw, gamma, ov, -p->vy, clamp);
    p->fx = pfx;
    p->fy = pfy;
    p->contacts = contacts;
    if (max_ov > w->max_overlap)
        w->max_overlap = max_ov;
}

void idm__records_refresh(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    if (nb->packed_fresh)
        return;
    for (int i = 0; i < w->n; i++) {
        nb->packed[4 * i] = w->x[i];
        nb->packed[4 * i + 1] = w->y[i];
        nb->packed[4 * i + 2] = w->vx[i];
        nb->packed[4 * i + 3] = w->vy[i];
    }
    nb->packed_fresh = true;
}

void idm__records_unpack(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    if (!nb->state_in_records)
        return;
    const double *restrict rec = nb->packed;
    for (int i = 0; i < w->n; i++) {
        w->x[i] = rec[4 * i];
        w->y[i] = rec[4 * i + 1];
        w->vx[i] = rec[4 * i + 2];
        w->vy[i] = rec[4 * i + 3];
    }
    nb->state_in_records = false;
}

void idm__forces_compute(idm_world *w)
{
    /* the records are written by the kick/drift sweep and the fused step;
     * after any other change of the state (or a rebuild's re-sort) they are
     * made here */
    idm__records_refresh(w);
    w->nb->packed_fresh = false;
    grain_pass(w, false);
    if (w->proj.active)
        projectile_pass(w, w->params.contact.clamp_attraction, false);
}

double idm__forces_step(idm_world *w, long *nonfinite)
{
    idm__neighbour *nb = w->nb;
    idm__records_refresh(w);
    /* the projectile first, at the grains' current positions: its force on
     * a grain goes to fx, fy (zeroed over that grain's slice, which the
     * grain pass then adds) */
    const bool proj = w->proj.active;
    if (proj)
        projectile_pass(w, w->params.contact.clamp_attraction, true);
    const double proj_overlap = proj ? w->max_overlap : 0.0;
    grain_pass(w, true);
    if (proj_overlap > w->max_overlap)
        w->max_overlap = proj_overlap;
    if (proj)
        for (int q = 0; q < nb->proj_n; q++)
            nb->proj_slice[nb->proj_j[q] / IDM__LANES] = 0;
    double *t = nb->packed;
    nb->packed = nb->packed_next;
    nb->packed_next = t;
    nb->packed_fresh = true;
    nb->state_in_records = true; /* x, y, vx, vy are stale until idm__records_unpack */
    double max_d2 = 0.0;
    long bad = 0;
    for (int k = 0; k < nb->nthreads; k++) {
        max_d2 = nb->thread_max_disp2[k] > max_d2 ? nb->thread_max_disp2[k] : max_d2;
        bad += nb->thread_nonfinite[k];
    }
    *nonfinite = bad;
    return max_d2;
}
