/* The XML plumbing the URDF (urdf.c) and MJCF (mjcf.c) importers share: an
 * element tree parsed with expat (each element with its line and column and
 * its attributes, each marked when an importer reads it), messages that name
 * FILE:LINE:COLUMN and the element path, the one warning per unsupported
 * element or attribute, number lists, and a growing ks_scene with the checks
 * a scene gets from the JSON loader (names, mass, inertia, then
 * ks_scene_check_numbers).
 *
 * Nothing here recurses over the element tree: a 1000-deep MJCF nesting is
 * walked with parent / sibling links. */
#ifndef KANESIM_XML_MODEL_H
#define KANESIM_XML_MODEL_H

#include <stddef.h>

#include "base/text.h"
#include "kanesim/scene.h"

/* An attribute; used is set when an importer has read it. */
typedef struct {
  const char *name, *value;
  int used;
} xml_attr;

/* An element of the tree. */
typedef struct xml_node {
  const char *name;
  xml_attr *attr;            /* (nattr) */
  int nattr;
  int line, column;          /* of the start tag, both 1-based */
  int known;                 /* set by the importer: the element is supported */
  int user;                  /* the importer's own use (an index) */
  const char *src;           /* the file it came from when <include>d; NULL: the document's source */
  struct xml_node *parent, *first, *last, *next;
} xml_node;

/* A parsed document: the tree lives in an arena freed at once. */
typedef struct xml_doc xml_doc;

/* State of one import. */
typedef struct {
  const char *src;           /* file name for messages */
  ks_error *err;
  ks_scene *s;               /* the scene being built */
  int warn_cap, body_cap, joint_cap;
  const xml_node **body_node;  /* (nbody) element each body came from */
  const xml_node **joint_node; /* (njoint) element each joint came from */
} xml_ctx;

/* Parse len bytes of XML into a new document (*out). Malformed XML:
 * KS_ERR_SCENE with "SOURCE:LINE:COLUMN: malformed XML: what". */
int xml_parse(const char *text, size_t len, const char *source, xml_doc **out, ks_error *err);
/* The root element of a parsed document. */
xml_node *xml_root(const xml_doc *d);
/* Free a document and set the pointer to NULL. */
void xml_free(xml_doc **d);
/* Replace every <include file="F"/> below the root (MJCF) by the elements
 * below the top element of F, included files' own includes too: F relative
 * to the directory of the main file (c->src), as MuJoCo, or when no such
 * file exists, relative to the including file's directory.
 * A missing or unreadable file, a file included twice (MuJoCo includes a
 * file at most once) or by itself (a cycle), or one with nothing below its
 * top element: KS_ERR_SCENE at the <include>. Elements keep their own file
 * and line for messages. */
int xml_expand_includes(xml_doc *d, xml_ctx *c);

/* Next element in document order (pre-order) after n within the subtree of
 * top; descend = 0 skips n's children. NULL at the end. */
xml_node *xml_next(const xml_node *n, const xml_node *top, int descend);
/* First child element of n named name (NULL: none); marks it known. */
xml_node *xml_child(xml_node *n, const char *name);
/* The value of attribute name of n (NULL if absent); marks it used. */
const char *xml_get(xml_node *n, const char *name);
/* Mark n and its whole subtree known and read (an element the importer
 * ignores with a warning of its own). */
void xml_ignore(xml_node *n);
/* Give n the attribute name = value (both kept as pointers: strings that
 * live as long as d, e.g. another node's attribute), marked used (a value
 * taken from an MJCF default class, whose own element reports it unread).
 * 0, or KS_ERR_MEMORY. */
int xml_attr_add(xml_doc *d, xml_node *n, const char *name, const char *value);

/* Start an import: an empty scene with source src. 0 or KS_ERR_MEMORY. */
int xml_ctx_init(xml_ctx *c, const char *src, ks_error *err);
/* Free what the import holds (the scene too, unless it was taken). */
void xml_ctx_free(xml_ctx *c);

/* Record an error "SOURCE:LINE:COL: PATH: text" at element n; returns KS_ERR_SCENE. */
int xml_fail(xml_ctx *c, const xml_node *n, const char *fmt, ...) KS_PRINTF(3, 4);
/* Append a warning "SOURCE:LINE:COL: PATH: text" at element n; 0 or KS_ERR_MEMORY. */
int xml_warn(xml_ctx *c, const xml_node *n, const char *fmt, ...) KS_PRINTF(3, 4);
/* Out of memory; returns KS_ERR_MEMORY. */
int xml_fail_memory(xml_ctx *c);
/* One warning for each element below top (top excluded) that is not known,
 * its subtree skipped ("unsupported element <NAME>, ignored" + why when the
 * importer's hint gives one), and one for each known element with
 * attributes nobody read, naming them. */
