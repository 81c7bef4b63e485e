/* sparse.c - CSC pattern assembly, the KLU / UMFPACK backends and the block-ILU(0)
 * preconditioned GMRES backend (see sparse.h). */
#include "sparse.h"
#include "amg.h"
#include "fault.h"
#include "fsutil.h"
#include "saamg.h"
#include "status.h"

#include <float.h>
#include <klu.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <umfpack.h>

struct cm_sparse {
    int n;
    long nnz;
    int *colptr, *rowind;
    double *val;
};

struct cm_linsolver {
    cm_ls_kind kind;
    cm_fault *fault;          /* fault injection (common/fault.h), NULL: none */
    int n;
    double *work;
    /* KLU */
    klu_common kc;
    klu_symbolic *ksym;
    klu_numeric *knum;
    /* UMFPACK */
    void *usym, *unum;
    double uctl[UMFPACK_CONTROL], uinfo[UMFPACK_INFO];
    SuiteSparse_long *ucp, *uri; /* 64-bit copies of the pattern (umfpack_dl_*: no index overflow) */
    const cm_sparse *a; /* matrix of the last factorisation (UMFPACK solves need it) */
    /* ILU-GMRES */
    int nb, nb_built;         /* block size requested / of the built block structure */
    double rtol;
    int max_iter, restart;
    int last_iters;
    double last_res;
    long perturbed;
    int nbr;                  /* block rows */
    long nnzb;                /* blocks */
    int *bptr, *bcol, *bdiag; /* block CSR: row pointers, block columns (sorted), diagonal */
    long *slot2b;             /* CSC slot -> index into the block values */
    unsigned char *rin;       /* CSC slot -> its row's place in its block (row % nb; nb <= 16) */
    int as_full;              /* every entry of the block pattern is a slot of A (no zero fill to clear) */
    double *as;               /* scaled matrix R A C, blocks row-major */
    double *lu;               /* block ILU(0): L (unit) strictly below, U above, inv(D) on the diagonal */
    double *rs, *cs;          /* row and column scales */
    double *V, *H, *g, *gc, *gs, *y, *w, *t, *xs; /* GMRES work */
    double **Z;               /* GMRES: the preconditioned basis vectors M^-1 v_j (restart slots, each
                               * allocated at its first use; NULL: not yet) */
    int keep_z;               /* cm_linsolver_set_gmres_keep: GMRES keeps Z (0: one more M^-1 a cycle) */
    int *mark;
    int ilu_ok;               /* the last factorisation succeeded */
    /* CPR-AMG (pressure stage; the second stage is the block ILU above) */
    int *pidx;                /* pressure column of each block (-1: none), or NULL = 0 everywhere */
    int *pcol;                /* the column used in the last factorisation */
    double *pdx;              /* d(pressure)/d(that unknown) of each block, or NULL = 1 */
    double *pf;               /* pressure stage unknown -> scaled unknown, per block */
    double *pw;               /* decoupling weights, nb per block */
    double *apc;              /* per block (i, j): column p_j of A_s(i, j) times the stage's unit, nb values
                               * (0 when block j has no pressure): A_s z1 of cpr_apply reads these only */
    int *prp, *pci;           /* pressure matrix, CSR on the block pattern */
    double *pv;
    cm_amg *amg;
    double *bp, *xp, *z1, *z2; /* work: pressure rhs / solution, two full vectors */
    int cpr_on;               /* the solve uses the pressure stage (0 in the ILU retry) */
    int cpr_rows;             /* blocks with a pressure unknown in the last factorisation */
    int cpr_retries;          /* solves that fell back to ILU-GMRES (since create) */
    int cpr_ready;            /* the pressure stage of the last factorisation is built */
    int cpr_skip;             /* solves left that try ILU-GMRES first (after a CPR failure) */
    int cpr_backoff;          /* length of the next such run of solves */
    int iter_cap;             /* iteration budget of the current GMRES attempt */
    /* CPR pressure stage solved directly (KLU on the block pattern) instead of by AMG */
    cm_cpr_pressure pstage;   /* pressure-stage solver requested */
    int pdirect;              /* the last set-up used the direct pressure stage */
    int plu_off;              /* auto: the direct stage was found too costly for this structure */
    double *pfv;              /* pressure matrix on the full block pattern (zeros kept) */
    cm_cpr_weights pweights;  /* decoupling weights: quasi- or true-IMPES */
    int amg_nu;               /* Gauss-Seidel sweeps before and after in the V-cycle (0: amg.h's default) */
    double *acc;              /* true-IMPES: accumulation blocks (block column sums), nb x nb a block */
    int acc_valid;            /* acc holds the last factorisation's blocks (formed in ilu_factor's first pass) */
    long tot_iters, tot_solves; /* GMRES iterations (every attempt) and solves since create */
    klu_common pkc;
    klu_symbolic *psym;
    klu_numeric *pnum;
    /* reuse of the AMG hierarchy between factorisations (cm_linsolver_set_pressure_reuse) */
    int amg_reuse_max;        /* set-ups that may reuse one hierarchy (0: every set-up builds) */
    int amg_age;              /* set-ups that reused the current hierarchy */
    int amg_it0;              /* GMRES iterations of the first CPR solve on it (-1: none yet) */
    int amg_good;             /* the last CPR solve on it converged within the budget */
    int *amg_pcol;            /* per block: 1 when it was in the stage it was built for (nbr) */
    /* CM_LS_SAAMG (smoothed-aggregation AMG for elasticity, saamg.h) */
    cm_saamg *sa;
    int *sa_node, *sa_comp, sa_nnode, sa_dim, sa_rot; /* rigid-body modes (NULL: scalar) */
    double *sa_xyz;
    int sa_first_iters;       /* iterations of the first solve after the last set-up */
    int sa_reused;            /* the current factorisation kept the hierarchy */
    int sa_ok;                /* the last solve converged */
    const int *sa_cp, *sa_ri; /* the pattern arrays the hierarchy references (saamg.h) */
    /* the block ILU on a pattern of its own (cm_linsolver_set_ilu_order / _fill): rows and
     * columns in the order ford (new -> old block), fill of level ffill; f_on when built */
    int *ford, nford, ffill;
    int f_on, f_dirty;
    int *fptr, *fcol, *fdiag, *fiperm;
    long fnnz;
    long *fmap;               /* block q of as -> its block in lu */
    long *fzero, nfz;         /* the fill blocks of lu (not blocks of A) */
    int luf_want, luf_on;     /* cm_linsolver_set_ilu_single: the factors applied in single precision */
    float *luf;               /* lu rounded to float (its size: luf_cap values) */
    long luf_cap;
    double *fbuf;             /* the permuted vector of ilu0_apply */
};


