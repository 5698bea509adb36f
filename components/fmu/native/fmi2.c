/*
 * FMI 2.0 co-simulation interface of this project's Python FMUs: each function takes the GIL and makes one
 * call into the FMU instance's host.Instance (components/fmu/host.py), which runs the pythonfmu Fmi2Slave,
 * keeps the FMI state machine and maps every Python error to an FMI status and a log message.
 * python_bridge.h says why this replaces pythonfmu 0.7.0's binary and what rules keep hosts alive.
 *
 * Built by build.py against the FMI 2 headers that fmpy ships: cc -shared -fPIC fmi2.c python_bridge.c -ldl.
 */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "python_bridge.h"

typedef struct {
    bridge_instance bridge;
    fmi2CallbackFunctions callbacks;
    char *name;
    PyObject *strings;               /* values of the last fmi2GetString: valid until the next one */
    PyObject *serialized;            /* bytes of the last fmi2SerializedFMUstateSize ... */
    fmi2FMUstate serialized_state;   /* ... and the state they are of */
} Instance;

/* The FMI 2 logger takes a printf format: every message goes through "%s", so a '%' in it is harmless. */
static void log_fmi2(void *context, int status, const char *category, const char *message) {
    Instance *instance = context;
    if (instance->callbacks.logger)
        instance->callbacks.logger(instance->callbacks.componentEnvironment, instance->name, (fmi2Status)status,
                                   category, "%s", message);
}

static void log_error(Instance *instance, const char *message) {
    log_fmi2(instance, fmi2Error, "logStatusError", message);
}

/* Take the GIL for a call on `instance`; 0 (after logging why) when Python cannot be entered. */
static int enter(Instance *instance, const char *function, int *gil) {
    if (!instance) return 0;
    if (bridge_enter(gil)) return 1;
    char message[256];
    snprintf(message, sizeof message, "%s: the Python interpreter of this process is gone or finalizing", function);
    log_error(instance, message);
    return 0;
}

/* One call into host.Instance.<method>(format args): the common shape of most FMI functions. */
static fmi2Status call(fmi2Component c, const char *method, const char *format, ...) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, method, &gil)) return fmi2Error;
    va_list list;
    va_start(list, format);
    int status = bridge_vcall(&instance->bridge, NULL, method, format, list);
    va_end(list);
    bridge_leave(gil);
    return (fmi2Status)status;
}

/* host.Instance.<method>(value references, values) with the values as a memoryview of `values`. */
static fmi2Status call_values(fmi2Component c, const char *method, const fmi2ValueReference vr[], size_t nvr,
                              const void *values, size_t item_size, int writable) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, method, &gil)) return fmi2Error;
    PyObject *references = bridge_read_view(vr, nvr * sizeof *vr);
    PyObject *data = writable ? bridge_write_view((void *)values, nvr * item_size)
                              : bridge_read_view(values, nvr * item_size);
    int status = references && data ? bridge_call(&instance->bridge, NULL, method, "(NN)", references, data)
                                    : fmi2Fatal;
    bridge_leave(gil);
    return (fmi2Status)status;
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

