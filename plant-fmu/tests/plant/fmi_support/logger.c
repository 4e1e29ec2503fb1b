/* Test-only FMI 2.0 logger: formats the variadic message like an importer would and hands it
 * to the Rust test sink that the componentEnvironment points to. Linked into the
 * integration tests only (see build.rs); never part of the shipped library. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmi_test_sink_fn)(void *env, const char *instance_name, int status,
                                 const char *category, const char *message);

/* The componentEnvironment of the tests starts with the sink's callback. */
typedef struct {
    fmi_test_sink_fn sink;
} fmi_test_environment;

void fmi_test_logger(void *env, const char *instance_name, int status, const char *category,
                     const char *format, ...) {
    char stack_buffer[1024];
    char *buffer = stack_buffer;
    va_list args;

    va_start(args, format);
    int needed = vsnprintf(stack_buffer, sizeof stack_buffer, format, args);
    va_end(args);
    if (needed < 0) {
        return;
    }
    if ((size_t)needed >= sizeof stack_buffer) {
        buffer = malloc((size_t)needed + 1);
        if (buffer == NULL) {
            return;
        }
        va_start(args, format);
        vsnprintf(buffer, (size_t)needed + 1, format, args);
        va_end(args);
    }
    ((fmi_test_environment *)env)->sink(env, instance_name, status, category, buffer);
    if (buffer != stack_buffer) {
        free(buffer);
    }
}
