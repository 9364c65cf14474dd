/*
 * Parsing and checking of the well's table parameters (see well.h).  The messages quote the
 * offending text as Python's repr() does and numbers as Python's format 'g' (C's %g), so that
 * they read the same in every build and every host.
 */
#include "well.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernel.h"
#include "text.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum { MAX_COLUMNS = 6, WORDS_TEXT = 128 };   /* WORDS_TEXT: room for a word column's words, listed */

/* One column of a table parameter: its name with unit, whether it may be left out (and its
 * default), and the words it accepts instead of a number (NULL-terminated; NULL: a number). */
typedef struct {
    const char *name;
    int optional;
    double default_value;
    const char *const *words;
} column;

static const char *const RESTRICTION_PARTS[] = {"all", "pipe", "bha", "shoulder", "joints", "bottom", NULL};

static const column SURVEY_COLUMNS[] = {{"md_m", 0, 0.0, NULL}, {"inclination_deg", 0, 0.0, NULL},
                                        {"azimuth_deg", 1, 0.0, NULL}};
static const column SECTION_COLUMNS[] = {{"md_top_m", 0, 0.0, NULL}, {"md_bottom_m", 0, 0.0, NULL},
                                         {"diameter_m", 0, 0.0, NULL}, {"friction_scale", 1, 1.0, NULL},
                                         {"friction_per_speed_s_per_m", 1, 0.0, NULL}};
static const column RESTRICTION_COLUMNS[] = {{"md_m", 0, 0.0, NULL}, {"length_m", 0, 0.0, NULL},
                                             {"static_force_N", 0, 0.0, NULL}, {"kinetic_force_N", 0, 0.0, NULL},
                                             {"part", 1, 0.0, RESTRICTION_PARTS}, {"min_od_m", 1, 0.0, NULL}};
/* The columns as messages list them: name, then the default in brackets for optional ones. */
static const char SURVEY_LAYOUT[] = "md_m, inclination_deg, azimuth_deg [0.0]";
static const char SECTION_LAYOUT[] = "md_top_m, md_bottom_m, diameter_m, friction_scale [1.0], "
                                     "friction_per_speed_s_per_m [0.0]";
enum { RESTRICTION_FIELDS = 6 };
static const char RESTRICTION_LAYOUT[] = "md_m, length_m, static_force_N, kinetic_force_N, part [all], min_od_m [0.0]";

/* White space as Python's str.strip() removes it (ASCII). */
static int is_space(char c)
{
    return c == ' ' || (c >= '\t' && c <= '\r') || (c >= '\x1c' && c <= '\x1f');
}

/* A copy of text[0, length) without leading and trailing white space (NULL: out of memory). */
static char *stripped(const char *text, size_t length)
{
    while (length > 0 && is_space(*text)) {
        text++;
        length--;
    }
    while (length > 0 && is_space(text[length - 1])) {
        length--;
    }
    char *copy = malloc(length + 1);
    if (copy) {
        memcpy(copy, text, length);
        copy[length] = '\0';
    }
    return copy;
}

/* The text as Python's repr() of a str quotes it (NULL: out of memory). */
static char *quoted(const char *text)
{
    char quote = strchr(text, '\'') && !strchr(text, '"') ? '"' : '\'';
    char *out = malloc(4 * strlen(text) + 3);
    if (!out) {
        return NULL;
    }
    char *at = out;
    *at++ = quote;
    for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
        if (*c == '\\' || *c == (unsigned char)quote) {
            *at++ = '\\';
            *at++ = (char)*c;
        } else if (*c == '\t' || *c == '\n' || *c == '\r') {
            *at++ = '\\';
            *at++ = *c == '\t' ? 't' : (*c == '\n' ? 'n' : 'r');
        } else if (*c < 0x20 || *c == 0x7f) {
            at += sprintf(at, "\\x%02x", *c);
        } else {
            *at++ = (char)*c;
        }
    }
    *at++ = quote;
    *at = '\0';
    return out;
}

/* Digits with single underscores between them, as Python's float() reads them; the end. */
static const char *digit_part(const char *at)
{
    if (*at < '0' || *at > '9') {
        return NULL;
    }
    while ((*at >= '0' && *at <= '9') || (*at == '_' && at[1] >= '0' && at[1] <= '9')) {
        at++;
    }
    return at;
}

