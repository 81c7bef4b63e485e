/* test_cp_run.c - the coupler end to end: Terzaghi consolidation through the full coupled
 * path (Jacobian within 1% of the series solution; the fixed-strain-type splits detected
 * as diverging at tau = b^2 M / K_v ~ 80, and within 1% on a column at tau_v = 0.5, where
 * they converge), a coupling-strength sweep (tau_v = 0.25: all
 * schemes run; tau_v = 4: time-step and iterative stopped with the coupling strength named,
 * Jacobian converges), the report scene with the Jacobian scheme (headline numbers in
 * bands), faults (a child failing or killed: the step is retried and the run ends with the
 * clean run's numbers), resume after SIGKILL, bad input and a missing program. */
#include "tests/testlib.h"
#include "common/exact.h"
#include "exchange/reader.h"
#include "exchange/runpath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Last accepted iteration's flow_to_mech of the run's last step: field name into v (n). */
static void final_field(const char *run, const char *name, double *v, int n)
{
    ex_run_index ix;
    CHECK_INT(ex_run_scan(run, &ix), 0);
    CHECK(ix.n_steps > 0);
    const ex_run_step *st = &ix.steps[ix.n_steps - 1];
    char path[4096];
    CHECK_INT(ex_run_exchange_path(run, st->step, st->iters[st->n_iter - 1], "flow_to_mech", path, sizeof path), 0);
    ex_run_index_free(&ix);
    ex_reader *r = NULL;
    CHECK_INT(ex_reader_open(path, &r), 0);
    CHECK_INT(ex_reader_get(r, name, v, n), 0);
    ex_reader_close(r);
}

/* The column scene of cases/cp-terzaghi.ini with K, G, nz, time control substituted. */
static const char *column_scene(const char *dir, const char *tag, double k_pa, double g_pa, int nz,
                                double t_end, double dt_max, const char *extra)
{
    static char path[4096];
    char text[8192];
    snprintf(path, sizeof path, "%s/%s.ini", dir, tag);
    snprintf(text, sizeof text,
             "[run]\nname = %s\nt_end_s = %g\ndt_init_s = 1\ndt_max_s = %g\n"
             "[mesh]\nnx = 1\nnz = %d\ndx_m = 1\nlength_z_m = 10\n"
             "[physics]\nheat = false\nhydrate = none\n"
             "[material SOIL]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n"
             "[initial]\nstate = Aqu\npressure_pa = 1e6\ntemperature_degC = 20\n"
             "[boundary TOP]\nface = zmax\nstate = Aqu\npressure_pa = 1e6\ntemperature_degC = 20\nx_methane_aqueous = 0\n"
             "[monitor BASE]\ncell_xyz_m = 0.5 0.5 0.1\n"
             "[mechanics]\nbiot_coefficient = 1\nplasticity = false\nratio_target = 1e-9\n"
             "[mech_material SOIL]\nmodel = elastic\nbulk_modulus_pa = %g\nshear_modulus_pa = %g\n"
             "porosity_model = poroelastic\nporosity = 0.3\n"
             "[mech_initial]\nstress = uniform\nstress_xx_pa = -1e6\nstress_yy_pa = -1e6\nstress_zz_pa = -1e6\n"
             "pore_pressure_pa = 1e6\ntemperature_k = 293.15\n"
             "[mech_boundary TOP]\nface = zmax\ntype = traction\npressure_pa = 2e6\n"
             "[mech_boundary BASE]\nface = zmin\ntype = roller\n"
             "[mech_boundary LEFT]\nface = xmin\ntype = roller\n[mech_boundary RIGHT]\nface = xmax\ntype = roller\n"
             "[coupling]\ndt_grow = 1.5\ntol_porosity = 1e-8\ntol_pressure_pa = 10\nmax_iterations = 60\n%s",
             tag, t_end, dt_max, nz, k_pa, g_pa, extra ? extra : "");
    t_write_text(path, text);
    return path;
}

static int coupler(char *out, size_t n, const char *scene, const char *run, const char *scheme)
{
    return t_run(out, n, "%s/coupler run %s --out %s --scheme %s --quiet", t_bin(), scene, run, scheme);
}

/* Errors of a finished column run against the series at t_end: max |p - p_exact| / p0 over
 * the cells and |s - s_exact| / s_exact of the top settlement. */
