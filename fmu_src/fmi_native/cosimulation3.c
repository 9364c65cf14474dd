/*
 * The FMI 3.0 co-simulation functions of a native FMU built with `--fmi 3`: each instance is an
 * instance of the FMI 2.0 layer (cosimulation.c, compiled into the same binary with its
 * functions not exported) behind a small front, so that both versions check, step, save and
 * report alike.  Float64, Int32, Boolean and String are the FMI 2.0 Real, Integer, Boolean and
 * String variables under the same value references.  The FMU has no event mode, clocks,
 * model-exchange or scheduled-execution interface: those functions exist (importers load every
 * function of the FMI 3.0 header) and return fmi3Error with a log message saying so.
 *
 * The FMI 2.0 layer logs every message as the format "%s" and its text (cosimulation.c); the
 * front hands that text to the FMI 3.0 logger, which takes text, not a format.
 */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cosimulation.h"
#include "fmi3Functions.h"
#include "text.h"

typedef struct {
    fmi2Component layer;                    /* the FMI 2.0 instance doing the work */
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
    char *name;
} hl_front;

/* The layer's instance of an FMI 3.0 instance (NULL for none, which the layer refuses). */
static fmi2Component layer_of(fmi3Instance instance)
{
    return instance ? ((hl_front *)instance)->layer : NULL;
}

/* The FMI 2.0 logger of the layer: its text to the FMI 3.0 logger (status values agree). */
static void forward_log(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String format, ...)
{
    (void)instance_name;
    const hl_front *front = environment;
    if (!front->log_message) {
        return;
    }
    const char *text = format;
    if (strcmp(format, "%s") == 0) {
        va_list arguments;
        va_start(arguments, format);
        text = va_arg(arguments, const char *);
        va_end(arguments);
    }
    front->log_message(front->environment, (fmi3Status)status, category, text);
}

/* Log a message of the front itself (allocated with malloc, freed here). */
static void log_front(fmi3InstanceEnvironment environment, fmi3LogMessageCallback log_message, fmi3Status status,
                      char *message)
{
    if (log_message) {
        log_message(environment, status, status == fmi3Error ? "logStatusError" : "logAll",
                    message ? message : "out of memory");
    }
    free(message);
}

/* fmi3Error, with a log message, for a function this co-simulation FMU does not provide. */
static fmi3Status unsupported(fmi3Instance instance, const char *function, const char *what)
{
    hl_front *front = instance;
    if (front) {
        log_front(front->environment, front->log_message, fmi3Error,
                  hl_format("%s: %s '%s' %s", function, HL_MODEL_NAME, front->name, what));
    }
    return fmi3Error;
}

/* fmi3Error, with a log message, unless each value reference has one value (the variables are
 * scalars). */
static int scalars(hl_front *front, const char *function, size_t nValueReferences, size_t nValues)
{
    if (!front) {
        return 0;
    }
    if (nValues == nValueReferences) {
        return 1;
    }
    log_front(front->environment, front->log_message, fmi3Error,
              hl_format("%s: %zu values for %zu value references; every variable of %s is a scalar", function,
                        nValues, nValueReferences, HL_MODEL_NAME));
    return 0;
}

static fmi3Status no_variables(fmi3Instance instance, const char *function, const char *type, size_t count)
{
    return count == 0 ? fmi3OK : unsupported(instance, function, type);
}

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    return (fmi3Status)fmi2SetDebugLogging(layer_of(instance), loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    log_front(instanceEnvironment, logMessage, fmi3Error,
              hl_format("%s '%s': fmi3InstantiateModelExchange refused: %s is a co-simulation FMU only",
                        HL_MODEL_NAME, instanceName ? instanceName : "", HL_MODEL_NAME));
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    log_front(instanceEnvironment, logMessage, fmi3Error,
              hl_format("%s '%s': fmi3InstantiateScheduledExecution refused: %s is a co-simulation FMU only",
                        HL_MODEL_NAME, instanceName ? instanceName : "", HL_MODEL_NAME));
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    const char *name = instanceName ? instanceName : "";
    if (eventModeUsed || nRequiredIntermediateVariables) {
        log_front(instanceEnvironment, logMessage, fmi3Error,
                  hl_format("%s '%s': fmi3InstantiateCoSimulation refused: %s has no %s", HL_MODEL_NAME, name,
                            HL_MODEL_NAME, eventModeUsed ? "event mode" : "intermediate variables"));
        return NULL;
    }
    hl_front *front = calloc(1, sizeof *front);
    char *copy = malloc(strlen(name) + 1);
    if (!front || !copy) {
        free(front);
        free(copy);
        log_front(instanceEnvironment, logMessage, fmi3Error, NULL);
        return NULL;
    }
    memcpy(copy, name, strlen(name) + 1);
    front->environment = instanceEnvironment;
    front->log_message = logMessage;
    front->name = copy;
    const fmi2CallbackFunctions callbacks = {forward_log, calloc, free, NULL, front};
    front->layer = fmi2Instantiate(name, fmi2CoSimulation, instantiationToken, resourcePath, &callbacks, visible,
                                   loggingOn);
    if (!front->layer || hl_live_add(front) != 0) {
        fmi2FreeInstance(front->layer);
        free(front->name);
        free(front);
        return NULL;
    }
    return front;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    hl_front *front = instance;
    if (front && hl_live_remove(front)) {   /* not NULL, nor freed already */
        fmi2FreeInstance(front->layer);
        free(front->name);
        free(front);
    }
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    fmi2Status status = fmi2SetupExperiment(layer_of(instance), toleranceDefined, tolerance, startTime,
                                            stopTimeDefined, stopTime);
    return (fmi3Status)(status > fmi2Warning ? status : fmi2EnterInitializationMode(layer_of(instance)));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    return (fmi3Status)fmi2ExitInitializationMode(layer_of(instance));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterEventMode", "has no event mode");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    return (fmi3Status)fmi2Terminate(layer_of(instance));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    return (fmi3Status)fmi2Reset(layer_of(instance));
}

