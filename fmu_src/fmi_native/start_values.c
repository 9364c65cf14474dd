/*
 * Start values of String variables from the FMU's resources (see start_values.h).
 */
#include "start_values.h"
#include "text.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char HL_START_VALUE_ACCEPTED[] = "accepted: the parameter's value as UTF-8 text without NUL bytes, at most "
                                       "1048576 bytes";

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

static int starts_with_folded(const char *text, const char *prefix)
{
    for (; *prefix; text++, prefix++) {
        char c = *text >= 'A' && *text <= 'Z' ? (char)(*text - 'A' + 'a') : *text;
        if (c != *prefix) {
            return 0;
        }
    }
    return 1;
}

static char *copy_of(const char *text, size_t length)
{
    char *copy = malloc(length + 1);
    if (copy) {
        memcpy(copy, text, length);
        copy[length] = '\0';
    }
    return copy;
}

char *hl_resource_folder(const char *location, int is_uri)
{
    if (!location || !*location) {
        return NULL;
    }
    if (!is_uri) {
        return copy_of(location, strlen(location));
    }
    if (!starts_with_folded(location, "file:")) {
        return NULL;
    }
    const char *path = location + 5;
    if (path[0] == '/' && path[1] == '/') {     /* an authority: empty or localhost */
        const char *end = strchr(path + 2, '/');
        size_t length = end ? (size_t)(end - path - 2) : strlen(path + 2);
        if (!end || (length && !(length == 9 && starts_with_folded(path + 2, "localhost")))) {
            return NULL;
        }
        path = end;
    }
    char *folder = malloc(strlen(path) + 1);
    if (!folder) {
        return NULL;
    }
    size_t length = 0;
    for (const char *c = path; *c; c++) {
        int high = c[0] == '%' ? hex_digit(c[1]) : -1, low = high >= 0 ? hex_digit(c[2]) : -1;
        if (low >= 0) {
            folder[length++] = (char)(high * 16 + low);
            c += 2;
            if (!folder[length - 1]) {
                free(folder);
                return NULL;
            }
        } else {
            folder[length++] = *c;
        }
    }
    folder[length] = '\0';
    if (folder[0] == '/' && folder[1] && folder[2] == ':'
        && ((folder[1] >= 'A' && folder[1] <= 'Z') || (folder[1] >= 'a' && folder[1] <= 'z'))) {
        memmove(folder, folder + 1, length);     /* /C:/... is the Windows path C:/... */
    }
    return folder;
}

/* The length of the UTF-8 sequence at `at` (RFC 3629: no overlong form, no surrogate, at most
 * U+10FFFF), or 0 where it is none; `end` bounds it. */
static size_t utf8_sequence(const unsigned char *at, const unsigned char *end)
{
    unsigned char lead = at[0];
    size_t length = lead < 0x80 ? 1 : lead >= 0xC2 && lead <= 0xDF ? 2 : lead >= 0xE0 && lead <= 0xEF ? 3
                  : lead >= 0xF0 && lead <= 0xF4 ? 4 : 0;
    if (!length || (size_t)(end - at) < length) {
        return 0;
    }
    for (size_t k = 1; k < length; k++) {
        if ((at[k] & 0xC0) != 0x80) {
            return 0;
        }
    }
    if ((lead == 0xE0 && at[1] < 0xA0) || (lead == 0xED && at[1] > 0x9F) || (lead == 0xF0 && at[1] < 0x90)
        || (lead == 0xF4 && at[1] > 0x8F)) {
        return 0;
    }
    return length;
}

/* Why `size` bytes of a file cannot be a value, or NULL where they can. */
static const char *text_problem(const char *bytes, size_t size)
{
    const unsigned char *at = (const unsigned char *)bytes, *end = at + size;
    if (memchr(bytes, '\0', size)) {
        return "it holds a NUL byte";
    }
    while (at < end) {
        size_t length = utf8_sequence(at, end);
        if (!length) {
            return "it is not UTF-8 text";
        }
        at += length;
    }
    return NULL;
}

static int start_value_file(const char *folder, const char *variable, char **path, char **text, char **problem);

int hl_read_start_value(const char *folder, const char *variable, char **path, char **text, char **problem)
{
    *path = *text = *problem = NULL;
    int found = start_value_file(folder, variable, path, text, problem);
    if (found < 0 || (found && !*text && !*problem)) {
        free(*path);
        free(*text);
        *path = *text = *problem = NULL;
        return -1;
    }
    return found;
}

/* hl_read_start_value's reading; out of memory leaves what is NULL NULL. */
static int start_value_file(const char *folder, const char *variable, char **path, char **text, char **problem)
{
    size_t length = strlen(folder);
    int separator = length && (folder[length - 1] == '/' || folder[length - 1] == '\\');
    *path = hl_format("%s%s" HL_START_VALUES_FOLDER "/%s" HL_START_VALUES_SUFFIX, folder, separator ? "" : "/",
                      variable);
    if (!*path) {
        return -1;
    }
    FILE *file = fopen(*path, "rb");
    if (!file) {
        if (errno == ENOENT || errno == ENOTDIR) {
            free(*path);
            *path = NULL;
            return 0;
        }
        *problem = hl_format("it cannot be opened: %s", strerror(errno));
        return 1;
    }
    char *bytes = malloc(HL_START_VALUE_LIMIT + 1);
    size_t size = bytes ? fread(bytes, 1, HL_START_VALUE_LIMIT + 1, file) : 0;
    int unread = bytes && ferror(file);
    fclose(file);
    if (!bytes) {
        return -1;
    }
    const char *reason = unread ? "it cannot be read" : size > HL_START_VALUE_LIMIT ? "it is longer than 1048576 bytes"
                       : text_problem(bytes, size);
    if (reason) {
        free(bytes);
        *problem = hl_format("%s", reason);
        return 1;
    }
    bytes[size] = '\0';
    *text = bytes;
    return 1;
}