/* The number a (stripped) cell holds as Python's float() reads a decimal literal; NaN for
 * anything else (infinities and NaN too: the tables accept finite numbers only). */
static double cell_number(const char *cell)
{
    const char *at = cell + (*cell == '+' || *cell == '-');
    const char *end = digit_part(at);
    if (end ? *end == '.' : *at == '.') {
        const char *fraction = digit_part((end ? end : at) + 1);
        if (!end && !fraction) {
            return NAN;
        }
        end = fraction ? fraction : (end ? end : at) + 1;
    } else if (!end) {
        return NAN;
    }
    if (*end == 'e' || *end == 'E') {
        const char *exponent = end + 1;
        exponent += *exponent == '+' || *exponent == '-';
        end = digit_part(exponent);
        if (!end) {
            return NAN;
        }
    }
    if (*end) {
        return NAN;
    }
    char *plain = malloc(strlen(cell) + 1);
    if (!plain) {
        return NAN;
    }
    char *out = plain;
    for (const char *c = cell; *c; c++) {
        if (*c != '_') {
            *out++ = *c;
        }
    }
    *out = '\0';
    double value = strtod(plain, NULL);
    free(plain);
    return value;
}

/* Parse `text` into rows of `count` numbers (a word column: the index of its word); 0, or -1
 * with *problem.  *rows is allocated with malloc (count doubles per row). */
static int parse_table(const char *parameter, const char *text, const column *columns, int count,
                       const char *layout, double **rows, int *row_count, char **problem)
{
    int required = 0;
    for (int c = 0; c < count; c++) {
        required += !columns[c].optional;
    }
    size_t capacity = 1;
    for (const char *c = text; *c; c++) {
        capacity += *c == ';';
    }
    *rows = malloc(capacity * count * sizeof(double));
    *row_count = 0;
    *problem = NULL;
    if (!*rows) {
        return -1;
    }
    const char *row_start = text;
    int number = 0;
    while (1) {
        const char *row_end = strchr(row_start, ';');
        size_t row_length = row_end ? (size_t)(row_end - row_start) : strlen(row_start);
        char *row_text = stripped(row_start, row_length);
        if (!row_text) {
            return -1;
        }
        if (*row_text) {
            number++;
            char *cells[MAX_COLUMNS + 1];
            int cell_count = 0, too_many = 0, out_of_memory = 0;
            const char *cell_start = row_start, *limit = row_start + row_length;
            while (1) {
                const char *comma = memchr(cell_start, ',', (size_t)(limit - cell_start));
                const char *cell_end = comma ? comma : limit;
                if (cell_count < MAX_COLUMNS + 1) {
                    cells[cell_count] = stripped(cell_start, (size_t)(cell_end - cell_start));
                    if (!cells[cell_count]) {
                        out_of_memory = 1;
                        break;
                    }
                    cell_count++;
                } else {
                    too_many = 1;
                }
                if (!comma) {
                    break;
                }
                cell_start = comma + 1;
            }
            int status = out_of_memory ? -1 : 0;   /* -1 with *problem NULL: out of memory */
            if (status == 0 && (too_many || cell_count < required || cell_count > count)) {
                char *shown = quoted(row_text);
                *problem = shown ? hl_format("parameter '%s', row %d (%s): expected %d to %d comma-separated "
                                             "values: %s", parameter, number, shown, required, count, layout) : NULL;
                free(shown);
                status = -1;
            }
            double *row = *rows + (size_t)*row_count * count;
            for (int c = 0; c < count && status == 0; c++) {
                if (c >= cell_count) {
                    row[c] = columns[c].default_value;
                } else if (columns[c].words) {
                    int found = -1;
                    for (int w = 0; columns[c].words[w]; w++) {
                        if (strcmp(cells[c], columns[c].words[w]) == 0) {
                            found = w;
                        }
                    }
                    if (found < 0) {
                        char *shown = quoted(cells[c]);
                        char accepted[WORDS_TEXT] = "";
                        for (int w = 0; columns[c].words[w]; w++) {
                            size_t used = strlen(accepted);
                            snprintf(accepted + used, sizeof accepted - used, "%s%s", w ? ", " : "",
                                     columns[c].words[w]);
                        }
                        *problem = shown ? hl_format("parameter '%s', row %d: %s = %s; accepted: %s", parameter,
                                                     number, columns[c].name, shown, accepted) : NULL;
                        free(shown);
                        status = -1;
                    }
                    row[c] = found;
                } else {
                    row[c] = cell_number(cells[c]);
                    if (!isfinite(row[c])) {
                        char *shown = quoted(cells[c]);
                        *problem = shown ? hl_format("parameter '%s', row %d: %s = %s is not a finite number; "
                                                     "rows are: %s", parameter, number, columns[c].name, shown,
                                                     layout) : NULL;
                        free(shown);
                        status = -1;
                    }
                }
            }
            for (int c = 0; c < cell_count; c++) {
                free(cells[c]);
            }
            if (status != 0 || cell_count == 0) {
                free(row_text);
                return -1;
            }
            (*row_count)++;
        }
        free(row_text);
        if (!row_end) {
            return 0;
        }
        row_start = row_end + 1;
    }
}

