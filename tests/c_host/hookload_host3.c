/*
 * The FMI 3.0 twin of hookload_host.c: a minimal co-simulation host for the project's FMI 3.0
 * FMUs.  It loads the binary of its own platform from an unzipped FMU
 * (binaries/x86_64-linux/<MODEL>.so, binaries/aarch64-linux/<MODEL>.so or
 * binaries/x86_64-windows/<MODEL>.dll), instantiates it for co-simulation without event mode,
 * sets the String parameters given, holds one Float64 input at a constant value, steps for a
 * given time and prints Float64 outputs.
 *
 * usage: hookload_host3 [--every-step] UNZIPPED_FMU MODEL TOKEN VR_INPUT|- VR_OUTPUT[,VR_OUTPUT...]
 *                       INPUT STEP STEPS [VR=HEX ...]
 *
 * Output: as hookload_host's; the FMU's log messages ("[status] MODEL: text") on standard error.
 * Exit status: 0 on success, 1 when an FMI call fails, 2 for bad arguments or a library that
 * does not load.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h" /* fmpy's copy of the FMI 3.0 headers (fmpy/c-code) */
#include "host_platform.h"

#if defined(_WIN32)
#define PLATFORM_FOLDER "x86_64-windows"
#elif defined(__aarch64__)
#define PLATFORM_FOLDER "aarch64-linux"
#else
#define PLATFORM_FOLDER "x86_64-linux"
#endif

static const char *STATUS[] = {"ok", "warning", "discard", "error", "fatal"};

/* The FMI 3.0 logger: the text as given (FMI 3.0 passes no format); the environment is the
 * model's name. */
static void log_message(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                        fmi3String message)
{
    (void)category;
    fprintf(stderr, "[%s] %s: %s\n", status <= fmi3Fatal ? STATUS[status] : "?", (const char *)environment,
            message ? message : "");
}

static int check(fmi3Status status, const char *call)
{
    if (status > fmi3Warning) {
        fprintf(stderr, "error: %s returned %s\n", call, status <= fmi3Fatal ? STATUS[status] : "?");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    HostArguments arguments;
    if (!parse_host_arguments(argc, argv, "TOKEN", &arguments)) {
        return 2;
    }
    const char *folder = arguments.folder, *model = arguments.model, *token = arguments.token;
    int has_input = arguments.has_input;
    fmi3ValueReference input_reference = arguments.input_reference;
    fmi3Float64 input = arguments.input, step = arguments.step;
    long steps = arguments.steps;
    const unsigned int *output_references = arguments.output_references;
    size_t output_count = arguments.output_count;

    char library_path[4096 + 64], resources[4096 + 16];
    snprintf(library_path, sizeof library_path, "%s/binaries/" PLATFORM_FOLDER "/%s" LIBRARY_SUFFIX, folder, model);
    snprintf(resources, sizeof resources, "%s/resources/", folder);
    void *library = load_library(library_path);
    if (!library) {
        return 2;
    }
    fmi3InstantiateCoSimulationTYPE *instantiate =
        (fmi3InstantiateCoSimulationTYPE *)symbol(library, "fmi3InstantiateCoSimulation");
    fmi3EnterInitializationModeTYPE *enter = (fmi3EnterInitializationModeTYPE *)symbol(library, "fmi3EnterInitializationMode");
    fmi3ExitInitializationModeTYPE *leave = (fmi3ExitInitializationModeTYPE *)symbol(library, "fmi3ExitInitializationMode");
    fmi3SetFloat64TYPE *set_float64 = (fmi3SetFloat64TYPE *)symbol(library, "fmi3SetFloat64");
    fmi3SetStringTYPE *set_string = (fmi3SetStringTYPE *)symbol(library, "fmi3SetString");
    fmi3GetFloat64TYPE *get_float64 = (fmi3GetFloat64TYPE *)symbol(library, "fmi3GetFloat64");
    fmi3DoStepTYPE *do_step = (fmi3DoStepTYPE *)symbol(library, "fmi3DoStep");
    fmi3TerminateTYPE *terminate = (fmi3TerminateTYPE *)symbol(library, "fmi3Terminate");
    fmi3FreeInstanceTYPE *free_instance = (fmi3FreeInstanceTYPE *)symbol(library, "fmi3FreeInstance");

    fmi3Instance instance = instantiate(model, token, resources, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0,
                                        (fmi3InstanceEnvironment)model, log_message, NULL);
    if (!instance) {
        fprintf(stderr, "error: fmi3InstantiateCoSimulation returned NULL\n");
        return 1;
    }
    int failed = check(enter(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    for (int i = arguments.first_string; !failed && i < arguments.argc; i++) {
        unsigned int reference;
        char *value;
        if (!parse_string_parameter(arguments.argv[i], &reference, &value)) {
            fprintf(stderr, "error: String parameter '%s' is not VR=HEX\n", arguments.argv[i]);
            return 2;
        }
        fmi3String text = value;
        failed = check(set_string(instance, &reference, 1, &text, 1), "fmi3SetString");
        free(value);
    }
    if (!failed && has_input) {
        failed = check(set_float64(instance, &input_reference, 1, &input, 1), "fmi3SetFloat64");
    }
    failed = failed || check(leave(instance), "fmi3ExitInitializationMode");
    fmi3Float64 output[MAX_OUTPUTS];
    for (long k = 0; !failed && k < steps; k++) {
        fmi3Boolean event_needed, terminate_requested, early_return;
        fmi3Float64 reached;
        failed = (has_input && check(set_float64(instance, &input_reference, 1, &input, 1), "fmi3SetFloat64"))
              || check(do_step(instance, k * step, step, fmi3True, &event_needed, &terminate_requested, &early_return,
                               &reached), "fmi3DoStep")
              || check(get_float64(instance, output_references, output_count, output, output_count), "fmi3GetFloat64");
        if (!failed) {
            print_outputs(&arguments, k, output);
        }
    }
    fflush(stdout);
    if (!failed) {
        failed = check(terminate(instance), "fmi3Terminate");
    }
    free_instance(instance);
    return failed;
}
