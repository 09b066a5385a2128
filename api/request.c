#include "request.h"

#include <cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/budget.h"
#include "core/limits.h"
#include "core/mixture.h"
#include "json_strict.h"
#include "loggrid.h"
#include "json_write.h"
#include "numwriter.h"
#include "members.h"
#include "response_limits.h"

/* Longest pointer built from fixed field names ("/species/255/inertia"). */
#define GM_PTR_SIZE 96
/* Bytes of a user's string quoted back in a message. */

/* One species as read from the request, before the mixture is built. */
typedef struct gm_species_in {
    const char *name; /* NULL: the default name */
    double mass, diameter, density, inertia, T_tr, T_rot;
    int has_T_tr, has_T_rot;
    int density_ok; /* density present and valid (for the total's check) */
} gm_species_in;

/* The whole request as read, before the scene is built. */
/* One element of restitution.pairs, resolved to species indices. */
typedef struct gm_pair_in {
    size_t k, i;
    double eps, beta; /* the defaults where the element leaves them out */
    size_t index;     /* position in restitution.pairs, for messages */
} gm_pair_in;

typedef struct gm_input {
    gm_species_in *species; /* NULL when "species" is unusable */
    size_t n_species;
    double eps, beta;
    gm_pair_in *pairs; /* restitution.pairs, malloc'ed; NULL when absent */
    size_t n_pairs;
    int model;                               /* gm_model; -1 when invalid */
    int kinetic_iterate;                     /* gm_kinetic_iterate_mode; -1 when invalid */
    int pair_correlation, start, integrator; /* -1 when invalid */
    double tolerance;
    int has_tolerance;
    const cJSON *times_item; /* the "times" member, NULL if absent */
    gm_json_numbers *packed; /* its numbers, when the parse kept them out of the tree */
    double *times;           /* malloc'ed grid when valid (or the packed numbers) */
    size_t n_times;
    int times_ok;
    int times_packed; /* times is the packed array (cJSON's allocator) */
} gm_input;

static const char *const gm_top_fields[] = {"species",    "restitution", "pair_correlation",
                                            "start",      "times",       "tolerance",
                                            "integrator", "model",       "kinetic_iterate"};
enum {
    TOP_SPECIES,
    TOP_RESTITUTION,
    TOP_PAIR,
    TOP_START,
    TOP_TIMES,
    TOP_TOLERANCE,
    TOP_INTEGRATOR,
    TOP_MODEL,
    TOP_KINETIC
};

static const char *const gm_species_fields[] = {"name",    "mass", "diameter", "density",
                                                "inertia", "T_tr", "T_rot"};
enum { SP_NAME, SP_MASS, SP_DIAMETER, SP_DENSITY, SP_INERTIA, SP_T_TR, SP_T_ROT };

static const char *const gm_restitution_fields[] = {"normal", "tangential", "pairs"};
static const char *const gm_pair_fields[] = {"species", "normal", "tangential"};
static const char *const gm_model_names[] = {"paper", "extended"};
/* in the order of gm_kinetic_iterate_mode */
static const char *const gm_kinetic_names[] = {"never", "light_species", "finite_tails", "always"};
static const char *const gm_grid_fields[] = {"from", "to", "points", "spacing"};
enum { GRID_FROM, GRID_TO, GRID_POINTS, GRID_SPACING };

static const char *const gm_g2_names[] = {"py", "dilute"};
static const char *const gm_start_names[] = {"hcs", "given"};
static const char *const gm_integrator_names[] = {"rk8pd", "rkf45", "rkck"};
static const char *const gm_spacing_names[] = {"log", "linear"};

#define GM_COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* ---- small helpers ---------------------------------------------------- */

/* Names a JSON value's type for "got ..." in messages. */
const char *gm_json_type_name(const cJSON *v)
{
    if (cJSON_IsNumber(v))
        return "a number";
    if (cJSON_IsString(v))
        return "a string";
    if (cJSON_IsArray(v))
        return "an array";
    if (cJSON_IsObject(v))
        return "an object";
    if (cJSON_IsTrue(v))
        return "true";
    if (cJSON_IsFalse(v))
        return "false";
    return "null";
}

/* Writes x for a message, round-tripping (so the user sees what was read). */
static const char *gm_fmt(double x, char *buf)
{
    gm_write_double(buf, x);
    return buf;
}

/* Writes parent + "/" + field (fixed field names: never truncated). */
static void gm_join(char *out, size_t size, const char *parent, const char *field)
{
    if (snprintf(out, size, "%s/%s", parent, field) >= (int)size)
        out[size - 1] = '\0';
}

static void gm_missing(gm_problem *p, const char *ptr, const char *what)
{
    gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "is required: %s", what);
}

/* The value check of gm_json_number, for a number read already. */
static int gm_json_number_finite(double x, const char *ptr, const char *what, gm_problem *p,
                                 double *out)
{
    if (!isfinite(x)) {
        gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                       "must be a finite number (%s), got one outside the double range", what);
        return 0;
    }
    *out = x;
    return 1;
}

int gm_json_number(const cJSON *item, const char *ptr, const char *what, gm_problem *p, double *out)
{
    if (!cJSON_IsNumber(item)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be %s, got %s", what,
                       gm_json_type_name(item));
        return 0;
    }
    return gm_json_number_finite(item->valuedouble, ptr, what, p, out);
}

/* Value-range errors, each with the value got. */
static int gm_check_positive(double x, const char *ptr, gm_problem *p)
{
    char b[GM_DOUBLE_BUF_SIZE];
    if (x > 0)
        return 1;
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be > 0, got %s", gm_fmt(x, b));
    return 0;
}

