/* summary.c - the children's summary.json: schema, checker, reader, writer (see summary.h). */
#include "exchange/summary.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define S_ "s"
#define NUM EX_SUM_NUM
#define INT EX_SUM_INT
#define BOOL EX_SUM_BOOL
#define STR EX_SUM_STR
#define OBJ EX_SUM_OBJECT
#define ARR EX_SUM_ARRAY
#define ALWAYS EX_REQ_ALWAYS
#define OK_ EX_REQ_OK
#define PARENT EX_REQ_PARENT
#define MODEL EX_REQ_MODEL
#define OPT EX_REQ_NO

#define COMMON_KEYS                                                                                  \
    {"schema", STR, "", ALWAYS, 0, "\"" EX_SUMMARY_SCHEMA "\": the layout of this file"},           \
    {"program", STR, "", ALWAYS, 0, "the program that wrote it"},                                    \
    {"status", STR, "", ALWAYS, 0, "\"ok\" or \"failed\""},                                         \
    {"message", STR, "", ALWAYS, 0, "why the call failed (\"\" when ok)"}

/* flowsim step (and a flowsim serve line): flowsim/main.c cmd_step; production: the call's own
 * account, flowsim/fs_production.h (fs_production_json writes the further figures) */
static const ex_sum_key FLOW[] = {
    COMMON_KEYS,
    {"time_s", NUM, S_, OK_, 0, "simulated time the call ended at"},
    {"dt_next_s", NUM, S_, OK_, 0, "the time step the next call would start with"},
    {"steps", INT, "", OK_, 0, "time steps taken in the call"},
    {"newton_iterations", INT, "", OK_, 0, "Newton iterations in the call"},
    {"dt_cuts", INT, "", OK_, 0, "time-step cuts in the call"},
    {"converged", BOOL, "", OPT, 0, "--newton K: whether the step converged within the K iterations"},
    {"newton_iterations_step", INT, "", OPT, 0, "--newton K: iterations of the step so far (all calls)"},
    {"residual_norm", NUM, "1", OPT, 0, "--newton K: the scaled residual's norm at the end"},
    {"wall_s", NUM, S_, OK_, 0, "the call's wall time"},
    {"wall_flow_s", NUM, S_, OK_, 0, "of which in Newton iterations (the rest is I/O and setup)"},
    {"wall_io_s", NUM, S_, OPT, 0, "of which reading and writing files (state, iterate, exchange files; "
                                  "not the blocks of mechsim serve's frames, which are in memory)"},
    {"balance_rel", OBJ, "", OK_, 0, "worst step's relative balance error per equation"},
    {"balance_rel.water", NUM, "1", PARENT, 0, "water"},
    {"balance_rel.methane", NUM, "1", PARENT, 0, "methane"},
    {"balance_rel.energy", NUM, "1", OPT, 0, "energy (scenes with heat)"},
    {"balance_rel.hydrate", NUM, "1", OPT, 0, "hydrate (kinetic hydrate)"},
    {"balance_rel.salt", NUM, "1", OPT, 0, "salt (scenes with salt)"},
    {"production", OBJ, "", OPT, 1, "a scene with wells: the call's production account (fs_production.h; "
                                    "further figures there)"},
    {"production.methane_produced_cum_kg", NUM, "kg", PARENT, 0, "methane produced by the wells in the call"},
    {"production.water_produced_cum_kg", NUM, "kg", PARENT, 0, "water produced by the wells in the call"},
    {"production.methane_released_cum_kg", NUM, "kg", PARENT, 0, "methane released from hydrate in the call"},
    {"production.methane_inventory_kg", OBJ, "", PARENT, 1, "methane held in the domain (further entries there)"},
    {"production.methane_inventory_kg.total_initial", NUM, "kg", PARENT, 0, "at the call's start"},
    {"production.methane_inventory_kg.total_final", NUM, "kg", PARENT, 0, "at the call's end"},
    {"production.methane_inventory_kg.net_inflow_boundaries", NUM, "kg", PARENT, 0, "through boundaries"},
    {"production.methane_inventory_kg.net_inflow_sources", NUM, "kg", PARENT, 0, "through sources"},
};

