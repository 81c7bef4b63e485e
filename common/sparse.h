/*
 * sparse.h - square sparse matrices with a fixed pattern, and the one linear-solver
 * interface every program uses.
 *
 * A matrix is created once from its pattern (a list of (row, col) pairs, duplicates
 * allowed) and stored in compressed sparse column form; assembly then only adds
 * values into known slots (cm_sparse_slot is a binary search, so hot loops should
 * cache slots). The solver analyses the pattern once (fill-reducing ordering) and
 * refactors numerically at every call, as a Newton loop needs.
 *
 * Backends (choose by measurement; see README "Linear solvers"):
 *   CM_LS_KLU      SuiteSparse KLU: left-looking LU with BTF + AMD; best for the
 *                  small-bandwidth matrices of finite-volume flow.
 *   CM_LS_UMFPACK  SuiteSparse UMFPACK: multifrontal LU; better for the denser
 *                  matrices of 3D mechanics.
 *   CM_LS_ILU_GMRES  iterative: restarted GMRES, right-preconditioned by a block
 *                  ILU(0) on the given pattern, after row equilibration and column
 *                  scaling. For the large 2D/3D finite-volume Jacobians, whose direct
 *                  factorisation cost grows too fast. Memory O(nnz + restart * n), up to
 *                  twice restart * n when the preconditioned vectors are kept (below).
 *   CM_LS_CPR_AMG  iterative: the same GMRES, preconditioned by the two-stage constrained
 *                  pressure residual method (Wallis 1983): an algebraic-multigrid V-cycle
 *                  (common/amg.h) on a decoupled pressure system, then the block ILU(0)
 *                  above. For the large flow Jacobians whose ILU-GMRES iteration count
 *                  grows with the mesh. Needs the cell blocks (cm_linsolver_set_block) and
 *                  the pressure column of every block (cm_linsolver_set_pressure_index).
 *   CM_LS_SAAMG    iterative: CG (symmetric matrix) or GMRES (non-symmetric) preconditioned
 *                  by the smoothed-aggregation AMG of common/saamg.h, whose near-null space
 *                  is the rigid-body modes given by cm_linsolver_set_modes (without them:
 *                  scalar SA, one constant mode). For 3D elasticity (mechsim), whose direct
 *                  factorisation grows as n^2 in memory. Converged when the true residual
 *                  ||b - A x||_2 <= rtol ||b||_2 (rtol 1e-10 by default), CM_NOT_CONVERGED
 *                  after max_iter iterations; the hierarchy is reused across factorisations
 *                  while the iteration count stays low (rule in common/sparse.c). A matrix
 *                  with a symmetric pattern is referenced, not copied: its values must not
 *                  change between a factorisation and the solves that use it.
 *                  Memory O(nnz): 0.55 x the matrix's own bytes for 3D hexahedra with a
 *                  symmetric matrix (40^3 zones: 108 MB), 1.2 x with a non-symmetric one.
 * UMFPACK runs through its 64-bit-index interface (umfpack_dl_*). An allocation failure in a
 * factorisation or solve (UMFPACK status -1 included) returns CM_ERR_NOMEM, never
 * CM_NOT_CONVERGED: it is not a singular matrix.
 * KLU analyses the pattern at create; UMFPACK at the first factorisation (its analysis
 * uses the values). A singular or numerically failed factorisation returns CM_NOT_CONVERGED (the
 * caller may cut the step), never NaN.
 *
 * CM_LS_ILU_GMRES in detail:
 *   - the matrix is scaled, A_s = R A C: R makes the largest entry of every row 1, then C
 *     the largest entry of every column 1 (so kg, J, Pa, K units do not matter);
 *   - block ILU(0) with blocks of nb x nb unknowns (unknown = nb * node + eq, cell-major
 *     interleaving; cm_linsolver_set_block, default nb = 1 = point ILU(0)): no fill
 *     outside the block pattern of A; each diagonal block is inverted with partial
 *     pivoting, and a pivot below 1e-10 (the scaled entries are <= 1) is replaced by
 *     +-1e-4 (counted in the statistics) instead of failing; when the factors grow anyway
 *     (estimate ||(LU)^-1 1||_inf > 1e12) they are rebuilt with +-1 replacements;
 *     the fill level, the ordering and single-precision factors are options
 *     (cm_linsolver_set_ilu_fill / _order / _single below; default ILU(0), natural, double);
 *   - GMRES(restart) on A_s, initial guess 0, converged when the true residual of the
 *     scaled system is ||R (b - A x)||_2 <= rtol ||R b||_2 (rtol 1e-10 by default), i.e.
 *     the residual of every equation measured in its own row scale; with
 *     cm_linsolver_set_gmres_keep(s, 1) each cycle keeps the preconditioned basis vectors
 *     M^-1 v_j (allocated as GMRES first reaches them, kept for later solves), so its update
 *     x += M^-1 V y is sum y_j (M^-1 v_j), without a further preconditioner application (the
 *     same iterates up to rounding; without memory for them: one more, as by default);
 *   - the factor call fails (CM_NOT_CONVERGED) only on a non-finite entry, a zero row
 *     or column, or factors that stay unstable after the rebuild; the solve returns CM_NOT_CONVERGED after max_iter iterations (default
 *     1000) with the relative residual reached in the message, leaving a finite x (the
 *     last iterate, or 0 after a breakdown).
 *
 * CM_LS_CPR_AMG in detail (after the scaling and the block ILU(0) above):
 *   - block i has a pressure column p_i in 0..nb-1, or -1 (no pressure-like unknown: the
 *     block is left to the ILU stage); default 0 for every block;
 *   - quasi-IMPES decoupling: w_i^T = row p_i of D_ii^-1 (D_ii the scaled diagonal block),
 *     pressure matrix A_p(i, j) = w_i^T A_ij e_{p_j} / (c_j dP/dx_j) (c_j the column scale:
 *     the stage's unknown is a pressure change in Pa in every block, so that a constant
 *     is its near-null vector, as aggregation AMG assumes); smoothed-aggregation AMG of A_p
 *     (restriction smoothed with A_p^T, amg.h);
 *   - preconditioner z = z1 + ILU^-1 (r - A z1), z1 = P V(W r), V one V-cycle, P putting
 *     the pressure changes into the p_i slots (divided by c_j dP/dx_j), W the weights; GMRES and its convergence test
 *     (true residual) as above;
 *   - fallback (measured on cases/field-class3-rz.ini, where the CPR GMRES stalled on
 *     8 % of the Newton systems that ILU-GMRES alone solved in 6-8 iterations): an
 *     attempt that has not converged after 150 iterations (or max_iter if smaller) is
 *     stopped and the other preconditioner gets max_iter; if that fails too and the first
 *     was stopped early, the first gets max_iter; then CM_NOT_CONVERGED (the caller cuts
 *     the step). After a CPR failure the next 4 solves (doubling to 64 while CPR keeps
 *     failing, halved by each CPR success) try ILU-GMRES first, and their factorisations
 *     skip the pressure set-up (built by the solve if it falls back to CPR); an ILU-first
 *     solve needing more than 60 iterations returns to CPR first. A failed AMG set-up
 *     (non-finite or zero diagonal of A_p) fails the factorisation, or in an ILU-first
 *     solve the CPR attempt, with CM_NOT_CONVERGED. Never a silent wrong solution: the
 *     true residual is checked;
 *   - HBSIM_LS_DEBUG set in the environment: one line on stderr per set-up (blocks in the
 *     pressure stage, AMG levels, operator complexity) and per retry.
 */