static int gm_check_nonnegative(double x, const char *ptr, gm_problem *p)
{
    char b[GM_DOUBLE_BUF_SIZE];
    if (x >= 0)
        return 1;
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be >= 0, got %s", gm_fmt(x, b));
    return 0;
}

static int gm_check_range(double x, double lo, double hi, const char *range, const char *ptr,
                          gm_problem *p)
{
    char b[GM_DOUBLE_BUF_SIZE];
    if (x >= lo && x <= hi)
        return 1;
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be in %s, got %s", range, gm_fmt(x, b));
    return 0;
}

/* Reads an enum string: returns the index of item's value in names, dflt
 * when item is NULL, or -1 after reporting a wrong type (400) or an unknown
 * value (422). */
static int gm_enum(const cJSON *item, const char *ptr, const char *const *names, size_t n, int dflt,
                   gm_problem *p)
{
    if (item == NULL)
        return dflt;
    char allowed[128];
    gm_members_list(allowed, sizeof allowed, names, n, 1);
    if (!cJSON_IsString(item)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be one of %s, got %s", allowed,
                       gm_json_type_name(item));
        return -1;
    }
    for (size_t i = 0; i < n; i++)
        if (strcmp(item->valuestring, names[i]) == 0)
            return (int)i;
    size_t len = strlen(item->valuestring);
    size_t shown = gm_utf8_prefix(item->valuestring, len, GM_QUOTE_MAX);
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be one of %s, got \"%.*s\"%s", allowed,
                   (int)shown, item->valuestring, shown < len ? "..." : "");
    return -1;
}

/* ---- species ---------------------------------------------------------- */

/* Reads an optional or required number field of a species with a check;
 * returns 1 when present and valid. */
static int gm_species_number(const cJSON *item, const char *sp_ptr, const char *field,
                             const char *what, int required,
                             int (*check)(double, const char *, gm_problem *), gm_problem *p,
                             double *out)
{
    char ptr[GM_PTR_SIZE];
    gm_join(ptr, sizeof ptr, sp_ptr, field);
    if (item == NULL) {
        if (required)
            gm_missing(p, ptr, what);
        return 0;
    }
    if (!gm_json_number(item, ptr, what, p, out))
        return 0;
    return check(*out, ptr, p);
}

static int gm_check_inertia(double x, const char *ptr, gm_problem *p)
{
    return gm_check_range(x, 0.0, GM_INERTIA_MAX, "[0, 2/3]", ptr, p);
}

/* Checks one element of "species" and, when sp is non-NULL, stores it. */
static void gm_parse_one_species(const cJSON *el, size_t k, gm_species_in *sp, gm_problem *p)
{
    char sp_ptr[GM_PTR_SIZE], ptr[GM_PTR_SIZE];
    snprintf(sp_ptr, sizeof sp_ptr, "/species/%zu", k);
    if (!cJSON_IsObject(el)) {
        gm_problem_add(
            p, GM_PROBLEM_SHAPE, sp_ptr,
            "must be an object {\"name\", \"mass\", \"diameter\", \"density\", ...}, got %s",
            gm_json_type_name(el));
        return;
    }
    const cJSON *f[GM_COUNT(gm_species_fields)];
    gm_members_collect(el, sp_ptr, gm_species_fields, GM_COUNT(gm_species_fields), f, p);

    gm_species_in tmp;
    if (sp == NULL)
        sp = &tmp;
    memset(sp, 0, sizeof *sp);
    sp->inertia = 0.4;

    if (f[SP_NAME] != NULL) {
        gm_join(ptr, sizeof ptr, sp_ptr, "name");
        if (!cJSON_IsString(f[SP_NAME])) {
            gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be a string of 1 to %d bytes, got %s",
                           GM_API_NAME_MAX, gm_json_type_name(f[SP_NAME]));
        } else {
            size_t len = strlen(f[SP_NAME]->valuestring);
            if (len == 0 || len > GM_API_NAME_MAX)
                gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                               "must be 1 to %d bytes of UTF-8, got %zu bytes", GM_API_NAME_MAX,
                               len);
            else
                sp->name = f[SP_NAME]->valuestring;
        }
    }
    gm_species_number(f[SP_MASS], sp_ptr, "mass", "a number > 0 (the mass)", 1, gm_check_positive,
                      p, &sp->mass);
    gm_species_number(f[SP_DIAMETER], sp_ptr, "diameter", "a number > 0 (the diameter)", 1,
                      gm_check_positive, p, &sp->diameter);
    sp->density_ok =
        gm_species_number(f[SP_DENSITY], sp_ptr, "density", "a number >= 0 (the number density)", 1,
                          gm_check_nonnegative, p, &sp->density);
    gm_species_number(f[SP_INERTIA], sp_ptr, "inertia", "a number in [0, 2/3] (q = 4I/(m sigma^2))",
                      0, gm_check_inertia, p, &sp->inertia);
    sp->has_T_tr = f[SP_T_TR] != NULL;
    sp->has_T_rot = f[SP_T_ROT] != NULL;
    gm_species_number(f[SP_T_TR], sp_ptr, "T_tr", "a number > 0 (a temperature)", 0,
                      gm_check_positive, p, &sp->T_tr);
    gm_species_number(f[SP_T_ROT], sp_ptr, "T_rot", "a number > 0 (a temperature)", 0,
                      gm_check_positive, p, &sp->T_rot);
}

/* Writes species k's name (given or default "k+1") into out. */
static void gm_species_name(const gm_input *in, size_t k, char *out, size_t size)
{
    if (in->species[k].name != NULL)
        snprintf(out, size, "%s", in->species[k].name);
    else
        snprintf(out, size, "%zu", k + 1);
}

