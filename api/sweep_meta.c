/* The closing "meta" of a sweep (sweep_meta.h). */
#include "sweep_meta.h"

#include <stdio.h>

#include "buf.h"
#include "core/scene.h" /* GM_WARNING_SIZE */
#include "json_write.h"

void gm_sweep_put_meta(gm_buf *b, const gm_sweep_meta *m)
{
    const gm_sweep_stats *st = &m->stats;
    gm_buf_puts(b, "\"meta\":{\"version\":");
    gm_json_put_string(b, GM_VERSION);
    gm_json_put_key(b, "endpoint", 0);
    gm_json_put_string(b, gm_endpoint_name(m->endpoint));
    gm_json_put_key(b, "points", 0);
    gm_json_put_long(b, (long)st->points);
    gm_json_put_key(b, "succeeded", 0);
    gm_json_put_long(b, (long)st->succeeded);
    gm_json_put_key(b, "failed", 0);
    gm_json_put_long(b, (long)st->failed);
    gm_json_put_key(b, "continuation", 0);
    gm_buf_puts(b, m->continuation ? "true" : "false");
    gm_json_put_key(b, "hcs_iterations", 0);
    gm_json_put_long(b, st->hcs_iterations);
    gm_json_put_key(b, "warnings", 0);
    gm_buf_putc(b, '[');
    int first = 1;
    char text[GM_WARNING_SIZE];
    if (st->out_of_budget > 0) {
        snprintf(text, sizeof text,
                 "the compute budget of %g s ran out: %zu point(s) were not computed and carry a "
                 "503 budget-exceeded problem document (a larger budget: --compute-seconds; the "
                 "extended model's kinetic iterate costs about a second per point for each light "
                 "species among heavies, docs/theory.md 6.13, and \"kinetic_iterate\": \"never\" "
                 "skips it)",
                 m->budget, st->out_of_budget);
        gm_json_put_string(b, text);
        first = 0;
    }
    if (m->too_large) {
        snprintf(text, sizeof text,
                 "the output reached the %zu MiB ceiling: %zu point(s) carry a 422 "
                 "sweep-too-large problem document instead of their response",
                 GM_SWEEP_MAX_BYTES >> 20, m->too_large_points);
        if (!first)
            gm_buf_putc(b, ',');
        gm_json_put_string(b, text);
    }
    gm_buf_puts(b, "]}");
}
