/*
 * mpi_solve.c - equilibrium on the slab partition with PETSc (see mpi_solve.h). The
 * formulas are solve.c's: R(u, lam) = f_0 + lam (f_ext - f_0) - f_int(u; p(lam), T(lam)),
 * Newton with the consistent tangent, FLAC's ratios (docs/mech-coupling.md 1.5); here each
 * sum over zones runs over the rank's own zones, the nodal sums meet in the halo
 * (mpi_part.h) and every scalar that steers the iteration is an MPI_Allreduce.
 */
#include "mechsim/mpi_solve.h"
#include "mechsim/ms_internal.h"
#include "mechsim/coupling.h"
#include "mechsim/mat_elastic.h"
#include "mechsim/mat_mohr_coulomb.h"
#include "common/fsutil.h"
#include "common/hugepage.h"
#include "common/status.h"

#include <petscksp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Local node lists of each zone face, VTK order (element.h; as solve.c). */
static const int QFACE[6][2] = {{0, 3}, {1, 2}, {0, 0}, {0, 0}, {0, 1}, {3, 2}};
static const int HFACE[6][4] = {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};

typedef struct {
    int nd;                 /* nn * dim */
    unsigned char *fixed;   /* nd: prescribed component */
    double *target;         /* nd: its target */
    double *fext, *f0, *fint, *fref; /* global-size node arrays (fref: nn) */
    double *u0, *uc;        /* nd */
    size_t ng;              /* Gauss points of the owned zones */
    double *sig_c, *eps_c, *epsp_c, *epeq_c; int *flags_c;
    double *sig_t, *eps_t, *epsp_t, *epeq_t; int *flags_t;
    int c_borrowed;         /* the committed arrays point into the model's (its owned rows): read only */
    int n_plastic_now;
    int linear;             /* every zone elastic: one Newton correction balances a sub-step */
    int pc_its0, pc_last;   /* Krylov iterations right after the last PC set-up (-1: none), of the last solve */
    int pc_reuse;           /* -mechsim_pc_reuse (default true) */
    Mat A;
    Mat P;                  /* the elastic stiffness preconditioning a non-linear tangent (or NULL) */
    int want_P;
    int p_stale;            /* P holds the moduli of an earlier solve (kept across calls, below) */
    int p_rebuild;          /* a stale P no longer preconditions well: the next linear solve rebuilds it */
    int stale_ok;           /* -mechsim_pc_stale (default true) */
    double *p_mod;          /* with p_stale: the owned zones' K, G, cohesion P was assembled at */
    Vec R, du;
    KSP ksp;
    MatNullSpace nsp;
    int assembled;
    int pc_valid;           /* linear model: the PC was set up on A as it stands */
    int eta_fixed;          /* the Krylov tolerance is the caller's (--rtol, -ksp_rtol), not the Newton rule */
    Vec g, t;               /* the first correction of the last call (the next call's guess; NULL: none) and a work vector */
    int guess_now;          /* the next Krylov solve starts from du (set to the scaled guess) */
} mwork;

/* What a solve leaves for the next one (mpi_solve.h): the matrices, the KSP with its PC, and
 * what they were built from (the owned zones' moduli, the prescribed components). */
struct ms_mpi_keep {
    int valid, nd, z0, z1, linear, want_P, pc_its0, pc_valid, p_rebuild;
    Mat A, P;
    Vec R, du, g;           /* g: the last call's first correction (the next call's guess; NULL: none) */
    KSP ksp;
    MatNullSpace nsp;
    double *mod;            /* K, G, cohesion of the owned zones the matrices were assembled at */
    unsigned char *fixed;   /* nd */
};

static void keep_drop(ms_mpi_keep *k)
{
    if (k->ksp) KSPDestroy(&k->ksp);
    if (k->nsp) MatNullSpaceDestroy(&k->nsp);
    if (k->R) VecDestroy(&k->R);
    if (k->du) VecDestroy(&k->du);
    if (k->g) VecDestroy(&k->g);
    if (k->A) MatDestroy(&k->A);
    if (k->P) MatDestroy(&k->P);
    free(k->mod); free(k->fixed);
    memset(k, 0, sizeof *k);
}

int ms_mpi_keep_create(ms_mpi_keep **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    return CM_OK;
}

void ms_mpi_keep_free(ms_mpi_keep *k)
{
    if (!k) return;
    keep_drop(k);
    free(k);
}

/* CPU time of this process (with oversubscribed ranks the walls say more about the load). */
static double cpu_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#define PTRY(expr) do { PetscErrorCode pe_ = (expr); if (pe_) return cm_error_set_at(__FILE__, __LINE__, \
    CM_ERR_INTERNAL, "PETSc error %d in %s", (int)pe_, #expr); } while (0)

static void mwork_free(mwork *w)
{
    free(w->fixed); free(w->target); free(w->fext); free(w->f0); free(w->fint); free(w->fref);
    free(w->u0); free(w->uc); free(w->p_mod);
    if (!w->c_borrowed) { free(w->sig_c); free(w->eps_c); free(w->epsp_c); free(w->epeq_c); free(w->flags_c); }
    free(w->sig_t); free(w->eps_t); free(w->epsp_t); free(w->epeq_t); free(w->flags_t);
    if (w->ksp) KSPDestroy(&w->ksp);
    if (w->nsp) MatNullSpaceDestroy(&w->nsp);
    if (w->R) VecDestroy(&w->R);
    if (w->du) VecDestroy(&w->du);
    if (w->g) VecDestroy(&w->g);
    if (w->t) VecDestroy(&w->t);
    if (w->A) MatDestroy(&w->A);
    if (w->P) MatDestroy(&w->P);
}

static int axis_comp(const ms_model *m, int axis) { return m->dim == 2 ? (axis == 2 ? 1 : 0) : axis; }

static int on_face(const ms_model *m, int face, int i, int j, int k)
{
    switch (face) {
    case CM_FACE_XMIN: return i == 0;
    case CM_FACE_XMAX: return i == m->n[0];
    case CM_FACE_YMIN: return j == 0;
    case CM_FACE_YMAX: return j == m->n[1];
    case CM_FACE_ZMIN: return k == 0;
    default: return k == m->n[2];
    }
}

/* Prescribed components and targets (solve.c's build_dofs without the platens), every node
 * on every rank (O(nodes), the same on all ranks). */
static int build_dofs(ms_model *m, mwork *w)
{
    for (int b = 0; b < m->n_bc; b++)
        if (m->bc[b].type == MS_BC_PLATEN)
            CM_FAIL(CM_ERR_INPUT, "%s: [mech_boundary %s]: type = platen is not supported by the MPI "
                    "flavour yet (use bin/mechsim)", m->scene, m->bc[b].label);
    int nd = m->nn * m->dim, free_n = 0;
    for (int d = 0; d < nd; d++) { w->fixed[d] = 0; w->target[d] = NAN; }
    int nyn = m->dim == 3 ? m->n[1] + 1 : 1;
    const double *x = cm_mesh_nodes(m->mesh);
    for (int k = 0; k <= m->n[2]; k++)
        for (int j = 0; j < nyn; j++)
            for (int i = 0; i <= m->n[0]; i++) {
                int p = cm_mesh_node_index(m->mesh, i, j, k);
                for (int b = 0; b < m->n_bc; b++) {
                    const ms_bc *bc = &m->bc[b];
                    if (!on_face(m, bc->face, i, j, k)) continue;
                    if (bc->type == MS_BC_FIXED) {
                        for (int a = 0; a < 3; a++) {
                            if (m->dim == 2 && a == 1) continue;
                            int c = axis_comp(m, a);
                            w->fixed[p * m->dim + c] = 1;
                            w->target[p * m->dim + c] = bc->disp_m[a];
                        }
                    } else if (bc->type == MS_BC_ROLLER) {
                        int a = bc->face / 2, c = axis_comp(m, a);
                        w->fixed[p * m->dim + c] = 1;
                        w->target[p * m->dim + c] = bc->disp_m[a];
                    }
                }
                if (m->geom == CM_GEOM_RZ && x[3 * p] == 0.0) { w->fixed[p * m->dim] = 1; w->target[p * m->dim] = 0.0; }
            }
    for (int d = 0; d < nd; d++) {
        if (!isnan(m->u_presc[d])) { w->fixed[d] = 1; w->target[d] = m->u_presc[d]; }
        free_n += !w->fixed[d];
    }
    if (free_n == 0) CM_FAIL(CM_ERR_INPUT, "mechsim: every displacement is prescribed; nothing to solve");
    return CM_OK;
}

