/* cp_scheme.c - the coupling scheme's numerics (see cp_scheme.h). */
#include "coupler/cp_scheme.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double cp_scheme_max_abs_diff(const double *a, const double *b, int n, int *where)
{
    double m = 0.0;
    if (where) *where = 0;
    for (int c = 0; c < n; c++) {
        double d = fabs(a[c] - b[c]);
        if (isnan(d)) { if (where) *where = c; return d; } /* NaN is the largest: it stays */
        if (d > m) { m = d; if (where) *where = c; }
    }
    return m;
}

cp_residual cp_scheme_residual(int n, int k, const double *phi_out, const double *phi_ref, const double *p,
                               const double *p_prev, double tol_phi, double tol_p_pa)
{
    cp_residual r;
    r.r_phi = cp_scheme_max_abs_diff(phi_out, phi_ref, n, NULL);
    double rp = k > 0 ? cp_scheme_max_abs_diff(p, p_prev, n, NULL) : HUGE_VAL;
    r.r = fmax(r.r_phi / tol_phi, rp / tol_p_pa);
    r.r_p = k > 0 ? rp : NAN;
    return r;
}

void cp_iter_begin(cp_iter_state *s)
{
    s->r_hist[0] = s->r_hist[1] = s->r_hist[2] = NAN;
    s->r_first = NAN;
    s->growth = 0;
}

cp_iter_verdict cp_iter_judge(cp_iter_state *s, const cp_config *c, int k, int kmax, const cp_residual *res,
                              int flow_ok)
{
    double r = res->r;
    if (k >= 1 && isnan(s->r_first)) s->r_first = r;
    if (!isfinite(res->r_phi) || (k > 0 && !isfinite(res->r_p))) return CP_ITER_NONFINITE;
    if (k >= 1 && r <= 1.0 && k + 1 >= c->min_iter && flow_ok) return CP_ITER_CONVERGED;
    /* growth counts only well above the tolerance: within ~10 x of it the residual is at
     * the children's own noise floor (flowsim converges each call to tol_rel, mechsim to
     * its ratio), where a rise of a few per cent two iterations running is stagnation, not
     * divergence (seen: the iterative scheme at tau 0.9, dt 2 s, "growing" 1.03 x per
     * iteration at 1.8 x the tolerance). A true divergence grows past 10 in a few
     * iterations more, and kmax bounds the wait. */
    if (k >= 2) s->growth = r > s->r_hist[0] && r > 10.0 && flow_ok ? s->growth + 1 : 0;
    s->r_hist[2] = s->r_hist[1];
    s->r_hist[1] = s->r_hist[0];
    s->r_hist[0] = r;
    if (k >= 2 && s->growth >= c->div_growth) return CP_ITER_GROWING;
    if (k + 1 == kmax) {
        if (!flow_ok) return CP_ITER_CAP_NEWTON; /* an unfinished Newton iterate is no state to accept */
        return r < s->r_first || k == 0 ? CP_ITER_CAP_ACCEPT : CP_ITER_CAP_FAIL;
    }
    return CP_ITER_CONTINUE;
}

int cp_iter_growing(const cp_iter_state *s, int k)
{
    return (k >= 2 && s->growth >= 1) || (k >= 2 && s->r_hist[0] > s->r_hist[1]);
}

int cp_scheme_relax(const cp_scheme_iterate *it, cp_accel *a, double *phi_next)
{
    int n = it->n;
    double *y = calloc((size_t)n * 2, sizeof(double));
    if (!y) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    double *gy = y + n;
    for (int q = 0; q < n; q++) {
        double cq = it->c ? it->c[q] : 0.0;
        y[q] = it->phi_in[q] - cq * it->p_in[q];
        gy[q] = it->phi_out[q] - cq * it->p_out[q];
    }
    if (!isnan(it->r)) cp_accel_set_measure(a, it->r);
    int rc = cp_accel_update(a, y, gy, y);
    for (int q = 0; rc == CM_OK && q < n; q++) {
        double cq = it->c ? it->c[q] : 0.0;
        phi_next[q] = fmin(fmax(y[q] + cq * it->p_out[q], 1e-6), 1 - 1e-6);
    }
    free(y);
    return rc;
}

void cp_scheme_predict(int n, const double *phi_n, const double *p_n, const double *phi_prev, const double *p_prev,
                       const double *c, double ratio, double *phi_next)
{
    for (int q = 0; q < n; q++) {
        double cq = c ? c[q] : 0.0;
        double dy = (phi_n[q] - phi_prev[q]) - cq * (p_n[q] - p_prev[q]);
        phi_next[q] = fmin(fmax(phi_n[q] + ratio * dy, 1e-6), 1 - 1e-6);
    }
}

void cp_scheme_relaxed_field(const char *name, int n, const double *v, const double *phi, const double *phi_new,
                             double *out)
{
    if (!strcmp(name, "porosity")) memmove(out, phi_new, sizeof(double) * (size_t)n);
    else if (!strcmp(name, "porosity_change"))
        for (int c = 0; c < n; c++) out[c] = v[c] + (phi_new[c] - phi[c]);
    else if (out != v) memmove(out, v, sizeof(double) * (size_t)n);
}

double cp_scheme_tau(int n, const double *phi, const double *cfs, const double *p_eff, const double *p_gas,
                     const double *s_aq, const double *s_gas, int *cell)
{
    double best = 0.0;
    *cell = 0;
    for (int c = 0; c < n; c++) {
        double p = p_gas[c] > 0 ? p_gas[c] : p_eff[c];
        double inv_m = phi[c] * (s_aq[c] * CP_SCHEME_C_W_PA + (p > 0 ? s_gas[c] / p : 0.0));
        double tau = inv_m > 0 ? cfs[c] / inv_m : 0.0;
        if (tau > best) { best = tau; *cell = c; }
    }
    return best;
}

void cp_scheme_divergence_text(char *buf, size_t size, const char *what, double tau, int cell, double cfs,
                               cp_scheme scheme)
{
    if (scheme == CP_JACOBIAN) {
        /* fixed-stress is stable at any tau: the advice of the lagged schemes does not apply */
        snprintf(buf, size,
                 "%s; coupling strength tau = b^2 M / K_dr ~ %.3g at the start of the step (largest, cell %d: "
                 "b^2/K_dr = %.3g 1/Pa from mechsim's pore_compressibility_mech); the jacobian (fixed-stress) split "
                 "contracts at any tau on a linear problem (by tau/(1 + tau) at worst, docs/mech-coupling.md 3.3), so "
                 "a growing residual is a nonlinear turn within the step (yield, a phase change) or the acceleration",
                 what, tau, cell, cfs);
        return;
    }
    snprintf(buf, size,
             "%s; coupling strength tau = b^2 M / K_dr ~ %.3g at the start of the step (largest, cell %d: "
             "b^2/K_dr = %.3g 1/Pa from mechsim's pore_compressibility_mech, 1/M ~ phi (S_A c_w + S_G/p) with "
             "c_w = %.2g 1/Pa from the exchanged saturations and pressure); the %s scheme is a fixed-strain-type "
             "split, stable only for tau <= 1 whatever the time step (docs/mech-coupling.md 3.2): use --scheme "
             "jacobian (fixed-stress)",
             what, tau, cell, cfs, CP_SCHEME_C_W_PA, cp_scheme_name(scheme));
}
