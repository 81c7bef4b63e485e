/*
 * mpi_sim.c - the fully implicit step on the cell partition with PETSc (see mpi_sim.h).
 * The loops are fs_sim.c's (newton, resid_norm, apply_update, accept_step, fs_sim_step)
 * over the owned cells; the per-cell physics is fs_sim.c's own (fs_sim_parts.h).
 */
#include "flowsim/mpi_sim.h"
#include "flowsim/fs_sim_parts.h"
#include "flowsim/fs_state.h"
#include "flowsim/fs_well.h"
#include "common/fsutil.h"
#include "common/status.h"

#include <petscksp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NV FS_NEQ_MAX
#define NA FS_NEQ_MAX
#define ETA_MAX 1e-4   /* fs_sim.c's FS_ETA_MAX: the inexact-Newton forcing's largest term */

#define PTRY(expr) do { PetscErrorCode pe_ = (expr); if (pe_) return cm_error_set_at(__FILE__, __LINE__, \
    CM_ERR_INTERNAL, "PETSc error %d in %s", (int)pe_, #expr); } while (0)

struct fs_mpi_sim {
    fs_sim *s;
    const fs_model *m;
    fs_mpi_part *p;
    int q, nl;                  /* equations; owned cells */
    int *cp, *ce;               /* each cell's connections (cm_mesh_cell_conns) */
    int *lconn, n_lconn;        /* connections with an owned cell */
    double *loc0, *flx0;        /* last residual's local terms (owned, nl * NA), fluxes (n_conn * NA) */
    double *R;                  /* owned residual, nl * q */
    double *x_old, *acc_old;    /* owned PVs and accumulations at the step's start */
    int *st_old;
    double *blk;                /* Jacobian blocks of one column cell: (1 + degree) q * q */
    double inflow_cum[NA], throughput[NA];
    double inv_before[NA];      /* the inventory at the step's start (resid_norm's closure) */
    double dt_last;
    int step_iters;
    double dt_cap;              /* fs_sim.c's regrowth ceiling after a cut (0: none) */
    int cap_left;               /* accepted steps it still holds for */
    double rtol_fixed;
    int n_rate;                 /* rate-controlled wells (their mobility sums are global) */
    double *msum_mine;          /* per well: this rank's share of the mobility sum */
    double *prod_buf;           /* the production figures of the owned cells, then their sums */
    size_t prod_n;
    Mat A;
    Vec b, dx;
    KSP ksp;
    fs_mpi_stats st;
    char fail_msg[512];
};

const fs_mpi_stats *fs_mpi_sim_stats(const fs_mpi_sim *w) { return &w->st; }
double fs_mpi_sim_dt_last(const fs_mpi_sim *w) { return w->dt_last; }

void fs_mpi_sim_free(fs_mpi_sim *w)
{
    if (!w) return;
    if (w->ksp) KSPDestroy(&w->ksp);
    if (w->A) MatDestroy(&w->A);
    if (w->b) VecDestroy(&w->b);
    if (w->dx) VecDestroy(&w->dx);
    free(w->cp); free(w->ce); free(w->lconn); free(w->loc0); free(w->flx0); free(w->R);
    free(w->x_old); free(w->acc_old); free(w->st_old); free(w->blk);
    free(w->msum_mine); free(w->prod_buf);
    free(w);
}

static int refuse(const fs_model *m)
{
    if (m->cell_fixed && m->n_fixed)
        CM_FAIL(CM_ERR_INPUT, "%s: [mesh]: inactive cells are not supported by the MPI flavour of flowsim yet",
                m->scene_name);
    if (!cm_mesh_is_structured(m->mesh))
        CM_FAIL(CM_ERR_INPUT, "%s: [mesh]: the MPI flavour of flowsim needs a structured mesh (nx, ny, nz); a mesh "
                "read from a file runs in bin/flowsim", m->scene_name);
    return CM_OK;
}

