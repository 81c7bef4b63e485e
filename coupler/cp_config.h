/*
 * cp_config.h - what the coupler reads from a scene: [run] time control and [coupling].
 *
 * [run]       t_end_s | t_end_d (required), dt_init_s | _d, dt_max_s | _d (flowsim's keys,
 *             read here for the coupling step; flowsim validates the section)
 * [coupling]  scheme = time-step | iterative | jacobian (jacobian; --scheme overrides)
 *             dt_init_s ([run] dt_init), dt_max_s ([run] dt_max), dt_grow (2: the next
 *             coupling step after an accepted one), dt_list_s (explicit step lengths, the
 *             last one repeated; replaces init/grow), dt_min_s (dt_init / 1e4)
 *             tol_porosity (1e-6), tol_pressure_pa (100): a step converges when the max
 *             change between successive coupling iterations of porosity and of the
 *             effective pore pressure are both within them
 *             max_iterations (30), min_iterations (2), divergence_growth (2: iterations (or,
 *             time-step scheme, steps) in a row with a growing residual / a growing
 *             sign-alternating pressure increment that count as divergence)
 *             keep_exchange = all | last (all; last keeps each step's accepted iteration only)
 *             keep_iterations = accepted | all (accepted: a step's candidate iterations share one
 *             folder, overwritten, the accepted one kept as step_N/iter_K; all: one folder each)
 *             checkpoint_steps (0), checkpoint_interval_s (10): every accepted step is committed
             atomically (rename: a killed process loses nothing); a step is also a durable
             checkpoint (fsynced with the files it names, linked as checkpoint.json, its state
             kept until the next one) every checkpoint_steps steps (0: off), once
             checkpoint_interval_s of wall time passed since the last, at the last step and at
             the end of a session (coupler/cp_rundir.h; 1 step or 0 s: every step)
             state_files = checkpoints | every_step (checkpoints): with persistent workers
             (serial or MPI) the accepted step's flow state and model stay in the workers' memory and
             are written (state/, mech/) only at the checkpoints, which are then the commits
             (progress.json); every_step: written and committed every step, as spawn workers
             always do (docs/architecture.md 10)
             mech_results = outputs | every_step (outputs): the accepted iteration's mechanics
 *             fields (step_N/iter_K/mech_results.h5, the mechanics of `exchange xdmf RUN`) in
 *             the steps that reach a time of [output] times_s | times_d and in the last step,
 *             or in every step
 *             acceleration = none | aitken | anderson | iqn-ils (none; `aitken = on | off` is the
 *             older spelling of aitken | none), aitken_initial (0.5: Aitken's first factor, the
 *             first relaxation of iqn-ils), acceleration_depth (3 columns), acceleration_reuse
 *             (0 steps for anderson, 8 for iqn-ils), acceleration_filter (1e-2; QR filter):
 *             coupler/cp_accel.h, docs/mech-coupling.md 4
 *             predictor = constant | linear (constant): a step's first porosity input is the
 *             last accepted mech_to_flow, or (linear) the intercept of flow's porosity law
 *             extrapolated in time from the last two accepted steps (coupler/cp_scheme.h
 *             cp_scheme_predict; docs/mech-coupling.md 4.5)
 *             max_retries (6), retry_cut (0.25): a step that did not converge (a child's
 *             exit 3, the coupling iteration) is retried with dt x cut; a child killed by a
 *             signal is retried once at the same dt; a child's exit 2 (bad input) or exit 1
 *             (runtime, I/O: a full disk) and the coupler's own I/O failures stop the run
 *             (the last accepted step kept, resumable), never cutting dt
 *             call_timeout_s (600): a child running longer is killed and the step retried
 *             once at the same dt
 *             mech_ratio (0: mechsim's [mechanics] ratio_target) for `solve ratio=`
 *             well_monitor (WELL, else the first [monitor]): the cell of the results
 *             bin_dir (the coupler's own folder): where flowsim and mechsim are
 *             workers = spawn | persistent (spawn): a new process for every flowsim step and
 *             mechsim batch, or one `flowsim serve` and one `mechsim serve` kept alive for the
 *             run (same files, same results; a failed or killed worker is restarted). The
 *             environment variable HBSIM_CP_WORKERS=spawn|persistent overrides the scene.
 *             ranks_mech (0): N > 0 runs the mechanics worker as `mpiexec -n N
 *             MPI_BIN_DIR/mechsim serve` (the MPI flavour, mechsim/mpi_serve.h; persistent
 *             workers), mpi_bin_dir (BIN_DIR-mpi, `make mpi`'s bin-mpi beside bin)
 *             ranks_flow (0): the same for the flow worker, `mpiexec -n N MPI_BIN_DIR/flowsim
 *             serve SCENE` (flowsim/mpi_serve.h; whole steps, not granularity = newton)
 */
