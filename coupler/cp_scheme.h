/*
 * cp_scheme.h - the numerics of the coupling scheme, without processes or files: the
 * convergence measure of a coupling iteration, the verdict on an iteration (converged,
 * go on, diverging, at the cap), the relaxed porosity passed to flow, the fields of the
 * relaxed copy of a mech_to_flow file, and the coupling-strength estimate tau.
 * coupler/cp_run.c runs the children and calls these; tests/coupler/test_cp_scheme.c
 * tests them on arrays. Formulas: docs/mech-coupling.md 3.2 (tau), 4.2 (relaxation).
 */
#ifndef CP_SCHEME_H
#define CP_SCHEME_H

#include "coupler/cp_accel.h"
#include "coupler/cp_config.h"

#include <stddef.h>

/* water compressibility, used only for the coupling-strength estimate */
#define CP_SCHEME_C_W_PA 4.5e-10

/* max_c |a_c - b_c| (a NaN counts as the largest); *where (may be NULL): its cell. */
double cp_scheme_max_abs_diff(const double *a, const double *b, int n, int *where);

/* The convergence measure of iteration k: r_phi = max |phi_out - phi_ref| (phi_ref: the
 * previous iteration's mechanics porosity, or at k = 0 what flow was given), r_p =
 * max |p - p_prev| (k > 0; NAN at k = 0), r = max(r_phi / tol_phi, r_p / tol_p) (in units
 * of the tolerance; HUGE_VAL at k = 0). */
typedef struct {
    double r_phi, r_p, r;
} cp_residual;

cp_residual cp_scheme_residual(int n, int k, const double *phi_out, const double *phi_ref, const double *p,
                               const double *p_prev, double tol_phi, double tol_p_pa);

/* What to do after an iteration. */
typedef enum {
    CP_ITER_CONTINUE = 0,  /* another iteration */
    CP_ITER_CONVERGED,     /* within the tolerances (and flow converged, granularity = newton) */
    CP_ITER_NONFINITE,     /* a non-finite residual: diverged */
    CP_ITER_GROWING,       /* the residual grew div_growth iterations in a row, well above tolerance */
    CP_ITER_CAP_NEWTON,    /* at max_iterations with flow's Newton unfinished (granularity = newton) */
    CP_ITER_CAP_ACCEPT,    /* at max_iterations, the residual below the first: accepted, not converged */
    CP_ITER_CAP_FAIL       /* at max_iterations, no decrease */
} cp_iter_verdict;

/* The residual history of one step's iterations. */
typedef struct {
    double r_hist[3];  /* r of the last three iterations judged, newest first */
    double r_first;    /* r of iteration 1 (the first with a pressure change) */
    int growth;        /* iterations in a row with r growing and > 10 */
} cp_iter_state;

void cp_iter_begin(cp_iter_state *s);
/* Judge iteration k (of kmax) with residual r; flow_ok: flow's call met its tolerances. */
cp_iter_verdict cp_iter_judge(cp_iter_state *s, const cp_config *c, int k, int kmax, const cp_residual *r,
                              int flow_ok);
/* A child failed at iteration k: was the residual growing (the split, not the step)? */
int cp_iter_growing(const cp_iter_state *s, int k);

/* One coupling iteration as the relaxation sees it (n cells): the porosity flow was given
 * and the pore pressure its file echoed, the porosity mechanics returned and the pressure
 * it was solved for, and c = b^2/K_dr (NULL: 0, the schemes without the fixed-stress term). */
typedef struct {
    int n;
    const double *phi_in, *p_in, *phi_out, *p_out, *c;
    double r;  /* the iteration's residual in tolerance units (cp_residual.r; NAN: unknown) */
} cp_scheme_iterate;

/* The porosity for flow's next iteration: the accelerator on the intercept y = phi - c p of
 * flow's porosity law phi = y + c p (so that y alone defines the fixed-point map), mapped
 * back with the new pressure and kept in [1e-6, 1 - 1e-6]. phi_next: n values. */
int cp_scheme_relax(const cp_scheme_iterate *it, cp_accel *a, double *phi_next);

/* The first porosity input of a step (predictor = linear, docs/mech-coupling.md 4.5): the
 * intercept y = phi - c p of flow's porosity law extrapolated linearly in time from the
 * last two accepted steps, y_pred = y_n + ratio (y_n - y_{n-1}), ratio = dt_{n+1}/dt_n,
 * both intercepts with this step's c (so that the change predicted is the part of the
 * porosity change the fixed-stress term c dp does not already carry), mapped back with
 * the pressure echoed by the accepted file and kept in [1e-6, 1 - 1e-6]:
 * phi_next = phi_n + ratio ((phi_n - phi_{n-1}) - c (p_n - p_{n-1})). c NULL: 0.
 * phi_next may alias none of the inputs. */
void cp_scheme_predict(int n, const double *phi_n, const double *p_n, const double *phi_prev, const double *p_prev,
                       const double *c, double ratio, double *phi_next);

/* A field of the relaxed copy of a mech_to_flow file: porosity -> phi_new, porosity_change
 * shifted by phi_new - phi (phi: the file's porosity), any other field unchanged. */
void cp_scheme_relaxed_field(const char *name, int n, const double *v, const double *phi, const double *phi_new,
                             double *out);

/* tau = b^2 M / K_dr per cell, the largest and its cell: b^2/K_dr is mechsim's
 * pore_compressibility_mech (cfs), 1/M ~ phi (S_A c_w + S_G / p) (fluid storage; hydrate,
 * ice, grains ignored), p the gas pressure where positive, else the effective pressure. */
double cp_scheme_tau(int n, const double *phi, const double *cfs, const double *p_eff, const double *p_gas,
                     const double *s_aq, const double *s_gas, int *cell);

/* The text of a divergence report: what happened, tau and where, and the advice. */
void cp_scheme_divergence_text(char *buf, size_t size, const char *what, double tau, int cell, double cfs,
                               cp_scheme scheme);

#endif
