/*
 * The FMI 2.0 co-simulation master inside a container FMU (`hookload export-fmu`, written by
 * runner/hookload/cosim/container.py): a scenario's FMUs, unpacked under resources/, stepped
 * Jacobi-style at the scenario's step as `hookload run --set simulation.scheme="jacobi"` steps
 * them: before every step each connected input is set from its source's output at the
 * communication point, then every part steps.
 *
 * A communication step of any length >= 0 is taken as whole steps of the scenario's step and,
 * where it is not a whole number of them on the parts' 1 ns grid, a shorter last one, which the
 * parts take as they take any step (one below the grid, such as the last step of an importer
 * that sums its steps, as no step: fmu_base/slave.py, fmi_native/cosimulation.c).
 *
 * resources/container.txt describes the container, one record a line, text as hexadecimal
 * bytes (data only: numbers and text):
 *   hookload-container 1
 *   step H                                 the scenario's step (s)
 *   part NAME FOLDER MODEL GUID            a part: its instance name, its folder under resources/,
 *                                          its model identifier and GUID
 *   variable VR PART TYPE REFERENCE        the container's variable VR is the part's REFERENCE;
 *                                          TYPE R, I, B or S (VR 0 is the time: not listed)
 *   start PART TYPE REFERENCE VALUE        a start value set after instantiation (S: hex text,
 *                                          nothing for an empty one)
 *   connection PART REFERENCE PART REFERENCE TYPE   an output feeding an input (R, I or B)
 * Messages go to the host's logger as the format "%s" and the text as its argument.  An error of
 * a part in initialisation or stepping fails the container, which then refuses every call but
 * fmi2FreeInstance with a message.  The parts' libraries stay loaded until the process ends, as a
 * pythonfmu part's must.
 */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#endif
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#if defined(_WIN32)
#include <windows.h>
#define PLATFORM_FOLDER "win64"
#define LIBRARY_SUFFIX ".dll"
#else
#include <dlfcn.h>
#if defined(__APPLE__)
#define PLATFORM_FOLDER "darwin64"
#define LIBRARY_SUFFIX ".dylib"
#elif defined(__aarch64__)
#define PLATFORM_FOLDER "aarch64-linux"
#define LIBRARY_SUFFIX ".so"
#else
#define PLATFORM_FOLDER "linux64"
#define LIBRARY_SUFFIX ".so"
#endif
#endif

static const double TIME_RESOLUTION_S = 1e-9;   /* the parts' communication grid */
enum { LINE = 16384, TEXT = 4096 };

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2GetBooleanTYPE *get_boolean;
    fmi2GetStringTYPE *get_string;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2DoStepTYPE *do_step;
} part_functions;

typedef struct {
    char *name, *folder, *model, *guid;
    part_functions call;
    fmi2Component component;
} part;

typedef struct { int part; char type; fmi2ValueReference reference; } mapping;
typedef struct { int part; char type; fmi2ValueReference reference; double number; char *text; } start_value;
typedef struct { int from; fmi2ValueReference output; int to; fmi2ValueReference input; char type; } connection;

typedef struct {
    char *name;
    fmi2CallbackFunctions callbacks;
    double step, time;
    int failed;
    part *parts;
    size_t part_count;
    mapping *variables;             /* by the container's value reference; [0] the time */
    size_t variable_count;
    start_value *starts;
    size_t start_count;
    connection *connections;
    size_t connection_count;
} container;

static void say(const fmi2CallbackFunctions *callbacks, const char *name, fmi2Status status, const char *format, ...)
{
    if (!callbacks || !callbacks->logger) {
        return;
    }
    char text[TEXT];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(text, sizeof text, format, arguments);
    va_end(arguments);
    callbacks->logger(callbacks->componentEnvironment, name, status, status >= fmi2Error ? "logStatusError" : "logAll",
                      "%s", text);
}

static char *copy_text(const char *text)
{
    char *copy = malloc(strlen(text) + 1);
    if (copy) {
        strcpy(copy, text);
    }
    return copy;
}

/* Hexadecimal bytes as text allocated with malloc; NULL if they are not hexadecimal. */
static char *from_hex(const char *hex)
{
    size_t length = strlen(hex);
    char *text = length % 2 ? NULL : malloc(length / 2 + 1);
    for (size_t i = 0; text && i < length / 2; i++) {
        unsigned value;
        if (sscanf(hex + 2 * i, "%2x", &value) != 1) {
            free(text);
            return NULL;
        }
        text[i] = (char)value;
    }
    if (text) {
        text[length / 2] = '\0';
    }
    return text;
}