/* Reports every name that repeats an earlier species' name (422). */
static void gm_check_names(const gm_input *in, gm_problem *p)
{
    char a[GM_API_NAME_MAX + 1], b[GM_API_NAME_MAX + 1];
    for (size_t k = 1; k < in->n_species; k++) {
        gm_species_name(in, k, a, sizeof a);
        for (size_t j = 0; j < k; j++) {
            gm_species_name(in, j, b, sizeof b);
            if (strcmp(a, b) != 0)
                continue;
            char ptr[GM_PTR_SIZE];
            snprintf(ptr, sizeof ptr, in->species[k].name ? "/species/%zu/name" : "/species/%zu",
                     k);
            gm_problem_add(
                p, GM_PROBLEM_VALUE, ptr,
                "the name \"%s\"%s is already used by /species/%zu; names must be unique", a,
                in->species[k].name ? "" : " (the default name)", j);
            break;
        }
    }
}

static void gm_parse_species(const cJSON *arr, gm_input *in, gm_problem *p)
{
    if (arr == NULL) {
        gm_missing(p, "/species", "an array of 1 to 256 species objects");
        return;
    }
    if (!cJSON_IsArray(arr)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, "/species",
                       "must be an array of 1 to %d species objects, got %s", GM_MAX_SPECIES,
                       gm_json_type_name(arr));
        return;
    }
    size_t n = (size_t)cJSON_GetArraySize(arr);
    int store = n >= 1 && n <= GM_MAX_SPECIES;
    if (!store)
        gm_problem_add(p, GM_PROBLEM_VALUE, "/species", "must hold 1 to %d species, got %zu",
                       GM_MAX_SPECIES, n);
    if (store) {
        in->species = calloc(n, sizeof *in->species);
        if (in->species == NULL) {
            p->nomem = 1;
            return;
        }
        in->n_species = n;
    }
    size_t k = 0;
    const cJSON *el;
    cJSON_ArrayForEach (el, arr) {
        gm_parse_one_species(el, k, store ? &in->species[k] : NULL, p);
        k++;
    }
    if (!store)
        return;
    gm_check_names(in, p);
    double total = 0;
    for (k = 0; k < n; k++) {
        if (!in->species[k].density_ok)
            return; /* that error is reported already */
        total += in->species[k].density;
    }
    if (!(total > 0))
        gm_problem_add(p, GM_PROBLEM_VALUE, "/species",
                       "the total density must be > 0: at least one species needs a density > 0");
}

/* ---- the other top-level fields --------------------------------------- */

/* Resolves one "species" entry of a pair (a name or an index) to an index;
 * returns -1 after reporting why not. */
static long gm_pair_member(const cJSON *item, const char *ptr, const gm_input *in, gm_problem *p)
{
    char name[GM_API_NAME_MAX + 1], b[48];
    if (cJSON_IsNumber(item)) {
        double x = item->valuedouble;
        if (isfinite(x) && x == floor(x) && x >= 0 && x < (double)in->n_species)
            return (long)x;
        if (isfinite(x))
            gm_fmt(x, b);
        else
            snprintf(b, sizeof b, "one outside the double range");
        gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                       "must be a species index from 0 to %zu or a species name, got %s",
                       in->n_species - 1, b);
        return -1;
    }
    if (!cJSON_IsString(item)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr,
                       "must be a species name (a string) or index (an integer), got %s",
                       gm_json_type_name(item));
        return -1;
    }
    for (size_t k = 0; k < in->n_species; k++) {
        gm_species_name(in, k, name, sizeof name);
        if (strcmp(name, item->valuestring) == 0)
            return (long)k;
    }
    size_t len = strlen(item->valuestring);
    size_t shown = gm_utf8_prefix(item->valuestring, len, GM_QUOTE_MAX);
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                   "names no species: \"%.*s\"%s is not a name in /species", (int)shown,
                   item->valuestring, shown < len ? "..." : "");
    return -1;
}

/* Reads restitution.pairs: each element {"species": [a, b], "normal",
 * "tangential"} (a, b names or indices; normal and tangential each default
 * to the mixture-wide value), no unordered pair twice.  Needs the species
 * (names) and the defaults read first. */
