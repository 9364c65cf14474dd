/*
 * Runs an SSP package in libcosim's C library (libcosimc, the one shipped in the libcosimpy
 * wheel) and prints Real outputs of one component after every step: a C process that needs
 * no Python.  Build by linking against the wheel's library, for example:
 *
 *   cc -std=c11 -o libcosim_host libcosim_host.c -L "$DIR" -l:libcosimc.so -Wl,-rpath,"$DIR"
 *
 * with DIR = <site-packages>/libcosimpy/libcosimc.
 *
 * usage: libcosim_host PACKAGE.ssp STEPS INSTANCE VR [VR ...]
 *
 * The package's own step (its OSP fixed-step algorithm annotation) is taken.  Output: one line
 * per step, the values of the value references VR of component INSTANCE after the step,
 * separated by spaces.  Exit status: 0 on success, 1 when a libcosim call fails (the call and
 * libcosim's message on standard error), 2 for bad arguments.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The libcosimc functions used, declared as libcosimpy's ctypes bindings declare them. */
struct cosim_execution;
struct cosim_observer;

enum { NAME_SIZE = 1024, WARNING = 3 };

struct slave_info {
    char name[NAME_SIZE];
    int index;
};

const char *cosim_last_error_message(void);
void cosim_log_set_output_level(int level);
struct cosim_execution *cosim_ssp_execution_create(const char *ssp_path, bool start_time_defined,
                                                   int64_t start_time);
int cosim_execution_destroy(struct cosim_execution *execution);
int cosim_execution_get_num_slaves(struct cosim_execution *execution);
int cosim_execution_get_slave_infos(struct cosim_execution *execution, struct slave_info *infos, size_t count);
struct cosim_observer *cosim_last_value_observer_create(void);
int cosim_observer_destroy(struct cosim_observer *observer);
int cosim_execution_add_observer(struct cosim_execution *execution, struct cosim_observer *observer);
int cosim_execution_step(struct cosim_execution *execution, int64_t steps);
int cosim_observer_slave_get_real(struct cosim_observer *observer, int slave, const uint32_t *references,
                                  size_t count, double *values);

static int failed(const char *call)
{
    const char *message = cosim_last_error_message();
    fprintf(stderr, "error: %s failed: %s\n", call, message ? message : "");
    return 1;
}

static int usage(const char *problem)
{
    fprintf(stderr, "error: %s\nusage: libcosim_host PACKAGE.ssp STEPS INSTANCE VR [VR ...]\n", problem);
    return 2;
}

/* The index of the component named instance, or -1 (and a message) if libcosim fails or it is missing. */
static int slave_index(struct cosim_execution *execution, const char *instance)
{
    int count = cosim_execution_get_num_slaves(execution);
    if (count < 0) {
        failed("cosim_execution_get_num_slaves");
        return -1;
    }
    struct slave_info *infos = calloc(count ? (size_t)count : 1, sizeof *infos);
    if (!infos) {
        fputs("error: out of memory\n", stderr);
        return -1;
    }
    int index = -1;
    if (cosim_execution_get_slave_infos(execution, infos, (size_t)count) != 0) {
        failed("cosim_execution_get_slave_infos");
    } else {
        for (int i = 0; i < count && index < 0; ++i) {
            if (strncmp(infos[i].name, instance, NAME_SIZE) == 0) {
                index = infos[i].index;
            }
        }
        if (index < 0) {
            fputs("error: the package has no component of the instance name given\n", stderr);
        }
    }
    free(infos);
    return index;
}

static int run(struct cosim_execution *execution, struct cosim_observer *observer, long steps,
               const char *instance, const uint32_t *references, size_t count, double *values)
{
    if (cosim_execution_add_observer(execution, observer) != 0) {
        return failed("cosim_execution_add_observer");
    }
    int slave = slave_index(execution, instance);
    if (slave < 0) {
        return 1;
    }
    for (long k = 0; k < steps; ++k) {
        if (cosim_execution_step(execution, 1) != 0) {
            return failed("cosim_execution_step");
        }
        if (cosim_observer_slave_get_real(observer, slave, references, count, values) != 0) {
            return failed("cosim_observer_slave_get_real");
        }
        for (size_t i = 0; i < count; ++i) {
            printf("%s%.17g", i ? " " : "", values[i]);
        }
        putchar('\n');
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        return usage("too few arguments");
    }
    char *end;
    long steps = strtol(argv[2], &end, 10);
    if (*argv[2] == '\0' || *end != '\0' || steps < 0) {
        return usage("STEPS is not a whole number >= 0");
    }
    size_t count = (size_t)(argc - 4);
    uint32_t *references = calloc(count, sizeof *references);
    double *values = calloc(count, sizeof *values);
    if (!references || !values) {
        fputs("error: out of memory\n", stderr);
        return 1;
    }
    for (size_t i = 0; i < count; ++i) {
        const char *text = argv[4 + i];
        unsigned long reference = strtoul(text, &end, 10);
        if (*text < '0' || *text > '9' || *end != '\0' || reference > UINT32_MAX) {
            free(references);
            free(values);
            return usage("a value reference VR is not a whole number of 32 bits");
        }
        references[i] = (uint32_t)reference;
    }

    cosim_log_set_output_level(WARNING);
    int status;
    struct cosim_execution *execution = cosim_ssp_execution_create(argv[1], false, 0);
    if (!execution) {
        status = failed("cosim_ssp_execution_create");
    } else {
        struct cosim_observer *observer = cosim_last_value_observer_create();
        if (!observer) {
            status = failed("cosim_last_value_observer_create");
        } else {
            status = run(execution, observer, steps, argv[3], references, count, values);
        }
        if (cosim_execution_destroy(execution) != 0 && status == 0) {
            status = failed("cosim_execution_destroy");
        }
        if (observer && cosim_observer_destroy(observer) != 0 && status == 0) {
            status = failed("cosim_observer_destroy");
        }
    }
    free(references);
    free(values);
    return status;
}
