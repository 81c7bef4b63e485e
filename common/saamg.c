/* saamg.c - smoothed-aggregation AMG for elasticity, rigid-body near-null space, as the
 * preconditioner of CG / GMRES (see saamg.h for the contract and the sources). */
#include "saamg.h"
#include "status.h"
#include "hugepage.h"

#include <lapacke.h>
#undef I /* complex.h's imaginary unit (pulled in by lapacke.h): I is a node index here */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/mman.h>

#define SA_MAX_LEVELS 16
#define SA_MAX_MODES 6
#define SA_COARSE_SWEEPS 50
#define SA_POWER_STEPS 10
/* a column of an aggregate's B whose norm drops below this fraction of its own in the
 * Gram-Schmidt is linearly dependent on the others (a singleton node: 3 of 6 modes) */
#define SA_DROP 1e-8
#define SA_SYM_TOL 1e-10

typedef struct {
    int n, m;        /* rows, columns */
    long *rp;
    int *ci;
    double *v;
} csr;

/* Line blocks of a level's smoother (saamg.h): nb lines, line t's unknowns u[ptr[t] ..
 * ptr[t+1]) in chain order, its band LU (LAPACK dgbtrf layout, kl = ku = bw[t]) at
 * ab + boff[t], pivots at piv + ptr[t]; an unknown in no line is in[i] = 0 (point
 * Gauss-Seidel). */
typedef struct {
    int nb;
    int *ptr, *u, *bw, *piv, *pos;   /* pos[i]: index of unknown i in u, or -1 */
    long *boff;
    double *ab, *rhs;
    unsigned char *in;
} lines;

typedef struct {
    csr A;           /* operator */
    csr P;           /* prolongator from the next level (n x n_next); empty on the coarsest */
    long *dg;        /* position of the diagonal in each row */
    double *x, *b, *r;
    lines ln;        /* the line smoother's blocks (nb = 0: point Gauss-Seidel) */
} level;

struct cm_saamg {
    cm_saamg_opts o;
    int n, nlev;
    level L[SA_MAX_LEVELS];
    int *tpos;       /* CSC position k -> CSR position of the finest matrix (for updates) */
    long nnz_in;
    int sym;         /* the finest matrix is symmetric */
    int same_pattern;/* the CSC pattern is symmetric: the CSC and CSR arrays coincide */
    int ref;         /* the finest level's ci is the caller's rowind, its v the caller's val
                        while symmetric (then not owned), else vown (A's values by rows) */
    double *vown;
    const int *cp;   /* the caller's colptr, rowind and val (the Krylov operator when ref) */
    const int *ri;
    const double *cv;
    double *lu;      /* coarsest LU (column-major), or NULL: smoothed instead */
    int *piv;
    double complexity;
    long bytes;
    double *kw;      /* Krylov work */
    int kw_n;
};

void cm_saamg_defaults(cm_saamg_opts *o)
{
    o->theta = 0.02;
    o->lines = 1;
    o->coarse_max = 700;
    o->max_levels = 12;
    o->nu = 1;
    o->restart = 40;
}


static void csr_free(csr *a)
{
    free(a->rp); free(a->ci); free(a->v);
    memset(a, 0, sizeof *a);
}

static int csr_alloc(csr *a, int n, int m, long nnz)
{
    a->n = n;
    a->m = m;
    a->rp = calloc((size_t)n + 1, sizeof(long));
    a->ci = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(int)), (size_t)nnz * sizeof(int));
    a->v = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(double)), (size_t)nnz * sizeof(double));
    if (!a->rp || !a->ci || !a->v) { csr_free(a); CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory (%ld nonzeros)", nnz); }
    return CM_OK;
}

static void matvec(const csr *a, const double *x, double *y)
{
    for (int i = 0; i < a->n; i++) {
        double s = 0.0;
        for (long k = a->rp[i]; k < a->rp[i + 1]; k++) s += a->v[k] * x[a->ci[k]];
        y[i] = s;
    }
}

static double dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

/* Row groups: maximal runs of consecutive rows with the same column pattern (at most
 * SA_GMAX rows), found by comparing the patterns, never assumed. The rows of one node of
 * an assembled elasticity matrix (3 in 3D), of one aggregate's coarse unknowns (its rank,
 * <= 6) and of the products of such matrices come in such runs. gs[i]: first row of the
 * group holding row i. */
#define SA_GMAX 6

static int row_groups(const csr *A, int **gs_out)
{
    int *gs = malloc((size_t)(A->n > 0 ? A->n : 1) * sizeof(int));
    if (!gs) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    int g0 = 0;
    for (int i = 0; i < A->n; i++) {
        long l = A->rp[i + 1] - A->rp[i];
        if (i == 0 || i - g0 >= SA_GMAX || l != A->rp[g0 + 1] - A->rp[g0] ||
            memcmp(A->ci + A->rp[i], A->ci + A->rp[g0], (size_t)l * sizeof(int)) != 0)
            g0 = i;
        gs[i] = g0;
    }
    *gs_out = gs;
    return CM_OK;
}

/* Length of the column block of A's row pattern at position k (row i0) that is one row
 * group of B: column r starting B's group, followed by r + 1, ... in the pattern. */
static int col_block(const csr *A, long k, long kend, const int *bgs, int bn, int r)
{
    if (bgs[r] != r) return 1;
    int d = 1;
    while (r + d < bn && bgs[r + d] == r && k + d < kend && A->ci[k + d] == r + d) d++;
    return d;
}

/* acc[l][c] += sum_t a[c][t] B[r + t][j] over the pattern j of B's rows r .. r + d - 1 (one
 * group: the same pattern), l the local index of column j in the group's output row (marked
 * with the group's first row i0); returns the new count of local columns. Inlined with
 * constant g, d for the common shapes. */
static inline int block_row(const csr *B, int r, double a[SA_GMAX][SA_GMAX], int g, int d, int i0,
                            int *mark, int *loc, int *cols, double *acc, int nl)
{
    long qb = B->rp[r], ql = B->rp[r + 1] - qb;
    const double *bp[SA_GMAX];
    for (int t = 0; t < d; t++) bp[t] = B->v + B->rp[r + t];
    const int *bc = B->ci + qb;
    for (long o = 0; o < ql; o++) {
        int j = bc[o], l;
        if (mark[j] != i0) {
            mark[j] = i0; l = loc[j] = nl++; cols[l] = j;
            for (int c = 0; c < g; c++) acc[(size_t)l * SA_GMAX + c] = 0.0;
        } else l = loc[j];
        double bv[SA_GMAX];
        for (int t = 0; t < d; t++) bv[t] = bp[t][o];
        double *ac = acc + (size_t)l * SA_GMAX;
        for (int c = 0; c < g; c++) {
            double s = 0.0;
            for (int t = 0; t < d; t++) s += a[c][t] * bv[t];
            ac[c] += s;
        }
    }
    return nl;
}

/* a[c][t] = A's entry at offset off + t of row i0 + c (a g x d block of a row group). */
static inline void gather_block(const csr *A, int i0, int g, long off, int d, double a[SA_GMAX][SA_GMAX])
{
    for (int c = 0; c < g; c++)
        for (int t = 0; t < d; t++) a[c][t] = A->v[A->rp[i0 + c] + off + t];
}

/* C = A B (Gustavson), by row groups of A and column blocks that are row groups of B: the
 * index work (pattern walk, marks) is done once per group and block, the arithmetic is a
 * small dense block product (g x d by d x 1 per entry of B's pattern). A symbolic pass
 * (index work only: 1/(g d) of the scalar pass's) sizes C exactly, so no output is
 * reallocated (growing the output by halves moved and re-faulted it: a quarter of the
 * 40^3 set-up's time was the kernel clearing pages, measured with perf). Columns of a row
 * come in the order of first appearance (not sorted; nothing here needs them sorted). */
static int spgemm(const csr *A, const csr *B, csr *C)
{
    int n = A->n, m = B->m, rc = CM_OK;
    int *ag = NULL, *bg = NULL, *mark = malloc((size_t)(m > 0 ? m : 1) * sizeof(int));
    int *loc = malloc((size_t)(m > 0 ? m : 1) * sizeof(int)), *cols = malloc((size_t)(m > 0 ? m : 1) * sizeof(int));
    double *acc = malloc((size_t)(m > 0 ? m : 1) * SA_GMAX * sizeof(double));
    memset(C, 0, sizeof *C);
    if (!mark || !loc || !cols || !acc) goto nomem;
    if ((rc = row_groups(A, &ag)) != CM_OK || (rc = row_groups(B, &bg)) != CM_OK) goto out;
    C->n = n; C->m = m;
    C->rp = calloc((size_t)n + 1, sizeof(long));
    if (!C->rp) goto nomem;
    for (int j = 0; j < m; j++) mark[j] = -1;
    /* symbolic: the pattern of each group */
    for (int i0 = 0; i0 < n;) {
        int g = 1;
        while (i0 + g < n && ag[i0 + g] == i0) g++;
        long ks = A->rp[i0], ke = A->rp[i0 + 1];
        int nl = 0;
        for (long k = ks; k < ke;) {
            int r = A->ci[k], d = col_block(A, k, ke, bg, B->n, r);
            for (long q = B->rp[r]; q < B->rp[r + 1]; q++) {
                int j = B->ci[q];
                if (mark[j] != i0) { mark[j] = i0; nl++; }
            }
            k += d;
        }
        for (int c = 0; c < g; c++) C->rp[i0 + c + 1] = C->rp[i0 + c] + nl;
        i0 += g;
    }
    long nnz = C->rp[n];
    C->ci = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(int)), (size_t)nnz * sizeof(int));
    C->v = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(double)), (size_t)nnz * sizeof(double));
    if (!C->ci || !C->v) goto nomem;
    for (int j = 0; j < m; j++) mark[j] = -1;
    /* numeric */
    for (int i0 = 0; i0 < n;) {
        int g = 1;
        while (i0 + g < n && ag[i0 + g] == i0) g++;
        long ks = A->rp[i0], ke = A->rp[i0 + 1];
        int nl = 0;
        for (long k = ks; k < ke;) {
            int r = A->ci[k], d = col_block(A, k, ke, bg, B->n, r);
            double a[SA_GMAX][SA_GMAX];
            gather_block(A, i0, g, k - ks, d, a);
            switch (g * 8 + d) {   /* the common shapes with constant bounds (unrolled) */
            case 3 * 8 + 3: nl = block_row(B, r, a, 3, 3, i0, mark, loc, cols, acc, nl); break;
            case 6 * 8 + 3: nl = block_row(B, r, a, 6, 3, i0, mark, loc, cols, acc, nl); break;
            case 6 * 8 + 6: nl = block_row(B, r, a, 6, 6, i0, mark, loc, cols, acc, nl); break;
            case 3 * 8 + 6: nl = block_row(B, r, a, 3, 6, i0, mark, loc, cols, acc, nl); break;
            default: nl = block_row(B, r, a, g, d, i0, mark, loc, cols, acc, nl); break;
            }
            k += d;
        }
        for (int c = 0; c < g; c++) {
            long p = C->rp[i0 + c];
            for (int l = 0; l < nl; l++) { C->ci[p + l] = cols[l]; C->v[p + l] = acc[(size_t)l * SA_GMAX + c]; }
        }
        i0 += g;
    }
    goto out;
