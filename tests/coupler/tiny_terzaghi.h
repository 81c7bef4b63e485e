/* tiny_terzaghi.h - the 4-cell Terzaghi column the resume and warm-start tests run
 * (cases/cp-terzaghi.ini cut down), shared so that both run the same scene. Header-only:
 * each test file that includes it gets its own static copy. Needs tests/testlib.h. */
#ifndef TESTS_COUPLER_TINY_TERZAGHI_H
#define TESTS_COUPLER_TINY_TERZAGHI_H

#include <stdio.h>
#include <string.h>

/* cases/cp-terzaghi.ini cut down: 4 cells, a stiffer skeleton (K = 5 GPa, G = 3 GPa:
 * coupling strength b^2 M / K_v ~ 0.8, four coupling iterations a step), three steps
 * (dt_init_s = 123.4567891234, grown 1.5 x, the last cut at t_end = 400 s), looser
 * tolerances, Aitken (its omega carries over steps, through progress.json); 27 calls. */
static const char *tiny_scene(const char *dir, const char *tag, const char *extra)
{
    static char path[8192];
    snprintf(path, sizeof path, "%s/%s.ini", dir, tag);
    FILE *f = fopen("cases/cp-terzaghi.ini", "r");
    CHECK(f != NULL);
    static char text[65536];
    size_t l = 0;
    char line[4096];
    static const char *const sub[][2] = {
        {"nz = ", "nz = 4\n"}, {"t_end_s = ", "t_end_s = 400\n"}, {"dt_init_s = ", "dt_init_s = 123.4567891234\n"},
        {"dt_max_s = ", "dt_max_s = 1000\n"}, {"tol_porosity = ", "tol_porosity = 1e-6\n"},
        {"tol_pressure_pa = ", "tol_pressure_pa = 100\n"}, {"bulk_modulus_pa = ", "bulk_modulus_pa = 5e9\n"},
        {"shear_modulus_pa = ", "shear_modulus_pa = 3e9\n"}};
    while (fgets(line, sizeof line, f)) {
        const char *rep = line;
        for (size_t i = 0; i < sizeof sub / sizeof sub[0]; i++)
            if (!strncmp(line, sub[i][0], strlen(sub[i][0]))) rep = sub[i][1];
        l += (size_t)snprintf(text + l, sizeof text - l, "%s", rep);
    }
    fclose(f);
    /* [coupling] is the file's last section */
    snprintf(text + l, sizeof text - l, "aitken = on\n%s", extra ? extra : "");
    t_write_text(path, text);
    return path;
}

#endif
