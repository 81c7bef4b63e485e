/* test_sparse.c - pattern assembly and the direct and iterative backends against known solutions. */
#include "tests/testlib.h"
#include "common/sparse.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 1D Laplacian (Dirichlet) plus a non-symmetric advection term: A x* = b with x* known. */
static void solve_kind(cm_ls_kind kind)
{
    int n = 500;
    int *r = malloc(sizeof(int) * 3 * n), *c = malloc(sizeof(int) * 3 * n);
    long np = 0;
    for (int i = 0; i < n; i++)
        for (int d = -1; d <= 1; d++)
            if (i + d >= 0 && i + d < n) { r[np] = i; c[np] = i + d; np++; }
    cm_sparse *a = NULL;
    CHECK_INT(cm_sparse_create(n, np, r, c, &a), CM_OK);
    CHECK_INT(cm_sparse_nnz(a), 3 * n - 2);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(kind, a, &ls), CM_OK);
    for (int pass = 0; pass < 2; pass++) { /* refactor with new values, same pattern */
        cm_sparse_zero(a);
        for (int i = 0; i < n; i++) {
            CHECK_INT(cm_sparse_add(a, i, i, 2.0 + pass), CM_OK);
            if (i > 0) cm_sparse_add(a, i, i - 1, -1.0 - 0.3);
            if (i < n - 1) cm_sparse_add(a, i, i + 1, -1.0 + 0.3);
            xs[i] = sin(0.01 * i) + pass;
        }
        cm_sparse_matvec(a, xs, b);
        CHECK_INT(cm_linsolver_factor(ls, a), CM_OK);
        CHECK_INT(cm_linsolver_solve(ls, b, x), CM_OK);
        double err = 0;
        for (int i = 0; i < n; i++) err = fmax(err, fabs(x[i] - xs[i]));
        CHECK_ABS(err, 0.0, 1e-9);
    }
    CHECK_INT(cm_sparse_add(a, 0, 5, 1.0), CM_ERR_INTERNAL);
    /* singular matrix: a zero row and column -> recoverable failure, not NaN */
    cm_sparse_zero(a);
    for (int i = 1; i < n; i++) cm_sparse_add(a, i, i, 1.0);
    int rc = cm_linsolver_factor(ls, a);
    if (rc == CM_OK) rc = cm_linsolver_solve(ls, b, x);
    CHECK_INT(rc, CM_NOT_CONVERGED);
    cm_linsolver_free(ls);
    cm_sparse_free(a);
    free(r); free(c); free(xs); free(b); free(x);
}

TEST(sparse_klu_solves_and_refactors) { solve_kind(CM_LS_KLU); }
TEST(sparse_umfpack_solves_and_refactors) { solve_kind(CM_LS_UMFPACK); }
TEST(sparse_ilu_gmres_solves_and_refactors) { solve_kind(CM_LS_ILU_GMRES); }

/* Pseudo-random numbers in [0, 1) (deterministic). */
static double urand(unsigned *st)
{
    *st = *st * 1664525u + 1013904223u;
    return (*st >> 8) / 16777216.0;
}

/*
 * A flowsim-like 2D system: nx x ny nodes, 3 unknowns a node (p, s, T; unknown 3*node+eq),
 * 5-point block stencil: pressure diffusion with a heterogeneous transmissibility (2
 * decades), upwind advection of s and T, conduction of T, accumulation and coupling
 * terms inside the blocks, all O(1) in reduced units; then physical units: rows scaled by
 * (1, 1, 1e6) (kg, kg, J) and unknowns by (1e7, 1, 300) (Pa, -, K), A = R A_1 D^-1 with
 * x = D x_1.
 */
static cm_sparse *flow_like(int nx, int ny, double cp)
{
    int n = nx * ny, q = 3;
    long cap = (long)n * 5 * q * q, np = 0;
    int *r = malloc(sizeof(int) * (size_t)cap), *c = malloc(sizeof(int) * (size_t)cap);
    static const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            for (int d = -1; d < 4; d++) {
                int ii = d < 0 ? i : i + di[d], jj = d < 0 ? j : j + dj[d];
                if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) continue;
                for (int a = 0; a < q; a++)
                    for (int b = 0; b < q; b++) { r[np] = q * (j * nx + i) + a; c[np] = q * (jj * nx + ii) + b; np++; }
            }
    cm_sparse *A = NULL;
    CHECK_INT(cm_sparse_create(n * q, np, r, c, &A), CM_OK);
    free(r); free(c);
    double *k = malloc(sizeof(double) * (size_t)n);
    unsigned st = 12345;
    for (int e = 0; e < n; e++) k[e] = pow(10.0, -2.0 * urand(&st));
    const double vx = 1.0, vy = 0.5, rsc[3] = {1, 1, 1e6}, csc[3] = {1e7, 1, 300};
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int e = j * nx + i, P = q * e, S = P + 1, T = P + 2;
            cm_sparse_add(A, P, P, cp); cm_sparse_add(A, P, S, 0.5 * cp); cm_sparse_add(A, P, T, 0.1 * cp);
            cm_sparse_add(A, S, S, 0.2); cm_sparse_add(A, S, P, 0.05 * cp);
            cm_sparse_add(A, T, T, 1.0); cm_sparse_add(A, T, S, -0.2); cm_sparse_add(A, T, P, 0.01);
            for (int d = 0; d < 4; d++) {
                int ii = i + di[d], jj = j + dj[d];
                if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) continue;
                int f = jj * nx + ii, Pf = q * f, Sf = Pf + 1, Tf = Pf + 2;
                double tr = 2 * k[e] * k[f] / (k[e] + k[f]);
                double vn = di[d] * vx + dj[d] * vy; /* outward velocity */
                double out = vn > 0 ? vn : 0, in = vn < 0 ? -vn : 0;
                cm_sparse_add(A, P, P, tr); cm_sparse_add(A, P, Pf, -tr);
                cm_sparse_add(A, S, S, out); cm_sparse_add(A, S, Sf, -in);
                cm_sparse_add(A, S, P, 0.3 * tr); cm_sparse_add(A, S, Pf, -0.3 * tr);
                cm_sparse_add(A, T, T, 0.5 + out); cm_sparse_add(A, T, Tf, -0.5 - in);
                cm_sparse_add(A, T, P, 0.2 * tr); cm_sparse_add(A, T, Pf, -0.2 * tr);
            }
        }
    free(k);
    /* physical units: row and column scales */
    const int *cp_ = cm_sparse_colptr(A), *ri = cm_sparse_rowind(A);
    double *v = cm_sparse_values(A);
    for (int col = 0; col < n * q; col++)
        for (int s = cp_[col]; s < cp_[col + 1]; s++) v[s] *= rsc[ri[s] % q] / csc[col % q];
    return A;
}

static const double flow_like_xscale[3] = {1e7, 1, 300};

/* max over the 3 kinds of unknown of max|x - xs| / max|xs| */
static double block_err(const double *x, const double *xs, int n)
{
    double e[3] = {0}, m[3] = {0}, worst = 0;
    for (int i = 0; i < n; i++) { e[i % 3] = fmax(e[i % 3], fabs(x[i] - xs[i])); m[i % 3] = fmax(m[i % 3], fabs(xs[i])); }
    for (int a = 0; a < 3; a++) worst = fmax(worst, e[a] / m[a]);
    return worst;
}