/* Gravity and tractions of the owned zones (solve.c's build_loads), summed in the halo. */
static int build_loads(ms_model *m, const ms_mpi_part *p, mwork *w)
{
    int nd = m->nn * m->dim;
    memset(w->fext, 0, sizeof(double) * (size_t)nd);
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    const double *x = cm_mesh_nodes(m->mesh);
    if (m->gravity_m_s2 > 0) {
        double xe[3 * MS_MAX_NPZ], B[MS_MAX_NGP * 6 * MS_MAX_EDOF], wt[MS_MAX_NGP], N[MS_MAX_NGP * MS_MAX_NPZ], vol;
        for (int z = p->z0; z < p->z1; z++) {
            ms_zone_coords(m, z, xe);
            CM_TRY(ms_elem_bmat(&m->ek, xe, B, wt, &vol, NULL, N));
            double rg = m->mat[m->zmat[z]].density_kg_m3 * m->gravity_m_s2;
            for (int ip = 0; ip < m->ngp; ip++)
                for (int a = 0; a < m->npz; a++)
                    w->fext[cn[z * m->npz + a] * m->dim + (m->dim - 1)] -= rg * N[ip * m->npz + a] * wt[ip];
        }
    }
    for (int b = 0; b < m->n_bc; b++) {
        const ms_bc *bc = &m->bc[b];
        if (bc->type != MS_BC_TRACTION) continue;
        const int *cells; const double *ar, *ds; int nf;
        CM_TRY(cm_mesh_face(m->mesh, (cm_face)bc->face, &cells, &ar, &ds, &nf));
        int c = axis_comp(m, bc->face / 2);
        double nout = (bc->face % 2) ? 1.0 : -1.0;
        int nfn = m->dim == 2 ? 2 : 4;
        for (int f = 0; f < nf; f++) {
            int z = cells[f];
            if (z < p->z0 || z >= p->z1) continue;
            double xf[12], wts[4];
            int ln[4];
            for (int a = 0; a < nfn; a++) {
                ln[a] = cn[z * m->npz + (m->dim == 2 ? QFACE[bc->face][a] : HFACE[bc->face][a])];
                for (int d = 0; d < 3; d++) xf[3 * a + d] = x[3 * ln[a] + d];
            }
            ms_elem_face_weights(&m->ek, nfn, xf, wts);
            /* compressive pressure acts along the inward normal: f = -p n_out */
            for (int a = 0; a < nfn; a++) w->fext[ln[a] * m->dim + c] += -bc->pressure_pa * nout * wts[a];
        }
    }
    return ms_mpi_halo_add(p, w->fext, m->dim);
}

/* f_0 of the committed state (solve.c's start_force) over the owned zones; fref too when
 * asked. Summed in the halo by the caller. */
static int start_force(ms_model *m, const ms_mpi_part *p, mwork *w, double *fref)
{
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    double xe[3 * MS_MAX_NPZ], B[MS_MAX_NGP * 6 * MS_MAX_EDOF], wt[MS_MAX_NGP], vol, fe[MS_MAX_EDOF];
    int ne = m->ndof_e;
    memset(w->f0, 0, sizeof(double) * (size_t)w->nd);
    for (int z = p->z0; z < p->z1; z++) {
        ms_zone_coords(m, z, xe);
        CM_TRY(ms_elem_bmat(&m->ek, xe, B, wt, &vol, NULL, NULL));
        double bio = m->mat[m->zmat[z]].biot;
        memset(fe, 0, sizeof(double) * (size_t)ne);
        for (int ip = 0; ip < m->ngp; ip++) {
            const double *b = B + (size_t)ip * 6 * ne, *sg = &m->sig[6 * ((size_t)z * m->ngp + ip)];
            double st[6];
            ms_el_total_from_effective(sg, bio, m->pp[z], st);
            for (int a = 0; a < m->npz; a++)
                for (int k = 0; k < m->dim; k++) {
                    int c = a * m->dim + k;
                    double s = 0.0;
                    for (int r = 0; r < 6; r++) s += b[r * ne + c] * st[r];
                    w->f0[cn[z * m->npz + a] * m->dim + k] += s * wt[ip];
                    fe[c] += s * wt[ip];
                }
        }
        if (!fref) continue;
        for (int a = 0; a < m->npz; a++) {
            double mag = 0.0;
            for (int k = 0; k < m->dim; k++) mag += fe[a * m->dim + k] * fe[a * m->dim + k];
            fref[cn[z * m->npz + a]] += sqrt(mag);
        }
    }
    CM_TRY(ms_mpi_halo_add(p, w->f0, m->dim));
    if (fref) CM_TRY(ms_mpi_halo_add(p, fref, 1));
    return CM_OK;
}

/* The matrix: rows of the owned nodes' components, preallocated exactly (a node couples to
 * the 27 (9) nodes of the zones around it), block size dim; the rigid-body near-null space
 * from the node coordinates. */
static int create_matrix(const ms_model *m, const ms_mpi_part *p, mwork *w)
{
    int dim = m->dim, nloc = (p->n1 - p->n0) * dim;
    int nx1 = m->n[0] + 1, ny1 = dim == 3 ? m->n[1] + 1 : 1, nk1 = m->n[2] + 1;
    PetscInt *dn = malloc(sizeof(PetscInt) * (size_t)(nloc ? nloc : 1));
    PetscInt *on = malloc(sizeof(PetscInt) * (size_t)(nloc ? nloc : 1));
    if (!dn || !on) { free(dn); free(on); CM_FAIL(CM_ERR_NOMEM, "out of memory for the matrix"); }
    for (int n = p->n0; n < p->n1; n++) {
        int k = n / p->nl, rem = n % p->nl, j = rem / nx1, i = rem % nx1;
        int cd = 0, co = 0;
        for (int dk = -1; dk <= 1; dk++)
            for (int dj = (dim == 3 ? -1 : 0); dj <= (dim == 3 ? 1 : 0); dj++)
                for (int di = -1; di <= 1; di++) {
                    int ii = i + di, jj = j + dj, kk = k + dk;
                    if (ii < 0 || ii >= nx1 || jj < 0 || jj >= ny1 || kk < 0 || kk >= nk1) continue;
                    int q = ii + nx1 * (jj + ny1 * kk);
                    if (q >= p->n0 && q < p->n1) cd++; else co++;
                }
        for (int c = 0; c < dim; c++) { dn[(n - p->n0) * dim + c] = cd * dim; on[(n - p->n0) * dim + c] = co * dim; }
    }
    PetscErrorCode pe = 0;
    for (int k = 0; k < 1 + w->want_P && !pe; k++) {
        Mat *M = k ? &w->P : &w->A;
        pe = MatCreate(p->comm, M);
        if (!pe) pe = MatSetSizes(*M, nloc, nloc, w->nd, w->nd);
        if (!pe) pe = MatSetType(*M, MATAIJ);
        if (!pe) pe = MatSetBlockSize(*M, dim);
        if (!pe) pe = MatSeqAIJSetPreallocation(*M, 0, dn);
        if (!pe) pe = MatMPIAIJSetPreallocation(*M, 0, dn, 0, on);
    }
    free(dn); free(on);
    if (pe) CM_FAIL(CM_ERR_NOMEM, "PETSc error %d creating the %d x %d stiffness matrix", (int)pe, w->nd, w->nd);
    PTRY(MatCreateVecs(w->A, &w->du, &w->R));
    /* near-null space: rigid-body modes of the coordinates (x, z in 2-D) */
    Vec xy;
    PTRY(VecDuplicate(w->R, &xy));
    PTRY(VecSetBlockSize(xy, dim));
    PetscScalar *a;
    PTRY(VecGetArray(xy, &a));
    const double *x = cm_mesh_nodes(m->mesh);
    for (int n = p->n0; n < p->n1; n++)
        for (int c = 0; c < dim; c++) a[(n - p->n0) * dim + c] = x[3 * n + (dim == 2 && c == 1 ? 2 : c)];
    PTRY(VecRestoreArray(xy, &a));
    if (m->geom != CM_GEOM_RZ) {
        PTRY(MatNullSpaceCreateRigidBody(xy, &w->nsp));
    } else {   /* axisymmetry: u_r = const is no mode; u_z = const is, and u_r ~ const is near one */
        Vec t[2];
        for (int c = 0; c < 2; c++) {
            PTRY(VecDuplicate(w->R, &t[c]));
            PTRY(VecGetArray(t[c], &a));
            for (int i = 0; i < nloc; i++) a[i] = (i % 2 == c) ? 1.0 : 0.0;
            PTRY(VecRestoreArray(t[c], &a));
            PTRY(VecNormalize(t[c], NULL));
        }
        PTRY(MatNullSpaceCreate(p->comm, PETSC_FALSE, 2, t, &w->nsp));
        VecDestroy(&t[0]); VecDestroy(&t[1]);
    }
    VecDestroy(&xy);
    PTRY(MatSetNearNullSpace(w->A, w->nsp));
    if (w->P) PTRY(MatSetNearNullSpace(w->P, w->nsp));
    /* an elastic stiffness (a linear model's tangent, the elastic preconditioning matrix) is
     * SPD: prescribed rows keep their diagonal and lose their couplings. Said so, GAMG's
     * eigenvalue estimates for the prolongator smoothing and the Chebyshev smoothers take
     * CG instead of GMRES (-mechsim_spd 0: not said) */
    PetscBool spd = PETSC_TRUE;
    PTRY(PetscOptionsGetBool(NULL, NULL, "-mechsim_spd", &spd, NULL));
    if (spd && w->linear) PTRY(MatSetOption(w->A, MAT_SPD, PETSC_TRUE));
    if (spd && w->P) PTRY(MatSetOption(w->P, MAT_SPD, PETSC_TRUE));
    return CM_OK;
}

