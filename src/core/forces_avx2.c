/* The force kernel (force_kernel.h) on AVX2 and FMA: 4 lanes, a slice as two
 * groups. */
#include "lanes_avx2.h"

#include "force_kernel.h"

void idm__slices_avx2(idm_world *w, int t, bool clamp, bool fused, bool soft)
{
    thread_slices(w, t, clamp, fused, soft);
}

void idm__friction_slices_avx2(idm_world *w, int t, bool clamp, bool fused, bool soft, int model)
{
    thread_friction_slices(w, t, clamp, fused, soft, model);
}
