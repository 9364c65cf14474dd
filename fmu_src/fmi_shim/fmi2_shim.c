/*
 * FMI 2.0 co-simulation front library of a pythonfmu FMU.
 *
 * pythonfmu's library reports every Python exception as fmi2Fatal, although the exception
 * leaves the other instances and the process intact.  This library loads the pythonfmu
 * library shipped next to it (<Model>.so -> <Model>_pythonfmu.so), forwards every FMI call
 * to it and reports fmi2Fatal as fmi2Error, in return values and in log messages, so that a
 * bad parameter or a failed step is an error of that one instance.
 *
 * When pythonfmu reports fmi2Fatal it has already released the instance's Python objects, and
 * it releases them again, with a crash, on any later call including fmi2FreeInstance.  A failed
 * instance is therefore never passed on again: later calls return fmi2Error, and freeing it
 * releases only this library's part.
 *
 * At process exit pythonfmu destroys its interpreter state twice (a static destructor, then a
 * library destructor that assigns to the destroyed object), which corrupts the heap.  This
 * library releases that state once, in an exit handler that runs before both.  It stays loaded
 * for the rest of the process, as pythonfmu's library does, so that the handler stays valid.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* fmpy's copy of the FMI 2.0 headers (fmpy/c-code): the types, the function types <name>TYPE
 * and the declarations of the exported functions, which the definitions below must match. */
#include "fmi2Functions.h"

#define FMI2_EXPORT FMI2_Export

/* The FMI functions that return a status: name, parameter list, argument list (the parameter
 * lists are checked against fmi2Functions.h's declarations).  fmi2SetString and
 * fmi2SetDebugLogging are listed apart: the text is checked before it is forwarded, and pythonfmu's
 * logging is kept on whatever the host asks (see fmi2Instantiate). */
#define FMI2_SET_STRING(X) \
    X(fmi2SetString, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]), (c, vr, nvr, value))

#define FMI2_SET_DEBUG_LOGGING(X) \
    X(fmi2SetDebugLogging, (fmi2Component instance, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]), (c, loggingOn, nCategories, categories))

#define FMI2_STATUS_FUNCTIONS(X) FMI2_FORWARDED_FUNCTIONS(X) FMI2_SET_STRING(X) FMI2_SET_DEBUG_LOGGING(X)

#define FMI2_FORWARDED_FUNCTIONS(X) \
    X(fmi2SetupExperiment, (fmi2Component instance, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime), (c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)) \
    X(fmi2EnterInitializationMode, (fmi2Component instance), (c)) \
    X(fmi2ExitInitializationMode, (fmi2Component instance), (c)) \
    X(fmi2Terminate, (fmi2Component instance), (c)) \
    X(fmi2Reset, (fmi2Component instance), (c)) \
    X(fmi2GetReal, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]), (c, vr, nvr, value)) \
    X(fmi2GetInteger, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]), (c, vr, nvr, value)) \
    X(fmi2GetBoolean, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]), (c, vr, nvr, value)) \
    X(fmi2GetString, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]), (c, vr, nvr, value)) \
    X(fmi2SetReal, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]), (c, vr, nvr, value)) \
    X(fmi2SetInteger, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]), (c, vr, nvr, value)) \
    X(fmi2SetBoolean, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]), (c, vr, nvr, value)) \
    X(fmi2GetFMUstate, (fmi2Component instance, fmi2FMUstate *state), (c, state)) \
    X(fmi2SetFMUstate, (fmi2Component instance, fmi2FMUstate state), (c, state)) \
    X(fmi2FreeFMUstate, (fmi2Component instance, fmi2FMUstate *state), (c, state)) \
    X(fmi2SerializedFMUstateSize, (fmi2Component instance, fmi2FMUstate state, size_t *size), (c, state, size)) \
    X(fmi2SerializeFMUstate, (fmi2Component instance, fmi2FMUstate state, fmi2Byte serializedState[], size_t size), (c, state, serializedState, size)) \
    X(fmi2DeSerializeFMUstate, (fmi2Component instance, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *state), (c, serializedState, size, state)) \
    X(fmi2GetDirectionalDerivative, (fmi2Component instance, const fmi2ValueReference vUnknown_ref[], size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]), (c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown)) \
    X(fmi2SetRealInputDerivatives, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], const fmi2Real value[]), (c, vr, nvr, order, value)) \
    X(fmi2GetRealOutputDerivatives, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[]), (c, vr, nvr, order, value)) \
    X(fmi2DoStep, (fmi2Component instance, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint), (c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)) \
    X(fmi2CancelStep, (fmi2Component instance), (c)) \
    X(fmi2GetStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Status *value), (c, s, value)) \
    X(fmi2GetRealStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Real *value), (c, s, value)) \
    X(fmi2GetIntegerStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Integer *value), (c, s, value)) \
    X(fmi2GetBooleanStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Boolean *value), (c, s, value)) \
    X(fmi2GetStringStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2String *value), (c, s, value))

