/*
 * The layout of a structure that a Python module mirrors with ctypes and checks when it loads
 * the library (kernel.py, check_layout): every field's name, offset and size in declaration
 * order, then an entry without a name whose offset is the size of the structure.  Used for the
 * kernel's (kernel.c), the drives' (drive.c) and the model's (model.c) structures.
 */
#ifndef HOOKLOAD_LAYOUT_H
#define HOOKLOAD_LAYOUT_H

#include <stddef.h>

typedef struct {
    const char *name;
    size_t offset, size;
} hl_field_layout;

/* The entry of `field` of the structure `type`. */
#define HL_FIELD(type, field) {#field, offsetof(type, field), sizeof(((type *)0)->field)}

#endif