static int cmp_int(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

/* Bucket the pairs by column, then sort and deduplicate each column's rows: O(pairs) plus
 * the small per-column sorts (a global sort of (col, row) keys took 12 % of a 3D mechsim
 * solve at 24^3 hexahedra, 576 pairs a zone), 4 bytes a pair of scratch. */
int cm_sparse_create(int n, long n_pairs, const int *rows, const int *cols, cm_sparse **out)
{
    *out = NULL;
    if (n <= 0) CM_FAIL(CM_ERR_INTERNAL, "sparse: n = %d", n);
    for (long i = 0; i < n_pairs; i++)
        if (rows[i] < 0 || rows[i] >= n || cols[i] < 0 || cols[i] >= n)
            CM_FAIL(CM_ERR_INTERNAL, "sparse: entry (%d, %d) outside %d x %d", rows[i], cols[i], n, n);
    long total = n_pairs + n;
    long *start = calloc((size_t)n + 1, sizeof(long));
    int *buck = malloc((size_t)total * sizeof(int));
    cm_sparse *a = calloc(1, sizeof *a);
    if (!start || !buck || !a) { free(start); free(buck); free(a); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory for %ld entries", total); }
    for (long i = 0; i < n_pairs; i++) start[cols[i] + 1]++;
    for (int c = 0; c < n; c++) start[c + 1] += start[c] + 1;   /* + the diagonal */
    {
        long *next = malloc((size_t)n * sizeof(long));
        if (!next) { free(start); free(buck); free(a); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory"); }
        for (int c = 0; c < n; c++) { next[c] = start[c] + 1; buck[start[c]] = c; }
        for (long i = 0; i < n_pairs; i++) buck[next[cols[i]]++] = rows[i];
        free(next);
    }
    long u = 0;
    a->n = n;
    a->colptr = calloc((size_t)n + 1, sizeof(int));
    if (!a->colptr) { free(start); free(buck); free(a); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory"); }
    for (int c = 0; c < n; c++) {   /* sort, deduplicate and compact in place (u <= start[c]) */
        long b0 = start[c], b1 = start[c + 1];
        qsort(buck + b0, (size_t)(b1 - b0), sizeof(int), cmp_int);
        for (long k = b0; k < b1; k++)
            if (k == b0 || buck[k] != buck[k - 1]) buck[u++] = buck[k];
        if (u > INT_MAX) { free(start); free(buck); free(a->colptr); free(a); CM_FAIL(CM_ERR_INTERNAL, "sparse: more than %d entries", INT_MAX); }
        a->colptr[c + 1] = (int)u;
    }
    free(start);
    a->nnz = u;
    a->rowind = realloc(buck, (size_t)u * sizeof(int));
    if (!a->rowind) a->rowind = buck;
    a->val = calloc((size_t)u, sizeof(double));
    if (!a->val) { cm_sparse_free(a); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory"); }
    *out = a;
    return CM_OK;
}

/* The checks of a CSC pattern (cm_sparse_create_csc's contract, sparse.h). */
static int csc_check(int n, const long *colptr, const int *rowind)
{
    if (n <= 0 || colptr[0] != 0 || colptr[n] > INT_MAX) CM_FAIL(CM_ERR_INTERNAL, "sparse: bad CSC pattern (n = %d)", n);
    for (int c = 0; c < n; c++) {
        int diag = 0;
        if (colptr[c + 1] < colptr[c]) CM_FAIL(CM_ERR_INTERNAL, "sparse: column %d: decreasing colptr", c);
        for (long k = colptr[c]; k < colptr[c + 1]; k++) {
            if (rowind[k] < 0 || rowind[k] >= n || (k > colptr[c] && rowind[k] <= rowind[k - 1]))
                CM_FAIL(CM_ERR_INTERNAL, "sparse: column %d: rows not ascending inside 0..%d", c, n - 1);
            diag |= rowind[k] == c;
        }
        if (!diag) CM_FAIL(CM_ERR_INTERNAL, "sparse: column %d has no diagonal entry", c);
    }
    return CM_OK;
}

/* A checked pattern's matrix with the row array `own` (NULL: a copy of rowind). */
static int csc_make(int n, const long *colptr, const int *rowind, int *own, cm_sparse **out)
{
    long nnz = colptr[n];
    cm_sparse *a = calloc(1, sizeof *a);
    if (!a) { free(own); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory"); }
    a->n = n;
    a->nnz = nnz;
    a->colptr = malloc(((size_t)n + 1) * sizeof(int));
    a->rowind = own ? own : malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(int));
    a->val = calloc((size_t)(nnz > 0 ? nnz : 1), sizeof(double));
    if (!a->colptr || !a->rowind || !a->val) { cm_sparse_free(a); CM_FAIL(CM_ERR_NOMEM, "sparse: out of memory for %ld entries", nnz); }
    for (int c = 0; c <= n; c++) a->colptr[c] = (int)colptr[c];
    if (!own) memcpy(a->rowind, rowind, (size_t)nnz * sizeof(int));
    *out = a;
    return CM_OK;
}

int cm_sparse_create_csc(int n, const long *colptr, const int *rowind, cm_sparse **out)
{
    *out = NULL;
    CM_TRY(csc_check(n, colptr, rowind));
    return csc_make(n, colptr, rowind, NULL, out);
}

int cm_sparse_create_csc_owned(int n, const long *colptr, int *rowind, cm_sparse **out)
{
    *out = NULL;
    int rc = csc_check(n, colptr, rowind);
    if (rc != CM_OK) { free(rowind); return rc; }
    return csc_make(n, colptr, rowind, rowind, out);
}

void cm_sparse_free(cm_sparse *a)
{
    if (!a) return;
    free(a->colptr);
    free(a->rowind);
    free(a->val);
    free(a);
}

int cm_sparse_n(const cm_sparse *a) { return a->n; }
long cm_sparse_nnz(const cm_sparse *a) { return a->nnz; }
double *cm_sparse_values(cm_sparse *a) { return a->val; }
const int *cm_sparse_colptr(const cm_sparse *a) { return a->colptr; }
const int *cm_sparse_rowind(const cm_sparse *a) { return a->rowind; }
void cm_sparse_zero(cm_sparse *a) { memset(a->val, 0, (size_t)a->nnz * sizeof(double)); }

long cm_sparse_slot(const cm_sparse *a, int row, int col)
{
    int lo = a->colptr[col], hi = a->colptr[col + 1] - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        int r = a->rowind[mid];
        if (r == row) return mid;
        if (r < row) lo = mid + 1; else hi = mid - 1;
    }
    return -1;
}

int cm_sparse_add(cm_sparse *a, int row, int col, double v)
{
    long s = cm_sparse_slot(a, row, col);
    if (s < 0) CM_FAIL(CM_ERR_INTERNAL, "sparse: entry (%d, %d) not in the pattern", row, col);
    a->val[s] += v;
    return CM_OK;
}

void cm_sparse_matvec(const cm_sparse *a, const double *x, double *y)
{
    memset(y, 0, (size_t)a->n * sizeof(double));
    for (int c = 0; c < a->n; c++)
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) y[a->rowind[k]] += a->val[k] * x[c];
}

const char *cm_ls_kind_name(cm_ls_kind k)
{
    return k == CM_LS_UMFPACK ? "umfpack" : k == CM_LS_ILU_GMRES ? "ilu-gmres" : k == CM_LS_CPR_AMG ? "cpr-amg"
         : k == CM_LS_SAAMG ? "sa-amg" : "klu";
}

/* ---------------------------------------------------------------------------------- */
/* ILU-GMRES backend                                                                   */

/* Pivot safeguard, on the scaled matrix (entries <= 1): a pivot below ILU_PIVOT_MIN in
 * magnitude is replaced by +-sub (sub = 1e-4 first). Small replaced pivots can still make
 * the factors grow geometrically (a zero diagonal on every other row: x 1e4 a row pair),
 * so the factorisation is checked with the estimate ||(LU)^-1 1||_inf (Chow & Saad 1997);
 * above ILU_COND_MAX it is redone with sub = 1, then given up (CM_NOT_CONVERGED). */
#define ILU_PIVOT_MIN 1e-10
#define CM_GMRES_MAX_RESTART 500
#define ILU_COND_MAX 1e12
/* Break-even points of the direct CPR pressure stage against the AMG (cpr_lu): a
 * factorisation of more than CPR_LU_FLOPS_ROW flops a row costs more than the AMG set-up
 * and the iterations it saves (AMG set-up ~5e3 instructions a row, refactorisation ~6
 * instructions a flop, callgrind on the r-z Jacobians: 2400 rows, 800 flops a row); the
 * fill guard keeps a 3D pattern from being factored at all. */
#define CPR_LU_FLOPS_ROW 2000
#define CPR_LU_FILL_MAX 20

/* The factor's own pattern (ilu_fpat_build) dropped: the factor uses A's pattern again. */
static void ilu_fpat_free(cm_linsolver *s)
{
    free(s->fptr); free(s->fcol); free(s->fdiag); free(s->fiperm); free(s->fmap); free(s->fbuf); free(s->fzero);
    s->fptr = s->fcol = s->fdiag = s->fiperm = NULL;
    s->fmap = s->fzero = NULL;
    s->fbuf = NULL;
    s->f_on = 0;
    s->fnnz = s->nfz = 0;
}

static void ilu_free_struct(cm_linsolver *s)
{
    free(s->bptr); free(s->bcol); free(s->bdiag); free(s->slot2b); free(s->rin);
    s->rin = NULL;
    free(s->as); free(s->lu); free(s->mark);
    s->bptr = s->bcol = s->bdiag = s->mark = NULL;
    s->slot2b = NULL;
    s->as = s->lu = NULL;
    s->nb_built = 0;
    /* CPR arrays sized by the block structure (the pressure index itself is kept) */
    free(s->pcol); free(s->pw); free(s->apc); free(s->prp); free(s->pci); free(s->pv); free(s->bp); free(s->xp);
    free(s->z1); free(s->z2); free(s->pf);
    s->pcol = s->prp = s->pci = NULL;
    s->pw = s->apc = s->pv = s->bp = s->xp = s->z1 = s->z2 = s->pf = NULL;
    if (s->pnum) klu_free_numeric(&s->pnum, &s->pkc);
    if (s->psym) klu_free_symbolic(&s->psym, &s->pkc);
    free(s->pfv);
    s->pfv = NULL;
    free(s->acc);
    s->acc = NULL;
    s->pdirect = s->plu_off = 0;
    free(s->amg_pcol);
    s->amg_pcol = NULL;
    s->amg_good = 0;
    ilu_fpat_free(s);
}

static void krylov_z_free(cm_linsolver *s)
{
    for (int j = 0; s->Z && j < s->restart; j++) free(s->Z[j]);
    free(s->Z);
    s->Z = NULL;
}

static void ilu_free(cm_linsolver *s)
{
    krylov_z_free(s);
    ilu_free_struct(s);
    free(s->ford);
    s->ford = NULL;
    free(s->luf);
    s->luf = NULL;
    s->luf_cap = 0;
    s->luf_on = 0;
    free(s->pidx); free(s->pdx);
    s->pidx = NULL;
    s->pdx = NULL;
    cm_amg_free(s->amg);
    s->amg = NULL;
    free(s->rs); free(s->cs);
    free(s->V); free(s->H); free(s->g); free(s->gc); free(s->gs);
    free(s->y); free(s->w); free(s->t); free(s->xs);
    s->rs = s->cs = s->V = s->H = s->g = s->gc = s->gs = s->y = s->w = s->t = s->xs = NULL;
}

/* Block CSR structure of the pattern of a for block size s->nb. */
static int ilu_build(cm_linsolver *s, const cm_sparse *a)
{
    ilu_free_struct(s);
    const int nb = s->nb, n = a->n, nbr = n / nb, bs = nb * nb;
    s->nbr = nbr;
    /* The block pattern by rows in two passes over the columns: the columns come in increasing
     * order, so each block row meets its block columns sorted, and a block column repeats
     * only in a run (last[] drops the repeats). O(nnz); a sort of the nnz keys was ~0.9e9
     * instructions on the 27000-cell 3D bench, once a run. */
    int *last = malloc((size_t)nbr * sizeof(int));
    s->bptr = calloc((size_t)nbr + 1, sizeof(int));
    if (!last || !s->bptr) { free(last); ilu_free_struct(s); CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory"); }
    for (int i = 0; i < nbr; i++) last[i] = -1;
    for (int c = 0; c < n; c++)
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            int bi = a->rowind[k] / nb;
            if (last[bi] != c / nb) { last[bi] = c / nb; s->bptr[bi + 1]++; }
        }
    for (int i = 0; i < nbr; i++) s->bptr[i + 1] += s->bptr[i];
    long u = s->bptr[nbr];
    s->nnzb = u;
    s->bcol = malloc((size_t)u * sizeof(int));
    s->bdiag = malloc((size_t)nbr * sizeof(int));
    s->mark = malloc((size_t)nbr * sizeof(int));
    s->slot2b = malloc((size_t)a->nnz * sizeof(long));
    s->rin = malloc((size_t)a->nnz + 1);
    s->as = malloc((size_t)u * bs * sizeof(double));
    s->lu = malloc((size_t)u * bs * sizeof(double));
    if (!s->bcol || !s->bdiag || !s->mark || !s->slot2b || !s->rin || !s->as || !s->lu) {
        free(last); ilu_free_struct(s);
        CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory for %ld blocks", u);
    }
    for (int i = 0; i < nbr; i++) { last[i] = -1; s->mark[i] = s->bptr[i]; } /* mark: the fill position */
    for (int c = 0; c < n; c++)
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            int bi = a->rowind[k] / nb;
            if (last[bi] != c / nb) { last[bi] = c / nb; s->bcol[s->mark[bi]++] = c / nb; }
        }
    free(last);
    for (int i = 0; i < nbr; i++) {
        s->bdiag[i] = -1;
        for (int p = s->bptr[i]; p < s->bptr[i + 1]; p++) if (s->bcol[p] == i) s->bdiag[i] = p;
        s->mark[i] = -1;
    }
    for (int c = 0; c < n; c++)
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            int r = a->rowind[k], bi = r / nb, bj = c / nb;
            int lo = s->bptr[bi], hi = s->bptr[bi + 1] - 1;
            while (lo < hi) {
                int mid = (lo + hi) / 2;
                if (s->bcol[mid] < bj) lo = mid + 1; else hi = mid;
            }
            s->slot2b[k] = (long)lo * bs + (r % nb) * nb + c % nb;
            s->rin[k] = (unsigned char)(r % nb);
        }
    /* the slots are distinct entries of the block pattern: as many as it has, they fill it */
    s->as_full = a->nnz == u * bs;
    s->nb_built = nb;
    s->f_dirty = s->ford || s->ffill > 0;
    return CM_OK;
}

/* The factor's own block pattern (cm_linsolver_set_ilu_order, cm_linsolver_set_ilu_fill):
 * the block rows and columns renumbered by s->ford (new -> old), then the fill of level
 * s->ffill by the symbolic ILU(k) rule lev(i,j) = min over k of lev(i,k) + lev(k,j) + 1,
 * an entry kept while its level is <= ffill, the entries of A at level 0 (Saad 2003,
 * "Iterative methods for sparse linear systems", 2nd ed., 10.3.3). Neither requested: the
 * factor uses the matrix's own pattern (f_on = 0). O(nnz of the factor x row length). */
static int ilu_fpat_build(cm_linsolver *s)
{
    const int nbr = s->nbr, bs = s->nb_built * s->nb_built, p = s->ffill;
    ilu_fpat_free(s);
    s->f_dirty = 0;
    long need = s->nnzb;
    if (s->ford || p > 0) {
        if (s->ford && s->nford != nbr)
            CM_FAIL(CM_ERR_INTERNAL, "linsolver: ILU ordering of %d blocks for %d block rows", s->nford, nbr);
        const int *perm = s->ford;
        long cap = s->nnzb + nbr, k = 0;
        int *lev = malloc((size_t)nbr * sizeof(int)), *nxt = malloc((size_t)(nbr + 1) * sizeof(int));
        unsigned char *flev = malloc((size_t)cap);
        s->fiperm = malloc((size_t)nbr * sizeof(int));
        s->fptr = malloc((size_t)(nbr + 1) * sizeof(int));
        s->fcol = malloc((size_t)cap * sizeof(int));
        s->fdiag = malloc((size_t)nbr * sizeof(int));
        s->fmap = malloc((size_t)s->nnzb * sizeof(long));
        s->fbuf = perm ? malloc((size_t)s->n * sizeof(double)) : NULL;
        int ok = lev && nxt && flev && s->fiperm && s->fptr && s->fcol && s->fdiag && s->fmap && (!perm || s->fbuf);
        for (int i = 0; ok && i < nbr; i++) { lev[i] = -1; s->fiperm[perm ? perm[i] : i] = i; }
        if (ok) s->fptr[0] = 0;
        for (int I = 0; ok && I < nbr; I++) {
            const int i = perm ? perm[I] : I, head = nbr;
            nxt[head] = -1;
            /* the row of A, renumbered, as a sorted list (head: before every column) */
            for (int q = s->bptr[i]; q < s->bptr[i + 1]; q++) {
                const int J = s->fiperm[s->bcol[q]];
                int a = head;
                while (nxt[a] >= 0 && nxt[a] < J) a = nxt[a];
                nxt[J] = nxt[a];
                nxt[a] = J;
                lev[J] = 0;
            }
            /* elimination by the earlier rows K < I of the list, in increasing order */
            for (int K = nxt[head]; K >= 0 && K < I; K = nxt[K]) {
                for (int q = s->fdiag[K] + 1; q < s->fptr[K + 1]; q++) {
                    const int J = s->fcol[q], l = lev[K] + flev[q] + 1;
                    if (l > p) continue;
                    if (lev[J] >= 0) { if (l < lev[J]) lev[J] = l; continue; }
                    int a = K;
                    while (nxt[a] >= 0 && nxt[a] < J) a = nxt[a];
                    nxt[J] = nxt[a];
                    nxt[a] = J;
                    lev[J] = l;
                }
            }
            s->fdiag[I] = -1;
            for (int J = nxt[head]; J >= 0; J = nxt[J]) {
                if (k == cap) {
                    cap *= 2;
                    int *c2 = realloc(s->fcol, (size_t)cap * sizeof(int));
                    unsigned char *l2 = c2 ? realloc(flev, (size_t)cap) : NULL;
                    if (c2) s->fcol = c2;
                    if (l2) flev = l2;
                    if (!c2 || !l2) { ok = 0; break; }
                }
                if (J == I) s->fdiag[I] = (int)k;
                s->fcol[k] = J;
                flev[k++] = (unsigned char)lev[J];
                lev[J] = -1;
            }
            s->fptr[I + 1] = (int)k;
            if (ok && s->fdiag[I] < 0) {
                free(lev); free(nxt); free(flev);
                CM_FAIL(CM_ERR_INTERNAL, "linsolver: block row %d has no diagonal block", i);
            }
        }
        free(lev); free(nxt); free(flev);
        if (!ok) CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory for the factor's pattern");
        for (int i = 0; i < nbr; i++) {
            const int I = s->fiperm[i];
            for (int q = s->bptr[i]; q < s->bptr[i + 1]; q++) {
                const int J = s->fiperm[s->bcol[q]];
                int lo = s->fptr[I], hi = s->fptr[I + 1] - 1;
                while (lo < hi) {
                    int mid = (lo + hi) / 2;
                    if (s->fcol[mid] < J) lo = mid + 1; else hi = mid;
                }
                s->fmap[q] = lo;
            }
        }
        /* the fill blocks: the factor's blocks no block of A lands on */
        unsigned char *hit = calloc((size_t)(k > 0 ? k : 1), 1);
        s->fzero = malloc((size_t)(k - s->nnzb > 0 ? k - s->nnzb : 1) * sizeof(long));
        if (!hit || !s->fzero) { free(hit); CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory for the factor's pattern"); }
        for (long q = 0; q < s->nnzb; q++) hit[s->fmap[q]] = 1;
        for (long q = 0; q < k; q++) if (!hit[q]) s->fzero[s->nfz++] = q;
        free(hit);
        s->fnnz = k;
        s->f_on = 1;
        if (k > need) need = k;
    }
    double *lu = realloc(s->lu, (size_t)need * bs * sizeof(double));
    if (!lu) CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory for %ld blocks", need);
    s->lu = lu;
    return CM_OK;
}

static int ilu_alloc_krylov(cm_linsolver *s)
{
    const int n = s->n, m = s->restart;
    free(s->V); free(s->H); free(s->g); free(s->gc); free(s->gs); free(s->y);
    krylov_z_free(s);
    s->Z = calloc((size_t)m, sizeof(double *)); /* NULL: the cycle falls back to one more M^-1 */
    s->V = malloc((size_t)(m + 1) * n * sizeof(double));
    s->H = malloc((size_t)(m + 1) * m * sizeof(double));
    s->g = malloc((size_t)(m + 1) * sizeof(double));
    s->gc = malloc((size_t)m * sizeof(double));
    s->gs = malloc((size_t)m * sizeof(double));
    s->y = malloc((size_t)m * sizeof(double));
    if (!s->V || !s->H || !s->g || !s->gc || !s->gs || !s->y) CM_FAIL(CM_ERR_NOMEM, "gmres: out of memory");
    return CM_OK;
}

/* The kernels are forced inline into the nb = 1, 2, 3 cases of prec_factor / prec_apply /
 * mat_apply, so that the block loops are unrolled (2x faster at nb = 3). */
#define KERNEL static inline __attribute__((always_inline))
/* -O2 does not completely unroll these nested block loops even when nb is a constant
 * (callgrind, 3 x 3 blocks: 11 instructions per matrix entry in the matrix-vector
 * product); the pragma makes it (GCC >= 8; other compilers ignore it). */
#define UNROLL _Pragma("GCC unroll 4")

/* In place inverse of the nb x nb row-major block d (Gauss-Jordan, partial pivoting);
 * pivots below ILU_PIVOT_MIN in magnitude are replaced by +-sub. Returns the
 * number of perturbed pivots. */
KERNEL int block_invert_k(double *d, int nb, double sub)
{
    if (nb == 1) {
        if (fabs(d[0]) < ILU_PIVOT_MIN) { d[0] = d[0] < 0 ? -1 / sub : 1 / sub; return 1; }
        d[0] = 1 / d[0];
        return 0;
    }
    int pert = 0, perm[16];
    double m[16 * 16];
    UNROLL
    for (int i = 0; i < nb; i++) perm[i] = i;
    memcpy(m, d, (size_t)nb * nb * sizeof(double));
    /* LU with row pivoting of m, then solve for the columns of the inverse */
    UNROLL
    for (int k = 0; k < nb; k++) {
        int piv = k;
        UNROLL
        for (int i = k + 1; i < nb; i++) if (fabs(m[i * nb + k]) > fabs(m[piv * nb + k])) piv = i;
        if (piv != k) {
            UNROLL
            for (int j = 0; j < nb; j++) { double t = m[k * nb + j]; m[k * nb + j] = m[piv * nb + j]; m[piv * nb + j] = t; }
            int t = perm[k]; perm[k] = perm[piv]; perm[piv] = t;
        }
        if (fabs(m[k * nb + k]) < ILU_PIVOT_MIN) { m[k * nb + k] = m[k * nb + k] < 0 ? -sub : sub; pert++; }
        UNROLL
        for (int i = k + 1; i < nb; i++) {
            double f = m[i * nb + k] /= m[k * nb + k];
            UNROLL
            for (int j = k + 1; j < nb; j++) m[i * nb + j] -= f * m[k * nb + j];
        }
    }
    UNROLL
    for (int c = 0; c < nb; c++) { /* column c of inv: solve L U x = P e_c */
        double x[16];
        UNROLL
        for (int i = 0; i < nb; i++) {
            double v = perm[i] == c ? 1.0 : 0.0;
            UNROLL
            for (int j = 0; j < i; j++) v -= m[i * nb + j] * x[j];
            x[i] = v;
        }
        UNROLL
        for (int i = nb - 1; i >= 0; i--) {
            double v = x[i];
            UNROLL
            for (int j = i + 1; j < nb; j++) v -= m[i * nb + j] * x[j];
            x[i] = v / m[i * nb + i];
        }
        UNROLL
        for (int i = 0; i < nb; i++) d[i * nb + c] = x[i];
    }
    return pert;
}

/* The same, unrolled for the common block sizes (called once per block row in every
 * factorisation and CPR set-up). */
static int block_invert(double *d, int nb, double sub)
{
    switch (nb) {
    case 2: return block_invert_k(d, 2, sub);
    case 3: return block_invert_k(d, 3, sub);
    default: return block_invert_k(d, nb, sub);
    }
}

/* c = a * b (nb x nb, row-major) */
KERNEL void block_mul(const double *restrict a, const double *restrict b, double *restrict c, int nb)
{
    UNROLL
    for (int i = 0; i < nb; i++)
        UNROLL
        for (int j = 0; j < nb; j++) {
            double v = 0;
            UNROLL
            for (int k = 0; k < nb; k++) v += a[i * nb + k] * b[k * nb + j];
            c[i * nb + j] = v;
        }
}

/* c -= a * b */
KERNEL void block_mulsub(const double *restrict a, const double *restrict b, double *restrict c, int nb)
{
    UNROLL
    for (int i = 0; i < nb; i++)
        UNROLL
        for (int j = 0; j < nb; j++) {
            double v = 0;
            UNROLL
            for (int k = 0; k < nb; k++) v += a[i * nb + k] * b[k * nb + j];
            c[i * nb + j] -= v;
        }
}

KERNEL void ilu0_factor(cm_linsolver *s, int nb, double sub)
{
    const int bs = nb * nb;
    double *lu = s->lu, tmp[16 * 16];
    int *mark = s->mark;
    long pert = 0;
    /* the factor's pattern: A's own, or its own one (ilu_fpat_build) */
    const int f = s->f_on;
    const int *bptr = f ? s->fptr : s->bptr, *bcol = f ? s->fcol : s->bcol, *bdiag = f ? s->fdiag : s->bdiag;
    if (f) { /* A's blocks into their places, the fill blocks zero */
        for (long q = 0; q < s->nfz; q++) memset(&lu[s->fzero[q] * bs], 0, (size_t)bs * sizeof(double));
        for (long q = 0; q < s->nnzb; q++) memcpy(&lu[s->fmap[q] * bs], &s->as[q * bs], (size_t)bs * sizeof(double));
    } else {
        memcpy(lu, s->as, (size_t)s->nnzb * bs * sizeof(double));
    }
    for (int i = 0; i < s->nbr; i++) {
        for (int p = bptr[i]; p < bptr[i + 1]; p++) mark[bcol[p]] = p;
        for (int p = bptr[i]; p < bdiag[i]; p++) {
            int k = bcol[p];
            /* L_ik = A_ik inv(D_k) */
            block_mul(&lu[(long)p * bs], &lu[(long)bdiag[k] * bs], tmp, nb);
            memcpy(&lu[(long)p * bs], tmp, (size_t)bs * sizeof(double));
            for (int q = bdiag[k] + 1; q < bptr[k + 1]; q++) {
                int pos = mark[bcol[q]];
                if (pos >= 0) block_mulsub(tmp, &lu[(long)q * bs], &lu[(long)pos * bs], nb);
            }
        }
        pert += block_invert(&lu[(long)bdiag[i] * bs], nb, sub);
        for (int p = bptr[i]; p < bptr[i + 1]; p++) mark[bcol[p]] = -1;
    }
    s->perturbed = pert;
}

/* x = (LU)^-1 b on the factor's pattern, x may alias b; the factors as T (double: s->lu;
 * float: s->luf, cm_linsolver_set_ilu_single), the sums in double */
#define ILU_SWEEPS(NAME, T, LU)                                                                   \
    KERNEL void NAME(const cm_linsolver *s, const int *bptr, const int *bcol, const int *bdiag,    \
                     const double *b, double *x, int nb)                                           \
    {                                                                                              \
        const int bs = nb * nb;                                                                    \
        const T *lu = s->LU;                                                                       \
        double v[16];                                                                              \
        for (int i = 0; i < s->nbr; i++) {                                                         \
            UNROLL                                                                                 \
            for (int e = 0; e < nb; e++) v[e] = b[i * nb + e];                                     \
            for (int p = bptr[i]; p < bdiag[i]; p++) {                                             \
                const T *l = &lu[(long)p * bs];                                                    \
                const double *xj = &x[bcol[p] * nb];                                               \
                UNROLL                                                                             \
                for (int e = 0; e < nb; e++)                                                       \
                    UNROLL                                                                         \
                    for (int f = 0; f < nb; f++) v[e] -= l[e * nb + f] * xj[f];                    \
            }                                                                                      \
            UNROLL                                                                                 \
            for (int e = 0; e < nb; e++) x[i * nb + e] = v[e];                                     \
        }                                                                                          \
        for (int i = s->nbr - 1; i >= 0; i--) {                                                    \
            UNROLL                                                                                 \
            for (int e = 0; e < nb; e++) v[e] = x[i * nb + e];                                     \
            for (int p = bdiag[i] + 1; p < bptr[i + 1]; p++) {                                     \
                const T *u = &lu[(long)p * bs];                                                    \
                const double *xj = &x[bcol[p] * nb];                                               \
                UNROLL                                                                             \
                for (int e = 0; e < nb; e++)                                                       \
                    UNROLL                                                                         \
                    for (int f = 0; f < nb; f++) v[e] -= u[e * nb + f] * xj[f];                    \
            }                                                                                      \
            const T *d = &lu[(long)bdiag[i] * bs];                                                 \
            UNROLL                                                                                 \
            for (int e = 0; e < nb; e++) {                                                         \
                double t = 0;                                                                      \
                UNROLL                                                                             \
                for (int f = 0; f < nb; f++) t += d[e * nb + f] * v[f];                            \
                x[i * nb + e] = t;                                                                 \
            }                                                                                      \
        }                                                                                          \
    }
ILU_SWEEPS(ilu0_sweeps, double, lu)
ILU_SWEEPS(ilu0_sweeps_f, float, luf)
#undef ILU_SWEEPS

/* x = (LU)^-1 b, x may alias b; in the factor's own ordering through s->fbuf */
KERNEL void ilu0_apply(const cm_linsolver *s, const double *b, double *x, int nb)
{
    const int f = s->f_on, perm = f && s->ford;
    const int *bptr = f ? s->fptr : s->bptr, *bcol = f ? s->fcol : s->bcol, *bdiag = f ? s->fdiag : s->bdiag;
    const double *in = b;
    double *out = x;
    if (perm) {
        double *y = s->fbuf;
        for (int I = 0; I < s->nbr; I++) {
            const double *bi = &b[(long)s->ford[I] * nb];
            UNROLL
            for (int e = 0; e < nb; e++) y[I * nb + e] = bi[e];
        }
        in = out = y;
    }
    if (s->luf_on) ilu0_sweeps_f(s, bptr, bcol, bdiag, in, out, nb);
    else ilu0_sweeps(s, bptr, bcol, bdiag, in, out, nb);
    if (perm)
        for (int I = 0; I < s->nbr; I++) {
            double *xi = &x[(long)s->ford[I] * nb];
            UNROLL
            for (int e = 0; e < nb; e++) xi[e] = out[I * nb + e];
        }
}

/* y = A_s x (scaled matrix, block CSR) */
KERNEL void bsr_matvec(const cm_linsolver *s, const double *x, double *y, int nb)
{
    const int bs = nb * nb;
    const double *as = s->as;
    for (int i = 0; i < s->nbr; i++) {
        double v[16] = {0};
        for (int p = s->bptr[i]; p < s->bptr[i + 1]; p++) {
            const double *a = &as[(long)p * bs];
            const double *xj = &x[s->bcol[p] * nb];
            UNROLL
            for (int e = 0; e < nb; e++)
                UNROLL
                for (int f = 0; f < nb; f++) v[e] += a[e * nb + f] * xj[f];
        }
        UNROLL
        for (int e = 0; e < nb; e++) y[i * nb + e] = v[e];
    }
}

/* The common block sizes get their own (constant-folded) copies of the kernels. */
static void prec_factor(cm_linsolver *s, double sub)
{
    switch (s->nb_built) {
    case 1: ilu0_factor(s, 1, sub); break;
    case 2: ilu0_factor(s, 2, sub); break;
    case 3: ilu0_factor(s, 3, sub); break;
    default: ilu0_factor(s, s->nb_built, sub); break;
    }
}

static void prec_apply(const cm_linsolver *s, const double *b, double *x)
{
    switch (s->nb_built) {
    case 1: ilu0_apply(s, b, x, 1); break;
    case 2: ilu0_apply(s, b, x, 2); break;
    case 3: ilu0_apply(s, b, x, 3); break;
    default: ilu0_apply(s, b, x, s->nb_built); break;
    }
}

static void mat_apply(const cm_linsolver *s, const double *x, double *y)
{
    switch (s->nb_built) {
    case 1: bsr_matvec(s, x, y, 1); break;
    case 2: bsr_matvec(s, x, y, 2); break;
    case 3: bsr_matvec(s, x, y, 3); break;
    default: bsr_matvec(s, x, y, s->nb_built); break;
    }
}

/* Four partial sums: one sum is a chain of dependent additions (4 cycles each, ~30 us a
 * product at n = 7200, and GMRES takes ~(j + 2) of them at its iteration j); the rounding
 * differs from the plain loop's by O(n eps). */
static double dot(const double *a, const double *b, int n)
{
    double v0 = 0, v1 = 0, v2 = 0, v3 = 0;
    int i = 0;
    for (; i + 3 < n; i += 4) {
        v0 += a[i] * b[i];
        v1 += a[i + 1] * b[i + 1];
        v2 += a[i + 2] * b[i + 2];
        v3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; i++) v0 += a[i] * b[i];
    return (v0 + v1) + (v2 + v3);
}

/* The same product twice in one sweep: *aa = a.a and *ab = a.b, each summed in dot()'s order. */
static void dot2(const double *a, const double *b, int n, double *aa, double *ab)
{
    double p0 = 0, p1 = 0, p2 = 0, p3 = 0, v0 = 0, v1 = 0, v2 = 0, v3 = 0;
    int i = 0;
    for (; i + 3 < n; i += 4) {
        p0 += a[i] * a[i];
        p1 += a[i + 1] * a[i + 1];
        p2 += a[i + 2] * a[i + 2];
        p3 += a[i + 3] * a[i + 3];
        v0 += a[i] * b[i];
        v1 += a[i + 1] * b[i + 1];
        v2 += a[i + 2] * b[i + 2];
        v3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; i++) { p0 += a[i] * a[i]; v0 += a[i] * b[i]; }
    *aa = (p0 + p1) + (p2 + p3);
    *ab = (v0 + v1) + (v2 + v3);
}

/* One step of modified Gram-Schmidt fused with the product the next step needs:
 * w -= h v, then returns dot(w, u) of the updated w (u NULL: dot(w, w)), in dot()'s order.
 * MGS's numbers bit for bit, in one sweep over w instead of two. */
static double axpy_dot(double *w, const double *v, double h, const double *u, int n)
{
    double v0 = 0, v1 = 0, v2 = 0, v3 = 0;
    int i = 0;
    /* two loops rather than a test in one (-O2 does not unswitch loops) */
#define AXPY_DOT_LOOP(X0, X1, X2, X3, XI)                                                         \
    for (; i + 3 < n; i += 4) {                                                                   \
        const double w0 = w[i] - h * v[i], w1 = w[i + 1] - h * v[i + 1];                          \
        const double w2 = w[i + 2] - h * v[i + 2], w3 = w[i + 3] - h * v[i + 3];                  \
        w[i] = w0;                                                                                \
        w[i + 1] = w1;                                                                            \
        w[i + 2] = w2;                                                                            \
        w[i + 3] = w3;                                                                            \
        v0 += w0 * (X0);                                                                          \
        v1 += w1 * (X1);                                                                          \
        v2 += w2 * (X2);                                                                          \
        v3 += w3 * (X3);                                                                          \
    }                                                                                             \
    for (; i < n; i++) {                                                                          \
        const double w0 = w[i] - h * v[i];                                                        \
        w[i] = w0;                                                                                \
        v0 += w0 * (XI);                                                                          \
    }
    if (u) { AXPY_DOT_LOOP(u[i], u[i + 1], u[i + 2], u[i + 3], u[i]) }
    else { AXPY_DOT_LOOP(w0, w1, w2, w3, w0) }
#undef AXPY_DOT_LOOP
    return (v0 + v1) + (v2 + v3);
}

/* First pass of ilu_factor over the entries, by columns: the largest magnitude of every
 * row into m, the finite check of cm_linsolver_factor (for the kinds that come here) and,
 * when acc is not NULL, the block column sums of cpr_acc_blocks (same order of additions,
 * so the same numbers). One pass instead of three: on bench-3d-30 the three were 48e6
 * instructions a factorisation (callgrind). Returns 0 when an entry is not finite. */
KERNEL int scan_rows(const cm_sparse *a, const unsigned char *rin, double *m, double *acc, int nb)
{
    const int bs = nb * nb;
    int ok = 1;
    for (int i = 0; i < a->n; i++) m[i] = 0;
    for (int c = 0; c < a->n; c++) {
        double *blk = acc ? &acc[(long)(c / nb) * bs + c % nb] : NULL;
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            const double x = a->val[k], v = fabs(x);
            double *r = &m[a->rowind[k]];
            ok &= v <= DBL_MAX; /* false for inf and NaN */
            if (v > *r) *r = v;
            if (acc) blk[rin[k] * nb] += x;
        }
    }
    return ok;
}

/* Before ilu_factor (cm_linsolver_factor, in place of its finite check, so that a matrix
 * with a non-finite entry fails before anything of the last factorisation is touched but
 * a rebuilt block structure): the block structure, the work vectors, scan_rows into t. */
static int ilu_scan(cm_linsolver *s, const cm_sparse *a)
{
    const int n = a->n;
    if (s->nb_built != s->nb) { s->ilu_ok = 0; CM_TRY(ilu_build(s, a)); }
    if (!s->rs) {
        s->rs = malloc((size_t)n * sizeof(double));
        s->cs = malloc((size_t)n * sizeof(double));
        s->w = malloc((size_t)n * sizeof(double));
        s->t = malloc((size_t)n * sizeof(double));
        s->xs = malloc((size_t)n * sizeof(double));
        if (!s->rs || !s->cs || !s->w || !s->t || !s->xs) CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory");
    }
    /* the row maxima into the scratch t (rs still belongs to the last factorisation until the
     * finite check has passed, as when cm_linsolver_factor checked first) */
    const int nb = s->nb_built, bs = nb * nb;
    double *acc = NULL;
    s->acc_valid = 0;
    if (s->kind == CM_LS_CPR_AMG && s->pweights == CM_CPR_W_TRUE) {
        if (!s->acc && !(s->acc = malloc((size_t)s->nbr * bs * sizeof(double)))) CM_FAIL(CM_ERR_NOMEM, "cpr: out of memory");
        memset(s->acc, 0, (size_t)s->nbr * bs * sizeof(double));
        acc = s->acc;
    }
    int finite;
    switch (nb) {
    case 3: finite = scan_rows(a, s->rin, s->t, acc, 3); break;
    default: finite = scan_rows(a, s->rin, s->t, acc, nb); break;
    }
    if (!finite)
        for (long k = 0; k < a->nnz; k++)
            if (!isfinite(a->val[k]))
                CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix entry %ld is not finite", k);
    s->acc_valid = acc != NULL;
    return CM_OK;
}

/* The factors rounded to single precision when asked for (cm_linsolver_set_ilu_single): the
 * sweeps then read half the bytes; they accumulate in double. */
static int ilu_single(cm_linsolver *s)
{
    s->luf_on = 0;
    if (!s->luf_want) return CM_OK;
    const long m = (s->f_on ? s->fnnz : s->nnzb) * s->nb_built * s->nb_built;
    if (m > s->luf_cap) {
        float *f = realloc(s->luf, (size_t)m * sizeof(float));
        if (!f) CM_FAIL(CM_ERR_NOMEM, "ilu: out of memory for the single-precision factors");
        s->luf = f;
        s->luf_cap = m;
    }
    for (long k = 0; k < m; k++) s->luf[k] = (float)s->lu[k];
    s->luf_on = 1;
    return CM_OK;
}

/* The scaled matrix and its block ILU(0), after ilu_scan. */
static int ilu_factor(cm_linsolver *s, const cm_sparse *a)
{
    const int n = a->n, bs = s->nb_built * s->nb_built;
    s->ilu_ok = 0;
    s->perturbed = 0;
    /* row equilibration, then column scaling of the row-scaled matrix */
    for (int i = 0; i < n; i++) {
        if (s->t[i] == 0) CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix is singular (row %d is zero)", i);
        s->rs[i] = 1 / s->t[i];
    }
    for (int c = 0; c < n; c++) {
        double m = 0;
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            const double v = fabs(a->val[k]) * s->rs[a->rowind[k]];
            if (v > m) m = v;
        }
        if (m == 0) CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix is singular (column %d is zero)", c);
        s->cs[c] = 1 / m;
    }
    /* (a flow Jacobian's pattern holds whole blocks: then every entry is written below, and
     * clearing 1.7e6 values first was 1 % of bench-3d-30's instructions) */
    if (!s->as_full) memset(s->as, 0, (size_t)s->nnzb * bs * sizeof(double));
    for (int c = 0; c < n; c++)
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++)
            s->as[s->slot2b[k]] = s->rs[a->rowind[k]] * a->val[k] * s->cs[c];
    if (s->f_dirty) CM_TRY(ilu_fpat_build(s));
    double cond = 0;
    for (int attempt = 0; attempt < 2; attempt++) {
        prec_factor(s, attempt == 0 ? 1e-4 : 1.0);
        CM_TRY(ilu_single(s));
        for (int i = 0; i < n; i++) s->t[i] = 1;
        prec_apply(s, s->t, s->t);
        cond = 0;
        for (int i = 0; i < n; i++) cond = fmax(cond, fabs(s->t[i]));
        if (!isfinite(cond)) cond = INFINITY; /* NaN too */
        if (cond <= ILU_COND_MAX) break;
    }
    if (!(cond <= ILU_COND_MAX))
        CM_FAIL(CM_NOT_CONVERGED, "linear solve: ILU(0) factorisation is unstable (||(LU)^-1 1|| = %.3g, "
                "%ld pivots perturbed)", cond, s->perturbed);
    s->ilu_ok = 1;
    return CM_OK;
}