static void gm_parse_pairs(const cJSON *arr, gm_input *in, int defaults_ok, gm_problem *p)
{
    const char *what = "an array of objects {\"species\": [a, b], \"normal\", \"tangential\"}";
    if (!cJSON_IsArray(arr)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, "/restitution/pairs", "must be %s, got %s", what,
                       gm_json_type_name(arr));
        return;
    }
    size_t n = (size_t)cJSON_GetArraySize(arr);
    size_t most = in->species != NULL ? in->n_species * (in->n_species + 1) / 2
                                      : (size_t)GM_MAX_SPECIES * (GM_MAX_SPECIES + 1) / 2;
    if (n > most) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/restitution/pairs",
                       "may hold at most %zu pairs (every unordered pair of species once), got %zu",
                       most, n);
        return;
    }
    int store = in->species != NULL && defaults_ok && n > 0;
    if (store) {
        in->pairs = calloc(n, sizeof *in->pairs);
        if (in->pairs == NULL) {
            p->nomem = 1;
            return;
        }
    }
    size_t j = 0, before = gm_problem_count(p);
    const cJSON *el;
    cJSON_ArrayForEach (el, arr) {
        char at[GM_PTR_SIZE], ptr[GM_PTR_SIZE];
        snprintf(at, sizeof at, "/restitution/pairs/%zu", j);
        j++;
        if (!cJSON_IsObject(el)) {
            gm_problem_add(p, GM_PROBLEM_SHAPE, at,
                           "must be an object {\"species\": [a, b], "
                           "\"normal\", \"tangential\"}, got %s",
                           gm_json_type_name(el));
            continue;
        }
        const cJSON *f[GM_COUNT(gm_pair_fields)];
        gm_members_collect(el, at, gm_pair_fields, GM_COUNT(gm_pair_fields), f, p);
        gm_pair_in pr = {0, 0, in->eps, in->beta, 0};
        int ok = 1;
        gm_join(ptr, sizeof ptr, at, "species");
        if (f[0] == NULL) {
            gm_missing(p, ptr, "an array of two species names or indices");
            ok = 0;
        } else if (!cJSON_IsArray(f[0]) || cJSON_GetArraySize(f[0]) != 2) {
            gm_problem_add(p, GM_PROBLEM_SHAPE, ptr,
                           "must be an array of two species names or indices, got %s",
                           cJSON_IsArray(f[0]) ? "an array of another length"
                                               : gm_json_type_name(f[0]));
            ok = 0;
        } else if (in->species != NULL) {
            char mptr[GM_PTR_SIZE + 4];
            snprintf(mptr, sizeof mptr, "%s/0", ptr);
            long a = gm_pair_member(cJSON_GetArrayItem(f[0], 0), mptr, in, p);
            snprintf(mptr, sizeof mptr, "%s/1", ptr);
            long b = gm_pair_member(cJSON_GetArrayItem(f[0], 1), mptr, in, p);
            ok = a >= 0 && b >= 0;
            pr.k = ok ? (size_t)a : 0;
            pr.i = ok ? (size_t)b : 0;
        } else {
            ok = 0;
        }
        gm_join(ptr, sizeof ptr, at, "normal");
        if (f[1] != NULL && gm_json_number(f[1], ptr, "a number in [0, 1]", p, &pr.eps))
            ok &= gm_check_range(pr.eps, 0, 1, "[0, 1]", ptr, p);
        else if (f[1] != NULL)
            ok = 0;
        gm_join(ptr, sizeof ptr, at, "tangential");
        if (f[2] != NULL && gm_json_number(f[2], ptr, "a number in [-1, 1]", p, &pr.beta))
            ok &= gm_check_range(pr.beta, -1, 1, "[-1, 1]", ptr, p);
        else if (f[2] != NULL)
            ok = 0;
        if (f[1] == NULL && f[2] == NULL && f[0] != NULL)
            gm_problem_add(p, GM_PROBLEM_VALUE, at,
                           "sets nothing: give \"normal\", \"tangential\" or both (unlisted "
                           "pairs take the mixture-wide values)");
        if (!ok || !store)
            continue;
        for (size_t e = 0; e < in->n_pairs; e++) {
            const gm_pair_in *q = &in->pairs[e];
            if ((q->k == pr.k && q->i == pr.i) || (q->k == pr.i && q->i == pr.k)) {
                char a[GM_API_NAME_MAX + 1], b[GM_API_NAME_MAX + 1];
                gm_species_name(in, pr.k, a, sizeof a);
                gm_species_name(in, pr.i, b, sizeof b);
                gm_join(ptr, sizeof ptr, at, "species");
                gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                               "the pair (\"%s\", \"%s\") is already set by "
                               "/restitution/pairs/%zu%s; list each pair of species once",
                               a, b, in->pairs[e].index,
                               q->k == pr.k && q->i == pr.i ? "" : " (in the other order)");
                ok = 0;
                break;
            }
        }
        if (ok) {
            pr.index = j - 1;
            in->pairs[in->n_pairs++] = pr;
        }
    }
    if (gm_problem_count(p) != before)
        in->n_pairs = 0;
}

static void gm_parse_restitution(const cJSON *obj, gm_input *in, gm_problem *p)
{
    const char *what = "an object {\"normal\": a number in [0, 1], \"tangential\": a number in "
                       "[-1, 1], \"pairs\": optional per-pair values}";
    if (obj == NULL) {
        gm_missing(p, "/restitution", what);
        return;
    }
    if (!cJSON_IsObject(obj)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, "/restitution", "must be %s, got %s", what,
                       gm_json_type_name(obj));
        return;
    }
    const cJSON *f[GM_COUNT(gm_restitution_fields)];
    gm_members_collect(obj, "/restitution", gm_restitution_fields, GM_COUNT(gm_restitution_fields),
                       f, p);
    int ok = 1;
    if (f[0] == NULL) {
        gm_missing(p, "/restitution/normal",
                   "a number in [0, 1] (the normal restitution of every pair not in \"pairs\")");
        ok = 0;
    } else if (gm_json_number(f[0], "/restitution/normal", "a number in [0, 1]", p, &in->eps)) {
        ok &= gm_check_range(in->eps, 0, 1, "[0, 1]", "/restitution/normal", p);
    } else {
        ok = 0;
    }
    if (f[1] == NULL) {
        gm_missing(p, "/restitution/tangential",
                   "a number in [-1, 1] (the tangential restitution of every pair not in "
                   "\"pairs\")");
        ok = 0;
    } else if (gm_json_number(f[1], "/restitution/tangential", "a number in [-1, 1]", p,
                              &in->beta)) {
        ok &= gm_check_range(in->beta, -1, 1, "[-1, 1]", "/restitution/tangential", p);
    } else {
        ok = 0;
    }
    if (f[2] != NULL)
        gm_parse_pairs(f[2], in, ok, p);
}

/* Fills in->times from a grid object {from, to, points, spacing}.  The
 * endpoints are exact; a log grid is from * exp(j ln(to/from) / (points-1)),
 * with its decades exact (api/loggrid.h). */
