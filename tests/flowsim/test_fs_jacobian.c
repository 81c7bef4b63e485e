/* test_fs_jacobian.c - the Jacobian flowsim's Newton solves with (fs_sim.c jacobian(): one-sided
 * differences of each cell's perturbed state, reusing the cell's property evaluations where
 * the perturbed PV does not reach them, fs_sec_memo) against an independent oracle: central
 * differences of the full residual, each column from two fresh evaluations of every cell
 * (fs_sim_refresh). The mesh holds five phase states (Aqu, AqG, AGH, AqH, and cells prone to
 * switch: AqH with a trace of hydrate, AqH a few kPa above P_eq) beside a Dirichlet face, with
 * capillary pressure, heat and hydrate equilibrium on. */
#include "tests/testlib.h"
#include "flowsim/fs_sim.h"
#include "flowsim/fs_props.h"
#include "common/scene.h"
#include "common/sparse.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NC 7

/* The five-state set of cells (PVs: the state's first two, T in the heat slot). */
static const int st5[NC] = {FS_AQU, FS_AQG, FS_AGH, FS_AQH, FS_AQH, FS_AQH, FS_AGH};
static void pv5(const fs_model *m, double pv[NC][3])
{
    double peq = 0, d = 0;
    CHECK(fs_pr_hyd_peq(m, 285.15, 0.0, &peq, &d) == CM_OK);
    const double v[NC][3] = {
        {4.5e6, 1e-4, 285.15},          /* Aqu, dissolved methane below saturation */
        {5.0e6, 0.7, 285.2},            /* AqG */
        {0.15, 0.55, 285.15},           /* AGH: S_G, S_A; P = P_eq(T) */
        {9.0e6, 0.6, 285.1},            /* AqH */
        {8.0e6, 1 - 1e-6, 285.15},      /* AqH with a trace of hydrate: about to lose it */
        {peq + 3e3, 0.7, 285.15},       /* AqH 3 kPa above P_eq: about to release gas */
        {0.02, 0.9, 285.3},             /* AGH with little gas */
    };
    memcpy(pv, v, sizeof v);
}

/* The cells' states and PVs set (pv_of), the secondaries refreshed and a step begun from
 * them; returns the PV array. */
static double *begin_at(fs_sim *s, const fs_model *m, const int st[NC], void (*pv_of)(const fs_model *m, double pv[NC][3]))
{
    double pv[NC][3];
    pv_of(m, pv);
    int *sts = fs_sim_states(s);
    double *x = fs_sim_pv(s);
    for (int c = 0; c < NC; c++) {
        sts[c] = st[c];
        for (int j = 0; j < 3; j++) x[FS_NEQ_MAX * c + j] = pv[c][j];
    }
    CHECK_MSG(fs_sim_refresh(s) == CM_OK, "%s", cm_error_msg());
    CHECK(fs_sim_step_begin(s) == CM_OK);
    return x;
}

