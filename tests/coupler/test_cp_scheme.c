/* test_cp_scheme.c - the coupling scheme's numerics on arrays (coupler/cp_scheme.h), no
 * processes: the convergence measure, the verdicts on residual sequences, the relaxation
 * through the intercept of flow's porosity law, the relaxed copy's fields, the linear
 * predictor of a step's first input and tau. */
#include "tests/testlib.h"
#include "coupler/cp_scheme.h"

#include <math.h>
#include <string.h>

TEST(cp_scheme_residual_measure_in_tolerance_units)
{
    double po[3] = {0.30, 0.31, 0.29}, pr[3] = {0.30, 0.3100004, 0.2899}, p[3] = {1e6, 2e6, 3e6},
           pp[3] = {1e6 + 50, 2e6 - 300, 3e6};
    cp_residual r0 = cp_scheme_residual(3, 0, po, pr, p, pp, 1e-6, 100);
    CHECK_ABS(r0.r_phi, 1e-4, 1e-15);
    CHECK(isnan(r0.r_p));
    CHECK(r0.r == HUGE_VAL); /* no pressure change at the first iteration: never converged */
    cp_residual r1 = cp_scheme_residual(3, 1, po, pr, p, pp, 1e-6, 100);
    CHECK_ABS(r1.r_p, 300, 1e-9);
    /* max(1e-4 / 1e-6, 300 / 100) = 100 */
    CHECK_REL(r1.r, 100, 1e-9);
    double nan3[3] = {0.3, NAN, 0.3};
    int where = -1;
    CHECK(isnan(cp_scheme_max_abs_diff(nan3, pr, 3, &where)));
    CHECK_INT(where, 1);
}

static cp_config cfg_for(int min_iter, int div_growth)
{
    cp_config c;
    memset(&c, 0, sizeof c);
    c.min_iter = min_iter;
    c.div_growth = div_growth;
    c.max_iter = 30;
    return c;
}

static cp_residual rr(double r) { return (cp_residual){r * 1e-6, r * 100, r}; }

TEST(cp_scheme_verdicts_on_residual_sequences)
{
    cp_config c = cfg_for(2, 2);
    cp_iter_state s;
    /* decreasing to within the tolerance: converged at the first r <= 1 */
    cp_iter_begin(&s);
    cp_residual r = cp_scheme_residual(1, 0, (double[]){0.3}, (double[]){0.3}, (double[]){1}, (double[]){1}, 1e-6, 100);
    CHECK_INT(cp_iter_judge(&s, &c, 0, 30, &r, 1), CP_ITER_CONTINUE);
    r = rr(50);
    CHECK_INT(cp_iter_judge(&s, &c, 1, 30, &r, 1), CP_ITER_CONTINUE);
    r = rr(0.5);
    CHECK_INT(cp_iter_judge(&s, &c, 2, 30, &r, 0), CP_ITER_CONTINUE); /* flow unfinished (granularity newton) */
    CHECK_INT(cp_iter_judge(&s, &c, 3, 30, &r, 1), CP_ITER_CONVERGED);
    /* growing twice in a row well above the tolerance: diverging; within 10 x: not */
    double seq[] = {1e9, 20, 40, 80};
    cp_iter_begin(&s);
    for (int k = 0; k < 3; k++) { r = rr(seq[k]); CHECK_INT(cp_iter_judge(&s, &c, k, 30, &r, 1), CP_ITER_CONTINUE); }
    r = rr(seq[3]);
    CHECK_INT(cp_iter_judge(&s, &c, 3, 30, &r, 1), CP_ITER_GROWING);
    CHECK_INT(s.growth, 2);
    CHECK(cp_iter_growing(&s, 3));
    double slow[] = {1e9, 2, 3, 4, 5};
    cp_iter_begin(&s);
    for (int k = 0; k < 5; k++) { r = rr(slow[k]); CHECK_INT(cp_iter_judge(&s, &c, k, 30, &r, 1), CP_ITER_CONTINUE); }
    /* at the cap: accepted when below the first residual, a failure otherwise */
    cp_iter_begin(&s);
    double cap[] = {1e9, 8, 5, 3};
    for (int k = 0; k < 3; k++) { r = rr(cap[k]); cp_iter_judge(&s, &c, k, 4, &r, 1); }
    r = rr(cap[3]);
    CHECK_INT(cp_iter_judge(&s, &c, 3, 4, &r, 1), CP_ITER_CAP_ACCEPT);
    cp_iter_begin(&s);
    double capf[] = {1e9, 3, 5, 4};
    for (int k = 0; k < 3; k++) { r = rr(capf[k]); cp_iter_judge(&s, &c, k, 4, &r, 1); }
    r = rr(capf[3]);
    CHECK_INT(cp_iter_judge(&s, &c, 3, 4, &r, 1), CP_ITER_CAP_FAIL);
    r = rr(capf[3]);
    cp_iter_begin(&s);
    r.r_p = NAN;
    CHECK_INT(cp_iter_judge(&s, &c, 1, 4, &r, 1), CP_ITER_NONFINITE);
}

