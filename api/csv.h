/* The CSV cells of every table the API writes (a request's series and a
 * sweep's rows), RFC 4180: one writer each for a text cell, a number cell
 * and a header cell, so both tables quote and write numbers alike. */
#ifndef GM_API_CSV_H
#define GM_API_CSV_H

#include "buf.h"

/* Writes s as one cell, in double quotes (inner quotes doubled) when it
 * holds a comma, a double quote or a line break. */
void gm_csv_text(gm_buf *b, const char *s);

/* Writes ",x": the shortest round-tripping digits, an empty cell for an
 * absent (non-finite) value. */
void gm_csv_number(gm_buf *b, double x);

/* Writes ",<prefix>[<name>]" as one header cell, quoted as gm_csv_text
 * quotes (prefix is a plain identifier, name a user's species name). */
void gm_csv_column(gm_buf *b, const char *prefix, const char *name);

#endif