#define DECLARE_STATUS_SLOT(name, params, args) name##TYPE *name;
static struct {
    void *handle;
    fmi2GetTypesPlatformTYPE *fmi2GetTypesPlatform;
    fmi2GetVersionTYPE *fmi2GetVersion;
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
    FMI2_STATUS_FUNCTIONS(DECLARE_STATUS_SLOT)
} pythonfmu;

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static char load_failure[8192];
static void (*finalize_python_state)(void);

extern int __cxa_atexit(void (*function)(void *), void *argument, void *library);

/* This library's path, and this library kept loaded until the process exits. */
static const char *pinned_own_path(void)
{
    Dl_info self;
    if (!dladdr((void *)&pinned_own_path, &self) || !self.dli_fname ||
        !dlopen(self.dli_fname, RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE)) {
        snprintf(load_failure, sizeof load_failure, "cannot locate the FMU binary in the file system");
        return NULL;
    }
    return self.dli_fname;
}

/* The pythonfmu library's path: this library's path with "_pythonfmu" before the extension. */
static int pythonfmu_library_path(char *path, size_t size)
{
    const char *own = pinned_own_path();
    if (!own) {
        return 0;
    }
    const char *slash = strrchr(own, '/');
    const char *dot = strrchr(own, '.');
    if (!dot || (slash && dot < slash)) {
        dot = own + strlen(own);
    }
    int written = snprintf(path, size, "%.*s_pythonfmu%s", (int)(dot - own), own, dot);
    if (written < 0 || (size_t)written >= size) {
        snprintf(load_failure, sizeof load_failure, "path of the FMU binary too long: %s", own);
        return 0;
    }
    return 1;
}

static void release_python_state(void *unused)
{
    (void)unused;
    finalize_python_state();
}

static void *resolve(const char *symbol)
{
    void *address = dlsym(pythonfmu.handle, symbol);
    if (!address && !load_failure[0]) {
        snprintf(load_failure, sizeof load_failure, "pythonfmu library lacks %s", symbol);
    }
    return address;
}

/* pythonfmu's library leaves the interpreter's symbols to be found in the process: a Python host
 * has them, a C host (fmusim, the FMU Compliance Checker, a program of one's own) has not
 * (`undefined symbol: _Py_NoneStruct`).  Where the process has no Python, the shared libpython
 * of the Python that built the FMU is loaded first, its symbols global, and that Python's
 * executable is given as the program name, from which the interpreter pythonfmu starts finds
 * its standard library and packages (a virtual environment's too) as that executable would; an
 * interpreter left to itself looks for "python3" on PATH and may take another Python's library.
 * The build wrote the executable, then the library's path and its file name (found along the
 * loader's search path), a line each, into the resource file PYTHON_LIBRARY_FILE.  Returns 1 if
 * the process has Python now, else 0 with `tried` listing what would not load. */
#define PYTHON_LIBRARY_FILE "python_library.txt"

typedef void *decode_locale_call(const char *, size_t *);
typedef void set_program_name_call(const void *);
typedef int is_initialized_call(void);

/* Py_SetProgramName(executable) before the interpreter starts, where this libpython has it. */
static void name_program(const char *executable)
{
    is_initialized_call *initialized = (is_initialized_call *)dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    decode_locale_call *decode = (decode_locale_call *)dlsym(RTLD_DEFAULT, "Py_DecodeLocale");
    set_program_name_call *set_name = (set_program_name_call *)dlsym(RTLD_DEFAULT, "Py_SetProgramName");
    if (!initialized || initialized() || !decode || !set_name || !executable[0]) {
        return;
    }
    void *name = decode(executable, NULL);    /* kept: Python keeps the pointer */
    if (name) {
        set_name(name);
    }
}

