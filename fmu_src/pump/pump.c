/*
 * Pump, native: the mud-pump flow rate, ramped linearly from zero to its setpoint
 * (the model of pump_slave.py; the formula is hl_pump_flow_rate in drive.c).
 */
#include "cosimulation.h"
#include "drive.h"

int hl_model_start(hl_instance *instance, char **message)
{
    (void)instance;
    (void)message;
    return 0;
}

void hl_model_outputs(hl_instance *instance, double time)
{
    double *value = instance->real;
    value[VR_PUMP_FLOW_RATE] = hl_pump_flow_rate(value[VR_FLOW_RATE_SETPOINT], value[VR_START_TIME],
                                                 value[VR_RAMP_TIME], time);
}

void hl_model_stop(hl_instance *instance)
{
    (void)instance;
}
