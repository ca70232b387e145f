/* oom_wrap.c - allocation-failure hook for the test build of vcoil (tests/oom/run.sh).
 *
 * Linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup, so every
 * allocation the project's own objects make passes through here; libraries' internal
 * allocations (GSL, CGAL, libstdc++) do not. VC_OOM_CJSON=1 adds cJSON's (through its
 * hooks): the JSON trees the CLI builds.
 * VC_OOM_FAIL=k makes the k-th call return NULL (k >= 1; only that one, as Lua's
 * allocator tests do); every call is counted, and VC_OOM_COUNT=FILE receives the total
 * at exit, so a driver can try k = 1..total. Test code only: the library never reads
 * the environment. VC_OOM_TRACE=1 prints the failing call's stack to stderr. */
#include <execinfo.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t m, size_t n);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t m, size_t n);
void *__wrap_realloc(void *p, size_t n);
char *__wrap_strdup(const char *s);

/* Process-wide by necessity: malloc has no context argument. Test build only. */
static unsigned long oom_calls, oom_fail_at;
static int oom_trace;

/* 1 when this call is the one to fail. */
static int oom_tick(void)
{
    oom_calls++;
    if (oom_fail_at == 0 || oom_calls != oom_fail_at)
        return 0;
    if (oom_trace) {
        void *frames[16];
        int n = backtrace(frames, 16);
        backtrace_symbols_fd(frames, n, 2);
    }
    return 1;
}

void *__wrap_malloc(size_t n) { return oom_tick() ? NULL : __real_malloc(n); }

void *__wrap_calloc(size_t m, size_t n) { return oom_tick() ? NULL : __real_calloc(m, n); }

/* realloc(p, 0) frees on glibc; it is counted but never failed (no allocation). */
void *__wrap_realloc(void *p, size_t n)
{
    if (n == 0)
        return __real_realloc(p, n);
    return oom_tick() ? NULL : __real_realloc(p, n);
}

char *__wrap_strdup(const char *s) { return oom_tick() ? NULL : __real_strdup(s); }

static void *oom_cjson_malloc(size_t n) { return __wrap_malloc(n); }

static void oom_report(void)
{
    const char *path = getenv("VC_OOM_COUNT");
    if (!path || !*path)
        return;
    FILE *fp = fopen(path, "w");
    if (!fp)
        return;
    fprintf(fp, "%lu\n", oom_calls);
    fclose(fp);
}

__attribute__((constructor)) static void oom_init(void)
{
    const char *k = getenv("VC_OOM_FAIL");
    oom_fail_at = k ? strtoul(k, NULL, 10) : 0;
    const char *tr = getenv("VC_OOM_TRACE");
    oom_trace = tr && strcmp(tr, "1") == 0;
    const char *cj = getenv("VC_OOM_CJSON");
    if (cj && strcmp(cj, "1") == 0) {
        cJSON_Hooks hooks = {oom_cjson_malloc, free};
        cJSON_InitHooks(&hooks);
    }
    atexit(oom_report);
}
