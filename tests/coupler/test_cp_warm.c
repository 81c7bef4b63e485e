/* test_cp_warm.c - the warm start of persistent flowsim (flowsim/main.c's warm_plan): each
 * coupling iteration's flow Newton starts from the last iteration's sub-step end states
 * instead of the step's start state. It solves the same equations to the same tolerances,
 * so the coupled answer must equal the cold one (HBSIM_FLOW_WARM=0, the previous behaviour,
 * bit-identical to the process-per-call path: test_cp_workers.c) within what the coupling
 * tolerance leaves open. The oracle is the cold run; the bound is the scene's own coupling
 * tolerance: each run stops a step's iteration at residual r <= 1 (tol_pressure_pa on the
 * pressure change, tol_porosity on the porosity change), and the fixed-stress split
 * contracts (docs/mech-coupling.md 3.3), so each accepted iterate is within about
 * tol / (1 - rate) of the step's fixed point; two such runs can differ by twice that,
 * carried over a few steps. A factor of 10 on the tolerance covers a rate up to 0.8.
 *
 * Warm or cold is decided by the call alone (the next --iter of the same --step from the
 * same start state), never by what the worker ran before: a run whose step is retried
 * after a worker was killed (the flow worker lives on through a mechanics worker's death,
 * or is new), and a run SIGKILLed and resumed, end with a history.csv byte-identical to the
 * uninterrupted persistent run. Also here, with the same oracle and bounds: the linear
 * predictor of a step's first input against the constant one. */
#include "tests/testlib.h"
#include "tests/coupler/tiny_terzaghi.h"
#include "exchange/reader.h"
#include "exchange/runpath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* SRC with t_end_d = DAYS and EXTRA lines appended at the end of [coupling] (a predictor
 * line of SRC is dropped when EXTRA sets it: a key may be given once). */
static const char *short_scene(char *path, size_t n, const char *dir, const char *tag, const char *src,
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
            if (in_coupling && extra) l += (size_t)snprintf(text + l, sizeof text - l, "%s\n", extra);
            in_coupling = !strncmp(line, "[coupling]", 10);
        }
        if (extra && strstr(extra, "predictor") && !strncmp(line, "predictor", 9)) continue;
        if (!strncmp(line, "t_end_d", 7)) l += (size_t)snprintf(text + l, sizeof text - l, "t_end_d = %s\n", days);
        else l += (size_t)snprintf(text + l, sizeof text - l, "%s", line);
    }
    if (f) fclose(f);
    if (in_coupling && extra) l += (size_t)snprintf(text + l, sizeof text - l, "%s\n", extra);
    t_write_text(path, text);
    return path;
}

/* max |a - b| of one field of the final accepted iteration's exchange file of two runs */
static double final_field_diff(const char *ra, const char *rb, const char *kind, const char *field)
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
            CHECK_INT((int)ex_reader_header(b)->n_cells, n);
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

/* The warm and the cold run of SCENE (persistent workers): the same steps, and the final
 * state and the summary's results within the coupling tolerance. */
