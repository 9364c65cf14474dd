/*
 * The FMI 2.0 co-simulation functions of a native FMU (see cosimulation.h): one instance is an
 * hl_instance, its variables indexed by value reference.  Messages to the host's logger pass
 * the text as an argument of the format "%s" (the logger takes a printf format, FMI 2.0,
 * section 2.1.5), so that user text is never read as a format.
 */
#include "cosimulation.h"
#include "parameter_check.h"
#include "start_values.h"
#include "text.h"

#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED, FAILED };

/* Communication points are taken on a grid of 1 ns, the clock resolution of libcosim, so that
 * importers that count time differently (k * h, t += h, integer nanoseconds) step the FMU
 * through bit-identical times and step sizes (fmu_base/slave.py, communication_interval). */
static const double TIME_RESOLUTION_S = 1e-9;
/* The serialised state's format and version; the last character counts the versions. */
static const char STATE_MAGIC[8] = {'H', 'L', 'S', 'T', 'A', 'T', 'E', '3'};
#if defined(HL_FMI3_FRONT)
/* Behind the FMI 3.0 front (cosimulation3.c) messages name the FMI 3.0 function the host called
 * and the FMI 3.0 types of the variables. */
#define HL_CALL(fmi2_name, fmi3_name) fmi3_name
static const char *TYPE_NAMES[] = {"Float64", "Int32", "Boolean", "String"};
enum { RESOURCES_AS_URI = 0 };      /* FMI 3.0 gives the resources as a path */
#else
#define HL_CALL(fmi2_name, fmi3_name) fmi2_name
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};
enum { RESOURCES_AS_URI = 1 };      /* FMI 2.0 gives the resources as a URI */
#endif

typedef struct {
    int mode;
    double experiment_start;
    double time;
    double real[HL_VARIABLE_COUNT];
    char *string[HL_VARIABLE_COUNT];
    size_t model_size;              /* the model's own state (hl_model_save_state), if started */
    unsigned char *model_bytes;
} hl_state;

/* The live instances (see cosimulation.h): a list guarded by a spin lock, as instances are made
 * and freed rarely and the FMU must build for every platform without a thread library. */
static atomic_flag live_lock = ATOMIC_FLAG_INIT;
static const void **live;
static size_t live_count, live_capacity;

static void lock_live(void)
{
    while (atomic_flag_test_and_set_explicit(&live_lock, memory_order_acquire)) {
    }
}

static void unlock_live(void)
{
    atomic_flag_clear_explicit(&live_lock, memory_order_release);
}

int hl_live_add(const void *instance)
{
    lock_live();
    if (live_count == live_capacity) {
        size_t capacity = live_capacity ? 2 * live_capacity : 16;
        const void **grown = realloc(live, capacity * sizeof *grown);
        if (!grown) {
            unlock_live();
            return -1;
        }
        live = grown;
        live_capacity = capacity;
    }
    live[live_count++] = instance;
    unlock_live();
    return 0;
}

int hl_live_remove(const void *instance)
{
    int found = 0;
    lock_live();
    for (size_t i = 0; i < live_count && !found; i++) {
        if (live[i] == instance) {
            live[i] = live[--live_count];
            found = 1;
        }
    }
    unlock_live();
    return found;
}

static char *copy_text(const char *text)
{
    size_t size = strlen(text) + 1;
    char *copy = malloc(size);
    if (copy) {
        memcpy(copy, text, size);
    }
    return copy;
}

static void log_text(const hl_instance *instance, fmi2Status status, const char *message)
{
    if (instance->logger) {
        instance->logger(instance->environment, instance->name, status,
                         status == fmi2Error ? "logStatusError" : "logAll", "%s", message ? message : "out of memory");
    }
}

/* Log an error message (allocated with malloc, freed here) and mark the instance failed. */
static fmi2Status fail(hl_instance *instance, char *message)
{
    log_text(instance, fmi2Error, message);
    free(message);
    instance->mode = FAILED;
    return fmi2Error;
}

/* Log an error that leaves the instance usable. */
static fmi2Status refuse(hl_instance *instance, char *message)
{
    log_text(instance, fmi2Error, message);
    free(message);
    return fmi2Error;
}

