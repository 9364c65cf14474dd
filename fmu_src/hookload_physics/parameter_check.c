/* The generic range check of a numeric parameter and its messages (see parameter_check.h). */
#include "parameter_check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

void hl_python_repr(double value, char text[32])
{
    if (isnan(value)) {
        snprintf(text, 32, "nan");
        return;
    }
    if (isinf(value)) {
        snprintf(text, 32, value < 0 ? "-inf" : "inf");
        return;
    }
    char scientific[40];
    for (int precision = 1; precision <= 17; precision++) {
        snprintf(scientific, sizeof scientific, "%.*e", precision - 1, value);
        if (strtod(scientific, NULL) == value) {
            break;
        }
    }
    char digits[24];
    size_t count = 0;
    const char *c = scientific + (scientific[0] == '-');
    for (; *c != 'e'; c++) {
        if (*c != '.') {
            digits[count++] = *c;
        }
    }
    digits[count] = '\0';
    int exponent = atoi(c + 1);
    char *out = text;
    if (signbit(value)) {
        *out++ = '-';
    }
    if (exponent >= -4 && exponent < 16) {
        if (exponent < 0) {
            out += sprintf(out, "0.");
            for (int i = 0; i < -exponent - 1; i++) {
                *out++ = '0';
            }
            sprintf(out, "%s", digits);
        } else {
            for (int i = 0; i <= exponent; i++) {
                *out++ = (size_t)i < count ? digits[i] : '0';
            }
            if ((size_t)exponent + 1 < count) {
                sprintf(out, ".%s", digits + exponent + 1);
            } else {
                sprintf(out, ".0");
            }
        }
    } else {
        *out++ = digits[0];
        if (count > 1) {
            out += sprintf(out, ".%s", digits + 1);
        }
        sprintf(out, "e%c%02d", exponent < 0 ? '-' : '+', abs(exponent));
    }
}

size_t hl_parameter_problem(const char *name, int whole, double value, int has_minimum, double minimum,
                            int has_above, double above, int has_maximum, double maximum,
                            const char *accepted, char *message, size_t size)
{
    char shown[400];
    if (whole && isfinite(value)) {
        snprintf(shown, sizeof shown, "%.0f", value);
    } else {
        hl_python_repr(value, shown);
    }
    const char *problem = NULL;
    if (!isfinite(value)) {
        problem = "is not a finite number";
    } else if ((has_minimum && value < minimum) || (has_above && value <= above) || (has_maximum && value > maximum)) {
        problem = "is out of range";
    }
    if (!problem) {
        if (size > 0) {
            message[0] = '\0';
        }
        return 0;
    }
    int length = snprintf(message, size, "parameter '%s' = %s %s; accepted: %s", name, shown, problem, accepted);
    return length < 0 ? 0 : (size_t)length;
}
