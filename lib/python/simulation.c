/* kanesim.Simulation: a ks_sim over a kanesim.Model (kept alive), its
 * options as keyword arguments (ks_sim_options' fields), advance and run with
 * the GIL released, output rows, state, energy and statistics as numpy
 * arrays and dicts. One call at a time: a Simulation used from a second
 * thread while the first has released the GIL raises RuntimeError. */
#include "kanesim_py.h"

#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#define PY_ARRAY_UNIQUE_SYMBOL kanesim_ARRAY_API
#define NO_IMPORT_ARRAY
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

typedef struct {
  PyObject_HEAD
  ksp_model *model;   /* strong reference: the ks_sim reads its model */
  ks_sim *sim;        /* never NULL once made */
  ks_sim_options opt; /* as given to ks_sim_create */
  int t_stop_given;   /* 1: the caller chose t_stop (run() never changes it then) */
  int advanced;       /* 1: advanced once (run() no longer re-creates the ks_sim) */
  int busy;           /* 1: a call is integrating with the GIL released */
  int slot;           /* its flags in the static slots below, -1: in own_cancel, own_requested */
  volatile int *cancel;    /* = opt.cancel: nonzero stops the integrator before its next step */
  atomic_int *requested;   /* cancel() (or Ctrl-C for another thread's call): the call raises Cancelled */
  volatile int own_cancel; /* the flags when every slot is taken */
  atomic_int own_requested;
} ksp_sim;

/* integrate()'s status when a Python exception is set (KeyboardInterrupt) */
#define KSP_PYERR INT_MIN
/* integrate()'s status when cancel() stopped the call (err says where) */
#define KSP_CANCELLED (INT_MIN + 1)

/* Cancel flags of the live Simulations in static storage, one slot each
 * while there are free ones, so that the SIGINT handler may write them
 * whenever it runs, whatever happens to the objects meanwhile. Taken and
 * given back with the GIL held. */
#define KSP_SLOTS 1024
static volatile int slot_cancel[KSP_SLOTS];
static atomic_int slot_requested[KSP_SLOTS];
static volatile int slot_worker[KSP_SLOTS]; /* 1: integrating outside the main thread */
static unsigned char slot_used[KSP_SLOTS];

/* Point self's flags at a free slot (else at its own fields). */
static void slot_take(ksp_sim *self) {
  self->slot = -1;
  for (int k = 0; k < KSP_SLOTS && self->slot < 0; k++)
    if (!slot_used[k]) self->slot = k;
  if (self->slot >= 0) {
    int k = self->slot;
    slot_used[k] = 1;
    slot_worker[k] = 0;
    slot_cancel[k] = 0;
    atomic_store(&slot_requested[k], 0);
    self->cancel = &slot_cancel[k];
    self->requested = &slot_requested[k];
  } else {
    self->cancel = &self->own_cancel;
    self->requested = &self->own_requested;
  }
  *self->cancel = 0;
  atomic_store(self->requested, 0);
}

/* Give self's slot back. */
static void slot_give(ksp_sim *self) {
  if (self->slot < 0) return;
  slot_worker[self->slot] = 0;
  slot_used[self->slot] = 0;
  self->slot = -1;
}

/* ---- helpers ---- */