static void flow_like_rhs(cm_sparse *A, double *xs, double *b)
{
    int n = cm_sparse_n(A);
    for (int i = 0; i < n; i++) {
        int node = i / 3, a = i % 3;
        xs[i] = flow_like_xscale[a] * (1 + 0.5 * sin(0.37 * node + a) + 0.3 * cos(0.11 * node * (a + 1)));
    }
    cm_sparse_matvec(A, xs, b);
}

TEST(sparse_ilu_gmres_block_flow_like)
{
    cm_sparse *A = flow_like(40, 40, 1e-3);
    int n = cm_sparse_n(A);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    flow_like_rhs(A, xs, b);
    for (int nb = 1; nb <= 3; nb += 2) {
        cm_linsolver *ls = NULL;
        CHECK_INT(cm_linsolver_create(CM_LS_ILU_GMRES, A, &ls), CM_OK);
        CHECK_INT(cm_linsolver_set_block(ls, nb), CM_OK);
        for (int pass = 0; pass < 2; pass++) {
            /* pass 0: default rtol 1e-10; pass 1: refactor (same values), rtol 1e-12 */
            if (pass == 1) CHECK_INT(cm_linsolver_set_iter(ls, 1e-12, 0, 0), CM_OK);
            CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
            int rc = cm_linsolver_solve(ls, b, x);
            CHECK_MSG(rc == CM_OK, "nb %d: %s", nb, cm_error_msg());
            int it; double res; long pert;
            cm_linsolver_stats(ls, &it, &res, &pert);
            double err = block_err(x, xs, n);
            t_info("block size %d, rtol %g: %d iterations, relative residual %.2e, relative error %.2e",
                   nb, pass ? 1e-12 : 1e-10, it, res, err);
            CHECK(res <= (pass ? 1e-12 : 1e-10));
            CHECK(it > 1 && it < 400);
            CHECK_INT(pert, 0);
            CHECK_ABS(err, 0.0, pass ? 1e-8 : 1e-6);
        }
        cm_linsolver_free(ls);
    }
    /* the direct backends agree, and ignore the iterative settings */
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
    CHECK_INT(cm_linsolver_set_iter(ls, 1e-6, 5, 10), CM_OK);
    CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
    CHECK_INT(cm_linsolver_solve(ls, b, x), CM_OK);
    CHECK_ABS(block_err(x, xs, n), 0.0, 1e-8);
    CHECK_INT(cm_linsolver_set_block(ls, 7), CM_ERR_INTERNAL); /* 7 does not divide 4800 */
    cm_linsolver_free(ls);
    cm_sparse_free(A);
    free(xs); free(b); free(x);
}

TEST(sparse_ilu_gmres_not_converged_is_finite)
{
    cm_sparse *A = flow_like(40, 40, 1e-3);
    int n = cm_sparse_n(A);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    flow_like_rhs(A, xs, b);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_ILU_GMRES, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_set_iter(ls, 0, 2, 0), CM_OK);
    CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
    cm_error_clear();
    CHECK_INT(cm_linsolver_solve(ls, b, b), CM_NOT_CONVERGED); /* x aliases b */
    CHECK_HAS(cm_error_msg(), "relative residual");
    int it; double res;
    cm_linsolver_stats(ls, &it, &res, NULL);
    CHECK_INT(it, 2);
    CHECK(isfinite(res) && res > 1e-10 && res < 1);
    for (int i = 0; i < n; i++) CHECK(isfinite(b[i]));
    /* more iterations then succeed with the same factorisation */
    flow_like_rhs(A, xs, b);
    CHECK_INT(cm_linsolver_set_iter(ls, 1e-9, 2000, 50), CM_OK);
    CHECK_INT(cm_linsolver_solve(ls, b, x), CM_OK);
    CHECK_INT(cm_linsolver_set_iter(ls, 2.0, 0, 0), CM_ERR_INTERNAL);
    cm_linsolver_free(ls);
    cm_sparse_free(A);
    free(xs); free(b); free(x);
}

/* Zero diagonal: point ILU(0) perturbs the pivot and GMRES still converges; the 2 x 2
 * block ILU is exact. */
TEST(sparse_ilu_gmres_zero_pivot)
{
    int n = 40;
    int *r = malloc(sizeof(int) * 4 * n), *c = malloc(sizeof(int) * 4 * n);
    long np = 0;
    for (int i = 0; i < n; i += 2) {
        r[np] = i; c[np] = i + 1; np++;
        r[np] = i + 1; c[np] = i; np++;
        if (i + 2 < n) { r[np] = i; c[np] = i + 2; np++; r[np] = i + 2; c[np] = i + 1; np++; }
    }
    cm_sparse *a = NULL;
    CHECK_INT(cm_sparse_create(n, np, r, c, &a), CM_OK);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    for (int i = 0; i < n; i += 2) {
        cm_sparse_add(a, i, i + 1, 2.0);
        cm_sparse_add(a, i + 1, i, -3.0);
        if (i + 2 < n) { cm_sparse_add(a, i, i + 2, 0.5); cm_sparse_add(a, i + 2, i + 1, 0.25); }
    }
    for (int i = 0; i < n; i++) xs[i] = cos(0.3 * i);
    cm_sparse_matvec(a, xs, b);
    for (int nb = 1; nb <= 2; nb++) {
        cm_linsolver *ls = NULL;
        CHECK_INT(cm_linsolver_create(CM_LS_ILU_GMRES, a, &ls), CM_OK);
        CHECK_INT(cm_linsolver_set_block(ls, nb), CM_OK);
        CHECK_INT(cm_linsolver_factor(ls, a), CM_OK);
        int rc = cm_linsolver_solve(ls, b, x);
        CHECK_MSG(rc == CM_OK, "nb %d: %s", nb, cm_error_msg());
        int it; long pert;
        cm_linsolver_stats(ls, &it, NULL, &pert);
        t_info("block size %d: %d iterations, %ld perturbed pivots", nb, it, pert);
        CHECK(nb == 1 ? pert > 0 : pert == 0);
        double err = 0;
        for (int i = 0; i < n; i++) err = fmax(err, fabs(x[i] - xs[i]));
        CHECK_ABS(err, 0.0, 1e-9);
        cm_linsolver_free(ls);
    }
    cm_sparse_free(a);
    free(r); free(c); free(xs); free(b); free(x);
}

TEST(sparse_cpr_amg_solves_and_refactors) { solve_kind(CM_LS_CPR_AMG); }

/* CPR-AMG on the flow-like block systems against the direct solve: same solution, fewer
 * iterations than ILU-GMRES, and nearly as many on a 9x larger mesh. */
