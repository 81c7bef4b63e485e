/*
 * saamg.h - smoothed-aggregation algebraic multigrid for linear elasticity (Vanek, Mandel &
 * Brezina 1996, "Algebraic multigrid by smoothed aggregation for second and fourth order
 * elliptic problems"), with the rigid-body modes as the near-null space, used as the
 * preconditioner of CG (symmetric tangent) or GMRES (non-symmetric tangent). It is the
 * CM_LS_SAAMG kind of common/sparse.h (mechsim's 3D tangent); common/amg.h is the scalar
 * AMG of the flow CPR stage.
 *
 * Contract:
 *   - matrix: n x n, given as compressed sparse columns (colptr n+1, rowind sorted within a
 *     column, no duplicates, every diagonal entry present and > 0), i.e. the cm_sparse
 *     layout. A symmetric pattern (every FE stiffness) is REFERENCED: colptr, rowind and
 *     val must stay alive and unchanged until the next cm_saamg_update or cm_saamg_free
 *     (a symmetric matrix is used in place; a non-symmetric one's values are transposed
 *     into rows held by the object, from its first such matrix on); any other pattern
 *     is copied (transposed into rows). A non-finite entry or a diagonal <= 0 makes
 *     cm_saamg_create fail with CM_NOT_CONVERGED (recoverable), an allocation CM_ERR_NOMEM.
 *   - unknowns: node[i] (>= 0, < nnode) and comp[i] (0..dim-1) say which node and which
 *     displacement component unknown i is; node[i] = -1 for an unknown that is not one
 *     node's (a rigid platen's shared dof: its own pseudo-node, translation mode only).
 *     xyz holds dim coordinates per node (component c of the displacement along
 *     coordinate c). node == NULL: every unknown is its own node with one constant mode
 *     (scalar SA; dim, xyz ignored).
 *   - near-null space B (n x nm): the rigid-body modes restricted to the free unknowns:
 *     dim = 3: 3 translations + 3 rotations; dim = 2 with rotations (plane strain): 2 + 1;
 *     rotations = 0 (axisymmetric r-z, where only the axial translation is an exact null
 *     mode): the 2 translations (the radial one is a low-energy mode away from the axis).
 *     Coordinates are centred and scaled by the model's extent first (conditioning only:
 *     the span is the same).
 *   - hierarchy: node-block strength ||A_IJ||_F >= theta sqrt(||A_II||_F ||A_JJ||_F);
 *     greedy aggregation of the node graph (pass 1: a node whose strong neighbours are all
 *     free makes an aggregate with them; pass 2: the rest joins the aggregate of its
 *     strongest aggregated neighbour; pass 3: leftovers aggregate with their free strong
 *     neighbours); tentative prolongator = Q of the QR factorisation of B on each aggregate
 *     (modified Gram-Schmidt, twice; a column whose norm drops below 1e-8 of its original
 *     is dependent and dropped), coarse near-null space = R; prolongator smoothed once,
 *     P = (I - omega D^-1 A) P_tent, omega = 4 / (3 rho), rho = 1.05 x a 10-step power
 *     estimate of the spectral radius of D^-1 A (Vanek et al.'s choice); Galerkin
 *     A_c = P^T A P in one pass over the fine rows (A P and P^T are never stored: each
 *     row group's rows of A P are added into A_c's dense aggregate-by-aggregate blocks;
 *     at 40^3 hexahedra the two stored products were 0.23 GB of a 0.93 GB peak). The
 *     sparse products work on row groups (consecutive rows with one
 *     pattern: a node's, an aggregate's unknowns, found by comparing the patterns) and
 *     column blocks (a row group of the right factor), sized by a symbolic pass. Coarsening stops at coarse_max unknowns, max_levels, or when a level
 *     shrinks by less than a factor 1.5 (the coarsest is then that level).
 *   - line smoother (opts.lines, default on; needs node coordinates): on every level but the
 *     coarsest, the nodes (a coarse level's: the centroids of its aggregates) whose two
 *     nearest matrix-graph neighbours are each >= 4 x as close in the distance Laplacian's
 *     weight 1 / |x_I - x_J|^2 as any other (half the distance; a chain's end: one such
 *     neighbour) are chained into lines (mutual links): the thin direction of flat cells
 *     (a layered deposit's 50 x 50 x 2 m cells: 625; a mesh of cubes: 1, none). A line's unknowns are one block, solved exactly
 *     by its band LU (LAPACK dgbtrf, refactorised by cm_saamg_update on the finest level);
 *     the rest stays pointwise. Why: on flat Q1 cells the z-derivative terms make every
 *     in-plane neighbour strong in the matrix (they are mass-matrix-like, 0.75 of the
 *     vertical ones), so the aggregates are isotropic while the smooth error is along z;
 *     the lines remove that error (cases/field-3d-coarse.ini's mechanics: CG 167 -> 16
 *     iterations, 1.81 -> 0.30 s cpu a solve). Semi-coarsening by a distance-Laplacian strength (z-only aggregates)
 *     also gave 30 iterations but operator complexity 10.9 (rank-6 aggregates of 3 nodes).
 *   - V-cycle: nu forward (block) Gauss-Seidel sweeps before the coarse correction, nu
 *     backward after over the same blocks (symmetric overall: the V-cycle is a symmetric
 *     positive definite operator for an SPD matrix, as CG needs); coarsest level by dense LU
 *     (LAPACK dgetrf), or 50 symmetric sweeps when that LU is singular (cm_saamg_info).
 *   - cm_saamg_update: new values on the same pattern (val may be the same array, changed
 *     in place), for the Krylov operator and the finest smoother; the coarse levels are
 *     kept (the caller's reuse rule decides when to rebuild: common/sparse.c).
 *   - cm_saamg_solve: x from 0; CG when the matrix is symmetric (|a_ij - a_ji| <= 1e-10 max
 *     |a| on a symmetric pattern, checked at create/update), else right-preconditioned
 *     GMRES(restart); converged when the true residual ||b - A x||_2 <= rtol ||b||_2.
 *     CM_NOT_CONVERGED after max_iter iterations (x finite: the last iterate).
 *   - memory: the prolongators and coarse operators, 0.55 x the CSC matrix's bytes for 3D
 *     hexahedra (operator complexity 1.15-1.18, measured to 1e6 unknowns; 40^3 zones:
 *     108 MB), plus 8 bytes a nonzero for a non-symmetric matrix's values by rows (or 16
 *     for a copied pattern), plus the lines' band LU (3 bw + 1 doubles an unknown in a
 *     line, bw the band width: 5 on a hexahedral mesh's finest level), plus the Krylov vectors (CG 4 n, GMRES (restart + 3) n
 *     doubles); cm_saamg_info gives the total.
 *   - no global state; one object per matrix, not shared between threads.
 */
