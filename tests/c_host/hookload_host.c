/*
 * A minimal FMI 2.0 co-simulation host in C for HookLoad.fmu: it loads
 * binaries/linux64/HookLoad.so of an unzipped FMU with dlopen, instantiates it, holds the
 * input block_velocity at a constant value, steps for a given time and prints hook_load.
 *
 * usage: hookload_host UNZIPPED_FMU GUID VR_BLOCK_VELOCITY VR_HOOK_LOAD BLOCK_VELOCITY STEP STEPS
 *
 * Output: one line "hook_load <time> <value>" per second of simulated time and at the end.
 * Exit status: 0 on success, 1 when an FMI call fails, 2 for bad arguments or a library that
 * does not load.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_api.h" /* fmu_src/fmi_shim: the FMI 2.0 types shared with the front library */

static const char *STATUS[] = {"ok", "warning", "discard", "error", "fatal", "pending"};

static void log_message(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    (void)environment;
    (void)category;
    char text[2048];
    va_list arguments;
    va_start(arguments, message);
    vsnprintf(text, sizeof text, message ? message : "", arguments);
    va_end(arguments);
    fprintf(stderr, "[%s] %s: %s\n", status <= fmi2Pending ? STATUS[status] : "?", instance ? instance : "", text);
}

static void *symbol(void *library, const char *name)
{
    void *found = dlsym(library, name);
    if (!found) {
        fprintf(stderr, "error: %s not found: %s\n", name, dlerror());
        exit(2);
    }
    return found;
}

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
    if (argc != 8) {
        fprintf(stderr, "usage: %s UNZIPPED_FMU GUID VR_BLOCK_VELOCITY VR_HOOK_LOAD BLOCK_VELOCITY STEP STEPS\n",
                argv[0]);
        return 2;
    }
    const char *folder = argv[1];
    const char *guid = argv[2];
    fmi2ValueReference velocity_reference = (fmi2ValueReference)strtoul(argv[3], NULL, 10);
    fmi2ValueReference load_reference = (fmi2ValueReference)strtoul(argv[4], NULL, 10);
    fmi2Real velocity = strtod(argv[5], NULL);
    fmi2Real step = strtod(argv[6], NULL);
    long steps = strtol(argv[7], NULL, 10);

    char library_path[4096], resources[4096 + 16];
    snprintf(library_path, sizeof library_path, "%s/binaries/linux64/HookLoad.so", folder);
    snprintf(resources, sizeof resources, "file://%s/resources", folder);
    void *library = dlopen(library_path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "error: dlopen %s: %s\n", library_path, dlerror());
        return 2;
    }
    fmi2Instantiate_fn instantiate = (fmi2Instantiate_fn)symbol(library, "fmi2Instantiate");
    fmi2SetupExperiment_fn setup = (fmi2SetupExperiment_fn)symbol(library, "fmi2SetupExperiment");
    fmi2EnterInitializationMode_fn enter = (fmi2EnterInitializationMode_fn)symbol(library, "fmi2EnterInitializationMode");
    fmi2ExitInitializationMode_fn leave = (fmi2ExitInitializationMode_fn)symbol(library, "fmi2ExitInitializationMode");
    fmi2SetReal_fn set_real = (fmi2SetReal_fn)symbol(library, "fmi2SetReal");
    fmi2GetReal_fn get_real = (fmi2GetReal_fn)symbol(library, "fmi2GetReal");
    fmi2DoStep_fn do_step = (fmi2DoStep_fn)symbol(library, "fmi2DoStep");
    fmi2Terminate_fn terminate = (fmi2Terminate_fn)symbol(library, "fmi2Terminate");
    fmi2FreeInstance_fn free_instance = (fmi2FreeInstance_fn)symbol(library, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
    fmi2Component hookload = instantiate("hookload", fmi2CoSimulation, guid, resources, &callbacks, 0, 0);
    if (!hookload) {
        fprintf(stderr, "error: fmi2Instantiate returned NULL\n");
        return 1;
    }
    int failed = check(setup(hookload, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
              || check(enter(hookload), "fmi2EnterInitializationMode")
              || check(set_real(hookload, &velocity_reference, 1, &velocity), "fmi2SetReal")
              || check(leave(hookload), "fmi2ExitInitializationMode");
    fmi2Real load = 0.0;
    long per_second = step > 0 ? (long)(1.0 / step + 0.5) : 1;
    for (long k = 0; !failed && k < steps; k++) {
        failed = check(set_real(hookload, &velocity_reference, 1, &velocity), "fmi2SetReal")
              || check(do_step(hookload, k * step, step, 1), "fmi2DoStep")
              || check(get_real(hookload, &load_reference, 1, &load), "fmi2GetReal");
        if (!failed && ((k + 1) % per_second == 0 || k + 1 == steps)) {
            printf("hook_load %.6f %.17g\n", (k + 1) * step, load);
        }
    }
    fflush(stdout);
    if (!failed) {
        failed = check(terminate(hookload), "fmi2Terminate");
    }
    free_instance(hookload);
    return failed;
}
