/*
 * C shim for the FMI 2.0 logger callback (fmi2CallbackLogger).
 *
 * The FMI 2.0 logger is a C-variadic function (printf-style message plus arguments). Stable Rust
 * cannot define C-variadic functions, so this shim formats the message with vsnprintf and hands the
 * finished string to the Rust function `ilcosim_fmi2_log_formatted` (cosim/src/importer/logger.rs).
 *
 * Messages up to SHIM_STACK_BUFFER - 1 bytes are formatted on the stack; longer ones are formatted
 * into a heap buffer of the exact size, capped at SHIM_MAX_MESSAGE bytes (longer messages are
 * truncated and `truncated` is set). If formatting fails or memory runs out, a fixed explanation is
 * forwarded instead, so the Rust side always receives a valid NUL-terminated string.
 *
 * Names carry the `ilcosim_` prefix so they never clash with fmi-sys's own logger symbols.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#define SHIM_STACK_BUFFER 1024
#define SHIM_MAX_MESSAGE (1024 * 1024)

/* fmi2Status is a C enum (int-sized); it is passed through unchanged as an unsigned int. */
extern void ilcosim_fmi2_log_formatted(void *component_environment, const char *instance_name,
                                       unsigned int status, const char *category,
                                       const char *message, int truncated);

void ilcosim_fmi2_logger(void *component_environment, const char *instance_name,
                         unsigned int status, const char *category, const char *message, ...) {
    char stack_buffer[SHIM_STACK_BUFFER];
    va_list args;
    va_list retry;
    int length;

    if (message == NULL) {
        ilcosim_fmi2_log_formatted(component_environment, instance_name, status, category,
                                   "(the FMU passed a NULL message)", 0);
        return;
    }

    va_start(args, message);
    va_copy(retry, args);
    length = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);

    if (length < 0) {
        ilcosim_fmi2_log_formatted(component_environment, instance_name, status, category,
                                   "(the FMU's log message could not be formatted)", 0);
    } else if ((size_t)length < sizeof stack_buffer) {
        ilcosim_fmi2_log_formatted(component_environment, instance_name, status, category,
                                   stack_buffer, 0);
    } else {
        int truncated = length >= SHIM_MAX_MESSAGE;
        size_t size = truncated ? (size_t)SHIM_MAX_MESSAGE : (size_t)length + 1;
        char *heap_buffer = malloc(size);
        if (heap_buffer == NULL) {
            /* Out of memory: forward the stack-formatted prefix, marked as truncated. */
            ilcosim_fmi2_log_formatted(component_environment, instance_name, status, category,
                                       stack_buffer, 1);
        } else {
            vsnprintf(heap_buffer, size, message, retry);
            ilcosim_fmi2_log_formatted(component_environment, instance_name, status, category,
                                       heap_buffer, truncated);
            free(heap_buffer);
        }
    }
    va_end(retry);
}
