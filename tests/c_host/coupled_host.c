/*
 * A fixed-step FMI 2.0 co-simulation master in C: it couples the FMUs of a scenario exactly as
 * the runner's master (runner/hookload/cosim/master.py) does, reading the coupling from a plain text
 * file that `hookload.cosim.c_coupling.write_coupling` writes from a resolved scenario.
 *
 * usage: coupled_host COUPLING_FILE TRACE_FILE|-
 *
 * The coupling file holds one record a line, fields separated by spaces; text fields (folders,
 * names, GUIDs, String values) are hexadecimal bytes so that any bytes can be passed:
 *
 *   hookload-coupling 1
 *   time START STOP STEP RECORD_EVERY
 *   scheme jacobi|gauss-seidel
 *   component NAME_HEX UNZIPPED_FOLDER_HEX MODEL_IDENTIFIER_HEX GUID_HEX   (in stepping order)
 *   parameter COMPONENT_INDEX R|I|B|S VR VALUE          (VALUE: a number; for S hexadecimal bytes)
 *   connection SOURCE_INDEX VR_OUT TARGET_INDEX VR_IN R|I|B
 *   record COMPONENT_INDEX VR R|I|B
 *
 * Initialisation follows the runner: every component in order is instantiated, gets its
 * parameters, is set up and enters initialisation mode; then in order each receives its inputs
 * from its sources' outputs read so far and leaves initialisation mode, and its connected
 * outputs are read.  Each step t -> t + h: Jacobi writes every input from the outputs at t,
 * steps every component and reads every connected output; Gauss-Seidel does write, step and
 * read component by component.  The recorded values are written after initialisation and every
 * RECORD_EVERY steps, one row "time value ..." with 17 significant digits (exact for doubles),
 * to TRACE_FILE ("-": not written).  On standard output, at the end: "steps N loop_s SECONDS",
 * the wall time of the stepping loop (recording included).  The FMUs' log messages go to
 * standard error.
 * Exit status: 0 on success, 1 when an FMI call fails (the component, call and time on standard
 * error), 2 for a bad coupling file or a library that does not load.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h" /* fmpy's copy of the FMI 2.0 headers (fmpy/c-code) */
#include "host_log.h"

#define MAX_COMPONENTS 16
#define MAX_LINE 65536

typedef struct {
    fmi2ValueReference *references;
    double *values; /* Real values, or Integer and Boolean values held exactly as doubles */
    size_t count;
} Buffer;

typedef struct {
    int source;      /* component index */
    int type;        /* 0 Real, 1 Integer, 2 Boolean */
    size_t position; /* in the source's output buffer of that type */
} Feed;

typedef struct {
    char *name, *folder, *model, *guid;
    void *library;
    fmi2Component instance;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *leave;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2GetBooleanTYPE *get_boolean;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
    Buffer outputs[3];   /* connected outputs by type */
    Buffer inputs[3];    /* connected inputs by type */
    Feed *feeds[3];      /* where each input's value comes from */
    int initialized;
} Component;

typedef struct {
    int component, type;
    fmi2ValueReference reference;
} Recorded;

static Component components[MAX_COMPONENTS];
static int component_count;
static Recorded *recorded;
static size_t recorded_count;

static void bad_file(int line, const char *what)
{
    fprintf(stderr, "error: coupling file, line %d: %s\n", line, what);
    exit(2);
}

/* Hexadecimal bytes as a new NUL-terminated text, NULL if malformed. */
static char *from_hex(const char *hex)
{
    size_t digits = strlen(hex);
    if (digits % 2 != 0) {
        return NULL;
    }
    char *text = malloc(digits / 2 + 1);
    if (!text) {
        return NULL;
    }
    for (size_t i = 0; i < digits / 2; i++) {
        unsigned int byte;
        if (sscanf(hex + 2 * i, "%2x", &byte) != 1) {
            free(text);
            return NULL;
        }
        text[i] = (char)byte;
    }
    text[digits / 2] = '\0';
    return text;
}

