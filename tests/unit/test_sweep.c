/* Sweeps (api/sweep.h): JSON Pointer resolution, every refusal of a sweep
 * request with its status and pointer, the grid (explicit, linear, log,
 * downwards, row-major), each point's response against the single request,
 * a bad point among good ones, continuation (same answers, fewer
 * iterations, the hard region beta -> -1), the compute budget, the three
 * output formats, and a reader that goes away. */
/* clang-format off: cmocka needs these first, in this order */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
/* clang-format on */

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/buf.h"
#include "api/handle.h"
#include "api/json_pointer.h"
#include "api/sweep.h"

#define TERNARY                                                                                    \
    "{\"species\":[{\"name\":\"m1\",\"mass\":1,\"diameter\":1,\"density\":0.001},"                 \
    "{\"name\":\"m100\",\"mass\":100,\"diameter\":4.641588833612779,\"density\":0.001},"           \
    "{\"name\":\"m500\",\"mass\":500,\"diameter\":7.937005259840998,\"density\":0.001}],"          \
    "\"restitution\":{\"normal\":0.5,\"tangential\":0.5}"

/* ---- helpers ----------------------------------------------------------- */

static gm_api_reply run(const char *body, gm_format format, double seconds)
{
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = format;
    opts.compute_seconds = seconds;
    gm_api_reply r;
    gm_api_handle(GM_ENDPOINT_SWEEP, body, strlen(body), &opts, &r);
    assert_non_null(r.body);
    return r;
}

static cJSON *run_json(const char *body)
{
    gm_api_reply r = run(body, GM_FORMAT_JSON, 0);
    if (r.status != 200)
        fprintf(stderr, "%s\n", r.body);
    assert_int_equal(r.status, 200);
    assert_string_equal(r.content_type, "application/json");
    cJSON *doc = cJSON_Parse(r.body);
    assert_non_null(doc);
    gm_api_reply_free(&r);
    return doc;
}

