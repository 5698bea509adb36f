/*
 * FMI 2.0 co-simulation interface of this project's Python FMUs: each function is one call of
 * fmu_instance.c into the instance's host.Instance (components/fmu/host.py), which runs the pythonfmu
 * Fmi2Slave, keeps the state machine and maps every Python error to a status and a log message.
 * python_bridge.h says why this replaces pythonfmu 0.7.0's binary and what rules keep hosts alive.
 *
 * Built by build.py against the FMI 2 headers that fmpy ships, with fmu_instance.c and python_bridge.c.
 */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_instance.h"

typedef struct {
    fmu_instance base;   /* first: an Instance is an fmu_instance */
    fmi2CallbackFunctions callbacks;
} Instance;

#define BASE(c) ((fmu_instance *)(c))

/* The FMI 2 logger takes a printf format: every message goes through "%s", so a '%' in it is harmless. */
static void log_fmi2(void *context, int status, const char *category, const char *message) {
    Instance *instance = context;
    if (instance->callbacks.logger)
        instance->callbacks.logger(instance->callbacks.componentEnvironment, instance->base.name, (fmi2Status)status,
                                   category, "%s", message);
}

/* file:///a%20b/resources -> /a b/resources (RFC 8089 forms file:/p, file:///p, file://localhost/p). */
static int resource_directory(const char *uri, char *path, size_t size) {
    if (!uri || strncmp(uri, "file:", 5) != 0) return -1;
    const char *p = uri + 5;
    if (strncmp(p, "//localhost/", 12) == 0) p += 11;
    else if (strncmp(p, "///", 3) == 0) p += 2;
    else if (strncmp(p, "//", 2) == 0) return -1;   /* another host */
    size_t n = 0;
    for (; *p && n + 1 < size; p++) {
        unsigned int code;
        if (p[0] == '%' && p[1] && p[2] && sscanf(p + 1, "%2x", &code) == 1) {
            path[n++] = (char)code;
            p += 2;
        } else {
            path[n++] = *p;
        }
    }
    while (n > 1 && path[n - 1] == '/') n--;
    path[n] = '\0';
    return n > 0 ? 0 : -1;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    char resources[4096], message[4400];
    const char *refused = NULL;
    if (fmuType != fmi2CoSimulation) {
        refused = "this FMU supports co-simulation only (fmuType is ModelExchange)";
    } else if (resource_directory(fmuResourceLocation, resources, sizeof resources) != 0) {
        snprintf(message, sizeof message, "fmuResourceLocation '%s' is not a local file URI",
                 fmuResourceLocation ? fmuResourceLocation : "(null)");
        refused = message;
    }
    if (refused) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Fatal, "logStatusFatal", "%s", refused);
        return NULL;
    }
    Instance *instance = calloc(1, sizeof *instance);
    if (!instance) return NULL;
    if (functions) instance->callbacks = *functions;
    if (fmu_start(&instance->base, instanceName, 2, resources, fmuGUID, visible, loggingOn, log_fmi2) != 0) {
        fmu_release(&instance->base);
        free(instance);
        return NULL;
    }
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    fmu_release(BASE(c));
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    return (fmi2Status)fmu_set_debug_logging(BASE(c), loggingOn, nCategories, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    return (fmi2Status)fmu_call(BASE(c), "setup_experiment", "(iddid)", (int)toleranceDefined, tolerance, startTime,
                                (int)stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return (fmi2Status)fmu_call(BASE(c), "enter_initialization_mode", NULL);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return (fmi2Status)fmu_call(BASE(c), "exit_initialization_mode", NULL);
}

fmi2Status fmi2Terminate(fmi2Component c) { return (fmi2Status)fmu_call(BASE(c), "terminate", NULL); }
fmi2Status fmi2Reset(fmi2Component c) { return (fmi2Status)fmu_call(BASE(c), "reset", NULL); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return (fmi2Status)fmu_values(BASE(c), "get_real", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return (fmi2Status)fmu_values(BASE(c), "get_integer", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return (fmi2Status)fmu_values(BASE(c), "get_boolean", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return (fmi2Status)fmu_values(BASE(c), "set_real", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return (fmi2Status)fmu_values(BASE(c), "set_integer", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    return (fmi2Status)fmu_values(BASE(c), "set_boolean", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    return (fmi2Status)fmu_get_strings(BASE(c), vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    return (fmi2Status)fmu_set_strings(BASE(c), vr, nvr, value);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return (fmi2Status)fmu_get_state(BASE(c), FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    return (fmi2Status)fmu_set_state(BASE(c), FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return (fmi2Status)fmu_free_state(BASE(c), FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    return (fmi2Status)fmu_serialized_size(BASE(c), FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    return (fmi2Status)fmu_serialize(BASE(c), FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    return (fmi2Status)fmu_deserialize(BASE(c), (const unsigned char *)serializedState, size, FMUstate);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    return (fmi2Status)fmu_call(BASE(c), "do_step", "(ddi)", currentCommunicationPoint, communicationStepSize,
                                (int)noSetFMUStatePriorToCurrentPoint);
}

/* fmi2Get*Status: host.Instance.get_status(kind, type name) returns (status, value). */
static void as_long(PyObject *value, void *out) { *(long *)out = bridge_as_long(value); }
static void as_double(PyObject *value, void *out) { *(double *)out = bridge_as_double(value); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    long found = fmi2OK;
    int status = fmu_call_value(BASE(c), "get_status", as_long, &found, "(is)", (int)s, "status");
    if (status <= fmi2Warning) *value = (fmi2Status)found;
    return (fmi2Status)status;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    double found = 0.0;
    int status = fmu_call_value(BASE(c), "get_status", as_double, &found, "(is)", (int)s, "real");
    if (status <= fmi2Warning) *value = found;
    return (fmi2Status)status;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    long found = 0;
    int status = fmu_call_value(BASE(c), "get_status", as_long, &found, "(is)", (int)s, "integer");
    if (status <= fmi2Warning) *value = (fmi2Integer)found;
    return (fmi2Status)status;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    long found = 0;
    int status = fmu_call_value(BASE(c), "get_status", as_long, &found, "(is)", (int)s, "boolean");
    if (status <= fmi2Warning) *value = found ? fmi2True : fmi2False;
    return (fmi2Status)status;
}

/* ------------------------------------------------------------------ declared unsupported in modelDescription */

static fmi2Status unsupported(fmi2Component c, const char *function) {
    return (fmi2Status)fmu_call(BASE(c), "unsupported", "(s)", function);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    *value = "";   /* no asynchronous steps, so no pending-status text (FMI 2, 4.2.3) */
    return unsupported(c, "fmi2GetStringStatus");
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
