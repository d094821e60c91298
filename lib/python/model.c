/* kanesim.Model: a scene loaded from a file or a string and the model
 * compiled from it (kanesim.load / kanesim.loads), with its structure as
 * `kanesim check` reports it. Immutable; Simulations keep it alive. */
#include "kanesim_py.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- loading ---- */

/* The warnings of a loaded model as a list of str: the scene's, then the
 * assembly's (an initial state moved onto the loop closures: the CLI's
 * line, ks_model_adjustment_text). */
static PyObject *model_warnings(const ksp_model *self) {
  const ks_scene *sc = self->scene;
  const ks_model *m = self->model;
  PyObject *list = PyList_New(0);
  for (int i = 0; list && i < sc->nwarning; i++) {
    PyObject *w = ksp_str(sc->warnings[i]);
    if (!w || PyList_Append(list, w)) Py_CLEAR(list);
    Py_XDECREF(w);
  }
  char text[2 * KS_ERROR_TEXT];
  if (list && ks_model_adjustment_text(m, text, sizeof text)) {
    PyObject *w = ksp_str(text);
    if (!w || PyList_Append(list, w)) Py_CLEAR(list);
    Py_XDECREF(w);
  }
  return list;
}

/* A Model owning scene and model, after load rc (freed on failure, raising
 * kanesim.Error); issues the warnings as kanesim.SceneWarning. */
static PyObject *model_wrap(int rc, ks_scene *scene, ks_model *model, const ks_error *err) {
  if (rc) {
    ks_model_free(&model);
    ks_scene_free(&scene);
    return ksp_raise(err);
  }
  ksp_model *self = (ksp_model *)ksp_model_type.tp_alloc(&ksp_model_type, 0);
  if (!self) {
    ks_model_free(&model);
    ks_scene_free(&scene);
    return NULL;
  }
  self->scene = scene;
  self->model = model;
  PyObject *warnings = model_warnings(self);
  for (Py_ssize_t i = 0; warnings && i < PyList_GET_SIZE(warnings); i++)
    if (PyErr_WarnEx(ksp_warning_type, PyUnicode_AsUTF8(PyList_GET_ITEM(warnings, i)), 2)) Py_CLEAR(warnings);
  if (!warnings) {
    Py_DECREF(self);
    return NULL;
  }
  Py_DECREF(warnings);
  return (PyObject *)self;
}

/* The Model of scene after its load status rc (on success compiled with the
 * GIL released; on failure kanesim.Error with err's message). */
PyObject *ksp_model_make(int rc, ks_scene *scene, ks_error *err) {
  ks_model *model = NULL;
  if (!rc) {
    Py_BEGIN_ALLOW_THREADS
    rc = ks_model_compile(scene, &model, err);
    Py_END_ALLOW_THREADS
  }
  return model_wrap(rc, scene, model, err);
}

/* kanesim.load(path) */
PyObject *ksp_load(PyObject *mod, PyObject *args, PyObject *kw);
PyObject *ksp_load(PyObject *mod, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"path", NULL};
  PyObject *bytes = NULL;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O&:load", kwlist, PyUnicode_FSConverter, &bytes)) return NULL;
  const char *path = PyBytes_AS_STRING(bytes);
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  ks_error err = {0};
  int rc;
  Py_BEGIN_ALLOW_THREADS
  rc = ks_scene_load_file(path, &scene, &err);
  if (!rc) rc = ks_model_compile(scene, &model, &err);
  Py_END_ALLOW_THREADS
  Py_DECREF(bytes);
  return model_wrap(rc, scene, model, &err);
}

/* kanesim.loads(text, source="<string>") */
PyObject *ksp_loads(PyObject *mod, PyObject *args, PyObject *kw);
PyObject *ksp_loads(PyObject *mod, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"text", "source", NULL};
  const char *text = NULL, *source = "<string>";
  if (!PyArg_ParseTupleAndKeywords(args, kw, "s|s:loads", kwlist, &text, &source)) return NULL;
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  ks_error err = {0};
  int rc;
  Py_BEGIN_ALLOW_THREADS /* text and source stay valid: args hold the str objects */
  rc = ks_scene_load_string(text, source, &scene, &err);
  if (!rc) rc = ks_model_compile(scene, &model, &err);
  Py_END_ALLOW_THREADS
  return model_wrap(rc, scene, model, &err);
}

/* json.dumps's default for Scene.from_dict: numpy arrays and scalars as
 * their tolist(); anything else TypeError, as json.dumps says it. */
static PyObject *dict_default(PyObject *unused, PyObject *o) {
  if (PyObject_HasAttrString(o, "tolist")) return PyObject_CallMethod(o, "tolist", NULL);
  return PyErr_Format(PyExc_TypeError, "Scene.from_dict: a %.100s is not a JSON value", Py_TYPE(o)->tp_name);
}
static PyMethodDef dict_default_def = {"default", dict_default, METH_O, NULL};

