/* The logger an importing master hands to an FMU. FMUs call it printf-style; it formats the
 * message and passes the finished text to the Rust side. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

extern void fmi_import_log_message(void *env, const char *instance, int status, const char *category,
                                   const char *message);

void fmi_import_logger(void *env, const char *instance, int status, const char *category, const char *format, ...) {
    if (format == NULL) {
        fmi_import_log_message(env, instance, status, category, "(NULL message)");
        return;
    }
    va_list args, again;
    va_start(args, format);
    va_copy(again, args);
    int n = vsnprintf(NULL, 0, format, args);
    va_end(args);
    if (n < 0) {
        va_end(again);
        fmi_import_log_message(env, instance, status, category, format);
        return;
    }
    char *text = malloc((size_t)n + 1);
    if (text == NULL) {
        va_end(again);
        fmi_import_log_message(env, instance, status, category, format);
        return;
    }
    vsnprintf(text, (size_t)n + 1, format, again);
    va_end(again);
    fmi_import_log_message(env, instance, status, category, text);
    free(text);
}