static int cpr_flow_like(int nx, double cp, const int *pidx_mode, int *ilu_iters)
{
    cm_sparse *A = flow_like(nx, nx, cp);
    int n = cm_sparse_n(A), nbr = n / 3;
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n);
    flow_like_rhs(A, xs, b);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
    CHECK_INT(cm_linsolver_solve(ls, b, xd), CM_OK);
    cm_linsolver_free(ls);
    int it = 0, iti = 0;
    for (int kind = 0; kind < 2; kind++) {
        CHECK_INT(cm_linsolver_create(kind ? CM_LS_CPR_AMG : CM_LS_ILU_GMRES, A, &ls), CM_OK);
        CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
        int *idx = malloc(sizeof(int) * nbr);
        double *dp = malloc(sizeof(double) * nbr);
        for (int i = 0; i < nbr; i++) {
            /* mode 1: every 7th block without pressure (-1), every 5th with the pressure
             * standing on column 2 with dP/dx 1e7 / 300 (an equilibrium-like stand-in) */
            idx[i] = pidx_mode ? (i % 7 == 0 ? -1 : i % 5 == 0 ? 2 : 0) : 0;
            dp[i] = idx[i] == 2 ? 1e7 / 300 : 1;
        }
        CHECK_INT(cm_linsolver_set_pressure_index(ls, pidx_mode ? idx : NULL, pidx_mode ? dp : NULL), CM_OK);
        free(idx); free(dp);
        for (int pass = 0; pass < 2; pass++) { /* refactor with the same values */
            CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
            int rc = cm_linsolver_solve(ls, b, x);
            CHECK_MSG(rc == CM_OK, "%s", cm_error_msg());
        }
        double res;
        cm_linsolver_stats(ls, kind ? &it : &iti, &res, NULL);
        double err = block_err(x, xd, n), errx = block_err(x, xs, n);
        t_info("%dx%d, cp %g, %s%s: %d iterations, relative residual %.2e, difference to KLU %.2e "
               "(to the exact %.2e)", nx, nx, cp, kind ? "CPR-AMG" : "ILU-GMRES", pidx_mode ? " (mixed index)" : "",
               kind ? it : iti, res, err, errx);
        CHECK(res <= 1e-10);
        CHECK_ABS(err, 0.0, 1e-6);
        cm_linsolver_free(ls);
    }
    cm_sparse_free(A);
    free(xs); free(b); free(x); free(xd);
    if (ilu_iters) *ilu_iters = iti;
    return it;
}

TEST(sparse_cpr_amg_block_flow_like)
{
    int i1, i2;
    int c1 = cpr_flow_like(40, 1e-3, NULL, &i1), c2 = cpr_flow_like(120, 1e-3, NULL, &i2);
    CHECK_MSG(c1 < i1 && c2 < i2 / 2, "CPR %d, %d iterations against ILU %d, %d", c1, c2, i1, i2);
    CHECK_MSG(c2 <= 2 * c1 + 5, "CPR iterations %d -> %d on a 9x larger mesh", c1, c2);
    static const int mixed = 1;
    int c3 = cpr_flow_like(60, 1e-3, &mixed, NULL);
    CHECK(c3 > 0);
}

TEST(sparse_cpr_amg_failure_and_bad_input)
{
    cm_sparse *A = flow_like(30, 30, 1e-3);
    int n = cm_sparse_n(A), nbr = n / 3;
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n);
    flow_like_rhs(A, xs, b);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_solve(ls, b, b), CM_ERR_INTERNAL); /* before factorisation */
    CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
    int *idx = malloc(sizeof(int) * nbr);
    for (int i = 0; i < nbr; i++) idx[i] = 0;
    idx[nbr / 2] = 3;
    CHECK_INT(cm_linsolver_set_pressure_index(ls, idx, NULL), CM_ERR_INTERNAL);
    idx[nbr / 2] = -1;
    CHECK_INT(cm_linsolver_set_pressure_index(ls, idx, NULL), CM_OK);
    /* two iterations are not enough (nor for the ILU retry): recoverable, finite, said */
    CHECK_INT(cm_linsolver_set_iter(ls, 0, 2, 0), CM_OK);
    CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
    cm_error_clear();
    CHECK_INT(cm_linsolver_solve(ls, b, b), CM_NOT_CONVERGED);
    CHECK_HAS(cm_error_msg(), "CPR-AMG");
    for (int i = 0; i < n; i++) CHECK(isfinite(b[i]));
    /* a non-finite entry fails the factorisation recoverably */
    cm_sparse_values(A)[5] = NAN;
    CHECK_INT(cm_linsolver_factor(ls, A), CM_NOT_CONVERGED);
    cm_linsolver_free(ls);
    cm_sparse_free(A);
    free(idx); free(xs); free(b);
}

/* The fallback between the two preconditioners (sparse.h: a stopped attempt, then the
 * ILU-first solves after a CPR failure, whose factorisations defer the pressure set-up to
 * the solve that needs it): every path returns KLU's solution, on values that change
 * between the factorisations (so a stale pressure stage would show), and a solve that
 * neither preconditioner finishes is refused, finite and named. */
TEST(sparse_cpr_fallback_paths_match_klu)
{
    cm_sparse *A = flow_like(40, 40, 1e-3);
    const int n = cm_sparse_n(A);
    const long nnz = cm_sparse_nnz(A);
    double *v0 = malloc(sizeof(double) * (size_t)nnz);
    memcpy(v0, cm_sparse_values(A), sizeof(double) * (size_t)nnz);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n);
    cm_linsolver *ls = NULL, *kl = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kl), CM_OK);
    CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
    /* 1: two iterations finish neither: CM_NOT_CONVERGED naming both, x finite; the next
     * solves try ILU-GMRES first */
    flow_like_rhs(A, xs, b);
    CHECK_INT(cm_linsolver_set_iter(ls, 0, 2, 0), CM_OK);
    CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
    cm_error_clear();
    CHECK_INT(cm_linsolver_solve(ls, b, x), CM_NOT_CONVERGED);
    CHECK_HAS(cm_error_msg(), "CPR-AMG");
    CHECK_HAS(cm_error_msg(), "ILU alone");
    for (int i = 0; i < n; i++) CHECK(isfinite(x[i]));
    /* 2..5: values scaled per pass (accumulation-like diagonal blocks grow); each pass
     * first fails a CPR-first solve, then solves ILU-first with a budget of 40 (ILU-GMRES
     * alone needs ~90 here: it stops, and the solve builds the pressure stage it falls
     * back to) or 1000 (ILU-first converges) */
    static const int budget[4] = {40, 1000, 40, 1000};
    for (int pass = 0; pass < 4; pass++) {
        double *v = cm_sparse_values(A);
        const int *cp = cm_sparse_colptr(A), *ri = cm_sparse_rowind(A);
        for (int c = 0; c < n; c++)
            for (int k = cp[c]; k < cp[c + 1]; k++)
                v[k] = v0[k] * (ri[k] / 3 == c / 3 ? 1 + 0.5 * pass : 1.0);
        flow_like_rhs(A, xs, b);
        CHECK_INT(cm_linsolver_factor(kl, A), CM_OK);
        CHECK_INT(cm_linsolver_solve(kl, b, xd), CM_OK);
        /* a failed CPR-first solve puts the next one ILU-first */
        CHECK_INT(cm_linsolver_set_iter(ls, 0, 2, 0), CM_OK);
        CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
        CHECK_INT(cm_linsolver_solve(ls, b, x), CM_NOT_CONVERGED);
        CHECK_INT(cm_linsolver_set_iter(ls, 1e-10, budget[pass], 0), CM_OK);
        CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
        int rc = cm_linsolver_solve(ls, b, x);
        CHECK_MSG(rc == CM_OK, "pass %d: %s", pass, cm_error_msg());
        double res = 1;
        int it = 0;
        cm_linsolver_stats(ls, &it, &res, NULL);
        double err = block_err(x, xd, n);
        t_info("pass %d, budget %d: %d iterations, relative residual %.2e, difference to KLU %.2e",
               pass, budget[pass], it, res, err);
        CHECK(res <= 1e-10);
        CHECK_ABS(err, 0.0, 1e-6);
    }
    cm_linsolver_free(ls);
    cm_linsolver_free(kl);
    cm_sparse_free(A);
    free(v0); free(xs); free(b); free(x); free(xd);
}