nomem:
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory in a sparse product (%d rows)", n);
    csr_free(C);
out:
    free(ag); free(bg); free(mark); free(loc); free(cols); free(acc);
    return rc;
}

/* A_c = P^T A P in one pass over the fine rows, without A P or P^T (at 40^3 hexahedra
 * those were 14.1 and 5.3 million entries, 0.23 GB of the run's 0.93 GB peak, freshly
 * faulted; common/hugepage.h says why fresh pages cost here). The coarse unknowns are
 * grouped by aggregate (cagg[K], consecutive per aggregate: tentative's numbering), so
 * A_c is stored while it is summed as dense blocks, one per pair of aggregates (aK, aJ)
 * (rank(aK) x rank(aJ)), found in a hash table. For each row group of A (rows with one
 * pattern: a node's), the rows of A P are formed as in spgemm (block_row), scattered into
 * dense per-aggregate columns, and every run of rows of the group with one P pattern adds
 * P_i^T (A P)_i block by block: the same products as P^T (A P), summed in another order
 * (so A_c agrees to round-off). The pattern is the union of the blocks met, the same as
 * the two products' (both count every pair (K, J) with P_iK (A P)_iJ formed); columns
 * come sorted within each row. */
typedef struct {
    long nb, cap, hs, pool_n, pool_cap;
    long *key;       /* per table slot: aK * na + aJ, or -1 */
    long *slot_b;    /* per table slot: its block */
    int *bk, *bj;    /* per block: aggregates */
    long *boff;      /* per block: offset in pool (rank(aK) x rank(aJ), row-major) */
    double *pool;
} gblocks;

static void gblocks_free(gblocks *t)
{
    free(t->key); free(t->slot_b); free(t->bk); free(t->bj); free(t->boff); free(t->pool);
    memset(t, 0, sizeof *t);
}

static int gblocks_rehash(gblocks *t, long hs)
{
    long *key = malloc((size_t)hs * sizeof(long)), *sb = malloc((size_t)hs * sizeof(long));
    if (!key || !sb) { free(key); free(sb); return CM_ERR_NOMEM; }
    for (long s = 0; s < hs; s++) key[s] = -1;
    for (long s = 0; s < t->hs; s++) {
        if (t->key[s] < 0) continue;
        unsigned long long h = (unsigned long long)t->key[s] * 0x9e3779b97f4a7c15ULL;
        long q = (long)(h >> 20) & (hs - 1);
        while (key[q] >= 0) q = (q + 1) & (hs - 1);
        key[q] = t->key[s]; sb[q] = t->slot_b[s];
    }
    free(t->key); free(t->slot_b);
    t->key = key; t->slot_b = sb; t->hs = hs;
    return CM_OK;
}

/* The block (aK, aJ) (created, zeroed, when new); NULL when out of memory. */
static double *gblocks_get(gblocks *t, int na, int aK, int aJ, const int *rank)
{
    long k = (long)aK * na + aJ;
    unsigned long long h = (unsigned long long)k * 0x9e3779b97f4a7c15ULL;
    long q = (long)(h >> 20) & (t->hs - 1);
    while (t->key[q] >= 0) {
        if (t->key[q] == k) return t->pool + t->boff[t->slot_b[q]];
        q = (q + 1) & (t->hs - 1);
    }
    long sz = (long)rank[aK] * rank[aJ];
    if (t->nb == t->cap) {
        long nc = t->cap ? 2 * t->cap : 1024;
        int *b1 = realloc(t->bk, (size_t)nc * sizeof(int));
        if (b1) t->bk = b1;
        int *b2 = realloc(t->bj, (size_t)nc * sizeof(int));
        if (b2) t->bj = b2;
        long *b3 = realloc(t->boff, (size_t)nc * sizeof(long));
        if (b3) t->boff = b3;
        if (!b1 || !b2 || !b3) return NULL;
        t->cap = nc;
    }
    if (t->pool_n + sz > t->pool_cap) {
        long nc = t->pool_cap ? 2 * t->pool_cap : 36L * 1024;
        while (nc < t->pool_n + sz) nc *= 2;
        double *p = realloc(t->pool, (size_t)nc * sizeof(double));
        if (!p) return NULL;
        t->pool = p; t->pool_cap = nc;
    }
    long b = t->nb++;
    t->bk[b] = aK; t->bj[b] = aJ; t->boff[b] = t->pool_n;
    memset(t->pool + t->pool_n, 0, (size_t)sz * sizeof(double));
    t->pool_n += sz;
    t->key[q] = k; t->slot_b[q] = b;
    if (2 * t->nb > t->hs && gblocks_rehash(t, 2 * t->hs) != CM_OK) return NULL;
    return t->pool + t->boff[b];
}

/* blk (rK x rJ) += pk^T pj over h rows (pk, pj: SA_GMAX values per coarse unknown);
 * inlined with constant shapes for the common ones. */
static inline void blk_add(double *blk, const double *pk, const double *pj, int rK, int rJ, int h)
{
    if (h == 3) {   /* written out, as ap_run */
        for (int kk = 0; kk < rK; kk++) {
            double p0 = pk[kk * SA_GMAX], p1 = pk[kk * SA_GMAX + 1], p2 = pk[kk * SA_GMAX + 2];
            double *bk = blk + kk * rJ;
            for (int jj = 0; jj < rJ; jj++) {
                const double *q = pj + jj * SA_GMAX;
                bk[jj] += p0 * q[0] + p1 * q[1] + p2 * q[2];
            }
        }
        return;
    }
    for (int kk = 0; kk < rK; kk++)
        for (int jj = 0; jj < rJ; jj++) {
            double s = 0.0;
            for (int c = 0; c < h; c++) s += pk[kk * SA_GMAX + c] * pj[jj * SA_GMAX + c];
            blk[kk * rJ + jj] += s;
        }
}

/* dst[o][c] += sum_t a[c][t] pv[t * pstr + o] for o < len (a run of one aggregate's
 * columns in P's rows r .. r + d - 1, stride pstr between the rows); inlined with constant
 * shapes for the common one (a node's 3 rows, 6 modes). */
static inline void ap_run(double *dst, double a[SA_GMAX][SA_GMAX], const double *pv, long pstr, int len, int g, int d)
{
    if (g == 3 && d == 3) {   /* written out: the compiler left the constant loops rolled */
        const double a00 = a[0][0], a01 = a[0][1], a02 = a[0][2], a10 = a[1][0], a11 = a[1][1], a12 = a[1][2];
        const double a20 = a[2][0], a21 = a[2][1], a22 = a[2][2];
        for (int o = 0; o < len; o++) {
            double b0 = pv[o], b1 = pv[pstr + o], b2 = pv[2 * pstr + o];
            double *q = dst + o * SA_GMAX;
            q[0] += a00 * b0 + a01 * b1 + a02 * b2;
            q[1] += a10 * b0 + a11 * b1 + a12 * b2;
            q[2] += a20 * b0 + a21 * b1 + a22 * b2;
        }
        return;
    }
    for (int o = 0; o < len; o++) {
        double bv[SA_GMAX];
        for (int t = 0; t < d; t++) bv[t] = pv[t * pstr + o];
        for (int c = 0; c < g; c++) {
            double sum = 0.0;
            for (int t = 0; t < d; t++) sum += a[c][t] * bv[t];
            dst[o * SA_GMAX + c] += sum;
        }
    }
}

