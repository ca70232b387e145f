/* error.h - the project-wide status codes and the caller-owned error object. */
#ifndef VC_CORE_ERROR_H
#define VC_CORE_ERROR_H

/* Every fallible call returns a vc_status; VC_OK is 0, failures are negative.
 * Details go on a vc_error the caller owns (usually on its stack). */
typedef enum {
    VC_OK = 0,
    VC_ERR_USAGE = -1,     /* wrong command-line use */
    VC_ERR_INPUT = -2,     /* malformed or out-of-range input: file, line, field */
    VC_ERR_IO = -3,        /* cannot open, read, write or rename a file */
    VC_ERR_NUMERIC = -4,   /* a solve that did not converge, a singular matrix */
    VC_ERR_CHECK = -5,     /* a requested check failed (limits, infeasible) */
    VC_ERR_NOMEM = -6,     /* allocation failed */
    VC_ERR_INTERNAL = -7   /* a library reported something that should not happen */
} vc_status;

/* Where and what. file/line name the input at fault when there is one
 * (line 0: the whole file or no file). */
typedef struct {
    vc_status status;
    char file[256];
    int line;
    char msg[768];
} vc_error;

const char *vc_status_str(vc_status s);

/* Reset to VC_OK with empty fields. err may be NULL. */
void vc_error_clear(vc_error *err);

/* Set status, location and a printf-style message; returns status so a caller
 * can write `return vc_error_set(err, VC_ERR_INPUT, path, line, "...")`.
 * file may be NULL. err may be NULL (the status is still returned). */
vc_status vc_error_set(vc_error *err, vc_status status, const char *file, int line,
                       const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* Prefix the existing message with more context ("while reading X: "). */
void vc_error_prefix(vc_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Format as `FILE:LINE: message` (or `FILE: message`, or `message`). */
void vc_error_format(const vc_error *err, char *buf, int size);

/* Logger callback for progress and warnings from library modules (they never
 * print). level: 0 info, 1 warning. user last, as everywhere. */
typedef void (*vc_log_fn)(int level, const char *msg, void *user);

#endif
