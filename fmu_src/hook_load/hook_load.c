/*
 * HookLoad, native: drawworks/block, string dynamics and well friction of a drill string
 * pulled out of an inclined well (the model of hook_load_slave.py; the set-up, stepping and
 * outputs are model.c with the kernel, kernel.c, the code the pythonfmu build calls).
 */
#include <stdlib.h>
#include <string.h>

#include "cosimulation.h"
#include "model.h"
#include "random_stream.h"
#include "text.h"
#include "well.h"

/* Where an output of hl_outputs goes: its offset there and its variable's value reference. */
typedef struct {
    size_t offset;
    size_t reference;
} output_slot;

typedef struct {
    hl_model *model;
    hl_string_state state;
    int32_t n;
    size_t output_count;
    output_slot outputs[HL_VARIABLE_COUNT];
} hook_load;

static const size_t SIZES[] = {sizeof(double), sizeof(int64_t), sizeof(int32_t), sizeof(const char *)};

/* The variable of `causality` named `name`; HL_VARIABLE_COUNT if there is none. */
static size_t variable_named(const char *name, hl_causality causality)
{
    size_t i = 0;
    while (i < HL_VARIABLE_COUNT
           && (HL_VARIABLES[i].causality != causality || strcmp(HL_VARIABLES[i].name, name) != 0)) {
        i++;
    }
    return i;
}

/* Where each field of hl_outputs goes; 0, or -1 with *message if the variable table and the
 * structure do not match (an FMU built from mismatched sources). */
static int output_slots(hook_load *h, char **message)
{
    size_t outputs = 0;
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        outputs += HL_VARIABLES[i].causality == HL_OUTPUT;
    }
    h->output_count = 0;
    for (const hl_field_layout *field = hl_outputs_layout(); field->name; field++) {
        size_t i = variable_named(field->name, HL_OUTPUT);
        if (i == HL_VARIABLE_COUNT || SIZES[HL_VARIABLES[i].type] != field->size || h->output_count == outputs) {
            *message = hl_format("hl_outputs field '%s' is not an output of this type in the variable table",
                                 field->name);
            return -1;
        }
        h->outputs[h->output_count++] = (output_slot){field->offset, i};
    }
    if (h->output_count != outputs) {
        *message = hl_format("hl_outputs has %zu fields, the variable table %zu outputs", h->output_count, outputs);
        return -1;
    }
    return 0;
}

/* The parameters as model.c takes them (hl_parameters, whose fields are named as the
 * parameters), from the variables by name; 0, or -1 with *message if the variable table and
 * the structure do not match (an FMU built from mismatched sources). */
static int parameters_of(const hl_instance *instance, hl_parameters *p, char **message)
{
    size_t fields = 0, parameters = 0;
    for (size_t i = 0; i < HL_VARIABLE_COUNT; i++) {
        parameters += HL_VARIABLES[i].causality == HL_PARAMETER;
    }
    for (const hl_field_layout *field = hl_parameters_layout(); field->name; field++, fields++) {
        size_t i = variable_named(field->name, HL_PARAMETER);
        if (i == HL_VARIABLE_COUNT || SIZES[HL_VARIABLES[i].type] != field->size) {
            *message = hl_format("hl_parameters field '%s' is not a parameter of this type in the variable table",
                                 field->name);
            return -1;
        }
        unsigned char *at = (unsigned char *)p + field->offset;
        double value = instance->real[i];
        int64_t integer = (int64_t)value;
        int32_t boolean = value != 0.0;
        const char *text = instance->string[i];
        const void *from[] = {&value, &integer, &boolean, &text};
        memcpy(at, from[HL_VARIABLES[i].type], field->size);
    }
    if (fields != parameters) {
        *message = hl_format("hl_parameters has %zu fields, the variable table %zu parameters", fields, parameters);
        return -1;
    }
    return 0;
}

static void free_hook_load(hook_load *h)
{
    hl_model_free(h->model);
    free(h->state.displacement);
    free(h->state.velocity);
    free(h->state.friction_noise);
    free(h->state.at_rest);
    free(h->state.generator);
    free(h);
}

int hl_model_start(hl_instance *instance, char **message)
{
    hook_load *h = calloc(1, sizeof *h);
    if (!h) {
        return -1;
    }
    hl_parameters p;
    int matching = parameters_of(instance, &p, message) == 0 && output_slots(h, message) == 0;
    h->model = matching ? hl_model_create(&p, NULL, message) : NULL;
    if (!h->model) {
        free_hook_load(h);
        return -1;
    }
    h->n = hl_model_elements(h->model)->n;
    size_t n = (size_t)h->n;
    h->state.displacement = malloc(n * sizeof(double));
    h->state.velocity = malloc(n * sizeof(double));
    h->state.friction_noise = malloc(n * sizeof(double));
    h->state.at_rest = malloc(n);
    h->state.generator = malloc(HL_GENERATOR_WORDS * sizeof(uint64_t));
    if (!h->state.displacement || !h->state.velocity || !h->state.friction_noise || !h->state.at_rest
        || !h->state.generator) {
        free_hook_load(h);
        return -1;
    }
    hl_model_initial_state(h->model, &h->state);
    if (instance->real[VR_BLOCK_DRIVE] == 2.0) {
        h->state.hook_position = instance->real[VR_BLOCK_POSITION];
    }
    instance->model = h;
    return 0;
}

