/*
 * The hook-load model's set-up, stepping and outputs (see model.h).
 *
 * The string (thesis chapter 4, figure 12; Mme et al. 2012) is N lumped axial elements, point
 * masses joined to their neighbours by axial springs (eqs. 21-23, 31), pipe elements above and
 * BHA elements below.  Units: SI throughout (m, kg, N, s), angles in rad.
 */
#include "model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "random_stream.h"
#include "text.h"
#include "well.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

struct hl_model {
    hl_parameters parameters;       /* the texts are not kept (NULL) */
    hl_elements string;
    const hl_model *well;           /* not NULL: the survey, annulus and restrictions are this model's */
    hl_survey survey;
    hl_annulus annulus;
    hl_restrictions restrictions;
    Config config;
    double *derived;                /* one block: string_area, spring_offset, mu arrays, hole and gap areas */
    double *prepared;
    double *work;                   /* hl_advance_work_size(n) doubles of scratch memory, and the elements'
                                       geometry the steps keep (of their positions alone: every state
                                       sharing the model gets the same numbers) */
};

static const hl_field_layout PARAMETERS_LAYOUT[] = {
    HL_FIELD(hl_parameters, pipe_length), HL_FIELD(hl_parameters, pipe_od), HL_FIELD(hl_parameters, pipe_id),
    HL_FIELD(hl_parameters, pipe_linear_mass), HL_FIELD(hl_parameters, bha_length), HL_FIELD(hl_parameters, bha_od),
    HL_FIELD(hl_parameters, bha_id), HL_FIELD(hl_parameters, bha_linear_mass),
    HL_FIELD(hl_parameters, element_count), HL_FIELD(hl_parameters, bha_element_count),
    HL_FIELD(hl_parameters, steel_density), HL_FIELD(hl_parameters, youngs_modulus),
    HL_FIELD(hl_parameters, string_top_md), HL_FIELD(hl_parameters, hole_diameter),
    HL_FIELD(hl_parameters, hole_length), HL_FIELD(hl_parameters, inclination), HL_FIELD(hl_parameters, survey),
    HL_FIELD(hl_parameters, annulus_sections), HL_FIELD(hl_parameters, restrictions),
    HL_FIELD(hl_parameters, mu_static_pipe), HL_FIELD(hl_parameters, mu_kinetic_pipe),
    HL_FIELD(hl_parameters, mu_static_bha), HL_FIELD(hl_parameters, mu_kinetic_bha),
    HL_FIELD(hl_parameters, mu_static_outside), HL_FIELD(hl_parameters, mu_kinetic_outside),
    HL_FIELD(hl_parameters, friction_noise_amplitude), HL_FIELD(hl_parameters, friction_noise_interval),
    HL_FIELD(hl_parameters, friction_noise_length), HL_FIELD(hl_parameters, seed),
    HL_FIELD(hl_parameters, annulus_filled), HL_FIELD(hl_parameters, mud_density),
    HL_FIELD(hl_parameters, mud_viscosity), HL_FIELD(hl_parameters, annulus_eccentricity),
    HL_FIELD(hl_parameters, drag_model), HL_FIELD(hl_parameters, top_spring_enabled),
    HL_FIELD(hl_parameters, top_spring_stiffness), HL_FIELD(hl_parameters, top_spring_damping),
    HL_FIELD(hl_parameters, top_spring_free_length), HL_FIELD(hl_parameters, initial_top_spring_stretch),
    HL_FIELD(hl_parameters, initial_equilibrium), HL_FIELD(hl_parameters, number_of_lines),
    HL_FIELD(hl_parameters, sheave_efficiency), HL_FIELD(hl_parameters, hook_load_sensor),
    HL_FIELD(hl_parameters, block_mass), HL_FIELD(hl_parameters, gravity), HL_FIELD(hl_parameters, block_drive),
    HL_FIELD(hl_parameters, max_internal_step), HL_FIELD(hl_parameters, theta),
    HL_FIELD(hl_parameters, geometry_refresh_distance),
    {NULL, sizeof(hl_parameters), 0},
};

static const hl_field_layout SECTION_LAYOUT[] = {
    HL_FIELD(hl_section, length), HL_FIELD(hl_section, od), HL_FIELD(hl_section, id), HL_FIELD(hl_section, linear_mass),
    HL_FIELD(hl_section, element_count), HL_FIELD(hl_section, is_bha), {NULL, sizeof(hl_section), 0},
};

static const hl_field_layout ELEMENTS_LAYOUT[] = {
    HL_FIELD(hl_elements, n), HL_FIELD(hl_elements, mass), HL_FIELD(hl_elements, length), HL_FIELD(hl_elements, od),
    HL_FIELD(hl_elements, axial_stiffness), HL_FIELD(hl_elements, top0),
    HL_FIELD(hl_elements, spring), HL_FIELD(hl_elements, is_bha), {NULL, sizeof(hl_elements), 0},
};

static const hl_field_layout STRING_STATE_LAYOUT[] = {
    HL_FIELD(hl_string_state, displacement), HL_FIELD(hl_string_state, velocity),
    HL_FIELD(hl_string_state, friction_noise), HL_FIELD(hl_string_state, at_rest),
    HL_FIELD(hl_string_state, generator), HL_FIELD(hl_string_state, hook_position), HL_FIELD(hl_string_state, time),
    HL_FIELD(hl_string_state, next_noise_time), HL_FIELD(hl_string_state, block_velocity),
    HL_FIELD(hl_string_state, block_acceleration), HL_FIELD(hl_string_state, friction),
    HL_FIELD(hl_string_state, drag), HL_FIELD(hl_string_state, pressure), HL_FIELD(hl_string_state, weight),
    HL_FIELD(hl_string_state, safeguarded_steps),
    {NULL, sizeof(hl_string_state), 0},
};