static int galerkin(const csr *A, const csr *P, const int *cagg, int na, csr *C)
{
    int n = A->n, nc = P->m, rc = CM_OK;
    int *ag = NULL, *bg = NULL, *afirst = NULL, *rank = NULL, apcap = 64;
    int *amark = NULL, *aloc = NULL, *alist = NULL, *kmark = NULL, *kloc = NULL, *klist = NULL;
    long *border = NULL, *bptr = NULL;
    double *apd = NULL, *pd = NULL;
    gblocks t;
    memset(&t, 0, sizeof t);
    memset(C, 0, sizeof *C);
    int a1 = na > 0 ? na : 1;
    apd = malloc((size_t)apcap * SA_MAX_MODES * SA_GMAX * sizeof(double));
    afirst = malloc((size_t)a1 * sizeof(int)); rank = calloc((size_t)a1, sizeof(int));
    amark = malloc((size_t)a1 * sizeof(int)); aloc = malloc((size_t)a1 * sizeof(int)); alist = malloc((size_t)a1 * sizeof(int));
    kmark = malloc((size_t)a1 * sizeof(int)); kloc = malloc((size_t)a1 * sizeof(int)); klist = malloc((size_t)a1 * sizeof(int));
    if (!apd || !afirst || !rank || !amark || !aloc || !alist || !kmark || !kloc || !klist) goto nomem;
    if ((rc = row_groups(A, &ag)) != CM_OK || (rc = row_groups(P, &bg)) != CM_OK) goto out;
    for (int a = 0; a < na; a++) { afirst[a] = -1; amark[a] = kmark[a] = -1; }
    for (int K = 0; K < nc; K++) {
        int a = cagg[K];
        if (afirst[a] < 0) afirst[a] = K;
        if (K != afirst[a] + rank[a]) {   /* not consecutive: tentative's numbering broken */
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "saamg: coarse unknowns of aggregate %d not consecutive", a);
            goto out;
        }
        rank[a]++;
    }
    /* sized for ~32 coupled aggregates an aggregate (25 on the 40^3 oedometer's first coarse
     * level) of at most SA_MAX_MODES^2 values a block: growing the pool by doubling from a
     * small start copied it and faulted its pages twice (a tenth of the run's page faults,
     * perf); the untouched tail of an overestimate costs no page */
    long hs = 1024;
    while (hs < 64L * na) hs <<= 1;
    t.hs = 0;
    if (gblocks_rehash(&t, hs) != CM_OK) goto nomem;
    t.pool_cap = 32L * SA_MAX_MODES * SA_MAX_MODES * a1;
    t.pool = cm_hugepage_advise(malloc((size_t)t.pool_cap * sizeof(double)), (size_t)t.pool_cap * sizeof(double));
    t.cap = 32L * a1;
    t.bk = malloc((size_t)t.cap * sizeof(int)); t.bj = malloc((size_t)t.cap * sizeof(int));
    t.boff = malloc((size_t)t.cap * sizeof(long));
    if (!t.pool || !t.bk || !t.bj || !t.boff) goto nomem;
    for (int i0 = 0; i0 < n;) {
        int g = 1;
        while (i0 + g < n && ag[i0 + g] == i0) g++;
        /* rows i0 .. i0 + g of A P straight into dense per-aggregate columns,
         * apd[(la * SA_MAX_MODES + jj) * SA_GMAX + c], by column blocks of A that are row
         * groups of P (as spgemm) and runs of P's columns that are consecutive unknowns of
         * one aggregate (tentative's numbering: the index work once a run) */
        long ks = A->rp[i0], ke = A->rp[i0 + 1];
        int nla = 0;
        for (long k = ks; k < ke;) {
            int r = A->ci[k], d = col_block(A, k, ke, bg, P->n, r);
            double a[SA_GMAX][SA_GMAX];
            gather_block(A, i0, g, k - ks, d, a);
            long qb = P->rp[r], ql = P->rp[r + 1] - qb;
            const int *pc = P->ci + qb;
            for (long q = 0; q < ql;) {
                int K = pc[q], aJ = cagg[K];
                if (amark[aJ] != i0) {
                    if (nla == apcap) {
                        int nc2 = 2 * apcap;
                        double *ap2 = realloc(apd, (size_t)nc2 * SA_MAX_MODES * SA_GMAX * sizeof(double));
                        if (!ap2) goto nomem;
                        apd = ap2; apcap = nc2;
                    }
                    amark[aJ] = i0; aloc[aJ] = nla; alist[nla] = aJ;
                    memset(apd + (size_t)nla * SA_MAX_MODES * SA_GMAX, 0, SA_MAX_MODES * SA_GMAX * sizeof(double));
                    nla++;
                }
                long q1 = q + 1;
                while (q1 < ql && pc[q1] == pc[q1 - 1] + 1 && cagg[pc[q1]] == aJ) q1++;
                double *dst = apd + ((size_t)aloc[aJ] * SA_MAX_MODES + (K - afirst[aJ])) * SA_GMAX;
                const double *pv = P->v + qb + q;
                long pstr = P->rp[r + 1] - P->rp[r];   /* the group's rows: one pattern, one length */
                if (g == 3 && d == 3 && q1 - q == 6) ap_run(dst, a, pv, pstr, 6, 3, 3);
                else ap_run(dst, a, pv, pstr, (int)(q1 - q), g, d);
                q = q1;
            }
            k += d;
        }
        /* runs of rows with one P pattern: P_i^T (A P)_i block by block */
        for (int c0 = 0; c0 < g;) {
            int i = i0 + c0, c1 = c0 + 1;
            long pl = P->rp[i + 1] - P->rp[i];
            while (c1 < g && P->rp[i0 + c1 + 1] - P->rp[i0 + c1] == pl &&
                   memcmp(P->ci + P->rp[i0 + c1], P->ci + P->rp[i], (size_t)pl * sizeof(int)) == 0) c1++;
            int h = c1 - c0, nka = 0;
            for (long q = 0; q < pl; q++) {
                int aK = cagg[P->ci[P->rp[i] + q]];
                if (kmark[aK] != i) { kmark[aK] = i; kloc[aK] = nka; klist[nka++] = aK; }
            }
            double *pd2 = realloc(pd, (size_t)(nka > 0 ? nka : 1) * SA_MAX_MODES * SA_GMAX * sizeof(double));
            if (!pd2) goto nomem;
            pd = pd2;
            memset(pd, 0, (size_t)nka * SA_MAX_MODES * SA_GMAX * sizeof(double));
            for (long q = 0; q < pl; q++) {
                int K = P->ci[P->rp[i] + q], aK = cagg[K];
                for (int c = 0; c < h; c++)
                    pd[((size_t)kloc[aK] * SA_MAX_MODES + K - afirst[aK]) * SA_GMAX + c] = P->v[P->rp[i0 + c0 + c] + q];
            }
            for (int ka = 0; ka < nka; ka++) {
                int aK = klist[ka], rK = rank[aK];
                const double *pk = pd + (size_t)ka * SA_MAX_MODES * SA_GMAX;
                for (int la = 0; la < nla; la++) {
                    int aJ = alist[la], rJ = rank[aJ];
                    double *blk = gblocks_get(&t, na, aK, aJ, rank);
                    if (!blk) goto nomem;
                    const double *pj = apd + (size_t)la * SA_MAX_MODES * SA_GMAX + c0;
                    if (h == 3 && rK == 6 && rJ == 6) blk_add(blk, pk, pj, 6, 6, 3);   /* a node's rows, full rank */
                    else if (h == 3) blk_add(blk, pk, pj, rK, rJ, 3);
                    else blk_add(blk, pk, pj, rK, rJ, h);
                }
            }
            c0 = c1;
        }
        i0 += g;
    }
    /* blocks by block row, each row's by aJ (sorted columns), into CSR */
    bptr = calloc((size_t)na + 1, sizeof(long));
    border = malloc((size_t)(t.nb > 0 ? t.nb : 1) * sizeof(long));
    if (!bptr || !border) goto nomem;
    for (long b = 0; b < t.nb; b++) bptr[t.bk[b] + 1]++;
    for (int a = 0; a < na; a++) bptr[a + 1] += bptr[a];
    {
        long *next = malloc((size_t)a1 * sizeof(long));
        if (!next) goto nomem;
        memcpy(next, bptr, (size_t)na * sizeof(long));
        for (long b = 0; b < t.nb; b++) border[next[t.bk[b]]++] = b;
        free(next);
    }
    long nnz = 0;
    for (int a = 0; a < na; a++) {
        long *bl = border + bptr[a];
        int len = (int)(bptr[a + 1] - bptr[a]), w = 0;
        for (int x = 1; x < len; x++) {   /* insertion sort by aJ (about 100 blocks a row) */
            long v = bl[x];
            int y = x;
            while (y > 0 && t.bj[bl[y - 1]] > t.bj[v]) { bl[y] = bl[y - 1]; y--; }
            bl[y] = v;
        }
        for (int x = 0; x < len; x++) w += rank[t.bj[bl[x]]];
        nnz += (long)w * rank[a];
    }
    if ((rc = csr_alloc(C, nc, nc, nnz)) != CM_OK) goto out;
    long p = 0;
    for (int a = 0; a < na; a++)
        for (int kk = 0; kk < rank[a]; kk++) {
            int K = afirst[a] + kk;
            for (long x = bptr[a]; x < bptr[a + 1]; x++) {
                long b = border[x];
                int aJ = t.bj[b], rJ = rank[aJ];
                const double *blk = t.pool + t.boff[b] + (long)kk * rJ;
                for (int jj = 0; jj < rJ; jj++) { C->ci[p] = afirst[aJ] + jj; C->v[p] = blk[jj]; p++; }
            }
            C->rp[K + 1] = p;
        }
    goto out;
nomem:
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory in the Galerkin product (%d rows)", n);
    csr_free(C);
out:
    gblocks_free(&t);
    free(ag); free(bg); free(afirst); free(rank);
    free(amark); free(aloc); free(alist); free(kmark); free(kloc); free(klist);
    free(border); free(bptr); free(apd); free(pd);
    return rc;
}

static long csr_bytes(const csr *a)
{
    return a->n ? (long)(a->n + 1) * 8 + a->rp[a->n] * 12 : 0;
}

/* ---------------------------------------------------------------------------------- */
/* near-null space                                                                     */

void cm_saamg_modes(int n, const int *node, const int *comp, int nnode, int dim, int rotations,
                    const double *xyz, double *B, int *nm)
{
    if (!node) {
        *nm = 1;
        for (int i = 0; i < n; i++) B[i] = 1.0;
        return;
    }
    int k = dim == 3 ? (rotations ? 6 : 3) : (rotations ? 3 : 2);
    *nm = k;
    /* centre and scale (conditioning only: the span is unchanged) */
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int p = 0; p < nnode; p++)
        for (int d = 0; d < dim; d++) { lo[d] = fmin(lo[d], xyz[dim * p + d]); hi[d] = fmax(hi[d], xyz[dim * p + d]); }
    double c[3] = {0, 0, 0}, ext = 0.0;
    for (int d = 0; d < dim; d++) { c[d] = 0.5 * (lo[d] + hi[d]); ext = fmax(ext, hi[d] - lo[d]); }
    double s = ext > 0 ? 1.0 / ext : 1.0;
    for (int i = 0; i < n; i++) {
        double *b = B + (size_t)i * k;
        for (int q = 0; q < k; q++) b[q] = 0.0;
        int cc = comp[i];
        if (cc < 0 || cc >= dim) continue;
        b[cc] = 1.0;
        if (!rotations || node[i] < 0 || node[i] >= nnode) continue;
        double X[3] = {0, 0, 0};
        for (int d = 0; d < dim; d++) X[d] = (xyz[dim * node[i] + d] - c[d]) * s;
        if (dim == 2) {
            b[2] = cc == 0 ? -X[1] : X[0];          /* in-plane rotation (-x1, x0) */
        } else {
            /* rotations about z (-y, x, 0), x (0, -z, y), y (z, 0, -x) */
            b[3] = cc == 0 ? -X[1] : cc == 1 ? X[0] : 0.0;
            b[4] = cc == 0 ? 0.0 : cc == 1 ? -X[2] : X[1];
            b[5] = cc == 0 ? X[2] : cc == 1 ? 0.0 : -X[0];
        }
    }
}

/* ---------------------------------------------------------------------------------- */
/* aggregation                                                                         */

/* Node structure of a level: nn nodes, the unknowns of node I are nd[nptr[I] .. nptr[I+1]),
 * dnode[i] the node of unknown i. */