/* The folder of a file:// URI (or a plain path), percent escapes decoded, into `path`. */
static void uri_path(const char *location, char *path, size_t size)
{
    const char *at = strncmp(location, "file://", 7) == 0 ? location + 7 : location;
    if (strncmp(at, "localhost/", 10) == 0) {
        at += 9;
    }
#if defined(_WIN32)
    if (at[0] == '/' && at[1] && at[2] == ':') {
        at++;
    }
#endif
    size_t length = 0;
    while (*at && length + 1 < size) {
        unsigned value;
        if (at[0] == '%' && sscanf(at + 1, "%2x", &value) == 1) {
            path[length++] = (char)value;
            at += 3;
        } else {
            path[length++] = *at++;
        }
    }
    while (length > 1 && path[length - 1] == '/') {
        length--;
    }
    path[length] = '\0';
}

/* A path as a file:// URI, '%' and ' ' escaped. */
static void path_uri(const char *path, char *uri, size_t size)
{
    size_t length = (size_t)snprintf(uri, size, "file://%s", path[0] == '/' ? "" : "/");
    for (const char *at = path; *at && length + 4 < size; at++) {
        if (*at == '%' || *at == ' ') {
            length += (size_t)snprintf(uri + length, size - length, "%%%02X", (unsigned char)*at);
        } else {
            uri[length++] = *at == '\\' ? '/' : *at;
        }
    }
    uri[length] = '\0';
}

static void *load_library(const char *path)
{
#if defined(_WIN32)
    return (void *)LoadLibraryA(path);
#else
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
}

static void *find_function(void *library, const char *name)
{
#if defined(_WIN32)
    return (void *)GetProcAddress((HMODULE)library, name);
#else
    return dlsym(library, name);
#endif
}