static const hl_field_layout OUTPUTS_LAYOUT[] = {
    HL_FIELD(hl_outputs, hook_load), HL_FIELD(hl_outputs, deadline_tension), HL_FIELD(hl_outputs, string_top_force),
    HL_FIELD(hl_outputs, hook_position), HL_FIELD(hl_outputs, string_travel), HL_FIELD(hl_outputs, string_top_velocity),
    HL_FIELD(hl_outputs, bit_depth), HL_FIELD(hl_outputs, bit_velocity), HL_FIELD(hl_outputs, top_spring_stretch),
    HL_FIELD(hl_outputs, top_spring_length), HL_FIELD(hl_outputs, friction_force),
    HL_FIELD(hl_outputs, fluid_drag_force), HL_FIELD(hl_outputs, flow_pressure_force),
    HL_FIELD(hl_outputs, weight_component), HL_FIELD(hl_outputs, stuck_element_count),
    HL_FIELD(hl_outputs, string_stuck), {NULL, sizeof(hl_outputs), 0},
};

static const hl_field_layout TABLES_LAYOUT[] = {
    HL_FIELD(hl_tables, survey_count), HL_FIELD(hl_tables, survey), HL_FIELD(hl_tables, annulus_count),
    HL_FIELD(hl_tables, annulus), {NULL, sizeof(hl_tables), 0},
};

static const hl_field_layout STEADY_RESULT_LAYOUT[] = {
    HL_FIELD(hl_steady_result, hook_load), HL_FIELD(hl_steady_result, string_top_force),
    HL_FIELD(hl_steady_result, hook_position), HL_FIELD(hl_steady_result, status),
    HL_FIELD(hl_steady_result, element), HL_FIELD(hl_steady_result, passes), {NULL, sizeof(hl_steady_result), 0},
};

const hl_field_layout *hl_parameters_layout(void) { return PARAMETERS_LAYOUT; }
const hl_field_layout *hl_section_layout(void) { return SECTION_LAYOUT; }
const hl_field_layout *hl_elements_layout(void) { return ELEMENTS_LAYOUT; }
const hl_field_layout *hl_string_state_layout(void) { return STRING_STATE_LAYOUT; }
const hl_field_layout *hl_outputs_layout(void) { return OUTPUTS_LAYOUT; }
const hl_field_layout *hl_steady_result_layout(void) { return STEADY_RESULT_LAYOUT; }
const hl_field_layout *hl_tables_layout(void) { return TABLES_LAYOUT; }

/* -- the string ----------------------------------------------------------------------------- */

/* Steel cross-section of a tube, A = pi/4 (OD^2 - ID^2), m^2 (ID = 0 for a solid rod). */
static double steel_area(double od, double id)
{
    return M_PI / 4.0 * (pow(od, 2.0) - pow(id, 2.0));
}

int32_t hl_section_elements(const hl_section *sections, int32_t count)
{
    int64_t total = 0;
    for (int32_t s = 0; s < count; s++) {
        if (sections[s].element_count < 0) {
            return -1;
        }
        total += sections[s].element_count;
    }
    return total > INT32_MAX ? -1 : (int32_t)total;
}

/* Each section split into equal elements; a linear mass of 0 means steel density x steel
 * area.  The spring between two elements is the steel between their centres: two half
 * elements in series, k = 1 / (L_a/(2 E A_a) + L_b/(2 E A_b)) (Hooke's law, thesis eqs.
 * 16-19), N/m. */
void hl_discretise(const hl_section *sections, int32_t count, double steel_density, double youngs_modulus,
                   double string_top_md, hl_elements *string)
{
    int32_t i = 0;
    double below = 0.0;      /* the running sum of element lengths, as numpy.cumsum */
    for (int32_t s = 0; s < count; s++) {
        const hl_section *section = &sections[s];
        double area = steel_area(section->od, section->id);
        double mass_per_m = section->linear_mass > 0 ? section->linear_mass : steel_density * area;
        for (int32_t k = 0; k < section->element_count; k++, i++) {
            double length = section->length / section->element_count;
            string->length[i] = length;
            string->od[i] = section->od;
            string->mass[i] = length * mass_per_m;
            string->axial_stiffness[i] = youngs_modulus * area;
            string->is_bha[i] = (uint8_t)(section->is_bha != 0);
            string->top0[i] = string_top_md + (i == 0 ? 0.0 : below);
            below = i == 0 ? length : below + length;
        }
    }
    string->n = i;
    for (int32_t j = 0; j + 1 < i; j++) {
        double upper = string->length[j] / (2.0 * string->axial_stiffness[j]);
        double lower = string->length[j + 1] / (2.0 * string->axial_stiffness[j + 1]);
        string->spring[j] = 1.0 / (upper + lower);
    }
}

static void free_elements(hl_elements *string)
{
    free(string->mass);
    free(string->length);
    free(string->od);
    free(string->axial_stiffness);
    free(string->top0);
    free(string->spring);
    free(string->is_bha);
}

static int allocate_elements(hl_elements *string, int32_t n)
{
    size_t size = (size_t)(n > 0 ? n : 1) * sizeof(double);
    string->n = n;
    string->mass = malloc(size);
    string->length = malloc(size);
    string->od = malloc(size);
    string->axial_stiffness = malloc(size);
    string->top0 = malloc(size);
    string->spring = malloc(size);
    string->is_bha = malloc((size_t)(n > 0 ? n : 1));
    return string->mass && string->length && string->od && string->axial_stiffness
           && string->top0 && string->spring && string->is_bha ? 0 : -1;
}

