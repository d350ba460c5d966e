/*
 * Replays recorded joint angles through the controller's C ABI, as a C flight-software loop
 * would step it: one call per sample, no allocation in the loop.
 *
 *   replay SCENARIO.toml INPUT OUTPUT.csv
 *
 * INPUT is a run folder (a pair's, with the plant's telemetry.csv, or a launch folder of one pair
 * whose telemetry is pair0/telemetry.csv), or a CSV file: a telemetry.csv, whose t_s and
 * q1_rad..q6_rad columns are read by name, or a replay input with the header t,q1,...,q6 (s, rad),
 * like `controller replay --input`. OUTPUT.csv gets t,tau1,...,tau6,status with every double
 * printed with 17 significant digits, so it parses back to the same bits. The first row starts the
 * law, every later row steps it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "space_arm_controller.h"

/* Long enough for a telemetry row (35 doubles of at most 24 characters). */
#define LINE_MAX_LEN 4096
#define COLUMNS 7 /* t and q1..q6 */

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

static int is_folder(const char *path) {
    struct stat s;
    return stat(path, &s) == 0 && S_ISDIR(s.st_mode);
}

/* Opens INPUT: the file itself, or a run folder's telemetry.csv. */
static FILE *open_input(const char *input, char *path, size_t capacity) {
    if (!is_folder(input)) {
        snprintf(path, capacity, "%s", input);
        return fopen(path, "r");
    }
    snprintf(path, capacity, "%s/telemetry.csv", input);
    FILE *f = fopen(path, "r");
    if (f) return f;
    snprintf(path, capacity, "%s/pair0/telemetry.csv", input);
    return fopen(path, "r");
}

/* Finds, in the header line, the column of t and of q1..q6 (a replay input's names or the
 * plant's telemetry names). Returns 0 when one is missing. */
static int find_columns(char *header, int column[COLUMNS], int *width) {
    static const char *replay_names[COLUMNS] = {"t", "q1", "q2", "q3", "q4", "q5", "q6"};
    static const char *telemetry_names[COLUMNS] = {"t_s", "q1_rad", "q2_rad", "q3_rad", "q4_rad", "q5_rad", "q6_rad"};
    for (int j = 0; j < COLUMNS; j++) column[j] = -1;
    header[strcspn(header, "\r\n")] = '\0';
    int index = 0;
    for (char *name = strtok(header, ","); name; name = strtok(NULL, ","), index++) {
        for (int j = 0; j < COLUMNS; j++) {
            if (strcmp(name, replay_names[j]) == 0 || strcmp(name, telemetry_names[j]) == 0) column[j] = index;
        }
    }
    *width = index;
    for (int j = 0; j < COLUMNS; j++) {
        if (column[j] < 0) return 0;
    }
    return 1;
}

/* Reads the wanted cells of one row into value[]; returns 0 on a row of the wrong width. */
static int read_row(const char *line, const int column[COLUMNS], int width, double value[COLUMNS]) {
    const char *cursor = line;
    for (int index = 0; index < width; index++) {
        char *end;
        double cell = strtod(cursor, &end);
        for (int j = 0; j < COLUMNS; j++) {
            if (column[j] == index) value[j] = cell;
        }
        if (index + 1 < width) {
            if (*end != ',') return 0;
            cursor = end + 1;
        } else if (*end != '\0' && *end != '\n' && *end != '\r') {
            return 0;
        }
    }
    return 1;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s SCENARIO.toml INPUT OUTPUT.csv  (INPUT: a run folder or a CSV)\n", argv[0]);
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
    char input_path[4096];
    FILE *in = open_input(argv[2], input_path, sizeof input_path);
    if (!in) {
        fprintf(stderr, "error: cannot open %s (a run folder needs telemetry.csv or pair0/telemetry.csv)\n", argv[2]);
        return 2;
    }
    static char line[LINE_MAX_LEN];
    int column[COLUMNS], width = 0;
    if (!fgets(line, sizeof line, in) || !find_columns(line, column, &width)) {
        fprintf(stderr, "error: %s: expected the header t,q1,...,q6 or a telemetry header with t_s,q1_rad,...,q6_rad\n",
                input_path);
        return 2;
    }
    FILE *out = fopen(argv[3], "w");
    if (!out) {
        fprintf(stderr, "error: cannot open %s\n", argv[3]);
        return 2;
    }
    fprintf(out, "t,tau1,tau2,tau3,tau4,tau5,tau6,status\n");
    size_t row = 0;
    while (fgets(line, sizeof line, in)) {
        double value[COLUMNS], tau[6];
        if (!read_row(line, column, width, value)) {
            fprintf(stderr, "error: %s line %zu: expected %d numbers\n", input_path, row + 2, width);
            return 2;
        }
        const double t = value[0], *q = value + 1;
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
    fprintf(stderr, "replayed %zu samples from %s\n", row, input_path);
    return 0;
}