static int python_in_process(const char *own, char *tried, size_t size)
{
    tried[0] = '\0';
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) {
        return 1;
    }
    char path[4400];
    snprintf(path, sizeof path, "%s", own);
    for (int up = 0; up < 3; up++) {    /* <fmu>/binaries/<platform>/<model>.so -> <fmu> */
        char *slash = strrchr(path, '/');
        if (!slash) {
            snprintf(tried, size, "no FMU folder above %s", own);
            return 0;
        }
        *slash = '\0';
    }
    size_t length = strlen(path);
    snprintf(path + length, sizeof path - length, "/resources/%s", PYTHON_LIBRARY_FILE);
    FILE *file = fopen(path, "r");
    if (!file) {
        snprintf(tried, size, "%s is missing", path);
        return 0;
    }
    char executable[4096] = "", library[4096];
    if (fgets(executable, sizeof executable, file)) {
        executable[strcspn(executable, "\r\n")] = '\0';
    }
    int found = 0;
    while (!found && fgets(library, sizeof library, file)) {
        library[strcspn(library, "\r\n")] = '\0';
        found = library[0] && dlopen(library, RTLD_NOW | RTLD_GLOBAL) != NULL;
        if (!found && library[0]) {
            size_t used = strlen(tried);
            snprintf(tried + used, size - used, "%s%s", used ? ", " : "", library);
        }
    }
    fclose(file);
    if (found) {
        name_program(executable);
    }
    return found;
}

static void load_pythonfmu(void)
{
    char path[4096];
    if (!pythonfmu_library_path(path, sizeof path)) {
        return;
    }
    char tried[2048];
    int python = python_in_process(pinned_own_path(), tried, sizeof tried);
    pythonfmu.handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!pythonfmu.handle) {
        const char *error = dlerror();
        snprintf(load_failure, sizeof load_failure, "cannot load %s: %s%s%s%s", path, error,
                 python ? "" : " (the FMU runs Python in the host's process and needs the shared libpython of the "
                               "Python that built it, which would not load from ",
                 python ? "" : tried, python ? "" : "; preload it, e.g. LD_PRELOAD=/path/to/libpython3.X.so.1.0)");
        return;
    }
    pythonfmu.fmi2GetTypesPlatform = (fmi2GetTypesPlatformTYPE *)resolve("fmi2GetTypesPlatform");
    pythonfmu.fmi2GetVersion = (fmi2GetVersionTYPE *)resolve("fmi2GetVersion");
    pythonfmu.fmi2Instantiate = (fmi2InstantiateTYPE *)resolve("fmi2Instantiate");
    pythonfmu.fmi2FreeInstance = (fmi2FreeInstanceTYPE *)resolve("fmi2FreeInstance");
#define RESOLVE_STATUS(name, params, args) pythonfmu.name = (name##TYPE *)resolve(#name);
    FMI2_STATUS_FUNCTIONS(RESOLVE_STATUS)
    if (load_failure[0]) {
        dlclose(pythonfmu.handle);
        memset(&pythonfmu, 0, sizeof pythonfmu);
        return;
    }
    finalize_python_state = (void (*)(void))dlsym(pythonfmu.handle, "finalizePythonInterpreter");
    if (finalize_python_state) {
        __cxa_atexit(release_python_state, NULL, NULL);
    }
}

static int loaded(void)
{
    pthread_once(&load_once, load_pythonfmu);
    return pythonfmu.handle != NULL;
}

/* An exception in one Python instance leaves the others usable: that is fmi2Error. */
static fmi2Status instance_status(fmi2Status status)
{
    return status == fmi2Fatal ? fmi2Error : status;
}

/* One instance: pythonfmu's component and the host's callbacks, which pythonfmu reaches
 * through `forwarded` with this instance as component environment. */
struct shim_instance {
    fmi2Component component;
    char *name;
    int failed;
    int explained;
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions forwarded;
};

/* A message to the host's logger, which takes a printf format (FMI 2.0, section 2.1.5): the
 * message may quote user text, so it is passed as a format whose only conversions are "%%" -
 * every '%' doubled - which formatting hosts print as the text and other hosts print readably. */
