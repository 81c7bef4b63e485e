/*
 * fs_sim.h - the flow simulation: state of every cell, the fully implicit residual of
 * the integral-finite-difference balance equations, Newton-Raphson with a numerical
 * Jacobian, and time stepping with growth and cuts.
 *
 * Discretisation (TOUGH2/T+H, docs/physics-flow.md 3.2): for cell n and component k,
 *   R_n^k = V_n (M_n^k(t+dt) - M_n^k(t)) + dt sum_m A_nm F_nm^k - dt V_n q_n^k = 0,
 * with F_nm from n to m: Darcy flux of each mobile phase with harmonic interface
 * permeability and full upstream weighting of mobility, composition and enthalpy;
 * gravity through the saturation-weighted phase density; heat by harmonic-mean
 * conduction plus advection. Dirichlet boundary faces are ghost cells at the face.
 * Newton (docs/physics-flow.md 3.3): forward-difference Jacobian with increments
 * 1e-8 max(|x|, scale) in the direction that keeps the phase state, state frozen while
 * perturbing; convergence when every |R_n^k| <= tol_rel V_n max(|M_n^k|, floor_k), the
 * global balance |sum_n R_n^k| <= balance_tol_rel * scale^k and the run's closure after the
 * step, |inventory change since the start - cumulative net inflow|, too (scale^k: the
 * largest inventory, initial inventory or throughput, at least the cells' summed floors;
 * the scale the summary reports both with: docs/physics-flow.md 3.3). The run's inventory
 * error then stays within balance_tol_rel however many steps it takes. Time steps grow
 * after easy steps and are cut on failure; after a cut they stay below half the failed
 * length for a few steps (docs/physics-flow.md 3.4).
 */
#ifndef FS_SIM_H
#define FS_SIM_H

#include "fs_model.h"
#include "fs_state.h"

typedef struct fs_sim fs_sim;

/* The regrowth ceiling's length: accepted steps after a cut during which a step stays below
 * half the length that failed (docs/physics-flow.md 3.4; the MPI flavour's steps too). */
#define FS_CAP_STEPS 8

typedef struct {
    long steps, newton, cuts, switches, oscillation_locks;
    double wall_newton_s, wall_linear_s, wall_jacobian_s;
    double balance_step_worst[FS_NEQ_MAX]; /* worst per-step relative discrete balance error */
    double balance_cum[FS_NEQ_MAX];        /* |inventory change - net inflow| / inventory, run */
} fs_counters;

int fs_sim_create(const fs_model *m, fs_sim **out);
void fs_sim_free(fs_sim *s);

/* s made equal to p, a simulation of the same model between steps (flowsim serve: p
 * made once by fs_sim_create + fs_sim_init, s a used one), without the set-up of
 * fs_sim_create (the Jacobian pattern, the solver's analysis) or fs_sim_init: every value
 * and array of p copied into s's buffers, s's linear solver as new. What s then computes
 * is bit for bit what a copy made by fs_sim_create + the calls that made p computes.
 * CM_ERR_INTERNAL for another model's or a mid-step p. */
int fs_sim_reset(fs_sim *s, const fs_sim *p);

/* s takes ls, a linear solver of another simulation of the same model (the same
 * Jacobian pattern), with what its factorisations left (KLU: the pivot order its next
 * factorisation reuses), and gives back its own (NULL: s then solves nothing until
 * fs_sim_reset or another swap gives it one). flowsim serve's warm start carries the last
 * call's solver to the next call of the same step with it. */
cm_linsolver *fs_sim_swap_solver(fs_sim *s, cm_linsolver *ls);

/* Set the initial state from the model ([initial]: uniform or hydrostatic). */
int fs_sim_init(fs_sim *s);

/* Advance one accepted time step (cutting dt on failure). CM_NOT_CONVERGED when the
 * step cannot converge after max_cuts cuts; the message names cell, state, residual. */
int fs_sim_step(fs_sim *s);

/* The same step a few Newton iterations at a time (the coupler's per-iteration hook;
 * `flowsim step --newton K`). fs_sim_step_begin takes the start-of-step snapshot (old-time
 * accumulation, inventory), applies a queued mechanics update and fixes dt (landing on the
 * stop or output time). fs_sim_iterate takes at most n_iter Newton iterations from the
 * current PVs; *norm is the scaled residual norm last seen; *converged = 1 when the step
 * met both tolerances, and it is then accepted exactly as fs_sim_step accepts it (time
 * advanced, balances counted, next dt). No cut is made here: CM_NOT_CONVERGED once
 * newton_max iterations are spent; the caller restores and retries with a smaller dt.
 * fs_sim_step_continue(s, k): the PVs were replaced by an iterate that already took k
 * iterations (read from a file after fs_sim_step_begin, then fs_sim_refresh). */
int fs_sim_step_begin(fs_sim *s);
/* The same with Newton's first iterate set to pv, st (n x FS_NEQ_MAX values, n states: a warm
 * start's recorded end state), the secondaries computed once, at it: as fs_sim_step_begin,
 * then the PVs and states replaced and fs_sim_refresh, without the refresh at the state that
 * a queued mechanics update needs there. */
int fs_sim_step_begin_from(fs_sim *s, const double *pv, const int *st);
/* Phase switches of each cell in the step in progress (the oscillation lock's memory;
 * an iterate file carries it). */