void hl_free_survey(hl_survey *survey)
{
    free(survey->md);
    free(survey->inclination);
    free(survey->azimuth);
    survey->md = survey->inclination = survey->azimuth = NULL;
}

void hl_free_annulus(hl_annulus *annulus)
{
    free(annulus->top);
    free(annulus->bottom);
    free(annulus->diameter);
    free(annulus->friction_scale);
    free(annulus->friction_per_speed);
    annulus->top = annulus->bottom = annulus->diameter = annulus->friction_scale = annulus->friction_per_speed = NULL;
}

void hl_free_restrictions(hl_restrictions *restrictions)
{
    free(restrictions->md);
    free(restrictions->length);
    free(restrictions->static_force);
    free(restrictions->kinetic_force);
    free(restrictions->part);
    free(restrictions->min_od);
    restrictions->md = restrictions->length = restrictions->static_force = restrictions->kinetic_force = NULL;
    restrictions->min_od = NULL;
    restrictions->part = NULL;
}

/* numpy's remainder of doubles: fmod with the sign of the divisor. */
static double remainder_of(double a, double b)
{
    double mod = fmod(a, b);
    if (mod != 0.0) {
        if ((b < 0) != (mod < 0)) {
            mod += b;
        }
    } else {
        mod = copysign(0.0, b);
    }
    return mod;
}

/* Degrees to radians as numpy.radians: x (pi / 180). */
static double radians(double degrees)
{
    return degrees * (M_PI / 180.0);
}

/* 0 if every number of the rows is finite, else -1 with *problem naming the first that is not. */
static int check_finite(const char *parameter, const double *rows, int count, const column *columns, int width,
                        const char *layout, char **problem)
{
    for (int r = 0; r < count; r++) {
        for (int c = 0; c < width; c++) {
            if (!isfinite(rows[(size_t)r * width + c])) {
                *problem = hl_format("parameter '%s', row %d: %s = %g is not a finite number; rows are: %s",
                                     parameter, r + 1, columns[c].name, rows[(size_t)r * width + c], layout);
                return -1;
            }
        }
    }
    return 0;
}

int hl_parse_survey(const char *text, double inclination_deg, hl_survey *survey, char **problem)
{
    double *rows;
    int count;
    memset(survey, 0, sizeof *survey);
    int status = parse_table("survey", text, SURVEY_COLUMNS, 3, SURVEY_LAYOUT, &rows, &count, problem);
    status = status == 0 ? hl_survey_from_rows(rows, count, inclination_deg, survey, problem) : status;
    free(rows);
    return status;
}