/* The parameter check shared with the pythonfmu build (parameter_check.c); NULL if the value is
 * accepted, else the message allocated with malloc. */
static char *parameter_problem(const hl_variable *variable, double value)
{
    size_t length = hl_parameter_problem(variable->name, variable->type == HL_INTEGER, value, variable->has_minimum,
                                         variable->minimum, variable->has_above, variable->above,
                                         variable->has_maximum, variable->maximum, variable->accepted, NULL, 0);
    char *message = length ? malloc(length + 1) : NULL;
    if (message) {
        hl_parameter_problem(variable->name, variable->type == HL_INTEGER, value, variable->has_minimum,
                             variable->minimum, variable->has_above, variable->above, variable->has_maximum,
                             variable->maximum, variable->accepted, message, length + 1);
    }
    return message;
}

/* The message of a start-value file that cannot be a String parameter's value, where the host
 * left the parameter at its start value (it set none of its own); NULL where there is none. */
static char *start_file_problem(const hl_instance *instance)
{
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        if (instance->start_problem[i] && strcmp(instance->string[i], HL_VARIABLES[i].start_string) == 0) {
            return hl_format("parameter '%s': its start-value file %s cannot be its value: %s; %s",
                             HL_VARIABLES[i].name, instance->start_file[i], instance->start_problem[i],
                             HL_START_VALUE_ACCEPTED);
        }
    }
    return NULL;
}

/* `problem` (freed here) with the start-value file named of each String parameter it names whose
 * value is that file's text; NULL if out of memory. */
static char *with_start_files(const hl_instance *instance, char *problem)
{
    for (size_t i = 0; i < HL_VARIABLE_COUNT && problem; i++) {
        char *quoted = hl_format("'%s'", HL_VARIABLES[i].name);
        int named = quoted && strstr(problem, quoted);
        free(quoted);
        if (named && instance->start_text[i] && strcmp(instance->string[i], instance->start_text[i]) == 0) {
            char *longer = hl_format("%s (the value of '%s' is the start-value file %s)", problem, HL_VARIABLES[i].name,
                                     instance->start_file[i]);
            free(problem);
            problem = longer;
        }
    }
    return problem;
}

/* Check every parameter in table order, then let the model make its set-up; 0 or -1 (logged). */
static int start_model(hl_instance *instance)
{
    char *problem = start_file_problem(instance);
    for (size_t i = 0; i < HL_VARIABLE_COUNT && !problem; i++) {
        if (HL_VARIABLES[i].causality == HL_PARAMETER
            && (HL_VARIABLES[i].type == HL_REAL || HL_VARIABLES[i].type == HL_INTEGER)) {
            problem = parameter_problem(&HL_VARIABLES[i], instance->real[i]);
        }
    }
    if (!problem && hl_model_start(instance, &problem) == 0) {
        return 0;
    }
    problem = problem ? with_start_files(instance, problem) : NULL;
    fail(instance, hl_format("%s '%s': %s", HL_MODEL_NAME, instance->name, problem ? problem : "out of memory"));
    free(problem);
    return -1;
}

/* fmi2OK, or fmi2Error (logged, the instance failed) where an output is not a finite number at
 * `time`: an input or parameter beyond what the model computes (a block velocity of 1e308 m/s)
 * must not give NaN with fmi2OK. */
static fmi2Status outputs_finite(hl_instance *instance, double time)
{
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        if (HL_VARIABLES[i].causality == HL_OUTPUT && HL_VARIABLES[i].type == HL_REAL && !isfinite(instance->real[i])) {
            char shown[32], at[32];
            hl_python_repr(instance->real[i], shown);
            hl_python_repr(time, at);
            return fail(instance, hl_format("%s '%s': output '%s' is %s at t = %s s: the inputs or parameters are "
                                            "beyond what the model computes", HL_MODEL_NAME, instance->name,
                                            HL_VARIABLES[i].name, shown, at));
        }
    }
    return fmi2OK;
}

/* False, with a log message, for an instance that can no longer be called. */
static int usable(hl_instance *instance, const char *function)
{
    if (!instance) {
        return 0;
    }
    if (instance->mode == FAILED) {
        refuse(instance, hl_format("%s refused: the instance failed in an earlier call and can only be freed",
                                        function));
        return 0;
    }
    return 1;
}