/* Expects a refusal with status and an error at pointer. */
static void refused(const char *body, int status, const char *pointer, const char *phrase)
{
    gm_api_reply r = run(body, GM_FORMAT_JSON, 0);
    if (r.status != status || strstr(r.body, pointer) == NULL ||
        (phrase && strstr(r.body, phrase) == NULL))
        fprintf(stderr, "for %s\n got %d %s\n", body, r.status, r.body);
    assert_int_equal(r.status, status);
    assert_string_equal(r.content_type, "application/problem+json");
    cJSON *doc = cJSON_Parse(r.body);
    assert_non_null(doc);
    int found = 0;
    const cJSON *e;
    cJSON_ArrayForEach (e, cJSON_GetObjectItem(doc, "errors")) {
        const cJSON *p = cJSON_GetObjectItem(e, "pointer");
        const cJSON *d = cJSON_GetObjectItem(e, "detail");
        if (strcmp(p->valuestring, pointer) == 0 &&
            (phrase == NULL || strstr(d->valuestring, phrase) != NULL))
            found = 1;
    }
    assert_true(found);
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

static const cJSON *point(const cJSON *doc, int i)
{
    return cJSON_GetArrayItem(cJSON_GetObjectItem(doc, "points"), i);
}

/* The text of member "response" of a compact point object, as sent. */
static char *response_text(const char *line)
{
    const char *r = strstr(line, "\"response\":");
    assert_non_null(r);
    r += strlen("\"response\":");
    size_t n = strlen(r);
    while (n > 0 && (r[n - 1] == '\n'))
        n--;
    char *s = malloc(n);
    memcpy(s, r, n - 1); /* drop the point object's closing brace */
    s[n - 1] = '\0';
    return s;
}

/* ---- JSON Pointer ------------------------------------------------------ */

static void test_pointer(void **state)
{
    (void)state;
    cJSON *doc =
        cJSON_Parse("{\"a\":{\"b/c\":1,\"d~e\":2,\"\":3},\"l\":[10,11,12],\"s\":\"x\",\"x\":{}}");
    char why[200];
    assert_ptr_equal(gm_json_pointer_get(doc, "", why, sizeof why), doc);
    assert_int_equal(gm_json_pointer_get(doc, "/a/b~1c", why, sizeof why)->valueint, 1);
    assert_int_equal(gm_json_pointer_get(doc, "/a/d~0e", why, sizeof why)->valueint, 2);
    assert_int_equal(gm_json_pointer_get(doc, "/a/", why, sizeof why)->valueint, 3);
    assert_int_equal(gm_json_pointer_get(doc, "/l/0", why, sizeof why)->valueint, 10);
    assert_int_equal(gm_json_pointer_get(doc, "/l/2", why, sizeof why)->valueint, 12);

    assert_null(gm_json_pointer_get(doc, "/l/3", why, sizeof why));
    assert_non_null(strstr(why, "past the end"));
    assert_null(gm_json_pointer_get(doc, "/l/01", why, sizeof why));
    assert_non_null(strstr(why, "not an array index"));
    assert_null(gm_json_pointer_get(doc, "/l/-", why, sizeof why));
    assert_null(gm_json_pointer_get(doc, "/l/-1", why, sizeof why));
    assert_null(gm_json_pointer_get(doc, "/l/99999999999", why, sizeof why));
    assert_null(gm_json_pointer_get(doc, "/a/b~2c", why, sizeof why));
    assert_non_null(strstr(why, "~0"));
    assert_null(gm_json_pointer_get(doc, "/a/b~", why, sizeof why));
    assert_null(gm_json_pointer_get(doc, "/A", why, sizeof why)); /* case matters */
    assert_non_null(strstr(why, "no member"));
    assert_null(gm_json_pointer_get(doc, "/s/0", why, sizeof why));
    assert_non_null(strstr(why, "not an object or array"));
    assert_null(gm_json_pointer_get(doc, "a", why, sizeof why));
    assert_non_null(strstr(why, "start with"));
    cJSON_Delete(doc);
}

/* ---- refusals ------------------------------------------------------------ */

static void test_refusals(void **state)
{
    (void)state;
    refused("[1]", 400, "", "JSON object");
    gm_api_reply r = run("{", GM_FORMAT_JSON, 0);
    assert_int_equal(r.status, 400);
    assert_non_null(strstr(r.body, "invalid-json"));
    gm_api_reply_free(&r);
    r = run("{\"endpoint\":\"msd\",\"endpoint\":\"msd\"}", GM_FORMAT_JSON, 0);
    assert_int_equal(r.status, 400); /* strict JSON: duplicate keys */
    gm_api_reply_free(&r);
}

static void test_refusals_fields(void **state)
{
    (void)state;
    char b[2048];
    const char *axis = "\"axes\":[{\"path\":\"/restitution/normal\",\"values\":[0.5]}]";
#define BASE "\"base\":" TERNARY "}"
    snprintf(b, sizeof b, "{\"endpoint\":\"msd\"," BASE ",%s,\"x\":1}", axis);
    refused(b, 400, "/x", "unknown field");
    snprintf(b, sizeof b, "{" BASE ",%s}", axis);
    refused(b, 400, "/endpoint", "required");
    snprintf(b, sizeof b, "{\"endpoint\":3," BASE ",%s}", axis);
    refused(b, 400, "/endpoint", NULL);
    snprintf(b, sizeof b, "{\"endpoint\":\"sweep\"," BASE ",%s}", axis);
    refused(b, 422, "/endpoint", "\"sweep\"");
    snprintf(b, sizeof b, "{\"endpoint\":\"temperature\"," BASE ",%s}", axis);
    refused(b, 422, "/endpoint", "\"simulate\"");
    snprintf(b, sizeof b, "{\"endpoint\":\"msd\",\"base\":[1],%s}", axis);
    refused(b, 400, "/base", "object");
    snprintf(b, sizeof b, "{\"endpoint\":\"msd\",%s}", axis);
    refused(b, 400, "/base", "required");
    snprintf(b, sizeof b, "{\"endpoint\":\"msd\"," BASE ",%s,\"continuation\":1}", axis);
    refused(b, 400, "/continuation", "true or false");
    refused("{\"endpoint\":\"msd\"," BASE "}", 400, "/axes", "required");
    refused("{\"endpoint\":\"msd\"," BASE ",\"axes\":{}}", 400, "/axes", "array");
    refused("{\"endpoint\":\"msd\"," BASE ",\"axes\":[]}", 422, "/axes", "1 or 2");
    refused("{\"endpoint\":\"msd\"," BASE ",\"axes\":[{\"path\":\"/restitution/normal\","
            "\"values\":[1]},{\"path\":\"/restitution/tangential\",\"values\":[1]},"
            "{\"path\":\"/species/0/mass\",\"values\":[1]}]}",
            422, "/axes", "1 or 2");
    refused("{\"endpoint\":\"msd\"," BASE ",\"axes\":[3]}", 400, "/axes/0", NULL);
}

static void test_refusals_axes(void **state)
{
    (void)state;
    const char *pre = "{\"endpoint\":\"diffusion\"," BASE ",\"axes\":[";
    char b[2048];
#define AX(s) (snprintf(b, sizeof b, "%s%s]}", pre, s), b)
    refused(AX("{\"values\":[1]}"), 400, "/axes/0/path", "required");
    refused(AX("{\"path\":7,\"values\":[1]}"), 400, "/axes/0/path", "string");
    refused(AX("{\"path\":\"/species/3/mass\",\"values\":[1]}"), 422, "/axes/0/path",
            "past the end");
    refused(AX("{\"path\":\"/species/0/inertia\",\"values\":[1]}"), 422, "/axes/0/path",
            "no member");
    refused(AX("{\"path\":\"/species/0/name\",\"values\":[1]}"), 422, "/axes/0/path", "a string");
    refused(AX("{\"path\":\"/restitution\",\"values\":[1]}"), 422, "/axes/0/path", "an object");
    refused(AX("{\"path\":\"restitution/normal\",\"values\":[1]}"), 422, "/axes/0/path",
            "start with");
    refused(AX("{\"path\":\"/species/00/mass\",\"values\":[1]}"), 422, "/axes/0/path", NULL);
    refused(AX("{\"path\":\"/restitution/normal\",\"values\":[1]},"
               "{\"path\":\"/restitution/normal\",\"values\":[1]}"),
            422, "/axes/1/path", "same number");
    refused(AX("{\"path\":\"/restitution/normal\"}"), 400, "/axes/0/values", "required");
    refused(AX("{\"path\":\"/restitution/normal\",\"values\":[]}"), 422, "/axes/0/values",
            "1 to 10000");
    refused(AX("{\"path\":\"/restitution/normal\",\"values\":[1,\"a\"]}"), 400, "/axes/0/values/1",
            "number");
    refused(AX("{\"path\":\"/restitution/normal\",\"values\":[1e999]}"), 422, "/axes/0/values/0",
            "finite");
    refused(AX("{\"path\":\"/restitution/normal\",\"values\":[1],\"from\":0}"), 400, "/axes/0",
            "not both");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1}"), 400, "/axes/0/points",
            "required");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":2.5}"), 422,
            "/axes/0/points", "integer");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":0}"), 422,
            "/axes/0/points", NULL);
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":1}"), 422,
            "/axes/0/points", "from == to");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":3,"
               "\"spacing\":\"log\"}"),
            422, "/axes/0/from", "> 0");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":3,"
               "\"spacing\":\"cubic\"}"),
            422, "/axes/0/spacing", NULL);
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":3,\"step\":1}"),
            400, "/axes/0/step", "unknown");
    refused(AX("{\"path\":\"/restitution/normal\",\"from\":0,\"to\":1,\"points\":101},"
               "{\"path\":\"/restitution/tangential\",\"from\":0,\"to\":1,\"points\":100}"),
            422, "/axes", "10000");
    /* the output would pass the ceiling: 10 points of 100000 times */
    snprintf(b, sizeof b,
             "{\"endpoint\":\"msd\",\"base\":" TERNARY ",\"times\":{\"from\":1,\"to\":2,"
             "\"points\":100000}},\"axes\":[{\"path\":\"/restitution/normal\",\"from\":0,"
             "\"to\":1,\"points\":100}]}");
    refused(b, 422, "/axes", "MiB");
}