static void gm_parse_grid(const cJSON *obj, gm_input *in, gm_problem *p)
{
    const cJSON *f[GM_COUNT(gm_grid_fields)];
    gm_members_collect(obj, "/times", gm_grid_fields, GM_COUNT(gm_grid_fields), f, p);
    double from = 0, to = 0, points = 0;
    int from_ok = 0, to_ok = 0, points_ok = 0;
    char b1[GM_DOUBLE_BUF_SIZE], b2[GM_DOUBLE_BUF_SIZE];

    if (f[GRID_FROM] == NULL)
        gm_missing(p, "/times/from", "a number >= 0 (the first time)");
    else if (gm_json_number(f[GRID_FROM], "/times/from", "a number >= 0", p, &from))
        from_ok = gm_check_nonnegative(from, "/times/from", p);
    if (f[GRID_TO] == NULL)
        gm_missing(p, "/times/to", "a number >= from (the last time)");
    else if (gm_json_number(f[GRID_TO], "/times/to", "a number >= from", p, &to)) {
        to_ok = 1;
        if (from_ok && !(to >= from)) {
            gm_problem_add(p, GM_PROBLEM_VALUE, "/times/to", "must be >= from (%s), got %s",
                           gm_fmt(from, b1), gm_fmt(to, b2));
            to_ok = 0;
        }
    }
    if (f[GRID_POINTS] == NULL) {
        gm_missing(p, "/times/points", "an integer from 1 to 100000 (the number of times)");
    } else if (gm_json_number(f[GRID_POINTS], "/times/points", "an integer from 1 to 100000", p,
                              &points)) {
        if (points != floor(points) || points < 1 || points > GM_MAX_TIMES)
            gm_problem_add(p, GM_PROBLEM_VALUE, "/times/points",
                           "must be an integer from 1 to %d, got %s", GM_MAX_TIMES,
                           gm_fmt(points, b1));
        else
            points_ok = 1;
    }
    int spacing = gm_enum(f[GRID_SPACING], "/times/spacing", gm_spacing_names, 2, 0, p);
    if (spacing == 0 && from_ok && !(from > 0)) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/times/from",
                       "must be > 0 for \"spacing\": \"log\" (use \"linear\" for a grid from 0), "
                       "got %s",
                       gm_fmt(from, b1));
        from_ok = 0;
    }
    if (points_ok && points == 1 && from_ok && to_ok && from != to) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/times/points",
                       "must be > 1 when from (%s) != to (%s); one point needs from == to, got 1",
                       gm_fmt(from, b1), gm_fmt(to, b2));
        points_ok = 0;
    }
    if (!(from_ok && to_ok && points_ok && spacing >= 0))
        return;

    size_t n = (size_t)points;
    in->times = malloc(n * sizeof *in->times);
    if (in->times == NULL) {
        p->nomem = 1;
        return;
    }
    in->n_times = n;
    in->times[0] = from;
    if (n > 1) {
        double last = (double)(n - 1);
        if (spacing == 0) {
            /* api/loggrid.h: decades exact */
            gm_log_grid_fill(from, to, n - 1, in->times);
        } else {
            for (size_t j = 1; j + 1 < n; j++)
                in->times[j] = from + (to - from) * ((double)j / last);
        }
        in->times[n - 1] = to;
    }
    in->times_ok = 1;
}

/* The times the parse packed (every element a number): the same checks
 * and messages as for the tree's elements below, and no copy: in->times
 * takes the packed array over. */
static void gm_parse_packed_times(gm_input *in, gm_problem *p)
{
    gm_json_numbers *pk = in->packed;
    size_t n = pk->n;
    if (n > GM_MAX_TIMES) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/times", "may hold at most %d times, got %zu",
                       GM_MAX_TIMES, n);
        return;
    }
    size_t before = gm_problem_count(p);
    for (size_t j = 0; j < n; j++) {
        double t = pk->values[j];
        if (t >= 0 && isfinite(t))
            continue;
        char ptr[GM_PTR_SIZE];
        snprintf(ptr, sizeof ptr, "/times/%zu", j);
        if (gm_json_number_finite(t, ptr, "a number >= 0 (a time)", p, &t))
            gm_check_nonnegative(t, ptr, p);
    }
    in->times = n > 0 ? pk->values : NULL;
    in->times_packed = n > 0;
    if (n > 0) {
        pk->values = NULL; /* in->times owns them now */
        pk->n = pk->cap = 0;
    }
    in->n_times = n;
    in->times_ok = gm_problem_count(p) == before;
}

static void gm_parse_times(const cJSON *item, gm_input *in, gm_problem *p)
{
    in->times_item = item;
    if (item == NULL)
        return;
    if (cJSON_IsObject(item)) {
        gm_parse_grid(item, in, p);
        return;
    }
    if (!cJSON_IsArray(item)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, "/times",
                       "must be an array of numbers >= 0 or an object {\"from\", \"to\", "
                       "\"points\", \"spacing\"}, got %s",
                       gm_json_type_name(item));
        return;
    }
    if (in->packed != NULL && in->packed->present) {
        gm_parse_packed_times(in, p);
        return;
    }
    size_t n = (size_t)cJSON_GetArraySize(item);
    int store = n <= GM_MAX_TIMES;
    if (!store) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/times", "may hold at most %d times, got %zu",
                       GM_MAX_TIMES, n);
    } else if (n > 0) {
        in->times = malloc(n * sizeof *in->times);
        if (in->times == NULL) {
            p->nomem = 1;
            return;
        }
    }
    size_t before = gm_problem_count(p), j = 0;
    const cJSON *el;
    cJSON_ArrayForEach (el, item) {
        char ptr[GM_PTR_SIZE];
        double t;
        if (cJSON_IsNumber(el) && el->valuedouble >= 0 && isfinite(el->valuedouble)) {
            if (store) /* the common case: no pointer text to format */
                in->times[j] = el->valuedouble;
            j++;
            continue;
        }
        snprintf(ptr, sizeof ptr, "/times/%zu", j);
        if (gm_json_number(el, ptr, "a number >= 0 (a time)", p, &t) &&
            gm_check_nonnegative(t, ptr, p) && store)
            in->times[j] = t;
        j++;
    }
    if (store) {
        in->n_times = n;
        in->times_ok = gm_problem_count(p) == before;
    }
}

