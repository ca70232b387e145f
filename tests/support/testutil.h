/* testutil.h - helpers shared by the unit and CLI tests. */
#ifndef VC_TESTUTIL_H
#define VC_TESTUTIL_H

/* Run a shell command; capture stdout and stderr (malloc'd, NUL-terminated,
 * caller frees; either pointer may be NULL). Returns the exit status, or -1. */
int vc_test_run(const char *cmd, char **out, char **err);
/* Path of the vcoil binary under test ($VCOIL, else build/vcoil). */
const char *vc_test_vcoil(void);
/* Run `vcoil ARGS` (a shell word list) as vc_test_run does. */
int vc_test_vcoil_run(const char *args, char **out, char **err);
/* Run `vcoil ARGV[0] ARGV[1]...` (argc words, each passed as one argument whatever
 * it contains) as vc_test_run does. */
int vc_test_vcoil_argv(int argc, const char *const *argv, char **out, char **err);
/* Write text to a fresh temporary file; returns its malloc'd path (caller frees
 * and unlinks). suffix like ".ini". */
char *vc_test_tmpfile(const char *text, const char *suffix);
/* Relative difference |a - b| / max(|a|, |b|, tiny). */
double vc_test_reldiff(double a, double b);
/* Compare two files byte for byte: their common length when identical, -1 when they
 * differ (or one cannot be read). */
long vc_test_same_bytes(const char *a, const char *b);

/* Remove a directory tree the test made (rm -rf); 0 on success. */
int vc_test_rmtree(const char *dir);

/* Width and height of the PNG at path from its IHDR chunk (big-endian at bytes 16..23);
 * fails the test unless it is a PNG of more than 1000 bytes. */
void vc_test_png_size(const char *path, int *w, int *h);
/* Write the synthetic strike profile at path: a raised-cosine stroke of 3 mm amplitude over
 * 0.4 s (2001 rows) with a Gaussian force peak of 40 N on 3 N at 0.12 s (sigma 10 ms);
 * 0 on success. */
int vc_test_write_strike(const char *path);

struct cJSON;
/* The number under key in a JSON object; fails the test when missing or not a number. */
double vc_test_json_num(const struct cJSON *o, const char *key);

#endif
