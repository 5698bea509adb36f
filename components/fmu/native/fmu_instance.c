/* See fmu_instance.h: the version-neutral body of every FMI function of fmi2.c and fmi3.c. */
#define _GNU_SOURCE
#include "fmu_instance.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { OK = 0, WARNING = 1, ERROR = 3, FATAL = 4 };

void fmu_log_error(fmu_instance *self, const char *message) {
    if (self->bridge.log) self->bridge.log(self->bridge.log_context, ERROR, "logStatusError", message);
}

/* Take the GIL for a call on `self`; 0 (after logging why) when Python cannot be entered. */
static int enter(fmu_instance *self, const char *what, int *gil) {
    if (!self) return 0;
    if (bridge_enter(gil)) return 1;
    char message[256];
    snprintf(message, sizeof message, "%s: the Python interpreter of this process is gone or finalizing", what);
    fmu_log_error(self, message);
    return 0;
}

int fmu_start(fmu_instance *self, const char *name, int fmi_version, const char *resources, const char *guid,
              int visible, int logging_on, bridge_log_fn log) {
    self->bridge.log = log;
    self->bridge.log_context = self;
    self->fmi_version = fmi_version;
    self->name = strdup(name ? name : "");
    const char *missing = self->name ? bridge_ensure_python(resources) : "out of memory";
    int gil;
    if (!missing && !bridge_enter(&gil)) missing = "the Python interpreter of this process is gone or finalizing";
    if (missing) {
        log(self, FATAL, "logStatusFatal", missing);
        return -1;
    }
    int failed = bridge_instantiate(&self->bridge, resources, self->name, guid ? guid : "", fmi_version, visible,
                                    logging_on);
    bridge_leave(gil);
    return failed ? -1 : 0;
}

void fmu_release(fmu_instance *self) {
    int gil;
    if (self->bridge.host && bridge_enter(&gil)) {   /* else the interpreter is gone: its objects went with it */
        bridge_call(&self->bridge, NULL, "free", NULL);   /* a slave holding other resources lets them go */
        bridge_release(self->strings);
        bridge_release(self->serialized);
        bridge_free(&self->bridge);
        bridge_leave(gil);
    }
    free(self->name);
    self->name = NULL;
}

static int vcall(fmu_instance *self, PyObject **value, const char *method, const char *format, va_list list) {
    int gil;
    if (!enter(self, method, &gil)) return ERROR;
    int status = bridge_vcall(&self->bridge, value, method, format, list);
    bridge_leave(gil);
    return status;
}

int fmu_call(fmu_instance *self, const char *method, const char *format, ...) {
    va_list list;
    va_start(list, format);
    int status = vcall(self, NULL, method, format, list);
    va_end(list);
    return status;
}

int fmu_call_value(fmu_instance *self, const char *method, void (*convert)(PyObject *value, void *out),
                   void *out, const char *format, ...) {
    int gil;
    if (!enter(self, method, &gil)) return ERROR;
    PyObject *value = NULL;
    va_list list;
    va_start(list, format);
    int status = bridge_vcall(&self->bridge, &value, method, format, list);
    va_end(list);
    if (status <= WARNING && value) convert(value, out);
    bridge_release(value);
    bridge_leave(gil);
    return status;
}

int fmu_values(fmu_instance *self, const char *method, const unsigned int vr[], size_t nvr, const void *values,
               size_t item_size, int writable) {
    int gil;
    if (!enter(self, method, &gil)) return ERROR;
    PyObject *references = bridge_read_view(vr, nvr * sizeof *vr);
    PyObject *data = writable ? bridge_write_view((void *)values, nvr * item_size)
                              : bridge_read_view(values, nvr * item_size);
    int status = references && data ? bridge_call(&self->bridge, NULL, method, "(NN)", references, data) : FATAL;
    bridge_leave(gil);
    return status;
}

int fmu_get_strings(fmu_instance *self, const unsigned int vr[], size_t nvr, const char *values[]) {
    int gil;
    if (!enter(self, "get_string", &gil)) return ERROR;
    PyObject *strings = NULL, *references = bridge_read_view(vr, nvr * sizeof *vr);
    int status = references ? bridge_call(&self->bridge, &strings, "get_string", "(N)", references) : FATAL;
    for (size_t i = 0; status <= WARNING && i < nvr; i++) {
        values[i] = strings ? bridge_tuple_string(strings, i) : NULL;
        if (!values[i]) status = FATAL;
    }
    bridge_release(self->strings);   /* the previous values stop being valid now, as FMI allows */
    self->strings = strings;
    bridge_leave(gil);
    return status;
}

