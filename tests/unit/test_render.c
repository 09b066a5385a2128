/* Rendering: the bounded buffer, JSON strings and numbers, problem
 * documents, the JSON response (valid, key order, round-tripping numbers,
 * null for absent values) and the CSV table. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/buf.h"
#include "api/handle.h"
#include "api/json_strict.h"
#include "api/json_write.h"
#include "api/problem.h"
#include "api/render.h"
#include "api/request.h"
#include "core/scene.h"

/* Copies s with every ' turned into ". */
static char *q(const char *s)
{
    size_t n = strlen(s);
    char *out = malloc(n + 1);
    assert_non_null(out);
    for (size_t i = 0; i <= n; i++)
        out[i] = s[i] == '\'' ? '"' : s[i];
    return out;
}

#define REST "'restitution':{'normal':0.5,'tangential':0.5}"

static const char *const fig1 =
    "{'species':[{'name':'m1','mass':1,'diameter':1,'density':0.001},"
    "{'name':'m100','mass':100,'diameter':4.641588833612779,'density':0.001},"
    "{'name':'m500','mass':500,'diameter':7.937005259840998,'density':0.001}]," REST
    ",'times':{'from':0.01,'to':1e6,'points':41}}";

/* Runs a request (written with ') and checks a 200 reply with valid JSON;
 * returns the parsed body. */
static cJSON *ok_reply(gm_endpoint ep, const char *body, gm_api_reply *r)
{
    char *b = q(body);
    gm_api_handle(ep, b, strlen(b), NULL, r);
    free(b);
    assert_non_null(r->body);
    if (r->status != 200)
        fail_msg("status %d: %s", r->status, r->body);
    assert_string_equal(r->content_type, "application/json");
    assert_int_equal(strlen(r->body), r->length);
    gm_json_error err;
    if (gm_json_check(r->body, r->length, &err) != GM_JSON_OK)
        fail_msg("invalid JSON at %zu (%s): %s", err.offset, err.message, r->body);
    /* the body ends with exactly one newline after the document */
    assert_true(r->length > 1 && r->body[r->length - 1] == '\n' && r->body[r->length - 2] == '}');
    assert_null(strstr(r->body, "\": ")); /* compact */
    assert_null(strstr(r->body, ", \""));
    cJSON *doc = cJSON_ParseWithLength(r->body, r->length);
    assert_non_null(doc);
    return doc;
}

/* Checks that obj's keys are exactly keys[0..n) in that order. */
static void expect_keys(const cJSON *obj, const char *const *keys, size_t n)
{
    size_t i = 0;
    const cJSON *m;
    cJSON_ArrayForEach (m, obj) {
        if (i >= n)
            fail_msg("unexpected key %s after %zu keys", m->string, n);
        if (strcmp(m->string, keys[i]) != 0)
            fail_msg("key %zu is %s, expected %s", i, m->string, keys[i]);
        i++;
    }
    assert_int_equal(i, n);
}

static const cJSON *get(const cJSON *obj, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (v == NULL)
        fail_msg("no key %s", key);
    return v;
}

/* ---- buffer ----------------------------------------------------------- */

static void test_buf_ceiling(void **state)
{
    (void)state;
    gm_buf b;
    gm_buf_init(&b, 10);
    assert_int_equal(gm_buf_puts(&b, "0123456789"), GM_BUF_OK);
    assert_int_equal(b.len, 10);
    assert_string_equal(b.data, "0123456789");
    assert_int_equal(gm_buf_putc(&b, 'x'), GM_BUF_TOO_BIG);
    assert_int_equal(gm_buf_puts(&b, ""), GM_BUF_TOO_BIG); /* sticky */
    assert_int_equal(b.len, 10);                           /* never truncated or overrun */
    size_t len = 99;
    assert_null(gm_buf_take(&b, &len));
    assert_int_equal(len, 0);

    gm_buf_init(&b, 1000);
    for (int i = 0; i < 110; i++)
        gm_buf_puts(&b, "abcdefghi");
    assert_int_equal(b.status, GM_BUF_OK);
    assert_int_equal(gm_buf_append(&b, "0123456789", 10), GM_BUF_OK);
    assert_int_equal(gm_buf_append(&b, "x", 1), GM_BUF_TOO_BIG);
    gm_buf_reset(&b);
    assert_int_equal(gm_buf_puts(&b, "ok"), GM_BUF_OK);
    char *data = gm_buf_take(&b, &len);
    assert_string_equal(data, "ok");
    assert_int_equal(len, 2);
    free(data);
    data = gm_buf_take(&b, &len); /* empty: "" */
    assert_string_equal(data, "");
    free(data);
    gm_buf_free(&b);
}

