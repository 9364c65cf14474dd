/*
 * What the one-FMU C hosts (hookload_host.c for FMI 2.0, hookload_host3.c for FMI 3.0) share: the
 * shared library loaded and its functions found on Linux (dlopen) and Windows (LoadLibrary), and
 * their arguments parsed: value references "VR[,VR...]" and String parameters "VR=HEX" (their
 * bytes in hexadecimal, so that any bytes can be passed), and the command line both take and the
 * output lines both print.  A value reference is an unsigned int, as fmi2ValueReference and
 * fmi3ValueReference are on every platform the hosts are built for.
 */
#ifndef HOOKLOAD_HOST_PLATFORM_H
#define HOOKLOAD_HOST_PLATFORM_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#include <windows.h>
#define LIBRARY_SUFFIX ".dll"
#else
#include <dlfcn.h>
#define LIBRARY_SUFFIX ".so"
#endif

enum { MAX_OUTPUTS = 32 };

/* The shared library at `path`, or NULL with the reason on standard error. */
static void *load_library(const char *path)
{
#if defined(_WIN32)
    HMODULE library = LoadLibraryA(path);
    if (!library) {
        fprintf(stderr, "error: LoadLibrary %s: error %lu\n", path, (unsigned long)GetLastError());
    }
    return (void *)library;
#else
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "error: dlopen %s: %s\n", path, dlerror());
    }
    return library;
#endif
}

static void *symbol(void *library, const char *name)
{
#if defined(_WIN32)
    void *found = (void *)GetProcAddress((HMODULE)library, name);
    if (!found) {
        fprintf(stderr, "error: %s not found: error %lu\n", name, (unsigned long)GetLastError());
        exit(2);
    }
#else
    void *found = dlsym(library, name);
    if (!found) {
        fprintf(stderr, "error: %s not found: %s\n", name, dlerror());
        exit(2);
    }
#endif
    return found;
}

/* The value references "VR[,VR...]" into `references`; their count, or 0 if malformed. */
static size_t parse_references(const char *argument, unsigned int references[MAX_OUTPUTS])
{
    size_t count = 0;
    const char *at = argument;
    while (count < MAX_OUTPUTS) {
        char *end;
        references[count++] = (unsigned int)strtoul(at, &end, 10);
        if (end == at || (*end != ',' && *end != '\0')) {
            return 0;
        }
        if (*end == '\0') {
            return count;
        }
        at = end + 1;
    }
    return 0;
}

/* A String parameter "VR=HEX": its value reference and its bytes; 0 if malformed. */
static int parse_string_parameter(const char *argument, unsigned int *reference, char **value)
{
    char *end;
    *reference = (unsigned int)strtoul(argument, &end, 10);
    if (end == argument || *end != '=' || strlen(end + 1) % 2 != 0) {
        return 0;
    }
    const char *hex = end + 1;
    size_t length = strlen(hex) / 2;
    *value = malloc(length + 1);
    if (!*value) {
        return 0;
    }
    for (size_t i = 0; i < length; i++) {
        unsigned int byte;
        if (sscanf(hex + 2 * i, "%2x", &byte) != 1) {
            free(*value);
            return 0;
        }
        (*value)[i] = (char)byte;
    }
    (*value)[length] = '\0';
    return 1;
}

/* The command line [--every-step] UNZIPPED_FMU MODEL TOKEN VR_INPUT|- VR_OUTPUT[,VR_OUTPUT...]
 * INPUT STEP STEPS [VR=HEX ...]: TOKEN is the FMU's GUID (FMI 2.0) or instantiation token (FMI 3.0);
 * the String parameters start at argv[first_string]. */
typedef struct {
    int every_step;
    const char *folder, *model, *token;
    int has_input;
    unsigned int input_reference;
    double input, step;
    long steps;
    unsigned int output_references[MAX_OUTPUTS];
    size_t output_count;
    int argc, first_string;
    char **argv;
} HostArguments;

/* Parse the command line into `arguments`; 0 (after the usage on standard error) if it is not one. */
static int parse_host_arguments(int argc, char **argv, const char *token_name, HostArguments *arguments)
{
    arguments->every_step = argc > 1 && strcmp(argv[1], "--every-step") == 0;
    if (arguments->every_step) {
        argv[1] = argv[0];
        argv++;
        argc--;
    }
    arguments->output_count = argc < 9 ? 0 : parse_references(argv[5], arguments->output_references);
    if (arguments->output_count == 0) {
        fprintf(stderr, "usage: %s [--every-step] UNZIPPED_FMU MODEL %s VR_INPUT|- VR_OUTPUT[,VR_OUTPUT...] INPUT "
                "STEP STEPS [VR=HEX ...]\n", argv[0], token_name);
        return 0;
    }
    arguments->folder = argv[1];
    arguments->model = argv[2];
    arguments->token = argv[3];
    arguments->has_input = strcmp(argv[4], "-") != 0;
    arguments->input_reference = (unsigned int)strtoul(argv[4], NULL, 10);
    arguments->input = strtod(argv[6], NULL);
    arguments->step = strtod(argv[7], NULL);
    arguments->steps = strtol(argv[8], NULL, 10);
    arguments->argc = argc;
    arguments->argv = argv;
    arguments->first_string = 9;
    return 1;
}

/* After step k (from 0) of `arguments`: "output <time> <value>..." once a simulated second, at the
 * end and, with --every-step, after every step, 17 significant digits. */
static void print_outputs(const HostArguments *arguments, long k, const double *output)
{
    long per_second = arguments->every_step ? 1 : arguments->step > 0 ? (long)(1.0 / arguments->step + 0.5) : 1;
    if ((k + 1) % per_second != 0 && k + 1 != arguments->steps) {
        return;
    }
    printf("output %.6f", (k + 1) * arguments->step);
    for (size_t i = 0; i < arguments->output_count; i++) {
        printf(" %.17g", output[i]);
    }
    printf("\n");
}

#endif
