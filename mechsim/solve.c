/*
 * solve.c - implicit quasi-static equilibrium (see model.h for the contract).
 *
 * Residual with out-of-balance load stepping: with f_0 the internal force of the last
 * equilibrium (its stress, pore pressure and temperature) and f_ext the boundary loads and
 * gravity of the new state,
 *     R(u, lam) = f_0 + lam (f_ext - f_0) - f_int(u; p(lam), T(lam)),   lam in [0, 1],
 * p(lam) = p_0 + lam (p_target - p_0) (likewise T and prescribed displacements). R(u_0, 0)
 * = 0 exactly, so an initial stress that is not in equilibrium (a hole just excavated, a
 * support removed) is released gradually, as FLAC's cycling releases it; at lam = 1 R is the
 * true out-of-balance force. f_int = sum_zones int B_bar^T (sigma' - b p m) dV (effective
 * stress law, docs/mech-coupling.md 2.3), sigma' from the material point (mat_elastic.h,
 * mat_mohr_coulomb.h) with the mechanical strain increment (thermal strain alpha dT removed,
 * docs/mech-coupling.md 2.4) from the last committed sub-step. Newton with the consistent tangent
 * int B_bar^T D_ep B_bar dV (non-symmetric for psi != phi: UMFPACK/KLU LU).
 *
 * Convergence: FLAC's unbalanced-force ratio (docs/mech-coupling.md 1.5): per node, F_unbal the
 * norm of the free components of R, F_ref the sum of the magnitudes of every force
 * contribution at the node (zone forces and applied loads); local = max F_unbal/F_ref
 * (F_ref floored at 1e-10 of its largest value), average = sum F_unbal / sum F_ref,
 * max = max F_unbal / mean F_ref. A rigid platen's shared dof counts as one node.
 *
 * Kept between solves in the caller's workspace (solve.h's ms_solver; `mechsim serve` and a
 * batch file with several solves keep one in their session, batch.h): the stiffness pattern, its element slots and the UMFPACK solver with its symbolic analysis,
 * when the next solve has the same zones, connectivity and equation numbering (the same
 * mesh and boundary set, compared by content: a restored model is a new object). Only the
 * numeric factorisation is redone. UMFPACK's symbolic object depends on the pattern and on
 * which entries are numerically zero (its strategy counts the nonzero diagonal); the kept
 * one is used only when the first matrix of the solve has exactly the zero entries of the
 * matrix it was computed from, so every factorisation is the one a fresh solver makes and
 * the results are bit-identical to a solve in a new process. Other solvers keep the
 * pattern only (KLU's refactorisation reuses the last pivot order: a new solver each solve),
 * except that any solver holding the factorisation of an elastic tangent (every point returned
 * the zone's elastic D) is kept with the moduli it was built at: while the zones' K, G and
 * coordinates are unchanged and the points stay elastic, Newton iterations and later solves
 * assemble the forces only and solve with it (the tangent is the same matrix; tests/mechsim/
 * test_ms_reuse.c compares with fresh solves); else the tangent is assembled and factorised
 * as before. Also kept: the zone operators per congruence class and the elastic element
 * stiffnesses per (class, K, G) (geo_cache below).
 *
 * Robustness: a sub-step whose Newton fails (no convergence in max_newton iterations, a
 * singular tangent, a non-finite value, a displacement increment beyond max_displacement_m)
 * is halved, up to max_cuts times; then the solve reports collapse and restores the state
 * at its start. Tangents with no principal part (MC apex/vertex returns) get 1e-8 D added
 * (mat_ops_mc.c). The material point update is the material's table (mat_ops.h).
 */
#include "mechsim/solve.h"
#include "mechsim/ms_internal.h"
#include "mechsim/wellbore.h"
#include "mechsim/coupling.h"
#include "mechsim/mat_elastic.h"
#include "mechsim/mat_mohr_coulomb.h"
#include "mechsim/mat_ops.h"
#include "common/sparse.h"
#include "common/status.h"
#include "common/fsutil.h"
#include "common/hugepage.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

/* Local node lists of each zone face, VTK order (element.h). */
static const int QFACE[6][2] = {{0, 3}, {1, 2}, {0, 0}, {0, 0}, {0, 1}, {3, 2}};
static const int HFACE[6][4] = {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4},
                                {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};


/* ---- zone geometry and elastic element stiffness, kept in the ms_solver ------------------
 * A zone's strain operators, weights and shape values depend only on its node coordinates,
 * which stay the reference ones (small strain) through every Newton iteration and every
 * solve of one mesh. Zones congruent by translation share them: every zone of an undistorted
 * structured mesh; in r-z (B holds N/r, the weights 2 pi r) the zones of one ring column with
 * the same height. Congruence is detected from the coordinates, never assumed: a zone's key
 * is its node offsets from its first node (in r-z also that node's r), hashed after rounding
 * to 1e-7 of the mean zone size; it joins a class only when every offset is within 1e-12 of
 * that size of the class's first zone (the operators then agree to round-off). The element
 * stiffness int B^T D B dV of a zone whose points all returned the elastic D of the zone's
 * K, G (checked point by point, mat_ops.h's contract) is kept per (class, K, G). Memory is
 * capped (GEO_CAP_BYTES, KE_CAP_BYTES): zones beyond it are computed each time, as before. */
#define GEO_CAP_BYTES (256L << 20)
#define KE_CAP_BYTES (256L << 20)

typedef struct {
    int built, nz, nn, npz, ngp, ne, kl;
    ms_elem_kind ek;
    double *x;             /* the node coordinates the classes were built from (nn x 3) */
    int *cls;              /* per zone: its class, -1 not cached */
    int ncls;
    double *key;           /* ncls x kl: the class's first zone's key */
    double *B, *w, *N;     /* per class: ngp*6*ne, ngp, ngp*npz */
    int nke, cap_ke, max_ke;
    int *ke_cls; double *ke_K, *ke_G, *ke;   /* per entry; ke: ne*ne each */
    long ke_hsize; int *ke_hash;             /* open addressing: entry, -1 empty */
} geo_cache;

static void geo_free(geo_cache *g)
{
    free(g->x); free(g->cls); free(g->key); free(g->B); free(g->w); free(g->N);
    free(g->ke_cls); free(g->ke_K); free(g->ke_G); free(g->ke); free(g->ke_hash);
    memset(g, 0, sizeof *g);
}

static unsigned long long mix64(unsigned long long h, unsigned long long v)
{
    h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h * 0xff51afd7ed558ccdULL;
}

static unsigned long long dbits(double v)
{
    unsigned long long b;
    memcpy(&b, &v, sizeof b);
    return b;
}

/* Classes of m's zones (kept while the mesh is the same); no memory: no cache. Returns 0
 * when the kept classes were built for this very geometry (then a kept tangent may be too). */