typedef struct {
    int nn;
    int *nptr, *nd, *dnode;
    double *x;          /* SA_XD coordinates per node (the centroid of an aggregate's), or NULL */
    unsigned char *hx;  /* node I has coordinates (a platen's pseudo-node has none) */
} nodes;

#define SA_XD 3

static void nodes_free(nodes *g)
{
    free(g->nptr); free(g->nd); free(g->dnode); free(g->x); free(g->hx);
    memset(g, 0, sizeof *g);
}

static int nodes_build(nodes *g, int n, const int *dnode, int nn)
{
    g->nn = nn;
    g->nptr = calloc((size_t)nn + 1, sizeof(int));
    g->nd = malloc((size_t)(n > 0 ? n : 1) * sizeof(int));
    g->dnode = malloc((size_t)(n > 0 ? n : 1) * sizeof(int));
    if (!g->nptr || !g->nd || !g->dnode) { nodes_free(g); CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory"); }
    memcpy(g->dnode, dnode, (size_t)n * sizeof(int));
    for (int i = 0; i < n; i++) g->nptr[dnode[i] + 1]++;
    for (int I = 0; I < nn; I++) g->nptr[I + 1] += g->nptr[I];
    int *next = malloc((size_t)(nn > 0 ? nn : 1) * sizeof(int));
    if (!next) { nodes_free(g); CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory"); }
    memcpy(next, g->nptr, (size_t)nn * sizeof(int));
    for (int i = 0; i < n; i++) g->nd[next[dnode[i]]++] = i;
    free(next);
    return CM_OK;
}

/* Squared distance of nodes I and J, or 0 when either has no coordinates. */
static double node_d2(const nodes *g, int I, int J)
{
    if (!g->x || !g->hx[I] || !g->hx[J]) return 0.0;
    double s = 0.0;
    for (int d = 0; d < SA_XD; d++) { double t = g->x[SA_XD * I + d] - g->x[SA_XD * J + d]; s += t * t; }
    return s;
}

/* ---------------------------------------------------------------------------------- */
/* line smoother                                                                       */

static void lines_free(lines *ln)
{
    free(ln->ptr); free(ln->u); free(ln->bw); free(ln->piv); free(ln->pos); free(ln->boff);
    free(ln->ab); free(ln->rhs); free(ln->in);
    memset(ln, 0, sizeof *ln);
}

/* Band LU of every line from the level's current values; a singular line (or no memory)
 * drops the lines: point Gauss-Seidel, still a convergent smoother. */
static void lines_factor(level *L)
{
    lines *ln = &L->ln;
    const csr *A = &L->A;
    for (int t = 0; t < ln->nb; t++) {
        int m = ln->ptr[t + 1] - ln->ptr[t], bw = ln->bw[t], ld = 3 * bw + 1;
        double *ab = ln->ab + ln->boff[t];
        memset(ab, 0, sizeof(double) * (size_t)ld * m);
        for (int q = 0; q < m; q++) {
            int i = ln->u[ln->ptr[t] + q];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++) {
                int j = A->ci[k], pj = ln->pos[j] - ln->ptr[t];
                if (ln->pos[j] < 0 || pj < 0 || pj >= m) continue;
                ab[(size_t)pj * ld + 2 * bw + q - pj] = A->v[k];
            }
        }
        if (LAPACKE_dgbtrf(LAPACK_COL_MAJOR, m, m, bw, bw, ab, ld, ln->piv + ln->ptr[t]) != 0) {
            lines_free(ln);
            return;
        }
    }
}

/* Lines of the level: chains of nodes whose two largest weights of the distance Laplacian
 * (1 / |x_I - x_J|^2 over the matrix graph) are each >= SA_LINE_RATIO x the third (a
 * chain's end: its largest >= SA_LINE_RATIO x the second), links kept when mutual: the
 * thin direction of a layered mesh's flat cells (50 x 50 x 2 m: 625; a coarse level's
 * centroids 150 x 150 x 6 m likewise), none on a mesh of cubes (1) or of 1 x 1 x 0.7 cells
 * (2). A ratio of 4 is an aspect of 2. Needs the nodes' coordinates. */
#define SA_LINE_RATIO 4.0
#define SA_LINE_BW_MAX 40

static int lines_build(level *L, const nodes *g)
{
    lines *ln = &L->ln;
    memset(ln, 0, sizeof *ln);
    if (!g->x) return CM_OK;
    const csr *A = &L->A;
    int nn = g->nn, n = A->n, rc = CM_OK;
    int *mark = malloc(sizeof(int) * (size_t)(nn > 0 ? nn : 1)), *nb = malloc(sizeof(int) * 2 * (size_t)(nn > 0 ? nn : 1));
    int *ord = malloc(sizeof(int) * (size_t)(nn > 0 ? nn : 1)), *seen = calloc((size_t)(nn > 0 ? nn : 1), sizeof(int));
    int *lptr = malloc(sizeof(int) * ((size_t)nn + 2));
    if (!mark || !nb || !ord || !seen || !lptr) goto nomem;
    for (int I = 0; I < nn; I++) mark[I] = -1;
    /* the two largest weights of each node, kept when they dominate (above) */
    for (int I = 0; I < nn; I++) {
        nb[2 * I] = nb[2 * I + 1] = -1;
        if (!g->hx[I] || g->nptr[I] == g->nptr[I + 1]) continue;
        double w1 = 0.0, w2 = 0.0, w3 = 0.0;
        int j1 = -1, j2 = -1;
        for (int q = g->nptr[I]; q < g->nptr[I + 1]; q++) {
            int i = g->nd[q];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++) {
                int J = g->dnode[A->ci[k]];
                if (J == I || mark[J] == I) continue;
                mark[J] = I;
                double d2 = node_d2(g, I, J);
                if (!(d2 > 0)) continue;
                double w = 1.0 / d2;
                if (w > w1) { w3 = w2; w2 = w1; j2 = j1; w1 = w; j1 = J; }
                else if (w > w2) { w3 = w2; w2 = w; j2 = J; }
                else if (w > w3) w3 = w;
            }
        }
        if (j2 >= 0 && w2 >= SA_LINE_RATIO * w3) { nb[2 * I] = j1; nb[2 * I + 1] = j2; }   /* inside a line */
        else if (j1 >= 0 && w1 >= SA_LINE_RATIO * w2) nb[2 * I] = j1;                       /* its end */
    }
    /* mutual links only (a chain: every node has at most two) */
    for (int I = 0; I < nn; I++)
        for (int c = 0; c < 2; c++) {
            int J = nb[2 * I + c];
            if (J >= 0 && nb[2 * J] != I && nb[2 * J + 1] != I) nb[2 * I + c] = -1;
        }
    /* walk the chains from their ends (a closed loop of links is left to point smoothing) */
    int nl = 0, no = 0;
    lptr[0] = 0;
    for (int I0 = 0; I0 < nn; I0++) {
        int deg = (nb[2 * I0] >= 0) + (nb[2 * I0 + 1] >= 0);
        if (seen[I0] || deg != 1) continue;
        int prev = -1, I = I0, len = 0;
        while (I >= 0 && !seen[I]) {
            seen[I] = 1;
            ord[no + len++] = I;
            int nx = nb[2 * I] >= 0 && nb[2 * I] != prev ? nb[2 * I] : nb[2 * I + 1] != prev ? nb[2 * I + 1] : -1;
            prev = I;
            I = nx;
        }
        if (len >= 2) { no += len; lptr[++nl] = no; }
    }
    if (nl == 0) goto out;
    /* unknowns in chain order, band widths */
    ln->ptr = malloc(sizeof(int) * ((size_t)nl + 1));
    ln->u = malloc(sizeof(int) * (size_t)(n > 0 ? n : 1));
    ln->bw = malloc(sizeof(int) * (size_t)nl);
    ln->boff = malloc(sizeof(long) * ((size_t)nl + 1));
    ln->pos = malloc(sizeof(int) * (size_t)(n > 0 ? n : 1));
    ln->in = calloc((size_t)(n > 0 ? n : 1), 1);
    if (!ln->ptr || !ln->u || !ln->bw || !ln->boff || !ln->pos || !ln->in) goto nomem;
    for (int i = 0; i < n; i++) ln->pos[i] = -1;
    int nu = 0, nk = 0, mmax = 1;
    ln->ptr[0] = 0;
    ln->boff[0] = 0;
    for (int t = 0; t < nl; t++) {
        int u0 = nu;
        for (int q = lptr[t]; q < lptr[t + 1]; q++)
            for (int r = g->nptr[ord[q]]; r < g->nptr[ord[q] + 1]; r++) { ln->pos[g->nd[r]] = nu; ln->u[nu++] = g->nd[r]; }
        int bw = 0;
        for (int q = u0; q < nu; q++) {
            int i = ln->u[q];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++) {
                int pj = ln->pos[A->ci[k]];
                if (pj >= u0 && abs(pj - q) > bw) bw = abs(pj - q);
            }
        }
        if (bw > SA_LINE_BW_MAX || nu - u0 < 2) {   /* not a thin chain after all: points */
            for (int q = u0; q < nu; q++) ln->pos[ln->u[q]] = -1;
            nu = u0;
            continue;
        }
        for (int q = u0; q < nu; q++) ln->in[ln->u[q]] = 1;
        ln->bw[nk] = bw;
        ln->boff[nk + 1] = ln->boff[nk] + (long)(3 * bw + 1) * (nu - u0);
        if (nu - u0 > mmax) mmax = nu - u0;
        ln->ptr[++nk] = nu;
    }
    ln->nb = nk;
    if (nk == 0) { lines_free(ln); goto out; }
    ln->ab = malloc(sizeof(double) * (size_t)ln->boff[nk]);
    ln->piv = malloc(sizeof(int) * (size_t)(nu > 0 ? nu : 1));
    ln->rhs = malloc(sizeof(double) * (size_t)mmax);
    if (!ln->ab || !ln->piv || !ln->rhs) goto nomem;
    lines_factor(L);
    goto out;
nomem:
    lines_free(ln);
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory (line smoother)");
out:
    free(mark); free(nb); free(ord); free(seen); free(lptr);
    return rc;
}

static long lines_bytes(const lines *ln)
{
    return ln->nb ? ln->boff[ln->nb] * 8 + (long)ln->ptr[ln->nb] * 12 + (long)ln->nb * 16 : 0;
}

