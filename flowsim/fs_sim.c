/* fs_sim.c - residual, Jacobian, Newton and time stepping (see fs_sim.h). */
#include "fs_sim.h"
#include "fs_props.h"
#include "fs_initial.h"
#include "fs_well.h"
#include "fs_rate_table.h"
#include "common/fsutil.h"
#include "common/sparse.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NV FS_NEQ_MAX  /* PV stride per cell */
#define NA FS_NEQ_MAX  /* accumulation stride per cell */
/* Potential difference (Pa) over which upstream weighting is smoothed. 5 Pa (0.05 Pa
 * before; 10 Pa before that, when the pressure increments were 1e-8 P, comparable with it):
 * in cases/field-class1-rz.ini the tiny well-column cells at the top of the gas zone
 * (0.006 m3, pressure below the well's, a near-static gas-water column: every vertical
 * connection near dPhi = 0) made Newton cycle with updates of 0.05-0.1 Pa, the width
 * itself, and a scaled residual stuck at ~1e-4: from its 2.5-day state 0.05 Pa needed
 * > 545 steps of 128 s (70 cuts) for the next 0.5 day, 5 Pa 36 steps (8 cuts); Stefan
 * front scene to 10 days 511 steps / 12 cuts -> 491 / 0; bench-rz-2400 the same steps and
 * Newton iterations, saturations within 1e-8. The flux differs from full upstream only
 * within a few UPW_PA of stagnation, where it is itself of the order of K A / D lambda
 * UPW_PA. */
#define UPW_PA 5.0
/* ... and where only one of the two cells holds the phase (field-class3-rz, see
 * fs_upstream_weight). */
#define UPW_PA_MIN 0.05
#define FS_AMG_REUSE 12 /* see fs_sim_create (3 when each step built its own hierarchy) */
/* Inexact Newton (Eisenstat & Walker 1996, SIAM J. Sci. Comput. 17(1), choice 2 with gamma
 * 0.9, alpha 2 and their safeguard): the iterative linear solve of Newton iteration k stops
 * at the relative residual eta_k = 0.9 (|R_k| / |R_k-1|)^2, at most FS_ETA_MAX (the first
 * iteration of a step) and at least 1e-10 (the solver's own default, used for every solve
 * before), |R| the scaled residual norm Newton tests. The solution's accuracy is Newton's
 * (its tolerances are unchanged); the quadratic ratio tightens the solve as Newton
 * converges. cases/field-class3-rz.ini, 180 days: CPR-GMRES ~77 iterations a solve to 1e-10
 * (85 % of the run), CPU 206 -> 122 s, Newton 1120 -> 1170, V_P within 4e-4, M_W 2e-3
 * (the step sequence differs). HBSIM_NEWTON_FORCING overrides (0: off). Direct solvers
 * ignore it. */
#define FS_ETA_MAX 1e-4
/* Accepted steps after a cut during which the step may not grow beyond half the length
 * that failed (fs_sim_step, accept_step): FS_CAP_STEPS (fs_sim.h, shared with the MPI
 * flavour) = 8 steps of half the failed length cover 4 times the length that failed before
 * it is tried again. */
#define INC_P 1e-10  /* relative pressure increment of the numerical Jacobian: well below UPW_PA */

/* The secondaries flux() reads, as one vector: their changes under each PV increment of a
 * cell (fs_sim.c jacobian) are what the chain rule of flux_jac needs. */
enum { FI_PA, FI_PG, FI_SA, FI_SG, FI_RA, FI_RG, FI_LA, FI_LG, FI_XA, FI_YG, FI_XS, FI_HA, FI_HG, FI_T, FI_CD, FI_KF, FI_N };

typedef struct { int conn; int other; int is_c1; } adj_t;

struct fs_sim {
    const fs_model *m;
    int n, neq;
    int *st, *st_old;
    double *x, *x_old;
    fs_sec *sec;
    double *acc_old;          /* n*neq per volume */
    fs_cellref *cr;
    fs_sec *bsec;             /* ghost cell of each boundary face cell (n_bnd blocks) */
    int *bsec_off;            /* offset of boundary b's ghost cells */
    /* connection data */
    const cm_conn *conn;
    int n_conn;
    int *adj_ptr;
    adj_t *adj;
    /* linear system */
    cm_sparse *J;
    cm_linsolver *ls;
    int *ls_pidx;             /* pressure column of each cell block for CPR-AMG (ls_pressure_index) */
    double *ls_dpdx;          /* and dP/dx of that column */
    long *slot_d, *slot_12, *slot_21;
    double *R, *dx;
    /* time */
    double t, dt;
    int *flips;               /* switches of each cell in the current step */
    fs_counters k;
    double inv0[NA], inflow_cum[NA], inflow_step[NA], throughput[NA];
    double dt_last;           /* length of the last accepted step */
    char fail_msg[512];
    double t_stop;            /* steps land here (scene end time by default) */
    int no_out_landing;       /* 1: steps do not land on the scene's output times */
    double *mech_buf;         /* queued mechanics update, 7 arrays of n */
    int mech_has[7], mech_pending;
    int debug;                /* HBSIM_DEBUG=1: print every phase switch */
    double xhm;               /* CH4 mass fraction of hydrate */
    double energy_cap;        /* grains' heat capacity for 10 K, J: the energy balance scale */
    double bal_floor[NA];     /* the balance scale's floor per equation (balance_scale): the
                                 per-cell floors of the scaled residual summed over the cells */
    /* the step in progress (fs_sim_step_begin .. accepted) */
    int in_step;
    int step_iters;           /* Newton iterations taken on it so far */
    double dt_req;            /* dt asked for before landing on an output/stop time */
    double dt_cap;            /* after a cut: the growth ceiling, half the length that failed (0: none) */
    int cap_left;             /* accepted steps it still holds for (accept_step) */
    double inv_before[NA];    /* inventory at its start */
    double *src_q, *src_h;    /* per source: its rate (kg/s, W) and enthalpy over the step being
                                 solved (time tables, fs_rate_table.h); set by newton() */
    double *well_msum;        /* per well: sum of WI kfac lambda_t over its cells at the current iterate */
    /* per cell, its boundary faces (boundary, face pairs) and its [source]s, in the order of
     * the model's lists (so sums keep their order): local_terms runs (neq + 1) times per cell
     * and Jacobian, and scanning every face of every boundary there was 12 % of a 3D 30^3
     * run (a 900-face boundary) */
    int *cb_ptr, (*cb)[2];
    int *cs_ptr, *cs;
    /* the terms of the last residual(): each cell's local terms (n*NA) and each
     * connection's flux (n_conn*NA), the Jacobian's unperturbed values (it follows the
     * residual at the same iterate, newton) */
    double *loc0, *flx0;
    /* each cell's property evaluations at its iterate (apply_update), which the Jacobian's
     * perturbations reuse where their inputs did not move (fs_sec_memo) */
    fs_sec_memo *memo;
    int amg_reuse;            /* set-ups that may reuse the last fresh AMG hierarchy */
    int amg_across;           /* ... across time steps (else each step's first set-up is fresh) */
    double eta_max;           /* inexact Newton: largest linear forcing term (0: every solve to the solver's 1e-10) */
    double *dsec;             /* jacobian: each cell's secondaries' changes per unit PV increment (n q FI_N) */
    int jac_flux_fd;          /* HBSIM_JAC_FLUX_FD=1: flux derivatives by differences (jacobian) */
    int jac_direct;           /* the connection blocks of J are distinct: jacobian writes every entry (no clear) */
};

const fs_model *fs_sim_model(const fs_sim *s) { return s->m; }
static void source_rates(fs_sim *s);
static int make_solver(fs_sim *s);

int fs_sim_n_cells(const fs_sim *s) { return s->n; }
double fs_sim_time(const fs_sim *s) { return s->t; }
double fs_sim_dt(const fs_sim *s) { return s->dt; }
double fs_sim_dt_last(const fs_sim *s) { return s->dt_last; }
void fs_sim_set_counters(fs_sim *s, const fs_counters *k) { s->k = *k; }
const fs_counters *fs_sim_counters(const fs_sim *s) { return &s->k; }
const fs_sec *fs_sim_sec(const fs_sim *s, int c) { return &s->sec[c]; }
int fs_sim_cell_state(const fs_sim *s, int c) { return s->st[c]; }
double *fs_sim_pv(fs_sim *s) { return s->x; }
int *fs_sim_states(fs_sim *s) { return s->st; }
int *fs_sim_flips(fs_sim *s) { return s->flips; }
void fs_sim_set_time(fs_sim *s, double t, double dt) { s->t = t; s->dt = dt; }
void fs_sim_set_steps(fs_sim *s, long steps) { s->k.steps = steps; }

void fs_sim_free(fs_sim *s)
{
    if (!s) return;
    free(s->st); free(s->st_old); free(s->x); free(s->x_old); free(s->sec); free(s->acc_old);
    free(s->cr); free(s->bsec); free(s->bsec_off); free(s->adj_ptr); free(s->adj);
    cm_linsolver_free(s->ls);
    free(s->ls_pidx);
    free(s->ls_dpdx);
    cm_sparse_free(s->J);
    free(s->mech_buf);
    free(s->well_msum);
    free(s->src_q); free(s->src_h);
    free(s->cb_ptr); free(s->cb); free(s->cs_ptr); free(s->cs);
    free(s->loc0); free(s->flx0); free(s->memo); free(s->dsec);
    free(s->slot_d); free(s->slot_12); free(s->slot_21); free(s->R); free(s->dx); free(s->flips);
    free(s);
}

static int build_matrix(fs_sim *s)
{
    int n = s->n, q = s->neq, nc = s->n_conn;
    long npairs = (long)q * q * (n + 2L * nc);
    int *r = malloc(sizeof(int) * (size_t)npairs), *c = malloc(sizeof(int) * (size_t)npairs);
    if (!r || !c) { free(r); free(c); CM_FAIL(CM_ERR_NOMEM, "out of memory for the Jacobian pattern"); }
    long k = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < q; a++)
            for (int b = 0; b < q; b++) { r[k] = q * i + a; c[k] = q * i + b; k++; }
    for (int e = 0; e < nc; e++) {
        int i = s->conn[e].c1, j = s->conn[e].c2;
        for (int a = 0; a < q; a++)
            for (int b = 0; b < q; b++) {
                r[k] = q * i + a; c[k] = q * j + b; k++;
                r[k] = q * j + a; c[k] = q * i + b; k++;
            }
    }
    int rc = cm_sparse_create(n * q, k, r, c, &s->J);
    free(r);
    free(c);
    if (rc) return rc;
    s->slot_d = malloc(sizeof(long) * (size_t)(n * q * q));
    s->slot_12 = malloc(sizeof(long) * (size_t)(nc * q * q + 1));
    s->slot_21 = malloc(sizeof(long) * (size_t)(nc * q * q + 1));
    s->dsec = malloc(sizeof(double) * (size_t)n * q * FI_N);
    if (!s->slot_d || !s->slot_12 || !s->slot_21 || !s->dsec) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    for (int i = 0; i < n; i++)
        for (int a = 0; a < q; a++)
            for (int b = 0; b < q; b++)
                s->slot_d[(i * q + a) * q + b] = cm_sparse_slot(s->J, q * i + a, q * i + b);
    for (int e = 0; e < nc; e++) {
        int i = s->conn[e].c1, j = s->conn[e].c2;
        for (int a = 0; a < q; a++)
            for (int b = 0; b < q; b++) {
                s->slot_12[(e * q + a) * q + b] = cm_sparse_slot(s->J, q * i + a, q * j + b);
                s->slot_21[(e * q + a) * q + b] = cm_sparse_slot(s->J, q * j + a, q * i + b);
            }
    }
    /* every entry of J is in one cell block or one connection block (no two connections of
     * the same two cells, none of a cell with itself): jacobian then writes each entry
     * instead of clearing J first */
    s->jac_direct = cm_sparse_nnz(s->J) == (long)q * q * (n + 2L * nc);
    /* the solver (make_solver, which fs_sim_reset calls too): GMRES restart 90 instead of 30
     * (ignored by the direct solvers): on days 30-120 of
     * cases/field-class3-rz.ini (232 solves, 10080 cells) the CPR GMRES took 87 iterations
     * a solve with 30, 61 with 90; the whole 2-year run 577 -> 324 s CPU, results the same
     * to 1e-10; the Krylov basis is 90 vectors of n (22 MB there); block ILU on the cell
     * blocks (ignored by direct solvers) */
    CM_TRY(make_solver(s));
    if (s->m->linear == CM_LS_CPR_AMG) {
        s->ls_pidx = malloc(sizeof(int) * (size_t)n);
        s->ls_dpdx = malloc(sizeof(double) * (size_t)n);
        if (!s->ls_pidx || !s->ls_dpdx) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    }
    return CM_OK;
}