/* The pipe and BHA of the parameters as elements; 0, or -1 with *problem. */
static int pipe_and_bha(const hl_parameters *p, hl_elements *string, char **problem)
{
    if (p->bha_element_count >= p->element_count) {
        *problem = hl_format("parameter 'bha_element_count' = %lld: accepted 1 to element_count - 1 = %lld",
                             (long long)p->bha_element_count, (long long)(p->element_count - 1));
        return -1;
    }
    if (p->pipe_id >= p->pipe_od) {
        *problem = hl_format("parameter 'pipe_id' = %g m: accepted [0, pipe_od = %g) m", p->pipe_id, p->pipe_od);
        return -1;
    }
    if (p->bha_id >= p->bha_od) {
        *problem = hl_format("parameter 'bha_id' = %g m: accepted [0, bha_od = %g) m", p->bha_id, p->bha_od);
        return -1;
    }
    if (p->element_count < 2 || p->element_count > 5000) {
        *problem = hl_format("parameter 'element_count' = %lld: accepted 2 to 5000", (long long)p->element_count);
        return -1;
    }
    if (p->bha_element_count < 1) {
        *problem = hl_format("parameter 'bha_element_count' = %lld: accepted 1 to element_count - 1 = %lld",
                             (long long)p->bha_element_count, (long long)(p->element_count - 1));
        return -1;
    }
    hl_section sections[2] = {
        {p->pipe_length, p->pipe_od, p->pipe_id, p->pipe_linear_mass,
         (int32_t)(p->element_count - p->bha_element_count), 0},
        {p->bha_length, p->bha_od, p->bha_id, p->bha_linear_mass, (int32_t)p->bha_element_count, 1},
    };
    if (allocate_elements(string, (int32_t)p->element_count) != 0) {
        return -1;
    }
    hl_discretise(sections, 2, p->steel_density, p->youngs_modulus, p->string_top_md, string);
    return 0;
}

static int copy_elements(const hl_elements *from, hl_elements *string, char **problem)
{
    if (from->n < 1) {
        *problem = hl_format("the string given has %d elements: accepted at least 1", (int)from->n);
        return -1;
    }
    if (allocate_elements(string, from->n) != 0) {
        return -1;
    }
    size_t size = (size_t)from->n * sizeof(double);
    memcpy(string->mass, from->mass, size);
    memcpy(string->length, from->length, size);
    memcpy(string->od, from->od, size);
    memcpy(string->axial_stiffness, from->axial_stiffness, size);
    memcpy(string->top0, from->top0, size);
    memcpy(string->spring, from->spring, size - sizeof(double));
    memcpy(string->is_bha, from->is_bha, (size_t)from->n);
    return 0;
}

/* -- cross checks of the parameters --------------------------------------------------------- */

static int check_friction(const hl_parameters *p, char **problem)
{
    const char *parts[3] = {"pipe", "bha", "outside"};
    double statics[3] = {p->mu_static_pipe, p->mu_static_bha, p->mu_static_outside};
    double kinetics[3] = {p->mu_kinetic_pipe, p->mu_kinetic_bha, p->mu_kinetic_outside};
    for (int k = 0; k < 3; k++) {
        if (statics[k] < kinetics[k]) {
            *problem = hl_format("parameter 'mu_static_%s' = %g: accepted >= mu_kinetic_%s = %g (static friction "
                                 "is not below kinetic, thesis eq. 10)", parts[k], statics[k], parts[k], kinetics[k]);
            return -1;
        }
    }
    if (p->friction_noise_amplitude > 0.0 && p->friction_noise_length == 0.0
        && p->friction_noise_interval < p->max_internal_step) {
        *problem = hl_format("parameter 'friction_noise_interval' = %g s: accepted >= max_internal_step = %g s (at "
                             "most one new draw per internal step)", p->friction_noise_interval, p->max_internal_step);
        return -1;
    }
    return 0;
}

static int check_fit(const hl_model *m, char **problem)
{
    const hl_parameters *p = &m->parameters;
    double widest = m->string.od[0], narrowest = m->annulus.diameter[0];
    for (int32_t i = 1; i < m->string.n; i++) {
        widest = m->string.od[i] > widest ? m->string.od[i] : widest;
    }
    for (int32_t s = 1; s < m->annulus.count; s++) {
        narrowest = m->annulus.diameter[s] < narrowest ? m->annulus.diameter[s] : narrowest;
    }
    if (narrowest <= widest) {
        *problem = hl_format("parameter '%s': the narrowest hole diameter %g m must exceed the string's largest OD "
                             "%g m (bha_od / pipe_od)",
                             narrowest == p->hole_diameter ? "hole_diameter" : "annulus_sections", narrowest, widest);
        return -1;
    }
    int32_t last = m->string.n - 1;
    double bottom = m->string.top0[last] + m->string.length[last];
    if (bottom > p->hole_length + 1e-12) {
        *problem = hl_format("parameter 'hole_length' = %g m: must be >= the initial bit depth string_top_md + "
                             "pipe_length + bha_length = %g m", p->hole_length, bottom);
        return -1;
    }
    return 0;
}

/* -- derived quantities --------------------------------------------------------------------- */

/* The kernel's configuration: string areas pi/4 OD^2 and hole areas pi/4 D^2 (m^2); the
 * annular gap of every element in every segment, thesis eq. 39, A = pi/4 (D_hole^2 -
 * OD_string^2) (m^2); in-hole friction of pipe or BHA; the buoyancy ratio rho_mud /
 * rho_steel of eq. 2 (0 with an empty annulus); the top spring (N/m), or without one the
 * pipe itself, 2 EA / L of the top element, and its damping (N s/m); and `work_size` doubles of
 * work memory. */