/* False, with a log message, unless every value reference names a variable of `type`. */
static int references_valid(hl_instance *instance, const char *function, const fmi2ValueReference vr[], size_t nvr,
                            hl_type type)
{
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= HL_VARIABLE_COUNT || HL_VARIABLES[vr[i]].type != type) {
            refuse(instance, hl_format("%s: value reference %u is not a %s variable of %s", function,
                                            (unsigned)vr[i], TYPE_NAMES[type], HL_MODEL_NAME));
            return 0;
        }
    }
    return 1;
}

/* False, with a log message, where the variable cannot be set in the instance's present mode. */
static int settable(hl_instance *instance, const char *function, const hl_variable *variable)
{
    if (variable->causality == HL_OUTPUT) {
        refuse(instance, hl_format("%s: '%s' is an output of %s and cannot be set", function, variable->name,
                                        HL_MODEL_NAME));
        return 0;
    }
    if (variable->causality == HL_PARAMETER && instance->mode != INSTANTIATED && instance->mode != INITIALIZATION) {
        refuse(instance, hl_format("%s: parameter '%s' can be set only before the end of initialisation",
                                        function, variable->name));
        return 0;
    }
    return 1;
}

/* Each String variable's start-value file in the resources (start_values.h), read once; 0, or -1
 * out of memory. */
static int read_start_values(hl_instance *instance, const char *resource_location)
{
    char *folder = hl_resource_folder(resource_location, RESOURCES_AS_URI);
    int status = 0;
    for (size_t i = 0; folder && i < HL_VARIABLE_COUNT && status == 0; i++) {
        if (HL_VARIABLES[i].type == HL_STRING) {
            status = hl_read_start_value(folder, HL_VARIABLES[i].name, &instance->start_file[i],
                                         &instance->start_text[i], &instance->start_problem[i]) < 0 ? -1 : 0;
        }
    }
    free(folder);
    return status;
}

static void set_start_values(hl_instance *instance)
{
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        instance->real[i] = HL_VARIABLES[i].type == HL_STRING ? 0.0 : HL_VARIABLES[i].start;
        free(instance->string[i]);
        const char *start = instance->start_text[i] ? instance->start_text[i] : HL_VARIABLES[i].start_string;
        instance->string[i] = HL_VARIABLES[i].type == HL_STRING ? copy_text(start) : NULL;
    }
    instance->mode = INSTANTIATED;
    instance->experiment_start = 0.0;
    instance->time = 0.0;
}

static void free_strings(char *string[HL_VARIABLE_COUNT])
{
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        free(string[i]);
        string[i] = NULL;
    }
}

static void free_start_values(hl_instance *instance)
{
    free_strings(instance->start_file);
    free_strings(instance->start_text);
    free_strings(instance->start_problem);
}