/*
 * The pressure-like unknown of every cell block, for the CPR-AMG pressure stage: its
 * column in the block (the PVs depend on the phase state, fs_pv_kind):
 *   - the pressure PV where the state has one (all states but AGH, IGH and QuP);
 *   - else the temperature PV (AGH, IGH with heat on): on the hydrate equilibrium
 *     P = P_eq(T), so the cell's pressure, which the fluxes see, moves with its
 *     temperature column: that column carries the elliptic pressure coupling through a
 *     dissociating zone. Leaving these blocks to the ILU stage instead (-1) was as good at
 *     1e4 cells (19-21 GMRES iterations a solve, ILU-GMRES 101-107) but not at 1e5, where
 *     the dissociating AGH band is ~60 cells wide: 349 iterations. Its pressure change is
 *     dP_eq/dT times the temperature's (passed along, so that the stage's unknown is a
 *     pressure everywhere: without it, CPR-GMRES did not converge at 1e5 cells);
 *   - else -1 (QuP: P and T pinned at the quadruple point, only saturations; AGH/IGH
 *     without heat): the block is left to the ILU stage.
 */
static int ls_pressure_index(fs_sim *s)
{
    if (!s->ls_pidx) return CM_OK;
    const int q = s->neq;
    for (int i = 0; i < s->n; i++) {
        int p = -1;
        for (int j = 0; j < q && p < 0; j++) if (fs_pv_kind(s->m, s->st[i], j) == 0) p = j;
        double dpdx = 1;
        for (int j = 0; j < q && p < 0; j++)
            if (fs_pv_kind(s->m, s->st[i], j) == 2) {
                double peq;
                p = j;
                if (fs_pr_hyd_peq(s->m, s->sec[i].t, s->sec[i].x_s, &peq, &dpdx) || !(dpdx > 0)) p = -1;
            }
        s->ls_pidx[i] = p;
        s->ls_dpdx[i] = p >= 0 ? dpdx : 1;
    }
    return cm_linsolver_set_pressure_index(s->ls, s->ls_pidx, s->ls_dpdx);
}

/* Each cell's boundary faces and sources (cb_ptr/cb, cs_ptr/cs): counting sort by cell, the
 * model's order kept within a cell. Returns nonzero when out of memory. */
static int cell_lists(fs_sim *s)
{
    const fs_model *m = s->m;
    int n = s->n, nb = 0;
    for (int b = 0; b < m->n_bnd; b++) nb += m->bnd[b].n;
    s->cb_ptr = calloc((size_t)n + 1, sizeof(int));
    s->cb = malloc(sizeof *s->cb * (size_t)(nb + 1));
    s->cs_ptr = calloc((size_t)n + 1, sizeof(int));
    s->cs = malloc(sizeof(int) * (size_t)(m->n_src + 1));
    int *fill = calloc((size_t)n + 1, sizeof(int));
    if (!s->cb_ptr || !s->cb || !s->cs_ptr || !s->cs || !fill) { free(fill); return 1; }
    for (int b = 0; b < m->n_bnd; b++)
        for (int f = 0; f < m->bnd[b].n; f++) s->cb_ptr[m->bnd[b].cells[f] + 1]++;
    for (int c = 0; c < n; c++) s->cb_ptr[c + 1] += s->cb_ptr[c];
    for (int b = 0; b < m->n_bnd; b++)
        for (int f = 0; f < m->bnd[b].n; f++) {
            int c = m->bnd[b].cells[f], k = s->cb_ptr[c] + fill[c]++;
            s->cb[k][0] = b;
            s->cb[k][1] = f;
        }
    memset(fill, 0, sizeof(int) * (size_t)(n + 1));
    for (int i = 0; i < m->n_src; i++) s->cs_ptr[m->src[i].cell + 1]++;
    for (int c = 0; c < n; c++) s->cs_ptr[c + 1] += s->cs_ptr[c];
    for (int i = 0; i < m->n_src; i++) { int c = m->src[i].cell; s->cs[s->cs_ptr[c] + fill[c]++] = i; }
    free(fill);
    return 0;
}

static int sim_create(const fs_model *m, int with_linear, fs_sim **out);
int fs_sim_create(const fs_model *m, fs_sim **out) { return sim_create(m, 1, out); }
int fs_sim_part_create_bare(const fs_model *m, fs_sim **out) { return sim_create(m, 0, out); }