/* agg[I] = aggregate of node I (every node gets one); returns the count in *nagg. */
static int aggregate(const csr *A, const nodes *g, double theta, int *agg, int *nagg)
{
    int nn = g->nn;
    double *dn = calloc((size_t)nn, sizeof(double)), *acc = calloc((size_t)nn, sizeof(double));
    int *mark = malloc((size_t)nn * sizeof(int)), *list = malloc((size_t)nn * sizeof(int));
    long *sp = calloc((size_t)nn + 1, sizeof(long));
    int *sj = NULL, *a1 = NULL;
    double *sw = NULL;
    long cap = 0, ns = 0;
    int rc = CM_OK;
    if (!dn || !acc || !mark || !list || !sp) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory"); goto out; }
    for (int I = 0; I < nn; I++) mark[I] = -1;
    /* diagonal block norms */
    for (int I = 0; I < nn; I++)
        for (int q = g->nptr[I]; q < g->nptr[I + 1]; q++) {
            int i = g->nd[q];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++)
                if (g->dnode[A->ci[k]] == I) dn[I] += A->v[k] * A->v[k];
        }
    for (int I = 0; I < nn; I++) dn[I] = sqrt(dn[I]);
    /* strong node graph */
    for (int I = 0; I < nn; I++) {
        int nl = 0;
        for (int q = g->nptr[I]; q < g->nptr[I + 1]; q++) {
            int i = g->nd[q];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++) {
                int J = g->dnode[A->ci[k]];
                if (J == I) continue;
                if (mark[J] != I) { mark[J] = I; acc[J] = 0.0; list[nl++] = J; }
                acc[J] += A->v[k] * A->v[k];
            }
        }
        if (ns + nl > cap) {
            long nc = cap ? 2 * cap : 32L * nn + 64;
            while (nc < ns + nl) nc *= 2;
            /* huge pages: the strong graph of the finest level is 26 MB at 40^3 */
            int *t1 = cm_hugepage_advise(realloc(sj, (size_t)nc * sizeof(int)), (size_t)nc * sizeof(int));
            if (t1) sj = t1;
            double *t2 = cm_hugepage_advise(realloc(sw, (size_t)nc * sizeof(double)), (size_t)nc * sizeof(double));
            if (t2) sw = t2;
            if (!t1 || !t2) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory"); goto out; }
            cap = nc;
        }
        for (int t = 0; t < nl; t++) {
            int J = list[t];
            double a = sqrt(acc[J]);
            if (a > 0 && a >= theta * sqrt(dn[I] * dn[J])) { sj[ns] = J; sw[ns] = a / sqrt(dn[I] * dn[J]); ns++; }
        }
        sp[I + 1] = ns;
    }
    a1 = malloc((size_t)nn * sizeof(int));
    if (!a1) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory"); goto out; }
    for (int I = 0; I < nn; I++) agg[I] = -1;
    int na = 0;
    /* pass 1: a node whose strong neighbours are all free roots an aggregate */
    for (int I = 0; I < nn; I++) {
        if (agg[I] >= 0 || sp[I + 1] == sp[I]) continue;
        int ok = 1;
        for (long k = sp[I]; k < sp[I + 1] && ok; k++) if (agg[sj[k]] >= 0) ok = 0;
        if (!ok) continue;
        agg[I] = na;
        for (long k = sp[I]; k < sp[I + 1]; k++) agg[sj[k]] = na;
        na++;
    }
    /* pass 2: the rest joins the strongest neighbouring aggregate of pass 1 */
    memcpy(a1, agg, (size_t)nn * sizeof(int));
    for (int I = 0; I < nn; I++) {
        if (agg[I] >= 0) continue;
        double best = -1.0;
        for (long k = sp[I]; k < sp[I + 1]; k++)
            if (a1[sj[k]] >= 0 && sw[k] > best) { best = sw[k]; agg[I] = a1[sj[k]]; }
    }
    /* pass 3: leftovers with their free strong neighbours (or alone) */
    for (int I = 0; I < nn; I++) {
        if (agg[I] >= 0) continue;
        agg[I] = na;
        for (long k = sp[I]; k < sp[I + 1]; k++) if (agg[sj[k]] < 0) agg[sj[k]] = na;
        na++;
    }
    *nagg = na;
out:
    free(dn); free(acc); free(mark); free(list); free(sp); free(sj); free(sw); free(a1);
    return rc;
}

/* Tentative prolongator from the aggregates and B (n x nm): Pt (n x nc), coarse B (nc x nm)
 * and the coarse unknowns' node (= aggregate) map. */
static int tentative(const nodes *g, const int *agg, int na, const double *B, int nm, csr *Pt,
                     double **Bc_out, int **cnode_out, int *nc_out)
{
    int nn = g->nn, n = g->nptr[nn];
    int *aptr = calloc((size_t)na + 1, sizeof(int)), *anode = malloc((size_t)(nn > 0 ? nn : 1) * sizeof(int));
    int *rank = calloc((size_t)na + 1, sizeof(int)), *cbase = calloc((size_t)na + 1, sizeof(int));
    int *drow = malloc((size_t)(n > 0 ? n : 1) * sizeof(int));    /* local row of each unknown */
    int *dagg = malloc((size_t)(n > 0 ? n : 1) * sizeof(int));
    double *Q = NULL, *Bc = NULL;
    int *cnode = NULL;
    int rc = CM_OK;
    if (!aptr || !anode || !rank || !cbase || !drow || !dagg) goto nomem;
    for (int I = 0; I < nn; I++) aptr[agg[I] + 1]++;
    for (int a = 0; a < na; a++) aptr[a + 1] += aptr[a];
    {
        int *next = malloc((size_t)(na > 0 ? na : 1) * sizeof(int));
        if (!next) goto nomem;
        memcpy(next, aptr, (size_t)na * sizeof(int));
        for (int I = 0; I < nn; I++) anode[next[agg[I]]++] = I;
        free(next);
    }
    /* largest aggregate (unknowns) for the local QR buffer */
    int mmax = 1;
    for (int a = 0; a < na; a++) {
        int m = 0;
        for (int t = aptr[a]; t < aptr[a + 1]; t++) m += g->nptr[anode[t] + 1] - g->nptr[anode[t]];
        if (m > mmax) mmax = m;
    }
    /* Q of every aggregate is stored as the rows of Pt: at most nm entries an unknown */
    CM_TRY(csr_alloc(Pt, n, 0, (long)n * nm));
    Bc = malloc((size_t)na * nm * nm * sizeof(double) + 1);
    cnode = malloc((size_t)na * nm * sizeof(int) + 1);
    Q = malloc((size_t)mmax * nm * sizeof(double));
    if (!Bc || !cnode || !Q) { csr_free(Pt); goto nomem; }
    double *Qv = Pt->v; /* scratch layout: per unknown nm values, compacted below */
    int nc = 0;
    for (int a = 0; a < na; a++) {
        int m = 0;
        for (int t = aptr[a]; t < aptr[a + 1]; t++)
            for (int q = g->nptr[anode[t]]; q < g->nptr[anode[t] + 1]; q++) {
                int i = g->nd[q];
                drow[i] = m;
                dagg[i] = a;
                memcpy(Q + (size_t)m * nm, B + (size_t)i * nm, (size_t)nm * sizeof(double));
                m++;
            }
        /* modified Gram-Schmidt, twice, with dependent columns dropped: B_a = Q R */
        double R[SA_MAX_MODES * SA_MAX_MODES];
        int keep[SA_MAX_MODES], r = 0;
        memset(R, 0, sizeof R);
        for (int j = 0; j < nm; j++) {
            double n0 = 0.0;
            for (int i = 0; i < m; i++) n0 += Q[(size_t)i * nm + j] * Q[(size_t)i * nm + j];
            n0 = sqrt(n0);
            for (int pass = 0; pass < 2; pass++)
                for (int t = 0; t < r; t++) {
                    int qj = keep[t];
                    double s = 0.0;
                    for (int i = 0; i < m; i++) s += Q[(size_t)i * nm + qj] * Q[(size_t)i * nm + j];
                    for (int i = 0; i < m; i++) Q[(size_t)i * nm + j] -= s * Q[(size_t)i * nm + qj];
                    R[t * SA_MAX_MODES + j] += s;
                }
            double nj = 0.0;
            for (int i = 0; i < m; i++) nj += Q[(size_t)i * nm + j] * Q[(size_t)i * nm + j];
            nj = sqrt(nj);
            if (n0 > 0 && nj > SA_DROP * n0) {
                for (int i = 0; i < m; i++) Q[(size_t)i * nm + j] /= nj;
                R[r * SA_MAX_MODES + j] = nj;
                keep[r++] = j;
            }
        }
        rank[a] = r;
        cbase[a] = nc;
        for (int t = 0; t < r; t++) {
            cnode[nc + t] = a;
            for (int j = 0; j < nm; j++) Bc[(size_t)(nc + t) * nm + j] = R[t * SA_MAX_MODES + j];
        }
        /* the aggregate's rows of Q into the scratch rows */
        for (int t = aptr[a]; t < aptr[a + 1]; t++)
            for (int q = g->nptr[anode[t]]; q < g->nptr[anode[t] + 1]; q++) {
                int i = g->nd[q];
                for (int c = 0; c < r; c++) Qv[(size_t)i * nm + c] = Q[(size_t)drow[i] * nm + keep[c]];
            }
        nc += r;
    }
    /* compact into CSR: row i has rank(agg(i)) entries */
    Pt->m = nc;
    Pt->rp[0] = 0;
    for (int i = 0; i < n; i++) Pt->rp[i + 1] = Pt->rp[i] + rank[dagg[i]];
    long p = 0;
    for (int i = 0; i < n; i++) {
        int a = dagg[i];
        for (int c = 0; c < rank[a]; c++) {
            Pt->v[p] = Qv[(size_t)i * nm + c];   /* p <= i * nm + c: the move is safe in place */
            Pt->ci[p] = cbase[a] + c;
            p++;
        }
    }
    *Bc_out = Bc;
    *cnode_out = cnode;
    *nc_out = nc;
    Bc = NULL; cnode = NULL;
    goto out;
nomem:
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory");
out:
    free(aptr); free(anode); free(rank); free(cbase); free(drow); free(dagg); free(Q); free(Bc); free(cnode);
    return rc;
}