static void log_text(const fmi2CallbackFunctions *host, fmi2String instanceName, fmi2Status status,
                     fmi2String category, fmi2String message)
{
    if (!host || !host->logger) {
        return;
    }
    size_t length = strlen(message);
    char *format = malloc(2 * length + 1);
    if (!format) {
        host->logger(host->componentEnvironment, instanceName, status, category,
                     "(message dropped: out of memory)");
        return;
    }
    char *out = format;
    for (const char *in = message; *in; in++) {
        *out++ = *in;
        if (*in == '%') {
            *out++ = '%';
        }
    }
    *out = '\0';
    host->logger(host->componentEnvironment, instanceName, status, category, format);
    free(format);
}

/* The instances this library made and has not freed, so that a second fmi2FreeInstance of one is
 * harmless (the standard leaves it undefined; pythonfmu's library crashes on it, and the FMUs
 * never crash their host). */
static pthread_mutex_t live_lock = PTHREAD_MUTEX_INITIALIZER;
static struct shim_instance **live;
static size_t live_count, live_capacity;

static int live_add(struct shim_instance *instance)
{
    pthread_mutex_lock(&live_lock);
    if (live_count == live_capacity) {
        size_t capacity = live_capacity ? 2 * live_capacity : 16;
        struct shim_instance **grown = realloc(live, capacity * sizeof *grown);
        if (!grown) {
            pthread_mutex_unlock(&live_lock);
            return 0;
        }
        live = grown;
        live_capacity = capacity;
    }
    live[live_count++] = instance;
    pthread_mutex_unlock(&live_lock);
    return 1;
}

/* 1 if `instance` was live (it is not any more), else 0. */
static int live_remove(const struct shim_instance *instance)
{
    int found = 0;
    pthread_mutex_lock(&live_lock);
    for (size_t i = 0; i < live_count && !found; i++) {
        if (live[i] == instance) {
            live[i] = live[--live_count];
            found = 1;
        }
    }
    pthread_mutex_unlock(&live_lock);
    return found;
}

/* How pythonfmu begins the message it adds to any Python exception ("Fatal py exception
 * encountered: [<call>] PyObject_CallMethod" and the exception's text, often "unknown error"). */
#define PYTHONFMU_EXCEPTION_MESSAGE "Fatal py exception encountered"

/* pythonfmu passes complete messages without format arguments (its Python text, which quotes
 * parameter values); they are forwarded as text.  Where the slave has already logged an error
 * saying why a call failed, pythonfmu's generic exception message that follows is dropped. */
static void forward_log(fmi2ComponentEnvironment environment, fmi2String instanceName, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    struct shim_instance *instance = environment;
    if (status == fmi2Error) {
        instance->explained = 1;
    }
    if (status == fmi2Fatal && instance->explained && message &&
        strncmp(message, PYTHONFMU_EXCEPTION_MESSAGE, strlen(PYTHONFMU_EXCEPTION_MESSAGE)) == 0) {
        return;
    }
    if (status == fmi2Fatal && (!category || strcmp(category, "logStatusFatal") == 0)) {
        category = "logStatusError";
    }
    log_text(&instance->host, instanceName, instance_status(status), category, message ? message : "");
}

static void forward_step_finished(fmi2ComponentEnvironment environment, fmi2Status status)
{
    const struct shim_instance *instance = environment;
    instance->host.stepFinished(instance->host.componentEnvironment, instance_status(status));
}

/* The resources folder pythonfmu derives from the URI: "%20" as a space, without "file://". */
static void resource_folder(fmi2String location, char *folder, size_t size)
{
    const char *source = strncmp(location, "file://", 7) == 0 ? location + 7 : location;
    size_t length = 0;
    while (*source && length + 1 < size) {
        if (strncmp(source, "%20", 3) == 0) {
            folder[length++] = ' ';
            source += 3;
        } else {
            folder[length++] = *source++;
        }
    }
    folder[length] = '\0';
}

/* The first line of the resource file `name` into `line`; 0 and the problem described otherwise. */
static int resource_line(const char *folder, const char *name, char *line, size_t line_size, char *problem,
                         size_t size)
{
    char path[4400];
    snprintf(path, sizeof path, "%s/%s", folder, name);
    FILE *file = fopen(path, "r");
    if (!file) {
        snprintf(problem, size, "cannot read %s: the resource location is not this FMU's resources folder",
                 path);
        return 0;
    }
    if (!fgets(line, (int)line_size, file)) {
        line[0] = '\0';
    }
    fclose(file);
    line[strcspn(line, "\r\n")] = '\0';
    return 1;
}

