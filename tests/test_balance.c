/* The partition of the force pass follows the threads' measured speeds:
 * idm__balance_shares, fed the busy times that cores of known relative
 * speed would report, converges to shares proportional to those speeds
 * (the partition at which they finish together), keeps a floor, and
 * ignores windows without a measurement or within the timing tolerance. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <cmocka.h>

#include "core/neighbour.h"

/* Windows of a pass whose total work is 1: thread t does share[t] at
 * speed[t]; returns the windows that moved the shares. */
static int settle(int T, const double *speed, double *share, int windows)
{
    double work[8], busy[8];
    int moved = 0;
    for (int k = 0; k < windows; k++) {
        for (int t = 0; t < T; t++) {
            work[t] = share[t];
            busy[t] = share[t] / speed[t];
        }
        moved += idm__balance_shares(T, work, busy, share);
    }
    return moved;
}

static void shares_follow_the_speeds(void **st)
{
    (void)st;
    /* one core at two thirds of the other's speed (the slow vCPU of
     * bench/NOTES.md round 10): it should hold 0.4 of the work */
    double speed[2] = {1.0, 2.0 / 3.0}, share[2] = {0.5, 0.5};
    assert_true(settle(2, speed, share, 40) > 0);
    /* each accepted window halves the gap; it stops within twice the tolerance */
    assert_true(fabs(share[0] - 0.6) <= 2 * IDM__BALANCE_TOLERANCE);
    assert_true(fabs(share[1] - 0.4) <= 2 * IDM__BALANCE_TOLERANCE);
    assert_true(fabs(share[0] + share[1] - 1.0) < 1e-12);

    double speed4[4] = {1.0, 1.0, 0.5, 0.25}, share4[4] = {0.25, 0.25, 0.25, 0.25};
    settle(4, speed4, share4, 60);
    const double total = 1.0 + 1.0 + 0.5 + 0.25;
    for (int t = 0; t < 4; t++)
        assert_true(fabs(share4[t] - speed4[t] / total) <= 2 * IDM__BALANCE_TOLERANCE);
}

static void equal_speeds_move_nothing(void **st)
{
    (void)st;
    double speed[2] = {1.0, 1.0}, share[2] = {0.5, 0.5};
    assert_int_equal(settle(2, speed, share, 10), 0);
    assert_true(share[0] == 0.5 && share[1] == 0.5);
    /* a 1 % difference in speed is within the timing tolerance */
    double near[2] = {1.0, 0.99};
    assert_int_equal(settle(2, near, share, 10), 0);
}

static void a_stalled_core_keeps_the_floor(void **st)
{
    (void)st;
    double speed[2] = {1.0, 1e-6}, share[2] = {0.5, 0.5};
    settle(2, speed, share, 80);
    assert_true(share[1] >= IDM__BALANCE_FLOOR / 2 * (1 - 1e-12));
    assert_true(share[1] < IDM__BALANCE_FLOOR / 2 + 2 * IDM__BALANCE_TOLERANCE);
}

static void no_measurement_no_change(void **st)
{
    (void)st;
    double share[2] = {0.7, 0.3}, work[2] = {0.7, 0.3}, busy[2] = {1.0, 0.0};
    assert_false(idm__balance_shares(2, work, busy, share));
    assert_true(share[0] == 0.7 && share[1] == 0.3);
    double nan_busy[2] = {NAN, 1.0};
    assert_false(idm__balance_shares(2, work, nan_busy, share));
    assert_true(share[0] == 0.7 && share[1] == 0.3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shares_follow_the_speeds),
        cmocka_unit_test(equal_speeds_move_nothing),
        cmocka_unit_test(a_stalled_core_keeps_the_floor),
        cmocka_unit_test(no_measurement_no_change),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