/* 1.05 x the power estimate of rho(D^-1 A) (D-Rayleigh quotient, a lower bound). */
static double spectral_radius(const csr *A, const long *dg, double *x, double *y)
{
    int n = A->n;
    unsigned s = 12345u;
    for (int i = 0; i < n; i++) { s = s * 1103515245u + 12345u; x[i] = 0.5 + (double)(s >> 8) / 16777216.0; }
    double rho = 0.0;
    for (int it = 0; it < SA_POWER_STEPS; it++) {
        matvec(A, x, y);
        double xax = dot(x, y, n), xdx = 0.0;
        for (int i = 0; i < n; i++) xdx += A->v[dg[i]] * x[i] * x[i];
        rho = xdx > 0 ? xax / xdx : 0.0;
        double nrm = 0.0;
        for (int i = 0; i < n; i++) { x[i] = y[i] / A->v[dg[i]]; nrm += x[i] * x[i]; }
        nrm = sqrt(nrm);
        if (!(nrm > 0)) break;
        for (int i = 0; i < n; i++) x[i] /= nrm;
    }
    return 1.05 * fabs(rho);
}

static int find_diag(const csr *A, long **dg_out)
{
    long *dg = malloc((size_t)(A->n > 0 ? A->n : 1) * sizeof(long));
    if (!dg) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    for (int i = 0; i < A->n; i++) {
        dg[i] = -1;
        for (long k = A->rp[i]; k < A->rp[i + 1]; k++) if (A->ci[k] == i) { dg[i] = k; break; }
        if (dg[i] < 0 || !(A->v[dg[i]] > 0) || !isfinite(A->v[dg[i]])) {
            free(dg);
            CM_FAIL(CM_NOT_CONVERGED, "saamg: diagonal entry %d is missing, not positive or not finite", i);
        }
    }
    *dg_out = dg;
    return CM_OK;
}

static int level_work(level *l)
{
    int n = l->A.n > 0 ? l->A.n : 1;
    l->x = malloc((size_t)n * sizeof(double));
    l->b = malloc((size_t)n * sizeof(double));
    l->r = malloc((size_t)n * sizeof(double));
    if (!l->x || !l->b || !l->r) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    return CM_OK;
}

void cm_saamg_free(cm_saamg *a)
{
    if (!a) return;
    if (a->ref) { a->L[0].A.ci = NULL; a->L[0].A.v = a->vown; }   /* ci, v the caller's */
    for (int l = 0; l < SA_MAX_LEVELS; l++) {
        csr_free(&a->L[l].A); csr_free(&a->L[l].P);
        free(a->L[l].dg); free(a->L[l].x); free(a->L[l].b); free(a->L[l].r);
        lines_free(&a->L[l].ln);
    }
    free(a->tpos); free(a->lu); free(a->piv); free(a->kw);
    free(a);
}

/* Whether the CSC pattern is symmetric (*same) and, if so, whether |a_ij - a_ji| <= tol
 * max |a| (return value). One pass: column c's entry (r, c) is mirrored by (c, r) in
 * column r, met in ascending c because rows are sorted within a column, so one cursor per
 * column finds every mirror (as a transpose does, without storing it). */
static int check_sym(int n, const int *colptr, const int *rowind, const double *val, int *same)
{
    long nnz = colptr[n];
    long *next = malloc((size_t)(n > 0 ? n : 1) * sizeof(long));
    *same = 0;
    if (!next) return 0;                 /* treated as non-symmetric: GMRES, still correct */
    double amax = 0.0;
    for (long k = 0; k < nnz; k++) amax = fmax(amax, fabs(val[k]));
    for (int c = 0; c < n; c++) next[c] = colptr[c];
    int sym = 1, ok = 1;
    for (int c = 0; c < n && ok; c++)
        for (long k = colptr[c]; k < colptr[c + 1]; k++) {
            int r = rowind[k];
            long q = next[r];
            if (q >= colptr[r + 1] || rowind[q] != c) { ok = 0; break; }
            next[r]++;
            if (sym && fabs(val[q] - val[k]) > SA_SYM_TOL * amax) sym = 0;
        }
    free(next);
    *same = ok;
    return ok && sym;
}

/* y = A x for the Krylov operator (the finest level holds A by rows). */
static void op_apply(const cm_saamg *a, const double *x, double *y) { matvec(&a->L[0].A, x, y); }

/* Referenced finest level (a symmetric pattern): rows = the caller's columns, so a
 * symmetric matrix is used as it stands; a non-symmetric one gets A's values by rows in
 * vown (allocated at its first such matrix, kept): the mirror of entry k found by the
 * per-column cursors of check_sym. Smoothing A^T instead (no copy) took 215 GMRES
 * iterations against 64 on the 24^3 Mohr-Coulomb oedometer. */
static int ref_values(cm_saamg *a, const double *val, int sym)
{
    csr *A = &a->L[0].A;
    if (sym && !a->vown) { A->v = (double *)val; return CM_OK; }
    int n = a->n;
    long nnz = a->cp[n];
    if (!a->vown) {
        a->vown = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(double)), (size_t)nnz * sizeof(double));
        if (!a->vown) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory (%ld values)", nnz);
        a->bytes += nnz * 8;
    }
    long *next = malloc((size_t)(n > 0 ? n : 1) * sizeof(long));
    if (!next) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    for (int c = 0; c < n; c++) next[c] = a->cp[c];
    for (int c = 0; c < n; c++)
        for (long k = a->cp[c]; k < a->cp[c + 1]; k++) a->vown[next[a->ri[k]]++] = val[k];
    free(next);
    A->v = a->vown;
    return CM_OK;
}

/* Next level from level l (its A, node structure g and near-null space B). */
static int coarsen(cm_saamg *a, int l, const nodes *g, const double *B, int nm, nodes *gc, double **Bc,
                   double *work1, double *work2)
{
    level *L = &a->L[l], *C = &a->L[l + 1];
    int *agg = malloc((size_t)(g->nn > 0 ? g->nn : 1) * sizeof(int)), na = 0, nc = 0, *cnode = NULL;
    if (!agg) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    csr Pt = {0};
    int rc = aggregate(&L->A, g, a->o.theta, agg, &na);
    if (rc == CM_OK) rc = tentative(g, agg, na, B, nm, &Pt, Bc, &cnode, &nc);
    /* the aggregates' centroids: the coarse nodes' coordinates (the next level's lines) */
    double *cx = NULL;
    unsigned char *chx = NULL;
    if (rc == CM_OK && g->x) {
        cx = calloc((size_t)(na > 0 ? na : 1) * SA_XD, sizeof(double));
        chx = calloc((size_t)(na > 0 ? na : 1), 1);
        int *cnt = calloc((size_t)(na > 0 ? na : 1), sizeof(int));
        if (!cx || !chx || !cnt) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory");
        else {
            for (int I = 0; I < g->nn; I++)
                if (g->hx[I]) {
                    cnt[agg[I]]++;
                    for (int d = 0; d < SA_XD; d++) cx[SA_XD * agg[I] + d] += g->x[SA_XD * I + d];
                }
            for (int q = 0; q < na; q++)
                if (cnt[q] > 0) { chx[q] = 1; for (int d = 0; d < SA_XD; d++) cx[SA_XD * q + d] /= cnt[q]; }
        }
        free(cnt);
    }
    free(agg);
    if (rc != CM_OK) { free(cx); free(chx); return rc; }
    /* P = (I - omega D^-1 A) Pt; A Pt holds Pt's pattern (the diagonal of A is present) */
    double omega = 4.0 / 3.0 / spectral_radius(&L->A, L->dg, work1, work2);
    rc = spgemm(&L->A, &Pt, &L->P);
    if (rc == CM_OK) {
        int *mark = malloc((size_t)(nc > 0 ? nc : 1) * sizeof(int));
        double *pv = malloc((size_t)(nc > 0 ? nc : 1) * sizeof(double));
        if (!mark || !pv) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory");
        else {
            for (int j = 0; j < nc; j++) mark[j] = -1;
            for (int i = 0; i < L->A.n; i++) {
                for (long k = Pt.rp[i]; k < Pt.rp[i + 1]; k++) { mark[Pt.ci[k]] = i; pv[Pt.ci[k]] = Pt.v[k]; }
                double f = -omega / L->A.v[L->dg[i]];
                for (long k = L->P.rp[i]; k < L->P.rp[i + 1]; k++) {
                    int j = L->P.ci[k];
                    L->P.v[k] = f * L->P.v[k] + (mark[j] == i ? pv[j] : 0.0);
                }
            }
        }
        free(mark); free(pv);
    }
    csr_free(&Pt);
    /* Galerkin A_c = P^T A P, fused (galerkin above) */
    if (rc == CM_OK) rc = galerkin(&L->A, &L->P, cnode, na, &C->A);
    if (rc == CM_OK) rc = nodes_build(gc, nc, cnode, na);
    if (rc == CM_OK) { gc->x = cx; gc->hx = chx; cx = NULL; chx = NULL; }
    free(cx); free(chx);
    free(cnode);
    if (rc == CM_OK) rc = find_diag(&C->A, &C->dg);
    if (rc == CM_OK) rc = level_work(C);
    return rc;
}

