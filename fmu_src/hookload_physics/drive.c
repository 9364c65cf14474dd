/*
 * Surface drives: the travelling-block pull profile, position-table replay and the mud-pump
 * ramp (declared, with their types, in drive.h).
 */
#include "drive.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char HL_POSITION_TABLE_FORMAT[] =
    "'t0,x0;t1,x1;...' in s and m, at least 2 rows of finite numbers with strictly increasing "
    "times, or '' for the pull profile";

static const hl_field_layout BLOCK_KINEMATICS_LAYOUT[] = {
    HL_FIELD(hl_block_kinematics, position), HL_FIELD(hl_block_kinematics, velocity),
    HL_FIELD(hl_block_kinematics, acceleration),
    {NULL, sizeof(hl_block_kinematics), 0},
};

static const hl_field_layout PULL_PROFILE_LAYOUT[] = {
    HL_FIELD(hl_pull_profile, start_time), HL_FIELD(hl_pull_profile, cruise_start),
    HL_FIELD(hl_pull_profile, brake_start), HL_FIELD(hl_pull_profile, stop_time),
    HL_FIELD(hl_pull_profile, peak_velocity), HL_FIELD(hl_pull_profile, acceleration),
    HL_FIELD(hl_pull_profile, pull_distance),
    {NULL, sizeof(hl_pull_profile), 0},
};

const hl_field_layout *hl_block_kinematics_layout(void)
{
    return BLOCK_KINEMATICS_LAYOUT;
}

const hl_field_layout *hl_pull_profile_layout(void)
{
    return PULL_PROFILE_LAYOUT;
}

/* Block velocity of the drawworks at a motor frequency: v = k * f  (m/s = m/s/Hz * Hz). */
double hl_cruise_velocity(double motor_frequency, double velocity_per_hz)
{
    return velocity_per_hz * motor_frequency;
}

/*
 * Plan a pull at cruise velocity `cruise` (m/s) over `pull_distance` (m), starting at rest at
 * `start_time` (s) and accelerating and braking at `acceleration` (m/s2).
 * Accelerating to v takes t_a = v / a (s) and covers d_a = v^2 / (2 a) (m).  If
 * 2 d_a > D the block never reaches v; the peak is then v_p = sqrt(a D) (m/s), a triangular
 * profile (cruise_start == brake_start).  The cruise lasts t_c = (D - 2 d_a) / v_p (s).
 */
void hl_plan_pull(double start_time, double cruise, double acceleration, double pull_distance,
                  hl_pull_profile *profile)
{
    double triangle_peak = sqrt(acceleration * pull_distance);
    double peak = triangle_peak < cruise ? triangle_peak : cruise;
    double ramp = peak / acceleration;
    double cruise_time = (pull_distance - peak * ramp) / peak;
    if (!(cruise_time > 0.0)) {
        cruise_time = 0.0;
    }
    profile->start_time = start_time;
    profile->cruise_start = start_time + ramp;
    profile->brake_start = profile->cruise_start + cruise_time;
    profile->stop_time = profile->brake_start + ramp;
    profile->peak_velocity = peak;
    profile->acceleration = acceleration;
    profile->pull_distance = pull_distance;
}

static void set_motion(hl_block_kinematics *motion, double position, double velocity, double acceleration)
{
    motion->position = position;
    motion->velocity = velocity;
    motion->acceleration = acceleration;
}

/*
 * Block motion of a planned pull at `time` (s), phases closed on the left:
 *   at rest:       x = 0,                          v = 0
 *   accelerating:  x = a (t - t0)^2 / 2,           v = a (t - t0)
 *   cruising:      x = x1 + v_p (t - t1),          v = v_p,  x1 = v_p (t1 - t0) / 2
 *   braking:       x = D - a (t_stop - t)^2 / 2,   v = a (t_stop - t)
 *   stopped:       x = D,                          v = 0
 * The braking phase is written from the end so that the block stops exactly at D.
 */
void hl_pull_kinematics(const hl_pull_profile *p, double time, hl_block_kinematics *motion)
{
    if (time < p->start_time) {
        set_motion(motion, 0.0, 0.0, 0.0);
    } else if (time < p->cruise_start) {
        double elapsed = time - p->start_time;
        set_motion(motion, 0.5 * p->acceleration * elapsed * elapsed, p->acceleration * elapsed, p->acceleration);
    } else if (time < p->brake_start) {
        double ramp_distance = 0.5 * p->peak_velocity * (p->cruise_start - p->start_time);
        set_motion(motion, ramp_distance + p->peak_velocity * (time - p->cruise_start), p->peak_velocity, 0.0);
    } else if (time < p->stop_time) {
        double remaining = p->stop_time - time;
        set_motion(motion, p->pull_distance - 0.5 * p->acceleration * remaining * remaining,
                   p->acceleration * remaining, -p->acceleration);
    } else {
        set_motion(motion, p->pull_distance, 0.0, 0.0);
    }
}

/* True if a position table holds nothing but white space: the pull profile is used then. */
int hl_position_table_is_empty(const char *text)
{
    for (; *text; text++) {
        if (!isspace((unsigned char)*text)) {
            return 0;
        }
    }
    return 1;
}

/* The most rows a table can have: one more than its ';' separators. */
size_t hl_position_table_capacity(const char *text)
{
    size_t rows = 1;
    for (; *text; text++) {
        rows += *text == ';';
    }
    return rows;
}