/* Scene.from_dict(d, source="<dict>") */
PyObject *ksp_from_dict(PyObject *cls, PyObject *args, PyObject *kw);
PyObject *ksp_from_dict(PyObject *cls, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"d", "source", NULL};
  PyObject *d = NULL;
  const char *source = "<dict>";
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O!|s:from_dict", kwlist, &PyDict_Type, &d, &source)) return NULL;
  PyObject *json = PyImport_ImportModule("json");
  PyObject *dumps = json ? PyObject_GetAttrString(json, "dumps") : NULL;
  PyObject *def = dumps ? PyCFunction_New(&dict_default_def, NULL) : NULL;
  PyObject *dargs = def ? PyTuple_Pack(1, d) : NULL;
  PyObject *dkw = dargs ? Py_BuildValue("{s:O,s:O}", "allow_nan", Py_False, "default", def) : NULL;
  PyObject *text = dkw ? PyObject_Call(dumps, dargs, dkw) : NULL; /* NaN, inf: ValueError */
  Py_XDECREF(dkw);
  Py_XDECREF(dargs);
  Py_XDECREF(def);
  Py_XDECREF(dumps);
  Py_XDECREF(json);
  const char *utf8 = text ? PyUnicode_AsUTF8(text) : NULL;
  if (!utf8) {
    Py_XDECREF(text);
    return NULL;
  }
  ks_scene *scene = NULL;
  ks_error err = {0};
  int rc;
  /* utf8 stays valid: text is held; its lines are json.dumps's, not the user's: no LINE:COL */
  Py_BEGIN_ALLOW_THREADS
  rc = ks_scene_load_string_flags(utf8, source, KS_SCENE_NO_POSITION, &scene, &err);
  Py_END_ALLOW_THREADS
  PyObject *m = ksp_model_make(rc, scene, &err);
  Py_DECREF(text);
  return m;
}

/* ---- the type ---- */

