/*
 * sav.h - mechsim's state file (the analog of FLAC3D.SAV): one HDF5 file holding the
 * complete mechanical model, so that `restore` needs nothing else (no scene).
 *
 * Layout (format "hbsim-mechsim-sav" 1.0; readers refuse another major):
 *   /            attributes format, format_version [major, minor], producer, scene
 *   /mesh        attributes geometry (0 cartesian, 1 rz), n [nx ny nz]; edges_x/_y/_z (m)
 *   /control     solve control ([mechanics]) as attributes
 *   /materials/NNN, /boundaries/NNN   one group per material / boundary, attributes
 *   /zone        material, bulk_modulus, shear_modulus, cohesion, pore_pressure,
 *                temperature, sat_hydrate, sat_ice, targets, references, porosity, ...
 *   /gp          stress_effective (ng x 6), strain, plastic_strain, plastic_eq, flags
 *   /node        displacement (nn x dim), prescribed_mask/prescribed_value (nn x dim)
 *   /counters    solve counts, last ratio, the last import's step/iteration/time
 *   /history/NNN name, kind, index, comp attributes; values (one per solve)
 * Nothing time- or host-dependent is stored, so restore + save reproduces the file's
 * content exactly (h5diff shows nothing). Writes go to a temporary name and are renamed
 * over the final one only when complete (fsutil.h): a failed save leaves the old SAV.
 */
#ifndef MS_SAV_H
#define MS_SAV_H

#include "mechsim/model.h"
#include "common/fsutil.h"

/* Refuses (CM_ERR_NUMERIC naming the file and the value, no file written) a model that
 * ms_sav_read() would refuse: a non-finite value or one out of its range. */
int ms_sav_write(const ms_model *m, const char *path, const cm_io *io);
/* Read a SAV into a new model, validated before it is returned (sav.c, sav_check): every
 * index and enum in range for the model the file describes (zone, node and history
 * indices, material ids, faces, boundary types, ratio kind, solver, history kinds), every
 * dataset of the shape the mesh implies, every float finite (tension_pa, grain_bulk_pa
 * may be +inf: no limit) and inside the bounds of the scene reader (moduli > 0, porosity
 * in (0, 1), saturations in [0, 1], T > 0, ...). CM_ERR_IO when the file is missing or
 * unreadable (exit 1); anything else, a damaged or foreign file included, is CM_ERR_INPUT
 * (exit 2) naming the file, the object (/group/dataset[i] or attribute) and what was
 * expected. */
int ms_sav_read(const char *path, ms_model **out);
/* A new model holding what the SAV of s holds, exactly as ms_sav_read() of
 * ms_sav_write(s) would build it (restore without the file: mechsim serve's cache). */
int ms_sav_clone(const ms_model *s, ms_model **out);
/* *dst made what ms_sav_clone(s) gives, in place when it can: when *dst holds the mesh a
 * clone of s builds (the same kind, sizes and coordinates, bit for bit) and as many materials
 * and boundaries, s's state is copied into *dst's arrays (every array and value the SAV
 * holds; the mesh and what is derived from it kept), else a clone replaces *dst (freed; NULL:
 * none). mechsim serve's `restore -` and `accept` each iteration: the mesh is not rebuilt nor
 * the arrays allocated again. On failure (CM_ERR_NOMEM) *dst is as it was. */
int ms_sav_clone_into(ms_model **dst, const ms_model *s);

#endif