/* The AMG hierarchy kept across factorisations (cm_linsolver_set_pressure_reuse): the
 * values change between them as a Newton loop's do (diagonal blocks x 1.5, 2, 2.5, 3); a
 * solve on a stale hierarchy must still meet the tolerance and match KLU; a negative
 * count is refused. */
TEST(sparse_cpr_amg_reuse_matches_klu)
{
    cm_sparse *A = flow_like(40, 40, 1e-3);
    const int n = cm_sparse_n(A);
    const long nnz = cm_sparse_nnz(A);
    double *v0 = malloc(sizeof(double) * (size_t)nnz);
    memcpy(v0, cm_sparse_values(A), sizeof(double) * (size_t)nnz);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n);
    cm_linsolver *ls = NULL, *kl = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kl), CM_OK);
    CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
    CHECK_INT(cm_linsolver_set_pressure_solver(ls, CM_CPR_P_AMG), CM_OK);
    cm_error_clear();
    CHECK_INT(cm_linsolver_set_pressure_reuse(ls, -1), CM_ERR_INTERNAL);
    CHECK_INT(cm_linsolver_set_pressure_reuse(ls, 3), CM_OK);
    for (int pass = 0; pass < 5; pass++) {
        double *v = cm_sparse_values(A);
        const int *cp = cm_sparse_colptr(A), *ri = cm_sparse_rowind(A);
        for (int c = 0; c < n; c++)
            for (int k = cp[c]; k < cp[c + 1]; k++)
                v[k] = v0[k] * (ri[k] / 3 == c / 3 ? 1 + 0.5 * pass : 1.0);
        flow_like_rhs(A, xs, b);
        CHECK_INT(cm_linsolver_factor(kl, A), CM_OK);
        CHECK_INT(cm_linsolver_solve(kl, b, xd), CM_OK);
        CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
        int rc = cm_linsolver_solve(ls, b, x);
        CHECK_MSG(rc == CM_OK, "pass %d: %s", pass, cm_error_msg());
        double res = 1;
        int it = 0;
        cm_linsolver_stats(ls, &it, &res, NULL);
        double err = block_err(x, xd, n);
        t_info("pass %d: %d iterations, relative residual %.2e, difference to KLU %.2e", pass, it, res, err);
        CHECK(res <= 1e-10);
        CHECK_ABS(err, 0.0, 1e-6);
    }
    cm_linsolver_free(ls);
    cm_linsolver_free(kl);
    cm_sparse_free(A);
    free(v0); free(xs); free(b); free(x); free(xd);
}

/*
 * A graded r-z system like flowsim's Jacobians of cases/bench-rz-2400.ini: nr rings, the
 * first 0.1 m out from r = 0.1 m, widths growing by g, nz layers of 1 m; q unknowns a cell
 * (q = 3: p, s, T as in flow_like; q = 1: p alone). Transmissibilities of rings (radial
 * 2 pi r dz / distance, vertical pi (r2^2 - r1^2) / dz) span ~5 decades and flip their
 * anisotropy from radial near the axis to vertical far out; accumulation ~ the ring
 * volume times cp; the innermost ring of every layer carries a well term PI = 10 on p;
 * flow towards the well upwinds s and T (half the transmissibility), whose rows also see
 * the pressure difference. Physical units as flow_like.
 */
static cm_sparse *rz_like(int nr, int nz, double g, int q, double cp)
{
    int n = nr * nz;
    long cap = (long)n * 5 * q * q, np = 0;
    int *r = malloc(sizeof(int) * (size_t)cap), *c = malloc(sizeof(int) * (size_t)cap);
    static const int di[4] = {-1, 1, 0, 0}, dk[4] = {0, 0, -1, 1};
    for (int k = 0; k < nz; k++)
        for (int i = 0; i < nr; i++)
            for (int d = -1; d < 4; d++) {
                int ii = d < 0 ? i : i + di[d], kk = d < 0 ? k : k + dk[d];
                if (ii < 0 || ii >= nr || kk < 0 || kk >= nz) continue;
                for (int a = 0; a < q; a++)
                    for (int b = 0; b < q; b++) { r[np] = q * (k * nr + i) + a; c[np] = q * (kk * nr + ii) + b; np++; }
            }
    cm_sparse *A = NULL;
    CHECK_INT(cm_sparse_create(n * q, np, r, c, &A), CM_OK);
    free(r); free(c);
    double *re = malloc(sizeof(double) * (size_t)(nr + 1));
    re[0] = 0.1;
    for (int i = 0; i < nr; i++) re[i + 1] = re[i] + 0.1 * pow(g, i);
    const double pi = 3.14159265358979;
    for (int k = 0; k < nz; k++)
        for (int i = 0; i < nr; i++) {
            int e = k * nr + i, P = q * e, S = P + 1, T = P + 2;
            double vol = pi * (re[i + 1] * re[i + 1] - re[i] * re[i]), acc = cp * vol;
            cm_sparse_add(A, P, P, acc + (i == 0 ? 10.0 : 0.0));
            if (q == 3) {
                cm_sparse_add(A, P, S, 0.5 * acc); cm_sparse_add(A, P, T, 0.1 * acc);
                cm_sparse_add(A, S, S, 0.2 * vol); cm_sparse_add(A, S, P, 0.05 * acc);
                cm_sparse_add(A, T, T, vol); cm_sparse_add(A, T, S, -0.2 * vol); cm_sparse_add(A, T, P, 0.01 * vol);
            }
            for (int d = 0; d < 4; d++) {
                int ii = i + di[d], kk = k + dk[d];
                if (ii < 0 || ii >= nr || kk < 0 || kk >= nz) continue;
                int f = kk * nr + ii, Pf = q * f, Sf = Pf + 1, Tf = Pf + 2;
                double tr = d < 2 ? 2 * pi * re[d == 0 ? i : i + 1] / (0.5 * (re[i + 1] - re[i]) + 0.5 * (re[ii + 1] - re[ii]))
                                  : vol;
                cm_sparse_add(A, P, P, tr); cm_sparse_add(A, P, Pf, -tr);
                if (q == 3) {
                    /* flow towards the axis: the outer neighbour is upstream */
                    double in = d == 1 ? 0.5 * tr : 0, out = d == 0 ? 0.5 * tr : 0;
                    cm_sparse_add(A, S, S, out); cm_sparse_add(A, S, Sf, -in);
                    cm_sparse_add(A, S, P, 0.1 * tr); cm_sparse_add(A, S, Pf, -0.1 * tr);
                    cm_sparse_add(A, T, T, 0.5 * tr + out); cm_sparse_add(A, T, Tf, -0.5 * tr - in);
                    cm_sparse_add(A, T, P, 0.2 * tr); cm_sparse_add(A, T, Pf, -0.2 * tr);
                }
            }
        }
    free(re);
    if (q == 3) {
        const double rsc[3] = {1, 1, 1e6}, csc[3] = {1e7, 1, 300};
        const int *cp_ = cm_sparse_colptr(A), *ri = cm_sparse_rowind(A);
        double *v = cm_sparse_values(A);
        for (int col = 0; col < n * q; col++)
            for (int s = cp_[col]; s < cp_[col + 1]; s++) v[s] *= rsc[ri[s] % q] / csc[col % q];
    }
    return A;
}

