/* kanesim.Result: the rows of Sim.run with their column names, indexed by
 * name (res["pin1.q"]: that column of the 2-D array), as the API has
 * it. Holds the names, the (rows x columns) float64 array and a name -> index
 * dict; nothing else (no reference back to the Sim). */
#include "kanesim_py.h"

#define PY_ARRAY_UNIQUE_SYMBOL kanesim_ARRAY_API
#define NO_IMPORT_ARRAY
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

typedef struct {
  PyObject_HEAD
  PyObject *columns; /* list of str (ncol) */
  PyObject *rows;    /* float64 ndarray (nrows x ncol) */
  PyObject *index;   /* dict: column name -> its index */
} ksp_result;

/* A Result of columns (a list of str, copied) and rows (a 2-D array, kept). */
PyObject *ksp_result_new(PyObject *columns, PyObject *rows) {
  ksp_result *self = (ksp_result *)ksp_result_type.tp_alloc(&ksp_result_type, 0);
  if (!self) return NULL;
  self->columns = PySequence_List(columns);
  self->rows = Py_NewRef(rows);
  self->index = PyDict_New();
  int bad = !self->columns || !self->index;
  for (Py_ssize_t i = 0; !bad && i < PyList_GET_SIZE(self->columns); i++) {
    PyObject *k = PyLong_FromSsize_t(i);
    bad = !k || PyDict_SetItem(self->index, PyList_GET_ITEM(self->columns, i), k);
    Py_XDECREF(k);
  }
  if (bad) {
    Py_DECREF(self);
    return NULL;
  }
  return (PyObject *)self;
}

static void result_dealloc(ksp_result *self) {
  Py_XDECREF(self->columns);
  Py_XDECREF(self->rows);
  Py_XDECREF(self->index);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

/* The column called name: rows[:, i] (a view), KeyError if there is none. */
static PyObject *column(ksp_result *self, PyObject *name) {
  PyObject *i = PyDict_GetItemWithError(self->index, name);
  if (!i) {
    if (!PyErr_Occurred()) PyErr_SetObject(PyExc_KeyError, name);
    return NULL;
  }
  PyObject *all = PySlice_New(NULL, NULL, NULL);
  PyObject *key = all ? PyTuple_Pack(2, all, i) : NULL;
  PyObject *col = key ? PyObject_GetItem(self->rows, key) : NULL;
  Py_XDECREF(key);
  Py_XDECREF(all);
  return col;
}

/* res[name] */
static PyObject *result_getitem(ksp_result *self, PyObject *key) {
  if (!PyUnicode_Check(key))
    return PyErr_Format(PyExc_TypeError,
                        "Result: a column is indexed by its name (a str, e.g. res['t']), not %.100s; row i is "
                        "res.rows[i]",
                        Py_TYPE(key)->tp_name);
  return column(self, key);
}

/* len(res): the number of rows. */
static Py_ssize_t result_length(ksp_result *self) { return (Py_ssize_t)PyArray_DIM((PyArrayObject *)self->rows, 0); }

/* name in res */
static int result_contains(ksp_result *self, PyObject *key) {
  return PyUnicode_Check(key) ? PyDict_Contains(self->index, key) : 0;
}

/* iter(res): the column names. */
static PyObject *result_iter(ksp_result *self) { return PyObject_GetIter(self->columns); }

static PyObject *result_keys(ksp_result *self, PyObject *unused) { return PySequence_List(self->columns); }

/* res.__array__(dtype=None, copy=None): the rows, for numpy.asarray(res). */
static PyObject *result_array(ksp_result *self, PyObject *args, PyObject *kw) {
  static char *kwlist[] = {"dtype", "copy", NULL};
  PyObject *dtype = Py_None, *copy = Py_None;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "|OO:__array__", kwlist, &dtype, &copy)) return NULL;
  if (dtype == Py_None) return copy != Py_None && PyObject_IsTrue(copy) ? PyObject_CallMethod(self->rows, "copy", NULL)
                                                                        : Py_NewRef(self->rows);
  return PyObject_CallMethod(self->rows, "astype", "O", dtype);
}

static PyObject *get_columns(ksp_result *self, void *c) { return PySequence_List(self->columns); }
static PyObject *get_rows(ksp_result *self, void *c) { return Py_NewRef(self->rows); }

static PyObject *result_repr(ksp_result *self) {
  PyArrayObject *a = (PyArrayObject *)self->rows;
  npy_intp n = PyArray_DIM(a, 0), ncol = PyArray_DIM(a, 1);
  if (n == 0 || ncol == 0) return PyUnicode_FromFormat("<kanesim.Result: 0 rows x %zd columns>", (Py_ssize_t)ncol);
  char text[160];
  snprintf(text, sizeof text, "<kanesim.Result: %zd rows x %zd columns, t = %.9g .. %.9g>", (Py_ssize_t)n,
           (Py_ssize_t)ncol, *(double *)PyArray_GETPTR2(a, 0, 0), *(double *)PyArray_GETPTR2(a, n - 1, 0));
  return PyUnicode_FromString(text);
}

static PyMappingMethods result_mapping = {
    .mp_length = (lenfunc)result_length,
    .mp_subscript = (binaryfunc)result_getitem,
};

static PySequenceMethods result_sequence = {
    .sq_contains = (objobjproc)result_contains,
};

static PyGetSetDef result_getset[] = {
    {"columns", (getter)get_columns, NULL, "The column names (a list, the CSV header of `kanesim run`).", NULL},
    {"rows", (getter)get_rows, NULL, "The rows: a 2-D float64 numpy array (len(res) x len(res.columns)).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef result_methods[] = {
    {"keys", (PyCFunction)result_keys, METH_NOARGS, "keys() -> list\n\nThe column names, as columns."},
    {"__array__", (PyCFunction)(void (*)(void))result_array, METH_VARARGS | METH_KEYWORDS,
     "__array__(dtype=None, copy=None)\n\nThe rows, so numpy.asarray(res) is res.rows."},
    {NULL, NULL, 0, NULL}};

PyDoc_STRVAR(result_doc,
             "The rows Sim.run computed, with their column names.\n\n"
             "    res = sim.run(t_end=1.0, dt_out=0.01)\n"
             "    theta = res[\"pin1.q\"]        # one column: a 1-D view into res.rows\n"
             "    res.rows                     # 2-D float64 array, len(res) rows x len(res.columns)\n"
             "    res.columns                  # the names (the CSV header of `kanesim run`)\n\n"
             "res[name] raises KeyError for a name that is no column; name in res, iter(res) and\n"
             "res.keys() go over the names; len(res) is the number of rows; numpy.asarray(res)\n"
             "is res.rows.");

PyTypeObject ksp_result_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "kanesim.Result",
    .tp_basicsize = sizeof(ksp_result),
    .tp_dealloc = (destructor)result_dealloc,
    .tp_repr = (reprfunc)result_repr,
    .tp_as_mapping = &result_mapping,
    .tp_as_sequence = &result_sequence,
    .tp_iter = (getiterfunc)result_iter,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = result_doc,
    .tp_methods = result_methods,
    .tp_getset = result_getset,
};