static int sim_create(const fs_model *m, int with_linear, fs_sim **out)
{
    *out = NULL;
    fs_sim *s = calloc(1, sizeof *s);
    if (!s) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    s->m = m;
    s->n = m->n_cells;
    s->neq = m->neq;
    int n = s->n;
    s->conn = cm_mesh_conns(m->mesh);
    s->n_conn = cm_mesh_n_conns(m->mesh);
    s->st = calloc((size_t)n, sizeof(int));
    s->st_old = calloc((size_t)n, sizeof(int));
    s->x = calloc((size_t)n * NV, sizeof(double));
    s->x_old = calloc((size_t)n * NV, sizeof(double));
    s->sec = calloc((size_t)n, sizeof(fs_sec));
    s->acc_old = calloc((size_t)n * NA, sizeof(double));
    s->cr = calloc((size_t)n, sizeof(fs_cellref));
    s->R = calloc((size_t)n * NA, sizeof(double));
    s->dx = calloc((size_t)n * NA, sizeof(double));
    s->flips = calloc((size_t)n, sizeof(int));
    s->src_q = calloc((size_t)m->n_src + 1, sizeof(double));
    s->src_h = calloc((size_t)m->n_src + 1, sizeof(double));
    s->adj_ptr = calloc((size_t)n + 1, sizeof(int));
    s->adj = calloc((size_t)(2 * s->n_conn + 1), sizeof(adj_t));
    int nb = 0;
    for (int b = 0; b < m->n_bnd; b++) nb += m->bnd[b].n;
    s->bsec = calloc((size_t)(nb + 1), sizeof(fs_sec));
    s->bsec_off = calloc((size_t)(m->n_bnd + 1), sizeof(int));
    s->well_msum = calloc((size_t)(m->n_well + 1), sizeof(double));
    s->loc0 = calloc((size_t)n * NA, sizeof(double));
    s->flx0 = calloc((size_t)(s->n_conn + 1) * NA, sizeof(double));
    s->memo = malloc((size_t)n * sizeof(fs_sec_memo));
    for (int c = 0; s->memo && c < n; c++) fs_sec_memo_clear(&s->memo[c]);
    if (!s->loc0 || !s->flx0 || !s->memo || !s->st || !s->st_old || !s->x || !s->x_old || !s->sec || !s->acc_old || !s->cr || !s->R ||
        !s->dx || !s->flips || !s->adj_ptr || !s->adj || !s->bsec || !s->bsec_off || !s->well_msum) {
        fs_sim_free(s);
        CM_FAIL(CM_ERR_NOMEM, "out of memory for %d cells", n);
    }
    {
        int *cp = NULL, *ce = NULL;
        int rc = cm_mesh_cell_conns(m->mesh, &cp, &ce);
        if (rc) { fs_sim_free(s); return rc; }
        memcpy(s->adj_ptr, cp, sizeof(int) * ((size_t)n + 1));
        for (int c = 0; c < n; c++)
            for (int a = cp[c]; a < cp[c + 1]; a++) {
                int e = ce[a], c1 = s->conn[e].c1 == c;
                s->adj[a] = (adj_t){e, c1 ? s->conn[e].c2 : s->conn[e].c1, c1};
            }
        free(cp);
        free(ce);
    }
    for (int b = 0, o = 0; b < m->n_bnd; b++) { s->bsec_off[b] = o; o += m->bnd[b].n; }
    if (cell_lists(s)) { fs_sim_free(s); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    for (int c = 0; c < n; c++) {
        s->cr[c].mat = &m->mat[m->cell_mat[c]];
        s->cr[c].phi_ref = s->cr[c].mat->phi0;
        s->cr[c].kfac_mech = 1.0;
        s->cr[c].pc_scale = 1.0;
        s->cr[c].comp_1_pa = s->cr[c].mat->comp_1_pa;
        s->cr[c].expan_1_k = s->cr[c].mat->expan_1_k;
    }
    /* AMG hierarchy reuse only on 3D-like meshes, more than 2.5 connections a cell (a 2D
     * grid has ~2, a 3D one ~3): on the r-z cases/field-class3-rz.ini building at every
     * Newton iteration costs fewer instructions (callgrind, days 730-760: 31.2e9 -> 27.9e9;
     * GMRES 44 -> 40 a solve) and less CPU (days 0-60: 40.6 -> 35.3 s), where bench-3d-30
     * keeps it (2.03 s against 2.29 s without); HBSIM_AMG_REUSE overrides. Before
     * make_solver (build_matrix), which passes it to the solver. */
    const int reuse_default = (double)s->n_conn > 2.5 * s->n ? FS_AMG_REUSE : 0;
    s->amg_reuse = getenv("HBSIM_AMG_REUSE") ? atoi(getenv("HBSIM_AMG_REUSE")) : reuse_default;
    if (s->amg_reuse < 0) s->amg_reuse = 0;
    /* ... and kept across time steps there (a step no longer starts with a fresh one):
     * bench-3d-30, 4 -> 1 AMG set-ups in 12 Newton iterations, GMRES iterations 76 -> 78;
     * HBSIM_AMG_ACROSS=0 builds one at each step's first iteration as before */
    s->amg_across = getenv("HBSIM_AMG_ACROSS") ? atoi(getenv("HBSIM_AMG_ACROSS")) == 1 : reuse_default > 0;
    int rc = with_linear ? build_matrix(s) : CM_OK;
    if (rc) { fs_sim_free(s); return rc; }
    s->dt = m->dt_init_s;
    s->t_stop = m->t_end_s;
    s->xhm = fs_pr_hydrate_xm();
    const double *vol = cm_mesh_volumes(m->mesh);
    for (int c = 0; c < n; c++) {
        const fs_material *mt = s->cr[c].mat;
        if (!m->cell_fixed || !m->cell_fixed[c]) {
            s->energy_cap += vol[c] * (1 - mt->phi0) * mt->rho_r * mt->c_r * 10.0;
            for (int k = 0; k < m->neq; k++) if (k != m->eq_e) s->bal_floor[k] += vol[c] * 1.0; /* resid_norm's floor_k */
        }
    }
    if (m->eq_e >= 0 && m->eq_e < NA) s->bal_floor[m->eq_e] = s->energy_cap;
    s->debug = getenv("HBSIM_DEBUG") ? atoi(getenv("HBSIM_DEBUG")) : 0;
    s->eta_max = getenv("HBSIM_NEWTON_FORCING") ? atof(getenv("HBSIM_NEWTON_FORCING")) : FS_ETA_MAX;
    if (!(s->eta_max > 0 && s->eta_max < 1)) s->eta_max = 0;
    s->jac_flux_fd = getenv("HBSIM_JAC_FLUX_FD") && atoi(getenv("HBSIM_JAC_FLUX_FD")) == 1;
    *out = s;
    return CM_OK;
}

/* The linear solver for s->J with the model's settings (build_matrix, fs_sim_reset). */
static int make_solver(fs_sim *s)
{
    CM_TRY(cm_linsolver_create(s->m->linear, s->J, &s->ls));
    CM_TRY(cm_linsolver_set_pressure_solver(s->ls, s->m->cpr_pressure));
    CM_TRY(cm_linsolver_set_pressure_reuse(s->ls, s->amg_reuse));
    /* GMRES keeps its preconditioned vectors on 3D-like meshes (amg_reuse's rule): one fewer
     * CPR application a solve, bench-3d-30 88 -> 76 (the fields within 3e-9 relative, 12
     * Newton iterations). Not on the 2D / r-z ones: on cases/field-class3-rz.ini the rounding
     * it changes moved Newton's counts (1978 -> 2003 iterations, 346 -> 354 steps; V_P +1.8e-4)
     * for 2.8 % less CPU, so they keep the default's numbers bit for bit */
    CM_TRY(cm_linsolver_set_gmres_keep(s->ls, (double)s->n_conn > 2.5 * s->n));
    CM_TRY(cm_linsolver_set_pressure_weights(s->ls, s->m->cpr_weights));
    CM_TRY(cm_linsolver_set_pressure_sweeps(s->ls, s->m->amg_sweeps));
    CM_TRY(cm_linsolver_set_iter(s->ls, 0, 0, 90)); /* build_matrix says why 90 */
    CM_TRY(cm_linsolver_set_block(s->ls, s->neq));
    /* The block ILU (CPR's second stage) with level-1 fill on 2D-like meshes (at most 2.5
     * connections a cell, the AMG reuse's rule): the 7-point ILU of a 5-point stencil.
     * cases/field-class3-rz.ini days 730-760 (restarted from the 2-year state): GMRES 41.4
     * -> 21.8 iterations a solve, 3.43 -> 2.53 s user CPU; level 2 19.1 a solve for the
     * same CPU, level 3 15.0 and 3.24 s; other cell orderings (z fastest, r reversed, by
     * pressure) within 3 % of the natural one at level 0, z fastest 27.4 at level 1. On
     * bench-3d-30 level 1 saves 10 % of the iterations for a third more linear-solve time:
     * 3D-like meshes keep ILU(0). docs/physics-flow.md 3.3 (session 10). */
    const int like3d = (double)s->n_conn > 2.5 * s->n;
    const int fill = s->m->ilu_fill >= 0 ? s->m->ilu_fill : like3d ? 0 : 1;
    /* ... and its factors applied in single precision there (ilu_single = -1, auto): the same
     * window 2.15-2.35 -> 2.07-2.10 s user CPU, three runs each; the 2-year run 132.3 ->
     * 117.7 s side by side (docs/physics-flow.md 3.3) */
    const int single = s->m->ilu_single >= 0 ? s->m->ilu_single : !like3d;
    CM_TRY(cm_linsolver_set_ilu_single(s->ls, single));
    return cm_linsolver_set_ilu_fill(s->ls, fill);
}

int fs_sim_reset(fs_sim *s, const fs_sim *p)
{
    if (s->m != p->m || p->in_step) CM_FAIL(CM_ERR_INTERNAL, "fs_sim_reset: another model's simulation, or one mid-step");
    fs_sim own = *s;
    *s = *p; /* every value: time, counters, balances, settings, the step's bookkeeping */
    /* s's own buffers back, holding p's contents; the pattern, its slots, the adjacency
     * and the per-cell face and source lists are the model's (the same in both) */
    int n = p->n, nb = 0;
    for (int b = 0; b < p->m->n_bnd; b++) nb += p->m->bnd[b].n;
#define OWN(f, count) do { s->f = own.f; memcpy(s->f, p->f, sizeof *s->f * (size_t)(count)); } while (0)
    OWN(st, n); OWN(st_old, n); OWN(x, (size_t)n * NV); OWN(x_old, (size_t)n * NV); OWN(sec, n);
    OWN(acc_old, (size_t)n * NA); OWN(cr, n); OWN(bsec, nb + 1); OWN(R, (size_t)n * NA); OWN(dx, (size_t)n * NA);
    OWN(flips, n); OWN(src_q, p->m->n_src + 1); OWN(src_h, p->m->n_src + 1); OWN(well_msum, p->m->n_well + 1);
    OWN(loc0, (size_t)n * NA); OWN(flx0, (size_t)(p->n_conn + 1) * NA); OWN(memo, n);
#undef OWN
    s->bsec_off = own.bsec_off; s->adj_ptr = own.adj_ptr; s->adj = own.adj;
    s->dsec = own.dsec; /* scratch of jacobian(), rewritten before it is read */
    s->J = own.J; s->slot_d = own.slot_d; s->slot_12 = own.slot_12; s->slot_21 = own.slot_21;
    s->cb_ptr = own.cb_ptr; s->cb = own.cb; s->cs_ptr = own.cs_ptr; s->cs = own.cs;
    s->ls_pidx = own.ls_pidx; s->ls_dpdx = own.ls_dpdx;
    /* a queued mechanics update: p's, in s's buffer (none queued: the buffer is unread) */
    s->mech_buf = own.mech_buf;
    if (p->mech_buf) {
        if (!s->mech_buf) s->mech_buf = malloc(sizeof(double) * (size_t)n * 7);
        if (!s->mech_buf) { s->ls = own.ls; CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
        memcpy(s->mech_buf, p->mech_buf, sizeof(double) * (size_t)n * 7);
    }
    /* the linear solver as new: KLU forgets its pivot order, the others are made again
     * (and so is one s gave away: fs_sim_swap_solver) */
    s->ls = own.ls;
    if (!s->ls || !cm_linsolver_forget(s->ls)) {
        cm_linsolver_free(s->ls);
        s->ls = NULL;
        CM_TRY(make_solver(s));
    }
    return CM_OK;
}

cm_linsolver *fs_sim_swap_solver(fs_sim *s, cm_linsolver *ls)
{
    cm_linsolver *own = s->ls;
    s->ls = ls;
    return own;
}

/* Secondaries of a fixed state (initial or boundary) at temperature t_k, pressure p. */
static int fixed_to_pv(const fs_model *m, const fs_cellref *cr, const fs_fixed_state *f, double p,
                       double t_k, double *x)
{
    fs_sec v;
    fs_fixed_seed(f, p, t_k, &v);
    fs_pack(m, f->state, &v, x);
    fs_sec chk;
    return fs_secondary(m, cr, f->state, x, &chk);
}

int fs_sim_refresh(fs_sim *s)
{
    for (int c = 0; c < s->n; c++) {
        int rc = fs_secondary_memo(s->m, &s->cr[c], s->st[c], &s->x[NV * c], &s->sec[c], NULL, &s->memo[c]);
        if (rc) { cm_error_prefix("cell %d (state %s)", c, fs_state_name(s->st[c])); return rc; }
    }
    return CM_OK;
}

int fs_sim_init(fs_sim *s)
{
    const fs_model *m = s->m;
    const double *ctr = cm_mesh_centers(m->mesh);
    double ztop = -HUGE_VAL;
    for (int c = 0; c < s->n; c++) ztop = fmax(ztop, ctr[3 * c + 2]);
    const double rho_w = 1000.0;
    for (int c = 0; c < s->n && m->init_field; c++) { /* per-cell states (fs_initial.h) */
        const fs_init_field *f = m->init_field;
        s->st[c] = f->state[c];
        s->cr[c].t_fixed = f->t_k[c];
        s->cr[c].p_ref = f->p_ref[c];
        s->cr[c].t_ref = f->t_k[c];
        memcpy(&s->x[NV * c], &f->pv[NV * c], sizeof(double) * NV);
    }
    for (int c = 0; c < s->n && !m->init_field; c++) {
        double depth = ztop - ctr[3 * c + 2];
        double p = m->init.p_pa, t = m->init.t_k;
        if (m->hydrostatic) p += rho_w * m->gravity * depth; /* refined by the first steps */
        t += m->geotherm_k_per_m * depth;
        s->st[c] = m->init.state;
        s->cr[c].t_fixed = t;
        s->cr[c].p_ref = p;
        s->cr[c].t_ref = t;
        int rc = fixed_to_pv(m, &s->cr[c], &m->init, p, t, &s->x[NV * c]);
        if (rc) { cm_error_prefix("initial state of cell %d", c); return rc; }
    }
    for (int b = 0; b < m->n_bnd; b++) {
        const fs_boundary *bd = &m->bnd[b];
        for (int f = 0; f < bd->n; f++) {
            int c = bd->cells[f];
            if (bd->st.state == FS_STATE_INITIAL) {
                double tg;
                CM_TRY(fs_initial_face_ghost(m, c, bd->face, bd->dist[f], &s->bsec[s->bsec_off[b] + f], &tg));
                continue;
            }
            fs_cellref cr = s->cr[c];
            double x[NV];
            cr.t_fixed = bd->st.t_k;
            cr.p_ref = bd->st.p_pa > 0 ? bd->st.p_pa : s->cr[c].p_ref;
            CM_TRY(fixed_to_pv(m, &cr, &bd->st, bd->st.p_pa, bd->st.t_k, x));
            CM_TRY(fs_secondary(m, &cr, bd->st.state, x, &s->bsec[s->bsec_off[b] + f]));
        }
    }
    CM_TRY(fs_sim_refresh(s));
    fs_sim_inventory(s, s->inv0);
    memset(s->inflow_cum, 0, sizeof s->inflow_cum);
    s->t = 0;
    s->dt = m->dt_init_s;
    source_rates(s);
    return CM_OK;
}

void fs_sim_inventory(const fs_sim *s, double inv[FS_NEQ_MAX])
{
    const double *vol = cm_mesh_volumes(s->m->mesh);
    const unsigned char *fx = s->m->cell_fixed;
    for (int q = 0; q < NA; q++) inv[q] = 0;
    for (int c = 0; c < s->n; c++)
        if (!fx || !fx[c]) /* an inactive element is outside the balance: its flux in is inflow */
            for (int q = 0; q < s->neq; q++) inv[q] += vol[c] * s->sec[c].acc[q];
}

void fs_sim_get_cum(const fs_sim *s, double inv0[FS_NEQ_MAX], double inflow[FS_NEQ_MAX])
{
    memcpy(inv0, s->inv0, sizeof s->inv0);
    memcpy(inflow, s->inflow_cum, sizeof s->inflow_cum);
}
void fs_sim_set_cum(fs_sim *s, const double inv0[FS_NEQ_MAX], const double inflow[FS_NEQ_MAX])
{
    memcpy(s->inv0, inv0, sizeof s->inv0);
    memcpy(s->inflow_cum, inflow, sizeof s->inflow_cum);
}

fs_cellref *fs_sim_cellrefs(fs_sim *s) { return s->cr; }
void fs_sim_set_stop(fs_sim *s, double t_stop_s) { s->t_stop = t_stop_s; }
void fs_sim_set_output_landing(fs_sim *s, int on) { s->no_out_landing = !on; }

int fs_sim_queue_mech(fs_sim *s, const fs_mech_update *mu)
{
    int n = s->n;
    if (!s->mech_buf) {
        s->mech_buf = calloc((size_t)n * 7, sizeof(double));
        if (!s->mech_buf) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    }
    const double *src[7] = {mu->phi, mu->p_ref, mu->t_ref, mu->c_fs, mu->c_t, mu->kfac, mu->pc_scale};
    for (int k = 0; k < 7; k++) {
        s->mech_has[k] = src[k] != NULL;
        if (src[k]) memcpy(s->mech_buf + (size_t)k * n, src[k], sizeof(double) * (size_t)n);
    }
    for (int c = 0; c < n; c++)
        if (mu->phi && !(mu->phi[c] > 0 && mu->phi[c] < 1))
            CM_FAIL(CM_ERR_INPUT, "mechanics porosity of cell %d is %g, expected 0 < phi < 1", c, mu->phi[c]);
    s->mech_pending = 1;
    return CM_OK;
}

/* Apply a queued mechanics update to the cell references. */
static void apply_mech(fs_sim *s)
{
    int n = s->n;
    const double *b = s->mech_buf;
    for (int c = 0; c < n; c++) {
        fs_cellref *cr = &s->cr[c];
        if (s->mech_has[0]) cr->phi_ref = b[c];
        if (s->mech_has[1]) cr->p_ref = b[(size_t)n + c];
        if (s->mech_has[2]) cr->t_ref = b[2 * (size_t)n + c];
        cr->comp_1_pa = s->mech_has[3] ? b[3 * (size_t)n + c] / cr->phi_ref : 0.0;
        cr->expan_1_k = s->mech_has[4] ? b[4 * (size_t)n + c] / cr->phi_ref : 0.0;
        if (s->mech_has[5]) cr->kfac_mech = b[5 * (size_t)n + c];
        if (s->mech_has[6]) cr->pc_scale = b[6 * (size_t)n + c];
        cr->use_peff = 1;
    }
    s->mech_pending = 0;
}

/* ---- fluxes ------------------------------------------------------------------------ */

/* Upstream weight of cell a for a phase of mobilities lam_a, lam_b and potential difference
 * dphi = Phi_b - Phi_a (fs_sim.h). The width u is UPW_PA where the two mobilities are equal
 * (4 lam_a lam_b / (lam_a + lam_b)^2 = 1; 1/3 of the way at a ratio of 10) and falls smoothly
 * to UPW_PA_MIN as one of them vanishes. Why: inside the smoothing the downstream cell's
 * mobility carries a share wb of the flux, so a cell without the phase exports it (up to 0.14 K A / D lam u
 * at |dphi| ~ u). At the 5 Pa that field-class1-rz's near-static gas-water column needs
 * (both cells hold both phases there), that export at the HL's dissociation front
 * and its edges in field-class3-rz (AGH <-> AqG cells beside hydrate-free or gas-free
 * neighbours) left Newton cycling at a scaled residual of ~8e-4 in the cell (HBSIM_DEBUG=2:
 * cell 2859, AGH, at the HL base, 10 iterations, cut). cases/field-class3-rz.ini flow only,
 * 180 days, steps / Newton / cuts: 5 Pa everywhere 191 / 1120 / 17, 0.05 Pa everywhere
 * 151 / 806 / 5, this width 150 / 836 / 8 (4 cuts of each in the first second); V_P
 * 5.811e6, 5.821e6, 5.823e6 kg (the methane thermodynamics defaults moved nothing here:
 * Moridis + Peng-Robinson 958 Newton against 962 on the 84-row mesh). */
double fs_upstream_weight(double dphi, double lam_a, double lam_b)
{
    double ls = lam_a + lam_b;
    double both = ls > 0 ? 4.0 * lam_a * lam_b / (ls * ls) : 0.0;
    double u = UPW_PA_MIN + (UPW_PA - UPW_PA_MIN) * both;
    return 0.5 * (1.0 - tanh(dphi / u));
}

/* Flux from a to b (kg/s per component, W) across a face: geometry da, db (distance of each
 * centre to the face), area, cos_up of a->b, permeabilities ka, kb normal to the face; F holds
 * NA (FS_NEQ_MAX) slots, the first neq set. */
static void flux(const fs_model *m, const fs_sec *a, const fs_sec *b, double da, double db, double area,
                 double cos_up, double ka, double kb, double *F)
{
    double D = da + db;
    double kh = D / (da / ka + (db > 0 ? db / kb : 0.0));
    memset(F, 0, sizeof(double) * NA); /* every caller passes NA slots: inline stores, not a memset call per flux */
    for (int p = 0; p < 2 && kh > 0; p++) {
        if (a->lam[p] <= 0 && b->lam[p] <= 0) continue;
        double sa = a->s[p] > 0 ? a->s[p] : 0, sb = b->s[p] > 0 ? b->s[p] : 0;
        double rho = sa + sb > 0 ? (sa * a->rho[p] + sb * b->rho[p]) / (sa + sb) : 0.5 * (a->rho[p] + b->rho[p]);
        double pa = p == 0 ? a->p_a : a->p_g, pb = p == 0 ? b->p_a : b->p_g;
        double dphi = pb - pa + rho * m->gravity * cos_up * D; /* Phi_b - Phi_a */
        /* Upstream weighting, smoothed over |dPhi| of a few UPW_PA: full upstream beyond
         * that (TOUGH), but C-infinity at stagnation, where a sharp switch makes the flux
         * kinked and Newton converge only linearly (seen at a Dirichlet face holding the
         * pressure of a gas-bearing cell). The flux there is < 1e-6 of a typical one. */
        double wa = fs_upstream_weight(dphi, a->lam[p], b->lam[p]); /* weight of a: 1 when a -> b */
        double wb = 1.0 - wa;
        double la = a->lam[p] * wa, lb = b->lam[p] * wb;
        double c = -kh * area * dphi / D;                       /* fp = c (la + lb), a -> b */
        double xa = p == 0 ? a->x_ma : a->y_mg, xb = p == 0 ? b->x_ma : b->y_mg;
        double sa_ = p == 0 ? a->x_s : 0, sb_ = p == 0 ? b->x_s : 0; /* salt rides the aqueous phase */
        F[FS_EQ_W] += c * (la * (1 - xa - sa_) + lb * (1 - xb - sb_));
        F[FS_EQ_M] += c * (la * xa + lb * xb);
        if (m->salt) F[m->eq_s] += c * (la * sa_ + lb * sb_);
        if (m->heat) F[m->eq_e] += c * (la * a->h[p] + lb * b->h[p]);
    }
    if (m->heat) {
        double lh = D / (da / a->cond + (db > 0 ? db / b->cond : 0.0));
        F[m->eq_e] += -lh * area * (b->t - a->t) / D;
    }
}

static void conn_flux(const fs_sim *s, int e, const fs_sec *a, const fs_sec *b, double *F)
{
    const cm_conn *q = &s->conn[e];
    double ka = s->cr[q->c1].mat->k_m2[q->axis] * a->kfac;
    double kb = s->cr[q->c2].mat->k_m2[q->axis] * b->kfac;
    flux(s->m, a, b, q->d1_m, q->d2_m, q->area_m2, q->cos_up, ka, kb, F);
}

/* Boundary flux into the domain... expressed as flux from cell (a) to ghost (b). */
static void bnd_flux(const fs_sim *s, int bi, int f, const fs_sec *a, double *F)
{
    const fs_boundary *bd = &s->m->bnd[bi];
    int c = bd->cells[f];
    const fs_sec *g = &s->bsec[s->bsec_off[bi] + f];
    int axis = bd->face / 2;
    double k = s->cr[c].mat->k_m2[axis];
    double cos_up = axis == 2 ? (bd->face == CM_FACE_ZMAX ? 1.0 : -1.0) : 0.0;
    /* a heat-only face passes zero permeability: the harmonic mean is then 0, no Darcy flux */
    double ka = bd->mass_flow ? k * a->kfac : 0.0;
    flux(s->m, a, g, bd->dist[f], 0.0, bd->area[f], cos_up, ka, k * g->kfac, F);
}

/* The well term of cell c with secondaries v (kg/s, W; positive into the cell, so <= 0 for
 * the mass equations), and the phase masses produced (kg/s, >= 0) when phase != NULL.
 * Rate control: the sum of the well's mobilities is the current iterate's (well_msum) with
 * this cell's own term taken at v, so that the numerical Jacobian sees the cell's share move. */
static void well_source(const fs_sim *s, int c, const fs_sec *v, double *Q, double *phase)
{
    const fs_model *m = s->m;
    int wi = m->cell_well[c], i = m->cell_well_slot[c];
    const fs_well *w = &m->well[wi];
    double msum = 0, q[2];
    if (w->control == FS_WELL_RATE)
        msum = s->well_msum[wi] - fs_well_mobility(w, i, &s->sec[c]) + fs_well_mobility(w, i, v);
    fs_well_phase_rates(m, w, i, v, msum, q);
    for (int k = 0; k < s->neq; k++) Q[k] = 0;
    Q[FS_EQ_W] = -(q[0] * (1 - v->x_ma - v->x_s) + q[1] * (1 - v->y_mg));
    Q[FS_EQ_M] = -(q[0] * v->x_ma + q[1] * v->y_mg);
    if (m->salt) Q[m->eq_s] = -q[0] * v->x_s;
    if (m->heat) Q[m->eq_e] = -(q[0] * v->h[FS_A] + q[1] * v->h[FS_G]) + w->heat_w_per_m * w->len_m[i];
    if (phase) { phase[0] = q[0]; phase[1] = q[1]; }
}

/* The rate wells' mobility sums at the current iterate (s->sec). */
static void well_sums(const fs_sim *s)
{
    const fs_model *m = s->m;
    for (int wi = 0; wi < m->n_well; wi++) {
        const fs_well *w = &m->well[wi];
        double sum = 0;
        for (int i = 0; i < w->n; i++) sum += fs_well_mobility(w, i, &s->sec[w->cells[i]]);
        s->well_msum[wi] = sum;
    }
}

/* Each source's rate and injection enthalpy over the step [t, t + dt] being solved: the
 * constant ones, or the exact means of a time table (flowsim/fs_rate_table.h). Kept after
 * the step is accepted, so its balances and production use the same rates. */
static void source_rates(fs_sim *s)
{
    const fs_model *m = s->m;
    for (int i = 0; i < m->n_src; i++) {
        const fs_source *src = &m->src[i];
        s->src_q[i] = src->kind == FS_SRC_HEAT ? src->heat_w : src->rate_kg_s;
        s->src_h[i] = src->inj_h_j_kg;
        if (src->tab_n < 2) continue;
        const double *tt = m->src_tab + 3 * src->tab_off, *tq = tt + src->tab_n, *th = tq + src->tab_n;
        double t0 = s->t, t1 = s->t + s->dt;
        s->src_q[i] = fs_rate_table_mean(tt, tq, src->tab_n, t0, t1);
        double mq = fs_rate_table_integral(tt, tq, src->tab_n, t0, t1);
        /* energy = integral of q h; per kg injected, its mean (h itself when q keeps one value) */
        s->src_h[i] = mq != 0 ? fs_rate_table_product_integral(tt, tq, th, src->tab_n, t0, t1) / mq
                              : fs_rate_table_mean(tt, th, src->tab_n, t0, t1);
    }
}

/* Source terms of cell c (kg/s, W; positive into the cell). */
/* Source i's terms at secondaries v (kg/s, W; positive into the cell), added to Q. */
static void source_term(const fs_sim *s, int i, const fs_sec *v, double *Q)
{
    const fs_model *m = s->m;
    const fs_source *src = &m->src[i];
    double q_src = s->src_q[i]; /* kg/s or W over this step (source_rates) */
    if (src->kind == FS_SRC_HEAT) { Q[m->eq_e] += q_src; return; }
    double rate[2];
    if (src->kind == FS_SRC_MASS) {
        if (q_src > 0) { /* injection of one component at a given enthalpy */
            Q[src->inj_component] += q_src;
            if (m->heat) Q[m->eq_e] += q_src * s->src_h[i];
            return;
        }
        double lt = v->lam[0] + v->lam[1];
        double fa = lt > 0 ? v->lam[0] / lt : (v->s[FS_A] > v->s[FS_G] ? 1.0 : 0.0);
        rate[0] = q_src * fa;
        rate[1] = q_src * (1 - fa);
    } else { /* deliverability: q = PI lambda (P - P_wb), production only (fs_well.h) */
        fs_well_deliverability(src->pi_m3, v, src->p_wb_pa, rate);
        rate[0] = -rate[0];
        rate[1] = -rate[1];
    }
    Q[FS_EQ_W] += rate[0] * (1 - v->x_ma - v->x_s) + rate[1] * (1 - v->y_mg);
    Q[FS_EQ_M] += rate[0] * v->x_ma + rate[1] * v->y_mg;
    if (m->salt) Q[m->eq_s] += rate[0] * v->x_s;
    if (m->heat) Q[m->eq_e] += rate[0] * v->h[FS_A] + rate[1] * v->h[FS_G];
}

static void sources(const fs_sim *s, int c, const fs_sec *v, double *Q)
{
    const fs_model *m = s->m;
    for (int q = 0; q < s->neq; q++) Q[q] = 0;
    for (int l = s->cs_ptr[c]; l < s->cs_ptr[c + 1]; l++) source_term(s, s->cs[l], v, Q);
    if (m->n_well && m->cell_well[c] >= 0) {
        double qw[NA];
        well_source(s, c, v, qw, NULL);
        for (int q = 0; q < s->neq; q++) Q[q] += qw[q];
    }
}

/* Local residual pieces of cell c with its secondaries v (all terms except neighbour fluxes):
 * accumulation change, boundary fluxes and sources. */
static void local_terms(const fs_sim *s, int c, const fs_sec *v, double *R)
{
    const double *vol = cm_mesh_volumes(s->m->mesh);
    double Q[NA], F[NA];
    sources(s, c, v, Q);
    for (int q = 0; q < s->neq; q++) R[q] = vol[c] * (v->acc[q] - s->acc_old[NA * c + q]) - s->dt * Q[q];
    if (s->m->kinetic) { /* hydrate mass change q_kin turns into water and methane */
        const double xhm = s->xhm, r = s->dt * vol[c] * v->q_kin;
        R[s->m->eq_h] -= r;
        R[FS_EQ_M] += r * xhm;
        R[FS_EQ_W] += r * (1 - xhm);
    }
    for (int l = s->cb_ptr[c]; l < s->cb_ptr[c + 1]; l++) {
        bnd_flux(s, s->cb[l][0], s->cb[l][1], v, F);
        for (int q = 0; q < s->neq; q++) R[q] += s->dt * F[q];
    }
}

/* Full residual; also the net inflow over the step (boundaries and sources). */
static void residual(fs_sim *s)
{
    int q = s->neq;
    well_sums(s);
    for (int c = 0; c < s->n; c++) {
        local_terms(s, c, &s->sec[c], &s->loc0[NA * c]);
        memcpy(&s->R[q * c], &s->loc0[NA * c], sizeof(double) * (size_t)q);
    }
    for (int e = 0; e < s->n_conn; e++) {
        int a = s->conn[e].c1, b = s->conn[e].c2;
        double *F = &s->flx0[NA * e];
        conn_flux(s, e, &s->sec[a], &s->sec[b], F);
        for (int k = 0; k < q; k++) { s->R[q * a + k] += s->dt * F[k]; s->R[q * b + k] -= s->dt * F[k]; }
    }
    const unsigned char *fx = s->m->cell_fixed;
    for (int c = 0; fx && c < s->n; c++) /* an inactive element's equation is dx = 0 */
        if (fx[c]) memset(&s->R[q * c], 0, sizeof(double) * (size_t)q);
}

/* The fluxes from inactive elements into active cells over the step (kg, J per equation;
 * their net inflow to the balance, as a boundary's). */
static void fixed_inflow(const fs_sim *s, double dt, double *in)
{
    const unsigned char *fx = s->m->cell_fixed;
    double F[NA];
    for (int e = 0; fx && e < s->n_conn; e++) {
        int a = s->conn[e].c1, b = s->conn[e].c2;
        if (fx[a] == fx[b]) continue;
        conn_flux(s, e, &s->sec[a], &s->sec[b], F); /* a -> b */
        for (int k = 0; k < s->neq; k++) in[k] += (fx[a] ? dt : -dt) * F[k];
    }
}

/* Rows of inactive elements in the Jacobian: the identity (dx = 0 with R = 0). */
static void fixed_rows(fs_sim *s)
{
    const unsigned char *fx = s->m->cell_fixed;
    const int q = s->neq;
    double *val = cm_sparse_values(s->J);
    for (int c = 0; fx && c < s->n; c++) {
        if (!fx[c]) continue;
        for (int k = 0; k < q; k++)
            for (int j = 0; j < q; j++) val[s->slot_d[(c * q + k) * q + j]] = k == j ? 1.0 : 0.0;
        for (int a = s->adj_ptr[c]; a < s->adj_ptr[c + 1]; a++) {
            const adj_t *ad = &s->adj[a];
            int e = ad->conn;
            for (int k = 0; k < q; k++)
                for (int j = 0; j < q; j++) /* row c, the other cell's columns */
                    val[ad->is_c1 ? s->slot_12[(e * q + k) * q + j] : s->slot_21[(e * q + k) * q + j]] = 0.0;
        }
    }
}

/* Net inflow (boundaries + sources) over the current step, per equation. */
static void step_inflow(const fs_sim *s, double *in)
{
    double Q[NA], F[NA];
    for (int k = 0; k < NA; k++) in[k] = 0;
    well_sums(s);
    const double *vol = cm_mesh_volumes(s->m->mesh);
    for (int c = 0; c < s->n; c++) {
        sources(s, c, &s->sec[c], Q);
        for (int k = 0; k < s->neq; k++) in[k] += s->dt * Q[k];
        if (s->m->kinetic) { /* the reaction moves mass between components (sum zero) */
            double r = s->dt * vol[c] * s->sec[c].q_kin;
            in[s->m->eq_h] += r;
            in[FS_EQ_M] -= r * s->xhm;
            in[FS_EQ_W] -= r * (1 - s->xhm);
        }
    }
    for (int b = 0; b < s->m->n_bnd; b++)
        for (int f = 0; f < s->m->bnd[b].n; f++) {
            bnd_flux(s, b, f, &s->sec[s->m->bnd[b].cells[f]], F);
            for (int k = 0; k < s->neq; k++) in[k] -= s->dt * F[k];
        }
    fixed_inflow(s, s->dt, in);
}

/* Increment for PV j of cell c (TOUGH-style relative increments): direction keeps the value
 * inside its range. Where the pressure is P_eq(T) (AGH, IGH: T is the PV) the temperature
 * increment is sized by the pressure it moves, 1e-8 P / (dP_eq/dT): a plain 1e-8 T moves P by
 * ~3 Pa (dP_eq/dT ~ 1 MPa/K), comparable with the upstream smoothing width UPW_PA, and the
 * one-sided difference then misses the flux derivative by tens of percent (seen as Newton
 * converging linearly, residual sign alternating, in the AGH front cell of verify-stefan). */
static double increment(const fs_model *m, int st, int j, double x, const fs_sec *v)
{
    int kind = fs_pv_kind(m, st, j);
    if (kind == 0) return INC_P * fmax(fabs(x), 1e5);
    if (kind == 2 && (st == FS_AGH || st == FS_IGH)) {
        double peq, dpdt;
        if (fs_pr_hyd_peq(m, x, v->x_s, &peq, &dpdt) == CM_OK && dpdt > 0)
            return -fmin(INC_P * fmax(peq, 1e5) / dpdt, 1e-8 * fabs(x));
    }
    if (kind == 2) return -1e-8 * fmax(fabs(x), 1.0);
    return x > 0.5 ? -1e-8 : 1e-8;
}


/* ---- the Jacobian's flux derivatives ------------------------------------------------ */

/* flux_fields: the vector of the secondaries flux() reads (FI_* above) */

static void flux_fields(const fs_sec *v, double *f)
{
    f[FI_PA] = v->p_a; f[FI_PG] = v->p_g; f[FI_SA] = v->s[FS_A]; f[FI_SG] = v->s[FS_G];
    f[FI_RA] = v->rho[FS_A]; f[FI_RG] = v->rho[FS_G]; f[FI_LA] = v->lam[FS_A]; f[FI_LG] = v->lam[FS_G];
    f[FI_XA] = v->x_ma; f[FI_YG] = v->y_mg; f[FI_XS] = v->x_s; f[FI_HA] = v->h[FS_A]; f[FI_HG] = v->h[FS_G];
    f[FI_T] = v->t; f[FI_CD] = v->cond; f[FI_KF] = v->kfac;
}

/* The derivatives of conn_flux(e, a, b) by the PVs of its two cells: Ja[k * q + j] =
 * dF_k / dx_j of c1, Jb of c2, by the chain rule through the secondaries, whose changes per
 * unit PV increment are dA[j * FI_N + f] (c1) and dB (c2): the one-sided differences of
 * jacobian's perturbed states. Term for term the derivative of flux() above (forward mode,
 * one derivative slot per PV of either cell: 0..q-1 c1's, q..2q-1 c2's). Why: the difference
 * of a full flux evaluation per perturbed state was 2q conn_flux calls a connection, 32 % of
 * the Jacobian of bench-3d-30 (callgrind); the derivative of the smoothed upstream weight is
 * exact here, where the one-sided difference of a 1e-10 P increment saw it to ~1e-3 Pa /
 * UPW_PA. Tested against central differences of the residual (tests/flowsim/test_fs_jacobian.c). */
static inline __attribute__((always_inline)) void flux_jac_q(const fs_sim *s, int e, const fs_sec *a, const fs_sec *b,
                                                             const double *dA, const double *dB, double *Ja, double *Jb,
                                                             const int q)
{
    const fs_model *m = s->m;
    const cm_conn *cn = &s->conn[e];
    enum { ND = 2 * NA };
    double dF[NA][ND];
    memset(dF, 0, sizeof dF);
    const double da = cn->d1_m, db = cn->d2_m, D = da + db, area = cn->area_m2;
    const double k1 = s->cr[cn->c1].mat->k_m2[cn->axis], k2 = s->cr[cn->c2].mat->k_m2[cn->axis];
    const double ka = k1 * a->kfac, kb = k2 * b->kfac;
    const double kh = D / (da / ka + (db > 0 ? db / kb : 0.0));
    for (int p = 0; p < 2 && kh > 0; p++) {
        const int ip = p == 0 ? FI_PA : FI_PG, is = p == 0 ? FI_SA : FI_SG, ir = FI_RA + p, il = FI_LA + p;
        const int ix = p == 0 ? FI_XA : FI_YG, ih = FI_HA + p;
        const double lam_a = a->lam[p], lam_b = b->lam[p];
        int moves = lam_a > 0 || lam_b > 0; /* flux() skips the phase: its derivative too, unless a mobility moves */
        for (int j = 0; j < q && !moves; j++) moves = dA[j * FI_N + il] != 0 || dB[j * FI_N + il] != 0;
        if (!moves) continue;
        double dkh[ND], drho[ND], ddphi[ND];
        const double kk = kh * kh / D;
        _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) {
            dkh[j] = kk * da / (ka * ka) * k1 * dA[j * FI_N + FI_KF];
            dkh[q + j] = db > 0 ? kk * db / (kb * kb) * k2 * dB[j * FI_N + FI_KF] : 0.0;
        }
        const double sa = a->s[p] > 0 ? a->s[p] : 0, sb = b->s[p] > 0 ? b->s[p] : 0, S = sa + sb;
        double rho;
        if (S > 0) {
            rho = (sa * a->rho[p] + sb * b->rho[p]) / S;
            const double fa = a->s[p] > 0 ? (a->rho[p] - rho) / S : 0, fb = b->s[p] > 0 ? (b->rho[p] - rho) / S : 0;
            _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) {
                drho[j] = sa / S * dA[j * FI_N + ir] + fa * dA[j * FI_N + is];
                drho[q + j] = sb / S * dB[j * FI_N + ir] + fb * dB[j * FI_N + is];
            }
        } else {
            rho = 0.5 * (a->rho[p] + b->rho[p]);
            _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) { drho[j] = 0.5 * dA[j * FI_N + ir]; drho[q + j] = 0.5 * dB[j * FI_N + ir]; }
        }
        const double gcd = m->gravity * cn->cos_up * D;
        const double dphi = (p == 0 ? b->p_a - a->p_a : b->p_g - a->p_g) + rho * gcd;
        _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) {
            ddphi[j] = -dA[j * FI_N + ip] + gcd * drho[j];
            ddphi[q + j] = dB[j * FI_N + ip] + gcd * drho[q + j];
        }
        /* fs_upstream_weight and its derivative: u = UPW_PA_MIN + (UPW_PA - UPW_PA_MIN) both */
        const double ls = lam_a + lam_b;
        const double both = ls > 0 ? 4.0 * lam_a * lam_b / (ls * ls) : 0.0;
        const double u = UPW_PA_MIN + (UPW_PA - UPW_PA_MIN) * both;
        const double ba = ls > 0 ? 4.0 * lam_b * (lam_b - lam_a) / (ls * ls * ls) : 0.0; /* d both / d lam_a */
        const double bb = ls > 0 ? 4.0 * lam_a * (lam_a - lam_b) / (ls * ls * ls) : 0.0;
        const double th = tanh(dphi / u), wa = 0.5 * (1.0 - th), wb = 1.0 - wa;
        const double gz = -0.5 * (1.0 - th * th) / u;                  /* d wa / d dphi */
        const double gu = -gz * dphi / u * (UPW_PA - UPW_PA_MIN);      /* d wa / d both */
        const double c = -kh * area * dphi / D;                         /* F_k = c (lam_a wa Y_a + lam_b wb Y_b) */
        const double ckh = -area * dphi / D, cdp = -kh * area / D;      /* dc / dkh, dc / d dphi */
        const double xa = p == 0 ? a->x_ma : a->y_mg, xb = p == 0 ? b->x_ma : b->y_mg;
        const double ssa = p == 0 ? a->x_s : 0, ssb = p == 0 ? b->x_s : 0;
        /* per equation k: Y_a, Y_b and their PV derivatives' field (the components it rides) */
        for (int k = 0; k < q; k++) {
            double ya, yb;
            int f1, f2 = -1;
            double s1 = 1, s2 = 1;
            if (k == FS_EQ_W) { ya = 1 - xa - ssa; yb = 1 - xb - ssb; f1 = ix; s1 = -1; if (p == 0 && m->salt) { f2 = FI_XS; s2 = -1; } }
            else if (k == FS_EQ_M) { ya = xa; yb = xb; f1 = ix; }
            else if (m->salt && k == m->eq_s) { ya = ssa; yb = ssb; f1 = FI_XS; if (p != 0) s1 = 0; }
            else if (m->heat && k == m->eq_e) { ya = a->h[p]; yb = b->h[p]; f1 = ih; }
            else continue; /* the hydrate component of the kinetic model does not flow */
            const double A = lam_a * wa * ya + lam_b * wb * yb, B = lam_a * ya - lam_b * yb; /* dA / dwa = B */
            const double pd = cdp * A + c * B * gz;                  /* dF / d dphi */
            const double pla = c * (wa * ya + B * gu * ba);          /* dF / d lam_a */
            const double plb = c * (wb * yb + B * gu * bb);          /* dF / d lam_b */
            const double pkh = ckh * A;                              /* dF / d kh */
            const double pya = c * lam_a * wa, pyb = c * lam_b * wb;  /* dF / d Y_a, d Y_b */
            _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) {
                const double *ga = &dA[j * FI_N], *gb = &dB[j * FI_N];
                const double dya = s1 * ga[f1] + (f2 >= 0 ? s2 * ga[f2] : 0.0);
                const double dyb = s1 * gb[f1] + (f2 >= 0 ? s2 * gb[f2] : 0.0);
                dF[k][j] += pd * ddphi[j] + pla * ga[il] + pkh * dkh[j] + pya * dya;
                dF[k][q + j] += pd * ddphi[q + j] + plb * gb[il] + pkh * dkh[q + j] + pyb * dyb;
            }
        }
    }
    if (m->heat) { /* conduction: F_e += -lh A (T_b - T_a) / D */
        const double lh = D / (da / a->cond + (db > 0 ? db / b->cond : 0.0)), dT = b->t - a->t, kk = lh * lh / D;
        _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) {
            const double dla_ = kk * da / (a->cond * a->cond) * dA[j * FI_N + FI_CD];
            const double dlb_ = db > 0 ? kk * db / (b->cond * b->cond) * dB[j * FI_N + FI_CD] : 0.0;
            dF[m->eq_e][j] += -area / D * (dla_ * dT - lh * dA[j * FI_N + FI_T]);
            dF[m->eq_e][q + j] += -area / D * (dlb_ * dT + lh * dB[j * FI_N + FI_T]);
        }
    }
    for (int k = 0; k < q; k++)
        _Pragma("GCC unroll 5")
        for (int j = 0; j < q; j++) { Ja[k * q + j] = dF[k][j]; Jb[k * q + j] = dF[k][q + j]; }
}