/* Ke += B^T (D B) w of one Gauss point (b its 6 x ne rows of B; DB scratch), both assemblies'
 * element loop: DB row by row with q outside c (each DB value summed over q in the same order
 * as a dot product, so the same bits), then Ke row by row. A hexahedron's ne = 24 gets a copy
 * with the trip counts known, which GCC's -O2 vectorizes: the element products were ~70 % of a
 * tangent assembly's instructions in the 3-D field scene (callgrind, docs/scaling.md 3). */
static inline __attribute__((always_inline)) void ke_point_n(const double *restrict D, const double *restrict b,
                                                             double w, int ne, double *restrict DB,
                                                             double *restrict Ke)
{
    for (int r = 0; r < 6; r++) {
        double *restrict dbr = &DB[r * ne];
        for (int c = 0; c < ne; c++) dbr[c] = 0.0;
        for (int q = 0; q < 6; q++) {
            double d = D[6 * r + q];
            const double *restrict bq = &b[q * ne];
            for (int c = 0; c < ne; c++) dbr[c] += d * bq[c];
        }
        for (int c = 0; c < ne; c++) dbr[c] *= w;
    }
    for (int i = 0; i < ne; i++)
        for (int r = 0; r < 6; r++) {
            double bri = b[r * ne + i];
            if (bri == 0.0) continue;
            const double *restrict dbr = &DB[r * ne];
            double *restrict kr = &Ke[i * ne];
            for (int j = 0; j < ne; j++) kr[j] += bri * dbr[j];
        }
}

static void ke_point(const double *D, const double *b, double w, int ne, double *DB, double *Ke)
{
    if (ne == 24) ke_point_n(D, b, w, 24, DB, Ke);
    else ke_point_n(D, b, w, ne, DB, Ke);
}

/* The elastic stiffness of the owned zones (each material's elastic tangent at the zone's
 * current moduli) into w->P: SPD whatever the zones' plastic state, the preconditioning
 * matrix of a Mohr-Coulomb solve (-mechsim_pc_elastic). */
static int assemble_elastic(ms_model *m, const ms_mpi_part *p, mwork *w)
{
    int ne = m->ndof_e;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    double xe[3 * MS_MAX_NPZ], B[MS_MAX_NGP * 6 * MS_MAX_EDOF], wt[MS_MAX_NGP], vol;
    double Ke[MS_MAX_EDOF * MS_MAX_EDOF], DB[6 * MS_MAX_EDOF], D[36];
    PetscInt idx[MS_MAX_EDOF];
    int rc = CM_OK;
    for (int z = p->z0; z < p->z1 && rc == CM_OK; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        const ms_mat_moduli e = {m->K[z], m->G[z], m->coh[z]};
        mt->ops->tangent(mt, &e, D);
        ms_zone_coords(m, z, xe);
        if ((rc = ms_elem_bmat(&m->ek, xe, B, wt, &vol, NULL, NULL)) != CM_OK) break;
        for (int a = 0; a < m->npz; a++)
            for (int k = 0; k < m->dim; k++) idx[a * m->dim + k] = cn[z * m->npz + a] * m->dim + k;
        memset(Ke, 0, sizeof(double) * (size_t)ne * ne);
        for (int ip = 0; ip < m->ngp; ip++) ke_point(D, B + (size_t)ip * 6 * ne, wt[ip], ne, DB, Ke);
        for (int i = 0; i < ne; i++)
            for (int j = 0; j < ne; j++)
                if ((w->fixed[idx[i]] || w->fixed[idx[j]]) && i != j) Ke[i * ne + j] = 0.0;
        if (MatSetValues(w->P, ne, idx, ne, idx, Ke, ADD_VALUES))
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc: MatSetValues of zone %d failed", z);
    }
    rc = cm_mpi_agree(p->comm, rc);
    PetscErrorCode pe = MatAssemblyBegin(w->P, MAT_FINAL_ASSEMBLY);
    if (!pe) pe = MatAssemblyEnd(w->P, MAT_FINAL_ASSEMBLY);
    if (pe && rc == CM_OK) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc error %d assembling", (int)pe);
    return rc;
}

/* Material point update (solve.c's point_update). */
static int point_update(const ms_model *m, int z, const double deps[6], const double sig_c[6],
                        const double epsp_c[6], double epeq_c, int flags_c, double sig[6],
                        double D[36], double epsp[6], double *epeq, int *flags, int *plastic_now)
{
    const ms_material *mt = &m->mat[m->zmat[z]];
    *plastic_now = 0;
    if (!m->plasticity) {
        ms_el_update(m->K[z], m->G[z], deps, sig_c, sig);
        ms_el_stiffness(m->K[z], m->G[z], D);
        memcpy(epsp, epsp_c, sizeof(double) * 6);
        *epeq = epeq_c;
        *flags = flags_c & ~(MS_MC_SHEAR_NOW | MS_MC_TENSION_NOW);
        return CM_OK;
    }
    const ms_mat_moduli e = {m->K[z], m->G[z], m->coh[z]};
    ms_mat_point old, now;
    memcpy(old.eps_p, epsp_c, sizeof old.eps_p);
    old.eps_p_eq = epeq_c;
    old.flags = flags_c;
    int rc = mt->ops->update(mt, &e, deps, sig_c, &old, sig, D, &now, plastic_now);
    if (rc != CM_OK) return rc;
    memcpy(epsp, now.eps_p, sizeof now.eps_p);
    *epeq = now.eps_p_eq;
    *flags = now.flags;
    return CM_OK;
}

/* Internal force of the owned zones and (want_K) their tangents into A; the local status
 * (the caller agrees it). Gauss point g of the owned zones is local index g - z0 ngp. */
