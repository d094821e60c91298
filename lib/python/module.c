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
PyObject *ksp_warning_type = NULL;

/* ---- errors ---- */

/* A str from the library's bytes (undecodable bytes as surrogates). */
PyObject *ksp_str(const char *text) { return PyUnicode_DecodeFSDefault(text ? text : ""); }

/* A new kanesim.Error for err, with .code and .status. */
PyObject *ksp_error_new(const ks_error *err) {
  PyObject *msg = ksp_str(err->text[0] ? err->text : ks_status_text(err->code));
  if (!msg) return NULL;
  PyObject *exc = PyObject_CallOneArg(ksp_error_type, msg);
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
PyObject *ksp_raise(const ks_error *err) {
  PyObject *exc = ksp_error_new(err);
  if (exc) {
    PyErr_SetObject(ksp_error_type, exc);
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

/* kanesim.gen(kind, n=None, depth=None, branching=None) -> str */
static PyObject *ksp_gen(PyObject *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"kind", "n", "depth", "branching", NULL};
  const char *kind = NULL;
  PyObject *on = NULL, *odepth = NULL, *obranch = NULL;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "s|O$OO:gen", kwlist, &kind, &on, &odepth, &obranch)) return NULL;
  long n, depth, branching;
  if (gen_size(on, "n", &n) || gen_size(odepth, "depth", &depth) || gen_size(obranch, "branching", &branching))
    return NULL;
  int tree = !strcmp(kind, "tree");
  int (*write)(FILE *, long) = NULL;
  for (size_t i = 0; i < sizeof gen_table / sizeof gen_table[0]; i++)
    if (!strcmp(kind, gen_table[i].name)) write = gen_table[i].write;
  if (!tree && !write)
    return PyErr_Format(PyExc_ValueError, "gen: unknown kind '%s' (one of " GEN_NAMES ")", kind);
  if (tree && (depth < 0 || branching < 0 || n >= 0))
    return PyErr_Format(PyExc_TypeError, "gen: tree takes depth= and branching= (and no n)");
  if (!tree && (n < 0 || depth >= 0 || branching >= 0))
    return PyErr_Format(PyExc_TypeError, "gen: %s takes n (and no depth or branching)", kind);
  long nrod = 0;
  if (tree && ks_gen_tree_size(depth, branching, &nrod))
    return PyErr_Format(PyExc_ValueError, "gen: tree depth=%ld branching=%ld has more than %ld rods", depth,
                        branching, KS_GEN_MAX);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return PyErr_NoMemory();
  int rc;
  Py_BEGIN_ALLOW_THREADS
  rc = tree ? ks_gen_tree_write(f, depth, branching) : write(f, n);
  if (fclose(f) && !rc) rc = KS_ERR_MEMORY;
  Py_END_ALLOW_THREADS
  PyObject *text = NULL;
  if (rc == KS_ERR_ARGUMENT) PyErr_Format(PyExc_ValueError, "gen: %s: size out of range", kind);
  else if (rc) PyErr_NoMemory(); /* the only write errors of a memory stream */
  else text = PyUnicode_FromStringAndSize(buf, (Py_ssize_t)len);
  free(buf);
  return text;
}

/* ---- the module ---- */

PyObject *ksp_load(PyObject *self, PyObject *args, PyObject *kw);
PyObject *ksp_loads(PyObject *self, PyObject *args, PyObject *kw);

PyDoc_STRVAR(load_doc,
             "load(path) -> Model\n\n"
             "Load a scene file (JSON, apps/scenes/FORMAT.md) and compile it: topology, the\n"
             "consistent initial state, the loop blocks' rank. path is a str, bytes or\n"
             "os.PathLike. The scene's warnings (unknown keys, an assembled initial state)\n"
             "are issued as kanesim.SceneWarning and kept in Model.warnings.\n"
             "Raises kanesim.Error with the library's message, which names the file and the\n"
             "JSON path (\"FILE: bodies[1].mass: ...\") or line and column for malformed JSON.");
PyDoc_STRVAR(loads_doc,
             "loads(text, source=\"<string>\") -> Model\n\n"
             "The same as load() from the JSON text of a scene; source names it in messages.");
PyDoc_STRVAR(gen_doc,
             "gen(kind, n=None, *, depth=None, branching=None) -> str\n\n"
             "The JSON text of a generated scene, as `kanesim gen` writes it:\n"
             "  gen(\"chain\", n)      n rods on revolute joints hanging from the ground\n"
             "  gen(\"tree\", depth=D, branching=B)  full planar tree of rods\n"
             "  gen(\"ladder\", n)     planar ladder of n rungs (n loops)\n"
             "  gen(\"fourbars\", n)   a row of n parallelogram four-bars\n"
             "  gen(\"rope\", n)       3-D chain of n rods on spherical joints\n"
             "  gen(\"ropeladder\", n) 3-D twisted rope ladder of n rungs (3n bodies, n loops)\n"
             "Sizes are ints from 1 to 1000000 (a tree: at most that many rods; a ropeladder\n"
             "n <= 333333); out of range: ValueError.\n"
             "kanesim.loads(kanesim.gen(\"chain\", 10)) gives the model.");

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
    {"gen", (PyCFunction)(void (*)(void))ksp_gen, METH_VARARGS | METH_KEYWORDS, gen_doc},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(module_doc,
             "kanesim: dynamics of constrained multibody systems (Kane's equations, PUTD).\n\n"
             "    import kanesim\n"
             "    model = kanesim.load(\"apps/scenes/rhombic_linkage.json\")\n"
             "    sim = kanesim.Simulation(model, reactions=True)\n"
             "    columns, rows = sim.run(t_end=1.0, dt_out=0.01)   # rows: numpy (rows x columns)\n"
             "    theta = rows[:, sim.column(\"pin1.q\")]\n\n"
             "load / loads / gen make Models; Simulation integrates one. Library errors raise\n"
             "kanesim.Error with the library's message. The rows of Simulation.run are those\n"
             "`kanesim run -o` writes.");

static struct PyModuleDef ksp_module = {
    PyModuleDef_HEAD_INIT, "kanesim", module_doc, -1, ksp_methods, NULL, NULL, NULL, NULL};

PyDoc_STRVAR(error_doc,
             "A kanesim library error: str(e) is the library's one-line message (it names the\n"
             "file and JSON path of a scene error, the time and joint of an integrator\n"
             "failure). Attributes: code (the ks_status value, e.g. -3 invalid scene),\n"
             "status (that code's text). Errors of Simulation.run also carry columns, rows\n"
             "(the rows computed before the failure, a 2-D numpy array) and time.");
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
  if (!ksp_error_type || !ksp_warning_type || PyModule_AddObjectRef(m, "Error", ksp_error_type) ||
      PyModule_AddObjectRef(m, "SceneWarning", ksp_warning_type) || add_type(m, &ksp_model_type, "Model") ||
      add_type(m, &ksp_sim_type, "Simulation") ||
      PyModule_AddStringConstant(m, "__version__", KANESIM_VERSION_STRING)) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
