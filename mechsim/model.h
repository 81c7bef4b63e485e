/*
 * model.h - mechsim's mechanical model: zones on the shared mesh (zone i = flow cell i),
 * materials, boundary conditions, the stress/strain/displacement state, and the solver.
 *
 * Contract:
 *   - ms_model_from_scene() builds a complete model from a scene (mesh, [mechanics],
 *     [mech_material ...], [mech_boundary ...], [mech_initial]); unknown keys in those
 *     sections and unknown section types are CM_ERR_INPUT naming file:line:[section] key.
 *     The initial stress is set but not yet equilibrated (call ms_model_solve()).
 *   - ms_model_solve() finds quasi-static equilibrium IMPLICITLY: Newton with the
 *     consistent tangent (mat_mohr_coulomb.h) on the B-bar zones (element.h), load
 *     sub-stepping of the out-of-balance force between the last equilibrium and the new
 *     loads (boundary loads, gravity, pore-pressure and temperature targets), and halving
 *     of a failed sub-step. It stops when FLAC's unbalanced-force ratio (docs/mech-coupling.md
 *     1.5; local, average or max) is below the target. No equilibrium (Newton fails after
 *     max_cuts halvings, or the displacement of one solve exceeds max_displacement_m) is
 *     "collapse": CM_NOT_CONVERGED with the load fraction reached, and the model keeps
 *     its last equilibrium (the state is never left half-updated).
 *   - Stress is tension positive (FLAC), pore pressure compression positive, SI units.
 * Owner: the caller owns the model; pointers returned by accessors point into it.
 */
#ifndef MS_MODEL_H
#define MS_MODEL_H

#include "common/scene.h"
#include "common/mesh.h"

typedef struct ms_model ms_model;

/* Build from a loaded scene (checks the mechanics sections' keys), with the built-in
 * constitutive models, or with the registry reg (mat_ops.h). Defined in scene_mech.c. */
int ms_model_from_scene(const cm_scene *sc, ms_model **out);
typedef struct ms_mat_ops ms_mat_ops;
int ms_model_from_scene_models(const cm_scene *sc, const ms_mat_ops *const *reg, ms_model **out);
/* Load the scene file, check section types, build. */
int ms_model_load(const char *scene_path, ms_model **out);
void ms_model_free(ms_model *m);

typedef struct {
    double ratio;        /* final unbalanced-force ratio (kind of the model) */
    double ratio_local, ratio_average, ratio_max;
    int newton;          /* Newton iterations (all sub-steps) */
    int substeps;        /* sub-steps completed */
    int cuts;            /* sub-step halvings */
    double lambda;       /* load fraction reached (1 on success) */
    int collapse;        /* 1: no equilibrium found */
    double max_du_m;     /* largest nodal displacement increment of the solve */
    int n_plastic;       /* zones with a Gauss point on a yield surface now */
    double wall_s;
} ms_solve_info;

/* Solve to equilibrium. ratio_target <= 0: the model's target; max_newton <= 0: the
 * model's cap (per sub-step). info may be NULL. Defined in solve.c (with a fresh workspace;
 * solve.h's ms_model_solve_with keeps one between solves). */
int ms_model_solve(ms_model *m, double ratio_target, int max_newton, ms_solve_info *info);

/* The unbalanced-force ratios (local, average, max; model.h's solve definition) of the state
 * as it stands: f_ext (gravity, tractions, platens) against the internal force of the
 * current stress and pore pressure, before any solve; the model is not changed. */
int ms_model_unbalanced(ms_model *m, double ratio[3]);

/* Coupling inputs (per zone, nz values). Pore pressure and temperature are targets of the
 * next solve; saturations update K, G and cohesion at once (docs/mech-coupling.md 2.6: stress is
 * kept, new increments use the new moduli). */
int ms_model_set_pore_pressure(ms_model *m, const double *p_pa);
int ms_model_set_temperature(ms_model *m, const double *t_k);
int ms_model_set_saturation(ms_model *m, const double *s_hydrate, const double *s_ice);

/* Prescribe one displacement component of a node (m) for the following solves. */
int ms_model_prescribe(ms_model *m, int node, int comp, double value_m);

/* Zero displacement and strain, keep stress (FLAC practice after initial equilibrium). */
void ms_model_reset_displacement(ms_model *m);

/* Accessors. */
const cm_mesh *ms_model_mesh(const ms_model *m);
int ms_model_dim(const ms_model *m);            /* 2 or 3: displacement components per node */
int ms_model_n_zones(const ms_model *m);
int ms_model_n_nodes(const ms_model *m);
const double *ms_model_displacement(const ms_model *m); /* nn*dim (2-D: x, z) */
/* Volume averages over the zone's Gauss points (Voigt, Pa / engineering strain). */
void ms_model_zone_stress(const ms_model *m, int z, int effective, double s[6]);
void ms_model_zone_strain(const ms_model *m, int z, double e[6]);
/* Both of zone z's volume averages, strain and effective stress, from one computation of its
 * Gauss weights: the values ms_model_zone_strain and ms_model_zone_stress(.., 1, ..) give, to
 * the bit (the same sums), at half the Jacobians (the coupling's per-zone fields, coupling.c). */
void ms_model_zone_strain_stress(const ms_model *m, int z, double e[6], double s_eff[6]);
int ms_model_zone_flags(const ms_model *m, int z);   /* OR of the Gauss points' MC flags */
double ms_model_zone_bulk(const ms_model *m, int z);
double ms_model_zone_shear(const ms_model *m, int z);
double ms_model_zone_cohesion(const ms_model *m, int z);
double ms_model_zone_pore_pressure(const ms_model *m, int z);  /* at the last equilibrium, Pa */
double ms_model_zone_temperature(const ms_model *m, int z);    /* K */
double ms_model_zone_porosity(const ms_model *m, int z);
const char *ms_model_scene(const ms_model *m);
double ms_model_last_ratio(const ms_model *m);
long ms_model_n_solves(const ms_model *m);
long ms_model_n_newton(const ms_model *m);
/* [mechanics] reset_displacement (`mechsim run` zeroes u after the initial solve). */
int ms_model_resets_displacement(const ms_model *m);
int ms_model_linear_solver(const ms_model *m);      /* the cm_ls_kind of [mechanics] linear_solver */

#endif