static int create_petsc(fs_mpi_sim *w)
{
    const fs_mpi_part *p = w->p;
    const cm_conn *cn = cm_mesh_conns(w->m->mesh);
    int q = w->q, nl = w->nl;
    PetscInt *dn = malloc(sizeof(PetscInt) * (size_t)(nl + 1)), *on = malloc(sizeof(PetscInt) * (size_t)(nl + 1));
    if (!dn || !on) { free(dn); free(on); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    for (int c = p->c0; c < p->c1; c++) {
        int d = 1, o = 0;
        for (int a = w->cp[c]; a < w->cp[c + 1]; a++) {
            int e = w->ce[a], other = cn[e].c1 == c ? cn[e].c2 : cn[e].c1;
            if (other >= p->c0 && other < p->c1) d++;
            else o++;
        }
        dn[c - p->c0] = d;
        on[c - p->c0] = o;
    }
    PetscErrorCode pe = MatCreate(p->comm, &w->A);
    if (!pe) pe = MatSetSizes(w->A, (PetscInt)nl * q, (PetscInt)nl * q, (PetscInt)p->n * q, (PetscInt)p->n * q);
    if (!pe) pe = MatSetType(w->A, MATBAIJ);
    if (!pe) pe = MatSetBlockSize(w->A, q);
    if (!pe) pe = MatXAIJSetPreallocation(w->A, q, dn, on, NULL, NULL);
    if (!pe) pe = MatSetOption(w->A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE);
    free(dn);
    free(on);
    if (pe) CM_FAIL(CM_ERR_INTERNAL, "PETSc: creating the %d x %d block matrix failed (%d)", p->n, p->n, (int)pe);
    PTRY(MatCreateVecs(w->A, &w->dx, &w->b));
    PC pc;
    PTRY(KSPCreate(p->comm, &w->ksp));
    PTRY(KSPSetType(w->ksp, KSPGMRES));
    PTRY(KSPSetPCSide(w->ksp, PC_RIGHT));
    PTRY(KSPGMRESSetRestart(w->ksp, 90));
    PTRY(KSPSetNormType(w->ksp, KSP_NORM_UNPRECONDITIONED));
    PTRY(KSPSetTolerances(w->ksp, 1e-10, 1e-300, PETSC_DEFAULT, 1000));
    PTRY(KSPGetPC(w->ksp, &pc));
    PTRY(PCSetType(pc, PCBJACOBI));
    PTRY(KSPSetFromOptions(w->ksp));
    KSPType kt;
    PCType pt;
    PTRY(KSPGetType(w->ksp, &kt));
    PTRY(PCGetType(pc, &pt));
    snprintf(w->st.ksp_type, sizeof w->st.ksp_type, "%s", kt);
    snprintf(w->st.pc_type, sizeof w->st.pc_type, "%s", pt);
    /* PETSc 3.18's GAMG builds its graph from AIJ only, and fails inside a collective on
     * BAIJ (one rank errors, the others wait): refused before it is set up */
    if (!strcmp(pt, PCGAMG) || !strcmp(pt, PCML))
        CM_FAIL(CM_ERR_INPUT, "-pc_type %s: not for flowsim's block (BAIJ) matrix; use bjacobi (default), asm or hypre",
                pt);
    return CM_OK;
}

int fs_mpi_sim_create(fs_sim *s, fs_mpi_part *p, const fs_mpi_opts *o, fs_mpi_sim **out)
{
    *out = NULL;
    const fs_model *m = fs_sim_model(s);
    CM_TRY(refuse(m));
    fs_mpi_sim *w = calloc(1, sizeof *w);
    if (!w) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    w->s = s;
    w->m = m;
    w->p = p;
    w->q = m->neq;
    w->nl = p->c1 - p->c0;
    w->rtol_fixed = o && o->rtol > 0 ? o->rtol : 0;
    int rc = cm_mesh_cell_conns(m->mesh, &w->cp, &w->ce);
    if (rc) { fs_mpi_sim_free(w); return rc; }
    const cm_conn *cn = cm_mesh_conns(m->mesh);
    int nc = cm_mesh_n_conns(m->mesh), maxdeg = 0;
    for (int c = p->c0; c < p->c1; c++) if (w->cp[c + 1] - w->cp[c] > maxdeg) maxdeg = w->cp[c + 1] - w->cp[c];
    w->lconn = malloc(sizeof(int) * (size_t)(nc + 1));
    w->loc0 = calloc((size_t)w->nl * NA + 1, sizeof(double));
    w->flx0 = calloc((size_t)(nc + 1) * NA, sizeof(double));
    w->R = calloc((size_t)w->nl * w->q + 1, sizeof(double));
    w->x_old = calloc((size_t)w->nl * NV + 1, sizeof(double));
    w->acc_old = calloc((size_t)w->nl * NA + 1, sizeof(double));
    w->st_old = calloc((size_t)w->nl + 1, sizeof(int));
    w->blk = calloc((size_t)(1 + maxdeg) * w->q * w->q, sizeof(double));
    for (int i = 0; i < m->n_well; i++) w->n_rate += m->well[i].control == FS_WELL_RATE;
    w->msum_mine = calloc((size_t)m->n_well + 1, sizeof(double));
    /* inventories (4), each well's components and phases, each source's terms, boundary and source inflows */
    w->prod_n = 4 + (size_t)m->n_well * (NA + 2) + (size_t)m->n_src * NA + 2 * NA;
    w->prod_buf = calloc(2 * w->prod_n, sizeof(double));
    if (!w->lconn || !w->loc0 || !w->flx0 || !w->R || !w->x_old || !w->acc_old || !w->st_old || !w->blk ||
        !w->msum_mine || !w->prod_buf) {
        fs_mpi_sim_free(w);
        CM_FAIL(CM_ERR_NOMEM, "out of memory for %d cells", w->nl);
    }
    for (int e = 0; e < nc; e++) {
        int a = cn[e].c1, b = cn[e].c2;
        if ((a >= p->c0 && a < p->c1) || (b >= p->c0 && b < p->c1)) w->lconn[w->n_lconn++] = e;
    }
    double inv0[NA];
    fs_sim_get_cum(s, inv0, w->inflow_cum);
    rc = create_petsc(w);
    if (rc) { fs_mpi_sim_free(w); return rc; }
    *out = w;
    return CM_OK;
}

void fs_mpi_sim_inventory(const fs_mpi_sim *w, double inv[FS_NEQ_MAX])
{
    const double *vol = cm_mesh_volumes(w->m->mesh);
    const fs_sec *sec = fs_sim_part_secs(w->s);
    double mine[NA] = {0};
    for (int c = w->p->c0; c < w->p->c1; c++)
        for (int k = 0; k < w->q; k++) mine[k] += vol[c] * sec[c].acc[k];
    MPI_Allreduce(mine, inv, NA, MPI_DOUBLE, MPI_SUM, w->p->comm);
}

/* fs_sim.c well_sums over the ranks: each rate well's sum of WI kfac lambda_t over all its
 * cells at the current iterate (a well's column may cross a slab cut). Collective. */
static void well_msum(fs_mpi_sim *w)
{
    const fs_model *m = w->m;
    if (!w->n_rate) return;
    const fs_sec *sec = fs_sim_part_secs(w->s);
    for (int wi = 0; wi < m->n_well; wi++) {
        const fs_well *wl = &m->well[wi];
        double sum = 0;
        for (int i = 0; i < wl->n; i++) {
            int c = wl->cells[i];
            if (c >= w->p->c0 && c < w->p->c1) sum += fs_well_mobility(wl, i, &sec[c]);
        }
        w->msum_mine[wi] = sum;
    }
    MPI_Allreduce(w->msum_mine, fs_sim_part_well_msum(w->s), m->n_well, MPI_DOUBLE, MPI_SUM, w->p->comm);
}

int fs_mpi_sim_production(fs_mpi_sim *w, fs_production *prod)
{
    const fs_model *m = w->m;
    const fs_mpi_part *p = w->p;
    fs_sim *s = w->s;
    if (!prod) CM_FAIL(CM_ERR_INTERNAL, "fs_mpi_sim_production: no account");
    double *b = w->prod_buf, *tot = w->prod_buf + w->prod_n;
    memset(b, 0, sizeof(double) * w->prod_n);
    well_msum(w);
    fs_production_inventory_range(s, p->c0, p->c1, &b[0], &b[1], &b[2], &b[3]);
    double *wc = b + 4, *wp = wc + (size_t)m->n_well * NA, *sr = wp + 2 * (size_t)m->n_well, *ib = sr + (size_t)m->n_src * NA,
           *is = ib + NA;
    for (int i = 0; i < m->n_well; i++) fs_sim_part_well_rates(s, i, p->c0, p->c1, wc + NA * (size_t)i, wp + 2 * (size_t)i);
    for (int i = 0; i < m->n_src; i++) /* the owner of the source's cell evaluates it */
        if (m->src[i].cell >= p->c0 && m->src[i].cell < p->c1) fs_sim_source_rates(s, i, sr + NA * (size_t)i);
    fs_sim_part_boundary_inflow(s, p->c0, p->c1, ib);
    fs_sim_part_source_inflow(s, p->c0, p->c1, is);
    if (MPI_Allreduce(b, tot, (int)w->prod_n, MPI_DOUBLE, MPI_SUM, p->comm) != MPI_SUCCESS)
        CM_FAIL(CM_ERR_INTERNAL, "MPI: reducing the production figures failed");
    fs_production_input in;
    in.dt = w->dt_last;
    in.t = fs_sim_time(s);
    in.hyd = tot[0];
    in.gas = tot[1];
    in.dis = tot[2];
    in.water = tot[3];
    in.well_comp = tot + 4;
    in.well_phase = in.well_comp + (size_t)m->n_well * NA;
    in.src_rates = in.well_phase + 2 * (size_t)m->n_well;
    memcpy(in.in_bnd, in.src_rates + (size_t)m->n_src * NA, sizeof in.in_bnd);
    memcpy(in.in_src, in.src_rates + (size_t)m->n_src * NA + NA, sizeof in.in_src);
    fs_production_step_with(prod, &in);
    return CM_OK;
}

/* The owned cells' residual (fs_sim.c residual: local terms, then each connection's flux
 * in connection order), keeping the local terms and fluxes for the Jacobian. */
static void residual(fs_mpi_sim *w)
{
    const fs_mpi_part *p = w->p;
    const cm_conn *cn = cm_mesh_conns(w->m->mesh);
    const fs_sec *sec = fs_sim_part_secs(w->s);
    int q = w->q;
    double dt = fs_sim_dt(w->s);
    well_msum(w);   /* collective: every rank computes its residual at every iteration */
    for (int c = p->c0; c < p->c1; c++) {
        double *L = &w->loc0[NA * (size_t)(c - p->c0)];
        fs_sim_part_local(w->s, c, &sec[c], L);
        memcpy(&w->R[(size_t)q * (c - p->c0)], L, sizeof(double) * (size_t)q);
    }
    for (int i = 0; i < w->n_lconn; i++) {
        int e = w->lconn[i], a = cn[e].c1, b = cn[e].c2;
        double *F = &w->flx0[NA * (size_t)e];
        fs_sim_part_flux(w->s, e, &sec[a], &sec[b], F);
        if (a >= p->c0 && a < p->c1) for (int k = 0; k < q; k++) w->R[(size_t)q * (a - p->c0) + k] += dt * F[k];
        if (b >= p->c0 && b < p->c1) for (int k = 0; k < q; k++) w->R[(size_t)q * (b - p->c0) + k] -= dt * F[k];
    }
}

/* fs_sim.c resid_norm, reduced: the largest scaled residual, its cell and equation (global
 * cell numbers, the same on every rank) and the global balance per equation. */
static double resid_norm(const fs_mpi_sim *w, int *worst, int *weq, double *bal_rel)
{
    const fs_mpi_part *p = w->p;
    const double *vol = cm_mesh_volumes(w->m->mesh);
    const fs_sec *sec = fs_sim_part_secs(w->s);
    const fs_model *m = w->m;
    double mx = 0, sums[2 * NA] = {0}, tot[2 * NA];
    int wc = p->c0, wk = 0;
    for (int c = p->c0; c < p->c1; c++) {
        const fs_material *mt = &m->mat[m->cell_mat[c]];
        for (int k = 0; k < w->q; k++) {
            double floor_k = k != m->eq_e ? 1.0 : (1 - mt->phi0) * mt->rho_r * mt->c_r * 10.0;
            double sc = vol[c] * fmax(fabs(sec[c].acc[k]), floor_k);
            double R = w->R[(size_t)w->q * (c - p->c0) + k];
            double r = fabs(R) / sc;
            if (!(r <= mx)) { mx = r; wc = c; wk = k; }
            sums[k] += R;
            sums[NA + k] += vol[c] * sec[c].acc[k];
        }
    }
    MPI_Allreduce(sums, tot, 2 * NA, MPI_DOUBLE, MPI_SUM, p->comm);
    /* fs_sim.c resid_norm: the step's own balance and the run's closure after it, over the
     * serial solver's one balance scale (docs/physics-flow.md 3.3) */
    double inv0[NA], cum_dummy[NA];
    fs_sim_get_cum(w->s, inv0, cum_dummy);
    for (int k = 0; k < NA; k++) {
        bal_rel[k] = 0;
        if (k >= w->q) continue;
        double in_k = tot[NA + k] - w->inv_before[k] - tot[k];
        double bsc = fs_sim_part_balance_scale(w->s, k, tot[NA + k], w->throughput[k] + fabs(in_k));
        double e0 = w->inv_before[k] - inv0[k] - w->inflow_cum[k];
        bal_rel[k] = fabs(tot[k]) / bsc;
        if (fabs(e0) <= m->balance_tol_rel * bsc) bal_rel[k] = fmax(bal_rel[k], fabs(e0 + tot[k]) / bsc);
    }
    /* a NaN anywhere is the worst: reduce a finite key (+inf for NaN) with its location */
    struct { double v; int r; } in = {isnan(mx) ? HUGE_VAL : mx, p->rank}, outv;
    MPI_Allreduce(&in, &outv, 1, MPI_DOUBLE_INT, MPI_MAXLOC, p->comm);
    int loc[2] = {wc, wk};
    (void)MPI_Bcast(loc, 2, MPI_INT, outv.r, p->comm);
    *worst = loc[0];
    *weq = loc[1];
    double g = outv.v;
    int nan = isnan(mx), anynan;
    MPI_Allreduce(&nan, &anynan, 1, MPI_INT, MPI_MAX, p->comm);
    return anynan ? NAN : g;
}

/* The Jacobian columns of the owned cells' PVs (fs_sim.c jacobian), added block by block
 * into the PETSc matrix. */
static int jacobian(fs_mpi_sim *w)
{
    const fs_mpi_part *p = w->p;
    const fs_model *m = w->m;
    const cm_conn *cn = cm_mesh_conns(m->mesh);
    fs_sim *s = w->s;
    const fs_sec *sec = fs_sim_part_secs(s);
    const double *X = fs_sim_pv(s);
    const int *ST = fs_sim_states(s);
    const int q = w->q;
    const double dt = fs_sim_dt(s);
    double R1[NA], F1[NA];
    fs_sec pert;
    double c0 = fs_mpi_cpu_s();
    int rc = CM_OK;
    PTRY(MatZeroEntries(w->A));
    for (int c = p->c0; c < p->c1; c++) {
        int deg = w->cp[c + 1] - w->cp[c];
        double *D = w->blk;                 /* row c, column c */
        memset(D, 0, sizeof(double) * (size_t)(1 + deg) * q * q);
        const double *R0 = &w->loc0[NA * (size_t)(c - p->c0)];
        for (int j = 0; j < q; j++) {
            double xs[NV];
            memcpy(xs, &X[NV * (size_t)c], sizeof xs);
            double h = fs_sim_part_increment(s, c, j);
            xs[j] += h;
            rc = fs_secondary(m, &fs_sim_cellrefs(s)[c], ST[c], xs, &pert);
            if (rc) { /* the other direction */
                xs[j] -= 2 * h;
                h = -h;
                rc = fs_secondary(m, &fs_sim_cellrefs(s)[c], ST[c], xs, &pert);
                if (rc) { cm_error_prefix("Jacobian, cell %d (state %s)", c, fs_state_name(ST[c])); goto assemble; }
            }
            fs_sim_part_local(s, c, &pert, R1);
            for (int k = 0; k < q; k++) D[k * q + j] += (R1[k] - R0[k]) / h;
            for (int a = w->cp[c], ia = 1; a < w->cp[c + 1]; a++, ia++) {
                int e = w->ce[a], is_c1 = cn[e].c1 == c, o = is_c1 ? cn[e].c2 : cn[e].c1;
                const double *F0 = &w->flx0[NA * (size_t)e];
                if (is_c1) fs_sim_part_flux(s, e, &pert, &sec[o], F1);
                else fs_sim_part_flux(s, e, &sec[o], &pert, F1);
                double sg = is_c1 ? 1.0 : -1.0;
                double *B = &w->blk[(size_t)ia * q * q]; /* row o, column c */
                for (int k = 0; k < q; k++) {
                    double d = dt * (F1[k] - F0[k]) / h;
                    D[k * q + j] += sg * d;
                    B[k * q + j] -= sg * d;
                }
            }
        }
        PetscInt bc = c;
        PTRY(MatSetValuesBlocked(w->A, 1, &bc, 1, &bc, D, ADD_VALUES));
        for (int a = w->cp[c], ia = 1; a < w->cp[c + 1]; a++, ia++) {
            int e = w->ce[a];
            PetscInt bo = cn[e].c1 == c ? cn[e].c2 : cn[e].c1;
            PTRY(MatSetValuesBlocked(w->A, 1, &bo, 1, &bc, &w->blk[(size_t)ia * q * q], ADD_VALUES));
        }
    }
assemble:;
    /* the assembly is collective: a rank whose state left a law's range still takes part,
     * then the caller agrees on its status */
    double c1 = fs_mpi_cpu_s();
    w->st.jac_cpu_s += c1 - c0;
    PTRY(MatAssemblyBegin(w->A, MAT_FINAL_ASSEMBLY));
    PTRY(MatAssemblyEnd(w->A, MAT_FINAL_ASSEMBLY));
    w->st.assemble_cpu_s += fs_mpi_cpu_s() - c1;
    return rc;
}

/* A dx = -R to relative tolerance eta. > 0 (CM_NOT_CONVERGED) when GMRES did not get there:
 * the step is cut, as the serial solver's failure. */
static int linear_solve(fs_mpi_sim *w, double eta)
{
    PetscScalar *b;
    PTRY(VecGetArray(w->b, &b));
    for (int i = 0; i < w->nl * w->q; i++) b[i] = -w->R[i];
    PTRY(VecRestoreArray(w->b, &b));
    PTRY(KSPSetTolerances(w->ksp, eta, 1e-300, PETSC_DEFAULT, PETSC_DEFAULT));
    double c0 = fs_mpi_cpu_s(), t0 = cm_wall_s();
    PTRY(KSPSetOperators(w->ksp, w->A, w->A));
    PTRY(KSPSetUp(w->ksp));
    PTRY(KSPSetUpOnBlocks(w->ksp));   /* the block ILU factors here, not inside the first apply */
    double c1 = fs_mpi_cpu_s();
    PTRY(KSPSolve(w->ksp, w->b, w->dx));
    double c2 = fs_mpi_cpu_s();
    KSPConvergedReason why;
    PetscInt its;
    PTRY(KSPGetConvergedReason(w->ksp, &why));
    PTRY(KSPGetIterationNumber(w->ksp, &its));
    w->st.setup_cpu_s += c1 - c0;
    w->st.ksp_cpu_s += c2 - c1;
    w->st.ksp_wall_s += cm_wall_s() - t0;
    w->st.ksp_its += its;
    w->st.ksp_solves++;
    if (why < 0)
        CM_FAIL(CM_NOT_CONVERGED, "the linear solve did not converge (%s after %d GMRES iterations)",
                KSPConvergedReasons[why], (int)its);
    return CM_OK;
}

/* fs_sim.c apply_update on the owned cells; the switches and locks made are counted. */
static int apply_update(fs_mpi_sim *w, const PetscScalar *dxv, long *switches, long *locks)
{
    const fs_mpi_part *p = w->p;
    const fs_model *m = w->m;
    fs_sim *s = w->s;
    double *X = fs_sim_pv(s);
    int *ST = fs_sim_states(s);
    int *flips = fs_sim_flips(s);
    fs_sec *sec = fs_sim_part_secs(s);
    fs_cellref *cr = fs_sim_cellrefs(s);
    const int q = w->q;
    for (int c = p->c0; c < p->c1; c++) {
        double *x = &X[NV * (size_t)c];
        for (int j = 0; j < q; j++) {
            double d = dxv[(size_t)q * (c - p->c0) + j];
            int kind = fs_pv_kind(m, ST[c], j);
            double lim = kind == 0 ? m->dp_max_rel * fmax(fabs(x[j]), 1e5) : kind == 1 ? m->ds_max : m->dt_max_k;
            if (d > lim) d = lim;
            if (d < -lim) d = -lim;
            x[j] += d;
        }
        int rc = fs_secondary(m, &cr[c], ST[c], x, &sec[c]);
        if (rc) { cm_error_prefix("cell %d (state %s)", c, fs_state_name(ST[c])); return rc; }
        if (flips[c] >= 2) { /* the oscillation lock: see fs_sim.c apply_update */
            int clamped = 0;
            for (int j = 0; j < q; j++) {
                double floor_j = (j == m->eq_h || j == m->eq_s || ST[c] == FS_AQU || ST[c] == FS_GAS) ? 0.0 : 1e-7;
                if (fs_pv_kind(m, ST[c], j) == 1 && x[j] < floor_j) { x[j] = floor_j; clamped = 1; }
            }
            if (clamped) {
                rc = fs_secondary(m, &cr[c], ST[c], x, &sec[c]);
                if (rc) { cm_error_prefix("cell %d (state %s)", c, fs_state_name(ST[c])); return rc; }
            }
            if (flips[c] == 2) { flips[c]++; (*locks)++; }
            continue;
        }
        int ns;
        double xn[NV] = {0};
        if (fs_switch(m, &cr[c], ST[c], &sec[c], &ns, xn)) {
            if (ns != ST[c]) { flips[c]++; (*switches)++; }
            ST[c] = ns;
            memcpy(x, xn, sizeof xn);
            rc = fs_secondary(m, &cr[c], ns, x, &sec[c]);
            if (rc) { cm_error_prefix("cell %d after switching to %s", c, fs_state_name(ns)); return rc; }
        }
    }
    return CM_OK;
}

/* The ghost cells' PVs, states and secondaries from their owners. */
static int exchange(fs_mpi_sim *w)
{
    fs_sim *s = w->s;
    CM_TRY(fs_mpi_exchange(w->p, fs_sim_pv(s), sizeof(double) * NV));
    CM_TRY(fs_mpi_exchange(w->p, fs_sim_states(s), sizeof(int)));
    return fs_mpi_exchange(w->p, fs_sim_part_secs(s), sizeof(fs_sec));
}

/* fs_sim.c newton: Newton on the current step until converged or newton_max. */
static int newton(fs_mpi_sim *w, int *conv)
{
    const fs_model *m = w->m;
    const fs_mpi_part *p = w->p;
    fs_sim *s = w->s;
    int q = w->q;
    double bal[NA] = {0}, norm = 0, norm_prev = 0, eta = 0;
    double hist[4] = {0}; /* the last norms, newest first: fs_sim.c's 2-cycle check */
    int worst = 0, weq = 0, cycle = 0;
    *conv = 0;
    fs_sim_part_source_rates(s);   /* as fs_sim.c newton: the table sources' means over this dt */
    if (w->step_iters == 0) memset(fs_sim_flips(s) + p->c0, 0, sizeof(int) * (size_t)w->nl);
    for (int it = 0;; it++) {
        double c0 = fs_mpi_cpu_s();
        residual(w);
        w->st.resid_cpu_s += fs_mpi_cpu_s() - c0;
        norm = resid_norm(w, &worst, &weq, bal);
        int bal_ok = 1;
        for (int k = 0; k < q; k++) bal_ok &= bal[k] <= m->balance_tol_rel;
        if ((it > 0 || w->step_iters > 0) && norm <= m->tol_rel && bal_ok) { *conv = 1; return CM_OK; }
        if (!isfinite(norm)) break;
        if (w->step_iters >= m->newton_max) break;
        /* fs_sim.c newton: a 2-cycle fails the step at once (the norm is global, so every
         * rank decides alike) */
        if (fs_sim_part_two_cycle(hist, norm, it, m->tol_rel)) {
            cycle = 1;
            break;
        }
        fs_counters k = *fs_sim_counters(s);
        double t0 = cm_wall_s();
        int rc = cm_mpi_agree(p->comm, jacobian(w));
        double t1 = cm_wall_s();
        k.wall_jacobian_s += t1 - t0;
        if (rc) { fs_sim_set_counters(s, &k); return rc; }
        if (w->rtol_fixed > 0) eta = w->rtol_fixed;
        else if (it == 0) eta = ETA_MAX;
        else { /* fs_sim.c: Eisenstat & Walker's choice 2 with its safeguard */
            double r = norm / norm_prev, en = 0.9 * r * r, sg = 0.9 * eta * eta;
            if (sg > 0.1 && sg > en) en = sg;
            eta = fmax(fmin(en, ETA_MAX), 1e-10);
        }
        norm_prev = norm;
        rc = linear_solve(w, eta);
        rc = cm_mpi_agree(p->comm, rc);
        k.wall_linear_s += cm_wall_s() - t1;
        if (rc) { fs_sim_set_counters(s, &k); return rc; }
        k.newton++;
        w->step_iters++;
        c0 = fs_mpi_cpu_s();
        const PetscScalar *dxv;
        long sw[2] = {0, 0}, sw_all[2];
        if (VecGetArrayRead(w->dx, &dxv)) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc: dx");
        else {
            rc = apply_update(w, dxv, &sw[0], &sw[1]);
            VecRestoreArrayRead(w->dx, &dxv);
        }
        w->st.update_cpu_s += fs_mpi_cpu_s() - c0;
        c0 = fs_mpi_cpu_s();
        rc = cm_mpi_agree(p->comm, rc);
        MPI_Allreduce(sw, sw_all, 2, MPI_LONG, MPI_SUM, p->comm);
        k.switches += sw_all[0];
        k.oscillation_locks += sw_all[1];
        fs_sim_set_counters(s, &k);
        if (rc == CM_OK) rc = cm_mpi_agree(p->comm, exchange(w));
        w->st.exchange_cpu_s += fs_mpi_cpu_s() - c0;
        if (rc) return rc;
    }
    snprintf(w->fail_msg, sizeof w->fail_msg,
             "Newton did not converge%s: worst scaled residual %.3g (tolerance %.3g) in cell %d, equation %s; "
             "balance errors %.3g %.3g %.3g", cycle ? " (a 2-cycle)" : "", norm, m->tol_rel, worst,
             fs_equation_name(m, weq), bal[0], bal[1], bal[2]);
    CM_FAIL(CM_NOT_CONVERGED, "%s", w->fail_msg);
}

/* The start-of-step snapshot of the owned cells (fs_sim_step_begin takes the whole one). */
static int begin(fs_mpi_sim *w)
{
    fs_sim *s = w->s;
    const fs_mpi_part *p = w->p;
    CM_TRY(fs_sim_step_begin(s));
    const fs_sec *sec = fs_sim_part_secs(s);
    memcpy(w->x_old, fs_sim_pv(s) + NV * (size_t)p->c0, sizeof(double) * NV * (size_t)w->nl);
    memcpy(w->st_old, fs_sim_states(s) + p->c0, sizeof(int) * (size_t)w->nl);
    for (int c = p->c0; c < p->c1; c++)
        for (int k = 0; k < NA; k++) w->acc_old[NA * (size_t)(c - p->c0) + k] = k < w->q ? sec[c].acc[k] : 0;
    w->step_iters = 0;
    return CM_OK;
}

/* fs_sim.c accept_step: time, balances (reduced), the next dt. inv_before: the inventory at
 * the step's start; dt_req: the length asked for before landing. */
static void accept(fs_mpi_sim *w, const double *inv_before, double dt_req)
{
    fs_sim *s = w->s;
    const fs_model *m = w->m;
    const fs_mpi_part *p = w->p;
    const double *vol = cm_mesh_volumes(m->mesh);
    const fs_sec *sec = fs_sim_part_secs(s);
    double dt = fs_sim_dt(s);
    /* the step's net inflow from the last residual's local terms, at the accepted state:
     * local = V (M - M_old) - dt Q - reaction + dt F_boundary, so inflow = V (M - M_old) - local
     * (fs_sim.c step_inflow's terms) */
    double mine[NA] = {0}, in[NA], inv[NA], inv0[NA], cum_dummy[NA];
    for (int c = p->c0; c < p->c1; c++)
        for (int k = 0; k < w->q; k++) {
            size_t i = NA * (size_t)(c - p->c0) + k;
            mine[k] += vol[c] * (sec[c].acc[k] - w->acc_old[i]) - w->loc0[i];
        }
    MPI_Allreduce(mine, in, NA, MPI_DOUBLE, MPI_SUM, p->comm);
    fs_mpi_sim_inventory(w, inv);
    fs_sim_get_cum(s, inv0, cum_dummy);
    fs_counters k = *fs_sim_counters(s);
    k.steps++;
    for (int e = 0; e < w->q; e++) {
        w->inflow_cum[e] += in[e];
        w->throughput[e] += fabs(in[e]);
        double scale = fs_sim_part_balance_scale(s, e, inv[e], w->throughput[e]);
        double e_step = fabs(inv[e] - inv_before[e] - in[e]) / scale;
        if (e_step > k.balance_step_worst[e]) k.balance_step_worst[e] = e_step;
        k.balance_cum[e] = fabs(inv[e] - inv0[e] - w->inflow_cum[e]) / scale;
    }
    fs_sim_set_counters(s, &k);
    fs_sim_set_cum(s, inv0, w->inflow_cum);
    /* fs_sim.c accept_step: grow after easy steps, within the regrowth ceiling after a cut;
     * a step that lands on an output or the stop time ends the ceiling */
    int landed = fs_sim_time(s) + dt >= fs_sim_part_next_output(s) * (1 - 1e-12);
    double ndt = dt_req;
    if (w->step_iters <= m->iter_grow && dt >= dt_req * (1 - 1e-9)) ndt = dt_req * m->dt_grow;
    if (w->cap_left > 0) {
        ndt = fmin(ndt, fmax(w->dt_cap, dt_req));
        w->cap_left--;
    }
    if (landed) w->cap_left = 0;
    w->dt_last = dt;
    fs_sim_set_time(s, fs_sim_time(s) + dt, fmin(ndt, m->dt_max_s));
}

int fs_mpi_sim_step(fs_mpi_sim *w)
{
    fs_sim *s = w->s;
    const fs_model *m = w->m;
    const fs_mpi_part *p = w->p;
    double tw = cm_wall_s(), t = fs_sim_time(s), dt_req = fs_sim_dt(s), inv_before[NA];
    CM_TRY(begin(w));
    fs_mpi_sim_inventory(w, inv_before);
    memcpy(w->inv_before, inv_before, sizeof inv_before);
    int cuts = 0;
    for (;;) {
        int conv = 0;
        int rc = newton(w, &conv);
        if (rc == CM_OK && conv) {
            accept(w, inv_before, dt_req);
            fs_counters k = *fs_sim_counters(s);
            k.wall_newton_s += cm_wall_s() - tw;
            fs_sim_set_counters(s, &k);
            return CM_OK;
        }
        double dt = fs_sim_dt(s);
        if (rc < 0 && rc != CM_ERR_NUMERIC) { fs_sim_set_time(s, t, dt_req); return rc; }
        char why[1024];
        snprintf(why, sizeof why, "%s", cm_error_msg());
        if (p->rank == 0 && getenv("HBSIM_DEBUG")) fprintf(stderr, "    cut at t=%.6g dt=%.3g: %s\n", t, dt, why); /* as fs_sim.c */
        /* restore the owned cells and their ghosts, cut */
        memcpy(fs_sim_pv(s) + NV * (size_t)p->c0, w->x_old, sizeof(double) * NV * (size_t)w->nl);
        memcpy(fs_sim_states(s) + p->c0, w->st_old, sizeof(int) * (size_t)w->nl);
        fs_sec *sec = fs_sim_part_secs(s);
        int rr = CM_OK;
        for (int c = p->c0; c < p->c1 && rr == CM_OK; c++) {
            rr = fs_secondary(m, &fs_sim_cellrefs(s)[c], fs_sim_states(s)[c], fs_sim_pv(s) + NV * (size_t)c, &sec[c]);
            if (rr) cm_error_prefix("cell %d (state %s)", c, fs_state_name(fs_sim_states(s)[c]));
        }
        rr = cm_mpi_agree(p->comm, rr);
        if (rr == CM_OK) rr = cm_mpi_agree(p->comm, exchange(w));
        if (rr) return rr;
        fs_counters k = *fs_sim_counters(s);
        k.cuts++;
        fs_sim_set_counters(s, &k);
        cuts++;
        w->dt_cap = 0.5 * dt; /* fs_sim.c fs_sim_step: the regrowth ceiling */
        w->cap_left = FS_CAP_STEPS;
        dt_req = dt * m->dt_cut;
        fs_sim_set_time(s, t, dt_req);
        if (cuts > m->max_cuts || dt_req < m->dt_min_s) {
            k.wall_newton_s += cm_wall_s() - tw;
            fs_sim_set_counters(s, &k);
            CM_FAIL(CM_NOT_CONVERGED, "time step could not converge at t = %.6g s after %d cuts (dt = %.3g s): %s",
                    t, cuts, dt, why);
        }
        CM_TRY(begin(w));
    }
}
