/*
 * Per-step cost of the controller through its C ABI, as a C caller pays it.
 *
 *   step_cost SCENARIO.toml [runs]
 *
 * Steps the law over an S1-like approach of every joint to its set-point,
 * q = q_r (1 - e^(-t/3)) at 1 kHz, 40 000 steps per run, and times batches of 1000 consecutive
 * steps with CLOCK_MONOTONIC (so the clock's own cost is spread over 1000 calls). Prints one
 * line: batches, and the per-step cost (batch time / 1000) at the median, the 99th percentile
 * and on average, in ns.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "space_arm_controller.h"

#define STEPS 40000
#define BATCH 1000

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc < 2) return 2;
    int runs = argc > 2 ? atoi(argv[2]) : 25;
    FILE *f = fopen(argv[1], "rb");
    if (!f) return 2;
    static char toml[1 << 16];
    size_t len = fread(toml, 1, sizeof toml - 1, f);
    toml[len] = '\0';
    fclose(f);
    char error[512];
    SpaceArmController *c = NULL;
    if (space_arm_controller_from_toml(toml, &c, error, sizeof error) != SPACE_ARM_RESULT_OK) {
        fprintf(stderr, "error: %s\n", error);
        return 2;
    }
    static double q[STEPS][6];
    const double target[6] = {30, 30, 30, 10, 30, 15};
    for (int k = 0; k < STEPS; k++)
        for (int i = 0; i < 6; i++) q[k][i] = target[i] * (3.14159265358979323846 / 180.0) * (1.0 - exp(-(k * 1e-3) / 3.0));
    int batches = runs * (STEPS / BATCH - 1);
    double *cost = malloc(sizeof(double) * (size_t)batches);
    double tau[6], total = 0.0;
    uint32_t status, any_clamp = 0;
    int b = 0;
    for (int r = 0; r < runs; r++) {
        space_arm_controller_reset(c);
        space_arm_controller_start(c, 0.0, q[0], 6, tau, 6, &status, NULL, 0);
        for (int k0 = 1; k0 + BATCH <= STEPS; k0 += BATCH) {
            double start = now_ns();
            for (int k = k0; k < k0 + BATCH; k++) {
                status = space_arm_controller_step(c, k * 1e-3, q[k], 6, tau, 6);
                any_clamp |= status & (SPACE_ARM_STATUS_CLAMP_Q_MASK | SPACE_ARM_STATUS_CLAMP_X_MASK);
            }
            cost[b] = (now_ns() - start) / BATCH;
            total += cost[b++];
        }
    }
    qsort(cost, (size_t)batches, sizeof(double), by_value);
    printf("batches=%d p50_ns=%.1f p99_ns=%.1f mean_ns=%.1f clamps=%u\n", batches, cost[batches / 2],
           cost[(int)(batches * 0.99)], total / batches, any_clamp);
    free(cost);
    space_arm_controller_destroy(c);
    return 0;
}
