/* The host program of the C interface's test: runs the table through libflexfit_capi.a
 * and prints the result lines on standard output; exits non-zero when a contract check
 * failed. */
#include <stdio.h>

#include "run_table.h"

static void emit(const char *line)
{
    puts(line);
}

int main(void)
{
    int failures = run_table(emit, NULL);
    printf("contract failures %d\nend\n", failures);
    return failures == 0 ? 0 : 1;
}