int fmu_set_strings(fmu_instance *self, const unsigned int vr[], size_t nvr, const char *const values[]) {
    int gil;
    if (!enter(self, "set_string", &gil)) return ERROR;
    PyObject *references = bridge_read_view(vr, nvr * sizeof *vr), *strings = bridge_bytes_tuple(values, nvr);
    int status = references && strings ? bridge_call(&self->bridge, NULL, "set_string", "(NN)", references, strings)
                                       : FATAL;
    bridge_leave(gil);
    return status;
}

int fmu_set_debug_logging(fmu_instance *self, int logging_on, size_t n_categories, const char *const categories[]) {
    int gil;
    if (!enter(self, "set_debug_logging", &gil)) return ERROR;
    PyObject *names = bridge_bytes_tuple(categories, n_categories);
    int status = names ? bridge_call(&self->bridge, NULL, "set_debug_logging", "(iN)", logging_on, names) : FATAL;
    bridge_leave(gil);
    return status;
}

/* ------------------------------------------------------------------ FMU states */

static void forget_serialized(fmu_instance *self) {
    bridge_release(self->serialized);
    self->serialized = NULL;
    self->serialized_state = NULL;
}

/* A new state replaces *state (FMI: a state passed in is overwritten). GIL held. */
static void replace_state(fmu_instance *self, void **state, PyObject *created) {
    if (*state == self->serialized_state) forget_serialized(self);
    bridge_release((PyObject *)*state);
    *state = created;
}

int fmu_get_state(fmu_instance *self, void **state) {
    int gil;
    if (!enter(self, "get_state", &gil)) return ERROR;
    PyObject *created = NULL;
    int status = bridge_call(&self->bridge, &created, "get_state", NULL);
    if (status <= WARNING && created) replace_state(self, state, created);
    else bridge_release(created);
    bridge_leave(gil);
    return status;
}

int fmu_set_state(fmu_instance *self, void *state) {
    if (!state) return fmu_call(self, "unsupported", "(s)", "setting a NULL FMU state");
    return fmu_call(self, "set_state", "(O)", (PyObject *)state);
}

int fmu_free_state(fmu_instance *self, void **state) {
    int gil;
    if (!state || !*state) return OK;
    if (!enter(self, "free_state", &gil)) return ERROR;
    replace_state(self, state, NULL);
    bridge_leave(gil);
    return OK;
}

/* The serialized bytes of a state, computed once for the size and the copy that follows it. GIL held. */
static int serialized(fmu_instance *self, void *state, const char **buffer, size_t *size) {
    if (!state) return ERROR;
    int status = OK;
    if (self->serialized_state != state) {
        PyObject *bytes = NULL;
        forget_serialized(self);
        status = bridge_call(&self->bridge, &bytes, "serialize", "(O)", (PyObject *)state);
        if (status > WARNING) {
            bridge_release(bytes);
            return status;
        }
        self->serialized = bytes;
        self->serialized_state = state;
    }
    return bridge_bytes(self->serialized, buffer, size) == 0 ? status : FATAL;
}

int fmu_serialized_size(fmu_instance *self, void *state, size_t *size) {
    int gil;
    if (!enter(self, "serialize", &gil)) return ERROR;
    const char *buffer;
    int status = serialized(self, state, &buffer, size);
    bridge_leave(gil);
    return status;
}

int fmu_serialize(fmu_instance *self, void *state, unsigned char buffer[], size_t size) {
    int gil;
    if (!enter(self, "serialize", &gil)) return ERROR;
    const char *bytes;
    size_t needed = 0;
    int status = serialized(self, state, &bytes, &needed);
    if (status <= WARNING && size < needed) {
        char message[200];
        snprintf(message, sizeof message, "serializing the FMU state: the buffer holds %zu bytes, the state "
                 "needs %zu (ask the serialized state's size first)", size, needed);
        fmu_log_error(self, message);
        status = ERROR;
    } else if (status <= WARNING) {
        memcpy(buffer, bytes, needed);
    }
    bridge_leave(gil);
    return status;
}

int fmu_deserialize(fmu_instance *self, const unsigned char buffer[], size_t size, void **state) {
    int gil;
    if (!enter(self, "deserialize", &gil)) return ERROR;
    PyObject *created = NULL, *bytes = bridge_new_bytes((const char *)buffer, size);
    int status = bytes ? bridge_call(&self->bridge, &created, "deserialize", "(N)", bytes) : FATAL;
    if (status <= WARNING && created) replace_state(self, state, created);
    else bridge_release(created);
    bridge_leave(gil);
    return status;
}