static void terzaghi_errors(const char *run, double K, double G, int nz, double t_end, double *ep, double *es)
{
    /* water from flowsim's IAPWS properties at 20 degC, 1-2 MPa */
    const double L = 10, P0 = 1e6, Kv = K + 4 * G / 3, phi = 0.3;
    const double c_w = 4.59e-10, mu = 1.0016e-3, kperm = 1e-13;
    double M = 1 / (phi * c_w), cc = cm_exact_terzaghi_cv(kperm / mu, Kv, M);
    double p0 = cm_exact_terzaghi_p0(P0, Kv, M), ts = cc * t_end / (4 * L * L);
    double p[64];
    final_field(run, "pore_pressure_effective", p, nz);
    double emax = 0;
    for (int i = 0; i < nz; i++) {
        double zeta = L - (i + 0.5) * L / nz;
        emax = fmax(emax, fabs(p[i] - 1e6 - cm_exact_terzaghi_pressure(p0, zeta, L, ts)));
    }
    double s_an = cm_exact_terzaghi_settlement(P0, p0, L, Kv, ts);
    char sj[8192];
    snprintf(sj, sizeof sj, "%s/summary.json", run);
    double s_num = t_json_num(sj, "results.settlement_top_max_m");
    *ep = emax / p0;
    *es = fabs(s_num - s_an) / s_an;
    t_info("t* = %.4f: max |p - p_exact| / p0 = %.3e, settlement %.6f m vs %.6f m (rel %.3e); "
           "%g coupling iterations over %g steps, wall %.1f s (spawn %.1f s)", ts, *ep, s_num, s_an, *es,
           t_json_num(sj, "counts.coupling_iterations"), t_json_num(sj, "counts.steps"), t_json_num(sj, "wall_s.total"),
           t_json_num(sj, "wall_s.spawn"));
}

/* The tau ~80 column (K_v = 90 MPa), 20 cells to t* = 0.1, Jacobian with Aitken and the
 * [coupling] lines `extra`: run it (scene path in *scene, run folder in run) and return
 * its errors against the series. */
static void terzaghi_jacobian(const char *tag, const char *extra, const char **scene, char *run, size_t nrun,
                              char *sj, size_t nsj, double *ep, double *es)
{
    const char *d = t_tmpdir();
    char out[8192];
    *scene = column_scene(d, tag, 50e6, 30e6, 20, 4500, 100, extra);
    snprintf(run, nrun, "%s/run", d);
    int rc = coupler(out, sizeof out, *scene, run, "jacobian");
    CHECK_MSG(rc == 0, "coupler: %s", out);
    terzaghi_errors(run, 50e6, 30e6, 20, 4500, ep, es);
    snprintf(sj, nsj, "%s/summary.json", run);
}

TEST(cp_terzaghi_jacobian_within_1pct)
{
    const char *sc;
    char out[8192], run[4096], sj[8192];
    double ep, es;
    terzaghi_jacobian("terz", "aitken = on\n", &sc, run, sizeof run, sj, sizeof sj, &ep, &es);
    CHECK(ep < 0.01);
    CHECK(es < 0.01);
    CHECK(t_json_num(sj, "coupling_residual_final") <= 1.0);
    /* the whole run directory: exchange files, mesh, state/flow*.h5, results (issue 10 (d)) */
    CHECK_INT(t_run(out, sizeof out, "%s/exchange check -q %s", t_bin(), run), 0);
}

/* The same with [coupling] predictor = linear (a step's first porosity input extrapolated
 * from the two steps before, docs/mech-coupling.md 4.5). On this column the total vertical
 * stress is constant and b^2/K_v is the exact pore-volume response, so the intercept the
 * predictor extrapolates stays put (measured: the same 165 iterations as above): the check
 * is that the predictor's path (its times, its copy of the accepted file) leaves the exact
 * solution as it was; test_cp_warm.c has a scene where it does move the iteration. */
TEST(cp_terzaghi_jacobian_linear_predictor_within_1pct)
{
    const char *sc;
    char run[4096], sj[8192];
    double ep, es;
    terzaghi_jacobian("terzp", "aitken = on\npredictor = linear\n", &sc, run, sizeof run, sj, sizeof sj, &ep, &es);
    CHECK(ep < 0.01);
    CHECK(es < 0.01);
    CHECK(t_json_num(sj, "coupling_residual_final") <= 1.0);
}

