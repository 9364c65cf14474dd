/*
 * The hook-load model's set-up, time stepping and outputs in C (model.c): the pythonfmu FMU
 * (model.py, through ctypes) and the native FMU (hook_load.c) build and run the model with
 * this code, so both compute every number with the same instructions.
 *
 * hl_model_create checks the parameters against each other, parses the well's tables
 * (well.c), splits the string into elements, derives what the kernel needs (kernel.c) and the
 * initial equilibrium; a state (hl_string_state) is advanced by hl_model_advance, which draws
 * the friction fluctuation (random_stream.c) and runs the kernel's steps, and read by
 * hl_model_read_outputs.  A model never changes once made: any number of states may share it.
 */
#ifndef HOOKLOAD_MODEL_H
#define HOOKLOAD_MODEL_H

#include <stddef.h>
#include <stdint.h>

#include "kernel.h"
#include "layout.h"

/* The HookLoad parameters, named and ordered as its variable table (parameters.py): Real as
 * double, Integer as int64_t, Boolean as int32_t, String as a text. */
typedef struct {
    double pipe_length, pipe_od, pipe_id, pipe_linear_mass, bha_length, bha_od, bha_id, bha_linear_mass;
    int64_t element_count, bha_element_count;
    double steel_density, youngs_modulus, string_top_md, hole_diameter, hole_length, inclination;
    const char *survey, *annulus_sections, *restrictions;
    double mu_static_pipe, mu_kinetic_pipe, mu_static_bha, mu_kinetic_bha, mu_static_outside, mu_kinetic_outside;
    double friction_noise_amplitude, friction_noise_interval, friction_noise_length;
    int64_t seed;
    int32_t annulus_filled;
    double mud_density, mud_viscosity, annulus_eccentricity;
    int64_t drag_model;
    int32_t top_spring_enabled;
    double top_spring_stiffness, top_spring_damping, top_spring_free_length, initial_top_spring_stretch;
    int32_t initial_equilibrium;
    int64_t number_of_lines;
    double sheave_efficiency;
    int64_t hook_load_sensor;
    double block_mass, gravity;
    int64_t block_drive;
    double max_internal_step, theta, geometry_refresh_distance;
} hl_parameters;

/* A tubular section of the string: length (m), outer and inner diameter (m), linear mass
 * (kg/m; 0 for steel density x steel area), how many elements it is split into, and whether it
 * belongs to the BHA (friction coefficients of the BHA, its top face the shoulder). */
typedef struct {
    double length, od, id, linear_mass;
    int32_t element_count, is_bha;
} hl_section;

/* The string as n lumped elements, top (0) to bottom, at their initial position: mass (kg),
 * length (m), outer diameter (m), axial stiffness EA (N), top MD (m), the
 * n - 1 springs between neighbours (N/m) and which elements are BHA. */
typedef struct {
    int32_t n;
    double *mass, *length, *od, *axial_stiffness, *top0, *spring;
    uint8_t *is_bha;
} hl_elements;

/* Everything that evolves: element displacements toward the exit (m), velocities (m/s),
 * which elements are at rest, the friction fluctuation and its generator (random_stream.h);
 * the hook's travel (m), the time (s), when the next fluctuation is drawn (s); the last step's
 * block velocity (m/s) and acceleration (m/s2) and its force totals, positive down-hole (N);
 * the steps whose friction problem needed the kernel's safeguard. */
typedef struct {
    double *displacement, *velocity, *friction_noise;
    uint8_t *at_rest;
    uint64_t *generator;
    double hook_position, time, next_noise_time;
    double block_velocity, block_acceleration;
    double friction, drag, pressure, weight;
    int64_t safeguarded_steps;
} hl_string_state;

/* The HookLoad outputs, named and ordered as its variable table: Integer as int64_t, Boolean
 * as int32_t. */
typedef struct {
    double hook_load, deadline_tension, string_top_force, hook_position, string_travel, string_top_velocity;
    double bit_depth, bit_velocity, top_spring_stretch, top_spring_length, friction_force, fluid_drag_force;
    double flow_pressure_force, weight_component;
    int64_t stuck_element_count;
    int32_t string_stuck;
} hl_outputs;

/* The scalars of a steady sliding state (hl_model_steady_sliding): the hook load the sensed line
 * reads (N), the tension of the hook connection (N), the hook position (m), the outcome
 * (HL_STEADY_*, kernel.h), the element it is about (a lock-up or a tension that did not
 * converge; else -1) and how many passes over the well's geometry the solution took. */
typedef struct {
    double hook_load, string_top_force, hook_position;
    int32_t status, element, passes;
} hl_steady_result;

typedef struct hl_model hl_model;

/* The layouts (layout.h) that model.py checks its mirrors against. */
const hl_field_layout *hl_parameters_layout(void);
const hl_field_layout *hl_section_layout(void);
const hl_field_layout *hl_elements_layout(void);
const hl_field_layout *hl_string_state_layout(void);
const hl_field_layout *hl_outputs_layout(void);
const hl_field_layout *hl_steady_result_layout(void);
const hl_field_layout *hl_tables_layout(void);

/* Elements of the sections together; -1 if a count is negative or the sum overflows. */
int32_t hl_section_elements(const hl_section *sections, int32_t count);
/* Split the sections (top down) into equal elements each; `string` has arrays of
 * hl_section_elements() entries (spring: one less). */
void hl_discretise(const hl_section *sections, int32_t count, double steel_density, double youngs_modulus,
                   double string_top_md, hl_elements *string);