static void warm_equals_cold(const char *scene, const char *tag, double tol_p, double tol_phi, const char *res_key,
                             double res_tol)
{
    const char *d = t_tmpdir();
    char out[8192], rw[2048], rc[2048], js[4096], log[4096];
    snprintf(rw, sizeof rw, "%s/%s_warm", d, tag);
    snprintf(rc, sizeof rc, "%s/%s_cold", d, tag);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_FLOW_WARM=0 %s/coupler run %s --out %s --quiet", t_bin(), scene, rc) == 0,
              "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_FLOW_WARM=1 %s/coupler run %s --out %s --quiet", t_bin(), scene, rw) == 0,
              "%s", out);
    /* the warm path did run (and the cold one did not) */
    snprintf(log, sizeof log, "%s/logs/flow_worker.log", rw);
    CHECK_MSG(t_run(out, sizeof out, "grep -h 'warm start on' %s", log) == 0, "%s: %s", log, out);
    CHECK_MSG(strstr(out, "warm start on: 0 calls") == NULL, "%s", out);
    snprintf(log, sizeof log, "%s/logs/flow_worker.log", rc);
    CHECK_MSG(t_run(out, sizeof out, "grep -h 'warm start off: 0 calls' %s", log) == 0, "%s: %s", log, out);
    char ja[4096], jb[4096];
    snprintf(ja, sizeof ja, "%s/summary.json", rw);
    snprintf(jb, sizeof jb, "%s/summary.json", rc);
    CHECK(!strcmp(t_json_str(ja, "status"), "ok"));
    CHECK(t_json_num(ja, "time_final_s") == t_json_num(jb, "time_final_s"));
    double dp = final_field_diff(rw, rc, "flow_to_mech", "pore_pressure_effective");
    double dphi = final_field_diff(rw, rc, "mech_to_flow", "porosity");
    double ra = t_json_num(ja, res_key), rb = t_json_num(jb, res_key);
    t_info("%s: final max |dp| %.3g Pa (tol %.3g), |dphi| %.3g (tol %.3g); %s %.9g vs %.9g; Newton %g warm, %g cold; "
           "flow wall %.3g s warm, %.3g s cold", tag, dp, tol_p, dphi, tol_phi, res_key, ra, rb,
           t_json_num(ja, "counts.newton_iterations"), t_json_num(jb, "counts.newton_iterations"),
           t_json_num(ja, "wall_s.flow"), t_json_num(jb, "wall_s.flow"));
    CHECK_MSG(dp <= 10 * tol_p, "pressure differs by %g Pa", dp);
    CHECK_MSG(dphi <= 10 * tol_phi, "porosity differs by %g", dphi);
    CHECK_MSG(fabs(ra - rb) <= res_tol, "%s: %.9g warm, %.9g cold", res_key, ra, rb);
    snprintf(js, sizeof js, "%s", ja);
    CHECK(t_json_num(js, "counts.steps") == t_json_num(jb, "counts.steps"));
}

static void same_history(const char *a, const char *b, const char *what)
{
    char out[8192];
    CHECK_MSG(t_run(out, sizeof out, "cmp %s/history.csv %s/history.csv", a, b) == 0, "%s: %s", what, out);
}

TEST(cp_warm_retry_and_resume_repeat_the_run)
{
    const char *d = t_tmpdir();
    /* the resume tests' 4-cell column: several coupling iterations a step, so every step
     * has a warm call */
    const char *sc = tiny_scene(d, "tiny", "workers = persistent\n");
    char out[8192], clean[4096], r[4096], js[8192];
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, clean) == 0, "%s", out);
    snprintf(js, sizeof js, "%s/logs/flow_worker.log", clean);
    CHECK_MSG(t_run(out, sizeof out, "grep -h 'warm start on' %s", js) == 0, "%s: %s", js, out);
    CHECK_MSG(strstr(out, "warm start on: 0 calls") == NULL, "%s", out); /* the default, and it ran */
    snprintf(js, sizeof js, "%s/summary.json", clean);
    int calls = (int)(t_json_num(js, "counts.flow_calls") + t_json_num(js, "counts.mech_calls"));
    /* a worker killed at its call K (call 1 is `mechsim run`, 2 the step-0 export; then
     * flowsim odd, mechsim even): the step is retried at the same dt. Killing mechsim after
     * a warm flow call of the step left that call's plan in the living flow worker, which
     * once started the retry's iteration 0 warm (the history then differed at round-off). */
    int retried = 0;
    for (int k = 4; k <= calls && k <= 12; k++) {
        snprintf(r, sizeof r, "%s/kill%d", d, k);
        int rc = t_run(out, sizeof out, "HBSIM_CP_KILL=%d %s/coupler run %s --out %s --quiet", k, t_bin(), sc, r);
        snprintf(js, sizeof js, "%s/summary.json", r);
        if (rc != 0 || t_json_num(js, "counts.retries") < 1) continue; /* a save killed: not retried (exit 1) */
        char what[64];
        snprintf(what, sizeof what, "worker killed at call %d, step retried", k);
        same_history(clean, r, what);
        retried++;
    }
    t_info("%d of the kill points retried a step", retried);
    CHECK(retried >= 3);
    /* SIGKILLed after call K and resumed */
    for (int k = 5; k <= calls; k += 9) {
        snprintf(r, sizeof r, "%s/selfkill%d", d, k);
        int rc = t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s --quiet", k, t_bin(), sc, r);
        CHECK_MSG(rc == 128 + 9, "self-kill at %d: exit %d: %s", k, rc, out);
        CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
        char what[64];
        snprintf(what, sizeof what, "killed after call %d, resumed", k);
        same_history(clean, r, what);
    }
}

