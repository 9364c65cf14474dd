/*
 * The hook-load model's configuration and per-element loads (kernel.c), shared by the set-up
 * (model.c), which fills a Config from the parameters, and by the time stepping.
 */
#ifndef HOOKLOAD_KERNEL_H
#define HOOKLOAD_KERNEL_H

#include <stddef.h>
#include <stdint.h>

/* What a restriction catches (well.c RESTRICTION_PARTS): 0 every element, or only these. */
#define RESTRICTION_PIPE 1
#define RESTRICTION_BHA 2
#define RESTRICTION_SHOULDER 3
#define RESTRICTION_JOINTS 4   /* each element's top face (its connection) of an OD of at least min_od */
#define RESTRICTION_BOTTOM 5   /* the lowest element, by the share of its length inside */

/* The mud's drag on the string's surface (parameter drag_model, parameters.py). */
#define DRAG_THESIS_EQ9 1
#define DRAG_WALL_SHEAR 2

typedef struct {
    /* the string: n elements, top to bottom, at their initial position */
    int32_t n;
    const double *mass;           /* kg */
    const double *length;         /* m */
    const double *top0;           /* m MD */
    const double *od;             /* m */
    const double *string_area;    /* m^2, pi/4 OD^2 */
    const double *spring;         /* N/m, the n - 1 springs between neighbours */
    const double *spring_offset;  /* m, their stretch at zero displacement */
    const double *mu_static_in;   /* in-hole coefficients of each element (pipe or BHA) */
    const double *mu_kinetic_in;
    const uint8_t *is_bha;
    int32_t shoulder;             /* index of the top BHA element */
    double mu_static_outside, mu_kinetic_outside;
    double gravity;               /* m/s^2 */
    double mud_ratio;             /* rho_mud / rho_steel, 0 with an empty annulus */
    double hole_length;           /* m */
    /* the survey: inclination and azimuth (rad) at MD stations (m) */
    int32_t survey_count;
    const double *survey_md, *survey_inclination, *survey_azimuth;
    /* the annulus as segments [top, bottom] (m MD), in order of MD, each ending where the next
     * begins (hl_parse_annulus, well.h), of one diameter (m), friction scale and the
     * BHA's viscous friction per unit speed beta (s/m: kinetic friction mu_k N (1 + beta |v|)) */
    int32_t segment_count;
    const double *segment_top, *segment_bottom, *segment_diameter, *segment_scale, *segment_friction_per_speed;
    const double *hole_area;      /* m^2 per segment, pi/4 D^2 */
    const double *gap_area;       /* m^2, element x segment (row-major) */
    double *prepared;             /* hl_prepared_size() doubles derived from the above by hl_prepare */
    /* restrictions: zone [md, md + length] (m), forces (N), part caught, the smallest OD (m)
     * whose joints it catches */
    int32_t restriction_count;
    const double *restriction_md, *restriction_length, *restriction_static, *restriction_kinetic;
    const int32_t *restriction_part;
    const double *restriction_min_od;
    /* mud */
    int32_t annulus_filled;
    double mud_density, mud_viscosity;   /* kg/m^3, Pa s */
    double annulus_eccentricity;         /* offset of the string's axis over its radial clearance, 0..1 */
    int32_t drag_model;                  /* DRAG_THESIS_EQ9 or DRAG_WALL_SHEAR */
    /* the hook connection */
    int32_t top_spring_enabled;
    double top_spring, top_damping, top_offset;   /* N/m, N s/m, m */
    /* the scheme */
    double theta;
    /* how far (m) an element's top moves before the steps evaluate its geometry again (0: every
     * step it has moved; see element_geometry in kernel.c) */
    double geometry_refresh;
} Config;

/* Per-element loads at one state, all n long (see element_loads). */
typedef struct {
    double *top, *bottom, *inside, *inclination, *inclination_change, *azimuth_change;
    double *weight, *axial_weight, *tension, *normal, *mu_static, *mu_kinetic, *restriction_static;
    double *restriction_kinetic, *drag, *pressure, *damping, *flow_gain, *mu_viscous, *sin_inclination;
} Loads;

#define LOAD_ARRAYS 20

/* Point the LOAD_ARRAYS arrays of `loads` into `memory` (LOAD_ARRAYS * n doubles, one array of n
 * after the other); returns the memory that follows them. */
double *hl_bind_loads(Loads *loads, double *memory, int n);

/* What hl_steady_tensions and hl_model_steady_sliding (model.c) return. */
#define HL_STEADY_OK 0
#define HL_STEADY_NOT_SLIDING 1        /* the block velocity is zero or not finite */
#define HL_STEADY_BAD_INPUT 2          /* a flow rate, string travel or friction scale not finite (or < 0) */
#define HL_STEADY_LOCKUP 3             /* an element's friction grows faster with tension than the tension */
#define HL_STEADY_NOT_CONVERGED 4      /* an element's tension did not converge */
#define HL_STEADY_NOT_SETTLED 5        /* the displacements did not settle against the well's geometry */
#define HL_STEADY_TOP_SPRING_PUSHES 6  /* the tension-only top spring would have to push */
#define HL_STEADY_NO_STRING 7          /* hl_model_steady_at_depths: the string of the point cannot be made */

size_t hl_prepared_size(int n, int segment_count, int survey_count);
void hl_prepare(Config *c, const Config *same_survey);
double hl_top_spring_force(const Config *c, double top_displacement, double hook_position);
void hl_element_loads(const Config *c, const double *x, const double *v, double hook_position,
                      double pump_flow_rate, const double *noise, Loads *out, double *inner);
size_t hl_geometry_cache_size(int n);
void hl_element_loads_cached(const Config *c, const double *x, const double *v, double hook_position,
                             double pump_flow_rate, const double *noise, Loads *out, double *inner, double *cache);
int hl_steady_tensions(const Config *c, const Loads *loads, double block_velocity, double *tension,
                       double *friction, int32_t *element);
size_t hl_advance_work_size(int n);
int hl_advance(const Config *c, double *x, double *v, uint8_t *at_rest, const double *noise, double *clock,
               int steps, double h, double block_velocity, double pump_flow_rate, double noise_due, double *totals,
               double *memory);

#endif