static void free_instance_memory(Instance *instance) {
    free(instance->name);
    free(instance);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *instance = calloc(1, sizeof *instance);
    if (!instance) return NULL;
    if (functions) instance->callbacks = *functions;
    instance->name = strdup(instanceName ? instanceName : "");
    instance->bridge.log = log_fmi2;
    instance->bridge.log_context = instance;
    char resources[4096], message[4400];
    const char *missing = NULL;
    if (!instance->name) missing = "out of memory";
    else if (fmuType != fmi2CoSimulation) missing = "this FMU supports co-simulation only (fmuType is ModelExchange)";
    else if (resource_directory(fmuResourceLocation, resources, sizeof resources) != 0) {
        snprintf(message, sizeof message, "fmuResourceLocation '%s' is not a local file URI",
                 fmuResourceLocation ? fmuResourceLocation : "(null)");
        missing = message;
    } else {
        missing = bridge_ensure_python(resources);
    }
    int gil;
    if (!missing && !bridge_enter(&gil)) missing = "the Python interpreter of this process is gone or finalizing";
    if (missing) {
        if (instance->name) log_fmi2(instance, fmi2Fatal, "logStatusFatal", missing);
        free_instance_memory(instance);
        return NULL;
    }
    int failed = bridge_instantiate(&instance->bridge, resources, instance->name, fmuGUID ? fmuGUID : "", 2,
                                    visible, loggingOn);
    bridge_leave(gil);
    if (failed) {
        free_instance_memory(instance);
        return NULL;
    }
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *instance = c;
    int gil;
    if (!instance) return;
    if (bridge_enter(&gil)) {   /* else the interpreter is gone: its objects went with it */
        bridge_release(instance->strings);
        bridge_release(instance->serialized);
        bridge_free(&instance->bridge);
        bridge_leave(gil);
    }
    free_instance_memory(instance);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2SetDebugLogging", &gil)) return fmi2Error;
    PyObject *names = bridge_bytes_tuple(categories, nCategories);
    int status = names ? bridge_call(&instance->bridge, NULL, "set_debug_logging", "(iN)", (int)loggingOn, names)
                       : fmi2Fatal;
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    return call(c, "setup_experiment", "(iddid)", (int)toleranceDefined, tolerance, startTime,
                (int)stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return call(c, "enter_initialization_mode", NULL); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return call(c, "exit_initialization_mode", NULL); }
fmi2Status fmi2Terminate(fmi2Component c) { return call(c, "terminate", NULL); }
fmi2Status fmi2Reset(fmi2Component c) { return call(c, "reset", NULL); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return call_values(c, "get_real", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return call_values(c, "get_integer", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return call_values(c, "get_boolean", vr, nvr, value, sizeof *value, 1);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return call_values(c, "set_real", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return call_values(c, "set_integer", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    return call_values(c, "set_boolean", vr, nvr, value, sizeof *value, 0);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2GetString", &gil)) return fmi2Error;
    PyObject *strings = NULL, *references = bridge_read_view(vr, nvr * sizeof *vr);
    int status = references ? bridge_call(&instance->bridge, &strings, "get_string", "(N)", references) : fmi2Fatal;
    for (size_t i = 0; status <= fmi2Warning && i < nvr; i++) {
        value[i] = strings ? bridge_tuple_string(strings, i) : NULL;
        if (!value[i]) status = fmi2Fatal;
    }
    bridge_release(instance->strings);   /* the previous values stop being valid now, as FMI 2 allows */
    instance->strings = strings;
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2SetString", &gil)) return fmi2Error;
    PyObject *references = bridge_read_view(vr, nvr * sizeof *vr), *strings = bridge_bytes_tuple(value, nvr);
    int status = references && strings
        ? bridge_call(&instance->bridge, NULL, "set_string", "(NN)", references, strings) : fmi2Fatal;
    bridge_leave(gil);
    return (fmi2Status)status;
}

/* ------------------------------------------------------------------ FMU state: a Python object, owned */

static void forget_serialized(Instance *instance) {
    bridge_release(instance->serialized);
    instance->serialized = NULL;
    instance->serialized_state = NULL;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2GetFMUstate", &gil)) return fmi2Error;
    PyObject *state = NULL;
    int status = bridge_call(&instance->bridge, &state, "get_state", NULL);
    if (status <= fmi2Warning && state) {
        if (*FMUstate == instance->serialized_state) forget_serialized(instance);
        bridge_release((PyObject *)*FMUstate);   /* a state passed in is overwritten (FMI 2, 2.1.8) */
        *FMUstate = state;
    } else {
        bridge_release(state);
    }
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    if (!FMUstate) return call(c, "unsupported", "(s)", "fmi2SetFMUstate with a NULL state");
    return call(c, "set_state", "(O)", (PyObject *)FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *instance = c;
    int gil;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    if (!enter(instance, "fmi2FreeFMUstate", &gil)) return fmi2Error;
    if (*FMUstate == instance->serialized_state) forget_serialized(instance);
    bridge_release((PyObject *)*FMUstate);
    *FMUstate = NULL;
    bridge_leave(gil);
    return fmi2OK;
}

/* The serialized bytes of a state, computed once for the size and the copy that follows it. */
static int serialize(Instance *instance, fmi2FMUstate FMUstate, const char **buffer, size_t *size) {
    int status = fmi2OK;
    if (!FMUstate) return fmi2Error;
    if (instance->serialized_state != FMUstate) {
        PyObject *bytes = NULL;
        forget_serialized(instance);
        status = bridge_call(&instance->bridge, &bytes, "serialize", "(O)", (PyObject *)FMUstate);
        if (status > fmi2Warning) {
            bridge_release(bytes);
            return status;
        }
        instance->serialized = bytes;
        instance->serialized_state = FMUstate;
    }
    return bridge_bytes(instance->serialized, buffer, size) == 0 ? status : fmi2Fatal;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2SerializedFMUstateSize", &gil)) return fmi2Error;
    const char *buffer;
    int status = serialize(instance, FMUstate, &buffer, size);
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2SerializeFMUstate", &gil)) return fmi2Error;
    const char *buffer;
    size_t needed = 0;
    int status = serialize(instance, FMUstate, &buffer, &needed);
    if (status <= fmi2Warning && size < needed) {
        char message[200];
        snprintf(message, sizeof message, "fmi2SerializeFMUstate: the buffer holds %zu bytes, the state needs %zu "
                 "(fmi2SerializedFMUstateSize)", size, needed);
        log_error(instance, message);
        status = fmi2Error;
    } else if (status <= fmi2Warning) {
        memcpy(serializedState, buffer, needed);
    }
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2DeSerializeFMUstate", &gil)) return fmi2Error;
    PyObject *state = NULL, *bytes = bridge_new_bytes(serializedState, size);
    int status = bytes ? bridge_call(&instance->bridge, &state, "deserialize", "(N)", bytes) : fmi2Fatal;
    if (status <= fmi2Warning && state) {
        if (*FMUstate == instance->serialized_state) forget_serialized(instance);
        bridge_release((PyObject *)*FMUstate);
        *FMUstate = state;
    } else {
        bridge_release(state);
    }
    bridge_leave(gil);
    return (fmi2Status)status;
}

/* ------------------------------------------------------------------ co-simulation */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    return call(c, "do_step", "(ddi)", currentCommunicationPoint, communicationStepSize,
                (int)noSetFMUStatePriorToCurrentPoint);
}

fmi2Status fmi2CancelStep(fmi2Component c) { return call(c, "unsupported", "(s)", "fmi2CancelStep"); }

/* fmi2Get*Status: host.Instance.get_status(kind, type name) returns (status, value), converted here. */
static fmi2Status get_status(fmi2Component c, int kind, const char *type, long *integer, double *real) {
    Instance *instance = c;
    int gil;
    if (!enter(instance, "fmi2GetStatus", &gil)) return fmi2Error;
    PyObject *value = NULL;
    int status = bridge_call(&instance->bridge, &value, "get_status", "(is)", kind, type);
    if (status <= fmi2Warning) {
        if (integer) *integer = bridge_as_long(value);
        if (real) *real = bridge_as_double(value);
    }
    bridge_release(value);
    bridge_leave(gil);
    return (fmi2Status)status;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    long found = fmi2OK;
    fmi2Status status = get_status(c, s, "status", &found, NULL);
    if (status <= fmi2Warning) *value = (fmi2Status)found;
    return status;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    double found = 0.0;
    fmi2Status status = get_status(c, s, "real", NULL, &found);
    if (status <= fmi2Warning) *value = found;
    return status;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    long found = 0;
    fmi2Status status = get_status(c, s, "integer", &found, NULL);
    if (status <= fmi2Warning) *value = (fmi2Integer)found;
    return status;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    long found = 0;
    fmi2Status status = get_status(c, s, "boolean", &found, NULL);
    if (status <= fmi2Warning) *value = found ? fmi2True : fmi2False;
    return status;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    *value = "";   /* no asynchronous steps, so no pending-status text (FMI 2, 4.2.3) */
    return call(c, "unsupported", "(s)", "fmi2GetStringStatus");
}

/* ------------------------------------------------------------------ declared unsupported in modelDescription */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return call(c, "unsupported", "(s)", "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return call(c, "unsupported", "(s)", "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return call(c, "unsupported", "(s)", "fmi2GetDirectionalDerivative");
}