/* ---- the grid and the points -------------------------------------------- */

static void test_grid(void **state)
{
    (void)state;
    cJSON *doc = run_json("{\"endpoint\":\"temperatures\",\"base\":" TERNARY "},"
                          "\"axes\":[{\"path\":\"/species/1/mass\",\"from\":1000,\"to\":1,"
                          "\"points\":4,\"spacing\":\"log\"},"
                          "{\"path\":\"/restitution/normal\",\"from\":0.2,\"to\":0.8,"
                          "\"points\":3}]}");
    const cJSON *axes = cJSON_GetObjectItem(doc, "axes");
    assert_int_equal(cJSON_GetArraySize(axes), 2);
    const cJSON *v0 = cJSON_GetObjectItem(cJSON_GetArrayItem(axes, 0), "values");
    const cJSON *v1 = cJSON_GetObjectItem(cJSON_GetArrayItem(axes, 1), "values");
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetArrayItem(axes, 0), "path")->valuestring,
                        "/species/1/mass");
    assert_true(cJSON_GetArrayItem(v0, 0)->valuedouble == 1000); /* exact ends */
    assert_true(cJSON_GetArrayItem(v0, 3)->valuedouble == 1);
    assert_true(fabs(cJSON_GetArrayItem(v0, 1)->valuedouble - 100) < 1e-12);
    assert_true(cJSON_GetArrayItem(v1, 1)->valuedouble == 0.5);
    const cJSON *pts = cJSON_GetObjectItem(doc, "points");
    assert_int_equal(cJSON_GetArraySize(pts), 12);
    /* row-major, last axis fastest; each point's values are its axes' */
    for (int q = 0; q < 12; q++) {
        const cJSON *p = point(doc, q);
        const cJSON *idx = cJSON_GetObjectItem(p, "index");
        const cJSON *val = cJSON_GetObjectItem(p, "values");
        int i = cJSON_GetArrayItem(idx, 0)->valueint, j = cJSON_GetArrayItem(idx, 1)->valueint;
        assert_int_equal(i, q / 3);
        assert_int_equal(j, q % 3);
        assert_true(cJSON_GetArrayItem(val, 0)->valuedouble ==
                    cJSON_GetArrayItem(v0, i)->valuedouble);
        assert_true(cJSON_GetArrayItem(val, 1)->valuedouble ==
                    cJSON_GetArrayItem(v1, j)->valuedouble);
        assert_non_null(cJSON_GetObjectItem(p, "response"));
    }
    const cJSON *meta = cJSON_GetObjectItem(doc, "meta");
    assert_int_equal(cJSON_GetObjectItem(meta, "points")->valueint, 12);
    assert_int_equal(cJSON_GetObjectItem(meta, "succeeded")->valueint, 12);
    assert_int_equal(cJSON_GetObjectItem(meta, "failed")->valueint, 0);
    assert_string_equal(cJSON_GetObjectItem(meta, "endpoint")->valuestring, "temperatures");
    cJSON_Delete(doc);
}