TEST(cp_terzaghi_jacobian_per_newton_iteration_within_1pct)
{
    /* granularity = newton (TH+/FLAC's way: mechanics after every flow Newton iteration,
     * `flowsim step --newton 1 --iterate`): the coupled Newton converges flow and mechanics
     * together. Same column and settings as the per-solve test above, same 1 % bound
     * (measured 0.50 % there). A time-step scheme with it is refused. */
    const char *sc;
    char out[8192], run[4096], sj[8192];
    double ep, es;
    terzaghi_jacobian("terzn", "aitken = on\ngranularity = newton\n", &sc, run, sizeof run, sj, sizeof sj, &ep, &es);
    /* at most one Newton iteration per flow call (a call continuing an unfinished step can
     * find the residual already met after the mechanics update and take none), at least one
     * per step; one flow call per coupling iteration unless a mechanics call failed after
     * its flow call (then a retry is counted) */
    double newton = t_json_num(sj, "counts.newton_iterations"), flow = t_json_num(sj, "counts.flow_calls");
    double coup = t_json_num(sj, "counts.coupling_iterations");
    CHECK(newton <= flow);
    CHECK(newton >= t_json_num(sj, "counts.steps"));
    CHECK(flow >= coup);
    if (t_json_num(sj, "counts.retries") == 0) CHECK(flow == coup);
    CHECK(ep < 0.01);
    CHECK(es < 0.01);
    snprintf(run, sizeof run, "%s/run_ts", t_tmpdir());
    CHECK_INT(coupler(out, sizeof out, sc, run, "time-step"), 2);
    CHECK_HAS(out, "granularity");
}

TEST(cp_terzaghi_weak_time_step_iterative_within_1pct)
{
    /* The lagged schemes converge only for tau <= 1 (docs/mech-coupling.md 3.2), so their 1 %
     * check is on the stiff column of cases/study-terzaghi-weak.ini (K_v = 14.5 GPa = 2 M:
     * tau_v = 0.5), 20 cells, fixed coupling steps of 2 s to t* ~ 0.1. Backward Euler's error
     * there: measured 0.15 % (time-step: its lag partly cancels it) and 0.57 % (iterative,
     * as the Jacobian scheme) of p0 in the study; 1 % is the bound. */
    const char *d = t_tmpdir();
    const double K = 8.07e9, G = 4.84e9, t_end = 80;
    const int nz = 20;
    const char *sc = column_scene(d, "weak", K, G, nz, t_end, 2, "dt_list_s = 2\n");
    static const char *const sch[2] = {"time-step", "iterative"};
    for (int i = 0; i < 2; i++) {
        char out[8192], run[4096];
        snprintf(run, sizeof run, "%s/run_%s", d, sch[i]);
        int rc = coupler(out, sizeof out, sc, run, sch[i]);
        CHECK_MSG(rc == 0, "%s: exit %d: %s", sch[i], rc, out);
        double ep, es;
        terzaghi_errors(run, K, G, nz, t_end, &ep, &es);
        CHECK_MSG(ep < 0.01, "%s: pressure error %g p0", sch[i], ep);
        CHECK_MSG(es < 0.01, "%s: settlement error %g", sch[i], es);
    }
}

TEST(cp_terzaghi_fixed_strain_splits_diverge)
{
    /* tau_v = b^2 M / K_v ~ 80 > 1: the time-step and iterative schemes must fail, named */
    const char *d = t_tmpdir();
    const char *sc = column_scene(d, "terzd", 50e6, 30e6, 10, 200, 50, NULL);
    static const char *const sch[2] = {"time-step", "iterative"};
    for (int i = 0; i < 2; i++) {
        char out[8192], run[4096];
        snprintf(run, sizeof run, "%s/run_%s", d, sch[i]);
        int rc = coupler(out, sizeof out, sc, run, sch[i]);
        t_info("%s: exit %d: %.300s", sch[i], rc, out);
        CHECK_INT(rc, 3);
        CHECK_HAS(out, "diverges");
        CHECK_HAS(out, "coupling strength");
        CHECK_HAS(out, "log ");
        CHECK_HAS(out, "--scheme jacobian");
        char sj[8192];
        snprintf(sj, sizeof sj, "%s/summary.json", run);
        CHECK(!strcmp(t_json_str(sj, "status"), "failed"));
    }
}