/* -- variables: Float64, Int32, Boolean and String are the layer's own ------------------------- */

/* The independent variable `time` (fmi3_description.py) has the value reference after the
 * variable table's last.  FMI 3.0 lets a host get the independent variable like any Float64;
 * its value is the layer's last communication point on the 1 ns grid (the experiment's start
 * from fmi3EnterInitializationMode on, until the first step). */
static const fmi3ValueReference TIME_REFERENCE = HL_VARIABLE_COUNT;

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3GetFloat64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        fmi2Status status = valueReferences[i] == TIME_REFERENCE
            ? fmi2GetRealStatus(front->layer, fmi2LastSuccessfulTime, &values[i])
            : fmi2GetReal(front->layer, &valueReferences[i], 1, &values[i]);
        if (status > fmi2Warning) {
            return (fmi3Status)status;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3SetFloat64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        if (valueReferences[i] == TIME_REFERENCE) {
            log_front(front->environment, front->log_message, fmi3Error,
                      hl_format("fmi3SetFloat64: 'time' is the independent variable of %s and cannot be set",
                                HL_MODEL_NAME));
            return fmi3Error;
        }
    }
    return (fmi3Status)fmi2SetReal(front->layer, valueReferences, nValueReferences, values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3GetInt32", nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)fmi2GetInteger(front->layer, valueReferences, nValueReferences, values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3SetInt32", nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)fmi2SetInteger(front->layer, valueReferences, nValueReferences, values);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Boolean values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3GetBoolean", nValueReferences, nValues)) {
        return fmi3Error;
    }
    fmi2Boolean *layer_values = calloc(nValues ? nValues : 1, sizeof *layer_values);
    if (!layer_values) {
        return unsupported(instance, "fmi3GetBoolean", "is out of memory");
    }
    fmi2Status status = fmi2GetBoolean(front->layer, valueReferences, nValueReferences, layer_values);
    for (size_t i = 0; status <= fmi2Warning && i < nValues; i++) {
        values[i] = layer_values[i] != fmi2False;
    }
    free(layer_values);
    return (fmi3Status)status;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Boolean values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3SetBoolean", nValueReferences, nValues)) {
        return fmi3Error;
    }
    fmi2Boolean *layer_values = calloc(nValues ? nValues : 1, sizeof *layer_values);
    if (!layer_values) {
        return unsupported(instance, "fmi3SetBoolean", "is out of memory");
    }
    for (size_t i = 0; i < nValues; i++) {
        layer_values[i] = values[i] ? fmi2True : fmi2False;
    }
    fmi2Status status = fmi2SetBoolean(front->layer, valueReferences, nValueReferences, layer_values);
    free(layer_values);
    return (fmi3Status)status;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         fmi3String values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3GetString", nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)fmi2GetString(front->layer, valueReferences, nValueReferences, values);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const fmi3String values[], size_t nValues)
{
    hl_front *front = instance;
    if (!scalars(front, "fmi3SetString", nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)fmi2SetString(front->layer, valueReferences, nValueReferences, values);
}

/* The types the FMU has no variable of: any value reference given is an error. */

/* fmi3Get<Type> and fmi3Set<Type> of a numeric type the FMU has no variable of */
#define HL_NO_VARIABLES(Type)                                                                            \
    fmi3Status fmi3Get##Type(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                             size_t nValueReferences, fmi3##Type values[], size_t nValues)               \
    {                                                                                                    \
        (void)valueReferences;                                                                           \
        (void)values;                                                                                    \
        (void)nValues;                                                                                   \
        return no_variables(instance, "fmi3Get" #Type, "has no " #Type " variables", nValueReferences);  \
    }                                                                                                    \
    fmi3Status fmi3Set##Type(fmi3Instance instance, const fmi3ValueReference valueReferences[],          \
                             size_t nValueReferences, const fmi3##Type values[], size_t nValues)         \
    {                                                                                                    \
        (void)valueReferences;                                                                           \
        (void)values;                                                                                    \
        (void)nValues;                                                                                   \
        return no_variables(instance, "fmi3Set" #Type, "has no " #Type " variables", nValueReferences);  \
    }

HL_NO_VARIABLES(Float32)
HL_NO_VARIABLES(Int8)
HL_NO_VARIABLES(UInt8)
HL_NO_VARIABLES(Int16)
HL_NO_VARIABLES(UInt16)
HL_NO_VARIABLES(UInt32)
HL_NO_VARIABLES(Int64)
HL_NO_VARIABLES(UInt64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_variables(instance, "fmi3GetBinary", "has no Binary variables", nValueReferences);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[])
{
    (void)valueReferences;
    (void)values;
    return no_variables(instance, "fmi3GetClock", "has no clocks", nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_variables(instance, "fmi3SetBinary", "has no Binary variables", nValueReferences);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[])
{
    (void)valueReferences;
    (void)values;
    return no_variables(instance, "fmi3SetClock", "has no clocks", nValueReferences);
}

/* -- FMU state: the layer's -------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)fmi2GetFMUstate(layer_of(instance), FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return (fmi3Status)fmi2SetFMUstate(layer_of(instance), FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)fmi2FreeFMUstate(layer_of(instance), FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    return (fmi3Status)fmi2SerializedFMUstateSize(layer_of(instance), FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    return (fmi3Status)fmi2SerializeFMUstate(layer_of(instance), FMUState, (fmi2Byte *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    return (fmi3Status)fmi2DeSerializeFMUstate(layer_of(instance), (const fmi2Byte *)serializedState, size, FMUState);
}

/* -- stepping ----------------------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    fmi2Status status = fmi2DoStep(layer_of(instance), currentCommunicationPoint, communicationStepSize,
                                   noSetFMUStatePriorToCurrentPoint);
    fmi2Real reached = currentCommunicationPoint;
    if (status <= fmi2Warning) {
        fmi2GetRealStatus(layer_of(instance), fmi2LastSuccessfulTime, &reached);
    }
    if (eventHandlingNeeded) {
        *eventHandlingNeeded = fmi3False;
    }
    if (terminateSimulation) {
        *terminateSimulation = fmi3False;
    }
    if (earlyReturn) {
        *earlyReturn = fmi3False;
    }
    if (lastSuccessfulTime) {
        *lastSuccessfulTime = reached;
    }
    return (fmi3Status)status;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterStepMode", "has no event mode: it is in step mode from the end of "
                                                      "initialisation on");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return unsupported(instance, "fmi3GetOutputDerivatives", "provides no output derivatives");
}

/* -- what a co-simulation FMU without events, clocks or derivatives does not provide ----------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies",
                       "gives its dependencies in the model description only");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies", "gives its dependencies in the model description only");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetDirectionalDerivative", "provides no directional derivatives");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative", "provides no adjoint derivatives");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterConfigurationMode", "has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3ExitConfigurationMode", "has no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalDecimal", "has no clocks");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalFraction", "has no clocks");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3GetShiftDecimal", "has no clocks");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3GetShiftFraction", "has no clocks");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    return unsupported(instance, "fmi3SetIntervalDecimal", "has no clocks");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetIntervalFraction", "has no clocks");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3SetShiftDecimal", "has no clocks");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetShiftFraction", "has no clocks");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EvaluateDiscreteStates", "has no event mode");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    return unsupported(instance, "fmi3UpdateDiscreteStates", "has no event mode");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode", "is a co-simulation FMU only");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(instance, "fmi3CompletedIntegratorStep", "is a co-simulation FMU only");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    return unsupported(instance, "fmi3SetTime", "is a co-simulation FMU only");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3SetContinuousStates", "is a co-simulation FMU only");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStateDerivatives", "is a co-simulation FMU only");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    (void)eventIndicators;
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetEventIndicators", "is a co-simulation FMU only");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStates", "is a co-simulation FMU only");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{
    (void)nominals;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates", "is a co-simulation FMU only");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetNumberOfEventIndicators", "is a co-simulation FMU only");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNumberOfContinuousStates", "is a co-simulation FMU only");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    return unsupported(instance, "fmi3ActivateModelPartition", "is a co-simulation FMU only");
}
