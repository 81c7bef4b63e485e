/* schema.c - per-kind required fields and per-field physical ranges (see schema.h). */
#include "exchange/schema.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- kinds -------------------------------------------------------------------- */

/* What the consumers cannot do without: mechsim reads pore_pressure_effective
 * (mechsim/io.c), the coupler also both pressures and the aqueous and gas saturations
 * (coupler/cp_run.c load_flow); flowsim always writes these five (flowsim/fs_couple.c).
 * temperature, sat_hydrate, sat_ice exist only with heat, hydrate, ice. */
static const char *const req_f2m[] = {"pressure_aqueous", "pressure_gas",
                                      "pore_pressure_effective", "sat_aqueous", "sat_gas", NULL};
/* flowsim reads porosity, pore_pressure_effective, perm_factor, pc_scale (fs_couple.c), the
 * coupler porosity and pore_compressibility_mech (cp_run.c load_mech); mechsim always writes
 * them (mechsim/io.c ms_io_export). */
static const char *const req_m2f[] = {"porosity", "pore_pressure_effective", "perm_factor",
                                      "pc_scale", "pore_compressibility_mech", NULL};
static const char *const req_none[] = {NULL};

static const struct { const char *kind; const char *const *required; int exchange; } kinds[] = {
    {EX_KIND_FLOW_TO_MECH, req_f2m, 1},
    {EX_KIND_MECH_TO_FLOW, req_m2f, 1},
    {EX_KIND_MESH, req_none, 0},
    {EX_KIND_RESULTS, req_none, 0},
    {EX_KIND_FLOW_STATE, req_none, 0},
};
#define NKINDS ((int)(sizeof kinds / sizeof kinds[0]))

static int kind_index(const char *kind)
{
    for (int i = 0; kind && i < NKINDS; i++)
        if (strcmp(kinds[i].kind, kind) == 0) return i;
    return -1;
}

int ex_schema_kind_known(const char *kind) { return kind_index(kind) >= 0; }

int ex_schema_is_exchange(const char *kind)
{
    int i = kind_index(kind);
    return i >= 0 && kinds[i].exchange;
}

const char *const *ex_schema_required(const char *kind)
{
    int i = kind_index(kind);
    return i >= 0 ? kinds[i].required : req_none;
}

int ex_schema_check_required(const char *file, const char *kind,
                             int (*has)(const void *ctx, const char *name), const void *ctx)
{
    for (const char *const *r = ex_schema_required(kind); *r; r++)
        if (!has(ctx, *r)) {
            const ex_field_desc *f = ex_field_find(*r);
            CM_FAIL(CM_ERR_FORMAT, "%s: a %s file must have field '%s' (%s); it is missing", file,
                    kind, *r, f ? f->description : "");
        }
    return CM_OK;
}

/* ---- ranges ------------------------------------------------------------------- */

/* Closed [lo, hi] unless open_lo/open_hi. The bounds reject what cannot be the quantity (a
 * saturation of 285 is a temperature in the wrong dataset) with room for every scene the
 * programs accept; they are not a model's validity range. */
typedef struct {
    const char *name;
    double lo, hi;
    int open_lo, open_hi;
} range;

#define SAT_SLACK 1e-9   /* S_A = 1 - S_G - S_H - S_I is formed in floating point */