TEST(cp_coupling_strength_sweep)
{
    /* K_v = M / tau_v with M ~ 7.3 GPa (water, phi = 0.3); nu = 0.25 (G = 0.6 K) */
    const char *d = t_tmpdir();
    const double M = 1 / (0.3 * 4.59e-10);
    const double taus[2] = {0.25, 4.0};
    static const char *const sch[3] = {"time-step", "iterative", "jacobian"};
    for (int i = 0; i < 2; i++) {
        double kv = M / taus[i], k = kv / 1.8, g = 0.6 * k;
        char tag[32];
        snprintf(tag, sizeof tag, "sweep%d", i);
        const char *sc = column_scene(d, tag, k, g, 10, 10, 4, NULL);
        for (int s = 0; s < 3; s++) {
            char out[8192], run[4096];
            snprintf(run, sizeof run, "%s/%s_%s", d, tag, sch[s]);
            int rc = coupler(out, sizeof out, sc, run, sch[s]);
            char sj[8192];
            snprintf(sj, sizeof sj, "%s/summary.json", run);
            t_info("tau_v = %g, %s: exit %d, coupling iterations %g", taus[i], sch[s], rc,
                   t_json_num(sj, "counts.coupling_iterations"));
            int must_fail = taus[i] > 1 && s < 2;
            if (must_fail) {
                CHECK_INT(rc, 3);
                CHECK_HAS(out, "coupling strength");
            } else {
                CHECK_MSG(rc == 0, "%s", out);
            }
        }
    }
}

TEST(cp_report_scene_jacobian)
{
    /* Bands: P at the well must end near the quadruple point (2.6 MPa) in a closed box with
     * 75 kg/m3 produced, so 2-4 MPa; ice needs the quadruple point, reached late (after
     * day 10); settlement = eps_v x 20 m with eps_v ~ dp' / K_v ~ 7 MPa / 0.5-0.8 GPa: of
     * order 0.05-0.5 m. K and c fall while hydrate dissociates (S -> ~0.2) and rebound
     * when ice forms. */
    const char *d = t_tmpdir();
    char out[8192], run[4096], sj[8192];
    snprintf(run, sizeof run, "%s/report", d);
    int rc = coupler(out, sizeof out, "cases/report-10x20.ini", run, "jacobian");
    CHECK_MSG(rc == 0, "%s", out);
    snprintf(sj, sizeof sj, "%s/summary.json", run);
    double p = t_json_num(sj, "results.well_pressure_min_pa"), s = t_json_num(sj, "results.settlement_top_max_m");
    double ice = t_json_num(sj, "results.ice_first_time_s");
    double smin = t_json_num(sj, "results.settlement_top_min_m");
    t_info("well p min %.3f MPa, T min %.2f K, ice at day %.2f, settlement %.4f m (min %.4f), K min %.1f MPa, "
           "c min %.3f MPa, plastic %g, wall %.1f s (spawn %.1f s, %g flow + %g mech calls)", p / 1e6,
           t_json_num(sj, "results.well_temperature_min_k"), ice / 86400, s, smin,
           t_json_num(sj, "results.bulk_modulus_well_min_pa") / 1e6, t_json_num(sj, "results.cohesion_well_min_pa") / 1e6,
           t_json_num(sj, "results.plastic_zones_final"), t_json_num(sj, "wall_s.total"), t_json_num(sj, "wall_s.spawn"),
           t_json_num(sj, "counts.flow_calls"), t_json_num(sj, "counts.mech_calls"));
    CHECK(p > 2e6 && p < 4e6);
    CHECK(ice > 10 * 86400.0 && ice <= 15 * 86400.0);
    CHECK(s > 0.05 && s < 0.5);
    CHECK(smin > 0.9 * s); /* fairly uniform */
    CHECK(t_json_num(sj, "results.bulk_modulus_well_min_pa") < 375e6 * 0.8);
    CHECK(t_json_num(sj, "results.cohesion_well_min_pa") < 1.13e6 * 0.8);
    CHECK(t_json_num(sj, "balance_rel.water") < 1e-8);
    /* Distance to shear failure. Uniaxial depletion by 7.5 MPa from sigma'_v = 5 MPa,
     * sigma'_h = k0 5 MPa (k0 = 0.5) with nu ~ 0.15 gives sigma'_v ~ 12.5, sigma'_h ~ 3.8 MPa,
     * against a strength 2 x 3.8 + 2 c sqrt 3 ~ 9.7 MPa at c ~ 0.6 MPa: ~0.9 of it mobilised
     * (measured 0.903 at the end, 0.911 the largest); below 1, no zone yields. */
    double mob = t_json_num(sj, "results.shear_mobilised_final"), mobx = t_json_num(sj, "results.shear_mobilised_max");
    t_info("shear strength mobilised: final %.4f, largest %.4f", mob, mobx);
    CHECK(mob > 0.8 && mob < 1.0);
    CHECK(mobx >= mob && mobx < 1.0);
    CHECK_INT(t_json_num(sj, "results.plastic_zones_final"), 0);
    /* rebound: the last K at the well above its minimum (ice cements the sand) */
    char hist[8192], *text = NULL;
    snprintf(hist, sizeof hist, "%s/history.csv", run);
    FILE *f = fopen(hist, "r");
    CHECK(f != NULL);
    char line[8192];
    double k_last = 0;
    int col = -1;
    while (fgets(line, sizeof line, f)) {
        char *tok = strtok(line, ",");
        for (int c = 0; tok; c++, tok = strtok(NULL, ",")) {
            if (col < 0 && !strcmp(tok, "WELL_bulk_modulus_pa")) col = c;
            else if (c == col) k_last = strtod(tok, NULL);
        }
    }
    fclose(f);
    (void)text;
    CHECK(col > 0);
    CHECK(k_last > t_json_num(sj, "results.bulk_modulus_well_min_pa") * 1.05);
    CHECK_INT(t_run(out, sizeof out, "%s/exchange xdmf %s", t_bin(), run), 0);
}

