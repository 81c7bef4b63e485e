/*
 * summary.h - the summary.json a child program writes for each call (`flowsim step`, a
 * `flowsim serve` line, `mechsim batch`, a `mechsim serve` line, `mechsim run`) and the
 * coupler reads: one codec, one written schema per program, enforced when the child writes
 * and when the coupler reads.
 *
 * flowsim run's own DIR/summary.json has a schema here too (EX_RUN_SUMMARY_SCHEMA), checked
 * by `exchange check`; the coupler's progress.json and summary.json are the coupler's.
 *
 * The schema (ex_summary_schema(), printed by `exchange schema summary`): each key's dotted
 * path, type, unit and when it is required:
 *   EX_REQ_ALWAYS  in every summary, a failed call's too (schema, program, status, message)
 *   EX_REQ_OK      when status is "ok" (the call's figures)
 *   EX_REQ_PARENT  when the object holding it is there (production.*: a scene with wells)
 *   EX_REQ_MODEL   when status is "ok" and "model" is true (mechsim: a batch that built or
 *                  restored no model has no counts and no results)
 *   EX_REQ_NO      optional
 * Objects of type EX_SUM_OBJECT are closed (a member the schema does not list is refused)
 * unless marked open (their further members are described where the table says). A number
 * may be null (a non-finite value: JSON has no NaN): it reads as NaN.
 *
 * Writing: the child writes its keys with common/json.h between ex_summary_begin() and
 * ex_summary_publish(); publish checks the text against the schema and refuses to write a
 * summary that violates it (CM_ERR_INTERNAL naming the key: a writer bug), so a key the
 * coupler needs cannot go missing silently. A summary sent on a serve channel
 * (ex_summary_publish_text) is checked by its reader instead, the coupler, once.
 * Reading: ex_summary_read() parses (common/json.h, Jansson) and checks; a missing required
 * key, a key of the wrong type or an unknown key is CM_ERR_FORMAT naming the file and the key.
 */
#ifndef EX_SUMMARY_H
#define EX_SUMMARY_H

#include "common/json.h"
#include "common/scene.h"

#include <stddef.h>

#define EX_SUMMARY_SCHEMA "hbsim-summary/1"          /* a call's summary (the coupler reads it) */
#define EX_RUN_SUMMARY_SCHEMA "hbsim-run-summary/1"  /* flowsim run's DIR/summary.json */

typedef enum { EX_SUM_NUM, EX_SUM_INT, EX_SUM_BOOL, EX_SUM_STR, EX_SUM_OBJECT, EX_SUM_ARRAY } ex_sum_type;
typedef enum { EX_REQ_NO, EX_REQ_ALWAYS, EX_REQ_OK, EX_REQ_PARENT, EX_REQ_MODEL } ex_sum_req;

typedef struct {
    const char *key;     /* dotted path */
    ex_sum_type type;
    const char *unit;    /* SI unit, "1" dimensionless, "" for strings, counts, objects */
    ex_sum_req req;
    int open;            /* objects: members beyond those listed are allowed */
    const char *what;
} ex_sum_key;

/* The call schema of program "flowsim" or "mechsim" (NULL: not a child program); *n keys. */
const ex_sum_key *ex_summary_schema(const char *program, size_t *n);
/* The table a document's schema and program select (EX_RUN_SUMMARY_SCHEMA: flowsim only). */
const ex_sum_key *ex_summary_schema_of(const char *schema, const char *program, size_t *n);

/* Balance entries, in this order (flowsim's equations; mechsim has none). */
enum { EX_BAL_WATER, EX_BAL_METHANE, EX_BAL_ENERGY, EX_BAL_HYDRATE, EX_BAL_SALT, EX_BAL_N };

/* What the coupler takes from a child's summary; absent optional numbers are NaN, absent
 * optional counts -1. */
