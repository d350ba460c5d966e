/*
 * Bad input through the C ABI: every answer is printed as one `key=value` line for
 * tests/tests/embedding_c.rs to compare with the Rust and command-line answers.
 *
 *   abi_checks SCENARIO.toml BAD_SCENARIO.toml
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "space_arm_controller.h"

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = calloc((size_t)size + 1, 1);
    if (text) fread(text, 1, (size_t)size, f);
    fclose(f);
    return text;
}

int main(int argc, char **argv) {
    if (argc != 3) return 2;
    char error[512] = "";
    SpaceArmController *c = NULL;

    /* An invalid configuration: the message the command prints. */
    char *bad = read_file(argv[2]);
    SpaceArmResult r = space_arm_controller_from_toml(bad, &c, error, sizeof error);
    printf("invalid_config_result=%d handle_is_null=%d\n", (int)r, c == NULL);
    printf("invalid_config_message=%s\n", error);
    free(bad);

    /* NULL everywhere: error codes, never a crash. */
    printf("null_toml_result=%d\n", (int)space_arm_controller_from_toml(NULL, &c, error, sizeof error));
    printf("null_out_result=%d\n", (int)space_arm_controller_from_toml("", NULL, NULL, 0));
    printf("null_params_result=%d\n", (int)space_arm_controller_from_params(NULL, &c, NULL, 0));
    double q[6] = {0}, tau[6] = {1, 1, 1, 1, 1, 1};
    uint32_t s = space_arm_controller_step(NULL, 0.0, q, 6, tau, 6);
    printf("null_handle_step_status=%u tau0=%g\n", s, tau[0]);
    printf("null_handle_start_result=%d\n",
           (int)space_arm_controller_start(NULL, 0.0, q, 6, tau, 6, NULL, NULL, 0));
    printf("null_handle_reset_result=%d joints=%zu\n", (int)space_arm_controller_reset(NULL),
           space_arm_controller_joints(NULL));
    SpaceArmDiagnostics d;
    printf("null_handle_diagnostics_result=%d\n", (int)space_arm_controller_diagnostics(NULL, &d));
    space_arm_controller_destroy(NULL);

    /* A good controller: short buffers and NaN. */
    char *good = read_file(argv[1]);
    r = space_arm_controller_from_toml(good, &c, error, sizeof error);
    free(good);
    printf("good_result=%d joints=%zu\n", (int)r, space_arm_controller_joints(c));
    r = space_arm_controller_start(c, 0.0, q, 6, tau, 6, &s, error, sizeof error);
    printf("start_result=%d status=%u\n", (int)r, s);
    double short_tau[3] = {1, 1, 1};
    s = space_arm_controller_step(c, 0.001, q, 6, short_tau, 3);
    printf("short_tau_status=%u tau0=%g\n", s, short_tau[0]);
    s = space_arm_controller_step(c, 0.001, q, 5, tau, 6);
    printf("short_q_status=%u\n", s);
    s = space_arm_controller_step(c, 0.001, NULL, 6, tau, 6);
    printf("null_q_status=%u\n", s);
    double nan_q[6] = {0, NAN, 0, 0, 0, 0};
    for (int i = 0; i < 6; i++) tau[i] = 1;
    s = space_arm_controller_step(c, 0.001, nan_q, 6, tau, 6);
    int all_zero = 1;
    for (int i = 0; i < 6; i++) all_zero &= tau[i] == 0.0;
    printf("nan_status=%u tau_all_zero=%d\n", s, all_zero);
    r = space_arm_controller_diagnostics(c, &d);
    printf("diagnostics_result=%d steps=%llu rejections=%llu\n", (int)r, (unsigned long long)d.steps,
           (unsigned long long)d.rejections);
    space_arm_controller_destroy(c);
    return 0;
}