static int assemble_local(ms_model *m, const ms_mpi_part *p, mwork *w, const double *u, double lam,
                          double lam_c, int want_K)
{
    int ne = m->ndof_e, nd = w->nd;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    memset(w->fint, 0, sizeof(double) * (size_t)nd);
    memset(w->fref, 0, sizeof(double) * (size_t)m->nn);
    double xe[3 * MS_MAX_NPZ], B[MS_MAX_NGP * 6 * MS_MAX_EDOF], wt[MS_MAX_NGP], vol;
    double ue[MS_MAX_EDOF], fe[MS_MAX_EDOF], Ke[MS_MAX_EDOF * MS_MAX_EDOF], DB[6 * MS_MAX_EDOF];
    PetscInt idx[MS_MAX_EDOF];
    w->n_plastic_now = 0;
    for (int z = p->z0; z < p->z1; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        ms_zone_coords(m, z, xe);
        CM_TRY(ms_elem_bmat(&m->ek, xe, B, wt, &vol, NULL, NULL));
        for (int a = 0; a < m->npz; a++)
            for (int k = 0; k < m->dim; k++) {
                int d = cn[z * m->npz + a] * m->dim + k;
                ue[a * m->dim + k] = u[d];
                idx[a * m->dim + k] = d;
            }
        double pz = m->pp[z] + lam * (m->pp_t[z] - m->pp[z]);
        double dT = (lam - lam_c) * (m->temp_t[z] - m->temp[z]);
        memset(fe, 0, sizeof(double) * (size_t)ne);
        if (want_K) memset(Ke, 0, sizeof(double) * (size_t)ne * ne);
        int zone_plastic = 0;
        for (int ip = 0; ip < m->ngp; ip++) {
            size_t g = (size_t)(z - p->z0) * m->ngp + ip;
            const double *b = B + (size_t)ip * 6 * ne;
            double eps[6], deps[6], sig[6], D[36], st[6];
            for (int r = 0; r < 6; r++) {
                double s = 0.0;
                for (int c = 0; c < ne; c++) s += b[r * ne + c] * ue[c];
                eps[r] = s;
                deps[r] = s - w->eps_c[6 * g + r];
            }
            ms_el_mech_strain(deps, mt->thermal_expansion_per_k, dT, deps);
            int pn = 0;
            int rc = point_update(m, z, deps, &w->sig_c[6 * g], &w->epsp_c[6 * g], w->epeq_c[g],
                                  w->flags_c[g], sig, D, &w->epsp_t[6 * g], &w->epeq_t[g],
                                  &w->flags_t[g], &pn);
            if (rc != CM_OK) { cm_error_prefix("zone %d, Gauss point %d", z, ip); return rc; }
            zone_plastic |= pn;
            memcpy(&w->sig_t[6 * g], sig, sizeof sig);
            memcpy(&w->eps_t[6 * g], eps, sizeof eps);
            ms_el_total_from_effective(sig, mt->biot, pz, st);
            for (int c = 0; c < ne; c++) {
                double s = 0.0;
                for (int r = 0; r < 6; r++) s += b[r * ne + c] * st[r];
                fe[c] += s * wt[ip];
            }
            if (want_K) ke_point(D, b, wt[ip], ne, DB, Ke);
        }
        w->n_plastic_now += zone_plastic;
        for (int a = 0; a < m->npz; a++) {
            int node = cn[z * m->npz + a];
            double mag = 0.0;
            for (int k = 0; k < m->dim; k++) {
                w->fint[node * m->dim + k] += fe[a * m->dim + k];
                mag += fe[a * m->dim + k] * fe[a * m->dim + k];
            }
            w->fref[node] += sqrt(mag);
        }
        if (want_K) {
            /* a prescribed component: diagonal kept, coupling dropped (its correction is 0) */
            for (int i = 0; i < ne; i++)
                for (int j = 0; j < ne; j++)
                    if ((w->fixed[idx[i]] || w->fixed[idx[j]]) && i != j) Ke[i * ne + j] = 0.0;
            if (MatSetValues(w->A, ne, idx, ne, idx, Ke, ADD_VALUES))
                CM_FAIL(CM_ERR_INTERNAL, "PETSc: MatSetValues of zone %d failed", z);
        }
    }
    return CM_OK;
}

/* assemble_local, agreed by all ranks, then the halo sums and the matrix assembly. */
static int assemble(ms_model *m, const ms_mpi_part *p, mwork *w, const double *u, double lam,
                    double lam_c, int want_K, ms_mpi_stats *st)
{
    double t0 = cm_wall_s(), c0 = cpu_s();
    if (want_K) w->pc_valid = 0;   /* a new tangent: a linear model's PC is set up again */
    if (want_K && w->assembled) PTRY(MatZeroEntries(w->A));
    int lrc = assemble_local(m, p, w, u, lam, lam_c, want_K);
    if (st) st->integrate_cpu_s += cpu_s() - c0;
    int rc = cm_mpi_agree(p->comm, lrc);
    if (rc == CM_OK) rc = ms_mpi_halo_add(p, w->fint, m->dim);
    if (rc == CM_OK) rc = ms_mpi_halo_add(p, w->fref, 1);
    if (want_K) {   /* collective even after a failure, so every rank leaves the assembly */
        PetscErrorCode pe = MatAssemblyBegin(w->A, MAT_FINAL_ASSEMBLY);
        if (!pe) pe = MatAssemblyEnd(w->A, MAT_FINAL_ASSEMBLY);
        if (pe && rc == CM_OK) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc error %d assembling", (int)pe);
        if (!pe && !w->assembled) {
            MatSetOption(w->A, MAT_SUBSET_OFF_PROC_ENTRIES, PETSC_TRUE);
            MatSetOption(w->A, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE);
            w->assembled = 1;
        }
    }
    if (st) { st->assemble_s += cm_wall_s() - t0; st->assemble_cpu_s += cpu_s() - c0; }
    return rc;
}

/* R into w->R (owned rows; 0 on prescribed ones) and the ratios, reduced over the ranks
 * (solve.c's residual without platens). Returns 0, or -1 on a non-finite value (agreed). */
static int residual(ms_model *m, const ms_mpi_part *p, mwork *w, double lam, double ratio[3])
{
    int dim = m->dim;
    PetscScalar *R;
    if (VecGetArray(w->R, &R)) return -2;
    double fref_max = 0.0;
    for (int n = p->n0; n < p->n1; n++) {
        double ap = 0.0;
        for (int k = 0; k < dim; k++) {
            int d = n * dim + k;
            double fa = w->f0[d] + lam * (w->fext[d] - w->f0[d]);
            ap += fa * fa;
            R[d - p->n0 * dim] = w->fixed[d] ? 0.0 : fa - w->fint[d];
        }
        w->fref[n] += sqrt(ap);
        fref_max = fmax(fref_max, w->fref[n]);
    }
    MPI_Allreduce(MPI_IN_PLACE, &fref_max, 1, MPI_DOUBLE, MPI_MAX, p->comm);
    double sums[3] = {0, 0, 0}, maxs[2] = {0, 0};   /* sum_u, sum_r, units; max_loc, max_u */
    double floor_ref = 1e-10 * fref_max;
    int bad = 0;
    for (int n = p->n0; n < p->n1; n++) {
        double s = 0.0;
        int has = 0;
        for (int k = 0; k < dim; k++) {
            int d = n * dim + k;
            if (w->fixed[d]) continue;
            double r = R[d - p->n0 * dim];
            if (!isfinite(r)) bad = 1;
            s += r * r;
            has = 1;
        }
        if (!has) continue;
        double fu = sqrt(s);
        sums[0] += fu;
        sums[1] += w->fref[n];
        sums[2] += 1.0;
        maxs[1] = fmax(maxs[1], fu);
        maxs[0] = fmax(maxs[0], fu / fmax(w->fref[n], floor_ref));
    }
    VecRestoreArray(w->R, &R);
    MPI_Allreduce(MPI_IN_PLACE, sums, 3, MPI_DOUBLE, MPI_SUM, p->comm);
    MPI_Allreduce(MPI_IN_PLACE, maxs, 2, MPI_DOUBLE, MPI_MAX, p->comm);
    MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, p->comm);
    if (!(fref_max > 0)) {
        ratio[0] = ratio[1] = ratio[2] = 0.0;
    } else {
        ratio[0] = maxs[0];
        ratio[1] = sums[1] > 0 ? sums[0] / sums[1] : 0.0;
        ratio[2] = sums[2] > 0 && sums[1] > 0 ? maxs[1] / (sums[1] / sums[2]) : 0.0;
    }
    if (bad) return -1;
    for (int i = 0; i < 3; i++) if (!isfinite(ratio[i])) return -1;
    return 0;
}