/* Raise ValueError with a printf-formatted message (floats included); returns NULL. */
static PyObject *value_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static PyObject *value_error(const char *fmt, ...) {
  char text[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(text, sizeof text, fmt, ap);
  va_end(ap);
  PyErr_SetString(PyExc_ValueError, text);
  return NULL;
}

/* 0 when the Simulation can be used now; -1 with RuntimeError when another
 * thread is integrating it. */
static int sim_busy(const ksp_sim *self) {
  if (!self->busy) return 0;
  PyErr_SetString(PyExc_RuntimeError, "kanesim.Simulation: in use by another thread (one call at a time)");
  return -1;
}

/* A float argument: TypeError for a non-number, ValueError unless finite and > 0. */
static int positive(PyObject *o, const char *what, double *out) {
  double v = PyFloat_AsDouble(o);
  if (v == -1 && PyErr_Occurred()) return -1;
  if (!isfinite(v) || v <= 0) {
    value_error("%s must be a positive finite number, got %g", what, v);
    return -1;
  }
  *out = v;
  return 0;
}

/* An int argument (bool refused): TypeError for a non-integer, ValueError outside [lo, hi]. */
static int integer(PyObject *o, const char *what, long lo, long hi, long *out) {
  if (PyBool_Check(o) || !PyIndex_Check(o)) {
    PyErr_Format(PyExc_TypeError, "%s must be an int, not %.100s", what, Py_TYPE(o)->tp_name);
    return -1;
  }
  long v = PyLong_AsLong(o);
  if (v == -1 && PyErr_Occurred()) return -1;
  if (v < lo || v > hi) {
    value_error("%s must be from %ld to %ld, got %ld", what, lo, hi, v);
    return -1;
  }
  *out = v;
  return 0;
}

/* A choice among names[0..n) (value i): TypeError for a non-str, ValueError for another name. */
static int choice(PyObject *o, const char *what, const char *const *names, int n, int *out) {
  if (!PyUnicode_Check(o)) {
    PyErr_Format(PyExc_TypeError, "%s must be a str, not %.100s", what, Py_TYPE(o)->tp_name);
    return -1;
  }
  const char *s = PyUnicode_AsUTF8(o);
  if (!s) return -1;
  for (int i = 0; i < n; i++)
    if (!strcmp(s, names[i])) {
      *out = i;
      return 0;
    }
  char list[256] = "";
  for (int i = 0; i < n; i++) {
    strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
    strncat(list, names[i], sizeof list - strlen(list) - 1);
  }
  PyErr_Format(PyExc_ValueError, "%s must be one of %s, got '%s'", what, list, s);
  return -1;
}

/* The enums' values by name (index = value). */
static const char *const formulation_names[] = {"auto", "maximal", "joint", "reduced"};
static const char *const integrator_names[] = {"auto", "bdf", "erk"};
static const char *const ordering_names[] = {"auto", "metis", "amd", "colamd", "natural"};

/* A float64 numpy vector copy of x (n). */
static PyObject *vector(const double *x, int n) {
  npy_intp dims[1] = {n};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  if (a && n > 0) memcpy(PyArray_DATA((PyArrayObject *)a), x, sizeof(double) * (size_t)n);
  return a;
}

/* ---- Ctrl-C and cancel() while integrating ----
 * Python's C-level SIGINT handler only notes the signal; its Python handler
 * (KeyboardInterrupt) runs when the main thread holds the GIL again, which a
 * long ks_sim_advance would not give back before it ends. So while a
 * Simulation integrates with the GIL released, SIGINT reaches on_sigint
 * first. A call in the main thread: it sets that Simulation's cancel flag
 * (ks_sim_options.cancel: the integrator returns before its next step, the
 * state left at the last time reached, and an advance after it goes on with
 * the steps of a run without the stop) and calls the handler it stands in
 * for, so PyErr_CheckSignals then runs the Python handler. Calls in other
 * threads (where Python runs no signal handler): while the Python handler is
 * the default one (KeyboardInterrupt in the main thread), each is cancelled as
 * by Simulation.cancel(), and raises kanesim.Cancelled. Only while Python's
 * handler is the C-level one (not SIG_IGN / SIG_DFL). */
static volatile int *volatile sigint_cancel = NULL; /* the main thread's integrating Simulation's flag */
static PyOS_sighandler_t volatile sigint_prev = NULL; /* the handler on_sigint stands in for */
static volatile int sigint_workers = 0; /* 1: cancel the other threads' calls too (Python's default handler) */
static int sigint_calls = 0;           /* calls integrating now (GIL) */
static int sigint_installed = 0;       /* on_sigint is installed for them */

/* SIGINT while Simulations integrate: cancel, then the replaced handler. */
static void on_sigint(int sig) {
  volatile int *cancel = sigint_cancel;
  PyOS_sighandler_t prev = sigint_prev;
  if (cancel) *cancel = 1;
  for (int k = 0; sigint_workers && k < KSP_SLOTS; k++)
    if (slot_worker[k]) {
      atomic_store(&slot_requested[k], 1);
      slot_cancel[k] = 1;
    }
  if (prev && prev != SIG_DFL && prev != SIG_IGN && prev != SIG_ERR) prev(sig);
}

/* 1 when the calling thread is Python's main thread (threading.main_thread()). */
static int in_main_thread(void) {
  static unsigned long main_id = 0;
  static int known = 0;
  if (!known) {
    PyObject *threading = PyImport_ImportModule("threading");
    PyObject *main = threading ? PyObject_CallMethod(threading, "main_thread", NULL) : NULL;
    PyObject *ident = main ? PyObject_GetAttrString(main, "ident") : NULL;
    unsigned long id = ident ? PyLong_AsUnsignedLong(ident) : 0;
    Py_XDECREF(ident);
    Py_XDECREF(main);
    Py_XDECREF(threading);
    if (PyErr_Occurred()) {
      PyErr_Clear(); /* not known: Ctrl-C then acts between calls only */
      return 0;
    }
    main_id = id;
    known = 1;
  }
  return PyThread_get_thread_ident() == main_id;
}

/* 1 when Python's SIGINT handler is signal.default_int_handler (KeyboardInterrupt). */
static int default_python_handler(void) {
  PyObject *signal_mod = PyImport_ImportModule("signal");
  PyObject *get = signal_mod ? PyObject_GetAttrString(signal_mod, "getsignal") : NULL;
  PyObject *h = get ? PyObject_CallFunction(get, "i", SIGINT) : NULL;
  PyObject *def = signal_mod ? PyObject_GetAttrString(signal_mod, "default_int_handler") : NULL;
  int is_default = h && def && h == def;
  Py_XDECREF(def);
  Py_XDECREF(h);
  Py_XDECREF(get);
  Py_XDECREF(signal_mod);
  PyErr_Clear();
  return is_default;
}

/* A call of self begins to integrate (GIL held): in the main thread its flag
 * is the one on_sigint sets, in another its slot is marked; on_sigint is put
 * in front of Python's SIGINT handler for the first such call. Returns
 * whether the call is in the main thread (for sigint_unwatch). Once per call
 * (advance, run), not per row: sigaction costs a system call. */
static int sigint_watch(ksp_sim *self) {
  int main = in_main_thread();
  if (main) sigint_cancel = self->cancel;
  else if (self->slot >= 0) slot_worker[self->slot] = 1;
  if (sigint_calls++ == 0) {
    PyOS_sighandler_t h = PyOS_getsig(SIGINT);
    if (h != SIG_DFL && h != SIG_IGN && h != SIG_ERR && h != on_sigint) {
      sigint_workers = default_python_handler();
      sigint_prev = h;
      sigint_installed = PyOS_setsig(SIGINT, on_sigint) != SIG_ERR;
    }
  }
  return main;
}

/* The call of sigint_watch ends: give SIGINT back to the handler on_sigint
 * stood in front of after the last call (unless a Python handler run
 * meanwhile, by PyErr_CheckSignals, set another). */
static void sigint_unwatch(ksp_sim *self, int main) {
  if (main) sigint_cancel = NULL;
  else if (self->slot >= 0) slot_worker[self->slot] = 0;
  if (--sigint_calls == 0 && sigint_installed) {
    if (PyOS_getsig(SIGINT) == on_sigint) PyOS_setsig(SIGINT, sigint_prev);
    sigint_installed = 0;
  }
}

/* Create the ks_sim of self->opt with the GIL released (the Simulation marked
 * busy meanwhile): 0, or -1 with kanesim.Error. */
static int create(ksp_sim *self, ks_sim **out) {
  ks_error err = {0};
  int rc;
  const ks_model *m = self->model->model;
  const ks_sim_options *o = &self->opt;
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS
  rc = ks_sim_create(m, o, out, &err);
  Py_END_ALLOW_THREADS
  self->busy = 0;
  if (rc) ksp_raise(&err);
  return rc ? -1 : 0;
}

/* Integrate to t (when after the current time) and, when row is given, take
 * the output row there (ncol values; a non-finite value is an error naming
 * its column), with the GIL released and the Simulation marked busy. A SIGINT
 * meanwhile (main thread, the caller inside sigint_watch) stops the
 * integrator before its next step and runs Python's handler: an exception
 * from it (KeyboardInterrupt) gives KSP_PYERR with the state at the last time
 * reached; a handler that returns lets the integration go on, with the steps
 * of a run without the signal.
 * Returns 0, KSP_PYERR (a Python error set) or the library's status (err). */
static int integrate(ksp_sim *self, double t, double *row, int ncol, ks_error *err) {
  if (t > ks_sim_time(self->sim)) self->advanced = 1;
  for (;;) {
    int rc = 0, bad = -1;
    /* a signal before this was seen by Python's handler too (the caller checks it); a cancel()
     * meanwhile is kept: the flag is cleared before the request is read (the fence orders them) */
    *self->cancel = 0;
    atomic_thread_fence(memory_order_seq_cst);
    if (atomic_load(self->requested)) *self->cancel = 1;
    self->busy = 1;
    Py_BEGIN_ALLOW_THREADS
    if (t > ks_sim_time(self->sim)) rc = ks_sim_advance(self->sim, t, err);
    if (!rc && row) rc = ks_sim_output_row(self->sim, row, err);
    for (int i = 0; !rc && row && bad < 0 && i < ncol; i++)
      if (!isfinite(row[i])) bad = i;
    Py_END_ALLOW_THREADS
    self->busy = 0;
    if (bad >= 0)
      return ks_error_set(err, KS_ERR_SOLVER, "%s: non-finite %s at t = %.9g; the integration diverged there",
                          self->model->scene->source, ks_sim_column_name(self->sim, bad), t);
    if (!(rc && *self->cancel && !strncmp(err->text, "interrupted at t = ", 19))) return rc;
    if (atomic_exchange(self->requested, 0)) {
      ks_error_set(err, KS_ERR_SOLVER, "%s: cancelled at t = %.9g (Simulation.cancel(), or Ctrl-C while it ran "
                   "outside the main thread)", self->model->scene->source, ks_sim_time(self->sim));
      return KSP_CANCELLED;
    }
    if (PyErr_CheckSignals()) return KSP_PYERR;
    *err = (ks_error){0};
  }
}

/* 0 when the Simulation may go to t: finite, not before the current time,
 * not past t_stop (where the integrator stops); else ValueError. */
static int check_target(const ksp_sim *self, double t, const char *what) {
  double now = ks_sim_time(self->sim);
  if (!isfinite(t)) {
    value_error("%s: t = %g is not finite", what, t);
    return -1;
  }
  if (t < now) {
    value_error(
        "%s: t = %.17g is before the current time %.17g (a Simulation only goes forward; make a new "
        "one to start again)",
        what, t, now);
    return -1;
  }
  if (self->opt.t_stop > 0 && t > self->opt.t_stop) {
    value_error(
        "%s: t = %.17g is past t_stop = %.17g, where the integrator stops (make the Simulation with a "
        "larger t_stop)",
        what, t, self->opt.t_stop);
    return -1;
  }
  return 0;
}

/* ---- construction ---- */

/* A keyword's truth into *out (unchanged when the keyword is absent); -1 after a Python error. */
static int truth_of(PyObject *o, int *out) {
  if (!o) return 0;
  int t = PyObject_IsTrue(o);
  if (t < 0) return -1;
  *out = t;
  return 0;
}

static PyObject *sim_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"model",       "rtol",       "atol",   "threads",     "reactions",
                           "fd_jacobian", "max_steps",  "t_stop", "formulation", "ordering",
                           "no_planar",   "integrator", "poses",  "energy",      NULL};
  PyObject *model = NULL, *o_rtol = NULL, *o_atol = NULL, *o_threads = NULL, *o_reactions = NULL, *o_fd = NULL,
           *o_max_steps = NULL, *o_t_stop = NULL, *o_form = NULL, *o_ordering = NULL, *o_no_planar = NULL,
           *o_integ = NULL, *o_poses = NULL, *o_energy = NULL;
  PyObject *kw2 = NULL, *scene = kw ? PyDict_GetItemString(kw, "scene") : NULL; /* scene= names the model too */
  if (scene) {
    if (PyDict_GetItemString(kw, "model")) {
      PyErr_SetString(PyExc_TypeError, "Simulation: give scene= or model=, not both");
      return NULL;
    }
    kw2 = PyDict_Copy(kw);
    if (!kw2 || PyDict_SetItemString(kw2, "model", scene) || PyDict_DelItemString(kw2, "scene")) {
      Py_XDECREF(kw2);
      return NULL;
    }
    kw = kw2;
  }
  int parsed = PyArg_ParseTupleAndKeywords(args, kw, "O!|$OOOOOOOOOOOOO:Simulation", kwlist, &ksp_model_type, &model,
                                           &o_rtol, &o_atol, &o_threads, &o_reactions, &o_fd, &o_max_steps,
                                           &o_t_stop, &o_form, &o_ordering, &o_no_planar, &o_integ, &o_poses,
                                           &o_energy);
  Py_XDECREF(kw2); /* the objects parsed stay referenced by the caller's dict */
  if (!parsed) return NULL;
  ks_sim_options o;
  ks_sim_options_default(&o);
  long v = 0;
  int t_stop_given = o_t_stop && o_t_stop != Py_None;
  if ((o_rtol && positive(o_rtol, "rtol", &o.rtol)) || (o_atol && positive(o_atol, "atol", &o.atol)) ||
      (t_stop_given && positive(o_t_stop, "t_stop", &o.t_stop)))
    return NULL;
  if (o_threads) {
    if (integer(o_threads, "threads", 1, 1024, &v)) return NULL;
    o.threads = (int)v;
  }
  if (o_max_steps) {
    if (integer(o_max_steps, "max_steps", 0, LONG_MAX, &v)) return NULL;
    o.max_steps = v;
  }
  if (truth_of(o_reactions, &o.reactions) || truth_of(o_fd, &o.fd_jacobian) || truth_of(o_no_planar, &o.no_planar) ||
      truth_of(o_poses, &o.poses) || truth_of(o_energy, &o.energy))
    return NULL;
  if ((o_form && choice(o_form, "formulation", formulation_names, 4, &o.formulation)) ||
      (o_integ && choice(o_integ, "integrator", integrator_names, 3, &o.integrator)) ||
      (o_ordering && choice(o_ordering, "ordering", ordering_names, 5, &o.ordering)))
    return NULL;
  ksp_sim *self = (ksp_sim *)type->tp_alloc(type, 0);
  if (!self) return NULL;
  self->model = (ksp_model *)Py_NewRef(model);
  self->opt = o;
  slot_take(self);
  self->opt.cancel = self->cancel; /* static, or in the object, which does not move: the library keeps it */
  self->t_stop_given = t_stop_given;
  if (create(self, &self->sim)) {
    Py_DECREF(self);
    return NULL;
  }
  return (PyObject *)self;
}