/* The small scene of the fault tests: tau_v = 4 column, Jacobian, 6 steps. */
static const char *fault_scene(const char *d)
{
    const double M = 1 / (0.3 * 4.59e-10), kv = M / 4.0, k = kv / 1.8;
    return column_scene(d, "fault", k, 0.6 * k, 10, 20, 4, NULL);
}

static void same_final(const char *run_a, const char *run_b)
{
    double a[10], b[10];
    final_field(run_a, "pore_pressure_effective", a, 10);
    final_field(run_b, "pore_pressure_effective", b, 10);
    for (int i = 0; i < 10; i++) CHECK_MSG(a[i] == b[i], "cell %d: %.17g vs %.17g", i, a[i], b[i]);
    char sa[8192], sb[8192];
    snprintf(sa, sizeof sa, "%s/summary.json", run_a);
    snprintf(sb, sizeof sb, "%s/summary.json", run_b);
    CHECK(t_json_num(sa, "results.settlement_top_max_m") == t_json_num(sb, "results.settlement_top_max_m"));
    CHECK(t_json_num(sa, "counts.steps") == t_json_num(sb, "counts.steps"));
}

TEST(cp_faults_child_fails_or_is_killed_step_retried)
{
    const char *d = t_tmpdir();
    const char *sc = fault_scene(d);
    char out[8192], clean[4096], f1[4096], f2[4096], sj[8192];
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(coupler(out, sizeof out, sc, clean, "jacobian") == 0, "%s", out);
    /* launch 6 (mechsim, step 1) fails writing its SAV (exit 1, an I/O failure): the run
     * stops with mechsim's message, no retry, and a resume ends as the clean run; launch 9
     * (flowsim) is killed: the step is retried (a transient fault, at the same dt) and the
     * run ends as the clean one */
    static const char *const env[2] = {"HBSIM_CP_FAULT=6:h5write:1", "HBSIM_CP_KILL=9"};
    for (int i = 0; i < 2; i++) {
        snprintf(f1, sizeof f1, "%s/f1_%d", d, i);
        int rc = t_run(out, sizeof out, "%s %s/coupler run %s --out %s --quiet", env[i], t_bin(), sc, f1);
        snprintf(sj, sizeof sj, "%s/summary.json", f1);
        if (i == 0) {
            CHECK_MSG(rc == 1, "exit %d: %s", rc, out);
            CHECK_HAS(out, "mechsim exited with code 1");
            CHECK(t_json_num(sj, "counts.retries") == 0);
            rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), f1);
        } else {
            CHECK(t_json_num(sj, "counts.retries") >= 1);
        }
        CHECK_MSG(rc == 0, "%s", out);
        same_final(clean, f1);
    }
    /* a hung child: killed at the time limit, retried */
    snprintf(f2, sizeof f2, "%s/f2", d);
    char sc2[4096], text[16384];
    snprintf(sc2, sizeof sc2, "%s/fault_timeout.ini", d);
    {
        FILE *f = fopen(sc, "r");
        size_t l = fread(text, 1, sizeof text - 200, f);
        fclose(f);
        text[l] = 0;
        strcat(text, "call_timeout_s = 0.0001\nmax_retries = 1\n");
        t_write_text(sc2, text);
    }
    int rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc2, f2);
    t_info("every call over its limit: exit %d: %.200s", rc, out);
    CHECK(rc != 0);
    CHECK_HAS(out, "call_timeout_s");
    CHECK_HAS(out, "log ");
}

