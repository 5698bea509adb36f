/*
 * ObjectTrajectoryC: a second, independent implementation of the ObjectTrajectory FMU, in C against the
 * FMI 2.0 headers that fmpy ships. It exists to prove that any block of the project can be replaced by
 * another tool's model with the same ports (issue 6).
 *
 * Desired object motion, per axis (x, y, theta): X_d(t) = c + a cos(w t + phi), with exact rate and
 * acceleration (Zhao, Wang and Guo, sec. 4, by default). Outputs are the values at the FMU's current time:
 * X_d(t0) after initialization, X_d(t + h) after fmi2DoStep(t, h).
 *
 * Value references (build.py writes modelDescription.xml from components/interfaces.py in this same order
 * and checks the count): 0..8 the outputs xd.x, xd.y, xd.theta, xd.vx, xd.vy, xd.omega, xd.ax, xd.ay,
 * xd.alpha; then 9 + 4 * axis + field for the parameters <axis>.centre, .amplitude, .frequency, .phase.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define N_OUTPUTS 9
#define N_PARAMETERS 12
#define N_REALS (N_OUTPUTS + N_PARAMETERS)

typedef struct {
    fmi2CallbackFunctions callbacks;
    char *name;
    fmi2Real values[N_REALS];
    fmi2Real time;
} Instance;

static const fmi2Real DEFAULTS[N_PARAMETERS] = {1.5, 0.2, 2.0, 0.0, 1.0, 0.2, 2.0, 0.0, 0.0, 0.05, 2.0, 0.0};

static void log_message(Instance *inst, fmi2Status status, const char *message) {
    if (inst->callbacks.logger)
        inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name, status, "logStatusError", message);
}

static void evaluate(Instance *inst) {
    for (int axis = 0; axis < 3; axis++) {
        const fmi2Real *p = &inst->values[N_OUTPUTS + 4 * axis];
        fmi2Real c = p[0], a = p[1], w = p[2], phi = p[3];
        fmi2Real angle = w * inst->time + phi;
        inst->values[axis] = c + a * cos(angle);
        inst->values[3 + axis] = -a * w * sin(angle);
        inst->values[6 + axis] = -a * w * w * cos(angle);
    }
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible, fmi2Boolean logging) {
    (void)guid; (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation) return NULL;
    Instance *inst = calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->callbacks = *callbacks;
    size_t length = strlen(name ? name : "") + 1;
    inst->name = malloc(length);
    if (!inst->name) { free(inst); return NULL; }
    memcpy(inst->name, name ? name : "", length);
    memcpy(&inst->values[N_OUTPUTS], DEFAULTS, sizeof(DEFAULTS));
    evaluate(inst);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    (void)c; (void)on; (void)n; (void)categories;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    Instance *inst = c;
    inst->time = start;
    evaluate(inst);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { evaluate(c); return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = c;
    memcpy(&inst->values[N_OUTPUTS], DEFAULTS, sizeof(DEFAULTS));
    inst->time = 0.0;
    evaluate(inst);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *inst = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REALS) { log_message(inst, fmi2Error, "fmi2GetReal: unknown value reference"); return fmi2Error; }
        value[i] = inst->values[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *inst = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < N_OUTPUTS || vr[i] >= N_REALS) {
            log_message(inst, fmi2Error, "fmi2SetReal: only parameters can be set");
            return fmi2Error;
        }
        if (!isfinite(value[i]) || ((vr[i] - N_OUTPUTS) % 4 == 2 && value[i] < 0)) {
            char message[128];
            snprintf(message, sizeof message, "fmi2SetReal: parameter %u must be finite (a frequency >= 0), got %g",
                     (unsigned)vr[i], value[i]);
            log_message(inst, fmi2Error, message);
            return fmi2Error;
        }
        inst->values[vr[i]] = value[i];
    }
    evaluate(inst);
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    Instance *inst = c;
    inst->time = t + h;   /* the same arithmetic as the Python block: t + dt from the master's t0 + k h */
    evaluate(inst);
    return fmi2OK;
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    log_message(c, fmi2Error, what);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no Integer variables") : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no Boolean variables") : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no String variables") : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no Integer variables") : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no Boolean variables") : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr; (void)v; return n ? unsupported(c, "ObjectTrajectoryC has no String variables") : fmi2OK;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "no FMU state"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "no FMU state"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "no FMU state"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n; return unsupported(c, "no FMU state");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n; return unsupported(c, "no FMU state");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n; return unsupported(c, "no FMU state");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dz[], fmi2Real du[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)du; return unsupported(c, "no directional derivatives");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value; return unsupported(c, "no input derivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value; return unsupported(c, "no output derivatives");
}
fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep: steps are never asynchronous"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetStatus: no asynchronous steps");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetRealStatus: no asynchronous steps");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetIntegerStatus: no asynchronous steps");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetBooleanStatus: no asynchronous steps");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetStringStatus: no asynchronous steps");
}