static int geo_build(geo_cache *g, const ms_model *m)
{
    const double *x = cm_mesh_nodes(m->mesh);
    if (g->built && g->nz == m->nz && g->nn == m->nn && g->npz == m->npz && g->ngp == m->ngp &&
        g->ne == m->ndof_e && memcmp(&g->ek, &m->ek, sizeof g->ek) == 0 &&
        memcmp(g->x, x, sizeof(double) * 3 * (size_t)m->nn) == 0)
        return 0;
    geo_free(g);
    g->built = 1;
    g->nz = m->nz; g->nn = m->nn; g->npz = m->npz; g->ngp = m->ngp; g->ne = m->ndof_e; g->ek = m->ek;
    g->kl = 3 * m->npz + 1;
    size_t sB = (size_t)m->ngp * 6 * m->ndof_e, per = sizeof(double) * (sB + m->ngp + (size_t)m->ngp * m->npz + g->kl);
    long max_cls = GEO_CAP_BYTES / (long)per;
    if (max_cls > m->nz) max_cls = m->nz;
    /* mean zone size from the bounding box */
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int p = 0; p < m->nn; p++)
        for (int d = 0; d < 3; d++) { lo[d] = fmin(lo[d], x[3 * p + d]); hi[d] = fmax(hi[d], x[3 * p + d]); }
    double diag = 0.0;
    for (int d = 0; d < 3; d++) diag += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    double h = sqrt(diag) / pow((double)m->nz, 1.0 / m->dim);
    long hs = 1;
    while (hs < 2L * m->nz) hs <<= 1;
    int *tab = malloc(sizeof(int) * (size_t)hs);
    g->x = malloc(sizeof(double) * 3 * (size_t)m->nn);
    g->cls = malloc(sizeof(int) * (size_t)m->nz);
    g->key = malloc(sizeof(double) * (size_t)g->kl * (size_t)(max_cls > 0 ? max_cls : 1));
    if (!tab || !g->x || !g->cls || !g->key || !(h > 0) || !isfinite(h)) {
        free(tab); geo_free(g); g->built = 0; return 1;
    }
    memcpy(g->x, x, sizeof(double) * 3 * (size_t)m->nn);
    for (long i = 0; i < hs; i++) tab[i] = -1;
    double tq = 1e-7 * h, tv = 1e-12 * h, xe[3 * MS_MAX_NPZ], key[3 * MS_MAX_NPZ + 1];
    for (int z = 0; z < m->nz; z++) {
        ms_zone_coords(m, z, xe);
        for (int a = 0, k = 0; a < m->npz; a++)
            for (int d = 0; d < 3; d++) key[k++] = xe[3 * a + d] - xe[d];
        key[g->kl - 1] = m->geom == CM_GEOM_RZ ? xe[0] : 0.0;
        unsigned long long hh = 1469598103934665603ULL;
        for (int k = 0; k < g->kl; k++) hh = mix64(hh, (unsigned long long)llround(key[k] / tq));
        long s = (long)(hh & (unsigned long long)(hs - 1));
        g->cls[z] = -1;
        for (;;) {
            int c = tab[s];
            if (c < 0) {
                if (g->ncls < max_cls) {
                    c = g->ncls++;
                    memcpy(g->key + (size_t)c * g->kl, key, sizeof(double) * (size_t)g->kl);
                    tab[s] = c;
                    g->cls[z] = c;
                }
                break;
            }
            const double *kc = g->key + (size_t)c * g->kl;
            int same = 1;
            for (int k = 0; k < g->kl && same; k++) same = fabs(key[k] - kc[k]) <= tv;
            if (same) { g->cls[z] = c; break; }
            s = (s + 1) & (hs - 1);
        }
    }
    free(tab);
    g->B = malloc(sizeof(double) * sB * (size_t)(g->ncls ? g->ncls : 1));
    g->w = malloc(sizeof(double) * (size_t)m->ngp * (size_t)(g->ncls ? g->ncls : 1));
    g->N = malloc(sizeof(double) * (size_t)m->ngp * m->npz * (size_t)(g->ncls ? g->ncls : 1));
    if (!g->B || !g->w || !g->N) { geo_free(g); g->built = 0; return 1; }
    /* each class's operators from its first zone; a zone the kernel rejects is not cached
     * (the solve reports it with its number) */
    unsigned char *done = calloc((size_t)(g->ncls ? g->ncls : 1), 1);
    if (!done) { geo_free(g); g->built = 0; return 1; }
    for (int z = 0; z < m->nz; z++) {
        int c = g->cls[z];
        if (c < 0 || done[c]) continue;
        double vol;
        ms_zone_coords(m, z, xe);
        if (ms_elem_bmat(&m->ek, xe, g->B + (size_t)c * sB, g->w + (size_t)c * m->ngp, &vol, NULL,
                         g->N + (size_t)c * m->ngp * m->npz) != CM_OK) {
            cm_error_clear();
            done[c] = 2;
        } else done[c] = 1;
    }
    for (int z = 0; z < m->nz; z++) if (g->cls[z] >= 0 && done[g->cls[z]] != 1) g->cls[z] = -1;
    free(done);
    g->max_ke = (int)fmin((double)m->nz, (double)(KE_CAP_BYTES / (long)(sizeof(double) * m->ndof_e * m->ndof_e)));
    return 1;
}

/* B, weights and N of zone z: the class's, or computed into the caller's buffers. */
static int zone_geom(const geo_cache *g, const ms_model *m, int z, double *Bb, double *wb, double *Nb,
                     const double **B, const double **w, const double **N)
{
    if (g && g->cls && g->cls[z] >= 0) {
        size_t c = (size_t)g->cls[z];
        *B = g->B + c * (size_t)m->ngp * 6 * m->ndof_e;
        *w = g->w + c * (size_t)m->ngp;
        if (N) *N = g->N + c * (size_t)m->ngp * m->npz;
        return CM_OK;
    }
    double xe[3 * MS_MAX_NPZ], vol;
    ms_zone_coords(m, z, xe);
    CM_TRY(ms_elem_bmat(&m->ek, xe, Bb, wb, &vol, NULL, Nb));
    *B = Bb; *w = wb;
    if (N) *N = Nb;
    return CM_OK;
}

static long ke_slot(const geo_cache *g, int c, double K, double G)
{
    unsigned long long hh = mix64(mix64(mix64(1469598103934665603ULL, (unsigned long long)c), dbits(K)), dbits(G));
    return (long)(hh & (unsigned long long)(g->ke_hsize - 1));
}

/* The kept elastic stiffness of class c at (K, G), or NULL. */
static const double *ke_find(const geo_cache *g, int c, double K, double G)
{
    if (!g || c < 0 || !g->ke_hash) return NULL;
    for (long s = ke_slot(g, c, K, G);; s = (s + 1) & (g->ke_hsize - 1)) {
        int e = g->ke_hash[s];
        if (e < 0) return NULL;
        if (g->ke_cls[e] == c && g->ke_K[e] == K && g->ke_G[e] == G) return g->ke + (size_t)e * g->ne * g->ne;
    }
}

/* Keep Ke as class c's elastic stiffness at (K, G) when there is room (else nothing). */
static void ke_put(geo_cache *g, int c, double K, double G, const double *Ke)
{
    if (!g || c < 0 || g->nke >= g->max_ke) return;
    size_t ne2 = (size_t)g->ne * g->ne;
    if (!g->ke_hash) {
        long hs = 1;
        while (hs < 2L * g->max_ke) hs <<= 1;
        g->ke_hash = malloc(sizeof(int) * (size_t)hs);
        if (!g->ke_hash) return;
        for (long i = 0; i < hs; i++) g->ke_hash[i] = -1;
        g->ke_hsize = hs;
    }
    if (g->nke == g->cap_ke) {
        int nc = g->cap_ke ? 2 * g->cap_ke : 16;
        if (nc > g->max_ke) nc = g->max_ke;
        int *c2 = realloc(g->ke_cls, sizeof(int) * (size_t)nc);
        if (c2) g->ke_cls = c2;
        double *k2 = realloc(g->ke_K, sizeof(double) * (size_t)nc);
        if (k2) g->ke_K = k2;
        double *g2 = realloc(g->ke_G, sizeof(double) * (size_t)nc);
        if (g2) g->ke_G = g2;
        double *e2 = realloc(g->ke, sizeof(double) * ne2 * (size_t)nc);
        if (e2) g->ke = e2;
        if (!c2 || !k2 || !g2 || !e2) return;
        g->cap_ke = nc;
    }
    int e = g->nke++;
    g->ke_cls[e] = c; g->ke_K[e] = K; g->ke_G[e] = G;
    memcpy(g->ke + (size_t)e * ne2, Ke, sizeof(double) * ne2);
    long s = ke_slot(g, c, K, G);
    while (g->ke_hash[s] >= 0) s = (s + 1) & (g->ke_hsize - 1);
    g->ke_hash[s] = e;
}

typedef struct {
    int neq;
    int *eq;            /* nn*dim -> equation, -1 prescribed */
    double *target;     /* nn*dim prescribed target (prescribed dofs) */
    int *platen_eq;     /* per bc: eq of its shared dof (-1) */
    double *fext;       /* nn*dim: gravity + tractions + platen forces at lam = 1 */
    double *f0;         /* nn*dim: internal force of the start state */
    double *fint;       /* nn*dim */
    double *fref;       /* nn: sum of magnitudes of contributions */
    double *R;          /* neq */
    double *du;         /* neq */
    double *u0;         /* nn*dim displacement at start */
    double *uc;         /* nn*dim displacement at the last committed sub-step */
    cm_sparse *A;
    cm_linsolver *ls;
    int *slots;         /* nz * ndof_e^2 (nnz < INT_MAX: sparse.h) */
    /* committed (start of sub-step) and trial Gauss point state */
    double *sig_c, *eps_c, *epsp_c, *epeq_c; int *flags_c;
    double *sig_t, *eps_t, *epsp_t, *epeq_t; int *flags_t;
    int c_borrowed;     /* the committed arrays are the model's own (m->sig ...): read, never
                           written or freed here (the first sub-step's start state) */
    int n_plastic_now;
    int n_nonel;        /* zones of the last assembly with a point off the elastic D */
    geo_cache *g;       /* the workspace's zone caches (NULL: none) */
    int ls_el;          /* ls factorises A, whose values are the elastic tangent at (Ka, Ga) */
    double *Ka, *Ga;    /* nz */
} work;