static void sim_dealloc(ksp_sim *self) {
  slot_give(self);
  ks_sim_free(&self->sim); /* before the model it reads */
  Py_CLEAR(self->model);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* ---- advancing and output ---- */

/* Simulation.cancel(): may be called from any thread, the GIL held or not by
 * the call it stops (no state of the Simulation but its two flags is read). */
static PyObject *sim_cancel(ksp_sim *self, PyObject *unused) {
  atomic_store(self->requested, 1);
  atomic_thread_fence(memory_order_seq_cst);
  *self->cancel = 1;
  Py_RETURN_NONE;
}

/* Simulation.advance(t) */
static PyObject *sim_advance(ksp_sim *self, PyObject *arg) {
  double t = PyFloat_AsDouble(arg);
  if (t == -1 && PyErr_Occurred()) return NULL;
  if (sim_busy(self) || check_target(self, t, "advance")) return NULL;
  ks_error err = {0};
  int main = sigint_watch(self);
  int rc = integrate(self, t, NULL, 0, &err);
  sigint_unwatch(self, main);
  if (rc == KSP_PYERR) return NULL;
  if (rc == KSP_CANCELLED) return ksp_raise_as(ksp_cancelled_type, &err);
  if (rc) return ksp_raise(&err);
  Py_RETURN_NONE;
}

/* Simulation.row() */
static PyObject *sim_row(ksp_sim *self, PyObject *unused) {
  if (sim_busy(self)) return NULL;
  npy_intp dims[1] = {ks_sim_ncolumns(self->sim)};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  if (!a) return NULL;
  ks_error err = {0};
  if (ks_sim_output_row(self->sim, PyArray_DATA((PyArrayObject *)a), &err)) {
    Py_DECREF(a);
    return ksp_raise(&err);
  }
  return a;
}

/* Simulation.column(name) */
static PyObject *sim_column(ksp_sim *self, PyObject *arg) {
  if (!PyUnicode_Check(arg))
    return PyErr_Format(PyExc_TypeError, "column: name must be a str, not %.100s", Py_TYPE(arg)->tp_name);
  const char *name = PyUnicode_AsUTF8(arg);
  if (!name || sim_busy(self)) return NULL;
  int i = ks_sim_column_index(self->sim, name);
  if (i < 0) {
    PyErr_SetObject(PyExc_KeyError, arg);
    return NULL;
  }
  return PyLong_FromLong(i);
}

/* Simulation.energy() */
static PyObject *sim_energy(ksp_sim *self, PyObject *unused) {
  if (sim_busy(self)) return NULL;
  double kinetic = 0, potential = 0;
  ks_sim_energy(self->sim, &kinetic, &potential);
  return Py_BuildValue("(dd)", kinetic, potential);
}

/* Simulation.body_point(body, offset=(0, 0, 0)) */
static PyObject *sim_body_point(ksp_sim *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"body", "offset", NULL};
  PyObject *body = NULL;
  double off[3] = {0, 0, 0};
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O|(ddd):body_point", kwlist, &body, &off[0], &off[1], &off[2]))
    return NULL;
  if (sim_busy(self)) return NULL;
  const ks_scene *sc = self->model->scene;
  long b = -2;
  if (PyUnicode_Check(body)) {
    const char *name = PyUnicode_AsUTF8(body);
    if (!name) return NULL;
    b = ks_scene_body_index(sc, name);
    if (b == -1) return value_error("body_point: the ground is not a body");
    if (b < 0) {
      PyErr_SetObject(PyExc_KeyError, body);
      return NULL;
    }
  } else if (integer(body, "body_point: body", 0, sc->nbody - 1, &b)) {
    return NULL;
  }
  double x[3];
  ks_sim_body_point(self->sim, (int)b, off, x);
  return vector(x, 3);
}