/* ---------------------------------------------------------------------------------- */
/* CPR-AMG: two-stage preconditioner (Wallis 1983; Gries et al. 2014)                   */

/*
 * What limits the CPR GMRES on the graded r-z field systems (cases/field-class3-rz.ini,
 * 10680 cells x 3, Newton systems saved at days 60-90 and 730-750, solved again alone at
 * the solver's forcing tolerance ~1e-4; GMRES iterations a solve, early / late window):
 *   - this AMG V-cycle           28.5 / 36.2   (the default: quasi-IMPES, SA-AMG)
 *   - exact pressure solve (LU)  26.7 / 30.2   the pressure stage is not the limit;
 *   - true-IMPES weights (block column sums of A = the accumulation blocks, flux
 *     derivatives cancel) with the exact pressure solve   20.1 / 20.8, but with this
 *     AMG 41.8 / 35.2 (restriction P^T instead of the Petrov-Galerkin one: 32.3 / 36.4):
 *     the SA hierarchy does not suit the true-IMPES pressure matrix; a pressure AMG that
 *     does would save ~40 % of the late iterations;
 *   - block ILU(0) on the pattern of A^2 (2.5x the factor cost): 20.8 early;
 *   - other cell orderings (reversed, z fastest) for the ILU: within 5 %; ILU-GMRES
 *     alone 54.9 / 68.4; UMFPACK / KLU of the whole system 0.6-0.7 s a factorisation.
 * The residual history has long plateaus (0.9-0.95 a step late in the run), spread over
 * thousands of cells, not a few well or switching cells.
 * Session 10, true-IMPES weights and this AMG (the 2-year run's settings then), days 730-760
 * restarted from the 2-year state: ILU(0) 41.4 iterations a solve, block ILU(1) (level-1
 * fill, ilu_fpat_build) 21.8, ILU(2) 19.1, ILU(3) 15.0; orderings within 3 % at level 0.
 * So the ILU(0) stage, not the pressure stage, held most of the late iterations; flowsim
 * takes ILU(1) on 2D-like meshes (docs/physics-flow.md 3.3).
 * Later (CM_CPR_W_TRUE, cpr_setup): true-IMPES weights from the block column sums of the
 * unscaled matrix, applied through the block's own row and column scales, do suit this
 * AMG: the same scene's days 0-10 took 18.6 -> 5.7 GMRES iterations a solve (days 0-60
 * 12.8 a solve, the LU stage 8.8), the 2-year run 27.2; so the column sums of the scaled
 * matrix (whose row scales differ between the two cells of a connection, so the flux
 * derivatives do not cancel) are the likely cause of the 41.8 above.
 */