/* ---- warnings --------------------------------------------------------- */

static void gm_request_warn(gm_request *req, size_t *dropped, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Adds an api warning, keeping the last slot for a summary of the dropped. */
static void gm_request_warn(gm_request *req, size_t *dropped, const char *fmt, ...)
{
    if (req->n_warnings + 1 >= GM_API_MAX_WARNINGS) {
        (*dropped)++;
        return;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(req->warnings[req->n_warnings], GM_WARNING_SIZE, fmt, ap);
    va_end(ap);
    req->n_warnings++;
}

static void gm_warn_summary(gm_request *req, size_t dropped)
{
    if (dropped == 0)
        return;
    snprintf(req->warnings[req->n_warnings], GM_WARNING_SIZE,
             "%zu more given fields are not used (same reasons as above)", dropped);
    req->n_warnings++;
}

/* ---- building the scene ----------------------------------------------- */

/* Checks what depends on "start" before the mixture exists: with "hcs" only
 * species 0's T_tr is used (warn about the rest), with "given" every T_tr is
 * required. */
static void gm_check_start(const gm_input *in, gm_request *req, size_t *dropped, gm_problem *p)
{
    if (in->species == NULL || in->start < 0)
        return;
    for (size_t k = 0; k < in->n_species; k++) {
        const gm_species_in *sp = &in->species[k];
        if (in->start == GM_START_HCS) {
            if (k > 0 && sp->has_T_tr)
                gm_request_warn(req, dropped,
                                "/species/%zu/T_tr is not used with start \"hcs\" (the "
                                "temperatures of the homogeneous cooling state are computed "
                                "from /species/0/T_tr)",
                                k);
            if (sp->has_T_rot)
                gm_request_warn(req, dropped, "/species/%zu/T_rot is not used with start \"hcs\"",
                                k);
        } else if (!sp->has_T_tr) {
            char ptr[GM_PTR_SIZE];
            snprintf(ptr, sizeof ptr, "/species/%zu/T_tr", k);
            gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                           "is required with start \"given\": a number > 0 (the initial "
                           "translational temperature)");
        }
    }
}

/* Reports a core error about the mixture at /species/<k>[/<field>]. */
static void gm_core_error(const gm_error *err, gm_problem *p)
{
    char ptr[GM_PTR_SIZE];
    if (err->species >= 0 && err->field[0] != '\0')
        snprintf(ptr, sizeof ptr, "/species/%d/%s", err->species, err->field);
    else if (err->species >= 0)
        snprintf(ptr, sizeof ptr, "/species/%d", err->species);
    else
        snprintf(ptr, sizeof ptr, "/species");
    gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "%s", err->message);
}

static unsigned gm_wants(gm_endpoint endpoint, int has_times)
{
    switch (endpoint) {
    case GM_ENDPOINT_TEMPERATURES:
        return has_times ? GM_WANT_TEMPERATURE_SERIES : 0;
    case GM_ENDPOINT_DIFFUSION:
        return has_times ? GM_WANT_DIFFUSION_SERIES : 0;
    case GM_ENDPOINT_MSD:
        return GM_WANT_MSD;
    case GM_ENDPOINT_SIMULATE:
        return GM_WANT_MSD; /* the theory beside the simulation */
    default:
        return 0; /* a sweep parses each point as one of the three */
    }
}

/* Numbers the response would hold per time, for the size limit. */
static size_t gm_values_per_time(gm_endpoint endpoint, const gm_mixture *mix)
{
    switch (endpoint) {
    case GM_ENDPOINT_TEMPERATURES:
        return 1 + mix->n + mix->n_rotating;
    case GM_ENDPOINT_DIFFUSION:
        return 1 + 2 * mix->n;
    case GM_ENDPOINT_MSD:
        return 2 + mix->n;
    case GM_ENDPOINT_SIMULATE:
        return 2 + 9 * mix->n; /* + 8 simulated series each */
    default:
        return 1;
    }
}

/* Builds the scene from a valid input: the mixture (prepared), the start
 * temperatures, the grid and the options.  Reports what only the prepared
 * mixture can tell (phi >= 1, T_rot needed by rotating species). */
