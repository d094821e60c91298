/* The Python module kanesim: kanesim.Error, kanesim.SceneWarning, the scene
 * generators (kanesim.gen) and the module's set-up. load / loads are in
 * model.c, the Simulation in simulation.c. */
#include "kanesim_py.h"

#include "kanesim/exact.h"

#include "kanesim/version.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PY_ARRAY_UNIQUE_SYMBOL kanesim_ARRAY_API
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

PyObject *ksp_error_type = NULL;
PyObject *ksp_cancelled_type = NULL;
PyObject *ksp_warning_type = NULL;

/* ---- errors ---- */

/* A str from the library's bytes (undecodable bytes as surrogates). */
PyObject *ksp_str(const char *text) { return PyUnicode_DecodeFSDefault(text ? text : ""); }

/* A new kanesim.Error for err, with .code and .status. */
PyObject *ksp_error_new(const ks_error *err) { return ksp_error_new_as(ksp_error_type, err); }

/* The same of type (kanesim.Error or a subclass). */
PyObject *ksp_error_new_as(PyObject *type, const ks_error *err) {
  PyObject *msg = ksp_str(err->text[0] ? err->text : ks_status_text(err->code));
  if (!msg) return NULL;
  PyObject *exc = PyObject_CallOneArg(type, msg);
  Py_DECREF(msg);
  if (!exc) return NULL;
  PyObject *code = PyLong_FromLong(err->code);
  PyObject *status = ksp_str(ks_status_text(err->code));
  int bad = !code || !status || PyObject_SetAttrString(exc, "code", code) ||
            PyObject_SetAttrString(exc, "status", status);
  Py_XDECREF(code);
  Py_XDECREF(status);
  if (bad) {
    Py_DECREF(exc);
    return NULL;
  }
  return exc;
}

/* Set d[key] = v and drop v. */
int ksp_dict_put(PyObject *d, const char *key, PyObject *v) {
  int rc = v ? PyDict_SetItemString(d, key, v) : -1;
  Py_XDECREF(v);
  return rc;
}

/* Raise kanesim.Error for err. */
PyObject *ksp_raise(const ks_error *err) { return ksp_raise_as(ksp_error_type, err); }

/* Raise an exception of type (kanesim.Error or a subclass) for err. */
PyObject *ksp_raise_as(PyObject *type, const ks_error *err) {
  PyObject *exc = ksp_error_new_as(type, err);
  if (exc) {
    PyErr_SetObject(type, exc);
    Py_DECREF(exc);
  }
  return NULL;
}

/* ---- generators ---- */

/* One generator: its name and the writer of its one size. */
typedef struct {
  const char *name;
  int (*write)(FILE *f, long n);
} gen_sized;

static const gen_sized gen_table[] = {
    {"chain", ks_gen_chain_write}, {"ladder", ks_gen_ladder_write},         {"fourbars", ks_gen_fourbars_write},
    {"rope", ks_gen_rope_write},   {"ropeladder", ks_gen_ropeladder_write},
};
#define GEN_NAMES "chain, tree, ladder, fourbars, rope, ropeladder"

/* A size argument: -1 when absent (None), else a whole number >= 1 (TypeError
 * for a non-integer, ValueError below 1). Returns 0, or -1 with an error set. */
static int gen_size(PyObject *o, const char *what, long *out) {
  *out = -1;
  if (!o || o == Py_None) return 0;
  if (PyBool_Check(o) || !PyIndex_Check(o)) {
    PyErr_Format(PyExc_TypeError, "gen: %s must be an int, not %.100s", what, Py_TYPE(o)->tp_name);
    return -1;
  }
  long v = PyLong_AsLong(o);
  if (v == -1 && PyErr_Occurred()) return -1;
  if (v < 1 || v > KS_GEN_MAX) {
    PyErr_Format(PyExc_ValueError, "gen: %s must be from 1 to %ld, got %ld", what, KS_GEN_MAX, v);
    return -1;
  }
  *out = v;
  return 0;
}