/* Load a part's library and find its functions; 0, or -1 with the reason logged. */
static int load_part(container *c, part *p, const char *resources)
{
    char path[TEXT];
    if (snprintf(path, sizeof path, "%s/%s/binaries/%s/%s%s", resources, p->folder, PLATFORM_FOLDER, p->model,
                 LIBRARY_SUFFIX) >= (int)sizeof path) {
        say(&c->callbacks, c->name, fmi2Error, "container: the path of part '%s' is too long", p->name);
        return -1;
    }
    void *library = load_library(path);
    if (!library) {
#if defined(_WIN32)
        say(&c->callbacks, c->name, fmi2Error, "container: cannot load %s (error %lu)", path,
            (unsigned long)GetLastError());
#else
        say(&c->callbacks, c->name, fmi2Error, "container: cannot load %s: %s", path, dlerror());
#endif
        return -1;
    }
    const char *missing = NULL;
#define FIND(slot, name)                                                                 \
    if (!missing && !(*(void **)&p->call.slot = find_function(library, #name))) {        \
        missing = #name;                                                                 \
    }
    FIND(instantiate, fmi2Instantiate) FIND(free_instance, fmi2FreeInstance)
    FIND(setup_experiment, fmi2SetupExperiment) FIND(enter_initialization, fmi2EnterInitializationMode)
    FIND(exit_initialization, fmi2ExitInitializationMode) FIND(terminate, fmi2Terminate) FIND(reset, fmi2Reset)
    FIND(get_real, fmi2GetReal) FIND(get_integer, fmi2GetInteger) FIND(get_boolean, fmi2GetBoolean)
    FIND(get_string, fmi2GetString) FIND(set_real, fmi2SetReal) FIND(set_integer, fmi2SetInteger)
    FIND(set_boolean, fmi2SetBoolean) FIND(set_string, fmi2SetString) FIND(do_step, fmi2DoStep)
#undef FIND
    if (missing) {
        say(&c->callbacks, c->name, fmi2Error, "container: %s does not export %s", path, missing);
        return -1;
    }
    return 0;
}

static void *grow(void *array, size_t count, size_t size)
{
    return realloc(array, (count + 1) * size);
}

/* Read resources/container.txt; 0, or -1 with the line and the problem logged. */
static int read_description(container *c, const char *resources)
{
    char path[TEXT], line[LINE];
    FILE *file = snprintf(path, sizeof path, "%s/container.txt", resources) < (int)sizeof path ? fopen(path, "r")
                                                                                              : NULL;
    if (!file) {
        say(&c->callbacks, c->name, fmi2Error, "container: cannot read %s", path);
        return -1;
    }
    int number = 0, valid = 1, version = 0;
    while (valid && fgets(line, sizeof line, file)) {
        number++;
        line[strcspn(line, "\r\n")] = '\0';
        char kind[32] = "", a[TEXT] = "", b[TEXT] = "", d[TEXT] = "", e[TEXT] = "", type = 0;
        int i = 0, j = 0;
        unsigned r = 0, s = 0;
        double number_value = 0.0;
        void *grown = NULL;
        if (sscanf(line, "%31s", kind) != 1) {
            continue;
        }
        if (number == 1) {
            valid = strcmp(kind, "hookload-container") == 0 && sscanf(line, "%*s %d", &version) == 1 && version == 1;
        } else if (strcmp(kind, "step") == 0) {
            valid = sscanf(line, "%*s %lf", &c->step) == 1 && c->step > 0.0;
        } else if (strcmp(kind, "part") == 0) {
            valid = sscanf(line, "%*s %4095s %4095s %4095s %4095s", a, b, d, e) == 4
                 && (grown = grow(c->parts, c->part_count, sizeof *c->parts)) != NULL;
            if (valid) {
                c->parts = grown;
                part *p = &c->parts[c->part_count++];
                memset(p, 0, sizeof *p);
                p->name = from_hex(a), p->folder = from_hex(b), p->model = from_hex(d), p->guid = from_hex(e);
                valid = p->name && p->folder && p->model && p->guid;
            }
        } else if (strcmp(kind, "variable") == 0) {
            valid = sscanf(line, "%*s %u %d %c %u", &r, &i, &type, &s) == 4 && i >= 0 && (size_t)i < c->part_count
                 && strchr("RIBS", type) && r > 0 && r < 1000000;
            while (valid && c->variable_count <= r) {
                valid = (grown = grow(c->variables, c->variable_count, sizeof *c->variables)) != NULL;
                if (valid) {
                    c->variables = grown;
                    c->variables[c->variable_count++] = (mapping){-1, 0, 0};
                }
            }
            if (valid) {
                c->variables[r] = (mapping){i, type, s};
            }
        } else if (strcmp(kind, "start") == 0) {
            int read = sscanf(line, "%*s %d %c %u %4095s", &i, &type, &s, a);   /* an empty String: no VALUE */
            valid = (read == 4 || (read == 3 && type == 'S')) && i >= 0 && (size_t)i < c->part_count
                 && strchr("RIBS", type) && (grown = grow(c->starts, c->start_count, sizeof *c->starts)) != NULL;
            if (valid) {
                c->starts = grown;
                start_value *start = &c->starts[c->start_count++];
                *start = (start_value){i, type, s, 0.0, NULL};
                if (type == 'S') {
                    valid = (start->text = from_hex(a)) != NULL;
                } else {
                    valid = sscanf(a, "%lf", &number_value) == 1;
                    start->number = number_value;
                }
            }
        } else if (strcmp(kind, "connection") == 0) {
            valid = sscanf(line, "%*s %d %u %d %u %c", &i, &r, &j, &s, &type) == 5 && i >= 0 && j >= 0
                 && (size_t)i < c->part_count && (size_t)j < c->part_count && strchr("RIB", type)
                 && (grown = grow(c->connections, c->connection_count, sizeof *c->connections)) != NULL;
            if (valid) {
                c->connections = grown;
                c->connections[c->connection_count++] = (connection){i, r, j, s, type};
            }
        } else {
            valid = 0;
        }
    }
    fclose(file);
    if (!valid || version != 1 || c->step <= 0.0 || c->part_count == 0) {
        say(&c->callbacks, c->name, fmi2Error, "container: %s line %d is not a record of its format version 1",
            path, valid ? number + 1 : number);
        return -1;
    }
    return 0;
}

static fmi2Status worst(fmi2Status a, fmi2Status b)
{
    return a > b ? a : b;
}

/* Set one value of a part (type R, I, B or S). */
static fmi2Status set_value(part *p, char type, fmi2ValueReference reference, double number, const char *text)
{
    fmi2Integer integer = (fmi2Integer)number;
    fmi2Boolean boolean = number != 0.0;
    switch (type) {
    case 'R':
        return p->call.set_real(p->component, &reference, 1, &number);
    case 'I':
        return p->call.set_integer(p->component, &reference, 1, &integer);
    case 'B':
        return p->call.set_boolean(p->component, &reference, 1, &boolean);
    default:
        return p->call.set_string(p->component, &reference, 1, &text);
    }
}

static fmi2Status apply_starts(container *c)
{
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < c->start_count && status <= fmi2Warning; i++) {
        const start_value *s = &c->starts[i];
        status = worst(status, set_value(&c->parts[s->part], s->type, s->reference, s->number, s->text));
    }
    return status;
}

static void free_container(container *c)
{
    for (size_t i = 0; i < c->part_count; i++) {
        part *p = &c->parts[i];
        if (p->component) {
            p->call.free_instance(p->component);
        }
        free(p->name), free(p->folder), free(p->model), free(p->guid);
    }
    for (size_t i = 0; i < c->start_count; i++) {
        free(c->starts[i].text);
    }
    free(c->parts), free(c->variables), free(c->starts), free(c->connections), free(c->name);
    free(c);
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuGUID;
    container *c = calloc(1, sizeof *c);
    if (!c || !(c->name = copy_text(instanceName ? instanceName : ""))) {
        free(c);
        return NULL;
    }
    if (functions) {
        c->callbacks = *functions;
    }
    if (fmuType != fmi2CoSimulation || !fmuResourceLocation) {
        say(&c->callbacks, c->name, fmi2Error, "container: fmi2Instantiate refused: %s",
            fmuType != fmi2CoSimulation ? "a co-simulation FMU only" : "no resource location given");
        free_container(c);
        return NULL;
    }
    char resources[TEXT], uri[TEXT], folder[TEXT];
    uri_path(fmuResourceLocation, resources, sizeof resources);
    int ready = read_description(c, resources) == 0;
    for (size_t i = 0; ready && i < c->part_count; i++) {
        part *p = &c->parts[i];
        ready = load_part(c, p, resources) == 0
             && snprintf(folder, sizeof folder, "%s/%s/resources", resources, p->folder) < (int)sizeof folder;
        path_uri(folder, uri, sizeof uri);
        if (ready) {
            p->component = p->call.instantiate(p->name, fmi2CoSimulation, p->guid, uri, &c->callbacks, visible,
                                               loggingOn);
            ready = p->component != NULL;
            if (!ready) {
                say(&c->callbacks, c->name, fmi2Error, "container: part '%s' (%s) was not instantiated", p->name,
                    p->model);
            }
        }
    }
    for (size_t i = 0; ready && i < c->variable_count; i++) {
        ready = i == 0 || c->variables[i].part >= 0;
    }
    if (ready && apply_starts(c) > fmi2Warning) {
        say(&c->callbacks, c->name, fmi2Error, "container: a start value was refused by its part");
        ready = 0;
    }
    if (!ready) {
        free_container(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component instance)
{
    if (instance) {
        free_container(instance);
    }
}

/* fmi2Error with a message for a failed container (it can only be freed), else 0. */
static int unusable(container *c, const char *function)
{
    if (!c) {
        return 1;
    }
    if (c->failed) {
        say(&c->callbacks, c->name, fmi2Error, "%s refused: the container failed in an earlier call and can only "
            "be freed", function);
    }
    return c->failed;
}

static fmi2Status checked(container *c, fmi2Status status)
{
    if (status > fmi2Warning) {
        c->failed = status >= fmi2Error;
    }
    return status;
}

fmi2Status fmi2SetDebugLogging(fmi2Component instance, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)loggingOn, (void)nCategories, (void)categories;
    return unusable(instance, "fmi2SetDebugLogging") ? fmi2Error : fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component instance, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    container *c = instance;
    if (unusable(c, "fmi2SetupExperiment")) {
        return fmi2Error;
    }
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < c->part_count && status <= fmi2Warning; i++) {
        part *p = &c->parts[i];
        status = worst(status, p->call.setup_experiment(p->component, toleranceDefined, tolerance, startTime,
                                                        stopTimeDefined, stopTime));
    }
    c->time = startTime;
    return checked(c, status);
}

#define EVERY_PART(function, slot)                                                        \
    fmi2Status function(fmi2Component instance)                                           \
    {                                                                                     \
        container *c = instance;                                                          \
        if (unusable(c, #function)) {                                                     \
            return fmi2Error;                                                             \
        }                                                                                 \
        fmi2Status status = fmi2OK;                                                       \
        for (size_t i = 0; i < c->part_count && status <= fmi2Warning; i++) {             \
            status = worst(status, c->parts[i].call.slot(c->parts[i].component));         \
        }                                                                                 \
        return checked(c, status);                                                        \
    }

EVERY_PART(fmi2EnterInitializationMode, enter_initialization)
EVERY_PART(fmi2ExitInitializationMode, exit_initialization)
EVERY_PART(fmi2Terminate, terminate)

fmi2Status fmi2Reset(fmi2Component instance)
{
    container *c = instance;
    if (unusable(c, "fmi2Reset")) {
        return fmi2Error;
    }
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < c->part_count && status <= fmi2Warning; i++) {
        status = worst(status, c->parts[i].call.reset(c->parts[i].component));
    }
    c->time = 0.0;
    return checked(c, status <= fmi2Warning ? worst(status, apply_starts(c)) : status);
}

/* The mapping of a container's value reference of `type`, or NULL with a message. */
static const mapping *variable(container *c, const char *function, fmi2ValueReference reference, char type)
{
    static const char *names[] = {"R", "Real", "I", "Integer", "B", "Boolean", "S", "String"};
    const char *name = "";
    for (int i = 0; i < 8; i += 2) {
        name = names[i][0] == type ? names[i + 1] : name;
    }
    if (reference == 0 || reference >= c->variable_count || c->variables[reference].type != type) {
        say(&c->callbacks, c->name, fmi2Error, "%s: value reference %u is not a %s variable of the container",
            function, (unsigned)reference, name);
        return NULL;
    }
    return &c->variables[reference];
}

fmi2Status fmi2GetReal(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    container *c = instance;
    if (unusable(c, "fmi2GetReal")) {
        return fmi2Error;
    }
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr && status <= fmi2Warning; i++) {
        if (vr[i] == 0) {
            value[i] = c->time;
            continue;
        }
        const mapping *m = variable(c, "fmi2GetReal", vr[i], 'R');
        part *p = m ? &c->parts[m->part] : NULL;
        status = worst(status, p ? p->call.get_real(p->component, &m->reference, 1, &value[i]) : fmi2Error);
    }
    return status;
}