static int type_index(const char *letter)
{
    return strcmp(letter, "R") == 0 ? 0 : strcmp(letter, "I") == 0 ? 1 : strcmp(letter, "B") == 0 ? 2 : -1;
}

static void *symbol(Component *component, const char *name)
{
    void *found = dlsym(component->library, name);
    if (!found) {
        fprintf(stderr, "error: component '%s': %s not found: %s\n", component->name, name, dlerror());
        exit(2);
    }
    return found;
}

static void load(Component *component)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", component->folder, component->model);
    component->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!component->library) {
        fprintf(stderr, "error: component '%s': dlopen %s: %s\n", component->name, path, dlerror());
        exit(2);
    }
    component->instantiate = (fmi2InstantiateTYPE *)symbol(component, "fmi2Instantiate");
    component->setup = (fmi2SetupExperimentTYPE *)symbol(component, "fmi2SetupExperiment");
    component->enter = (fmi2EnterInitializationModeTYPE *)symbol(component, "fmi2EnterInitializationMode");
    component->leave = (fmi2ExitInitializationModeTYPE *)symbol(component, "fmi2ExitInitializationMode");
    component->set_real = (fmi2SetRealTYPE *)symbol(component, "fmi2SetReal");
    component->set_integer = (fmi2SetIntegerTYPE *)symbol(component, "fmi2SetInteger");
    component->set_boolean = (fmi2SetBooleanTYPE *)symbol(component, "fmi2SetBoolean");
    component->set_string = (fmi2SetStringTYPE *)symbol(component, "fmi2SetString");
    component->get_real = (fmi2GetRealTYPE *)symbol(component, "fmi2GetReal");
    component->get_integer = (fmi2GetIntegerTYPE *)symbol(component, "fmi2GetInteger");
    component->get_boolean = (fmi2GetBooleanTYPE *)symbol(component, "fmi2GetBoolean");
    component->do_step = (fmi2DoStepTYPE *)symbol(component, "fmi2DoStep");
    component->terminate = (fmi2TerminateTYPE *)symbol(component, "fmi2Terminate");
    component->free_instance = (fmi2FreeInstanceTYPE *)symbol(component, "fmi2FreeInstance");
}

/* Append a value reference to a buffer; its position. */
static size_t append(Buffer *buffer, fmi2ValueReference reference)
{
    buffer->references = realloc(buffer->references, (buffer->count + 1) * sizeof *buffer->references);
    buffer->values = realloc(buffer->values, (buffer->count + 1) * sizeof *buffer->values);
    if (!buffer->references || !buffer->values) {
        fprintf(stderr, "error: out of memory\n");
        exit(2);
    }
    buffer->references[buffer->count] = reference;
    buffer->values[buffer->count] = 0.0;
    return buffer->count++;
}

/* Get values of one type into doubles. */
static fmi2Status get_values(Component *c, int type, const fmi2ValueReference *references, size_t count,
                             double *values)
{
    if (type == 0) {
        return c->get_real(c->instance, references, count, values);
    }
    fmi2Integer whole[count ? count : 1];
    fmi2Status status = type == 1 ? c->get_integer(c->instance, references, count, whole)
                                  : c->get_boolean(c->instance, references, count, whole);
    for (size_t i = 0; i < count; i++) {
        values[i] = whole[i];
    }
    return status;
}

static fmi2Status set_values(Component *c, int type, const fmi2ValueReference *references, size_t count,
                             const double *values)
{
    if (type == 0) {
        return c->set_real(c->instance, references, count, values);
    }
    fmi2Integer whole[count ? count : 1];
    for (size_t i = 0; i < count; i++) {
        whole[i] = (fmi2Integer)values[i];
    }
    return type == 1 ? c->set_integer(c->instance, references, count, whole)
                     : c->set_boolean(c->instance, references, count, whole);
}

static const char *SETTERS[] = {"fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean"};
static const char *GETTERS[] = {"fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean"};