/* ---- JSON strings and numbers ----------------------------------------- */

static void check_escaped(const char *in, size_t len, const char *out)
{
    gm_buf b;
    gm_buf_init(&b, 1 << 20);
    gm_json_put_string_n(&b, in, len);
    assert_int_equal(b.status, GM_BUF_OK);
    assert_string_equal(b.data, out);
    /* valid JSON; \u0000 is valid too, but our checker refuses it on input */
    if (memchr(in, '\0', len) == NULL)
        assert_int_equal(gm_json_check(b.data, b.len, NULL), GM_JSON_OK);
    gm_buf_free(&b);
}

static void test_json_strings(void **state)
{
    (void)state;
    check_escaped("plain", 5, "\"plain\"");
    check_escaped("", 0, "\"\"");
    check_escaped("a\"b\\c/d", 7, "\"a\\\"b\\\\c/d\"");
    check_escaped("\n\r\t\b\f", 5, "\"\\n\\r\\t\\b\\f\"");
    check_escaped("\x01\x1f\x7f", 3, "\"\\u0001\\u001f\x7f\"");
    check_escaped("nul\0in", 6, "\"nul\\u0000in\"");
    check_escaped("caf\xc3\xa9 \xf0\x9f\x98\x80", 10, "\"caf\xc3\xa9 \xf0\x9f\x98\x80\"");
    check_escaped("bad\xff", 4, "\"bad\\ufffd\"");
    check_escaped("\xc3", 1, "\"\\ufffd\"");                       /* cut sequence */
    check_escaped("\xed\xa0\x80", 3, "\"\\ufffd\\ufffd\\ufffd\""); /* UTF-8 surrogate */
    check_escaped("\xc0\xaf", 2, "\"\\ufffd\\ufffd\"");            /* overlong */

    gm_buf b;
    gm_buf_init(&b, 1000);
    gm_json_put_string(&b, NULL);
    assert_string_equal(b.data, "null");
    gm_buf_reset(&b);
    const double x[] = {1, NAN, -0.0, INFINITY, 0.1, 2};
    gm_json_put_doubles(&b, x, 6, 1);
    assert_string_equal(b.data, "[1,null,-0,null,0.1,2]");
    gm_buf_reset(&b);
    gm_json_put_doubles(&b, x, 3, 2);
    assert_string_equal(b.data, "[1,-0,0.1]");
    gm_buf_reset(&b);
    gm_json_put_doubles(&b, NULL, 0, 1);
    gm_json_put_doubles(&b, NULL, 3, 1);
    assert_string_equal(b.data, "[]null");
    gm_buf_free(&b);

    assert_int_equal(gm_utf8_prefix("ab\xc3\xa9", 4, 3), 2);
    assert_int_equal(gm_utf8_prefix("ab\xc3\xa9", 4, 4), 4);
}

/* ---- problem documents ------------------------------------------------ */

static void test_problem_documents(void **state)
{
    (void)state;
    gm_api_reply r;
    gm_api_problem_reply(&r, 404, "not-found", "Not found", "no route \"/x\"");
    assert_int_equal(r.status, 404);
    assert_string_equal(r.content_type, "application/problem+json");
    assert_string_equal(r.body,
                        "{\"type\":\"/problems/not-found\",\"title\":\"Not found\","
                        "\"status\":404,\"detail\":\"no route \\\"/x\\\"\",\"errors\":[]}\n");
    assert_int_equal(r.length, strlen(r.body));
    gm_api_reply_free(&r);
    assert_null(r.body);
    gm_api_reply_free(&r); /* twice is harmless */

    gm_problem p;
    gm_problem_init(&p);
    gm_problem_add_key(&p, GM_PROBLEM_SHAPE, "/species/0", "a/b~c", "unknown field");
    gm_problem_add(&p, GM_PROBLEM_VALUE, "/times/3", "must be >= 0, got %d", -1);
    assert_int_equal(gm_problem_conclude(&p), 1);
    assert_int_equal(p.status, 400);
    gm_buf b;
    gm_buf_init(&b, 1 << 16);
    gm_problem_render(&p, &b);
    assert_int_equal(gm_json_check(b.data, b.len, NULL), GM_JSON_OK);
    assert_non_null(
        strstr(b.data, "{\"pointer\":\"/species/0/a~1b~0c\",\"detail\":\"unknown field\"}"));
    assert_non_null(strstr(b.data, "\"status\":400"));
    gm_buf_free(&b);
    gm_problem_free(&p);

    gm_problem_init(&p);
    assert_int_equal(gm_problem_conclude(&p), 0);
    gm_problem_add(&p, GM_PROBLEM_VALUE, "/x", "bad");
    gm_problem_conclude(&p);
    assert_int_equal(p.status, 422);
    assert_string_equal(p.detail, "/x: bad");
    gm_problem_free(&p);
}

