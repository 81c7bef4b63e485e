/*
 * fs_sim_parts.h - the per-cell and per-connection terms of fs_sim.c's residual, for a
 * caller that assembles the residual and the Jacobian of a subset of the cells itself (the
 * MPI flavour, flowsim/mpi_sim.h). They are fs_sim.c's own functions (local_terms,
 * conn_flux, increment), so the physics is the serial program's, term for term:
 *   R_c = fs_sim_part_local(c, v_c) + dt sum_{e: c = c1} F_e - dt sum_{e: c = c2} F_e,
 * F_e = fs_sim_part_flux(e, v_c1, v_c2) (fs_sim.h states the discretisation). The local
 * terms read the step's old accumulation and dt that fs_sim_step_begin set, the sources'
 * rates over the step (fs_sim_part_source_rates, once a Newton attempt, as fs_sim.c's newton)
 * and each rate well's mobility sum (fs_sim_part_well_msum: the caller sums fs_well_mobility
 * over every cell of the well at the current iterate, over all ranks, before the residual, as
 * fs_sim.c's well_sums). Pure functions of their arguments and the simulation's read-only
 * state, except the two setters.
 */
#ifndef FS_SIM_PARTS_H
#define FS_SIM_PARTS_H

#include "fs_sim.h"

/* Cell c's accumulation change, boundary-face fluxes and sources (kg, J per equation, over
 * the step) at secondaries v: R[0..neq). */
void fs_sim_part_local(const fs_sim *s, int c, const fs_sec *v, double *R);
/* Flux across connection e from its c1 (secondaries a) to its c2 (b), kg/s, W: F[0..neq). */
void fs_sim_part_flux(const fs_sim *s, int e, const fs_sec *a, const fs_sec *b, double *F);
/* The numerical Jacobian's increment of PV j of cell c at its current PVs (signed). */
double fs_sim_part_increment(const fs_sim *s, int c, int j);
/* The secondaries of every cell (writable: a caller that updates PVs keeps them current). */
fs_sec *fs_sim_part_secs(fs_sim *s);
/* Free the serial Jacobian, its slots and its linear solver (a caller that assembles its
 * own system does not need them; ~1 KB a cell in 3-D): after it fs_sim_step and
 * fs_sim_iterate must not be called; fs_sim_free still may. */
void fs_sim_part_drop_linear(fs_sim *s);
/* fs_sim_create without the serial Jacobian and its solver (as if dropped at once: the MPI
 * flavour; its pattern cost ~0.3 s and ~90 MB a rank at 1e5 cells, built to be dropped). */
int fs_sim_part_create_bare(const fs_model *m, fs_sim **out);

/* Per well: the sum of fs_well_mobility over its cells (writable; rate wells read it). */
double *fs_sim_part_well_msum(fs_sim *s);
/* The sources' rates and injection enthalpies over [t, t + dt] (fs_sim.c source_rates). */
void fs_sim_part_source_rates(fs_sim *s);
/* fs_sim_well_rates, fs_sim_boundary_inflow and fs_sim_source_inflow over the cells in
 * [c0, c1) only, with the mobility sums as set (no well_sums): a rank's share of the global
 * figures, which the ranks' sum is. No inactive cells (the MPI flavour refuses them). */
void fs_sim_part_well_rates(const fs_sim *s, int w, int c0, int c1, double comp[FS_NEQ_MAX], double phase[2]);
void fs_sim_part_boundary_inflow(const fs_sim *s, int c0, int c1, double in[FS_NEQ_MAX]);
void fs_sim_part_source_inflow(const fs_sim *s, int c0, int c1, double in[FS_NEQ_MAX]);
/* The step control and balance the MPI flavour repeats (flowsim/mpi_sim.c), so that its
 * steps are the serial solver's: the regrowth ceiling's length in accepted steps after a cut
 * (FS_CAP_STEPS, fs_sim.h; fs_sim.c accept_step), the next output or stop time a step lands on, and equation k's
 * balance scale for an inventory inv_k and a throughput thr_k (fs_sim.c balance_scale,
 * docs/physics-flow.md 3.3). */
double fs_sim_part_next_output(const fs_sim *s);
double fs_sim_part_balance_scale(const fs_sim *s, int k, double inv_k, double thr_k);
/* Newton's 2-cycle check: pushes norm (iteration it's) into hist, the last four norms
 * newest first, and says whether they repeat with period two far from convergence (then
 * the step fails at once; fs_sim.c newton). */
int fs_sim_part_two_cycle(double hist[4], double norm, int it, double tol_rel);

#endif