/*
 * Direct pressure stage (cm_linsolver_set_pressure_solver): the pressure matrix A_p of
 * cpr_setup on the full block pattern (zeros kept, so that the pattern never changes: a
 * block without pressure is an identity row, and its column is zero in the others), LU
 * by KLU: the pattern is analysed (AMD) once per block structure, the values refactored
 * with the previous pivot order at every set-up, a fresh factorisation when that order
 * fails or gives rcond <= 1e-14. The block CSR arrays are the CSC arrays of A_p^T, so
 * the stage solves with klu_tsolve.
 * Why: on the graded r-z Jacobians of cases/bench-rz-2400.ini (7200 unknowns) the AMG
 * V-cycle took 7-27 GMRES iterations a solve, the exact pressure solve 6-22, and its
 * refactorisation (2 Mflop, ~12e6 instructions) costs about what the AMG set-up does
 * (13e6 instructions, callgrind).
 * CM_CPR_P_AUTO leaves the direct stage for the AMG (for good, until the block structure
 * is rebuilt) when it would cost too much: AMD's fill estimate (lnz + unz) above
 * CPR_LU_FILL_MAX x nnz(A_p), or a fresh factorisation above CPR_LU_FLOPS_ROW flops a
 * row. Both are measured break-even points, see the definitions.
 */