void hl_model_step(hl_instance *instance, double start, double size)
{
    (void)start;
    hook_load *h = instance->model;
    const double *v = instance->real;
    hl_model_advance(h->model, &h->state, size, v[VR_BLOCK_VELOCITY], v[VR_BLOCK_ACCELERATION],
                     v[VR_PUMP_FLOW_RATE], v[VR_BLOCK_DRIVE] == 2.0, v[VR_BLOCK_POSITION]);
}

/* The outputs into the variables of their names (hl_outputs_layout; checked to match the
 * variable table by parameters_of when the model started). */
void hl_model_outputs(hl_instance *instance, double time)
{
    (void)time;
    const hook_load *h = instance->model;
    hl_outputs out;
    hl_model_read_outputs(h->model, &h->state, &out);
    for (size_t k = 0; k < h->output_count; k++) {
        const unsigned char *at = (const unsigned char *)&out + h->outputs[k].offset;
        double value;
        int64_t integer;
        int32_t boolean;
        switch (HL_VARIABLES[h->outputs[k].reference].type) {
        case HL_INTEGER:
            memcpy(&integer, at, sizeof integer);
            value = (double)integer;
            break;
        case HL_BOOLEAN:
            memcpy(&boolean, at, sizeof boolean);
            value = boolean ? 1.0 : 0.0;
            break;
        default:
            memcpy(&value, at, sizeof value);
        }
        instance->real[h->outputs[k].reference] = value;
    }
}

void hl_model_stop(hl_instance *instance)
{
    free_hook_load(instance->model);
}

/* The model's own state: the element count (int32), the displacements, velocities and
 * friction fluctuation (n doubles each), the at-rest flags (n bytes), the generator (four
 * uint64) and the state's numbers (hl_string_state from hook_position on). */
enum { SCALARS_OFFSET = offsetof(hl_string_state, hook_position) };

size_t hl_model_state_size(const hl_instance *instance)
{
    const hook_load *h = instance->model;
    size_t n = (size_t)h->n;
    return sizeof(int32_t) + 3 * n * sizeof(double) + n + HL_GENERATOR_WORDS * sizeof(uint64_t)
           + sizeof(hl_string_state) - SCALARS_OFFSET;
}

static unsigned char *put(unsigned char *at, const void *data, size_t size)
{
    memcpy(at, data, size);
    return at + size;
}

void hl_model_save_state(const hl_instance *instance, unsigned char *bytes)
{
    const hook_load *h = instance->model;
    const hl_string_state *s = &h->state;
    size_t n = (size_t)h->n;
    unsigned char *at = put(bytes, &h->n, sizeof h->n);
    at = put(at, s->displacement, n * sizeof(double));
    at = put(at, s->velocity, n * sizeof(double));
    at = put(at, s->friction_noise, n * sizeof(double));
    at = put(at, s->at_rest, n);
    at = put(at, s->generator, HL_GENERATOR_WORDS * sizeof(uint64_t));
    put(at, (const unsigned char *)s + SCALARS_OFFSET, sizeof(hl_string_state) - SCALARS_OFFSET);
}

static const unsigned char *take(const unsigned char *at, void *data, size_t size)
{
    memcpy(data, at, size);
    return at + size;
}

int hl_model_restore_state(hl_instance *instance, const unsigned char *bytes, size_t size)
{
    hook_load *h = instance->model;
    int32_t n_saved;
    if (size != hl_model_state_size(instance)) {
        return -1;
    }
    const unsigned char *at = take(bytes, &n_saved, sizeof n_saved);
    if (n_saved != h->n) {
        return -1;
    }
    hl_string_state *s = &h->state;
    size_t n = (size_t)h->n;
    at = take(at, s->displacement, n * sizeof(double));
    at = take(at, s->velocity, n * sizeof(double));
    at = take(at, s->friction_noise, n * sizeof(double));
    at = take(at, s->at_rest, n);
    at = take(at, s->generator, HL_GENERATOR_WORDS * sizeof(uint64_t));
    take(at, (unsigned char *)s + SCALARS_OFFSET, sizeof(hl_string_state) - SCALARS_OFFSET);
    return 0;
}