/* The well's survey and annulus sections as numbers instead of the parameters' texts
 * (hl_survey_from_rows, hl_annulus_from_rows in well.h: rows of all their columns one after the
 * other); a NULL table: the parameter's text. */
typedef struct {
    int32_t survey_count;
    const double *survey;
    int32_t annulus_count;
    const double *annulus;
} hl_tables;

/* The model of the parameters; `string`, if not NULL, replaces the pipe and BHA they describe.
 * NULL with *problem a message allocated with malloc (NULL too: out of memory). */
hl_model *hl_model_create(const hl_parameters *parameters, const hl_elements *string, char **problem);
/* The same with the tables of `tables` (NULL: every table from its text). */
hl_model *hl_model_create_tables(const hl_parameters *parameters, const hl_elements *string,
                                 const hl_tables *tables, char **problem);
void hl_model_free(hl_model *model);
void hl_message_free(char *message);

const hl_elements *hl_model_elements(const hl_model *model);
const Config *hl_model_config(const hl_model *model);

/* Fill a state whose arrays hold n entries (generator: HL_GENERATOR_WORDS) with the start:
 * at rest, undisplaced, no fluctuation yet, the generator seeded with the parameter seed. */
void hl_model_initial_state(const hl_model *model, hl_string_state *state);

/* Advance by `duration` (s) with the block at `block_velocity` (m/s) and `block_acceleration`
 * (m/s2), the pump at `pump_flow_rate` (m3/s); with `follow_position` the hook starts the step
 * at `block_position` (m).  The model's scratch memory is used: one call at a time per model. */
void hl_model_advance(const hl_model *model, hl_string_state *state, double duration, double block_velocity,
                      double block_acceleration, double pump_flow_rate, int follow_position, double block_position);

void hl_model_read_outputs(const hl_model *model, const hl_string_state *state, hl_outputs *outputs);

/* hl_model_advance through `count` intervals in turn, `durations[k]` (s) each with the block at
 * `block_velocities[k]` (m/s) and no acceleration, the pump at `pump_flow_rates[k]` (m3/s), and the
 * hook load hl_model_read_outputs reads at the end of each into `hook_loads[k]` (N): a replay's
 * sub-steps in one call. */
void hl_model_advance_through(const hl_model *model, hl_string_state *state, int32_t count, const double *durations,
                              const double *block_velocities, const double *pump_flow_rates, double *hook_loads);

/* Doubles of work memory the steady sliding functions need for n elements. */
size_t hl_steady_work_size(int32_t n);

/* Steady sliding of every element at `block_velocity` (m/s) with `pump_flow_rate` (m3/s), the
 * string top `string_travel` (m) above its initial position (see model.c).  `noise` (n, or NULL
 * for none) is the friction fluctuation; `friction_scale` (the annulus sections' count, or NULL
 * for the model's own) replaces the sections' friction scales.  Writes the displacements (m),
 * the tension at each element's top, the kinetic friction and the mud force toward the exit (N),
 * each n long or NULL when not wanted, and `result`; returns result->status.  `work` holds
 * hl_steady_work_size(n) doubles; the model is only read, so calls may run at once on one model
 * with their own work memory. */
int32_t hl_model_steady_sliding(const hl_model *model, double block_velocity, double pump_flow_rate,
                                double string_travel, const double *noise, const double *friction_scale,
                                double *displacement, double *tension, double *friction, double *fluid,
                                hl_steady_result *result, double *work);

/* `count` steady sliding states of one model, evaluation k at block_velocity[k],
 * pump_flow_rate[k], string_travel[k] and (if not NULL) the friction scales friction_scale[k *
 * sections ..] of the annulus sections: the hook load (N; NaN without a state) and the outcome
 * into hook_load[k] and status[k].  Returns how many have no state. */
int32_t hl_model_steady_hook_loads(const hl_model *model, int32_t count, const double *block_velocity,
                                   const double *pump_flow_rate, const double *string_travel,
                                   const double *noise, const double *friction_scale, double *hook_load,
                                   int32_t *status, double *work);

/* The hook loads of steady sliding (hl_model_steady_sliding, no friction fluctuation) of `count`
 * strings in the well of `well` (its parameters, survey, annulus sections and restrictions): the
 * `sections` (top down) with the top one top_length[k] (m) long in top_elements[k] elements, at
 * block_velocity[k], pump_flow_rate[k], string_travel[k] and (if not NULL) the friction scales
 * friction_scale[k * sections ..] of the well's annulus segments.  A string is made once for a run
 * of points with the same top section (a broomstick: the points of one bit depth together).
 * Writes hook_load[k] (N; NaN without a state) and status[k] (HL_STEADY_NO_STRING: the string
 * cannot be made, a top section not > 0 m or of no elements, or not fitting the hole); returns how
 * many have no state.  `well` is only read. */
int32_t hl_model_steady_at_depths(const hl_model *well, const hl_section *sections, int32_t section_count,
                                  int32_t count, const double *top_length, const int32_t *top_elements,
                                  const double *block_velocity, const double *pump_flow_rate,
                                  const double *string_travel, const double *friction_scale, double *hook_load,
                                  int32_t *status);

/* Thesis eq. 1 and sheave losses (see model.c). */
#define HL_SENSOR_DEADLINE 1
#define HL_SENSOR_FAST_LINE 2
double hl_deadline_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity);
double hl_fast_line_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity);
double hl_sensed_line_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity,
                              int64_t sensor);
double hl_indicated_hook_load(double line_tension, int64_t lines);

#endif