/* ---- run ---- */

/* The rows of `kanesim run` (ks_output_count): 0, or -1 with ValueError. */
static int count_rows(double t_end, double dt, long *nrows) {
  ks_error err = {0};
  if (ks_output_count(t_end, dt, nrows, &err)) {
    value_error("run: %s", err.text);
    return -1;
  }
  return 0;
}

/* The first written rows of the (nrows x ncol) array a, as a new array. */
static PyObject *first_rows(PyArrayObject *a, long written, int ncol) {
  npy_intp dims[2] = {written, ncol};
  PyObject *b = PyArray_SimpleNew(2, dims, NPY_FLOAT64);
  if (b && written > 0)
    memcpy(PyArray_DATA((PyArrayObject *)b), PyArray_DATA(a), sizeof(double) * (size_t)written * (size_t)ncol);
  return b;
}

/* Give the pending exception (or, when err is set, a new kanesim.Error for it,
 * kanesim.Cancelled when cancelled) the attributes columns, rows (the first
 * written rows of a), time and result (a Result of those rows), and raise it.
 * Returns NULL. */
static PyObject *raise_with_rows(ksp_sim *self, const ks_error *err, int cancelled, PyObject *columns,
                                 PyArrayObject *a, long written) {
  PyObject *type = NULL, *value = NULL, *tb = NULL;
  if (err) {
    type = cancelled ? ksp_cancelled_type : ksp_error_type;
    value = ksp_error_new_as(type, err);
    if (!value) return NULL;
    Py_INCREF(type);
  } else {
    PyErr_Fetch(&type, &value, &tb);
    PyErr_NormalizeException(&type, &value, &tb);
    if (!value) {
      PyErr_Restore(type, value, tb);
      return NULL;
    }
  }
  PyObject *rows = first_rows(a, written, (int)PyArray_DIM(a, 1));
  PyObject *time = PyFloat_FromDouble(ks_sim_time(self->sim));
  PyObject *result = rows ? ksp_result_new(columns, rows) : NULL;
  if (!rows || !time || !result || PyObject_SetAttrString(value, "columns", columns) ||
      PyObject_SetAttrString(value, "rows", rows) || PyObject_SetAttrString(value, "time", time) ||
      PyObject_SetAttrString(value, "result", result)) {
    Py_XDECREF(result);
    Py_XDECREF(rows);
    Py_XDECREF(time);
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(tb);
    return NULL; /* the error of the failed step */
  }
  Py_DECREF(result);
  Py_DECREF(rows);
  Py_DECREF(time);
  PyErr_Restore(type, value, tb);
  return NULL;
}