/* The ternary mixture with species 2's mass and beta left open (%s), and a
 * time grid. */
#define TEMPLATE                                                                                   \
    "{\"species\":[{\"name\":\"m1\",\"mass\":1,\"diameter\":1,\"density\":0.001},"                 \
    "{\"name\":\"m100\",\"mass\":100,\"diameter\":4.641588833612779,\"density\":0.001},"           \
    "{\"name\":\"m500\",\"mass\":%s,\"diameter\":7.937005259840998,\"density\":0.001}],"           \
    "\"restitution\":{\"normal\":0.5,\"tangential\":%s},"                                          \
    "\"times\":{\"from\":0.01,\"to\":1e5,\"points\":9}}"

/* Without continuation every point is byte for byte the single request's;
 * with it, the same numbers to round-off. */
static void check_points_against_single(int continuation)
{
    char base[2048], body[4096];
    snprintf(base, sizeof base, TEMPLATE, "500", "0.5");
    snprintf(body, sizeof body,
             "{\"endpoint\":\"msd\",\"continuation\":%s,\"base\":%s,\"axes\":["
             "{\"path\":\"/restitution/tangential\",\"values\":[0.9,-0.5,-0.99]},"
             "{\"path\":\"/species/2/mass\",\"values\":[10,1000]}]}",
             continuation ? "true" : "false", base);
    gm_api_reply r = run(body, GM_FORMAT_NDJSON, 0);
    assert_int_equal(r.status, 200);
    assert_string_equal(r.content_type, "application/x-ndjson");
    const char *const betas[] = {"0.9", "-0.5", "-0.99"}, *const masses[] = {"10", "1000"};
    char *save = NULL, *line = strtok_r(r.body, "\n", &save);
    assert_non_null(strstr(line, "\"axes\""));
    for (int q = 0; q < 6; q++) {
        line = strtok_r(NULL, "\n", &save);
        assert_non_null(line);
        char req[2048];
        snprintf(req, sizeof req, TEMPLATE, masses[q % 2], betas[q / 2]);
        gm_api_reply single;
        gm_api_handle(GM_ENDPOINT_MSD, req, strlen(req), NULL, &single);
        assert_int_equal(single.status, 200);
        char *got = response_text(line);
        /* the body may end with a newline; the point's response is the JSON value */
        if (single.length > 0 && single.body[single.length - 1] == '\n')
            single.body[--single.length] = '\0';
        if (!continuation) {
            assert_string_equal(got, single.body);
        } else {
            cJSON *a = cJSON_Parse(got), *e = cJSON_Parse(single.body);
            for (int k = 0; k < 3; k++) {
                const cJSON *sa = cJSON_GetArrayItem(cJSON_GetObjectItem(a, "species"), k);
                const cJSON *se = cJSON_GetArrayItem(cJSON_GetObjectItem(e, "species"), k);
                const char *fields[] = {"T_tr", "T_rot", "tau_v", "D"};
                for (int f = 0; f < 4; f++) {
                    double x = cJSON_GetObjectItem(sa, fields[f])->valuedouble;
                    double y = cJSON_GetObjectItem(se, fields[f])->valuedouble;
                    assert_true(fabs(x - y) <= 1e-12 * fabs(y));
                }
            }
            cJSON_Delete(a);
            cJSON_Delete(e);
        }
        free(got);
        gm_api_reply_free(&single);
    }
    line = strtok_r(NULL, "\n", &save);
    assert_non_null(strstr(line, "{\"meta\":"));
    assert_null(strtok_r(NULL, "\n", &save));
    gm_api_reply_free(&r);
}

