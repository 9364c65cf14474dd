/*
 * The well (well.c): the list-valued parameters survey, annulus_sections and restrictions
 * parsed and checked, with messages that name the parameter, the row and what is accepted.
 *
 * Table format, the same for every table parameter: rows separated by ';', columns by ',',
 * numbers in SI units or degrees as the column list says, optional trailing columns may be
 * left out, white space is ignored, an empty string is an empty table.  Example of a two-row
 * annulus-section table: "3.21, 4.12, 0.052; 5.0, 5.5, 0.06, 1.2, 0.3".
 *
 * Positions are measured depths (MD, m) from the annulus exit, growing down-hole.
 */
#ifndef HOOKLOAD_WELL_H
#define HOOKLOAD_WELL_H

#include <stdint.h>

/* Inclination and azimuth (rad) against MD (m) at survey stations. */
typedef struct {
    int32_t count;
    double *md, *inclination, *azimuth;
} hl_survey;

/* The hole from MD 0 to hole_length as segments [top, bottom] (m) of one diameter (m),
 * friction scale (applied to in-hole friction coefficients) and friction per speed beta (s/m:
 * the BHA's kinetic friction there is mu_k N (1 + beta |v|), see hl_element_loads). */
typedef struct {
    int32_t count;
    double *top, *bottom, *diameter, *friction_scale, *friction_per_speed;
} hl_annulus;

/* Restrictions: zones [md, md + length] (m) adding a Coulomb resistance (static, kinetic; N)
 * to the part that passes (kernel.h: 0 every element, RESTRICTION_PIPE, _BHA, _SHOULDER,
 * _JOINTS, _BOTTOM), the joints only of elements whose OD is at least min_od (m). */
typedef struct {
    int32_t count;
    double *md, *length, *static_force, *kinetic_force;
    int32_t *part;
    double *min_od;
} hl_restrictions;

/* Each returns 0, or -1 with *problem a message allocated with malloc (NULL: out of memory). */
int hl_parse_survey(const char *text, double inclination_deg, hl_survey *survey, char **problem);
int hl_parse_annulus(const char *text, double hole_diameter, double hole_length, hl_annulus *annulus,
                     char **problem);
/* The same from the tables as numbers, `count` rows of all their columns one after the other
 * (survey: md_m, inclination_deg, azimuth_deg; annulus: md_top_m, md_bottom_m, diameter_m,
 * friction_scale, friction_per_speed_s_per_m), checked alike and not changed. */
int hl_survey_from_rows(const double *rows, int count, double inclination_deg, hl_survey *survey, char **problem);
int hl_annulus_from_rows(const double *rows, int count, double hole_diameter, double hole_length,
                         hl_annulus *annulus, char **problem);
int hl_parse_restrictions(const char *text, hl_restrictions *restrictions, char **problem);

void hl_free_survey(hl_survey *survey);
void hl_free_annulus(hl_annulus *annulus);
void hl_free_restrictions(hl_restrictions *restrictions);

#endif