int cm_saamg_create(int n, const int *colptr, const int *rowind, const double *val,
                    const int *node, const int *comp, int nnode, int dim, int rotations,
                    const double *xyz, const cm_saamg_opts *opts, cm_saamg **out)
{
    *out = NULL;
    if (n <= 0 || (node && (dim < 2 || dim > 3)))
        CM_FAIL(CM_ERR_INTERNAL, "saamg: n = %d, dim = %d", n, dim);
    long nnz = colptr[n];
    if (nnz >= INT_MAX) CM_FAIL(CM_ERR_INTERNAL, "saamg: %ld nonzeros (at most %d)", nnz, INT_MAX - 1);
    for (long k = 0; k < nnz; k++)
        if (!isfinite(val[k])) CM_FAIL(CM_NOT_CONVERGED, "saamg: matrix entry %ld is not finite", k);
    cm_saamg *a = calloc(1, sizeof *a);
    if (!a) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory");
    if (opts) a->o = *opts; else cm_saamg_defaults(&a->o);
    if (a->o.max_levels < 1) a->o.max_levels = 1;
    if (a->o.max_levels > SA_MAX_LEVELS) a->o.max_levels = SA_MAX_LEVELS;
    if (a->o.nu < 1) a->o.nu = 1;
    if (a->o.restart < 1) a->o.restart = 40;
    a->n = n;
    a->nnz_in = nnz;
    nodes g = {0}, gc = {0};
    double *B = NULL, *Bc = NULL, *w1 = NULL, *w2 = NULL;
    int *dn = NULL;
    int rc = CM_OK;
    a->sym = check_sym(n, colptr, rowind, val, &a->same_pattern);
    a->cp = colptr; a->ri = rowind; a->cv = val;
    csr *A = &a->L[0].A;
    if (a->same_pattern) {
        /* a symmetric pattern: the CSC arrays are the CSR arrays of A^T, referenced, not
         * copied (the copy and its map were 0.26 GB of 1.2 at 40^3, and fresh pages cost
         * here: the kernel's clearing was a quarter of the run, measured with perf) */
        a->ref = 1;
        A->n = A->m = n;
        A->rp = malloc((size_t)(n + 1) * sizeof(long));
        if (!A->rp) goto nomem;
        for (int i = 0; i <= n; i++) A->rp[i] = colptr[i];
        A->ci = (int *)rowind;
        if ((rc = ref_values(a, val, a->sym)) != CM_OK) goto fail;
    } else {
        /* CSC -> CSR (columns ascend, so the rows come out sorted) */
        if ((rc = csr_alloc(A, n, n, nnz)) != CM_OK) goto fail;
        a->tpos = cm_hugepage_advise(malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(int)), (size_t)nnz * sizeof(int));
        if (!a->tpos) goto nomem;
        for (long k = 0; k < nnz; k++) A->rp[rowind[k] + 1]++;
        for (int i = 0; i < n; i++) A->rp[i + 1] += A->rp[i];
        long *next = malloc((size_t)n * sizeof(long));
        if (!next) goto nomem;
        memcpy(next, A->rp, (size_t)n * sizeof(long));
        for (int c = 0; c < n; c++)
            for (long k = colptr[c]; k < colptr[c + 1]; k++) {
                long p = next[rowind[k]]++;
                A->ci[p] = c;
                A->v[p] = val[k];
                a->tpos[k] = (int)p;
            }
        free(next);
    }
    if ((rc = find_diag(A, &a->L[0].dg)) != CM_OK) goto fail;
    if ((rc = level_work(&a->L[0])) != CM_OK) goto fail;
    /* node structure and near-null space of the finest level */
    dn = malloc((size_t)n * sizeof(int));
    B = cm_hugepage_advise(malloc((size_t)n * SA_MAX_MODES * sizeof(double)), (size_t)n * SA_MAX_MODES * sizeof(double));
    w1 = malloc((size_t)n * sizeof(double));
    w2 = malloc((size_t)n * sizeof(double));
    if (!dn || !B || !w1 || !w2) goto nomem;
    int nn = 0, nm = 1;
    if (node) {
        int extra = nnode;
        for (int i = 0; i < n; i++) {
            if (node[i] >= nnode || comp[i] < 0 || comp[i] >= dim) {
                rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "saamg: unknown %d: node %d, component %d", i, node[i], comp[i]);
                goto fail;
            }
            dn[i] = node[i] >= 0 ? node[i] : extra++;   /* a shared dof: its own pseudo-node */
        }
        nn = extra;
    } else {
        for (int i = 0; i < n; i++) dn[i] = i;
        nn = n;
    }
    cm_saamg_modes(n, node, comp, nnode, dim, rotations, xyz, B, &nm);
    if ((rc = nodes_build(&g, n, dn, nn)) != CM_OK) goto fail;
    if (node && xyz && a->o.lines) {   /* the nodes' coordinates (pseudo-nodes: none) */
        g.x = calloc((size_t)nn * SA_XD, sizeof(double));
        g.hx = calloc((size_t)nn, 1);
        if (!g.x || !g.hx) goto nomem;
        for (int p = 0; p < nnode; p++) {
            g.hx[p] = 1;
            for (int d = 0; d < dim; d++) g.x[SA_XD * p + d] = xyz[dim * p + d];
        }
    }
    /* nodes without unknowns (fully fixed) are harmless: pass 3 makes empty aggregates of rank 0 */
    a->nlev = 1;
    long total = nnz;
    while (a->nlev < a->o.max_levels && a->L[a->nlev - 1].A.n > a->o.coarse_max) {
        int l = a->nlev - 1;
        if (a->o.lines && (rc = lines_build(&a->L[l], &g)) != CM_OK) goto fail;
        rc = coarsen(a, l, &g, B, nm, &gc, &Bc, w1, w2);
        if (rc != CM_OK) goto fail;
        free(B); B = Bc; Bc = NULL;
        nodes_free(&g); g = gc; memset(&gc, 0, sizeof gc);
        a->nlev++;
        level *C = &a->L[a->nlev - 1];
        total += C->A.rp[C->A.n];
        if (C->A.n == 0) {  /* nothing left to coarsen onto (cannot happen with a nonzero B) */
            csr_free(&a->L[l].P);
            csr_free(&C->A);
            a->nlev--;
            break;
        }
        if (1.5 * C->A.n > a->L[l].A.n) break;
    }
    a->complexity = (double)total / (double)(nnz > 0 ? nnz : 1);
    /* coarsest: dense LU */
    {
        level *C = &a->L[a->nlev - 1];
        int nc = C->A.n;
        if (nc <= 4000) {
            a->lu = calloc((size_t)nc * nc, sizeof(double));
            a->piv = malloc((size_t)nc * sizeof(int));
            if (!a->lu || !a->piv) goto nomem;
            for (int i = 0; i < nc; i++)
                for (long k = C->A.rp[i]; k < C->A.rp[i + 1]; k++) a->lu[(size_t)C->A.ci[k] * nc + i] = C->A.v[k];
            lapack_int info = LAPACKE_dgetrf(LAPACK_COL_MAJOR, nc, nc, a->lu, nc, a->piv);
            if (info != 0) { free(a->lu); free(a->piv); a->lu = NULL; a->piv = NULL; }
        }
    }
    /* ref: the finest pattern (and, while symmetric, values) are the caller's */
    a->bytes = (long)sizeof *a + (a->ref ? -nnz * 12 + (a->vown ? nnz * 8 : 0) : nnz * 4);
    for (int l = 0; l < a->nlev; l++)
        a->bytes += csr_bytes(&a->L[l].A) + csr_bytes(&a->L[l].P) + (long)a->L[l].A.n * 32 + lines_bytes(&a->L[l].ln);
    if (a->lu) a->bytes += (long)a->L[a->nlev - 1].A.n * a->L[a->nlev - 1].A.n * 8;
    goto done;
nomem:
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "saamg: out of memory");
fail:
    cm_saamg_free(a);
    a = NULL;
done:
    nodes_free(&g); nodes_free(&gc);
    free(B); free(Bc); free(w1); free(w2); free(dn);
    *out = a;
    return rc;
}

int cm_saamg_update(cm_saamg *a, const double *val)
{
    csr *A = &a->L[0].A;
    for (long k = 0; k < a->nnz_in; k++)
        if (!isfinite(val[k])) CM_FAIL(CM_NOT_CONVERGED, "saamg: matrix entry %ld is not finite", k);
    int same;
    a->sym = check_sym(a->n, a->cp, a->ri, val, &same);
    a->cv = val;
    if (a->ref) CM_TRY(ref_values(a, val, a->sym));
    else for (long k = 0; k < a->nnz_in; k++) A->v[a->tpos[k]] = val[k];
    for (int i = 0; i < A->n; i++)
        if (!(A->v[a->L[0].dg[i]] > 0)) CM_FAIL(CM_NOT_CONVERGED, "saamg: diagonal entry %d is not positive", i);
    if (a->L[0].ln.nb) lines_factor(&a->L[0]);   /* the finest lines' LU of the new values */
    return CM_OK;
}

/* ---------------------------------------------------------------------------------- */
/* V-cycle                                                                             */

/* A forward sweep from x = 0 (every V-cycle's first pre-smoothing): the entries right of the
 * diagonal multiply unknowns still 0, so only the strictly lower part is read (rows are sorted
 * on every level) - the same values but for the sign of a zero, half the sweep's bytes. */
static void gs_from_zero(const csr *A, const long *dg, const double *b, double *x)
{
    for (int i = 0; i < A->n; i++) {
        double s = b[i];
        for (long k = A->rp[i]; k < dg[i]; k++) s -= A->v[k] * x[A->ci[k]];
        x[i] = s / A->v[dg[i]];
    }
}

static void gs(const csr *A, const long *dg, const double *b, double *x, int backward)
{
    int n = A->n;
    for (int t = 0; t < n; t++) {
        int i = backward ? n - 1 - t : t;
        double s = b[i];
        for (long k = A->rp[i]; k < A->rp[i + 1]; k++) s -= A->v[k] * x[A->ci[k]];
        x[i] += s / A->v[dg[i]];
    }
}

/* One Gauss-Seidel sweep by blocks: an unknown in no line alone, a line (visited when the
 * sweep meets its chain's first unknown) by its band LU; backward visits the same blocks in
 * the reverse order, so forward then backward is a symmetric operator. */
static void smooth(level *L, const double *b, double *x, int backward)
{
    lines *ln = &L->ln;
    if (!ln->nb) { gs(&L->A, L->dg, b, x, backward); return; }
    const csr *A = &L->A;
    int n = A->n;
    for (int s = 0; s < n; s++) {
        int i = backward ? n - 1 - s : s;
        if (!ln->in[i]) {
            double r = b[i];
            for (long k = A->rp[i]; k < A->rp[i + 1]; k++) r -= A->v[k] * x[A->ci[k]];
            x[i] += r / A->v[L->dg[i]];
            continue;
        }
        /* the line whose first unknown is i (lines are found by bisection on ptr) */
        int p = ln->pos[i], lo = 0, hi = ln->nb;
        while (hi - lo > 1) { int md = (lo + hi) / 2; if (ln->ptr[md] <= p) lo = md; else hi = md; }
        if (ln->ptr[lo] != p) continue;
        int m = ln->ptr[lo + 1] - p, bw = ln->bw[lo];
        for (int q = 0; q < m; q++) {
            int r0 = ln->u[p + q];
            double r = b[r0];
            for (long k = A->rp[r0]; k < A->rp[r0 + 1]; k++) r -= A->v[k] * x[A->ci[k]];
            ln->rhs[q] = r;
        }
        LAPACKE_dgbtrs(LAPACK_COL_MAJOR, 'N', m, bw, bw, 1, ln->ab + ln->boff[lo], 3 * bw + 1, ln->piv + p, ln->rhs, m);
        for (int q = 0; q < m; q++) x[ln->u[p + q]] += ln->rhs[q];
    }
}