static int cpr_lu(cm_linsolver *s)
{
    const int nb = s->nb_built, nbr = s->nbr, bs = nb * nb;
    s->pdirect = 0;
    if (!s->psym) {
        klu_defaults(&s->pkc);
        s->psym = klu_analyze(nbr, s->bptr, s->bcol, &s->pkc);
        if (!s->psym) CM_FAIL(CM_ERR_NUMERIC, "cpr: KLU analysis of the pressure matrix failed (status %d)", s->pkc.status);
        if (s->pstage == CM_CPR_P_AUTO && s->psym->lnz + s->psym->unz > CPR_LU_FILL_MAX * (double)s->nnzb) {
            if (getenv("HBSIM_LS_DEBUG"))
                fprintf(stderr, "cpr: pressure LU fill estimate %.3g > %d x %ld: AMG\n",
                        s->psym->lnz + s->psym->unz, CPR_LU_FILL_MAX, s->nnzb);
            s->plu_off = 1;
            return CM_OK;
        }
    }
    if (!s->pfv) {
        s->pfv = malloc((size_t)s->nnzb * sizeof(double));
        if (!s->pfv) CM_FAIL(CM_ERR_NOMEM, "cpr: out of memory");
    }
    for (int i = 0; i < nbr; i++) {
        const int pi = s->pcol[i];
        const double *w = &s->pw[i * nb];
        for (int q = s->bptr[i]; q < s->bptr[i + 1]; q++) {
            const int j = s->bcol[q], pj = s->pcol[j];
            double v = 0;
            if (pi < 0) v = j == i;
            else if (pj >= 0) {
                const double *blk = &s->as[(long)q * bs];
                for (int e = 0; e < nb; e++) v += w[e] * blk[e * nb + pj];
                v *= s->pf[j];
            }
            s->pfv[q] = v;
        }
    }
    if (s->pnum) {
        if (klu_refactor(s->bptr, s->bcol, s->pfv, s->psym, s->pnum, &s->pkc) && s->pkc.status == KLU_OK &&
            klu_rcond(s->psym, s->pnum, &s->pkc) && s->pkc.rcond > 1e-14) {
            s->pdirect = 1;
            return CM_OK;
        }
        klu_free_numeric(&s->pnum, &s->pkc);
    }
    s->pnum = klu_factor(s->bptr, s->bcol, s->pfv, s->psym, &s->pkc);
    if (!s->pnum || s->pkc.status != KLU_OK) {
        if (s->pnum) klu_free_numeric(&s->pnum, &s->pkc);
        if (s->pstage == CM_CPR_P_AUTO) return CM_OK; /* this set-up takes the AMG */
        CM_FAIL(CM_NOT_CONVERGED, "linear solve: CPR pressure matrix is singular (KLU status %d)", s->pkc.status);
    }
    klu_flops(s->psym, s->pnum, &s->pkc);
    const int dbg = getenv("HBSIM_LS_DEBUG") != NULL;
    if (s->pstage == CM_CPR_P_AUTO && s->pkc.flops > CPR_LU_FLOPS_ROW * (double)nbr) {
        if (dbg) fprintf(stderr, "cpr: pressure LU %.3g flops > %d a row: AMG\n", s->pkc.flops, CPR_LU_FLOPS_ROW);
        klu_free_numeric(&s->pnum, &s->pkc);
        s->plu_off = 1;
        return CM_OK;
    }
    if (dbg) fprintf(stderr, "cpr: pressure LU of %d rows, %.0f + %.0f entries, %.3g flops\n", nbr,
                     (double)s->pnum->lnz, (double)s->pnum->unz, s->pkc.flops);
    s->pdirect = 1;
    return CM_OK;
}

/*
 * Set-up, on the scaled block matrix A_s of ilu_factor (block ILU already built):
 *   - pressure column p_i of block i: s->pidx[i] (cm_linsolver_set_pressure_index), 0
 *     when never set; p_i < 0 leaves block i out of the pressure stage;
 *   - quasi-IMPES decoupling weights w_i^T = e_p^T D_ii^-1 (row p_i of the inverse of the
 *     diagonal block), so that w_i^T D_ii = e_p^T: the combined equation of block i does
 *     not see the block's other unknowns; weights that are not finite (a singular
 *     diagonal block) drop the block from the pressure stage;
 *   - pressure matrix A_p(i, j) = w_i^T A_ij e_{p_j} (diagonal 1), on the block pattern,
 *     with the columns of blocks without a pressure dropped; AMG hierarchy of A_p.
 * Row and column scaling do not change this operator up to diagonal scalings, so it is
 * built on the scaled matrix.
 */
/* Accumulation blocks for the true-IMPES weights: Acc_i = sum_j A_ji (block column sums of
 * the unscaled matrix s->a). In a conservative finite-volume Jacobian the flux derivatives
 * of a connection appear with opposite signs in the two cells' rows of one column, so they
 * cancel and Acc_i is the derivative of cell i's accumulation (plus its boundary and well
 * terms) by its own unknowns. */
static int cpr_acc_blocks(cm_linsolver *s)
{
    const int nb = s->nb_built, bs = nb * nb;
    const cm_sparse *a = s->a;
    if (s->acc_valid) return CM_OK; /* formed by ilu_factor's first pass */
    if (!s->acc && !(s->acc = malloc((size_t)s->nbr * bs * sizeof(double)))) CM_FAIL(CM_ERR_NOMEM, "cpr: out of memory");
    memset(s->acc, 0, (size_t)s->nbr * bs * sizeof(double));
    /* (the rows' places in their blocks from ilu_build's rin: the modulo here by a block
     * size known only at run time was 2 % of bench-3d-30's instructions) */
    for (int c = 0; c < a->n; c++) {
        double *blk = &s->acc[(long)(c / nb) * bs + c % nb];
        for (int k = a->colptr[c]; k < a->colptr[c + 1]; k++) blk[s->rin[k] * nb] += a->val[k];
    }
    return CM_OK;
}

/* apc of cpr_resid: column p_j of every block of A_s times the stage's unit pf_j (0 when
 * block j has no pressure); the block column's index and unit read once a block (9.4e6
 * instructions a set-up on bench-3d-30 when read for every entry, callgrind) */
KERNEL void cpr_apc(cm_linsolver *s, int nb)
{
    const int bs = nb * nb;
    const int *restrict bcol = s->bcol, *restrict pcol = s->pcol;
    const double *restrict as = s->as, *restrict pf = s->pf;
    double *restrict apc = s->apc;
    const long nnzb = s->nnzb;
    for (long q = 0; q < nnzb; q++) {
        const int j = bcol[q], pj = pcol[j];
        double *c = &apc[q * nb];
        if (pj < 0) {
            UNROLL
            for (int e = 0; e < nb; e++) c[e] = 0;
            continue;
        }
        const double *blk = &as[q * bs + pj], f = pf[j];
        UNROLL
        for (int e = 0; e < nb; e++) c[e] = blk[e * nb] * f;
    }
}

static int cpr_setup(cm_linsolver *s)
{
    const int nb = s->nb_built, nbr = s->nbr, bs = nb * nb;
    if (!s->pw) {
        s->pw = malloc((size_t)nbr * nb * sizeof(double));
        s->apc = malloc((size_t)s->nnzb * nb * sizeof(double));
        s->pcol = malloc((size_t)nbr * sizeof(int));
        s->prp = malloc((size_t)(nbr + 1) * sizeof(int));
        s->pci = malloc((size_t)s->nnzb * sizeof(int));
        s->pv = malloc((size_t)s->nnzb * sizeof(double));
        s->bp = malloc((size_t)nbr * sizeof(double));
        s->xp = malloc((size_t)nbr * sizeof(double));
        s->z1 = malloc((size_t)s->n * sizeof(double));
        s->z2 = malloc((size_t)s->n * sizeof(double));
        s->pf = malloc((size_t)nbr * sizeof(double));
        if (!s->pf || !s->pw || !s->apc || !s->pcol || !s->prp || !s->pci || !s->pv || !s->bp || !s->xp || !s->z1 || !s->z2)
            CM_FAIL(CM_ERR_NOMEM, "cpr: out of memory");
    }
    double d[16 * 16];
    int rows = 0;
    const int true_w = s->pweights == CM_CPR_W_TRUE;
    if (true_w) CM_TRY(cpr_acc_blocks(s));
    for (int i = 0; i < nbr; i++) {
        int p = s->pidx ? s->pidx[i] : 0;
        if (p >= nb) p = -1;
        int qi = 1; /* quasi-IMPES weights for this block */
        if (p >= 0 && true_w) {
            /* true-IMPES: w^T = e_p^T Acc_i^-1 on the unscaled rows, i.e. on the scaled rows
             * w_s^T = w^T R_i^-1 = c_p e_p^T (R_i Acc_i C_i)^-1 (R_i, C_i the block's row and
             * column scales): row p of the inverse of the scaled accumulation block, whose
             * entries are O(1) like the pivot test expects; normalised so that the combined
             * equation's own pressure entry is 1 like the quasi-IMPES one. A block whose
             * inverse needs a perturbed pivot keeps the quasi-IMPES weights. */
            const double *ac = &s->acc[(long)i * bs];
            for (int e = 0; e < nb; e++)
                for (int f = 0; f < nb; f++) d[e * nb + f] = s->rs[i * nb + e] * ac[e * nb + f] * s->cs[i * nb + f];
            if (block_invert(d, nb, 1e-4) == 0) {
                const double *dg = &s->as[(long)s->bdiag[i] * bs];
                double dd = 0, w[16];
                for (int e = 0; e < nb; e++) { w[e] = d[p * nb + e]; dd += w[e] * dg[e * nb + p]; }
                int ok = isfinite(dd) && dd > 0;
                for (int e = 0; e < nb && ok; e++) ok = isfinite(w[e] / dd);
                if (ok) {
                    for (int e = 0; e < nb; e++) s->pw[i * nb + e] = w[e] / dd;
                    qi = 0;
                }
            }
        }
        if (p >= 0 && qi) {
            memcpy(d, &s->as[(long)s->bdiag[i] * bs], (size_t)bs * sizeof(double));
            block_invert(d, nb, 1e-4);
            for (int e = 0; e < nb; e++) {
                s->pw[i * nb + e] = d[p * nb + e];
                if (!isfinite(d[p * nb + e])) p = -1;
            }
        }
        if (p >= 0) {
            /* the pressure unknown of the stage is a pressure change (physical units): a
             * scaled unknown y = x / c moves the pressure by c dP/dx */
            double g = s->cs[i * nb + p] * (s->pdx ? s->pdx[i] : 1.0);
            if (!(isfinite(g) && g > 0)) p = -1;
            else s->pf[i] = 1 / g;
        }
        s->pcol[i] = p;
        rows += p >= 0;
    }
    s->cpr_rows = rows;
    switch (nb) {
    case 3: cpr_apc(s, 3); break;
    default: cpr_apc(s, nb); break;
    }
    if (s->pstage != CM_CPR_P_AMG && !s->plu_off) {
        int rc = cpr_lu(s);
        if (rc) return rc;
        if (s->pdirect) return CM_OK;
    }
    long k = 0;
    s->prp[0] = 0;
    for (int i = 0; i < nbr; i++) {
        const int p = s->pcol[i];
        if (p < 0) {
            s->pci[k] = i;
            s->pv[k++] = 1;
        } else {
            const double *w = &s->pw[i * nb];
            for (int q = s->bptr[i]; q < s->bptr[i + 1]; q++) {
                const int j = s->bcol[q], pj = s->pcol[j];
                if (pj < 0) continue;
                const double *blk = &s->as[(long)q * bs];
                double v = 0;
                for (int e = 0; e < nb; e++) v += w[e] * blk[e * nb + pj];
                v *= s->pf[j];
                if (j == i || v != 0) { s->pci[k] = j; s->pv[k++] = v; }
            }
        }
        s->prp[i + 1] = (int)k;
    }
    /* Reuse of the hierarchy (cm_linsolver_set_pressure_reuse): the stage is then a V-cycle
     * of an earlier pressure matrix, still a fixed linear operator, so GMRES and its true-
     * residual test are unchanged; only the iteration count can grow, hence the budget. */
    int same = s->amg && s->amg_pcol && s->amg_good && s->amg_age < s->amg_reuse_max;
    /* the same blocks in the stage (which column carries the pressure may change: a cell
     * switching AqH -> AGH moves it to the temperature, the stage unknown stays a pressure) */
    for (int i = 0; i < nbr && same; i++) same = s->amg_pcol[i] == (s->pcol[i] >= 0);
    if (same) {
        s->amg_age++;
        if (getenv("HBSIM_LS_DEBUG")) fprintf(stderr, "cpr: AMG hierarchy reused (%d of %d)\n", s->amg_age, s->amg_reuse_max);
        return CM_OK;
    }
    cm_amg_opts ao;
    cm_amg_defaults(&ao);
    if (s->amg_nu > 0) ao.nu_pre = ao.nu_post = s->amg_nu;
    int rc = cm_amg_setup(&s->amg, nbr, s->prp, s->pci, s->pv, &ao);
    if (rc) {
        cm_error_prefix("linear solve: CPR pressure stage: ");
        return rc;
    }
    s->amg_age = 0;
    s->amg_it0 = -1;
    s->amg_good = 0;
    if (s->amg_reuse_max > 0) {
        if (!s->amg_pcol && !(s->amg_pcol = malloc((size_t)nbr * sizeof(int)))) CM_FAIL(CM_ERR_NOMEM, "cpr: out of memory");
        for (int i = 0; i < nbr; i++) s->amg_pcol[i] = s->pcol[i] >= 0;
    }
    if (getenv("HBSIM_LS_DEBUG")) {
        int lev, nc, direct;
        double cx;
        cm_amg_info(s->amg, &lev, &nc, &cx, &direct);
        fprintf(stderr, "cpr: %d of %d blocks with pressure, AMG %d levels, coarsest %d (%s), complexity %.2f\n",
                rows, nbr, lev, nc, direct ? "LU" : "GS", cx);
    }
    return CM_OK;
}

