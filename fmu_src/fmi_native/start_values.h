/*
 * Start values of String variables from the FMU's own resources (start_values.c): the file
 * resources/start_values/<variable>.txt, where present, is the variable's start value in place
 * of the model description's, so that a package can carry tables for an importer that passes no
 * String value (the SSP export writes them, runner/hookload/cosim/ssp.py).
 */
#ifndef HOOKLOAD_START_VALUES_H
#define HOOKLOAD_START_VALUES_H

#include <stddef.h>

/* The folder under the resources that holds the files, and their suffix. */
#define HL_START_VALUES_FOLDER "start_values"
#define HL_START_VALUES_SUFFIX ".txt"
/* The largest start-value file read, in bytes. */
#define HL_START_VALUE_LIMIT (1024 * 1024)

/*
 * The local folder of a resource location, allocated with malloc, or NULL where there is none:
 * for FMI 2.0 (is_uri) a file URI (RFC 8089: "file:" with an empty or "localhost" authority, or
 * none, and a percent-encoded path, RFC 3986, section 2.1; on Windows "/C:/..." is the path
 * "C:/..."), for FMI 3.0 a path.  NULL too for another scheme, another host, a NUL encoded in
 * the path or no memory.
 */
char *hl_resource_folder(const char *location, int is_uri);

/*
 * The start-value file of `variable` under `folder`: returns 0 where there is none, else 1 with
 * *path its path and either *text its text (the whole file: UTF-8 without NUL bytes, at most
 * HL_START_VALUE_LIMIT bytes) or *problem why it cannot be the value, all allocated with malloc
 * (out of memory: -1, nothing allocated).
 */
int hl_read_start_value(const char *folder, const char *variable, char **path, char **text, char **problem);

/* What a start-value file must hold, in words, for messages. */
extern const char HL_START_VALUE_ACCEPTED[];

#endif