static void gm_build(gm_request *req, gm_input *in, const gm_api_options *opts, size_t *dropped,
                     gm_problem *p)
{
    size_t n = in->n_species;
    gm_scene *s = gm_scene_alloc(n, in->n_times);
    req->names = malloc(n * (GM_API_NAME_MAX + 1));
    if (s == NULL || req->names == NULL) {
        gm_scene_free(s);
        p->nomem = 1;
        return;
    }
    req->scene = s;
    /* the warnings name species as the response does */
    s->names = req->names;
    s->name_stride = GM_API_NAME_MAX + 1;
    gm_error err;
    gm_error_clear(&err);
    for (size_t k = 0; k < n; k++) {
        const gm_species_in *sp = &in->species[k];
        gm_species_name(in, k, req->names + k * (GM_API_NAME_MAX + 1), GM_API_NAME_MAX + 1);
        if (gm_mixture_set_species(s->mix, k, sp->mass, sp->diameter, sp->density, sp->inertia,
                                   &err) != GM_OK) {
            if (err.species < 0)
                err.species = (int)k;
            gm_core_error(&err, p);
        }
    }
    if (gm_mixture_set_restitution(s->mix, in->eps, in->beta, &err) != GM_OK) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/restitution", "%s", err.message);
        return;
    }
    for (size_t e = 0; e < in->n_pairs; e++) {
        const gm_pair_in *pr = &in->pairs[e];
        if (gm_mixture_set_pair_restitution(s->mix, pr->k, pr->i, pr->eps, pr->beta, &err) !=
            GM_OK) {
            char ptr[GM_PTR_SIZE];
            snprintf(ptr, sizeof ptr, "/restitution/pairs/%zu", pr->index);
            gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "%s", err.message);
            return;
        }
    }
    s->model = (gm_model)in->model;
    s->kinetic_iterate = (gm_kinetic_iterate_mode)in->kinetic_iterate;
    gm_mixture_set_pair_correlation(s->mix, (gm_pair_correlation)in->pair_correlation);
    if (gm_problem_count(p) > 0)
        return;
    if (gm_mixture_prepare(s->mix, &err) != GM_OK) {
        gm_problem_add(p, GM_PROBLEM_VALUE, "/species", "%s", err.message);
        return;
    }

    s->start = (gm_start)in->start;
    if (in->start == GM_START_HCS) {
        if (in->species[0].has_T_tr)
            s->T_tr0[0] = in->species[0].T_tr;
    } else {
        for (size_t k = 0; k < n; k++) {
            const gm_species_in *sp = &in->species[k];
            s->T_tr0[k] = sp->T_tr;
            if (s->mix->rotates[k]) {
                if (sp->has_T_rot) {
                    s->T_rot0[k] = sp->T_rot;
                } else {
                    char ptr[GM_PTR_SIZE];
                    snprintf(ptr, sizeof ptr, "/species/%zu/T_rot", k);
                    gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                                   "is required with start \"given\" for a species that rotates: "
                                   "a number > 0 (the initial rotational temperature)");
                }
            } else if (sp->has_T_rot) {
                gm_request_warn(req, dropped,
                                "/species/%zu/T_rot is not used: the species carries no "
                                "rotational energy (inertia 0 or tangential restitution -1)",
                                k);
            }
        }
    }

    size_t per_time = gm_values_per_time(req->endpoint, s->mix);
    if (in->n_times > 0 && per_time > GM_API_MAX_VALUES / in->n_times)
        gm_problem_add(p, GM_PROBLEM_VALUE, "/times",
                       "the response would hold %zu times x %zu values, more than the %d values "
                       "one response may hold; ask for fewer times or fewer species",
                       in->n_times, per_time, GM_API_MAX_VALUES);

    if (in->n_times > 0)
        memcpy(s->times, in->times, in->n_times * sizeof *s->times);
    s->n_times = in->n_times;
    s->want = gm_wants(req->endpoint, req->has_times);
    if (in->has_tolerance)
        s->tolerance = in->tolerance;
    s->integrator = (gm_integrator)in->integrator;
    double budget = opts != NULL && opts->compute_seconds > 0 ? opts->compute_seconds
                                                              : GM_DEFAULT_DEADLINE_SECONDS;
    s->deadline = gm_clock_seconds() + budget;
}

/* ---- the entry point -------------------------------------------------- */

static cJSON *gm_request_read_json_packed(const char *body, size_t length, gm_json_numbers *packed,
                                          gm_problem *p);

cJSON *gm_request_read_json(const char *body, size_t length, gm_problem *p)
{
    return gm_request_read_json_packed(body, length, NULL, p);
}

/* gm_request_read_json; with packed, the top-level "times" array of
 * numbers goes there instead of the tree (gm_json_parse_packed). */
static cJSON *gm_request_read_json_packed(const char *body, size_t length, gm_json_numbers *packed,
                                          gm_problem *p)
{
    if (packed != NULL)
        memset(packed, 0, sizeof *packed);
    const char *nul = length > 0 ? memchr(body, '\0', length) : NULL;
    if (nul != NULL) {
        gm_problem_set(p, 400, "invalid-json", "The body is not valid JSON",
                       "the body contains a NUL byte at byte offset %zu", (size_t)(nul - body));
        return NULL;
    }
    gm_json_error jerr;
    cJSON *root = NULL;
    gm_budget_refused_here(); /* cleared: a refusal from now on is the parse's */
    int rc = packed != NULL ? gm_json_parse_packed(body, length, "times", &root, packed, &jerr)
                            : gm_json_parse(body, length, &root, &jerr);
    if (rc == GM_JSON_ENOMEM && gm_budget_refused_here()) {
        gm_problem_set(p, 503, "overloaded", "Server overloaded",
                       "the server holds as much memory for requests as it may (--max-memory) "
                       "and could not read this body; retry later");
        return NULL;
    }
    if (rc == GM_JSON_ENOMEM) {
        gm_problem_set(p, 503, "out-of-memory", "Out of memory",
                       "the server ran out of memory while reading the request");
        return NULL;
    }
    if (rc == GM_JSON_ETOOBIG) {
        gm_problem_set(p, 413, "payload-too-large", "Request body too large",
                       "the body holds %s (at byte offset %zu); a valid request needs far fewer",
                       jerr.message, jerr.offset);
        return NULL;
    }
    if (rc != GM_JSON_OK) {
        gm_problem_set(p, 400, "invalid-json", "The body is not valid JSON",
                       "invalid JSON at byte offset %zu: %s", jerr.offset, jerr.message);
        return NULL;
    }
    return root;
}

static int gm_request_from_tree(gm_request *req, gm_endpoint endpoint, const cJSON *root,
                                gm_json_numbers *packed, const gm_api_options *opts,
                                gm_problem *prob);

int gm_request_parse(gm_request *req, gm_endpoint endpoint, const char *body, size_t length,
                     const gm_api_options *opts, gm_problem *prob)
{
    memset(req, 0, sizeof *req);
    req->endpoint = endpoint;
    req->format = opts != NULL ? opts->format : GM_FORMAT_JSON;

    gm_json_numbers packed;
    cJSON *root = gm_request_read_json_packed(body, length, &packed, prob);
    if (root == NULL)
        return -1;
    int rc = gm_request_from_tree(req, endpoint, root, &packed, opts, prob);
    cJSON_Delete(root);
    gm_json_numbers_free(&packed);
    return rc;
}

