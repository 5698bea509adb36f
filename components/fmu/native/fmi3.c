/*
 * FMI 3.0 co-simulation interface of this project's Python FMUs: the same instance (fmu_instance.c) and
 * the same host.Instance as FMI 2 (fmi2.c), under FMI 3's names and types. Co-simulation without event
 * mode, clocks or intermediate updates: what the FMU's modelDescription declares. The rest is refused
 * with fmi3Error and a log message naming the function.
 *
 * Built by build.py against the FMI 3 headers that fmpy ships, with fmu_instance.c and python_bridge.c.
 */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_instance.h"

typedef struct {
    fmu_instance base;   /* first: an Instance is an fmu_instance */
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
} Instance;

#define BASE(c) ((fmu_instance *)(c))

static void log_fmi3(void *context, int status, const char *category, const char *message) {
    Instance *instance = context;
    if (instance->log_message) instance->log_message(instance->environment, (fmi3Status)status, category, message);
}

static fmi3Status unsupported(fmi3Instance c, const char *function) {
    if (!c) return fmi3Error;
    return (fmi3Status)fmu_call(BASE(c), "unsupported", "(s)", function);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)earlyReturnAllowed; (void)requiredIntermediateVariables; (void)intermediateUpdate;
    char resources[4096];
    const char *refused = NULL;
    if (eventModeUsed) refused = "eventModeUsed = true, but this FMU has no event mode (hasEventMode=\"false\")";
    else if (nRequiredIntermediateVariables) refused = "this FMU provides no intermediate variables";
    else if (!resourcePath || !*resourcePath) refused = "resourcePath is empty: this FMU needs its resources folder";
    if (refused) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Fatal, "logStatusFatal", refused);
        return NULL;
    }
    size_t n = strlen(resourcePath);
    while (n > 1 && resourcePath[n - 1] == '/') n--;   /* FMI 3 gives the folder with a trailing separator */
    snprintf(resources, sizeof resources, "%.*s", (int)n, resourcePath);
    Instance *instance = calloc(1, sizeof *instance);
    if (!instance) return NULL;
    instance->environment = instanceEnvironment;
    instance->log_message = logMessage;
    if (fmu_start(&instance->base, instanceName, 3, resources, instantiationToken, visible, loggingOn,
                  log_fmi3) != 0) {
        fmu_release(&instance->base);
        free(instance);
        return NULL;
    }
    return instance;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Fatal, "logStatusFatal", "this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Fatal, "logStatusFatal", "this FMU supports co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) {
    if (!c) return;
    fmu_release(BASE(c));
    free(c);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    return (fmi3Status)fmu_set_debug_logging(BASE(c), loggingOn, nCategories, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    return (fmi3Status)fmu_call(BASE(c), "enter_initialization_mode3", "(iddid)", (int)toleranceDefined, tolerance,
                                startTime, (int)stopTimeDefined, stopTime);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    return (fmi3Status)fmu_call(BASE(c), "exit_initialization_mode", NULL);
}

fmi3Status fmi3Terminate(fmi3Instance c) { return (fmi3Status)fmu_call(BASE(c), "terminate", NULL); }
fmi3Status fmi3Reset(fmi3Instance c) { return (fmi3Status)fmu_call(BASE(c), "reset", NULL); }

/* ------------------------------------------------------------------ values: Float64, Int32, Boolean, String */

/* Scalars only: one value per reference (this FMU declares no arrays). */
static int scalar(fmi3Instance c, const char *function, size_t nValueReferences, size_t nValues) {
    if (nValueReferences == nValues) return 1;
    char message[200];
    snprintf(message, sizeof message, "%s: %zu values for %zu value references (every variable is a scalar)",
             function, nValues, nValueReferences);
    fmu_log_error(BASE(c), message);
    return 0;
}

#define VALUES(function, method, type, writable)                                                          \
    fmi3Status function(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, type values[],         \
                        size_t nValues) {                                                                  \
        if (!c || !scalar(c, #function, nvr, nValues)) return fmi3Error;                                   \
        return (fmi3Status)fmu_values(BASE(c), method, vr, nvr, values, sizeof(type), writable);           \
    }

VALUES(fmi3GetFloat64, "get_real", fmi3Float64, 1)
VALUES(fmi3GetInt32, "get_integer", fmi3Int32, 1)
VALUES(fmi3GetBoolean, "get_boolean", fmi3Boolean, 1)
VALUES(fmi3SetFloat64, "set_real", const fmi3Float64, 0)
VALUES(fmi3SetInt32, "set_integer", const fmi3Int32, 0)
VALUES(fmi3SetBoolean, "set_boolean", const fmi3Boolean, 0)

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues) {
    if (!c || !scalar(c, "fmi3GetString", nvr, nValues)) return fmi3Error;
    return (fmi3Status)fmu_get_strings(BASE(c), vr, nvr, values);
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues) {
    if (!c || !scalar(c, "fmi3SetString", nvr, nValues)) return fmi3Error;
    return (fmi3Status)fmu_set_strings(BASE(c), vr, nvr, values);
}

/* Types this FMU has no variable of: a call with references names them as unknown. */
#define NO_VARIABLES(function, type)                                                                      \
    fmi3Status function(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, type values[],         \
                        size_t nValues) {                                                                  \
        (void)vr; (void)values; (void)nValues;                                                             \
        return nvr ? unsupported(c, #function " (this FMU has no variable of this type)") : fmi3OK;       \
    }

NO_VARIABLES(fmi3GetFloat32, fmi3Float32)
NO_VARIABLES(fmi3GetInt8, fmi3Int8)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8)
NO_VARIABLES(fmi3GetInt16, fmi3Int16)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32)
NO_VARIABLES(fmi3GetInt64, fmi3Int64)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64)
NO_VARIABLES(fmi3SetFloat32, const fmi3Float32)
NO_VARIABLES(fmi3SetInt8, const fmi3Int8)
NO_VARIABLES(fmi3SetUInt8, const fmi3UInt8)
NO_VARIABLES(fmi3SetInt16, const fmi3Int16)
NO_VARIABLES(fmi3SetUInt16, const fmi3UInt16)
NO_VARIABLES(fmi3SetUInt32, const fmi3UInt32)
NO_VARIABLES(fmi3SetInt64, const fmi3Int64)
NO_VARIABLES(fmi3SetUInt64, const fmi3UInt64)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return nvr ? unsupported(c, "fmi3GetBinary (this FMU has no Binary variable)") : fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return nvr ? unsupported(c, "fmi3SetBinary (this FMU has no Binary variable)") : fmi3OK;
}