/* flux_jac_q with the usual equation counts as constants (its loops unrolled: the generic
 * loops were 2.2e3 instructions a connection on bench-3d-30, callgrind) */
static void flux_jac(const fs_sim *s, int e, const fs_sec *a, const fs_sec *b, const double *dA, const double *dB,
                     double *Ja, double *Jb)
{
    switch (s->neq) {
    case 3: flux_jac_q(s, e, a, b, dA, dB, Ja, Jb, 3); break;
    case 2: flux_jac_q(s, e, a, b, dA, dB, Ja, Jb, 2); break;
    default: flux_jac_q(s, e, a, b, dA, dB, Ja, Jb, s->neq); break;
    }
}

/* The Jacobian at the iterate of the last residual() (its local terms and fluxes are the
 * unperturbed values: computing them again here was 1 / (neq + 1) of the flux and
 * local-term work): one perturbed state of each cell per primary variable, whose one-sided
 * differences give the cell's local terms' column and its secondaries' changes (dsec);
 * each connection's flux derivatives are then flux_jac's, by the chain rule through those
 * changes (HBSIM_JAC_FLUX_FD=1: the one-sided difference of a full flux evaluation per
 * perturbed state instead, as before). */
static int jacobian(fs_sim *s)
{
    const int q = s->neq;
    double *val = cm_sparse_values(s->J);
    double R1[NA], F1[NA], f0[FI_N], f1[FI_N];
    fs_sec pert;
    const unsigned char *fx = s->m->cell_fixed;
    const int fd_flux = s->jac_flux_fd;
    /* Without the clear (jac_direct): the first contribution to an entry is written as
     * 0.0 + d (0.0 - d), the bits the clear and the += gave, signed zeros included; entries
     * nothing writes (a held cell's blocks) are set to 0 below or by fixed_rows. Clearing
     * 13 MB a Newton iteration on bench-3d-30 was 1.2 % of its instructions (callgrind). */
    const int direct = s->jac_direct && !fd_flux;
    if (!direct) cm_sparse_zero(s->J);
    for (int c = 0; c < s->n; c++) {
        double *dsec = &s->dsec[(size_t)c * q * FI_N];
        if (fx && fx[c]) { /* held: its columns multiply dx = 0 */
            memset(dsec, 0, sizeof(double) * (size_t)q * FI_N);
            continue;
        }
        const double *R0 = &s->loc0[NA * c];
        if (!fd_flux) flux_fields(&s->sec[c], f0);
        for (int j = 0; j < q; j++) {
            double xs[NV];
            memcpy(xs, &s->x[NV * c], sizeof xs);
            double h = increment(s->m, s->st[c], j, xs[j], &s->sec[c]);
            xs[j] += h;
            int rc = fs_secondary_memo(s->m, &s->cr[c], s->st[c], xs, &pert, &s->memo[c], NULL);
            if (rc) { /* try the other direction */
                xs[j] -= 2 * h;
                h = -h;
                rc = fs_secondary_memo(s->m, &s->cr[c], s->st[c], xs, &pert, &s->memo[c], NULL);
                if (rc) { cm_error_prefix("Jacobian, cell %d (state %s)", c, fs_state_name(s->st[c])); return rc; }
            }
            local_terms(s, c, &pert, R1);
            if (direct)
                for (int k = 0; k < q; k++) val[s->slot_d[(c * q + k) * q + j]] = 0.0 + (R1[k] - R0[k]) / h;
            else
                for (int k = 0; k < q; k++) val[s->slot_d[(c * q + k) * q + j]] += (R1[k] - R0[k]) / h;
            if (!fd_flux) {
                flux_fields(&pert, f1);
                for (int f = 0; f < FI_N; f++) dsec[j * FI_N + f] = (f1[f] - f0[f]) / h;
                continue;
            }
            for (int a = s->adj_ptr[c]; a < s->adj_ptr[c + 1]; a++) {
                const adj_t *ad = &s->adj[a];
                int e = ad->conn, o = ad->other;
                const double *F0 = &s->flx0[NA * e];
                if (ad->is_c1) conn_flux(s, e, &pert, &s->sec[o], F1);
                else conn_flux(s, e, &s->sec[o], &pert, F1);
                double sg = ad->is_c1 ? 1.0 : -1.0; /* flux leaves c when c is c1 */
                for (int k = 0; k < q; k++) {
                    double d = s->dt * (F1[k] - F0[k]) / h;
                    val[s->slot_d[(c * q + k) * q + j]] += sg * d;
                    /* row of the other cell, column of c's PV j */
                    long sl = ad->is_c1 ? s->slot_21[(e * q + k) * q + j] : s->slot_12[(e * q + k) * q + j];
                    val[sl] -= sg * d;
                }
            }
        }
    }
    for (int e = 0; !fd_flux && e < s->n_conn; e++) {
        const int a = s->conn[e].c1, b = s->conn[e].c2;
        const int ha = !fx || !fx[a], hb = !fx || !fx[b];
        if (!ha && !hb) continue; /* both rows are fixed_rows' */
        double Ja[NA * NA], Jb[NA * NA];
        flux_jac(s, e, &s->sec[a], &s->sec[b], &s->dsec[(size_t)a * q * FI_N], &s->dsec[(size_t)b * q * FI_N], Ja, Jb);
        /* R_a += dt F, R_b -= dt F */
        if (direct) {
            for (int k = 0; k < q; k++)
                for (int j = 0; j < q; j++) {
                    const long o = (long)(e * q + k) * q + j;
                    const double da = s->dt * Ja[k * q + j], db = s->dt * Jb[k * q + j];
                    if (ha) val[s->slot_d[(a * q + k) * q + j]] += da;
                    val[s->slot_21[o]] = ha ? 0.0 - da : 0.0; /* row b, column a */
                    val[s->slot_12[o]] = hb ? 0.0 + db : 0.0; /* row a, column b (fixed_rows' when a is held) */
                    if (hb) val[s->slot_d[(b * q + k) * q + j]] -= db;
                }
            continue;
        }
        for (int k = 0; k < q; k++)
            for (int j = 0; j < q; j++) {
                const long o = (long)(e * q + k) * q + j;
                if (ha) {
                    const double d = s->dt * Ja[k * q + j];
                    val[s->slot_d[(a * q + k) * q + j]] += d;
                    val[s->slot_21[o]] -= d;
                }
                if (hb) {
                    const double d = s->dt * Jb[k * q + j];
                    val[s->slot_12[o]] += d;
                    val[s->slot_d[(b * q + k) * q + j]] -= d;
                }
            }
    }
    fixed_rows(s);
    return CM_OK;
}

