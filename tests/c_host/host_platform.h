/*
 * What the one-FMU C hosts (hookload_host.c for FMI 2.0, hookload_host3.c for FMI 3.0) share: the
 * shared library loaded and its functions found on Linux (dlopen) and Windows (LoadLibrary), and
 * their arguments parsed: value references "VR[,VR...]" and String parameters "VR=HEX" (their
 * bytes in hexadecimal, so that any bytes can be passed).  A value reference is an unsigned int,
 * as fmi2ValueReference and fmi3ValueReference are on every platform the hosts are built for.
 */
#ifndef HOOKLOAD_HOST_PLATFORM_H
#define HOOKLOAD_HOST_PLATFORM_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#include <windows.h>
#define LIBRARY_SUFFIX ".dll"
#else
#include <dlfcn.h>
#define LIBRARY_SUFFIX ".so"
#endif

enum { MAX_OUTPUTS = 32 };

/* The shared library at `path`, or NULL with the reason on standard error. */
static void *load_library(const char *path)
{
#if defined(_WIN32)
    HMODULE library = LoadLibraryA(path);
    if (!library) {
        fprintf(stderr, "error: LoadLibrary %s: error %lu\n", path, (unsigned long)GetLastError());
    }
    return (void *)library;
#else
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "error: dlopen %s: %s\n", path, dlerror());
    }
    return library;
#endif
}

static void *symbol(void *library, const char *name)
{
#if defined(_WIN32)
    void *found = (void *)GetProcAddress((HMODULE)library, name);
    if (!found) {
        fprintf(stderr, "error: %s not found: error %lu\n", name, (unsigned long)GetLastError());
        exit(2);
    }
#else
    void *found = dlsym(library, name);
    if (!found) {
        fprintf(stderr, "error: %s not found: %s\n", name, dlerror());
        exit(2);
    }
#endif
    return found;
}

/* The value references "VR[,VR...]" into `references`; their count, or 0 if malformed. */
static size_t parse_references(const char *argument, unsigned int references[MAX_OUTPUTS])
{
    size_t count = 0;
    const char *at = argument;
    while (count < MAX_OUTPUTS) {
        char *end;
        references[count++] = (unsigned int)strtoul(at, &end, 10);
        if (end == at || (*end != ',' && *end != '\0')) {
            return 0;
        }
        if (*end == '\0') {
            return count;
        }
        at = end + 1;
    }
    return 0;
}

/* A String parameter "VR=HEX": its value reference and its bytes; 0 if malformed. */
static int parse_string_parameter(const char *argument, unsigned int *reference, char **value)
{
    char *end;
    *reference = (unsigned int)strtoul(argument, &end, 10);
    if (end == argument || *end != '=' || strlen(end + 1) % 2 != 0) {
        return 0;
    }
    const char *hex = end + 1;
    size_t length = strlen(hex) / 2;
    *value = malloc(length + 1);
    if (!*value) {
        return 0;
    }
    for (size_t i = 0; i < length; i++) {
        unsigned int byte;
        if (sscanf(hex + 2 * i, "%2x", &byte) != 1) {
            free(*value);
            return 0;
        }
        (*value)[i] = (char)byte;
    }
    (*value)[length] = '\0';
    return 1;
}

#endif
