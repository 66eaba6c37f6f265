/* See semihosting.h. A semihosting call is `bkpt 0xab` with the operation in r0 and its
 * argument in r1. */
#include "semihosting.h"

#include <stdint.h>

static uint32_t call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihosting_write0(const char *text)
{
    (void)call(0x04, text);
}

void semihosting_exit(int success)
{
    /* ADS_Stopped_ApplicationExit, or ADS_Stopped_RunTimeErrorUnknown */
    (void)call(0x18, (const void *)(uintptr_t)(success ? 0x20026u : 0x20023u));
    for (;;) {
        __asm__ volatile("wfi");
    }
}