/* mechsim run / batch / a serve line: mechsim/summary.c; deposit measures mechsim/deposit.h */
static const ex_sum_key MECH[] = {
    COMMON_KEYS,
    {"version", STR, "", ALWAYS, 0, "mechsim's version"},
    {"scene", STR, "", ALWAYS, 0, "the model's scene file (\"\": none)"},
    {"model", BOOL, "", ALWAYS, 0, "whether a model existed (counts and results follow)"},
    {"wall_s", OBJ, "", ALWAYS, 0, "wall times"},
    {"wall_s.total", NUM, S_, PARENT, 0, "the call"},
    {"wall_s.flow", NUM, S_, PARENT, 0, "0 (the key the coupler's summary shares)"},
    {"wall_s.mech", NUM, S_, PARENT, 0, "solving"},
    {"wall_s.io", NUM, S_, PARENT, 0, "reading and writing files"},
    {"wall_s.spawn", NUM, S_, PARENT, 0, "0 (the key the coupler's summary shares)"},
    {"counts", OBJ, "", MODEL, 0, "counts"},
    {"counts.steps", INT, "", PARENT, 0, "solves"},
    {"counts.newton_iterations", INT, "", PARENT, 0, "Newton iterations"},
    {"counts.coupling_iterations", INT, "", PARENT, 0, "0 (the key the coupler's summary shares)"},
    {"counts.dt_cuts", INT, "", PARENT, 0, "load sub-step halvings"},
    {"counts.substeps", INT, "", PARENT, 0, "load sub-steps"},
    {"counts.zones", INT, "", PARENT, 0, "zones of the model"},
    {"counts.nodes", INT, "", PARENT, 0, "nodes of the model"},
    {"results", OBJ, "", MODEL, 0, "the model's state at the end of the call"},
    {"results.settlement_top_max_m", NUM, "m", PARENT, 0, "largest downward displacement of the top"},
    {"results.displacement_max_m", NUM, "m", PARENT, 0, "largest displacement magnitude"},
    {"results.plastic_zones_final", INT, "", PARENT, 0, "zones yielding now"},
    {"results.bulk_modulus_min_pa", NUM, "Pa", PARENT, 0, "smallest zone bulk modulus"},
    {"results.shear_modulus_min_pa", NUM, "Pa", PARENT, 0, "smallest zone shear modulus"},
    {"results.cohesion_min_pa", NUM, "Pa", PARENT, 0, "smallest zone cohesion"},
    {"results.ratio_final", NUM, "1", PARENT, 0, "the last solve's unbalanced-force ratio"},
    {"results.shear_mobilised_max", NUM, "1", OPT, 0, "Mohr-Coulomb zones: largest mobilised shear strength"},
    {"results.shear_mobilised_max_zone", INT, "", OPT, 0, "its zone"},
    {"results.subsidence_top_max_m", NUM, "m", OPT, 0, "largest subsidence of the top from the initial state"},
    {"results.subsidence_axis_m", NUM, "m", OPT, 0, "subsidence on the axis"},
    {"results.plastic_zones_ever", INT, "", OPT, 0, "zones that ever yielded"},
    {"results.plastic_radius_well_m", NUM, "m", OPT, 0, "extent of ever-plastic zones at the well"},
    {"results.plastic_radius_well_now_m", NUM, "m", OPT, 0, "the same, yielding now"},
    {"results.plastic_zones_well_final", INT, "", OPT, 0, "zones in the well's z range yielding now"},
    {"results.plastic_zones_well_ever", INT, "", OPT, 0, "zones in the well's z range that ever yielded"},
    {"results.shear_mobilised_wall", NUM, "1", OPT, 0, "largest mobilised strength at the well-bore wall"},
    {"results.plastic_radius_bore_m", NUM, "m", OPT, 0, "outer radius of the ever-plastic ring around the bore"},
    {"results.plastic_radius_bore_now_m", NUM, "m", OPT, 0, "the same, yielding now"},
    {"results.layer", STR, "", OPT, 0, "[mechanics] compaction_layer: its material"},
    {"results.layer_thickness_m", NUM, "m", OPT, 0, "the layer's thickness"},
    {"results.layer_compaction_axis_m", NUM, "m", OPT, 0, "its compaction on the axis"},
    {"results.layer_compaction_mean_m", NUM, "m", OPT, 0, "its mean compaction"},
    {"results.plastic_radius_layer_top_m", NUM, "m", OPT, 0, "extent of ever-plastic zones at the layer's top"},
    {"results.plastic_radius_layer_top_now_m", NUM, "m", OPT, 0, "the same, yielding now"},
    {"subsidence_profile", OBJ, "", OPT, 0, "2-D: the top's subsidence against x or r"},
    {"subsidence_profile.time_s", NUM, S_, PARENT, 0, "the model's time"},
    {"subsidence_profile.r_m", ARR, "m", OPT, 0, "r-z: top node radii"},
    {"subsidence_profile.x_m", ARR, "m", OPT, 0, "plane: top node abscissae"},
    {"subsidence_profile.subsidence_m", ARR, "m", PARENT, 0, "their subsidence"},
    {"stress_paths", OBJ, "", OPT, 1, "per monitor LABEL: {p_eff_pa: [...], q_pa: [...]} (Pa), one value a solve"},
    {"histories", OBJ, "", OPT, 1, "\"LABEL:QUANTITY\": the last value of each history (SI units; null: none)"},
};