TEST(cp_resume_after_sigkill_reproduces_the_run)
{
    const char *d = t_tmpdir();
    const char *sc = fault_scene(d);
    char out[8192], clean[4096], r[4096];
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(coupler(out, sizeof out, sc, clean, "jacobian") == 0, "%s", out);
    static const int kill_at[3] = {4, 11, 20};
    for (int i = 0; i < 3; i++) {
        snprintf(r, sizeof r, "%s/killed%d", d, i);
        int rc = t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s --quiet", kill_at[i], t_bin(),
                       sc, r);
        CHECK_INT(rc, 128 + 9);
        rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r);
        CHECK_MSG(rc == 0, "%s", out);
        same_final(clean, r);
        /* the history has one row per step, as the uninterrupted run */
        char a[8192], b[8192];
        snprintf(a, sizeof a, "%s/history.csv", clean);
        snprintf(b, sizeof b, "%s/history.csv", r);
        CHECK_INT(t_run(out, sizeof out, "cmp %s %s", a, b), 0);
        /* keep_iterations = accepted (the default): every accepted step's exchange files
         * are on disk, one iteration folder a step, no candidate folder left, and every file
         * of the resumed run passes the check of its kind (exchange check exits 0) */
        snprintf(a, sizeof a, "%s/progress.json", r);
        int steps = (int)t_json_num(a, "step");
        snprintf(b, sizeof b, "%s/progress.json", clean);
        CHECK(steps > 0);
        CHECK_INT(steps, (int)t_json_num(b, "step"));  /* the uninterrupted run's */
        rc = t_run(out, sizeof out, "cd %s/exchange && ls -d step_*/iter_* | wc -l && ls -d step_*/candidate 2>/dev/null "
                   "| wc -l && ls step_*/iter_*/flow_to_mech.h5 step_*/iter_*/mech_to_flow.h5 | wc -l", r);
        int iters = -1, cands = -1, files = -1;
        CHECK_INT(rc, 0);
        CHECK_INT(sscanf(out, "%d %d %d", &iters, &cands, &files), 3);
        CHECK_INT(iters, steps + 1);          /* step_000000: the initial equilibrium's m2f */
        CHECK_INT(cands, 0);
        CHECK_INT(files, 2 * steps + 1);
        rc = t_run(out, sizeof out, "%s/exchange check -q %s", t_bin(), r);
        CHECK_MSG(rc == 0, "exchange check of the resumed run:\n%s", out);
    }
}

TEST(cp_bad_input_and_missing_program)
{
    const char *d = t_tmpdir();
    char out[8192], p[4096], run[4096];
    snprintf(p, sizeof p, "%s/bad.ini", d);
    snprintf(run, sizeof run, "%s/r", d);
    const char *sc = fault_scene(d);
    char text[16384];
    FILE *f = fopen(sc, "r");
    size_t l = fread(text, 1, sizeof text - 200, f);
    fclose(f);
    text[l] = 0;
    char t2[20000];
    snprintf(t2, sizeof t2, "%stol_porosty = 1e-6\n", text);
    t_write_text(p, t2);
    int rc = t_run(out, sizeof out, "%s/coupler run %s --out %s", t_bin(), p, run);
    CHECK_INT(rc, 2);
    CHECK_HAS(out, "tol_porosty");
    rc = t_run(out, sizeof out, "%s/coupler run %s/nonexistent.ini --out %s", t_bin(), d, run);
    CHECK(rc != 0);
    CHECK_HAS(out, "nonexistent.ini");
    rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --scheme fixed-point", t_bin(), sc, run);
    CHECK_INT(rc, 2);
    snprintf(t2, sizeof t2, "%sbin_dir = %s/nowhere\n", text, d);
    t_write_text(p, t2);
    rc = t_run(out, sizeof out, "%s/coupler run %s --out %s", t_bin(), p, run);
    CHECK(rc != 0);
    CHECK_HAS(out, "not found");
    rc = t_run(out, sizeof out, "%s/coupler resume %s/none", t_bin(), d);
    CHECK(rc != 0);
    CHECK_HAS(out, "progress.json");
    /* a flow-only scene is not coupled */
    rc = t_run(out, sizeof out, "%s/coupler run cases/report-10x20-flow.ini --out %s/f", t_bin(), d);
    CHECK_INT(rc, 2);
    CHECK_HAS(out, "mech_material");
}
