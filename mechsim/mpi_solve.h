/*
 * mpi_solve.h - mechsim's quasi-static equilibrium on a slab partition (mpi_part.h) with
 * PETSc: the MPI flavour's ms_model_solve (model.h states the contract; solve.c is the
 * serial one, whose residual, load stepping, sub-step halving, collapse rule and FLAC
 * unbalanced-force ratios this follows step by step, every decision taken on globally
 * reduced values so all ranks take the same path).
 *
 * Each rank integrates its own zones with mechsim's element and material code (element.h,
 * the material tables of mat_ops.h, mat_elastic.h) and adds their tangents into one PETSc
 * MATAIJ (MPIAIJ on several ranks) with MatSetValues(ADD_VALUES): rows of the ghost layer go
 * to their owner at assembly. Unknowns are every node's dim components (owned rows
 * contiguous, block size dim); a prescribed component keeps its diagonal and loses its
 * off-diagonal entries (its correction is 0), so the near-null space is the rigid-body modes
 * of the node coordinates (MatNullSpaceCreateRigidBody; translations only in r-z). The solve
 * is KSPCG when every material is elastic (or plasticity = false; the tangent is then
 * symmetric), else right-preconditioned KSPGMRES (non-associated Mohr-Coulomb), with PCGAMG;
 * the PETSc options database overrides both (-ksp_type, -pc_type hypre, -ksp_rtol ...).
 * The relative tolerance is on the unpreconditioned residual: the caller's (--rtol,
 * -ksp_rtol), or by default each Newton correction's own, 1e-2 x the ratio target / the ratio
 * now within [1e-10, 1e-4] (inexact Newton); a call's first solve starts from the last call's
 * first correction, scaled to minimise the residual (mpi_solve.c newton_eta, guess_set). An elastic stiffness is
 * declared SPD (MAT_SPD: GAMG's eigenvalue estimates take CG; -mechsim_spd 0 does not). A non-linear model's tangent
 * is preconditioned by GAMG on the ELASTIC stiffness of the zones' current moduli (assembled
 * once a solve, SPD, set up once; -mechsim_pc_elastic 0: GAMG on the tangent itself, reused
 * over Newton iterations while the Krylov iterations stay low): an AMG built on a perfectly
 * plastic tangent aggregates badly where zones yield (docs/scaling.md 3).
 *
 * State: the model's arrays are held whole on every rank; this solve reads and writes only
 * the owned zones' Gauss points and moduli and the owned (and ghost) nodes' displacements.
 * ms_mpi_gather_state() brings every rank's part to rank 0 for the serial writers (SAV,
 * summary, histories). Not supported yet: platen boundaries (CM_ERR_INPUT).
 * Every function is collective.
 */
#ifndef MS_MPI_SOLVE_H
#define MS_MPI_SOLVE_H

#include "mechsim/model.h"
#include "mechsim/mpi_part.h"

/* What one solve leaves for the next (mechsim serve keeps one for its whole life): a linear
 * model's assembled stiffness and its AMG hierarchy, or a non-linear model's elastic
 * preconditioning matrix and its hierarchy, reused by the next solve when the owned zones'
 * moduli (K, G, cohesion) and the prescribed components are bit for bit the same, rebuilt
 * otherwise (then a coupled call pays forces and Krylov only, no assembly or set-up). A
 * non-linear model's P and hierarchy are also kept when only the moduli differ (a coupled
 * call's import changes them): stale, the tangent assembled as always, P rebuilt at the current
 * moduli once a solve needs more than 1.25 x + 5 the Krylov iterations of the solve after its
 * set-up, or fails (-mechsim_pc_stale 0: rebuilt whenever a modulus differs). */
typedef struct ms_mpi_keep ms_mpi_keep;
int ms_mpi_keep_create(ms_mpi_keep **out);
void ms_mpi_keep_free(ms_mpi_keep *k);

typedef struct {
    double rtol;        /* KSP relative tolerance (<= 0: the Newton rule above) */
    ms_mpi_keep *keep;  /* NULL: nothing kept */
} ms_mpi_opts;

typedef struct {
    long ksp_its;       /* Krylov iterations, all Newton iterations */
    int ksp_solves;
    int pc_setups;      /* AMG set-ups (a Mohr-Coulomb solve reuses one over Newton iterations) */
    double assemble_s;  /* element integration + matrix assembly, this rank */
    double setup_s;     /* PC set-up (GAMG hierarchy) */
    double ksp_s;       /* Krylov iterations */
    double integrate_cpu_s; /* CPU time of this rank's element integration and MatSetValues alone */
    double assemble_cpu_s, setup_cpu_s, ksp_cpu_s;  /* CPU time of the phases above, this rank */
    char ksp_type[32], pc_type[32];
} ms_mpi_stats;

/* Solve to equilibrium (ms_model_solve's contract; ratio_target <= 0 / max_newton <= 0: the
 * model's). info and st may be NULL. */
int ms_mpi_solve(ms_model *m, const ms_mpi_part *p, const ms_mpi_opts *o, double ratio_target,
                 int max_newton, ms_solve_info *info, ms_mpi_stats *st);

/* The unbalanced-force ratios of the state as it stands (ms_model_unbalanced). */
int ms_mpi_unbalanced(ms_model *m, const ms_mpi_part *p, double ratio[3]);

/* Every rank's owned Gauss point state and displacements into rank 0's model. */
int ms_mpi_gather_state(ms_model *m, const ms_mpi_part *p);
/* The same into every rank's model (mechsim serve: every rank then holds the whole state,
 * as the serial program does, for the batch commands that follow). */
int ms_mpi_allgather_state(ms_model *m, const ms_mpi_part *p);
/* The porosity update after an equilibrium (coupling.h: ms_coupling_update_porosity) on the
 * owned zones of each rank, agreed, then the updated porosity, volumetric strain and pore
 * pressure of every zone (poro, ev_last, pp_last) gathered into rank 0 (all = 0) or every
 * rank (all = 1); the owned zones' Gauss point state must be current on each rank. Rank 0
 * updating every zone of the gathered state was 4 % of its instructions at 24^3
 * (callgrind) and the same on one rank as on two. */
int ms_mpi_update_porosity(ms_model *m, const ms_mpi_part *p, int all);

#endif
