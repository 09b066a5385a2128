/* CSV cells (csv.h). */
#include "csv.h"

#include <math.h>
#include <string.h>

#include "numwriter.h"

static void put_escaped(gm_buf *b, const char *s)
{
    for (const char *c = s; *c; c++) {
        if (*c == '"')
            gm_buf_putc(b, '"');
        gm_buf_putc(b, *c);
    }
}

void gm_csv_text(gm_buf *b, const char *s)
{
    if (strpbrk(s, ",\"\r\n") == NULL) {
        gm_buf_puts(b, s);
        return;
    }
    gm_buf_putc(b, '"');
    put_escaped(b, s);
    gm_buf_putc(b, '"');
}

void gm_csv_number(gm_buf *b, double x)
{
    char tmp[GM_DOUBLE_BUF_SIZE + 1];
    tmp[0] = ',';
    size_t n = 1;
    if (isfinite(x))
        n += gm_write_double(tmp + 1, x);
    gm_buf_append(b, tmp, n);
}

void gm_csv_column(gm_buf *b, const char *prefix, const char *name)
{
    int quote = strpbrk(prefix, ",\"\r\n") != NULL || strpbrk(name, ",\"\r\n") != NULL;
    gm_buf_putc(b, ',');
    if (quote)
        gm_buf_putc(b, '"');
    put_escaped(b, prefix);
    gm_buf_putc(b, '[');
    put_escaped(b, name);
    gm_buf_putc(b, ']');
    if (quote)
        gm_buf_putc(b, '"');
}