static void set_prescribed(const mwork *w, double *u, double lam)
{
    for (int d = 0; d < w->nd; d++)
        if (w->fixed[d]) u[d] = w->u0[d] + lam * (w->target[d] - w->u0[d]);
}

/* The Krylov solve's relative tolerance (no absolute floor; PETSc's divergence test; at most
 * 5000 iterations). */
static int ksp_rtol(KSP ksp, double rtol)
{
    PTRY(KSPSetTolerances(ksp, rtol, 1e-300, PETSC_DEFAULT, 5000));
    return CM_OK;
}

/* The KSP of the solve: CG for a symmetric tangent, else right-preconditioned GMRES; GAMG;
 * the options database last. */
static int create_ksp(const ms_model *m, const ms_mpi_part *p, const ms_mpi_opts *o, mwork *w, ms_mpi_stats *st)
{
    int symmetric = !m->plasticity;
    if (!symmetric) {
        symmetric = 1;
        for (int i = 0; i < m->n_mat; i++) if (m->mat[i].model != MS_MAT_ELASTIC) symmetric = 0;
    }
    w->linear = symmetric;
    PC pc;
    PTRY(KSPCreate(p->comm, &w->ksp));
    PTRY(KSPSetType(w->ksp, symmetric ? KSPCG : KSPGMRES));
    if (!symmetric) {
        PTRY(KSPSetPCSide(w->ksp, PC_RIGHT));
        PTRY(KSPGMRESSetRestart(w->ksp, 100));
    }
    PTRY(KSPSetNormType(w->ksp, KSP_NORM_UNPRECONDITIONED));
    CM_TRY(ksp_rtol(w->ksp, o && o->rtol > 0 ? o->rtol : 1e-10));
    PetscBool user_rtol = PETSC_FALSE;
    PTRY(PetscOptionsHasName(NULL, NULL, "-ksp_rtol", &user_rtol));
    w->eta_fixed = (o && o->rtol > 0) || user_rtol == PETSC_TRUE;
    PTRY(KSPGetPC(w->ksp, &pc));
    PTRY(PCSetType(pc, PCGAMG));
    PTRY(KSPSetFromOptions(w->ksp));
    PetscBool reuse = PETSC_TRUE;
    PTRY(PetscOptionsGetBool(NULL, NULL, "-mechsim_pc_reuse", &reuse, NULL));
    w->pc_reuse = reuse == PETSC_TRUE;
    PetscBool pel = PETSC_TRUE;
    PTRY(PetscOptionsGetBool(NULL, NULL, "-mechsim_pc_elastic", &pel, NULL));
    w->want_P = !w->linear && pel == PETSC_TRUE;
    PetscBool stale = PETSC_TRUE;
    PTRY(PetscOptionsGetBool(NULL, NULL, "-mechsim_pc_stale", &stale, NULL));
    w->stale_ok = stale == PETSC_TRUE;
    KSPType kt;
    PCType pt;
    PTRY(KSPGetType(w->ksp, &kt));
    PTRY(PCGetType(pc, &pt));
    if (st) { snprintf(st->ksp_type, sizeof st->ksp_type, "%s", kt); snprintf(st->pc_type, sizeof st->pc_type, "%s", pt); }
    return CM_OK;
}

/* A non-linear model's P assembled again at the zones' current moduli (it held an earlier
 * call's, and stopped preconditioning well or failed): the next Krylov solve sets the PC up. */
static int p_refresh(ms_model *m, const ms_mpi_part *p, mwork *w)
{
    PTRY(MatZeroEntries(w->P));
    CM_TRY(assemble_elastic(m, p, w));
    w->p_stale = 0;
    w->p_rebuild = 0;
    free(w->p_mod);
    w->p_mod = NULL;
    w->pc_its0 = -1;
    return CM_OK;
}

/* One Krylov solve with the preconditioner as it stands (fresh: set up for this matrix). *its10:
 * the iterations it took, or with the Newton rule's varying tolerance (newton_eta) the
 * iterations per 10 decades of residual reduction, so the preconditioner's quality is compared
 * between solves of different tolerances (linear_solve). */
static int krylov(const ms_mpi_part *p, mwork *w, int fresh, ms_mpi_stats *st, KSPConvergedReason *why, PetscInt *its,
                  int *its10)
{
    PetscReal bnorm = 0.0, rnorm = 0.0;
    if (!w->eta_fixed) PTRY(VecNorm(w->R, NORM_2, &bnorm));
    double t0 = cm_wall_s(), c0 = cpu_s();
    PTRY(KSPSetOperators(w->ksp, w->A, w->P ? w->P : w->A));
    PTRY(KSPSetReusePreconditioner(w->ksp, fresh ? PETSC_FALSE : PETSC_TRUE));
    PTRY(KSPSetInitialGuessNonzero(w->ksp, w->guess_now ? PETSC_TRUE : PETSC_FALSE));
    w->guess_now = 0;   /* a retry starts from zero */
    PTRY(KSPSetUp(w->ksp));
    ms_mpi_note(p, fresh ? "pc set up" : "pc reused");
    double t1 = cm_wall_s(), c1 = cpu_s();
    PTRY(KSPSolve(w->ksp, w->R, w->du));
    double t2 = cm_wall_s(), c2 = cpu_s();
    PTRY(KSPGetConvergedReason(w->ksp, why));
    PTRY(KSPGetIterationNumber(w->ksp, its));
    *its10 = (int)*its;
    if (!w->eta_fixed) {
        PTRY(KSPGetResidualNorm(w->ksp, &rnorm));
        double dec = bnorm > 0 && rnorm > 0 ? log10((double)bnorm / (double)rnorm) : 0.0;
        if (dec > 0.5) *its10 = (int)lround(10.0 * (double)*its / dec);
    }
    if (st) {
        st->setup_s += t1 - t0; st->ksp_s += t2 - t1; st->ksp_its += *its; st->ksp_solves++;
        st->setup_cpu_s += c1 - c0; st->ksp_cpu_s += c2 - c1;
        st->pc_setups += fresh;
    }
    return CM_OK;
}

/* A du = R. CM_OK, > 0 when the Krylov solve did not converge (the caller cuts the sub-step,
 * as for a singular tangent), < 0 on a hard error. A Mohr-Coulomb tangent changes from one
 * Newton iteration to the next by the zones that yield, so the AMG hierarchy of an earlier
 * tangent (its set-up costs 2-3 times the element assembly, docs/scaling.md 3) keeps
 * preconditioning well: it is reused while a solve needs at most 3 times the iterations of
 * the solve right after its set-up (and at least 10 more), and set up again otherwise or when
 * a solve with it fails. Iteration counts and reasons are the same on every rank. */
static int linear_solve(ms_model *m, const ms_mpi_part *p, mwork *w, ms_mpi_stats *st)
{
    KSPConvergedReason why;
    PetscInt its;
    int n;   /* its, or per 10 decades (krylov) */
    if (w->P && w->p_rebuild) CM_TRY(p_refresh(m, p, w));
    int fresh = w->P ? w->pc_its0 < 0
                     : w->linear ? !w->pc_valid
                                 : !w->pc_reuse || w->pc_its0 < 0 || w->pc_last > 3 * w->pc_its0 + 10;
    CM_TRY(krylov(p, w, fresh, st, &why, &its, &n));
    if (why < 0 && !fresh && !w->P) { fresh = 1; CM_TRY(krylov(p, w, 1, st, &why, &its, &n)); }
    if (why < 0 && w->P && w->p_stale) {   /* a stale P failed: the current moduli's, set up afresh */
        CM_TRY(p_refresh(m, p, w));
        fresh = 1;
        CM_TRY(krylov(p, w, 1, st, &why, &its, &n));
    }
    if (fresh) w->pc_its0 = n;
    /* a stale P that costs more than a quarter (and 5) more iterations than right after its
     * set-up is rebuilt by the next linear solve: a GAMG set-up costs ~35 Krylov iterations a
     * rank (docs/scaling.md 3, the 3-D field scene, session 10) */
    else if (w->P && w->p_stale && n > (5 * w->pc_its0) / 4 + 5) w->p_rebuild = 1;
    w->pc_last = n;
    w->pc_valid = w->linear;
    if (why < 0) {
        w->pc_its0 = -1;
        w->pc_valid = 0;
        return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "the Krylov solve did not converge "
                               "(%s after %d iterations)", KSPConvergedReasons[why], (int)its);
    }
    return CM_OK;
}

