/* The C firmware image: runs the table through libflexfit_capi.a (thumbv7em-none-eabihf)
 * on QEMU's MPS2 boards and prints every result line over semihosting, with the SysTick
 * ticks of each call (processor clock; under -icount shift=0 one instruction is one
 * tick of virtual time at 1 ns, calibrated by the `calibrate` lines). */
#include <stdint.h>

#include "run_table.h"
#include "semihosting.h"

#define SYST_CSR (*(volatile uint32_t *)0xe000e010u)
#define SYST_RVR (*(volatile uint32_t *)0xe000e014u)
#define SYST_CVR (*(volatile uint32_t *)0xe000e018u)

static void emit(const char *line)
{
    /* one host call per line: the line and its newline in one buffer */
    char buf[192];
    unsigned n = 0;
    while (line[n] != '\0' && n < sizeof buf - 2) {
        buf[n] = line[n];
        n++;
    }
    buf[n++] = '\n';
    buf[n] = '\0';
    semihosting_write0(buf);
}

static uint32_t ticks(void)
{
    return SYST_CVR;
}

/* 2 n instructions (subs, bne) plus a few. */
static void spin(uint32_t n)
{
    __asm__ volatile("1: subs %0, #1\n\tbne 1b" : "+r"(n));
}

static char *decimal(char *p, uint32_t v)
{
    char digits[10];
    int k = 0;
    do {
        digits[k++] = (char)('0' + v % 10);
        v /= 10;
    } while (v != 0);
    while (k > 0) {
        *p++ = digits[--k];
    }
    return p;
}

int main(void)
{
    static const uint32_t loops[3] = {0, 1000, 100000};
    int failures, k;
    SYST_RVR = 0x00ffffffu;
    SYST_CVR = 0;
    SYST_CSR = 5; /* processor clock, enabled, no interrupt */
    emit("flexfit-firmware-c");
    for (k = 0; k < 3; k++) {
        char line[48] = "calibrate ";
        char *p = line + 10;
        uint32_t start = ticks(), end;
        if (loops[k] > 0) {
            spin(loops[k]);
        }
        end = ticks();
        p = decimal(p, 2 * loops[k]);
        *p++ = ' ';
        p = decimal(p, (start - end) & 0x00ffffffu);
        *p = '\0';
        emit(line);
    }
    failures = run_table(emit, ticks);
    emit(failures == 0 ? "contract failures 0" : "contract failures some");
    emit("end");
    return failures == 0 ? 0 : 1;
}