/* One number filling [start, end) but for white space around it: decimal notation, 'inf' or
 * 'nan' (no hexadecimal, no 'nan(...)'); 0 if the field is anything else. */
static int parse_number(const char *start, const char *end, double *value)
{
    for (const char *c = start; c < end; c++) {
        if (*c == 'x' || *c == 'X' || *c == '(') {
            return 0;
        }
    }
    char *stop;
    *value = strtod(start, &stop);
    if (stop == start || stop > end) {
        return 0;
    }
    while (stop < end && isspace((unsigned char)*stop)) {
        stop++;
    }
    return stop == end;
}

/*
 * Parse "t0,x0;t1,x1;..." (s, m) into `times` and `positions` (room for `capacity` rows, see
 * hl_position_table_capacity).  White space around the table, rows and numbers is ignored;
 * rows are separated by ';' (trailing ones are allowed), fields by ','.  Returns the number of
 * rows, or -1 with `message` naming the offending row unless there are at least two rows of
 * finite numbers with strictly increasing times.
 */
long hl_parse_position_table(const char *text, double *times, double *positions, size_t capacity,
                             char *message, size_t message_size)
{
    const char *begin = text, *end = text + strlen(text);
    while (begin < end && isspace((unsigned char)*begin)) {
        begin++;
    }
    while (end > begin && isspace((unsigned char)end[-1])) {
        end--;
    }
    while (end > begin && end[-1] == ';') {
        end--;
    }
    size_t count = 0;
    for (const char *row = begin;; ) {
        const char *row_end = memchr(row, ';', (size_t)(end - row));
        if (!row_end) {
            row_end = end;
        }
        const char *first = row, *last = row_end;
        while (first < last && isspace((unsigned char)*first)) {
            first++;
        }
        while (last > first && isspace((unsigned char)last[-1])) {
            last--;
        }
        int width = (int)(last - first);
        long number = (long)count + 1;
        const char *comma = memchr(first, ',', (size_t)(last - first));
        if (!comma || memchr(comma + 1, ',', (size_t)(last - comma - 1)) || count >= capacity) {
            snprintf(message, message_size, "row %ld '%.*s' does not have the form 'time,position'",
                     number, width, first);
            return -1;
        }
        double time, position;
        if (!parse_number(first, comma, &time) || !parse_number(comma + 1, last, &position)) {
            snprintf(message, message_size, "row %ld '%.*s' is not a pair of numbers", number, width, first);
            return -1;
        }
        if (!isfinite(time) || !isfinite(position)) {
            snprintf(message, message_size, "row %ld '%.*s' contains a non-finite number", number, width, first);
            return -1;
        }
        if (count > 0 && time <= times[count - 1]) {
            snprintf(message, message_size, "row %ld '%.*s': time %g s does not increase (previous row has %g s)",
                     number, width, first, time, times[count - 1]);
            return -1;
        }
        times[count] = time;
        positions[count] = position;
        count++;
        if (row_end == end) {
            break;
        }
        row = row_end + 1;
    }
    if (count < 2) {
        snprintf(message, message_size, "at least 2 rows are needed, got %zu", count);
        return -1;
    }
    return (long)count;
}

/* The message of a malformed position table `text` whose parse found `problem`; returns the
 * length of the whole message, as snprintf does (a larger buffer is needed if it is >= size). */
int hl_position_table_error(const char *text, const char *problem, char *message, size_t message_size)
{
    return snprintf(message, message_size, "parameter 'position_table' = '%s' is malformed: %s; accepted: %s",
                    text, problem, HL_POSITION_TABLE_FORMAT);
}

/*
 * Piecewise-linear replay of a position table at `time` (s).  Inside row i .. i+1:
 * x = x_i + v_i (t - t_i) with v_i = (x_(i+1) - x_i) / (t_(i+1) - t_i) (m/s), segments closed
 * on the left; before the first row and from the last one on, the block rests at the end
 * position.  The acceleration within a segment is zero: the velocity steps at every row.
 */
void hl_replay_kinematics(const double *times, const double *positions, size_t rows, double time,
                          hl_block_kinematics *motion)
{
    if (time < times[0]) {
        set_motion(motion, positions[0], 0.0, 0.0);
        return;
    }
    if (time >= times[rows - 1]) {
        set_motion(motion, positions[rows - 1], 0.0, 0.0);
        return;
    }
    size_t low = 0, high = rows;      /* the first row later than `time` lies in [low, high] */
    while (low < high) {
        size_t middle = low + (high - low) / 2;
        if (time < times[middle]) {
            high = middle;
        } else {
            low = middle + 1;
        }
    }
    size_t row = low - 1;
    double velocity = (positions[row + 1] - positions[row]) / (times[row + 1] - times[row]);
    set_motion(motion, positions[row] + velocity * (time - times[row]), velocity, 0.0);
}

/*
 * Mud-pump flow rate (m3/s) at `time` (s): zero before `start_time`, then a linear ramp
 * q = q_set (t - t0) / t_ramp over `ramp_time` (s), then the setpoint q_set.  A ramp time of
 * zero switches the pump on at `start_time`.
 */
double hl_pump_flow_rate(double setpoint, double start_time, double ramp_time, double time)
{
    if (time < start_time) {
        return 0.0;
    }
    double elapsed = time - start_time;
    if (elapsed >= ramp_time) {
        return setpoint;
    }
    return setpoint * (elapsed / ramp_time);
}
