/*
 * BlockMotion, native: the travelling block pulled up by the drawworks, or replayed from a
 * position table (the model of block_motion_slave.py; the formulas are in drive.c).
 */
#include <stdlib.h>

#include "cosimulation.h"
#include "drive.h"

enum { PROBLEM_SIZE = 512 };

typedef struct {
    hl_pull_profile profile;
    size_t rows;                /* rows of the replayed table; 0: the pull profile */
    double *times;
    double *positions;
} block_motion;

int hl_model_start(hl_instance *instance, char **message)
{
    const double *value = instance->real;
    const char *table = instance->string[VR_POSITION_TABLE];
    block_motion *model = calloc(1, sizeof *model);
    if (!model) {
        return -1;
    }
    if (hl_position_table_is_empty(table)) {
        hl_plan_pull(value[VR_START_TIME], hl_cruise_velocity(value[VR_MOTOR_FREQUENCY], value[VR_VELOCITY_PER_HZ]),
                     value[VR_ACCELERATION], value[VR_PULL_DISTANCE], &model->profile);
        instance->model = model;
        return 0;
    }
    size_t capacity = hl_position_table_capacity(table);
    model->times = malloc(capacity * sizeof(double));
    model->positions = malloc(capacity * sizeof(double));
    char problem[PROBLEM_SIZE];
    long rows = model->times && model->positions
              ? hl_parse_position_table(table, model->times, model->positions, capacity, problem, sizeof problem)
              : -1;
    if (rows < 0) {
        if (model->times && model->positions) {
            size_t size = (size_t)hl_position_table_error(table, problem, NULL, 0) + 1;
            *message = malloc(size);
            if (*message) {
                hl_position_table_error(table, problem, *message, size);
            }
        }
        free(model->times);
        free(model->positions);
        free(model);
        return -1;
    }
    model->rows = (size_t)rows;
    instance->model = model;
    return 0;
}

void hl_model_outputs(hl_instance *instance, double time)
{
    const block_motion *model = instance->model;
    hl_block_kinematics motion;
    if (model->rows) {
        hl_replay_kinematics(model->times, model->positions, model->rows, time, &motion);
    } else {
        hl_pull_kinematics(&model->profile, time, &motion);
    }
    instance->real[VR_BLOCK_POSITION] = motion.position;
    instance->real[VR_BLOCK_VELOCITY] = motion.velocity;
    instance->real[VR_BLOCK_ACCELERATION] = motion.acceleration;
}

void hl_model_stop(hl_instance *instance)
{
    block_motion *model = instance->model;
    free(model->times);
    free(model->positions);
    free(model);
}