/* flowsim run's DIR/summary.json (flowsim/fs_output.c): the whole run, read by people and
 * tests, not by the coupler (schema EX_RUN_SUMMARY_SCHEMA) */
static const ex_sum_key FLOW_RUN[] = {
    {"schema", STR, "", ALWAYS, 0, "\"" EX_RUN_SUMMARY_SCHEMA "\": the layout of this file"},
    {"program", STR, "", ALWAYS, 0, "the program that wrote it"},
    {"status", STR, "", ALWAYS, 0, "\"ok\" or \"failed\""},
    {"message", STR, "", ALWAYS, 0, "why the run failed (\"\" when ok)"},
    {"version", STR, "", ALWAYS, 0, "flowsim's version"},
    {"scene", STR, "", ALWAYS, 0, "the scene's name"},
    {"wall_s", OBJ, "", ALWAYS, 0, "wall times"},
    {"wall_s.total", NUM, S_, PARENT, 0, "the run"},
    {"wall_s.flow", NUM, S_, PARENT, 0, "Newton iterations"},
    {"wall_s.io", NUM, S_, PARENT, 0, "writing results, logs and the restart file"},
    {"wall_s.jacobian", NUM, S_, PARENT, 0, "assembling Jacobians"},
    {"wall_s.linear_solve", NUM, S_, PARENT, 0, "linear solves"},
    {"counts", OBJ, "", ALWAYS, 0, "counts"},
    {"counts.steps", INT, "", PARENT, 0, "time steps"},
    {"counts.newton_iterations", INT, "", PARENT, 0, "Newton iterations"},
    {"counts.dt_cuts", INT, "", PARENT, 0, "time-step cuts"},
    {"counts.phase_switches", INT, "", PARENT, 0, "phase-state switches"},
    {"counts.oscillation_locks", INT, "", PARENT, 0, "phase states locked against oscillation"},
    {"counts.cells", INT, "", PARENT, 0, "cells of the mesh"},
    {"balance_rel", OBJ, "", ALWAYS, 0, "worst step's relative balance error per equation"},
    {"balance_rel.water", NUM, "1", PARENT, 0, "water"},
    {"balance_rel.methane", NUM, "1", PARENT, 0, "methane"},
    {"balance_rel.energy", NUM, "1", OPT, 0, "energy (scenes with heat)"},
    {"balance_rel.hydrate", NUM, "1", OPT, 0, "hydrate (kinetic hydrate)"},
    {"balance_rel.salt", NUM, "1", OPT, 0, "salt (scenes with salt)"},
    {"balance_cumulative_rel", OBJ, "", ALWAYS, 0, "cumulative relative balance error per equation"},
    {"balance_cumulative_rel.water", NUM, "1", PARENT, 0, "water"},
    {"balance_cumulative_rel.methane", NUM, "1", PARENT, 0, "methane"},
    {"balance_cumulative_rel.energy", NUM, "1", OPT, 0, "energy"},
    {"balance_cumulative_rel.hydrate", NUM, "1", OPT, 0, "hydrate"},
    {"balance_cumulative_rel.salt", NUM, "1", OPT, 0, "salt"},
    {"error", OBJ, "", OPT, 1, "scenes with an exact solution: per field {l2_rel, linf_rel}"},
    {"results", OBJ, "", ALWAYS, 1, "the end state; further: MONITOR_pressure_gas_pa, _temperature_k, "
                                    "_sat_hydrate, _sat_ice, _x_salt, _state per monitor"},
    {"results.time_final_s", NUM, S_, PARENT, 0, "the simulated time reached"},
    {"production", OBJ, "", OPT, 1, "a scene with wells: the run's production account (fs_production.h)"},
};

