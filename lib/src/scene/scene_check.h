/* Numeric sanity of a scene: numbers that are valid JSON and pass the field
 * checks of scene_json.c, but that the equations of motion cannot carry in
 * double precision (a 1e308 kg mass, an angle of 1e300 rad, a 1e300 rad/s
 * rate). Run by the loader (errors and warnings) and again by
 * ks_model_compile (errors only), so scenes built in memory get it too.
 *
 * The thresholds, and why:
 *  - KS_SANE_MAX bounds the magnitude of every number of the scene and of
 *    every force, moment / L and acceleration formed from them (L: the length
 *    scale, ks_scene_length_scale): the integrator's WRMS norms and Newton's
 *    Gram matrices square such values and sum them over up to ~1e7 unknowns,
 *    and (1e150)^2 x 1e7 = 1e307 still stays below DBL_MAX (1.8e308);
 *  - KS_SANE_MIN_MASS = 1 / KS_SANE_MAX bounds masses from below, and the
 *    inverse inertia from above by KS_SANE_MAX: the engines form 1 / m and
 *    the inverse inertia;
 *  - KS_COORD_MAX bounds joint coordinates, body positions and what the
 *    initial rates reach within the scene's t_end, in rad for angles and in
 *    units of L for lengths: beyond 1e12 a coordinate's round-off
 *    (|q| x 2.2e-16 = 2.2e-4) exceeds 1e-4 rad (or L), sines, cosines and
 *    positions are wrong in their fourth digit, and the coordinate means
 *    nothing;
 *  - KS_COORD_WARN: above 1e8 (rad, or L) the round-off (2.2e-8) exceeds the
 *    default atol 1e-8; accepted with a warning. */
#ifndef KANESIM_SCENE_CHECK_H
#define KANESIM_SCENE_CHECK_H

#include "kanesim/scene.h"

#define KS_SANE_MAX 1e150
#define KS_SANE_MIN_MASS 1e-150
#define KS_COORD_MAX 1e12
#define KS_COORD_WARN 1e8

/* A warning at a JSON path (text without file or path); returns 0, or an
 * error code that stops the check (and has been recorded). */
typedef int (*ks_scene_warn_fn)(void *ctx, const char *path, const char *text);

/* The mechanism's length scale: RMS of the nonzero joint-frame offsets on
 * bodies (ground-side frames excluded), 1 when there are none; the model's
 * length_scale (it divides moments in norms and tolerances). */
double ks_scene_length_scale(const ks_scene *s);

/* Check every number of s against the thresholds above. Returns 0, or
 * KS_ERR_SCENE with err->text one line "SOURCE: JSON.PATH: what is wrong"
 * naming the body, joint or force (the first problem in file order: first
 * every number's own range, then coordinates and the products). Warnings go
 * to warn(ctx, path, text) when warn is not NULL; a non-zero return of warn
 * is returned as is. */
int ks_scene_check_numbers(const ks_scene *s, ks_scene_warn_fn warn, void *ctx, ks_error *err);

/* The same, with the JSON path of the number that failed copied into
 * fail_path (KS_PATH_LEN bytes, base/text.h; NULL: not wanted) when it
 * returns KS_ERR_SCENE: the loader places it in the text (json_locate.h). */
int ks_scene_check_numbers_at(const ks_scene *s, ks_scene_warn_fn warn, void *ctx, ks_error *err, char *fail_path);

#endif
