/*
 * One FMU instance of the project's FMI layer, whatever the FMI version: the calls of fmi2.c and fmi3.c
 * differ in names and types only, and each is one of the functions below. Every function takes the GIL
 * itself and returns an FMI status code (0 OK ... 4 Fatal, the same numbers in FMI 2 and 3).
 */
#ifndef DUALARM_FMU_INSTANCE_H
#define DUALARM_FMU_INSTANCE_H

#include <stdarg.h>
#include <stddef.h>

#include "python_bridge.h"

typedef struct {
    bridge_instance bridge;
    char *name;
    int fmi_version;
    PyObject *strings;          /* values of the last GetString: valid until the next one */
    PyObject *serialized;       /* bytes of the last SerializedFMUStateSize ... */
    void *serialized_state;     /* ... and the state they are of */
} fmu_instance;

/*
 * Start an instance inside an FMI version's struct (which begins with an fmu_instance, zeroed, its logger
 * callbacks already in place): find or start Python, create the host.Instance. `log` receives every
 * message with the struct as context. 0 on success; else -1, after logging why.
 */
int fmu_start(fmu_instance *self, const char *name, int fmi_version, const char *resources, const char *guid,
              int visible, int logging_on, bridge_log_fn log);
/* Release what the instance holds (its Python objects, its name); the caller frees its struct. */
void fmu_release(fmu_instance *self);

/* host.Instance.<method>(format args) -> status; "N" passes a reference away (python_bridge.h). */
int fmu_call(fmu_instance *self, const char *method, const char *format, ...);
/* Same, for a method returning (status, value): `convert` reads the value under the GIL. */
int fmu_call_value(fmu_instance *self, const char *method, void (*convert)(PyObject *value, void *out),
                   void *out, const char *format, ...);

/* Typed values: host.Instance.<method>(value references, memoryview of values). */
int fmu_values(fmu_instance *self, const char *method, const unsigned int vr[], size_t nvr, const void *values,
               size_t item_size, int writable);
int fmu_get_strings(fmu_instance *self, const unsigned int vr[], size_t nvr, const char *values[]);
int fmu_set_strings(fmu_instance *self, const unsigned int vr[], size_t nvr, const char *const values[]);
int fmu_set_debug_logging(fmu_instance *self, int logging_on, size_t n_categories, const char *const categories[]);

/* FMU states: a Python object owned by the caller between Get and Free. */
int fmu_get_state(fmu_instance *self, void **state);
int fmu_set_state(fmu_instance *self, void *state);
int fmu_free_state(fmu_instance *self, void **state);
int fmu_serialized_size(fmu_instance *self, void *state, size_t *size);
int fmu_serialize(fmu_instance *self, void *state, unsigned char buffer[], size_t size);
int fmu_deserialize(fmu_instance *self, const unsigned char buffer[], size_t size, void **state);

/* Log an error of the C layer itself (with the instance's logger). */
void fmu_log_error(fmu_instance *self, const char *message);

#endif
