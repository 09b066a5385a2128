/* The dashboard's files (web/), compiled into granmixd.
 *
 * The build turns every file of web/ that the dashboard needs into a byte
 * array (web/embed.c writes build/web/assets.c), so the server reads
 * nothing from disk at run time and can serve nothing but these files: a
 * lookup is an exact match of the whole URL path against the table, so no
 * path (../, encoded or not) can reach anything else.
 *
 * URL paths: web/index.html is "/"; every other file web/X is "/web/X";
 * the API's description, api/openapi.json, is "/openapi.json" (served by
 * its own route, GET /openapi.json, not by the dashboard's). */
#ifndef GM_WEB_ASSETS_H
#define GM_WEB_ASSETS_H

#include <stddef.h>

typedef struct gm_web_asset {
    const char *path;         /* URL path, e.g. "/web/app.js" */
    const char *content_type; /* from the file's extension */
    const unsigned char *data;
    size_t length;
} gm_web_asset;

/* The asset served at exactly path (no query string), or NULL. */
const gm_web_asset *gm_web_asset_find(const char *path);

#endif
