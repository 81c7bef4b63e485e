/*
 * fs_snap.h - a simulation's state as a restart file holds it, in memory: the values
 * fs_restart_write() puts in the file and fs_restart_read() sets (flowsim/fs_restart.h:
 * primary variables, phase states, the cell references, time and dt, the cumulative
 * balance terms, the counters). flowsim serve's start states and accepted state
 * (flowsim/main.c serve_cache; the MPI flavour's, flowsim/mpi_serve.c): a state taken from
 * one simulation and applied to a fresh one (fs_sim_create or fs_sim_part_create_bare, then
 * fs_sim_init) gives that simulation what fs_restart_read() of the first one's restart file
 * gives, bit for bit (the file stores the doubles as they are; docs/architecture.md 8).
 */
#ifndef FS_SNAP_H
#define FS_SNAP_H

#include "fs_sim.h"

#define FS_SNAP_NCR 9 /* cellref columns: phi_ref p_ref t_ref comp expan kfac pc_scale use_peff t_fixed */

typedef struct {
    int n;              /* cells */
    double *pv;         /* n x FS_NEQ_MAX */
    int *st;            /* n */
    double *cr;         /* n x FS_SNAP_NCR: the restart file's cellref columns */
    double t, dt, cum[2 * FS_NEQ_MAX];
    long long kc[5];    /* newton, cuts, switches, oscillation locks, steps */
    double kb[2 * FS_NEQ_MAX];
} fs_snap;

/* s's state into *o (its arrays allocated; *o need not be initialised). CM_ERR_NOMEM. */
int fs_snap_take(fs_sim *s, fs_snap *o);
/* Arrays for n cells (zeroed scalars): a state to be filled by the caller (the MPI
 * flavour's broadcast). CM_ERR_NOMEM. */
int fs_snap_alloc(int n, fs_snap *o);
/* On a fresh simulation of the same model (fs_sim_init done), what fs_restart_read() does
 * with the file's values, in its order (the secondaries of every cell: fs_sim_refresh). */
int fs_snap_apply(const fs_snap *sn, fs_sim *s);
/* Frees the arrays; *sn zeroed (a zeroed or freed one may be freed again). */
void fs_snap_free(fs_snap *sn);

#endif