/* The JSON text of generator kind (checked: one of gen_table or "tree") with
 * size n, or depth and branching for a tree, into a new malloc'd *buf of *len
 * bytes, written with the GIL released: 0, or -1 with ValueError (a size out
 * of range) or MemoryError. */
static int gen_buffer(const char *kind, long n, long depth, long branching, char **buf, size_t *len) {
  int tree = !strcmp(kind, "tree");
  int (*write)(FILE *, long) = NULL;
  for (size_t i = 0; i < sizeof gen_table / sizeof gen_table[0]; i++)
    if (!strcmp(kind, gen_table[i].name)) write = gen_table[i].write;
  *buf = NULL;
  *len = 0;
  FILE *f = open_memstream(buf, len);
  if (!f) {
    PyErr_NoMemory();
    return -1;
  }
  int rc;
  Py_BEGIN_ALLOW_THREADS
  rc = tree ? ks_gen_tree_write(f, depth, branching) : write(f, n);
  if (fclose(f) && !rc) rc = KS_ERR_MEMORY;
  Py_END_ALLOW_THREADS
  if (!rc) return 0;
  free(*buf);
  *buf = NULL;
  if (rc == KS_ERR_ARGUMENT) PyErr_Format(PyExc_ValueError, "gen: %s: size out of range", kind);
  else PyErr_NoMemory(); /* the only write errors of a memory stream */
  return -1;
}

/* Check a generator call's kind and sizes (what gen() takes): 0, or -1 with
 * ValueError / TypeError. */
static int gen_check(const char *kind, long n, long depth, long branching) {
  int tree = !strcmp(kind, "tree"), known = tree;
  for (size_t i = 0; i < sizeof gen_table / sizeof gen_table[0]; i++) known |= !strcmp(kind, gen_table[i].name);
  if (!known) {
    PyErr_Format(PyExc_ValueError, "gen: unknown kind '%s' (one of " GEN_NAMES ")", kind);
    return -1;
  }
  if (tree && (depth < 0 || branching < 0 || n >= 0)) {
    PyErr_Format(PyExc_TypeError, "gen: tree takes depth= and branching= (and no n)");
    return -1;
  }
  if (!tree && (n < 0 || depth >= 0 || branching >= 0)) {
    PyErr_Format(PyExc_TypeError, "gen: %s takes n (and no depth or branching)", kind);
    return -1;
  }
  long nrod = 0;
  if (tree && ks_gen_tree_size(depth, branching, &nrod)) {
    PyErr_Format(PyExc_ValueError, "gen: tree depth=%ld branching=%ld has more than %ld rods", depth, branching,
                 KS_GEN_MAX);
    return -1;
  }
  return 0;
}

/* kanesim.gen(kind, n=None, depth=None, branching=None) -> str */
static PyObject *ksp_gen(PyObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"kind", "n", "depth", "branching", NULL};
  const char *kind = NULL;
  PyObject *on = NULL, *odepth = NULL, *obranch = NULL;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "s|O$OO:gen", kwlist, &kind, &on, &odepth, &obranch)) return NULL;
  long n, depth, branching;
  if (gen_size(on, "n", &n) || gen_size(odepth, "depth", &depth) || gen_size(obranch, "branching", &branching) ||
      gen_check(kind, n, depth, branching))
    return NULL;
  char *buf;
  size_t len;
  if (gen_buffer(kind, n, depth, branching, &buf, &len)) return NULL;
  PyObject *text = PyUnicode_FromStringAndSize(buf, (Py_ssize_t)len);
  free(buf);
  return text;
}

/* The Scene of generator kind, as `kanesim run gen:KIND:...` loads it: the
 * chain built directly (source "<gen chain>"), the others through their JSON
 * text (source "<gen KIND>"). */