#ifndef CP_CONFIG_H
#define CP_CONFIG_H

#include "common/scene.h"
#include "coupler/cp_accel.h"

typedef enum { CP_TIME_STEP = 0, CP_ITERATIVE = 1, CP_JACOBIAN = 2 } cp_scheme;

#define CP_MAX_MON 16
#define CP_MAX_DTLIST 256
#define CP_MAX_OUT 256

typedef enum { CP_WORKERS_SPAWN = 0, CP_WORKERS_PERSISTENT = 1 } cp_workers;

typedef struct {
    char label[64];
    int cell;
} cp_monitor;

typedef struct {
    char scene_name[256];
    double t_end_s, dt_init_s, dt_max_s, dt_min_s, dt_grow;
    int n_dtlist;
    double dtlist[CP_MAX_DTLIST];
    cp_scheme scheme;
    double tol_phi, tol_p_pa;
    int max_iter, min_iter, div_growth;
    cp_accel_opts accel;           /* the relaxation of the porosity passed to flow (kind NONE: none) */
    int predictor_linear;          /* predictor = linear: a step's first porosity input extrapolated
                                    * from the last two accepted steps (cp_scheme_predict) */
    int newton_granular;           /* granularity = newton: a coupling iteration is one flow Newton
                                    * iteration (TH+/FLAC's mechanics per Newton iteration), not a
                                    * whole flow solve; iterative and jacobian schemes only */
    int keep_last;
    int keep_iter_all;             /* keep_iterations = all (1) | accepted (0; coupler/cp_iterfiles.h) */
    long ckpt_steps;               /* checkpoint_steps: a durable checkpoint every N accepted steps (0: by wall only) */
    double ckpt_wall_s;            /* checkpoint_interval_s: ... or once this much wall time passed since the last */
    int state_every_step;          /* state_files = every_step (1) | checkpoints (0) */
    int mech_results_every;        /* mech_results = every_step (1) | outputs (0) */
    int n_out;                     /* [output] times_s | times_d (s), increasing */
    double out_times[CP_MAX_OUT];
    int max_retries;
    double retry_cut, timeout_s, mech_ratio;
    char bin_dir[4096];
    cp_workers workers;            /* after the scene and HBSIM_CP_WORKERS; a caller may set it */
    int ranks_mech;                /* 0: serial mechsim; else its MPI flavour on that many ranks */
    int ranks_flow;                /* the same for flowsim */
    char mpi_mechsim[4096], mpi_flowsim[4096], mpiexec[4096];
    int n_cells;
    int n_mon, well;               /* index into mon[] of the well monitor, -1 if none */
    int n_wells;                   /* [well NAME] sections, or 1 when there are none but a [source] or a
                                      [gener] file: the production columns and results are
                                      reported (flowsim/fs_production.h's rule) */
    cp_monitor mon[CP_MAX_MON];
    int mech_dim, n_top_nodes;     /* top-face nodes, for settlement uniformity */
    int *top_nodes;
} cp_config;

const char *cp_scheme_name(cp_scheme s);
int cp_scheme_parse(const char *s, cp_scheme *out);

/* Read the scene (and build its mesh for monitors and RUN/mesh.h5 when mesh_path is not
 * NULL). scheme_override < 0: the scene's. CM_ERR_INPUT with FILE:LINE on a bad key. */
int cp_config_read(const char *scene_path, int scheme_override, const char *mesh_path,
                   cp_config *c);
void cp_config_free(cp_config *c);

const char *cp_workers_name(cp_workers w);
/* "spawn" | "persistent"; CM_ERR_INPUT otherwise. */
int cp_workers_parse(const char *s, cp_workers *out);

#endif