typedef struct {
    int is_flow;                 /* program "flowsim" (else "mechsim") */
    int ok;                      /* status "ok" */
    const char *message;         /* "" when ok */
    double wall_total_s;         /* flowsim wall_s; mechsim wall_s.total */
    double wall_compute_s;       /* flowsim wall_flow_s (Newton); mechsim wall_s.mech */
    long steps;                  /* flowsim time steps; mechsim solves */
    long newton_iterations;
    long dt_cuts;
    /* flowsim */
    double time_s, dt_next_s;
    double balance_rel[EX_BAL_N];/* worst step's relative balance error; NaN: no such equation */
    int converged;               /* "converged" (a --newton call), 1 when absent */
    long newton_iterations_step; /* --newton call, else -1 */
    double residual_norm;        /* --newton call, else NaN */
    int has_production;          /* "production" present (a scene with wells) */
    double methane_produced_cum_kg, water_produced_cum_kg, methane_released_cum_kg;
    double methane_total_initial_kg, methane_total_final_kg;
    double methane_net_inflow_boundaries_kg, methane_net_inflow_sources_kg;
    /* mechsim */
    int has_model;
    double wall_io_s;            /* of wall_total_s, reading and writing files: mechsim wall_s.io, flowsim wall_io_s (NAN: not reported) */
    double settlement_top_max_m, displacement_max_m;
    long plastic_zones_final;
    double shear_mobilised_max;  /* NaN: no Mohr-Coulomb zone */
    long shear_mobilised_max_zone;
    double subsidence_top_max_m; /* deposit measures (mechsim/deposit.h); NaN when absent */
    long plastic_zones_ever;
    double plastic_radius_well_m, plastic_radius_layer_top_m;
    long plastic_zones_well_final, plastic_zones_well_ever;  /* near the well; -1 when absent */
    double shear_mobilised_wall;  /* at the well-bore wall; NaN when absent */
    double plastic_radius_bore_m; /* the ever-plastic ring around the bore; NaN when absent */
} ex_summary_values;

typedef struct ex_summary ex_summary;

/* Read and check a call's summary. CM_ERR_IO: cannot read; CM_ERR_FORMAT: not JSON, a run's
 * summary, or violates the schema (the message names path and key). */
/* Whether flowsim's summaries (and the coupler's) carry the production block and the
 * history its columns: the scene has a [well], a [source] or a [gener] file. One rule for
 * the writer (flowsim/fs_production.h) and the reader (coupler/cp_config.c). */
int ex_summary_scene_produces(const cm_scene *sc);

int ex_summary_read(const char *path, ex_summary **out);
/* The same on text in memory (source names it in messages). */
int ex_summary_parse(const char *text, size_t len, const char *source, ex_summary **out);
void ex_summary_free(ex_summary *s);
const ex_summary_values *ex_summary_get(const ex_summary *s);
/* mechsim's histories."LABEL:QUANTITY" (the last value of a monitor history). CM_ERR_FORMAT
 * naming the file when absent; a null value reads as NaN. */
int ex_summary_history(const ex_summary *s, const char *label, const char *quantity, double *out);

/* Check a parsed document against the schema its "schema" and "program" keys select (what
 * read and publish do; a run's summary too). */
int ex_summary_check(const cm_json_doc *d);

/* Writing: begin opens the root object and writes schema, program, status ("ok" when
 * status == CM_OK, else "failed") and message; the caller adds its keys; publish closes
 * the root, checks the text and writes it atomically (common/json.h cm_json_write). */
void ex_summary_begin(cm_json *j, const char *program, int status, const char *message);
/* The same for flowsim run's DIR/summary.json (schema EX_RUN_SUMMARY_SCHEMA). */
void ex_summary_begin_run(cm_json *j, const char *program, int status, const char *message);
int ex_summary_publish(cm_json *j, const char *path, const cm_io *io);
/* The text (with its final newline, malloc'ed) handed over instead of written: a serve
 * line's `--summary -` (exchange/cmdline.h); what names it in messages. Only the writer's
 * state is checked here (common/json.h cm_json_state: appends, nesting); the schema is
 * checked by the reader, the coupler's ex_summary_parse of every summary it receives, before
 * it is used or written to a file, so each channel summary is parsed once, not twice. */
int ex_summary_publish_text(cm_json *j, const char *what, char **text, size_t *len);

#endif
