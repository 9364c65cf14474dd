/*
 * Surface drives in C: the travelling-block pull profile, the replay of a position table and
 * the mud-pump ramp (drive.c).  The pythonfmu FMUs call them through ctypes (drive.py), the
 * native FMUs directly; both therefore compute every output with the same instructions.
 *
 * Every function is a closed-form expression of time, so a value at the end of a
 * communication step does not depend on the step sizes that led there.
 */
#ifndef HOOKLOAD_DRIVE_H
#define HOOKLOAD_DRIVE_H

#include <stddef.h>

#include "layout.h"

/* Position (m, upward from the start position), velocity (m/s) and acceleration (m/s2). */
typedef struct {
    double position;
    double velocity;
    double acceleration;
} hl_block_kinematics;

/* A trapezoidal pull over a fixed distance (see hl_plan_pull). */
typedef struct {
    double start_time;
    double cruise_start;
    double brake_start;
    double stop_time;
    double peak_velocity;
    double acceleration;
    double pull_distance;
} hl_pull_profile;

/* The layouts of the two structures (layout.h), which drive.py checks its mirrors against. */
const hl_field_layout *hl_block_kinematics_layout(void);
const hl_field_layout *hl_pull_profile_layout(void);

/* What the position_table parameter accepts, for error messages. */
extern const char HL_POSITION_TABLE_FORMAT[];

double hl_cruise_velocity(double motor_frequency, double velocity_per_hz);
void hl_plan_pull(double start_time, double cruise, double acceleration, double pull_distance,
                  hl_pull_profile *profile);
void hl_pull_kinematics(const hl_pull_profile *profile, double time, hl_block_kinematics *motion);

int hl_position_table_is_empty(const char *text);
size_t hl_position_table_capacity(const char *text);
long hl_parse_position_table(const char *text, double *times, double *positions, size_t capacity,
                             char *message, size_t message_size);
int hl_position_table_error(const char *text, const char *problem, char *message, size_t message_size);
void hl_replay_kinematics(const double *times, const double *positions, size_t rows, double time,
                          hl_block_kinematics *motion);

double hl_pump_flow_rate(double setpoint, double start_time, double ramp_time, double time);

#endif