int hl_survey_from_rows(const double *given, int count, double inclination_deg, hl_survey *survey, char **problem)
{
    *problem = NULL;
    memset(survey, 0, sizeof *survey);
    if (check_finite("survey", given, count, SURVEY_COLUMNS, 3, SURVEY_LAYOUT, problem) != 0) {
        return -1;
    }
    const double vertical[3] = {0.0, inclination_deg, 0.0};
    const double *rows = count > 0 ? given : vertical;
    count = count > 0 ? count : 1;
    for (int r = 1; r < count; r++) {
        if (rows[3 * r] - rows[3 * (r - 1)] <= 0) {
            *problem = hl_format("parameter 'survey': measured depths must increase strictly from row to row");
            return -1;
        }
    }
    for (int r = 0; r < count; r++) {
        if (rows[3 * r + 1] < 0 || rows[3 * r + 1] > 180) {
            *problem = hl_format("parameter 'survey': inclination_deg accepted in [0, 180] deg");
            return -1;
        }
    }
    size_t size = (size_t)(count > 0 ? count : 1) * sizeof(double);
    survey->count = count;
    survey->md = malloc(size);
    survey->inclination = malloc(size);
    survey->azimuth = malloc(size);
    if (!survey->md || !survey->inclination || !survey->azimuth) {
        hl_free_survey(survey);
        return -1;
    }
    /* the azimuth unwrapped as numpy.unwrap does (period 2 pi): jumps of more than pi between
     * stations are taken the short way round */
    double correction = 0.0;
    for (int r = 0; r < count; r++) {
        survey->md[r] = rows[3 * r];
        survey->inclination[r] = radians(rows[3 * r + 1]);
        double azimuth = radians(rows[3 * r + 2]);
        if (r > 0) {
            double change = azimuth - radians(rows[3 * (r - 1) + 2]);
            double wrapped = remainder_of(change + M_PI, 2.0 * M_PI) - M_PI;
            if (wrapped == -M_PI && change > 0) {
                wrapped = M_PI;
            }
            double step = fabs(change) < M_PI ? 0.0 : wrapped - change;
            correction = r == 1 ? step : correction + step;
        }
        survey->azimuth[r] = r == 0 ? azimuth : azimuth + correction;
    }
    return 0;
}

/* The columns of an annulus section: top, bottom, diameter, friction scale, friction per speed. */
enum { SECTION_FIELDS = 5 };

static int compare_rows(const void *a, const void *b)
{
    const double *x = a, *y = b;
    for (int c = 0; c < SECTION_FIELDS; c++) {
        if (x[c] != y[c]) {
            return x[c] < y[c] ? -1 : 1;
        }
    }
    return 0;
}

int hl_parse_annulus(const char *text, double hole_diameter, double hole_length, hl_annulus *annulus,
                     char **problem)
{
    double *rows;
    int count;
    memset(annulus, 0, sizeof *annulus);
    int status = parse_table("annulus_sections", text, SECTION_COLUMNS, SECTION_FIELDS, SECTION_LAYOUT, &rows, &count,
                             problem);
    status = status == 0 ? hl_annulus_from_rows(rows, count, hole_diameter, hole_length, annulus, problem) : status;
    free(rows);
    return status;
}