static PyObject *get_columns(ksp_sim *self, void *c);

/* Simulation.run(t_end=None, dt_out=None) -> (columns, rows) */
static PyObject *sim_run(ksp_sim *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"t_end", "dt_out", NULL};
  PyObject *o_t_end = NULL, *o_dt = NULL;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "|OO:run", kwlist, &o_t_end, &o_dt)) return NULL;
  const ks_scene *sc = self->model->scene;
  double t_end = sc->has_t_end ? sc->t_end : 1.0, dt = sc->has_dt_out ? sc->dt_out : 0.01;
  if ((o_t_end && o_t_end != Py_None && positive(o_t_end, "run: t_end", &t_end)) ||
      (o_dt && o_dt != Py_None && positive(o_dt, "run: dt_out", &dt)))
    return NULL;
  long nrows = 0;
  if (sim_busy(self) || count_rows(t_end, dt, &nrows)) return NULL;
  /* the CLI integrates with t_stop = t_end: a fresh Simulation whose t_stop
   * the caller left open is made again so (same options otherwise) */
  if (!self->t_stop_given && !self->advanced && self->opt.t_stop != t_end) {
    double keep = self->opt.t_stop;
    ks_sim *fresh = NULL;
    self->opt.t_stop = t_end;
    if (create(self, &fresh)) {
      self->opt.t_stop = keep;
      return NULL;
    }
    ks_sim_free(&self->sim);
    self->sim = fresh;
  }
  if (check_target(self, t_end, "run")) return NULL;
  double now = ks_sim_time(self->sim);
  long k0 = (long)fmin(floor(now / dt), (double)(nrows - 1)); /* rows before the current time are left out */
  while (k0 > 0 && ks_output_time(k0 - 1, nrows, t_end, dt) >= now) k0--;
  while (k0 < nrows && ks_output_time(k0, nrows, t_end, dt) < now) k0++;
  int ncol = ks_sim_ncolumns(self->sim);
  PyObject *columns = get_columns(self, NULL);
  npy_intp dims[2] = {nrows - k0, ncol};
  PyArrayObject *a = columns ? (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_FLOAT64) : NULL;
  if (!a) {
    Py_XDECREF(columns);
    return NULL;
  }
  double *data = PyArray_DATA(a);
  long written = 0;
  PyObject *result = NULL;
  int main = sigint_watch(self);
  for (long k = k0; k < nrows; k++) {
    double t = ks_output_time(k, nrows, t_end, dt), *row = data + (size_t)written * (size_t)ncol;
    ks_error err = {0};
    int rc = integrate(self, t, row, ncol, &err);
    if (rc) { /* a failure, or Ctrl-C inside the interval: the rows so far kept */
      raise_with_rows(self, rc == KSP_PYERR ? NULL : &err, rc == KSP_CANCELLED, columns, a, written);
      goto done;
    }
    written++;
    if (PyErr_CheckSignals()) { /* a signal between the calls: handled after the row, rows kept */
      raise_with_rows(self, NULL, 0, columns, a, written);
      goto done;
    }
  }
  result = PyTuple_Pack(2, columns, (PyObject *)a);
done:
  sigint_unwatch(self, main);
  Py_DECREF(columns);
  Py_DECREF(a);
  return result;
}

/* ---- properties ---- */

static PyObject *get_time(ksp_sim *self, void *c) {
  return sim_busy(self) ? NULL : PyFloat_FromDouble(ks_sim_time(self->sim));
}

static PyObject *get_columns(ksp_sim *self, void *c) {
  if (sim_busy(self)) return NULL;
  int n = ks_sim_ncolumns(self->sim);
  PyObject *l = PyList_New(n);
  for (int i = 0; l && i < n; i++) {
    PyObject *s = ksp_str(ks_sim_column_name(self->sim, i));
    if (!s) Py_CLEAR(l);
    else PyList_SET_ITEM(l, i, s);
  }
  return l;
}