/* The Krylov tolerance of a Newton correction (inexact Newton: Dembo, Eisenstat & Steihaug
 * 1982; Eisenstat & Walker 1996). The correction need only bring the unbalanced-force ratio
 * below its target: a linear solve whose residual falls by eta leaves a ratio of about eta x
 * the ratio now (exactly so for an elastic tangent), so eta = 1e-2 x target / ratio keeps a
 * margin of 100 for the max-norm ratio against the 2-norm PETSc tests, bounded by 1e-4
 * (solve.c's MS_ETA_PLASTIC for a yielding tangent) and 1e-10 (solve.c's elastic tolerance).
 * A ratio still above the target after the correction costs one more Newton iteration, as it
 * would after an exact solve of a non-linear tangent. The 3-D field scene's first call
 * (docs/scaling.md 3, session 11): 1e-10 took ratio 2.3e-13 and 11.7 s of Krylov CPU a rank,
 * 1e-4 ratio 2.1e-7 and 4.3 s, the exported porosity within 2.1e-8 of the first (the coupling
 * tolerance is 1e-5). --rtol or -ksp_rtol fix the tolerance instead. */
#define MS_MPI_ETA_MARGIN 1e-2
static int newton_eta(mwork *w, double ratio, double target)
{
    if (w->eta_fixed) return CM_OK;
    double eta = ratio > 0 ? MS_MPI_ETA_MARGIN * target / ratio : 1e-4;
    return ksp_rtol(w->ksp, fmin(1e-4, fmax(1e-10, eta)));
}

/* The last call's first correction g as the start of this call's first Krylov solve (a coupled
 * step's calls differ by the pore pressures of successive coupling iterations, so their first
 * corrections nearly agree), scaled by the a that minimises |R - a A g|, so the start is never
 * worse than zero; PETSc's tolerance stays relative to |R| (KSPConvergedDefault), so the
 * iterations saved are those of the guess's accuracy. */
static int guess_set(const ms_mpi_part *p, mwork *w)
{
    if (!w->g) return CM_OK;
    if (!w->t) PTRY(VecDuplicate(w->R, &w->t));
    PTRY(MatMult(w->A, w->g, w->t));
    PetscScalar tr, tt;
    PTRY(VecDot(w->R, w->t, &tr));
    PTRY(VecDot(w->t, w->t, &tt));
    double a = tt > 0 ? (double)tr / (double)tt : 0.0;
    if (!(a > 0) || !isfinite(a)) return CM_OK;
    PTRY(VecCopy(w->g, w->du));
    PTRY(VecScale(w->du, a));
    w->guess_now = 1;
    ms_mpi_note(p, "krylov guess");
    return CM_OK;
}

/* The first correction of this call kept as the next call's guess. */
static int guess_keep(mwork *w)
{
    if (!w->g) PTRY(VecDuplicate(w->du, &w->g));
    PTRY(VecCopy(w->du, w->g));
    return CM_OK;
}

#define GP_COPY(dst, src, n) memcpy((dst), (src), sizeof(*(dst)) * (size_t)(n))
#define GP_SWAP(a, b) do { void *t_ = (a); (a) = (b); (b) = t_; } while (0)
#define WALLOC(ptr, n) do { (ptr) = cm_hugepage_advise(calloc(((size_t)(n)) > 0 ? ((size_t)(n)) : 1u, sizeof *(ptr)), sizeof *(ptr) * (size_t)(n)); \
    if (!(ptr)) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto done; } } while (0)

/* The trial Gauss point state of the owned zones (every assembly writes all of it). */
static int trial_alloc(mwork *w)
{
    int rc = CM_OK;
    size_t ng = w->ng;
    WALLOC(w->sig_t, 6 * ng); WALLOC(w->eps_t, 6 * ng); WALLOC(w->epsp_t, 6 * ng); WALLOC(w->epeq_t, ng); WALLOC(w->flags_t, ng);
done:
    return rc;
}

/* The node arrays, and with gp the Gauss point state: the committed one the model's own
 * owned rows (read only, so a collapse leaves them as they were; the first commit makes the
 * trial arrays the committed ones), the trial one allocated. ms_mpi_unbalanced needs no Gauss
 * point state: allocating and copying it there and again in the solve was 0.7 s CPU and
 * +150 MB a rank before the solve at 46^3 (MECHSIM_MPI_MEM=1, load 6). */
static int work_alloc(const ms_model *m, const ms_mpi_part *p, mwork *w, int gp)
{
    int rc = CM_OK;
    w->nd = m->nn * m->dim;
    w->ng = (size_t)(p->z1 - p->z0) * m->ngp;
    WALLOC(w->fixed, w->nd); WALLOC(w->target, w->nd); WALLOC(w->fext, w->nd); WALLOC(w->f0, w->nd);
    WALLOC(w->fint, w->nd); WALLOC(w->fref, m->nn); WALLOC(w->u0, w->nd); WALLOC(w->uc, w->nd);
    if (!gp) return CM_OK;
    size_t g0 = (size_t)p->z0 * m->ngp;
    w->sig_c = m->sig + 6 * g0; w->eps_c = m->eps + 6 * g0; w->epsp_c = m->epsp + 6 * g0;
    w->epeq_c = m->epeq + g0; w->flags_c = m->flags + g0;
    w->c_borrowed = 1;
    rc = trial_alloc(w);
done:
    return rc;
}