int *fs_sim_flips(fs_sim *s);
int fs_sim_iterate(fs_sim *s, int n_iter, int *converged, double *norm);
void fs_sim_step_continue(fs_sim *s, int iters_done);


double fs_sim_time(const fs_sim *s);
double fs_sim_dt(const fs_sim *s);       /* the next step's length */
double fs_sim_dt_last(const fs_sim *s);  /* the last accepted step's length */
void fs_sim_set_counters(fs_sim *s, const fs_counters *k);
const fs_counters *fs_sim_counters(const fs_sim *s);
const fs_model *fs_sim_model(const fs_sim *s);
int fs_sim_n_cells(const fs_sim *s);
const fs_sec *fs_sim_sec(const fs_sim *s, int cell);
int fs_sim_cell_state(const fs_sim *s, int cell);
/* Primary variables, FS_NEQ_MAX slots per cell (the first neq used). */
double *fs_sim_pv(fs_sim *s);
int *fs_sim_states(fs_sim *s);
/* Recompute secondaries after external changes to PVs/states (restart). */
int fs_sim_refresh(fs_sim *s);
void fs_sim_set_time(fs_sim *s, double t_s, double dt_s);
void fs_sim_set_steps(fs_sim *s, long steps);
/* Cumulative inventories (kg, kg, J) and net inflow since the start. */
void fs_sim_inventory(const fs_sim *s, double inv[FS_NEQ_MAX]);
void fs_sim_get_cum(const fs_sim *s, double inv0[FS_NEQ_MAX], double inflow[FS_NEQ_MAX]);
void fs_sim_set_cum(fs_sim *s, const double inv0[FS_NEQ_MAX], const double inflow[FS_NEQ_MAX]);
/* Mechanics coupling. The porosity of cell c becomes
 *   phi = phi_mech exp((c_fs (p - p_mech) + c_T (T - T_mech)) / phi_mech)
 *       ~ phi_mech + c_fs (p - p_mech) + c_T (T - T_mech),
 * p the effective pore pressure, where phi_mech, p_mech, T_mech are the porosity of the
 * last mechanical equilibrium and the p, T it was solved for; c_fs = b^2/K_dr is the
 * fixed-stress pore compressibility (Jacobian scheme; NULL: 0, the lagged porosity of the
 * time-step and iterative schemes), c_T the thermal term. Permeability and capillary
 * pressure are scaled by kfac and pc_scale. NULL arrays leave the value as it is. */
typedef struct {
    const double *phi, *p_ref, *t_ref, *c_fs, *c_t, *kfac, *pc_scale;
} fs_mech_update;
/* Queue an update: applied at the start of the next step, after the old-time
 * accumulation has been taken with the previous porosity (so the pore-volume change
 * between calls enters the mass balance as a real change of storage). */
int fs_sim_queue_mech(fs_sim *s, const fs_mech_update *mu);
/* Per-cell coupling state, for the restart file. */
fs_cellref *fs_sim_cellrefs(fs_sim *s);
/* Flows at the current state, i.e. after an accepted step the fully implicit rates its
 * balance used (the step's flow is dt times these). fs_sim_well_rates: production of well w
 * (kg/s, W; > 0 out of the rock) per equation and per phase (aqueous, gas mass);
 * fs_sim_boundary_inflow: net inflow through the Dirichlet faces; fs_sim_source_inflow: net
 * inflow of all [source] and [well] terms (kg/s, W; > 0 into the rock). */
void fs_sim_well_rates(const fs_sim *s, int w, double comp[FS_NEQ_MAX], double phase[2]);
void fs_sim_boundary_inflow(const fs_sim *s, double in[FS_NEQ_MAX]);
void fs_sim_source_inflow(const fs_sim *s, double in[FS_NEQ_MAX]);
/* [source] i's terms alone (kg/s, W; > 0 into the rock): a producing source's are < 0. */
void fs_sim_source_rates(const fs_sim *s, int i, double in[FS_NEQ_MAX]);
/* For tests of the Jacobian: the residual of the step in progress (fs_sim_step_begin) at the
 * current PVs (fs_sim_refresh after changing them), n * neq values cell-major, and with
 * J != NULL the Jacobian Newton solves with there (rows and columns in the same order;
 * struct cm_sparse, common/sparse.h). Both stay owned by s, valid until its next call. */
int fs_sim_linearise(fs_sim *s, const double **R, struct cm_sparse **J);
/* Stop time of the next steps (default: the scene's end time). */
void fs_sim_set_stop(fs_sim *s, double t_stop_s);
/* Whether steps land on the scene's [output] times (default 1). A caller that owns the step
 * (flowsim step --newton: one step to --to) turns it off. */
void fs_sim_set_output_landing(fs_sim *s, int on);

/* Upstream weight (0..1) of cell a in the Darcy flux of one phase between cells a and b, for
 * the phase potential difference dphi = Phi_b - Phi_a (Pa) and the two mobilities (>= 0):
 * 0.5 (1 - tanh(dphi / u)), full upstream beyond a few u, C-infinity at stagnation; the
 * width u (Pa) is 5 for equal mobilities and falls smoothly to 0.05 as one of them vanishes
 * (u = 0.05 + 4.95 * 4 lam_a lam_b / (lam_a + lam_b)^2; why in fs_sim.c). */
double fs_upstream_weight(double dphi, double lam_a, double lam_b);

#endif
