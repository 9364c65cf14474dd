/*
 * What the FMI layer asks of a model whose outputs are closed-form functions of time and of
 * its parameters (Pump, BlockMotion): a step changes nothing but the time, and the model keeps
 * no state beyond the variables, so an FMU state holds the variables alone.
 */
#include "cosimulation.h"

/* The outputs are closed-form functions of time: a step changes nothing but the time. */
void hl_model_step(hl_instance *instance, double start, double size)
{
    (void)instance;
    (void)start;
    (void)size;
}

/* The model has no state of its own beyond the variables. */
size_t hl_model_state_size(const hl_instance *instance)
{
    (void)instance;
    return 0;
}

void hl_model_save_state(const hl_instance *instance, unsigned char *bytes)
{
    (void)instance;
    (void)bytes;
}

int hl_model_restore_state(hl_instance *instance, const unsigned char *bytes, size_t size)
{
    (void)instance;
    (void)bytes;
    return size == 0 ? 0 : -1;
}