static void jacobian_against_central_differences(const char *text, const int st[NC],
                                                 void (*pv_of)(const fs_model *m, double pv[NC][3]))
{
    char path[1100];
    snprintf(path, sizeof path, "%s/jac.ini", t_tmpdir());
    t_write_text(path, text);
    cm_scene *sc = NULL;
    CHECK_MSG(cm_scene_load(path, &sc) == CM_OK, "%s", cm_error_msg());
    fs_model *m = NULL;
    CHECK_MSG(fs_model_from_scene(sc, &m) == CM_OK, "%s", cm_error_msg());
    fs_sim *s = NULL;
    CHECK_MSG(fs_sim_create(m, &s) == CM_OK && fs_sim_init(s) == CM_OK, "%s", cm_error_msg());
    const int q = m->neq;
    CHECK(q == 3 && m->eq_e == 2);
    double *x = begin_at(s, m, st, pv_of);
    /* move every PV off the old-time state, so that the accumulation terms differ */
    for (int c = 0; c < NC; c++) {
        x[FS_NEQ_MAX * c + 2] += 0.01;
        x[FS_NEQ_MAX * c + 0] *= st[c] == FS_AGH ? 1.01 : 1.0005;
    }
    CHECK_MSG(fs_sim_refresh(s) == CM_OK, "%s", cm_error_msg());
    const int n = NC * q;
    const double *R;
    cm_sparse *J = NULL;
    CHECK_MSG(fs_sim_linearise(s, &R, &J) == CM_OK, "%s", cm_error_msg());
    double *Jd = calloc((size_t)n * n, sizeof(double)); /* dense copy, Jd[row * n + col] */
    double *rp = malloc(sizeof(double) * n), *rm = malloc(sizeof(double) * n);
    double *fd = malloc(sizeof(double) * n), *fd2 = malloc(sizeof(double) * n);
    const int *cp = cm_sparse_colptr(J), *ri = cm_sparse_rowind(J);
    const double *val = cm_sparse_values(J);
    for (int col = 0; col < n; col++)
        for (int k = cp[col]; k < cp[col + 1]; k++) Jd[ri[k] * n + col] += val[k];
    double worst = 0;
    int worst_col = -1, worst_row = -1;
    for (int c = 0; c < NC; c++)
        for (int j = 0; j < q; j++) {
            const int col = c * q + j;
            double *xj = &x[FS_NEQ_MAX * c + j];
            const double x0 = *xj;
            /* central steps: pressure and, in AGH, temperature moving P_eq by ~1e-3 Pa
             * (inside the 0.05 Pa upstream smoothing where a neighbour lacks the phase);
             * saturations and mass fractions 1e-7 (2e-9 for X_mA ~ 1e-4) */
            double h = j == 0 && st[c] != FS_AGH ? 1e-3 : j == 2 ? (st[c] == FS_AGH ? 1e-9 : 1e-7) : 1e-7;
            if (st[c] == FS_AQU && j == 1) h = 2e-9;
            for (int pass = 0; pass < 2; pass++) { /* steps h and 2h: their difference bounds the oracle's error */
                double hh = pass ? 2 * h : h;
                *xj = x0 + hh;
                CHECK_MSG(fs_sim_refresh(s) == CM_OK, "%s", cm_error_msg());
                const double *Rv;
                CHECK(fs_sim_linearise(s, &Rv, NULL) == CM_OK);
                memcpy(rp, Rv, sizeof(double) * n);
                *xj = x0 - hh;
                CHECK_MSG(fs_sim_refresh(s) == CM_OK, "%s", cm_error_msg());
                CHECK(fs_sim_linearise(s, &Rv, NULL) == CM_OK);
                memcpy(rm, Rv, sizeof(double) * n);
                for (int r = 0; r < n; r++) (pass ? fd2 : fd)[r] = (rp[r] - rm[r]) / (2 * hh);
            }
            *xj = x0;
            /* the column's largest entry, in its own cell's rows (accumulation and flux
             * derivatives) and in the other cells' rows (flux derivatives alone: the
             * connection terms get a tolerance of their own size, not the accumulation's) */
            double colmax_own = 0, colmax_other = 0;
            for (int r = 0; r < n; r++) {
                double *cm = r / q == c ? &colmax_own : &colmax_other;
                *cm = fmax(*cm, fabs(fd[r]));
            }
            CHECK(colmax_own > 0);
            if (colmax_other == 0) colmax_other = colmax_own; /* no flux depends on this PV here */
            for (int r = 0; r < n; r++) {
                /* Tolerance: the Jacobian's one-sided differences (increments 1e-10 P, 1e-8 of a
                 * saturation or T) carry a truncation error h |R''| / 2 and round-off
                 * ~2 eps |terms of R| / h: both ~1e-5..1e-4 of the column's largest entry at
                 * these increments (|R| ~ 1e3 kg, 1e8 J a cell); 1e-3 of it, plus four times the
                 * oracle's own error estimate |fd(h) - fd(2h)|, leaves a margin without
                 * hiding a wrong term (a missing flux or accumulation term is O(1) of it). */
                const double colmax = r / q == c ? colmax_own : colmax_other;
                double err = fabs(Jd[r * n + col] - fd[r]);
                double tol = 1e-3 * colmax + 4 * fabs(fd[r] - fd2[r]);
                double rel = err / colmax;
                if (rel > worst) { worst = rel; worst_col = col; worst_row = r; }
                CHECK_MSG(err <= tol, "J[%d][%d] (cell %d %s PV %d, row cell %d eq %d) = %.8g, central difference %.8g "
                          "(2h: %.8g), column max %.3g", r, col, c, fs_state_name(st[c]), j, r / q, r % q,
                          Jd[r * n + col], fd[r], fd2[r], colmax);
            }
        }
    t_info("worst |J - central difference| / column max: %.2e (row %d, column %d)", worst, worst_row, worst_col);
    /* the states stayed what they were set to (no switching in refresh / linearise) */
    for (int c = 0; c < NC; c++) CHECK(fs_sim_cell_state(s, c) == st[c]);
    free(Jd); free(rp); free(rm); free(fd); free(fd2);
    fs_sim_free(s);
    fs_model_free(m);
    cm_scene_free(sc);
}