static PyObject *get_q(ksp_sim *self, void *c) {
  return sim_busy(self) ? NULL : vector(ks_sim_q(self->sim), self->model->model->nq);
}
static PyObject *get_v(ksp_sim *self, void *c) {
  return sim_busy(self) ? NULL : vector(ks_sim_v(self->sim), self->model->model->nv);
}
static PyObject *get_model(ksp_sim *self, void *c) { return Py_NewRef((PyObject *)self->model); }

static PyObject *get_options(ksp_sim *self, void *c) {
  const ks_sim_options *o = &self->opt;
  PyObject *d = PyDict_New();
  if (!d) return NULL;
  if (ksp_dict_put(d, "rtol", PyFloat_FromDouble(o->rtol)) ||
      ksp_dict_put(d, "atol", PyFloat_FromDouble(o->atol)) ||
      ksp_dict_put(d, "threads", PyLong_FromLong(o->threads)) ||
      ksp_dict_put(d, "reactions", PyBool_FromLong(o->reactions)) ||
      ksp_dict_put(d, "fd_jacobian", PyBool_FromLong(o->fd_jacobian)) ||
      ksp_dict_put(d, "max_steps", PyLong_FromLong(o->max_steps)) ||
      ksp_dict_put(d, "t_stop", o->t_stop > 0 ? PyFloat_FromDouble(o->t_stop) : Py_NewRef(Py_None)) ||
      ksp_dict_put(d, "formulation", ksp_str(ks_formulation_name(o->formulation))) ||
      ksp_dict_put(d, "ordering",
                   ksp_str(ordering_names[o->ordering >= 0 && o->ordering < 5 ? o->ordering : 0])) ||
      ksp_dict_put(d, "no_planar", PyBool_FromLong(o->no_planar)) ||
      ksp_dict_put(d, "integrator", ksp_str(ks_integrator_name(o->integrator))) ||
      ksp_dict_put(d, "poses", PyBool_FromLong(o->poses)) ||
      ksp_dict_put(d, "energy", PyBool_FromLong(o->energy))) {
    Py_DECREF(d);
    return NULL;
  }
  return d;
}

/* Simulation.stats() */
static PyObject *sim_stats(ksp_sim *self, PyObject *unused) {
  if (sim_busy(self)) return NULL;
  ks_sim_stats st;
  ks_sim_get_stats(self->sim, &st);
  const ks_linsol_stats *l = &st.linsol;
  PyObject *d = PyDict_New(), *ls = PyDict_New();
  if (!d || !ls || ksp_dict_put(ls, "analyses", PyLong_FromLong(l->analyses)) ||
      ksp_dict_put(ls, "factors", PyLong_FromLong(l->factors)) ||
      ksp_dict_put(ls, "refactors", PyLong_FromLong(l->refactors)) ||
      ksp_dict_put(ls, "rejected", PyLong_FromLong(l->rejected)) ||
      ksp_dict_put(ls, "solves", PyLong_FromLong(l->solves)) ||
      ksp_dict_put(ls, "analyse_s", PyFloat_FromDouble(l->analyse_s)) ||
      ksp_dict_put(ls, "factor_s", PyFloat_FromDouble(l->factor_s)) ||
      ksp_dict_put(ls, "refactor_s", PyFloat_FromDouble(l->refactor_s)) ||
      ksp_dict_put(ls, "solve_s", PyFloat_FromDouble(l->solve_s)) ||
      ksp_dict_put(ls, "lu_nnz", PyLong_FromLongLong(l->lu_nnz)) ||
      ksp_dict_put(d, "steps", PyLong_FromLong(st.steps)) ||
      ksp_dict_put(d, "res_evals", PyLong_FromLong(st.res_evals)) ||
      ksp_dict_put(d, "jac_evals", PyLong_FromLong(st.jac_evals)) ||
      ksp_dict_put(d, "lin_setups", PyLong_FromLong(st.lin_setups)) ||
      ksp_dict_put(d, "newton_iters", PyLong_FromLong(st.newton_iters)) ||
      ksp_dict_put(d, "newton_fails", PyLong_FromLong(st.newton_fails)) ||
      ksp_dict_put(d, "error_test_fails", PyLong_FromLong(st.error_test_fails)) ||
      ksp_dict_put(d, "accel_solves", PyLong_FromLong(st.accel_solves)) ||
      ksp_dict_put(d, "colours", PyLong_FromLong(st.colours)) ||
      ksp_dict_put(d, "rank_checks", PyLong_FromLong(st.rank_checks)) ||
      ksp_dict_put(d, "rank_switches", PyLong_FromLong(st.rank_switches)) ||
      ksp_dict_put(d, "tolerance_relaxations", PyLong_FromLong(st.tolerance_relaxations)) ||
      ksp_dict_put(d, "wall_s", PyFloat_FromDouble(st.wall_s)) ||
      ksp_dict_put(d, "max_position_violation", PyFloat_FromDouble(st.max_position_violation)) ||
      ksp_dict_put(d, "max_velocity_violation", PyFloat_FromDouble(st.max_velocity_violation)) ||
      ksp_dict_put(d, "singular_projections", PyLong_FromLong(st.singular_projections)) ||
      ksp_dict_put(d, "t", PyFloat_FromDouble(st.t)) ||
      ksp_dict_put(d, "formulation", ksp_str(ks_formulation_name(st.formulation))) ||
      ksp_dict_put(d, "planar", PyBool_FromLong(st.planar)) ||
      ksp_dict_put(d, "unknowns", PyLong_FromLongLong(st.unknowns)) ||
      ksp_dict_put(d, "newton_nnz", PyLong_FromLongLong(st.newton_nnz)) ||
      ksp_dict_put(d, "ordering", ksp_str(ks_ordering_option_name(st.ordering))) ||
      ksp_dict_put(d, "integrator", ksp_str(ks_integrator_name(st.integrator))) ||
      PyDict_SetItemString(d, "linsol", ls)) {
    Py_XDECREF(d);
    Py_XDECREF(ls);
    return NULL;
  }
  Py_DECREF(ls);
  return d;
}