static int configure(hl_model *m, size_t work_size)
{
    const hl_parameters *p = &m->parameters;
    int32_t n = m->string.n, segments = m->annulus.count;
    size_t size = (size_t)n * 4 + (size_t)segments + (size_t)n * segments + 1;
    m->derived = calloc(size, sizeof(double));
    m->prepared = malloc(hl_prepared_size(n, segments, m->survey.count) * sizeof(double));   /* all set by hl_prepare */
    m->work = calloc(work_size, sizeof(double));
    if (!m->derived || !m->prepared || !m->work) {
        return -1;
    }
    double *string_area = m->derived, *spring_offset = string_area + n, *mu_static = spring_offset + n;
    double *mu_kinetic = mu_static + n, *hole_area = mu_kinetic + n, *gap_area = hole_area + segments;
    for (int32_t i = 0; i < n; i++) {
        double od = m->string.od[i];
        string_area[i] = M_PI / 4.0 * (od * od);
        mu_static[i] = m->string.is_bha[i] ? p->mu_static_bha : p->mu_static_pipe;
        mu_kinetic[i] = m->string.is_bha[i] ? p->mu_kinetic_bha : p->mu_kinetic_pipe;
        for (int32_t s = 0; s < segments; s++) {
            double diameter = m->annulus.diameter[s];
            gap_area[(size_t)i * segments + s] = M_PI / 4.0 * (diameter * diameter - od * od);
        }
    }
    for (int32_t s = 0; s < segments; s++) {
        double diameter = m->annulus.diameter[s];
        hole_area[s] = M_PI / 4.0 * (diameter * diameter);
    }
    Config *c = &m->config;
    c->n = n;
    c->mass = m->string.mass;
    c->length = m->string.length;
    c->top0 = m->string.top0;
    c->od = m->string.od;
    c->string_area = string_area;
    c->spring = m->string.spring;
    c->spring_offset = spring_offset;
    c->mu_static_in = mu_static;
    c->mu_kinetic_in = mu_kinetic;
    c->is_bha = m->string.is_bha;
    c->shoulder = 0;
    for (int32_t i = n - 1; i >= 0; i--) {
        c->shoulder = m->string.is_bha[i] ? i : c->shoulder;
    }
    c->mu_static_outside = p->mu_static_outside;
    c->mu_kinetic_outside = p->mu_kinetic_outside;
    c->gravity = p->gravity;
    c->mud_ratio = p->annulus_filled ? p->mud_density / p->steel_density : 0.0;
    c->hole_length = p->hole_length;
    c->survey_count = m->survey.count;
    c->survey_md = m->survey.md;
    c->survey_inclination = m->survey.inclination;
    c->survey_azimuth = m->survey.azimuth;
    c->segment_count = segments;
    c->segment_top = m->annulus.top;
    c->segment_bottom = m->annulus.bottom;
    c->segment_diameter = m->annulus.diameter;
    c->segment_scale = m->annulus.friction_scale;
    c->segment_friction_per_speed = m->annulus.friction_per_speed;
    c->hole_area = hole_area;
    c->gap_area = gap_area;
    c->prepared = m->prepared;
    c->restriction_count = m->restrictions.count;
    c->restriction_md = m->restrictions.md;
    c->restriction_length = m->restrictions.length;
    c->restriction_static = m->restrictions.static_force;
    c->restriction_kinetic = m->restrictions.kinetic_force;
    c->restriction_part = m->restrictions.part;   /* at least one entry (hl_parse_restrictions) */
    c->restriction_min_od = m->restrictions.min_od;
    c->annulus_filled = p->annulus_filled != 0;
    c->mud_density = p->mud_density;
    c->mud_viscosity = p->mud_viscosity;
    c->annulus_eccentricity = p->annulus_eccentricity;
    c->drag_model = (int32_t)p->drag_model;
    c->top_spring_enabled = p->top_spring_enabled != 0;
    c->top_spring = p->top_spring_enabled ? p->top_spring_stiffness
                                          : 2.0 * m->string.axial_stiffness[0] / m->string.length[0];
    c->top_damping = p->top_spring_enabled ? p->top_spring_damping : 0.0;
    c->top_offset = 0.0;
    c->theta = p->theta;
    c->geometry_refresh = p->geometry_refresh_distance;
    hl_prepare(c, m->well ? &m->well->config : NULL);
    return 0;
}

/* Doubles of work memory initial_stretches needs for n elements: zeros, inner tensions, loads. */
#define INITIAL_STRETCH_WORK(n) ((size_t)(LOAD_ARRAYS + 2) * (size_t)((n) > 0 ? (n) : 1))

/* Spring stretches at zero displacement, m.  With initial_equilibrium each spring carries the
 * weight component of what hangs below it (friction-free equilibrium, thesis eqs. 29-32 at
 * rest): the stretch is that load over its stiffness; otherwise the springs are unstretched
 * and the top spring has its initial stretch.  `cache` (NULL: none) receives the elements'
 * geometry at zero displacement for the steady solutions that follow (see steady_sliding). */
static void initial_stretches(hl_model *m, double *cache)
{
    Config *c = &m->config;
    double *spring_offset = m->derived + c->n;
    if (!m->parameters.initial_equilibrium) {
        c->top_offset = m->parameters.initial_top_spring_stretch;
        return;
    }
    int32_t n = c->n;
    double *zero = m->work, *inner = zero + n;
    memset(zero, 0, (size_t)n * sizeof(double));
    Loads loads;
    hl_bind_loads(&loads, inner + n, n);
    loads.inclination = loads.normal = NULL;   /* only the weights are wanted */
    if (cache) {
        Config exact = *c;
        exact.geometry_refresh = 0.0;
        hl_element_loads_cached(&exact, zero, zero, 0.0, 0.0, zero, &loads, inner, cache);
    } else {
        hl_element_loads(c, zero, zero, 0.0, 0.0, zero, &loads, inner);
    }
    const double *axial = loads.axial_weight;
    double below = 0.0;
    for (int32_t i = n - 1; i >= 0; i--) {
        below += axial[i];
        if (i > 0) {
            spring_offset[i - 1] = below / c->spring[i - 1];
        }
    }
    c->top_offset = below / c->top_spring;
}

hl_model *hl_model_create(const hl_parameters *parameters, const hl_elements *string, char **problem)
{
    return hl_model_create_tables(parameters, string, NULL, problem);
}