#ifndef CM_SPARSE_H
#define CM_SPARSE_H

#include "fault.h"

typedef struct cm_sparse cm_sparse;
typedef struct cm_linsolver cm_linsolver;

typedef enum { CM_LS_KLU = 0, CM_LS_UMFPACK = 1, CM_LS_ILU_GMRES = 2, CM_LS_CPR_AMG = 3,
               CM_LS_SAAMG = 6 /* elasticity AMG-CG/GMRES: below */ } cm_ls_kind;

/* Pattern from n_pairs (rows[i], cols[i]); every diagonal entry is added. */
int cm_sparse_create(int n, long n_pairs, const int *rows, const int *cols, cm_sparse **out);
/* Pattern given in compressed sparse column form (copied): colptr (n+1, colptr[0] = 0), rowind
 * (colptr[n]) with the rows of every column strictly ascending and the diagonal present;
 * CM_ERR_INTERNAL when it is not. For callers that know their graph (mechsim's zone-node
 * connectivity): no pair list, no sort. */
int cm_sparse_create_csc(int n, const long *colptr, const int *rowind, cm_sparse **out);
/* The same, taking rowind (malloc'd, at least colptr[n] entries) as the pattern's own row
 * index array instead of copying it (freed here when the pattern is refused): no second copy
 * of a large pattern (64 MB at mechsim's 40^3 oedometer). */
int cm_sparse_create_csc_owned(int n, const long *colptr, int *rowind, cm_sparse **out);
void cm_sparse_free(cm_sparse *a);

