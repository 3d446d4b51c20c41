/* Regression runner of the fuzz harnesses: built with gcc and ASan + UBSan like every unit
 * test, linked with one harness, it replays every input kept under
 * tests/fuzz/regress/<harness>/ (crashes found by fuzzing, and boundary inputs) through
 * LLVMFuzzerTestOneInput. Any sanitizer report or broken harness invariant aborts; an
 * empty or missing directory is a failure too (the test would otherwise prove nothing).
 * Run from the project root, as tools/run-tests does. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/fuzz/fuzz_input.h"

#define INPUT_MAX (FUZZ_REC_LEN * FUZZ_RECS_MAX)

static uint8_t input[INPUT_MAX];

int main(void)
{
    char dir[256];
    snprintf(dir, sizeof dir, "tests/fuzz/regress/%s", fuzz_harness_name);
    DIR *d = opendir(dir);
    if (!d) {
        fprintf(stderr, "fuzz regress %s: cannot open %s (run from the project root)\n",
                fuzz_harness_name, dir);
        return 1;
    }
    unsigned n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') {
            continue;
        }
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        if (!f) {
            fprintf(stderr, "fuzz regress %s: cannot read %s\n", fuzz_harness_name, path);
            closedir(d);
            return 1;
        }
        size_t len = fread(input, 1, sizeof input, f);
        fclose(f);
        printf("  %s (%zu bytes)\n", path, len);
        LLVMFuzzerTestOneInput(input, len);
        n++;
    }
    closedir(d);
    if (n == 0) {
        fprintf(stderr, "fuzz regress %s: no inputs in %s\n", fuzz_harness_name, dir);
        return 1;
    }
    printf("fuzz regress %s: %u inputs replayed, no finding\n", fuzz_harness_name, n);
    return 0;
}