/* The direct (LU) CPR pressure stage on graded r-z systems, against KLU's solution of the
 * same system. Tolerance: GMRES stops at a scaled relative residual <= 1e-12 (set below),
 * and the relative error of an iterate is at most cond(A_s) times that: the differences
 * seen are 1e-13 (one unknown) and 2-5e-8 (three, i.e. cond(A_s) up to ~5e4), so 1e-6
 * relative per kind of unknown (block_err) holds with a margin of 20 for any stage that
 * converged, and fails for one that stopped early or on a wrong operator. What only the LU
 * stage does is checked with one unknown a cell: it then solves exactly. */
TEST(sparse_cpr_lu_graded_rz)
{
    static const cm_cpr_pressure stage[3] = {CM_CPR_P_AMG, CM_CPR_P_LU, CM_CPR_P_AUTO};
    static const char *const sname[3] = {"AMG", "LU", "auto"};
    for (int q = 1; q <= 3; q += 2) {
        cm_sparse *A = rz_like(60, 40, 1.12, q, 1e-3);
        int n = cm_sparse_n(A), nbr = n / q;
        double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
        double *xd = malloc(sizeof(double) * n);
        int *idx = malloc(sizeof(int) * nbr);
        double *dp = malloc(sizeof(double) * nbr);
        cm_linsolver *ls[3] = {NULL, NULL, NULL}, *kd = NULL;
        CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kd), CM_OK);
        for (int s = 0; s < 3; s++) {
            CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls[s]), CM_OK);
            CHECK_INT(cm_linsolver_set_block(ls[s], q), CM_OK);
            CHECK_INT(cm_linsolver_set_pressure_solver(ls[s], stage[s]), CM_OK);
            CHECK_INT(cm_linsolver_set_iter(ls[s], 1e-12, 0, 0), CM_OK);
        }
        for (int pass = 0; pass < 2; pass++) {
            for (int i = 0; i < nbr; i++) {
                /* pass 1, q = 3: as in flowsim, some blocks without a pressure (QuP: an
                 * identity row of the pressure matrix) and some with the temperature
                 * standing for it (AGH, dP_eq/dT); else p everywhere */
                idx[i] = q == 3 && pass == 1 ? (i % 11 == 0 ? -1 : i % 7 == 0 ? 2 : 0) : 0;
                dp[i] = idx[i] == 2 ? 1e7 / 300 : 1;
            }
            for (int s = 0; s < 3; s++) CHECK_INT(cm_linsolver_set_pressure_index(ls[s], idx, dp), CM_OK);
            /* pass 1: new values on the same pattern (the refactorisation path) */
            if (pass == 1) {
                cm_sparse *A2 = rz_like(60, 40, 1.12, q, 3e-3);
                CHECK_INT(cm_sparse_nnz(A2), cm_sparse_nnz(A));
                memcpy(cm_sparse_values(A), cm_sparse_values(A2), sizeof(double) * (size_t)cm_sparse_nnz(A));
                cm_sparse_free(A2);
            }
            for (int i = 0; i < n; i++) {
                int node = i / q, a = i % q;
                xs[i] = flow_like_xscale[q == 3 ? a : 0] * (1 + 0.5 * sin(0.37 * node + a + pass));
            }
            cm_sparse_matvec(A, xs, b);
            CHECK_INT(cm_linsolver_factor(kd, A), CM_OK);
            CHECK_INT(cm_linsolver_solve(kd, b, xd), CM_OK);
            for (int s = 0; s < 3; s++) {
                CHECK_INT(cm_linsolver_factor(ls[s], A), CM_OK);
                int rc = cm_linsolver_solve(ls[s], b, x);
                CHECK_MSG(rc == CM_OK, "%s: %s", sname[s], cm_error_msg());
                int it;
                double res;
                cm_linsolver_stats(ls[s], &it, &res, NULL);
                double err = q == 3 ? block_err(x, xd, n) : 0;
                if (q == 1) {
                    double m = 0;
                    for (int i = 0; i < n; i++) { err = fmax(err, fabs(x[i] - xd[i])); m = fmax(m, fabs(xd[i])); }
                    err /= m;
                }
                t_info("q = %d, pass %d, pressure stage %s: %d iterations, relative residual %.2e, "
                       "difference to KLU %.2e", q, pass, sname[s], it, res, err);
                CHECK(res <= 1e-12);
                CHECK_ABS(err, 0.0, 1e-6);
                /* one unknown a cell: the stage is the whole system, so the LU stage is an
                 * exact preconditioner: GMRES is done after one iteration (two allow for
                 * rounding), which an AMG V-cycle is not on this mesh */
                if (q == 1 && s > 0) CHECK_MSG(it <= 2, "%s: %d iterations", sname[s], it);
            }
        }
        for (int s = 0; s < 3; s++) cm_linsolver_free(ls[s]);
        cm_linsolver_free(kd);
        cm_sparse_free(A);
        free(xs); free(b); free(x); free(xd); free(idx); free(dp);
    }
    /* a bad pressure-stage value is refused */
    cm_sparse *A = rz_like(4, 3, 1.12, 1, 1e-3);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_set_pressure_solver(ls, (cm_cpr_pressure)7), CM_ERR_INTERNAL);
    cm_linsolver_free(ls);
    cm_sparse_free(A);
}

/* True-IMPES decoupling weights (cm_linsolver_set_pressure_weights) on the graded r-z
 * systems of rz_like, whose fluxes are conservative (a connection's derivatives cancel in
 * the block column sums, so those sums are the accumulation blocks the weights invert),
 * against KLU's solution of the same system, for every pressure stage. Tolerance as in
 * sparse_cpr_lu_graded_rz (GMRES to a scaled residual 1e-12, cond(A_s) up to ~5e4: 1e-6
 * per kind of unknown). Pass 1 mixes blocks without a pressure and blocks whose
 * temperature stands for it; pass 2 has no accumulation in the pressure rows (cp = 0)
 * outside the well cells, so those blocks' column sums are singular and must keep the
 * quasi-IMPES weights: a wrong (non-finite) weight fails the solve or the comparison.
 * Without accumulation the pressure rows are a pure graded Laplacian (cond(A_s) ~1e7 here:
 * 3.6e-6 seen at a residual of 7e-13), so pass 2 allows 1e-4 (cond up to 1e8). */