/* The field scene (a well, sub-stepped flow calls, hydrate dissociating) for its first
 * 0.01 day (7 steps). Its tolerances: tol_pressure_pa 1000, tol_porosity 1e-5. The subsidence bound:
 * the porosity bound over the 350 m column, 10 x 1e-5 x 350 m. */
TEST(cp_warm_start_matches_cold_field)
{
    static char sc[4096];
    const char *s = short_scene(sc, sizeof sc, t_tmpdir(), "field", "cases/field-class3-rz-coarse.ini", "0.01", NULL);
    warm_equals_cold(s, "field", 1000, 1e-5, "results.subsidence_top_max_m", 10 * 1e-5 * 350);
}

/* The report scene with persistent workers for 1 day (defaults: tol_pressure_pa 100,
 * tol_porosity 1e-6); the settlement bound as above over its 20 m column. */
TEST(cp_warm_start_matches_cold_report)
{
    static char sc[4096];
    const char *s = short_scene(sc, sizeof sc, t_tmpdir(), "rep", "cases/report-10x20.ini", "1", "workers = persistent");
    warm_equals_cold(s, "report", 100, 1e-6, "results.settlement_top_max_m", 10 * 1e-6 * 20);
}

/* [coupling] predictor = linear (coupler/cp_scheme.h cp_scheme_predict, docs/mech-coupling.md
 * 4.5): a step's first porosity input extrapolated from the two steps before instead of the
 * last one repeated. Only where the iteration starts changes; each step still iterates to the
 * same tolerances, so the answer must be the constant predictor's within the bounds above
 * (the oracle: the run with predictor = constant). */
/* The coarse Class 3 field scene (a well, hydrate dissociating, sub-stepped flow calls,
 * steps growing 10 s .. 640 s) for its first 0.01 day with each predictor, persistent
 * workers. Its tolerances: tol_pressure_pa 1000, tol_porosity 1e-5; the subsidence bound:
 * the porosity bound over the 350 m column, 10 x 1e-5 x 350 m. */
TEST(cp_predictor_linear_matches_constant_field)
{
    const char *d = t_tmpdir();
    char sl[4096], sc[4096], rl[4096], rc[4096], out[8192], jl[8192], jc[8192];
    short_scene(sl, sizeof sl, d, "lin", "cases/field-class3-rz-coarse.ini", "0.01", "predictor = linear");
    short_scene(sc, sizeof sc, d, "con", "cases/field-class3-rz-coarse.ini", "0.01", "predictor = constant");
    snprintf(rl, sizeof rl, "%s/lin", d);
    snprintf(rc, sizeof rc, "%s/con", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sl, rl) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, rc) == 0, "%s", out);
    snprintf(jl, sizeof jl, "%s/summary.json", rl);
    snprintf(jc, sizeof jc, "%s/summary.json", rc);
    CHECK(!strcmp(t_json_str(jl, "status"), "ok"));
    CHECK(t_json_num(jl, "time_final_s") == t_json_num(jc, "time_final_s"));
    CHECK(t_json_num(jl, "coupling_residual_final") <= 1.0);
    double dp = final_field_diff(rl, rc, "flow_to_mech", "pore_pressure_effective");
    double dphi = final_field_diff(rl, rc, "mech_to_flow", "porosity");
    double sa = t_json_num(jl, "results.subsidence_top_max_m"), sb = t_json_num(jc, "results.subsidence_top_max_m");
    t_info("final max |dp| %.3g Pa (tol 1000), |dphi| %.3g (tol 1e-5), subsidence %.9g vs %.9g m; coupling "
           "iterations %g linear, %g constant", dp, dphi, sa, sb, t_json_num(jl, "counts.coupling_iterations"),
           t_json_num(jc, "counts.coupling_iterations"));
    CHECK_MSG(dp <= 10 * 1000, "pressure differs by %g Pa", dp);
    CHECK_MSG(dphi <= 10 * 1e-5, "porosity differs by %g", dphi);
    CHECK_MSG(fabs(sa - sb) <= 10 * 1e-5 * 350, "subsidence %.9g vs %.9g m", sa, sb);
}