hl_model *hl_model_create_tables(const hl_parameters *parameters, const hl_elements *string,
                                 const hl_tables *tables, char **problem)
{
    *problem = NULL;
    hl_model *m = calloc(1, sizeof *m);
    if (!m) {
        return NULL;
    }
    m->parameters = *parameters;
    m->parameters.survey = m->parameters.annulus_sections = m->parameters.restrictions = NULL;
    const hl_parameters *p = parameters;
    int status = string ? copy_elements(string, &m->string, problem) : pipe_and_bha(p, &m->string, problem);
    status = status == 0 ? check_friction(p, problem) : status;
    if (status == 0) {
        status = tables && tables->survey ? hl_survey_from_rows(tables->survey, tables->survey_count, p->inclination,
                                                                &m->survey, problem)
                                          : hl_parse_survey(p->survey, p->inclination, &m->survey, problem);
    }
    if (status == 0) {
        status = tables && tables->annulus
                     ? hl_annulus_from_rows(tables->annulus, tables->annulus_count, p->hole_diameter, p->hole_length,
                                            &m->annulus, problem)
                     : hl_parse_annulus(p->annulus_sections, p->hole_diameter, p->hole_length, &m->annulus, problem);
    }
    status = status == 0 ? hl_parse_restrictions(p->restrictions, &m->restrictions, problem) : status;
    status = status == 0 ? check_fit(m, problem) : status;
    status = status == 0 ? configure(m, hl_advance_work_size(m->string.n)) : status;
    if (status != 0) {
        hl_model_free(m);
        return NULL;
    }
    initial_stretches(m, NULL);
    return m;
}

void hl_model_free(hl_model *m)
{
    if (!m) {
        return;
    }
    free_elements(&m->string);
    if (!m->well) {
        hl_free_survey(&m->survey);
        hl_free_annulus(&m->annulus);
        hl_free_restrictions(&m->restrictions);
    }
    free(m->derived);
    free(m->prepared);
    free(m->work);
    free(m);
}

void hl_message_free(char *message)
{
    free(message);
}

const hl_elements *hl_model_elements(const hl_model *m)
{
    return &m->string;
}

const Config *hl_model_config(const hl_model *m)
{
    return &m->config;
}

/* -- time stepping -------------------------------------------------------------------------- */

void hl_model_initial_state(const hl_model *m, hl_string_state *state)
{
    size_t n = (size_t)m->string.n;
    memset(state->displacement, 0, n * sizeof(double));
    memset(state->velocity, 0, n * sizeof(double));
    memset(state->friction_noise, 0, n * sizeof(double));
    memset(state->at_rest, 1, n);
    hl_random_seed((uint64_t)m->parameters.seed, state->generator);
    state->hook_position = state->time = state->next_noise_time = 0.0;
    state->block_velocity = state->block_acceleration = 0.0;
    state->friction = state->drag = state->pressure = state->weight = 0.0;
    state->safeguarded_steps = 0;
}

/* The friction fluctuation: a uniform draw in [-a, a) per element added to the in-hole
 * friction coefficients (thesis Appendix A: the measured friction scatters).  With
 * friction_noise_length L = 0 it is drawn anew every friction_noise_interval (s); with L > 0 it
 * belongs to the wall (a rough wall): the hole is cut into lengths of L (m) from MD 0, each with
 * its own draw, and an element takes the draw of the length its centre lies in, so it changes
 * only as the element slides and a stuck element keeps it. */
static void renew_friction_noise(const hl_model *m, hl_string_state *state)
{
    double amplitude = m->parameters.friction_noise_amplitude, length = m->parameters.friction_noise_length;
    if (amplitude > 0.0 && length > 0.0) {
        for (int32_t i = 0; i < m->string.n; i++) {
            double centre = m->string.top0[i] + 0.5 * m->string.length[i] - state->displacement[i];
            double place = fmax(fmin(floor(centre / length), 4e18), -4e18);
            state->friction_noise[i] = hl_random_at((uint64_t)m->parameters.seed, (int64_t)place, -amplitude, amplitude);
        }
        return;
    }
    while (amplitude > 0.0 && state->time >= state->next_noise_time - 1e-12) {
        for (int32_t i = 0; i < m->string.n; i++) {
            state->friction_noise[i] = hl_random_uniform(state->generator, -amplitude, amplitude);
        }
        state->next_noise_time += m->parameters.friction_noise_interval;
    }
}

void hl_model_advance(const hl_model *m, hl_string_state *state, double duration, double block_velocity,
                      double block_acceleration, double pump_flow_rate, int follow_position, double block_position)
{
    if (follow_position) {
        state->hook_position = block_position;
    }
    double count = ceil(duration / m->parameters.max_internal_step - 1e-9);
    int steps = count > 1.0 ? (int)count : 1;
    double h = duration / steps;
    double clock[2], totals[5] = {state->friction, state->drag, state->pressure, state->weight, 0.0};
    int done = 0;
    while (done < steps) {
        renew_friction_noise(m, state);
        double due = m->parameters.friction_noise_amplitude == 0.0 ? INFINITY
                     : m->parameters.friction_noise_length > 0.0 ? state->time + 0.5 * h : state->next_noise_time;
        clock[0] = state->hook_position;
        clock[1] = state->time;
        done += hl_advance(&m->config, state->displacement, state->velocity, state->at_rest, state->friction_noise,
                           clock, steps - done, h, block_velocity, pump_flow_rate, due, totals, m->work);
        state->hook_position = clock[0];
        state->time = clock[1];
        state->safeguarded_steps += (int64_t)totals[4];
    }
    state->friction = totals[0];
    state->drag = totals[1];
    state->pressure = totals[2];
    state->weight = totals[3];
    state->block_velocity = block_velocity;
    state->block_acceleration = block_acceleration;
}

void hl_model_advance_through(const hl_model *m, hl_string_state *state, int32_t count, const double *durations,
                              const double *block_velocities, const double *pump_flow_rates, double *hook_loads)
{
    hl_outputs out;
    for (int32_t k = 0; k < count; k++) {
        hl_model_advance(m, state, durations[k], block_velocities[k], 0.0, pump_flow_rates[k], 0, 0.0);
        hl_model_read_outputs(m, state, &out);
        hook_loads[k] = out.hook_load;
    }
}

