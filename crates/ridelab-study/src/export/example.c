/* example.c: the exported ridelab controller on the measurements of a ridelab trace.
 *
 *     make                       # builds ./example against libridelab_controller.a
 *     ./example TRACE.csv [PARAMS]
 *
 * Reads the controller's parameter file (PARAMS, by default the one `make` was run beside),
 * then every row of TRACE.csv (the trace.csv of `ridelab simulate`): the columns that the
 * controller measures, found by name, go into one step each, and the commands of that step
 * are printed, one row per sample, in the shortest form that reads back to the same double
 * (trace.csv's u_cmd columns, bit for bit). The first line names the commands. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ridelab_controller.h"

#ifndef RIDELAB_PARAMS_FILE
#define RIDELAB_PARAMS_FILE "controller.params"
#endif

/* The whole file at `path` as a NUL-terminated string (NULL on error, reported). */
static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "%s: cannot open: %s\n", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, len = 0;
    char *text = malloc(cap);
    size_t n;
    while (text && (n = fread(text + len, 1, cap - len - 1, f)) > 0) {
        len += n;
        if (cap - len - 1 == 0) {
            char *grown = realloc(text, cap * 2);
            if (!grown) {
                free(text);
                text = NULL;
                break;
            }
            text = grown;
            cap *= 2;
        }
    }
    fclose(f);
    if (!text) {
        fprintf(stderr, "%s: out of memory\n", path);
        return NULL;
    }
    text[len] = '\0';
    return text;
}

/* The shortest "%.*g" form of x that reads back to the same bits. */
static void print_shortest(double x) {
    char buf[40];
    if (isnan(x)) {
        fputs("NaN", stdout);
        return;
    }
    for (int digits = 1; digits <= 17; digits++) {
        snprintf(buf, sizeof buf, "%.*g", digits, x);
        double back = strtod(buf, NULL);
        if (memcmp(&back, &x, sizeof x) == 0) {
            break;
        }
    }
    fputs(buf, stdout);
}

/* Field `index` of a CSV line (no quoting in a ridelab trace), parsed as a double. */
static int field(const char *line, size_t index, double *value) {
    const char *p = line;
    for (size_t i = 0; i < index; i++) {
        p = strchr(p, ',');
        if (!p) {
            return 0;
        }
        p++;
    }
    char *end;
    errno = 0;
    *value = strtod(p, &end);
    return end != p && (*end == ',' || *end == '\n' || *end == '\r' || *end == '\0');
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s TRACE.csv [PARAMS]\n", argv[0]);
        return 2;
    }
    const char *trace_path = argv[1];
    const char *params_path = argc == 3 ? argv[2] : RIDELAB_PARAMS_FILE;
    char message[256];

    char *text = read_file(params_path);
    if (!text) {
        return 2;
    }
    RidelabParams params;
    if (ridelab_params_parse(text, &params, message, sizeof message) != RIDELAB_OK) {
        fprintf(stderr, "%s: %s\n", params_path, message);
        free(text);
        return 2;
    }
    free(text);
    RidelabController *controller = NULL;
    if (ridelab_controller_new(&params, &controller, message, sizeof message) != RIDELAB_OK) {
        fprintf(stderr, "%s: %s\n", params_path, message);
        return 2;
    }
    size_t n_meas = ridelab_controller_measurement_count(controller);
    size_t n_cmd = ridelab_controller_command_count(controller);

    FILE *trace = fopen(trace_path, "r");
    if (!trace) {
        fprintf(stderr, "%s: cannot open: %s\n", trace_path, strerror(errno));
        ridelab_controller_free(controller);
        return 2;
    }
    char *line = NULL;
    size_t cap = 0;
    if (getline(&line, &cap, trace) < 0) {
        fprintf(stderr, "%s: empty file\n", trace_path);
        return 2;
    }
    /* the column of each measurement, by name */
    size_t column[8];
    for (size_t m = 0; m < n_meas; m++) {
        const char *name = ridelab_controller_measurement_name(controller, m);
        size_t len = strlen(name), index = 0;
        int found = 0;
        for (const char *p = line; p; index++) {
            const char *end = p + strcspn(p, ",\r\n");
            if ((size_t)(end - p) == len && strncmp(p, name, len) == 0) {
                column[m] = index;
                found = 1;
                break;
            }
            p = *end == ',' ? end + 1 : NULL;
        }
        if (!found) {
            fprintf(stderr, "%s: no column %s (a trace of the controller's car is expected)\n",
                    trace_path, name);
            return 2;
        }
    }
    for (size_t c = 0; c < n_cmd; c++) {
        printf("%s%s", c ? "," : "", ridelab_controller_command_name(controller, c));
    }
    printf("\n");

    double meas[8], cmd[2];
    size_t row = 1;
    while (getline(&line, &cap, trace) >= 0) {
        row++;
        if (line[0] == '\n' || line[0] == '\0') {
            continue;
        }
        for (size_t m = 0; m < n_meas; m++) {
            if (!field(line, column[m], &meas[m])) {
                fprintf(stderr, "%s: row %zu: %s is not a number\n", trace_path, row,
                        ridelab_controller_measurement_name(controller, m));
                return 2;
            }
        }
        if (ridelab_controller_step(controller, meas, n_meas, cmd, n_cmd) != RIDELAB_OK) {
            fprintf(stderr, "%s: row %zu: the step failed\n", trace_path, row);
            return 1;
        }
        for (size_t c = 0; c < n_cmd; c++) {
            if (c) {
                putchar(',');
            }
            print_shortest(cmd[c]);
        }
        putchar('\n');
    }
    free(line);
    fclose(trace);
    ridelab_controller_free(controller);
    return 0;
}
