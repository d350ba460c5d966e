/*
 * Replays recorded joint angles through the controller's C ABI, as a C flight-software loop
 * would step it: one call per sample, no allocation in the loop.
 *
 *   replay_s1 SCENARIO.toml INPUT.csv OUTPUT.csv
 *
 * INPUT.csv has the header t,q1,...,q6 (s, rad), like `controller replay --input`; OUTPUT.csv
 * gets t,tau1,...,tau6,status with every double printed with 17 significant digits, so it
 * parses back to the same bits. The first row starts the law, every later row steps it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "space_arm_controller.h"

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)size + 1);
    if (text && fread(text, 1, (size_t)size, f) != (size_t)size) {
        free(text);
        text = NULL;
    }
    if (text) text[size] = '\0';
    fclose(f);
    return text;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s SCENARIO.toml INPUT.csv OUTPUT.csv\n", argv[0]);
        return 2;
    }
    if (space_arm_controller_abi_version() != SPACE_ARM_CONTROLLER_ABI_VERSION) {
        fprintf(stderr, "error: the library's ABI version %u is not the header's %u\n",
                space_arm_controller_abi_version(), (unsigned)SPACE_ARM_CONTROLLER_ABI_VERSION);
        return 2;
    }
    char *toml = read_file(argv[1]);
    if (!toml) {
        fprintf(stderr, "error: cannot read %s\n", argv[1]);
        return 2;
    }
    char error[512];
    SpaceArmController *controller = NULL;
    SpaceArmResult created = space_arm_controller_from_toml(toml, &controller, error, sizeof error);
    free(toml);
    if (created != SPACE_ARM_RESULT_OK) {
        fprintf(stderr, "error: %s\n", error);
        return 2;
    }
    FILE *in = fopen(argv[2], "r");
    FILE *out = fopen(argv[3], "w");
    if (!in || !out) {
        fprintf(stderr, "error: cannot open %s or %s\n", argv[2], argv[3]);
        return 2;
    }
    char line[1024];
    if (!fgets(line, sizeof line, in) || strncmp(line, "t,q1,q2,q3,q4,q5,q6", 19) != 0) {
        fprintf(stderr, "error: %s: expected the header t,q1,q2,q3,q4,q5,q6\n", argv[2]);
        return 2;
    }
    fprintf(out, "t,tau1,tau2,tau3,tau4,tau5,tau6,status\n");
    size_t row = 0;
    while (fgets(line, sizeof line, in)) {
        double t, q[6], tau[6];
        char *cursor = line, *end;
        t = strtod(cursor, &end);
        for (int i = 0; i < 6; i++) {
            if (*end != ',') {
                fprintf(stderr, "error: %s line %zu: expected 7 cells\n", argv[2], row + 2);
                return 2;
            }
            cursor = end + 1;
            q[i] = strtod(cursor, &end);
        }
        uint32_t status;
        if (row == 0) {
            SpaceArmResult started =
                space_arm_controller_start(controller, t, q, 6, tau, 6, &status, error, sizeof error);
            if (started != SPACE_ARM_RESULT_OK) {
                fprintf(stderr, "error: cannot start: %s\n", error);
                return 2;
            }
        } else {
            status = space_arm_controller_step(controller, t, q, 6, tau, 6);
        }
        fprintf(out, "%.17g", t);
        for (int i = 0; i < 6; i++) fprintf(out, ",%.17g", tau[i]);
        fprintf(out, ",%u\n", status);
        row++;
    }
    fclose(in);
    if (fclose(out) != 0) {
        fprintf(stderr, "error: cannot write %s\n", argv[3]);
        return 1;
    }
    space_arm_controller_destroy(controller);
    fprintf(stderr, "replayed %zu samples\n", row);
    return 0;
}