/* ---- the JSON response ------------------------------------------------ */

static const char *const species_keys_msd[] = {
    "name", "T_tr", "T_rot", "cooling_rate_tr", "cooling_rate_rot", "tau_v", "D", "msd"};
static const char *const meta_keys_hcs[] = {
    "version",   "endpoint",       "method", "start", "pair_correlation", "packing_fraction",
    "tolerance", "error_estimate", "hcs",    "model", "warnings"};

static void test_response_msd(void **state)
{
    (void)state;
    gm_api_reply r;
    cJSON *doc = ok_reply(GM_ENDPOINT_MSD, fig1, &r);
    static const char *const top[] = {"species", "cooling_rate", "tau0",
                                      "times",   "msd_total",    "meta"};
    expect_keys(doc, top, 6);
    const cJSON *sp;
    size_t k = 0;
    cJSON_ArrayForEach (sp, get(doc, "species")) {
        expect_keys(sp, species_keys_msd, 8);
        assert_int_equal(cJSON_GetArraySize(get(sp, "msd")), 41);
        assert_true(cJSON_IsNumber(get(sp, "T_rot")));
        k++;
    }
    assert_int_equal(k, 3);
    assert_string_equal(get(cJSON_GetArrayItem(get(doc, "species"), 1), "name")->valuestring,
                        "m100");
    const cJSON *times = get(doc, "times");
    assert_int_equal(cJSON_GetArraySize(times), 41);
    assert_true(times->child->valuedouble == 0.01);
    assert_true(cJSON_GetArrayItem(times, 40)->valuedouble == 1e6);
    assert_int_equal(cJSON_GetArraySize(get(doc, "msd_total")), 41);
    const cJSON *meta = get(doc, "meta");
    expect_keys(meta, meta_keys_hcs, 11);
    /* meta.model: the paper's model, an estimate per quantity for the worst
     * species and for each species, finite and >= 0 */
    const cJSON *model = get(meta, "model");
    static const char *const model_keys[] = {"name", "expected_deviation", "species", "map_rows",
                                             "definition"};
    expect_keys(model, model_keys, 5);
    assert_string_equal(get(model, "name")->valuestring, "paper");
    static const char *const quantities[] = {"temperatures", "D", "msd"};
    expect_keys(get(model, "expected_deviation"), quantities, 3);
    assert_int_equal(cJSON_GetArraySize(get(model, "species")), 3);
    const cJSON *msp;
    cJSON_ArrayForEach (msp, get(model, "species")) {
        for (size_t q = 0; q < 3; q++) {
            const cJSON *e = get(msp, quantities[q]);
            assert_true(cJSON_IsNumber(get(e, "value")) && get(e, "value")->valuedouble >= 0);
            assert_true(cJSON_IsNumber(get(e, "uncertainty")) &&
                        get(e, "uncertainty")->valuedouble >= 0);
        }
    }
    assert_true(get(model, "map_rows")->valuedouble > 100);
    assert_string_equal(get(meta, "version")->valuestring, GM_VERSION);
    assert_string_equal(get(meta, "endpoint")->valuestring, "msd");
    assert_string_equal(get(meta, "method")->valuestring, "closed-form");
    assert_string_equal(get(meta, "start")->valuestring, "hcs");
    assert_string_equal(get(meta, "pair_correlation")->valuestring, "py");
    static const char *const hcs_keys[] = {"iterations", "residual", "relaxation_time"};
    expect_keys(get(meta, "hcs"), hcs_keys, 3);
    assert_true(cJSON_IsNumber(get(doc, "tau0")));
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

/* Every number of the response reads back to exactly the scene's value. */
static void test_response_round_trips(void **state)
{
    (void)state;
    char *b = q(fig1);
    gm_request req;
    gm_problem p;
    gm_problem_init(&p);
    assert_int_equal(gm_request_parse(&req, GM_ENDPOINT_MSD, b, strlen(b), NULL, &p), 0);
    gm_error err;
    assert_int_equal(gm_scene_solve(req.scene, &err), GM_OK);
    gm_buf out;
    gm_buf_init(&out, GM_API_MAX_RESPONSE);
    assert_int_equal(gm_render_json(&req, &out), GM_BUF_OK);
    cJSON *doc = cJSON_ParseWithLength(out.data, out.len);
    assert_non_null(doc);
    const gm_scene *s = req.scene;
    size_t k = 0;
    const cJSON *sp;
    cJSON_ArrayForEach (sp, get(doc, "species")) {
        assert_true(get(sp, "T_tr")->valuedouble == s->T_tr[k]);
        assert_true(get(sp, "T_rot")->valuedouble == s->T_rot[k]);
        assert_true(get(sp, "cooling_rate_tr")->valuedouble == s->cooling_rate_tr[k]);
        assert_true(get(sp, "tau_v")->valuedouble == s->tau_v[k]);
        assert_true(get(sp, "D")->valuedouble == s->D[k]);
        size_t j = 0;
        const cJSON *v;
        cJSON_ArrayForEach (v, get(sp, "msd")) {
            assert_true(v->valuedouble == s->msd[k * s->n_times + j]);
            j++;
        }
        k++;
    }
    size_t j = 0;
    const cJSON *v;
    cJSON_ArrayForEach (v, get(doc, "msd_total")) {
        assert_true(v->valuedouble == s->msd_total[j]);
        j++;
    }
    assert_true(get(doc, "tau0")->valuedouble == s->tau0);
    cJSON_Delete(doc);
    gm_buf_free(&out);
    gm_request_free(&req);
    gm_problem_free(&p);
    free(b);
}

static void test_response_smooth_nulls(void **state)
{
    (void)state;
    gm_api_reply r;
    cJSON *doc = ok_reply(GM_ENDPOINT_TEMPERATURES,
                          "{'species':[{'mass':1,'diameter':1,'density':0.002},"
                          "{'mass':10,'diameter':2,'density':0.001,'inertia':0}],"
                          "'restitution':{'normal':0.7,'tangential':-1},'times':[0,1,10]}",
                          &r);
    static const char *const keys[] = {
        "name",  "T_tr", "T_rot",       "cooling_rate_tr", "cooling_rate_rot",
        "tau_v", "D",    "T_tr_series", "T_rot_series"};
    static const char *const top[] = {"species", "cooling_rate", "tau0", "times", "meta"};
    expect_keys(doc, top, 5);
    const cJSON *sp;
    cJSON_ArrayForEach (sp, get(doc, "species")) {
        expect_keys(sp, keys, 9);
        assert_true(cJSON_IsNull(get(sp, "T_rot")));
        assert_true(cJSON_IsNull(get(sp, "cooling_rate_rot")));
        assert_true(cJSON_IsNull(get(sp, "T_rot_series")));
        assert_int_equal(cJSON_GetArraySize(get(sp, "T_tr_series")), 3);
    }
    assert_string_equal(get(doc->child->child, "name")->valuestring, "1");
    cJSON_Delete(doc);
    gm_api_reply_free(&r);

    /* no times: no series, no "times" */
    doc = ok_reply(GM_ENDPOINT_DIFFUSION,
                   "{'species':[{'mass':1,'diameter':1,'density':0.01}]," REST "}", &r);
    static const char *const top2[] = {"species", "cooling_rate", "tau0", "meta"};
    expect_keys(doc, top2, 4);
    assert_int_equal(cJSON_GetArraySize(doc->child->child), 7);
    cJSON_Delete(doc);
    gm_api_reply_free(&r);

    /* diffusion series */
    doc = ok_reply(GM_ENDPOINT_DIFFUSION,
                   "{'species':[{'mass':1,'diameter':1,'density':0.01}]," REST ",'times':[]}", &r);
    const cJSON *s0 = get(doc, "species")->child;
    assert_true(cJSON_IsArray(get(s0, "tau_v_series")));
    assert_int_equal(cJSON_GetArraySize(get(s0, "D_series")), 0);
    assert_int_equal(cJSON_GetArraySize(get(doc, "times")), 0);
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

static void test_response_given_start(void **state)
{
    (void)state;
    gm_api_reply r;
    cJSON *doc =
        ok_reply(GM_ENDPOINT_TEMPERATURES,
                 "{'species':[{'mass':1,'diameter':1,'density':0.001,'T_tr':1,'T_rot':0.5},"
                 "{'mass':4,'diameter':1.5,'density':0.001,'T_tr':2,'T_rot':1,"
                 "'inertia':0}]," REST ",'start':'given','times':[0,1]}",
                 &r);
    assert_true(cJSON_IsNull(get(doc, "cooling_rate")));
    assert_true(cJSON_IsNull(get(doc, "tau0")));
    const cJSON *meta = get(doc, "meta");
    assert_true(cJSON_IsNull(get(meta, "hcs")));
    assert_string_equal(get(meta, "start")->valuestring, "given");
    assert_string_equal(get(meta, "method")->valuestring, "ode");
    assert_true(cJSON_IsNumber(get(meta, "ode_steps")));
    const cJSON *w = get(meta, "warnings");
    assert_true(cJSON_GetArraySize(w) >= 1);
    assert_non_null(strstr(w->child->valuestring, "/species/1/T_rot is not used"));
    const cJSON *s0 = get(doc, "species")->child;
    assert_true(get(s0, "T_tr")->valuedouble == 1);
    assert_true(get(s0, "T_rot")->valuedouble == 0.5);
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

static void test_response_names_escaped(void **state)
{
    (void)state;
    gm_api_reply r;
    cJSON *doc = ok_reply(GM_ENDPOINT_TEMPERATURES,
                          "{'species':[{'name':'a \\'q\\' \\\\ \\n\\u00e9\\ud83d\\ude00\\t',"
                          "'mass':1,'diameter':1,'density':0.01}]," REST "}",
                          &r);
    assert_non_null(strstr(r.body, "\"name\":\"a \\\"q\\\" \\\\ \\n\xc3\xa9\xf0\x9f\x98\x80\\t\""));
    assert_string_equal(get(get(doc, "species")->child, "name")->valuestring,
                        "a \"q\" \\ \n\xc3\xa9\xf0\x9f\x98\x80\t");
    cJSON_Delete(doc);
    gm_api_reply_free(&r);
}

static void test_solve_failure(void **state)
{
    (void)state;
    /* a compute budget too small for the numerical path */
    char *b = q("{'species':[{'mass':1,'diameter':1,'density':0.001,'T_tr':1,'T_rot':0.5}]," REST
                ",'start':'given','times':{'from':1,'to':1e7,'points':2000}}");
    gm_api_options opts = {.format = GM_FORMAT_JSON, .compute_seconds = 1e-9};
    gm_api_reply r;
    gm_api_handle(GM_ENDPOINT_MSD, b, strlen(b), &opts, &r);
    assert_int_equal(r.status, 503);
    assert_string_equal(r.content_type, "application/problem+json");
    assert_non_null(strstr(r.body, "\"type\":\"/problems/budget-exceeded\""));
    assert_int_equal(gm_json_check(r.body, r.length, NULL), GM_JSON_OK);
    gm_api_reply_free(&r);
    free(b);
}

/* ---- CSV -------------------------------------------------------------- */

static gm_api_reply csv_reply(gm_endpoint ep, const char *body)
{
    char *b = q(body);
    gm_api_options opts = {.format = GM_FORMAT_CSV};
    gm_api_reply r;
    gm_api_handle(ep, b, strlen(b), &opts, &r);
    free(b);
    assert_non_null(r.body);
    if (r.status != 200)
        fail_msg("status %d: %s", r.status, r.body);
    assert_string_equal(r.content_type, "text/csv; charset=utf-8");
    return r;
}

/* Lines of a text, the last one with or without its newline. */
static size_t count_lines(const char *s)
{
    size_t n = 0;
    const char *p = s;
    for (; *p; p++)
        n += *p == '\n';
    return n + (p > s && p[-1] != '\n');
}

static void test_csv(void **state)
{
    (void)state;
    const char *sp =
        "{'species':[{'name':'a,b','mass':1,'diameter':1,'density':0.001},"
        "{'name':'say \\'hi\\'','mass':2,'diameter':1,'density':0.001,'inertia':0}]," REST
        ",'times':[0,1,2]}";
    gm_api_reply r = csv_reply(GM_ENDPOINT_TEMPERATURES, sp);
    const char *header = "t,\"T_tr[a,b]\",\"T_rot[a,b]\",\"T_tr[say \"\"hi\"\"]\"\n";
    if (strncmp(r.body, header, strlen(header)) != 0)
        fail_msg("header: %s", r.body);
    assert_int_equal(count_lines(r.body), 4);
    assert_true(r.body[r.length - 1] == '\n' && r.body[r.length - 2] != '\n');
    assert_non_null(strstr(r.body, "\n0,1,"));
    gm_api_reply_free(&r);

    r = csv_reply(GM_ENDPOINT_DIFFUSION, sp);
    assert_int_equal(strncmp(r.body,
                             "t,\"tau_v[a,b]\",\"D[a,b]\",\"tau_v[say \"\"hi\"\"]\","
                             "\"D[say \"\"hi\"\"]\"\n",
                             60),
                     0);
    gm_api_reply_free(&r);

    r = csv_reply(GM_ENDPOINT_MSD,
                  "{'species':[{'name':'x','mass':1,'diameter':1,'density':0.01}]," REST
                  ",'times':{'from':0,'to':2,'points':3,'spacing':'linear'}}");
    assert_int_equal(strncmp(r.body, "t,msd[x],msd_total\n0,0,0\n1,", 27), 0);
    assert_int_equal(count_lines(r.body), 4);
    gm_api_reply_free(&r);

    r = csv_reply(GM_ENDPOINT_MSD,
                  "{'species':[{'name':'x','mass':1,'diameter':1,'density':0.01}]," REST
                  ",'times':[]}");
    assert_string_equal(r.body, "t,msd[x],msd_total\n");
    gm_api_reply_free(&r);
}

/* Absent values are empty cells in CSV and null in JSON (outputs set by
 * hand, so the renderer is tested apart from the physics). */
static void test_absent_values(void **state)
{
    (void)state;
    char *b =
        q("{'species':[{'name':'x','mass':1,'diameter':1,'density':0.01}]," REST ",'times':[1,2]}");
    gm_request req;
    gm_problem p;
    gm_problem_init(&p);
    assert_int_equal(gm_request_parse(&req, GM_ENDPOINT_MSD, b, strlen(b), NULL, &p), 0);
    gm_scene *s = req.scene;
    double msd[2] = {NAN, 3}, total[2] = {INFINITY, 3};
    s->msd = msd;
    s->msd_total = total;
    s->T_tr[0] = s->T_rot[0] = s->cooling_rate_tr[0] = s->cooling_rate_rot[0] = 1;
    s->tau_v[0] = s->D[0] = 2;
    s->method = "closed-form";
    gm_buf out;
    gm_buf_init(&out, 1 << 20);
    gm_render_csv(&req, &out);
    assert_string_equal(out.data, "t,msd[x],msd_total\n1,,\n2,3,3");
    gm_buf_reset(&out);
    gm_render_json(&req, &out);
    assert_int_equal(gm_json_check(out.data, out.len, NULL), GM_JSON_OK);
    assert_non_null(strstr(out.data, "\"msd\":[null,3]}"));
    assert_non_null(strstr(out.data, "\"msd_total\":[null,3]"));
    assert_non_null(strstr(out.data, "\"cooling_rate\":null,\"tau0\":null"));
    /* the ceiling: a distinct failure, never a truncated document */
    gm_buf small;
    gm_buf_init(&small, 100);
    assert_int_equal(gm_render_json(&req, &small), GM_BUF_TOO_BIG);
    gm_buf_free(&small);
    s->msd = s->msd_total = NULL;
    gm_buf_free(&out);
    gm_request_free(&req);
    gm_problem_free(&p);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_buf_ceiling),          cmocka_unit_test(test_json_strings),
        cmocka_unit_test(test_problem_documents),    cmocka_unit_test(test_response_msd),
        cmocka_unit_test(test_response_round_trips), cmocka_unit_test(test_response_smooth_nulls),
        cmocka_unit_test(test_response_given_start), cmocka_unit_test(test_response_names_escaped),
        cmocka_unit_test(test_solve_failure),        cmocka_unit_test(test_csv),
        cmocka_unit_test(test_absent_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
