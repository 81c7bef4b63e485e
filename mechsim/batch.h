/*
 * batch.h - the FLAC3D.INI-style command file of a geomechanical call (histories: history.h).
 *
 * One command a line; ';' or '#' starts a comment (to the end of the line); blank lines
 * are ignored. Paths are taken as written (relative ones from the working directory).
 *   restore FILE                 load a SAV (replaces the model); `restore -`: a copy of the
 *                                session's accepted model (`accept`), what a restore of its
 *                                SAV would give (ms_sav_clone); none: CM_ERR_INPUT
 *   accept                       a copy of the current model becomes the session's accepted
 *                                model (mechsim serve keeps it between batches: the coupler's
 *                                accepted step, whose SAV is written only at checkpoints)
 *   import FILE                  flow->mech exchange file: pore pressure and temperature
 *                                targets, hydrate/ice saturations (moduli at once)
 *   solve [ratio=R] [steps=N]    equilibrium; R the ratio target (default the SAV's),
 *                                N the Newton iteration cap per sub-step
 *   export FILE                  mech->flow exchange file
 *                                (FILE `-` for import and export: mechsim serve's frames, below)
 *   save FILE                    write the SAV (atomic)
 *   results FILE                 write a results file (mesh + fields) and its .xmf
 *   history NAME QUANTITY [zone=N | node=N]   record QUANTITY after every solve:
 *        ratio, settlement_max, plastic_zones (global); disp_x, disp_y, disp_z (node);
 *        stress_xx..stress_zx, stress_eff_xx..stress_eff_zx, pore_pressure, temperature,
 *        bulk_modulus, shear_modulus, cohesion, vol_strain, porosity (zone)
 *   print ratio | summary | history | zone N | node N      to standard output
 * The whole file is parsed before anything runs: an unknown command, a missing or extra
 * argument, an unknown key or a bad number is CM_ERR_INPUT "FILE:LINE: ..." (exit 2) and
 * nothing is executed. At run time a failing command stops the file with its line in the
 * message (a solve, export, save or results after a `restore` names that SAV too); a
 * failed solve (collapse) is CM_NOT_CONVERGED and later commands (a `save`) do not run, so
 * the last good SAV is never overwritten. A rejected `restore` or `import` (a damaged file,
 * exit 2) likewise stops the file before any save or export.
 */
#ifndef MS_BATCH_H
#define MS_BATCH_H

#include "mechsim/model.h"
#include "mechsim/solve.h"
#include "common/fsutil.h"
#include "exchange/xblock.h"

typedef struct {
    double mech_s, io_s;     /* wall time in solves and in file commands */
    int n_solves;
} ms_batch_stats;

/* A session: what is kept between the batch files one process runs (mechsim serve): the
 * solver workspace (solve.h: the stiffness pattern and the UMFPACK analysis) and, when
 * restore_cache is on, the last SAV restored or saved. With the cache, `restore` of a file
 * whose bytes are those of the last SAV restored (or saved) copies the model read then
 * (ms_sav_clone) instead of parsing the file again. */
typedef struct ms_session ms_session;
int ms_session_create(int restore_cache, ms_session **out);
/* The options of every file the session's batches write (durability, the fault table:
 * common/fsutil.h; copied; NULL or never set: durable, none). */
void ms_session_set_io(ms_session *s, const cm_io *io);
void ms_session_free(ms_session *s);
/* mechsim serve's in-memory exchange (exchange/xblock.h): `import -` takes the block set
 * here (not owned; NULL: none, then `import -` is bad input), `export -` leaves its block for
 * ms_session_take_pipe_out (the caller owns it then; NULL: none). */
void ms_session_set_pipe_in(ms_session *s, const ex_xblock *b);
ex_xblock *ms_session_take_pipe_out(ms_session *s);
/* A session of mechsim serve (on): `export -` leaves its block for the caller; otherwise
 * (a batch run alone, the default) `export -` is bad input. */
void ms_session_set_serving(ms_session *s, int on);

/* The MPI flavour's hooks (mechsim/mpi_serve.c; the serial programs never set them): every
 * rank runs the same batch file in its own session; solve replaces ms_model_solve_with and
 * results ms_io_write_results (NULL: those); agree (NULL: none) is called on every rank with
 * the status of the parse and of every command and returns the one all ranks agreed on, so
 * they stop together; writer = 0 on the ranks that neither write export/save files nor print
 * (rank 0 writes them). */
typedef struct {
    void *ctx;
    int (*solve)(void *ctx, ms_model *m, double ratio_target, int max_newton, ms_solve_info *si);
    int (*results)(void *ctx, ms_model *m, const char *path, const cm_io *io);
    int (*agree)(void *ctx, int rc);
    int writer;
} ms_session_hooks;
/* Copied; NULL: the serial behaviour. */
void ms_session_set_hooks(ms_session *s, const ms_session_hooks *h);

/* Run a batch file in session s. *model (may point to NULL) is the current model on entry
 * and exit; the caller frees it. */
int ms_batch_run_in(ms_session *s, const char *path, ms_model **model, ms_batch_stats *stats);
/* The same in a session of its own, no restore cache (`mechsim batch`). */
int ms_batch_run(const char *path, const cm_io *io, ms_model **model, ms_batch_stats *stats);

#endif
