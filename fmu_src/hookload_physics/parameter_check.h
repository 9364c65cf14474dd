/*
 * The generic range check of a numeric parameter, with its messages: one implementation for
 * the pythonfmu FMUs (fmu_base.variables.check_parameter calls it through ctypes, in the
 * drives' library, see drive.py) and the native FMUs (fmi_native/cosimulation.c).
 */
#ifndef HOOKLOAD_PARAMETER_CHECK_H
#define HOOKLOAD_PARAMETER_CHECK_H

#include <stddef.h>

/* A double as Python's repr() writes it: the shortest decimal that reads back as the same
 * double, in fixed notation for decimal exponents from -4 to 15 (with ".0" if it is whole),
 * else as d.ddde+XX; "nan", "inf", "-inf". */
void hl_python_repr(double value, char text[32]);

/*
 * The problem of `value` for the parameter `name`: not a finite number, or below `minimum`
 * (inclusive, if has_minimum), not above `above` (exclusive, if has_above) or above `maximum`
 * (inclusive, if has_maximum).  `whole` says the value is an integer, shown without a
 * fraction; `accepted` is the accepted range in words.  The message is written into `message`
 * (at most `size` bytes, NUL-terminated); the return value is the length of the whole message,
 * 0 if the value is accepted.
 */
size_t hl_parameter_problem(const char *name, int whole, double value, int has_minimum, double minimum,
                            int has_above, double above, int has_maximum, double maximum,
                            const char *accepted, char *message, size_t size);

#endif