int xml_warn_unused(xml_ctx *c, xml_node *top, const char *(*hint)(const xml_node *n));

/* Attribute attr of n as between min and max finite numbers separated by
 * white space; *count (may be NULL when min == max) gets how many. Absent:
 * returns 0 with *present = 0 (present may be NULL), out unchanged. */
int xml_numbers(xml_ctx *c, xml_node *n, const char *attr, double *out, int min, int max, int *count,
                int *present);
/* Attribute attr of n as any number (>= 0) of finite numbers in a new
 * array *out (NULL when absent or empty; the caller frees it). */
int xml_number_list(xml_ctx *c, xml_node *n, const char *attr, double **out, int *count, int *present);
/* One number; absent: 0, *present = 0. */
int xml_number(xml_ctx *c, xml_node *n, const char *attr, double *out, int *present);

/* A name and its index: sorted arrays of them look names up (links, bodies). */
typedef struct {
  const char *name;
  int index;
} xml_name;
/* Sort v by name, then index. */
void xml_names_sort(xml_name *v, int n);
/* Index of the first entry (lowest index) named name in sorted v, -1 if none. */
int xml_names_find(const xml_name *v, int n, const char *name);
/* The scene's name (copied); 0 or KS_ERR_MEMORY. */
int xml_set_title(xml_ctx *c, const char *title);

/* Add a body (name copied) or joint; the element is kept for messages.
 * Returns its index, or < 0 (error recorded). */
int xml_add_body(xml_ctx *c, const xml_node *n, const char *name);
int xml_add_joint(xml_ctx *c, const xml_node *n, const char *name, ks_joint_type type);
/* Check the inertia [Ixx Iyy Izz Ixy Ixz Iyz] (about the mass centre) at n:
 * positive definite and principal moments obeying the triangle inequality. */
int xml_check_inertia(xml_ctx *c, const xml_node *n, const char *what, const double in[6]);
/* Finish: names valid and unique (errors at the element), the name lookup,
 * the numeric checks (scene_check.c). Then *out takes the scene. */
int xml_finish(xml_ctx *c, ks_scene **out);

/* --- small frame math of both importers ---------------------------------- */

/* A rigid transform: rotation quaternion [w x y z] and translation. */
typedef struct {
  double q[4], p[3];
} xml_pose;

/* The identity pose. */
xml_pose xml_pose_identity(void);
/* a * b (b expressed in a). */
xml_pose xml_pose_mul(const xml_pose *a, const xml_pose *b);
/* a^-1 * b. */
xml_pose xml_pose_between(const xml_pose *a, const xml_pose *b);
/* Quaternion of fixed-axis roll, pitch, yaw (URDF rpy: R = Rz(y) Ry(p) Rx(r)). */
void xml_quat_rpy(double q[4], const double rpy[3]);
/* Quaternion of the shortest rotation that takes z to the unit vector a. */
void xml_quat_z_to(double q[4], const double a[3]);
/* I_out = R I R^T for the tensor [Ixx Iyy Izz Ixy Ixz Iyz] and the rotation q. */
void xml_inertia_rotate(double out[6], const double in[6], const double q[4]);
/* Normalise q so that normalising it again changes nothing (a loaded JSON
 * quaternion stays bitwise the same). Returns 0, or -1 for a zero quaternion. */
int xml_quat_unit(double q[4]);

/* 1 when a scene file is an XML model: path (may be NULL) ends in .urdf,
 * .xml or .mjcf, or the text's first non-blank character is '<' (never JSON). */
int ks_scene_is_xml(const char *path, const char *text, size_t len);
/* Load an XML model (URDF by a <robot> root, MJCF by <mujoco>) into *out. */
int ks_scene_load_xml(const char *text, size_t len, const char *source, ks_scene **out, ks_error *err);
/* The importers, on a parsed document whose root they accept. */
int ks_urdf_import(xml_doc *d, xml_ctx *c);
int ks_mjcf_import(xml_doc *d, xml_ctx *c);

#endif