static void work_free(work *w)
{
    free(w->eq); free(w->target); free(w->platen_eq); free(w->fext); free(w->f0); free(w->fint);
    free(w->fref); free(w->R); free(w->du); free(w->u0); free(w->uc); free(w->slots);
    if (!w->c_borrowed) { free(w->sig_c); free(w->eps_c); free(w->epsp_c); free(w->epeq_c); free(w->flags_c); }
    free(w->sig_t); free(w->eps_t); free(w->epsp_t); free(w->epeq_t); free(w->flags_t);
    free(w->Ka); free(w->Ga);
    cm_linsolver_free(w->ls);
    cm_sparse_free(w->A);
}

/* Component index of an axis (0 x, 1 y, 2 z) in a node's dofs. */
static int axis_comp(const ms_model *m, int axis) { return m->dim == 2 ? (axis == 2 ? 1 : 0) : axis; }

/* Node p on side `face` of the model's box (ms_internal.h: structured meshes by index,
 * general ones by the box planes). */
static int on_face(const ms_model *m, int face, int p) { return (m->node_side[p] >> face) & 1; }

/* Prescribed dofs, platen dofs, numbering. */
static int build_dofs(ms_model *m, work *w)
{
    int nd = m->nn * m->dim;
    for (int d = 0; d < nd; d++) { w->eq[d] = 0; w->target[d] = NAN; }
    const double *x = cm_mesh_nodes(m->mesh);
    for (int p = 0; p < m->nn; p++) {
                for (int b = 0; b < m->n_bc; b++) {
                    const ms_bc *bc = &m->bc[b];
                    if (!on_face(m, bc->face, p)) continue;
                    if (bc->type == MS_BC_FIXED) {
                        for (int a = 0; a < 3; a++) {
                            if (m->dim == 2 && a == 1) continue;
                            int c = axis_comp(m, a);
                            w->eq[p * m->dim + c] = -1;
                            w->target[p * m->dim + c] = bc->disp_m[a];
                        }
                    } else if (bc->type == MS_BC_ROLLER ||
                               (bc->type == MS_BC_WELLBORE && ms_wellbore_cased(m, bc, x[3 * p + 2]))) {
                        int a = bc->face / 2, c = axis_comp(m, a);   /* a well bore's casing: u_r = 0 */
                        w->eq[p * m->dim + c] = -1;
                        w->target[p * m->dim + c] = bc->disp_m[a];
                    }
                }
                if (m->geom == CM_GEOM_RZ && x[3 * p] == 0.0) {   /* u_r = 0 on the axis */
                    w->eq[p * m->dim] = -1;
                    w->target[p * m->dim] = 0.0;
                }
    }
    for (int d = 0; d < nd; d++)
        if (!isnan(m->u_presc[d])) { w->eq[d] = -1; w->target[d] = m->u_presc[d]; }
    /* number free dofs; platen dofs share one equation per platen */
    int neq = 0;
    for (int b = 0; b < m->n_bc; b++) w->platen_eq[b] = -1;
    for (int b = 0; b < m->n_bc; b++) {
        const ms_bc *bc = &m->bc[b];
        if (bc->type != MS_BC_PLATEN) continue;
        int c = axis_comp(m, bc->face / 2);
        for (int p = 0; p < m->nn; p++) {
                    if (!on_face(m, bc->face, p)) continue;
                    int d = p * m->dim + c;
                    if (w->eq[d] < 0) continue;     /* a fixed/roller constraint wins */
                    if (w->platen_eq[b] < 0) w->platen_eq[b] = neq++;
                    w->eq[d] = -2 - b;              /* marker, resolved below */
        }
    }
    for (int d = 0; d < nd; d++) {
        if (w->eq[d] == 0) w->eq[d] = neq++;
        else if (w->eq[d] <= -2) w->eq[d] = w->platen_eq[-2 - w->eq[d]];
    }
    w->neq = neq;
    if (neq == 0) CM_FAIL(CM_ERR_INPUT, "mechsim: every displacement is prescribed; nothing to solve");
    return CM_OK;
}

/* Gravity, tractions, platen forces into fext. Gravity is the consistent body force
 * -int N rho g dV with the zone's own Gauss points and weights (the ring 2 pi r in r-z),
 * the same quadrature as f_int: for the geostatic state (scene_mech.c: sigma_v linear in z
 * inside each zone, continuous between zones, laterally uniform) the 2x2 rule integrates
 * both exactly on rectangular zones (the B-bar dilatation terms of a laterally uniform
 * stress cancel between side neighbours), so f_ext = f_int holds to round-off (unbalanced-force
 * ratio ~1e-16, tests/mechsim/test_ms_deposit.c) and the initial solve moves nothing. */
static int build_loads(ms_model *m, work *w)
{
    int nd = m->nn * m->dim;
    memset(w->fext, 0, sizeof(double) * (size_t)nd);
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    const double *x = cm_mesh_nodes(m->mesh);
    if (m->gravity_m_s2 > 0) {
        double Bb[MS_MAX_NGP * 6 * MS_MAX_EDOF], wb[MS_MAX_NGP], Nb[MS_MAX_NGP * MS_MAX_NPZ];
        const double *B, *wt, *N;
        for (int z = 0; z < m->nz; z++) {
            CM_TRY(zone_geom(w->g, m, z, Bb, wb, Nb, &B, &wt, &N));
            double rg = m->mat[m->zmat[z]].density_kg_m3 * m->gravity_m_s2;
            for (int ip = 0; ip < m->ngp; ip++)
                for (int a = 0; a < m->npz; a++)
                    w->fext[cn[z * m->npz + a] * m->dim + (m->dim - 1)] -= rg * N[ip * m->npz + a] * wt[ip];
        }
    }
    for (int b = 0; b < m->n_bc; b++) {
        const ms_bc *bc = &m->bc[b];
        if (bc->type != MS_BC_TRACTION && bc->type != MS_BC_PLATEN && bc->type != MS_BC_WELLBORE) continue;
        const int *cells = m->side_zone[bc->face], *lfs = m->side_face[bc->face];
        int nf = m->side_n[bc->face];
        int c = axis_comp(m, bc->face / 2);
        double nout = (bc->face % 2) ? 1.0 : -1.0;
        int nfn = m->dim == 2 ? 2 : 4;
        double area = 0.0;
        double *fw = calloc((size_t)nd, sizeof(double));
        if (!fw) CM_FAIL(CM_ERR_NOMEM, "out of memory");
        for (int f = 0; f < nf; f++) {
            int z = cells[f];
            double xf[12], wts[4];
            int ln[4];
            for (int a = 0; a < nfn; a++) {
                ln[a] = cn[z * m->npz + (m->dim == 2 ? QFACE[lfs[f]][a] : HFACE[lfs[f]][a])];
                for (int d = 0; d < 3; d++) xf[3 * a + d] = x[3 * ln[a] + d];
            }
            ms_elem_face_weights(&m->ek, nfn, xf, wts);
            double pf = 1.0;   /* a well bore: its pressure at the face midpoint (wellbore.h) */
            if (bc->type == MS_BC_WELLBORE) {
                pf = ms_wellbore_pressure(m, bc, z, 0.5 * (xf[2] + xf[5]));
                if (isnan(pf)) continue;   /* cased */
            }
            for (int a = 0; a < nfn; a++) { fw[ln[a] * m->dim + c] += pf * wts[a]; area += wts[a]; }
        }
        if (bc->type == MS_BC_WELLBORE) {
            for (int d = 0; d < nd; d++) w->fext[d] += -nout * fw[d];
        } else if (bc->type == MS_BC_TRACTION) {
            /* compressive pressure acts along the inward normal: f = -p n_out */
            for (int d = 0; d < nd; d++) w->fext[d] += -bc->pressure_pa * nout * fw[d];
        } else if (w->platen_eq[b] >= 0) {
            double F = bc->use_force ? bc->force_n : bc->pressure_pa * area;
            /* the whole force on the shared dof: put it on the first platen node */
            for (int d = 0; d < nd; d++)
                if (w->eq[d] == w->platen_eq[b]) { w->fext[d] += -F * nout; break; }
        }
        free(fw);
    }
    return CM_OK;
}