TEST(sparse_cpr_true_impes_matches_klu)
{
    static const cm_cpr_pressure stage[3] = {CM_CPR_P_AMG, CM_CPR_P_LU, CM_CPR_P_AUTO};
    static const char *const sname[3] = {"AMG", "LU", "auto"};
    static const double cpass[3] = {1e-3, 3e-3, 0};
    const int q = 3;
    cm_sparse *A = rz_like(60, 40, 1.12, q, cpass[0]);
    int n = cm_sparse_n(A), nbr = n / q;
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n), *dp = malloc(sizeof(double) * nbr);
    int *idx = malloc(sizeof(int) * nbr);
    cm_linsolver *ls[3] = {NULL, NULL, NULL}, *kd = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kd), CM_OK);
    for (int s = 0; s < 3; s++) {
        CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls[s]), CM_OK);
        CHECK_INT(cm_linsolver_set_block(ls[s], q), CM_OK);
        CHECK_INT(cm_linsolver_set_pressure_solver(ls[s], stage[s]), CM_OK);
        CHECK_INT(cm_linsolver_set_pressure_weights(ls[s], CM_CPR_W_TRUE), CM_OK);
        CHECK_INT(cm_linsolver_set_iter(ls[s], 1e-12, 0, 0), CM_OK);
    }
    for (int pass = 0; pass < 3; pass++) {
        for (int i = 0; i < nbr; i++) {
            idx[i] = pass == 1 ? (i % 11 == 0 ? -1 : i % 7 == 0 ? 2 : 0) : 0;
            dp[i] = idx[i] == 2 ? 1e7 / 300 : 1;
        }
        for (int s = 0; s < 3; s++) CHECK_INT(cm_linsolver_set_pressure_index(ls[s], idx, dp), CM_OK);
        if (pass > 0) {
            cm_sparse *A2 = rz_like(60, 40, 1.12, q, cpass[pass]);
            CHECK_INT(cm_sparse_nnz(A2), cm_sparse_nnz(A));
            memcpy(cm_sparse_values(A), cm_sparse_values(A2), sizeof(double) * (size_t)cm_sparse_nnz(A));
            cm_sparse_free(A2);
        }
        for (int i = 0; i < n; i++) xs[i] = flow_like_xscale[i % q] * (1 + 0.5 * sin(0.37 * (i / q) + i % q + pass));
        cm_sparse_matvec(A, xs, b);
        CHECK_INT(cm_linsolver_factor(kd, A), CM_OK);
        CHECK_INT(cm_linsolver_solve(kd, b, xd), CM_OK);
        for (int s = 0; s < 3; s++) {
            CHECK_INT(cm_linsolver_factor(ls[s], A), CM_OK);
            int rc = cm_linsolver_solve(ls[s], b, x);
            CHECK_MSG(rc == CM_OK, "%s: %s", sname[s], cm_error_msg());
            int it;
            double res;
            cm_linsolver_stats(ls[s], &it, &res, NULL);
            double err = block_err(x, xd, n);
            t_info("true-IMPES, pass %d, pressure stage %s: %d iterations, relative residual %.2e, "
                   "difference to KLU %.2e", pass, sname[s], it, res, err);
            CHECK(res <= 1e-12);
            CHECK_ABS(err, 0.0, pass == 2 ? 1e-4 : 1e-6);
        }
    }
    long solves = 0, its = 0;
    cm_linsolver_totals(ls[0], &solves, &its);
    CHECK_INT(solves, 3);
    for (int s = 0; s < 3; s++) cm_linsolver_free(ls[s]);
    cm_linsolver_free(kd);
    /* a bad weights value is refused */
    CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &kd), CM_OK);
    CHECK_INT(cm_linsolver_set_pressure_weights(kd, (cm_cpr_weights)5), CM_ERR_INTERNAL);
    cm_linsolver_free(kd);
    cm_sparse_free(A);
    free(xs); free(b); free(x); free(xd); free(idx); free(dp);
}

/* The V-cycle's sweeps (cm_linsolver_set_pressure_sweeps) change the preconditioner only:
 * with 1, 2 and 4 sweeps the GMRES solution on the graded r-z system equals KLU's to the
 * level the 1e-12 residual allows there (the true-IMPES test's bound, 1e-6 relative), and a
 * count outside [1, 8] is refused. Restart 8 (the solves take 16-17 iterations) puts the
 * fused Gram-Schmidt sweeps (axpy_dot) through restarts too. */
TEST(sparse_cpr_amg_sweeps_match_klu)
{
    const int q = 3;
    cm_sparse *A = rz_like(60, 40, 1.12, q, 1e-3);
    int n = cm_sparse_n(A);
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n);
    for (int i = 0; i < n; i++) xs[i] = flow_like_xscale[i % q] * (1 + 0.5 * sin(0.37 * (i / q) + i % q));
    cm_sparse_matvec(A, xs, b);
    cm_linsolver *kd = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kd), CM_OK);
    CHECK_INT(cm_linsolver_factor(kd, A), CM_OK);
    CHECK_INT(cm_linsolver_solve(kd, b, xd), CM_OK);
    static const int nus[3] = {1, 2, 4};
    for (int k = 0; k < 3; k++) {
        cm_linsolver *ls = NULL;
        CHECK_INT(cm_linsolver_create(CM_LS_CPR_AMG, A, &ls), CM_OK);
        CHECK_INT(cm_linsolver_set_block(ls, q), CM_OK);
        CHECK_INT(cm_linsolver_set_pressure_solver(ls, CM_CPR_P_AMG), CM_OK);
        CHECK_INT(cm_linsolver_set_pressure_weights(ls, CM_CPR_W_TRUE), CM_OK);
        CHECK_INT(cm_linsolver_set_pressure_sweeps(ls, nus[k]), CM_OK);
        CHECK_INT(cm_linsolver_set_iter(ls, 1e-12, 0, 8), CM_OK);
        CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
        int rc = cm_linsolver_solve(ls, b, x);
        CHECK_MSG(rc == CM_OK, "%d sweeps: %s", nus[k], cm_error_msg());
        int it;
        double res;
        cm_linsolver_stats(ls, &it, &res, NULL);
        double err = block_err(x, xd, n);
        t_info("%d sweeps: %d iterations, relative residual %.2e, difference to KLU %.2e", nus[k], it, res, err);
        CHECK(res <= 1e-12);
        CHECK_ABS(err, 0.0, 1e-6);
        CHECK_INT(cm_linsolver_set_pressure_sweeps(ls, 0), CM_ERR_INTERNAL);
        CHECK_INT(cm_linsolver_set_pressure_sweeps(ls, 9), CM_ERR_INTERNAL);
        cm_linsolver_free(ls);
    }
    cm_linsolver_free(kd);
    cm_sparse_free(A);
    free(xs); free(b); free(x); free(xd);
}