static void vcycle(cm_saamg *a, int l, const double *b, double *x)
{
    level *L = &a->L[l];
    int n = L->A.n;
    memset(x, 0, (size_t)n * sizeof(double));
    if (l == a->nlev - 1) {
        if (a->lu) {
            memcpy(x, b, (size_t)n * sizeof(double));
            LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'N', n, 1, a->lu, n, a->piv, x, n);
        } else {
            for (int s = 0; s < SA_COARSE_SWEEPS; s++) { gs(&L->A, L->dg, b, x, 0); gs(&L->A, L->dg, b, x, 1); }
        }
        return;
    }
    for (int s = 0; s < a->o.nu; s++) {
        if (s == 0 && !L->ln.nb) gs_from_zero(&L->A, L->dg, b, x);   /* x is 0 (memset above) */
        else smooth(L, b, x, 0);
    }
    matvec(&L->A, x, L->r);
    for (int i = 0; i < n; i++) L->r[i] = b[i] - L->r[i];
    level *C = &a->L[l + 1];
    memset(C->b, 0, (size_t)C->A.n * sizeof(double));
    for (int i = 0; i < n; i++) {          /* b_c = P^T r */
        double ri = L->r[i];
        for (long k = L->P.rp[i]; k < L->P.rp[i + 1]; k++) C->b[L->P.ci[k]] += L->P.v[k] * ri;
    }
    vcycle(a, l + 1, C->b, C->x);
    for (int i = 0; i < n; i++) {          /* x += P x_c */
        double s = 0.0;
        for (long k = L->P.rp[i]; k < L->P.rp[i + 1]; k++) s += L->P.v[k] * C->x[L->P.ci[k]];
        x[i] += s;
    }
    for (int s = 0; s < a->o.nu; s++) smooth(L, b, x, 1);
}

void cm_saamg_vcycle(cm_saamg *a, const double *b, double *x) { vcycle(a, 0, b, x); }

/* ---------------------------------------------------------------------------------- */
/* Krylov                                                                              */

static int work_get(cm_saamg *a, int nvec)
{
    if (a->kw_n >= nvec) return CM_OK;
    free(a->kw);
    a->kw = cm_hugepage_advise(malloc((size_t)nvec * a->n * sizeof(double)), (size_t)nvec * a->n * sizeof(double));
    a->kw_n = a->kw ? nvec : 0;
    if (!a->kw) CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory for the Krylov vectors (%d x %d)", nvec, a->n);
    return CM_OK;
}

/* PCG: CM_OK, CM_NOT_CONVERGED, or 2 on a breakdown (p^T A p <= 0: not positive definite). */
static int pcg(cm_saamg *a, const double *b, double *x, double tol, int max_iter, int *iters)
{
    int n = a->n;
    CM_TRY(work_get(a, 4));
    double *r = a->kw, *z = r + n, *p = z + n, *q = p + n;
    memset(x, 0, (size_t)n * sizeof(double));
    memcpy(r, b, (size_t)n * sizeof(double));
    int it = 0;
    for (;;) {   /* restarted from the true residual when the recursive one lies */
        vcycle(a, 0, r, z);
        memcpy(p, z, (size_t)n * sizeof(double));
        double rz = dot(r, z, n);
        while (it < max_iter) {
            op_apply(a, p, q);
            double pq = dot(p, q, n);
            if (!(pq > 0) || !(rz > 0)) { *iters = it; return 2; }
            double al = rz / pq;
            for (int i = 0; i < n; i++) { x[i] += al * p[i]; r[i] -= al * q[i]; }
            it++;
            if (sqrt(dot(r, r, n)) <= tol) break;
            vcycle(a, 0, r, z);
            double rz1 = dot(r, z, n), be = rz1 / rz;
            rz = rz1;
            for (int i = 0; i < n; i++) p[i] = z[i] + be * p[i];
        }
        op_apply(a, x, r);
        for (int i = 0; i < n; i++) r[i] = b[i] - r[i];
        *iters = it;
        if (sqrt(dot(r, r, n)) <= tol) return CM_OK;
        if (it >= max_iter) return CM_NOT_CONVERGED;
    }
}

/* Right-preconditioned restarted GMRES (Saad & Schultz 1986). */
static int gmres(cm_saamg *a, const double *b, double *x, double tol, int max_iter, int *iters)
{
    int n = a->n, m = a->o.restart;
    CM_TRY(work_get(a, m + 3));
    double *V = a->kw, *w = V + (size_t)(m + 1) * n, *z = w + n;
    double *H = calloc((size_t)(m + 1) * m, sizeof(double)), *g = calloc((size_t)m + 1, sizeof(double));
    double *cs = calloc((size_t)m, sizeof(double)), *sn = calloc((size_t)m, sizeof(double)), *y = calloc((size_t)m, sizeof(double));
    if (!H || !g || !cs || !sn || !y) { free(H); free(g); free(cs); free(sn); free(y); CM_FAIL(CM_ERR_NOMEM, "saamg: out of memory"); }
    memset(x, 0, (size_t)n * sizeof(double));
    int it = 0, rc = CM_NOT_CONVERGED;
    while (1) {
        op_apply(a, x, w);
        for (int i = 0; i < n; i++) w[i] = b[i] - w[i];
        double beta = sqrt(dot(w, w, n));
        if (beta <= tol) { rc = CM_OK; break; }
        if (it >= max_iter || !isfinite(beta)) break;
        for (int i = 0; i < n; i++) V[i] = w[i] / beta;
        memset(g, 0, (size_t)(m + 1) * sizeof(double));
        g[0] = beta;
        int j = 0;
        for (; j < m && it < max_iter; j++) {
            double *vj = V + (size_t)j * n, *vn = V + (size_t)(j + 1) * n;
            vcycle(a, 0, vj, z);
            op_apply(a, z, vn);
            for (int k = 0; k <= j; k++) {
                double h = dot(V + (size_t)k * n, vn, n);
                H[k * m + j] = h;
                const double *vk = V + (size_t)k * n;
                for (int i = 0; i < n; i++) vn[i] -= h * vk[i];
            }
            double hn = sqrt(dot(vn, vn, n));
            H[(j + 1) * m + j] = hn;
            if (hn > 0) for (int i = 0; i < n; i++) vn[i] /= hn;
            for (int k = 0; k < j; k++) {
                double t = cs[k] * H[k * m + j] + sn[k] * H[(k + 1) * m + j];
                H[(k + 1) * m + j] = -sn[k] * H[k * m + j] + cs[k] * H[(k + 1) * m + j];
                H[k * m + j] = t;
            }
            double d = hypot(H[j * m + j], H[(j + 1) * m + j]);
            cs[j] = d > 0 ? H[j * m + j] / d : 1.0;
            sn[j] = d > 0 ? H[(j + 1) * m + j] / d : 0.0;
            H[j * m + j] = d;
            H[(j + 1) * m + j] = 0.0;
            g[j + 1] = -sn[j] * g[j];
            g[j] = cs[j] * g[j];
            it++;
            if (fabs(g[j + 1]) <= tol || !(hn > 0)) { j++; break; }
        }
        for (int k = j - 1; k >= 0; k--) {
            double s = g[k];
            for (int q = k + 1; q < j; q++) s -= H[k * m + q] * y[q];
            y[k] = H[k * m + k] != 0 ? s / H[k * m + k] : 0.0;
        }
        memset(w, 0, (size_t)n * sizeof(double));
        for (int k = 0; k < j; k++) {
            const double *vk = V + (size_t)k * n;
            for (int i = 0; i < n; i++) w[i] += y[k] * vk[i];
        }
        vcycle(a, 0, w, z);
        for (int i = 0; i < n; i++) x[i] += z[i];
    }
    free(H); free(g); free(cs); free(sn); free(y);
    *iters = it;
    return rc;
}

int cm_saamg_solve(cm_saamg *a, const double *b, double *x, double rtol, int max_iter, int *iters,
                   double *rel_res)
{
    int n = a->n, it = 0, it2 = 0;
    double nb = sqrt(dot(b, b, n));
    if (iters) *iters = 0;
    if (rel_res) *rel_res = 0.0;
    if (!(nb > 0)) {
        memset(x, 0, (size_t)n * sizeof(double));
        if (!isfinite(nb)) CM_FAIL(CM_NOT_CONVERGED, "saamg: right-hand side is not finite");
        return CM_OK;
    }
    double tol = rtol * nb;
    int rc = a->sym ? pcg(a, b, x, tol, max_iter, &it) : 2;
    if (rc < 0) return rc;
    if (rc == 2) {   /* not symmetric, or CG broke down: GMRES with what is left of the budget */
        rc = gmres(a, b, x, tol, max_iter - it > 0 ? max_iter - it : 1, &it2);
        it += it2;
        if (rc < 0) return rc;
    }
    /* the true relative residual reached */
    double *r = a->kw;
    op_apply(a, x, r);
    double s = 0.0;
    for (int i = 0; i < n; i++) { double d = b[i] - r[i]; s += d * d; if (!isfinite(x[i])) x[i] = 0.0; }
    double res = sqrt(s) / nb;
    if (iters) *iters = it;
    if (rel_res) *rel_res = res;
    if (rc != CM_OK || !(res <= rtol))
        CM_FAIL(CM_NOT_CONVERGED, "AMG-%s did not converge in %d iterations (relative residual %.3g > %.3g)",
                a->sym ? "CG" : "GMRES", it, res, rtol);
    return CM_OK;
}

void cm_saamg_info(const cm_saamg *a, int *levels, int *coarse_n, double *op_complexity, long *bytes,
                   int *coarse_direct, int *symmetric)
{
    if (levels) *levels = a->nlev;
    if (coarse_n) *coarse_n = a->L[a->nlev - 1].A.n;
    if (op_complexity) *op_complexity = a->complexity;
    if (bytes) *bytes = a->bytes + (long)a->kw_n * a->n * 8;
    if (coarse_direct) *coarse_direct = a->lu != NULL;
    if (symmetric) *symmetric = a->sym;
}

int cm_saamg_line_unknowns(const cm_saamg *a, int level)
{
    if (level < 0 || level >= a->nlev || !a->L[level].ln.nb) return 0;
    return a->L[level].ln.ptr[a->L[level].ln.nb];
}