/* pythonfmu dereferences a null slave class when its script is missing, so the script is
 * looked for first; pythonfmu does not compare the GUID the host gives with the FMU's, so it is
 * compared here with the one the build wrote into the resources (GUID_FILE: the model's name
 * and its GUID, a line each), as the native FMUs compare it.  Returns 0 and describes the
 * problem otherwise. */
#define GUID_FILE "model_guid.txt"

static int instance_allowed(fmi2String location, fmi2String instance_name, fmi2String guid, char *problem,
                            size_t size)
{
    char folder[4096] = "";
    char path[4400];
    char module[256] = "";
    if (!location) {
        snprintf(problem, size, "no resource location given");
        return 0;
    }
    resource_folder(location, folder, sizeof folder);
    if (!resource_line(folder, "slavemodule.txt", module, sizeof module, problem, size)) {
        return 0;
    }
    snprintf(path, sizeof path, "%s/%s.py", folder, module);
    if (!module[0] || access(path, R_OK) != 0) {
        snprintf(problem, size, "slave script %s is missing", path);
        return 0;
    }
    snprintf(path, sizeof path, "%s/%s", folder, GUID_FILE);
    FILE *file = fopen(path, "r");
    char model[256] = "", own_guid[256] = "";
    if (!file || !fgets(model, sizeof model, file) || !fgets(own_guid, sizeof own_guid, file)) {
        if (file) {
            fclose(file);
        }
        snprintf(problem, size, "cannot read the model's GUID from %s", path);
        return 0;
    }
    fclose(file);
    model[strcspn(model, "\r\n")] = '\0';
    own_guid[strcspn(own_guid, "\r\n")] = '\0';
    if (!guid || strcmp(guid, own_guid) != 0) {
        snprintf(problem, size, "%s '%s': fmi2Instantiate refused: the GUID '%s' is not this FMU's %s", model,
                 instance_name ? instance_name : "", guid ? guid : "", own_guid);
        return 0;
    }
    return 1;
}

FMI2_EXPORT const char *fmi2GetTypesPlatform(void)
{
    return loaded() ? pythonfmu.fmi2GetTypesPlatform() : "default";
}

FMI2_EXPORT const char *fmi2GetVersion(void)
{
    return loaded() ? pythonfmu.fmi2GetVersion() : "2.0";
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                          fmi2Boolean loggingOn)
{
    if (!loaded()) {
        log_text(functions, instanceName, fmi2Error, "logStatusError", load_failure);
        return NULL;
    }
    char problem[8192];
    if (!instance_allowed(fmuResourceLocation, instanceName, fmuGUID, problem, sizeof problem)) {
        log_text(functions, instanceName, fmi2Error, "logStatusError", problem);
        return NULL;
    }
    struct shim_instance *instance = calloc(1, sizeof *instance);
    if (!instance || !(instance->name = strdup(instanceName ? instanceName : ""))) {
        free(instance);
        return NULL;
    }
    if (functions) {
        instance->host = *functions;
    }
    instance->forwarded = instance->host;
    instance->forwarded.logger = forward_log;
    instance->forwarded.stepFinished = instance->host.stepFinished ? forward_step_finished : NULL;
    instance->forwarded.componentEnvironment = instance;
    /* A slave refuses a call out of the FMI call order by logging an error, and pythonfmu passes
     * the slave's messages on only with logging on: it is on whatever the host asks, so that
     * such a call returns fmi2Error with the host's logging off too.  The slaves log errors
     * only, which the native FMUs pass to the host's logger whatever its logging. */
    (void)loggingOn;
    instance->component = pythonfmu.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                                    &instance->forwarded, visible, fmi2True);
    if (!instance->component || !live_add(instance)) {
        if (instance->component) {
            pythonfmu.fmi2FreeInstance(instance->component);
        }
        free(instance->name);
        free(instance);
        return NULL;
    }
    return instance;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    struct shim_instance *instance = c;
    if (!instance || !live_remove(instance)) {   /* NULL, or freed already */
        return;
    }
    if (!instance->failed) {
        pythonfmu.fmi2FreeInstance(instance->component);
    }
    free(instance->name);
    free(instance);
}