int ms_mpi_solve(ms_model *m, const ms_mpi_part *p, const ms_mpi_opts *o, double ratio_target,
                 int max_newton, ms_solve_info *info, ms_mpi_stats *st)
{
    ms_solve_info inf;
    memset(&inf, 0, sizeof inf);
    if (st) memset(st, 0, sizeof *st);
    double t_start = cm_wall_s();
    if (ratio_target <= 0) ratio_target = m->ratio_target;
    if (max_newton <= 0) max_newton = m->max_newton;
    mwork w;
    memset(&w, 0, sizeof w);
    int nd = m->nn * m->dim;
    size_t g0 = (size_t)p->z0 * m->ngp;
    w.pc_its0 = -1;
    int rc = cm_mpi_agree(p->comm, work_alloc(m, p, &w, 1));
    ms_mpi_note(p, "work allocated");
    if (rc == CM_OK) rc = build_dofs(m, &w);                       /* same on every rank */
    if (rc == CM_OK) rc = cm_mpi_agree(p->comm, build_loads(m, p, &w));
    if (rc == CM_OK) rc = cm_mpi_agree(p->comm, create_ksp(m, p, o, &w, st));
    ms_mpi_keep *k = o ? o->keep : NULL;
    if (rc == CM_OK && k && k->valid) {   /* the last solve's matrices and PC, if built from the same */
        int same[2];                      /* the same unknowns and prescribed components; and moduli */
        same[0] = k->nd == w.nd && k->z0 == p->z0 && k->z1 == p->z1 && k->linear == w.linear &&
                  k->want_P == w.want_P && !memcmp(k->fixed, w.fixed, (size_t)w.nd);
        same[1] = same[0];
        for (int z = p->z0; z < p->z1 && same[1]; z++) {
            const double *q = &k->mod[3 * (size_t)(z - p->z0)];
            same[1] = q[0] == m->K[z] && q[1] == m->G[z] && q[2] == m->coh[z];
        }
        MPI_Allreduce(MPI_IN_PLACE, same, 2, MPI_INT, MPI_MIN, p->comm);
        if (same[0]) { w.g = k->g; k->g = NULL; }
        /* A non-linear model's operator is its tangent, assembled anew every Newton iteration;
         * the elastic P of an earlier call's moduli (a coupled call changes them by the hydrate
         * saturations, most zones by little or not at all) still preconditions it, so it is
         * kept with its GAMG hierarchy, stale, until it costs iterations (linear_solve). The
         * assembly of P and the set-up were ~40 % of a mechanics call of the 3-D field scene
         * (docs/scaling.md 3, session 10). */
        int stale = same[0] && !same[1] && w.want_P && k->P && w.stale_ok;
        if (same[1] || stale) {
            KSPDestroy(&w.ksp);
            w.A = k->A; w.P = k->P; w.R = k->R; w.du = k->du; w.ksp = k->ksp; w.nsp = k->nsp;
            k->A = k->P = NULL; k->R = k->du = NULL; k->ksp = NULL; k->nsp = NULL;
            w.assembled = 1;
            w.pc_its0 = k->pc_its0;
            w.pc_valid = k->pc_valid;
            if (stale) {
                w.p_stale = 1;
                w.p_rebuild = k->p_rebuild;
                w.p_mod = k->mod;
                k->mod = NULL;
            }
        }
        keep_drop(k);
    }
    if (rc == CM_OK && !w.A) {
        rc = cm_mpi_agree(p->comm, create_matrix(m, p, &w));
        if (rc == CM_OK && w.P) rc = assemble_elastic(m, p, &w);
    }
    ms_mpi_note(p, "matrix created");
    if (rc != CM_OK) goto done;

    GP_COPY(w.u0, m->u, nd);
    GP_COPY(w.uc, m->u, nd);
    if ((rc = cm_mpi_agree(p->comm, start_force(m, p, &w, NULL))) != CM_OK) goto done;

    double *u = m->u;
    double lam_c = 0.0, dlam0 = 1.0 / m->substeps, dlam = dlam0;
    int cuts_in_row = 0;
    double ratio[3] = {0, 0, 0};
    char why[512] = "";
    while (lam_c < 1.0) {
        double lam = fmin(1.0, lam_c + dlam);
        if (1.0 - lam < 1e-12) lam = 1.0;
        GP_COPY(u, w.uc, nd);
        set_prescribed(&w, u, lam);
        int ok = 0, it, all_elastic = 0;
        double r0 = HUGE_VAL;
        for (it = 0; it <= max_newton; it++) {
            /* an elastic model is linear: after its first correction the check needs the
             * forces only (the tangent is built below if the check fails after all); so is a
             * non-linear one whose points were all elastic at the last iterate (its tangent
             * was the elastic one: a coupled call's first solves, no zone plastic), and the
             * tangent skipped is ~2/3 of an assembly's work (docs/scaling.md 3). Either way
             * the forces, the ratio and so the path are those of the tangent's assembly. */
            int with_K = w.linear ? !(it > 0 || w.pc_valid) : !(it > 0 && all_elastic);
            rc = assemble(m, p, &w, u, lam, lam_c, with_K, st);
            ms_mpi_note(p, with_K ? "assembled" : "forces");
            if (rc != CM_OK) {
                if (rc < 0 && rc != CM_ERR_NUMERIC) goto done;
                snprintf(why, sizeof why, "%s", cm_error_msg());
                break;
            }
            int n_pl = w.n_plastic_now;
            MPI_Allreduce(MPI_IN_PLACE, &n_pl, 1, MPI_INT, MPI_SUM, p->comm);
            all_elastic = n_pl == 0;
            int q = residual(m, p, &w, lam, ratio);
            if (q == -2) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc: residual vector"); goto done; }
            if (q < 0) { snprintf(why, sizeof why, "non-finite out-of-balance force"); break; }
            double rr = ratio[m->ratio_kind];
            if (getenv("MECHSIM_DEBUG") && p->rank == 0)
                fprintf(stderr, "mechsim: lam %.4g it %d ratio local %.3g average %.3g max %.3g\n", lam, it,
                        ratio[0], ratio[1], ratio[2]);
            if (it == 0) r0 = rr;
            /* at least one Newton correction per sub-step unless balanced to round-off (solve.c) */
            if (rr < ratio_target && (it > 0 || rr < 1e-13)) { ok = 1; break; }
            if (it == max_newton) {
                snprintf(why, sizeof why, "Newton did not converge in %d iterations (ratio %.3g)", max_newton, rr);
                break;
            }
            if (it > 3 && rr > 1e6 * r0) { snprintf(why, sizeof why, "Newton diverges (ratio %.3g)", rr); break; }
            if (!with_K && !(w.linear && w.pc_valid)) {   /* the same state again, with its tangent (forces and R unchanged) */
                rc = assemble(m, p, &w, u, lam, lam_c, 1, st);
                if (rc != CM_OK) {
                    if (rc < 0 && rc != CM_ERR_NUMERIC) goto done;
                    snprintf(why, sizeof why, "%s", cm_error_msg());
                    break;
                }
                if (residual(m, p, &w, lam, ratio) != 0) { snprintf(why, sizeof why, "non-finite out-of-balance force"); break; }
            }
            /* the first correction of the call's first sub-step: the last call's as its start */
            int first = it == 0 && lam_c == 0.0 && dlam == dlam0;
            int lrc = cm_mpi_agree(p->comm, newton_eta(&w, rr, ratio_target));
            if (lrc == CM_OK && first) lrc = cm_mpi_agree(p->comm, guess_set(p, &w));
            if (lrc == CM_OK) lrc = cm_mpi_agree(p->comm, linear_solve(m, p, &w, st));
            if (lrc == CM_OK && first) lrc = cm_mpi_agree(p->comm, guess_keep(&w));
            if (lrc != CM_OK) {
                if (lrc < 0) { rc = lrc; goto done; }
                snprintf(why, sizeof why, "%s", cm_error_msg());
                break;
            }
            /* owned corrections into u, then the ghost layer from its owner */
            const PetscScalar *du;
            if (VecGetArrayRead(w.du, &du)) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc: du"); goto done; }
            double dumax = 0.0;
            int finite = 1;
            for (int d = p->n0 * m->dim; d < p->n1 * m->dim; d++) {
                if (w.fixed[d]) continue;
                double v = du[d - p->n0 * m->dim];
                if (!isfinite(v)) finite = 0;
                dumax = fmax(dumax, fabs(v));
                u[d] += v;
            }
            VecRestoreArrayRead(w.du, &du);
            MPI_Allreduce(MPI_IN_PLACE, &finite, 1, MPI_INT, MPI_MIN, p->comm);
            MPI_Allreduce(MPI_IN_PLACE, &dumax, 1, MPI_DOUBLE, MPI_MAX, p->comm);
            if (!finite) { snprintf(why, sizeof why, "non-finite displacement correction"); break; }
            if (dumax > m->max_disp_m) {
                snprintf(why, sizeof why, "displacement correction %.3g m exceeds max_displacement_m %.3g m",
                         dumax, m->max_disp_m);
                break;
            }
            if ((rc = ms_mpi_halo_copy(p, u, m->dim)) != CM_OK) goto done;
            inf.newton++;
            m->n_newton++;
        }
        cm_error_clear();
        if (ok) {
            /* the trial state becomes the committed one (pointer swaps, solve.c); the model's
             * own rows are never written before success */
            GP_SWAP(w.sig_c, w.sig_t); GP_SWAP(w.eps_c, w.eps_t); GP_SWAP(w.epsp_c, w.epsp_t);
            GP_SWAP(w.epeq_c, w.epeq_t); GP_SWAP(w.flags_c, w.flags_t);
            if (w.c_borrowed) {
                w.c_borrowed = 0;
                w.sig_t = w.eps_t = w.epsp_t = w.epeq_t = NULL; w.flags_t = NULL;
            }
            GP_COPY(w.uc, u, nd);
            lam_c = lam;
            if (!w.sig_t && lam_c < 1.0 && (rc = cm_mpi_agree(p->comm, trial_alloc(&w))) != CM_OK) goto done;
            inf.substeps++;
            cuts_in_row = 0;
            dlam = fmin(2.0 * dlam, dlam0);
            double umax = 0.0;
            for (int d = p->n0 * m->dim; d < p->n1 * m->dim; d++) umax = fmax(umax, fabs(u[d] - w.u0[d]));
            MPI_Allreduce(MPI_IN_PLACE, &umax, 1, MPI_DOUBLE, MPI_MAX, p->comm);
            inf.max_du_m = umax;
            if (umax > m->max_disp_m) {
                snprintf(why, sizeof why, "displacement %.3g m exceeds max_displacement_m %.3g m", umax, m->max_disp_m);
                inf.collapse = 1;
                break;
            }
        } else {
            inf.cuts++;
            m->n_cuts++;
            dlam *= 0.5;
            if (++cuts_in_row > m->max_cuts || dlam < dlam0 * ldexp(1.0, -m->max_cuts)) { inf.collapse = 1; break; }
        }
    }
    inf.lambda = lam_c;
    inf.ratio = ratio[m->ratio_kind];
    inf.ratio_local = ratio[0]; inf.ratio_average = ratio[1]; inf.ratio_max = ratio[2];
    if (inf.collapse) {
        GP_COPY(m->u, w.u0, nd);
        m->last_status = CM_NOT_CONVERGED;
        rc = cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED,
                             "collapse: no equilibrium beyond load fraction %.4g of the increment "
                             "(%d sub-step cuts; last: %s); the model keeps its previous equilibrium",
                             lam_c, inf.cuts, why[0] ? why : "displacement grows without equilibrium");
        goto done;
    }
    /* success: the owned part of the state */
    if (!w.c_borrowed) {
        GP_COPY(m->sig + 6 * g0, w.sig_c, 6 * w.ng); GP_COPY(m->eps + 6 * g0, w.eps_c, 6 * w.ng);
        GP_COPY(m->epsp + 6 * g0, w.epsp_c, 6 * w.ng); GP_COPY(m->epeq + g0, w.epeq_c, w.ng);
        GP_COPY(m->flags + g0, w.flags_c, w.ng);
    }
    memcpy(m->pp, m->pp_t, sizeof(double) * (size_t)m->nz);
    memcpy(m->temp, m->temp_t, sizeof(double) * (size_t)m->nz);
    for (int d = 0; d < nd; d++) if (w.fixed[d]) m->u[d] = w.target[d];
    for (int z = p->z0; z < p->z1; z++)
        if (ms_model_zone_flags(m, z) & (MS_MC_SHEAR_NOW | MS_MC_TENSION_NOW)) inf.n_plastic++;
    MPI_Allreduce(MPI_IN_PLACE, &inf.n_plastic, 1, MPI_INT, MPI_SUM, p->comm);
    m->last_ratio = inf.ratio;
    m->last_status = 0;
    m->n_solves++;
    m->n_substeps_done += inf.substeps;
    /* a linear model's matrix and PC, or a non-linear one's elastic preconditioner, for the
     * next solve (mechsim serve: the coupler's next call) */
    if (k && (w.linear || w.P)) {
        if (w.p_stale && w.p_mod) {   /* the moduli P was assembled at */
            k->mod = w.p_mod;
            w.p_mod = NULL;
        } else {
            k->mod = malloc(sizeof(double) * 3 * (size_t)(p->z1 - p->z0 ? p->z1 - p->z0 : 1));
            for (int z = p->z0; z < p->z1 && k->mod; z++) {
                double *q = &k->mod[3 * (size_t)(z - p->z0)];
                q[0] = m->K[z]; q[1] = m->G[z]; q[2] = m->coh[z];
            }
        }
        k->fixed = malloc((size_t)w.nd);
        if (k->mod && k->fixed) {
            memcpy(k->fixed, w.fixed, (size_t)w.nd);
            k->A = w.A; k->P = w.P; k->R = w.R; k->du = w.du; k->ksp = w.ksp; k->nsp = w.nsp;
            w.A = w.P = NULL; w.R = w.du = NULL; w.ksp = NULL; w.nsp = NULL;
            k->g = w.g; w.g = NULL;
            k->nd = w.nd; k->z0 = p->z0; k->z1 = p->z1; k->linear = w.linear; k->want_P = w.want_P;
            k->pc_its0 = w.pc_its0; k->pc_valid = w.pc_valid; k->p_rebuild = w.p_stale && w.p_rebuild;
            k->valid = 1;
        } else keep_drop(k);   /* no room: the next solve builds its own */
    }