int fs_sim_linearise(fs_sim *s, const double **R, cm_sparse **J)
{
    if (!s->in_step) CM_FAIL(CM_ERR_INTERNAL, "fs_sim_linearise: no step begun");
    source_rates(s);
    residual(s);
    *R = s->R;
    if (J) {
        CM_TRY(jacobian(s));
        *J = s->J;
    }
    return CM_OK;
}

/* The balance scale of equation k (kg, J), for an inventory inv_k and a throughput
 * thr_k: the largest amount the run has held or moved, at least the sum over the cells of
 * the scaled residual's floors (bal_floor). One scale for what Newton enforces (resid_norm)
 * and what the summary reports (accept_step): before, Newton divided |sum R| by
 * sum_c V_c max(|M_c|, floor_k), on field-class1-rz 1.6x the reported scale for methane
 * (the 1 kg/m3 floor over the water-filled overburden), so a sub-step could pass Newton at
 * 1e-9 and report 1.27e-9. Energy: its inventory relative to 0 degC can be small, so not the
 * initial one but the grains' heat capacity for 10 K (energy_cap). */
static double balance_scale(const fs_sim *s, int k, double inv_k, double thr_k)
{
    double sc = fmax(fmax(fabs(inv_k), thr_k), s->bal_floor[k]);
    if (k != s->m->eq_e) sc = fmax(sc, fabs(s->inv0[k]));
    return fmax(sc, 1e-300);
}