static void stop_model(hl_instance *instance)
{
    if (instance->model) {
        hl_model_stop(instance);
        instance->model = NULL;
    }
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)loggingOn;
    (void)nCategories;
    (void)categories;
    return usable(c, HL_CALL("fmi2SetDebugLogging", "fmi3SetDebugLogging")) ? fmi2OK : fmi2Error;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)visible;
    (void)loggingOn;
    hl_instance *instance = calloc(1, sizeof *instance);
    if (!instance) {
        return NULL;
    }
    instance->name = copy_text(instanceName ? instanceName : "");
    instance->logger = functions ? functions->logger : NULL;
    instance->environment = functions ? functions->componentEnvironment : NULL;
    char *problem = NULL;
    if (!instance->name) {
        problem = NULL;     /* out of memory, logged as such */
    } else if (fmuType != fmi2CoSimulation) {
        problem = hl_format("%s '%s': " HL_CALL("fmi2Instantiate", "fmi3InstantiateCoSimulation") " refused: %s is a "
                            "co-simulation FMU only", HL_MODEL_NAME,
                                 instance->name, HL_MODEL_NAME);
    } else if (!fmuGUID || strcmp(fmuGUID, HL_GUID) != 0) {
        problem = hl_format("%s '%s': " HL_CALL("fmi2Instantiate", "fmi3InstantiateCoSimulation") " refused: the GUID "
                            "'%s' is not this FMU's %s", HL_MODEL_NAME,
                                 instance->name, fmuGUID ? fmuGUID : "", HL_GUID);
    } else if (read_start_values(instance, fmuResourceLocation) == 0) {
        set_start_values(instance);
        int complete = 1;
        for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
            complete = complete && (HL_VARIABLES[i].type != HL_STRING || instance->string[i]);
        }
        if (complete && hl_live_add(instance) == 0) {
            return instance;
        }
    }
    log_text(instance, fmi2Error, problem);
    free(problem);
    free_strings(instance->string);
    free_start_values(instance);
    free(instance->name);
    free(instance);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c)
{
    hl_instance *instance = c;
    if (!instance || !hl_live_remove(instance)) {   /* NULL, or freed already */
        return;
    }
    stop_model(instance);
    free_strings(instance->string);
    free_start_values(instance);
    free(instance->name);
    free(instance);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetupExperiment", "fmi3EnterInitializationMode"))) {
        return fmi2Error;
    }
    instance->experiment_start = startTime;
    instance->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"))) {
        return fmi2Error;
    }
    instance->mode = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"))) {
        return fmi2Error;
    }
    stop_model(instance);
    if (start_model(instance) != 0) {
        return fmi2Error;
    }
    instance->mode = STEPPING;
    instance->time = instance->experiment_start;
    hl_model_outputs(instance, instance->experiment_start);
    return outputs_finite(instance, instance->experiment_start);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2Terminate", "fmi3Terminate"))) {
        return fmi2Error;
    }
    instance->mode = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2Reset", "fmi3Reset"))) {
        return fmi2Error;
    }
    stop_model(instance);
    set_start_values(instance);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2GetReal", "fmi3GetFloat64"))
        || !references_valid(instance, HL_CALL("fmi2GetReal", "fmi3GetFloat64"), vr, nvr, HL_REAL)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        value[i] = instance->real[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2GetString", "fmi3GetString"))
        || !references_valid(instance, HL_CALL("fmi2GetString", "fmi3GetString"), vr, nvr, HL_STRING)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        value[i] = instance->string[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetReal", "fmi3SetFloat64"))
        || !references_valid(instance, HL_CALL("fmi2SetReal", "fmi3SetFloat64"), vr, nvr, HL_REAL)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const hl_variable *variable = &HL_VARIABLES[vr[i]];
        if (!settable(instance, HL_CALL("fmi2SetReal", "fmi3SetFloat64"), variable)) {
            return fmi2Error;
        }
        if (variable->causality == HL_PARAMETER && !isfinite(value[i])) {
            char shown[32];
            hl_python_repr(value[i], shown);
            return refuse(instance, hl_format("fmi2SetReal: parameter '%s' = %s refused: not a finite number; "
                                              "accepted: a finite number%s%s", variable->name, shown,
                                              variable->unit[0] ? " in " : "", variable->unit));
        }
        if (variable->causality == HL_INPUT && !isfinite(value[i])) {
            char shown[32];
            hl_python_repr(value[i], shown);
            return fail(instance, hl_format("%s '%s': input '%s' = %s refused; accepted: a finite number%s%s",
                                                 HL_MODEL_NAME, instance->name, variable->name, shown,
                                                 variable->unit[0] ? " in " : "", variable->unit));
        }
        instance->real[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetString", "fmi3SetString"))
        || !references_valid(instance, HL_CALL("fmi2SetString", "fmi3SetString"), vr, nvr, HL_STRING)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        if (!settable(instance, HL_CALL("fmi2SetString", "fmi3SetString"), &HL_VARIABLES[vr[i]])) {
            return fmi2Error;
        }
        if (!value[i]) {
            return refuse(instance, hl_format(HL_CALL("fmi2SetString", "fmi3SetString") " refused: the value of value "
                                              "reference %u is a "
                                                   "null pointer", (unsigned)vr[i]));
        }
        char *copy = copy_text(value[i]);
        if (!copy) {
            return refuse(instance, NULL);
        }
        free(instance->string[vr[i]]);
        instance->string[vr[i]] = copy;
    }
    return fmi2OK;
}

/* fmi2Error, with a log message, for a function the model does not provide. */
static fmi2Status no_such(fmi2Component c, const char *function, const char *what)
{
    hl_instance *instance = c;
    if (!usable(instance, function)) {
        return fmi2Error;
    }
    return refuse(instance, hl_format("%s: %s %s", function, HL_MODEL_NAME, what));
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2GetInteger", "fmi3GetInt32"))
        || !references_valid(instance, HL_CALL("fmi2GetInteger", "fmi3GetInt32"), vr, nvr, HL_INTEGER)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        value[i] = (fmi2Integer)instance->real[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2GetBoolean", "fmi3GetBoolean"))
        || !references_valid(instance, HL_CALL("fmi2GetBoolean", "fmi3GetBoolean"), vr, nvr, HL_BOOLEAN)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        value[i] = instance->real[vr[i]] != 0.0 ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetInteger", "fmi3SetInt32"))
        || !references_valid(instance, HL_CALL("fmi2SetInteger", "fmi3SetInt32"), vr, nvr, HL_INTEGER)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        if (!settable(instance, HL_CALL("fmi2SetInteger", "fmi3SetInt32"), &HL_VARIABLES[vr[i]])) {
            return fmi2Error;
        }
        instance->real[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetBoolean", "fmi3SetBoolean"))
        || !references_valid(instance, HL_CALL("fmi2SetBoolean", "fmi3SetBoolean"), vr, nvr, HL_BOOLEAN)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        if (!settable(instance, HL_CALL("fmi2SetBoolean", "fmi3SetBoolean"), &HL_VARIABLES[vr[i]])) {
            return fmi2Error;
        }
        instance->real[vr[i]] = value[i] != fmi2False ? 1.0 : 0.0;
    }
    return fmi2OK;
}

/* The step [t, t + h] snapped to the 1 ns grid; 0, or -1 with the error's Python type and text.
 * A step that ends within half the resolution of where it starts (h >= 0 below the resolution,
 * such as the remainder an importer that sums its steps takes last) snaps to size 0. */
static int communication_interval(double current, double step, double *start, double *size, const char **kind,
                                  char **problem)
{
    char shown[32];   /* the step as Python prints it, made only for a message */
    *kind = "ValueError";
    if (!(step >= 0.0)) {
        hl_python_repr(step, shown);
        *problem = hl_format("communication step size must be >= 0 s, got %s", shown);
        return -1;
    }
    double ends[2] = {current / TIME_RESOLUTION_S, (current + step) / TIME_RESOLUTION_S};
    for (int i = 0; i < 2; i++) {
        if (!isfinite(ends[i])) {
            *kind = isnan(ends[i]) ? "ValueError" : "OverflowError";
            *problem = hl_format("cannot convert float %s to integer", isnan(ends[i]) ? "NaN" : "infinity");
            return -1;
        }
        ends[i] = nearbyint(ends[i]);   /* round half to even, as Python's round() */
    }
    *start = ends[0] * TIME_RESOLUTION_S;
    *size = (ends[1] - ends[0]) * TIME_RESOLUTION_S;
    return 0;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2DoStep", "fmi3DoStep"))) {
        return fmi2Error;
    }
    if (instance->mode == TERMINATED) {
        return refuse(instance, hl_format(HL_CALL("fmi2DoStep", "fmi3DoStep") ": %s '%s' is terminated ("
                                          HL_CALL("fmi2Terminate", "fmi3Terminate") " was called)",
                                          HL_MODEL_NAME, instance->name));
    }
    if (instance->mode != STEPPING) {
        return refuse(instance, hl_format(HL_CALL("fmi2DoStep", "fmi3DoStep") ": %s '%s' is not initialised (call "
                                          HL_CALL("fmi2ExitInitializationMode", "fmi3ExitInitializationMode") " "
                                               "first)", HL_MODEL_NAME, instance->name));
    }
    double start, size;
    const char *kind;
    char *problem = NULL;
    if (communication_interval(currentCommunicationPoint, communicationStepSize, &start, &size, &kind, &problem) != 0) {
        fmi2Status status = fail(instance, hl_format("%s '%s': step at t = %.6g s failed: %s: %s", HL_MODEL_NAME,
                                                          instance->name, currentCommunicationPoint, kind,
                                                          problem ? problem : "out of memory"));
        free(problem);
        return status;
    }
    if (nearbyint(start / TIME_RESOLUTION_S) < nearbyint(instance->time / TIME_RESOLUTION_S)) {
        char point[32], end[32];
        hl_python_repr(currentCommunicationPoint, point);
        hl_python_repr(instance->time, end);
        return refuse(instance, hl_format(HL_CALL("fmi2DoStep", "fmi3DoStep") ": %s '%s': communication point %s s is "
                                          "before the end of the "
                                          "last step, %s s; accepted: a point at or after it (or an FMU state set "
                                          "back)", HL_MODEL_NAME, instance->name, point, end));
    }
    if (size > 0.0) {     /* a step below the grid leaves the state, outputs and time as they are */
        hl_model_step(instance, start, size);
        instance->time = start + size;
        hl_model_outputs(instance, start + size);
    }
    return outputs_finite(instance, instance->time);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return no_such(c, "fmi2CancelStep", "steps synchronously: there is no step to cancel");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return no_such(c, "fmi2SetRealInputDerivatives", "does not interpolate inputs");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return no_such(c, "fmi2GetRealOutputDerivatives", "provides no output derivatives");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return no_such(c, "fmi2GetDirectionalDerivative", "provides no directional derivatives");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return no_such(c, "fmi2GetStatus", "steps synchronously: there is no pending status");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    hl_instance *instance = c;
    if (s != fmi2LastSuccessfulTime) {
        return no_such(c, HL_CALL("fmi2GetRealStatus", "fmi3GetFloat64"), "reports only fmi2LastSuccessfulTime");
    }
    if (!usable(instance, HL_CALL("fmi2GetRealStatus", "fmi3GetFloat64"))) {
        return fmi2Error;
    }
    *value = instance->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return no_such(c, "fmi2GetIntegerStatus", "has no Integer status");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s;
    (void)value;
    return no_such(c, "fmi2GetBooleanStatus", "has no Boolean status");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return no_such(c, "fmi2GetStringStatus", "has no String status");
}

/* FMU state: the mode, the times, every variable's value and the model's own state.  The
 * model's set-up is made again from the parameters when a state is restored (it is a function
 * of them alone), then its own state is read back. */

static hl_state *copy_state(const hl_state *from)
{
    hl_state *state = calloc(1, sizeof *state);
    if (!state) {
        return NULL;
    }
    *state = *from;
    state->model_bytes = NULL;
    int complete = 1;
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        state->string[i] = from->string[i] ? copy_text(from->string[i]) : NULL;
        complete = complete && (!from->string[i] || state->string[i]);
    }
    if (complete && from->model_size) {
        state->model_bytes = malloc(from->model_size);
        complete = state->model_bytes != NULL;
        if (complete) {
            memcpy(state->model_bytes, from->model_bytes, from->model_size);
        }
    }
    if (!complete) {
        free_strings(state->string);
        free(state->model_bytes);
        free(state);
        return NULL;
    }
    return state;
}