/* GMRES(3) on the flow-like system, ILU and CPR (true-IMPES, the flow default): several
 * restart cycles, each updating the iterate from the cycle's kept preconditioned vectors
 * (common/sparse.c ilu_solve, Z; cm_linsolver_set_gmres_keep); then the restart changed to 5
 * (Z sized anew); then GMRES(3) without keeping them (the default path). Oracle: the
 * system's exact solution (flow_like_rhs builds b = A xs), to 1e-6 of each unknown's scale,
 * and the true scaled residual reported below the requested 1e-10. */
/* The flow-like system of nx x nx cells with its exact solution xs and b = A xs, and a solver
 * of the kind on 3x3 blocks with true-IMPES weights (flowsim's settings). */
static cm_linsolver *flow_like_case(cm_ls_kind kind, int nx, cm_sparse **A, double **xs, double **b, double **x)
{
    *A = flow_like(nx, nx, 1e-3);
    const int n = cm_sparse_n(*A);
    *xs = malloc(sizeof(double) * n);
    *b = malloc(sizeof(double) * n);
    *x = malloc(sizeof(double) * n);
    flow_like_rhs(*A, *xs, *b);
    cm_linsolver *ls = NULL;
    CHECK_INT(cm_linsolver_create(kind, *A, &ls), CM_OK);
    CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
    CHECK_INT(cm_linsolver_set_pressure_weights(ls, CM_CPR_W_TRUE), CM_OK);
    return ls;
}

TEST(sparse_gmres_short_restart_matches_exact)
{
    const cm_ls_kind kinds[2] = {CM_LS_ILU_GMRES, CM_LS_CPR_AMG};
    for (int kk = 0; kk < 2; kk++) {
        cm_sparse *A;
        double *xs, *b, *x;
        cm_linsolver *ls = flow_like_case(kinds[kk], 30, &A, &xs, &b, &x);
        const int n = cm_sparse_n(A);
        cm_error_clear();
        CHECK_INT(cm_linsolver_set_gmres_keep(ls, 2), CM_ERR_INTERNAL);
        for (int pass = 0; pass < 3; pass++) {
            const int restart = pass == 1 ? 5 : 3;
            CHECK_INT(cm_linsolver_set_gmres_keep(ls, pass < 2), CM_OK); /* the last pass as by default */
            CHECK_INT(cm_linsolver_set_iter(ls, 1e-10, 2000, restart), CM_OK);
            CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
            int rc = cm_linsolver_solve(ls, b, x);
            CHECK_MSG(rc == CM_OK, "%s restart %d: %s", cm_ls_kind_name(kinds[kk]), restart, cm_error_msg());
            int it = 0;
            double res = 1;
            cm_linsolver_stats(ls, &it, &res, NULL);
            const double err = block_err(x, xs, n);
            t_info("%s, GMRES(%d)%s: %d iterations, relative residual %.2e, error %.2e", cm_ls_kind_name(kinds[kk]), restart,
                   pass < 2 ? " keeping M^-1 v" : "", it, res, err);
            CHECK(it > restart); /* more than one cycle */
            CHECK(res <= 1e-10);
            CHECK_ABS(err, 0.0, 1e-6);
        }
        cm_linsolver_free(ls);
        cm_sparse_free(A);
        free(xs); free(b); free(x);
    }
}

/* A non-finite entry fails the factorisation with its index named (common/sparse.c ilu_scan,
 * which took over cm_linsolver_factor's finite check for the iterative kinds) and leaves the
 * last factorisation as it was: a solve after the failed call still gives the earlier
 * matrix's solution (against its exact solution, 1e-6), as when the check came first. */
TEST(sparse_iterative_nonfinite_entry_keeps_last_factorisation)
{
    const cm_ls_kind kinds[2] = {CM_LS_ILU_GMRES, CM_LS_CPR_AMG};
    for (int kk = 0; kk < 2; kk++)
        for (int bad = 0; bad < 2; bad++) {
            cm_sparse *A;
            double *xs, *b, *x;
            cm_linsolver *ls = flow_like_case(kinds[kk], 12, &A, &xs, &b, &x);
            const int n = cm_sparse_n(A);
            CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
            double *v = cm_sparse_values(A);
            const long k = cm_sparse_nnz(A) / 3;
            const double keep = v[k];
            v[k] = bad ? NAN : INFINITY;
            cm_error_clear();
            CHECK_INT(cm_linsolver_factor(ls, A), CM_NOT_CONVERGED);
            char want[64];
            snprintf(want, sizeof want, "matrix entry %ld is not finite", k);
            CHECK_MSG(strstr(cm_error_msg(), want) != NULL, "message: %s", cm_error_msg());
            v[k] = keep;
            cm_error_clear();
            int rc = cm_linsolver_solve(ls, b, x);
            CHECK_MSG(rc == CM_OK, "%s", cm_error_msg());
            CHECK_ABS(block_err(x, xs, n), 0.0, 1e-6);
            cm_linsolver_free(ls);
            cm_sparse_free(A);
            free(xs); free(b); free(x);
        }
}

/* Factorise and solve; *it and *res from the solve (cm_linsolver_stats); the solve's code. */
static int factor_solve(cm_linsolver *ls, cm_sparse *A, const double *b, double *x, int *it, double *res)
{
    int rc = cm_linsolver_factor(ls, A);
    if (rc == CM_OK) rc = cm_linsolver_solve(ls, b, x);
    cm_linsolver_stats(ls, it, res, NULL);
    return rc;
}

/* A random permutation of 0..n-1 (Fisher-Yates on urand). */
static void rand_perm(int *p, int n, unsigned seed)
{
    unsigned st = seed;
    for (int i = 0; i < n; i++) p[i] = i;
    for (int i = n - 1; i > 0; i--) {
        int j = (int)(urand(&st) * (i + 1));
        if (j > i) j = i;
        int t = p[i]; p[i] = p[j]; p[j] = t;
    }
}

/* Block ILU(k) with its own ordering (cm_linsolver_set_ilu_fill / _order), against exact
 * answers. On 3 x 3 blocks (9 block rows) a fill path has at most 8 rows, so ILU(8) keeps
 * every fill entry in any ordering: it is the complete block LU, the preconditioner is
 * A^-1 and one GMRES iteration reaches the 1e-12 residual (round-off ~1e-15), for the
 * ILU-GMRES and the CPR kinds, natural and permuted; the solution equals KLU's to 1e-10
 * (the scaled system's condition times round-off). ILU(0) is not exact there (the
 * 5-point block pattern fills in), so the same one-iteration solve fails. */
