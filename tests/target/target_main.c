/* target_main.c - the Cortex-M4F harness under QEMU (mps2-an386): reads the trace through
 * ARM semihosting, replays it (replay.c) timing every vc_fw_sample and vc_fw_update with
 * SysTick, writes each command's bits to a file and the statistics to the console.
 * The command line (QEMU -semihosting-config arg=...) is: ELF TRACE OUT TOL.
 * Under `qemu -icount shift=0` one instruction takes 1 ns of virtual time and SysTick
 * runs from the board's 25 MHz clock, so a tick is 40 instructions (docs/firmware.md);
 * a calibration loop of known length checks that factor on each run. */
#include <stdint.h>

#include "replay.h"

/* ARM semihosting (ARM DUI 0471, "Semihosting operations"): r0 the operation, r1 the
 * argument block, bkpt 0xab on M-profile. */
enum { SYS_OPEN = 1, SYS_CLOSE = 2, SYS_WRITE0 = 4, SYS_WRITE = 5, SYS_READ = 6,
       SYS_FLEN = 12, SYS_GET_CMDLINE = 0x15, SYS_EXIT = 0x18 };
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUNTIME_ERROR 0x20023

static int semi(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static size_t slen(const char *s)
{
    size_t n = 0;
    while (s[n])
        n++;
    return n;
}

static void say(const char *s)
{
    semi(SYS_WRITE0, s);
}

void fwt_exit(int ok);
void fwt_exit(int ok)
{
    /* QEMU exits 0 for ApplicationExit and 1 for any other reason */
    semi(SYS_EXIT, (const void *)(uintptr_t)(ok ? ADP_STOPPED_APPLICATION_EXIT
                                                : ADP_STOPPED_RUNTIME_ERROR));
    for (;;)
        ;
}

/* SysTick (ARMv7-M ARM B3.3): 24-bit down counter from the processor clock. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define TICK_MASK 0xFFFFFFu

static uint32_t now(void)
{
    return TICK_MASK - (SYST_CVR & TICK_MASK); /* counting up, modulo 2^24 */
}

/* 4 * n instructions (subs, nop, nop, bne) for the calibration of ticks. */
static uint32_t calibrate(uint32_t n)
{
    uint32_t t0 = now();
    __asm__ volatile("1: subs %0, %0, #1\n nop\n nop\n bne 1b" : "+r"(n) : : "cc");
    return (now() - t0) & TICK_MASK;
}

static char *put_s(char *p, const char *s)
{
    while (*s)
        *p++ = *s++;
    *p = '\0';
    return p;
}

static char *put_u(char *p, uint32_t v)
{
    char num[12];
    int d = 0;
    do
        num[d++] = (char)('0' + v % 10);
    while ((v /= 10) && d < 11);
    while (d)
        *p++ = num[--d];
    *p = '\0';
    return p;
}

extern uint32_t __stack_limit[], __stack_top[];
#define PAINT 0xdeadbeefu

static char trace[1 << 21], out[1 << 17];

static int open_file(const char *name, int mode)
{
    uint32_t a[3] = {(uint32_t)(uintptr_t)name, (uint32_t)mode, (uint32_t)slen(name)};
    return semi(SYS_OPEN, a);
}

int main(void);
int main(void)
{
    /* paint the stack below this frame, to measure its high-water mark afterwards */
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *w = __stack_limit; (uintptr_t)w < sp - 64; w++)
        *w = PAINT;

    static char cmd[512];
    uint32_t ca[2] = {(uint32_t)(uintptr_t)cmd, sizeof cmd};
    if (semi(SYS_GET_CMDLINE, ca) != 0) {
        say("fw_target: no command line\n");
        fwt_exit(0);
    }
    char *arg[4] = {0};
    int na = 0;
    for (char *c = cmd; *c && na < 4;) {
        while (*c == ' ')
            *c++ = '\0';
        if (*c)
            arg[na++] = c;
        while (*c && *c != ' ')
            c++;
        if (*c)
            *c++ = '\0';
    }
    double tol;
    if (na != 4 || !fwt_hex_double(arg[3], &tol)) {
        say("usage: fw_target.elf TRACE OUT TOL(hex float)\n");
        fwt_exit(0);
    }
    int fh = open_file(arg[1], 1); /* "rb" */
    if (fh < 0) {
        say("fw_target: cannot open the trace\n");
        fwt_exit(0);
    }
    int flen = semi(SYS_FLEN, (uint32_t[1]){(uint32_t)fh});
    if (flen < 0 || (size_t)flen > sizeof trace) {
        say("fw_target: trace too large\n");
        fwt_exit(0);
    }
    uint32_t ra[3] = {(uint32_t)fh, (uint32_t)(uintptr_t)trace, (uint32_t)flen};
    int left = semi(SYS_READ, ra); /* returns the bytes not read */
    semi(SYS_CLOSE, (uint32_t[1]){(uint32_t)fh});
    if (left != 0) {
        say("fw_target: short read\n");
        fwt_exit(0);
    }

    SYST_RVR = TICK_MASK;
    SYST_CVR = 0;
    SYST_CSR = 5; /* enable, processor clock, no interrupt */
    uint32_t cal = calibrate(250000); /* 1e6 instructions */

    fwt_stats st;
    long w = fwt_replay(trace, (size_t)flen, tol, now, TICK_MASK, out, sizeof out, &st);
    if (w < 0) {
        say(st.bad_line ? "fw_target: malformed trace\n" : "fw_target: action model: no rest\n");
        fwt_exit(0);
    }
    int fo = open_file(arg[2], 5); /* "wb" */
    uint32_t wa[3] = {(uint32_t)fo, (uint32_t)(uintptr_t)out, (uint32_t)w};
    if (fo < 0 || semi(SYS_WRITE, wa) != 0) {
        say("fw_target: cannot write the commands\n");
        fwt_exit(0);
    }
    semi(SYS_CLOSE, (uint32_t[1]){(uint32_t)fo});

    uint32_t *w0 = __stack_limit;
    while (w0 < __stack_top && *w0 == PAINT)
        w0++;
    static char line[512], tail[128];
    fwt_format(&st, line, sizeof line);
    /* the target's own figures after the shared line: calibration and stack */
    char *p = put_s(tail, "target cal_ticks_per_1e6_insn ");
    p = put_u(p, cal);
    p = put_s(p, " stack_bytes ");
    p = put_u(p, (uint32_t)((uintptr_t)__stack_top - (uintptr_t)w0));
    put_s(p, "\n");
    say(line);
    say(tail);
    fwt_exit(st.updates > 0 && st.mismatches == 0);
    return 0;
}