static void free_state(hl_state *state)
{
    if (state) {
        free_strings(state->string);
        free(state->model_bytes);
        free(state);
    }
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2GetFMUstate", "fmi3GetFMUState"))) {
        return fmi2Error;
    }
    hl_state now = {instance->mode, instance->experiment_start, instance->time, {0}, {0}, 0, NULL};
    memcpy(now.real, instance->real, sizeof now.real);
    memcpy(now.string, instance->string, sizeof now.string);
    hl_state *state = copy_state(&now);
    if (!state) {
        return refuse(instance, NULL);
    }
    if (instance->model) {
        state->model_size = hl_model_state_size(instance);
        state->model_bytes = malloc(state->model_size ? state->model_size : 1);
        if (!state->model_bytes) {
            free_state(state);
            return refuse(instance, NULL);
        }
        hl_model_save_state(instance, state->model_bytes);
    }
    free_state(*FMUstate);
    *FMUstate = state;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2SetFMUstate", "fmi3SetFMUState"))) {
        return fmi2Error;
    }
    if (!FMUstate) {
        return refuse(instance, hl_format(HL_CALL("fmi2SetFMUstate", "fmi3SetFMUState") ": no FMU state given"));
    }
    hl_state *copy = copy_state(FMUstate);
    if (!copy) {
        return refuse(instance, NULL);
    }
    stop_model(instance);
    free_strings(instance->string);
    instance->mode = copy->mode;
    instance->experiment_start = copy->experiment_start;
    instance->time = copy->time;
    memcpy(instance->real, copy->real, sizeof copy->real);
    memcpy(instance->string, copy->string, sizeof copy->string);
    size_t model_size = copy->model_size;
    unsigned char *model_bytes = copy->model_bytes;
    free(copy);
    int started = instance->mode == STEPPING || instance->mode == TERMINATED;
    if (started && start_model(instance) != 0) {
        free(model_bytes);
        return fmi2Error;
    }
    int restored = !started || hl_model_restore_state(instance, model_bytes, model_size) == 0;
    free(model_bytes);
    if (!restored) {
        return fail(instance, hl_format(HL_CALL("fmi2SetFMUstate", "fmi3SetFMUState") ": the saved state does not fit "
                                        "%s '%s' made from its "
                                             "parameters", HL_MODEL_NAME, instance->name));
    }
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)c;
    if (FMUstate) {
        free_state(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

/* Serialised state: STATE_MAGIC, the GUID's length (uint32) and bytes, the mode (int32), the
 * experiment start and time (double), then per variable its double or its string's length
 * (uint64) and bytes, then the model's own state's length (uint64) and bytes, and last the
 * FNV-1a 64-bit hash of every byte before it (uint64); numbers in the machine's byte order.
 * FNV-1a (Fowler, Noll & Vo; IETF draft-eastlake-fnv) changes with any single changed byte:
 * each step, h = (h XOR byte) * prime mod 2^64 with an odd prime, maps distinct h to distinct h. */

static uint64_t state_checksum(const fmi2Byte *bytes, size_t size)
{
    uint64_t hash = 14695981039346656037ULL;   /* FNV-1a 64-bit offset basis */
    for (size_t i = 0; i < size; i++) {
        hash ^= (unsigned char)bytes[i];
        hash *= 1099511628211ULL;              /* FNV 64-bit prime */
    }
    return hash;
}

static size_t serialized_size(const hl_state *state)
{
    size_t size = sizeof STATE_MAGIC + sizeof(uint32_t) + strlen(HL_GUID) + sizeof(int32_t) + 2 * sizeof(double);
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        size += HL_VARIABLES[i].type != HL_STRING ? sizeof(double) : sizeof(uint64_t) + strlen(state->string[i]);
    }
    return size + sizeof(uint64_t) + state->model_size + sizeof(uint64_t);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    if (!usable(c, HL_CALL("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"))) {
        return fmi2Error;
    }
    if (!FMUstate) {
        return refuse(c, hl_format(HL_CALL("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize")
                                   ": no FMU state given"));
    }
    *size = serialized_size(FMUstate);
    return fmi2OK;
}

static fmi2Byte *put(fmi2Byte *at, const void *data, size_t size)
{
    memcpy(at, data, size);
    return at + size;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    if (!usable(c, HL_CALL("fmi2SerializeFMUstate", "fmi3SerializeFMUState"))) {
        return fmi2Error;
    }
    const hl_state *state = FMUstate;
    if (!state || size < serialized_size(state)) {
        return refuse(c, hl_format(HL_CALL("fmi2SerializeFMUstate", "fmi3SerializeFMUState") ": %s",
                                   state ? "the buffer is smaller than "
                                           HL_CALL("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize")
                                         : "no FMU state given"));
    }
    uint32_t guid_length = (uint32_t)strlen(HL_GUID);
    int32_t mode = state->mode;
    fmi2Byte *at = put(serializedState, STATE_MAGIC, sizeof STATE_MAGIC);
    at = put(at, &guid_length, sizeof guid_length);
    at = put(at, HL_GUID, guid_length);
    at = put(at, &mode, sizeof mode);
    at = put(at, &state->experiment_start, sizeof(double));
    at = put(at, &state->time, sizeof(double));
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        if (HL_VARIABLES[i].type != HL_STRING) {
            at = put(at, &state->real[i], sizeof(double));
        } else {
            uint64_t length = strlen(state->string[i]);
            at = put(at, &length, sizeof length);
            at = put(at, state->string[i], (size_t)length);
        }
    }
    uint64_t model_size = state->model_size;
    at = put(at, &model_size, sizeof model_size);
    if (model_size) {
        at = put(at, state->model_bytes, state->model_size);
    }
    uint64_t checksum = state_checksum(serializedState, (size_t)(at - serializedState));
    put(at, &checksum, sizeof checksum);
    return fmi2OK;
}

