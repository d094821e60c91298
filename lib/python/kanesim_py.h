/* The Python module kanesim (CPython C API over the public kanesim API only):
 * declarations shared by its four files, one per concern:
 *   module.c      the module, kanesim.Error, load / loads, kanesim.gen
 *   model.c       kanesim.Scene (= kanesim.Model): a loaded scene and its compiled model
 *   simulation.c  kanesim.Simulation and kanesim.Sim: options, advance, rows, run, state, stats
 *   result.c      kanesim.Result: Sim.run's rows indexed by column name
 * Python.h comes first (it sets the feature macros); numpy's C API is
 * imported once, in module.c, and shared through PY_ARRAY_UNIQUE_SYMBOL. */
#ifndef KANESIM_PY_H
#define KANESIM_PY_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"
#include "kanesim/status.h"

/* kanesim.Model: owns the scene and the model compiled from it (the model
 * points into the scene, so the scene is freed last). */
typedef struct {
  PyObject_HEAD
  ks_scene *scene;
  ks_model *model;
} ksp_model;

extern PyTypeObject ksp_model_type;

/* The Model (Scene) of scene after its load status rc: compiled with the GIL
 * released and owning scene; kanesim.Error with err's message when rc or the
 * compilation fails (scene freed). */
PyObject *ksp_model_make(int rc, ks_scene *scene, ks_error *err);

/* Model.check(): the structure report (ks_model_report's lines) as a dict. */
PyObject *ksp_model_check(ksp_model *self, PyObject *unused);

/* The structure report of m under options o (ks_model_report_options; NULL:
 * Model.check()'s) as a dict. */
PyObject *ksp_report_dict(const ks_model *m, const ks_sim_options *o);

extern PyTypeObject ksp_sim_type;    /* kanesim.Simulation */
extern PyTypeObject ksp_simx_type;   /* kanesim.Sim: a Simulation whose run() gives a Result */
extern PyTypeObject ksp_result_type; /* kanesim.Result */

/* A kanesim.Result of columns (a sequence of str, copied) and rows (a 2-D
 * float64 array of as many columns, kept). */
PyObject *ksp_result_new(PyObject *columns, PyObject *rows);

/* kanesim.Error (a RuntimeError): the library's one-line message, with the
 * attribute code (a ks_status value). */
extern PyObject *ksp_error_type;

/* kanesim.SceneWarning (a UserWarning): a scene accepted with a warning. */
extern PyObject *ksp_warning_type;

/* kanesim.Cancelled (a kanesim.Error): a call stopped by Simulation.cancel(). */
extern PyObject *ksp_cancelled_type;

/* A new kanesim.Error instance for err (NULL with a Python error set on failure). */
PyObject *ksp_error_new(const ks_error *err);
/* The same of type, kanesim.Error or a subclass. */
PyObject *ksp_error_new_as(PyObject *type, const ks_error *err);

/* Raise kanesim.Error for err; returns NULL. */
PyObject *ksp_raise(const ks_error *err);
/* Raise an exception of type (kanesim.Error or a subclass) for err; returns NULL. */
PyObject *ksp_raise_as(PyObject *type, const ks_error *err);

/* A str from the library's bytes (file names may not be UTF-8: undecodable
 * bytes become surrogates, as os.fsdecode does). */
PyObject *ksp_str(const char *text);

/* Set d[key] = v and drop the reference v: 0, or -1 when v is NULL (an error
 * already set) or on failure. */
int ksp_dict_put(PyObject *d, const char *key, PyObject *v);

#endif