/* fmi2Get<Type> and fmi2Set<Type> alike: each value reference forwarded to the part that has it;
 * `values` is the argument's type, const for a Set. */
#define FORWARD_VALUES(function, values, letter, slot)                                                    \
    fmi2Status function(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, values value[]) \
    {                                                                                                     \
        container *c = instance;                                                                          \
        if (unusable(c, #function)) {                                                                     \
            return fmi2Error;                                                                             \
        }                                                                                                 \
        fmi2Status status = fmi2OK;                                                                       \
        for (size_t i = 0; i < nvr && status <= fmi2Warning; i++) {                                       \
            const mapping *m = variable(c, #function, vr[i], letter);                                     \
            part *p = m ? &c->parts[m->part] : NULL;                                                      \
            status = worst(status, p ? p->call.slot(p->component, &m->reference, 1, &value[i]) : fmi2Error); \
        }                                                                                                 \
        return status;                                                                                    \
    }

FORWARD_VALUES(fmi2GetInteger, fmi2Integer, 'I', get_integer)
FORWARD_VALUES(fmi2GetBoolean, fmi2Boolean, 'B', get_boolean)
FORWARD_VALUES(fmi2GetString, fmi2String, 'S', get_string)
FORWARD_VALUES(fmi2SetReal, const fmi2Real, 'R', set_real)
FORWARD_VALUES(fmi2SetInteger, const fmi2Integer, 'I', set_integer)
FORWARD_VALUES(fmi2SetBoolean, const fmi2Boolean, 'B', set_boolean)
FORWARD_VALUES(fmi2SetString, const fmi2String, 'S', set_string)

/* One Jacobi step of every part over [start, start + size]: the connected inputs set from the
 * outputs at `start`, then every part stepped. */
static fmi2Status step_parts(container *c, double start, double size)
{
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < c->connection_count && status <= fmi2Warning; i++) {
        const connection *n = &c->connections[i];
        part *from = &c->parts[n->from], *to = &c->parts[n->to];
        fmi2Real real = 0.0;
        fmi2Integer integer = 0;
        fmi2Boolean boolean = fmi2False;
        if (n->type == 'R') {
            status = worst(status, from->call.get_real(from->component, &n->output, 1, &real));
            status = worst(status, to->call.set_real(to->component, &n->input, 1, &real));
        } else if (n->type == 'I') {
            status = worst(status, from->call.get_integer(from->component, &n->output, 1, &integer));
            status = worst(status, to->call.set_integer(to->component, &n->input, 1, &integer));
        } else {
            status = worst(status, from->call.get_boolean(from->component, &n->output, 1, &boolean));
            status = worst(status, to->call.set_boolean(to->component, &n->input, 1, &boolean));
        }
    }
    for (size_t i = 0; i < c->part_count && status <= fmi2Warning; i++) {
        status = worst(status, c->parts[i].call.do_step(c->parts[i].component, start, size, fmi2True));
    }
    return status;
}

fmi2Status fmi2DoStep(fmi2Component instance, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    container *c = instance;
    if (unusable(c, "fmi2DoStep")) {
        return fmi2Error;
    }
    double start = currentCommunicationPoint, size = communicationStepSize;
    if (!(size >= 0.0) || !isfinite(start) || !isfinite(size)) {
        say(&c->callbacks, c->name, fmi2Error, "fmi2DoStep: the communication step must be a number >= 0 s at a "
            "finite point; got %.17g s at %.17g s", size, start);
        return fmi2Error;
    }
    /* Whole steps of the scenario's step, then the rest of the step on the parts' grid, if any. */
    double total = nearbyint(size / TIME_RESOLUTION_S), whole = nearbyint(c->step / TIME_RESOLUTION_S);
    double count = whole > 0.0 ? floor(total / whole) : 0.0;
    fmi2Status status = fmi2OK;
    for (double k = 0.0; k < count && status <= fmi2Warning; k++) {
        status = worst(status, step_parts(c, start + k * c->step, c->step));
    }
    double reached = start + count * c->step;
    if (status <= fmi2Warning && (count == 0.0 || fmod(total, whole) != 0.0)) {
        status = worst(status, step_parts(c, reached, (start + size) - reached));
    }
    if (status <= fmi2Warning) {
        c->time = start + size;
    }
    return checked(c, status);
}

fmi2Status fmi2GetRealStatus(fmi2Component instance, const fmi2StatusKind s, fmi2Real *value)
{
    container *c = instance;
    if (unusable(c, "fmi2GetRealStatus")) {
        return fmi2Error;
    }
    if (s != fmi2LastSuccessfulTime) {
        say(&c->callbacks, c->name, fmi2Error, "fmi2GetRealStatus: the container reports only fmi2LastSuccessfulTime");
        return fmi2Error;
    }
    *value = c->time;
    return fmi2OK;
}

/* fmi2Error with a message for what the container does not provide. */
static fmi2Status not_provided(fmi2Component instance, const char *function, const char *what)
{
    container *c = instance;
    if (c) {
        say(&c->callbacks, c->name, fmi2Error, "%s: the container %s", function, what);
    }
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s, (void)value;
    return not_provided(c, "fmi2GetStatus", "steps synchronously: there is no pending status");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s, (void)value;
    return not_provided(c, "fmi2GetIntegerStatus", "has no Integer status");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s, (void)value;
    return not_provided(c, "fmi2GetBooleanStatus", "has no Boolean status");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s, (void)value;
    return not_provided(c, "fmi2GetStringStatus", "has no String status");
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return not_provided(c, "fmi2CancelStep", "steps synchronously: there is no step to cancel");
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    (void)state;
    return not_provided(c, "fmi2GetFMUstate", "has no FMU state");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    (void)state;
    return not_provided(c, "fmi2SetFMUstate", "has no FMU state");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    (void)state;
    return not_provided(c, "fmi2FreeFMUstate", "has no FMU state");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    (void)state, (void)size;
    return not_provided(c, "fmi2SerializedFMUstateSize", "has no FMU state");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    (void)state, (void)bytes, (void)size;
    return not_provided(c, "fmi2SerializeFMUstate", "has no FMU state");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    (void)bytes, (void)size, (void)state;
    return not_provided(c, "fmi2DeSerializeFMUstate", "has no FMU state");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t nUnknown,
                                        const fmi2ValueReference known[], size_t nKnown, const fmi2Real seed[],
                                        fmi2Real sensitivity[])
{
    (void)unknown, (void)nUnknown, (void)known, (void)nKnown, (void)seed, (void)sensitivity;
    return not_provided(c, "fmi2GetDirectionalDerivative", "provides no directional derivatives");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return not_provided(c, "fmi2SetRealInputDerivatives", "does not interpolate inputs");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return not_provided(c, "fmi2GetRealOutputDerivatives", "provides no output derivatives");
}