/* the scenes' common sections */
#define JAC_RUN "[run]\nname = jac\nt_end_s = 1000\ndt_init_s = 100\n"
#define JAC_ROW "[mesh]\nnx = 7\nny = 1\nnz = 1\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
#define JAC_PHYSICS "[physics]\nheat = true\nhydrate = equilibrium\n"
#define JAC_SAND "[material SAND]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n" \
                 "relperm = power\nrelperm_n = 3\nsaturation_basis = fluid\n"

TEST(fs_jacobian_matches_central_differences)
{
    jacobian_against_central_differences(
        JAC_RUN JAC_ROW JAC_PHYSICS JAC_SAND
        "[initial]\nstate = AqH\npressure_pa = 8e6\ntemperature_degC = 12\nsat_hydrate = 0.3\n"
        "[boundary WELL]\nface = xmin\nstate = Aqu\npressure_pa = 4e6\ntemperature_degC = 12\n", st5, pv5);
}

/* The same states in a vertical column (gravity in every connection's potential, so the
 * mixed phase densities of flux() enter the derivative), graded cells (unequal distances to
 * the faces), van Genuchten capillary pressure (P_A moves with the saturations) and the
 * power-law permeability reduction (each cell's k moves with S_H: the harmonic mean's
 * derivative). (The densities' own derivatives in the gravity term, water's and gas's
 * compressibility times g D, stay below the tolerance at these states.) */
TEST(fs_jacobian_matches_central_differences_column)
{
    jacobian_against_central_differences(
        JAC_RUN "[mesh]\nnx = 1\nny = 1\nnz = 7\ndx_m = 1\ndy_m = 1\ndz_m = 0.5 0.7 1 1.3 1 0.8 0.6\n" JAC_PHYSICS JAC_SAND
        "capillary = vangenuchten\nvg_alpha_1_pa = 1e-4\nvg_m = 0.45\nvg_s_lr = 0.1\n"
        "perm_reduction = power\nperm_reduction_n = 3\n"
        "[initial]\nstate = AqH\npressure_pa = 8e6\ntemperature_degC = 12\nsat_hydrate = 0.3\n"
        "[boundary WELL]\nface = zmin\nstate = Aqu\npressure_pa = 4e6\ntemperature_degC = 12\n", st5, pv5);
}

/* Gas and water in every cell at pressures a few Pa apart: each connection's potential
 * difference is within the upstream smoothing width (UPW_PA = 5 Pa where both cells hold the
 * phase, fs_sim.c fs_upstream_weight), so the weights' derivatives by the potential and by
 * the mobilities (through the width) are a large part of the flux derivatives. */
static const int st_aqg[NC] = {FS_AQG, FS_AQG, FS_AQG, FS_AQG, FS_AQG, FS_AQG, FS_AQG};
static void pv_aqg(const fs_model *m, double pv[NC][3])
{
    (void)m;
    static const double dp[NC] = {0, 2, 3, 7, 6, 1, 4}, sa[NC] = {0.5, 0.7, 0.55, 0.9, 0.6, 0.75, 0.65};
    for (int c = 0; c < NC; c++) { pv[c][0] = 5e6 + dp[c]; pv[c][1] = sa[c]; pv[c][2] = 285.15 + 0.01 * c; }
}