static int cmp_row(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

/* The tangent's pattern straight from the zone-node connectivity, in CSC: column e holds
 * the equations of every node sharing a zone with a node of e (a platen's shared equation:
 * the union over its nodes), and e itself. No pair list and no global sort (the pair list
 * held ndof_e^2 pairs a zone, 576 in 3D, and its sort was ~20 % of a 3D solve at 16^3). */
static int build_pattern(const ms_model *m, const work *w, cm_sparse **out)
{
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    int nn = m->nn, dim = m->dim, npz = m->npz, neq = w->neq, nd = nn * dim;
    int rc = CM_OK;
    long *nzp = calloc((size_t)nn + 1, sizeof(long)), *ep = calloc((size_t)neq + 1, sizeof(long));
    int *nzl = malloc(sizeof(int) * (size_t)m->nz * npz + 1), *edl = malloc(sizeof(int) * (size_t)nd + 1);
    int *nmark = malloc(sizeof(int) * (size_t)nn), *rmark = malloc(sizeof(int) * (size_t)neq);
    long *colptr = malloc(sizeof(long) * ((size_t)neq + 1)), cap = 0, nnz = 0;
    int *rows = NULL, *nbuf = NULL, nbcap = 64;
    if (!nzp || !ep || !nzl || !edl || !nmark || !rmark || !colptr) { rc = CM_ERR_NOMEM; goto out; }
    /* node -> zones, equation -> dofs */
    for (long k = 0; k < (long)m->nz * npz; k++) nzp[cn[k] + 1]++;
    for (int p = 0; p < nn; p++) nzp[p + 1] += nzp[p];
    {
        long *pos = malloc(sizeof(long) * (size_t)nn + 1);
        if (!pos) { rc = CM_ERR_NOMEM; goto out; }
        memcpy(pos, nzp, sizeof(long) * (size_t)nn);
        for (int z = 0; z < m->nz; z++)
            for (int a = 0; a < npz; a++) nzl[pos[cn[z * npz + a]]++] = z;
        free(pos);
    }
    for (int d = 0; d < nd; d++) if (w->eq[d] >= 0) ep[w->eq[d] + 1]++;
    for (int e = 0; e < neq; e++) ep[e + 1] += ep[e];
    {
        long *pos = malloc(sizeof(long) * (size_t)neq + 1);
        if (!pos) { rc = CM_ERR_NOMEM; goto out; }
        memcpy(pos, ep, sizeof(long) * (size_t)neq);
        for (int d = 0; d < nd; d++) if (w->eq[d] >= 0) edl[pos[w->eq[d]]++] = d;
        free(pos);
    }
    for (int p = 0; p < nn; p++) nmark[p] = -1;
    for (int e = 0; e < neq; e++) rmark[e] = -1;
    nbuf = malloc(sizeof(int) * (size_t)nbcap);
    if (!nbuf) { rc = CM_ERR_NOMEM; goto out; }
    cap = (long)neq * (dim == 3 ? 81 : 18) + 16;
    rows = cm_hugepage_advise(malloc(sizeof(int) * (size_t)cap), sizeof(int) * (size_t)cap);
    if (!rows) { rc = CM_ERR_NOMEM; goto out; }
    colptr[0] = 0;
    for (int e = 0; e < neq; e++) {
        long c0 = nnz;
        for (long t = ep[e]; t < ep[e + 1]; t++) {
            /* the neighbour nodes of the dof's node, ascending: the free dofs are numbered node
             * by node, so their rows come out ascending but for the platens' shared equations */
            int p = edl[t] / dim, nb = 0;
            for (long q = nzp[p]; q < nzp[p + 1]; q++) {
                const int *zn = cn + (size_t)nzl[q] * npz;
                for (int a = 0; a < npz; a++) {
                    int r = zn[a];
                    if (nmark[r] == (int)t) continue;
                    nmark[r] = (int)t;
                    if (nb == nbcap) {
                        int *n2 = realloc(nbuf, sizeof(int) * (size_t)(2 * nbcap));
                        if (!n2) { rc = CM_ERR_NOMEM; goto out; }
                        nbuf = n2; nbcap *= 2;
                    }
                    int b = nb++;
                    while (b > 0 && nbuf[b - 1] > r) { nbuf[b] = nbuf[b - 1]; b--; }
                    nbuf[b] = r;
                }
            }
            for (int i = 0; i < nb; i++)
                for (int k = 0; k < dim; k++) {
                    int f = w->eq[nbuf[i] * dim + k];
                    if (f < 0 || rmark[f] == e) continue;
                    rmark[f] = e;
                    if (nnz == cap) {
                        int *r2 = realloc(rows, sizeof(int) * (size_t)(2 * cap));
                        if (!r2) { rc = CM_ERR_NOMEM; goto out; }
                        rows = r2; cap *= 2;
                    }
                    rows[nnz++] = f;
                }
        }
        if (rmark[e] != e) {   /* every diagonal (cm_sparse_create's rule) */
            if (nnz == cap) {
                int *r2 = realloc(rows, sizeof(int) * (size_t)(2 * cap));
                if (!r2) { rc = CM_ERR_NOMEM; goto out; }
                rows = r2; cap *= 2;
            }
            rmark[e] = e;
            rows[nnz++] = e;
        }
        long len = nnz - c0;
        int *rr = rows + c0;
        int sorted = 1;
        for (long a = 1; a < len && sorted; a++) sorted = rr[a - 1] < rr[a];
        if (!sorted) qsort(rr, (size_t)len, sizeof(int), cmp_row);
        colptr[e + 1] = nnz;
    }
    /* the row array becomes the pattern's (no 64 MB copy at 40^3); trimmed to its length */
    {
        int *r2 = realloc(rows, sizeof(int) * (size_t)(nnz > 0 ? nnz : 1));
        if (r2) rows = r2;
        rc = cm_sparse_create_csc_owned(neq, colptr, rows, out);
        rows = NULL;
    }
out:
    free(nzp); free(ep); free(nzl); free(edl); free(nmark); free(rmark); free(colptr); free(rows); free(nbuf);
    if (rc == CM_ERR_NOMEM) CM_FAIL(CM_ERR_NOMEM, "out of memory for the stiffness pattern (%d equations)", neq);
    return rc;
}

/* The free local dofs of zone z: ed[i] its equation (-1 prescribed), ord[0 .. no) the free
 * ones by ascending equation (insertion sort); returns no. */
static int zone_eqs(const ms_model *m, const work *w, const int *cn, int z, int *ed, int *ord)
{
    int ne = m->ndof_e, no = 0;
    for (int a = 0; a < m->npz; a++)
        for (int k = 0; k < m->dim; k++) ed[a * m->dim + k] = w->eq[cn[z * m->npz + a] * m->dim + k];
    for (int i = 0; i < ne; i++) {
        if (ed[i] < 0) continue;
        int t = no++;
        while (t > 0 && ed[ord[t - 1]] > ed[i]) { ord[t] = ord[t - 1]; t--; }
        ord[t] = i;
    }
    return no;
}

/* Element slots are kept (w->slots: one int per element matrix entry) up to this many
 * bytes; beyond it the assembly finds each zone's entries by the same merge as it goes
 * (merge_add). At 40^3 hexahedra the slots were 147 MB of the 930 MB peak (and the first
 * touch of fresh pages is most of what memory costs here: common/hugepage.h). 2-D meshes
 * up to 16384 zones (the coupled scenes: 1e4, 2.6 MB) keep their slots; 3-D ones beyond
 * 1820 hexahedra (tests/mechsim/test_ms_amg.c: 13 x 12 x 13) merge. */
#define SLOT_CAP_BYTES (4L << 20)

/* Av[(ed[i], ed[j])] += Kz[i * ne + j] for the free local dofs: each column's rows are
 * sorted, so one merge of the zone's sorted free equations with the column finds all its
 * entries (build_matrix's slot search, without storing the slots). */
static void merge_add(const int *cp, const int *ri, int ne, const int *ed, const int *ord, int no,
                      const double *Kz, double *Av)
{
    int off[MS_MAX_EDOF], prev = -1;   /* the last merged column's entries, from its start (-1: none) */
    for (int j = 0; j < ne; j++) {
        if (ed[j] < 0) continue;
        int k0 = cp[ed[j]], ke = cp[ed[j] + 1], t = 0;
        /* a node's columns have one row pattern (build_pattern): the last column's offsets
         * serve when they check out here (equal length, every row where it should be) */
        if (prev >= 0 && ke - k0 == cp[prev + 1] - cp[prev])
            for (; t < no; t++) {
                int o = off[t];
                if (o >= 0 ? ri[k0 + o] != ed[ord[t]] : 1) break;
            }
        if (t < no) {
            int k = k0;
            for (t = 0; t < no; t++) {
                int i = ord[t];
                while (k < ke && ri[k] < ed[i]) k++;
                off[t] = k < ke && ri[k] == ed[i] ? k - k0 : -1;
            }
        }
        prev = ed[j];
        for (t = 0; t < no; t++) if (off[t] >= 0) Av[k0 + off[t]] += Kz[ord[t] * ne + j];
    }
}

static int build_matrix(ms_model *m, work *w)
{
    int ne = m->ndof_e;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    long cap = (long)m->nz * ne * ne;
    int ed[MS_MAX_EDOF];
    CM_TRY(build_pattern(m, w, &w->A));
    cm_hugepage_advise(cm_sparse_values(w->A), sizeof(double) * (size_t)cm_sparse_nnz(w->A));
    /* the solver is created at the first factorisation, once the matrix holds values:
     * UMFPACK's symbolic analysis looks at them (with zeros it picked a pivot order that
     * left 1e-3 residuals at 1e4 zones) */
    if (cap * (long)sizeof(int) > SLOT_CAP_BYTES) return CM_OK;   /* merge_add at assembly */
    w->slots = cm_hugepage_advise(malloc(sizeof(int) * (size_t)cap), sizeof(int) * (size_t)cap);
    if (!w->slots) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    /* each column's rows are sorted: one merge of the zone's sorted free equations with the
     * column finds all its slots (576 binary searches a hexahedron took 7 % of the 16^3
     * run's instructions) */
    const int *cp = cm_sparse_colptr(w->A), *ri = cm_sparse_rowind(w->A);
    int ord[MS_MAX_EDOF];
    for (int z = 0; z < m->nz; z++) {
        int no = zone_eqs(m, w, cn, z, ed, ord);
        int *s = w->slots + (size_t)z * ne * ne;
        for (int i = 0; i < ne * ne; i++) s[i] = -1;
        for (int j = 0; j < ne; j++) {
            if (ed[j] < 0) continue;
            int k = cp[ed[j]], ke = cp[ed[j] + 1];
            for (int t = 0; t < no; t++) {
                int i = ord[t];
                while (k < ke && ri[k] < ed[i]) k++;
                if (k < ke && ri[k] == ed[i]) s[i * ne + j] = k;   /* else -1, as before */
            }
        }
    }
    return CM_OK;
}

/* The workspace: the pattern and solver of the last successful solve (see the header). */
struct ms_solver {
    int nz, npz, dim, nn, ne, neq, kind;
    int *cn, *eq;              /* connectivity (nz * npz) and numbering (nn * dim) it was built for */
    cm_sparse *A;
    int *slots;
    cm_linsolver *ls;          /* UMFPACK after its first factorisation; any kind holding an elastic tangent */
    unsigned char *zero;       /* per stored entry: exactly zero when the symbolic analysis ran */
    int ls_el;                 /* ls factorises A, the elastic tangent at the moduli (Ka, Ga) */
    double *Ka, *Ga;
    geo_cache geo;             /* zone operators and elastic element stiffnesses (kept while the mesh is) */
};

int ms_solver_create(ms_solver **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    return CM_OK;
}

static void keep_drop(ms_solver *k)
{
    free(k->cn); free(k->eq); free(k->slots); free(k->zero); free(k->Ka); free(k->Ga);
    cm_sparse_free(k->A);
    cm_linsolver_free(k->ls);
    geo_cache g = k->geo;      /* the zone caches check their own validity (geo_build) */
    memset(k, 0, sizeof *k);
    k->geo = g;
}

void ms_solver_free(ms_solver *s)
{
    if (!s) return;
    keep_drop(s);
    geo_free(&s->geo);
    free(s);
}

/* Take the kept pattern (and solver) when they were built for this model's zones and
 * numbering; *zero: the zero map of the kept solver's analysis (NULL: no solver kept). */
static int keep_take(ms_solver *k, const ms_model *m, work *w, unsigned char **zero)
{
    *zero = NULL;
    if (!k) return 0;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    size_t ncn = (size_t)m->nz * m->npz, nd = (size_t)m->nn * m->dim;
    int same = k->A && k->nz == m->nz && k->npz == m->npz && k->dim == m->dim &&
               k->nn == m->nn && k->ne == m->ndof_e && k->neq == w->neq &&
               memcmp(k->cn, cn, sizeof(int) * ncn) == 0 && memcmp(k->eq, w->eq, sizeof(int) * nd) == 0;
    if (!same) { keep_drop(k); return 0; }
    w->A = k->A; w->slots = k->slots;
    k->A = NULL; k->slots = NULL;
    if (k->ls && k->kind == m->linear_solver) {
        w->ls = k->ls; *zero = k->zero; k->zero = NULL;
        w->ls_el = k->ls_el;
        if (k->ls_el) { free(w->Ka); free(w->Ga); w->Ka = k->Ka; w->Ga = k->Ga; k->Ka = k->Ga = NULL; }
    } else { cm_linsolver_free(k->ls); free(k->zero); k->zero = NULL; }
    k->ls = NULL;
    k->ls_el = 0;
    return 1;
}

/* After a successful solve: keep w's pattern and solver for the next one (k NULL: drop). */
static void keep_put(ms_solver *k, const ms_model *m, work *w, unsigned char *zero)
{
    if (!k) { free(zero); return; }
    keep_drop(k);
    size_t ncn = (size_t)m->nz * m->npz, nd = (size_t)m->nn * m->dim;
    k->cn = malloc(sizeof(int) * ncn);
    k->eq = malloc(sizeof(int) * nd);
    if (!k->cn || !k->eq) { keep_drop(k); free(zero); return; }
    memcpy(k->cn, cm_mesh_cell_nodes(m->mesh), sizeof(int) * ncn);
    memcpy(k->eq, w->eq, sizeof(int) * nd);
    k->nz = m->nz; k->npz = m->npz; k->dim = m->dim; k->nn = m->nn;
    k->ne = m->ndof_e; k->neq = w->neq; k->kind = m->linear_solver;
    k->A = w->A; k->slots = w->slots;
    w->A = NULL; w->slots = NULL;
    if (zero && m->linear_solver == CM_LS_UMFPACK) { k->ls = w->ls; k->zero = zero; w->ls = NULL; }
    else free(zero);
    /* an elastic tangent's factorisation is kept for any solver: the next solve uses it as
     * it is when the moduli are the same (no refactorisation), else refactorises afresh */
    if (w->ls_el && w->ls) { k->ls = w->ls; w->ls = NULL; }
    if (k->ls && w->ls_el) {
        k->ls_el = 1; k->Ka = w->Ka; k->Ga = w->Ga; w->Ka = w->Ga = NULL;
    }
}

/* Relative tolerance of the iterative linear solve when the tangent is not the elastic one
 * (inexact Newton: the step's error is then of order 1e-4 of the residual, below what the
 * tangent's own linearisation error leaves; linear_solve below) */
#define MS_ETA_PLASTIC 1e-4

/* Exact-zero map of the matrix values (NULL when out of memory). */
static unsigned char *zero_map(cm_sparse *A)
{
    long nnz = cm_sparse_nnz(A);
    const double *v = cm_sparse_values(A);
    unsigned char *z = malloc((size_t)(nnz > 0 ? nnz : 1));
    if (z) for (long k = 0; k < nnz; k++) z[k] = v[k] == 0.0;
    return z;
}

/* The rigid-body modes of the AMG solver (common/saamg.h): node and component of every
 * equation (a platen's shared equation: node -1), the nodes' in-plane coordinates (x, z in
 * 2D, x, y, z in 3D); axisymmetric models have no rotation mode. */
static int set_modes(const ms_model *m, const work *w)
{
    int nd = m->nn * m->dim;
    int *node = malloc(sizeof(int) * (size_t)w->neq), *comp = malloc(sizeof(int) * (size_t)w->neq);
    double *xy = malloc(sizeof(double) * (size_t)nd);
    if (!node || !comp || !xy) { free(node); free(comp); free(xy); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    for (int e = 0; e < w->neq; e++) { node[e] = -2; comp[e] = 0; }
    for (int d = 0; d < nd; d++) {
        int e = w->eq[d];
        if (e < 0) continue;
        node[e] = node[e] == -2 ? d / m->dim : -1;
        comp[e] = d % m->dim;
    }
    const double *x = cm_mesh_nodes(m->mesh);
    for (int p = 0; p < m->nn; p++)
        for (int k = 0; k < m->dim; k++) xy[p * m->dim + k] = x[3 * p + (m->dim == 2 && k == 1 ? 2 : k)];
    int rc = cm_linsolver_set_modes(w->ls, node, comp, m->nn, m->dim, m->geom != CM_GEOM_RZ, xy);
    free(node); free(comp); free(xy);
    return rc;
}

/* Material point update of one Gauss point: the material's table (mat_ops.h), or elastic
 * for every model when [mechanics] plasticity = false. */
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

/* Internal force (and the tangent if want_K) at displacement u, load fraction lam, with the
 * Gauss point state committed at lam_c. Trial Gauss point state into w->*_t; w->n_nonel counts
 * the zones with a point whose D is not the zone's elastic D (the tangent is the elastic one
 * when it is 0). The element stiffness of an all-elastic zone comes from the workspace's
 * cache when kept (geo_cache above). */
static int assemble(ms_model *m, work *w, const double *u, double lam, double lam_c, int want_K)
{
    int ne = m->ndof_e, nd = m->nn * m->dim;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    memset(w->fint, 0, sizeof(double) * (size_t)nd);
    memset(w->fref, 0, sizeof(double) * (size_t)m->nn);
    if (want_K) { cm_sparse_zero(w->A); w->ls_el = 0; }   /* A no longer what ls factorised */
    double *Av = want_K ? cm_sparse_values(w->A) : NULL;
    double Bb[MS_MAX_NGP * 6 * MS_MAX_EDOF], wb[MS_MAX_NGP];
    const double *B, *wt;
    double ue[MS_MAX_EDOF], fe[MS_MAX_EDOF], Ke[MS_MAX_EDOF * MS_MAX_EDOF], DB[6 * MS_MAX_EDOF];
    double Dg[MS_MAX_NGP][36], De[36];
    w->n_plastic_now = 0;
    w->n_nonel = 0;
    for (int z = 0; z < m->nz; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        CM_TRY(zone_geom(w->g, m, z, Bb, wb, NULL, &B, &wt, NULL));
        ms_el_stiffness(m->K[z], m->G[z], De);
        for (int a = 0; a < m->npz; a++)
            for (int k = 0; k < m->dim; k++) ue[a * m->dim + k] = u[cn[z * m->npz + a] * m->dim + k];
        double p = m->pp[z] + lam * (m->pp_t[z] - m->pp[z]);
        double dT = (lam - lam_c) * (m->temp_t[z] - m->temp[z]);
        memset(fe, 0, sizeof(double) * (size_t)ne);
        int zone_plastic = 0, zone_el = 1;
        for (int ip = 0; ip < m->ngp; ip++) {
            size_t g = (size_t)z * m->ngp + ip;
            const double *b = B + (size_t)ip * 6 * ne;
            double eps[6], deps[6], sig[6], st[6];
            double *D = Dg[ip];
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
            if (zone_el && (pn || memcmp(D, De, sizeof De) != 0)) zone_el = 0;
            memcpy(&w->sig_t[6 * g], sig, sizeof sig);
            memcpy(&w->eps_t[6 * g], eps, sizeof eps);
            ms_el_total_from_effective(sig, mt->biot, p, st);
            for (int c = 0; c < ne; c++) {
                double s = 0.0;
                for (int r = 0; r < 6; r++) s += b[r * ne + c] * st[r];
                fe[c] += s * wt[ip];
            }
        }
        w->n_plastic_now += zone_plastic;
        w->n_nonel += !zone_el;
        for (int a = 0; a < m->npz; a++) {
            int node = cn[z * m->npz + a];
            double mag = 0.0;
            for (int k = 0; k < m->dim; k++) {
                w->fint[node * m->dim + k] += fe[a * m->dim + k];
                mag += fe[a * m->dim + k] * fe[a * m->dim + k];
            }
            w->fref[node] += sqrt(mag);
        }
        if (!want_K) continue;
        int cls = w->g && w->g->cls ? w->g->cls[z] : -1;
        const double *Kz = zone_el ? ke_find(w->g, cls, m->K[z], m->G[z]) : NULL;
        if (!Kz) {
            memset(Ke, 0, sizeof(double) * (size_t)ne * ne);
            for (int ip = 0; ip < m->ngp; ip++) {
                const double *b = B + (size_t)ip * 6 * ne, *D = Dg[ip];
                for (int r = 0; r < 6; r++)
                    for (int c = 0; c < ne; c++) {
                        double s = 0.0;
                        for (int q = 0; q < 6; q++) s += D[6 * r + q] * b[q * ne + c];
                        DB[r * ne + c] = s * wt[ip];
                    }
                for (int i = 0; i < ne; i++)
                    for (int r = 0; r < 6; r++) {
                        double bri = b[r * ne + i];
                        if (bri == 0.0) continue;
                        const double *dbr = &DB[r * ne];
                        double *kr = &Ke[i * ne];
                        for (int j = 0; j < ne; j++) kr[j] += bri * dbr[j];
                    }
            }
            if (zone_el && cls >= 0) ke_put(w->g, cls, m->K[z], m->G[z], Ke);
            Kz = Ke;
        }
        if (w->slots) {
            const int *s = w->slots + (size_t)z * ne * ne;
            for (int i = 0; i < ne * ne; i++) if (s[i] >= 0) Av[s[i]] += Kz[i];
        } else {
            int ed[MS_MAX_EDOF], ord[MS_MAX_EDOF], no = zone_eqs(m, w, cn, z, ed, ord);
            merge_add(cm_sparse_colptr(w->A), cm_sparse_rowind(w->A), ne, ed, ord, no, Kz, Av);
        }
    }
    return CM_OK;
}

/* Residual at lam into w->R and the ratios. Returns 0, or -1 on a non-finite value. */
static int residual(ms_model *m, work *w, double lam, double ratio[3])
{
    int nd = m->nn * m->dim;
    memset(w->R, 0, sizeof(double) * (size_t)w->neq);
    double *fu = calloc((size_t)m->nn, sizeof(double));
    double *fp = calloc((size_t)m->n_bc + 1, sizeof(double)), *fpr = calloc((size_t)m->n_bc + 1, sizeof(double));
    if (!fu || !fp || !fpr) { free(fu); free(fp); free(fpr); return -2; }
    double fref_max = 0.0;
    for (int n = 0; n < m->nn; n++) {
        double ap = 0.0;
        for (int k = 0; k < m->dim; k++) {
            int d = n * m->dim + k;
            double fa = w->f0[d] + lam * (w->fext[d] - w->f0[d]);
            ap += fa * fa;
            double r = fa - w->fint[d];
            if (w->eq[d] >= 0) w->R[w->eq[d]] += r;
        }
        w->fref[n] += sqrt(ap);
        fref_max = fmax(fref_max, w->fref[n]);
    }
    /* per-node unbalanced force: non-platen free components; platens as one node each */
    double sum_u = 0, sum_r = 0, max_loc = 0, max_u = 0;
    int nunits = 0;
    double floor_ref = 1e-10 * fref_max;
    for (int n = 0; n < m->nn; n++) {
        double s = 0.0;
        int has = 0, plat = 0;
        for (int k = 0; k < m->dim; k++) {
            int d = n * m->dim + k, e = w->eq[d];
            if (e < 0) continue;
            int isp = 0;
            for (int b = 0; b < m->n_bc; b++)
                if (w->platen_eq[b] == e) { isp = 1; fpr[b] += w->fref[n]; }
            if (isp) { plat = 1; continue; }
            s += w->R[e] * w->R[e];
            has = 1;
        }
        if (!has && !plat) continue;
        if (has) {
            fu[n] = sqrt(s);
            sum_u += fu[n];
            sum_r += w->fref[n];
            max_u = fmax(max_u, fu[n]);
            max_loc = fmax(max_loc, fu[n] / fmax(w->fref[n], floor_ref));
            nunits++;
        }
    }
    for (int b = 0; b < m->n_bc; b++) {
        if (w->platen_eq[b] < 0) continue;
        double fu_b = fabs(w->R[w->platen_eq[b]]);
        sum_u += fu_b;
        sum_r += fpr[b];
        max_u = fmax(max_u, fu_b);
        max_loc = fmax(max_loc, fu_b / fmax(fpr[b], floor_ref));
        nunits++;
    }
    free(fu); free(fp); free(fpr);
    if (!(fref_max > 0)) {             /* nothing loaded at all: exactly balanced */
        ratio[0] = ratio[1] = ratio[2] = 0.0;
    } else {
        ratio[0] = max_loc;
        ratio[1] = sum_r > 0 ? sum_u / sum_r : 0.0;
        ratio[2] = nunits && sum_r > 0 ? max_u / (sum_r / nunits) : 0.0;
    }
    for (int e = 0; e < w->neq; e++) if (!isfinite(w->R[e])) return -1;
    for (int i = 0; i < 3; i++) if (!isfinite(ratio[i])) return -1;
    (void)nd;
    return 0;
}

/* Displacement at lam: free dofs from uc + du; prescribed ones interpolated. */
static void set_prescribed(ms_model *m, work *w, double *u, double lam)
{
    int nd = m->nn * m->dim;
    for (int d = 0; d < nd; d++)
        if (w->eq[d] < 0) u[d] = w->u0[d] + lam * (w->target[d] - w->u0[d]);
}

/* f_0 = internal force of the committed state (its stress and pore pressure) into w->f0;
 * fref (nn, may be NULL): plus each zone's nodal force magnitudes. A zero-increment
 * elastic/MC call would return the committed stress only inside (or on) the yield surface;
 * computing from the committed stress directly lets the stepping release an initial stress
 * outside the surface too. */
static int start_force(ms_model *m, work *w, double *fref)
{
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    double Bb[MS_MAX_NGP * 6 * MS_MAX_EDOF], wb[MS_MAX_NGP], fe[MS_MAX_EDOF];
    const double *B, *wt;
    int ne = m->ndof_e;
    for (int z = 0; z < m->nz; z++) {
        CM_TRY(zone_geom(w->g, m, z, Bb, wb, NULL, &B, &wt, NULL));
        double bio = m->mat[m->zmat[z]].biot;
        memset(fe, 0, sizeof(double) * (size_t)ne);
        for (int ip = 0; ip < m->ngp; ip++) {
            const double *b = B + (size_t)ip * 6 * ne, *sg = &m->sig[6 * ((size_t)z * m->ngp + ip)];
            double st[6];
            ms_el_total_from_effective(sg, bio, m->pp[z], st);
            for (int a = 0; a < m->npz; a++)      /* f0 summed point by point (as before fref) */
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
    return CM_OK;
}

/* The linear solve of one Newton iteration, A du = R, with the solver of [mechanics]
 * linear_solver (common/sparse.h: UMFPACK or KLU LU; the tangent is non-symmetric for
 * psi != phi). The one place that factorises: a kept UMFPACK solver (keep_take) is used at
 * the first factorisation of a solve only if its symbolic analysis saw the exact zeros this
 * matrix has (*zero, the map of the matrix it analysed; the header says why); a new solver's
 * map is recorded. Returns CM_OK, > 0 for a singular tangent (the caller cuts the sub-step),
 * < 0 for a hard error. */
static int linear_solve(const ms_model *m, work *w, int *first_factor, unsigned char **zero)
{
    w->ls_el = 0;
    if (*first_factor && w->ls) {
        unsigned char *zn = zero_map(w->A);
        long nnz = cm_sparse_nnz(w->A);
        if (!zn || !*zero || memcmp(zn, *zero, (size_t)nnz) != 0) {
            cm_linsolver_free(w->ls);
            w->ls = NULL;
            free(*zero);
            *zero = NULL;
        }
        free(zn);
    }
    int fresh = !w->ls;
    int lrc = w->ls ? CM_OK : cm_linsolver_create((cm_ls_kind)m->linear_solver, w->A, &w->ls);
    if (lrc < 0) return lrc;
    cm_linsolver_set_fault(w->ls, m->fault);
    if (fresh && lrc == CM_OK && m->linear_solver == CM_LS_UMFPACK) { free(*zero); *zero = zero_map(w->A); }
    if (fresh && lrc == CM_OK && m->linear_solver == CM_LS_SAAMG) lrc = set_modes(m, w);
    *first_factor = 0;
    /* the AMG's Krylov tolerance: 1e-10 for an elastic tangent (a linear model converges in
     * one Newton iteration, to the closed form's 1e-12), MS_ETA_PLASTIC for a tangent with
     * yielding points: Newton takes as many iterations either way (16^3 oedometer, every
     * zone yielding: 2), while GMRES's last six digits took 90% of its iterations (667 -> 65) */
    if (lrc == CM_OK && m->linear_solver == CM_LS_SAAMG)
        lrc = cm_linsolver_set_iter(w->ls, w->n_nonel > 0 ? MS_ETA_PLASTIC : 1e-10, 0, 0);
    if (lrc == CM_OK) lrc = cm_linsolver_factor(w->ls, w->A);
    if (lrc == CM_OK && w->n_nonel == 0) {   /* an elastic tangent: remember its moduli */
        memcpy(w->Ka, m->K, sizeof(double) * (size_t)m->nz);
        memcpy(w->Ga, m->G, sizeof(double) * (size_t)m->nz);
        w->ls_el = 1;
    }
    if (lrc == CM_OK) lrc = cm_linsolver_solve(w->ls, w->R, w->du);
    return lrc;
}

/* ls already factorises the tangent of this iterate: the elastic tangent it holds, at the
 * zones' current moduli (the assembly found every point elastic). */
static int tangent_kept(const ms_model *m, const work *w)
{
    return w->ls && w->ls_el && memcmp(w->Ka, m->K, sizeof(double) * (size_t)m->nz) == 0 &&
           memcmp(w->Ga, m->G, sizeof(double) * (size_t)m->nz) == 0;
}

#define GP_COPY(dst, src, n) memcpy((dst), (src), sizeof(*(dst)) * (size_t)(n))
#define GP_SWAP(a, b) do { void *t_ = (a); (a) = (b); (b) = t_; } while (0)

int ms_model_solve(ms_model *m, double ratio_target, int max_newton, ms_solve_info *info)
{
    return ms_model_solve_with(m, NULL, ratio_target, max_newton, info);
}

int ms_model_solve_with(ms_model *m, ms_solver *ws, double ratio_target, int max_newton, ms_solve_info *info)
{
    ms_solve_info inf;
    memset(&inf, 0, sizeof inf);
    double t_start = cm_wall_s();
    if (ratio_target <= 0) ratio_target = m->ratio_target;
    if (max_newton <= 0) max_newton = m->max_newton;
    work w;
    memset(&w, 0, sizeof w);
    ms_solver *own = NULL;        /* no workspace given: one for this solve only */
    if (!ws) {
        int orc = ms_solver_create(&own);
        if (orc != CM_OK) return orc;
        ws = own;
    }
    unsigned char *zero = NULL;   /* exact zeros of the matrix w.ls analysed (UMFPACK) */
    int first_factor = 1;
    int nd = m->nn * m->dim;
    size_t ng = (size_t)m->nz * m->ngp;
    int rc = CM_OK;
#define WALLOC(p, n) do { (p) = cm_hugepage_advise(calloc(((size_t)(n)) > 0 ? ((size_t)(n)) : 1u, sizeof *(p)), sizeof *(p) * (size_t)(n)); if (!(p)) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto done; } } while (0)
    WALLOC(w.eq, nd); WALLOC(w.target, nd); WALLOC(w.platen_eq, m->n_bc + 1);
    WALLOC(w.fext, nd); WALLOC(w.f0, nd); WALLOC(w.fint, nd); WALLOC(w.fref, m->nn);
    WALLOC(w.u0, nd); WALLOC(w.uc, nd); WALLOC(w.Ka, m->nz); WALLOC(w.Ga, m->nz);
    /* the Gauss point state: the first sub-step's committed state is the model's own arrays
     * (read only: a collapse leaves them as they were), the trial state w's; the first commit
     * makes the trial arrays the committed ones, a later sub-step gets new trial arrays, and
     * success hands the committed arrays to the model (pointer swaps). Two copies of the
     * state fewer than copying it in and out (6 x 25 MB at 40^3: fresh pages and memcpy were a
     * fifth of that run's cycles, perf, docs/scaling.md) */
    w.sig_c = m->sig; w.eps_c = m->eps; w.epsp_c = m->epsp; w.epeq_c = m->epeq; w.flags_c = m->flags;
    w.c_borrowed = 1;
#define GP_TRIAL() do { WALLOC(w.sig_t, 6 * ng); WALLOC(w.eps_t, 6 * ng); WALLOC(w.epsp_t, 6 * ng); WALLOC(w.epeq_t, ng); WALLOC(w.flags_t, ng); } while (0)
    GP_TRIAL();
    if ((rc = build_dofs(m, &w)) != CM_OK) goto done;
    WALLOC(w.R, w.neq); WALLOC(w.du, w.neq);
    int geo_new = geo_build(&ws->geo, m);
    w.g = ws->geo.built ? &ws->geo : NULL;
    if ((rc = build_loads(m, &w)) != CM_OK) goto done;
    if (!keep_take(ws, m, &w, &zero) && (rc = build_matrix(m, &w)) != CM_OK) goto done;
    if (geo_new) w.ls_el = 0;     /* same pattern, other coordinates: the kept tangent is not this one */

    GP_COPY(w.u0, m->u, nd);
    GP_COPY(w.uc, m->u, nd);

    /* f_0: internal force of the start state = f_int(u0, lam 0) with zero increment */
    if ((rc = start_force(m, &w, NULL)) != CM_OK) goto done;

    double *u = m->u;
    double lam_c = 0.0, dlam0 = 1.0 / m->substeps, dlam = dlam0;
    int cuts_in_row = 0;
    double ratio[3] = {0, 0, 0};
    char why[512] = "";
    while (lam_c < 1.0) {
        double lam = fmin(1.0, lam_c + dlam);
        if (1.0 - lam < 1e-12) lam = 1.0;
        GP_COPY(u, w.uc, nd);
        set_prescribed(m, &w, u, lam);
        int ok = 0, it;
        double r0 = HUGE_VAL;
        for (it = 0; it <= max_newton; it++) {
            /* with an elastic tangent factorised at these moduli, the forces alone first: the
             * tangent is assembled (a second pass) only if a point left the elastic range */
            int kept = tangent_kept(m, &w);
            if (getenv("MECHSIM_DEBUG") && w.ls && w.ls_el && !kept) {
                int nch = 0; double mx = 0;
                for (int z = 0; z < m->nz; z++) if (m->K[z] != w.Ka[z] || m->G[z] != w.Ga[z]) { nch++; mx = fmax(mx, fabs(m->K[z] / w.Ka[z] - 1)); }
                fprintf(stderr, "mechsim: %d zones changed moduli (max rel %.3g)\n", nch, mx);
            }
            rc = assemble(m, &w, u, lam, lam_c, !kept);
            if (rc != CM_OK) {
                if (rc < 0 && rc != CM_ERR_NUMERIC) goto done;
                snprintf(why, sizeof why, "%s", cm_error_msg());
                break;
            }
            int q = residual(m, &w, lam, ratio);
            if (q == -2) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto done; }
            if (q < 0) { snprintf(why, sizeof why, "non-finite out-of-balance force"); break; }
            double rr = ratio[m->ratio_kind];
            if (getenv("MECHSIM_DEBUG"))
                fprintf(stderr, "mechsim: lam %.4g it %d ratio local %.3g average %.3g max %.3g\n", lam, it,
                        ratio[0], ratio[1], ratio[2]);
            if (it == 0) r0 = rr;
            /* at least one Newton correction per sub-step unless the start is balanced to
             * round-off: a small increment (a coupling call's dp) that happens to start below
             * the ratio target would otherwise leave its deformation out (the known weakness
             * of a 1e-5 ratio with small increments, docs/mech-coupling.md 1.7 table) */
            if (rr < ratio_target && (it > 0 || rr < 1e-13)) { ok = 1; break; }
            if (it == max_newton) {
                snprintf(why, sizeof why, "Newton did not converge in %d iterations (ratio %.3g)", max_newton, rr);
                break;
            }
            if (it > 3 && rr > 1e6 * r0) { snprintf(why, sizeof why, "Newton diverges (ratio %.3g)", rr); break; }
            if (kept && w.n_nonel > 0) {
                rc = assemble(m, &w, u, lam, lam_c, 1);   /* the same trial state, with K */
                if (rc != CM_OK) {
                    if (rc < 0 && rc != CM_ERR_NUMERIC) goto done;
                    snprintf(why, sizeof why, "%s", cm_error_msg());
                    break;
                }
                kept = 0;
            }
            int lrc = kept ? cm_linsolver_solve(w.ls, w.R, w.du) : linear_solve(m, &w, &first_factor, &zero);
            if (lrc != CM_OK) {
                if (lrc == CM_ERR_NOMEM) {   /* not a singular tangent: say so (exit 1) */
                    char msg[400];
                    snprintf(msg, sizeof msg, "%s", cm_error_msg());
                    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory in the linear solver "
                                         "(%s; %d unknowns%s): %s", cm_ls_kind_name((cm_ls_kind)m->linear_solver), w.neq,
                                         m->linear_solver == CM_LS_SAAMG ? "" : ", try linear_solver = amg", msg);
                    goto done;
                }
                if (lrc < 0) { rc = lrc; goto done; }
                snprintf(why, sizeof why, "singular tangent (%s)", cm_error_msg());
                break;
            }
            double dumax = 0.0;
            int finite = 1;
            for (int e = 0; e < w.neq; e++) { if (!isfinite(w.du[e])) finite = 0; dumax = fmax(dumax, fabs(w.du[e])); }
            if (!finite) { snprintf(why, sizeof why, "non-finite displacement correction"); break; }
            if (dumax > m->max_disp_m) {
                snprintf(why, sizeof why, "displacement correction %.3g m exceeds max_displacement_m %.3g m",
                         dumax, m->max_disp_m);
                break;
            }
            for (int d = 0; d < nd; d++) if (w.eq[d] >= 0) u[d] += w.du[w.eq[d]];
            inf.newton++;
            m->n_newton++;
        }
        cm_error_clear();
        if (ok) {
            /* commit the sub-step */
            /* the trial arrays become the committed ones: every assembly rewrites every
             * point's trial state, so swapping is a copy without the copying */
            GP_SWAP(w.sig_c, w.sig_t); GP_SWAP(w.eps_c, w.eps_t); GP_SWAP(w.epsp_c, w.epsp_t);
            GP_SWAP(w.epeq_c, w.epeq_t); GP_SWAP(w.flags_c, w.flags_t);
            if (w.c_borrowed) {   /* the trial pointers are the model's now: not ours to write */
                w.c_borrowed = 0;
                w.sig_t = w.eps_t = w.epsp_t = w.epeq_t = NULL; w.flags_t = NULL;
            }
            GP_COPY(w.uc, u, nd);
            lam_c = lam;
            if (!w.sig_t && lam_c < 1.0) GP_TRIAL();
            inf.substeps++;
            cuts_in_row = 0;
            dlam = fmin(2.0 * dlam, dlam0);
            double umax = 0.0;
            for (int d = 0; d < nd; d++) umax = fmax(umax, fabs(u[d] - w.u0[d]));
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
            /* the smallest sub-step is dlam0 / 2^max_cuts: approaching a limit load by ever
             * smaller successful steps (Zeno) is collapse too */
            if (++cuts_in_row > m->max_cuts || dlam < dlam0 * ldexp(1.0, -m->max_cuts)) { inf.collapse = 1; break; }
        }
    }
    inf.lambda = lam_c;
    inf.ratio = ratio[m->ratio_kind];
    inf.ratio_local = ratio[0]; inf.ratio_average = ratio[1]; inf.ratio_max = ratio[2];
    if (inf.collapse) {
        GP_COPY(m->u, w.u0, nd);      /* keep the last equilibrium */
        m->last_status = CM_NOT_CONVERGED;
        rc = cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED,
                             "collapse: no equilibrium beyond load fraction %.4g of the increment "
                             "(%d sub-step cuts; last: %s); the model keeps its previous equilibrium",
                             lam_c, inf.cuts, why[0] ? why : "displacement grows without equilibrium");
        goto done;
    }
    /* success: publish the state */
    if (!w.c_borrowed) {   /* the committed arrays become the model's; its old ones are freed with w */
        GP_SWAP(m->sig, w.sig_c); GP_SWAP(m->eps, w.eps_c); GP_SWAP(m->epsp, w.epsp_c);
        GP_SWAP(m->epeq, w.epeq_c); GP_SWAP(m->flags, w.flags_c);
    }
    memcpy(m->pp, m->pp_t, sizeof(double) * (size_t)m->nz);
    memcpy(m->temp, m->temp_t, sizeof(double) * (size_t)m->nz);
    for (int d = 0; d < nd; d++) if (w.eq[d] < 0) m->u[d] = w.target[d];
    inf.n_plastic = 0;
    for (int z = 0; z < m->nz; z++)
        if (ms_model_zone_flags(m, z) & (MS_MC_SHEAR_NOW | MS_MC_TENSION_NOW)) inf.n_plastic++;
    m->last_ratio = inf.ratio;
    m->last_status = 0;
    m->n_solves++;
    m->n_substeps_done += inf.substeps;
    rc = ms_coupling_update_porosity(m);
    if (rc == CM_OK) { keep_put(ws, m, &w, zero); zero = NULL; }
done:
    free(zero);
    work_free(&w);
    ms_solver_free(own);
    inf.wall_s = cm_wall_s() - t_start;
    if (info) *info = inf;
    return rc;
}

int ms_model_unbalanced(ms_model *m, double ratio[3])
{
    work w;
    memset(&w, 0, sizeof w);
    int nd = m->nn * m->dim, rc = CM_OK;
    ratio[0] = ratio[1] = ratio[2] = NAN;
    WALLOC(w.eq, nd); WALLOC(w.target, nd); WALLOC(w.platen_eq, m->n_bc + 1);
    WALLOC(w.fext, nd); WALLOC(w.f0, nd); WALLOC(w.fint, nd); WALLOC(w.fref, m->nn);
    if ((rc = build_dofs(m, &w)) != CM_OK) goto done;
    WALLOC(w.R, w.neq);
    if ((rc = build_loads(m, &w)) != CM_OK) goto done;
    if ((rc = start_force(m, &w, w.fref)) != CM_OK) goto done;
    memcpy(w.fint, w.f0, sizeof(double) * (size_t)nd);
    /* R = f_ext - f_int of the state as it stands (lam = 1, no increment) */
    int q = residual(m, &w, 1.0, ratio);
    if (q == -2) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    else if (q < 0) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NUMERIC, "non-finite out-of-balance force");
done:
    work_free(&w);
    return rc;
}