/* ------------------------------------------------------------------ FMU state */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_get_state(BASE(c), FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState FMUState) {
    return (fmi3Status)fmu_set_state(BASE(c), FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_free_state(BASE(c), FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState FMUState, size_t *size) {
    return (fmi3Status)fmu_serialized_size(BASE(c), FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
    return (fmi3Status)fmu_serialize(BASE(c), FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    return (fmi3Status)fmu_deserialize(BASE(c), serializedState, size, FMUState);
}

/* ------------------------------------------------------------------ co-simulation */

typedef struct { long terminate; double last_successful_time; } step_report;

static void read_step(PyObject *value, void *out) {   /* host.do_step3's (terminate, lastSuccessfulTime) */
    step_report *report = out;
    PyObject *terminate = bridge_tuple_item(value, 0), *last = bridge_tuple_item(value, 1);
    report->terminate = bridge_as_long(terminate);
    report->last_successful_time = bridge_as_double(last);
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    step_report report = {0, currentCommunicationPoint};
    int status = c ? fmu_call_value(BASE(c), "do_step3", read_step, &report, "(ddi)", currentCommunicationPoint,
                                    communicationStepSize, (int)noSetFMUStatePriorToCurrentPoint) : fmi3Error;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (terminateSimulation) *terminateSimulation = report.terminate ? fmi3True : fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = report.last_successful_time;
    return (fmi3Status)status;
}

/* ------------------------------------------------------------------ declared unsupported in modelDescription */

fmi3Status fmi3EnterEventMode(fmi3Instance c) { return unsupported(c, "fmi3EnterEventMode"); }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return unsupported(c, "fmi3EnterStepMode"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return unsupported(c, "fmi3EvaluateDiscreteStates"); }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime;
    return unsupported(c, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr; (void)nvr; (void)values;
    return unsupported(c, "fmi3GetClock (this FMU has no clocks)");
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr; (void)nvr; (void)values;
    return unsupported(c, "fmi3SetClock (this FMU has no clocks)");
}

#define NO_CLOCKS(function, ...)                                                                          \
    fmi3Status function(fmi3Instance c, __VA_ARGS__) { return unsupported(c, #function " (this FMU has no clocks)"); }

NO_CLOCKS(fmi3GetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
          fmi3IntervalQualifier qualifiers[])
NO_CLOCKS(fmi3GetIntervalFraction, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
          fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
NO_CLOCKS(fmi3GetShiftDecimal, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
NO_CLOCKS(fmi3GetShiftFraction, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
          fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3SetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 intervals[])
NO_CLOCKS(fmi3SetIntervalFraction, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
          const fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3SetShiftDecimal, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[])
NO_CLOCKS(fmi3SetShiftFraction, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
          const fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3ActivateModelPartition, fmi3ValueReference clockReference, fmi3Float64 activationTime)

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    return unsupported(c, "fmi3GetNumberOfVariableDependencies (dependencies are in modelDescription.xml)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return unsupported(c, "fmi3GetVariableDependencies (dependencies are in modelDescription.xml)");
}

#define NO_DERIVATIVES(function)                                                                          \
    fmi3Status function(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,            \
                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],       \
                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {                    \
        (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;             \
        (void)sensitivity; (void)nSensitivity;                                                             \
        return unsupported(c, #function);                                                                  \
    }

NO_DERIVATIVES(fmi3GetDirectionalDerivative)
NO_DERIVATIVES(fmi3GetAdjointDerivative)

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    return unsupported(c, "fmi3GetOutputDerivatives");
}

/* Model exchange only: this FMU is a co-simulation FMU. */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return unsupported(c, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) { (void)time; return unsupported(c, "fmi3SetTime"); }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation;
    return unsupported(c, "fmi3CompletedIntegratorStep");
}

#define NO_STATES(function, type)                                                                         \
    fmi3Status function(fmi3Instance c, type values[], size_t n) {                                         \
        (void)values; (void)n;                                                                             \
        return unsupported(c, #function);                                                                  \
    }

NO_STATES(fmi3SetContinuousStates, const fmi3Float64)
NO_STATES(fmi3GetContinuousStateDerivatives, fmi3Float64)
NO_STATES(fmi3GetEventIndicators, fmi3Float64)
NO_STATES(fmi3GetContinuousStates, fmi3Float64)
NO_STATES(fmi3GetNominalsOfContinuousStates, fmi3Float64)

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    (void)n;
    return unsupported(c, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    (void)n;
    return unsupported(c, "fmi3GetNumberOfContinuousStates");
}
