/*
 * What the C hosts of tests/c_host share: the names of the FMI 2.0 status values and the logger
 * callback they hand to fmi2Instantiate, which formats the FMU's message as the FMI standard
 * says (a printf format with its arguments) and writes "[status] instance: message" to
 * standard error.  Include after the FMI headers.
 */
#ifndef HOOKLOAD_HOST_LOG_H
#define HOOKLOAD_HOST_LOG_H

#include <stdarg.h>
#include <stdio.h>

static const char *STATUS[] = {"ok", "warning", "discard", "error", "fatal", "pending"};

static void log_message(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    (void)environment;
    (void)category;
    char text[2048];
    va_list arguments;
    va_start(arguments, message);
    vsnprintf(text, sizeof text, message ? message : "", arguments);
    va_end(arguments);
    fprintf(stderr, "[%s] %s: %s\n", status <= fmi2Pending ? STATUS[status] : "?", instance ? instance : "", text);
}

#endif
