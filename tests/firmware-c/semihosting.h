/* ARM semihosting (QEMU -semihosting-config enable=on): text output and exit. */
#ifndef FLEXFIT_SEMIHOSTING_H
#define FLEXFIT_SEMIHOSTING_H

/* SYS_WRITE0: writes a NUL-terminated string to the host's console. */
void semihosting_write0(const char *text);

/* SYS_EXIT: ends the program (QEMU exits with status 0 when `success`, else 1). */
__attribute__((noreturn)) void semihosting_exit(int success);

#endif