static const range ranges[] = {
    /* pressures: flowsim refuses P_G outside (1e3, 1e9) Pa and P_A outside (-1e9, 1e9) Pa
     * (flowsim/fs_state.c); P_A = P_G + P_c with P_c <= 0 may be negative. */
    {"pressure_gas", 0.0, 1e9, 1, 1},
    {"pressure", 0.0, 1e9, 1, 1},
    {"pressure_aqueous", -1e9, 1e9, 1, 1},
    {"pore_pressure_effective", -1e9, 1e9, 1, 1},
    /* kelvin: sediments and their fluids, well below freezing to well above boiling */
    {"temperature", 150.0, 700.0, 0, 0},
    {"sat_aqueous", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"sat_gas", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"sat_hydrate", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"sat_ice", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"mass_fraction_methane_aqueous", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"salt_mass_fraction", -SAT_SLACK, 1 + SAT_SLACK, 0, 0},
    {"porosity", 0.0, 1.0, 1, 1},
    {"porosity_change", -1.0, 1.0, 1, 1},
    /* multipliers: k/k0 and the Leverett factor sqrt(k0 phi / (k phi0)) are positive */
    {"perm_factor", 0.0, 1e6, 1, 0},
    {"pc_scale", 0.0, 1e6, 1, 0},
    {"vol_strain", -1.0, 1.0, 1, 1},   /* a volume cannot vanish or double */
    {"strain", -10.0, 10.0, 0, 0},
    /* stresses and moduli: |values| above 10 GPa are not sediment */
    {"mean_eff_stress", -1e10, 1e10, 0, 0},
    {"stress", -1e10, 1e10, 0, 0},
    {"stress_effective", -1e10, 1e10, 0, 0},
    {"bulk_modulus", 0.0, 1e12, 1, 0},
    {"shear_modulus", 0.0, 1e12, 1, 0},
    {"cohesion", 0.0, 1e10, 0, 0},
    /* b^2/K_dr >= 0 (1/Pa): a soft sediment has K_dr ~ 1 MPa, b^2/K_dr ~ 1e-6 1/Pa. The
     * thermal pore coefficient is 3 alpha b (mechsim/coupling.c) with the scene reader's
     * |alpha| <= 1e-3 1/K (common/scene.h CM_R_EXPAN_1_K) and b <= 1: |value| <= 3e-3 1/K */
    {"pore_compressibility_mech", 0.0, 1e-2, 0, 0},
    {"thermal_pore_coeff", -3e-3, 3e-3, 0, 0},
    {"displacement", -1e6, 1e6, 0, 0},
    {"density_aqueous", 0.0, 5000.0, 1, 0},
    {"density_gas", 0.0, 2000.0, 1, 0},
    {"permeability", 0.0, 1.0, 1, 0},
    /* flags: MS_MC_* bits of mechsim/mat_mohr_coulomb.h (4 bits); FS_NSTATES = 12 phase
     * states of flowsim/fs_state.h (T+H's eleven and GsH) */
    {"plastic_state", 0.0, 15.0, 0, 0},
    {"phase_state", 0.0, 11.0, 0, 0},
};
#define NRANGES ((int)(sizeof ranges / sizeof ranges[0]))

static const range *range_of(const char *name)
{
    for (int i = 0; i < NRANGES; i++)
        if (strcmp(ranges[i].name, name) == 0) return &ranges[i];
    return NULL;
}

static int inside(const range *r, double x)
{
    if (!isfinite(x)) return 0;
    if (!r) return 1;
    if (r->open_lo ? !(x > r->lo) : !(x >= r->lo)) return 0;
    if (r->open_hi ? !(x < r->hi) : !(x <= r->hi)) return 0;
    return 1;
}

int ex_schema_check_values(const char *file, const char *where, const ex_field_desc *f,
                           const void *values, int64_t n_rows)
{
    const range *r = range_of(f->name);
    size_t count = (size_t)n_rows * (size_t)f->ncomp;
    for (size_t k = 0; k < count; k++) {
        double x = f->dtype == EX_INT32 ? (double)((const int32_t *)values)[k]
                                        : ((const double *)values)[k];
        if (inside(r, x)) continue;
        if (!isfinite(x))
            CM_FAIL(CM_ERR_FORMAT, "%s: %sfield '%s' has a non-finite value at row %zu, expected a finite number", file,
                    where, f->name, k / (size_t)f->ncomp);
        CM_FAIL(CM_ERR_FORMAT, "%s: %sfield '%s' = %.6g at row %zu is outside %c%g, %g%c %s, the expected range of %s: "
                "damaged file or fields swapped", file, where, f->name, x, k / (size_t)f->ncomp,
                r->open_lo ? '(' : '[', r->lo, r->hi, r->open_hi ? ')' : ']', f->units,
                f->description);
    }
    return CM_OK;
}

/* ---- flow_state --------------------------------------------------------------- */

/* flowsim/fs_restart.c: pv (n x FS_NEQ_MAX), state (n), balance (2 x FS_NEQ_MAX), cellref
 * (n x 9), counters (5), balance_worst (2 FS_NEQ_MAX); flips (n) in Newton iterates. Older
 * files lack counters and balance_worst. Phase states 0..11: T+H's eleven and GSH, appended
 * (flowsim/fs_state.h; the exchange field phase_state's range above). */
static const ex_state_dset state_dsets[] = {
    {"pv", 0, 1, -1, -1, -HUGE_VAL, HUGE_VAL},
    {"state", 1, 1, -1, 0, 0, 11},
    {"balance", 0, 1, 2, -1, -HUGE_VAL, HUGE_VAL},
    {"cellref", 0, 1, -1, 9, -HUGE_VAL, HUGE_VAL},
    {"counters", 1, 0, 5, 0, 0, 9.2e18},
    {"balance_worst", 0, 0, 0, 0, -HUGE_VAL, HUGE_VAL},
    {"flips", 1, 0, -1, 0, -2147483648.0, 2147483647.0},
};

int ex_schema_state_count(void) { return (int)(sizeof state_dsets / sizeof state_dsets[0]); }

const ex_state_dset *ex_schema_state_at(int i)
{
    return i >= 0 && i < ex_schema_state_count() ? &state_dsets[i] : NULL;
}