/* False, with a log message, for an instance that pythonfmu can no longer be called with. */
static int usable(struct shim_instance *instance, const char *function)
{
    if (!instance) {
        return 0;
    }
    if (instance->failed) {
        char message[256];
        snprintf(message, sizeof message, "%s refused: the instance failed in an earlier call and can "
                 "only be freed", function);
        log_text(&instance->host, instance->name, fmi2Error, "logStatusError", message);
    }
    return !instance->failed;
}

/* A call pythonfmu reports as fatal fails the instance; one in which the slave logged an error
 * and returned (a call out of the FMI call order, which the slave refuses as the native FMUs do)
 * is fmi2Error and leaves the instance usable. */
static fmi2Status checked(struct shim_instance *instance, fmi2Status status)
{
    if (status == fmi2Fatal) {
        instance->failed = 1;
    } else if (instance->explained) {
        return fmi2Error;
    }
    return instance_status(status);
}

/* `args` names pythonfmu's component `c`: it is taken out of the shim instance first. */
#define FORWARD_STATUS(name, params, args) \
    FMI2_EXPORT fmi2Status name params \
    { \
        if (!usable(instance, #name)) { \
            return fmi2Error; \
        } \
        fmi2Component c = ((struct shim_instance *)instance)->component; \
        ((struct shim_instance *)instance)->explained = 0; \
        return checked(instance, pythonfmu.name args); \
    }
FMI2_FORWARDED_FUNCTIONS(FORWARD_STATUS)

/* The host's logging choice is not passed on: pythonfmu's logging stays on (see fmi2Instantiate). */
FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component instance, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[])
{
    (void)loggingOn;
    (void)nCategories;
    (void)categories;
    return usable(instance, "fmi2SetDebugLogging") ? fmi2OK : fmi2Error;
}

/* Length of the well-formed UTF-8 sequence at `text` (RFC 3629: no overlong forms, no
 * surrogates, at most U+10FFFF), or 0 if the bytes there are not one. */
static size_t utf8_sequence(const unsigned char *text)
{
    unsigned char lead = text[0];
    if (lead < 0x80) {
        return 1;
    }
    size_t length;
    unsigned char low = 0x80, high = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
        length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
        length = 3;
        low = lead == 0xE0 ? 0xA0 : 0x80;
        high = lead == 0xED ? 0x9F : 0xBF;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
        length = 4;
        low = lead == 0xF0 ? 0x90 : 0x80;
        high = lead == 0xF4 ? 0x8F : 0xBF;
    } else {
        return 0;
    }
    if (text[1] < low || text[1] > high) {
        return 0;
    }
    for (size_t i = 2; i < length; i++) {
        if (text[i] < 0x80 || text[i] > 0xBF) {
            return 0;
        }
    }
    return length;
}

/* The byte offset of the first byte that is not well-formed UTF-8, or -1 if there is none. */
static long first_invalid_utf8(fmi2String text)
{
    const unsigned char *start = (const unsigned char *)text;
    const unsigned char *at = start;
    while (*at) {
        size_t length = utf8_sequence(at);
        if (length == 0) {
            return (long)(at - start);
        }
        at += length;
    }
    return -1;
}

/* pythonfmu hands String values to Python as UTF-8 and fails inside the interpreter on any other
 * bytes; such a value is refused here, naming its value reference, and the instance stays usable. */
FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    if (!usable(instance, "fmi2SetString")) {
        return fmi2Error;
    }
    struct shim_instance *shim = instance;
    for (size_t i = 0; i < nvr; i++) {
        char message[256];
        long offset = value && value[i] ? first_invalid_utf8(value[i]) : 0;
        if (!value || !value[i]) {
            snprintf(message, sizeof message, "fmi2SetString refused: the value of value reference %u is a "
                     "null pointer; accepted: UTF-8 text", vr[i]);
        } else if (offset >= 0) {
            snprintf(message, sizeof message, "fmi2SetString refused: the value of value reference %u is not "
                     "UTF-8 text (byte %ld); accepted: UTF-8 text", vr[i], offset);
        } else {
            continue;
        }
        log_text(&shim->host, shim->name, fmi2Error, "logStatusError", message);
        return fmi2Error;
    }
    shim->explained = 0;
    return checked(shim, pythonfmu.fmi2SetString(shim->component, vr, nvr, value));
}
