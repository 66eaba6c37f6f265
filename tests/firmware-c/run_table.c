/* See run_table.h. The table (table.h: TABLE_POSES, TABLE_SETPOINTS as uint64_t bit
 * patterns) is written by the Rust test that builds this program. */
#include "run_table.h"

#include <string.h>

#include "flexfit.h"
#include "table.h"

typedef int32_t (*f64_fn)(const double in[6], double out[6]);
typedef int32_t (*f32_fn)(const float in[6], float out[6]);

/* Appends `digits` hex digits of `v` at `p`; returns the end. */
static char *hex(char *p, uint64_t v, int digits)
{
    int k;
    for (k = digits - 1; k >= 0; k--) {
        *p++ = "0123456789abcdef"[(v >> (4 * k)) & 0xf];
    }
    return p;
}

/* Appends the decimal `v` at `p`; returns the end. */
static char *decimal(char *p, uint32_t v)
{
    char digits[10];
    int n = 0;
    do {
        digits[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v != 0);
    while (n > 0) {
        *p++ = digits[--n];
    }
    return p;
}

static char *text(char *p, const char *s)
{
    while (*s != '\0') {
        *p++ = *s++;
    }
    return p;
}

/* `TAG INDEX ` at the start of `line`; returns the end. */
static char *prefix(char *line, const char *tag, uint32_t index)
{
    char *p = text(line, tag);
    *p++ = ' ';
    p = decimal(p, index);
    *p++ = ' ';
    return p;
}

static void status_line(emit_fn emit, const char *tag, uint32_t index, int32_t status)
{
    char line[64];
    char *p = prefix(line, tag, index);
    p = text(p, "err ");
    *p++ = '-';
    p = decimal(p, (uint32_t)(-(int64_t)status));
    *p = '\0';
    emit(line);
}

static void ticks_line(emit_fn emit, const char *tag, uint32_t index, uint32_t n)
{
    char line[64];
    char *p = text(line, "ticks ");
    p = text(p, tag);
    *p++ = ' ';
    p = decimal(p, index);
    *p++ = ' ';
    p = decimal(p, n);
    *p = '\0';
    emit(line);
}

/* 24-bit down-counter difference. */
static uint32_t elapsed(uint32_t start, uint32_t end)
{
    return (start - end) & 0x00ffffffu;
}

/* The output array is untouched on error: filled with a marker before the call. */
static const uint64_t MARK64 = UINT64_C(0x7ff8dead0000beef);
static const uint32_t MARK32 = 0x7fc0beefu;

static int run64(emit_fn emit, ticks_fn ticks, const char *tag, f64_fn f,
                 const uint64_t (*rows)[6], uint32_t count)
{
    int failures = 0;
    uint32_t i;
    int k;
    for (i = 0; i < count; i++) {
        double in[6], out[6];
        uint32_t t0 = 0, t1 = 0;
        int32_t status;
        memcpy(in, rows[i], sizeof in);
        for (k = 0; k < 6; k++) {
            memcpy(&out[k], &MARK64, sizeof MARK64);
        }
        if (ticks != NULL) {
            t0 = ticks();
        }
        status = f(in, out);
        if (ticks != NULL) {
            t1 = ticks();
        }
        if (status == FLEXFIT_OK) {
            char line[160];
            char *p = text(prefix(line, tag, i), "ok");
            for (k = 0; k < 6; k++) {
                uint64_t bits;
                memcpy(&bits, &out[k], sizeof bits);
                *p++ = ' ';
                p = hex(p, bits, 16);
            }
            *p = '\0';
            emit(line);
        } else {
            for (k = 0; k < 6; k++) {
                uint64_t bits;
                memcpy(&bits, &out[k], sizeof bits);
                failures += bits != MARK64;
            }
            status_line(emit, tag, i, status);
        }
        if (ticks != NULL) {
            ticks_line(emit, tag, i, elapsed(t0, t1));
        }
    }
    {
        double sink[6] = {0};
        failures += f(NULL, sink) != FLEXFIT_ERR_NULL_POINTER;
        failures += f(sink, NULL) != FLEXFIT_ERR_NULL_POINTER;
    }
    return failures;
}

static int run32(emit_fn emit, ticks_fn ticks, const char *tag, f32_fn f,
                 const uint64_t (*rows)[6], uint32_t count)
{
    int failures = 0;
    uint32_t i;
    int k;
    for (i = 0; i < count; i++) {
        float in[6], out[6];
        uint32_t t0 = 0, t1 = 0;
        int32_t status;
        for (k = 0; k < 6; k++) {
            double d;
            memcpy(&d, &rows[i][k], sizeof d);
            in[k] = (float)d; /* round to nearest, as Rust's `as f32` */
            memcpy(&out[k], &MARK32, sizeof MARK32);
        }
        if (ticks != NULL) {
            t0 = ticks();
        }
        status = f(in, out);
        if (ticks != NULL) {
            t1 = ticks();
        }
        if (status == FLEXFIT_OK) {
            char line[100];
            char *p = text(prefix(line, tag, i), "ok");
            for (k = 0; k < 6; k++) {
                uint32_t bits;
                memcpy(&bits, &out[k], sizeof bits);
                *p++ = ' ';
                p = hex(p, bits, 8);
            }
            *p = '\0';
            emit(line);
        } else {
            for (k = 0; k < 6; k++) {
                uint32_t bits;
                memcpy(&bits, &out[k], sizeof bits);
                failures += bits != MARK32;
            }
            status_line(emit, tag, i, status);
        }
        if (ticks != NULL) {
            ticks_line(emit, tag, i, elapsed(t0, t1));
        }
    }
    {
        float sink[6] = {0};
        failures += f(NULL, sink) != FLEXFIT_ERR_NULL_POINTER;
        failures += f(sink, NULL) != FLEXFIT_ERR_NULL_POINTER;
    }
    return failures;
}

int run_table(emit_fn emit, ticks_fn ticks)
{
    const uint32_t np = (uint32_t)(sizeof TABLE_POSES / sizeof TABLE_POSES[0]);
    const uint32_t ns = (uint32_t)(sizeof TABLE_SETPOINTS / sizeof TABLE_SETPOINTS[0]);
    int failures = 0;
    emit(flexfit_geometry_hash() == FLEXFIT_GEOMETRY_HASH ? "hash ok" : "hash mismatch");
    failures += run64(emit, ticks, "inv64", flexfit_inverse, TABLE_POSES, np);
    failures += run64(emit, ticks, "fwd64", flexfit_forward, TABLE_SETPOINTS, ns);
    failures += run64(emit, ticks, "ifm64", flexfit_inverse_free_mirror, TABLE_POSES, np);
    failures += run64(emit, ticks, "ffm64", flexfit_forward_free_mirror, TABLE_SETPOINTS, ns);
    failures += run32(emit, ticks, "inv32", flexfit_inverse_f32, TABLE_POSES, np);
    failures += run32(emit, ticks, "fwd32", flexfit_forward_f32, TABLE_SETPOINTS, ns);
    failures += run32(emit, ticks, "ifm32", flexfit_inverse_free_mirror_f32, TABLE_POSES, np);
    failures += run32(emit, ticks, "ffm32", flexfit_forward_free_mirror_f32, TABLE_SETPOINTS, ns);
    return failures;
}