/* -- outputs -------------------------------------------------------------------------------- */

/* sum_i r^i, i = 1..lines, of the line-tension ratio r across one sheave (K while hoisting,
 * 1/K while lowering, 1 at rest; see hl_deadline_tension), with r^lines into *last. */
static double reeving_sum(int64_t lines, double sheave_efficiency, double block_velocity, double *last)
{
    double ratio = block_velocity > 0.0 ? sheave_efficiency : (block_velocity < 0.0 ? 1.0 / sheave_efficiency : 1.0);
    double sum = 0.0;
    *last = 0.0;
    for (int64_t i = 1; i <= lines; i++) {
        *last = pow(ratio, (double)i);
        sum += *last;
    }
    return sum;
}

/* Deadline tension F_dl (N) for a hook load W (N) hanging on `lines` lines.  With ideal
 * sheaves this is the thesis's eq. 1, HKL = F_dl n.  With a sheave efficiency K (tension ratio
 * across one sheave in the direction the line runs; Luke & Juvkam-Wold 1992, the thesis's
 * source for eq. 1) the line tensions from the fast line to the deadline are T_i = T_fast r^i,
 * i = 1..n, with r = K while hoisting and 1/K while lowering; W = sum T_i, the deadline is the
 * n-th line, so F_dl = W r^n / sum_i r^i.  At rest r = 1: F_dl = W / n. */
double hl_deadline_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity)
{
    double last;
    double sum = reeving_sum(lines, sheave_efficiency, block_velocity, &last);
    return hook_load * last / sum;
}

/* Fast-line tension T_fast (N) for a hook load W (N) on `lines` lines, the same reeving as
 * hl_deadline_tension: W = T_fast sum_i r^i, so T_fast = W / sum_i r^i (Luke & Juvkam-Wold
 * 1992); n T_fast reads W n / sum_i K^i > W while hoisting and W n / sum_i K^-i < W while
 * lowering, the opposite of the deadline's n F_dl.  At rest W / n. */
double hl_fast_line_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity)
{
    double last;
    return hook_load / reeving_sum(lines, sheave_efficiency, block_velocity, &last);
}

/* The tension (N) of the line the hook-load sensor is on (parameter hook_load_sensor): the
 * deadline (HL_SENSOR_DEADLINE) or the fast line (HL_SENSOR_FAST_LINE). */
double hl_sensed_line_tension(double hook_load, int64_t lines, double sheave_efficiency, double block_velocity,
                              int64_t sensor)
{
    return sensor == HL_SENSOR_FAST_LINE ? hl_fast_line_tension(hook_load, lines, sheave_efficiency, block_velocity)
                                         : hl_deadline_tension(hook_load, lines, sheave_efficiency, block_velocity);
}

/* Thesis eq. 1: the hook load a rig reads, n times the tension of the line its sensor is on
 * (the deadline in the thesis: HKL = F_dl n), N. */
double hl_indicated_hook_load(double line_tension, int64_t lines)
{
    return line_tension * (double)lines;
}

/* The outputs at a state: the tension of the hook connection (thesis eq. 32, with the top
 * spring's damping while taut), the load on the hook with the block's weight and inertia
 * (eq. 20), the deadline and the hook load the sensed line reads (eq. 1), positions and velocities, the top
 * spring's stretch and length, the last step's force totals and the elements at rest. */
void hl_model_read_outputs(const hl_model *m, const hl_string_state *state, hl_outputs *out)
{
    const hl_parameters *p = &m->parameters;
    const Config *c = &m->config;
    int32_t n = m->string.n;
    double top_force = hl_top_spring_force(c, state->displacement[0], state->hook_position);
    if (top_force > 0.0) {
        top_force += c->top_damping * (state->block_velocity - state->velocity[0]);
    }
    double load = top_force + p->block_mass * (p->gravity + state->block_acceleration);
    double deadline = hl_deadline_tension(load, p->number_of_lines, p->sheave_efficiency, state->block_velocity);
    double stretch = c->top_offset + state->hook_position - state->displacement[0];
    double taut = 0.0 > stretch ? 0.0 : stretch;
    double sensed = p->hook_load_sensor == HL_SENSOR_FAST_LINE
                        ? hl_fast_line_tension(load, p->number_of_lines, p->sheave_efficiency, state->block_velocity)
                        : deadline;
    out->hook_load = hl_indicated_hook_load(sensed, p->number_of_lines);
    out->deadline_tension = deadline;
    out->string_top_force = top_force;
    out->hook_position = state->hook_position;
    out->string_travel = state->displacement[0];
    out->string_top_velocity = state->velocity[0];
    out->bit_depth = (m->string.top0[n - 1] + m->string.length[n - 1]) - state->displacement[n - 1];
    out->bit_velocity = state->velocity[n - 1];
    out->top_spring_stretch = p->top_spring_enabled ? taut : 0.0;
    out->top_spring_length = p->top_spring_free_length + taut;
    out->friction_force = state->friction;
    out->fluid_drag_force = state->drag;
    out->flow_pressure_force = state->pressure;
    out->weight_component = state->weight;
    int64_t stuck = 0;
    for (int32_t i = 0; i < n; i++) {
        stuck += state->at_rest[i] != 0;
    }
    out->stuck_element_count = stuck;
    out->string_stuck = stuck == n;
}

/* -- steady sliding ------------------------------------------------------------------------- */

#define STEADY_GEOMETRY_PASSES 20

size_t hl_steady_work_size(int32_t n)
{
    size_t elements = (size_t)(n > 0 ? n : 1);
    return (LOAD_ARRAYS + 8) * elements + hl_geometry_cache_size((int)elements);
}

/* The geometry cache at the end of steady work memory for n elements (see steady_sliding). */
static double *steady_cache(double *work, int32_t n)
{
    return work + (LOAD_ARRAYS + 8) * (size_t)(n > 0 ? n : 1);
}