static PyObject *sim_repr(ksp_sim *self) {
  char t[64];
  snprintf(t, sizeof t, "%.9g", self->busy ? NAN : ks_sim_time(self->sim));
  return PyUnicode_FromFormat("<kanesim.Simulation of %R at t = %s>", (PyObject *)self->model, t);
}

static PyGetSetDef sim_getset[] = {
    {"time", (getter)get_time, NULL, "The current time (s).", NULL},
    {"columns", (getter)get_columns, NULL,
     "The output columns' names (a list): t; each joint's q, u, a (q1.. u1.. a1.. when it has several); each "
     "body's x, y, z; with reactions=True each joint's Fx Fy Fz Mx My Mz. The CSV header of `kanesim run`.",
     NULL},
    {"q", (getter)get_q, NULL,
     "The maximal coordinates now (a numpy copy, Model.nq): per rigid body r (world) and its quaternion w x y z, "
     "per particle r.",
     NULL},
    {"v", (getter)get_v, NULL,
     "The maximal speeds now (a numpy copy, Model.nv): per rigid body v (world) and omega (body axes), per "
     "particle v.",
     NULL},
    {"model", (getter)get_model, NULL, "The Model simulated (kept alive by the Simulation).", NULL},
    {"options", (getter)get_options, NULL,
     "The options in use (a dict of the constructor's keywords; t_stop as run() may have set it).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef sim_methods[] = {
    {"cancel", (PyCFunction)sim_cancel, METH_NOARGS,
     "cancel()\n\n"
     "Stop this Simulation's advance or run, from any thread (the one integrating, another\n"
     "thread, a signal handler): the integrator stops before its next step and the call raises\n"
     "kanesim.Cancelled (a kanesim.Error) with the state at the last time reached and, from run(),\n"
     "the rows computed so far (e.result, .rows, .columns, .time). With no call running, the\n"
     "next advance or run stops at once. Ctrl-C stops Sims integrating in other threads the same\n"
     "way while Python's SIGINT handler is the default one (KeyboardInterrupt in the main\n"
     "thread): catch it there, join the threads and collect their Cancelled. From your own\n"
     "SIGINT handler call cancel() on the Sims you want stopped."},
    {"advance", (PyCFunction)sim_advance, METH_O,
     "advance(t)\n\n"
     "Integrate to time t (>= the current time; not past t_stop) and put the state there, with\n"
     "the GIL released. t equal to the current time does nothing. Raises ValueError for a t\n"
     "before the current time or past t_stop, kanesim.Error when the integration fails (the\n"
     "library's message names the time and the body or joint involved).\n"
     "Ctrl-C (SIGINT, in the main thread) stops the integrator before its next step and raises\n"
     "KeyboardInterrupt: time and the state stay at the last time reached before the call, and\n"
     "advance(t) again goes on with the steps the uninterrupted call would have taken (a SIGINT\n"
     "handler of your own that returns lets the integration go on the same way)."},
    {"row", (PyCFunction)sim_row, METH_NOARGS,
     "row() -> numpy.ndarray\n\nThe output row at the current state (float64, len(columns) values)."},
    {"column", (PyCFunction)sim_column, METH_O,
     "column(name) -> int\n\nThe index of the column called name in columns and rows (KeyError if there is "
     "none)."},
    {"energy", (PyCFunction)sim_energy, METH_NOARGS,
     "energy() -> (kinetic, potential)\n\nKinetic and potential (gravity, springs) energy at the current state "
     "(J)."},
    {"stats", (PyCFunction)sim_stats, METH_NOARGS,
     "stats() -> dict\n\n"
     "The integrator's statistics so far (ks_sim_stats): steps, res_evals, jac_evals, lin_setups,\n"
     "newton_iters, newton_fails, error_test_fails, accel_solves, colours, rank_checks,\n"
     "rank_switches, tolerance_relaxations, wall_s, max_position_violation,\n"
     "max_velocity_violation, singular_projections, t, formulation and integrator (the ones that ran, as names),\n"
     "planar, unknowns, newton_nnz, ordering (a name, \"-\": none), linsol (a dict: analyses,\n"
     "factors, refactors, rejected, solves, analyse_s, factor_s, refactor_s, solve_s, lu_nnz)."},
    {"body_point", (PyCFunction)(void (*)(void))sim_body_point, METH_VARARGS | METH_KEYWORDS,
     "body_point(body, offset=(0, 0, 0)) -> numpy.ndarray\n\n"
     "World position of the point at offset (body axes, from the mass centre) on body (a name or\n"
     "an index of Model.bodies) at the current state."},
    {"run", (PyCFunction)(void (*)(void))sim_run, METH_VARARGS | METH_KEYWORDS,
     "run(t_end=None, dt_out=None) -> (columns, rows)\n\n"
     "Integrate to t_end with a row every dt_out (defaults: the scene's t_end and dt_out, else 1\n"
     "and 0.01 s) and return the column names and a 2-D float64 array (rows x columns): the rows\n"
     "`kanesim run --t-end T --dt-out D -o` writes, at times k*dt_out below t_end, then t_end.\n"
     "Rows before the current time are left out; a row at the current time is taken without\n"
     "advancing. The CLI integrates with t_stop = t_end: a Simulation made without t_stop that\n"
     "has not advanced yet is made again with t_stop = t_end (its options otherwise the same), so\n"
     "its rows equal the CLI's digit for digit; afterwards it cannot go past that t_stop.\n"
     "The GIL is released while integrating. A failure (or a non-finite value) raises\n"
     "kanesim.Error, and Ctrl-C (SIGINT, main thread) raises KeyboardInterrupt before the\n"
     "integrator's next step, even inside one long output interval; either exception carries\n"
     "columns, rows (those computed before it) and time (that of the last row)."},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(sim_doc,
             "Simulation(model, *, rtol=1e-6, atol=1e-8, threads=1, reactions=False, fd_jacobian=False,\n"
             "           max_steps=0, t_stop=None, formulation=\"auto\", ordering=\"auto\",\n"
             "           no_planar=False, integrator=\"auto\", poses=False, energy=False)\n\n"
             "A simulation of a Model from its consistent initial state at t = 0. The keywords are\n"
             "ks_sim_options' fields (`kanesim run`'s options): rtol, atol the tolerances\n"
             "(coordinates and speeds); threads (1..1024) OpenMP threads; reactions: rows carry each\n"
             "joint's load (Fx Fy Fz Mx My Mz); fd_jacobian: Newton matrix by coloured finite\n"
             "differences (default: analytic, or as KS_FD_JACOBIAN says); max_steps: a limit on the\n"
             "integrator's steps (0: none; reaching it raises kanesim.Error); t_stop: the integrator\n"
             "never steps past it (see run()); formulation \"auto\", \"joint\" or \"maximal\";\n"
             "ordering (maximal path's KLU ordering) \"auto\", \"metis\", \"amd\", \"colamd\",\n"
             "\"natural\"; no_planar: never planar mode; integrator \"auto\", \"bdf\" or \"erk\"\n"
             "(erk only on the joint path); poses: rows carry each body's orientation BODY.qw ..\n"
             "BODY.qz after BODY.z; energy: rows end with T, V. Wrong types raise TypeError, bad values ValueError,\n"
             "options the model cannot run with kanesim.Error.\n\n"
             "One call at a time per Simulation (from another thread meanwhile: RuntimeError);\n"
             "separate Simulations, of the same Model too, run in parallel threads.");

PyTypeObject ksp_sim_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "kanesim.Simulation",
    .tp_basicsize = sizeof(ksp_sim),
    .tp_dealloc = (destructor)sim_dealloc,
    .tp_repr = (reprfunc)sim_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = sim_doc,
    .tp_methods = sim_methods,
    .tp_getset = sim_getset,
    .tp_new = sim_new,
};

/* ---- kanesim.Sim: the names over the same Simulation ---- */

/* Sim.run(t_end=None, dt_out=None) -> Result */
static PyObject *simx_run(ksp_sim *self, PyObject *args, PyObject *kw) {
  PyObject *pair = sim_run(self, args, kw);
  if (!pair) return NULL;
  PyObject *res = ksp_result_new(PyTuple_GET_ITEM(pair, 0), PyTuple_GET_ITEM(pair, 1));
  Py_DECREF(pair);
  return res;
}

/* Sim.check() -> dict: the report at this Sim's options. */
static PyObject *simx_check(ksp_sim *self, PyObject *unused) {
  return ksp_report_dict(self->model->model, &self->opt);
}

static PyObject *simx_get_stats(ksp_sim *self, void *c) { return sim_stats(self, NULL); }

static PyGetSetDef simx_getset[] = {
    {"stats", (getter)simx_get_stats, NULL,
     "The integrator's statistics so far, a dict (the keys of Simulation.stats(): steps, res_evals, ...,\n"
     "formulation, integrator, linsol).",
     NULL},
    {"scene", (getter)get_model, NULL, "The Scene simulated (the same as model).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef simx_methods[] = {
    {"run", (PyCFunction)(void (*)(void))simx_run, METH_VARARGS | METH_KEYWORDS,
     "run(t_end=None, dt_out=None) -> Result\n\n"
     "Simulation.run's rows as a kanesim.Result: res[\"pin1.q\"] is that column (numpy), res.rows the\n"
     "2-D array, res.columns the names. The rows, their times, the t_stop rule, the GIL and the\n"
     "exceptions are Simulation.run's (a failure's or Ctrl-C's exception also has .result: the\n"
     "rows computed before it, as a Result)."},
    {"check", (PyCFunction)simx_check, METH_NOARGS,
     "check() -> dict\n\n"
     "The scene's structure report at this Sim's options: the keys `kanesim check` prints\n"
     "(Scene.check()), with formulation and integrator the ones this Sim runs (its options' choice,\n"
     "the reason then \"chosen in the options (auto would pick ...)\"; auto's at its rtol and\n"
     "t_stop), and threads, rtol, atol after them."},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(simx_doc,
             "Sim(scene, *, rtol=1e-6, atol=1e-8, formulation=\"auto\", integrator=\"auto\", threads=1,\n"
             "    reactions=False, poses=False, energy=False, ...)\n\n"
             "A simulation of a Scene with the names of the issue's API: the keywords are `kanesim run`'s\n"
             "options (all those of Simulation: also fd_jacobian, max_steps, t_stop, ordering,\n"
             "no_planar); run(t_end=, dt_out=) gives a kanesim.Result indexed by column name\n"
             "(res[\"O1.q\"]), stats is a dict property, check() the structure report as a dict.\n"
             "Everything else is Simulation's (a Sim is one): advance, time, columns, column, row, q, v,\n"
             "energy, body_point, options.\n\n"
             "    sim = kanesim.Sim(kanesim.Scene.load(\"apps/scenes/rhombic_linkage.json\"), reactions=True)\n"
             "    res = sim.run(t_end=1.0, dt_out=0.01)\n"
             "    res[\"pin4.Fy\"], sim.stats[\"steps\"], sim.check()[\"dof\"]");

PyTypeObject ksp_simx_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "kanesim.Sim",
    .tp_basicsize = sizeof(ksp_sim),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = simx_doc,
    .tp_methods = simx_methods,
    .tp_getset = simx_getset,
    .tp_base = &ksp_sim_type,
};