static PyObject *gen_scene(const char *kind, long n, long depth, long branching) {
  if (gen_check(kind, n, depth, branching)) return NULL;
  ks_scene *scene = NULL;
  ks_error err = {0};
  int rc;
  if (!strcmp(kind, "chain")) {
    Py_BEGIN_ALLOW_THREADS
    rc = ks_gen_chain_scene(n, &scene, &err);
    Py_END_ALLOW_THREADS
    return ksp_model_make(rc, scene, &err);
  }
  char *buf, source[32];
  size_t len;
  if (gen_buffer(kind, n, depth, branching, &buf, &len)) return NULL;
  snprintf(source, sizeof source, "<gen %s>", kind);
  Py_BEGIN_ALLOW_THREADS
  rc = ks_scene_load_string(buf, source, &scene, &err);
  Py_END_ALLOW_THREADS
  free(buf);
  return ksp_model_make(rc, scene, &err);
}

/* gen.KIND(n) for the generators of one size. */
static PyObject *gen_sized_scene(const char *kind, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"n", NULL};
  char fmt[32];
  snprintf(fmt, sizeof fmt, "O:%s", kind);
  PyObject *on = NULL;
  long n;
  if (!PyArg_ParseTupleAndKeywords(args, kw, fmt, kwlist, &on) || gen_size(on, "n", &n)) return NULL;
  return gen_scene(kind, n, -1, -1);
}

#define GEN_SIZED(kind)                                                        \
  static PyObject *gen_##kind(PyObject *self, PyObject *args, PyObject *kw) { \
    return gen_sized_scene(#kind, args, kw);                                  \
  }
GEN_SIZED(chain)
GEN_SIZED(ladder)
GEN_SIZED(fourbars)
GEN_SIZED(rope)
GEN_SIZED(ropeladder)

/* gen.tree(depth, branching) */
static PyObject *gen_tree(PyObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"depth", "branching", NULL};
  PyObject *od = NULL, *ob = NULL;
  long depth, branching;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OO:tree", kwlist, &od, &ob) || gen_size(od, "depth", &depth) ||
      gen_size(ob, "branching", &branching))
    return NULL;
  return gen_scene("tree", -1, depth, branching);
}