/* Every element sliding at the block velocity V: the tensions of hl_steady_tensions (kernel.c,
 * thesis eqs. 29-32 at zero acceleration) from the element loads at the displacements, which
 * follow from the tensions: the string top at the travel, each spring j stretched by
 * T_(j+1) / k_j less its stretch at zero displacement (Hooke's law, eqs. 29, 31), m; loads
 * and tensions again at the new displacements until they move by at most 1e-8 (1 m + the
 * string's length), 26 um on a 2.6 km string: two passes on the field's trips, their hook loads
 * within 3e-9 of themselves (5 mN) of those a bound of 1e-12 gives with a third pass; the state
 * is that of the last pass's displacements, whose element loads its tensions balance.  The
 * hook sits where the top connection carries T_0 (eq. 32, x_hook = x_0 + T_0 / k_top - its
 * initial stretch, m); the hook load is the reading of the sensed line (eq. 1 with sheave
 * losses, hl_sensed_line_tension) of the load T_0 + m_block g (eq. 20 at zero acceleration), N.
 * With `cache` (hl_geometry_cache_size(n) doubles; NULL: none) the elements' geometry of the first
 * pass, at the string travel alone, is kept by their top's position across the solutions of one
 * call (the time stepping's cache at a refresh distance of 0: evaluated again wherever an element
 * has moved at all, and then bit for bit what it would be without the cache), so that solutions at
 * one string travel, a broomstick's pulling and lowering at a bit depth and the string hung there,
 * evaluate it once; the later passes, at each solution's own stretch, evaluate theirs.  The callers
 * pass it only for a travel the cache holds or the next point shares: keeping costs a few percent
 * of a pass that has nothing to reuse (a fit's points, each at its own travel). */
static int32_t steady_sliding(const hl_model *m, double block_velocity, double pump_flow_rate,
                              double string_travel, const double *noise, const double *friction_scale,
                              double *displacement, double *tension, double *friction, double *fluid,
                              hl_steady_result *result, double *work, double *cache)
{
    const hl_parameters *p = &m->parameters;
    const Config *c = &m->config;
    Config scaled;
    int32_t n = c->n;
    result->hook_load = result->string_top_force = result->hook_position = NAN;
    result->element = -1;
    result->passes = 0;
    result->status = HL_STEADY_OK;
    if (!isfinite(block_velocity) || block_velocity == 0.0) {
        return result->status = HL_STEADY_NOT_SLIDING;
    }
    if (!isfinite(pump_flow_rate) || !isfinite(string_travel)) {
        return result->status = HL_STEADY_BAD_INPUT;
    }
    if (friction_scale) {
        for (int32_t s = 0; s < c->segment_count; s++) {
            if (!isfinite(friction_scale[s]) || friction_scale[s] < 0.0) {
                return result->status = HL_STEADY_BAD_INPUT;
            }
        }
    }
    scaled = *c;
    scaled.segment_scale = friction_scale ? friction_scale : c->segment_scale;
    scaled.geometry_refresh = 0.0;   /* a kept geometry is that of the element where it is */
    c = &scaled;
    Loads loads;
    double *inner = hl_bind_loads(&loads, work, n);
    loads.inclination = loads.normal = NULL;   /* the tensions take the sines and their own normal forces */
    double *velocity = inner + n, *zero = velocity + n, *moved = zero + n, *spare = moved + n;
    displacement = displacement ? displacement : spare;
    tension = tension ? tension : spare + n;
    friction = friction ? friction : spare + 2 * n;
    double string_length = 0.0;
    for (int32_t i = 0; i < n; i++) {
        velocity[i] = block_velocity;
        zero[i] = 0.0;
        displacement[i] = string_travel;
        string_length += c->length[i];
    }
    double tolerance = 1e-8 * (1.0 + string_length);
    int settled = 0;
    for (int pass = 0; pass < STEADY_GEOMETRY_PASSES && !settled; pass++) {
        if (cache && pass == 0) {   /* at the string travel alone: a later pass is at this solution's stretch */
            hl_element_loads_cached(c, displacement, velocity, 0.0, pump_flow_rate, noise ? noise : zero, &loads,
                                    inner, cache);
        } else {
            hl_element_loads(c, displacement, velocity, 0.0, pump_flow_rate, noise ? noise : zero, &loads, inner);
        }
        int32_t status = hl_steady_tensions(c, &loads, block_velocity, tension, friction, &result->element);
        if (status != HL_STEADY_OK) {
            return result->status = status;
        }
        double stretched = 0.0, largest = 0.0;
        moved[0] = string_travel;
        for (int32_t i = 1; i < n; i++) {
            stretched += tension[i] / c->spring[i - 1] - c->spring_offset[i - 1];
            moved[i] = string_travel - stretched;
        }
        for (int32_t i = 0; i < n; i++) {
            largest = fmax(largest, fabs(moved[i] - displacement[i]));
        }
        settled = largest <= tolerance;
        if (!settled) {   /* settled, the displacements stay those whose element loads the tensions balance */
            memcpy(displacement, moved, (size_t)n * sizeof(double));
        }
        result->passes = pass + 1;
    }
    if (!settled) {
        return result->status = HL_STEADY_NOT_SETTLED;
    }
    if (fluid) {
        for (int32_t i = 0; i < n; i++) {
            fluid[i] = loads.drag[i] + loads.pressure[i];
        }
    }
    double top_force = tension[0];
    result->string_top_force = top_force;
    if (c->top_spring_enabled && top_force <= 0.0) {
        return result->status = HL_STEADY_TOP_SPRING_PUSHES;
    }
    result->hook_position = displacement[0] + top_force / c->top_spring - c->top_offset;
    double gain = hl_indicated_hook_load(hl_sensed_line_tension(1.0, p->number_of_lines, p->sheave_efficiency,
                                                                block_velocity, p->hook_load_sensor),
                                         p->number_of_lines);
    result->hook_load = gain * (top_force + p->block_mass * p->gravity);
    return HL_STEADY_OK;
}