/* z2 = r - A_s z1, z1 the pressure correction xp (the stage's unit; pf is folded into apc):
 * reads nb values a block instead of the whole block (7 % less time in the solves,
 * cases/field-class3-rz.ini systems of days 60-90) */
KERNEL void cpr_resid(const cm_linsolver *s, const double *r, const double *xp, double *z2, int nb)
{
    for (int i = 0; i < s->nbr; i++) {
        double v[16];
        UNROLL
        for (int e = 0; e < nb; e++) v[e] = r[i * nb + e];
        for (int q = s->bptr[i]; q < s->bptr[i + 1]; q++) {
            const double *c = &s->apc[(long)q * nb];
            const double t = xp[s->bcol[q]];
            UNROLL
            for (int e = 0; e < nb; e++) v[e] -= c[e] * t;
        }
        UNROLL
        for (int e = 0; e < nb; e++) z2[i * nb + e] = v[e];
    }
}

/* z = M^-1 r, M the two-stage CPR preconditioner: pressure correction z1 = P V(W r)
 * (one AMG V-cycle, or the direct solve), then z = z1 + ILU^-1 (r - A_s z1). z1 lives in
 * the pressure columns only, so A_s z1 takes one column of every block. z must not alias r. */
static void cpr_apply(cm_linsolver *s, const double *r, double *z)
{
    const int nb = s->nb_built, nbr = s->nbr;
    for (int i = 0; i < nbr; i++) {
        const int p = s->pcol[i];
        double v = 0;
        if (p >= 0) for (int e = 0; e < nb; e++) v += s->pw[i * nb + e] * r[i * nb + e];
        s->bp[i] = v;
    }
    if (s->pdirect) {
        memcpy(s->xp, s->bp, (size_t)nbr * sizeof(double));
        klu_tsolve(s->psym, s->pnum, nbr, 1, s->xp, &s->pkc); /* the CSC arrays hold A_p^T */
    } else {
        cm_amg_vcycle(s->amg, s->bp, s->xp);
    }
    double *z2 = s->z2, *xp = s->xp;
    for (int i = 0; i < nbr; i++) if (s->pcol[i] < 0) xp[i] = 0;
    switch (nb) {
    case 2: cpr_resid(s, r, xp, z2, 2); break;
    case 3: cpr_resid(s, r, xp, z2, 3); break;
    default: cpr_resid(s, r, xp, z2, nb); break;
    }
    for (int i = 0; i < nbr; i++) xp[i] *= s->pcol[i] >= 0 ? s->pf[i] : 0;
    prec_apply(s, z2, z); /* (into z: ilu0_apply takes x != b; no copy of z2) */
    for (int i = 0; i < nbr; i++) if (s->pcol[i] >= 0) z[i * nb + s->pcol[i]] += xp[i];
}

/* The preconditioner of the GMRES iteration (out must not alias in). */
static void precond(cm_linsolver *s, const double *in, double *out)
{
    if (s->cpr_on) cpr_apply(s, in, out);
    else prec_apply(s, in, out);
}

/* Restarted GMRES, right preconditioned, on the scaled system A_s y = R b; x = C y. */
static int ilu_solve(cm_linsolver *s, const double *b, double *x)
{
    const int n = s->n, m = s->restart;
    if (!s->V) CM_TRY(ilu_alloc_krylov(s));
    double *V = s->V, *H = s->H, *g = s->g, *cs = s->gc, *sn = s->gs, *yv = s->y;
    double *r = s->w, *t = s->t, *y = s->xs;
    for (int i = 0; i < n; i++) r[i] = s->rs[i] * b[i];
    double bnorm = sqrt(dot(r, r, n));
    s->last_iters = 0;
    s->last_res = 0;
    if (!isfinite(bnorm)) CM_FAIL(CM_NOT_CONVERGED, "linear solve: right-hand side is not finite");
    if (bnorm == 0) { memset(x, 0, (size_t)n * sizeof(double)); return CM_OK; }
    memset(y, 0, (size_t)n * sizeof(double));
    double res = 1; /* relative residual of the current iterate */
    int it = 0;
    const double tol = s->rtol * bnorm;
    double beta = bnorm; /* ||r||, r = R b - A_s y */
    const int max_iter = s->iter_cap > 0 && s->iter_cap < s->max_iter ? s->iter_cap : s->max_iter;
    while (it < max_iter) {
        /* r holds the current residual, beta its norm */
        for (int i = 0; i < n; i++) V[i] = r[i] / beta;
        g[0] = beta;
        int j = 0;
        /* zok: every M^-1 v_j of this cycle is kept in Z, so the update needs no further
         * preconditioner application (flexible-GMRES storage, Saad 1993, with a fixed M:
         * the same iterates up to rounding); one M^-1 a cycle was 1 / 7.3 of bench-3d-30's
         * preconditioner work (~6 iterations a solve). Without memory for Z, or when not
         * asked for (cm_linsolver_set_gmres_keep): as before, bit for bit. */
        int zok = s->keep_z && s->Z != NULL;
        for (; j < m && it < max_iter; j++) {
            double *vj = &V[(long)j * n], *w = &V[(long)(j + 1) * n];
            if (zok && !s->Z[j]) s->Z[j] = malloc((size_t)n * sizeof(double));
            zok = zok && s->Z[j];
            double *zj = zok ? s->Z[j] : t;
            precond(s, vj, zj);
            mat_apply(s, zj, w);
            it++;
            /* modified Gram-Schmidt, repeated once when cancellation is large (measured:
             * a chunked classical Gram-Schmidt was no faster here); each projection's sweep
             * also forms the next one's product (axpy_dot), the numbers of separate sweeps */
            double wn0, hn;
            double h;
            dot2(w, V, n, &wn0, &h);
            wn0 = sqrt(wn0);
            for (int i = 0; i <= j; i++) {
                H[i * m + j] = h;
                h = axpy_dot(w, &V[(long)i * n], h, i < j ? &V[(long)(i + 1) * n] : NULL, n);
            }
            hn = sqrt(h);
            if (hn < 0.1 * wn0) {
                h = dot(w, V, n);
                for (int i = 0; i <= j; i++) {
                    H[i * m + j] += h;
                    h = axpy_dot(w, &V[(long)i * n], h, i < j ? &V[(long)(i + 1) * n] : NULL, n);
                }
                hn = sqrt(h);
            }
            H[(j + 1) * m + j] = hn;
            if (!isfinite(hn)) {
                memset(x, 0, (size_t)n * sizeof(double));
                s->last_iters = it;
                s->last_res = res;
                CM_FAIL(CM_NOT_CONVERGED, "linear solve: GMRES breakdown (non-finite) after %d iterations", it);
            }
            if (hn > 0) for (int l = 0; l < n; l++) w[l] /= hn;
            /* apply the previous rotations, then a new one to zero H(j+1, j) */
            for (int i = 0; i < j; i++) {
                double a1 = H[i * m + j], a2 = H[(i + 1) * m + j];
                H[i * m + j] = cs[i] * a1 + sn[i] * a2;
                H[(i + 1) * m + j] = -sn[i] * a1 + cs[i] * a2;
            }
            double a1 = H[j * m + j], a2 = H[(j + 1) * m + j], d = hypot(a1, a2);
            if (d == 0) { cs[j] = 1; sn[j] = 0; } else { cs[j] = a1 / d; sn[j] = a2 / d; }
            H[j * m + j] = d;
            H[(j + 1) * m + j] = 0;
            g[j + 1] = -sn[j] * g[j];
            g[j] = cs[j] * g[j];
            if (fabs(g[j + 1]) <= tol || hn == 0) { j++; break; }
        }
        /* y += M^-1 V_j z, z from the triangular system */
        for (int i = j - 1; i >= 0; i--) {
            double v = g[i];
            for (int l = i + 1; l < j; l++) v -= H[i * m + l] * yv[l];
            yv[i] = H[i * m + i] != 0 ? v / H[i * m + i] : 0;
        }
        if (zok) {
            for (int i = 0; i < j; i++) {
                const double *zi = s->Z[i];
                for (int l = 0; l < n; l++) y[l] += yv[i] * zi[l];
            }
        } else {
            memset(r, 0, (size_t)n * sizeof(double));
            for (int i = 0; i < j; i++) {
                const double *vi = &V[(long)i * n];
                for (int l = 0; l < n; l++) r[l] += yv[i] * vi[l];
            }
            precond(s, r, t);
            for (int l = 0; l < n; l++) y[l] += t[l];
        }
        /* true residual */
        mat_apply(s, y, t);
        for (int i = 0; i < n; i++) r[i] = s->rs[i] * b[i] - t[i];
        beta = sqrt(dot(r, r, n));
        res = beta / bnorm;
        if (!isfinite(beta)) {
            memset(x, 0, (size_t)n * sizeof(double));
            s->last_iters = it;
            s->last_res = beta;
            CM_FAIL(CM_NOT_CONVERGED, "linear solve: GMRES iterate is not finite after %d iterations", it);
        }
        if (beta <= tol || beta == 0) break;
    }
    s->last_iters = it;
    s->last_res = res;
    for (int i = 0; i < n; i++) x[i] = s->cs[i] * y[i];
    if (!(beta <= tol))
        CM_FAIL(CM_NOT_CONVERGED, "linear solve: %s did not converge in %d iterations "
                "(relative residual %.3g > %.3g)", s->cpr_on ? "CPR-AMG GMRES" : "ILU-GMRES", it, res, s->rtol);
    return CM_OK;
}

int cm_linsolver_set_block(cm_linsolver *s, int nb)
{
    if (nb < 1 || nb > 16 || s->n % nb != 0)
        CM_FAIL(CM_ERR_INTERNAL, "linsolver: block size %d does not divide n = %d (1 <= nb <= 16)", nb, s->n);
    if (nb != s->nb) { /* the index was per block of the old size */
        free(s->pidx); free(s->pdx);
        s->pidx = NULL;
        s->pdx = NULL;
    }
    s->nb = nb;
    return CM_OK;
}