#define GEN_DEF(kind, doc) \
  {#kind, (PyCFunction)(void (*)(void))gen_##kind, METH_VARARGS | METH_KEYWORDS, doc}
static PyMethodDef gen_methods[] = {
    GEN_DEF(chain, "chain(n) -> Scene\n\nn uniform rods on revolute joints hanging from the ground (the "
                   "contract's chain; `kanesim run gen:chain:n=N`)."),
    GEN_DEF(tree, "tree(depth, branching) -> Scene\n\nFull planar tree of rods on revolute joints."),
    GEN_DEF(ladder, "ladder(n) -> Scene\n\nPlanar ladder of n rungs (n loops)."),
    GEN_DEF(fourbars, "fourbars(n) -> Scene\n\nA row of n parallelogram four-bars sharing cranks."),
    GEN_DEF(rope, "rope(n) -> Scene\n\n3-D chain of n rods on spherical joints."),
    GEN_DEF(ropeladder, "ropeladder(n) -> Scene\n\n3-D twisted rope ladder of n rungs (3n bodies, n loops)."),
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(gen_doc,
             "kanesim.gen: the scene generators of `kanesim gen`.\n\n"
             "  gen.chain(n)       n rods on revolute joints hanging from the ground\n"
             "  gen.tree(depth, branching)  full planar tree of rods\n"
             "  gen.ladder(n)      planar ladder of n rungs (n loops)\n"
             "  gen.fourbars(n)    a row of n parallelogram four-bars\n"
             "  gen.rope(n)        3-D chain of n rods on spherical joints\n"
             "  gen.ropeladder(n)  3-D twisted rope ladder of n rungs (3n bodies, n loops)\n"
             "each give a Scene, the one `kanesim run gen:KIND:n=N` runs (its source \"<gen KIND>\").\n"
             "Sizes are ints from 1 to 1000000 (a tree: at most that many rods; a ropeladder\n"
             "n <= 333333); out of range: ValueError.\n\n"
             "Called, gen(kind, n=None, *, depth=None, branching=None) -> str gives the scene's JSON\n"
             "text instead, as `kanesim gen KIND --n N` writes it: gen(\"chain\", 10),\n"
             "gen(\"tree\", depth=3, branching=2).");

/* The type of kanesim.gen: its one instance is called for text, its methods give Scenes. */
static PyTypeObject gen_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "kanesim.Generators",
    .tp_basicsize = sizeof(PyObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = gen_doc,
    .tp_call = ksp_gen,
    .tp_methods = gen_methods,
};

/* ---- the module ---- */

PyObject *ksp_load(PyObject *self, PyObject *args, PyObject *kw);
PyObject *ksp_loads(PyObject *self, PyObject *args, PyObject *kw);

PyDoc_STRVAR(load_doc,
             "load(path) -> Scene\n\n"
             "The same as Scene.load(path).\n"
             "Load a scene file (JSON, apps/scenes/FORMAT.md; a URDF .urdf or MJCF .xml / .mjcf\n"
             "model) and compile it: topology, the\n"
             "consistent initial state, the loop blocks' rank. path is a str, bytes or\n"
             "os.PathLike. The scene's warnings (unknown keys, an assembled initial state)\n"
             "are issued as kanesim.SceneWarning and kept in Model.warnings.\n"
             "Raises kanesim.Error with the library's message, which names the file, the line\n"
             "and column of the value and its JSON path (\"FILE:2:49: bodies[1].mass: ...\"),\n"
             "or the line and column of malformed JSON.");
PyDoc_STRVAR(loads_doc,
             "loads(text, source=\"<string>\") -> Scene\n\n"
             "The same as load() from the text of a scene (Scene.loads); source names it in messages.");
PyDoc_STRVAR(exact_pendulum_doc,
             "exact_pendulum(theta0, omega, t) -> (theta, theta_dot, theta_ddot)\n\n"
             "The exact solution of theta'' = -omega^2 sin(theta) released at rest from theta0 (rad),\n"
             "in Jacobi elliptic functions: the paper's eq. (83) for the rhombic linkage (theta0 =\n"
             "20 deg, omega = sqrt(6 g / (5 l)), l = 0.5 m, g = 9.81).");

/* The exact pendulum (kanesim/exact.h). */
static PyObject *ksp_exact_pendulum(PyObject *self, PyObject *args) {
  double theta0, omega, t, th, thd, thdd;
  (void)self;
  if (!PyArg_ParseTuple(args, "ddd:exact_pendulum", &theta0, &omega, &t)) return NULL;
  ks_exact_pendulum(theta0, omega, t, &th, &thd, &thdd);
  return Py_BuildValue("(ddd)", th, thd, thdd);
}

static PyMethodDef ksp_methods[] = {
    {"exact_pendulum", ksp_exact_pendulum, METH_VARARGS, exact_pendulum_doc},
    {"load", (PyCFunction)(void (*)(void))ksp_load, METH_VARARGS | METH_KEYWORDS, load_doc},
    {"loads", (PyCFunction)(void (*)(void))ksp_loads, METH_VARARGS | METH_KEYWORDS, loads_doc},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(module_doc,
             "kanesim: dynamics of constrained multibody systems (Kane's equations, PUTD).\n\n"
             "    import kanesim\n"
             "    scene = kanesim.Scene.load(\"apps/scenes/rhombic_linkage.json\")\n"
             "    sim = kanesim.Sim(scene, reactions=True)\n"
             "    res = sim.run(t_end=1.0, dt_out=0.01)   # a kanesim.Result\n"
             "    theta, fy = res[\"pin1.q\"], res[\"pin4.Fy\"]  # numpy columns; res.rows: 2-D\n"
             "    sim.stats[\"steps\"], sim.check()[\"dof\"]\n\n"
             "Scenes: Scene.load(path) (JSON, URDF, MJCF), Scene.loads(text), Scene.from_dict(d),\n"
             "kanesim.gen.chain(n) and the other generators. Sim integrates one; its rows are those\n"
             "`kanesim run -o` writes. Library errors raise kanesim.Error with the library's message;\n"
             "Ctrl-C raises KeyboardInterrupt before the integrator's next step.\n"
             "The earlier names stay: Model (= Scene), load / loads, gen(kind, n) (JSON text),\n"
             "Simulation (run() -> (columns, rows), stats()).");

static struct PyModuleDef ksp_module = {
    PyModuleDef_HEAD_INIT, "kanesim", module_doc, -1, ksp_methods, NULL, NULL, NULL, NULL};

PyDoc_STRVAR(cancelled_doc,
             "A Simulation's advance or run stopped by Simulation.cancel() (from any thread), or by\n"
             "Ctrl-C while it ran outside the main thread: a kanesim.Error whose time, rows, columns and\n"
             "result are the state and rows reached, as for a failure. advance(t) again goes on.");
PyDoc_STRVAR(error_doc,
             "A kanesim library error: str(e) is the library's one-line message (it names the\n"
             "file, line:column and JSON path of a scene error, the time and joint of an integrator\n"
             "failure). Attributes: code (the ks_status value, e.g. -3 invalid scene),\n"
             "status (that code's text). Errors of Simulation.run / Sim.run also carry columns,\n"
             "rows (the rows computed before the failure, a 2-D numpy array), time and result\n"
             "(those rows as a kanesim.Result).");
PyDoc_STRVAR(warning_doc,
             "A scene accepted with a warning (an unknown key, an initial state assembled onto "
             "the loop closures, ...): the library's one-line text.");

/* Ready type and add it to module as name: 0, or -1 with an error set. */
static int add_type(PyObject *module, PyTypeObject *type, const char *name) {
  return PyType_Ready(type) ? -1 : PyModule_AddObjectRef(module, name, (PyObject *)type);
}

PyMODINIT_FUNC PyInit_kanesim(void);
PyMODINIT_FUNC PyInit_kanesim(void) {
  import_array();
  PyObject *m = PyModule_Create(&ksp_module);
  if (!m) return NULL;
  ksp_error_type = PyErr_NewExceptionWithDoc("kanesim.Error", error_doc, PyExc_RuntimeError, NULL);
  ksp_warning_type = PyErr_NewExceptionWithDoc("kanesim.SceneWarning", warning_doc, PyExc_UserWarning, NULL);
  ksp_cancelled_type = ksp_error_type ? PyErr_NewExceptionWithDoc("kanesim.Cancelled", cancelled_doc, ksp_error_type,
                                                                   NULL)
                                      : NULL;
  PyObject *gen = PyType_Ready(&gen_type) ? NULL : PyType_GenericAlloc(&gen_type, 0);
  if (!gen || !ksp_error_type || !ksp_warning_type || !ksp_cancelled_type ||
      PyModule_AddObjectRef(m, "Error", ksp_error_type) || PyModule_AddObjectRef(m, "Cancelled", ksp_cancelled_type) ||
      PyModule_AddObjectRef(m, "SceneWarning", ksp_warning_type) || add_type(m, &ksp_model_type, "Model") ||
      add_type(m, &ksp_model_type, "Scene") || add_type(m, &ksp_sim_type, "Simulation") ||
      add_type(m, &ksp_simx_type, "Sim") || add_type(m, &ksp_result_type, "Result") ||
      PyModule_AddObjectRef(m, "gen", gen) || PyModule_AddStringConstant(m, "__version__", KANESIM_VERSION_STRING)) {
    Py_XDECREF(gen);
    Py_DECREF(m);
    return NULL;
  }
  Py_DECREF(gen);
  return m;
}