static void test_points_are_single_requests(void **state)
{
    (void)state;
    check_points_against_single(0);
    check_points_against_single(1);
}

/* One bad point is that point's problem document; the rest are computed. */
static void test_bad_point(void **state)
{
    (void)state;
    cJSON *doc = run_json("{\"endpoint\":\"diffusion\",\"base\":" TERNARY "},"
                          "\"axes\":[{\"path\":\"/restitution/tangential\","
                          "\"values\":[0.5,1.5,-0.5]}]}");
    assert_non_null(cJSON_GetObjectItem(point(doc, 0), "response"));
    assert_non_null(cJSON_GetObjectItem(point(doc, 2), "response"));
    const cJSON *err = cJSON_GetObjectItem(point(doc, 1), "error");
    assert_non_null(err);
    assert_null(cJSON_GetObjectItem(point(doc, 1), "response"));
    assert_int_equal(cJSON_GetObjectItem(err, "status")->valueint, 422);
    const cJSON *e0 = cJSON_GetArrayItem(cJSON_GetObjectItem(err, "errors"), 0);
    assert_string_equal(cJSON_GetObjectItem(e0, "pointer")->valuestring, "/restitution/tangential");
    const cJSON *meta = cJSON_GetObjectItem(doc, "meta");
    assert_int_equal(cJSON_GetObjectItem(meta, "succeeded")->valueint, 2);
    assert_int_equal(cJSON_GetObjectItem(meta, "failed")->valueint, 1);
    cJSON_Delete(doc);

    /* a base that is wrong everywhere still gives a sweep of problems */
    doc = run_json("{\"endpoint\":\"diffusion\",\"base\":{\"species\":[{\"mass\":1}],"
                   "\"restitution\":{\"normal\":0.5,\"tangential\":0.5}},"
                   "\"axes\":[{\"path\":\"/species/0/mass\",\"values\":[1,2]}]}");
    assert_int_equal(
        cJSON_GetObjectItem(cJSON_GetObjectItem(point(doc, 1), "error"), "status")->valueint, 400);
    cJSON_Delete(doc);
}