TEST(fs_jacobian_matches_central_differences_near_stagnation)
{
    jacobian_against_central_differences(
        JAC_RUN JAC_ROW JAC_PHYSICS JAC_SAND
        "[initial]\nstate = AqG\npressure_pa = 5e6\ntemperature_degC = 12\nsat_gas = 0.4\n"
        "[boundary TOP]\nface = xmax\nstate = AqG\npressure_pa = 5e6\ntemperature_degC = 12\nsat_gas = 0.4\n",
        st_aqg, pv_aqg);
}

/* jacobian() writes every entry of J instead of clearing it first (fs_sim.c jac_direct): a
 * second linearisation at the same state, into a J whose values were all set to NaN, must
 * give the first one's values bit for bit (the first wrote into the zeros J was created
 * with, so it is what a cleared J gives), with and without a held (inactive) cell, whose
 * row is the identity and whose column is 0 in its neighbours' rows (fixed_rows). Any entry
 * left unwritten keeps its NaN; any first contribution added to a stale value differs. */
TEST(fs_jacobian_writes_every_entry)
{
    for (int held = 0; held < 2; held++) {
        char path[1100];
        snprintf(path, sizeof path, "%s/jacw.ini", t_tmpdir());
        t_write_text(path, JAC_RUN JAC_ROW JAC_PHYSICS JAC_SAND
                     "[initial]\nstate = AqH\npressure_pa = 8e6\ntemperature_degC = 12\nsat_hydrate = 0.3\n"
                     "[boundary WELL]\nface = xmin\nstate = Aqu\npressure_pa = 4e6\ntemperature_degC = 12\n");
        cm_scene *sc = NULL;
        CHECK_MSG(cm_scene_load(path, &sc) == CM_OK, "%s", cm_error_msg());
        fs_model *m = NULL;
        CHECK_MSG(fs_model_from_scene(sc, &m) == CM_OK, "%s", cm_error_msg());
        if (held) { /* cell 3 held, as a TOUGH mesh's inactive element (fs_model.h cell_fixed) */
            CHECK(!m->cell_fixed);
            m->cell_fixed = calloc(NC, 1);
            CHECK(m->cell_fixed != NULL);
            m->cell_fixed[3] = 1;
            m->n_fixed = 1;
        }
        fs_sim *s = NULL;
        CHECK_MSG(fs_sim_create(m, &s) == CM_OK && fs_sim_init(s) == CM_OK, "%s", cm_error_msg());
        double *x = begin_at(s, m, st5, pv5);
        for (int c = 0; c < NC; c++) x[FS_NEQ_MAX * c + 2] += 0.01; /* off the old-time state */
        CHECK_MSG(fs_sim_refresh(s) == CM_OK, "%s", cm_error_msg());
        const double *R;
        cm_sparse *J = NULL;
        CHECK_MSG(fs_sim_linearise(s, &R, &J) == CM_OK, "%s", cm_error_msg());
        const long nnz = cm_sparse_nnz(J);
        double *v1 = malloc(sizeof(double) * (size_t)nnz);
        CHECK(v1 != NULL);
        memcpy(v1, cm_sparse_values(J), sizeof(double) * (size_t)nnz);
        double *v = cm_sparse_values(J);
        for (long k = 0; k < nnz; k++) v[k] = NAN;
        CHECK_MSG(fs_sim_linearise(s, &R, &J) == CM_OK, "%s", cm_error_msg());
        v = cm_sparse_values(J);
        long differ = 0, nonzero = 0;
        for (long k = 0; k < nnz; k++) {
            differ += memcmp(&v[k], &v1[k], sizeof(double)) != 0;
            nonzero += v1[k] != 0;
        }
        t_info("held cell %s: %ld entries, %ld nonzero, %ld differ", held ? "3" : "none", nnz, nonzero, differ);
        CHECK(differ == 0);
        CHECK(nonzero > nnz / 2); /* a real Jacobian, not an empty one */
        if (held) { /* the held row: identity */
            const int *cp = cm_sparse_colptr(J), *ri = cm_sparse_rowind(J);
            for (int col = 0; col < NC * 3; col++)
                for (int k = cp[col]; k < cp[col + 1]; k++)
                    if (ri[k] / 3 == 3) CHECK(v[k] == (ri[k] == col ? 1.0 : 0.0));
        }
        free(v1);
        fs_sim_free(s);
        fs_model_free(m);
        cm_scene_free(sc);
    }
}
