/* Evaluates every entry point of flexfit.h on every input of the table and reports each
 * result as one line (shared by the host program host.c and the firmware image main.c,
 * so that both print with the same code). */
#ifndef FLEXFIT_RUN_TABLE_H
#define FLEXFIT_RUN_TABLE_H

#include <stdint.h>

/* Receives one NUL-terminated line (without its newline). */
typedef void (*emit_fn)(const char *line);
/* A down-counting clock (SysTick on the firmware), or NULL for no timing lines. */
typedef uint32_t (*ticks_fn)(void);

/* Prints `hash ok` or `hash mismatch`, then for each tag (inv64, fwd64, ifm64, ffm64,
 * inv32, fwd32, ifm32, ffm32) and each input `TAG INDEX ok H H H H H H` (the results'
 * bit patterns in hex, 16 digits for double, 8 for float) or `TAG INDEX err CODE` (the
 * status code), and with a clock `ticks TAG INDEX N` after each. Returns the number of
 * checks of the interface's contract that failed (output written on error, a null
 * pointer not refused). */
int run_table(emit_fn emit, ticks_fn ticks);

#endif