/* Aitken on a scalar affine map g(y) = a y + b is the secant method, exact after two
 * updates: w_1 = 1 / (1 - a), y_2 = b / (1 - a) (cp_accel.h). Through cp_scheme_relax with
 * mechanics' porosity phi_out = g(y_in) + c p_out and flow's intercept y_in = phi_in - c p_in,
 * the porosity it returns is y* + c p_out. */
TEST(cp_scheme_aitken_relaxation_is_the_secant_step_on_the_intercept)
{
    const double a = -0.8, b = 0.5, cq = 2e-10, pout = 3.2e6, ystar = b / (1 - a);
    double pin = 3e6;
    cp_accel_opts o;
    cp_accel_opts_default(&o, CP_ACCEL_AITKEN);
    cp_accel *acc = NULL;
    CHECK_INT(cp_accel_create(&o, 1, &acc), 0);
    cp_accel_begin_step(acc, NAN);
    double phi_in = 0.2 + cq * pin, phi_next = 0;
    for (int k = 0; k < 2; k++) {
        double y = phi_in - cq * pin, phi_out = a * y + b + cq * pout;
        cp_scheme_iterate it = {1, &phi_in, &pin, &phi_out, &pout, &cq, NAN};
        CHECK_INT(cp_scheme_relax(&it, acc, &phi_next), 0);
        if (k == 0) CHECK_ABS(phi_next - cq * pout, y + 0.5 * (a * y + b - y), 1e-15); /* w_0 = 0.5 */
        phi_in = phi_next;
        pin = pout; /* the relaxed copy echoes mechanics' pressure */
    }
    CHECK_ABS(phi_next, ystar + cq * pout, 1e-14);
    CHECK_REL(cp_accel_carry(acc), 1 / (1 - a), 1e-12);
    /* the next step starts from the carried factor, capped at omega_init in size */
    cp_accel_begin_step(acc, cp_accel_carry(acc));
    double y0 = 0.1, g0 = a * y0 + b, y1;
    CHECK_INT(cp_accel_update(acc, &y0, &g0, &y1), 0);
    CHECK_ABS(y1, y0 + 0.5 * (g0 - y0), 1e-15);
    cp_accel_free(acc);
}

TEST(cp_scheme_relaxed_fields_and_clamp)
{
    double phi[2] = {0.3, 0.4}, phin[2] = {0.31, 0.38}, dphi[2] = {0.01, -0.02}, t[2] = {280, 290}, out[2];
    cp_scheme_relaxed_field("porosity", 2, phi, phi, phin, out);
    CHECK_ABS(out[1], 0.38, 0);
    cp_scheme_relaxed_field("porosity_change", 2, dphi, phi, phin, out);
    CHECK_ABS(out[0], 0.02, 1e-15);
    CHECK_ABS(out[1], -0.04, 1e-15);
    cp_scheme_relaxed_field("temperature", 2, t, phi, phin, out);
    CHECK_ABS(out[0], 280, 0);
    /* no acceleration, no fixed-stress term: flow gets mechanics' porosity, kept in (0, 1) */
    cp_accel_opts o;
    cp_accel_opts_default(&o, CP_ACCEL_NONE);
    cp_accel *acc = NULL;
    CHECK_INT(cp_accel_create(&o, 2, &acc), 0);
    cp_accel_begin_step(acc, NAN);
    double pin[2] = {0, 0}, pout[2] = {0, 0}, mo[2] = {0.25, 1.5}, nx[2];
    cp_scheme_iterate it = {2, phi, pin, mo, pout, NULL, NAN};
    CHECK_INT(cp_scheme_relax(&it, acc, nx), 0);
    CHECK_ABS(nx[0], 0.25, 0);
    CHECK_ABS(nx[1], 1 - 1e-6, 0);
    cp_accel_free(acc);
}