/* Scaled residual norm and the worst cell; the balance per equation that Newton enforces
 * (docs/physics-flow.md 3.3): the larger of the step's own balance error |sum R| (= its
 * inventory change minus its net inflow) and the run's closure after the step,
 * |inv_before - inv0 - inflow_cum + sum R| (the same error the summary's balance_cumulative
 * and production closure report), both over balance_scale. Why the closure: per-step errors
 * within the tolerance add up over the run's sub-steps, and Newton's last remainder has
 * one sign while the physics moves one way (field-class1-rz session 8: 28 sub-steps of one
 * call, each <= 1.27e-9, added to a closure of -1.54e-8); bounding the closure itself makes
 * the run's closure <= balance_tol_rel by construction, at the cost of another Newton
 * iteration on the sub-steps that would carry it over. A closure already beyond the
 * tolerance at the step's start (a state of older binaries) cannot be undone by a step:
 * then only the step's own error counts. */
static double resid_norm(const fs_sim *s, int *worst, int *weq, double *bal_rel)
{
    const double *vol = cm_mesh_volumes(s->m->mesh);
    double mx = 0;
    double sum[NA] = {0}, inv[NA] = {0};
    *worst = 0;
    *weq = 0;
    const unsigned char *fx = s->m->cell_fixed;
    for (int c = 0; c < s->n; c++) {
        if (fx && fx[c]) continue;
        const fs_material *mt = s->cr[c].mat;
        for (int k = 0; k < s->neq; k++) {
            double floor_k = k != s->m->eq_e ? 1.0 : (1 - mt->phi0) * mt->rho_r * mt->c_r * 10.0;
            double sc = vol[c] * fmax(fabs(s->sec[c].acc[k]), floor_k);
            double r = fabs(s->R[s->neq * c + k]) / sc;
            if (!(r <= mx)) { mx = r; *worst = c; *weq = k; }
            sum[k] += s->R[s->neq * c + k];
            inv[k] += vol[c] * s->sec[c].acc[k];
        }
    }
    for (int k = 0; k < NA; k++) {
        bal_rel[k] = 0;
        if (k >= s->neq) continue;
        double in_k = inv[k] - s->inv_before[k] - sum[k]; /* the step's net inflow */
        double sc = balance_scale(s, k, inv[k], s->throughput[k] + fabs(in_k));
        double e0 = s->inv_before[k] - s->inv0[k] - s->inflow_cum[k]; /* the closure at the step's start */
        bal_rel[k] = fabs(sum[k]) / sc;
        if (fabs(e0) <= s->m->balance_tol_rel * sc) bal_rel[k] = fmax(bal_rel[k], fabs(e0 + sum[k]) / sc);
    }
    return mx;
}

