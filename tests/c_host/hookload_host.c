/*
 * A minimal FMI 2.0 co-simulation host in C for the project's FMUs: it loads the binary of its
 * own platform from an unzipped FMU (binaries/linux64/<MODEL>.so, binaries/aarch64-linux/<MODEL>.so
 * or binaries/win64/<MODEL>.dll: built for x86-64 Linux, for ARM Linux or with MinGW-w64 for
 * Windows), instantiates it, sets the String parameters given (their bytes in hexadecimal, so
 * that any bytes can be passed), holds one Real input at a constant value, steps for a given
 * time and prints Real outputs.
 *
 * usage: hookload_host [--every-step] UNZIPPED_FMU MODEL GUID VR_INPUT|- VR_OUTPUT[,VR_OUTPUT...]
 *                      INPUT STEP STEPS [VR=HEX ...]
 *
 * Output: one line "output <time> <value>..." per second of simulated time and at the end (with
 * --every-step: after every step), 17 significant digits; the FMU's log messages, formatted as
 * the FMI standard says, on standard error.
 * Exit status: 0 on success, 1 when an FMI call fails, 2 for bad arguments or a library that
 * does not load.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h" /* fmpy's copy of the FMI 2.0 headers (fmpy/c-code) */
#include "host_log.h"
#include "host_platform.h"

#if defined(_WIN32)
#define PLATFORM_FOLDER "win64"
#elif defined(__aarch64__)
#define PLATFORM_FOLDER "aarch64-linux"
#else
#define PLATFORM_FOLDER "linux64"
#endif

static int check(fmi2Status status, const char *call)
{
    if (status > fmi2Warning) {
        fprintf(stderr, "error: %s returned %s\n", call, STATUS[status]);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    HostArguments arguments;
    if (!parse_host_arguments(argc, argv, "GUID", &arguments)) {
        return 2;
    }
    const char *folder = arguments.folder, *model = arguments.model, *guid = arguments.token;
    int has_input = arguments.has_input;
    fmi2ValueReference input_reference = arguments.input_reference;
    fmi2Real input = arguments.input, step = arguments.step;
    long steps = arguments.steps;
    const unsigned int *output_references = arguments.output_references;
    size_t output_count = arguments.output_count;

    char library_path[4096 + 64], resources[4096 + 16];
    snprintf(library_path, sizeof library_path, "%s/binaries/" PLATFORM_FOLDER "/%s" LIBRARY_SUFFIX, folder, model);
    snprintf(resources, sizeof resources, "file://%s/resources", folder);
    void *library = load_library(library_path);
    if (!library) {
        return 2;
    }
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)symbol(library, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)symbol(library, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)symbol(library, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = (fmi2ExitInitializationModeTYPE *)symbol(library, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)symbol(library, "fmi2SetReal");
    fmi2SetStringTYPE *set_string = (fmi2SetStringTYPE *)symbol(library, "fmi2SetString");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)symbol(library, "fmi2GetReal");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)symbol(library, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)symbol(library, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)symbol(library, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
    fmi2Component instance = instantiate(model, fmi2CoSimulation, guid, resources, &callbacks, 0, 1);
    if (!instance) {
        fprintf(stderr, "error: fmi2Instantiate returned NULL\n");
        return 1;
    }
    int failed = check(setup(instance, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
              || check(enter(instance), "fmi2EnterInitializationMode");
    for (int i = arguments.first_string; !failed && i < arguments.argc; i++) {
        unsigned int reference;
        char *value;
        if (!parse_string_parameter(arguments.argv[i], &reference, &value)) {
            fprintf(stderr, "error: String parameter '%s' is not VR=HEX\n", arguments.argv[i]);
            return 2;
        }
        fmi2String text = value;
        failed = check(set_string(instance, &reference, 1, &text), "fmi2SetString");
        free(value);
    }
    if (!failed && has_input) {
        failed = check(set_real(instance, &input_reference, 1, &input), "fmi2SetReal");
    }
    failed = failed || check(leave(instance), "fmi2ExitInitializationMode");
    fmi2Real output[MAX_OUTPUTS];
    for (long k = 0; !failed && k < steps; k++) {
        failed = (has_input && check(set_real(instance, &input_reference, 1, &input), "fmi2SetReal"))
              || check(do_step(instance, k * step, step, 1), "fmi2DoStep")
              || check(get_real(instance, output_references, output_count, output), "fmi2GetReal");
        if (!failed) {
            print_outputs(&arguments, k, output);
        }
    }
    fflush(stdout);
    if (!failed) {
        failed = check(terminate(instance), "fmi2Terminate");
    }
    free_instance(instance);
    return failed;
}