static void model_dealloc(ksp_model *self) {
  ks_model_free(&self->model); /* the model points into the scene: freed first */
  ks_scene_free(&self->scene);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* A tuple of n names. */
static PyObject *names(int n, const char *(*name)(const ks_scene *, int), const ks_scene *sc) {
  PyObject *t = PyTuple_New(n);
  for (int i = 0; t && i < n; i++) {
    PyObject *s = ksp_str(name(sc, i));
    if (!s) Py_CLEAR(t);
    else PyTuple_SET_ITEM(t, i, s);
  }
  return t;
}
static const char *body_name(const ks_scene *sc, int i) { return sc->bodies[i].name; }
static const char *joint_name(const ks_scene *sc, int i) { return sc->joints[i].name; }

static PyObject *get_bodies(ksp_model *self, void *c) { return names(self->scene->nbody, body_name, self->scene); }
static PyObject *get_joints(ksp_model *self, void *c) {
  return names(self->scene->njoint, joint_name, self->scene);
}
static PyObject *get_source(ksp_model *self, void *c) { return ksp_str(self->scene->source); }
static PyObject *get_name(ksp_model *self, void *c) { return ksp_str(self->scene->name); }
static PyObject *get_dof(ksp_model *self, void *c) { return PyLong_FromLong(self->model->ndof); }
static PyObject *get_nq(ksp_model *self, void *c) { return PyLong_FromLong(self->model->nq); }
static PyObject *get_nv(ksp_model *self, void *c) { return PyLong_FromLong(self->model->nv); }
static PyObject *get_t_end(ksp_model *self, void *c) {
  return PyFloat_FromDouble(self->scene->has_t_end ? self->scene->t_end : 1.0);
}
static PyObject *get_dt_out(ksp_model *self, void *c) {
  return PyFloat_FromDouble(self->scene->has_dt_out ? self->scene->dt_out : 0.01);
}
static PyObject *get_warnings(ksp_model *self, void *c) {
  PyObject *l = model_warnings(self), *t = l ? PyList_AsTuple(l) : NULL;
  Py_XDECREF(l);
  return t;
}
static PyObject *get_planar(ksp_model *self, void *c) {
  return PyBool_FromLong(ks_model_planar(self->model, NULL, 0));
}
static PyObject *get_planar_reason(ksp_model *self, void *c) {
  char why[256] = "";
  if (ks_model_planar(self->model, why, sizeof why)) Py_RETURN_NONE;
  return ksp_str(why);
}
static PyObject *get_formulation(ksp_model *self, void *c) {
  char why[256];
  return ksp_str(ks_formulation_name(ks_formulation_choose(self->model, why, sizeof why)));
}
static PyObject *get_formulation_reason(ksp_model *self, void *c) {
  char why[256] = "";
  ks_formulation_choose(self->model, why, sizeof why);
  return ksp_str(why);
}

static PyGetSetDef model_getset[] = {
    {"source", (getter)get_source, NULL, "The file the scene came from (loads: its source argument).", NULL},
    {"name", (getter)get_name, NULL, "The scene's \"name\" (\"\" if absent).", NULL},
    {"bodies", (getter)get_bodies, NULL,
     "The bodies' names (a tuple, the scene's order; the ground is not a body).", NULL},
    {"joints", (getter)get_joints, NULL, "The joints' names (a tuple, the scene's order).", NULL},
    {"dof", (getter)get_dof, NULL, "Degrees of freedom (mobility, dependent loop rows removed).", NULL},
    {"nq", (getter)get_nq, NULL,
     "Maximal position coordinates: 7 per rigid body (r, quaternion w x y z), 3 per particle.", NULL},
    {"nv", (getter)get_nv, NULL, "Maximal speeds: 6 per rigid body (v world, omega body axes), 3 per particle.",
     NULL},
    {"planar", (getter)get_planar, NULL,
     "True when every joint, body, force and the initial state keep all motion in parallel planes (planar mode).",
     NULL},
    {"planar_reason", (getter)get_planar_reason, NULL,
     "When not planar: one line saying what breaks it; None when planar.", NULL},
    {"formulation", (getter)get_formulation, NULL,
     "The formulation formulation=\"auto\" picks: \"joint\" or \"maximal\".", NULL},
    {"formulation_reason", (getter)get_formulation_reason, NULL, "Why auto picks it (one line).", NULL},
    {"t_end", (getter)get_t_end, NULL, "The scene's end time (default 1.0 s): Simulation.run's default.", NULL},
    {"dt_out", (getter)get_dt_out, NULL, "The scene's output interval (default 0.01 s): Simulation.run's default.",
     NULL},
    {"warnings", (getter)get_warnings, NULL,
     "The warnings of loading and assembly (a tuple of str), also issued as kanesim.SceneWarning.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

/* ks_model_report_options for m under o (NULL: `kanesim check`'s standard
 * output) into a new malloc'd text *buf: 0, or -1 with MemoryError (the only
 * write errors of a memory stream). */
static int report_buffer(const ks_model *m, const ks_sim_options *o, char **buf) {
  size_t len = 0;
  *buf = NULL;
  FILE *f = open_memstream(buf, &len); /* in memory: no file left behind */
  int rc = f ? ks_model_report_options(m, o, f) : KS_ERR_MEMORY;
  if (f && fclose(f) && !rc) rc = KS_ERR_IO;
  if (!rc) return 0;
  free(*buf);
  *buf = NULL;
  PyErr_NoMemory();
  return -1;
}

/* ks_model_report's text for m as a str. */
static PyObject *report_text(const ks_model *m) {
  char *buf;
  if (report_buffer(m, NULL, &buf)) return NULL;
  PyObject *text = ksp_str(buf);
  free(buf);
  return text;
}

/* Model.report() -> str */
static PyObject *model_report(ksp_model *self, PyObject *unused) { return report_text(self->model); }

/* The value of a report line: an int for a whole number, a float for another
 * number (assembly_q, assembly_u), else the str. */
static PyObject *report_value(const char *v) {
  const char *p = v + (*v == '-');
  int digits = *p != 0, numeric = *p >= '0' && *p <= '9';
  for (; *p; p++) digits &= *p >= '0' && *p <= '9';
  if (digits) return PyLong_FromString(v, NULL, 10);
  char *end = NULL;
  double x = numeric ? strtod(v, &end) : 0;
  return numeric && end && !*end ? PyFloat_FromDouble(x) : ksp_str(v);
}

/* Model.check() -> dict: ks_model_report's key=value lines in their order. */
PyObject *ksp_model_check(ksp_model *self, PyObject *unused) { return ksp_report_dict(self->model, NULL); }

/* The report of m under o as a dict (kanesim_py.h): whole numbers as int,
 * other numbers as float, planar as bool, planar_reason None when planar, the
 * redundant_row lines as the list redundant_rows (last). */
PyObject *ksp_report_dict(const ks_model *m, const ks_sim_options *o) {
  char *buf;
  if (report_buffer(m, o, &buf)) return NULL;
  PyObject *d = PyDict_New(), *rows = PyList_New(0);
  int bad = !d || !rows;
  char *line = buf, *next;
  for (; !bad && *line; line = next) {
    next = strchr(line, '\n');
    if (next) *next++ = 0;
    else next = line + strlen(line);
    char *eq = strchr(line, '=');
    if (!eq) continue;
    *eq = 0;
    const char *key = line, *v = eq + 1;
    if (!strcmp(key, "redundant_row")) {
      PyObject *s = ksp_str(v);
      bad = !s || PyList_Append(rows, s);
      Py_XDECREF(s);
    } else if (!strcmp(key, "planar")) { /* planar_reason right after it: None when planar */
      bad = ksp_dict_put(d, key, PyBool_FromLong(strcmp(v, "0") != 0)) ||
            PyDict_SetItemString(d, "planar_reason", Py_None);
    } else {
      bad = ksp_dict_put(d, key, report_value(v));
    }
  }
  free(buf);
  if (bad || PyDict_SetItemString(d, "redundant_rows", rows)) {
    Py_XDECREF(d);
    Py_XDECREF(rows);
    return NULL;
  }
  Py_DECREF(rows);
  return d;
}

static PyObject *model_repr(ksp_model *self) {
  PyObject *name = get_name(self, NULL), *source = get_source(self, NULL), *r = NULL;
  if (name && source)
    r = PyUnicode_FromFormat("<kanesim.Model %R from %R: %d bodies, %d joints, %d dof>", name, source,
                             self->model->nbody, self->model->njoint, self->model->ndof);
  Py_XDECREF(name);
  Py_XDECREF(source);
  return r;
}

PyDoc_STRVAR(cls_load_doc,
             "Scene.load(path) -> Scene\n\n"
             "A scene file, as kanesim.load(path): a JSON scene (apps/scenes/FORMAT.md), a URDF\n"
             "(.urdf) or an MJCF (.xml, .mjcf) model -- every model `kanesim run` accepts.");
PyDoc_STRVAR(cls_loads_doc,
             "Scene.loads(text, source=\"<string>\") -> Scene\n\n"
             "The text of a scene (JSON, or XML when it starts with '<'), as kanesim.loads.");
PyDoc_STRVAR(cls_from_dict_doc,
             "Scene.from_dict(d, source=\"<dict>\") -> Scene\n\n"
             "A scene given as the dict json.load(scene_file) gives (the keys of apps/scenes/FORMAT.md);\n"
             "numpy arrays and scalars are taken as lists and numbers. Errors name the JSON path as for a\n"
             "file, without a line and column (\"<dict>: bodies[1].mass: ...\"); NaN or infinity:\n"
             "ValueError.");

static PyMethodDef model_methods[] = {
    {"load", (PyCFunction)(void (*)(void))ksp_load, METH_VARARGS | METH_KEYWORDS | METH_CLASS, cls_load_doc},
    {"loads", (PyCFunction)(void (*)(void))ksp_loads, METH_VARARGS | METH_KEYWORDS | METH_CLASS, cls_loads_doc},
    {"from_dict", (PyCFunction)(void (*)(void))ksp_from_dict, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     cls_from_dict_doc},
    {"check", (PyCFunction)ksp_model_check, METH_NOARGS,
     "check() -> dict\n\n"
     "The structure `kanesim check` prints (report()'s lines), with the same keys in its\n"
     "order: bodies, joints (counts), coordinates (maximal speeds), constraints (joint rows),\n"
     "redundant (dependent rows), dof, loop_blocks, loop_closures, formulation and\n"
     "formulation_reason (what auto picks), integrator and integrator_reason (what auto\n"
     "picks at the default tolerances), planar (bool), planar_reason (None when planar),\n"
     "when the assembly moved the given q0 / u0 assembly_q (float: the largest coordinate\n"
     "change), assembly_q_unit (\"rad\", \"m\"), assembly_q_at (its column, \"crank.q\") and\n"
     "the same three assembly_u* for the rates, and last redundant_rows (\"joint.fx\" ..\n"
     "\"joint.mz\" of each dependent row, from the redundant_row lines). Counts are ints,\n"
     "reasons str."},
    {"report", (PyCFunction)model_report, METH_NOARGS,
     "report() -> str\n\n"
     "The text `kanesim check` prints, byte for byte: its key=value lines (the public C\n"
     "function ks_model_report). print(model.report(), end=\"\") prints what the CLI does."},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(model_doc,
             "A scene and the model compiled from it: kanesim.Scene and kanesim.Model are this one\n"
             "type. Made by Scene.load(path), Scene.loads(text), Scene.from_dict(d), kanesim.gen.chain(n)\n"
             "and the other generators (kanesim.load / kanesim.loads: the same as Scene.load / loads).\n\n"
             "Immutable. Properties: source, name, bodies, joints, dof, nq, nv, planar,\n"
             "planar_reason, formulation, formulation_reason, t_end, dt_out, warnings;\n"
             "check() gives the structure report of `kanesim check` as a dict, report() as its\n"
             "text. A Sim (Simulation) keeps its Scene alive.");

PyTypeObject ksp_model_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "kanesim.Model",
    .tp_basicsize = sizeof(ksp_model),
    .tp_dealloc = (destructor)model_dealloc,
    .tp_repr = (reprfunc)model_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = model_doc,
    .tp_methods = model_methods,
    .tp_getset = model_getset,
};