int32_t hl_model_steady_sliding(const hl_model *m, double block_velocity, double pump_flow_rate,
                                double string_travel, const double *noise, const double *friction_scale,
                                double *displacement, double *tension, double *friction, double *fluid,
                                hl_steady_result *result, double *work)
{
    return steady_sliding(m, block_velocity, pump_flow_rate, string_travel, noise, friction_scale, displacement,
                          tension, friction, fluid, result, work, NULL);
}

int32_t hl_model_steady_hook_loads(const hl_model *m, int32_t count, const double *block_velocity,
                                   const double *pump_flow_rate, const double *string_travel,
                                   const double *noise, const double *friction_scale, double *hook_load,
                                   int32_t *status, double *work)
{
    int32_t failed = 0, sections = m->config.segment_count;
    double *cache = steady_cache(work, m->config.n), kept = NAN;   /* the travel whose geometry it holds */
    cache[0] = 0.0;   /* kept for this call's points only: the work memory holds nothing between calls */
    for (int32_t k = 0; k < count; k++) {
        hl_steady_result result;
        int keep = string_travel[k] == kept || (k + 1 < count && string_travel[k + 1] == string_travel[k]);
        status[k] = steady_sliding(m, block_velocity[k], pump_flow_rate[k], string_travel[k], noise,
                                   friction_scale ? friction_scale + (size_t)k * sections : NULL,
                                   NULL, NULL, NULL, NULL, &result, work, keep ? cache : NULL);
        kept = keep ? string_travel[k] : kept;
        hook_load[k] = status[k] == HL_STEADY_OK ? result.hook_load : NAN;
        failed += status[k] != HL_STEADY_OK;
    }
    return failed;
}

/* The model of another string in the well of `well`: its parameters, and its survey, annulus
 * and restrictions shared (not copied, nor parsed again), the sections (top down) split into
 * elements with the well's steel (hl_discretise), checked against the hole, configured (the
 * survey's derived quantities copied from the well's) and hung in equilibrium as
 * hl_model_create does (its geometry there into `cache`, see initial_stretches), with work memory
 * for that only: it is for steady sliding, never advanced.  NULL with *problem (NULL too: out of
 * memory). */
static hl_model *restrung(const hl_model *well, const hl_section *sections, int32_t count, double *cache,
                          char **problem)
{
    *problem = NULL;
    const hl_parameters *p = &well->parameters;
    int32_t n = hl_section_elements(sections, count);
    hl_model *m = calloc(1, sizeof *m);
    if (!m) {
        return NULL;
    }
    m->parameters = *p;
    m->well = well;
    m->survey = well->survey;
    m->annulus = well->annulus;
    m->restrictions = well->restrictions;
    int status = -1;
    if (n < 1) {
        *problem = hl_format("the string has %d elements: accepted at least 1", (int)n);
    } else if (allocate_elements(&m->string, n) == 0) {
        hl_discretise(sections, count, p->steel_density, p->youngs_modulus, p->string_top_md, &m->string);
        status = check_fit(m, problem);
    }
    status = status == 0 ? configure(m, INITIAL_STRETCH_WORK(n)) : status;   /* it is never advanced */
    if (status != 0) {
        hl_model_free(m);
        return NULL;
    }
    initial_stretches(m, cache);
    return m;
}

int32_t hl_model_steady_at_depths(const hl_model *well, const hl_section *sections, int32_t section_count,
                                  int32_t count, const double *top_length, const int32_t *top_elements,
                                  const double *block_velocity, const double *pump_flow_rate,
                                  const double *string_travel, const double *friction_scale, double *hook_load,
                                  int32_t *status)
{
    int32_t failed = 0, segments = well->config.segment_count;
    hl_section *strung = malloc((size_t)(section_count > 0 ? section_count : 1) * sizeof *strung);
    hl_model *m = NULL;
    double *work = NULL, kept = 0.0;   /* the travel whose geometry the string's cache holds */
    int built = 0;   /* the model (or its failure) is of strung's top section */
    for (int32_t k = 0; k < count; k++) {
        int usable = strung && section_count > 0 && isfinite(top_length[k]) && top_length[k] > 0.0
                     && top_elements[k] > 0;
        if (usable && !(built && top_length[k] == strung[0].length && top_elements[k] == strung[0].element_count)) {
            hl_model_free(m);
            free(work);
            memcpy(strung, sections, (size_t)section_count * sizeof *strung);
            strung[0].length = top_length[k];
            strung[0].element_count = top_elements[k];
            int32_t n = hl_section_elements(strung, section_count);
            work = malloc(hl_steady_work_size(n) * sizeof(double));
            char *problem = NULL;
            if (work) {
                steady_cache(work, n)[0] = 0.0;   /* the string's geometry, kept for its points */
                m = restrung(well, strung, section_count, steady_cache(work, n), &problem);
            } else {
                m = NULL;
            }
            free(problem);
            built = 1;
            kept = 0.0;   /* the string hung there */
        }
        if (!usable || !m || !work) {
            status[k] = HL_STEADY_NO_STRING;
            hook_load[k] = NAN;
            failed++;
            continue;
        }
        hl_steady_result result;
        int keep = string_travel[k] == kept || (k + 1 < count && top_length[k + 1] == top_length[k]
                                                && top_elements[k + 1] == top_elements[k]
                                                && string_travel[k + 1] == string_travel[k]);
        status[k] = steady_sliding(m, block_velocity[k], pump_flow_rate[k], string_travel[k], NULL,
                                   friction_scale ? friction_scale + (size_t)k * segments : NULL,
                                   NULL, NULL, NULL, NULL, &result, work,
                                   keep ? steady_cache(work, m->string.n) : NULL);
        kept = keep ? string_travel[k] : kept;
        hook_load[k] = status[k] == HL_STEADY_OK ? result.hook_load : NAN;
        failed += status[k] != HL_STEADY_OK;
    }
    hl_model_free(m);
    free(work);
    free(strung);
    return failed;
}
