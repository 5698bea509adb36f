/*
 * A plain C FMI 2 host, as another tool would be: dlopen an FMU's binary, run instances of it, free them,
 * dlclose, exit. No Python in this process unless the FMU brings it. Used by tests/hosts/test_c_host.py.
 *
 *     c_host UNZIPDIR MODEL_IDENTIFIER GUID INSTANCES STEPS VR_OUT
 *
 * Runs INSTANCES instances alive at once (stepped alternately), then a second round after freeing them,
 * and prints "instance <i> round <r>: <value of VR_OUT after STEPS steps of 10 ms>".
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stdout, "log %s [%d] %s: ", name, (int)status, category);
    vfprintf(stdout, message, args);
    fprintf(stdout, "\n");
    va_end(args);
}

#define LOAD(name) fmi2##name##TYPE *name = (fmi2##name##TYPE *)dlsym(library, "fmi2" #name); \
    if (!name) { fprintf(stderr, "missing fmi2" #name "\n"); return 2; }

int main(int argc, char **argv) {
    if (argc != 7) { fprintf(stderr, "usage: c_host UNZIPDIR MODEL GUID INSTANCES STEPS VR\n"); return 2; }
    const char *dir = argv[1], *model = argv[2], *guid = argv[3];
    int count = atoi(argv[4]), steps = atoi(argv[5]);
    fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[6]);
    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    LOAD(Instantiate) LOAD(FreeInstance) LOAD(SetupExperiment) LOAD(EnterInitializationMode)
    LOAD(ExitInitializationMode) LOAD(DoStep) LOAD(GetReal) LOAD(Terminate)
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component *instances = calloc((size_t)count, sizeof *instances);
    for (int round = 0; round < 2; round++) {
        for (int i = 0; i < count; i++) {
            char name[64];
            snprintf(name, sizeof name, "%s_%d", model, i);
            instances[i] = Instantiate(name, fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
            if (!instances[i]) { fprintf(stderr, "fmi2Instantiate failed\n"); return 3; }
            if (SetupExperiment(instances[i], fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning ||
                EnterInitializationMode(instances[i]) > fmi2Warning || ExitInitializationMode(instances[i]) > fmi2Warning) {
                fprintf(stderr, "initialization failed\n");
                return 3;
            }
        }
        for (int k = 0; k < steps; k++)
            for (int i = 0; i < count; i++)
                if (DoStep(instances[i], 0.01 * k, 0.01, fmi2True) > fmi2Warning) { fprintf(stderr, "doStep\n"); return 3; }
        for (int i = 0; i < count; i++) {
            fmi2Real value = 0.0;
            GetReal(instances[i], &vr, 1, &value);
            printf("instance %d round %d: %.17g\n", i, round, value);
            Terminate(instances[i]);
            FreeInstance(instances[i]);
        }
    }
    free(instances);
    if (dlclose(library) != 0) { fprintf(stderr, "dlclose: %s\n", dlerror()); return 2; }
    return 0;
}