/* Read `size` bytes at *at from a buffer ending at `end`; 0 if it is too short. */
static int take(const fmi2Byte **at, const fmi2Byte *end, void *data, size_t size)
{
    if ((size_t)(end - *at) < size) {
        return 0;
    }
    memcpy(data, *at, size);
    *at += size;
    return 1;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    hl_instance *instance = c;
    if (!usable(instance, HL_CALL("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"))) {
        return fmi2Error;
    }
    const char *reason = NULL;
    uint64_t checksum = 0;
    if (!serializedState || size < sizeof STATE_MAGIC + sizeof checksum) {
        reason = "too short for one";
    } else if (memcmp(serializedState, STATE_MAGIC, sizeof STATE_MAGIC) != 0) {
        reason = "of another format or version";
    } else {
        memcpy(&checksum, serializedState + size - sizeof checksum, sizeof checksum);
        if (checksum != state_checksum(serializedState, size - sizeof checksum)) {
            reason = "intact: their checksum does not match";
        }
    }
    if (reason) {
        return refuse(instance, hl_format(HL_CALL("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState")
                                          ": the %zu bytes are not a serialised state of this "
                                          "%s FMU (GUID %s): %s", size, HL_MODEL_NAME, HL_GUID, reason));
    }
    const fmi2Byte *at = serializedState + sizeof STATE_MAGIC, *end = serializedState + size - sizeof checksum;
    uint32_t guid_length = 0;
    int32_t mode = 0;
    hl_state *state = calloc(1, sizeof *state);
    int valid = state && take(&at, end, &guid_length, sizeof guid_length) && guid_length == strlen(HL_GUID)
             && (size_t)(end - at) >= guid_length && memcmp(at, HL_GUID, guid_length) == 0;
    if (valid) {
        at += guid_length;
        valid = take(&at, end, &mode, sizeof mode) && mode >= INSTANTIATED && mode <= TERMINATED
             && take(&at, end, &state->experiment_start, sizeof(double)) && take(&at, end, &state->time, sizeof(double));
        state->mode = mode;
    }
    for (size_t i = 0; valid && i < HL_VARIABLE_COUNT; i++) {
        if (HL_VARIABLES[i].type != HL_STRING) {
            valid = take(&at, end, &state->real[i], sizeof(double));
            continue;
        }
        uint64_t length = 0;
        valid = take(&at, end, &length, sizeof length) && length <= (uint64_t)(end - at)
             && (state->string[i] = malloc((size_t)length + 1)) != NULL;
        if (valid) {
            memcpy(state->string[i], at, (size_t)length);
            state->string[i][length] = '\0';
            at += length;
        }
    }
    uint64_t model_size = 0;
    valid = valid && take(&at, end, &model_size, sizeof model_size) && model_size == (uint64_t)(end - at);
    if (valid && model_size) {
        state->model_bytes = malloc((size_t)model_size);
        valid = state->model_bytes != NULL;
        if (valid) {
            memcpy(state->model_bytes, at, (size_t)model_size);
            state->model_size = (size_t)model_size;
            at += model_size;
        }
    }
    if (!valid || at != end) {
        free_state(state);
        return refuse(instance, hl_format(HL_CALL("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState")
                                          ": the %zu bytes are not a serialised state of "
                                          "this %s FMU (GUID %s): another FMU's, or sizes that do not add up",
                                          size, HL_MODEL_NAME, HL_GUID));
    }
    free_state(*FMUstate);
    *FMUstate = state;
    return fmi2OK;
}
