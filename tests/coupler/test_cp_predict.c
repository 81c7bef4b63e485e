/* test_cp_predict.c - [coupling] predictor = linear (coupler/cp_scheme.h cp_scheme_predict,
 * docs/mech-coupling.md 4.5): a step's first porosity input is extrapolated from the two
 * steps before instead of repeating the last one. The prediction is only where the
 * iteration starts; the step still iterates to the same tolerances, so the answer must be
 * the constant predictor's within what the coupling tolerance leaves open (the oracle is
 * the run with predictor = constant; the bounds are test_cp_warm.c's: each accepted
 * iterate lies within about tol / (1 - rate) of the step's fixed point, two runs within
 * twice that, a factor of 10 on the tolerance covering a rate up to 0.8). The Terzaghi
 * column with the predictor against its exact solution: test_cp_run.c. */
#include "tests/testlib.h"
#include "exchange/reader.h"
#include "exchange/runpath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* SRC with t_end_d = DAYS (when given) and EXTRA lines appended to [coupling]. */
static const char *scene_with(char *path, size_t n, const char *dir, const char *tag, const char *src,
                              const char *days, const char *extra)
{
    snprintf(path, n, "%s/%s.ini", dir, tag);
    FILE *f = fopen(src, "r");
    CHECK(f != NULL);
    static char text[131072];
    size_t l = 0;
    char line[4096];
    int in_coupling = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '[') {
            if (in_coupling) l += (size_t)snprintf(text + l, sizeof text - l, "%s\n", extra);
            in_coupling = !strncmp(line, "[coupling]", 10);
        }
        if (days && !strncmp(line, "t_end_d", 7)) l += (size_t)snprintf(text + l, sizeof text - l, "t_end_d = %s\n", days);
        else if (!strncmp(line, "predictor", 9)) continue; /* the scene's own choice: replaced by extra */
        else l += (size_t)snprintf(text + l, sizeof text - l, "%s", line);
    }
    if (f) fclose(f);
    if (in_coupling) l += (size_t)snprintf(text + l, sizeof text - l, "%s\n", extra);
    t_write_text(path, text);
    return path;
}

/* max |a - b| of a field of the last accepted iteration's exchange file of two runs */
static double last_field_diff(const char *ra, const char *rb, const char *kind, const char *field)
{
    ex_run_index ia, ib;
    double d = HUGE_VAL;
    CHECK_INT(ex_run_scan(ra, &ia), 0);
    CHECK_INT(ex_run_scan(rb, &ib), 0);
    CHECK_INT(ia.n_steps, ib.n_steps);
    if (ia.n_steps > 0 && ia.n_steps == ib.n_steps) {
        const ex_run_step *sa = &ia.steps[ia.n_steps - 1], *sb = &ib.steps[ib.n_steps - 1];
        char pa[4096], pb[4096];
        CHECK_INT(ex_run_exchange_path(ra, sa->step, sa->iters[sa->n_iter - 1], kind, pa, sizeof pa), 0);
        CHECK_INT(ex_run_exchange_path(rb, sb->step, sb->iters[sb->n_iter - 1], kind, pb, sizeof pb), 0);
        ex_reader *a = NULL, *b = NULL;
        CHECK_INT(ex_reader_open(pa, &a), 0);
        CHECK_INT(ex_reader_open(pb, &b), 0);
        if (a && b) {
            int n = (int)ex_reader_header(a)->n_cells;
            double *va = malloc(sizeof(double) * (size_t)n), *vb = malloc(sizeof(double) * (size_t)n);
            CHECK_INT(ex_reader_get(a, field, va, n), 0);
            CHECK_INT(ex_reader_get(b, field, vb, n), 0);
            d = 0;
            for (int c = 0; c < n; c++) d = fmax(d, fabs(va[c] - vb[c]));
            free(va);
            free(vb);
        }
        if (a) ex_reader_close(a);
        if (b) ex_reader_close(b);
    }
    ex_run_index_free(&ia);
    ex_run_index_free(&ib);
    return d;
}

/* The coarse Class 3 field scene (a well, hydrate dissociating, sub-stepped flow calls,
 * steps growing 10 s .. 640 s) for its first 0.01 day with each predictor, persistent
 * workers. Its tolerances: tol_pressure_pa 1000, tol_porosity 1e-5; the subsidence bound:
 * the porosity bound over the 350 m column, 10 x 1e-5 x 350 m. */
TEST(cp_predictor_linear_matches_constant_field)
{
    const char *d = t_tmpdir();
    char sl[4096], sc[4096], rl[4096], rc[4096], out[8192], jl[8192], jc[8192];
    scene_with(sl, sizeof sl, d, "lin", "cases/field-class3-rz-coarse.ini", "0.01", "predictor = linear");
    scene_with(sc, sizeof sc, d, "con", "cases/field-class3-rz-coarse.ini", "0.01", "predictor = constant");
    snprintf(rl, sizeof rl, "%s/lin", d);
    snprintf(rc, sizeof rc, "%s/con", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sl, rl) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, rc) == 0, "%s", out);
    snprintf(jl, sizeof jl, "%s/summary.json", rl);
    snprintf(jc, sizeof jc, "%s/summary.json", rc);
    CHECK(!strcmp(t_json_str(jl, "status"), "ok"));
    CHECK(t_json_num(jl, "time_final_s") == t_json_num(jc, "time_final_s"));
    CHECK(t_json_num(jl, "coupling_residual_final") <= 1.0);
    double dp = last_field_diff(rl, rc, "flow_to_mech", "pore_pressure_effective");
    double dphi = last_field_diff(rl, rc, "mech_to_flow", "porosity");
    double sa = t_json_num(jl, "results.subsidence_top_max_m"), sb = t_json_num(jc, "results.subsidence_top_max_m");
    t_info("final max |dp| %.3g Pa (tol 1000), |dphi| %.3g (tol 1e-5), subsidence %.9g vs %.9g m; coupling "
           "iterations %g linear, %g constant", dp, dphi, sa, sb, t_json_num(jl, "counts.coupling_iterations"),
           t_json_num(jc, "counts.coupling_iterations"));
    CHECK_MSG(dp <= 10 * 1000, "pressure differs by %g Pa", dp);
    CHECK_MSG(dphi <= 10 * 1e-5, "porosity differs by %g", dphi);
    CHECK_MSG(fabs(sa - sb) <= 10 * 1e-5 * 350, "subsidence %.9g vs %.9g m", sa, sb);
}
