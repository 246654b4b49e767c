/* The force kernel (force_kernel.h) on AVX-512 F and DQ: 8 lanes, a slice a
 * vector, with the FMA roots of roots_avx512.h as an option. */
#include "lanes_avx512.h"

#include "force_kernel.h"

void idm__slices_avx512(idm_world *w, int t, bool clamp, bool fused, bool soft)
{
    thread_slices(w, t, clamp, fused, soft);
}

void idm__friction_slices_avx512(idm_world *w, int t, bool clamp, bool fused, bool soft, int model)
{
    thread_friction_slices(w, t, clamp, fused, soft, model);
}