int cm_sparse_n(const cm_sparse *a);
long cm_sparse_nnz(const cm_sparse *a);
/* Index into the value array of entry (row, col), or -1 when not in the pattern. */
long cm_sparse_slot(const cm_sparse *a, int row, int col);
double *cm_sparse_values(cm_sparse *a);
const int *cm_sparse_colptr(const cm_sparse *a);   /* n+1 */
const int *cm_sparse_rowind(const cm_sparse *a);   /* nnz */
void cm_sparse_zero(cm_sparse *a);
/* a(row, col) += v; CM_ERR_INTERNAL when (row, col) is not in the pattern. */
int cm_sparse_add(cm_sparse *a, int row, int col, double v);
/* y = A x */
void cm_sparse_matvec(const cm_sparse *a, const double *x, double *y);

int cm_linsolver_create(cm_ls_kind kind, const cm_sparse *a, cm_linsolver **out);
void cm_linsolver_free(cm_linsolver *s);
/* Fault injection for the solver's tests (site "umfpack_numeric": the factorisation runs out
 * of memory); f is the caller's (common/fault.h), NULL: none. */
void cm_linsolver_set_fault(cm_linsolver *s, cm_fault *f);
/* Numeric factorisation of the current values of a (same pattern as at create). */
int cm_linsolver_factor(cm_linsolver *s, const cm_sparse *a);
/* Drop what earlier factorisations leave for the next one (CM_LS_KLU: the numeric
 * factorisation, whose pivot order a refactorisation reuses), so that the next
 * cm_linsolver_factor gives bit for bit what the first one after cm_linsolver_create
 * gives (its symbolic analysis depends on the pattern only and is kept). 1 when done; 0
 * for the other kinds (they keep more: hierarchies, reuse counts): make a new solver. */
int cm_linsolver_forget(cm_linsolver *s);
/* Solve A x = b with the last factorisation; x may alias b. */
int cm_linsolver_solve(cm_linsolver *s, const double *b, double *x);
const char *cm_ls_kind_name(cm_ls_kind k);

/* Iterative backend settings (the direct backends accept and ignore them, so callers
 * may set them whatever the kind). Block size nb >= 1 must divide n; takes effect at the
 * next factorisation. 0 < rtol < 1, max_iter >= 1, 1 <= restart <= 500; a value <= 0 keeps the
 * current setting. CM_ERR_INTERNAL on a bad value. */
int cm_linsolver_set_block(cm_linsolver *s, int nb);
int cm_linsolver_set_iter(cm_linsolver *s, double rtol, int max_iter, int restart);
/* CM_LS_CPR_AMG: pressure column of every block (n / nb entries, each in -1..nb-1; NULL = 0
 * for every block) and, per block, dP/dx of that unknown (> 0; NULL = 1 everywhere: the
 * unknown is the pressure itself; a temperature standing for the pressure on an
 * equilibrium curve gives dP_eq/dT), used from the next factorisation; both copied. Set
 * the block size first (changing it drops them). Others accept and ignore them. */
int cm_linsolver_set_pressure_index(cm_linsolver *s, const int *idx, const double *dpdx);
/* CM_LS_CPR_AMG: the solver of the pressure stage, from the next factorisation (others
 * accept and ignore it):
 *   CM_CPR_P_AMG   one AMG V-cycle (the default);
 *   CM_CPR_P_LU    a sparse LU (KLU) of the pressure matrix, kept on the full block pattern
 *                  (AMD ordering once, refactorisation with the previous pivot order at
 *                  every factorisation): an exact pressure solve, for the moderate sizes
 *                  where it costs no more than the AMG set-up (the graded r-z meshes, whose
 *                  AMG needed up to 27 GMRES iterations);
 *   CM_CPR_P_AUTO  the LU while it stays cheap: the AMG for good (until the block size
 *                  changes) when AMD's fill estimate exceeds 20 x nnz(A_p) or a fresh
 *                  factorisation takes more than 2000 flops a row (break-even points
 *                  measured in common/sparse.c), and for a set-up whose LU is singular.
 * CM_ERR_INTERNAL on another value. */
/* CM_LS_CPR_AMG with the AMG pressure stage: up to max_reuse set-ups after a fresh one
 * keep its hierarchy (built for an earlier pressure matrix) instead of building anew,
 * while the same blocks carry a pressure and every CPR attempt on it converged within
 * 1.5 x (+ 2) the GMRES iterations of the first solve on it (else the next set-up is
 * fresh). The solution's accuracy is unchanged (the true residual is tested); the
 * preconditioner, so the iterates, differ within the tolerance. 0 (the default) builds at
 * every factorisation. Each call also makes the next set-up fresh (a caller marks a new
 * time step with it). CM_ERR_INTERNAL when max_reuse < 0. Others accept and ignore it. */
int cm_linsolver_set_pressure_reuse(cm_linsolver *s, int max_reuse);
/* CM_LS_ILU_GMRES and CM_LS_CPR_AMG: keep = 1 keeps each GMRES cycle's preconditioned vectors
 * (above: one preconditioner application fewer a cycle, up to restart * n more memory; the
 * iterates change by rounding), 0 (the default) does not. CM_ERR_INTERNAL on another value.
 * Others accept and ignore it. */
