/* error.c - status names and the error object. */
#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *vc_status_str(vc_status s)
{
    switch (s) {
    case VC_OK: return "ok";
    case VC_ERR_USAGE: return "usage error";
    case VC_ERR_INPUT: return "bad input";
    case VC_ERR_IO: return "i/o error";
    case VC_ERR_NUMERIC: return "numerical failure";
    case VC_ERR_CHECK: return "check failed";
    case VC_ERR_NOMEM: return "out of memory";
    case VC_ERR_INTERNAL: return "internal error";
    }
    return "unknown status";
}

void vc_error_clear(vc_error *err)
{
    if (!err)
        return;
    memset(err, 0, sizeof *err);
}

vc_status vc_error_set(vc_error *err, vc_status status, const char *file, int line,
                       const char *fmt, ...)
{
    if (!err)
        return status;
    err->status = status;
    snprintf(err->file, sizeof err->file, "%s", file ? file : "");
    err->line = line;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return status;
}

void vc_error_prefix(vc_error *err, const char *fmt, ...)
{
    if (!err)
        return;
    char head[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    size_t hl = strlen(head), ml = strlen(err->msg), cap = sizeof err->msg - 1;
    if (hl > cap)
        hl = cap;
    if (ml > cap - hl)
        ml = cap - hl;
    memmove(err->msg + hl, err->msg, ml);
    memcpy(err->msg, head, hl);
    err->msg[hl + ml] = '\0';
}

void vc_error_format(const vc_error *err, char *buf, int size)
{
    if (size <= 0)
        return;
    if (!err) {
        buf[0] = '\0';
        return;
    }
    if (err->file[0] && err->line > 0)
        snprintf(buf, (size_t)size, "%s:%d: %s", err->file, err->line, err->msg);
    else if (err->file[0])
        snprintf(buf, (size_t)size, "%s: %s", err->file, err->msg);
    else
        snprintf(buf, (size_t)size, "%s", err->msg);
}