int cm_linsolver_set_pressure_index(cm_linsolver *s, const int *idx, const double *dpdx)
{
    const int nbr = s->n / s->nb;
    free(s->pdx);
    s->pdx = NULL;
    if (dpdx) {
        s->pdx = malloc((size_t)nbr * sizeof(double));
        if (!s->pdx) CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory");
        memcpy(s->pdx, dpdx, (size_t)nbr * sizeof(double));
    }
    if (!idx) { free(s->pidx); s->pidx = NULL; return CM_OK; }
    for (int i = 0; i < nbr; i++)
        if (idx[i] < -1 || idx[i] >= s->nb)
            CM_FAIL(CM_ERR_INTERNAL, "linsolver: pressure index %d of block %d not in [-1, %d)", idx[i], i, s->nb);
    if (!s->pidx) {
        s->pidx = malloc((size_t)nbr * sizeof(int));
        if (!s->pidx) CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory");
    }
    memcpy(s->pidx, idx, (size_t)nbr * sizeof(int));
    return CM_OK;
}

int cm_linsolver_set_pressure_reuse(cm_linsolver *s, int max_reuse)
{
    if (max_reuse < 0) CM_FAIL(CM_ERR_INTERNAL, "linsolver: pressure reuse %d < 0", max_reuse);
    s->amg_reuse_max = max_reuse;
    s->amg_good = 0; /* the next set-up builds afresh */
    return CM_OK;
}