TEST(sparse_ilu_complete_fill_is_exact_lu)
{
    const cm_ls_kind kinds[2] = {CM_LS_ILU_GMRES, CM_LS_CPR_AMG};
    cm_sparse *A = flow_like(3, 3, 1e-3);
    const int n = cm_sparse_n(A), nbr = n / 3;
    double *xs = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
    double *xd = malloc(sizeof(double) * n);
    int perm[9];
    flow_like_rhs(A, xs, b);
    cm_linsolver *kd = NULL;
    CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kd), CM_OK);
    CHECK_INT(cm_linsolver_factor(kd, A), CM_OK);
    CHECK_INT(cm_linsolver_solve(kd, b, xd), CM_OK);
    for (int kk = 0; kk < 2; kk++)
        for (int pass = 0; pass < 3; pass++) {
            cm_linsolver *ls = NULL;
            CHECK_INT(cm_linsolver_create(kinds[kk], A, &ls), CM_OK);
            CHECK_INT(cm_linsolver_set_block(ls, 3), CM_OK);
            CHECK_INT(cm_linsolver_set_pressure_weights(ls, CM_CPR_W_TRUE), CM_OK);
            CHECK_INT(cm_linsolver_set_iter(ls, 1e-12, 1, 1), CM_OK);
            CHECK_INT(cm_linsolver_set_ilu_fill(ls, pass == 2 ? 0 : 8), CM_OK);
            rand_perm(perm, nbr, 77u + (unsigned)pass);
            CHECK_INT(cm_linsolver_set_ilu_order(ls, pass == 0 ? NULL : perm, nbr), CM_OK);
            CHECK_INT(cm_linsolver_factor(ls, A), CM_OK);
            int rc = cm_linsolver_solve(ls, b, x);
            double res = 1;
            int it1 = 0;
            cm_linsolver_stats(ls, &it1, &res, NULL);
            t_info("%s, ILU(%d)%s: relative residual %.2e after one iteration, difference to KLU %.2e",
                   cm_ls_kind_name(kinds[kk]), pass == 2 ? 0 : 8, pass ? " permuted" : "", res, block_err(x, xd, n));
            if (pass < 2) {
                CHECK_MSG(rc == CM_OK, "%s", cm_error_msg());
                CHECK(res <= 1e-12);
                CHECK_ABS(block_err(x, xd, n), 0.0, 1e-10);
            } else {
                CHECK_INT(rc, CM_NOT_CONVERGED);
                CHECK(res > 1e-12);
            }
            cm_linsolver_free(ls);
        }
    cm_linsolver_free(kd);
    cm_sparse_free(A);
    free(xs); free(b); free(x); free(xd);
}

/* ILU(1) of a 5-point block stencil in natural order adds the two diagonals i + nx - 1 and
 * i - nx + 1 (row i eliminating its west and south neighbours: 2 (nx - 1)(ny - 1) fill
 * blocks, the classical 7-point ILU); a reordering keeps ILU(0) on A's own blocks. The
 * filled and the permuted factors precondition GMRES to the exact solution (1e-6 relative,
 * at 1e-10 residual, as the ILU(0) tests); a non-permutation and a level outside 0..8 are
 * refused. */
TEST(sparse_ilu_fill_pattern_and_order)
{
    const int nx = 30;
    cm_sparse *A;
    double *xs, *b, *x;
    cm_linsolver *ls = flow_like_case(CM_LS_ILU_GMRES, nx, &A, &xs, &b, &x);
    const int n = cm_sparse_n(A), nbr = n / 3;
    const long blocks5 = (long)nbr + 4L * nx * (nx - 1);
    int *perm = malloc(sizeof(int) * nbr);
    rand_perm(perm, nbr, 4242u);
    for (int pass = 0; pass < 4; pass++) {
        const int level = pass % 2;
        CHECK_INT(cm_linsolver_set_ilu_fill(ls, level), CM_OK);
        CHECK_INT(cm_linsolver_set_ilu_order(ls, pass < 2 ? NULL : perm, nbr), CM_OK);
        CHECK_INT(cm_linsolver_set_iter(ls, 1e-10, 2000, 90), CM_OK);
        int it = 0;
        double res = 1;
        CHECK_MSG(factor_solve(ls, A, b, x, &it, &res) == CM_OK, "pass %d: %s", pass, cm_error_msg());
        t_info("ILU(%d)%s: %ld blocks, %d iterations, relative residual %.2e, error %.2e", level,
               pass < 2 ? "" : " permuted", cm_linsolver_ilu_blocks(ls), it, res, block_err(x, xs, n));
        if (pass == 0 || pass == 2) CHECK(cm_linsolver_ilu_blocks(ls) == blocks5);
        if (pass == 1) CHECK(cm_linsolver_ilu_blocks(ls) == blocks5 + 2L * (nx - 1) * (nx - 1));
        CHECK(res <= 1e-10);
        CHECK_ABS(block_err(x, xs, n), 0.0, 1e-6);
    }
    cm_error_clear();
    perm[1] = perm[0];
    CHECK_INT(cm_linsolver_set_ilu_order(ls, perm, nbr), CM_ERR_INTERNAL);
    CHECK_INT(cm_linsolver_set_ilu_fill(ls, 9), CM_ERR_INTERNAL);
    CHECK_INT(cm_linsolver_set_ilu_fill(ls, -1), CM_ERR_INTERNAL);
    cm_linsolver_free(ls);
    cm_sparse_free(A);
    free(xs); free(b); free(x); free(perm);
}

/* The block-ILU factors applied in single precision (cm_linsolver_set_ilu_single) change the
 * preconditioner only: GMRES (its operator and true-residual test in double) still reaches
 * the 1e-10 residual, and the solution equals KLU's to 1e-6 relative (the bound of the
 * double-precision ILU tests above at that residual), for ILU(0) and ILU(1), ILU-GMRES and
 * CPR; a value other than 0 or 1 is refused. */
TEST(sparse_ilu_single_precision_matches_klu)
{
    for (int c = 0; c < 4; c++) { /* ILU-GMRES and CPR, each with ILU(0) and ILU(1) */
        const cm_ls_kind kind = c < 2 ? CM_LS_ILU_GMRES : CM_LS_CPR_AMG;
        const int level = c % 2;
        cm_sparse *A;
        double *xs, *b, *x, *xd;
        cm_linsolver *ls = flow_like_case(kind, 30, &A, &xs, &b, &x), *kd = NULL;
        xd = malloc(sizeof(double) * (size_t)cm_sparse_n(A));
        CHECK_INT(cm_linsolver_create(CM_LS_KLU, A, &kd), CM_OK);
        CHECK_INT(cm_linsolver_factor(kd, A), CM_OK);
        CHECK_INT(cm_linsolver_solve(kd, b, xd), CM_OK);
        CHECK_INT(cm_linsolver_set_ilu_single(ls, 1), CM_OK);
        CHECK_INT(cm_linsolver_set_iter(ls, 1e-10, 2000, 90), CM_OK);
        CHECK_INT(cm_linsolver_set_ilu_fill(ls, level), CM_OK);
        int it = 0;
        double res = 1;
        CHECK_MSG(factor_solve(ls, A, b, x, &it, &res) == CM_OK, "%s ILU(%d): %s", cm_ls_kind_name(kind), level,
                  cm_error_msg());
        const double err = block_err(x, xd, cm_sparse_n(A));
        t_info("%s, single-precision ILU(%d): %d iterations, relative residual %.2e, difference to KLU %.2e",
               cm_ls_kind_name(kind), level, it, res, err);
        CHECK(res <= 1e-10);
        CHECK_ABS(err, 0.0, 1e-6);
        cm_error_clear();
        CHECK_INT(cm_linsolver_set_ilu_single(ls, 2), CM_ERR_INTERNAL);
        cm_linsolver_free(ls);
        cm_linsolver_free(kd);
        cm_sparse_free(A);
        free(xs); free(b); free(x); free(xd);
    }
}