static void fail(const Component *c, const char *call, double time_s, fmi2Status status)
{
    fprintf(stderr, "error: component '%s': %s failed with status %s at t = %.9g s\n", c->name, call,
            status <= fmi2Pending ? STATUS[status] : "?", time_s);
}

static int write_inputs(Component *c, double time_s)
{
    for (int type = 0; type < 3; type++) {
        Buffer *inputs = &c->inputs[type];
        if (!inputs->count) {
            continue;
        }
        for (size_t i = 0; i < inputs->count; i++) {
            const Feed *feed = &c->feeds[type][i];
            inputs->values[i] = components[feed->source].outputs[feed->type].values[feed->position];
        }
        fmi2Status status = set_values(c, type, inputs->references, inputs->count, inputs->values);
        if (status > fmi2Warning) {
            fail(c, SETTERS[type], time_s, status);
            return 1;
        }
    }
    return 0;
}

static int read_outputs(Component *c, double time_s)
{
    for (int type = 0; type < 3; type++) {
        Buffer *outputs = &c->outputs[type];
        if (!outputs->count) {
            continue;
        }
        fmi2Status status = get_values(c, type, outputs->references, outputs->count, outputs->values);
        if (status > fmi2Warning) {
            fail(c, GETTERS[type], time_s, status);
            return 1;
        }
    }
    return 0;
}

static int record(FILE *trace, double time_s)
{
    if (!trace) {
        return 0;
    }
    fprintf(trace, "%.17g", time_s);
    for (size_t i = 0; i < recorded_count; i++) {
        Component *c = &components[recorded[i].component];
        double value;
        fmi2Status status = get_values(c, recorded[i].type, &recorded[i].reference, 1, &value);
        if (status > fmi2Warning) {
            fail(c, GETTERS[recorded[i].type], time_s, status);
            return 1;
        }
        fprintf(trace, " %.17g", value);
    }
    fputc('\n', trace);
    return 0;
}

typedef struct {
    int component, type;
    fmi2ValueReference reference;
    char *text;   /* String parameters */
    double value; /* the others */
} Parameter;

static int parse_index(const char *field, int line)
{
    char *end;
    long index = strtol(field, &end, 10);
    if (end == field || *end || index < 0 || index >= component_count) {
        bad_file(line, "component index out of range");
    }
    return (int)index;
}

static fmi2ValueReference parse_reference(const char *field, int line)
{
    char *end;
    unsigned long reference = strtoul(field, &end, 10);
    if (end == field || *end) {
        bad_file(line, "a value reference must be a whole number");
    }
    return (fmi2ValueReference)reference;
}