int cm_linsolver_set_ilu_order(cm_linsolver *s, const int *perm, int nbr)
{
    free(s->ford);
    s->ford = NULL;
    s->nford = 0;
    s->f_dirty = 1;
    if (!perm) return CM_OK;
    int *seen = calloc((size_t)(nbr > 0 ? nbr : 1), sizeof(int));
    s->ford = malloc((size_t)(nbr > 0 ? nbr : 1) * sizeof(int));
    if (!seen || !s->ford) { free(seen); free(s->ford); s->ford = NULL; CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory"); }
    for (int i = 0; i < nbr; i++) {
        if (perm[i] < 0 || perm[i] >= nbr || seen[perm[i]]++) {
            free(seen); free(s->ford); s->ford = NULL;
            CM_FAIL(CM_ERR_INTERNAL, "linsolver: ILU ordering is not a permutation of 0..%d (entry %d)", nbr - 1, i);
        }
        s->ford[i] = perm[i];
    }
    free(seen);
    s->nford = nbr;
    return CM_OK;
}

int cm_linsolver_set_ilu_single(cm_linsolver *s, int single)
{
    if (single != 0 && single != 1) CM_FAIL(CM_ERR_INTERNAL, "linsolver: ilu single %d not 0 or 1", single);
    s->luf_want = single;
    return CM_OK;
}

long cm_linsolver_ilu_blocks(const cm_linsolver *s)
{
    if (!s->nb_built || !s->ilu_ok) return 0;
    return s->f_on ? s->fnnz : s->nnzb;
}

int cm_linsolver_set_ilu_fill(cm_linsolver *s, int level)
{
    if (level < 0 || level > 8) CM_FAIL(CM_ERR_INTERNAL, "linsolver: ILU fill level %d not in 0..8", level);
    if (level != s->ffill) s->f_dirty = 1;
    s->ffill = level;
    return CM_OK;
}

int cm_linsolver_set_gmres_keep(cm_linsolver *s, int keep)
{
    if (keep != 0 && keep != 1) CM_FAIL(CM_ERR_INTERNAL, "linsolver: gmres keep %d not 0 or 1", keep);
    s->keep_z = keep;
    if (!keep) krylov_z_free(s);
    return CM_OK;
}

int cm_linsolver_set_pressure_solver(cm_linsolver *s, cm_cpr_pressure k)
{
    if (k != CM_CPR_P_AMG && k != CM_CPR_P_LU && k != CM_CPR_P_AUTO)
        CM_FAIL(CM_ERR_INTERNAL, "linsolver: pressure-stage solver %d unknown", (int)k);
    s->pstage = k;
    s->plu_off = 0;
    return CM_OK;
}

int cm_linsolver_set_pressure_weights(cm_linsolver *s, cm_cpr_weights w)
{
    if (w != CM_CPR_W_QUASI && w != CM_CPR_W_TRUE) CM_FAIL(CM_ERR_INTERNAL, "cm_linsolver_set_pressure_weights: bad kind %d", (int)w);
    s->pweights = w;
    return CM_OK;
}

int cm_linsolver_set_pressure_sweeps(cm_linsolver *s, int nu)
{
    if (nu < 1 || nu > 8) CM_FAIL(CM_ERR_INTERNAL, "linsolver: AMG sweeps %d not in [1, 8]", nu);
    s->amg_nu = nu;
    s->amg_good = 0; /* the next set-up builds afresh, with these sweeps */
    return CM_OK;
}

void cm_linsolver_totals(const cm_linsolver *s, long *solves, long *gmres_iters)
{
    if (solves) *solves = s->tot_solves;
    if (gmres_iters) *gmres_iters = s->tot_iters;
}

int cm_linsolver_set_iter(cm_linsolver *s, double rtol, int max_iter, int restart)
{
    if (rtol > 0) {
        if (!(rtol < 1)) CM_FAIL(CM_ERR_INTERNAL, "linsolver: rtol %g not in (0, 1)", rtol);
        s->rtol = rtol;
    }
    if (max_iter > 0) s->max_iter = max_iter;
    if (restart > CM_GMRES_MAX_RESTART)
        CM_FAIL(CM_ERR_INTERNAL, "linsolver: restart %d above %d", restart, CM_GMRES_MAX_RESTART);
    if (restart > 0 && restart != s->restart) {
        krylov_z_free(s); /* (sized by the old restart) */
        s->restart = restart;
        free(s->V); free(s->H); free(s->g); free(s->gc); free(s->gs); free(s->y);
        s->V = s->H = s->g = s->gc = s->gs = s->y = NULL;
    }
    return CM_OK;
}

void cm_linsolver_stats(const cm_linsolver *s, int *iters, double *rel_residual, long *perturbed)
{
    if (iters) *iters = s->last_iters;
    if (rel_residual) *rel_residual = s->last_res;
    if (perturbed) *perturbed = s->perturbed;
}

int cm_linsolver_create(cm_ls_kind kind, const cm_sparse *a, cm_linsolver **out)
{
    *out = NULL;
    cm_linsolver *s = calloc(1, sizeof *s);
    if (!s) CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory");
    s->kind = kind;
    s->n = a->n;
    s->nb = 1;
    s->rtol = 1e-10;
    s->max_iter = 1000;
    s->restart = 30;
    s->work = malloc((size_t)a->n * sizeof(double));
    if (!s->work) { free(s); CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory"); }
    if (kind == CM_LS_ILU_GMRES || kind == CM_LS_CPR_AMG || kind == CM_LS_SAAMG) {
        /* block structure / hierarchy at the first factorisation (set-up calls may come first) */
    } else if (kind == CM_LS_KLU) {
        klu_defaults(&s->kc);
        s->ksym = klu_analyze(a->n, a->colptr, a->rowind, &s->kc);
        if (!s->ksym) { cm_linsolver_free(s); CM_FAIL(CM_ERR_NUMERIC, "KLU analysis failed (status %d)", s->kc.status); }
    } else {
        /* UMFPACK's symbolic analysis looks at the values (its pivot strategy and ordering
         * depend on them), so it is deferred to the first factorisation, when the matrix
         * is assembled: analysing an all-zero matrix gave inaccurate factors (mechsim). */
        umfpack_dl_defaults(s->uctl);
    }
    *out = s;
    return CM_OK;
}

void cm_linsolver_set_fault(cm_linsolver *s, cm_fault *f)
{
    if (s) s->fault = f;
}

void cm_linsolver_free(cm_linsolver *s)
{
    if (!s) return;
    if (s->tot_solves && getenv("HBSIM_LS_DEBUG"))
        fprintf(stderr, "ls: %ld solves, %ld GMRES iterations (%.2f a solve), %d CPR retries\n", s->tot_solves,
                s->tot_iters, (double)s->tot_iters / (double)s->tot_solves, s->cpr_retries);
    if (s->knum) klu_free_numeric(&s->knum, &s->kc);
    if (s->ksym) klu_free_symbolic(&s->ksym, &s->kc);
    if (s->unum) umfpack_dl_free_numeric(&s->unum);
    if (s->usym) umfpack_dl_free_symbolic(&s->usym);
    free(s->ucp); free(s->uri);
    cm_saamg_free(s->sa);
    free(s->sa_node); free(s->sa_comp); free(s->sa_xyz);
    ilu_free(s);
    free(s->work);
    free(s);
}

/* ---------------------------------------------------------------------------------- */
/* CM_LS_SAAMG: CG / GMRES preconditioned by the elasticity AMG of saamg.h              */

/* Hierarchy reuse rule: a factorisation keeps the last hierarchy (only the finest matrix
 * is refreshed) while the last solve converged in at most 1.5 x + 5 the iterations of the
 * first solve after its set-up, or the new matrix is not symmetric (a plastic tangent);
 * otherwise, and after any failed solve, it is rebuilt. A
 * solve that fails with a kept hierarchy rebuilds it and retries once. In a Newton loop
 * the tangent changes little between iterations of a load step, so the set-up (about
 * 3-10 V-cycles' worth of work) is paid once per step while the iterations stay low. */
static int saamg_setup(cm_linsolver *s, const cm_sparse *a)
{
    cm_saamg_free(s->sa);
    s->sa = NULL;
    double t0 = cm_wall_s(), c0 = (double)clock() / CLOCKS_PER_SEC;
    CM_TRY(cm_saamg_create(a->n, a->colptr, a->rowind, a->val, s->sa_node, s->sa_comp, s->sa_nnode,
                           s->sa_dim, s->sa_rot, s->sa_xyz, NULL, &s->sa));
    s->sa_first_iters = -1;
    s->sa_reused = 0;
    s->sa_cp = a->colptr;
    s->sa_ri = a->rowind;
    if (getenv("HBSIM_LS_DEBUG")) {
        int lev, nc, dir, sym;
        double oc;
        long by;
        cm_saamg_info(s->sa, &lev, &nc, &oc, &by, &dir, &sym);
        fprintf(stderr, "saamg: set-up %.3f s (cpu %.3f s), %d unknowns, %d levels, coarsest %d (%s), operator complexity %.2f, "
                "%.1f MB, %s\n", cm_wall_s() - t0, (double)clock() / CLOCKS_PER_SEC - c0, a->n, lev, nc, dir ? "LU" : "smoothed", oc, by / 1e6,
                sym ? "symmetric: CG" : "non-symmetric: GMRES");
    }
    return CM_OK;
}

static int saamg_factor(cm_linsolver *s, const cm_sparse *a)
{
    s->ilu_ok = 0;
    /* another matrix object (even of the same pattern) is a new set-up: the hierarchy
     * references the arrays it was built from */
    int reuse = s->sa && s->sa_ok && s->sa_first_iters >= 0 && a->colptr == s->sa_cp && a->rowind == s->sa_ri;
    if (reuse) {
        CM_TRY(cm_saamg_update(s->sa, a->val));
        int sym = 0;
        cm_saamg_info(s->sa, NULL, NULL, NULL, NULL, NULL, &sym);
        /* a non-symmetric (plastic) tangent keeps the hierarchy of the last symmetric one
         * whatever the iterations: one built on the plastic tangent was far worse (the MPI
         * flavour measured 31295 Krylov iterations against 883 at 40^3) */
        reuse = !sym || s->last_iters <= 1.5 * s->sa_first_iters + 5;
        s->sa_reused = reuse;
    }
    if (!reuse) CM_TRY(saamg_setup(s, a));
    s->ilu_ok = 1;
    return CM_OK;
}

static int saamg_solve(cm_linsolver *s, const double *b, double *x)
{
    if (!s->ilu_ok || !s->sa) CM_FAIL(CM_ERR_INTERNAL, "linear solve before factorisation");
    const double *bb = b;
    if (x == b) { memcpy(s->work, b, (size_t)s->n * sizeof(double)); bb = s->work; }
    double c0 = (double)clock() / CLOCKS_PER_SEC;
    int rc = cm_saamg_solve(s->sa, bb, x, s->rtol, s->max_iter, &s->last_iters, &s->last_res);
    if (rc == CM_NOT_CONVERGED && s->sa_reused) {   /* a stale hierarchy: rebuild, retry once */
        cm_error_clear();
        CM_TRY(saamg_setup(s, s->a));
        rc = cm_saamg_solve(s->sa, bb, x, s->rtol, s->max_iter, &s->last_iters, &s->last_res);
    }
    s->sa_ok = rc == CM_OK;
    if (rc == CM_OK && s->sa_first_iters < 0) s->sa_first_iters = s->last_iters;
    if (getenv("HBSIM_LS_DEBUG")) {
        int sym = 0;
        cm_saamg_info(s->sa, NULL, NULL, NULL, NULL, NULL, &sym);
        fprintf(stderr, "saamg: %s %s %d iterations, relative residual %.3g, cpu %.3f s%s\n", sym ? "CG" : "GMRES",
                rc == CM_OK ? "converged in" : "FAILED after", s->last_iters, s->last_res,
                (double)clock() / CLOCKS_PER_SEC - c0, s->sa_reused ? " (hierarchy kept)" : "");
    }
    return rc;
}

int cm_linsolver_set_modes(cm_linsolver *s, const int *node, const int *comp, int nnode, int dim, int rotations,
                           const double *xyz)
{
    free(s->sa_node); free(s->sa_comp); free(s->sa_xyz);
    s->sa_node = s->sa_comp = NULL;
    s->sa_xyz = NULL;
    if (!node) return CM_OK;
    if (dim < 2 || dim > 3 || nnode < 1) CM_FAIL(CM_ERR_INTERNAL, "linsolver: modes of dim %d, %d nodes", dim, nnode);
    s->sa_node = malloc((size_t)s->n * sizeof(int));
    s->sa_comp = malloc((size_t)s->n * sizeof(int));
    s->sa_xyz = malloc((size_t)nnode * dim * sizeof(double));
    if (!s->sa_node || !s->sa_comp || !s->sa_xyz) CM_FAIL(CM_ERR_NOMEM, "linsolver: out of memory");
    memcpy(s->sa_node, node, (size_t)s->n * sizeof(int));
    memcpy(s->sa_comp, comp, (size_t)s->n * sizeof(int));
    memcpy(s->sa_xyz, xyz, (size_t)nnode * dim * sizeof(double));
    s->sa_nnode = nnode;
    s->sa_dim = dim;
    s->sa_rot = rotations;
    return CM_OK;
}

int cm_linsolver_forget(cm_linsolver *s)
{
    if (s->kind != CM_LS_KLU) return 0;
    if (s->knum) klu_free_numeric(&s->knum, &s->kc);
    return 1;
}

int cm_linsolver_factor(cm_linsolver *s, const cm_sparse *a)
{
    /* (the iterative kinds check in ilu_scan's pass, with the same message) */
    if (s->kind == CM_LS_ILU_GMRES || s->kind == CM_LS_CPR_AMG) CM_TRY(ilu_scan(s, a));
    else
        for (long k = 0; k < a->nnz; k++)
            if (!isfinite(a->val[k]))
                CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix entry %ld is not finite", k);
    s->a = a;
    if (s->kind == CM_LS_ILU_GMRES) return ilu_factor(s, a);
    if (s->kind == CM_LS_CPR_AMG) {
        CM_TRY(ilu_factor(s, a));
        s->cpr_ready = 0;
        if (s->cpr_skip > 0) return CM_OK; /* the pressure stage is built if a solve needs it */
        s->ilu_ok = 0;
        CM_TRY(cpr_setup(s));
        s->ilu_ok = 1;
        s->cpr_ready = 1;
        return CM_OK;
    }
    if (s->kind == CM_LS_SAAMG) return saamg_factor(s, a);
    if (s->kind == CM_LS_KLU) {
        if (s->knum) {
            /* same pattern: reuse the pivot order; fall back to a fresh factorisation */
            if (klu_refactor(a->colptr, a->rowind, a->val, s->ksym, s->knum, &s->kc) &&
                s->kc.status == KLU_OK) {
                klu_rcond(s->ksym, s->knum, &s->kc);
                if (s->kc.rcond > 1e-14) return CM_OK;
            }
            klu_free_numeric(&s->knum, &s->kc);
        }
        s->knum = klu_factor(a->colptr, a->rowind, a->val, s->ksym, &s->kc);
        if (!s->knum || s->kc.status != KLU_OK)
            CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix is singular (KLU status %d)", s->kc.status);
        return CM_OK;
    }
    /* UMFPACK through its 64-bit-index interface: the 32-bit one overflowed its workspace
     * (status -1) on 3D tangents of 27000 hexahedra. An allocation failure is CM_ERR_NOMEM
     * (the caller must not take it for a singular matrix); fault site "umfpack_numeric". */
    if (!s->ucp) {
        s->ucp = malloc((size_t)(a->n + 1) * sizeof(SuiteSparse_long));
        s->uri = malloc((size_t)(a->nnz > 0 ? a->nnz : 1) * sizeof(SuiteSparse_long));
        if (!s->ucp || !s->uri) {
            free(s->ucp); free(s->uri); s->ucp = s->uri = NULL;
            CM_FAIL(CM_ERR_NOMEM, "UMFPACK: out of memory for the pattern of %d unknowns", a->n);
        }
        for (int i = 0; i <= a->n; i++) s->ucp[i] = a->colptr[i];
        for (long k = 0; k < a->nnz; k++) s->uri[k] = a->rowind[k];
    }
    if (!s->usym) {
        long st = umfpack_dl_symbolic(a->n, a->n, s->ucp, s->uri, a->val, &s->usym, s->uctl, s->uinfo);
        if (st == UMFPACK_ERROR_out_of_memory)
            CM_FAIL(CM_ERR_NOMEM, "UMFPACK: out of memory in the symbolic analysis of %d unknowns", a->n);
        if (st != UMFPACK_OK) CM_FAIL(CM_NOT_CONVERGED, "UMFPACK symbolic analysis failed (status %ld)", st);
    }
    if (s->unum) umfpack_dl_free_numeric(&s->unum);
    long st = umfpack_dl_numeric(s->ucp, s->uri, a->val, s->usym, &s->unum, s->uctl, s->uinfo);
    if (cm_fault_hit(s->fault, "umfpack_numeric")) {
        if (s->unum) umfpack_dl_free_numeric(&s->unum);
        st = UMFPACK_ERROR_out_of_memory;
    }
    if (st == UMFPACK_ERROR_out_of_memory)
        CM_FAIL(CM_ERR_NOMEM, "UMFPACK: out of memory factoring %d unknowns (%.3g GB estimated)", a->n,
                s->uinfo[UMFPACK_PEAK_MEMORY_ESTIMATE] * s->uinfo[UMFPACK_SIZE_OF_UNIT] / 1e9);
    if (st != UMFPACK_OK)
        CM_FAIL(CM_NOT_CONVERGED, "linear solve: matrix is singular (UMFPACK status %ld)", st);
    return CM_OK;
}

/*
 * CM_LS_CPR_AMG solve: GMRES with the two-stage preconditioner, and ILU-GMRES alone when
 * the pressure stage does not help. Why the budget and the back-off: on the r-z Class 3
 * deposit of cases/field-class3-rz.ini (10080 cells, 1e-12 / 1e-17 m2 layers, a bhp
 * well) the CPR-preconditioned GMRES stalled (1000 iterations, residual 1e-5..1) on 24
 * of 299 Newton systems of the first 3 days, with the AMG and with the exact pressure
 * solve alike, while ILU-GMRES alone solved the same systems in 6-8 iterations: 94 % of
 * the run went into those stalls. So:
 *   - an attempt that stalls is stopped after CPR_ATTEMPT_ITERS iterations (working CPR
 *     solves take far fewer) and the other preconditioner gets the full max_iter; if
 *     that fails too, the first gets the full max_iter (no solve is given up that the
 *     old order CPR(max_iter) -> ILU(max_iter) would have solved);
 *   - after a CPR failure the next cpr_backoff solves (4, doubling to 64 while CPR keeps
 *     failing, halved by a CPR success) try ILU-GMRES first and skip the pressure set-up;
 *     an ILU-first solve that needs more than CPR_ILU_SLOW iterations ends that run
 *     (the large time steps, where the elliptic pressure coupling needs the CPR stage).
 */
#define CPR_ATTEMPT_ITERS 150
#define CPR_ILU_SLOW 60
static int cpr_try(cm_linsolver *s, int cpr, int cap, const double *b, double *x, int *tried)
{
    if (cpr && !s->cpr_ready) {
        CM_TRY(cpr_setup(s));
        s->cpr_ready = 1;
    }
    s->cpr_on = cpr;
    s->iter_cap = cap;
    int rc = ilu_solve(s, b, x);
    s->iter_cap = 0;
    s->cpr_on = 1;
    *tried += s->last_iters;
    s->tot_iters += s->last_iters;
    return rc;
}

/* After a CPR-first attempt on the AMG stage: may the next set-ups keep its hierarchy?
 * Yes while the attempts converge in at most AMG_REUSE_SLACK x (+ 2) the iterations of
 * the first solve on it. */
#define AMG_REUSE_SLACK 1.5
static void amg_note(cm_linsolver *s, int ok)
{
    if (!ok) { s->amg_good = 0; return; }
    if (s->amg_it0 < 0) s->amg_it0 = s->last_iters;
    s->amg_good = s->last_iters <= AMG_REUSE_SLACK * s->amg_it0 + 2;
}

static int cpr_solve(cm_linsolver *s, const double *b, double *x)
{
    const int dbg = getenv("HBSIM_LS_DEBUG") != NULL;
    const int ilu_first = s->cpr_skip > 0;
    if (ilu_first) s->cpr_skip--;
    const int first = !ilu_first; /* 1: CPR first */
    int tried = 0;
    int rc = cpr_try(s, first, CPR_ATTEMPT_ITERS, b, x, &tried);
    if (first && !s->pdirect) amg_note(s, rc == CM_OK);
    if (rc == CM_OK) {
        if (first) s->cpr_backoff /= 2;
        else if (s->last_iters > CPR_ILU_SLOW) s->cpr_skip = 0;
        return CM_OK;
    }
    if (rc != CM_NOT_CONVERGED || s->last_iters == 0) return rc;
    const int capped = s->last_iters >= CPR_ATTEMPT_ITERS && CPR_ATTEMPT_ITERS < s->max_iter;
    if (dbg)
        fprintf(stderr, "cpr: %s no convergence in %d iterations (relative residual %.3g): %s retry\n",
                first ? "CPR-AMG" : "ILU", s->last_iters, s->last_res, first ? "ILU-GMRES" : "CPR-AMG");
    if (first) {
        s->cpr_retries++;
        s->cpr_backoff = s->cpr_backoff ? (s->cpr_backoff < 64 ? 2 * s->cpr_backoff : 64) : 4;
        s->cpr_skip = s->cpr_backoff;
    } else {
        s->cpr_skip = 0; /* ILU alone did not do: back to CPR first */
    }
    rc = cpr_try(s, !first, 0, b, x, &tried);
    if (rc == CM_OK || rc != CM_NOT_CONVERGED || !capped) {
        if (rc == CM_NOT_CONVERGED) cm_error_prefix("after %d GMRES iterations with CPR-AMG and with ILU alone: ", tried);
        return rc;
    }
    rc = cpr_try(s, first, 0, b, x, &tried);
    if (rc == CM_NOT_CONVERGED) cm_error_prefix("after %d GMRES iterations with CPR-AMG and with ILU alone: ", tried);
    return rc;
}

int cm_linsolver_solve(cm_linsolver *s, const double *b, double *x)
{
    if (s->kind == CM_LS_ILU_GMRES) {
        if (!s->ilu_ok) CM_FAIL(CM_ERR_INTERNAL, "linear solve before factorisation");
        s->cpr_on = 0;
        s->tot_solves++;
        int rc = ilu_solve(s, b, x);
        s->tot_iters += s->last_iters;
        CM_TRY(rc);
    } else if (s->kind == CM_LS_CPR_AMG) {
        if (!s->ilu_ok) CM_FAIL(CM_ERR_INTERNAL, "linear solve before factorisation");
        /* x may alias b, and the retry below needs b: keep a copy */
        const double *bb = b;
        if (x == b) { memcpy(s->work, b, (size_t)s->n * sizeof(double)); bb = s->work; }
        s->tot_solves++;
        CM_TRY(cpr_solve(s, bb, x));
    } else if (s->kind == CM_LS_SAAMG) {
        CM_TRY(saamg_solve(s, b, x));
    } else if (s->kind == CM_LS_KLU) {
        if (!s->knum) CM_FAIL(CM_ERR_INTERNAL, "linear solve before factorisation");
        if (x != b) memcpy(x, b, (size_t)s->n * sizeof(double));
        if (!klu_solve(s->ksym, s->knum, s->n, 1, x, &s->kc))
            CM_FAIL(CM_NOT_CONVERGED, "KLU solve failed (status %d)", s->kc.status);
    } else {
        if (!s->unum) CM_FAIL(CM_ERR_INTERNAL, "linear solve before factorisation");
        memcpy(s->work, b, (size_t)s->n * sizeof(double));
        long st = umfpack_dl_solve(UMFPACK_A, s->ucp, s->uri, s->a->val, x, s->work, s->unum, s->uctl, s->uinfo);
        if (st == UMFPACK_ERROR_out_of_memory) CM_FAIL(CM_ERR_NOMEM, "UMFPACK: out of memory in the solve");
        if (st != UMFPACK_OK) CM_FAIL(CM_NOT_CONVERGED, "UMFPACK solve failed (status %ld)", st);
    }
    for (int i = 0; i < s->n; i++)
        if (!isfinite(x[i])) CM_FAIL(CM_NOT_CONVERGED, "linear solve: solution entry %d is not finite", i);
    return CM_OK;
}