int hl_annulus_from_rows(const double *given, int count, double hole_diameter, double hole_length,
                         hl_annulus *annulus, char **problem)
{
    *problem = NULL;
    memset(annulus, 0, sizeof *annulus);
    if (check_finite("annulus_sections", given, count, SECTION_COLUMNS, SECTION_FIELDS, SECTION_LAYOUT,
                     problem) != 0) {
        return -1;
    }
    count = count > 0 ? count : 0;
    size_t size = (size_t)count * SECTION_FIELDS * sizeof(double);
    double *rows = malloc(size > 0 ? size : 1);
    double *edges = malloc((size_t)(1 + 2 * count) * SECTION_FIELDS * sizeof(double));
    if (!rows || !edges) {
        free(rows);
        free(edges);
        return -1;
    }
    if (size > 0) {
        memcpy(rows, given, size);
    }
    qsort(rows, (size_t)count, SECTION_FIELDS * sizeof(double), compare_rows);
    int edge_count = 1;
    edges[0] = 0.0;
    edges[1] = hole_length;
    edges[2] = hole_diameter;
    edges[3] = 1.0;
    edges[4] = 0.0;
    int status = 0;
    for (int r = 0; r < count && status == 0; r++) {
        const double *row = rows + SECTION_FIELDS * r;
        double top = row[0], bottom = row[1], diameter = row[2], scale = row[3], per_speed = row[4];
        int number = r + 1;
        if (!(0.0 <= top && top < bottom && bottom <= hole_length)) {
            *problem = hl_format("parameter 'annulus_sections', section %d: need 0 <= md_top < md_bottom "
                                 "<= hole_length = %g m, got %g to %g m", number, hole_length, top, bottom);
            status = -1;
            break;
        }
        if (diameter <= 0 || scale < 0) {
            *problem = hl_format("parameter 'annulus_sections', section %d: diameter_m accepted > 0 m, "
                                 "friction_scale >= 0", number);
            status = -1;
            break;
        }
        if (per_speed < 0) {
            *problem = hl_format("parameter 'annulus_sections', section %d: friction_per_speed_s_per_m = %g s/m: "
                                 "accepted >= 0 s/m", number, per_speed);
            status = -1;
            break;
        }
        double *last = edges + SECTION_FIELDS * (--edge_count);
        double last_top = last[0], last_bottom = last[1], last_diameter = last[2], last_scale = last[3];
        double last_per_speed = last[4];
        if (top < last_top) {
            *problem = hl_format("parameter 'annulus_sections', section %d overlaps the one before it", number);
            status = -1;
            break;
        }
        double added[3][SECTION_FIELDS] = {{last_top, top, last_diameter, last_scale, last_per_speed},
                                           {top, bottom, diameter, scale, per_speed},
                                           {bottom, last_bottom, hole_diameter, 1.0, 0.0}};
        for (int k = top > last_top ? 0 : 1; k < (bottom < last_bottom ? 3 : 2); k++) {
            memcpy(edges + SECTION_FIELDS * edge_count++, added[k], sizeof added[k]);
        }
    }
    free(rows);
    if (status == 0) {
        annulus->count = edge_count;
        double **columns[SECTION_FIELDS] = {&annulus->top, &annulus->bottom, &annulus->diameter,
                                            &annulus->friction_scale, &annulus->friction_per_speed};
        for (int c = 0; c < SECTION_FIELDS; c++) {
            *columns[c] = malloc(edge_count * sizeof(double));
            status = *columns[c] ? status : -1;
        }
        for (int e = 0; e < edge_count && status == 0; e++) {
            for (int c = 0; c < SECTION_FIELDS; c++) {
                (*columns[c])[e] = edges[SECTION_FIELDS * e + c];
            }
        }
        if (status != 0) {
            hl_free_annulus(annulus);
        }
    }
    free(edges);
    return status;
}

int hl_parse_restrictions(const char *text, hl_restrictions *restrictions, char **problem)
{
    double *rows;
    int count;
    memset(restrictions, 0, sizeof *restrictions);
    if (parse_table("restrictions", text, RESTRICTION_COLUMNS, RESTRICTION_FIELDS, RESTRICTION_LAYOUT, &rows, &count, problem) != 0) {
        free(rows);
        return -1;
    }
    for (int r = 0; r < count; r++) {
        const double *row = rows + RESTRICTION_FIELDS * r;
        if (row[1] <= 0 || row[2] < 0 || row[3] < 0 || row[3] > row[2] || row[5] < 0) {
            free(rows);
            *problem = hl_format("parameter 'restrictions', row %d: accepted length_m > 0, "
                                 "0 <= kinetic_force_N <= static_force_N, min_od_m >= 0", r + 1);
            return -1;
        }
    }
    size_t size = (size_t)(count > 0 ? count : 1) * sizeof(double);
    restrictions->count = count;
    restrictions->md = malloc(size);
    restrictions->length = malloc(size);
    restrictions->static_force = malloc(size);
    restrictions->kinetic_force = malloc(size);
    restrictions->part = malloc((size_t)(count > 0 ? count : 1) * sizeof(int32_t));
    restrictions->min_od = malloc(size);
    if (!restrictions->md || !restrictions->length || !restrictions->static_force || !restrictions->kinetic_force
        || !restrictions->part || !restrictions->min_od) {
        free(rows);
        hl_free_restrictions(restrictions);
        return -1;
    }
    for (int r = 0; r < count; r++) {
        const double *row = rows + RESTRICTION_FIELDS * r;
        restrictions->md[r] = row[0];
        restrictions->length[r] = row[1];
        restrictions->static_force[r] = row[2];
        restrictions->kinetic_force[r] = row[3];
        restrictions->part[r] = (int32_t)row[4];
        restrictions->min_od[r] = row[5];
    }
    free(rows);
    return 0;
}