/* Name cell c in an error message; a cell that holds a constant-rate production source
 * gets the likely reason with it: a fixed mass rate has no solution once the cell cannot
 * deliver it (pressure driven to the floor, or its fluids immobile, e.g. frozen). */
static void cell_error(const fs_sim *s, int c, const char *what)
{
    for (int i = 0; i < s->m->n_src; i++) {
        const fs_source *q = &s->m->src[i];
        if (q->cell == c && q->kind == FS_SRC_MASS && q->rate_kg_s < 0) {
            cm_error_prefix("cell %d (%s %s, the cell of [source %s] producing %g kg/s at a fixed rate: it may not be able to "
                            "deliver that rate any more; a pressure source (type = pressure, bottom-hole pressure and "
                            "productivity index) lets the rate follow what the cell can give)",
                            c, what, fs_state_name(s->st[c]), q->name, -q->rate_kg_s);
            return;
        }
    }
    cm_error_prefix("cell %d (%s %s)", c, what, fs_state_name(s->st[c]));
}

static int apply_update(fs_sim *s, int lock_switching)
{
    const fs_model *m = s->m;
    int q = s->neq;
    const unsigned char *fx = m->cell_fixed;
    for (int c = 0; c < s->n; c++) {
        if (fx && fx[c]) continue; /* an inactive element keeps its state and PVs */
        double *x = &s->x[NV * c];
        for (int j = 0; j < q; j++) {
            double d = s->dx[q * c + j];
            int kind = fs_pv_kind(m, s->st[c], j);
            double lim = kind == 0 ? m->dp_max_rel * fmax(fabs(x[j]), 1e5) : kind == 1 ? m->ds_max : m->dt_max_k;
            if (d > lim) d = lim;
            if (d < -lim) d = -lim;
            x[j] += d;
        }
        int rc = fs_secondary_memo(m, &s->cr[c], s->st[c], x, &s->sec[c], NULL, &s->memo[c]);
        if (rc) { cell_error(s, c, "state"); return rc; }
        if (lock_switching && s->flips[c] >= 2) {
            /* The cell already went there and back in this step: hold its state and keep
             * the phase that keeps trying to vanish at a trace. The step stays exactly
             * conservative (the residual sees the clamped value); the next step is free
             * to switch again. This damps the AqH <-> AGH chatter of peer codes. */
            int clamped = 0;
            /* a saturation PV keeps a trace (1e-7); a mass fraction (Aqu, Gas) may reach 0 */
            for (int j = 0; j < q; j++) {
                double floor_j = (j == m->eq_h || j == m->eq_s || s->st[c] == FS_AQU || s->st[c] == FS_GAS) ? 0.0 : 1e-7;
                if (fs_pv_kind(m, s->st[c], j) == 1 && x[j] < floor_j) { x[j] = floor_j; clamped = 1; }
            }
            if (clamped) {
                rc = fs_secondary(m, &s->cr[c], s->st[c], x, &s->sec[c]);
                if (rc) { cell_error(s, c, "state"); return rc; }
            }
            if (s->flips[c] == 2) { s->flips[c]++; s->k.oscillation_locks++; }
            continue;
        }
        int ns;
        double xn[NV] = {0};
        if (fs_switch(m, &s->cr[c], s->st[c], &s->sec[c], &ns, xn)) {
            if (ns != s->st[c]) {
                s->flips[c]++;
                s->k.switches++;
                if (s->debug)
                    fprintf(stderr, "    t=%.6g dt=%.3g cell %d: %s -> %s (P_G %.6g, T %.6g, S %.4g %.4g %.4g %.4g, X_mA %.4g)\n", s->t, s->dt, c,
                            fs_state_name(s->st[c]), fs_state_name(ns), s->sec[c].p_g, s->sec[c].t, s->sec[c].s[0],
                            s->sec[c].s[1], s->sec[c].s[2], s->sec[c].s[3], s->sec[c].x_ma);
            }
            s->st[c] = ns;
            memcpy(x, xn, sizeof xn);
            rc = fs_secondary(m, &s->cr[c], ns, x, &s->sec[c]);
            if (rc) { cm_error_prefix("cell %d after switching to %s", c, fs_state_name(ns)); return rc; }
        }
    }
    return CM_OK;
}

/* Newton on the current step, at most `limit` iterations in this call (the step's total
 * stays within newton_max). *conv = 1 when converged; *conv = 0 with CM_OK when the call's
 * limit stopped it first; CM_NOT_CONVERGED when newton_max is spent. A step continued from
 * an earlier call may converge without a further iteration. */
/* Newton's 2-cycle check (fs_sim_parts.h): norm, the current iterate's, pushed into hist
 * (the last four, newest first); 1 when they repeat with period two within 2 %, the two
 * more than 2x apart and above 100 tol_rel (newton below says where it was seen). */
int fs_sim_part_two_cycle(double hist[4], double norm, int it, double tol_rel)
{
    memmove(hist + 1, hist, 3 * sizeof hist[0]);
    hist[0] = norm;
    return it >= 3 && norm > 1e2 * tol_rel && fabs(hist[0] - hist[2]) <= 0.02 * hist[0] &&
           fabs(hist[1] - hist[3]) <= 0.02 * hist[1] && fabs(hist[0] - hist[1]) > 0.5 * fmax(hist[0], hist[1]);
}

static int newton(fs_sim *s, int limit, int *iters, int *conv, double *norm_out)
{
    const fs_model *m = s->m;
    int q = s->neq;
    double bal[NA] = {0}, norm = 0, norm_prev = 0, eta = 0;
    double hist[4] = {0}; /* the last norms, newest first (the 2-cycle check below) */
    int worst = 0, weq = 0, cycle = 0;
    *conv = 0;
    source_rates(s);
    if (s->step_iters == 0) {
        memset(s->flips, 0, sizeof(int) * (size_t)s->n);
        /* a fresh AMG hierarchy at the step's first factorisation, reused by later ones
         * while it converges (common/sparse.h; FS_AMG_REUSE): bench-3d-30, 8 of 12
         * set-ups reused, GMRES iterations 154 -> 163, whole run 0.96x CPU (0.90-0.97);
         * on 3D-like meshes now kept across steps (amg_across, fs_sim_create) */
        int rc = s->amg_across ? CM_OK : cm_linsolver_set_pressure_reuse(s->ls, s->amg_reuse);
        if (rc) return rc;
    }
    for (int it = 0; it <= limit; it++) {
        residual(s);
        norm = resid_norm(s, &worst, &weq, bal);
        *norm_out = norm;
        if (s->debug > 1) fprintf(stderr, "      it %d: norm %.3e at cell %d eq %d (state %s) bal %.2e %.2e %.2e\n", it, norm, worst, weq, fs_state_name(s->st[worst]), bal[0], bal[1], bal[2]);
        int bal_ok = 1;
        for (int k = 0; k < q; k++) bal_ok &= bal[k] <= m->balance_tol_rel;
        if ((it > 0 || s->step_iters > 0) && norm <= m->tol_rel && bal_ok) { *iters = s->step_iters; *conv = 1; return CM_OK; }
        if (!isfinite(norm)) break;
        if (s->step_iters >= m->newton_max) break;
        /* A 2-cycle: the norms of this call's last four iterates repeat with period two
         * (within 2 %), the two far apart and far from convergence. Seen on
         * field-class1-rz (day 408, sub-steps of 54-432 ks): Newton alternates between two
         * iterates (norms 1.0e-3 and 2.1e2, a 3.9 kPa pressure swing of one HL-base cell)
         * until newton_max, and such a step is then cut. The step fails at once instead:
         * the same cut, 4-6 Newton iterations sooner. (Halving the updates from there was
         * tried: the norm then halves an iteration, 2.8e2 -> 35 in 4, and the step still
         * failed.) */
        if (fs_sim_part_two_cycle(hist, norm, it, m->tol_rel)) {
            cycle = 1;
            break;
        }
        if (it == limit) { *iters = s->step_iters; return CM_OK; }
        double t0 = cm_wall_s();
        int rc = jacobian(s);
        if (rc) return rc;
        double t1 = cm_wall_s();
        s->k.wall_jacobian_s += t1 - t0;
        for (int i = 0; i < s->n * q; i++) s->dx[i] = -s->R[i];
        rc = ls_pressure_index(s);
        if (!rc && s->eta_max > 0) { /* forcing term: see FS_ETA_MAX */
            if (it == 0) eta = s->eta_max;
            else {
                double r = norm / norm_prev, en = 0.9 * r * r, sg = 0.9 * eta * eta;
                if (sg > 0.1 && sg > en) en = sg; /* Eisenstat & Walker's safeguard */
                eta = fmax(fmin(en, s->eta_max), 1e-10);
            }
            rc = cm_linsolver_set_iter(s->ls, eta, 0, 0);
        }
        norm_prev = norm;
        if (!rc) rc = cm_linsolver_factor(s->ls, s->J);
        if (!rc) rc = cm_linsolver_solve(s->ls, s->dx, s->dx);
        if (s->debug > 1) {
            int lit = 0;
            double lres = 0;
            cm_linsolver_stats(s->ls, &lit, &lres, NULL);
            fprintf(stderr, "      linear (%s): %d iterations, relative residual %.2e%s\n",
                    cm_ls_kind_name(s->m->linear), lit, lres, rc ? " (failed)" : "");
        }
        s->k.wall_linear_s += cm_wall_s() - t1;
        if (rc) return rc;
        s->k.newton++;
        s->step_iters++;
        if (s->debug > 2) {
            double mx = 0; int im = 0;
            for (int i = 0; i < s->n * q; i++) if (fabs(s->dx[i]) > mx) { mx = fabs(s->dx[i]); im = i; }
            fprintf(stderr, "        max |dx| %.3e at cell %d pv %d; worst cell %d x = %.8g %.8g %.8g R = %.3e %.3e %.3e\n", mx, im / q, im % q, worst,
                    s->x[NV * worst], s->x[NV * worst + 1], s->x[NV * worst + 2], s->R[q * worst], s->R[q * worst + 1], q > 2 ? s->R[q * worst + 2] : 0.0);
        }
        rc = apply_update(s, 1);
        if (rc) return rc;
    }
    *iters = s->step_iters;
    snprintf(s->fail_msg, sizeof s->fail_msg,
             "Newton did not converge%s: worst scaled residual %.3g (tolerance %.3g) in cell %d, state %s, "
             "equation %s; balance errors %.3g %.3g %.3g", cycle ? " (a 2-cycle)" : "", norm, m->tol_rel, worst,
             fs_state_name(s->st[worst]), fs_equation_name(m, weq), bal[0], bal[1], bal[2]);
    CM_FAIL(CM_NOT_CONVERGED, "%s", s->fail_msg);
}