#define NK(t) (sizeof t / sizeof t[0])

const ex_sum_key *ex_summary_schema_of(const char *schema, const char *program, size_t *n)
{
    if (schema && !strcmp(schema, EX_SUMMARY_SCHEMA)) return ex_summary_schema(program, n);
    if (schema && !strcmp(schema, EX_RUN_SUMMARY_SCHEMA) && program && !strcmp(program, "flowsim")) {
        *n = NK(FLOW_RUN);
        return FLOW_RUN;
    }
    *n = 0;
    return NULL;
}

const ex_sum_key *ex_summary_schema(const char *program, size_t *n)
{
    if (program && !strcmp(program, "flowsim")) { *n = NK(FLOW); return FLOW; }
    if (program && !strcmp(program, "mechsim")) { *n = NK(MECH); return MECH; }
    *n = 0;
    return NULL;
}

static const char *type_word(ex_sum_type t)
{
    static const char *const w[] = {"a number", "an integer", "true or false", "a string", "an object", "an array"};
    return w[t];
}

static int type_ok(cm_json_type got, ex_sum_type want)
{
    switch (want) {
    case EX_SUM_NUM: return got == CM_JSON_INT || got == CM_JSON_REAL || got == CM_JSON_NULL;
    case EX_SUM_INT: return got == CM_JSON_INT;
    case EX_SUM_BOOL: return got == CM_JSON_BOOL;
    case EX_SUM_STR: return got == CM_JSON_STR;
    case EX_SUM_OBJECT: return got == CM_JSON_OBJECT;
    default: return got == CM_JSON_ARRAY;
    }
}

static const ex_sum_key *find(const ex_sum_key *t, size_t n, const char *key)
{
    for (size_t i = 0; i < n; i++) if (!strcmp(t[i].key, key)) return &t[i];
    return NULL;
}

typedef struct {
    const cm_json_doc *d;
    const ex_sum_key *t;
    size_t n;
    const char *obj; /* "" for the root */
} closed_ctx;

/* A member of a closed object must be in the table. */
static int member_listed(void *vc, const char *key, cm_json_type ty, double num, const char *str)
{
    const closed_ctx *c = vc;
    char full[512];
    /* OBJ.KEY (KEY at the root), built without a format: every member of every summary */
    size_t lo = strlen(c->obj), lk = strlen(key), at = 0;
    if (lo + lk + 2 > sizeof full) CM_FAIL(CM_ERR_FORMAT, "%s: key %.64s... is too long", cm_json_doc_source(c->d), key);
    if (lo) { memcpy(full, c->obj, lo); full[lo] = '.'; at = lo + 1; }
    memcpy(full + at, key, lk + 1);
    if (find(c->t, c->n, full)) return CM_OK;
    CM_FAIL(CM_ERR_FORMAT, "%s: key %s is not in the %s summary schema (exchange/summary.c)", cm_json_doc_source(c->d),
            full, c->t == FLOW ? "flowsim" : c->t == FLOW_RUN ? "flowsim run" : "mechsim");
}

