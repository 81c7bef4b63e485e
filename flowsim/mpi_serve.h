/*
 * mpi_serve.h - `mpiexec -n N bin-mpi/flowsim serve SCENE`: the coupler's persistent flow
 * worker ([coupling] ranks_flow = N) on a cell partition (mpi_part.h, mpi_sim.h), speaking
 * the serial `flowsim serve`'s protocol (flowsim/main.c; exchange/cmdline.h): one call a
 * line on rank 0's stdin (step's options after SCENE, or `save STATE [--no-sync] [--accepted]`), one
 * reply line on rank 0's stdout, ok | error CODE MESSAGE; EOF or `quit` ends it (exit 0).
 *
 * A call, on every rank (the line is broadcast): a fresh simulation of the scene's model
 * (fs_sim_part_create_bare + fs_sim_init, as `flowsim step` without the serial solver), the start state read from --state by
 * every rank (fs_restart_read: a small file read N times), the --mech update read and queued
 * by every rank (fs_couple_import; applied to the whole mesh at the step's start), then whole
 * steps to --to with the parallel Newton step (fs_mpi_sim_step), the production account
 * reduced over the ranks (fs_mpi_sim_production). Then the owned cells' primary variables,
 * states and secondaries are gathered on rank 0, which alone writes the state file
 * (fs_restart_write), the flow->mech export (fs_couple_export) and the call's summary with
 * the serial schemas: rank 0 gathers and writes, the whole mesh once a call, at this size
 * (the coupled scenes of cases/: 1e2-1e5 cells) cheaper than a collective file. With
 * --defer-save rank 0 keeps the gathered state for the `save` line (it stays kept). Not
 * served here (error 2 replies): --newton and --iterate (the per-iteration coupling: the
 * serial worker's). No start-state cache (the serial serve's): every call reads its --state
 * FILE. Every rank returns the same code.
 *
 * The accepted state (the serial serve's meaning, flowsim/main.c; docs/architecture.md 8):
 * every rank holds it whole, as the values a restart file holds (fs_snap.h), which is what
 * every rank has after reading a --state file. `--state FILE` makes the state read the
 * accepted one (each rank takes its own copy); `--accept`, first in its call, makes rank 0's
 * kept end state (the owners' values, gathered) the accepted one, broadcast to every rank
 * (one broadcast a coupled step); `--state -` starts every rank from it (fs_snap_apply on the
 * fresh simulation: fs_restart_read's steps without the file); `save STATE --accepted`: rank
 * 0 writes it (a simulation made for it: the file the serial worker writes).
 *
 * Frames (the in-memory exchange, exchange/cmdline.h, exchange/xblock.h), as the serial
 * serve: a `frame LEN` line and its bytes, read by rank 0 and kept for the next line only;
 * on a step line rank 0 decodes it (ex_xblock_decode: a damaged block is refused, error 2,
 * never trusted), broadcasts the bytes, and every rank decodes its copy for `--mech -`
 * (fs_couple_import_block); `--mech -` without a frame is error 2. `--export -`: rank 0
 * encodes the flow->mech block of the gathered state and sends it as a frame before `ok`.
 * The other ranks wait for the next line in 1 ms naps (common/mpi_bcast.h). The closing log
 * line counts the frames received and sent.
 */
#ifndef FS_MPI_SERVE_H
#define FS_MPI_SERVE_H

#include <mpi.h>
#include "flowsim/fs_model.h"

/* Serve on comm with model m (built on every rank); rtol: a fixed KSP tolerance (<= 0: the
 * serial forcing). Exit code: 0 at EOF or quit, 1 when the reply channel cannot be set up. */
int fs_mpi_serve(MPI_Comm comm, fs_model *m, double rtol);

#endif