static double next_output_time(const fs_sim *s)
{
    for (int i = 0; i < s->m->n_out; i++)
        if (!s->no_out_landing && s->m->out_times[i] > s->t * (1 + 1e-12) && s->m->out_times[i] < s->t_stop)
            return s->m->out_times[i];
    return s->t_stop;
}

/* The step length: s->dt, landing on the next output or stop time without a sliver. */
static double step_length(const fs_sim *s)
{
    double dt = s->dt, t_next = next_output_time(s);
    if (s->t + dt > t_next * (1 - 1e-12)) dt = t_next - s->t;
    else if (s->t + 1.5 * dt > t_next) dt = 0.5 * (t_next - s->t);
    return dt;
}

/* The step's start; pv, st (may be NULL): Newton's first iterate instead of the state. */
static int step_begin(fs_sim *s, const double *pv, const int *st)
{
    int q = s->neq;
    memcpy(s->x_old, s->x, sizeof(double) * (size_t)s->n * NV);
    memcpy(s->st_old, s->st, sizeof(int) * (size_t)s->n);
    for (int c = 0; c < s->n; c++)
        for (int k = 0; k < q; k++) s->acc_old[NA * c + k] = s->sec[c].acc[k];
    fs_sim_inventory(s, s->inv_before);
    int refresh = 0;
    if (s->mech_pending) { /* after the old-time snapshot: see fs_sim_queue_mech */
        apply_mech(s);
        refresh = 1;
    }
    if (pv) { /* the secondaries once, at the first iterate (those of the state would be overwritten) */
        memcpy(s->x, pv, sizeof(double) * (size_t)s->n * NV);
        memcpy(s->st, st, sizeof(int) * (size_t)s->n);
        refresh = 1;
    }
    if (refresh) CM_TRY(fs_sim_refresh(s));
    s->dt_req = s->dt;
    s->dt = step_length(s);
    s->in_step = 1;
    s->step_iters = 0;
    return CM_OK;
}

int fs_sim_step_begin(fs_sim *s) { return step_begin(s, NULL, NULL); }

int fs_sim_step_begin_from(fs_sim *s, const double *pv, const int *st) { return step_begin(s, pv, st); }

/* The converged step in progress becomes the new state: time, balances, next dt. */
static void accept_step(fs_sim *s, int iters)
{
    const fs_model *m = s->m;
    double dt = s->dt;
    int landed = s->t + dt >= next_output_time(s) * (1 - 1e-12); /* on an output or the stop time */
    s->t += dt;
    s->dt_last = dt;
    s->k.steps++;
    double in[NA], inv[NA];
    step_inflow(s, in);
    fs_sim_inventory(s, inv);
    for (int k = 0; k < s->neq; k++) {
        s->inflow_cum[k] += in[k];
        s->throughput[k] += fabs(in[k]);
        /* relative to the largest amount the run has held or moved (balance_scale, the
         * scale Newton enforced): the current inventory can tend to zero (a component
         * flushed out) while the absolute error stays at round-off */
        double scale = balance_scale(s, k, inv[k], s->throughput[k]);
        double e_step = fabs(inv[k] - s->inv_before[k] - in[k]) / scale;
        if (e_step > s->k.balance_step_worst[k]) s->k.balance_step_worst[k] = e_step;
        s->k.balance_cum[k] = fabs(inv[k] - s->inv0[k] - s->inflow_cum[k]) / scale;
    }
    /* grow after easy steps; never beyond dt_max, nor, for FS_CAP_STEPS steps after a cut,
     * beyond half the length that failed (fs_sim_step) */
    double ndt = s->dt_req;
    if (iters <= m->iter_grow && dt >= s->dt_req * (1 - 1e-9)) ndt = s->dt_req * m->dt_grow;
    if (s->cap_left > 0) {
        ndt = fmin(ndt, fmax(s->dt_cap, s->dt_req));
        s->cap_left--;
    }
    /* a step that lands on an output or the stop time ends the ceiling: a run restarted
     * there (its restart file has no ceiling) steps as the uninterrupted run does */
    if (landed) s->cap_left = 0;
    s->dt = fmin(ndt, m->dt_max_s);
    s->in_step = 0;
}

int fs_sim_iterate(fs_sim *s, int n_iter, int *converged, double *norm)
{
    if (!s->in_step) CM_FAIL(CM_ERR_INTERNAL, "fs_sim_iterate: no step begun");
    double tw = cm_wall_s();
    int iters = 0;
    int lim = n_iter < s->m->newton_max - s->step_iters ? n_iter : s->m->newton_max - s->step_iters;
    int rc = newton(s, lim < 0 ? 0 : lim, &iters, converged, norm);
    if (!rc && *converged) accept_step(s, iters);
    s->k.wall_newton_s += cm_wall_s() - tw;
    return rc;
}

void fs_sim_step_continue(fs_sim *s, int iters_done) { s->step_iters = iters_done; }

int fs_sim_step(fs_sim *s)
{
    const fs_model *m = s->m;
    double tw = cm_wall_s();
    CM_TRY(fs_sim_step_begin(s));
    int cuts = 0;
    for (;;) {
        int iters = 0, conv = 0;
        double norm;
        int rc = newton(s, m->newton_max, &iters, &conv, &norm);
        if (rc == CM_OK && conv) {
            accept_step(s, iters);
            s->k.wall_newton_s += cm_wall_s() - tw;
            return CM_OK;
        }
        double dt = s->dt;
        if (rc < 0 && rc != CM_ERR_NUMERIC) { s->dt = s->dt_req; s->in_step = 0; return rc; }
        /* recoverable: restore and cut */
        char why[1024];
        snprintf(why, sizeof why, "%s", cm_error_msg());
        if (s->debug) fprintf(stderr, "    cut at t=%.6g dt=%.3g: %s\n", s->t, dt, why);
        memcpy(s->x, s->x_old, sizeof(double) * (size_t)s->n * NV);
        memcpy(s->st, s->st_old, sizeof(int) * (size_t)s->n);
        int rr = fs_sim_refresh(s);
        if (rr) { s->in_step = 0; return rr; }
        s->k.cuts++;
        cuts++;
        /* Regrowth ceiling. Without it the length grew back to the one that had just failed
         * within two steps (dt_grow 2 after a cut of 0.25) and failed again: field-class1-rz
         * at day 408 (tools/replay-step.sh, one cold flow call of 432 ks): 9 cuts, 8 of them
         * at the same 54 ks, where Newton settles into a 2-cycle (cells 981/1101 at the HL
         * base), 90 of the call's 142 Newton iterations spent on the failures. */
        s->dt_cap = 0.5 * dt;
        s->cap_left = FS_CAP_STEPS;
        s->dt_req = dt * m->dt_cut;
        s->dt = s->dt_req;
        s->dt = step_length(s);
        s->step_iters = 0;
        if (cuts > m->max_cuts || s->dt_req < m->dt_min_s) {
            s->k.wall_newton_s += cm_wall_s() - tw;
            s->in_step = 0;
            CM_FAIL(CM_NOT_CONVERGED, "time step could not converge at t = %.6g s after %d cuts (dt = %.3g s): %s",
                    s->t, cuts, dt, why);
        }
    }
}

void fs_sim_well_rates(const fs_sim *s, int w, double comp[FS_NEQ_MAX], double phase[2])
{
    const fs_well *wl = &s->m->well[w];
    well_sums(s);
    for (int k = 0; k < NA; k++) comp[k] = 0;
    phase[0] = phase[1] = 0;
    for (int i = 0; i < wl->n; i++) {
        int c = wl->cells[i];
        double Q[NA], ph[2];
        well_source(s, c, &s->sec[c], Q, ph);
        for (int k = 0; k < s->neq; k++) comp[k] -= Q[k];
        phase[0] += ph[0];
        phase[1] += ph[1];
    }
}

void fs_sim_boundary_inflow(const fs_sim *s, double in[FS_NEQ_MAX])
{
    double F[NA];
    for (int k = 0; k < NA; k++) in[k] = 0;
    for (int b = 0; b < s->m->n_bnd; b++)
        for (int f = 0; f < s->m->bnd[b].n; f++) {
            bnd_flux(s, b, f, &s->sec[s->m->bnd[b].cells[f]], F);
            for (int k = 0; k < s->neq; k++) in[k] -= F[k];
        }
    fixed_inflow(s, 1.0, in);
}

void fs_sim_source_rates(const fs_sim *s, int i, double in[FS_NEQ_MAX])
{
    for (int k = 0; k < NA; k++) in[k] = 0;
    source_term(s, i, &s->sec[s->m->src[i].cell], in);
}

void fs_sim_source_inflow(const fs_sim *s, double in[FS_NEQ_MAX])
{
    double Q[NA];
    for (int k = 0; k < NA; k++) in[k] = 0;
    well_sums(s);
    for (int c = 0; c < s->n; c++) {
        sources(s, c, &s->sec[c], Q);
        for (int k = 0; k < s->neq; k++) in[k] += Q[k];
    }
}

/* ---- the pieces the MPI flavour assembles itself (fs_sim_parts.h) ------------------- */

void fs_sim_part_local(const fs_sim *s, int c, const fs_sec *v, double *R) { local_terms(s, c, v, R); }
void fs_sim_part_flux(const fs_sim *s, int e, const fs_sec *a, const fs_sec *b, double *F) { conn_flux(s, e, a, b, F); }
double fs_sim_part_increment(const fs_sim *s, int c, int j)
{
    return increment(s->m, s->st[c], j, s->x[NV * c + j], &s->sec[c]);
}
fs_sec *fs_sim_part_secs(fs_sim *s) { return s->sec; }
void fs_sim_part_drop_linear(fs_sim *s)
{
    cm_linsolver_free(s->ls);
    cm_sparse_free(s->J);
    free(s->slot_d); free(s->slot_12); free(s->slot_21); free(s->dsec);
    s->ls = NULL; s->J = NULL; s->slot_d = s->slot_12 = s->slot_21 = NULL; s->dsec = NULL;
}

/* ---- wells and sources for the MPI flavour (fs_sim_parts.h) ------------------------- */

double *fs_sim_part_well_msum(fs_sim *s) { return s->well_msum; }
void fs_sim_part_source_rates(fs_sim *s) { source_rates(s); }

void fs_sim_part_well_rates(const fs_sim *s, int w, int c0, int c1, double comp[FS_NEQ_MAX], double phase[2])
{
    const fs_well *wl = &s->m->well[w];
    for (int k = 0; k < NA; k++) comp[k] = 0;
    phase[0] = phase[1] = 0;
    for (int i = 0; i < wl->n; i++) {
        int c = wl->cells[i];
        if (c < c0 || c >= c1) continue;
        double Q[NA], ph[2];
        well_source(s, c, &s->sec[c], Q, ph);
        for (int k = 0; k < s->neq; k++) comp[k] -= Q[k];
        phase[0] += ph[0];
        phase[1] += ph[1];
    }
}

void fs_sim_part_boundary_inflow(const fs_sim *s, int c0, int c1, double in[FS_NEQ_MAX])
{
    double F[NA];
    for (int k = 0; k < NA; k++) in[k] = 0;
    for (int b = 0; b < s->m->n_bnd; b++)
        for (int f = 0; f < s->m->bnd[b].n; f++) {
            int c = s->m->bnd[b].cells[f];
            if (c < c0 || c >= c1) continue;
            bnd_flux(s, b, f, &s->sec[c], F);
            for (int k = 0; k < s->neq; k++) in[k] -= F[k];
        }
}

double fs_sim_part_next_output(const fs_sim *s) { return next_output_time(s); }

double fs_sim_part_balance_scale(const fs_sim *s, int k, double inv_k, double thr_k)
{
    return balance_scale(s, k, inv_k, thr_k);
}

void fs_sim_part_source_inflow(const fs_sim *s, int c0, int c1, double in[FS_NEQ_MAX])
{
    double Q[NA];
    for (int k = 0; k < NA; k++) in[k] = 0;
    for (int c = c0; c < c1; c++) {
        sources(s, c, &s->sec[c], Q);
        for (int k = 0; k < s->neq; k++) in[k] += Q[k];
    }
}
