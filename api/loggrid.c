/* Log-spaced grids whose decades are exact (see loggrid.h). */
#include "loggrid.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The double nearest 10^k (glibc's strtod rounds correctly). */
static double pow10_exact(long k)
{
    char text[32];
    snprintf(text, sizeof text, "1e%ld", k);
    return strtod(text, NULL);
}

/* Sets *k and returns 1 when x is within a few ulps of 10^k (x is the
 * quotient or the value of decimal inputs, each rounded once). */
static int decimal_power(double x, long *k)
{
    if (!(x > 0) || !isfinite(x))
        return 0;
    double l = log10(x);
    if (!(fabs(l) < 400))
        return 0;
    long r = lround(l);
    double p = pow10_exact(r);
    if (!(p > 0) || !isfinite(p) || fabs(x / p - 1) > 4 * DBL_EPSILON)
        return 0;
    *k = r;
    return 1;
}

double gm_log_grid_point(double from, double to, size_t j, size_t last)
{
    long decades = 0, f = 0;
    double x = (double)j * (log(to) - log(from)) / (double)last;
    double t = from * exp(x);
    /* exp(x) alone overflows for a grid from a denormal to near DBL_MAX */
    double general = isfinite(t) ? t : exp(log(from) + x);
    if (last > 1000000 || !decimal_power(to / from, &decades))
        return general;
    long long num = (long long)j * decades;
    if (num % (long long)last != 0)
        return general;
    long k = (long)(num / (long long)last);
    double exact;
    if (decimal_power(from, &f))
        exact = pow10_exact(f + k);
    else
        exact = k >= 0 ? from * pow10_exact(k) : from / pow10_exact(-k);
    return isfinite(exact) && exact > 0 ? exact : general;
}