#ifndef CM_SAAMG_H
#define CM_SAAMG_H

typedef struct cm_saamg cm_saamg;

typedef struct {
    double theta;    /* strength threshold (default 0.02: nearly every hexahedron neighbour) */
    int lines;       /* line smoother along thin cells (default 1; 0: point Gauss-Seidel only) */
    int coarse_max;  /* stop coarsening at or below this many unknowns (default 700) */
    int max_levels;  /* default 12 */
    int nu;          /* Gauss-Seidel sweeps before and after (default 1) */
    int restart;     /* GMRES restart (default 40) */
} cm_saamg_opts;

void cm_saamg_defaults(cm_saamg_opts *o);

/* Build the hierarchy (see the contract). opts NULL = defaults. */
int cm_saamg_create(int n, const int *colptr, const int *rowind, const double *val,
                    const int *node, const int *comp, int nnode, int dim, int rotations,
                    const double *xyz, const cm_saamg_opts *opts, cm_saamg **out);
void cm_saamg_free(cm_saamg *a);

/* New values (CSC, the pattern given at create); the coarse levels are kept. */
int cm_saamg_update(cm_saamg *a, const double *val);

/* Krylov solve (see the contract); *iters, *rel_res may be NULL. */
int cm_saamg_solve(cm_saamg *a, const double *b, double *x, double rtol, int max_iter, int *iters,
                   double *rel_res);

/* x = one V-cycle applied to b (x must not alias b). */
void cm_saamg_vcycle(cm_saamg *a, const double *b, double *x);

/* The near-null space B the hierarchy uses: n x nm, row-major (B[i * nm + k]); *nm set
 * (<= 6). B must hold 6 n doubles. Same arguments as create. */
void cm_saamg_modes(int n, const int *node, const int *comp, int nnode, int dim, int rotations,
                    const double *xyz, double *B, int *nm);

/* Levels, unknowns of the coarsest level, operator complexity (sum of nonzeros over the
 * levels / nonzeros of the finest), bytes held, whether the coarsest is solved by LU and
 * whether the matrix was found symmetric. Any pointer may be NULL. */
void cm_saamg_info(const cm_saamg *a, int *levels, int *coarse_n, double *op_complexity, long *bytes,
                   int *coarse_direct, int *symmetric);

/* Unknowns of level `level` (0 = the finest) smoothed by lines (0: none, or no such level). */
int cm_saamg_line_unknowns(const cm_saamg *a, int level);

#endif