static double parse_number(const char *field, int line)
{
    char *end;
    double value = strtod(field, &end);
    if (end == field || *end) {
        bad_file(line, "not a number");
    }
    return value;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s COUPLING_FILE TRACE_FILE|-\n", argv[0]);
        return 2;
    }
    FILE *file = fopen(argv[1], "r");
    if (!file) {
        fprintf(stderr, "error: cannot open the coupling file %s\n", argv[1]);
        return 2;
    }
    double start = 0.0, stop = 0.0, step = 0.0;
    long every = 1;
    int jacobi = -1, seen_time = 0;
    Parameter *parameters = NULL;
    size_t parameter_count = 0;
    static char text[MAX_LINE];
    int line = 0;
    while (fgets(text, sizeof text, file)) {
        line++;
        if (!strchr(text, '\n') && !feof(file)) {
            bad_file(line, "line too long");
        }
        char *fields[8];
        int count = 0;
        for (char *field = strtok(text, " \t\r\n"); field; field = strtok(NULL, " \t\r\n")) {
            if (count == 8) {
                bad_file(line, "too many fields");
            }
            fields[count++] = field;
        }
        if (count == 0) {
            continue;
        }
        const char *kind = fields[0];
        if (line == 1) {
            if (count != 2 || strcmp(kind, "hookload-coupling") != 0 || strcmp(fields[1], "1") != 0) {
                bad_file(line, "not a coupling file of version 1 ('hookload-coupling 1')");
            }
        } else if (strcmp(kind, "time") == 0 && count == 5) {
            start = parse_number(fields[1], line);
            stop = parse_number(fields[2], line);
            step = parse_number(fields[3], line);
            every = (long)parse_number(fields[4], line);
            if (!(step > 0.0) || !(stop >= start) || every < 1) {
                bad_file(line, "needs STEP > 0, STOP >= START and RECORD_EVERY >= 1");
            }
            seen_time = 1;
        } else if (strcmp(kind, "scheme") == 0 && count == 2) {
            jacobi = strcmp(fields[1], "jacobi") == 0 ? 1 : strcmp(fields[1], "gauss-seidel") == 0 ? 0 : -1;
            if (jacobi < 0) {
                bad_file(line, "the scheme is jacobi or gauss-seidel");
            }
        } else if (strcmp(kind, "component") == 0 && count == 5) {
            if (component_count == MAX_COMPONENTS) {
                bad_file(line, "too many components");
            }
            Component *c = &components[component_count];
            c->name = from_hex(fields[1]);
            c->folder = from_hex(fields[2]);
            c->model = from_hex(fields[3]);
            c->guid = from_hex(fields[4]);
            if (!c->name || !c->folder || !c->model || !c->guid) {
                bad_file(line, "a component's name, folder, model identifier and GUID are hexadecimal bytes");
            }
            component_count++;
        } else if (strcmp(kind, "parameter") == 0 && count == 5) {
            Parameter p = {parse_index(fields[1], line), 0, parse_reference(fields[3], line), NULL, 0.0};
            if (strcmp(fields[2], "S") == 0) {
                p.type = 3;
                p.text = from_hex(fields[4]);
                if (!p.text) {
                    bad_file(line, "a String parameter's value is hexadecimal bytes");
                }
            } else {
                p.type = type_index(fields[2]);
                if (p.type < 0) {
                    bad_file(line, "a parameter's type is R, I, B or S");
                }
                p.value = parse_number(fields[4], line);
            }
            parameters = realloc(parameters, (parameter_count + 1) * sizeof *parameters);
            if (!parameters) {
                bad_file(line, "out of memory");
            }
            parameters[parameter_count++] = p;
        } else if (strcmp(kind, "connection") == 0 && count == 6) {
            int source = parse_index(fields[1], line), target = parse_index(fields[3], line);
            int type = type_index(fields[5]);
            if (type < 0) {
                bad_file(line, "a connection's type is R, I or B");
            }
            fmi2ValueReference output = parse_reference(fields[2], line);
            fmi2ValueReference input = parse_reference(fields[4], line);
            Buffer *outputs = &components[source].outputs[type];
            size_t position = outputs->count;
            for (size_t i = 0; i < outputs->count; i++) {
                if (outputs->references[i] == output) {
                    position = i;
                }
            }
            if (position == outputs->count) {
                append(outputs, output);
            }
            Component *t = &components[target];
            size_t slot = append(&t->inputs[type], input);
            t->feeds[type] = realloc(t->feeds[type], (slot + 1) * sizeof **t->feeds);
            if (!t->feeds[type]) {
                bad_file(line, "out of memory");
            }
            t->feeds[type][slot] = (Feed){source, type, position};
        } else if (strcmp(kind, "record") == 0 && count == 4) {
            Recorded r = {parse_index(fields[1], line), type_index(fields[3]), parse_reference(fields[2], line)};
            if (r.type < 0) {
                bad_file(line, "a recorded variable's type is R, I or B");
            }
            recorded = realloc(recorded, (recorded_count + 1) * sizeof *recorded);
            if (!recorded) {
                bad_file(line, "out of memory");
            }
            recorded[recorded_count++] = r;
        } else {
            bad_file(line, "unknown record or wrong number of fields");
        }
    }
    fclose(file);
    if (line == 0 || !seen_time || jacobi < 0 || component_count == 0) {
        bad_file(line, "the file needs its header, a time line, a scheme line and at least one component");
    }
    FILE *trace = NULL;
    if (strcmp(argv[2], "-") != 0) {
        trace = fopen(argv[2], "w");
        if (!trace) {
            fprintf(stderr, "error: cannot write the trace file %s\n", argv[2]);
            return 2;
        }
    }

    int failed = 0;
    for (int i = 0; i < component_count && !failed; i++) {
        Component *c = &components[i];
        load(c);
        char resources[8192 + 16];
        snprintf(resources, sizeof resources, "file://%s/resources", c->folder);
        fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
        c->instance = c->instantiate(c->name, fmi2CoSimulation, c->guid, resources, &callbacks, fmi2False, fmi2True);
        if (!c->instance) {
            fprintf(stderr, "error: component '%s': fmi2Instantiate returned NULL\n", c->name);
            failed = 1;
            break;
        }
        for (size_t k = 0; k < parameter_count && !failed; k++) {
            Parameter *p = &parameters[k];
            if (p->component != i) {
                continue;
            }
            fmi2Status status;
            if (p->type == 3) {
                fmi2String value = p->text;
                status = c->set_string(c->instance, &p->reference, 1, &value);
            } else {
                status = set_values(c, p->type, &p->reference, 1, &p->value);
            }
            if (status > fmi2Warning) {
                fail(c, "setting parameters", start, status);
                failed = 1;
            }
        }
        fmi2Status status = failed ? fmi2Error : c->setup(c->instance, fmi2False, 0.0, start, fmi2True, stop);
        if (!failed && status > fmi2Warning) {
            fail(c, "fmi2SetupExperiment", start, status);
            failed = 1;
        }
        status = failed ? fmi2Error : c->enter(c->instance);
        if (!failed && status > fmi2Warning) {
            fail(c, "fmi2EnterInitializationMode", start, status);
            failed = 1;
        }
        c->initialized = !failed;
    }
    for (int i = 0; i < component_count && !failed; i++) {
        Component *c = &components[i];
        failed = write_inputs(c, start);
        fmi2Status status = failed ? fmi2Error : c->leave(c->instance);
        if (!failed && status > fmi2Warning) {
            fail(c, "fmi2ExitInitializationMode", start, status);
            failed = 1;
        }
        failed = failed || read_outputs(c, start);
    }
    failed = failed || record(trace, start);

    long steps = (long)((stop - start) / step + 0.5), k = 0, done = 0;
    struct timespec began, ended;
    clock_gettime(CLOCK_MONOTONIC, &began);
    for (; k < steps && !failed; k++) {
        double now = start + k * step;
        if (jacobi) {
            for (int i = 0; i < component_count && !failed; i++) {
                failed = write_inputs(&components[i], now);
            }
        }
        for (int i = 0; i < component_count && !failed; i++) {
            Component *c = &components[i];
            failed = !jacobi && write_inputs(c, now);
            fmi2Status status = failed ? fmi2Error : c->do_step(c->instance, now, step, fmi2True);
            if (!failed && status > fmi2Warning) {
                fail(c, "fmi2DoStep", now, status);
                failed = 1;
            }
            failed = failed || (!jacobi && read_outputs(c, now + step));
        }
        for (int i = 0; jacobi && i < component_count && !failed; i++) {
            failed = read_outputs(&components[i], now + step);
        }
        if (!failed && (k + 1) % every == 0) {
            failed = record(trace, start + (k + 1) * step);
        }
        done += !failed;
    }
    clock_gettime(CLOCK_MONOTONIC, &ended);
    if (trace && fclose(trace) != 0) {
        fprintf(stderr, "error: writing the trace file %s failed\n", argv[2]);
        failed = 1;
    }
    printf("steps %ld loop_s %.9f\n", done,
           (double)(ended.tv_sec - began.tv_sec) + 1e-9 * (double)(ended.tv_nsec - began.tv_nsec));
    for (int i = component_count - 1; i >= 0; i--) {
        Component *c = &components[i];
        if (c->instance) {
            if (c->initialized && !failed) {
                c->terminate(c->instance);
            }
            c->free_instance(c->instance);
        }
    }
    return failed;
}