done:
    mwork_free(&w);
    inf.wall_s = cm_wall_s() - t_start;
    if (info) *info = inf;
    return rc;
}

int ms_mpi_unbalanced(ms_model *m, const ms_mpi_part *p, double ratio[3])
{
    mwork w;
    memset(&w, 0, sizeof w);
    ratio[0] = ratio[1] = ratio[2] = NAN;
    int rc = cm_mpi_agree(p->comm, work_alloc(m, p, &w, 0));
    if (rc == CM_OK) rc = build_dofs(m, &w);
    if (rc == CM_OK) rc = cm_mpi_agree(p->comm, build_loads(m, p, &w));
    if (rc == CM_OK && VecCreateMPI(p->comm, (p->n1 - p->n0) * m->dim, w.nd, &w.R))
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "PETSc: residual vector");
    rc = cm_mpi_agree(p->comm, rc);
    if (rc == CM_OK) rc = cm_mpi_agree(p->comm, start_force(m, p, &w, w.fref));
    if (rc == CM_OK) {
        memcpy(w.fint, w.f0, sizeof(double) * (size_t)w.nd);
        int q = residual(m, p, &w, 1.0, ratio);
        if (q < 0) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NUMERIC, "non-finite out-of-balance force");
    }
    mwork_free(&w);
    return rc;
}

/* Gatherv of one array of per-zone (per = values a zone) or per-node blocks into rank 0. */
static int gather(const ms_mpi_part *p, void *v, MPI_Datatype t, int per, int nodes, int all)
{
    int *cnt = malloc(sizeof(int) * (size_t)p->size), *dsp = malloc(sizeof(int) * (size_t)p->size);
    if (!cnt || !dsp) { free(cnt); free(dsp); return cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
    for (int r = 0; r < p->size; r++) {
        int z0, z1, n0, n1;
        ms_mpi_part_range(p, r, &z0, &z1, &n0, &n1);
        dsp[r] = (nodes ? n0 : z0) * per;
        cnt[r] = ((nodes ? n1 : z1) - (nodes ? n0 : z0)) * per;
    }
    int sz;
    MPI_Type_size(t, &sz);
    char *mine = (char *)v + (size_t)dsp[p->rank] * (size_t)sz;
    int e = all ? MPI_Allgatherv(MPI_IN_PLACE, 0, t, v, cnt, dsp, t, p->comm)
                : MPI_Gatherv(p->rank == 0 ? MPI_IN_PLACE : mine, cnt[p->rank], t, v, cnt, dsp, t, 0, p->comm);
    free(cnt); free(dsp);
    if (e != MPI_SUCCESS) return cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "MPI_Gatherv failed (%d)", e);
    return CM_OK;
}

static int gather_state(ms_model *m, const ms_mpi_part *p, int all)
{
    if (p->size == 1) return CM_OK;
    int g = m->ngp;
    CM_TRY(gather(p, m->sig, MPI_DOUBLE, 6 * g, 0, all));
    CM_TRY(gather(p, m->eps, MPI_DOUBLE, 6 * g, 0, all));
    CM_TRY(gather(p, m->epsp, MPI_DOUBLE, 6 * g, 0, all));
    CM_TRY(gather(p, m->epeq, MPI_DOUBLE, g, 0, all));
    CM_TRY(gather(p, m->flags, MPI_INT, g, 0, all));
    CM_TRY(gather(p, m->u, MPI_DOUBLE, m->dim, 1, all));
    return CM_OK;
}

int ms_mpi_update_porosity(ms_model *m, const ms_mpi_part *p, int all)
{
    CM_TRY(cm_mpi_agree(p->comm, ms_coupling_update_porosity_range(m, p->z0, p->z1)));
    if (p->size == 1) return CM_OK;
    CM_TRY(gather(p, m->poro, MPI_DOUBLE, 1, 0, all));
    CM_TRY(gather(p, m->ev_last, MPI_DOUBLE, 1, 0, all));
    return gather(p, m->pp_last, MPI_DOUBLE, 1, 0, all);
}

int ms_mpi_gather_state(ms_model *m, const ms_mpi_part *p) { return gather_state(m, p, 0); }
int ms_mpi_allgather_state(ms_model *m, const ms_mpi_part *p) { return gather_state(m, p, 1); }
