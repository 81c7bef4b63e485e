/* test_fs_util.h - helpers shared by flowsim's tests (static, header only). */
#ifndef TEST_FS_UTIL_H
#define TEST_FS_UTIL_H

#include "tests/testlib.h"

#include <stdio.h>

/* The worst per-step balance of a flowsim summary.json below tol_step and the cumulative
 * one below tol_cum, for water, methane and (ncomp = 3, heat on) energy. */
static inline void fs_test_balance(const char *sum, int ncomp, double tol_step, double tol_cum)
{
    static const char *const comp[] = {"water", "methane", "energy"};
    for (int k = 0; k < ncomp; k++) {
        char key[64];
        snprintf(key, sizeof key, "balance_rel.%s", comp[k]);
        double a = t_json_num(sum, key);
        snprintf(key, sizeof key, "balance_cumulative_rel.%s", comp[k]);
        double b = t_json_num(sum, key);
        t_info("balance %-7s worst step %.3g, cumulative %.3g", comp[k], a, b);
        CHECK_ABS(a, 0, tol_step);
        CHECK_ABS(b, 0, tol_cum);
    }
}

/* A level corner-point box of 6 x 1 x 4 cells of 1 m (pillars at integer x, y; depths 0-4 m
 * below the top): its SPECGRID, COORD and ZCORN written into text; the length written. */
static inline size_t fs_test_box_grdecl(char *text, size_t n)
{
    size_t o = 0;
    o += (size_t)snprintf(text + o, n - o, "SPECGRID\n 6 1 4 1 F /\nCOORD\n");
    for (int j = 0; j <= 1; j++)
        for (int i = 0; i <= 6; i++) o += (size_t)snprintf(text + o, n - o, " %d %d 0  %d %d 10\n", i, j, i, j);
    o += (size_t)snprintf(text + o, n - o, "/\nZCORN\n");
    for (int k = 0; k < 4; k++)
        for (int dk = 0; dk < 2; dk++) o += (size_t)snprintf(text + o, n - o, " 24*%d\n", k + dk);
    o += (size_t)snprintf(text + o, n - o, "/\n");
    return o;
}

/* The history.csv of a one-monitor (BOX) run with heat, hydrate and ice: time, gas pressure,
 * temperature, the four saturations and the state name, row by row; more than min_rows
 * rows asserted. */
#define FS_TEST_NROW 4096
typedef struct {
    int n;
    double t[FS_TEST_NROW], p[FS_TEST_NROW], T[FS_TEST_NROW], sa[FS_TEST_NROW], sg[FS_TEST_NROW], sh[FS_TEST_NROW],
        si[FS_TEST_NROW];
    char st[FS_TEST_NROW][8];
} fs_test_rows;

static inline void fs_test_read_box_history(const char *dir, fs_test_rows *r, int min_rows)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/history.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "cannot open %s", path);
    static char line[4096];
    CHECK(fgets(line, sizeof line, f));
    CHECK_HAS(line, "time_s,BOX_pressure_gas_pa,BOX_pressure_aqueous_pa,BOX_temperature_k,BOX_sat_aqueous,"
                    "BOX_sat_gas,BOX_sat_hydrate,BOX_sat_ice,BOX_state");
    r->n = 0;
    while (fgets(line, sizeof line, f) && r->n < FS_TEST_NROW) {
        double pa;
        int k = r->n;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%7[A-Za-z]", &r->t[k], &r->p[k], &pa, &r->T[k], &r->sa[k],
                   &r->sg[k], &r->sh[k], &r->si[k], r->st[k]) == 9)
            r->n++;
    }
    fclose(f);
    CHECK(r->n > min_rows);
}

#endif