int gm_request_from_json(gm_request *req, gm_endpoint endpoint, const cJSON *root,
                         const gm_api_options *opts, gm_problem *prob)
{
    return gm_request_from_tree(req, endpoint, root, NULL, opts, prob);
}

/* gm_request_from_json with, when packed is not NULL, the top-level times
 * that the parse kept out of the tree (gm_json_parse_packed); the packed
 * array may be taken over (packed then holds no values). */
static int gm_request_from_tree(gm_request *req, gm_endpoint endpoint, const cJSON *root,
                                gm_json_numbers *packed, const gm_api_options *opts,
                                gm_problem *prob)
{
    memset(req, 0, sizeof *req);
    req->endpoint = endpoint;
    req->format = opts != NULL ? opts->format : GM_FORMAT_JSON;
    if (!cJSON_IsObject(root)) {
        gm_problem_add(prob, GM_PROBLEM_SHAPE, "", "the request must be a JSON object, got %s",
                       gm_json_type_name(root));
        gm_problem_conclude(prob);
        return -1;
    }

    gm_input in;
    memset(&in, 0, sizeof in);
    in.packed = packed;
    size_t dropped = 0;
    const cJSON *f[GM_COUNT(gm_top_fields)];
    gm_members_collect(root, "", gm_top_fields, GM_COUNT(gm_top_fields), f, prob);
    gm_parse_species(f[TOP_SPECIES], &in, prob);
    gm_parse_restitution(f[TOP_RESTITUTION], &in, prob);
    in.pair_correlation = gm_enum(f[TOP_PAIR], "/pair_correlation", gm_g2_names, 2, GM_G2_PY, prob);
    in.start = gm_enum(f[TOP_START], "/start", gm_start_names, 2, GM_START_HCS, prob);
    gm_parse_times(f[TOP_TIMES], &in, prob);
    if (f[TOP_TOLERANCE] != NULL) {
        char range[32];
        snprintf(range, sizeof range, "[%g, %g]", GM_TOLERANCE_MIN, GM_TOLERANCE_MAX);
        char what[128];
        snprintf(what, sizeof what, "a number in %s (a relative tolerance)", range);
        if (gm_json_number(f[TOP_TOLERANCE], "/tolerance", what, prob, &in.tolerance))
            in.has_tolerance = gm_check_range(in.tolerance, GM_TOLERANCE_MIN, GM_TOLERANCE_MAX,
                                              range, "/tolerance", prob);
    }
    in.integrator = gm_enum(f[TOP_INTEGRATOR], "/integrator", gm_integrator_names, 3,
                            GM_INTEGRATOR_RK8PD, prob);
    in.model = gm_enum(f[TOP_MODEL], "/model", gm_model_names, GM_COUNT(gm_model_names),
                       GM_MODEL_PAPER, prob);
    in.kinetic_iterate = gm_enum(f[TOP_KINETIC], "/kinetic_iterate", gm_kinetic_names,
                                 GM_COUNT(gm_kinetic_names), GM_KINETIC_LIGHT_SPECIES, prob);
    /* the iterate refines the extended model's HCS: elsewhere asking for it
     * would be silently meaningless (light_species, the default, is a rule
     * that picks no species there) */
    if (in.kinetic_iterate >= GM_KINETIC_FINITE_TAILS && in.model >= 0 && in.start >= 0 &&
        (in.model != GM_MODEL_EXTENDED || in.start != GM_START_HCS))
        gm_problem_add(prob, GM_PROBLEM_VALUE, "/kinetic_iterate",
                       "\"%s\" needs \"model\": \"extended\" and \"start\": \"hcs\" (the "
                       "kinetic iterate refines the extended model's HCS temperatures); got "
                       "\"model\": \"%s\", \"start\": \"%s\"",
                       gm_kinetic_names[in.kinetic_iterate], gm_model_names[in.model],
                       in.start == GM_START_HCS ? "hcs" : "given");
    gm_check_start(&in, req, &dropped, prob);
    req->has_times = in.times_item != NULL;
    if (in.times_item == NULL && (endpoint == GM_ENDPOINT_MSD || endpoint == GM_ENDPOINT_SIMULATE))
        gm_missing(prob, "/times",
                   endpoint == GM_ENDPOINT_MSD
                       ? "/v1/msd needs a time grid: an array of times >= 0 or an object "
                         "{\"from\", \"to\", \"points\", \"spacing\"}"
                       : "/v1/simulate needs a time grid: an array of times >= 0 or an object "
                         "{\"from\", \"to\", \"points\", \"spacing\"}");
    else if (in.times_item == NULL && req->format == GM_FORMAT_CSV)
        gm_problem_add(prob, GM_PROBLEM_VALUE, "/times",
                       "text/csv needs a time grid: give \"times\" (an array or {\"from\", "
                       "\"to\", \"points\"})");

    if (gm_problem_count(prob) == 0 && !prob->nomem)
        gm_build(req, &in, opts, &dropped, prob);
    gm_warn_summary(req, dropped);

    free(in.species);
    free(in.pairs);
    if (in.times_packed)
        cJSON_free(in.times);
    else
        free(in.times); /* names were copied in gm_build: the tree may go now */
    if (gm_problem_conclude(prob)) {
        gm_request_free(req);
        return -1;
    }
    return 0;
}

const char *gm_request_name(const gm_request *req, size_t k)
{
    return req->names + k * (GM_API_NAME_MAX + 1);
}

void gm_request_free(gm_request *req)
{
    gm_scene_free(req->scene);
    free(req->names);
    req->scene = NULL;
    req->names = NULL;
    req->n_warnings = 0;
}
