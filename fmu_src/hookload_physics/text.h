/*
 * Messages of any length (text.c): the set-up's (model.c, well.c) and the native FMI layer's
 * (fmi_native/cosimulation.c).
 */
#ifndef HOOKLOAD_TEXT_H
#define HOOKLOAD_TEXT_H

/* A message formatted into a buffer allocated with malloc (NULL if out of memory).  `format`
 * is always the caller's own text; what a user gave is passed as an argument of a "%s". */
char *hl_format(const char *format, ...);

#endif
