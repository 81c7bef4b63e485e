/*
 * mpi_serve.h - `mpiexec -n N bin-mpi/mechsim serve` and `... batch FILE`: the serial
 * program's persistent worker and batch call (main.c, batch.h) on the MPI flavour, for the
 * coupler's `[coupling] ranks_mech = N` (coupler/cp_config.h).
 *
 * serve: rank 0 reads one `batch FILE [--summary PATH] [--no-sync]` a line on its stdin
 * (mpiexec forwards the coupler's channel to rank 0) and broadcasts it; every rank runs the
 * batch file in its own session (batch.h) with the MPI hooks: `solve` is ms_mpi_solve on
 * the slab partition (mpi_solve.h), after which every rank gathers the whole state
 * (ms_mpi_allgather_state) and updates the porosity as solve.c does, so the next command
 * sees the serial program's state on every rank; `results` is the collective file of
 * mpi_results.h plus rank 0's subsidence CSV; `restore` and `import` read the SAV and the
 * flow->mech file on every rank (the same bytes); `export` (mech->flow), `save`, `print`
 * and the --summary JSON are written by rank 0 alone with the serial writers, so their
 * schema is the serial program's. The status of every command is agreed by all ranks
 * (cm_mpi_agree), so they stop a file together. One reply line a request on rank 0's
 * stdout: ok | error CODE MESSAGE (exchange/cmdline.h); EOF or `quit` ends it (exit 0).
 * The batch's prints go to stderr. Frames (the in-memory exchange, exchange/cmdline.h), as
 * the serial serve: rank 0 reads a `frame LEN` line and its bytes and keeps them for the next
 * line only; on a batch line it decodes them (ex_xblock_decode: a damaged block is refused,
 * error 2, never trusted), broadcasts the bytes and every rank decodes its copy for the
 * batch's `import -`; `export -` leaves rank 0's block, sent as a frame before `ok`. The
 * other ranks wait for the next line in 1 ms naps (common/mpi_bcast.h); the closing log
 * line counts the frames. The accepted model (`accept`, `restore -`: batch.h; the coupler's
 * state_files = checkpoints) is the session's on every rank: every rank holds the whole model,
 * so `accept` is a copy of it on every rank and `restore -` a copy of that, no message.
 * batch: one file, the exit code as `mechsim batch`.
 * Both collective over comm; rtol the Krylov tolerance (<= 0: mpi_solve.h's default).
 */
#ifndef MS_MPI_SERVE_H
#define MS_MPI_SERVE_H

#include <mpi.h>

int ms_mpi_serve(MPI_Comm comm, double rtol);
/* argv: "batch" FILE [--summary PATH] [--no-sync] (ex_mech_batch_parse's). */
int ms_mpi_batch(MPI_Comm comm, double rtol, int argc, char **argv);

#endif
