/* The force kernel (force_kernel.h) in plain C, 1 lane: built always, the
 * instance any CPU runs. */
#include "lanes_scalar.h"

#include "force_kernel.h"

void idm__slices_scalar(idm_world *w, int t, bool clamp, bool fused, bool soft)
{
    thread_slices(w, t, clamp, fused, soft);
}

void idm__friction_slices_scalar(idm_world *w, int t, bool clamp, bool fused, bool soft, int model)
{
    thread_friction_slices(w, t, clamp, fused, soft, model);
}