int ex_summary_check(const cm_json_doc *d)
{
    const char *src = cm_json_doc_source(d), *schema, *program, *status;
    if (cm_json_doc_type(d, NULL) != CM_JSON_OBJECT) CM_FAIL(CM_ERR_FORMAT, "%s: a summary is a JSON object", src);
    CM_TRY(cm_json_doc_str(d, "schema", &schema));
    if (strcmp(schema, EX_SUMMARY_SCHEMA) && strcmp(schema, EX_RUN_SUMMARY_SCHEMA))
        CM_FAIL(CM_ERR_FORMAT, "%s: key schema is \"%s\", expected \"%s\" or \"%s\" (written by another version)", src,
                schema, EX_SUMMARY_SCHEMA, EX_RUN_SUMMARY_SCHEMA);
    CM_TRY(cm_json_doc_str(d, "program", &program));
    size_t n;
    const ex_sum_key *t = ex_summary_schema_of(schema, program, &n);
    if (!t)
        CM_FAIL(CM_ERR_FORMAT, "%s: key program is \"%s\", expected %s", src, program,
                strcmp(schema, EX_SUMMARY_SCHEMA) ? "flowsim" : "flowsim or mechsim");
    CM_TRY(cm_json_doc_str(d, "status", &status));
    int ok = !strcmp(status, "ok");
    if (!ok && strcmp(status, "failed"))
        CM_FAIL(CM_ERR_FORMAT, "%s: key status is \"%s\", expected ok or failed", src, status);
    int model = 0;
    if (find(t, n, "model") && cm_json_doc_type(d, "model") == CM_JSON_BOOL) CM_TRY(cm_json_doc_bool(d, "model", &model));
    for (size_t i = 0; i < n; i++) {
        const ex_sum_key *k = &t[i];
        cm_json_type got = cm_json_doc_type(d, k->key);
        int need = k->req == EX_REQ_ALWAYS || (k->req == EX_REQ_OK && ok) || (k->req == EX_REQ_MODEL && ok && model);
        if (k->req == EX_REQ_PARENT) {
            char parent[256];
            snprintf(parent, sizeof parent, "%s", k->key);
            char *dot = strrchr(parent, '.');
            if (dot) *dot = 0;
            need = dot && cm_json_doc_type(d, parent) == CM_JSON_OBJECT;
        }
        if (got == CM_JSON_MISSING) {
            if (need)
                CM_FAIL(CM_ERR_FORMAT, "%s: required key %s (%s%s%s: %s) is missing", src, k->key, type_word(k->type),
                        *k->unit ? ", " : "", k->unit, k->what);
            continue;
        }
        if (!type_ok(got, k->type))
            CM_FAIL(CM_ERR_FORMAT, "%s: key %s is not %s", src, k->key, type_word(k->type));
        if (k->type == EX_SUM_OBJECT && !k->open) {
            closed_ctx c = {d, t, n, k->key};
            CM_TRY(cm_json_doc_each(d, k->key, member_listed, &c));
        }
    }
    closed_ctx c = {d, t, n, ""};
    return cm_json_doc_each(d, NULL, member_listed, &c);
}

struct ex_summary {
    cm_json_doc *d;
    ex_summary_values v;
};

/* Optional values: absent reads as NaN (numbers) or -1 (counts); the types were checked. */
static double onum(const cm_json_doc *d, const char *k)
{
    double v = NAN;
    if (cm_json_doc_type(d, k) != CM_JSON_MISSING && cm_json_doc_num(d, k, &v) != CM_OK) v = NAN;
    return v;
}

static long oint(const cm_json_doc *d, const char *k)
{
    long v = -1;
    if (cm_json_doc_type(d, k) != CM_JSON_MISSING && cm_json_doc_int(d, k, &v) != CM_OK) v = -1;
    return v;
}