/* From beta = 0.9 down to -0.9999: every point converges, continuation
 * takes fewer HCS iterations and gives the same numbers. */
static void test_continuation(void **state)
{
    (void)state;
    long iterations[2];
    cJSON *docs[2];
    for (int c = 0; c < 2; c++) {
        char body[2048];
        snprintf(body, sizeof body,
                 "{\"endpoint\":\"diffusion\",\"continuation\":%s,\"base\":" TERNARY "},"
                 "\"axes\":[{\"path\":\"/restitution/tangential\",\"from\":0.9,"
                 "\"to\":-0.9999,\"points\":200}]}",
                 c ? "true" : "false");
        docs[c] = run_json(body);
        const cJSON *meta = cJSON_GetObjectItem(docs[c], "meta");
        assert_int_equal(cJSON_GetObjectItem(meta, "succeeded")->valueint, 200);
        iterations[c] = (long)cJSON_GetObjectItem(meta, "hcs_iterations")->valuedouble;
        assert_true(cJSON_IsTrue(cJSON_GetObjectItem(meta, "continuation")) == c);
    }
    assert_true(iterations[1] < iterations[0]);
    for (int q = 0; q < 200; q++) {
        const cJSON *a = cJSON_GetObjectItem(point(docs[0], q), "response");
        const cJSON *b = cJSON_GetObjectItem(point(docs[1], q), "response");
        for (int k = 0; k < 3; k++) {
            double x =
                cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(a, "species"), k), "D")
                    ->valuedouble;
            double y =
                cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(b, "species"), k), "D")
                    ->valuedouble;
            assert_true(fabs(x - y) <= 1e-11 * fabs(x));
        }
    }
    cJSON_Delete(docs[0]);
    cJSON_Delete(docs[1]);
}

/* Past the budget every remaining point is a 503 document; the sweep is
 * still a 200 with every point listed. */