int cm_linsolver_set_gmres_keep(cm_linsolver *s, int keep);
/* CM_LS_ILU_GMRES and CM_LS_CPR_AMG: the block ILU's own ordering and fill, from the next
 * factorisation (the matrix, the CPR stage and GMRES keep the caller's numbering):
 *   - perm (nbr = n / nb entries, a permutation: perm[new] = old block), NULL: natural; the
 *     factor is computed and applied in that order of block rows and columns;
 *   - level 0..8: block ILU(level), the pattern's fill by the symbolic level rule (Saad
 *     2003, 10.3.3); 0 (default) = ILU(0) on the block pattern of A.
 * Neither set: the earlier factorisation bit for bit. CM_ERR_INTERNAL on a bad argument (the
 * permutation is checked: every block once). */
int cm_linsolver_set_ilu_order(cm_linsolver *s, const int *perm, int nbr);
int cm_linsolver_set_ilu_fill(cm_linsolver *s, int level);
/* CM_LS_ILU_GMRES and CM_LS_CPR_AMG: single = 1 applies the block-ILU factors rounded to
 * single precision (factored in double; the sweeps accumulate in double), from the next
 * factorisation: half the bytes a preconditioner application reads. GMRES, its operator and
 * its true-residual test stay in double, so only the preconditioner changes. 0 (default). */
int cm_linsolver_set_ilu_single(cm_linsolver *s, int single);
/* Blocks of the last successful block-ILU factorisation (its pattern, fill included); 0 before. */
long cm_linsolver_ilu_blocks(const cm_linsolver *s);
typedef enum { CM_CPR_P_AMG = 0, CM_CPR_P_LU = 1, CM_CPR_P_AUTO = 2 } cm_cpr_pressure;
int cm_linsolver_set_pressure_solver(cm_linsolver *s, cm_cpr_pressure k);
/* CM_LS_CPR_AMG: the decoupling weights w_i of the pressure stage, from the next
 * factorisation (others accept and ignore it):
 *   CM_CPR_W_QUASI  quasi-IMPES, w_i^T = row p_i of D_ii^-1 (the default);
 *   CM_CPR_W_TRUE   true-IMPES, w_i^T = row p_i of Acc_i^-1, Acc_i = sum_j A_ji (the block
 *                   column sums: in a conservative finite-volume Jacobian the flux
 *                   derivatives cancel and leave the accumulation derivatives), normalised to
 *                   a unit pressure diagonal like the quasi-IMPES rows; a block whose Acc_i
 *                   needs a perturbed pivot keeps the quasi-IMPES weights. The pressure
 *                   matrix is then close to a diffusion operator (the flux derivatives of the
 *                   phases summed with the accumulation's weights).
 * CM_ERR_INTERNAL on another value. */
typedef enum { CM_CPR_W_QUASI = 0, CM_CPR_W_TRUE = 1 } cm_cpr_weights;
int cm_linsolver_set_pressure_weights(cm_linsolver *s, cm_cpr_weights w);
/* CM_LS_CPR_AMG with the AMG pressure stage: nu symmetric Gauss-Seidel sweeps before and
 * nu after the coarse correction on every level of the V-cycle (amg.h's nu_pre, nu_post),
 * from the next set-up (a fresh hierarchy). Default: amg.h's (1, 1).
 * CM_ERR_INTERNAL unless 1 <= nu <= 8. Others accept and ignore it. */
int cm_linsolver_set_pressure_sweeps(cm_linsolver *s, int nu);
/* Totals since create, for measurements: solves, and GMRES iterations of every attempt
 * (a stopped CPR attempt and its ILU retry both count); 0 for the direct backends. */
void cm_linsolver_totals(const cm_linsolver *s, long *solves, long *gmres_iters);
/* CM_LS_SAAMG: the rigid-body modes (saamg.h): unknown i is component comp[i] (0..dim-1) of
 * node node[i] (0..nnode-1, or -1: a shared dof, translation only), xyz dim coordinates per
 * node; rotations 0 for axisymmetric models (translations only). Copied; used from the next
 * set-up; node NULL clears them. Others accept and ignore them. */
int cm_linsolver_set_modes(cm_linsolver *s, const int *node, const int *comp, int nnode, int dim, int rotations,
                           const double *xyz);
/* Statistics of the last solve: iterations (0 for the direct backends), relative
 * residual reached (scaled norm above; 0 for the direct backends) and the number of
 * pivots the last factorisation perturbed. Any pointer may be NULL. */
void cm_linsolver_stats(const cm_linsolver *s, int *iters, double *rel_residual, long *perturbed);

#endif
