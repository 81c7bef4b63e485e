/*
 * fs_output.h - what a flowsim run leaves in its output folder:
 *   results.h5   mesh + cell fields at every output time (exchange series format)
 *   results.xmf  XDMF sidecar so ParaView opens results.h5
 *   history.csv  monitor cells, every accepted step (time_s, then per monitor P, T, S...)
 *   steps.csv    per-step log: step, time_s, dt_s, Newton iterations, cuts, switches
 *   restart.h5   the state at the last output (fs_restart.h)
 *   summary.json the run's report (docs/architecture.md section 6)
 * Only fields the scene's physics produce are written (no temperature in an isothermal
 * run, no hydrate or ice saturation where they cannot exist).
 */
#ifndef FS_OUTPUT_H
#define FS_OUTPUT_H

#include "fs_sim.h"
#include "common/fsutil.h"
#include "common/json.h"
#include "fs_production.h"

#include <stdio.h>

typedef struct fs_output fs_output;

/* io: the options of every file the output writes (common/fsutil.h; copied; NULL: durable). */
int fs_output_create(const fs_model *m, const char *dir, const cm_io *io, fs_output **out);
void fs_output_free(fs_output *o);
/* Record a step in history.csv and steps.csv (called after every accepted step). */
int fs_output_step(fs_output *o, fs_sim *s);
/* Write the fields at the current time into results.h5: the step is appended in place and
 * committed (exchange/series.h), not the file copied. */
int fs_output_fields(fs_output *o, fs_sim *s);
/* Close results.h5, write the restart, XDMF and summary.json. rc/msg: the run's status. */
int fs_output_finish(fs_output *o, fs_sim *s, int rc, const char *msg, double wall_total_s);
/* The run's production account (fs_production.h): started at the first fields or step
 * written; NULL before. history.csv carries its columns when the scene has wells,
 * summary.json its "production" object always. */
const fs_production *fs_output_production(const fs_output *o);
double fs_output_io_s(const fs_output *o);
/* Verification error norms to put into summary.json (name, l2_rel, linf_rel). */
int fs_output_add_error(fs_output *o, const char *name, double l2_rel, double linf_rel);
/* history.csv's and steps.csv's header lines, and one monitor's history.csv columns (v and
 * state: the monitor cell's); shared with the MPI flavour's rank 0 (flowsim/mpi_output.c). */
void fs_output_history_header(FILE *hist, FILE *steps, const fs_model *m);
void fs_output_history_monitor(FILE *hist, const fs_model *m, const fs_sec *v, int state);
/* The summary.json members every flowsim run writes after ex_summary_begin_run (exchange/
 * summary.c's schema): version, scene, wall_s, counts, balance_rel, balance_cumulative_rel.
 * Shared by the serial output and the MPI flavour's rank 0 (flowsim/mpi_output.c). */
void fs_output_summary_run(cm_json *j, const fs_model *m, const fs_sim *s, double wall_total_s, double io_s);
/* Monitor i's keys in summary.json's "results": gas pressure, T, S_H, S_I, salt (those the
 * physics has) and the phase state's name; v and state: the monitor cell's. */
void fs_output_monitor_json(cm_json *j, const fs_model *m, int i, const fs_sec *v, int state);

#endif