static void test_budget(void **state)
{
    (void)state;
    gm_api_reply r = run("{\"endpoint\":\"diffusion\",\"base\":" TERNARY "},"
                         "\"axes\":[{\"path\":\"/restitution/normal\",\"from\":0.1,\"to\":0.9,"
                         "\"points\":50}]}",
                         GM_FORMAT_JSON, 1e-9);
    assert_int_equal(r.status, 200);
    cJSON *doc = cJSON_Parse(r.body);
    const cJSON *meta = cJSON_GetObjectItem(doc, "meta");
    assert_int_equal(cJSON_GetObjectItem(meta, "points")->valueint, 50);
    assert_int_equal(cJSON_GetObjectItem(meta, "failed")->valueint, 50);
    const cJSON *err = cJSON_GetObjectItem(point(doc, 49), "error");
    assert_int_equal(cJSON_GetObjectItem(err, "status")->valueint, 503);
    assert_string_equal(cJSON_GetObjectItem(err, "type")->valuestring, "/problems/budget-exceeded");
    const cJSON *w = cJSON_GetArrayItem(cJSON_GetObjectItem(meta, "warnings"), 0);
    assert_non_null(strstr(w->valuestring, "budget"));
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

/* CSV: one row per point (t = 0 values) or per point and time (series). */
static void test_csv(void **state)
{
    (void)state;
    gm_api_reply r = run("{\"endpoint\":\"diffusion\",\"base\":" TERNARY "},"
                         "\"axes\":[{\"path\":\"/restitution/tangential\","
                         "\"values\":[0.5,2,-1]}]}",
                         GM_FORMAT_CSV, 0);
    assert_int_equal(r.status, 200);
    assert_string_equal(r.content_type, "text/csv; charset=utf-8");
    const char *header = "/restitution/tangential,status,cooling_rate,tau0,T_tr[m1],T_rot[m1],";
    assert_memory_equal(r.body, header, strlen(header));
    int lines = 0;
    for (const char *c = r.body; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, 4);
    assert_non_null(strstr(r.body, "\n2,422,"));
    assert_non_null(strstr(r.body, "\n-1,200,")); /* smooth: T_rot cells empty */
    assert_non_null(strstr(r.body, "/restitution/tangential: must be in [-1, 1], got 2"));
    gm_api_reply_free(&r);

    r = run("{\"endpoint\":\"msd\",\"base\":" TERNARY ",\"times\":[1,10,100]},"
            "\"axes\":[{\"path\":\"/species/0/mass\",\"values\":[1,2]}]}",
            GM_FORMAT_CSV, 0);
    const char *h2 = "/species/0/mass,status,t,msd[m1],msd[m100],msd[m500],msd_total,error\n";
    assert_memory_equal(r.body, h2, strlen(h2));
    lines = 0;
    for (const char *c = r.body; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, 7);
    assert_non_null(strstr(r.body, "\n2,200,100,"));
    gm_api_reply_free(&r);
}

typedef struct counter {
    int calls, stop_after;
    gm_buf all;
} counter;

static int count_emit(void *ctx, const char *data, size_t length)
{
    counter *c = ctx;
    gm_buf_append(&c->all, data, length);
    return ++c->calls >= c->stop_after;
}

/* The streamed pieces are the buffered body; a reader that goes away stops
 * the sweep at once. */
static void test_streaming(void **state)
{
    (void)state;
    const char *body = "{\"endpoint\":\"temperatures\",\"base\":" TERNARY "},"
                       "\"axes\":[{\"path\":\"/restitution/normal\",\"from\":0.1,\"to\":0.9,"
                       "\"points\":20}]}";
    gm_api_reply whole = run(body, GM_FORMAT_JSON, 0);
    gm_api_reply open_reply;
    gm_sweep *sw = gm_sweep_open(body, strlen(body), NULL, &open_reply);
    assert_non_null(sw);
    counter c = {0, 1000, {0}};
    gm_buf_init(&c.all, (size_t)1 << 26);
    assert_int_equal(gm_sweep_run(sw, count_emit, &c), 0);
    assert_int_equal(c.calls, 22); /* head, 20 points, tail */
    assert_int_equal(c.all.len, whole.length);
    assert_memory_equal(c.all.data, whole.body, whole.length);
    gm_sweep_stats st;
    gm_sweep_get_stats(sw, &st);
    assert_int_equal(st.points, 20);
    assert_int_equal(st.done, 20);
    assert_int_equal(st.succeeded, 20);
    assert_true(st.hcs_iterations > 0);
    gm_sweep_free(sw);
    gm_buf_free(&c.all);
    gm_api_reply_free(&whole);

    sw = gm_sweep_open(body, strlen(body), NULL, &open_reply);
    counter early = {0, 4, {0}};
    gm_buf_init(&early.all, (size_t)1 << 26);
    assert_int_equal(gm_sweep_run(sw, count_emit, &early), 1);
    gm_sweep_get_stats(sw, &st);
    assert_int_equal(st.done, 3);
    gm_sweep_free(sw);
    gm_buf_free(&early.all);
    gm_sweep_free(NULL);

    /* a refused sweep gives no handle, only the problem */
    assert_null(gm_sweep_open("{}", 2, NULL, &open_reply));
    assert_int_equal(open_reply.status, 400);
    gm_api_reply_free(&open_reply);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pointer),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_refusals_fields),
        cmocka_unit_test(test_refusals_axes),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_points_are_single_requests),
        cmocka_unit_test(test_bad_point),
        cmocka_unit_test(test_continuation),
        cmocka_unit_test(test_budget),
        cmocka_unit_test(test_csv),
        cmocka_unit_test(test_streaming),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