static int fill(const cm_json_doc *d, ex_summary_values *v)
{
    const char *program, *status;
    CM_TRY(cm_json_doc_str(d, "program", &program));
    CM_TRY(cm_json_doc_str(d, "status", &status));
    CM_TRY(cm_json_doc_str(d, "message", &v->message));
    v->is_flow = !strcmp(program, "flowsim");
    v->ok = !strcmp(status, "ok");
    if (v->is_flow) {
        v->wall_total_s = onum(d, "wall_s");
        v->wall_compute_s = onum(d, "wall_flow_s");
        v->time_s = onum(d, "time_s");
        v->dt_next_s = onum(d, "dt_next_s");
        v->steps = oint(d, "steps");
        v->newton_iterations = oint(d, "newton_iterations");
        v->dt_cuts = oint(d, "dt_cuts");
        static const char *const bal[EX_BAL_N] = {"balance_rel.water", "balance_rel.methane", "balance_rel.energy",
                                                  "balance_rel.hydrate", "balance_rel.salt"};
        for (int q = 0; q < EX_BAL_N; q++) v->balance_rel[q] = onum(d, bal[q]);
        v->converged = 1;
        if (cm_json_doc_type(d, "converged") == CM_JSON_BOOL) CM_TRY(cm_json_doc_bool(d, "converged", &v->converged));
        v->newton_iterations_step = oint(d, "newton_iterations_step");
        v->residual_norm = onum(d, "residual_norm");
        v->has_production = cm_json_doc_type(d, "production") == CM_JSON_OBJECT;
        v->methane_produced_cum_kg = onum(d, "production.methane_produced_cum_kg");
        v->water_produced_cum_kg = onum(d, "production.water_produced_cum_kg");
        v->methane_released_cum_kg = onum(d, "production.methane_released_cum_kg");
        v->methane_total_initial_kg = onum(d, "production.methane_inventory_kg.total_initial");
        v->methane_total_final_kg = onum(d, "production.methane_inventory_kg.total_final");
        v->methane_net_inflow_boundaries_kg = onum(d, "production.methane_inventory_kg.net_inflow_boundaries");
        v->methane_net_inflow_sources_kg = onum(d, "production.methane_inventory_kg.net_inflow_sources");
        v->has_model = 0;
        v->wall_io_s = onum(d, "wall_io_s"); /* NAN when absent (the MPI flavour) */
        v->settlement_top_max_m = v->displacement_max_m = v->shear_mobilised_max = NAN;
        v->subsidence_top_max_m = v->plastic_radius_well_m = v->plastic_radius_layer_top_m = NAN;
        v->plastic_zones_final = v->shear_mobilised_max_zone = v->plastic_zones_ever = -1;
        v->plastic_zones_well_final = v->plastic_zones_well_ever = -1;
        v->shear_mobilised_wall = v->plastic_radius_bore_m = NAN;
        return CM_OK;
    }
    CM_TRY(cm_json_doc_bool(d, "model", &v->has_model));
    v->wall_total_s = onum(d, "wall_s.total");
    v->wall_compute_s = onum(d, "wall_s.mech");
    v->wall_io_s = onum(d, "wall_s.io");
    v->steps = oint(d, "counts.steps");
    v->newton_iterations = oint(d, "counts.newton_iterations");
    v->dt_cuts = oint(d, "counts.dt_cuts");
    v->time_s = v->dt_next_s = v->residual_norm = NAN;
    for (int q = 0; q < EX_BAL_N; q++) v->balance_rel[q] = NAN;
    v->converged = 1;
    v->newton_iterations_step = -1;
    v->has_production = 0;
    v->methane_produced_cum_kg = v->water_produced_cum_kg = v->methane_released_cum_kg = NAN;
    v->methane_total_initial_kg = v->methane_total_final_kg = NAN;
    v->methane_net_inflow_boundaries_kg = v->methane_net_inflow_sources_kg = NAN;
    v->settlement_top_max_m = onum(d, "results.settlement_top_max_m");
    v->displacement_max_m = onum(d, "results.displacement_max_m");
    v->plastic_zones_final = oint(d, "results.plastic_zones_final");
    v->shear_mobilised_max = onum(d, "results.shear_mobilised_max");
    v->shear_mobilised_max_zone = oint(d, "results.shear_mobilised_max_zone");
    v->subsidence_top_max_m = onum(d, "results.subsidence_top_max_m");
    v->plastic_zones_ever = oint(d, "results.plastic_zones_ever");
    v->plastic_radius_well_m = onum(d, "results.plastic_radius_well_m");
    v->plastic_radius_layer_top_m = onum(d, "results.plastic_radius_layer_top_m");
    v->plastic_zones_well_final = oint(d, "results.plastic_zones_well_final");
    v->plastic_zones_well_ever = oint(d, "results.plastic_zones_well_ever");
    v->shear_mobilised_wall = onum(d, "results.shear_mobilised_wall");
    v->plastic_radius_bore_m = onum(d, "results.plastic_radius_bore_m");
    return CM_OK;
}

static int wrap(cm_json_doc *d, ex_summary **out)
{
    int rc = ex_summary_check(d);
    const char *schema = NULL;
    if (!rc && cm_json_doc_str(d, "schema", &schema) == CM_OK && strcmp(schema, EX_SUMMARY_SCHEMA))
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: a run's summary (%s), not a call's (%s)",
                             cm_json_doc_source(d), schema, EX_SUMMARY_SCHEMA);
    ex_summary *s = NULL;
    if (!rc) {
        s = calloc(1, sizeof *s);
        if (!s) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "summary: out of memory");
    }
    if (!rc) {
        s->d = d;
        rc = fill(d, &s->v);
    }
    if (rc) {
        if (s) free(s);
        cm_json_doc_free(d);
        return rc;
    }
    *out = s;
    return CM_OK;
}

int ex_summary_read(const char *path, ex_summary **out)
{
    *out = NULL;
    cm_json_doc *d = NULL;
    CM_TRY(cm_json_load(path, &d));
    return wrap(d, out);
}

