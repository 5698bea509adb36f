/*
 * The C half of this project's FMI layer: a Python interpreter found or started in the host process, and
 * calls into the Python half (components/fmu/host.py). Version-neutral: fmi2.c (and an FMI 3 layer) use it.
 *
 * Why our own layer: pythonfmu 0.7.0's binary crashes hosts (on a second instance, at process exit, on calls
 * after fmi2Fatal; README, "What an importing tool needs"). This layer keeps pythonfmu's Python API (the
 * Fmi2Slave classes) and replaces only the binary. Its rules, each against one of those crashes:
 * - it owns a reference to every Python object it keeps and releases only what it owns;
 * - it has no static destructor, no library destructor and no thread: unloading the library or exiting the
 *   process runs none of its code, and no Python object points into the library;
 * - it never finalizes an interpreter (extension modules such as numpy cannot be initialized twice in one
 *   process): one it started lives until the process exits;
 * - a Python exception never crosses into C: host.py turns each into an FMI status and a log message, so
 *   every call returns, whatever status came before.
 *
 * The Python C API is resolved at run time with dlsym, from the process (a Python host) or from the
 * libpython named in resources/python.txt (a C host), so the library needs no Python headers to build and no
 * libpython to load. Only functions of Python's stable ABI are used.
 */
#ifndef DUALARM_PYTHON_BRIDGE_H
#define DUALARM_PYTHON_BRIDGE_H

#include <stdarg.h>
#include <stddef.h>

typedef struct _object PyObject;   /* opaque: only pointers cross this layer */

/* Status codes shared with host.py; bit 8 of a returned status says that log messages are waiting. */
enum { BRIDGE_OK = 0, BRIDGE_WARNING = 1, BRIDGE_DISCARD = 2, BRIDGE_ERROR = 3, BRIDGE_FATAL = 4 };
#define BRIDGE_HAS_MESSAGES 0x100

/* Where the bridge sends an instance's log messages (the FMI version's logger callback, wrapped). */
typedef void (*bridge_log_fn)(void *context, int status, const char *category, const char *message);

#define BRIDGE_METHODS 24

typedef struct {
    PyObject *host;            /* host.Instance, owned; NULL once freed */
    bridge_log_fn log;
    void *log_context;
    /* Bound methods of `host`, looked up once: keyed by the address of the name (a string literal). */
    const char *method_names[BRIDGE_METHODS];
    PyObject *methods[BRIDGE_METHODS];
} bridge_instance;

/* Find or start Python. NULL on success, else a message saying what is missing (static storage). */
const char *bridge_ensure_python(const char *resources_dir);

/*
 * Take the GIL for one FMI call: every function below needs it. Returns 0 when Python cannot be entered
 * (the interpreter is gone or finalizing: the caller then returns an error without touching Python).
 */
int bridge_enter(int *gil_state);
void bridge_leave(int gil_state);

/* Create the host.Instance of one FMU instance; 0 on success (its messages are logged either way). */
int bridge_instantiate(bridge_instance *instance, const char *resources_dir, const char *instance_name,
                       const char *guid, int fmi_version, int visible, int logging_on);

/*
 * Call host.Instance.<method>(*args), args built by Py_VaBuildValue from `format` (always a tuple: "(...)",
 * or NULL for none; "N" passes a reference the caller gives away). The method returns an int status, or a
 * tuple (status, value) when `value` is not NULL: *value then receives a new reference. Waiting log messages
 * are delivered before returning; the status is returned without the message bit.
 */
int bridge_call(bridge_instance *instance, PyObject **value, const char *method, const char *format, ...);
int bridge_vcall(bridge_instance *instance, PyObject **value, const char *method, const char *format,
                 va_list list);

/* Conversions of a returned value (a Python int, float or None; a tuple's item, borrowed). */
int bridge_is_none(PyObject *object);
PyObject *bridge_tuple_item(PyObject *tuple, size_t index);
long bridge_as_long(PyObject *object);
double bridge_as_double(PyObject *object);

/* Memoryviews over the caller's arrays, valid during the call only (host.py copies what it keeps). */
PyObject *bridge_read_view(const void *data, size_t bytes);
PyObject *bridge_write_view(void *data, size_t bytes);

/* A tuple of bytes objects from C strings (a NULL entry becomes None). */
PyObject *bridge_bytes_tuple(const char *const *strings, size_t count);

/* The i-th item of a tuple of bytes as a C string owned by the tuple (NULL if absent or not bytes). */
const char *bridge_tuple_string(PyObject *tuple, size_t index);

/* A bytes object's buffer and size (0 on success); a new bytes object copied from a buffer. */
int bridge_bytes(PyObject *bytes, const char **buffer, size_t *size);
PyObject *bridge_new_bytes(const char *buffer, size_t size);

/* Release a reference the caller owns; release the instance's host.Instance. */
void bridge_release(PyObject *object);
void bridge_free(bridge_instance *instance);

#endif