/* The linear predictor (cp_scheme_predict) against an intercept exactly linear in time:
 * y(t) = y0 + s t, phi_i = y(t_i) + c p_i with unrelated pressures p_i. From the accepted
 * states at t_{n-1} and t_n it must give y(t_{n+1}) + c p_n for any step ratio (the part of
 * the porosity change the fixed-stress term c dp carries is not extrapolated), the
 * constant predictor at ratio 0, and stay inside (0, 1). */
TEST(cp_scheme_linear_predictor_exact_for_an_intercept_linear_in_time)
{
    const double y0[3] = {0.30, 0.25, 0.999}, s[3] = {-2e-9, 5e-10, 1e-6}, c[3] = {2e-9, 0, 1e-9};
    const double t1 = 1000.0, t2 = 1640.0, p1[3] = {12e6, 9e6, 5e6}, p2[3] = {11.2e6, 9.5e6, 5e6};
    double phi1[3], phi2[3], out[3];
    for (int q = 0; q < 3; q++) {
        phi1[q] = y0[q] + s[q] * t1 + c[q] * p1[q];
        phi2[q] = y0[q] + s[q] * t2 + c[q] * p2[q];
    }
    const double ratios[3] = {0.0, 1.0, 2.0};
    for (int i = 0; i < 3; i++) {
        double t3 = t2 + ratios[i] * (t2 - t1);
        cp_scheme_predict(3, phi2, p2, phi1, p1, c, ratios[i], out);
        for (int q = 0; q < 2; q++) CHECK_ABS(out[q], y0[q] + s[q] * t3 + c[q] * p2[q], 1e-15);
        /* cell 2 rises past 1 at ratio 2 (0.999 + 1e-6 t3 + 5e-3): kept below 1 */
        double want = fmin(y0[2] + s[2] * t3 + c[2] * p2[2], 1 - 1e-6);
        CHECK_ABS(out[2], want, 1e-15);
    }
    /* c NULL: the porosity itself extrapolated (the lagged schemes) */
    cp_scheme_predict(3, phi2, p2, phi1, p1, NULL, 1.0, out);
    CHECK_ABS(out[0], 2 * phi2[0] - phi1[0], 1e-15);
}

/* tau = b^2/K_dr / (phi (S_A c_w + S_G/p)): water only, 1/M = phi c_w; with gas the gas
 * term dominates and tau falls. */
TEST(cp_scheme_tau_estimate)
{
    double phi[2] = {0.3, 0.3}, cfs[2] = {1e-9, 2e-9}, p[2] = {1e7, 1e7}, pg[2] = {0, 1e7}, sa[2] = {1, 0.9},
           sg[2] = {0, 0.1};
    int cell = -1;
    double tau = cp_scheme_tau(2, phi, cfs, p, pg, sa, sg, &cell);
    double t0 = 1e-9 / (0.3 * CP_SCHEME_C_W_PA), t1 = 2e-9 / (0.3 * (0.9 * CP_SCHEME_C_W_PA + 0.1 / 1e7));
    CHECK_INT(cell, 0);
    CHECK_REL(tau, fmax(t0, t1), 1e-12);
    char msg[2048];
    cp_scheme_divergence_text(msg, sizeof msg, "grew", tau, cell, cfs[cell], CP_ITERATIVE);
    CHECK_HAS(msg, "iterative scheme");
    CHECK_HAS(msg, "--scheme jacobian");
}