int ex_summary_parse(const char *text, size_t len, const char *source, ex_summary **out)
{
    *out = NULL;
    cm_json_doc *d = NULL;
    CM_TRY(cm_json_parse(text, len, source, &d));
    return wrap(d, out);
}

void ex_summary_free(ex_summary *s)
{
    if (!s) return;
    cm_json_doc_free(s->d);
    free(s);
}

const ex_summary_values *ex_summary_get(const ex_summary *s) { return &s->v; }

int ex_summary_history(const ex_summary *s, const char *label, const char *quantity, double *out)
{
    char key[256];
    snprintf(key, sizeof key, "%s:%s", label, quantity);
    double v;
    cm_json_type t = cm_json_doc_member(s->d, "histories", key, &v, NULL);
    if (t == CM_JSON_NULL) { *out = NAN; return CM_OK; }
    if (t == CM_JSON_INT || t == CM_JSON_REAL) { *out = v; return CM_OK; }
    *out = NAN;
    CM_FAIL(CM_ERR_FORMAT, "%s: histories has no number \"%s\"", cm_json_doc_source(s->d), key);
}

void ex_summary_begin(cm_json *j, const char *program, int status, const char *message)
{
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "schema", EX_SUMMARY_SCHEMA);
    cm_json_str(j, "program", program);
    cm_json_str(j, "status", status == CM_OK ? "ok" : "failed");
    cm_json_str(j, "message", status == CM_OK || !message ? "" : message);
}

void ex_summary_begin_run(cm_json *j, const char *program, int status, const char *message)
{
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "schema", EX_RUN_SUMMARY_SCHEMA);
    cm_json_str(j, "program", program);
    cm_json_str(j, "status", status == CM_OK ? "ok" : "failed");
    cm_json_str(j, "message", status == CM_OK || !message ? "" : message);
}

/* The text with its final newline, the object closed; check: parsed and checked against the
 * schema first (a violation is a writer bug: CM_ERR_INTERNAL naming the key). */
static int finish_text(cm_json *j, const char *path, int check, char **text_out, size_t *len_out)
{
    *text_out = NULL;
    *len_out = 0;
    cm_json_end_object(j);
    const char *text = cm_json_text(j);
    int rc = cm_json_state(j);
    if (rc == CM_ERR_INTERNAL) CM_FAIL(CM_ERR_INTERNAL, "writing %s: unbalanced JSON nesting", path);
    if (rc) CM_FAIL(rc, "out of memory writing %s", path);
    if (check) {
        cm_json_doc *d = NULL;
        rc = cm_json_parse(text, strlen(text), path, &d);
        if (!rc) rc = ex_summary_check(d);
        cm_json_doc_free(d);
        if (rc == CM_ERR_FORMAT) CM_FAIL(CM_ERR_INTERNAL, "writing %s: %s", path, cm_error_msg());
        if (rc) return rc;
    }
    size_t len = strlen(text);
    char *out = malloc(len + 2);
    if (!out) CM_FAIL(CM_ERR_NOMEM, "out of memory writing %s", path);
    memcpy(out, text, len);
    out[len] = '\n';
    out[len + 1] = 0;
    *text_out = out;
    *len_out = len + 1;
    return CM_OK;
}

int ex_summary_publish(cm_json *j, const char *path, const cm_io *io)
{
    char *out = NULL;
    size_t len = 0;
    CM_TRY(finish_text(j, path, 1, &out, &len));
    int rc = cm_write_file_atomic(path, out, len, io);
    free(out);
    return rc;
}

int ex_summary_publish_text(cm_json *j, const char *what, char **text_out, size_t *len_out)
{
    /* on the serve channel the reader checks: the coupler parses every summary it receives
     * against this schema before it uses it or writes it to logs/ (ex_summary_parse), so a
     * second parse here (jansson plus the check: ~0.5M instructions a mechsim summary,
     * callgrind; the worker's time outside its reported wall, i.e. the call's "spawn")
     * would check the same bytes twice */
    return finish_text(j, what, 0, text_out, len_out);
}

int ex_summary_scene_produces(const cm_scene *sc)
{
    return sc && (cm_scene_count(sc, "well") > 0 || cm_scene_count(sc, "source") > 0 || cm_scene_find(sc, "gener"));
}
