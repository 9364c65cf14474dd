/*
 * The FMI 2.0 types and function types (after fmi2TypesPlatform.h and fmi2FunctionTypes.h of
 * the FMI 2.0 standard) that the project's C code uses: the front library fmi2_shim.c and the
 * C host of the tests.  Function types are named <function>_fn.
 */
#ifndef HOOKLOAD_FMI2_API_H
#define HOOKLOAD_FMI2_API_H

#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* The FMI functions that return a status: name, parameter list, argument list.  fmi2SetString
 * is listed apart so that a front library can check the text before forwarding it. */
#define FMI2_SET_STRING(X) \
    X(fmi2SetString, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]), (c, vr, nvr, value))

#define FMI2_STATUS_FUNCTIONS(X) FMI2_STATUS_FUNCTIONS_BUT_SET_STRING(X) FMI2_SET_STRING(X)

#define FMI2_STATUS_FUNCTIONS_BUT_SET_STRING(X) \
    X(fmi2SetDebugLogging, (fmi2Component instance, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]), (c, loggingOn, nCategories, categories)) \
    X(fmi2SetupExperiment, (fmi2Component instance, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime), (c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)) \
    X(fmi2EnterInitializationMode, (fmi2Component instance), (c)) \
    X(fmi2ExitInitializationMode, (fmi2Component instance), (c)) \
    X(fmi2Terminate, (fmi2Component instance), (c)) \
    X(fmi2Reset, (fmi2Component instance), (c)) \
    X(fmi2GetReal, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]), (c, vr, nvr, value)) \
    X(fmi2GetInteger, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]), (c, vr, nvr, value)) \
    X(fmi2GetBoolean, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]), (c, vr, nvr, value)) \
    X(fmi2GetString, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]), (c, vr, nvr, value)) \
    X(fmi2SetReal, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]), (c, vr, nvr, value)) \
    X(fmi2SetInteger, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]), (c, vr, nvr, value)) \
    X(fmi2SetBoolean, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]), (c, vr, nvr, value)) \
    X(fmi2GetFMUstate, (fmi2Component instance, fmi2FMUstate *state), (c, state)) \
    X(fmi2SetFMUstate, (fmi2Component instance, fmi2FMUstate state), (c, state)) \
    X(fmi2FreeFMUstate, (fmi2Component instance, fmi2FMUstate *state), (c, state)) \
    X(fmi2SerializedFMUstateSize, (fmi2Component instance, fmi2FMUstate state, size_t *size), (c, state, size)) \
    X(fmi2SerializeFMUstate, (fmi2Component instance, fmi2FMUstate state, fmi2Byte serializedState[], size_t size), (c, state, serializedState, size)) \
    X(fmi2DeSerializeFMUstate, (fmi2Component instance, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *state), (c, serializedState, size, state)) \
    X(fmi2GetDirectionalDerivative, (fmi2Component instance, const fmi2ValueReference vUnknown_ref[], size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]), (c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown)) \
    X(fmi2SetRealInputDerivatives, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], const fmi2Real value[]), (c, vr, nvr, order, value)) \
    X(fmi2GetRealOutputDerivatives, (fmi2Component instance, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[]), (c, vr, nvr, order, value)) \
    X(fmi2DoStep, (fmi2Component instance, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint), (c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)) \
    X(fmi2CancelStep, (fmi2Component instance), (c)) \
    X(fmi2GetStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Status *value), (c, s, value)) \
    X(fmi2GetRealStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Real *value), (c, s, value)) \
    X(fmi2GetIntegerStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Integer *value), (c, s, value)) \
    X(fmi2GetBooleanStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2Boolean *value), (c, s, value)) \
    X(fmi2GetStringStatus, (fmi2Component instance, const fmi2StatusKind s, fmi2String *value), (c, s, value))

#define DECLARE_STATUS_TYPE(name, params, args) typedef fmi2Status (*name##_fn) params;
FMI2_STATUS_FUNCTIONS(DECLARE_STATUS_TYPE)

typedef const char *(*fmi2GetTypesPlatform_fn)(void);
typedef const char *(*fmi2GetVersion_fn)(void);
typedef fmi2Component (*fmi2Instantiate_fn)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                            const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*fmi2FreeInstance_fn)(fmi2Component);

#endif
